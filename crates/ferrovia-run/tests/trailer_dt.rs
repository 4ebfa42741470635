//! The trailer car's dt/2 check (shared/specs/trailer-car.md, "Scenarios"):
//! halving RK4's step (5e-5 -> 2.5e-5 s) changes the scenario's statistics
//! (max |x| and rms of every channel and sum of its `statistics:` block, over
//! 1-5 s) by under 2 %. Measured (this machine, loaded, test profile,
//! compiled back end): braked 5.3 s + 9.3 s wall, largest change 0.035 %
//! (flange_w2L.force rms); unbraked 6.3 s + 10.4 s, largest change below
//! 0.001 %. The same runs check the summed channels (primary spring +
//! damper, w1.z'' + d_p w1.rx'') against the spec's reference table.

use ferrovia_run::{RunOptions, run};

fn statistics(scenario: &str, dt: f64) -> Vec<(String, f64, f64)> {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/trailer-car.yaml");
    let loaded = ferrovia_model::load_file(&path)
        .map_err(|r| r.render())
        .expect("model loads");
    let (model, mut sc, _) = ferrovia_model::compile_scenario(&loaded, &[], Some(scenario))
        .map_err(|r| r.render())
        .expect("scenario compiles");
    let st = sc.statistics.as_mut().expect("statistics");
    st.spectra.clear();
    let dir = std::env::temp_dir().join(format!(
        "ferrovia-trailer-dt-{scenario}-{dt}-{}",
        std::process::id()
    ));
    let opts = RunOptions {
        out_dir: dir.clone(),
        plots: false,
        dt: Some(dt),
        ..RunOptions::default()
    };
    let t = std::time::Instant::now();
    let summary = run(&model, &sc, &opts).expect("run");
    println!(
        "{scenario} dt = {dt}: {:.1} s wall",
        t.elapsed().as_secs_f64()
    );
    let _ = std::fs::remove_dir_all(&dir);
    let st = summary.statistics.expect("statistics");
    st.channels
        .iter()
        .map(|c| (c.channel.clone(), c.stats.max_abs, c.stats.rms))
        .collect()
}

/// Checks the dt/2 change; returns the statistics at the scenario's dt.
fn check(scenario: &str) -> Vec<(String, f64, f64)> {
    let coarse = statistics(scenario, 5e-5);
    let fine = statistics(scenario, 2.5e-5);
    assert_eq!(coarse.len(), fine.len());
    let mut worst = (String::new(), 0.0);
    for ((c, max0, rms0), (c1, max1, rms1)) in coarse.iter().zip(&fine) {
        assert_eq!(c, c1);
        for (what, a, b) in [("max", max0, max1), ("rms", rms0, rms1)] {
            let rel = (a - b).abs() / b.abs().max(f64::MIN_POSITIVE);
            println!(
                "{scenario} {c} {what}: {a:.6e} -> {b:.6e} ({:.3} %)",
                100.0 * rel
            );
            if rel > worst.1 {
                worst = (format!("{c} {what}"), rel);
            }
        }
    }
    println!(
        "{scenario}: largest change {} {:.3} %",
        worst.0,
        100.0 * worst.1
    );
    assert!(
        worst.1 < 0.02,
        "{scenario}: {} changes by {:.3} %",
        worst.0,
        100.0 * worst.1
    );
    coarse
}

/// The summed channels against the spec's reference table (an independent
/// implementation, RK4 at dt = 1e-4 s): (name, max or rms, value, relative
/// tolerance: half a unit of the printed digits, at least 2e-3).
fn against_reference(st: &[(String, f64, f64)], expected: &[(&str, &str, f64, f64)]) {
    for &(name, what, value, rel) in expected {
        let (_, max, rms) = st
            .iter()
            .find(|(c, _, _)| c == name)
            .unwrap_or_else(|| panic!("no {name}"));
        let got = if what == "max" { *max } else { *rms };
        println!("{name} {what}: {got} (reference {value})");
        assert!(
            (got - value).abs() <= rel * value,
            "{name} {what} = {got}, reference {value}"
        );
    }
}

#[test]
fn dt_half_changes_the_braked_statistics_by_under_2_percent() {
    let st = check("braked");
    against_reference(
        &st,
        &[
            ("prim_z_w1L", "rms", 53.29e3, 2e-3),
            ("prim_z_w2L", "rms", 67.80e3, 2e-3),
            ("w1.z''+d_p*w1.rx''", "max", 45.9, 2e-3),
            ("w1.z''+d_p*w1.rx''", "rms", 14.48, 2e-3),
        ],
    );
}

#[test]
fn dt_half_changes_the_unbraked_statistics_by_under_2_percent() {
    let st = check("unbraked");
    against_reference(
        &st,
        &[
            ("prim_z_w1L", "rms", 60.07e3, 2e-3),
            ("prim_z_w2L", "rms", 60.05e3, 2e-3),
            ("w1.z''+d_p*w1.rx''", "max", 44.9, 2e-3),
            ("w1.z''+d_p*w1.rx''", "rms", 14.50, 2e-3),
        ],
    );
}
