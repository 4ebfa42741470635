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

mod common;

use common::{assert_closed_form_qdd, assert_wagon_m_f, braking_state, near, spec_states, wagon};
use ferrovia_eom::System;
use proptest::prelude::*;

/// Generated M, F, q'' and outputs against the builder's; q'' against the
/// closed form's.
fn check(system: &System, t: f64, q: &[f64; 7], qd: &[f64; 7]) {
    let mut ws = system.workspace();
    system
        .accelerations(&mut ws, t, q, qd)
        .expect("builder solves");
    let (mut m, mut f) = ([[0.0; 7]; 7], [0.0; 7]);
    generated::evaluate(t, q, qd, &mut m, &mut f);
    assert_wagon_m_f(&m, &f, &ws);
    let mut out = [0.0; generated::K];
    let qdd: [f64; 7] = std::array::from_fn(|i| ws.qdd[i]);
    generated::outputs(t, q, qd, &qdd, &mut out);
    let mut k = 0;
    for (name, quantities) in system.forces(&ws) {
        for (quantity, value) in quantities {
            assert_eq!(generated::OUTPUTS[k], (name, quantity));
            assert!(
                near(out[k], value, 1e-12, 1e-6),
                "{name}.{quantity}: {} vs {value}",
                out[k]
            );
            k += 1;
        }
    }
    assert_eq!(k, generated::K);

    assert_closed_form_qdd(t, q, qd, m, f);
}

#[test]
fn the_module_is_the_wagon_of_the_model() {
    let system = wagon();
    assert_eq!(generated::N, system.n());
    assert_eq!(generated::COORDINATES.as_slice(), system.coordinates());
}

#[test]
fn generated_wagon_at_the_spec_states() {
    let system = wagon();
    for (t, q, qd) in spec_states() {
        check(&system, t, &q, &qd);
    }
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
        let system = wagon();
        let (q, qd) = braking_state(q, qd, x, v, slip);
        check(&system, t, &q, &qd);
    }
}
