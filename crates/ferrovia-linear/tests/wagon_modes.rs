//! The two-axle wagon's modes at rest (models/two-axle-wagon.yaml) against
//! the planar wagon written by hand from its spec
//! (/work/shared/specs/two-axle-wagon.md, parameter set A): over
//! (x, z1, z2, zk1, zk2, phik1, phik2), with L = l1 + l2, alpha1 = l2/L, alpha2 = l1/L,
//! z_S = alpha1 z1 + alpha2 z2, theta = (z1 - z2)/L,
//!
//! ```text
//! T = m_s z_S'^2/2 + Theta_s theta'^2/2 + sum (m_ki + m_pi) zk_i'^2/2
//!     + sum m_ki (h_a theta')^2/2           (the wheelsets ride x + h_a theta)
//! V = sum s_i (zk_i - z_i)^2/2 + sum s_pi zk_i^2/2
//! D = sum k_i (zk_i' - z_i')^2/2 + sum k_pi zk_i'^2/2
//! ```
//!
//! (the track mass is tied to the wheelset), and x free: T gains
//! (m_s + m_k1 + m_k2) x'^2/2 + sum m_ki h_a x' theta' + sum Theta_ki
//! phik_i'^2/2. At rest (t = 0, no brake force yet, no drag slope) x and
//! the wheel spins phik_i are tied by the contacts' creep: mu_s is odd and
//! smooth in the creep speed w_i = x' - r_i phik_i', with the slope
//! 2 mu_max(0)/w_p(0) at zero slip, so the creep force on wheelset i (at
//! its contact point, which moves at x_k' - r_i phik_i', x_k = x + h_a
//! theta) is -c_i w_i with c_i = N_i 2 mu_max/w_p and the static wheel load
//! N_i = alpha_i G_s + m_ki g. The bearings' tanh-regularised friction
//! (v_eps) brakes the spin with the slope a' r_i/v_eps and loads the carbody
//! with +a r_i/v_eps phik_i' about y (a rotation -theta). Leaving x out
//! would put the pitch 5e-4 low: the free x lowers the pitch inertia by
//! (sum m_ki h_a)^2 / (m_s + sum m_ki); leaving the creep out (its slope
//! was 0 through |w| and sign(w) before the law was written odd) moves the
//! bounce by 1e-5 and loses the real creep modes.

use std::f64::consts::PI;
use std::path::Path;

use ferrovia_eom::System;
use ferrovia_linear::{ModeKind, modes};
use nalgebra::DMatrix;

fn wagon() -> System {
    let path = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../models/two-axle-wagon.yaml"
    ));
    let loaded = ferrovia_model::load_file(path).unwrap_or_else(|r| panic!("{}", r.render()));
    let (model, _) =
        ferrovia_model::compile(&loaded, &[]).unwrap_or_else(|r| panic!("{}", r.render()));
    System::new(&model).expect("system")
}

/// Eigenvalues with Im >= 0 and |lambda| > 1e-6 of M q'' + C q' + K q = 0
/// (hand model over x, z1, z2, zk1, zk2, phik1, phik2), by the first-order
/// form and nalgebra's Schur decomposition (not faer's).
fn by_hand() -> Vec<(f64, f64)> {
    let (m_s, theta_s, l1, l2, h_a, g) = (22000.0, 3.0e5, 4.3, 4.7, 1.2, 9.81);
    let (m_k, m_p, theta_k, r) = (
        [1200.0, 1250.0],
        [250.0, 250.0],
        [110.0, 115.0],
        [0.46, 0.455],
    );
    let (s, k) = ([1.0e6, 1.1e6], [2.0e4, 2.0e4]);
    let (s_p, k_p) = ([1.2e8, 1.2e8], [1.0e5, 1.0e5]);
    let (a_bearing, a_total, v_eps) = (5.0, 40.0, 0.01);
    let l: f64 = l1 + l2;
    let (a1, a2) = (l2 / l, l1 / l);
    let rot = theta_s + (m_k[0] + m_k[1]) * h_a * h_a;
    const N: usize = 7;
    let (x, z, zk, phi) = (0, [1, 2], [3, 4], [5, 6]);
    let mut m = DMatrix::zeros(N, N);
    m[(x, x)] = m_s + m_k[0] + m_k[1];
    m[(x, 1)] = (m_k[0] + m_k[1]) * h_a / l;
    m[(x, 2)] = -m[(x, 1)];
    m[(1, x)] = m[(x, 1)];
    m[(2, x)] = m[(x, 2)];
    m[(1, 1)] = m_s * a1 * a1 + rot / (l * l);
    m[(2, 2)] = m_s * a2 * a2 + rot / (l * l);
    m[(1, 2)] = m_s * a1 * a2 - rot / (l * l);
    m[(2, 1)] = m[(1, 2)];
    let mut kk = DMatrix::zeros(N, N);
    let mut cc = DMatrix::zeros(N, N);
    // d theta / d(z1, z2), and the carbody's rotation about y, -theta.
    let dtheta = [1.0 / l, -1.0 / l];
    // Curtius-Kniffler at v = 0: mu_max = 0.161 + 7.5/44, w_p = 0.05 m/s.
    let slope = 2.0 * (0.161 + 7.5 / 44.0) / 0.05;
    let alpha = [a1, a2];
    for i in 0..2 {
        m[(zk[i], zk[i])] = m_k[i] + m_p[i];
        m[(phi[i], phi[i])] = theta_k[i];
        // c_i (zk_i - z_i)^2 / 2 and ground_i zk_i^2 / 2.
        for (mat, c, ground) in [(&mut kk, s, s_p), (&mut cc, k, k_p)] {
            mat[(z[i], z[i])] += c[i];
            mat[(zk[i], zk[i])] += c[i] + ground[i];
            mat[(z[i], zk[i])] -= c[i];
            mat[(zk[i], z[i])] -= c[i];
        }
        // Creep: force -c w on the contact point, w = x' - r phik'; the
        // point's virtual velocity is x' + h_a theta' - r phik'.
        let c = (alpha[i] * m_s * g + m_k[i] * g) * slope;
        let w = [(x, 1.0), (phi[i], -r[i])];
        let moves = [
            (x, 1.0),
            (z[0], h_a * dtheta[0]),
            (z[1], h_a * dtheta[1]),
            (phi[i], -r[i]),
        ];
        for &(row, a) in &moves {
            for &(col, b) in &w {
                cc[(row, col)] += c * a * b;
            }
        }
        // Bearings: -a' r/v_eps phik' on the wheel, +a r/v_eps phik' about
        // y on the carbody (rotation -theta).
        cc[(phi[i], phi[i])] += a_total * r[i] / v_eps;
        for j in 0..2 {
            cc[(z[j], phi[i])] += a_bearing * r[i] / v_eps * dtheta[j];
        }
    }
    let minv = m.try_inverse().expect("M");
    let (mk, mc) = (&minv * kk, &minv * cc);
    let mut a = DMatrix::zeros(2 * N, 2 * N);
    for i in 0..N {
        a[(i, N + i)] = 1.0;
        for j in 0..N {
            a[(N + i, j)] = -mk[(i, j)];
            a[(N + i, N + j)] = -mc[(i, j)];
        }
    }
    let mut out: Vec<(f64, f64)> = a
        .complex_eigenvalues()
        .iter()
        .filter(|z| z.im >= 0.0 && z.norm() > 1e-6)
        .map(|z| (z.re, z.im))
        .collect();
    out.sort_by(|x, y| x.1.total_cmp(&y.1).then(x.0.total_cmp(&y.0)));
    out
}

#[test]
fn the_wagon_at_rest_has_the_modes_of_its_planar_model_by_hand() {
    let sys = wagon();
    let n = sys.n();
    let mut lw = sys.linear_workspace().expect("workspace");
    let lin = sys
        .linearize(&mut lw, 0.0, &vec![0.0; n], &vec![0.0; n])
        .expect("linearize")
        .clone();
    let mut ms: Vec<_> = modes(&sys, &lin)
        .expect("modes")
        .into_iter()
        .filter(|m| m.kind != ModeKind::Rigid)
        .collect();
    ms.sort_by(|x, y| {
        (x.eigenvalue[1].total_cmp(&y.eigenvalue[1]))
            .then(x.eigenvalue[0].total_cmp(&y.eigenvalue[0]))
    });
    let hand = by_hand();
    assert_eq!(ms.len(), hand.len(), "{ms:#?}\n{hand:?}");
    for (j, (m, h)) in ms.iter().zip(&hand).enumerate() {
        let (f, zeta) = (h.1 / (2.0 * PI), -h.0 / h.0.hypot(h.1));
        eprintln!(
            "mode {j}: {:?} {:.5} Hz zeta {:.5}, by hand {h:?} {f:.5} Hz zeta {zeta:.5}",
            m.kind, m.frequency_hz, m.damping_ratio
        );
        let mag = h.0.hypot(h.1);
        assert!(
            (m.eigenvalue[0] - h.0).hypot(m.eigenvalue[1] - h.1) < 1e-9 * mag,
            "mode {j}: {:?} vs {h:?}",
            m.eigenvalue
        );
        if h.1 > 0.0 {
            assert!(
                (m.frequency_hz - f).abs() < 1e-9 * f,
                "mode {j}: {} Hz vs {f} Hz",
                m.frequency_hz
            );
            assert!(
                (m.damping_ratio - zeta).abs() < 1e-9 * zeta,
                "mode {j}: zeta {} vs {zeta}",
                m.damping_ratio
            );
        }
    }
    // At standstill the contacts' only kink is |v| in mu_max(|v|) (v = x' =
    // 0): the creep speed w enters smoothly, with no |w| or sign(w).
    for k in &lin.kinks {
        if k.element
            .as_deref()
            .is_some_and(|e| e.starts_with("contact"))
        {
            assert_eq!(k.operation, "abs", "{k:?}");
        }
    }
}

/// d mu_s/dw of the spec's law at travelling speed v, slip w (closed form).
fn creep_slope(v: f64, w: f64) -> f64 {
    let mu_max = 0.161 + 7.5 / (3.6 * v + 44.0);
    let w_p = 0.05 + 0.01 * v;
    let x = w / w_p;
    mu_max * 2.0 * (1.0 - x * x) / ((1.0 + x * x) * (1.0 + x * x)) / w_p
}

/// Rolling at 100 km/h with the front wheelset slipping by w (exactly 0
/// included): the linearised dr_x/dphik1' is the creep slope times -r1 N1
/// (N1 the contact's normal force at the state), and equals a central
/// difference of r = M(q, q') q0'' - F(q, q') over the interpreter.
#[test]
fn the_creep_linearises_with_its_slope_at_and_off_zero_slip() {
    let sys = wagon();
    let n = sys.n();
    let (v, r1, r2): (f64, f64, f64) = (27.78, 0.46, 0.455);
    let (ix, iphi1) = (0, 5);
    let mut lw = sys.linear_workspace().expect("workspace");
    let mut ws = sys.workspace();
    for w in [0.0, 1e-4, 0.01, -0.05, 0.3278, 0.9] {
        // phik1' with v - r1 phik1' == w to the last bit at w = 0.
        let mut phid = (v - w) / r1;
        if w == 0.0 {
            while v - r1 * phid != 0.0 {
                phid = if v - r1 * phid > 0.0 {
                    phid.next_up()
                } else {
                    phid.next_down()
                };
            }
        }
        let mut qd = vec![0.0; n];
        qd[ix] = v;
        qd[iphi1] = phid;
        qd[6] = v / r2;
        let q = vec![0.0; n];
        let lin = sys
            .linearize(&mut lw, 0.0, &q, &qd)
            .expect("linearize")
            .clone();
        sys.accelerations(&mut ws, 0.0, &q, &qd).expect("solve");
        let n1 = sys.force(&ws, "contact1", "N").expect("N");
        let closed = -r1 * n1 * creep_slope(v, v - r1 * phid);
        let exact = lin.c[(ix, iphi1)];
        // Central difference of r_x at the fixed q0''.
        let qdd = lin.qdd.clone();
        let h = 1e-6 * phid;
        let mut r_x = |dphi: f64| {
            let mut qd = qd.clone();
            qd[iphi1] += dphi;
            sys.evaluate(&mut ws, 0.0, &q, &qd).expect("evaluate");
            (&ws.m * &qdd - &ws.f)[ix]
        };
        let fd = (r_x(h) - r_x(-h)) / (2.0 * h);
        eprintln!("w = {w}: exact {exact:e}, closed form {closed:e}, finite differences {fd:e}");
        let scale = r1 * n1 * creep_slope(v, 0.0);
        assert!((exact - closed).abs() <= 1e-9 * scale, "w = {w}");
        assert!((exact - fd).abs() <= 1e-5 * scale, "w = {w}");
        assert!(
            lin.kinks.iter().all(|k| !k
                .element
                .as_deref()
                .is_some_and(|e| e.starts_with("contact"))),
            "w = {w}: {:?}",
            lin.kinks
        );
    }
}
