//! `ferrovia linearize`, `modes`, `frf` and `critical-speed`, run as a
//! user would: the JSON contract, closed forms through the command line,
//! and bad input (exit 1 with a clear message, 2 for usage errors).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

const WAGON: &str = "models/two-axle-wagon.yaml";

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn ferrovia(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ferrovia"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn code(o: &Output) -> i32 {
    o.status.code().expect("exited normally")
}

fn scratch(name: &str, text: &str) -> String {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("linear");
    std::fs::create_dir_all(&dir).expect("scratch dir");
    let path = dir.join(name);
    std::fs::write(&path, text).expect("scratch file");
    path.display().to_string()
}

fn matrix(v: &Value) -> Vec<Vec<f64>> {
    v.as_array()
        .expect("rows")
        .iter()
        .map(|r| {
            r.as_array()
                .expect("row")
                .iter()
                .map(|x| x.as_f64().expect("number"))
                .collect()
        })
        .collect()
}

const OSCILLATOR: &str = r#"
version: 1
name: oscillator
parameters: { m: 3.0, k: 1.2e4, c: 30.0 }
coordinates: [z]
bodies:
  - { name: mass, mass: m, joint: { kind: map, z: z } }
elements:
  - { name: spring, kind: spring_damper, first: mass, second: ground, stiffness: [0, 0, k], damping: [0, 0, c], preload: [0, 0, m*9.81] }
"#;

#[test]
fn linearize_keeps_its_contract_and_the_interpreters_m() {
    let o = ferrovia(&["linearize", WAGON, "--scenario", "stop-braking"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    let v: Value = serde_json::from_str(&text).expect("JSON");
    let keys = [
        "model",
        "coordinates",
        "t",
        "q",
        "qd",
        "M",
        "C",
        "K",
        "A",
        "kinks",
    ];
    assert_eq!(v.as_object().expect("object").len(), keys.len());
    // Top-level keys in the contract's order (serde_json's Value sorts them).
    let at: Vec<usize> = keys
        .iter()
        .map(|k| {
            text.find(&format!("\n  \"{k}\":"))
                .unwrap_or_else(|| panic!("{k}"))
        })
        .collect();
    assert!(at.windows(2).all(|w| w[0] < w[1]), "{at:?}");
    let n = 7;
    let (m, c, k, a) = (
        matrix(&v["M"]),
        matrix(&v["C"]),
        matrix(&v["K"]),
        matrix(&v["A"]),
    );
    assert_eq!((m.len(), a.len(), a[0].len()), (n, 2 * n, 2 * n));
    // A's lower half times M is -[K, C]: M A21 = -K, M A22 = -C.
    for i in 0..n {
        assert_eq!(a[i][n + i], 1.0);
        for j in 0..n {
            let mk: f64 = (0..n).map(|l| m[i][l] * a[n + l][j]).sum();
            let mc: f64 = (0..n).map(|l| m[i][l] * a[n + l][n + j]).sum();
            let scale = k[i].iter().chain(&c[i]).fold(1.0f64, |s, x| s.max(x.abs()));
            assert!((mk + k[i][j]).abs() < 1e-9 * scale, "K[{i}][{j}]");
            assert!((mc + c[i][j]).abs() < 1e-9 * scale, "C[{i}][{j}]");
        }
    }
    // M is the interpreter's M at the same state (`assemble`).
    let q: Vec<String> = v["q"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.to_string())
        .collect();
    let qd: Vec<String> = v["qd"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.to_string())
        .collect();
    let o = ferrovia(&[
        "assemble",
        WAGON,
        "--q",
        &q.join(","),
        "--qd",
        &qd.join(","),
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let asm: Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(matrix(&asm["M"]), m);
    // The scenario's rolling speed is the state's.
    assert!((v["qd"][0].as_f64().unwrap() - 100.0 / 3.6).abs() < 1e-9);
}

#[test]
fn modes_of_an_oscillator_are_its_closed_form() {
    let model = scratch("oscillator.yaml", OSCILLATOR);
    let json = scratch("oscillator-modes.json", "");
    let plots = root().join("target").join("linear-cli-plots");
    let o = ferrovia(&[
        "modes",
        &model,
        "--json",
        &json,
        "--plots",
        &plots.display().to_string(),
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let mode = &v["modes"][0];
    let (m, k, c) = (3.0f64, 1.2e4f64, 30.0f64);
    let zeta = c / (2.0 * (k * m).sqrt());
    let fd = (k / m).sqrt() * (1.0 - zeta * zeta).sqrt() / (2.0 * std::f64::consts::PI);
    assert!((mode["frequency_hz"].as_f64().unwrap() - fd).abs() < 1e-10 * fd);
    assert!((mode["damping_ratio"].as_f64().unwrap() - zeta).abs() < 1e-12);
    assert_eq!(mode["kind"], "oscillatory");
    assert_eq!(mode["participation"]["mass"], 1.0);
    for f in ["mode_shapes.png", "frequency_damping.png"] {
        assert!(plots.join(f).is_file(), "{f}");
    }
}

#[test]
fn frf_writes_the_receptance() {
    let model = scratch("oscillator-frf.yaml", OSCILLATOR);
    let csv = scratch("frf.csv", "");
    let o = ferrovia(&[
        "frf", &model, "--input", "z", "--output", "z", "--f-min", "1", "--f-max", "100",
        "--points", "5", "--csv", &csv,
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("f_hz,re,im,magnitude,phase_deg"));
    for line in lines {
        let x: Vec<f64> = line.split(',').map(|s| s.parse().unwrap()).collect();
        let w = 2.0 * std::f64::consts::PI * x[0];
        let mag = 1.0 / ((1.2e4 - w * w * 3.0f64).powi(2) + (w * 30.0f64).powi(2)).sqrt();
        assert!((x[3] - mag).abs() < 1e-12 * mag, "{line}");
    }
    let o = ferrovia(&[
        "frf", &model, "--input", "zz", "--output", "z", "--f-min", "1", "--f-max", "100",
    ]);
    assert_eq!(code(&o), 1);
    assert!(
        stderr(&o).contains("`zz` is neither a coordinate nor an element"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn frf_from_an_element_to_its_force() {
    // A unit force along the spring (on the mass, +z) to the spring's force
    // on the mass, -(k + i w c) z: H = -(k + i w c) / (k + i w c - w^2 m).
    let model = scratch("oscillator-frf-element.yaml", OSCILLATOR);
    let csv = scratch("frf-element.csv", "");
    let o = ferrovia(&[
        "frf",
        &model,
        "--input",
        "spring",
        "--output",
        "spring.force",
        "--f-min",
        "1",
        "--f-max",
        "100",
        "--points",
        "7",
        "--csv",
        &csv,
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let text = std::fs::read_to_string(&csv).unwrap();
    for line in text.lines().skip(1) {
        let x: Vec<f64> = line.split(',').map(|s| s.parse().unwrap()).collect();
        let w = 2.0 * std::f64::consts::PI * x[0];
        let (k, c, m) = (1.2e4f64, 30.0f64, 3.0f64);
        let mag = k.hypot(w * c) / (k - w * w * m).hypot(w * c);
        assert!((x[3] - mag).abs() < 1e-12 * mag, "{line}");
    }
    for (input, output, message) in [
        ("spring", "spring.nope", "has no quantity `nope`"),
        ("spring", "springs.force", "no element `springs`"),
        ("spring", "zz", "neither a coordinate"),
        ("spring.q", "z", "neither a coordinate nor an element"),
    ] {
        let o = ferrovia(&[
            "frf", &model, "--input", input, "--output", output, "--f-min", "1", "--f-max", "10",
        ]);
        assert_eq!(code(&o), 1, "{input} {output}");
        assert!(
            stderr(&o).contains(message),
            "{input} {output}: {}",
            stderr(&o)
        );
    }
}

const PENDULUM: &str = r#"
version: 1
name: inverted pendulum
parameters: { m: 1.0, L: 0.8, k: 50.0, c: 2.0 }
coordinates: [th]
bodies:
  - { name: bob, mass: m, joint: { kind: map, x: "L*sin(th)", z: "L*cos(th)" } }
elements:
  - { name: spring, kind: spring_damper, first: bob, second: ground, stiffness: [k, 0, 0], damping: [c, 0, 0] }
"#;

#[test]
fn critical_speed_finds_the_divergence_of_a_pendulum() {
    let model = scratch("pendulum.yaml", PENDULUM);
    let json = scratch("pendulum-critical.json", "");
    let o = ferrovia(&[
        "critical-speed",
        &model,
        "--param",
        "m",
        "--from",
        "0.5",
        "--to",
        "8",
        "--steps",
        "6",
        "--json",
        &json,
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let critical = v["critical"].as_f64().expect("a critical value");
    let want = 50.0 * 0.8 / 9.81;
    assert!(
        (critical - want).abs() < 1e-3 * want,
        "{critical} vs {want}"
    );
    assert_eq!(v["locus"].as_array().unwrap().len(), 6);
    assert_eq!(v["parameter"], "m");
}

#[test]
fn bad_input_is_refused_clearly() {
    // A state that does not fit.
    let o = ferrovia(&["linearize", WAGON, "--q", "1,2"]);
    assert_eq!(code(&o), 1);
    assert!(
        stderr(&o).contains("`--q` has 2 values, the model has 7"),
        "{}",
        stderr(&o)
    );
    // A range with from >= to.
    let o = ferrovia(&[
        "critical-speed",
        WAGON,
        "--param",
        "v0",
        "--from",
        "10",
        "--to",
        "5",
    ]);
    assert_eq!(code(&o), 1);
    assert!(stderr(&o).contains("must be below --to"), "{}", stderr(&o));
    // An unknown parameter.
    let o = ferrovia(&[
        "critical-speed",
        WAGON,
        "--param",
        "speed",
        "--from",
        "1",
        "--to",
        "5",
    ]);
    assert_eq!(code(&o), 1);
    assert!(
        stderr(&o).contains("`speed` is not a parameter"),
        "{}",
        stderr(&o)
    );
    // A usage error.
    let o = ferrovia(&["modes", WAGON, "--set", "v0"]);
    assert_eq!(code(&o), 2);
    // A singular M: a massless coordinate.
    let model = scratch(
        "massless.yaml",
        r#"
version: 1
name: massless
coordinates: [z, y]
bodies:
  - { name: mass, mass: 2.0, joint: { kind: map, z: z } }
elements:
  - { name: spring, kind: spring_damper, first: mass, second: ground, stiffness: [0, 0, 800] }
"#,
    );
    let o = ferrovia(&["modes", &model]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
    assert!(stderr(&o).contains("singular"), "{}", stderr(&o));
}
