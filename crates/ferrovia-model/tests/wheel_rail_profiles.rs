//! `wheel_rail` on `geometry: { kind: profiles, .. }`: the files are read
//! relative to the model file, and every problem with them is a located
//! diagnostic (document path, line of the model, the profile's own file and
//! line), not a panic.

use std::path::{Path, PathBuf};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "ferrovia-wr-profiles-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../ferrovia-contact/data")
}

/// One wheelset with a left wheel on the given profile files.
fn model(wheel: &Path, rail: &Path, extra: &str) -> String {
    format!(
        r#"version: 1
name: profiles
bodies:
  - name: w
    mass: 1500
    inertia: {{ ixx: 800, iyy: 120, izz: 800 }}
    cg: [0, 0, 0.46]
    joint: {{ kind: spatial }}
elements:
  - name: contact_left
    kind: wheel_rail
    wheelset: w
    side: left
    b0: 0.75
    r0: 0.46
    rail: {{ speed: 20 }}
    geometry:
      kind: profiles
      wheel: {}
      rail: {}{extra}
    g: 4.6e-8
    static_load: 5.0e4
    young: 2.06e11
    poisson: 0.25
    friction: 0.3
"#,
        wheel.display(),
        rail.display()
    )
}

/// Compiles `text` written as `d/model.yaml`; the rendered report on failure.
fn compile(d: &Path, text: &str) -> Result<ferrovia_model::Model, String> {
    let path = d.join("model.yaml");
    std::fs::write(&path, text).expect("write model");
    let loaded = ferrovia_model::load_file(&path).map_err(|r| r.render())?;
    ferrovia_model::compile(&loaded, &[])
        .map(|(m, _)| m)
        .map_err(|r| r.render())
}

#[test]
fn the_benchmark_profiles_relative_to_the_model_file_compile() {
    let d = dir("ok");
    for f in ["MBench_S1002_v3.prw", "MBench_UIC60_v3.prr"] {
        std::fs::copy(data().join(f), d.join(f)).expect("copy profile");
    }
    let text = model(
        Path::new("MBench_S1002_v3.prw"),
        Path::new("MBench_UIC60_v3.prr"),
        "\n      y_max: 0.005\n      y_step: 2.5e-4",
    );
    let m = compile(&d, &text).expect("compiles");
    let ferrovia_model::ElementDef::WheelRail(wr) = &m.elements[0].def else {
        panic!("a wheel_rail");
    };
    let ferrovia_model::ContactGeometryDef::Profiles(t) = &wr.geometry else {
        panic!("a profile table");
    };
    assert_eq!(t.y_range(), (-0.005, 0.005));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_missing_profile_is_located_at_its_key() {
    let d = dir("missing");
    let text = model(
        Path::new("no-such.prw"),
        &data().join("MBench_UIC60_v3.prr"),
        "",
    );
    let r = compile(&d, &text).expect_err("refused");
    assert!(r.contains("elements[0].geometry.wheel"), "{r}");
    assert!(r.contains("no-such.prw") && r.contains("not found"), "{r}");
    assert!(r.contains("relative to the model file"), "{r}");
    assert!(
        r.contains("model.yaml:19:14"),
        "the model's line of `wheel:`: {r}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_bad_profile_names_its_own_file_and_line() {
    let d = dir("bad");
    // Three points: a cubic spline needs four.
    std::fs::write(
        d.join("short.txt"),
        "# units: mm\n# y: field\n# z: down\n0 0\n1 0\n2 0.1\n",
    )
    .expect("write");
    let text = model(
        &data().join("MBench_S1002_v3.prw"),
        Path::new("short.txt"),
        "",
    );
    let r = compile(&d, &text).expect_err("refused");
    assert!(r.contains("elements[0].geometry.rail"), "{r}");
    assert!(
        r.contains("short.txt:6") && r.contains("at least 4 points"),
        "{r}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_wheel_that_cannot_touch_its_rail_is_located_at_the_geometry() {
    let d = dir("apart");
    // Flange backs 1.0 m apart on a 1435 mm track: the flanges ride on the rails.
    let text = model(
        &data().join("MBench_S1002_v3.prw"),
        &data().join("MBench_UIC60_v3.prr"),
        "\n      fb_dist: 1.0",
    );
    let r = compile(&d, &text).expect_err("refused");
    assert!(r.contains("elements[0].geometry"), "{r}");
    assert!(r.contains("fb_dist"), "the hint names the keys: {r}");
    let _ = std::fs::remove_dir_all(&d);
}
