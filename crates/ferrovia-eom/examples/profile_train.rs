//! A fixed amount of work for instruction-count profiling of the sparse
//! path at scale (benchmark case c): `valgrind --tool=callgrind
//! target/release/examples/profile_train [N_WAGONS] [CALLS]` builds the
//! freight train of N_WAGONS (default 100) wagons and runs CALLS (default
//! 100) `evaluate_sparse` calls at the bench's braking state, then prints
//! a checksum so that nothing is optimised away. Divide the inclusive count
//! of `evaluate_sparse` by CALLS and N_WAGONS: constant instructions per
//! wagon mean the algorithm is linear, whatever the wall time does (also
//! printed, per call and per wagon, to stderr). `--cache-sim=yes
//! --toggle-collect='*evaluate_sparse*'` counts the cache lines one
//! evaluation reads per wagon.

use ferrovia_eom::System;

fn main() {
    let mut args = std::env::args().skip(1);
    let mut arg = |default: usize| args.next().and_then(|a| a.parse().ok()).unwrap_or(default);
    let (n_wagons, calls) = (arg(100), arg(100));
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../models/freight-train.yaml"
    );
    let (model, _) = ferrovia_model::load_model(
        std::path::Path::new(path),
        &[("n_wagons".into(), n_wagons as f64)],
    )
    .unwrap_or_else(|r| panic!("{}", r.render()));
    let system = System::new(&model).expect("system");
    let mut ws = system.sparse_workspace();
    let n = system.n();
    // The bench's state: braking at about 20 m/s, couplers engaged.
    let (mut q, mut qd) = (vec![0.0; n], vec![0.0; n]);
    for (i, c) in system.coordinates().iter().enumerate() {
        let w = i as f64 / 7.0;
        match c.rsplit('.').next() {
            Some("x") => {
                q[i] = 0.02 * (w * 1.7).sin();
                qd[i] = 20.0 + 0.1 * w.cos();
            }
            Some("phik1") => qd[i] = 19.9 / 0.46,
            Some("phik2") => qd[i] = 19.9 / 0.455,
            _ => {
                q[i] = 1e-4 * (w + i as f64).sin();
                qd[i] = 1e-3 * (w - i as f64).cos();
            }
        }
    }
    let mut sum = 0.0;
    let start = std::time::Instant::now();
    for _ in 0..calls {
        system
            .evaluate_sparse(&mut ws, std::hint::black_box(5.0), &q, &qd)
            .expect("evaluates");
        sum += ws.f[0] + ws.m_sparse.data()[0];
    }
    let per_call = start.elapsed().as_secs_f64() / calls.max(1) as f64;
    eprintln!(
        "{n_wagons} wagons: {:.3} us per evaluate_sparse, {:.3} us per wagon (wall time: noisy on a shared machine)",
        per_call * 1e6,
        per_call * 1e6 / n_wagons.max(1) as f64
    );
    println!("{sum:e}");
}
