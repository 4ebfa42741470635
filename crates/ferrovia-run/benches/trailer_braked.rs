//! The trailer car's `braked` scenario (issue 15.6): `ferrovia simulate
//! models/trailer-car.yaml --scenario braked` as [`ferrovia_run::run`] runs
//! it (82 coordinates, RK4 at dt = 5e-5 s, the compiled back end on the
//! sparse path, CSV to a temporary folder, summary.json, no plots), cut to
//! `t_end` = 0.5 s (10,000 steps, 1,001 rows) so that a sample takes about a
//! second. Start-up (the irregularity tables, the trace and its compilation)
//! is inside the timing, as in a command-line run; the full 5 s run is
//! about 10 times the steps and rows plus the same start-up.
//!
//! - `trailer_braked/run_0.5s`: the run; simulated seconds per wall second
//!   = 0.5 / median.

use std::path::{Path, PathBuf};
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use ferrovia_model::Model;
use ferrovia_model::scenario::Scenario;
use ferrovia_run::{RunOptions, run};

const T_END: f64 = 0.5;

fn scenario() -> (Model, Scenario) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/trailer-car.yaml");
    let loaded = ferrovia_model::load_file(&path).unwrap_or_else(|r| panic!("{}", r.render()));
    let (model, sc, _) = ferrovia_model::compile_scenario(&loaded, &[], Some("braked"))
        .unwrap_or_else(|r| panic!("{}", r.render()));
    (model, sc)
}

fn out_dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("ferrovia-bench-trailer-{}", std::process::id()));
    std::fs::create_dir_all(&d).expect("temporary folder");
    d
}

fn bench(c: &mut Criterion) {
    let (model, sc) = scenario();
    let dir = out_dir();
    let opts = RunOptions {
        out_dir: dir.clone(),
        plots: false,
        t_end: Some(T_END),
        ..RunOptions::default()
    };
    // Once before timing: the run reaches t_end on the compiled back end.
    let summary = run(&model, &sc, &opts).expect("run");
    assert!(summary.compile_time_s.is_some(), "compiled back end");
    let mut group = c.benchmark_group("trailer_braked");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(20));
    group.bench_function("run_0.5s", |b| {
        b.iter(|| run(&model, &sc, &opts).expect("run"));
    });
    group.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, bench);
criterion_main!(benches);
