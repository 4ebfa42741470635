//! Instruction counts for issue 16's BENCHMARKS.md rows (callgrind; wall
//! time needs a quiet machine). `MODE N`:
//!
//! - `build N`: N builds of the S1002/UIC60 table, 0.05 mm over +-12 mm;
//! - `lookup N`: one such build, then N table lookups (both wheels);
//! - `cone N`, `profiles N`: N `evaluate` calls of `models/wheelset-s1002.yaml`
//!   with its contacts on a cone or on the profile table.
//!
//! Run each mode at two N under `valgrind --tool=callgrind` on a release
//! build; the difference of the totals over the difference of N is the
//! count per call, free of the set-up:
//!
//! ```sh
//! cargo build --release -p ferrovia-eom --example wheel_rail_table_count
//! valgrind --tool=callgrind --callgrind-out-file=/dev/null \
//!     target/release/examples/wheel_rail_table_count profiles 1000
//! ```

use std::hint::black_box;
use std::path::Path;

use ferrovia_contact::{ContactTable, Grid, Kind, Placement, Profile, SearchOptions, Wheelset};

mod common;

fn wheelset() -> Wheelset {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../ferrovia-contact/data");
    let wheel = Profile::load(&dir.join("MBench_S1002_v3.prw"), Kind::Wheel).expect("wheel");
    let rail = Profile::load(&dir.join("MBench_UIC60_v3.prr"), Kind::Rail).expect("rail");
    Wheelset::new(wheel, rail, Placement::default(), SearchOptions::default()).expect("placement")
}

const GRID: Grid = Grid {
    from: -12e-3,
    step: 0.05e-3,
    to: 12e-3,
};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (mode, n) = match args.as_slice() {
        [_, mode, n] => (mode.as_str(), n.parse::<usize>().expect("N, a count")),
        _ => {
            eprintln!("usage: wheel_rail_table_count build|lookup|cone|profiles N");
            std::process::exit(2);
        }
    };
    let mut acc = 0.0;
    match mode {
        "build" => {
            let ws = wheelset();
            for _ in 0..n {
                let t = ContactTable::build(black_box(&ws), GRID, 0.0, None).expect("table");
                acc += t.e0;
            }
        }
        "lookup" => {
            let t = ContactTable::build(&wheelset(), GRID, 0.0, None).expect("table");
            let ys = common::displacements();
            for k in 0..n {
                let l = t.lookup(black_box(ys[k % ys.len()]));
                acc += l.wheels[0].angle + l.wheels[1].radius + l.second_gap[0];
            }
        }
        "cone" | "profiles" => {
            let sys = common::system(mode == "profiles");
            let mut ws = sys.workspace();
            let (mut q, qd) = (vec![0.0; sys.n()], common::velocities(&sys));
            let y = common::index(&sys, "w.y");
            let ys = common::displacements();
            for k in 0..n {
                q[y] = ys[k % ys.len()];
                sys.evaluate(&mut ws, 0.0, black_box(&q), &qd)
                    .expect("evaluate");
                acc += ws.f[0];
            }
        }
        _ => {
            eprintln!("unknown mode {mode}: build, lookup, cone or profiles");
            std::process::exit(2);
        }
    }
    println!("{mode} x {n}: {acc}");
}
