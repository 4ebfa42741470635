//! Unilateral linear spring-damper (seed 001 eq. 1, trailer-car brake pads).
//!
//! `f = max(0, k*r + c*r')` if r > 0, else 0.
//!
//! r is the penetration (m, positive when the bodies overlap), r' its rate;
//! f (N) >= 0 is the compressive force pushing the bodies apart. The seed
//! writes `k*r + c*r'` for r > 0; the clamp at 0 is ours: a separating pad
//! with a large r' would otherwise *pull* the pad to the disc, which a
//! contact cannot do.

use ferrovia_expr::Scalar;

use super::{ParamError, non_negative};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnilateralSpringDamper {
    /// Contact stiffness, N/m, >= 0.
    pub k: f64,
    /// Contact damping, N s/m, >= 0.
    pub c: f64,
}

impl UnilateralSpringDamper {
    pub fn new(k: f64, c: f64) -> Result<Self, ParamError> {
        Ok(Self {
            k: non_negative("k", k)?,
            c: non_negative("c", c)?,
        })
    }

    /// Contact force f(r, r') >= 0, N.
    pub fn eval<S: Scalar>(&self, r: S, r_dot: S) -> S {
        // -r >= 0: no contact (r = 0 included, whatever r').
        S::select(
            -r,
            || S::c(0.0),
            || (r * self.k + r_dot * self.c).max(S::c(0.0)),
        )
    }

    /// Whether the force is on its linear branch (in contact and pushing).
    fn active(&self, r: f64, r_dot: f64) -> bool {
        r > 0.0 && self.k * r + self.c * r_dot > 0.0
    }

    /// df/dr: `k` on the active branch, else 0.
    pub fn derivative_r(&self, r: f64, r_dot: f64) -> f64 {
        if self.active(r, r_dot) { self.k } else { 0.0 }
    }

    /// df/dr': `c` on the active branch, else 0.
    pub fn derivative_r_dot(&self, r: f64, r_dot: f64) -> f64 {
        if self.active(r, r_dot) { self.c } else { 0.0 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::laws::testing::{assert_close, assert_derivative};
    use proptest::prelude::*;

    /// Trailer-car pad: k_y = 5e7 N/m, c_y = 3e3 N s/m.
    fn pad() -> UnilateralSpringDamper {
        UnilateralSpringDamper::new(5.0e7, 3.0e3).unwrap()
    }

    #[test]
    fn by_hand() {
        let p = pad();
        assert_close(p.eval(1e-4, 0.0), 5e3, 1e-14, 0.0);
        assert_close(p.eval(1e-4, 0.5), 5e3 + 1.5e3, 1e-14, 0.0);
        assert_close(p.eval(1e-4, -1.0), 2e3, 1e-14, 0.0);
        // Steady braked state of the trailer-car spec: f = 12947.4 N means
        // r = f/k_y = 2.589e-4 m.
        assert_close(p.eval(12947.4 / 5e7, 0.0), 12947.4, 1e-12, 0.0);
    }

    #[test]
    fn no_contact_gives_zero() {
        let p = pad();
        assert_eq!(p.eval(0.0, 10.0), 0.0);
        assert_eq!(p.eval(-1e-3, 10.0), 0.0);
        assert_eq!(p.derivative_r(-1e-3, 10.0), 0.0);
        assert_eq!(p.derivative_r_dot(0.0, 10.0), 0.0);
    }

    #[test]
    fn damping_cannot_pull() {
        let p = pad();
        // k*r + c*r' = 5e3 - 3e4 < 0 while still in contact.
        assert_eq!(p.eval(1e-4, -10.0), 0.0);
        assert_eq!(p.derivative_r(1e-4, -10.0), 0.0);
        assert_eq!(p.derivative_r_dot(1e-4, -10.0), 0.0);
    }

    #[test]
    fn derivatives() {
        let p = pad();
        let (r, v) = (2e-4, 0.3);
        assert_eq!(p.derivative_r(r, v), 5e7);
        assert_eq!(p.derivative_r_dot(r, v), 3e3);
        assert_derivative(|r| p.eval(r, v), p.derivative_r(r, v), r);
        assert_derivative(|v| p.eval(r, v), p.derivative_r_dot(r, v), v);
        assert!(UnilateralSpringDamper::new(-1.0, 0.0).is_err());
        assert!(UnilateralSpringDamper::new(1.0, -1.0).is_err());
    }

    proptest! {
        #[test]
        fn never_negative(r in -1.0f64..1.0, r_dot in -1e3f64..1e3, k in 0.0f64..1e9, c in 0.0f64..1e6) {
            let law = UnilateralSpringDamper::new(k, c).unwrap();
            let f = law.eval(r, r_dot);
            prop_assert!(f >= 0.0);
            if r <= 0.0 {
                prop_assert_eq!(f, 0.0);
            }
        }
    }
}
