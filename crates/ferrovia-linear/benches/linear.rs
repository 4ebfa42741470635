//! Benchmarks of the linear analysis (BENCHMARKS.md case e; run by
//! `cargo xtask bench`, or `cargo bench -p ferrovia-linear --bench linear`).
//!
//! - `linear_wagon_case_e/dual_exact`: `System::linearize` of the two-axle
//!   wagon (dense, dual numbers through the recorded evaluation) at the
//!   spec's reference state S1;
//! - `linear_wagon_case_e/fd_compiled`: the reference, central finite
//!   differences of r = M q0'' - F over the wagon's trace compiled to native
//!   code (`ferrovia_codegen::jit`, the fastest evaluation there is): 4n
//!   evaluations plus the LU for q0''. At start-up both are computed and
//!   asserted equal to 1e-5 relative (the finite differences' truncation
//!   error), so the exact one is also checked here.
//! - `modes_train_case_e/sparse_100`: `ferrovia modes --below 5` on the
//!   freight train of 100 wagons (700 coordinates) at rest: the sparse
//!   linearisation plus shift-invert Arnoldi (`sparse_modes`);
//!   `modes_train_case_e/dense_100`, the reference: the dense linearisation
//!   and faer's eigensolver on the 1400 x 1400 A (all modes).

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use ferrovia_codegen::CodegenInput;
use ferrovia_eom::{DenseLu, System};
use ferrovia_linear::{SparseOptions, modes, sparse_modes};

fn system(file: &str, set: &[(String, f64)]) -> System {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../models")
        .join(file);
    let loaded = ferrovia_model::load_file(&path).unwrap_or_else(|r| panic!("{}", r.render()));
    let (model, _) =
        ferrovia_model::compile(&loaded, set).unwrap_or_else(|r| panic!("{}", r.render()));
    System::new(&model).expect("system")
}

/// The spec's reference state S1: (t, q, q').
fn state_s1() -> (f64, [f64; 7], [f64; 7]) {
    (
        5.0,
        [1.3, 0.002, -0.001, 0.0005, -0.0003, 0.0, 0.0],
        [
            27.78,
            0.01,
            -0.008,
            0.012,
            -0.005,
            27.70 / 0.46,
            27.70 / 0.455,
        ],
    )
}

/// Central differences of r = M(q, q') q0'' - F(q, q') (q0'' held) over a
/// compiled evaluation: K (column j < n) and C (n <= j < 2n), row-major.
struct FiniteDifferences {
    native: ferrovia_codegen::jit::Compiled,
    lu: DenseLu,
    m: Vec<f64>,
    f: Vec<f64>,
    qdd: Vec<f64>,
    q: Vec<f64>,
    qd: Vec<f64>,
    k: Vec<f64>,
    c: Vec<f64>,
}

impl FiniteDifferences {
    fn residual(&mut self, t: f64, out: &mut [f64]) {
        let n = self.q.len();
        self.native.evaluate(
            t,
            &self.q,
            &self.qd,
            &mut self.m,
            &mut self.f,
            &ferrovia_expr::NoUserFunctions,
        );
        for (i, r) in out.iter_mut().enumerate().take(n) {
            // M column-major.
            let mq: f64 = (0..n).map(|j| self.m[j * n + i] * self.qdd[j]).sum();
            *r = mq - self.f[i];
        }
    }

    fn run(&mut self, t: f64, q: &[f64], qd: &[f64]) {
        let n = q.len();
        self.q.copy_from_slice(q);
        self.qd.copy_from_slice(qd);
        self.native.evaluate(
            t,
            q,
            qd,
            &mut self.m,
            &mut self.f,
            &ferrovia_expr::NoUserFunctions,
        );
        self.qdd.copy_from_slice(&self.f);
        assert!(self.lu.solve(&self.m, &mut self.qdd), "M singular");
        let (mut rp, mut rm) = ([0.0; 7], [0.0; 7]);
        for j in 0..2 * n {
            let x0 = if j < n { q[j] } else { qd[j - n] };
            let h = 1e-6 * (1.0 + x0.abs());
            for (sign, r) in [(1.0, &mut rp), (-1.0, &mut rm)] {
                if j < n {
                    self.q[j] = x0 + sign * h;
                } else {
                    self.qd[j - n] = x0 + sign * h;
                }
                self.residual(t, &mut r[..n]);
            }
            if j < n {
                self.q[j] = x0;
            } else {
                self.qd[j - n] = x0;
            }
            let out = if j < n { &mut self.k } else { &mut self.c };
            for i in 0..n {
                out[i * n + j % n] = (rp[i] - rm[i]) / (2.0 * h);
            }
        }
    }
}

fn wagon(c: &mut Criterion) {
    let sys = system("two-axle-wagon.yaml", &[("zeta_amp".into(), 0.002)]);
    let n = sys.n();
    assert_eq!(n, 7, "the wagon has seven coordinates");
    let (t, q, qd) = state_s1();
    let mut lw = sys.linear_workspace().expect("linear workspace");
    let trace = sys.trace().expect("trace");
    let native = ferrovia_codegen::jit::compile(&CodegenInput::from(&trace)).expect("jit");
    let mut fd = FiniteDifferences {
        native,
        lu: DenseLu::new(n),
        m: vec![0.0; n * n],
        f: vec![0.0; n],
        qdd: vec![0.0; n],
        q: vec![0.0; n],
        qd: vec![0.0; n],
        k: vec![0.0; n * n],
        c: vec![0.0; n * n],
    };
    fd.run(t, &q, &qd);
    let lin = sys
        .linearize(&mut lw, t, &q, &qd)
        .expect("linearize")
        .clone();
    for (name, exact, approx) in [("K", &lin.k, &fd.k), ("C", &lin.c, &fd.c)] {
        let scale = exact.iter().fold(0.0f64, |s, x| s.max(x.abs()));
        for i in 0..n {
            for j in 0..n {
                let (a, b) = (exact[(i, j)], approx[i * n + j]);
                assert!(
                    (a - b).abs() <= 1e-5 * (a.abs() + 1e-3 * scale),
                    "{name}[{i}][{j}]: exact {a:e}, finite differences {b:e}"
                );
            }
        }
    }
    eprintln!(
        "linear case e: exact K, C and central differences over the compiled evaluation agree to 1e-5"
    );

    let mut group = c.benchmark_group("linear_wagon_case_e");
    group
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    group.bench_function("dual_exact", |b| {
        b.iter(|| {
            let lin = sys
                .linearize(&mut lw, black_box(t), black_box(&q), black_box(&qd))
                .expect("linearize");
            black_box((&lin.k, &lin.c));
        })
    });
    group.bench_function("fd_compiled", |b| {
        b.iter(|| {
            fd.run(black_box(t), black_box(&q), black_box(&qd));
            black_box((&fd.k, &fd.c));
        })
    });
    group.finish();
}

fn train(c: &mut Criterion) {
    let sys = system("freight-train.yaml", &[("n_wagons".into(), 100.0)]);
    let n = sys.n();
    let (q, qd) = (vec![0.0; n], vec![0.0; n]);
    let opts = SparseOptions {
        below_hz: Some(5.0),
        ..SparseOptions::default()
    };
    let mut slw = sys.sparse_linear_workspace().expect("sparse workspace");
    let mut lw = sys.linear_workspace().expect("dense workspace");
    let mut group = c.benchmark_group("modes_train_case_e");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(10));
    group.bench_function("sparse_100", |b| {
        b.iter(|| {
            let lin = sys
                .linearize_sparse(&mut slw, 0.0, &q, &qd)
                .expect("sparse");
            black_box(sparse_modes(&sys, lin, &opts).expect("sparse modes"));
        })
    });
    group.bench_function("dense_100", |b| {
        b.iter(|| {
            let lin = sys.linearize(&mut lw, 0.0, &q, &qd).expect("dense");
            black_box(modes(&sys, lin).expect("modes"));
        })
    });
    group.finish();
}

criterion_group!(benches, wagon, train);
criterion_main!(benches);
