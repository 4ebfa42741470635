//! A free conical wheelset with Kalker creep (tests/models/conical-wheelset.yaml):
//!
//! 1. its exact linearisation against the linear wheelset written out by
//!    hand here (Hertz springs under gravity, Kalker's f11, f22, f23, f33 at
//!    the static load, the normal's tilt, the load dependence of the
//!    coefficients times the cone's static spin creepage);
//! 2. its kinematic oscillation against Klingel's wavelength
//!    L_K = 2 pi sqrt(r0 b0 / lam) as the creep coefficients grow.
//!
//! In the large-creep limit the creepages vanish: xi_x = 0 on each side
//! gives psi' = -V lam y / (b0 r0), xi_y = 0 gives y' + r0 phi' = V psi, and
//! the stiff Hertz springs hold the roll on the cones, phi = lam y / b0. So
//! y'' = -V^2 lam / (b0 r0 (1 + lam r0 / b0)) y: Klingel's wavelength
//! stretched by sqrt(1 + lam r0 / b0), the roll rate's share of the lateral
//! creepage (Klingel's geometric derivation leaves it out; 1.5 % here).

use std::f64::consts::PI;

use ferrovia_elements::laws::hertz_ellipse::HertzEllipse;
use ferrovia_elements::laws::kalker::KalkerCoefficients;
use ferrovia_eom::System;
use ferrovia_linear::{Mode, ModeKind, modes};
use nalgebra::DMatrix;

const MODEL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/models/conical-wheelset.yaml"
);

// The model's parameters (checked against the compiled model below).
const V: f64 = 30.0;
const LAM: f64 = 0.05;
const R0: f64 = 0.46;
const B0: f64 = 0.7465;
const M_W: f64 = 1200.0;
const G_HERTZ: f64 = 4.6e-8;
const K_X: f64 = 1.0e5;
const E0: f64 = 2.06e11;
const NU: f64 = 0.25;
const R_RH: f64 = 0.3;

fn system(e: f64) -> System {
    let loaded = ferrovia_model::load_file(std::path::Path::new(MODEL))
        .unwrap_or_else(|r| panic!("{}", r.render()));
    let (model, _) = ferrovia_model::compile(&loaded, &[("E".to_string(), e)])
        .unwrap_or_else(|r| panic!("{}", r.render()));
    for (name, value) in [("V", V), ("lam", LAM), ("R0", R0), ("b0", B0), ("m_w", M_W)] {
        assert_eq!(model.parameters[name], value, "parameter {name}");
    }
    System::new(&model).expect("system")
}

fn linearize(sys: &System) -> ferrovia_eom::Linearization {
    let n = sys.n();
    let mut lw = sys.linear_workspace().expect("linear workspace");
    sys.linearize(&mut lw, 0.0, &vec![0.0; n], &vec![0.0; n])
        .expect("linearize")
        .clone()
}

/// Kalker's (f11, f22, f23, f33) at the static normal force N0, from the
/// Hertz ellipse of the cone on the rail head.
fn creep_coefficients(e: f64, n0: f64) -> [f64; 4] {
    let ellipse = HertzEllipse::cone_on_rail_head(R0, R_RH, e, NU).expect("ellipse");
    let kalker = KalkerCoefficients::nu_025(ellipse.ratio()).expect("kalker");
    let (a, b) = ellipse.semi_axes(n0);
    kalker.creep_coefficients(e / (2.0 * (1.0 + NU)), a, b)
}

/// The linear wheelset by hand, over (x, y, z, phi, beta, psi):
/// M q'' + C q' + K q = 0 with D = lam y - b0 phi (the antisymmetric
/// compression change), k_H = dN/ddelta = 1.5 sqrt(delta0 / G) / G,
/// xi_y = (y' + r0 phi')/V - psi and the generalized forces
///
/// ```text
/// F_x    = -2 f11 (x' - r0 beta')/V - k_x x
/// F_y    = -2 f22 xi_y - 2 f23 psi'/V - 2 k_H (sin lam - f23 lam/(N0 r0)) D - 2 N0 cos lam phi
/// F_z    = -2 k_H cos lam z
/// F_phi  = 2 b0 k_H cos lam D - 2 b0 N0 sin lam phi + r0 F_y
/// F_beta = 2 r0 f11 (x' - r0 beta')/V
/// F_psi  = -2 f11 b0 (b0 psi'/V + lam y/r0) + 2 f23 xi_y - 2 f33 psi'/V
///          + (8/3) k_H f33 lam/(N0 r0) D
/// ```
///
/// (f23 grows as N, f33 as N^(4/3), times the static spin creepage
/// -side lam / r0; f11 and f22 multiply creepages that vanish statically.)
fn by_hand(e: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let q0 = M_W * 9.81 / 2.0;
    let n0 = q0 / LAM.cos();
    let delta0 = G_HERTZ * n0.powf(2.0 / 3.0);
    let k_h = 1.5 * (delta0 / G_HERTZ).sqrt() / G_HERTZ;
    let [f11, f22, f23, f33] = creep_coefficients(e, n0);
    let (x, y, z, phi, beta, psi) = (0, 1, 2, 3, 4, 5);
    let mut k = DMatrix::zeros(6, 6);
    let mut c = DMatrix::zeros(6, 6);
    // Rows of -F: stiffness d(-F)/dq, damping d(-F)/dq'.
    k[(x, x)] = K_X;
    c[(x, x)] = 2.0 * f11 / V;
    c[(x, beta)] = -2.0 * f11 * R0 / V;
    c[(beta, x)] = -2.0 * R0 * f11 / V;
    c[(beta, beta)] = 2.0 * R0 * R0 * f11 / V;
    // Lateral: -F_y.
    let a = LAM.sin() - f23 * LAM / (n0 * R0);
    let mut ky = [0.0; 6];
    let mut cy = [0.0; 6];
    cy[y] = 2.0 * f22 / V;
    cy[phi] = 2.0 * f22 * R0 / V;
    ky[psi] = -2.0 * f22;
    cy[psi] = 2.0 * f23 / V;
    ky[y] = 2.0 * k_h * a * LAM;
    ky[phi] = -2.0 * k_h * a * B0 + 2.0 * n0 * LAM.cos();
    for j in 0..6 {
        k[(y, j)] = ky[j];
        c[(y, j)] = cy[j];
    }
    k[(z, z)] = 2.0 * k_h * LAM.cos();
    // Roll: -F_phi = -2 b0 k_H cos lam D + 2 b0 N0 sin lam phi + r0 (-F_y).
    for j in 0..6 {
        k[(phi, j)] = R0 * ky[j];
        c[(phi, j)] = R0 * cy[j];
    }
    k[(phi, y)] += -2.0 * B0 * k_h * LAM.cos() * LAM;
    k[(phi, phi)] += 2.0 * B0 * k_h * LAM.cos() * B0 + 2.0 * B0 * n0 * LAM.sin();
    // Yaw: -F_psi.
    let e33 = 8.0 / 3.0 * k_h * f33 * LAM / (n0 * R0);
    k[(psi, y)] = 2.0 * f11 * B0 * LAM / R0 - e33 * LAM;
    k[(psi, phi)] = e33 * B0;
    k[(psi, psi)] = 2.0 * f23;
    c[(psi, psi)] = 2.0 * f11 * B0 * B0 / V + 2.0 * f33 / V;
    c[(psi, y)] = -2.0 * f23 / V;
    c[(psi, phi)] = -2.0 * f23 * R0 / V;
    (k, c)
}

fn assert_close(name: &str, model: &DMatrix<f64>, hand: &DMatrix<f64>, coords: &[String]) {
    let scale = hand.iter().fold(0.0f64, |s, x| s.max(x.abs()));
    for i in 0..6 {
        for j in 0..6 {
            let (a, b) = (model[(i, j)], hand[(i, j)]);
            assert!(
                (a - b).abs() <= 1e-6 * b.abs() + 1e-10 * scale,
                "{name}[{}, {}]: linearisation {a:e}, by hand {b:e}",
                coords[i],
                coords[j]
            );
        }
    }
}

#[test]
fn the_linearisation_is_the_linear_wheelset_written_by_hand() {
    for e in [E0, 1e3 * E0] {
        let sys = system(e);
        let coords = sys.coordinates().to_vec();
        assert_eq!(coords, ["w.x", "w.y", "w.z", "w.rx", "w.ry", "w.rz"]);
        let lin = linearize(&sys);
        let (k, c) = by_hand(e);
        assert_close("K", &lin.k, &k, &coords);
        assert_close("C", &lin.c, &c, &coords);
        let inertia = [M_W, M_W, M_W, 700.0, 123.0, 700.0];
        assert_close(
            "M",
            &lin.m,
            &DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&inertia)),
            &coords,
        );
    }
}

/// The lateral-yaw oscillation: oscillatory, below 10 Hz (the Hertz bounce
/// and roll are near 150 Hz), and with less than 1 % of its kinetic energy
/// in the longitudinal x-spin pair (the other slow oscillation).
fn kinematic(ms: &[Mode]) -> &Mode {
    let found: Vec<&Mode> = ms
        .iter()
        .filter(|m| {
            m.kind == ModeKind::Oscillatory
                && m.frequency_hz < 10.0
                && m.coordinate_participation[0] + m.coordinate_participation[4] < 0.01
                && m.damping_ratio.abs() < 0.5
        })
        .collect();
    assert_eq!(found.len(), 1, "one kinematic mode expected: {found:#?}");
    found[0]
}

#[test]
fn the_kinematic_oscillation_tends_to_klingels_wavelength() {
    let klingel = 2.0 * PI * (R0 * B0 / LAM).sqrt();
    let limit = klingel * (1.0 + LAM * R0 / B0).sqrt();
    let mut errors = Vec::new();
    // f11, f22 grow as E^(1/3): factors 1, 10, 100, 1000.
    for scale in [1.0, 1e3, 1e6, 1e9] {
        let sys = system(scale * E0);
        let ms = modes(&sys, &linearize(&sys)).expect("modes");
        let mode = kinematic(&ms);
        let wavelength = V / mode.frequency_hz;
        let error = (wavelength - limit).abs() / limit;
        eprintln!(
            "E x {scale:e}: wavelength {wavelength:.4} m (limit {limit:.4}, Klingel {klingel:.4}), zeta {:.4}, error {error:.2e}",
            mode.damping_ratio
        );
        // A free wheelset hunts: its kinematic mode is unstable.
        assert!(
            mode.eigenvalue[0] > 0.0,
            "E x {scale:e}: {:?}",
            mode.eigenvalue
        );
        errors.push((wavelength, error));
    }
    // The error falls with the creep coefficients (about 1/f: 1e-2, 2e-4,
    // 2e-5) down to the floor of the Hertz springs' compliance (phi is
    // lam y / b0 only up to N / k_H), 2e-5.
    assert!(errors[0].1 > 10.0 * errors[1].1, "{errors:?}");
    assert!(errors[1].1 > errors[2].1, "{errors:?}");
    for &(wavelength, error) in &errors[2..] {
        assert!(
            error < 5e-5,
            "large-creep wavelength off the limit: {errors:?}"
        );
        // Against Klingel's own formula: off by the roll-rate factor only.
        let off = wavelength / klingel - 1.0;
        assert!(
            (off - ((1.0 + LAM * R0 / B0).sqrt() - 1.0)).abs() < 1e-4,
            "{wavelength} m vs Klingel's {klingel} m"
        );
    }
}
