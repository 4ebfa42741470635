//! The hot path of the generic builder allocates nothing after warm-up
//! (Drake's `LimitMalloc` idea): a counting global allocator wraps the
//! system allocator and counts, per thread, every alloc, alloc_zeroed and
//! realloc while `System::evaluate`, `System::evaluate_sparse` and
//! `System::solve` run on
//!
//! - `models/two-axle-wagon.yaml` with a harmonic unevenness (zeta_amp =
//!   0.002 m), moving at 20 m/s with the brakes applied (rigid contacts,
//!   brake blocks, bearings, air drag, kinematic maps with a profile), and
//! - a 3D model: two spatial bodies and a map body with a profile moving
//!   with time, spring_dampers and point_to_point elements with damping.
//!
//! A control proves the counter sees allocations made on the same thread.

use ferrovia_alloc_count::{Counting, counted};
use ferrovia_eom::System;

#[global_allocator]
static GLOBAL: Counting = Counting;

const WAGON: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../models/two-axle-wagon.yaml"
);

fn wagon() -> System {
    let (model, _) =
        ferrovia_model::load_model(std::path::Path::new(WAGON), &[("zeta_amp".into(), 0.002)])
            .unwrap_or_else(|r| panic!("{}", r.render()));
    System::new(&model).expect("system")
}

const MODEL_3D: &str = r#"
version: 1
name: 3D body group
parameters: { V: 10 }
coordinates: [s, zc]
functions:
  zeta: { kind: harmonic, amplitude: 0.003, wavelength: 7.5, phase: 0.2 }
bodies:
  - name: A
    mass: 1200
    inertia: { ixx: 300, iyy: 500, izz: 600, ixy: 20, ixz: -15, iyz: 10 }
    cg: [0, 0, 1.0]
    joint: { kind: spatial }
  - name: B
    mass: 800
    inertia: { ixx: 200, iyy: 250, izz: 300 }
    cg: [2.5, 0.3, 1.2]
    joint: { kind: spatial }
  - name: C
    mass: 150
    inertia: { ixx: 10, iyy: 12, izz: 14 }
    cg: [1.0, 0, 0.2]
    joint: { kind: map, x: s, z: "zc - zeta(s - V*t)", ry: "0.1*sin(s) + A.ry" }
elements:
  - { name: a1, kind: spring_damper, first: { body: A, at: [1.0, 0.8, -0.4] }, second: ground, stiffness: [1.0e5, 2.0e5, 3.0e5], damping: [1.0e3, 1.0e3, 2.0e3], preload: [0, 0, 3000] }
  - { name: a2, kind: spring_damper, first: { body: A, at: [-1.0, -0.8, -0.4] }, second: ground, stiffness: [1.0e5, 2.0e5, 3.0e5], damping: [1.0e3, 1.0e3, 2.0e3], preload: [0, 0, 3000] }
  - { name: ab, kind: point_to_point, first: { body: A, at: [1.2, 0.2, 0.1] }, second: { body: B, at: [-1.0, 0, 0] }, stiffness: 5.0e5, damping: 4.0e3, preload: 100 }
  - { name: b1, kind: spring_damper, first: B, second: ground, stiffness: [5.0e4, 5.0e4, 2.0e5], damping: [500, 500, 900] }
  - { name: bc, kind: point_to_point, first: { body: B, at: [0, 0, -0.5] }, second: { body: C, at: [0.2, 0.1, 0] }, stiffness: 1.0e5, damping: 100 }
  - { name: c1, kind: spring_damper, first: C, second: ground, stiffness: [1.0e4, 0, 1.0e6], damping: [0, 0, 1.0e3] }
"#;

fn model_3d() -> System {
    let loaded =
        ferrovia_model::load_str("3d.yaml", MODEL_3D).unwrap_or_else(|r| panic!("{}", r.render()));
    let (model, _) =
        ferrovia_model::compile(&loaded, &[]).unwrap_or_else(|r| panic!("{}", r.render()));
    System::new(&model).expect("system")
}

/// A moving state of the wagon at step k: x' = 20 m/s, slipping wheels, t in the brake ramp and beyond.
fn wagon_state(k: usize) -> (f64, [f64; 7], [f64; 7]) {
    let s = k as f64;
    let t = 0.5 + 0.05 * s;
    let x = 20.0 * t;
    let q = [
        x,
        1e-3 * (0.3 * s).sin(),
        -1e-3 * (0.2 * s).cos(),
        2e-4 * s.sin(),
        1e-4 * s.cos(),
        x / 0.46,
        x / 0.455,
    ];
    let qd = [
        20.0,
        0.01 * s.cos(),
        -0.01 * s.sin(),
        0.02 * (0.5 * s).sin(),
        -0.02,
        20.0 / 0.46 - 0.3,
        20.0 / 0.455 + 0.2,
    ];
    (t, q, qd)
}

fn state_3d(n: usize, k: usize) -> (f64, Vec<f64>, Vec<f64>) {
    let s = k as f64;
    let q = (0..n).map(|i| 1e-3 * (0.7 * s + i as f64).sin()).collect();
    let qd = (0..n)
        .map(|i| 1e-1 * (0.3 * s + 2.0 * i as f64).cos())
        .collect();
    (0.01 * s, q, qd)
}

/// Allocations of `evaluate`, `evaluate_sparse`, `solve` (dense) over `steps`
/// states after one warm-up call of each.
fn count(
    sys: &System,
    steps: usize,
    state: impl Fn(usize) -> (f64, Vec<f64>, Vec<f64>),
) -> [usize; 3] {
    let mut ws = sys.workspace();
    let (t, q, qd) = state(0);
    sys.evaluate(&mut ws, t, &q, &qd).expect("evaluate");
    sys.solve(&mut ws).expect("solve");
    sys.evaluate_sparse(&mut ws, t, &q, &qd)
        .expect("evaluate_sparse");
    let states: Vec<_> = (1..=steps).map(&state).collect();
    let mut counts = [0; 3];
    let mut sum = 0.0;
    for (t, q, qd) in &states {
        let (n, _, r) = counted(|| sys.evaluate(&mut ws, *t, q, qd));
        r.expect("evaluate");
        counts[0] += n;
        let (n, _, r) = counted(|| sys.solve(&mut ws));
        r.expect("solve");
        counts[2] += n;
        sum += ws.qdd.iter().sum::<f64>();
        let (n, _, r) = counted(|| sys.evaluate_sparse(&mut ws, *t, q, qd));
        r.expect("evaluate_sparse");
        counts[1] += n;
        sum += ws.m_sparse.data().iter().sum::<f64>();
    }
    assert!(sum.is_finite());
    counts
}

#[test]
fn the_counter_sees_allocations() {
    let (n, _, v) = counted(|| std::hint::black_box(vec![1u8; 10]));
    assert_eq!(n, 1);
    drop(v);
    let (n, _, ()) = counted(|| {
        let mut v = vec![1u64]; // alloc, capacity 1
        v.push(2); // realloc
        std::hint::black_box(&v);
    });
    assert_eq!(n, 2);
    // A fresh workspace does allocate: the counter sees the builder too.
    let sys = wagon();
    let (n, _, ws) = counted(|| sys.workspace());
    drop(ws);
    assert!(n > 0);
}

#[test]
fn wagon_hot_path_does_not_allocate() {
    let sys = wagon();
    let [ev, evs, sol] = count(&sys, 200, |k| {
        let (t, q, qd) = wagon_state(k);
        (t, q.to_vec(), qd.to_vec())
    });
    assert_eq!(
        (ev, evs, sol),
        (0, 0, 0),
        "allocations over 200 calls: evaluate {ev}, evaluate_sparse {evs}, solve {sol}"
    );
}

#[test]
fn three_d_hot_path_does_not_allocate() {
    let sys = model_3d();
    let n = sys.n();
    assert_eq!(n, 14);
    let [ev, evs, sol] = count(&sys, 200, |k| state_3d(n, k));
    assert_eq!(
        (ev, evs, sol),
        (0, 0, 0),
        "allocations over 200 calls: evaluate {ev}, evaluate_sparse {evs}, solve {sol}"
    );
}

#[test]
fn accelerations_do_not_allocate() {
    let sys = wagon();
    let mut ws = sys.workspace();
    let (t, q, qd) = wagon_state(0);
    sys.accelerations(&mut ws, t, &q, &qd)
        .expect("accelerations");
    let (n, _, ()) = counted(|| {
        for k in 1..=100 {
            let (t, q, qd) = wagon_state(k);
            sys.accelerations(&mut ws, t, &q, &qd)
                .expect("accelerations");
        }
    });
    assert_eq!(n, 0, "accelerations allocated {n} times in 100 calls");
}

/// The ballasted track (flexible rails, rail points fixed and moving,
/// pads, ballast): the rails' point states, projections and elastic forces
/// allocate nothing either.
#[test]
fn track_hot_path_does_not_allocate() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../models/ballasted-track.yaml"
    );
    let (model, _) = ferrovia_model::load_model(std::path::Path::new(path), &[])
        .unwrap_or_else(|r| panic!("{}", r.render()));
    let sys = System::new(&model).expect("system");
    let n = sys.n();
    assert_eq!(n, 80);
    // The moving loads (83.3 m/s from X = 0) stay on the 6 m rails.
    let [ev, evs, sol] = count(&sys, 50, |k| {
        let (_, q, qd) = state_3d(n, k);
        (1e-3 * k as f64, q, qd)
    });
    assert_eq!(
        (ev, evs, sol),
        (0, 0, 0),
        "allocations over 50 calls: evaluate {ev}, evaluate_sparse {evs}, solve {sol}"
    );
}
