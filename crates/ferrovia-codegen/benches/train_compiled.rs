//! Benchmark case c, compiled: the freight train's M (its stored entries,
//! CSR order) and F from `jit::compile_sparse`, the back end `ferrovia
//! simulate` steps by default, at the braking state of the interpreted
//! case c (`ferrovia-eom/benches/train.rs`), for N = 1 .. 1000 wagons.
//! Criterion group `train_case_c`, id `evaluate_compiled`, read by `cargo
//! xtask bench-train`. Compilation is outside the measurement (it happens
//! once per run; `summary.json`'s `compile_time_s` reports it).

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use ferrovia_codegen::jit;

#[path = "../../ferrovia-eom/benches/freight/train.rs"]
mod freight;
use freight::{SIZES, state, train};

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("train_case_c");
    g.sample_size(20)
        .warm_up_time(std::time::Duration::from_millis(700))
        .measurement_time(std::time::Duration::from_secs(2));
    for &nw in &SIZES {
        let system = train(nw);
        let (q, qd) = state(&system);
        let code = jit::compile_sparse(&system.trace_sparse().expect("traces")).expect("compiles");
        let (mut m, mut f) = (vec![0.0; code.m_len()], vec![0.0; system.n()]);
        // The interpreter's numbers (to round-off), before timing them.
        let mut ws = system.sparse_workspace();
        system
            .evaluate_sparse(&mut ws, 5.0, &q, &qd)
            .expect("evaluates");
        code.evaluate(5.0, &q, &qd, &mut m, &mut f, system.functions());
        let pairs = m.iter().zip(ws.m_sparse.data()).chain(f.iter().zip(&ws.f));
        for (a, b) in pairs {
            assert!(
                (a - b).abs() <= 1e-12 * (a.abs() + b.abs()) + 1e-9,
                "{a} against {b} at {nw} wagons"
            );
        }
        g.bench_with_input(BenchmarkId::new("evaluate_compiled", nw), &nw, |b, _| {
            b.iter(|| {
                code.evaluate(
                    black_box(5.0),
                    black_box(&q),
                    black_box(&qd),
                    &mut m,
                    &mut f,
                    system.functions(),
                )
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
