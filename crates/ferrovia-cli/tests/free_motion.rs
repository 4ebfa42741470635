//! Issue 21.3: a model without `scenarios:` (a converted URDF) simulates its
//! free motion from the zero state under gravity when given `--t-end`,
//! instead of refusing; without `--t-end` the located error says how.
//! Checked against Pinocchio's ABA integrated by scipy at tight tolerances
//! (tests/urdf/make_free_motion.py, fixture committed).

use std::path::Path;
use std::process::Command;

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

fn ferrovia(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_ferrovia"))
        .args(args)
        .current_dir(ROOT)
        .output()
        .expect("runs")
}

#[test]
fn ur5_without_scenarios_falls_as_pinocchio_says() {
    let out = std::env::temp_dir().join(format!("ferrovia-free-motion-{}", std::process::id()));
    let out_s = out.to_str().expect("utf-8 temp dir");
    let run = ferrovia(&[
        "simulate",
        "tests/urdf/ur5_robot.urdf",
        "--t-end",
        "0.3",
        "--no-plots",
        "--out",
        out_s,
    ]);
    assert_eq!(
        run.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary"))
            .expect("json");
    assert_eq!(summary["scenario"], "free-motion");

    let fixture: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(Path::new(ROOT).join("tests/urdf/fixtures/ur5_free_motion.json"))
            .expect("fixture"),
    )
    .expect("json");
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).expect("csv");
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().expect("number")).collect())
        .collect();
    // The zero state, at rest.
    assert!(rows[0].iter().all(|&x| x == 0.0), "{:?}", rows[0]);

    let names: Vec<&str> = fixture["coordinates"]
        .as_array()
        .expect("names")
        .iter()
        .map(|v| v.as_str().expect("name"))
        .collect();
    let mut checked = 0;
    for sample in fixture["samples"].as_array().expect("samples") {
        let t = sample["t"].as_f64().expect("t");
        let row = rows
            .iter()
            .find(|r| (r[0] - t).abs() < 1e-9)
            .unwrap_or_else(|| panic!("no output row at t = {t}"));
        for (k, name) in names.iter().enumerate() {
            for (key, suffix) in [("q", ""), ("qd", "'")] {
                let col = header
                    .iter()
                    .position(|h| *h == format!("{name}{suffix}"))
                    .unwrap_or_else(|| panic!("no channel {name}{suffix}"));
                let want = sample[key][k].as_f64().expect("value");
                // dopri5 at the default rtol 1e-6, atol 1e-8: the fall
                // reaches 1 rad and 5 rad/s by 0.3 s.
                assert!(
                    (row[col] - want).abs() < 2e-5 * (1.0 + want.abs()),
                    "{name}{suffix} at t = {t}: {} against Pinocchio {want}",
                    row[col]
                );
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 3 * 2 * 6);
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn without_t_end_the_error_says_how_to_run_free_motion() {
    let run = ferrovia(&["simulate", "tests/urdf/ur5_robot.urdf", "--no-plots"]);
    assert_eq!(run.status.code(), Some(1));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(
        err.contains("declares no scenarios") && err.contains("--t-end"),
        "{err}"
    );
}
