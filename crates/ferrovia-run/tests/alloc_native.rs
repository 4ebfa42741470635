//! The adapter's hot path allocates nothing: after `EomProblem::compiled`
//! and the integrator's init, RK4 and DOPRI5 steps of the wagon over the
//! compiled M and F, and the compiled code's own evaluate and outputs,
//! count no allocation; nor do steps over the interpreted builder
//! (`EomProblem::new`, moved from ferrovia-sim). A counting global
//! allocator, armed per thread.

use ferrovia_alloc_count::{Counting, allocations};
use ferrovia_codegen::CodegenInput;
use ferrovia_run::EomProblem;
use ferrovia_sim::{Dopri5, Dopri5Settings, Integrator, Rk4, Zhai};

#[global_allocator]
static GLOBAL: Counting = Counting;

fn wagon() -> ferrovia_eom::System {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/two-axle-wagon.yaml");
    let (model, _) =
        ferrovia_model::load_model(&path, &[]).unwrap_or_else(|r| panic!("{}", r.render()));
    ferrovia_eom::System::new(&model).expect("system")
}

/// A braking state at speed (the block force acts from t = 0).
fn state() -> ([f64; 7], [f64; 7]) {
    let v = 27.78;
    ([0.0; 7], [v, 0.0, 0.0, 0.0, 0.0, v / 0.46, v / 0.455])
}

#[test]
fn steps_over_the_compiled_wagon_allocate_nothing() {
    let system = wagon();
    let (q0, qd0) = state();
    let mut integrators: [Box<dyn Integrator>; 2] = [
        Box::new(Rk4::new(7, 5e-4)),
        Box::new(Dopri5::new(7, Dopri5Settings::tolerances(1e-8, 1e-10))),
    ];
    for integrator in &mut integrators {
        let mut problem = EomProblem::compiled(&system).expect("compiles");
        integrator
            .init(&mut problem, 0.0, &q0, &qd0, f64::INFINITY)
            .expect("init");
        let (mut q, mut qd) = ([0.0; 7], [0.0; 7]);
        let count = allocations(|| {
            for _ in 0..200 {
                integrator.step(&mut problem).expect("step");
                integrator.interpolate(integrator.t(), &mut q, &mut qd);
            }
        });
        assert!(integrator.t() > 0.0);
        assert_eq!(
            count,
            0,
            "{}: {count} allocations in 200 steps",
            integrator.name()
        );
    }
}

/// The sparse compiled problem (a 3-wagon train): the compiled M and F
/// into the sparse workspace, then `solve_sparse`, which allocates nothing
/// once faer has sized its buffers (the first solve).
#[test]
fn steps_over_the_compiled_sparse_train_allocate_nothing() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/freight-train.yaml");
    let (model, _) = ferrovia_model::load_model(&path, &[("n_wagons".into(), 3.0)])
        .unwrap_or_else(|r| panic!("{}", r.render()));
    let system = ferrovia_eom::System::new(&model).expect("system");
    let n = system.n();
    let mut qd0 = vec![0.0; n];
    for (i, c) in system.coordinates().iter().enumerate() {
        qd0[i] = match c.rsplit('.').next() {
            Some("x") => 20.0,
            Some("phik1") => 20.0 / 0.46,
            Some("phik2") => 20.0 / 0.455,
            _ => 0.0,
        };
    }
    let mut problem = EomProblem::compiled_sparse(&system).expect("compiles");
    let mut rk4 = Rk4::new(n, 5e-4);
    rk4.init(&mut problem, 0.0, &vec![0.0; n], &qd0, f64::INFINITY)
        .expect("init");
    rk4.step(&mut problem).expect("warm-up step");
    let count = allocations(|| {
        for _ in 0..100 {
            rk4.step(&mut problem).expect("step");
        }
    });
    assert_eq!(count, 0, "{count} allocations in 100 steps");
}

#[test]
fn compiled_evaluate_and_outputs_allocate_nothing() {
    let system = wagon();
    let trace = system.trace().expect("traces");
    let code = ferrovia_codegen::jit::compile(&CodegenInput::from(&trace)).expect("compiles");
    let (q, qd) = state();
    let (mut m, mut f, mut out) = ([0.0; 49], [0.0; 7], vec![0.0; code.outputs_len()]);
    let qdd = [0.1; 7];
    let count = allocations(|| {
        for k in 0..100 {
            let t = k as f64 * 0.01;
            code.evaluate(t, &q, &qd, &mut m, &mut f, system.functions());
            code.outputs(t, &q, &qd, &qdd, &mut out, system.functions());
        }
    });
    assert!(f.iter().all(|v| v.is_finite()) && out.iter().all(|v| v.is_finite()));
    assert_eq!(count, 0, "{count} allocations in 100 evaluations");
}

const WAGON: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../models/two-axle-wagon.yaml"
);

/// The real builder under the integrators: the two-axle wagon braking on a
/// harmonic unevenness (M non-symmetric, reaction-coupled contacts, every
/// element kind of the wagon), through [`EomProblem`]. After a few warm-up
/// steps, steps and dense output allocate nothing.
#[test]
fn wagon_steps_through_the_builder_allocate_nothing() {
    let (model, _) =
        ferrovia_model::load_model(std::path::Path::new(WAGON), &[("zeta_amp".into(), 0.002)])
            .unwrap_or_else(|r| panic!("{}", r.render()));
    let system = ferrovia_eom::System::new(&model).expect("system");
    let v0 = 27.78;
    let q0 = [0.0; 7];
    let qd0 = [v0, 0.0, 0.0, 0.0, 0.0, v0 / 0.46, v0 / 0.455];
    let integrators: [Box<dyn Integrator>; 3] = [
        Box::new(Rk4::new(7, 5e-4)),
        Box::new(Zhai::new(7, 1e-4)),
        Box::new(Dopri5::new(7, Dopri5Settings::tolerances(1e-6, 1e-9))),
    ];
    for mut integrator in integrators {
        let mut problem = EomProblem::new(&system);
        // t0 = 5 s: the block force is on.
        integrator
            .init(&mut problem, 5.0, &q0, &qd0, f64::INFINITY)
            .expect("init");
        for _ in 0..5 {
            integrator.step(&mut problem).expect("warm-up step");
        }
        let (mut q, mut qd) = ([0.0; 7], [0.0; 7]);
        let steps = 200;
        let count = allocations(|| {
            for _ in 0..steps {
                integrator.step(&mut problem).expect("step");
                integrator.interpolate(integrator.t() - 1e-5, &mut q, &mut qd);
            }
        });
        assert!(q.iter().chain(&qd).all(|x| x.is_finite()));
        assert!(integrator.t() > 5.0);
        assert_eq!(
            count,
            0,
            "{} on the wagon: {count} allocations in {steps} steps",
            integrator.name()
        );
    }
}

/// The trailer car's `braked` run as `ferrovia simulate` steps it: 82
/// coordinates on the sparse compiled path (compiled M and F, the diagonal
/// solve), RK4 at the scenario's dt = 5e-5 s, the brake clamped and the
/// irregularities on. After a warm-up step, steps allocate nothing.
#[test]
fn steps_over_the_compiled_trailer_car_allocate_nothing() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/trailer-car.yaml");
    let loaded = ferrovia_model::load_file(&path).unwrap_or_else(|r| panic!("{}", r.render()));
    let (model, _, _) = ferrovia_model::compile_scenario(&loaded, &[], Some("braked"))
        .unwrap_or_else(|r| panic!("{}", r.render()));
    let system = ferrovia_eom::System::new(&model).expect("system");
    let n = system.n();
    assert_eq!(n, 82);
    assert!(system.has_diagonal_mass());
    let mut problem = EomProblem::compiled_sparse(&system).expect("compiles");
    let mut rk4 = Rk4::new(n, 5e-5);
    // t0 = 0.2 s: the clamp force is rising and the irregularities faded in.
    rk4.init(
        &mut problem,
        0.2,
        &vec![0.0; n],
        &vec![0.0; n],
        f64::INFINITY,
    )
    .expect("init");
    rk4.step(&mut problem).expect("warm-up step");
    let count = allocations(|| {
        for _ in 0..100 {
            rk4.step(&mut problem).expect("step");
        }
    });
    assert!(rk4.t() > 0.2);
    assert_eq!(count, 0, "{count} allocations in 100 steps");
}
