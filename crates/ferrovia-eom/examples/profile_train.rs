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

#[path = "../benches/freight/train.rs"]
#[allow(dead_code)]
mod freight;

fn main() {
    let mut args = std::env::args().skip(1);
    let mut arg = |default: usize| args.next().and_then(|a| a.parse().ok()).unwrap_or(default);
    let (n_wagons, calls) = (arg(100), arg(100));
    let system = freight::train(n_wagons);
    let mut ws = system.sparse_workspace();
    // The bench's state: braking at about 20 m/s, couplers engaged.
    let (q, qd) = freight::state(&system);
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
