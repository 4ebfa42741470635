//! The generated module of the two-axle wagon (`generated/two_axle_wagon.rs`,
//! compiled in) against
//! - the interpreted builder (`System::evaluate` and `solve`): M, F and all
//!   24 element outputs, at the spec's states S0 and S1 and at random states;
//! - a hand-written closed form of the seed's equations
//!   (`ferrovia-eom/benches/closed_form/wagon.rs`, written without the
//!   builder): q'' at the same states (its rows are the seed's, an invertible
//!   combination of the builder's, so M and F differ but q'' does not).
//!
//! That the module is current (re-emitted from a fresh trace, the same text)
//! is `tests/generated.rs`'s `committed_modules_are_current`.

#[path = "../generated/two_axle_wagon.rs"]
mod generated;

#[path = "../../ferrovia-eom/benches/closed_form/wagon.rs"]
#[allow(dead_code)]
mod closed_form;

use ferrovia_codegen::reference::WAGON_ZETA_AMP;
use ferrovia_eom::System;
use proptest::prelude::*;

fn system() -> System {
    let path = std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../models/two-axle-wagon.yaml"
    ));
    let (model, _) = ferrovia_model::load_model(path, &[("zeta_amp".into(), WAGON_ZETA_AMP)])
        .unwrap_or_else(|r| panic!("{}", r.render()));
    System::new(&model).expect("system")
}

/// |a - b| <= tol (|a| + |b|) + floor.
fn close(a: f64, b: f64, tol: f64, floor: f64) -> bool {
    (a - b).abs() <= tol * (a.abs() + b.abs()) + floor
}

/// Generated M, F, q'' and outputs against the builder's; q'' against the
/// closed form's.
#[allow(clippy::needless_range_loop)] // rows and columns of two matrices
fn check(system: &System, t: f64, q: &[f64; 7], qd: &[f64; 7]) {
    let mut ws = system.workspace();
    system
        .accelerations(&mut ws, t, q, qd)
        .expect("builder solves");
    let (mut m, mut f) = ([[0.0; 7]; 7], [0.0; 7]);
    generated::evaluate(t, q, qd, &mut m, &mut f);
    // F balances weights of ~2.5e5 N against preloads: round-off is
    // relative to that scale, not to a small F.
    let f_scale = 1e-12 * 3e5;
    for i in 0..7 {
        for j in 0..7 {
            assert!(
                close(m[i][j], ws.m[(i, j)], 1e-13, 1e-9),
                "M[{i}][{j}] {} vs {}",
                m[i][j],
                ws.m[(i, j)]
            );
        }
        assert!(
            close(f[i], ws.f[i], 1e-13, f_scale),
            "F[{i}] {} vs {}",
            f[i],
            ws.f[i]
        );
    }
    let mut out = [0.0; generated::K];
    let qdd: [f64; 7] = std::array::from_fn(|i| ws.qdd[i]);
    generated::outputs(t, q, qd, &qdd, &mut out);
    let mut k = 0;
    for (name, quantities) in system.forces(&ws) {
        for (quantity, value) in quantities {
            assert_eq!(generated::OUTPUTS[k], (name, quantity));
            assert!(
                close(out[k], value, 1e-12, 1e-6),
                "{name}.{quantity}: {} vs {value}",
                out[k]
            );
            k += 1;
        }
    }
    assert_eq!(k, generated::K);

    let wagon = closed_form::Wagon::spec_a(WAGON_ZETA_AMP);
    let (mut mc, mut fc) = ([[0.0; 7]; 7], [0.0; 7]);
    wagon.evaluate(t, q, qd, &mut mc, &mut fc);
    assert!(
        closed_form::solve7(&mut mc, &mut fc),
        "closed form singular"
    );
    assert!(closed_form::solve7(&mut m, &mut f), "generated M singular");
    let norm = fc.iter().map(|v| v * v).sum::<f64>().sqrt();
    for i in 0..7 {
        assert!(
            (f[i] - fc[i]).abs() <= 1e-9 * norm,
            "q''[{i}]: generated {} closed form {}",
            f[i],
            fc[i]
        );
    }
}

#[test]
fn the_module_is_the_wagon_of_the_model() {
    let system = system();
    assert_eq!(generated::N, system.n());
    assert_eq!(generated::COORDINATES.as_slice(), system.coordinates());
}

#[test]
fn generated_wagon_at_the_spec_states() {
    let system = system();
    let s1_q = [1.3, 0.002, -0.001, 0.0005, -0.0003, 0.0, 0.0];
    let s1_qd = [
        27.78,
        0.01,
        -0.008,
        0.012,
        -0.005,
        27.70 / 0.46,
        27.70 / 0.455,
    ];
    let s0_qd = [27.78, 0.0, 0.0, 0.0, 0.0, 27.70 / 0.46, 27.70 / 0.455];
    check(&system, 5.0, &[0.0; 7], &s0_qd);
    check(&system, 5.0, &s1_q, &s1_qd);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Braking (block force rising in t), wheels sliding or rolling, any
    /// position on the track.
    #[test]
    fn generated_wagon_at_random_states(
        q in prop::array::uniform7(-0.01f64..0.01),
        qd in prop::array::uniform7(-0.5f64..0.5),
        x in 0.0f64..800.0,
        v in 0.5f64..40.0,
        slip in prop::array::uniform2(-0.3f64..0.3),
        t in 0.0f64..30.0,
    ) {
        let system = system();
        let mut q = q;
        let mut qd = qd;
        q[0] = x;
        qd[0] = v;
        qd[5] = v / 0.46 * (1.0 + slip[0]);
        qd[6] = v / 0.455 * (1.0 + slip[1]);
        check(&system, t, &q, &qd);
    }
}
