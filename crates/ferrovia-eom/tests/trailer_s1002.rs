//! `models/trailer-car-s1002.yaml`: the trailer car on the Manchester
//! benchmark's S1002/UIC60 profiles through the whole chain (YAML, the
//! contact table, compile, build, evaluate), checked against what its
//! statics must reproduce: the spec's S0 carries the static wheel load P0
//! on every wheel, symmetric left and right, once the wheelsets spin at
//! the table's rolling radius.

use std::path::Path;

use ferrovia_eom::{System, Workspace};

/// P0 = g (m_c + 2 m_b + 4 m_w + 8 m_cal)/8 (N), the spec's static wheel load.
const P0: f64 = 9.81 * (43_862.5 + 2.0 * 2400.0 + 4.0 * 1850.0 + 8.0 * 40.0) / 8.0;

fn system(overrides: &[(&str, f64)]) -> System {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/trailer-car-s1002.yaml");
    let loaded = ferrovia_model::load_file(&path)
        .map_err(|r| r.render())
        .expect("model loads");
    let overrides: Vec<(String, f64)> =
        overrides.iter().map(|(k, v)| (k.to_string(), *v)).collect();
    let (model, _) = ferrovia_model::compile(&loaded, &overrides)
        .map_err(|r| r.render())
        .expect("model compiles");
    System::new(&model).expect("system")
}

fn index(sys: &System, name: &str) -> usize {
    sys.coordinates()
        .iter()
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("no coordinate {name}"))
}

fn out(sys: &System, ws: &Workspace, element: &str, quantity: &str) -> f64 {
    sys.force(ws, element, quantity)
        .unwrap_or_else(|| panic!("no output {element}.{quantity}"))
}

/// The spec's S0 (every coordinate 0, the pads at +-g0).
fn s0(sys: &System) -> Vec<f64> {
    let g0 = 5e-3;
    sys.coordinates()
        .iter()
        .map(|c| {
            if ferrovia_model::glob_match("pad_w*a.y", c) {
                g0
            } else if ferrovia_model::glob_match("pad_w*b.y", c) {
                -g0
            } else {
                0.0
            }
        })
        .collect()
}

/// The spin perturbation w_i.ry' at which the rails pull no longitudinal
/// creep force on wheelset i (T_x of both wheels summed to zero): the
/// table's centred contact rolls on r(0) != R0, so the nominal spin V/R0
/// of S0 creeps. A secant iteration on the evaluated forces.
fn settle_spin(sys: &System, ws: &mut Workspace, q: &[f64], qd: &mut [f64]) {
    for i in 1..=4 {
        let ry = index(sys, &format!("w{i}.ry"));
        let mut tx = |v: f64, qd: &mut [f64]| {
            qd[ry] = v;
            sys.evaluate(ws, 0.0, q, qd).expect("evaluate");
            out(sys, ws, &format!("contact_w{i}L"), "T_x")
                + out(sys, ws, &format!("contact_w{i}R"), "T_x")
        };
        let (mut a, mut b) = (0.0, 1e-2);
        let (mut fa, mut fb) = (tx(a, qd), tx(b, qd));
        for _ in 0..30 {
            if fb.abs() < 1e-9 * P0 || fb == fa {
                break;
            }
            let c = b - fb * (b - a) / (fb - fa);
            (a, fa) = (b, fb);
            b = c;
            fb = tx(b, qd);
        }
        assert!(fb.abs() < 1e-9 * P0, "w{i}: T_x sum {fb} at ry' = {b}");
        qd[ry] = b;
    }
}

#[test]
fn s0_on_the_profiles_carries_the_static_load_symmetrically() {
    let sys = system(&[]);
    let q = s0(&sys);
    let mut qd = vec![0.0; sys.n()];
    let mut ws = sys.workspace();
    settle_spin(&sys, &mut ws, &q, &mut qd);
    // The spin offset is that of the centred rolling radius: V/R0 (R0 -
    // r)/R0 with r a fraction of a mm below R0 = 0.46 m (S1002 at the
    // profile origin is 460 mm; the centred contact is 3.3 mm outside it).
    let spin = qd[index(&sys, "w1.ry")];
    let dr = -spin * 0.46 * 0.46 / (300.0 / 3.6);
    assert!(dr < 0.0 && dr > -0.5e-3, "r(0) - R0 = {dr}");
    sys.accelerations(&mut ws, 0.0, &q, &qd)
        .expect("accelerations");
    for i in 1..=4 {
        let (l, r) = (format!("contact_w{i}L"), format!("contact_w{i}R"));
        for e in [&l, &r] {
            let big_q = out(&sys, &ws, e, "Q");
            assert!((big_q - P0).abs() < 1e-6 * P0, "{e}: Q {big_q} vs P0 {P0}");
            // N along the normal of the tread: cos(gamma) within 0.995..1.
            let cos = big_q / out(&sys, &ws, e, "N");
            assert!(cos > 0.995 && cos < 1.0, "{e}: cos gamma0 = {cos}");
        }
        // Mirror images: equal loads, opposite lateral forces (the spin
        // creep's T_y and the normal's tilt), opposite spin moments.
        for k in ["N", "Q", "T_x"] {
            let (a, b) = (out(&sys, &ws, &l, k), out(&sys, &ws, &r, k));
            assert!((a - b).abs() < 1e-9 * P0, "w{i} {k}: {a} vs {b}");
        }
        for k in ["Y", "T_y", "M_z"] {
            let (a, b) = (out(&sys, &ws, &l, k), out(&sys, &ws, &r, k));
            assert!((a + b).abs() < 1e-9 * P0, "w{i} {k}: {a} vs {b}");
            assert!(a != 0.0, "w{i} {k}: the spin creep acts");
        }
    }
    // The spec's equilibrium: at rest on the profiles nothing accelerates
    // (derived preloads, the loads carried, lateral forces cancelled).
    for (c, a) in sys.coordinates().iter().zip(ws.qdd.iter()) {
        assert!(a.abs() < 1e-6, "{c}'' = {a}");
    }
    // A table is numeric: the model is interpreted, not traced.
    assert!(sys.trace().is_err());
}

