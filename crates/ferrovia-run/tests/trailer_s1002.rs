//! `models/trailer-car-s1002.yaml` runs: 0.2 s of the unbraked scenario on
//! even track (irregularity and disc thickness variation off), the car on
//! the S1002/UIC60 contact table, interpreted (a table is not traced). The
//! car is symmetric, so lateral, roll and yaw of every body stay zero (the
//! spec's check 2, on the profiles) while the wheelsets' spin settles from
//! S0's nominal V/R0 to the table's rolling radius; the wheel loads stay
//! finite and near P0.

use ferrovia_model::scenario::Statistics;
use ferrovia_run::{RunOptions, run};

/// P0 = g (m_c + 2 m_b + 4 m_w + 8 m_cal)/8 (N).
const P0: f64 = 9.81 * (43_862.5 + 2.0 * 2400.0 + 4.0 * 1850.0 + 8.0 * 40.0) / 8.0;

#[test]
fn unbraked_on_the_profiles_stays_finite_and_symmetric() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../models/trailer-car-s1002.yaml");
    let loaded = ferrovia_model::load_file(&path)
        .map_err(|r| r.render())
        .expect("model loads");
    let even: Vec<(String, f64)> = ["irr_scale", "a_1", "a_2", "a_3", "a_6"]
        .iter()
        .map(|p| (p.to_string(), 0.0))
        .collect();
    let (model, mut sc, _) = ferrovia_model::compile_scenario(&loaded, &even, Some("unbraked"))
        .map_err(|r| r.render())
        .expect("scenario compiles");
    let lateral = [
        "cb.y", "cb.rx", "cb.rz", "b*.y", "b*.rx", "b*.rz", "w*.y", "w*.rx", "w*.rz",
    ];
    let mut channels: Vec<String> = lateral.iter().map(|c| c.to_string()).collect();
    channels.extend(["contact_w*.Q", "contact_w*.Y", "w*.ry'"].map(String::from));
    sc.record = channels.clone();
    sc.statistics = Some(Statistics {
        window: (0.0, 0.2),
        channels: channels.clone(),
        spectra: Vec::new(),
        lines: Vec::new(),
        tolerance: 0.5,
        sums: Vec::new(),
    });
    let dir = std::env::temp_dir().join(format!("ferrovia-trailer-s1002-{}", std::process::id()));
    let opts = RunOptions {
        out_dir: dir.clone(),
        plots: false,
        t_end: Some(0.2),
        ..RunOptions::default()
    };
    let summary = run(&model, &sc, &opts).expect("run");
    let _ = std::fs::remove_dir_all(&dir);
    let st = summary.statistics.expect("statistics");
    assert!(st.unmatched.is_empty(), "{:?}", st.unmatched);
    let mut seen = [0usize; 4];
    for c in &st.channels {
        let (name, s) = (&c.channel, &c.stats);
        assert!(s.mean.is_finite() && s.max_abs.is_finite(), "{name}: {s:?}");
        if lateral.iter().any(|p| ferrovia_model::glob_match(p, name)) {
            seen[0] += 1;
            assert!(s.max_abs < 1e-9, "max |{name}| = {}", s.max_abs);
        } else if name.ends_with(".Q") {
            seen[1] += 1;
            // The load stays the wheel's share of the weight (the spin
            // settling moves it by a fraction of a percent).
            assert!(
                (s.mean - P0).abs() < 0.02 * P0 && s.max_abs < 1.1 * P0,
                "{name}: mean {} max {}",
                s.mean,
                s.max_abs
            );
        } else if name.ends_with(".Y") {
            seen[2] += 1;
            // The spin creep's outward T_y and the tread's tilt, balanced
            // left and right; bounded by the friction limit.
            assert!(s.max_abs < 0.3 * 1.1 * P0, "{name}: max {}", s.max_abs);
        } else {
            seen[3] += 1;
        }
    }
    assert_eq!(seen, [21, 8, 8, 4], "channels matched");
    // Left and right lateral forces mirror each other.
    let mean = |n: &str| {
        st.channels
            .iter()
            .find(|c| c.channel == n)
            .map(|c| c.stats.mean)
            .unwrap_or_else(|| panic!("no {n}"))
    };
    for i in 1..=4 {
        let (l, r) = (
            mean(&format!("contact_w{i}L.Y")),
            mean(&format!("contact_w{i}R.Y")),
        );
        assert!((l + r).abs() < 1e-9 * P0, "w{i}: Y {l} vs {r}");
    }
}
