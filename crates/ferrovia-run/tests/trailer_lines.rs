//! The trailer car's check 4 (shared/specs/trailer-car.md): spectral lines at
//! k f_w (k = 1, 2, 3, 6; f_w = V/(2 pi R0) = 28.83 Hz) in the pad friction
//! force and the hanger force exist with the disc's thickness variation and
//! vanish with a_k = 0.
//!
//! Both runs are `braked` on even track (irr_scale = 0), so nothing but the
//! thickness variation excites the wheel-rotation harmonics. To keep CI
//! short (2 x 30,000 RK4 steps, about 2 s in the test profile) the run is
//! 1.5 s (the clamp ramp ends at 0.2 s) with the window [0.5, 1.5] s: 2001
//! samples, bins of 1/(2001 x 0.5 ms) = 0.9995 Hz, so every k f_w has a bin
//! within the spec's 0.5 Hz tolerance (28.83, 57.66, 86.50, 172.99 Hz at
//! 0.16, 0.31, 0.46, 0.08 Hz from a bin; Hann scalloping at most -1.42 dB).
//! Measured: F_f lines 2.97, 4.56, 4.76, 24.7 N and H_z (hanger fz) lines
//! 6.1, 11.8, 21.6, 37.9 N with a_k (the spec's 4 s reference with
//! irregularity: 2.7, 4.5, 5.5, 22.7 and 9.5, 13.8, 25.3, 34.7 N); without
//! a_k below 1e-13 N (F_f) and 6e-5 N (H_z, leakage of the slow
//! carbody-bogie creep). The check is existence against absence.

use ferrovia_model::scenario::Statistics;
use ferrovia_run::{RunOptions, run};

const CHANNELS: [&str; 2] = ["pad_w1La.F_f", "hanger_w1L.fz"];

/// Line amplitudes per channel (in CHANNELS order) at k f_w for k = 1, 2, 3, 6.
fn lines(thickness_variation: bool) -> Vec<Vec<f64>> {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/trailer-car.yaml");
    let loaded = ferrovia_model::load_file(&path)
        .map_err(|r| r.render())
        .expect("model loads");
    let mut set = vec![("irr_scale".to_string(), 0.0)];
    if !thickness_variation {
        set.extend(["a_1", "a_2", "a_3", "a_6"].map(|p| (p.to_string(), 0.0)));
    }
    let (model, mut sc, _) = ferrovia_model::compile_scenario(&loaded, &set, Some("braked"))
        .map_err(|r| r.render())
        .expect("scenario compiles");
    let f_w = 300.0 / 3.6 / (2.0 * std::f64::consts::PI * 0.46);
    let targets: Vec<f64> = [1.0, 2.0, 3.0, 6.0].iter().map(|k| k * f_w).collect();
    // The scenario's own line frequencies are the same expressions.
    let own = &sc
        .statistics
        .as_ref()
        .expect("the scenario has statistics")
        .lines;
    for (a, b) in own.iter().zip(&targets) {
        assert!((a - b).abs() < 1e-9, "{a} {b}");
    }
    let channels: Vec<String> = CHANNELS.iter().map(|c| c.to_string()).collect();
    sc.record = channels.clone();
    sc.statistics = Some(Statistics {
        window: (0.5, 1.5),
        spectra: channels,
        lines: targets,
        tolerance: 0.5,
        ..Statistics::default()
    });
    let dir = std::env::temp_dir().join(format!(
        "ferrovia-trailer-lines-{thickness_variation}-{}",
        std::process::id()
    ));
    let opts = RunOptions {
        out_dir: dir.clone(),
        plots: false,
        t_end: Some(1.5),
        ..RunOptions::default()
    };
    let summary = run(&model, &sc, &opts).expect("run");
    let _ = std::fs::remove_dir_all(&dir);
    let st = summary.statistics.expect("statistics");
    assert!(st.unmatched.is_empty(), "{:?}", st.unmatched);
    assert_eq!(st.samples, 2001);
    CHANNELS
        .iter()
        .map(|c| {
            let sp = st
                .spectra
                .iter()
                .find(|s| s.channel == *c)
                .unwrap_or_else(|| panic!("no spectrum of {c}"));
            assert!((sp.resolution - 1.0).abs() < 1e-3, "{}", sp.resolution);
            assert_eq!(sp.lines.len(), 4, "{c}");
            sp.lines.iter().map(|l| l.amplitude).collect()
        })
        .collect()
}

#[test]
fn check_4_lines_at_k_f_w_exist_with_thickness_variation_and_vanish_without() {
    let with = lines(true);
    let without = lines(false);
    for (c, (w, wo)) in CHANNELS.iter().zip(with.iter().zip(&without)) {
        println!("{c}: with a_k {w:?} N, without {wo:?} N");
        for (k, (a, b)) in [1, 2, 3, 6].iter().zip(w.iter().zip(wo)) {
            // Present: above 0.1 N (the spec's 4 s reference lines, with
            // irregularity, are 2.7-34.7 N); absent: a thousandth of that.
            assert!(*a > 0.1, "{c}: line {k} f_w = {a} N with a_k");
            assert!(
                *b < 1e-3 * a,
                "{c}: line {k} f_w = {b} N without a_k ({a} with)"
            );
        }
    }
}
