//! Benchmark case b: the bundled stop-braking run of the two-axle wagon end
//! to end, RK4 with dt = 5e-4 s on an even track (`unevenness_scale = 0`),
//! through [`ferrovia_run::run`] (CSV to a temporary folder, no plots),
//! against a hand-written RK4 loop over the closed form
//! (`ferrovia-eom/benches/closed_form/wagon.rs`) with the same step, the
//! same dense output (quintic Hermite) at the same sampling times, the same
//! re-evaluation at every sample, the same CSV writer and number format and
//! the same standstill rule.
//!
//! - `stop_braking_case_b/builder_run`: `ferrovia_run::run` as the command
//!   line runs it (the compiled model is given; `System::new`, the initial
//!   equilibrium, the trace and its compilation to native code by the
//!   default back end, integration, CSV, summary.json are timed).
//! - `stop_braking_case_b/builder_run_interpreted`: the same with
//!   `--backend interpreted` (every evaluation by the interpreter).
//! - `stop_braking_case_b/closed_form_run`: the hand loop.
//!
//! Before timing, both runs are made once and their stop distances
//! asserted equal to 1e-6 relative; the stop time and distance go to
//! `<target>/criterion/stop_braking_case_b/run.json` for `cargo xtask bench`.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use ferrovia_model::Model;
use ferrovia_model::scenario::{IntegratorKind, Scenario};
use ferrovia_run::{Backend, RunOptions, run};

#[path = "../../ferrovia-eom/benches/closed_form/wagon.rs"]
#[allow(dead_code)]
mod closed_form;
use closed_form::{Mat7, NQ, QUANTITIES, Vec7, Wagon, solve7};

const DT: f64 = 5.0e-4;

fn scenario() -> (Model, Scenario) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/two-axle-wagon.yaml");
    let loaded = ferrovia_model::load_file(&path).unwrap_or_else(|r| panic!("{}", r.render()));
    let sets = [("unevenness_scale".to_string(), 0.0)];
    let (model, sc, _) = ferrovia_model::compile_scenario(&loaded, &sets, Some("stop-braking"))
        .unwrap_or_else(|r| panic!("{}", r.render()));
    (model, sc)
}

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ferrovia-bench-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).expect("temporary folder");
    d
}

/// (stop time, stop distance) of the builder's run.
fn builder_run(model: &Model, sc: &Scenario, dir: &Path, backend: Backend) -> (f64, f64) {
    let opts = RunOptions {
        out_dir: dir.to_path_buf(),
        integrator: Some(IntegratorKind::Rk4),
        dt: Some(DT),
        plots: false,
        backend,
        ..RunOptions::default()
    };
    let s = run(model, sc, &opts).expect("run completes");
    let expected = if backend == Backend::Interpreted {
        "interpreted"
    } else {
        "compiled"
    };
    assert_eq!(s.backend, expected, "back end of the run: {:?}", s.notes);
    (
        s.stop_time_s.expect("comes to a standstill"),
        s.stop_distance_m.expect("comes to a standstill"),
    )
}

/// Y = [q', q] and Y' = [q'', q'] of the closed form.
fn rhs(w: &Wagon, t: f64, y: &[f64; 14], dy: &mut [f64; 14], m: &mut Mat7, f: &mut Vec7) {
    let (qd, q) = y.split_at(7);
    let (qd, q): (Vec7, Vec7) = (qd.try_into().expect("7"), q.try_into().expect("7"));
    w.evaluate(t, &q, &qd, m, f);
    assert!(solve7(m, f), "closed form singular at t = {t}");
    dy[..7].copy_from_slice(f);
    dy[7..].copy_from_slice(&qd);
}

/// ferrovia-sim's dense output of the fixed-step methods, written again:
/// quintic Hermite in (q, q', q'') between two step ends.
fn hermite(
    s: f64,
    h: f64,
    a: &[f64; 14],
    fa: &[f64; 14],
    b: &[f64; 14],
    fb: &[f64; 14],
) -> [f64; 14] {
    let s = s.clamp(0.0, 1.0);
    if s == 0.0 {
        return *a;
    }
    if s == 1.0 {
        return *b;
    }
    let (s2, s3) = (s * s, s * s * s);
    let (s4, s5) = (s3 * s, s3 * s2);
    let h0 = 1.0 - 10.0 * s3 + 15.0 * s4 - 6.0 * s5;
    let h1 = s - 6.0 * s3 + 8.0 * s4 - 3.0 * s5;
    let h2 = 0.5 * (s2 - 3.0 * s3 + 3.0 * s4 - s5);
    let h3 = 0.5 * (s3 - 2.0 * s4 + s5);
    let h4 = -4.0 * s3 + 7.0 * s4 - 3.0 * s5;
    let h5 = 1.0 - h0;
    let d0 = -30.0 * s2 + 60.0 * s3 - 30.0 * s4;
    let d1 = 1.0 - 18.0 * s2 + 32.0 * s3 - 15.0 * s4;
    let d2 = s - 4.5 * s2 + 6.0 * s3 - 2.5 * s4;
    let d3 = 1.5 * s2 - 4.0 * s3 + 2.5 * s4;
    let d4 = -12.0 * s2 + 28.0 * s3 - 15.0 * s4;
    let mut y = [0.0; 14];
    for i in 0..7 {
        let (qa, qb, va, vb, aa, ab) = (a[7 + i], b[7 + i], a[i], b[i], fa[i], fb[i]);
        y[7 + i] = h0 * qa + h5 * qb + h * (h1 * va + h4 * vb) + h * h * (h2 * aa + h3 * ab);
        y[i] = d0 * (qa - qb) / h + d1 * va + d4 * vb + h * (d2 * aa + d3 * ab);
    }
    y
}

/// The hand-written run: (stop time, stop distance).
fn closed_form_run(w: &Wagon, sc: &Scenario, dir: &Path) -> (f64, f64) {
    let (xi, v_stop) = sc.standstill.expect("the scenario has a standstill rule");
    let path = dir.join("timeseries.csv");
    let file = File::create(&path).expect("CSV file");
    let mut csv = csv::Writer::from_writer(BufWriter::new(file));
    let mut names: Vec<String> = vec!["t".into()];
    names.extend((0..7).map(|i| format!("q{i}")));
    names.extend((0..7).map(|i| format!("qd{i}")));
    names.extend(QUANTITIES.iter().map(|s| s.to_string()));
    csv.write_record(&names).expect("CSV header");
    csv.flush().expect("CSV flush");
    let mut rows: Vec<Vec<f64>> = Vec::new();
    let mut row: Vec<f64> = Vec::with_capacity(names.len());
    let mut since_flush = 0;
    let mut number = ryu::Buffer::new();
    let (mut m, mut f) = ([[0.0; 7]; 7], [0.0; 7]);
    let mut quantities = [0.0; NQ];
    let mut sample = |t: f64, y: &[f64; 14], rows: &mut Vec<Vec<f64>>| {
        let (qd, q): (Vec7, Vec7) = (y[..7].try_into().expect("7"), y[7..].try_into().expect("7"));
        let (mut m, mut f) = ([[0.0; 7]; 7], [0.0; 7]);
        w.evaluate_reporting(t, &q, &qd, &mut m, &mut f, &mut quantities);
        assert!(solve7(&mut m, &mut f));
        row.clear();
        row.push(t);
        row.extend_from_slice(&q);
        row.extend_from_slice(&qd);
        row.extend_from_slice(&quantities);
        ferrovia_run::record::write_row(&mut csv, &row, &mut number).expect("CSV row");
        rows.push(row.clone());
        since_flush += 1;
        if since_flush >= 200 {
            since_flush = 0;
            csv.flush().expect("CSV flush");
        }
    };

    // At rest vertically with q = 0 (the preloads balance gravity exactly
    // on even track), rolling without slip.
    let mut y = [0.0; 14];
    for &(i, v) in &sc.qd0 {
        y[i] = v;
    }
    let (mut fy, mut k2, mut k3, mut k4, mut stage) =
        ([0.0; 14], [0.0; 14], [0.0; 14], [0.0; 14], [0.0; 14]);
    rhs(w, 0.0, &y, &mut fy, &mut m, &mut f);
    sample(0.0, &y, &mut rows);
    let (mut t, mut step) = (0.0, 0usize);
    let mut next_out = sc.output_every;
    let mut above = y[xi].abs() > v_stop;
    let mut prev_speed = y[xi].abs();
    let mut prev_t = 0.0;
    let t_stop = 'run: loop {
        assert!(t < sc.t_end - 1e-12, "no standstill before t_end");
        let t_next = (step + 1) as f64 * DT;
        let h = t_next - t;
        for i in 0..14 {
            stage[i] = y[i] + 0.5 * h * fy[i];
        }
        rhs(w, t + 0.5 * h, &stage, &mut k2, &mut m, &mut f);
        for i in 0..14 {
            stage[i] = y[i] + 0.5 * h * k2[i];
        }
        rhs(w, t + 0.5 * h, &stage, &mut k3, &mut m, &mut f);
        for i in 0..14 {
            stage[i] = y[i] + h * k3[i];
        }
        rhs(w, t_next, &stage, &mut k4, &mut m, &mut f);
        let (y_prev, f_prev, t_prev) = (y, fy, t);
        for i in 0..14 {
            y[i] += h / 6.0 * (fy[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
        t = t_next;
        step += 1;
        rhs(w, t, &y, &mut fy, &mut m, &mut f);
        while next_out <= t + 1e-12 {
            let ys = hermite((next_out - t_prev) / h, h, &y_prev, &f_prev, &y, &fy);
            sample(next_out, &ys, &mut rows);
            let speed = ys[xi].abs();
            if speed > v_stop {
                above = true;
            } else if above {
                let g = if prev_speed > speed {
                    (prev_speed - v_stop) / (prev_speed - speed)
                } else {
                    1.0
                };
                break 'run prev_t + g * (next_out - prev_t);
            }
            prev_speed = speed;
            prev_t = next_out;
            next_out += sc.output_every;
        }
    };
    csv.flush().expect("CSV flush");
    // Distance of x at the stop time, linear between samples.
    let k = rows
        .partition_point(|r| r[0] <= t_stop)
        .clamp(1, rows.len() - 1);
    let (a, b) = (&rows[k - 1], &rows[k]);
    let x = a[1 + xi] + (b[1 + xi] - a[1 + xi]) * (t_stop - a[0]) / (b[0] - a[0]);
    (t_stop, x - rows[0][1 + xi])
}

fn criterion_dir() -> Option<PathBuf> {
    // <target>/release/deps/stop_braking-<hash>
    let exe = std::env::current_exe().ok()?;
    Some(exe.parent()?.parent()?.parent()?.join("criterion"))
}

fn bench(c: &mut Criterion) {
    let (model, sc) = scenario();
    let wagon = Wagon::spec_a(0.0);
    let (dir_b, dir_c) = (out_dir("builder"), out_dir("closed-form"));
    let (tb, db) = builder_run(&model, &sc, &dir_b, Backend::Auto);
    let (ti, di) = builder_run(&model, &sc, &dir_b, Backend::Interpreted);
    assert!(
        (di - db).abs() <= 1e-9 * db && (ti - tb).abs() <= 1e-9 * tb,
        "the back ends stop apart: compiled {db} m at {tb} s, interpreted {di} m at {ti} s"
    );
    let (tc, dc) = closed_form_run(&wagon, &sc, &dir_c);
    let rel = (db - dc).abs() / dc.abs();
    assert!(
        rel <= 1e-6,
        "stop distances differ: builder {db} m at {tb} s, closed form {dc} m at {tc} s (rel {rel:e})"
    );
    eprintln!(
        "wagon case b: stop at {tb:.3} s after {db:.4} m (builder), {tc:.3} s after {dc:.4} m (closed form), rel {rel:.2e}"
    );
    if let Some(dir) = criterion_dir() {
        let dir = dir.join("stop_braking_case_b");
        let json = format!(
            "{{\"stop_time_s\": {tb}, \"stop_distance_m\": {db}, \"closed_form_stop_time_s\": {tc}, \"closed_form_stop_distance_m\": {dc}}}\n"
        );
        if std::fs::create_dir_all(&dir).is_ok() {
            let _ = std::fs::write(dir.join("run.json"), json);
        }
    }

    let mut group = c.benchmark_group("stop_braking_case_b");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(8));
    group.bench_function("builder_run", |b| {
        b.iter(|| builder_run(&model, &sc, &dir_b, Backend::Auto))
    });
    group.bench_function("builder_run_interpreted", |b| {
        b.iter(|| builder_run(&model, &sc, &dir_b, Backend::Interpreted))
    });
    group.bench_function("closed_form_run", |b| {
        b.iter(|| closed_form_run(&wagon, &sc, &dir_c))
    });
    group.finish();
    let _ = std::fs::remove_dir_all(&dir_b);
    let _ = std::fs::remove_dir_all(&dir_c);
}

criterion_group!(benches, bench);
criterion_main!(benches);
