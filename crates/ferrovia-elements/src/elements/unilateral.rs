//! Unilateral linear spring-damper that never pulls (seed 001 eq. 1).
//!
//! Penetration r = r0 + u(first) - u(second) along `axis` (m); force magnitude
//! f = max(0, k r + c r') for r > 0, else 0 (N), pushing `first` back (-f)
//! and `second` forward (+f). Reports `force` = f >= 0.

use ferrovia_expr::Scalar;
use ferrovia_model::UnilateralDef;

use super::axial::{Axial, AxialLaw};
use crate::laws::ParamError;
use crate::laws::unilateral::UnilateralSpringDamper as Law;
use crate::{Context, Hinge};

/// The unilateral stop: the [`Axial`] shell over the law that never pulls.
pub type Unilateral = Axial<Law>;

impl Unilateral {
    pub fn new(name: String, d: &UnilateralDef) -> Result<Self, ParamError> {
        let law = Law::new(d.stiffness, d.damping)?;
        let r0 = d.initial_penetration;
        Ok(Axial::along_axis(name, d.first, d.second, d.axis, r0, law))
    }
}

impl AxialLaw for Law {
    const QUANTITIES: &'static [&'static str] = &["force"];
    fn force<S: Scalar>(&self, _: &Context<'_, S>, r: S, r_dot: S, out: &mut [S]) -> S {
        let f = self.eval(r, r_dot);
        out[0] = f;
        -f
    }
    fn energy(&self, r: f64) -> f64 {
        let r = r.max(0.0);
        0.5 * self.k * r * r
    }
    /// At rest f = k max(0, r): one hinge at r = 0 on the penetration r.
    fn hinges(&self) -> Option<Vec<Hinge>> {
        Some(vec![Hinge {
            k: self.k,
            c: 0.0,
            two_sided: false,
        }])
    }
}

/// What the kind's tests name beside the kind.
#[cfg(test)]
use {crate::ForceElement, ferrovia_model::Point};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::elements::testing::Stage;

    #[test]
    fn never_pulls() {
        let e = Unilateral::new(
            "pad".into(),
            &UnilateralDef {
                first: Point {
                    body: Some(0),
                    offset: [0.0; 3],
                },
                second: Point {
                    body: None,
                    offset: [0.0; 3],
                },
                axis: 1,
                stiffness: 5e7,
                damping: 3e3,
                initial_penetration: 0.0,
            },
        )
        .expect("valid");
        let mut st = Stage::new(1);
        st.u[0][1] = 1e-4;
        st.v[0][1] = 0.0;
        assert!((st.run(0.0, &e)[0] - 5e3).abs() < 1e-6);
        assert!((st.w[0][1] + 5e3).abs() < 1e-6);
        let pw = e.piecewise().expect("a stop has a kink");
        assert!((pw.force(1e-4) - 5e3).abs() < 1e-6);
        assert_eq!(pw.force(-1e-4), 0.0);
        st.v[0][1] = -10.0; // separating fast: damping would pull
        assert_eq!(st.run(0.0, &e)[0], 0.0);
        st.u[0][1] = -1e-4;
        st.v[0][1] = 10.0;
        assert_eq!(st.run(0.0, &e)[0], 0.0);
    }
    #[test]
    fn traced_law_is_applied_law_open_closed_and_unloading() {
        use crate::elements::testing::{Rng, assert_trace_matches};
        let e = Unilateral::new(
            "u".into(),
            &UnilateralDef {
                first: Point {
                    body: Some(0),
                    offset: [0.0, 0.0, -0.1],
                },
                second: Point {
                    body: Some(1),
                    offset: [0.0; 3],
                },
                axis: 2,
                stiffness: 5e7,
                damping: 3e5,
                initial_penetration: 1e-4,
            },
        )
        .expect("valid");
        let mut rng = Rng::new(5);
        let states: Vec<_> = (0..48).map(|_| rng.state(2, 2e-4, 0.1)).collect();
        let f = crate::functions::Functions::default();
        let outs = assert_trace_matches(&e, &f, &states);
        let pushing = outs.iter().filter(|o| o[0] > 0.0).count();
        assert!(pushing > 0 && pushing < outs.len(), "{pushing}");
    }
}
