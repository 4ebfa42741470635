//! Issue 20, "accepted although broken": `validate` checks every scenario as
//! `simulate` takes it (values, coordinates, functions, run budgets), and a
//! `record:` pattern that matches no channel is a warning with the nearest
//! name. Before, these passed `validate` and failed (or were silently
//! ignored) at `simulate`.

use std::path::PathBuf;

use ferrovia::Report;

/// A mass on a spring over a harmonic `zeta`, with one scenario whose body
/// is `scenario` (indented four spaces).
fn model(scenario: &str) -> String {
    format!(
        "version: 1\nname: m\nparameters: {{ m: 100, k: 1000 }}\ncoordinates: [z]\n\
         functions:\n  zeta: {{ kind: harmonic, amplitude: 0.001, wavelength: 8 }}\n\
         bodies:\n  - name: mass\n    mass: m\n    joint: {{ kind: map, z: z }}\n\
         elements:\n  - {{ name: spring, kind: spring_damper, first: mass, second: ground, stiffness: [0, 0, k] }}\n\
         scenarios:\n  run:\n{scenario}"
    )
}

fn write(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ferrovia-issue20-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join(name);
    std::fs::write(&path, text).expect("written");
    path
}

fn refused(name: &str, scenario: &str) -> Report {
    let path = write(name, &model(scenario));
    ferrovia::load_model(&path, &[])
        .map_err(|r| r.render())
        .expect("the model itself is valid");
    ferrovia::validate(&path, &[]).expect_err("validate refuses the scenario")
}

/// The one error, its path and line.
fn the_error(r: &Report) -> (String, u32) {
    let errors: Vec<_> = r.errors().collect();
    assert_eq!(errors.len(), 1, "{}", r.render());
    let d = errors[0];
    assert!(d.hint.is_some(), "{}", r.render());
    (d.path.clone(), d.loc.map_or(0, |l| l.line))
}

#[test]
fn issue_20_validate_refuses_a_step_that_overflows() {
    let r = refused(
        "dt.yaml",
        "    integrator: { kind: rk4, dt: exp(1000) }\n    t_end: 1\n",
    );
    assert_eq!(
        the_error(&r),
        ("scenarios.run.integrator.dt".to_string(), 15),
        "{}",
        r.render()
    );
}

#[test]
fn issue_20_validate_refuses_an_unknown_initial_rate() {
    let r = refused("qd.yaml", "    initial: { qd: { zz: 1 } }\n    t_end: 1\n");
    assert_eq!(
        the_error(&r),
        ("scenarios.run.initial.qd.zz".to_string(), 15),
        "{}",
        r.render()
    );
    assert!(r.render().contains("did you mean `z`?"), "{}", r.render());
}

#[test]
fn issue_20_validate_refuses_a_bad_scale_in_a_scenario_function() {
    let r = refused(
        "scale.yaml",
        "    functions:\n      zeta: { kind: harmonic, amplitude: \"1e\", wavelength: 8 }\n    t_end: 1\n",
    );
    // Located in the scenario's text, not at the model's `zeta`.
    assert_eq!(
        the_error(&r),
        ("scenarios.run.functions.zeta.amplitude".to_string(), 16),
        "{}",
        r.render()
    );
}

#[test]
fn issue_20_validate_refuses_a_run_over_the_output_budget() {
    let r = refused("rows.yaml", "    t_end: 1\n    output_every: 1.0e-300\n");
    assert_eq!(
        the_error(&r),
        ("scenarios.run.output_every".to_string(), 16),
        "{}",
        r.render()
    );
}

#[test]
fn issue_20_record_pattern_matching_nothing_warns_with_the_nearest_name() {
    let path = write(
        "record.yaml",
        &model("    t_end: 1\n    record: [spring.forse, \"z*\", nothing*at_all]\n"),
    );
    let (_, report) = ferrovia::validate(&path, &[])
        .map_err(|r| r.render())
        .expect("a warning, not an error");
    let warnings: Vec<_> = report.warnings().collect();
    let paths: Vec<&str> = warnings.iter().map(|d| d.path.as_str()).collect();
    assert_eq!(
        paths,
        ["scenarios.run.record[0]", "scenarios.run.record[2]"],
        "{}",
        report.render()
    );
    assert!(
        warnings[0]
            .hint
            .as_deref()
            .is_some_and(|h| h.contains("`spring.force`")),
        "{}",
        report.render()
    );
    assert!(
        warnings.iter().all(|d| d.loc.is_some()),
        "{}",
        report.render()
    );
}

/// The shipped scenarios are all valid and record what they name.
#[test]
fn issue_20_shipped_scenarios_validate_without_warnings_of_their_own() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    for name in ["two-axle-wagon.yaml", "freight-train.yaml"] {
        let (_, report) = ferrovia::validate(&root.join("models").join(name), &[])
            .map_err(|r| r.render())
            .expect("valid");
        assert!(
            report.warnings().all(|d| !d.path.starts_with("scenarios.")),
            "{}",
            report.render()
        );
    }
}
