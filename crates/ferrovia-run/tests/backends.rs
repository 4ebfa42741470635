//! The compiled back end (the trace compiled to native code) against the
//! interpreted builder, end to end: the same scenario gives the same time
//! series, and the choice `Auto` makes is the documented one.

use std::path::{Path, PathBuf};

use ferrovia_model::Model;
use ferrovia_model::scenario::{IntegratorKind, Scenario};
use ferrovia_run::{Backend, EomProblem, RunError, RunOptions, RunSummary, run};
use ferrovia_sim::SecondOrder;
use proptest::prelude::*;

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
}

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ferrovia-backends-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn scenario(path: &str, sets: &[(&str, f64)], name: Option<&str>) -> (Model, Scenario) {
    let loaded = ferrovia_model::load_file(&repo(path))
        .map_err(|r| r.render())
        .expect("model loads");
    let sets: Vec<(String, f64)> = sets.iter().map(|(k, v)| (k.to_string(), *v)).collect();
    let (model, sc, _) = ferrovia_model::compile_scenario(&loaded, &sets, name)
        .map_err(|r| r.render())
        .expect("scenario compiles");
    (model, sc)
}

fn run_with(
    model: &Model,
    sc: &Scenario,
    backend: Backend,
    integrator: IntegratorKind,
    t_end: Option<f64>,
    tag: &str,
) -> Result<(RunSummary, PathBuf), RunError> {
    let dir = out_dir(tag);
    let opts = RunOptions {
        out_dir: dir.clone(),
        integrator: Some(integrator),
        t_end,
        plots: false,
        backend,
        ..RunOptions::default()
    };
    run(model, sc, &opts).map(|s| (s, dir))
}

fn rows(dir: &Path) -> Vec<Vec<f64>> {
    let mut r = csv::Reader::from_path(dir.join("timeseries.csv")).expect("csv");
    r.records()
        .map(|rec| {
            rec.expect("row")
                .iter()
                .map(|x| x.parse().expect("number"))
                .collect()
        })
        .collect()
}

/// Two runs' time series agree: as many rows, each value within 1e-7 of
/// its channel's range (channels range from 1e-6 m displacements to 1e5 N
/// forces).
fn assert_same_series(tag: &str, a: &Path, b: &Path) {
    let (ra, rb) = (rows(a), rows(b));
    assert_eq!(ra.len(), rb.len(), "{tag}");
    assert!(ra.len() > 10, "{tag}: {} rows", ra.len());
    for (k, (x, y)) in ra.iter().zip(&rb).enumerate() {
        for (j, (u, v)) in x.iter().zip(y).enumerate() {
            let scale = ra.iter().map(|r| r[j].abs()).fold(0.0, f64::max).max(1e-12);
            assert!(
                (u - v).abs() <= 1e-7 * scale,
                "{tag}: row {k}, column {j}: {u} vs {v}"
            );
        }
    }
}

/// The stop-braking run on the uneven track, with RK4 and with the
/// adaptive Dormand-Prince: both back ends give one time series (the same
/// formulas evaluated in another order: round-off only) and one stop.
/// The track is a sampled random profile, which the compiled code calls
/// back into (`Functions::call_orders`) at every evaluation.
#[test]
fn compiled_and_interpreted_runs_agree() {
    let (model, sc) = scenario("models/two-axle-wagon.yaml", &[], Some("stop-braking"));
    // compile_scenario has put the scenario's functions into the model.
    let system = ferrovia_eom::System::new(&model).expect("system");
    let code = ferrovia_codegen::emit_rust(
        &ferrovia_codegen::CodegenInput::from(&system.trace().expect("traces")),
        &ferrovia_codegen::Options::default(),
    )
    .expect("emits");
    assert!(
        code.contains("user.call_orders("),
        "the profile is a user function"
    );
    for (integrator, t_end) in [
        (IntegratorKind::Rk4, None),
        (IntegratorKind::Dopri5, Some(6.0)),
    ] {
        let tag = format!("{integrator:?}");
        let (a, da) = run_with(&model, &sc, Backend::Interpreted, integrator, t_end, &tag)
            .expect("interpreted run");
        let (b, db) = run_with(
            &model,
            &sc,
            Backend::Compiled,
            integrator,
            t_end,
            &format!("{tag}-c"),
        )
        .expect("compiled run");
        assert_eq!((a.backend, b.backend), ("interpreted", "compiled"));
        assert!(b.compile_time_s.is_some_and(|s| s > 0.0));
        assert_eq!(a.end.reason, b.end.reason, "{tag}");
        assert_eq!(a.steps, b.steps, "{tag}");
        if let (Some(x), Some(y)) = (a.stop_distance_m, b.stop_distance_m) {
            assert!((x - y).abs() <= 1e-9 * x, "{tag}: stop {x} vs {y}");
        }
        assert_same_series(&tag, &da, &db);
    }
}

/// The 10-wagon train (70 coordinates: the sparse path) stepped over its
/// compiled sparse M and F gives the interpreter's time series.
#[test]
fn compiled_and_interpreted_sparse_train_runs_agree() {
    let (model, sc) = scenario("models/freight-train.yaml", &[], None);
    let t_end = Some(1.0);
    let (a, da) = run_with(
        &model,
        &sc,
        Backend::Interpreted,
        IntegratorKind::Rk4,
        t_end,
        "train",
    )
    .expect("interpreted run");
    let (b, db) = run_with(
        &model,
        &sc,
        Backend::Auto,
        IntegratorKind::Rk4,
        t_end,
        "train-c",
    )
    .expect("compiled run");
    assert!(a.sparse && b.sparse, "the train runs sparse");
    assert_eq!((a.backend, b.backend), ("interpreted", "compiled"));
    assert_eq!((a.end.reason, a.steps), (b.end.reason, b.steps));
    assert_same_series("train", &da, &db);
}

#[test]
fn auto_compiles_dense_traceable_models() {
    let (model, sc) = scenario("models/two-axle-wagon.yaml", &[], Some("stop-braking"));
    let (s, _) = run_with(
        &model,
        &sc,
        Backend::Auto,
        IntegratorKind::Rk4,
        Some(0.1),
        "auto",
    )
    .expect("run");
    assert_eq!(s.backend, "compiled");
    assert!(!s.sparse);
    assert!(s.notes.is_empty(), "{:?}", s.notes);
}

/// implicit_sparse factors M - gamma h dF/dq' - (gamma h)^2 dF/dq from the
/// problem's mass-matrix form: the compiled problem gives it too, and the
/// run is the interpreter's.
#[test]
fn implicit_sparse_runs_compiled_and_agrees() {
    let (model, sc) = scenario("models/two-axle-wagon.yaml", &[], Some("stop-braking"));
    let kind = IntegratorKind::ImplicitSparse;
    let t_end = Some(0.5);
    let (a, da) = run_with(&model, &sc, Backend::Interpreted, kind, t_end, "ros2s").expect("run");
    let (b, db) = run_with(&model, &sc, Backend::Auto, kind, t_end, "ros2s-c").expect("run");
    assert_eq!((a.backend, b.backend), ("interpreted", "compiled"));
    assert_eq!((a.end.reason, a.steps), (b.end.reason, b.steps));
    assert_same_series("implicit_sparse", &da, &db);
}

#[test]
fn tree_models_are_refused_with_the_reason() {
    let (model, _) =
        ferrovia_urdf::load_model(&repo("tests/urdf/double_pendulum_simple.urdf"), &[])
            .map_err(|r| r.render())
            .expect("URDF loads");
    let system = ferrovia_eom::System::new(&model).expect("system");
    let err = EomProblem::compiled(&system).expect_err("tree models are not traced yet");
    assert!(err.contains("cannot be traced"), "{err}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// q'' of the compiled problem against the interpreted one at random
    /// braking states of the wagon (the problem-level check under the runs).
    #[test]
    fn native_problem_equals_the_interpreted_accelerations(
        q in prop::array::uniform7(-0.01f64..0.01),
        qd in prop::array::uniform7(-0.5f64..0.5),
        x in 0.0f64..800.0,
        v in 0.5f64..40.0,
        t in 0.0f64..30.0,
    ) {
        let (model, _) = scenario("models/two-axle-wagon.yaml", &[], Some("stop-braking"));
        let system = ferrovia_eom::System::new(&model).expect("system");
        let mut native = EomProblem::compiled(&system).expect("compiles");
        let mut interpreted = EomProblem::new(&system);
        let (mut q, mut qd) = (q, qd);
        q[0] = x;
        qd[0] = v;
        qd[5] += v / 0.46;
        qd[6] += v / 0.455;
        let (mut a, mut b) = ([0.0; 7], [0.0; 7]);
        native.accelerations(t, &q, &qd, &mut a).expect("native");
        interpreted.accelerations(t, &q, &qd, &mut b).expect("interpreted");
        let norm = b.iter().map(|v| v * v).sum::<f64>().sqrt();
        for i in 0..7 {
            prop_assert!((a[i] - b[i]).abs() <= 1e-10 * norm, "q''[{}]: {} vs {}", i, a[i], b[i]);
        }
    }
}

/// The trailer car's braked scenario on the sparse compiled path (the JIT
/// code of M and F with the disc thickness recurrence, the diagonal solve)
/// gives the interpreter's q'' at states over a whole run: angles of the
/// discs up to 900 rad, every coordinate displaced and moving.
#[test]
fn compiled_trailer_car_equals_the_interpreted_accelerations() {
    let (model, _) = scenario("models/trailer-car.yaml", &[], Some("braked"));
    let system = ferrovia_eom::System::new(&model).expect("system");
    let n = system.n();
    let mut native = EomProblem::compiled_sparse(&system).expect("compiles");
    let mut interpreted = EomProblem::new(&system);
    let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
    for (k, t) in [0.0, 0.3, 1.7, 4.9].into_iter().enumerate() {
        let w = k as f64 + 1.0;
        let q: Vec<f64> = (0..n).map(|i| 2e-4 * (w * i as f64 * 0.37).sin()).collect();
        let qd: Vec<f64> = (0..n).map(|i| 3e-3 * (w * i as f64 * 0.61).cos()).collect();
        native.accelerations(t, &q, &qd, &mut a).expect("native");
        interpreted
            .accelerations(t, &q, &qd, &mut b)
            .expect("interpreted");
        let norm = b.iter().map(|v| v * v).sum::<f64>().sqrt();
        assert!(norm > 0.0);
        for i in 0..n {
            assert!(
                (a[i] - b[i]).abs() <= 1e-10 * norm,
                "t = {t}: q''[{i}] {} vs {}",
                a[i],
                b[i]
            );
        }
    }
}
