//! `System::trace` records exactly what `System::evaluate` computes.
//!
//! The recorded graph is evaluated by its own interpreter
//! (`Graph::tape`, which shares nothing with the builder but the
//! expression arena) and compared with the builder's numbers: M, F and
//! every element output after the solve (the rigid-contact normal forces
//! need q''). Models: the two-axle wagon at the spec's states S0 and S1 and
//! at random states on a harmonic track, and random models of
//! `generic_support` (planar, spatial and non-linear map joints, springs
//! and point-to-point elements, random gravity).

mod generic_support;

use ferrovia_eom::{System, Trace};
use generic_support::{build, model_draw, state};
use proptest::prelude::*;

/// Largest |a - b| / (|a| + |b| + floor) over M, F and the outputs; the
/// floor (1e-3 of the largest value) covers quantities that are sums of
/// cancelling terms, such as F at rest (weights against preloads): a
/// residual of a few newtons left from terms of 1e5 N carries their
/// rounding, a few ulps of the largest value, so with the 1e-12 bound the
/// absolute tolerance is 1e-15 of the largest value. (With a 1e-6 floor a
/// state was found where F_z2 = -1.9 N differed by 7e-12 N, 0.05 ulp of its
/// 1e5 N terms; its seed is kept in trace.proptest-regressions.)
fn mismatch(system: &System, trace: &Trace, t: f64, q: &[f64], qd: &[f64]) -> f64 {
    let n = system.n();
    let mut ws = system.workspace();
    system.accelerations(&mut ws, t, q, qd).expect("solves");
    let roots: Vec<_> = trace
        .m
        .iter()
        .chain(&trace.f)
        .chain(&trace.outputs)
        .copied()
        .collect();
    let tape = trace.graph.tape(&roots);
    let mut vars = vec![0.0; 3 * n + 1];
    vars[..n].copy_from_slice(q);
    vars[n] = t;
    vars[n + 1..2 * n + 1].copy_from_slice(qd);
    vars[2 * n + 1..].copy_from_slice(ws.qdd.as_slice());
    let mut buf = tape.buffer();
    tape.eval(&vars, &ferrovia_expr::NoUserFunctions, &mut buf);
    let traced = |k: usize| buf[tape.root(k)];
    let mut expected = Vec::with_capacity(roots.len());
    for i in 0..n {
        for j in 0..n {
            expected.push(ws.m[(i, j)]);
        }
    }
    expected.extend_from_slice(ws.f.as_slice());
    for (_, quantities) in system.forces(&ws) {
        expected.extend(quantities.iter().map(|(_, v)| *v));
    }
    assert_eq!(expected.len(), roots.len(), "one traced value per number");
    let scale = expected.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    (0..roots.len())
        .map(|k| {
            let (a, b) = (traced(k), expected[k]);
            assert!(a.is_finite(), "traced value {k} is {a}");
            (a - b).abs() / (a.abs() + b.abs() + 1e-3 * scale)
        })
        .fold(0.0, f64::max)
}

fn wagon(zeta_amp: f64) -> System {
    let path = std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../models/two-axle-wagon.yaml"
    ));
    let (model, _) = ferrovia_model::load_model(path, &[("zeta_amp".into(), zeta_amp)])
        .unwrap_or_else(|r| panic!("{}", r.render()));
    System::new(&model).expect("system")
}

const S1_Q: [f64; 7] = [1.3, 0.002, -0.001, 0.0005, -0.0003, 0.0, 0.0];
const S1_QD: [f64; 7] = [
    27.78,
    0.01,
    -0.008,
    0.012,
    -0.005,
    27.70 / 0.46,
    27.70 / 0.455,
];

#[test]
fn the_wagon_trace_is_the_builder_at_s0_and_s1() {
    let system = wagon(0.002);
    let trace = system.trace().expect("the wagon traces");
    assert_eq!(trace.m.len(), 49);
    assert_eq!(trace.coordinates, system.coordinates());
    let s0 = mismatch(&system, &trace, 0.0, &[0.0; 7], &[0.0; 7]);
    let s1 = mismatch(&system, &trace, 5.0, &S1_Q, &S1_QD);
    assert!(s0 < 1e-12 && s1 < 1e-12, "S0 {s0:e}, S1 {s1:e}");
    // Structural zeros fold away: far fewer live nodes than the builder's
    // dense loops would touch (7 x 7 M, 30 Jacobian components per body).
    let roots: Vec<_> = trace.m.iter().chain(&trace.f).copied().collect();
    let live = trace.graph.live(&roots).iter().filter(|l| **l).count();
    eprintln!(
        "wagon: {live} live nodes for M and F ({} recorded)",
        trace.graph.len()
    );
    assert!(live < 600, "{live} live nodes for M and F");
}

fn train(n_wagons: f64) -> System {
    let path = std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../models/freight-train.yaml"
    ));
    let (model, _) = ferrovia_model::load_model(path, &[("n_wagons".into(), n_wagons)])
        .unwrap_or_else(|r| panic!("{}", r.render()));
    System::new(&model).expect("system")
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Couplers in slack, engaged in tension and in compression, past the
    /// knee (slack 10 mm): relative displacements of +-40 mm between wagons.
    #[test]
    fn the_train_trace_is_the_builder(
        q in prop::collection::vec(-0.04f64..0.04, 21),
        qd in prop::collection::vec(-0.5f64..0.5, 21),
        t in 0.0f64..5.0,
    ) {
        let system = train(3.0);
        let trace = system.trace().expect("the train traces");
        let n = system.n();
        prop_assert_eq!(n, 21);
        let mut qd = qd;
        for (i, c) in system.coordinates().iter().enumerate() {
            if c.ends_with(".x") || c == "x" {
                qd[i] += 20.0;
            }
        }
        let e = mismatch(&system, &trace, t, &q, &qd);
        prop_assert!(e < 1e-12, "mismatch {e:e}");
    }

    #[test]
    fn the_wagon_trace_is_the_builder_at_random_states(
        q in prop::collection::vec(-0.02f64..0.02, 7),
        qd in prop::collection::vec(-2.0f64..2.0, 7),
        t in 0.0f64..20.0,
        x in 0.0f64..500.0,
        v in 1.0f64..40.0,
    ) {
        let system = wagon(0.002);
        let trace = system.trace().expect("the wagon traces");
        let mut q = q;
        let mut qd = qd;
        q[0] = x;
        qd[0] = v;
        qd[5] += v / 0.46;
        qd[6] += v / 0.455;
        let e = mismatch(&system, &trace, t, &q, &qd);
        prop_assert!(e < 1e-12, "mismatch {e:e}");
    }

    #[test]
    fn random_models_trace_to_the_builder(draw in model_draw(), (q, qd) in state(), damped in any::<bool>()) {
        let built = build(&draw, damped);
        let system = &built.system;
        let n = system.n();
        let trace = system.trace().expect("random models trace");
        let e = mismatch(system, &trace, 0.0, &q[..n], &qd[..n]);
        prop_assert!(e < 1e-12, "mismatch {e:e}\n{}", built.yaml);
    }
}

#[test]
fn a_tree_model_is_refused_with_a_reason() {
    let yaml = r#"
version: 1
name: arm
bodies:
  - name: base
    mass: 1
    joint: { kind: tree, type: fixed }
  - name: link
    mass: 2
    inertia: { ixx: 0.02, iyy: 0.02, izz: 0.01 }
    cg: [0, 0, 0.2]
    joint: { kind: tree, parent: base, type: revolute, axis: [0, 1, 0], coordinate: q1 }
"#;
    let loaded =
        ferrovia_model::load_str("arm.yaml", yaml).unwrap_or_else(|r| panic!("{}", r.render()));
    let (model, _) =
        ferrovia_model::compile(&loaded, &[]).unwrap_or_else(|r| panic!("{}", r.render()));
    let system = System::new(&model).expect("system");
    let err = system.trace().expect_err("trees are refused");
    assert!(err.to_string().contains("tree"), "{err}");
}
