//! Issue 14, point 5: one run reports every independent mistake of a file.
//! A parameter that fails is reported once and poisoned; the checks after
//! it go on, and only what follows from the poisoned parameter is silent.

use ferrovia_model::{Report, compile, load_str};

/// Errors of `text` as (document path, line) pairs, in report order.
fn errors(text: &str) -> (Vec<(String, u32)>, Report) {
    let loaded = load_str("m.yaml", text)
        .map_err(|r| r.render())
        .expect("loads");
    let report = match compile(&loaded, &[]) {
        Err(r) => r,
        Ok(_) => panic!("accepted"),
    };
    let e = report
        .errors()
        .map(|d| (d.path.clone(), d.loc.map_or(0, |l| l.line)))
        .collect();
    (e, report)
}

/// Three independent mistakes: a parameter with an unknown name (used by the
/// car's mass and the spring's preload: both consequences stay silent), an
/// element on an unknown body, and an inertia that is not positive definite.
const THREE_MISTAKES: &str = r#"version: 1
name: three mistakes
parameters:
  m_car: 2.0e4 * scale
  k_s: 1.0e6
coordinates: [z, zk]
bodies:
  - name: car
    mass: m_car
    inertia: { ixx: 3.0e4, iyy: 3.0e5, izz: 3.0e5 }
    joint: { kind: map, z: z }
  - name: axle
    mass: 1200
    inertia: { ixx: 100, iyy: 100, izz: 100, ixy: 500 }
    joint: { kind: map, z: zk, ry: zk }
elements:
  - name: primary
    kind: spring_damper
    first: car
    second: axel
    stiffness: [0, 0, k_s]
    preload: [0, 0, m_car*9.81]
  - name: track
    kind: spring_damper
    first: axle
    second: ground
    stiffness: [0, 0, k_s]
"#;

#[test]
fn issue_14_three_independent_mistakes_are_all_reported() {
    let (errors, report) = errors(THREE_MISTAKES);
    assert_eq!(
        errors,
        [
            ("parameters.m_car".to_string(), 4),
            ("bodies[1].inertia".to_string(), 14),
            ("elements[0].second".to_string(), 20),
        ],
        "{}",
        report.render()
    );
    let rendered = report.render();
    assert!(rendered.contains("unknown name `scale` in parameter `m_car`"));
    assert!(rendered.contains("unknown body `axel`"));
    assert!(rendered.contains("did you mean `axle`?"));
    assert!(rendered.contains("not positive definite"));
}

/// A parameter that depends on a failed one is poisoned too, silently; a
/// parameter that does not is evaluated and its own mistake reported.
#[test]
fn issue_14_poison_spreads_through_parameters_only_where_used() {
    let text = r#"version: 1
name: chain
parameters:
  a: 1/
  b: 2*a
  c: b + 1
  d: 0/0
  e: 3
coordinates: [z]
bodies:
  - name: mass
    mass: c
    joint: { kind: map, z: z }
  - name: other
    mass: -e
    joint: { kind: map, z: z }
elements:
  - { name: spring, kind: spring_damper, first: mass, second: ground, stiffness: [0, 0, d] }
"#;
    let (errors, report) = errors(text);
    let paths: Vec<&str> = errors.iter().map(|(p, _)| p.as_str()).collect();
    assert_eq!(
        paths,
        ["parameters.a", "parameters.d", "bodies[1].mass"],
        "{}",
        report.render()
    );
}

/// Members of a cycle are reported once (as before), and a parameter outside
/// the cycle that uses none of them still evaluates: a later mistake that
/// uses it is found.
#[test]
fn issue_14_cycle_does_not_stop_the_rest() {
    let text = r#"version: 1
name: cycle
parameters:
  l1: l2 - 1
  l2: l1 + 1
  m: -10
coordinates: [z]
bodies:
  - name: mass
    mass: m
    joint: { kind: map, z: z + l1 }
elements:
  - { name: spring, kind: spring_damper, first: mass, second: grund, stiffness: [0, 0, 1000] }
"#;
    let (errors, report) = errors(text);
    let paths: Vec<&str> = errors.iter().map(|(p, _)| p.as_str()).collect();
    assert_eq!(
        paths,
        ["parameters.l1", "bodies[0].mass", "elements[0].second"],
        "{}",
        report.render()
    );
    assert_eq!(report.render().matches("depend on each other").count(), 1);
}

/// A body map over `n` coordinates, summed in groups (expressions nest at
/// most 256 levels).
fn long_map(n: usize) -> String {
    let names: Vec<String> = (0..n).map(|i| format!("q{i}")).collect();
    let groups: Vec<String> = names
        .chunks(16)
        .map(|g| format!("({})", g.join(" + ")))
        .collect();
    format!(
        "version: 1\nname: long\ncoordinates: [{}]\nbodies:\n  - name: beam\n    mass: 1000\n    joint: {{ kind: map, z: {} }}\n",
        names.join(", "),
        groups.join(" + ")
    )
}

/// `System::new` refuses a body map over more than 256 coordinates; the
/// compiler now refuses it first, located, and accepts the limit itself.
#[test]
fn issue_14_body_coordinate_limit_both_sides() {
    let limit = ferrovia_model::limits::MAX_BODY_COORDINATES;
    let loaded = load_str("m.yaml", &long_map(limit)).expect("loads");
    compile(&loaded, &[])
        .map_err(|r| r.render())
        .expect("the limit itself is accepted");
    let (errors, _) = errors(&long_map(limit + 1));
    assert_eq!(errors, [("bodies[0].joint".to_string(), 7)]);
}

/// A joint that fails does not stop the element checks: an element on
/// another, unknown body is still reported; the element on the failed body
/// raises nothing more, and no coordinate is blamed for moving no body.
#[test]
fn issue_14_failed_joint_does_not_stop_the_elements() {
    let text = r#"version: 1
name: joint
coordinates: [z, zk]
bodies:
  - name: car
    mass: 100
    joint: { kind: map, z: zz }
  - name: axle
    mass: 100
    joint: { kind: map, z: zk }
elements:
  - { name: a, kind: spring_damper, first: car, second: ground, stiffness: [0, 0, 1000] }
  - { name: b, kind: spring_damper, first: axle, second: grund, stiffness: [0, 0, 1000] }
"#;
    let (errors, report) = errors(text);
    let paths: Vec<&str> = errors.iter().map(|(p, _)| p.as_str()).collect();
    assert_eq!(
        paths,
        ["bodies[0].joint.z", "elements[1].second"],
        "{}",
        report.render()
    );
}
