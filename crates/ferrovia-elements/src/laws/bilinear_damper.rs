//! Bilinear damper of seed 002 (trailer-car spec): a steep slope `c1` up to
//! the blow-off speed `v0`, a shallow slope `c2` beyond, as a hydraulic
//! damper with relief valves behaves.
//!
//! `f_bl(v) = c1*v` for |v| < v0, else `sign(v)*(c1*v0 + c2*(|v| - v0))`.
//!
//! v is the rate of the element's deflection Delta' (m/s); f_bl (N) has the
//! sign of v and is the force that resists it: the element applies
//! `-f_bl(Delta')` to its first body and `+f_bl` to the second.

use ferrovia_expr::Scalar;

use super::{ParamError, non_negative, positive};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BilinearDamper {
    /// Slope below the blow-off speed, N s/m, >= 0.
    pub c1: f64,
    /// Slope above the blow-off speed, N s/m, >= 0.
    pub c2: f64,
    /// Blow-off speed, m/s, > 0.
    pub v0: f64,
}

impl BilinearDamper {
    pub fn new(c1: f64, c2: f64, v0: f64) -> Result<Self, ParamError> {
        Ok(Self {
            c1: non_negative("c1", c1)?,
            c2: non_negative("c2", c2)?,
            v0: positive("v0", v0)?,
        })
    }

    /// f_bl(v), N. Continuous at ±v0.
    pub fn eval<S: Scalar>(&self, v: S) -> S {
        // Beyond v0, sign(v) = ±1 exactly: the product is the copysign.
        S::select(
            v.abs() - self.v0,
            || ((v.abs() - self.v0) * self.c2 + self.c1 * self.v0) * v.sign(),
            || v * self.c1,
        )
    }

    /// d f_bl / dv: `c1` for |v| < v0, `c2` from ±v0 on.
    pub fn derivative(&self, v: f64) -> f64 {
        if v.abs() < self.v0 { self.c1 } else { self.c2 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::laws::testing::{assert_close, assert_derivative, finite};
    use proptest::prelude::*;

    /// Primary vertical damper of the trailer car: 13e3, 6.5e3 N s/m, 0.01 m/s.
    fn primary() -> BilinearDamper {
        BilinearDamper::new(13e3, 6.5e3, 0.01).unwrap()
    }

    #[test]
    fn branches_by_hand() {
        let d = primary();
        // ±v0/2: c1*v.
        assert_close(d.eval(0.005), 65.0, 1e-14, 0.0);
        assert_close(d.eval(-0.005), -65.0, 1e-14, 0.0);
        // ±2*v0: c1*v0 + c2*v0 = 130 + 65.
        assert_close(d.eval(0.02), 195.0, 1e-14, 0.0);
        assert_close(d.eval(-0.02), -195.0, 1e-14, 0.0);
        assert_eq!(d.eval(0.0), 0.0);
    }

    #[test]
    fn continuous_at_v0() {
        let d = primary();
        for v0 in [0.01, -0.01] {
            let below = d.eval(v0 * (1.0 - 1e-12));
            let at = d.eval(v0);
            let above = d.eval(v0 * (1.0 + 1e-12));
            assert_close(at, 130.0f64.copysign(v0), 1e-14, 0.0);
            assert_close(below, at, 1e-9, 0.0);
            assert_close(above, at, 1e-9, 0.0);
        }
    }

    #[test]
    fn derivative_by_branch() {
        let d = primary();
        assert_eq!(d.derivative(0.005), 13e3);
        assert_eq!(d.derivative(-0.02), 6.5e3);
        assert_eq!(d.derivative(0.01), 6.5e3);
        for v in [-0.05, -0.004, 0.0, 0.003, 0.2] {
            assert_derivative(|v| d.eval(v), d.derivative(v), v);
        }
    }

    #[test]
    fn invalid_parameters() {
        assert!(BilinearDamper::new(-1.0, 1.0, 0.1).is_err());
        assert!(BilinearDamper::new(1.0, -1.0, 0.1).is_err());
        assert!(BilinearDamper::new(1.0, 1.0, 0.0).is_err());
        assert!(BilinearDamper::new(1.0, 1.0, -0.1).is_err());
        assert!(BilinearDamper::new(f64::INFINITY, 1.0, 0.1).is_err());
    }

    proptest! {
        #[test]
        fn odd_and_dissipative(v in finite()) {
            let d = BilinearDamper::new(4.9e6, 1.0e4, 0.015).unwrap();
            let f = d.eval(v);
            prop_assert!(!f.is_nan());
            prop_assert_eq!(d.eval(-v), -f);
            prop_assert!(f * v >= 0.0);
        }
    }
}
