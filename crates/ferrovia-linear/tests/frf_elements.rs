//! Transfer functions between elements: a unit force along an element's
//! axis (on its first point, the opposite on its second) as the input, an
//! element quantity as the output, on a two-mass chain whose transfer
//! function is known in closed form:
//!
//! ```text
//! m1 z1'' = -k1 z1 + k2 (z2 - z1) + c2 (z2' - z1') - F
//! m2 z2'' =        - k2 (z2 - z1) - c2 (z2' - z1') + F
//! ```
//!
//! with F the unit harmonic force of the input `coupling` (the element
//! between m2, its first body, and m1) and the output its force on m2,
//! -d (z2 - z1), d = k2 + i w c2. With a = k1 + d - w^2 m1, e = d - w^2 m2
//! and det = a e - d^2: z2 - z1 = (k1 - w^2 (m1 + m2)) / det, so
//! H = -d (k1 - w^2 (m1 + m2)) / det (-1 at w = 0: the spring carries the
//! pair of forces statically). The model adds `both_ways`, a 1 N/m spring
//! from m2 to the ground in x and z (for the axis errors), so e gains 1 N/m
//! and the closed form below solves the 2 x 2 system with it.

use ferrovia_eom::System;
use ferrovia_linear::{element_input, element_output, receptance, transfer};

const M1: f64 = 3.0;
const M2: f64 = 1.5;
const K1: f64 = 4000.0;
const K2: f64 = 1500.0;
const C2: f64 = 6.0;

fn chain() -> System {
    let text = format!(
        "version: 1
name: two-masses
coordinates: [z1, z2]
bodies:
  - {{ name: m1, mass: {M1}, joint: {{ kind: map, z: z1 }} }}
  - {{ name: m2, mass: {M2}, joint: {{ kind: map, z: z2 }} }}
elements:
  - {{ name: ground_spring, kind: spring_damper, first: m1, second: ground, stiffness: [0, 0, {K1}] }}
  - {{ name: coupling, kind: spring_damper, first: m2, second: m1, stiffness: [0, 0, {K2}], damping: [0, 0, {C2}] }}
  - {{ name: both_ways, kind: spring_damper, first: m2, second: ground, stiffness: [1, 0, 1] }}
"
    );
    let loaded = ferrovia_model::load_str("two-masses.yaml", &text)
        .unwrap_or_else(|r| panic!("{}", r.render()));
    let (model, _) =
        ferrovia_model::compile(&loaded, &[]).unwrap_or_else(|r| panic!("{}", r.render()));
    System::new(&model).expect("system")
}

/// The closed form above, (re, im).
fn closed_form(f: f64) -> (f64, f64) {
    use std::f64::consts::PI;
    let w = 2.0 * PI * f;
    let mul = |a: (f64, f64), b: (f64, f64)| (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0);
    let div = |a: (f64, f64), b: (f64, f64)| {
        let n = b.0 * b.0 + b.1 * b.1;
        ((a.0 * b.0 + a.1 * b.1) / n, (a.1 * b.0 - a.0 * b.1) / n)
    };
    // The extra both_ways spring (1 N/m on m2, vertical part) is included.
    let d = (K2, w * C2);
    let a = (K1 + K2 - w * w * M1, w * C2);
    let e = (K2 + 1.0 - w * w * M2, w * C2);
    let ae = mul(a, e);
    let dd = mul(d, d);
    let det = (ae.0 - dd.0, ae.1 - dd.1);
    // z2 - z1 = (a - d + ... ) / det for b = (-1, 1): x1 = (d - e)/det,
    // x2 = (a - d)/det.
    let x1 = div((d.0 - e.0, d.1 - e.1), det);
    let x2 = div((a.0 - d.0, a.1 - d.1), det);
    let rel = (x2.0 - x1.0, x2.1 - x1.1);
    let h = mul(d, rel);
    (-h.0, -h.1)
}

#[test]
fn the_force_of_an_element_per_unit_force_along_it_is_the_closed_form() {
    let sys = chain();
    let mut lw = sys.linear_workspace().expect("workspace");
    let lin = sys
        .linearize(&mut lw, 0.0, &[0.0, 0.0], &[0.0, 0.0])
        .expect("lin")
        .clone();
    let b = element_input(&sys, &lin, "coupling", None).expect("input");
    assert_eq!(b, vec![-1.0, 1.0]);
    let out = element_output(&sys, &lin, "coupling", "force").expect("output");
    // -d (z2 - z1): g_q = (k2, -k2), g_q' = (c2, -c2).
    assert_eq!(out.q, vec![K2, -K2]);
    assert_eq!(out.qd, vec![C2, -C2]);
    assert_eq!(out.qdd, vec![0.0, 0.0]);
    let f: Vec<f64> = (0..60).map(|k| 0.05 * 1.15f64.powi(k)).collect();
    let h = transfer(&lin, &b, &out, &f).expect("transfer");
    let scale = h.iter().map(|p| p.magnitude()).fold(0.0, f64::max);
    for p in &h {
        let (re, im) = closed_form(p.f_hz);
        assert!(
            (p.re - re).hypot(p.im - im) <= 1e-9 * re.hypot(im).max(1e-6 * scale),
            "{} Hz: ({}, {}) vs ({re}, {im})",
            p.f_hz,
            p.re,
            p.im
        );
    }
    assert!((h[0].re + 1.0).abs() < 1e-3, "static limit {}", h[0].re);

    // The same input to a coordinate output: the receptances' difference
    // H_z2 <- coupling = H_22 - H_21.
    let coord = transfer(&lin, &b, &ferrovia_linear::OutputRow::coordinate(2, 1), &f).expect("tf");
    let (r22, r21) = (
        receptance(&lin, 1, 1, &f).expect("r22"),
        receptance(&lin, 0, 1, &f).expect("r21"),
    );
    for ((c, a), b) in coord.iter().zip(&r22).zip(&r21) {
        let (re, im) = (a.re - b.re, a.im - b.im);
        assert!((c.re - re).hypot(c.im - im) <= 1e-12 * re.hypot(im));
    }
}

#[test]
fn element_names_quantities_and_axes_are_checked() {
    let sys = chain();
    let mut lw = sys.linear_workspace().expect("workspace");
    let lin = sys
        .linearize(&mut lw, 0.0, &[0.0, 0.0], &[0.0, 0.0])
        .expect("lin")
        .clone();
    let err = |r: Result<Vec<f64>, ferrovia_linear::LinearError>| r.unwrap_err().to_string();
    let e = err(element_input(&sys, &lin, "coupler", None));
    assert!(
        e.contains("no element `coupler`") && e.contains("coupling"),
        "{e}"
    );
    let e = err(element_input(&sys, &lin, "both_ways", None));
    assert!(
        e.contains("several axes") && e.contains("both_ways.x"),
        "{e}"
    );
    // With the axis named, x loads nothing here (the masses move in z only).
    assert_eq!(
        element_input(&sys, &lin, "both_ways", Some(2)).expect("z"),
        vec![0.0, 1.0]
    );
    assert_eq!(
        element_input(&sys, &lin, "both_ways", Some(0)).expect("x"),
        vec![0.0, 0.0]
    );
    let e = element_output(&sys, &lin, "coupling", "fz")
        .unwrap_err()
        .to_string();
    assert!(e.contains("no quantity `fz`") && e.contains("force"), "{e}");
    let e = element_output(&sys, &lin, "nothing", "force")
        .unwrap_err()
        .to_string();
    assert!(e.contains("no element `nothing`"), "{e}");
    // A three-axis spring reports fx, fy, fz.
    let out = element_output(&sys, &lin, "both_ways", "fz").expect("fz");
    assert_eq!(out.q, vec![0.0, -1.0]);
}
