//! What a profile table costs the `wheel_rail` element (issue 16,
//! BENCHMARKS.md): `models/wheelset-s1002.yaml` (one wheelset, two contacts
//! on the S1002/UIC60 table) against the same model with both contacts on
//! the cone, one `evaluate` (M and F) each, at lateral displacements across
//! the table. (profiles - cone)/2 is what the table lookup, and the second
//! contact point where there is one, add per wheel (target: under 50 ns).
//! The table build itself is `ferrovia-contact`'s bench `contact_table`.
//!
//! Criterion's times need a quiet machine; `examples/wheel_rail_table_count/`
//! gives the same comparison as instruction counts under callgrind.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};

#[path = "../examples/wheel_rail_table_count/common.rs"]
mod common;

fn evaluate(c: &mut Criterion) {
    let mut g = c.benchmark_group("wheel_rail_table");
    for (name, sys) in [
        ("wheelset_s1002/cone", common::system(false)),
        ("wheelset_s1002/profiles", common::system(true)),
    ] {
        let mut ws = sys.workspace();
        let (mut q, qd) = (vec![0.0; sys.n()], common::velocities(&sys));
        let y = common::index(&sys, "w.y");
        let ys = common::displacements();
        g.bench_function(name, |b| {
            let mut k = 0;
            b.iter(|| {
                q[y] = ys[k % ys.len()];
                k += 1;
                sys.evaluate(&mut ws, 0.0, black_box(&q), &qd)
                    .expect("evaluate");
                black_box(ws.f[0])
            })
        });
    }
    g.finish();
}

criterion_group!(benches, evaluate);
criterion_main!(benches);
