//! The sparse path on `models/freight-train.yaml`: the pattern and the
//! symbolic LU are built once, so after warm-up neither
//! `System::evaluate_sparse` nor `System::solve_sparse` allocates (counting
//! global allocator, as in `alloc_counting.rs`); the sparse-only workspace
//! has no dense n x n buffers; and sparse q'' equals the dense one.

use ferrovia_alloc_count::{Counting, counted};
use ferrovia_eom::{EomError, System};

#[global_allocator]
static GLOBAL: Counting = Counting;

fn train(n_wagons: usize) -> System {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/freight-train.yaml");
    let (model, _) = ferrovia_model::load_model(&path, &[("n_wagons".into(), n_wagons as f64)])
        .unwrap_or_else(|r| panic!("{}", r.render()));
    System::new(&model).expect("system")
}

/// A braking state with the couplers engaged: wagons at different
/// positions and speeds, wheels slipping a little.
fn state(system: &System) -> (Vec<f64>, Vec<f64>) {
    let n = system.n();
    let (mut q, mut qd) = (vec![0.0; n], vec![0.0; n]);
    for (i, c) in system.coordinates().iter().enumerate() {
        let w: f64 = c[5..c.find('.').unwrap_or(6)].parse().unwrap_or(1.0);
        match &c[c.find('.').map_or(0, |k| k + 1)..] {
            "x" => {
                q[i] = 0.02 * (w * 1.7).sin();
                qd[i] = 20.0 + 0.1 * w.cos();
            }
            "phik1" => qd[i] = 19.9 / 0.46,
            "phik2" => qd[i] = 19.9 / 0.455,
            _ => {
                q[i] = 1e-4 * (w + i as f64).sin();
                qd[i] = 1e-3 * (w - i as f64).cos();
            }
        }
    }
    (q, qd)
}

#[test]
fn sparse_evaluate_and_solve_allocate_nothing_after_warm_up() {
    let system = train(10);
    let (q, qd) = state(&system);
    let mut ws = system.sparse_workspace();
    system
        .evaluate_sparse(&mut ws, 5.0, &q, &qd)
        .expect("evaluates");
    system.solve_sparse(&mut ws).expect("solves"); // warm-up: faer sizes its numeric LU
    for k in 0..5 {
        let t = 5.0 + k as f64 * 0.1;
        let (n, _, r) = counted(|| {
            system.evaluate_sparse(&mut ws, t, &q, &qd)?;
            system.solve_sparse(&mut ws)
        });
        r.expect("solves");
        assert_eq!(n, 0, "allocations in evaluate_sparse + solve_sparse");
    }
    // Control: the counter sees this thread's allocations.
    let (n, _, v) = counted(|| vec![1u8; 64]);
    assert!(n >= 1 && v.len() == 64);
}

#[test]
fn sparse_equals_dense_on_a_train() {
    let system = train(4);
    let (q, qd) = state(&system);
    let mut dense = system.workspace();
    system
        .accelerations(&mut dense, 5.0, &q, &qd)
        .expect("dense");
    let mut sparse = system.sparse_workspace();
    system
        .evaluate_sparse(&mut sparse, 5.0, &q, &qd)
        .expect("sparse");
    system.solve_sparse(&mut sparse).expect("sparse solve");
    let scale = dense.qdd.amax();
    for ((name, d), s) in system.coordinates().iter().zip(&dense.qdd).zip(&sparse.qdd) {
        assert!((d - s).abs() <= 1e-9 * scale, "{name}: {d} vs {s}");
    }
    // The couplers are engaged in this state, and they are in F.
    let c = system
        .force(&sparse, "coupler1", "force")
        .expect("coupler1");
    assert!(c.abs() > 1.0, "coupler1 force {c}");
    // A sparse-only workspace refuses the dense path instead of panicking.
    assert!(matches!(
        system.evaluate(&mut sparse, 5.0, &q, &qd),
        Err(EomError::SparseWorkspace)
    ));
}

#[test]
fn sparse_workspace_memory_is_linear_in_the_train_length() {
    // Live bytes of the system and its sparse workspace per wagon (what
    // stays allocated once both are built): the same for 10 and 100 wagons
    // when memory is linear. A dense workspace alone would hold 2 n^2
    // doubles: 0.9 MB per wagon at 100 wagons.
    let per_wagon = |n: usize| {
        let (_, bytes, (s, w)) = counted(|| {
            let s = train(n);
            let w = s.sparse_workspace();
            (s, w)
        });
        drop((s, w));
        bytes as f64 / n as f64
    };
    let (b10, b100) = (per_wagon(10), per_wagon(100));
    assert!(
        b100 < 1.5 * b10,
        "bytes per wagon {b10:.0} (10 wagons) vs {b100:.0} (100 wagons)"
    );
}

/// With every coupler inside its slack the wagons do not interact: each
/// wagon's rows of M and F are those of a lone wagon (the same model with
/// `n_wagons = 1`) at its own state, at the time its brake signal has
/// reached (wagon i's block force ramp starts (i-1) lob/c_brake later).
/// Thirty wagons are 150 bodies, three blocks of the evaluation order, so
/// two wagons straddle a block boundary.
#[test]
fn a_train_in_its_slack_is_its_wagons_one_by_one() {
    let (n_wagons, t) = (30usize, 3.0);
    let (lob, c_brake) = (14.0, 250.0);
    let system = train(n_wagons);
    let lone = train(1);
    let n = system.n();
    let index = |s: &System, name: &str| {
        s.coordinates()
            .iter()
            .position(|c| c == name)
            .unwrap_or_else(|| panic!("coordinate {name}"))
    };
    let local = ["x", "z1", "z2", "zk1", "zk2", "phik1", "phik2"];
    // Wagon i's state: x within +-4 mm of its neighbours (slack 10 mm),
    // millimetre vertical motion, rolling at about 20 m/s with some slip.
    let state_of = |i: usize| -> ([f64; 7], [f64; 7]) {
        let w = i as f64;
        let q = [
            0.004 * (1.3 * w).sin(),
            1e-3 * (0.7 * w).cos(),
            -8e-4 * (0.4 * w).sin(),
            5e-4 * (w + 0.3).sin(),
            -3e-4 * (w - 0.2).cos(),
            0.1 * w,
            -0.05 * w,
        ];
        let v = 20.0 + 0.2 * (0.9 * w).cos();
        let qd = [
            v,
            0.01 * (w + 1.0).sin(),
            -0.008 * w.cos(),
            0.012 * (2.0 * w).sin(),
            -0.005 * (w + 0.5).cos(),
            (v + 0.05 * w.sin()) / 0.46,
            (v - 0.04 * w.cos()) / 0.455,
        ];
        (q, qd)
    };
    let (mut q, mut qd) = (vec![0.0; n], vec![0.0; n]);
    for i in 1..=n_wagons {
        let (ql, qdl) = state_of(i);
        for (k, c) in local.iter().enumerate() {
            let at = index(&system, &format!("wagon{i}.{c}"));
            q[at] = ql[k];
            qd[at] = qdl[k];
        }
    }
    let mut ws = system.sparse_workspace();
    system.evaluate_sparse(&mut ws, t, &q, &qd).expect("train");
    for i in 1..n_wagons {
        let f = system.force(&ws, &format!("coupler{i}"), "force");
        assert_eq!(f, Some(0.0), "coupler{i} is in its slack");
    }
    let mut lone_ws = lone.sparse_workspace();
    for i in 1..=n_wagons {
        let (ql, qdl) = state_of(i);
        let mut q1 = vec![0.0; 7];
        let mut qd1 = vec![0.0; 7];
        for (k, c) in local.iter().enumerate() {
            let at = index(&lone, &format!("wagon1.{c}"));
            q1[at] = ql[k];
            qd1[at] = qdl[k];
        }
        let t_i = t - (i - 1) as f64 * lob / c_brake;
        lone.evaluate_sparse(&mut lone_ws, t_i, &q1, &qd1)
            .expect("lone wagon");
        let rows: Vec<usize> = local
            .iter()
            .map(|c| index(&system, &format!("wagon{i}.{c}")))
            .collect();
        let lone_rows: Vec<usize> = local
            .iter()
            .map(|c| index(&lone, &format!("wagon1.{c}")))
            .collect();
        let scale = lone_ws.f.amax();
        for (a, &r) in rows.iter().enumerate() {
            let (got, want) = (ws.f[r], lone_ws.f[lone_rows[a]]);
            assert!(
                (got - want).abs() <= 1e-12 * scale,
                "wagon {i}, F[{}]: {got} vs {want}",
                local[a]
            );
            for (b, &c) in rows.iter().enumerate() {
                let got = ws.m_sparse.get(r, c).copied().unwrap_or(0.0);
                let want = lone_ws
                    .m_sparse
                    .get(lone_rows[a], lone_rows[b])
                    .copied()
                    .unwrap_or(0.0);
                assert!(
                    (got - want).abs() <= 1e-12 * (1.0 + want.abs()),
                    "wagon {i}, M[{}, {}]: {got} vs {want}",
                    local[a],
                    local[b]
                );
            }
        }
    }
}
