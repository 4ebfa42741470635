//! Hertz normal contact (seed 001 eq. 13): N = (delta/G)^1.5 for delta > 0,
//! else 0 (N), delta = delta0 + u(first) - u(second) along `axis` (m), G in
//! m/N^(2/3). Pushes `first` back (-N) and `second` forward. Reports `force` = N.

use ferrovia_expr::Scalar;
use ferrovia_model::HertzDef;

use super::axial::{Axial, AxialLaw};
use crate::Context;
use crate::laws::ParamError;
use crate::laws::hertz::Hertz as Law;

/// The Hertz contact: the [`Axial`] shell over the Hertz law.
pub type HertzContact = Axial<Law>;

impl HertzContact {
    pub fn new(name: String, d: &HertzDef) -> Result<Self, ParamError> {
        let law = Law::new(d.g)?;
        let delta0 = d.initial_penetration;
        Ok(Axial::along_axis(
            name, d.first, d.second, d.axis, delta0, law,
        ))
    }
}

impl AxialLaw for Law {
    const QUANTITIES: &'static [&'static str] = &["force"];
    fn force<S: Scalar>(&self, _: &Context<'_, S>, delta: S, _: S, out: &mut [S]) -> S {
        let n = self.eval(delta);
        out[0] = n;
        -n
    }
    fn energy(&self, delta: f64) -> f64 {
        // integral of (x/G)^1.5 dx = 0.4 x^2.5 / G^1.5
        let x = delta.max(0.0);
        0.4 * x.powf(2.5) / self.g.powf(1.5)
    }
}

/// What the kind's tests name beside the kind.
#[cfg(test)]
use ferrovia_model::Point;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::elements::testing::Stage;

    #[test]
    fn static_load_of_the_trailer_spec() {
        let g = 3.86e-8 * 0.46f64.powf(-0.115);
        let delta0 = g * 69486.2f64.powf(2.0 / 3.0);
        assert!((delta0 - 7.1335e-5).abs() < 5e-9);
        let e = HertzContact::new(
            "c".into(),
            &HertzDef {
                first: Point {
                    body: Some(0),
                    offset: [0.0; 3],
                },
                second: Point {
                    body: None,
                    offset: [0.0; 3],
                },
                axis: 2,
                g,
                initial_penetration: delta0,
            },
        )
        .expect("valid");
        let mut st = Stage::new(1);
        assert!((st.run(0.0, &e)[0] - 69486.2).abs() < 1e-6);
        st.u[0][2] = -2.0 * delta0;
        assert_eq!(st.run(0.0, &e)[0], 0.0);
    }
    #[test]
    fn traced_law_is_applied_law_in_and_out_of_contact() {
        use crate::elements::testing::{Rng, assert_trace_matches};
        let e = HertzContact::new(
            "h".into(),
            &HertzDef {
                first: Point {
                    body: Some(0),
                    offset: [0.0, 0.0, -0.46],
                },
                second: Point {
                    body: Some(1),
                    offset: [0.0; 3],
                },
                axis: 2,
                g: 4e-8,
                initial_penetration: 5e-5,
            },
        )
        .expect("valid");
        let mut rng = Rng::new(6);
        let states: Vec<_> = (0..32).map(|_| rng.state(2, 1e-4, 0.1)).collect();
        let f = crate::functions::Functions::default();
        let outs = assert_trace_matches(&e, &f, &states);
        let closed = outs.iter().filter(|o| o[0] > 0.0).count();
        assert!(closed > 0 && closed < outs.len(), "{closed}");
    }
}
