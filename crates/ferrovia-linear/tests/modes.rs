//! Modes, receptance and critical values against closed forms: a
//! fixed-fixed chain of equal masses and springs (omega_j = 2 sqrt(k/m)
//! sin(j pi / (2 (N + 1)))), a damped oscillator (zeta = c / (2 sqrt(k m)),
//! omega_d = omega_n sqrt(1 - zeta^2), H = 1/(k - omega^2 m + i omega c)),
//! the body on four corner springs (bounce, roll, pitch, yaw, x, y
//! uncoupled when the springs sit at the height of the centre of gravity),
//! a free coordinate (a rigid mode), and an inverted pendulum held by a
//! spring (divergence at m g = k L).

mod support;

use std::f64::consts::PI;

use ferrovia_eom::System;
use ferrovia_linear::{CriticalOptions, ModeKind, critical_value, modes, receptance};

fn system(text: &str, set: &[(String, f64)]) -> System {
    let loaded =
        ferrovia_model::load_str("test.yaml", text).unwrap_or_else(|r| panic!("{}", r.render()));
    let (model, _) =
        ferrovia_model::compile(&loaded, set).unwrap_or_else(|r| panic!("{}", r.render()));
    System::new(&model).expect("system")
}

fn linearize(sys: &System) -> ferrovia_eom::Linearization {
    let n = sys.n();
    let mut lw = sys.linear_workspace().expect("linear workspace");
    sys.linearize(&mut lw, 0.0, &vec![0.0; n], &vec![0.0; n])
        .expect("linearize")
        .clone()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

#[test]
fn a_fixed_fixed_chain_has_its_exact_frequencies() {
    let (m, k, n) = (5.0f64, 2.0e4f64, 4usize);
    let text = support::chain_model(m, k, n);
    let sys = system(&text, &[]);
    let ms = modes(&sys, &linearize(&sys)).expect("modes");
    assert_eq!(ms.len(), n);
    for (j, mode) in ms.iter().enumerate() {
        let omega = 2.0 * (k / m).sqrt() * ((j + 1) as f64 * PI / (2.0 * (n + 1) as f64)).sin();
        assert_eq!(mode.kind, ModeKind::Oscillatory);
        assert!(
            rel(mode.frequency_hz, omega / (2.0 * PI)) < 1e-12,
            "mode {j}: {} Hz, closed form {} Hz",
            mode.frequency_hz,
            omega / (2.0 * PI)
        );
        assert!(mode.damping_ratio.abs() < 1e-12);
        // Shape sin(i j pi / (N + 1)) up to scale: compare ratios.
        let shape: Vec<f64> = (1..=n)
            .map(|i| (i as f64 * (j + 1) as f64 * PI / (n + 1) as f64).sin())
            .collect();
        let big = shape
            .iter()
            .copied()
            .fold(0.0f64, |a, b| if b.abs() > a.abs() { b } else { a });
        for (i, s) in mode.shape.iter().enumerate() {
            assert!(
                (s[0] - shape[i] / big).abs() < 1e-9,
                "mode {j} coordinate {i}: {s:?}"
            );
            assert!(s[1].abs() < 1e-9);
        }
        let total: f64 = mode.coordinate_participation.iter().sum();
        assert!((total - 1.0).abs() < 1e-12);
    }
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
fn a_damped_oscillator_has_its_damping_ratio_and_receptance() {
    let (m, k, c) = (3.0f64, 1.2e4f64, 30.0f64);
    let sys = system(OSCILLATOR, &[]);
    let lin = linearize(&sys);
    let ms = modes(&sys, &lin).expect("modes");
    assert_eq!(ms.len(), 1);
    let zeta = c / (2.0 * (k * m).sqrt());
    let wd = (k / m).sqrt() * (1.0 - zeta * zeta).sqrt();
    assert!(
        rel(ms[0].damping_ratio, zeta) < 1e-12,
        "{}",
        ms[0].damping_ratio
    );
    assert!(rel(ms[0].frequency_hz, wd / (2.0 * PI)) < 1e-12);
    assert_eq!(ms[0].participation, vec![("mass".to_string(), 1.0)]);
    let f = [0.5, 10.0, wd / (2.0 * PI), 80.0];
    let h = receptance(&lin, 0, 0, &f).expect("frf");
    for p in &h {
        let w = 2.0 * PI * p.f_hz;
        let (dr, di) = (k - w * w * m, w * c);
        let d = dr * dr + di * di;
        let (re, im) = (dr / d, -di / d);
        assert!(
            (p.re - re).abs() < 1e-12 * re.hypot(im),
            "{p:?} vs {re} {im}"
        );
        assert!(
            (p.im - im).abs() < 1e-12 * re.hypot(im),
            "{p:?} vs {re} {im}"
        );
    }
}

#[test]
fn a_free_coordinate_is_a_rigid_mode() {
    let sys = system(
        r#"
version: 1
name: free x
coordinates: [x, z]
bodies:
  - { name: mass, mass: 2.0, joint: { kind: map, x: x, z: z } }
elements:
  - { name: spring, kind: spring_damper, first: mass, second: ground, stiffness: [0, 0, 800], preload: [0, 0, 2*9.81] }
"#,
        &[],
    );
    let ms = modes(&sys, &linearize(&sys)).expect("modes");
    assert_eq!(ms[0].kind, ModeKind::Rigid);
    assert_eq!(ms[0].coordinate_participation, vec![1.0, 0.0]);
    let osc = ms
        .iter()
        .find(|m| m.kind == ModeKind::Oscillatory)
        .expect("bounce");
    assert!(rel(osc.frequency_hz, (400.0f64).sqrt() / (2.0 * PI)) < 1e-12);
}

#[test]
fn a_body_on_four_corner_springs_has_the_closed_form_frequencies() {
    let (m, ixx, iyy, izz, a, b) = (1.8e4, 2.1e4, 2.6e5, 2.5e5, 4.5, 1.0);
    let (kx, ky, kz) = (2.0e5, 3.0e5, 6.0e5);
    let mut text = format!(
        "version: 1\nname: body on springs\nparameters: {{ m: {m}, a: {a}, b: {b} }}\nbodies:\n  - {{ name: BODY, mass: m, inertia: {{ ixx: {ixx}, iyy: {iyy}, izz: {izz} }}, cg: [0, 0, 1.5], joint: {{ kind: spatial }} }}\nelements:\n"
    );
    for (i, (sx, sy)) in [("", ""), ("", "-"), ("-", ""), ("-", "-")]
        .iter()
        .enumerate()
    {
        text += &format!(
            "  - {{ name: corner{i}, kind: spring_damper, first: {{ body: BODY, at: [\"{sx}a\", \"{sy}b\", 0] }}, second: ground, stiffness: [{kx}, {ky}, {kz}], preload: [0, 0, m*9.81/4] }}\n"
        );
    }
    let sys = system(&text, &[]);
    let ms = modes(&sys, &linearize(&sys)).expect("modes");
    let mut want: Vec<f64> = [
        4.0 * kx / m,
        4.0 * ky / m,
        4.0 * kz / m,
        4.0 * kz * b * b / ixx,
        4.0 * kz * a * a / iyy,
        4.0 * (kx * b * b + ky * a * a) / izz,
    ]
    .iter()
    .map(|w2: &f64| w2.sqrt() / (2.0 * PI))
    .collect();
    want.sort_by(f64::total_cmp);
    let got: Vec<f64> = ms.iter().map(|m| m.frequency_hz).collect();
    assert_eq!(got.len(), 6);
    for (g, w) in got.iter().zip(&want) {
        assert!(rel(*g, *w) < 1e-10, "{got:?} vs {want:?}");
    }
    // Each mode moves one coordinate: its kinetic energy is all there.
    for mode in &ms {
        let top = mode
            .coordinate_participation
            .iter()
            .copied()
            .fold(0.0, f64::max);
        assert!(
            (top - 1.0).abs() < 1e-9,
            "{:?}",
            mode.coordinate_participation
        );
        assert_eq!(mode.dominant_bodies(0.9), vec!["BODY"]);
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
fn an_inverted_pendulum_diverges_at_its_critical_mass() {
    // K = k L^2 - m g L: unstable for m > k L / g.
    let (l, k, g) = (0.8, 50.0, 9.81);
    let critical = k * l / g;
    let opts = CriticalOptions {
        from: 0.5,
        to: 8.0,
        steps: 6,
        rel_tol: 1e-3,
    };
    let r = critical_value("m", opts, |value| {
        let sys = system(PENDULUM, &[("m".to_string(), value)]);
        modes(&sys, &linearize(&sys))
    })
    .expect("critical value");
    let v = r.critical.expect("unstable in range");
    assert!(rel(v, critical) < 1e-3, "{v} vs {critical}");
    assert!(!r.unstable_at_start);
    assert_eq!(r.locus.len(), 6);
    let mode = r.mode.expect("the mode");
    assert!(mode.eigenvalue[0] > 0.0);
    // A stable range has no critical value; a reversed range is refused.
    let stable = CriticalOptions {
        from: 0.5,
        to: 3.0,
        ..opts
    };
    let r = critical_value("m", stable, |value| {
        let sys = system(PENDULUM, &[("m".to_string(), value)]);
        modes(&sys, &linearize(&sys))
    })
    .expect("stable range");
    assert_eq!(r.critical, None);
    let bad = CriticalOptions {
        from: 3.0,
        to: 1.0,
        ..opts
    };
    assert!(critical_value("m", bad, |_| Ok(Vec::new())).is_err());
}

#[test]
fn plots_are_written_as_png() {
    let sys = system(OSCILLATOR, &[]);
    let lin = linearize(&sys);
    let ms = modes(&sys, &lin).expect("modes");
    let dir = std::env::temp_dir().join(format!("ferrovia-linear-plots-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let h = receptance(
        &lin,
        0,
        0,
        &ferrovia_linear::frf::frequencies(1.0, 100.0, 50),
    )
    .expect("frf");
    ferrovia_linear::plot::mode_shapes(&dir.join("shapes.png"), sys.coordinates(), &ms, 12)
        .expect("shapes");
    ferrovia_linear::plot::frequency_damping(&dir.join("fd.png"), &ms).expect("fd");
    ferrovia_linear::plot::frf(&dir.join("frf.png"), "z / z", &h).expect("frf plot");
    for f in ["shapes.png", "fd.png", "frf.png"] {
        let bytes = std::fs::read(dir.join(f)).expect("written");
        assert_eq!(&bytes[1..4], b"PNG", "{f}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
