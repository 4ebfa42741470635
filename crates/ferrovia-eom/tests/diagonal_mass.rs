//! A mass matrix that is diagonal at every state is found once when the
//! system is built, and the sparse solve divides (x_i = F_i / m_ii) instead
//! of factoring: the trailer car (bodies at their centres of mass on
//! principal axes, small displacements; 82 coordinates, the sparse path).
//! Checked against the dense path's LU (faer, an independent solver) and
//! the residual M q'' - F; a model whose M couples coordinates keeps the
//! factorization; a zero diagonal entry is still reported singular.

use ferrovia_eom::{EomError, System};

fn system(path: &str, sets: &[(&str, f64)]) -> System {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    let sets: Vec<(String, f64)> = sets.iter().map(|(k, v)| (k.to_string(), *v)).collect();
    let (model, _) =
        ferrovia_model::load_model(&path, &sets).unwrap_or_else(|r| panic!("{}", r.render()));
    System::new(&model).expect("system")
}

fn system_str(text: &str) -> System {
    let loaded =
        ferrovia_model::load_str("kind.yaml", text).unwrap_or_else(|r| panic!("{}", r.render()));
    let (model, _) =
        ferrovia_model::compile(&loaded, &[]).unwrap_or_else(|r| panic!("{}", r.render()));
    System::new(&model).expect("system")
}

/// A state off equilibrium: every coordinate displaced and moving a little.
fn state(n: usize) -> (Vec<f64>, Vec<f64>) {
    let q = (0..n).map(|i| 1e-4 * ((i as f64) * 0.7).sin()).collect();
    let qd = (0..n).map(|i| 1e-3 * ((i as f64) * 1.3).cos()).collect();
    (q, qd)
}

#[test]
fn the_trailer_car_solves_as_a_diagonal_and_agrees_with_the_dense_lu() {
    let sys = system("../../models/trailer-car.yaml", &[]);
    let n = sys.n();
    assert_eq!(n, 82);
    assert!(sys.has_diagonal_mass());
    let (q, qd) = state(n);
    let t = 0.37;
    let mut sparse = sys.sparse_workspace();
    sys.evaluate_sparse(&mut sparse, t, &q, &qd)
        .expect("evaluates");
    sys.solve_sparse(&mut sparse).expect("solves");
    let mut dense = sys.workspace();
    sys.accelerations(&mut dense, t, &q, &qd)
        .expect("dense solve");
    let scale = dense.qdd.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(scale > 0.0);
    for i in 0..n {
        let (a, b) = (sparse.qdd[i], dense.qdd[i]);
        assert!(
            (a - b).abs() <= 1e-12 * scale,
            "q''[{i}] = {a} (diagonal) vs {b} (dense LU)"
        );
    }
    // The residual M q'' - F on the sparse entries of M, row by row, and
    // the diagonal the division read: every off-diagonal entry is zero.
    let m = &sparse.m_sparse;
    for (i, row) in m.outer_iterator().enumerate() {
        let mut r = -sparse.f[i];
        for (j, &v) in row.iter() {
            if j != i {
                assert_eq!(v, 0.0, "M[{i}][{j}]");
            }
            r += v * sparse.qdd[j];
        }
        assert!(
            r.abs() <= 1e-15 * sparse.f[i].abs().max(1e-300),
            "row {i}: residual {r}"
        );
    }
}

/// Two bodies on two coordinates, one of them moved by both (x + y): M
/// couples x and y, so the solve keeps its factorization, and agrees with
/// the dense LU.
#[test]
fn a_coupled_mass_matrix_is_not_taken_for_a_diagonal() {
    let sys = system_str(
        r#"
version: 1
name: coupled
coordinates: [x, y]
bodies:
  - name: a
    mass: 100
    inertia: { ixx: 10, iyy: 20, izz: 30 }
    joint: { kind: map, x: x, y: y }
  - name: b
    mass: 50
    inertia: { ixx: 1, iyy: 2, izz: 3 }
    joint: { kind: map, x: "x + y", z: "0.1 * x" }
"#,
    );
    assert!(!sys.has_diagonal_mass());
    let (q, qd) = state(2);
    let mut sparse = sys.sparse_workspace();
    sys.evaluate_sparse(&mut sparse, 0.0, &q, &qd)
        .expect("evaluates");
    sys.solve_sparse(&mut sparse).expect("solves");
    let mut dense = sys.workspace();
    sys.accelerations(&mut dense, 0.0, &q, &qd)
        .expect("dense solve");
    assert!(dense.qdd.iter().any(|v| *v != 0.0), "gravity on z moves x");
    for i in 0..2 {
        assert!((sparse.qdd[i] - dense.qdd[i]).abs() <= 1e-12 * dense.qdd[i].abs());
    }
}

/// A zero, NaN or infinite m_ii (models refuse a coordinate without mass,
/// so the entry is set in the workspace, where compiled code writes M):
/// the division reports M singular at the evaluation's time, as the
/// factorization did, and a finite M again solves.
#[test]
fn a_zero_or_non_finite_diagonal_entry_is_singular() {
    let sys = system("../../models/trailer-car.yaml", &[]);
    let (q, qd) = state(sys.n());
    let mut ws = sys.sparse_workspace();
    let t = 0.25;
    sys.evaluate_sparse(&mut ws, t, &q, &qd).expect("evaluates");
    let i = 17;
    let slot = ws.m_sparse.nnz_index(i, i).expect("diagonal entry").0;
    let kept = ws.m_sparse.data()[slot];
    for bad in [0.0, f64::NAN, f64::INFINITY] {
        ws.m_sparse.data_mut()[slot] = bad;
        match sys.solve_sparse(&mut ws) {
            Err(EomError::Singular { t: at }) => assert_eq!(at, t),
            other => panic!("m_ii = {bad}: expected a singular M, got {other:?}"),
        }
    }
    ws.m_sparse.data_mut()[slot] = kept;
    sys.solve_sparse(&mut ws).expect("solves again");
    assert_eq!(ws.qdd[i], ws.f[i] / kept);
}
