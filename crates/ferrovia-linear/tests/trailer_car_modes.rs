//! Check 5 of the trailer-car spec (/work/shared/specs/trailer-car.md) on
//! models/trailer-car.yaml with `brakes = 0` (the 42-coordinate car),
//! linearised at S0 (models/states/trailer-car-S0.json: its first 42
//! coordinates are the car's, all zero) at 300 km/h:
//!
//! - four zero eigenvalues, the wheelsets' spin perturbations beta (no force
//!   depends on a spin angle), every other eigenvalue with Re < 0;
//! - the least damped modes below 20 Hz: 17.59 Hz (3.0 %), 1.558 Hz
//!   (13.7 %), 9.27 Hz (27 %), 0.446 Hz (28.1 %); and 199.4 Hz (0.6 %), the
//!   wheelsets on the Hertz stiffness;
//! - with every bilinear damper on its C2 slope the bogie hunts above
//!   354 km/h at 4.26 Hz.
//!
//! The spec's frequencies are undamped natural frequencies |lambda|/2pi: the
//! 13.7 %-damped carbody mode has |lambda|/2pi = 1.5584 Hz but a damped
//! frequency Im lambda/2pi = 1.5437 Hz, 0.9 % lower (`Mode::frequency_hz`
//! is the damped one). Tolerances: half a unit of the spec's last digit
//! (20 % margin), tighter than 0.5 % / 1 percentage point everywhere.

use std::f64::consts::PI;
use std::path::Path;

use ferrovia_eom::System;
use ferrovia_linear::{CriticalOptions, Mode, ModeKind, critical_value, modes};

const MODEL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/trailer-car.yaml");
const S0: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../models/states/trailer-car-S0.json"
);

fn car(params: &[(&str, f64)]) -> System {
    let loaded =
        ferrovia_model::load_file(Path::new(MODEL)).unwrap_or_else(|r| panic!("{}", r.render()));
    let params: Vec<(String, f64)> = params.iter().map(|(k, v)| (k.to_string(), *v)).collect();
    let (model, _) =
        ferrovia_model::compile(&loaded, &params).unwrap_or_else(|r| panic!("{}", r.render()));
    System::new(&model).expect("system")
}

/// S0 cut to the 42 coordinates of the car without brakes, which come first
/// in the 82-coordinate order (the names are checked).
fn s0(sys: &System) -> (f64, Vec<f64>, Vec<f64>) {
    let full = car(&[]);
    let n = sys.n();
    assert_eq!(n, 42);
    assert_eq!(sys.coordinates(), &full.coordinates()[..n]);
    let text = std::fs::read_to_string(S0).expect("S0 state file");
    let json: serde_json::Value = serde_json::from_str(&text).expect("S0 json");
    let vec = |key: &str| -> Vec<f64> {
        let v: Vec<f64> = json[key]
            .as_array()
            .expect("array")
            .iter()
            .map(|x| x.as_f64().expect("number"))
            .collect();
        assert_eq!(v.len(), full.n());
        v[..n].to_vec()
    };
    (json["t"].as_f64().expect("t"), vec("q"), vec("qd"))
}

/// Undamped natural frequency |lambda|/2pi, Hz.
fn f_n(m: &Mode) -> f64 {
    m.eigenvalue[0].hypot(m.eigenvalue[1]) / (2.0 * PI)
}

/// Half a unit of the last digit of `digits` decimals, with 20 % margin.
fn half_unit(decimals: i32) -> f64 {
    0.6 * 10f64.powi(-decimals)
}

#[test]
fn the_unbraked_car_at_300_km_h_has_the_modes_of_check_5() {
    let sys = car(&[("brakes", 0.0)]);
    let (t, q, qd) = s0(&sys);
    let mut lw = sys.linear_workspace().expect("workspace");
    let lin = sys
        .linearize(&mut lw, t, &q, &qd)
        .expect("linearize")
        .clone();
    // The dampers' |v| and sign(v) sit at v = 0, on their C1 branch (the
    // select between the branches is far from its switch, |v| - v0 = -v0).
    for k in &lin.kinks {
        assert!(matches!(k.operation, "abs" | "sign"), "{k:?}");
    }
    let ms = modes(&sys, &lin).expect("modes");

    // Four zero eigenvalues: the spin angles w_i.ry enter no force.
    let count = |m: &Mode| if m.eigenvalue[1] > 0.0 { 2 } else { 1 };
    let rigid: usize = ms
        .iter()
        .filter(|m| m.kind == ModeKind::Rigid)
        .map(count)
        .sum();
    assert_eq!(
        rigid,
        4,
        "{:?}",
        ms.iter().map(|m| m.eigenvalue).collect::<Vec<_>>()
    );
    for i in 1..=4 {
        let j = sys
            .coordinates()
            .iter()
            .position(|c| *c == format!("w{i}.ry"))
            .expect("w.ry");
        assert!(
            (0..sys.n()).all(|r| lin.k[(r, j)] == 0.0),
            "K column of w{i}.ry"
        );
    }
    let total: usize = ms.iter().map(count).sum();
    assert_eq!(total, 2 * sys.n());
    // Every other eigenvalue decays.
    for m in ms.iter().filter(|m| m.kind != ModeKind::Rigid) {
        assert!(m.eigenvalue[0] < 0.0, "{:?}", m.eigenvalue);
    }

    // The least damped oscillatory modes below 20 Hz.
    let mut low: Vec<&Mode> = ms
        .iter()
        .filter(|m| m.kind == ModeKind::Oscillatory && f_n(m) < 20.0)
        .collect();
    low.sort_by(|a, b| a.damping_ratio.total_cmp(&b.damping_ratio));
    // 17.59 Hz comes twice (a pair of equal modes, the two bogies' wheelsets
    // in x with the spin): the spec lists distinct values.
    let same = |a: &Mode, b: &Mode| {
        (f_n(a) - f_n(b)).abs() < 1e-6 * f_n(a) && (a.damping_ratio - b.damping_ratio).abs() < 1e-6
    };
    assert!(same(low[0], low[1]), "{} {}", f_n(low[0]), f_n(low[1]));
    low.dedup_by(|b, a| same(a, b));
    // (f_n Hz, its decimals, zeta, its decimals) from the spec.
    let spec = [
        (17.59, 2, 0.030, 3),
        (1.558, 3, 0.137, 3),
        (9.27, 2, 0.27, 2),
        (0.446, 3, 0.281, 3),
    ];
    let mut seen = Vec::new();
    for (m, &(f, fd, zeta, zd)) in low.iter().zip(&spec) {
        eprintln!(
            "f_n {:.4} Hz (damped {:.4} Hz), zeta {:.4}: spec {f} Hz, {zeta}",
            f_n(m),
            m.frequency_hz,
            m.damping_ratio
        );
        assert!((f_n(m) - f).abs() <= half_unit(fd), "{} Hz vs {f}", f_n(m));
        assert!(
            (m.damping_ratio - zeta).abs() <= half_unit(zd),
            "{} Hz: zeta {} vs {zeta}",
            f,
            m.damping_ratio
        );
        seen.push(f);
    }
    assert_eq!(seen.len(), 4);

    // 199.4 Hz (0.6 %): one mode per wheelset on the Hertz stiffness.
    let hertz: Vec<&Mode> = ms
        .iter()
        .filter(|m| (f_n(m) - 199.4).abs() <= half_unit(1))
        .collect();
    assert_eq!(
        hertz.len(),
        4,
        "{:?}",
        hertz.iter().map(|m| f_n(m)).collect::<Vec<_>>()
    );
    for m in hertz {
        eprintln!("f_n {:.4} Hz, zeta {:.5}", f_n(m), m.damping_ratio);
        assert!((m.damping_ratio - 0.006).abs() <= half_unit(3));
        let wheelsets: f64 = m
            .participation
            .iter()
            .filter(|(b, _)| b.starts_with('w'))
            .map(|(_, s)| s)
            .sum();
        assert!(wheelsets > 0.9, "{:?}", m.participation);
    }
}

/// Every bilinear damper on its C2 slope (C1 set to C2: f_bl(v) = C2 v on
/// both branches), V as the parameter: the linear critical speed.
#[test]
fn on_the_c2_slopes_the_bogie_hunts_above_354_km_h() {
    let c2 = [("c_pz1", 6.5e3), ("c_sy1", 6.10e3), ("c_yd1", 4.995e4)];
    let analyse = |v: f64| {
        let mut params = vec![("brakes", 0.0), ("V", v)];
        params.extend_from_slice(&c2);
        let sys = car(&params);
        let n = sys.n();
        let mut lw = sys.linear_workspace()?;
        let lin = sys
            .linearize(&mut lw, 0.0, &vec![0.0; n], &vec![0.0; n])?
            .clone();
        modes(&sys, &lin)
    };
    let opts = CriticalOptions {
        from: 300.0 / 3.6,
        to: 400.0 / 3.6,
        steps: 3,
        rel_tol: 1e-3,
    };
    let result = critical_value("V", opts, analyse).expect("critical speed");
    let v = result.critical.expect("unstable within the range");
    let mode = result.mode.expect("the mode");
    eprintln!(
        "critical V = {:.3} km/h, {:.4} Hz, {:?}",
        v * 3.6,
        mode.frequency_hz,
        mode.dominant_bodies(0.9)
    );
    assert!(!result.unstable_at_start);
    // 354 km/h to its last digit, plus the bisection's 0.1 % bracket.
    assert!(
        (v * 3.6 - 354.0).abs() <= 0.5 + 1e-3 * 354.0,
        "{} km/h",
        v * 3.6
    );
    assert!(
        (mode.frequency_hz - 4.26).abs() <= half_unit(2),
        "{} Hz",
        mode.frequency_hz
    );
    // A bogie hunting: the bogie frames and their wheelsets, not the carbody.
    let bodies = mode.dominant_bodies(0.5);
    assert!(bodies.iter().any(|b| b.starts_with('b')), "{bodies:?}");
    assert!(!bodies.contains(&"cb"), "{bodies:?}");
}
