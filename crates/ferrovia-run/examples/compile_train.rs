//! How long the freight train's sparse trace and its compilation take, and
//! what one evaluation then costs against the interpreter's
//! `evaluate_sparse` (minimum of alternating rounds).
//!
//! ```sh
//! cargo run --release -p ferrovia-run --example compile_train -- 1000
//! ```

use std::hint::black_box;
use std::time::Instant;

fn main() {
    let n_wagons: f64 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(100.0);
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/freight-train.yaml");
    let (model, _) = ferrovia_model::load_model(&path, &[("n_wagons".into(), n_wagons)])
        .unwrap_or_else(|r| panic!("{}", r.render()));
    let system = ferrovia_eom::System::new(&model).expect("system");
    let n = system.n();
    let s = Instant::now();
    let trace = system.trace_sparse().expect("traces");
    let t_trace = s.elapsed().as_secs_f64();
    let s = Instant::now();
    let code = ferrovia_codegen::jit::compile_sparse(&trace).expect("compiles");
    let t_jit = s.elapsed().as_secs_f64();
    println!(
        "{n_wagons} wagons, n = {n}, nnz = {}, graph {} nodes: trace {t_trace:.3} s, \
         compile {t_jit:.3} s ({} distinct functions)",
        system.nnz(),
        trace.graph.len(),
        code.functions()
    );
    let mut ws = system.sparse_workspace();
    let q = vec![0.0; n];
    let qd: Vec<f64> = (0..n)
        .map(|i| if i % 7 == 0 { 20.0 } else { 0.0 })
        .collect();
    let (mut m, mut f) = (vec![0.0; code.m_len()], vec![0.0; n]);
    let calls = (200_000.0 / n_wagons).max(3.0) as usize;
    let (mut best_jit, mut best_int) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..10 {
        let s = Instant::now();
        for _ in 0..calls {
            code.evaluate(
                1.0,
                black_box(&q),
                black_box(&qd),
                &mut m,
                &mut f,
                system.functions(),
            );
        }
        best_jit = best_jit.min(s.elapsed().as_secs_f64() / calls as f64);
        let s = Instant::now();
        for _ in 0..calls {
            system
                .evaluate_sparse(&mut ws, 1.0, black_box(&q), black_box(&qd))
                .expect("evaluates");
        }
        best_int = best_int.min(s.elapsed().as_secs_f64() / calls as f64);
    }
    let diff = m
        .iter()
        .zip(ws.m_sparse.data())
        .chain(f.iter().zip(ws.f.iter()))
        .map(|(a, b)| (a - b).abs() / (1.0 + b.abs()))
        .fold(0.0, f64::max);
    println!(
        "per wagon: compiled {:.3} us, interpreted {:.3} us; max relative difference {diff:.1e}",
        best_jit * 1e6 / n_wagons,
        best_int * 1e6 / n_wagons
    );
}
