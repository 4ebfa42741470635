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

/// The benchmark wheelset solved directly by the contact crate (not through
/// the model's table): the model's placement, its defaults.
fn benchmark() -> ferrovia_contact::Wheelset {
    use ferrovia_contact::{Kind, Placement, Profile, SearchOptions, Wheelset};
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../ferrovia-contact/data");
    let wheel = Profile::load(&data.join("MBench_S1002_v3.prw"), Kind::Wheel).expect("S1002");
    let rail = Profile::load(&data.join("MBench_UIC60_v3.prr"), Kind::Rail).expect("UIC60");
    Wheelset::new(wheel, rail, Placement::default(), SearchOptions::default()).expect("placement")
}

/// The lateral force of a laterally displaced wheelset on the profiles
/// (issue 16's critical check of the dynamic geometry): wheelset w1 of the
/// car, without friction (only the normal forces act), at y = 2, 5, 8 mm
/// in the rigid pose (heave and roll of the rigid contact, so every
/// touching point is compressed by delta0). The gravitational stiffness is
/// the lateral part of the normal forces, -sum side N_k sin(theta_k): the
/// element's Y against theta_k computed independently of the table's
/// contact angle, from the rigid kinematics alone. The gap stays 0 along
/// the rigid motion y -> (z(y), roll(y)), so the normal n = (0, -side sin
/// theta, cos theta) is orthogonal to the motion of the wheel's material
/// point at the contact, p = centre + roll x (p - centre):
/// tan theta = side (z' + p_y roll')/(1 - p_z roll'), z' and roll' by
/// central differences of direct solves (p relative to the axle centre).
/// A wheel with a second loaded point (the tread beside the flange root at
/// 5 mm) takes that point's angle from the solver, and its two normal
/// forces from the element's N and Q.
#[test]
fn a_displaced_wheelset_pushes_back_with_its_gravitational_stiffness() {
    let sys = system(&[("mu_wr", 0.0)]);
    let ws_contact = benchmark();
    let z0 = ws_contact.solve(0.0, 0.0, None).expect("centred").z;
    let q0 = s0(&sys);
    let qd = vec![0.0; sys.n()];
    let mut ws = sys.workspace();
    let (iy, iz, irx) = (
        index(&sys, "w1.y"),
        index(&sys, "w1.z"),
        index(&sys, "w1.rx"),
    );
    let mut two_points = 0;
    for y in [2e-3, 5e-3, 8e-3] {
        let s = ws_contact.solve(y, 0.0, None).expect("contact");
        let h = 1e-6;
        let (sp, sm) = (
            ws_contact.solve(y + h, 0.0, None).expect("y + h"),
            ws_contact.solve(y - h, 0.0, None).expect("y - h"),
        );
        let dz = (sp.z - sm.z) / (2.0 * h);
        let droll = (sp.roll - sm.roll) / (2.0 * h);
        let mut q = q0.clone();
        (q[iy], q[iz], q[irx]) = (y, s.z - z0, s.roll);
        sys.evaluate(&mut ws, 0.0, &q, &qd).expect("evaluate");
        let mut total = [0.0; 2];
        for (w, (name, side)) in [("contact_w1L", 1.0), ("contact_w1R", -1.0)]
            .into_iter()
            .enumerate()
        {
            let wheel = &s.wheels[w];
            let p = wheel.primary();
            let (p_y, p_z) = (p.track[1] - y, p.track[2] - s.z);
            let theta = (side * (dz + p_y * droll) / (1.0 - p_z * droll)).atan();
            // The table's angle (the profile's slope) agrees with it.
            assert!(
                (theta - p.angle).abs() < 1e-4,
                "{name} at {y}: {theta} vs {}",
                p.angle
            );
            let (n, big_q, big_y) = (
                out(&sys, &ws, name, "N"),
                out(&sys, &ws, name, "Q"),
                out(&sys, &ws, name, "Y"),
            );
            assert!(n > 0.5 * P0, "{name} at {y}: N {n}");
            let expected = match wheel.points.get(1) {
                // One point: N along the normal, Q = N cos theta.
                _ if (big_q - n * theta.cos()).abs() < 1e-6 * n => -side * n * theta.sin(),
                // Two points: N_1 + N_2 = N, N_1 cos th_1 + N_2 cos th_2 = Q.
                Some(p2) => {
                    two_points += 1;
                    let (c1, c2) = (theta.cos(), p2.angle.cos());
                    let n2 = (big_q - n * c1) / (c2 - c1);
                    assert!(n2 > 0.0 && n2 < n, "{name} at {y}: N_2 {n2} of {n}");
                    println!("{name} at {y}: the second point carries {n2:.0} N of {n:.0} N");
                    -side * ((n - n2) * theta.sin() + n2 * p2.angle.sin())
                }
                None => panic!(
                    "{name} at {y}: Q {big_q} is not N cos theta {}",
                    n * theta.cos()
                ),
            };
            assert!(
                (big_y - expected).abs() < 2e-4 * n,
                "{name} at {y}: Y {big_y} vs {expected}"
            );
            total[0] += big_y;
            total[1] += expected;
        }
        // The rails push the wheelset back to the centre.
        assert!(total[0] < 0.0, "at {y}: {total:?}");
        println!(
            "y = {:.0} mm: lateral force {:.1} N (gravitational stiffness {:.1} N, {:.3} MN/m)",
            y * 1e3,
            total[0],
            total[1],
            -total[1] / y * 1e-6
        );
    }
    assert_eq!(two_points, 1, "the flange root's neighbour at 5 mm");
}
