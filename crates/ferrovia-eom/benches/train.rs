//! Benchmark case c: a freight train of N two-axle wagons
//! (`models/freight-train.yaml --set n_wagons=N`, N = 1, 10, 100, 1000;
//! 7 N coordinates), sparse path: time per `System::evaluate_sparse`
//! (M in CSR on the pattern built once, and F) and per
//! `System::solve_sparse` (numeric sparse LU on the symbolic factorisation
//! built once, and the solve), at a braking state with engaged couplers.
//!
//! Memory is measured before criterion runs, with a counting global
//! allocator: live bytes of the `System` and of its sparse-only
//! `Workspace`, and the non-zeros of M. It is written to
//! `<target>/criterion/train_case_c/memory.json` for `cargo xtask
//! bench-train`, which fits the log-log exponents. The hot path allocates
//! nothing, so the counter costs nothing there.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use ferrovia_alloc_count::{Counting, live_bytes};

#[path = "freight/train.rs"]
mod freight;
use freight::{SIZES, state, train};

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Live bytes of System + sparse Workspace and nnz of M, per N, as JSON.
fn memory() {
    let mut rows = Vec::new();
    for &nw in &SIZES {
        let before = live_bytes();
        let system = train(nw);
        let after_system = live_bytes();
        let mut ws = system.sparse_workspace();
        let (q, qd) = state(&system);
        // Warm-up solve: faer sizes its numeric LU buffers on the first call.
        system
            .evaluate_sparse(&mut ws, 5.0, &q, &qd)
            .expect("evaluates");
        system.solve_sparse(&mut ws).expect("solves");
        let after_ws = live_bytes() - (q.capacity() + qd.capacity()) as isize * 8;
        rows.push(format!(
            "{{\"n_wagons\": {nw}, \"n\": {}, \"nnz\": {}, \"system_bytes\": {}, \"workspace_bytes\": {}}}",
            system.n(),
            system.nnz(),
            after_system - before,
            after_ws - after_system
        ));
        drop((ws, system));
    }
    let dir = std::env::var_os("CARGO_TARGET_DIR")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target"))
        .join("criterion")
        .join("train_case_c");
    let _ = std::fs::create_dir_all(&dir);
    let text = format!("[\n  {}\n]\n", rows.join(",\n  "));
    std::fs::write(dir.join("memory.json"), &text).expect("memory.json written");
    eprintln!("{text}");
}

fn bench(c: &mut Criterion) {
    memory();
    let mut g = c.benchmark_group("train_case_c");
    g.sample_size(20)
        .warm_up_time(std::time::Duration::from_millis(700))
        .measurement_time(std::time::Duration::from_secs(2));
    for &nw in &SIZES {
        let system = train(nw);
        let (q, qd) = state(&system);
        let mut ws = system.sparse_workspace();
        g.bench_with_input(BenchmarkId::new("evaluate_sparse", nw), &nw, |b, _| {
            b.iter(|| {
                system
                    .evaluate_sparse(&mut ws, black_box(5.0), black_box(&q), black_box(&qd))
                    .expect("evaluates")
            })
        });
        system
            .evaluate_sparse(&mut ws, 5.0, &q, &qd)
            .expect("evaluates");
        g.bench_with_input(BenchmarkId::new("solve_sparse", nw), &nw, |b, _| {
            b.iter(|| system.solve_sparse(black_box(&mut ws)).expect("solves"))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
