//! The two-axle wagon's vertical modes (models/two-axle-wagon.yaml) against
//! the vertical wagon written by hand from its spec
//! (/work/shared/specs/two-axle-wagon.md, parameter set A): over
//! (z1, z2, zk1, zk2), with L = l1 + l2, alpha1 = l2/L, alpha2 = l1/L,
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
//! (m_s + m_k1 + m_k2) x'^2/2 + sum m_ki h_a x' theta'. At rest (t = 0, no
//! brake force yet, no drag) nothing else acts on x: the contacts' creep
//! law mu_s(|w|) sign(w) sits at zero slip, where the linearisation takes
//! |w| and sign(w) on one branch (slope 0; the `kinks` say so). The bearings'
//! regularised friction loads the carbody pitch by the wheel spin rates but
//! not the spins by the carbody, so it leaves the vertical eigenvalues alone.
//! Leaving x out would put the pitch 5e-4 low: the free x lowers the pitch
//! inertia by (sum m_ki h_a)^2 / (m_s + sum m_ki).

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

/// Eigenvalues with Im > 0 of M q'' + C q' + K q = 0 (hand model), by the
/// first-order form and nalgebra's Schur decomposition (not faer's).
fn by_hand() -> Vec<(f64, f64)> {
    let (m_s, theta_s, l1, l2, h_a) = (22000.0, 3.0e5, 4.3, 4.7, 1.2);
    let (m_k, m_p) = ([1200.0, 1250.0], [250.0, 250.0]);
    let (s, k) = ([1.0e6, 1.1e6], [2.0e4, 2.0e4]);
    let (s_p, k_p) = ([1.2e8, 1.2e8], [1.0e5, 1.0e5]);
    let l: f64 = l1 + l2;
    let (a1, a2) = (l2 / l, l1 / l);
    let rot = theta_s + (m_k[0] + m_k[1]) * h_a * h_a;
    // Over (x, z1, z2, zk1, zk2).
    let mut m = DMatrix::zeros(5, 5);
    m[(0, 0)] = m_s + m_k[0] + m_k[1];
    m[(0, 1)] = (m_k[0] + m_k[1]) * h_a / l;
    m[(0, 2)] = -m[(0, 1)];
    m[(1, 0)] = m[(0, 1)];
    m[(2, 0)] = m[(0, 2)];
    m[(1, 1)] = m_s * a1 * a1 + rot / (l * l);
    m[(2, 2)] = m_s * a2 * a2 + rot / (l * l);
    m[(1, 2)] = m_s * a1 * a2 - rot / (l * l);
    m[(2, 1)] = m[(1, 2)];
    m[(3, 3)] = m_k[0] + m_p[0];
    m[(4, 4)] = m_k[1] + m_p[1];
    let spring = |c: [f64; 2], ground: [f64; 2]| {
        let mut x = DMatrix::zeros(5, 5);
        for i in 0..2 {
            // c_i (zk_i - z_i)^2 / 2 and ground_i zk_i^2 / 2.
            let (z, zk) = (1 + i, 3 + i);
            x[(z, z)] += c[i];
            x[(zk, zk)] += c[i] + ground[i];
            x[(z, zk)] -= c[i];
            x[(zk, z)] -= c[i];
        }
        x
    };
    let (kk, cc) = (spring(s, s_p), spring(k, k_p));
    let minv = m.try_inverse().expect("M");
    let (mk, mc) = (&minv * kk, &minv * cc);
    let mut a = DMatrix::zeros(10, 10);
    for i in 0..5 {
        a[(i, 5 + i)] = 1.0;
        for j in 0..5 {
            a[(5 + i, j)] = -mk[(i, j)];
            a[(5 + i, 5 + j)] = -mc[(i, j)];
        }
    }
    let mut out: Vec<(f64, f64)> = a
        .complex_eigenvalues()
        .iter()
        .filter(|z| z.im > 0.0)
        .map(|z| (z.re, z.im))
        .collect();
    out.sort_by(|x, y| x.1.total_cmp(&y.1));
    out
}

#[test]
fn the_wagon_bounces_and_pitches_as_its_vertical_model_by_hand() {
    let sys = wagon();
    let n = sys.n();
    let mut lw = sys.linear_workspace().expect("workspace");
    let lin = sys
        .linearize(&mut lw, 0.0, &vec![0.0; n], &vec![0.0; n])
        .expect("linearize")
        .clone();
    let ms: Vec<_> = modes(&sys, &lin)
        .expect("modes")
        .into_iter()
        .filter(|m| m.kind == ModeKind::Oscillatory)
        .collect();
    let hand = by_hand();
    assert_eq!(ms.len(), hand.len(), "{ms:#?}");
    for (j, (m, h)) in ms.iter().zip(&hand).enumerate() {
        let (f, zeta) = (h.1 / (2.0 * PI), -h.0 / h.0.hypot(h.1));
        eprintln!(
            "mode {j}: {:.5} Hz zeta {:.5}, by hand {f:.5} Hz zeta {zeta:.5}",
            m.frequency_hz, m.damping_ratio
        );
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
