//! Regularised sign function.
//!
//! Coulomb-type laws (`mu * sign(v)`) jump by `2*mu` at zero speed. An
//! integrator stepping across the jump makes the force flip every step
//! (chatter), and a Jacobian of the jump does not exist. Replacing sign(v)
//! by a smooth or continuous ramp of width `v_eps` makes the law
//! continuous; the price is a small creep below `v_eps`, so `v_eps` should
//! be well below the speeds of interest (for example 1e-3 m/s).
//!
//! Source: ferrovia (the wagon spec asks every model to state its
//! regularisation, for example tanh(v/v_eps)).

use ferrovia_expr::Scalar;

use super::{ParamError, positive};

/// How sign(v) is evaluated near v = 0. `v_eps` is in the unit of the
/// argument (m/s for a speed).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum SignRegularisation {
    /// sign(v): -1, 0 (at v = 0), +1. Chatters in time integration.
    #[default]
    Exact,
    /// tanh(v/v_eps): smooth; 0.76 at v = v_eps, 0.995 at 3*v_eps.
    Tanh { v_eps: f64 },
    /// Saturated linear ramp v/v_eps, clamped to [-1, 1]: exact beyond
    /// v_eps, continuous but with kinks at ±v_eps.
    Linear { v_eps: f64 },
}

impl SignRegularisation {
    /// tanh(v/v_eps) with a validated `v_eps > 0`.
    pub fn tanh(v_eps: f64) -> Result<Self, ParamError> {
        Ok(Self::Tanh {
            v_eps: positive("v_eps", v_eps)?,
        })
    }

    /// The saturated linear ramp with a validated `v_eps > 0`.
    pub fn linear(v_eps: f64) -> Result<Self, ParamError> {
        Ok(Self::Linear {
            v_eps: positive("v_eps", v_eps)?,
        })
    }

    /// Checks `v_eps > 0` of a value built from the enum variants directly
    /// (laws holding a regularisation call this in their `new`).
    pub fn validate(&self) -> Result<(), ParamError> {
        match *self {
            Self::Exact => Ok(()),
            Self::Tanh { v_eps } | Self::Linear { v_eps } => positive("v_eps", v_eps).map(|_| ()),
        }
    }

    /// The (regularised) sign of `v`, in [-1, 1] and odd in `v`. Generic
    /// (branch-free) so that elements can be traced.
    #[inline]
    pub fn sign<S: Scalar>(&self, v: S) -> S {
        match *self {
            Self::Exact => v.sign(),
            Self::Tanh { v_eps } => (v / v_eps).tanh(),
            Self::Linear { v_eps } => (v / v_eps).max(S::c(-1.0)).min(S::c(1.0)),
        }
    }

    /// d sign / dv. `Exact` gives 0 everywhere (its Dirac at 0 is left
    /// out); `Linear` gives 1/v_eps for |v| < v_eps and 0 from ±v_eps on.
    pub fn derivative(&self, v: f64) -> f64 {
        match *self {
            Self::Exact => 0.0,
            Self::Tanh { v_eps } => {
                let t = (v / v_eps).tanh();
                (1.0 - t * t) / v_eps
            }
            Self::Linear { v_eps } => {
                if v.abs() < v_eps {
                    1.0 / v_eps
                } else {
                    0.0
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::laws::testing::{assert_close, assert_derivative};
    use proptest::prelude::*;

    #[test]
    fn exact_sign() {
        let s = SignRegularisation::Exact;
        assert_eq!(s.sign(2.0), 1.0);
        assert_eq!(s.sign(-1e-300), -1.0);
        assert_eq!(s.sign(0.0), 0.0);
        assert_eq!(s.derivative(0.5), 0.0);
    }

    #[test]
    fn tanh_values() {
        let s = SignRegularisation::tanh(1e-3).unwrap();
        assert_eq!(s.sign(0.0), 0.0);
        assert_close(s.sign(1e-3), 1f64.tanh(), 1e-15, 0.0);
        assert_close(s.sign(-2e-3), -(2f64.tanh()), 1e-15, 0.0);
        assert_eq!(s.sign(1.0), 1.0);
        assert_close(s.derivative(0.0), 1e3, 1e-15, 0.0);
        // Far from zero: no overflow, derivative 0.
        assert_eq!(s.sign(-1e300), -1.0);
        assert_eq!(s.derivative(1e300), 0.0);
    }

    #[test]
    fn linear_values() {
        let s = SignRegularisation::linear(0.1).unwrap();
        assert_close(s.sign(0.05), 0.5, 1e-15, 0.0);
        assert_close(s.sign(-0.025), -0.25, 1e-15, 0.0);
        assert_eq!(s.sign(0.2), 1.0);
        assert_eq!(s.sign(-0.1), -1.0);
        assert_close(s.derivative(0.05), 10.0, 1e-15, 0.0);
        assert_eq!(s.derivative(0.1), 0.0);
        assert_eq!(s.derivative(-0.3), 0.0);
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let t = SignRegularisation::tanh(0.01).unwrap();
        let l = SignRegularisation::linear(0.01).unwrap();
        for v in [-0.05, -0.012, -0.003, 0.0, 0.001, 0.0099, 0.02] {
            assert_derivative(|v| t.sign(v), t.derivative(v), v);
        }
        for v in [-0.05, -0.003, 0.0, 0.001, 0.005, 0.02] {
            assert_derivative(|v| l.sign(v), l.derivative(v), v);
        }
    }

    #[test]
    fn invalid_v_eps_is_refused() {
        assert!(SignRegularisation::tanh(0.0).is_err());
        assert!(SignRegularisation::linear(-1.0).is_err());
        assert!(SignRegularisation::tanh(f64::NAN).is_err());
        assert!(SignRegularisation::Tanh { v_eps: 0.0 }.validate().is_err());
        assert!(SignRegularisation::Exact.validate().is_ok());
    }

    proptest! {
        #[test]
        fn odd_and_bounded(v in -1e3f64..1e3, eps in 1e-6f64..10.0) {
            for s in [
                SignRegularisation::Exact,
                SignRegularisation::tanh(eps).unwrap(),
                SignRegularisation::linear(eps).unwrap(),
            ] {
                let y = s.sign(v);
                prop_assert!((-1.0..=1.0).contains(&y));
                prop_assert_eq!(s.sign(-v), -y);
                prop_assert!(y * v >= 0.0);
                prop_assert!(s.derivative(v) >= 0.0);
            }
        }
    }
}
