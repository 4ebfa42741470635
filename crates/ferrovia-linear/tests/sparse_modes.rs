//! Shift-invert Arnoldi on the sparse linearisation against the dense
//! eigensolver on A (an independent algorithm: faer's QR iteration on the
//! full 2n x 2n matrix): the freight train of models/freight-train.yaml
//! with a few wagons, every eigenvalue nearest the shift; and the chain of
//! masses and springs, whose frequencies are known exactly, below a
//! frequency limit.

mod support;

use std::f64::consts::PI;
use std::path::Path;

use ferrovia_eom::System;
use ferrovia_linear::{ModeKind, SparseOptions, modes, sparse_modes};

fn train(n_wagons: usize) -> System {
    let path = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../models/freight-train.yaml"
    ));
    let loaded = ferrovia_model::load_file(path).unwrap_or_else(|r| panic!("{}", r.render()));
    let (model, _) = ferrovia_model::compile(&loaded, &[("n_wagons".into(), n_wagons as f64)])
        .unwrap_or_else(|r| panic!("{}", r.render()));
    System::new(&model).expect("system")
}

#[test]
fn sparse_modes_of_a_short_train_match_the_dense_ones() {
    // At rest, q = 0: the train's static equilibrium on even track.
    let sys = train(4);
    let n = sys.n();
    let (q, qd) = (vec![0.0; n], vec![0.0; n]);
    let mut lw = sys.linear_workspace().expect("dense workspace");
    let dense_lin = sys.linearize(&mut lw, 0.0, &q, &qd).expect("dense").clone();
    let dense = modes(&sys, &dense_lin).expect("dense modes");
    let mut slw = sys.sparse_linear_workspace().expect("sparse workspace");
    let lin = sys
        .linearize_sparse(&mut slw, 0.0, &q, &qd)
        .expect("sparse");
    let opts = SparseOptions {
        count: 20,
        ..SparseOptions::default()
    };
    assert!(
        2 * opts.count < 2 * n,
        "a real subset: {} of {}",
        opts.count,
        2 * n
    );
    let sparse = sparse_modes(&sys, lin, &opts).expect("sparse modes");
    // 20 eigenvalues: between 10 (all in pairs) and 20 (all real) modes.
    assert!((10..=20).contains(&sparse.len()), "{} modes", sparse.len());
    let sigma = opts.shift;
    let dist = |e: [f64; 2]| (e[0] - sigma).hypot(e[1]);
    let scale = dense
        .iter()
        .map(|m| m.eigenvalue[0].hypot(m.eigenvalue[1]))
        .fold(1.0, f64::max);
    // Rigid eigenvalues are multiple and defective: about sqrt(eps) accuracy.
    let tol = |e: [f64; 2]| {
        if e[0].hypot(e[1]) < 1e-6 {
            1e-6
        } else {
            1e-9 * scale
        }
    };
    let gap = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]);
    // Every sparse mode is a dense one, of the same kind and damping.
    for m in &sparse {
        let same = dense
            .iter()
            .find(|d| gap(d.eigenvalue, m.eigenvalue) < tol(d.eigenvalue))
            .unwrap_or_else(|| panic!("sparse eigenvalue {:?} is not a dense one", m.eigenvalue));
        assert_eq!(same.kind, m.kind, "{:?}", m.eigenvalue);
        if m.kind != ModeKind::Rigid {
            assert!((same.damping_ratio - m.damping_ratio).abs() < 1e-9);
        }
    }
    // And every dense eigenvalue nearer the shift than the farthest sparse
    // one is among them: the sparse ones are the nearest.
    let far = sparse
        .iter()
        .map(|m| dist(m.eigenvalue))
        .fold(0.0, f64::max);
    let inside: Vec<&ferrovia_linear::Mode> = dense
        .iter()
        .filter(|d| dist(d.eigenvalue) < far * (1.0 - 1e-9))
        .collect();
    assert!(
        inside.len() >= opts.count / 2 - 1,
        "{} inside",
        inside.len()
    );
    // As often as they occur: the four identical wagons repeat every
    // eigenvalue of the wagon (rigid ones aside, whose dense
    // multiplicities are blurred by their Jordan blocks).
    for d in &inside {
        let near = |e: &[f64; 2]| gap(d.eigenvalue, *e) < tol(d.eigenvalue);
        let found = sparse.iter().filter(|m| near(&m.eigenvalue)).count();
        let want = inside.iter().filter(|e| near(&e.eigenvalue)).count();
        assert!(
            found >= 1,
            "dense eigenvalue {:?} missing from the sparse modes",
            d.eigenvalue
        );
        if d.kind != ModeKind::Rigid {
            assert_eq!(found, want, "multiplicity of {:?}", d.eigenvalue);
        }
    }
}

#[test]
fn below_a_frequency_the_chain_has_its_exact_modes() {
    let (m, k, n) = (5.0f64, 2.0e4f64, 40usize);
    let text = support::chain_model(m, k, n);
    let loaded =
        ferrovia_model::load_str("chain.yaml", &text).unwrap_or_else(|r| panic!("{}", r.render()));
    let (model, _) =
        ferrovia_model::compile(&loaded, &[]).unwrap_or_else(|r| panic!("{}", r.render()));
    let sys = System::new(&model).expect("system");
    let mut slw = sys.sparse_linear_workspace().expect("sparse workspace");
    let lin = sys
        .linearize_sparse(&mut slw, 0.0, &vec![0.0; n], &vec![0.0; n])
        .expect("sparse");
    let omega = |j: usize| 2.0 * (k / m).sqrt() * (j as f64 * PI / (2.0 * (n + 1) as f64)).sin();
    // Between the 10th and 11th frequency.
    let below = 0.5 * (omega(10) + omega(11)) / (2.0 * PI);
    let opts = SparseOptions {
        count: 4,
        below_hz: Some(below),
        ..SparseOptions::default()
    };
    let ms = sparse_modes(&sys, lin, &opts).expect("sparse modes");
    assert_eq!(
        ms.len(),
        10,
        "{:?}",
        ms.iter().map(|m| m.frequency_hz).collect::<Vec<_>>()
    );
    for (j, mode) in ms.iter().enumerate() {
        let f = omega(j + 1) / (2.0 * PI);
        assert_eq!(mode.kind, ModeKind::Oscillatory);
        assert!(
            (mode.frequency_hz - f).abs() < 1e-9 * f,
            "mode {j}: {} vs {f}",
            mode.frequency_hz
        );
    }
}
