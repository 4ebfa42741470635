//! The ballasted track of shared/specs/ballasted-train.md without vehicle
//! (n_cars = 0): flexible rails (`modal_rail`), sleepers, ballast, pads.
//!
//! Every expected number here comes from the spec (its printed values) or
//! from its formulas written again in this file, never from the builder:
//! check 1 (rail frequencies: the assembled K's 2 x 2 blocks against the
//! spec's quartic and numbers), check 7 (pad coupling m_r l_s Phi Phi^T
//! from the assembled K), check 2 (static deflection under two point loads,
//! the spec's discrete-model numbers to 0.1 %), reference state T1 (F by
//! hand from the spec's table at the listed state, and an insta snapshot).

use std::f64::consts::PI;
use std::fmt::Write as _;

use ferrovia_eom::{System, Workspace};

/// The spec's rail (60 kg/m, [V]).
const E_R: f64 = 2.059e11;
const G_R: f64 = 7.9e10;
const RHO_R: f64 = 7860.0;
const A_R: f64 = 7.745e-3;
const I_RY: f64 = 3.217e-5;
const I_RZ: f64 = 5.24e-6;
const KAP_RZ: f64 = 0.5329;
const KAP_RY: f64 = 0.4570;
const GK_R: f64 = 1.9587e5;
const H_F: f64 = 0.082;
const B_R: f64 = 0.75;
const L_S: f64 = 0.6;
const K_PZ: f64 = 6.5e7;
const C_PZ: f64 = 7.5e4;
const K_PY: f64 = 3.0e7;
const B_P: f64 = 0.075;
const D_B: f64 = 0.95;
const K_B: f64 = 1.3775e8;
const C_B: f64 = 5.88e4;
const K_F: f64 = 7.75e7;
const K_W: f64 = 7.8e7;
const C_W: f64 = 8.0e4;
const M_S: f64 = 251.0;
const M_BL: f64 = 531.4;

fn system(text: &str) -> System {
    let loaded =
        ferrovia_model::load_str("track.yaml", text).unwrap_or_else(|r| panic!("{}", r.render()));
    let (model, _) =
        ferrovia_model::compile(&loaded, &[]).unwrap_or_else(|r| panic!("{}", r.render()));
    System::new(&model).expect("system")
}

fn index(sys: &System, name: &str) -> usize {
    sys.coordinates()
        .iter()
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("no coordinate {name}"))
}

/// One rail of the spec's section, as YAML.
fn rail_yaml(name: &str, y: f64, length: f64, nm: [usize; 3]) -> String {
    format!(
        "  - name: {name}
    mass: {m}
    cg: [0, {y}, 0]
    joint: {{ kind: modal_rail, length: {length}, modes_z: {}, modes_y: {}, modes_t: {},
             young: {E_R:e}, shear: {G_R:e}, area: {A_R:e}, i_y: {I_RY:e}, i_z: {I_RZ:e},
             kappa_z: {KAP_RZ}, kappa_y: {KAP_RY}, torsion: {GK_R:e}, spacing: {L_S} }}
",
        nm[0],
        nm[1],
        nm[2],
        m = RHO_R * A_R * length,
    )
}

/// The spec's track on N_b sleepers, written as `models/ballasted_track.py`
/// does (same names and order), with point loads `loads` (X0, V, F_z) on
/// both rails and the shear couplings K_w, C_w scaled by `shear`.
fn track_yaml(n_b: usize, nm: [usize; 3], shear: f64, loads: &[(f64, f64, f64)]) -> String {
    let l_r = n_b as f64 * L_S;
    let mut s = String::from("version: 1\nname: track\ngravity: [0, 0, 0]\ncoordinates:\n");
    for r in ["L", "R"] {
        for (p, n) in [
            ("qz", nm[0]),
            ("wz", nm[0]),
            ("qy", nm[1]),
            ("wy", nm[1]),
            ("qt", nm[2]),
        ] {
            for k in 1..=n {
                writeln!(s, "  - rail{r}.{p}{k}").unwrap();
            }
        }
    }
    for i in 1..=n_b {
        for c in ["z", "y", "phi"] {
            writeln!(s, "  - sl{i}.{c}").unwrap();
        }
    }
    for i in 1..=n_b {
        for r in ["L", "R"] {
            writeln!(s, "  - bl{i}{r}.z").unwrap();
        }
    }
    s += "bodies:\n";
    s += &rail_yaml("railL", B_R, l_r, nm);
    s += &rail_yaml("railR", -B_R, l_r, nm);
    let i_s = M_S * 2.5f64.powi(2) / 12.0;
    for i in 1..=n_b {
        let x = (i as f64 - 0.5) * L_S;
        writeln!(s, "  - {{ name: sl{i}, mass: {M_S}, inertia: {{ ixx: {i_s}, iyy: {i_s}, izz: {i_s} }}, cg: [{x}, 0, 0], joint: {{ kind: map, y: sl{i}.y, z: sl{i}.z, rx: sl{i}.phi }} }}").unwrap();
    }
    for i in 1..=n_b {
        let x = (i as f64 - 0.5) * L_S;
        for (r, y) in [("L", D_B), ("R", -D_B)] {
            writeln!(s, "  - {{ name: bl{i}{r}, mass: {M_BL}, cg: [{x}, {y}, 0], joint: {{ kind: prismatic, axis: [0, 0, 1], coordinate: bl{i}{r}.z }} }}").unwrap();
        }
    }
    s += "elements:\n";
    let (k_pt, c_pt) = (K_PZ * B_P * B_P, C_PZ * B_P * B_P);
    let (k_w, c_w) = (K_W * shear, C_W * shear);
    for i in 1..=n_b {
        let x = (i as f64 - 0.5) * L_S;
        for (r, sg) in [("L", 1.0), ("R", -1.0)] {
            writeln!(s, "  - {{ name: pad{i}{r}, kind: rail_pad, rail: {{ body: rail{r}, at: [{x}, 0, -{H_F}] }}, seat: {{ body: sl{i}, at: [0, {}, 0] }}, k_z: {K_PZ:e}, c_z: {C_PZ:e}, k_y: {K_PY:e}, c_y: 5.0e4, k_t: {k_pt}, c_t: {c_pt} }}", sg * B_R).unwrap();
            writeln!(s, "  - {{ name: ballast{i}{r}, kind: spring_damper, first: {{ body: sl{i}, at: [0, {}, 0] }}, second: bl{i}{r}, stiffness: [0, 0, {K_B:e}], damping: [0, 0, {C_B:e}] }}", sg * D_B).unwrap();
            writeln!(s, "  - {{ name: subgrade{i}{r}, kind: spring_damper, first: bl{i}{r}, second: ground, stiffness: [0, 0, {K_F:e}], damping: [0, 0, 3.115e4] }}").unwrap();
            if i < n_b && shear != 0.0 {
                writeln!(s, "  - {{ name: shear{i}{r}, kind: spring_damper, first: bl{i}{r}, second: bl{}{r}, stiffness: [0, 0, {k_w:e}], damping: [0, 0, {c_w:e}] }}", i + 1).unwrap();
            }
        }
        if shear != 0.0 {
            writeln!(s, "  - {{ name: shearLR{i}, kind: spring_damper, first: bl{i}L, second: bl{i}R, stiffness: [0, 0, {k_w:e}], damping: [0, 0, {c_w:e}] }}").unwrap();
        }
        writeln!(s, "  - {{ name: sl_lateral{i}, kind: spring_damper, first: sl{i}, second: ground, stiffness: [0, 5.0e7, 0], damping: [0, 4.0e4, 0] }}").unwrap();
    }
    for (j, &(x0, v, fz)) in loads.iter().enumerate() {
        for r in ["L", "R"] {
            writeln!(s, "  - {{ name: load{j}{r}, kind: moving_load, rail: rail{r}, x0: {x0}, speed: {v}, vertical: {fz} }}").unwrap();
        }
    }
    s
}

/// The spec's quartic om^4 - (a + c) om^2 + a c - b^2 = 0: its two roots in Hz.
fn quartic_hz(a: f64, b: f64, c: f64) -> (f64, f64) {
    let s = a + c;
    let d = ((a - c) * (a - c) + 4.0 * b * b).sqrt();
    let lo = (0.5 * (s - d)).sqrt() / (2.0 * PI);
    let hi = (0.5 * (s + d)).sqrt() / (2.0 * PI);
    (lo, hi)
}

/// The spec's a_k, b_k, c_k of bending mode k.
fn abc(k: usize, l_r: f64, kappa: f64, i: f64) -> (f64, f64, f64) {
    let al = k as f64 * PI / l_r;
    let m_r = RHO_R * A_R;
    let a = kappa * G_R / RHO_R * al * al;
    let b = kappa * G_R * A_R * al / (m_r * RHO_R * i).sqrt();
    let c = kappa * G_R * A_R / (RHO_R * i) + E_R / RHO_R * al * al;
    (a, b, c)
}

/// -dF/dq[rows] along coordinate j (F is linear in q: one exact difference).
fn k_column(sys: &System, ws: &mut Workspace, j: usize, rows: &[usize]) -> Vec<f64> {
    let n = sys.n();
    let (q0, qd) = (vec![0.0; n], vec![0.0; n]);
    sys.evaluate_sparse(ws, 0.0, &q0, &qd).unwrap();
    let f0: Vec<f64> = rows.iter().map(|&r| ws.f[r]).collect();
    let mut q = q0;
    q[j] = 1e-3;
    sys.evaluate_sparse(ws, 0.0, &q, &qd).unwrap();
    rows.iter()
        .zip(f0)
        .map(|(&r, f0)| (f0 - ws.f[r]) / 1e-3)
        .collect()
}

/// Check 1: the rails alone (no pads) on l_r = 120 m. Each mode's 2 x 2
/// block of the assembled K (M is the identity) has the eigenvalues of the
/// spec's quartic, and the spec's frequencies to its printed digits.
#[test]
fn check1_rail_frequencies_of_the_assembled_system() {
    let text = format!(
        "version: 1\nname: rails\ngravity: [0, 0, 0]\nbodies:\n{}",
        rail_yaml("railL", B_R, 120.0, [800, 200, 200])
    );
    let sys = system(&text);
    assert_eq!(sys.n(), 2 * 800 + 2 * 200 + 200);
    // M: the identity, one stored entry per row (unit modal mass, sparse).
    let mut ws = sys.sparse_workspace();
    let n = sys.n();
    sys.evaluate_sparse(&mut ws, 0.0, &vec![0.0; n], &vec![0.0; n])
        .unwrap();
    assert_eq!(sys.nnz(), n);
    for (i, row) in ws.m_sparse.outer_iterator().enumerate() {
        assert_eq!(row.iter().collect::<Vec<_>>(), vec![(i, &1.0)]);
    }
    let freqs = |ws: &mut Workspace, q: &str, w: &str| {
        let (iq, iw) = (index(&sys, q), index(&sys, w));
        let cq = k_column(&sys, ws, iq, &[iq, iw]);
        let cw = k_column(&sys, ws, iw, &[iq, iw]);
        assert!((cq[1] - cw[0]).abs() <= 1e-9 * cq[1].abs(), "K symmetric");
        quartic_hz(cq[0], cq[1], cw[1])
    };
    let close = |x: f64, y: f64, rel: f64| (x - y).abs() <= rel * y.abs();
    for (k, lo, hi) in [
        (1, 0.0360, 5715.0),
        (200, 1126.7, 7301.0),
        (800, 7235.0, 18190.0),
    ] {
        let (a, b, c) = abc(k, 120.0, KAP_RZ, I_RY);
        let (lo_cf, hi_cf) = quartic_hz(a, b, c);
        let (f_lo, f_hi) = freqs(&mut ws, &format!("railL.qz{k}"), &format!("railL.wz{k}"));
        // The assembled system against the closed form, then the spec's numbers.
        assert!(
            close(f_lo, lo_cf, 1e-7) && close(f_hi, hi_cf, 1e-9),
            "k = {k}: {f_lo} {f_hi} vs {lo_cf} {hi_cf}"
        );
        assert!(
            close(f_lo, lo, 2e-3) && close(f_hi, hi, 2e-4),
            "k = {k}: {f_lo} {f_hi} vs spec {lo} {hi}"
        );
    }
    let (f_lo, f_hi) = freqs(&mut ws, "railL.qy200", "railL.wy200");
    assert!(
        close(f_lo, 548.3, 2e-4) && close(f_hi, 13894.0, 1e-4),
        "lateral {f_lo} {f_hi}"
    );
    // Torsion: om^2 = GK/(rho I_0) alpha^2, I_0 = I_ry + I_rz.
    let it = index(&sys, "railL.qt200");
    let kt = k_column(&sys, &mut ws, it, &[it])[0];
    let al = 200.0 * PI / 120.0;
    let cf = GK_R / (RHO_R * (I_RY + I_RZ)) * al * al;
    assert!(close(kt, cf, 1e-9));
    assert!(
        close(kt.sqrt() / (2.0 * PI), 680.1, 2e-4),
        "torsion {}",
        kt.sqrt() / (2.0 * PI)
    );
}

/// Check 7: with uniform pads, m_r l_s Phi Phi^T = diag(1, .., 1, 2) for
/// NM = N_b, and for NM = 2 N_b only the pairs (k, 2 N_b - k) couple
/// (k = 2 N_b not at all): read from the assembled K, whose rail-rail block
/// is diag(a_k) + k_pz Phi Phi^T (the pads are the only coupling).
#[test]
fn check7_pad_coupling_of_the_assembled_system() {
    let n_b = 10;
    for nm in [n_b, 2 * n_b] {
        let sys = system(&track_yaml(n_b, [nm, 1, 1], 0.0, &[]));
        let mut ws = sys.sparse_workspace();
        let rows: Vec<usize> = (1..=nm)
            .map(|k| index(&sys, &format!("railL.qz{k}")))
            .collect();
        let l_r = n_b as f64 * L_S;
        let scale = RHO_R * A_R * L_S / K_PZ;
        for (j, &cj) in rows.iter().enumerate() {
            let col = k_column(&sys, &mut ws, cj, &rows);
            for (k, &v) in col.iter().enumerate() {
                let (a, _, _) = abc(j + 1, l_r, KAP_RZ, I_RY);
                let pads = (v - if j == k { a } else { 0.0 }) * scale;
                let (jj, kk) = (j + 1, k + 1);
                let expected = if nm == n_b {
                    match (jj == kk, jj == n_b) {
                        (true, true) => 2.0,
                        (true, false) => 1.0,
                        _ => 0.0,
                    }
                } else if jj == 2 * n_b || kk == 2 * n_b {
                    // Mode 2 N_b has its nodes at the sleepers.
                    0.0
                } else if jj == kk && jj == n_b {
                    2.0
                } else if jj == kk || jj + kk == 2 * n_b {
                    // sin((2 N_b - k) alpha_1 X_i) = sin(k alpha_1 X_i) at every sleeper.
                    1.0
                } else {
                    0.0
                };
                assert!(
                    (pads - expected).abs() < 1e-9,
                    "NM = {nm}: ({jj}, {kk}) = {pads}, expected {expected}"
                );
            }
        }
    }
}

/// A diagonal preconditioner for K (it need not be exact: the solve checks
/// its residual): for a rail mode its own stiffness plus the pads' share
/// k_p sum_i Z_k(X_i)^2 ~ k_p / (m_r l_s), for the other coordinates diag(K)
/// probed with one vector per group of coordinates that share no element
/// (all sleepers' z, y, phi; blocks by side and parity).
fn preconditioner(sys: &System, ws: &mut Workspace, n_b: usize, f0: &[f64]) -> Vec<f64> {
    let n = sys.n();
    let l_r = n_b as f64 * L_S;
    let m_r = RHO_R * A_R;
    let i_0 = I_RY + I_RZ;
    let zero = vec![0.0; n];
    let mut diag = vec![0.0; n];
    let mut groups: std::collections::BTreeMap<String, Vec<usize>> = Default::default();
    for (j, c) in sys.coordinates().iter().enumerate() {
        let Some(rest) = c.strip_prefix("railL.").or(c.strip_prefix("railR.")) else {
            let (body, dof) = c.split_once('.').unwrap();
            let i: usize = body
                .trim_matches(|ch: char| !ch.is_ascii_digit())
                .parse()
                .unwrap();
            let key = if body.starts_with("sl") {
                format!("sl.{dof}")
            } else {
                format!("{}{}", body.chars().last().unwrap(), i % 2)
            };
            groups.entry(key).or_default().push(j);
            continue;
        };
        let k: usize = rest[2..].parse().unwrap();
        let al = k as f64 * PI / l_r;
        diag[j] = match &rest[..2] {
            "qz" => abc(k, l_r, KAP_RZ, I_RY).0 + K_PZ / (m_r * L_S),
            "wz" => abc(k, l_r, KAP_RZ, I_RY).2,
            "qy" => abc(k, l_r, KAP_RY, I_RZ).0 + K_PY / (m_r * L_S),
            "wy" => abc(k, l_r, KAP_RY, I_RZ).2,
            _ => {
                GK_R / (RHO_R * i_0) * al * al
                    + (K_PZ * B_P * B_P + H_F * H_F * K_PY) / (RHO_R * i_0 * L_S)
            }
        };
    }
    for members in groups.values() {
        let mut e = vec![0.0; n];
        for &j in members {
            e[j] = 1.0;
        }
        sys.evaluate_sparse(ws, 0.0, &e, &zero).unwrap();
        for &j in members {
            diag[j] = f0[j] - ws.f[j];
        }
    }
    diag
}

/// Static solution of K q = F(0) (F linear in q at rest, K symmetric
/// positive definite) by preconditioned conjugate gradients on the
/// assembled F: the test's own solver, not the crate's. Returns the
/// workspace evaluated at the solution.
fn static_solution(sys: &System, n_b: usize) -> Workspace {
    let n = sys.n();
    let mut ws = sys.sparse_workspace();
    let zero = vec![0.0; n];
    let kq = |ws: &mut Workspace, q: &[f64], f0: &[f64]| -> Vec<f64> {
        sys.evaluate_sparse(ws, 0.0, q, &zero).unwrap();
        (0..n).map(|i| f0[i] - ws.f[i]).collect()
    };
    sys.evaluate_sparse(&mut ws, 0.0, &zero, &zero).unwrap();
    let f0: Vec<f64> = ws.f.iter().copied().collect();
    let diag = preconditioner(sys, &mut ws, n_b, &f0);
    let mut x = vec![0.0; n];
    let mut r = f0.clone();
    let mut z: Vec<f64> = r.iter().zip(&diag).map(|(r, d)| r / d).collect();
    let mut p = z.clone();
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let mut rz = dot(&r, &z);
    let r0 = dot(&f0, &f0).sqrt();
    for _ in 0..20 * n {
        let ap = kq(&mut ws, &p, &f0);
        let alpha = rz / dot(&p, &ap);
        for i in 0..n {
            x[i] += alpha * p[i];
            r[i] -= alpha * ap[i];
        }
        if dot(&r, &r).sqrt() < 1e-12 * r0 {
            // The true residual, not the recurrence's.
            let res = kq(&mut ws, &x, &f0);
            let err = res
                .iter()
                .zip(&f0)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>();
            assert!(err.sqrt() < 1e-9 * r0, "residual {}", err.sqrt() / r0);
            sys.evaluate_sparse(&mut ws, 0.0, &x, &zero).unwrap();
            return ws;
        }
        z = r.iter().zip(&diag).map(|(r, d)| r / d).collect();
        let rz_new = dot(&r, &z);
        let beta = rz_new / rz;
        rz = rz_new;
        for i in 0..n {
            p[i] = z[i] + beta * p[i];
        }
    }
    panic!("conjugate gradients did not converge");
}

/// Check 2: two point loads P0 (one per rail) at X = 60 m (mid-bay) or
/// 59.7 m (over sleeper 100) on l_r = 120 m, N_b = 200, K_w = C_w = 0: the
/// rail's deflection under the load against the spec's discrete-model
/// numbers to 0.1 %, bounded below by the Winkler beam w0 = 0.8456 mm.
#[test]
fn check2_static_deflection_under_two_point_loads() {
    let n_b = 200;
    let p0 = 68746.6;
    // (NM_z, mid-bay, over a sleeper) in mm, the spec's table.
    let cases = [
        (n_b, 0.8591, 0.8592),
        (2 * n_b, 0.8784, 0.8689),
        (4 * n_b, 0.8856, 0.8709),
    ];
    // Winkler: k = k_eq / l_s, beta = (k / (4 E I))^(1/4), w0 = P0 beta / (2 k).
    let k_eq = 1.0 / (1.0 / K_PZ + 1.0 / K_B + 1.0 / K_F);
    let k = k_eq / L_S;
    let beta = (k / (4.0 * E_R * I_RY)).powf(0.25);
    let w0 = p0 * beta / (2.0 * k);
    assert!((w0 * 1e3 - 0.8456).abs() < 1e-4);
    for (nm, mid, over) in cases {
        let sys = system(&track_yaml(
            n_b,
            [nm, 1, 1],
            0.0,
            &[(60.0, 0.0, -p0), (59.7, 0.0, 0.0)],
        ));
        let ws = static_solution(&sys, n_b);
        let z_mid = -sys.force(&ws, "load0L", "z").unwrap() * 1e3;
        let z_mid_r = -sys.force(&ws, "load0R", "z").unwrap() * 1e3;
        assert!((z_mid - z_mid_r).abs() < 1e-9, "symmetric loading");
        assert!(
            (z_mid - mid).abs() <= 1e-3 * mid,
            "NM_z = {nm}: mid-bay {z_mid} mm, spec {mid}"
        );
        assert!(z_mid > w0 * 1e3);
        let sys = system(&track_yaml(n_b, [nm, 1, 1], 0.0, &[(59.7, 0.0, -p0)]));
        let ws = static_solution(&sys, n_b);
        let z_over = -sys.force(&ws, "load0L", "z").unwrap() * 1e3;
        assert!(
            (z_over - over).abs() <= 1e-3 * over,
            "NM_z = {nm}: over a sleeper {z_over} mm, spec {over}"
        );
    }
    // With the ballast shear couplings K_w (and 2 N_b modes): 0.8322 / 0.8217 mm.
    for (x, spec) in [(60.0, 0.8322), (59.7, 0.8217)] {
        let sys = system(&track_yaml(n_b, [2 * n_b, 1, 1], 1.0, &[(x, 0.0, -p0)]));
        let ws = static_solution(&sys, n_b);
        let z = -sys.force(&ws, "load0L", "z").unwrap() * 1e3;
        assert!(
            (z - spec).abs() <= 1e-3 * spec,
            "K_w, X = {x}: {z} mm, spec {spec}"
        );
    }
}

/// `v` with 6 significant digits.
fn num(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else {
        format!("{v:.5e}")
    }
}

/// Reference state T1 (n_cars = 0, N_b = 10, NM = 3, 80 coordinates) of
/// the committed `models/ballasted-track.yaml`: F by hand from the spec's
/// table at the listed state (pad, ballast, subgrade and shear laws, the
/// modal force sum_p F_p Z_k(X_p), the rail's own a_k, b_k, d_k), and M
/// and F as an insta snapshot with named coordinates.
#[test]
fn reference_state_t1() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../models/ballasted-track.yaml"
    );
    let text = std::fs::read_to_string(path).unwrap();
    let sys = system(&text);
    assert_eq!(sys.n(), 80);
    let names = sys.coordinates().to_vec();
    assert_eq!(names[0], "railL.qz1");
    assert_eq!(names[15], "railR.qz1");
    assert_eq!(names[30..33], ["sl1.z", "sl1.y", "sl1.phi"]);
    assert_eq!(names[60..62], ["bl1L.z", "bl1R.z"]);
    let (mut q, mut qd) = (vec![0.0; 80], vec![0.0; 80]);
    let set = |v: &mut Vec<f64>, c: &str, x: f64| v[index(&sys, c)] = x;
    set(&mut q, "railL.qz1", 1e-3);
    set(&mut q, "railR.qy2", 5e-4);
    set(&mut q, "railR.qt1", 1e-3);
    set(&mut q, "sl5.z", -2e-4);
    set(&mut q, "sl5.phi", 1e-4);
    set(&mut qd, "sl5.z", 0.01);
    set(&mut q, "bl5L.z", -1e-4);
    set(&mut qd, "bl6R.z", -0.01);
    let mut ws = sys.workspace();
    sys.evaluate(&mut ws, 0.0, &q, &qd).unwrap();

    // By hand.
    let (n_b, l_r) = (10, 6.0);
    let m_r = RHO_R * A_R;
    let i_0 = I_RY + I_RZ;
    let amp = (2.0 / (m_r * l_r)).sqrt();
    let amp_t = (2.0 / (RHO_R * i_0 * l_r)).sqrt();
    let k_pt = K_PZ * B_P * B_P;
    let x = |i: usize| (i as f64 - 0.5) * L_S;
    let sn = |k: usize, i: usize| (k as f64 * PI * x(i) / l_r).sin();
    let (sl_z, sl_phi, sl_zd) = (-2e-4, 1e-4, 0.01);
    let seat = |i: usize, side: f64| {
        if i == 5 {
            (sl_z + side * B_R * sl_phi, sl_zd)
        } else {
            (0.0, 0.0)
        }
    };
    // Vertical pads of the left rail: z_r = Z_1 qz1.
    let fz_l = |i: usize| {
        let (z, zd) = seat(i, 1.0);
        -K_PZ * (amp * sn(1, i) * 1e-3 - z) - C_PZ * (0.0 - zd)
    };
    let fz_r = |i: usize| {
        let (z, zd) = seat(i, -1.0);
        -K_PZ * (0.0 - z) - C_PZ * (0.0 - zd)
    };
    let (a1, b1, _) = abc(1, l_r, KAP_RZ, I_RY);
    let f_qz1_l = -a1 * 1e-3 + (1..=n_b).map(|i| fz_l(i) * amp * sn(1, i)).sum::<f64>();
    // Right rail, lateral and torsion: dy = y_r + h_f phi_r - sl.y, M_x = M_t + h_f F_y.
    let phi_r = |i: usize| amp_t * sn(1, i) * 1e-3;
    let fy_r = |i: usize| -K_PY * (amp * sn(2, i) * 5e-4 + H_F * phi_r(i));
    let mt_r = |i: usize| -k_pt * (phi_r(i) - if i == 5 { sl_phi } else { 0.0 });
    let (ay2, by2, _) = abc(2, l_r, KAP_RY, I_RZ);
    let f_qy2_r = -ay2 * 5e-4 + (1..=n_b).map(|i| fy_r(i) * amp * sn(2, i)).sum::<f64>();
    let d1 = GK_R / (RHO_R * i_0) * (PI / l_r).powi(2);
    let f_qt1_r = -d1 * 1e-3
        + (1..=n_b)
            .map(|i| (mt_r(i) + H_F * fy_r(i)) * amp_t * sn(1, i))
            .sum::<f64>();
    // Sleeper 5 and block 5L: ballast at +-d_b, subgrade, three shear springs on bl5L.
    let bl5l = -1e-4;
    let fb_l = -K_B * (sl_z + D_B * sl_phi - bl5l) - C_B * sl_zd;
    let fb_r = -K_B * (sl_z - D_B * sl_phi) - C_B * sl_zd;
    let f_sl5_z = -fz_l(5) - fz_r(5) + fb_l + fb_r;
    // Roll: -F_z at the seats (+-b_r), the ballast at +-d_b, -M_t of both
    // pads (the left rail does not twist: its M_t = k_pt sl.phi).
    let f_sl5_phi = -B_R * fz_l(5) + B_R * fz_r(5) + D_B * (fb_l - fb_r) - k_pt * sl_phi - mt_r(5);
    let f_bl5l = -fb_l - K_F * bl5l - 3.0 * K_W * bl5l;
    let f_bl6r = 0.01 * (C_B + 3.115e4 + 3.0 * C_W);
    let checks = [
        ("railL.qz1", f_qz1_l),
        ("railL.wz1", b1 * 1e-3),
        ("railR.qy2", f_qy2_r),
        ("railR.wy2", by2 * 5e-4),
        ("railR.qt1", f_qt1_r),
        ("sl5.z", f_sl5_z),
        ("sl5.phi", f_sl5_phi),
        ("bl5L.z", f_bl5l),
        ("bl6R.z", f_bl6r),
    ];
    for (c, expected) in checks {
        let got = ws.f[index(&sys, c)];
        assert!(
            (got - expected).abs() <= 1e-9 * expected.abs(),
            "F[{c}] = {got}, by hand {expected}"
        );
    }
    // The pad's reported force.
    let fz5 = sys.force(&ws, "pad5L", "fz").unwrap();
    assert!((fz5 - fz_l(5)).abs() <= 1e-9 * fz_l(5).abs());

    let mut y = String::from("state: T1\nM (diagonal; no other entries):\n");
    for (i, c) in names.iter().enumerate() {
        for (j, other) in names.iter().enumerate() {
            if j != i {
                assert_eq!(ws.m[(i, j)], 0.0, "M[{c}, {other}]");
            }
        }
        writeln!(y, "  {c}: {}", num(ws.m[(i, i)])).unwrap();
    }
    y += "F (entries above 1e-9 N):\n";
    for (i, c) in names.iter().enumerate() {
        let v = ws.f[i];
        if v.abs() > 1e-9 {
            writeln!(y, "  {c}: {}", num(v)).unwrap();
        }
    }
    insta::assert_snapshot!("t1", y);
}

/// The scenario's rail (N_b = 495: NM_z = 1980, NM_y = NM_t = 495, 5445
/// coordinates, far above a body's 256) assembles sparse: M is the
/// identity with one stored entry per row, the pattern built once.
#[test]
fn a_rail_of_1980_modes_assembles_sparse() {
    let text = format!(
        "version: 1\nname: rail\ngravity: [0, 0, 0]\nbodies:\n{}",
        rail_yaml("railL", B_R, 297.0, [1980, 495, 495])
    );
    let sys = system(&text);
    let n = sys.n();
    assert_eq!(n, 2 * 1980 + 3 * 495);
    assert_eq!(sys.nnz(), n);
    let mut ws = sys.sparse_workspace();
    let q: Vec<f64> = (0..n).map(|i| 1e-6 * (i as f64).sin()).collect();
    sys.evaluate_sparse(&mut ws, 0.0, &q, &vec![0.0; n])
        .unwrap();
    assert!(ws.m_sparse.data().iter().all(|&m| m == 1.0));
    sys.solve_sparse(&mut ws).unwrap();
    // M = I: q'' = F.
    assert!(
        ws.qdd
            .iter()
            .zip(ws.f.iter())
            .all(|(a, f)| (a - f).abs() <= 1e-12 * f.abs())
    );
}
