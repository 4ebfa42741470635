//! Optional parts and per-scenario values: `enabled:` on bodies and elements
//! (in templates too), `taper:` on profile functions and a scenario's
//! `parameters:`.

use ferrovia_model::{FunctionKind, Model, Report, compile, compile_scenario, load_str};

fn compiled(text: &str, overrides: &[(&str, f64)]) -> Result<Model, Report> {
    let overrides: Vec<(String, f64)> =
        overrides.iter().map(|(k, v)| (k.to_string(), *v)).collect();
    let loaded = load_str("optional.yaml", text)?;
    compile(&loaded, &overrides).map(|(m, _)| m)
}

fn ok(text: &str, overrides: &[(&str, f64)]) -> Model {
    compiled(text, overrides).unwrap_or_else(|r| panic!("{}", r.render()))
}

/// Three bodies on declared coordinates a, b, c, d: `opt` uses b and c, `main`
/// uses a and c (c is shared), `last` uses d; `opt` and its spring are
/// switched by `with_opt`.
const PARTS: &str = r#"version: 1
name: parts
parameters: { with_opt: 1, k: 1.0e5 }
coordinates: [a, b, c, d]
bodies:
  - { name: main, mass: 1000, joint: { kind: map, x: a, z: c } }
  - name: opt
    enabled: with_opt
    mass: 100
    joint: { kind: map, y: b, z: 0.5*c }
  - { name: last, mass: 1000, joint: { kind: prismatic, axis: [0, 0, 1], coordinate: d } }
  - name: pad
    enabled: with_opt
    mass: 60
    joint: { kind: prismatic, axis: [0, 1, 0], coordinate: pad.y }
elements:
  - { name: s_main, kind: spring_damper, first: main, second: ground, stiffness: [k, 0, k] }
  - { name: s_opt, enabled: with_opt, kind: spring_damper, first: opt, second: ground, stiffness: [0, k, 0] }
  - { name: s_pad, enabled: "with_opt*2", kind: spring_damper, first: pad, second: opt, stiffness: [0, k, 0] }
  - { name: s_last, kind: spring_damper, first: last, second: ground, stiffness: [0, 0, k] }
"#;

#[test]
fn disabled_bodies_take_their_own_coordinates_and_elements_with_them() {
    let on = ok(PARTS, &[]);
    assert_eq!(on.coordinates, ["a", "b", "c", "d", "pad.y"]);
    assert_eq!(on.bodies.len(), 4);
    assert_eq!(on.elements.len(), 4);

    let off = ok(PARTS, &[("with_opt", 0.0)]);
    // b only moves `opt`: dropped; c is shared with `main`: kept; the order
    // of the rest is unchanged, and the pad's created coordinate is gone.
    assert_eq!(off.coordinates, ["a", "c", "d"]);
    let bodies: Vec<&str> = off.bodies.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(bodies, ["main", "last"]);
    let elements: Vec<&str> = off.elements.iter().map(|e| e.name.as_str()).collect();
    assert_eq!(elements, ["s_main", "s_last"]);
    // Any nonzero value keeps a part.
    assert_eq!(ok(PARTS, &[("with_opt", -0.5)]).elements.len(), 4);
}

#[test]
fn an_enabled_element_on_a_disabled_body_is_a_located_error() {
    let text = PARTS.replace(
        "{ name: s_opt, enabled: with_opt, kind",
        "{ name: s_opt, kind",
    );
    let Err(report) = compiled(&text, &[("with_opt", 0.0)]) else {
        panic!("accepted an element on a disabled body");
    };
    let d = report
        .diagnostics
        .iter()
        .find(|d| d.message == "body `opt` is disabled")
        .unwrap_or_else(|| panic!("{}", report.render()));
    assert_eq!(d.path, "elements[1].first");
    assert_eq!(d.loc.map(|l| l.line), Some(18));
    assert!(
        d.hint
            .as_deref()
            .is_some_and(|h| h.contains("`bodies[1].enabled` (line 8)"))
    );
}

#[test]
fn enabled_works_per_template_instance() {
    let text = r#"version: 1
name: train
parameters: { n: 4, n_on: 2 }
templates:
  wagon:
    coordinates: [z]
    bodies:
      - { name: S, enabled: "max(0, n_on + 1 - i)", mass: 1000, joint: { kind: map, z: z } }
    elements:
      - { name: spring, enabled: "max(0, n_on + 1 - i)", kind: spring_damper, first: S, second: ground, stiffness: [0, 0, 1.0e5] }
instances:
  - { name: "w{i}", template: wagon, count: n }
"#;
    let m = ok(text, &[]);
    assert_eq!(m.coordinates, ["w1.z", "w2.z"]);
    let elements: Vec<&str> = m.elements.iter().map(|e| e.name.as_str()).collect();
    assert_eq!(elements, ["w1.spring", "w2.spring"]);
    assert_eq!(ok(text, &[("n_on", 4.0)]).coordinates.len(), 4);
}

#[test]
fn taper_wraps_every_profile_kind() {
    let text = r#"version: 1
name: tapered
parameters: { L: 20 }
coordinates: [z]
functions:
  h: { kind: harmonic, amplitude: 0.001, wavelength: 8, taper: L }
  e: { kind: expression, expr: "0.001*s", taper: "L/2" }
  u:
    kind: unevenness
    spectrum: { family: german, level: low }
    seed: 1
    from: 0
    to: 100
    taper: L
  plain: { kind: harmonic, amplitude: 0.001, wavelength: 8 }
bodies:
  - { name: b, mass: 1000, joint: { kind: map, z: z + h(t) + e(t) + u(t) + plain(t) } }
elements:
  - { name: s, kind: spring_damper, first: b, second: ground, stiffness: [0, 0, 1.0e5] }
"#;
    let m = ok(text, &[]);
    let f = |name: &str| {
        &m.functions
            .iter()
            .find(|f| f.name == name)
            .expect("function")
            .kind
    };
    for (name, length, inner) in [
        ("h", 20.0, "harmonic"),
        ("e", 10.0, "expression"),
        ("u", 20.0, "unevenness"),
    ] {
        match f(name) {
            FunctionKind::Tapered { length: l, profile } => {
                assert_eq!(*l, length);
                assert_eq!(profile.kind_name(), inner);
            }
            other => panic!("{name}: {other:?}"),
        }
    }
    assert!(matches!(f("plain"), FunctionKind::Harmonic { .. }));
}

const SCENARIO: &str = r#"version: 1
name: scenario-parameters
parameters: { m: 1000, k: 1.0e5, F: 2000, preload: "F + m*9.81" }
coordinates: [z]
bodies:
  - { name: b, mass: m, joint: { kind: map, z: z } }
elements:
  - { name: s, kind: spring_damper, first: b, second: ground, stiffness: [0, 0, k], preload: [0, 0, preload] }
scenarios:
  plain: { t_end: 1, default: true }
  released: { t_end: 1, parameters: { F: 0, k: "2*F + 3.0e5" } }
"#;

#[test]
fn scenario_parameters_override_the_model_and_derived_ones_follow() {
    let loaded = load_str("scenario.yaml", SCENARIO).expect("loads");
    let run = |name: &str, set: &[(String, f64)]| {
        let (m, _, _) =
            compile_scenario(&loaded, set, Some(name)).unwrap_or_else(|r| panic!("{}", r.render()));
        m.parameters
    };
    let plain = run("plain", &[]);
    assert_eq!((plain["F"], plain["k"]), (2000.0, 1.0e5));
    assert_eq!(plain["preload"], 2000.0 + 1000.0 * 9.81);
    let released = run("released", &[]);
    // F = 0 replaces 2000; k is an expression of the replaced F; the derived
    // preload is evaluated again.
    assert_eq!((released["F"], released["k"]), (0.0, 3.0e5));
    assert_eq!(released["preload"], 1000.0 * 9.81);
    // `--set` wins over the scenario.
    let set = run("released", &[("F".to_string(), 500.0)]);
    assert_eq!(
        (set["F"], set["k"], set["preload"]),
        (500.0, 3.01e5, 500.0 + 9810.0)
    );
    // Plain compilation ignores scenarios' values.
    assert_eq!(ok(SCENARIO, &[]).parameters["F"], 2000.0);
}

#[test]
fn a_bad_scenario_parameter_expression_is_located_in_the_scenario() {
    let text = SCENARIO.replace("k: \"2*F + 3.0e5\"", "k: \"2*G\"");
    let loaded = load_str("scenario.yaml", &text).expect("loads");
    let Err(report) = compile_scenario(&loaded, &[], Some("released")) else {
        panic!("accepted an unknown name");
    };
    let d = &report.diagnostics[0];
    assert_eq!(d.path, "scenarios.released.parameters.k");
    assert_eq!(d.loc.map(|l| (l.line, l.column)), Some((11, 51))) // at `G`
    ;
    assert!(d.message.contains("`G`"), "{}", d.message);
}

/// The unit check of masses: a lumped part without rotational inertia (a
/// 5 kg brake pad) is plausible, its tonnes mistake (0.005) is not, and a
/// 5 kg body with inertia still reads as tonnes written as kg.
#[test]
fn light_point_masses_are_plausible_parts() {
    let warnings = |mass: &str, inertia: &str| {
        let text = format!(
            "version: 1\nname: w\ncoordinates: [z, y]\nbodies:\n  - {{ name: c, mass: 20000, inertia: {{ ixx: 3.0e4, iyy: 3.0e5, izz: 3.0e5 }}, joint: {{ kind: map, z: z }} }}\n  - {{ name: pad, mass: {mass},{inertia} joint: {{ kind: map, y: y }} }}\nelements:\n  - {{ name: s, kind: spring_damper, first: c, second: ground, stiffness: [0, 0, 1.0e5] }}\n  - {{ name: p, kind: spring_damper, first: pad, second: c, stiffness: [0, 1.0e4, 0] }}\n"
        );
        let loaded = load_str("mass.yaml", &text).expect("loads");
        let (_, report) = compile(&loaded, &[]).unwrap_or_else(|r| panic!("{}", r.render()));
        report
            .warnings()
            .map(|d| d.message.clone())
            .collect::<Vec<_>>()
    };
    assert!(warnings("5", "").is_empty());
    assert!(warnings("40", "").is_empty());
    let tonnes = warnings("0.005", "");
    assert_eq!(tonnes.len(), 1);
    assert!(tonnes[0].contains("below 1 kg"), "{tonnes:?}");
    let body = warnings("5", " inertia: { ixx: 0.1, iyy: 0.1, izz: 0.1 },");
    assert!(
        body.len() == 1 && body[0].contains("below 50 kg"),
        "{body:?}"
    );
}
