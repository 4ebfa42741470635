//! Bilinear damper along a track axis (seed 002; trailer-car spec).
//!
//! Delta' = v(first) - v(second) along `axis` (m/s); force on the first body
//! -f_bl(Delta'), f_bl(v) = C1 v for |v| < v0, else sign(v)(C1 v0 + C2(|v| - v0))
//! (N), reaction on the second. Reports `force` = -f_bl (on the first body).

use ferrovia_expr::Scalar;
use ferrovia_model::BilinearDamperDef;

use super::axial::{Axial, AxialLaw};
use crate::Context;
use crate::laws::ParamError;
use crate::laws::bilinear_damper::BilinearDamper as Law;

/// The bilinear damper: the [`Axial`] shell over f_bl.
pub type BilinearDamper = Axial<Law>;

impl BilinearDamper {
    pub fn new(name: String, d: &BilinearDamperDef) -> Result<Self, ParamError> {
        let law = Law::new(d.c1, d.c2, d.v0)?;
        Ok(Axial::along_axis(name, d.first, d.second, d.axis, 0.0, law))
    }
}

impl AxialLaw for Law {
    const QUANTITIES: &'static [&'static str] = &["force"];
    fn force<S: Scalar>(&self, _: &Context<'_, S>, _: S, dv: S, out: &mut [S]) -> S {
        let f = -self.eval(dv);
        out[0] = f;
        f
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
    fn both_branches() {
        let e = BilinearDamper::new(
            "d".into(),
            &BilinearDamperDef {
                first: Point {
                    body: Some(0),
                    offset: [0.0; 3],
                },
                second: Point {
                    body: None,
                    offset: [0.0; 3],
                },
                axis: 1,
                c1: 58.8e3,
                c2: 6.10e3,
                v0: 0.15,
            },
        )
        .expect("valid");
        let mut st = Stage::new(1);
        st.v[0][1] = 0.075;
        assert!((st.run(0.0, &e)[0] + 58.8e3 * 0.075).abs() < 1e-6);
        st.v[0][1] = -0.3;
        assert!((st.run(0.0, &e)[0] - (58.8e3 * 0.15 + 6.10e3 * 0.15)).abs() < 1e-6);
        assert!((st.w[0][1] - (58.8e3 * 0.15 + 6.10e3 * 0.15)).abs() < 1e-6);
    }
    #[test]
    fn traced_law_is_applied_law_on_both_slopes() {
        use crate::elements::testing::{Rng, assert_trace_matches};
        let e = BilinearDamper::new(
            "d".into(),
            &BilinearDamperDef {
                first: Point {
                    body: Some(0),
                    offset: [0.3, 0.0, 0.1],
                },
                second: Point {
                    body: Some(1),
                    offset: [0.0, 0.2, 0.0],
                },
                axis: 2,
                c1: 13e3,
                c2: 6.5e3,
                v0: 0.05,
            },
        )
        .expect("valid");
        let mut rng = Rng::new(4);
        let states: Vec<_> = (0..32).map(|_| rng.state(2, 0.02, 0.1)).collect();
        let f = crate::functions::Functions::default();
        let outs = assert_trace_matches(&e, &f, &states);
        let fast = outs.iter().filter(|o| o[0].abs() > 13e3 * 0.05).count();
        assert!(fast > 0 && fast < outs.len(), "both slopes reached: {fast}");
    }
}
