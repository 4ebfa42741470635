//! Longitudinal connections between cars (seed 002, ballasted-train spec).
//!
//! Delta is the relative displacement of the joint's end points, positive
//! in *compression* (the cars approach), Delta' its rate. The force F (N)
//! is positive when it pushes the cars apart: the element applies +F to the
//! leading car j and -F to the trailing car j + 1. Both laws are odd.

use ferrovia_expr::Scalar;

use super::bilinear_damper::BilinearDamper;
use super::{ParamError, non_negative};

/// Coupler with slack and a stiffening knee (spec `coupler_{j}`):
/// `F = 0` for |Delta| < dx0; `sign(Delta)*k1*(|Delta| - dx0)` up to
/// |Delta| = x_knee; beyond, `sign(Delta)*(k1*(x_knee - dx0) + k2*(|Delta| - x_knee))`.
///
/// Spec symbols: k1 = K_cb1, k2 = K_cb2, x_knee = X_cb (the seed's X0CB,
/// "initial length", read as the knee).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coupler {
    /// Stiffness between the slack and the knee, N/m, >= 0.
    pub k1: f64,
    /// Stiffness beyond the knee, N/m, >= 0.
    pub k2: f64,
    /// Half slack, m, >= 0: free play on either side of Delta = 0.
    pub dx0: f64,
    /// Knee, m, >= dx0.
    pub x_knee: f64,
}

impl Coupler {
    pub fn new(k1: f64, k2: f64, dx0: f64, x_knee: f64) -> Result<Self, ParamError> {
        let dx0 = non_negative("dx0", dx0)?;
        let x_knee = non_negative("x_knee", x_knee)?;
        if x_knee < dx0 {
            return Err(ParamError::Order {
                lower: "dx0",
                lower_value: dx0,
                upper: "x_knee",
                upper_value: x_knee,
            });
        }
        Ok(Self {
            k1: non_negative("k1", k1)?,
            k2: non_negative("k2", k2)?,
            dx0,
            x_knee,
        })
    }

    /// F(Delta), N.
    pub fn eval<S: Scalar>(&self, delta: S) -> S {
        let d = delta.abs();
        let f = S::select(
            d - self.dx0,
            || {
                S::select(
                    S::c(self.x_knee) - d,
                    || (d - self.dx0) * self.k1,
                    || (d - self.x_knee) * self.k2 + self.k1 * (self.x_knee - self.dx0),
                )
            },
            || S::c(0.0),
        );
        f * delta.sign()
    }

    /// Elastic energy stored at Delta, J: the integral of F from 0 to Delta.
    pub fn energy(&self, delta: f64) -> f64 {
        let d = delta.abs();
        if d < self.dx0 {
            0.0
        } else if d <= self.x_knee {
            0.5 * self.k1 * (d - self.dx0).powi(2)
        } else {
            let a = self.x_knee - self.dx0;
            let b = d - self.x_knee;
            0.5 * self.k1 * a * a + self.k1 * a * b + 0.5 * self.k2 * b * b
        }
    }

    /// F(Delta) plus viscous damping `c * Delta'` of the engaged gear
    /// (|Delta| > dx0; none in the slack, where the cars do not touch). The
    /// total keeps the sign of Delta: buffers never pull, draw gear never
    /// pushes, so a fast rebound only unloads the gear to zero.
    pub fn eval_damped<S: Scalar>(&self, delta: S, delta_dot: S, c: f64) -> S {
        S::select(
            S::c(self.dx0) - delta.abs(),
            || S::c(0.0),
            || {
                let s = delta.sign();
                s * (s * (self.eval(delta) + delta_dot * c)).max(S::c(0.0))
            },
        )
    }

    /// dF/dDelta: 0 in the slack, `k1` from dx0 to x_knee (both included),
    /// `k2` beyond.
    pub fn derivative(&self, delta: f64) -> f64 {
        let d = delta.abs();
        if d < self.dx0 {
            0.0
        } else if d <= self.x_knee {
            self.k1
        } else {
            self.k2
        }
    }
}

/// Inter-car longitudinal damper with end stop (spec `icd_{j}{L,R}`):
/// `F = f_bl(Delta'; c1, c2, v0) + sign(Delta)*k*max(0, |Delta| - x0)`.
///
/// The seed's three cases are read as the damper and the end stop in
/// parallel (the seed leaves |Delta'| < v0 with |Delta| > x0 undefined).
/// Spec symbols: C_cd1, C_cd2, V_cd0, K_cd, X_cd0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InterCarDamper {
    pub damper: BilinearDamper,
    /// End-stop stiffness, N/m, >= 0.
    pub k: f64,
    /// Free stroke before the end stop, m, >= 0.
    pub x0: f64,
}

impl InterCarDamper {
    pub fn new(c1: f64, c2: f64, v0: f64, k: f64, x0: f64) -> Result<Self, ParamError> {
        Ok(Self {
            damper: BilinearDamper::new(c1, c2, v0)?,
            k: non_negative("k", k)?,
            x0: non_negative("x0", x0)?,
        })
    }

    /// F(Delta, Delta'), N.
    pub fn eval<S: Scalar>(&self, delta: S, delta_dot: S) -> S {
        self.damper.eval(delta_dot) + (delta.abs() - self.x0).max(S::c(0.0)) * self.k * delta.sign()
    }

    /// dF/dDelta: `k` for |Delta| > x0, else 0.
    pub fn derivative_delta(&self, delta: f64) -> f64 {
        if delta.abs() > self.x0 { self.k } else { 0.0 }
    }

    /// dF/dDelta'.
    pub fn derivative_delta_dot(&self, delta_dot: f64) -> f64 {
        self.damper.derivative(delta_dot)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::laws::testing::{assert_close, assert_derivative, finite};
    use proptest::prelude::*;

    /// Ballasted-train spec: dx0 = 1.5 mm, X_cb = 25 mm, K_cb1 = 1e7, K_cb2 = 5e7.
    fn spec_coupler() -> Coupler {
        Coupler::new(1.0e7, 5.0e7, 1.5e-3, 0.025).unwrap()
    }

    /// C_cd1, C_cd2, V_cd0, K_cd, X_cd0 of the spec.
    fn spec_icd() -> InterCarDamper {
        InterCarDamper::new(2.0e5, 1.0e4, 0.02, 1.0e7, 0.05).unwrap()
    }

    #[test]
    fn spec_check_3() {
        let c = spec_coupler();
        assert_eq!(c.eval(1e-3), 0.0);
        assert_close(c.eval(2.5e-3), 10e3, 1e-12, 0.0);
        // -(1e7*23.5e-3 + 5e7*5e-3) = -(235 + 250) kN.
        assert_close(c.eval(-30e-3), -485e3, 1e-12, 0.0);
    }

    #[test]
    fn coupler_continuity_and_slopes() {
        let c = spec_coupler();
        assert_eq!(c.eval(1.5e-3), 0.0);
        assert_close(c.eval(0.025), 235e3, 1e-12, 0.0);
        assert_close(c.eval(0.025 * (1.0 + 1e-12)), 235e3, 1e-9, 0.0);
        assert_eq!(c.derivative(1e-3), 0.0);
        assert_eq!(c.derivative(-2e-3), 1e7);
        assert_eq!(c.derivative(0.025), 1e7);
        assert_eq!(c.derivative(-0.03), 5e7);
        for d in [-0.04, -0.01, -1e-3, 0.0, 5e-3, 0.03] {
            assert_derivative(|d| c.eval(d), c.derivative(d), d);
        }
    }

    #[test]
    fn coupler_energy_is_the_integral_of_the_force() {
        let c = spec_coupler();
        // Closed form beyond the knee at 30 mm: 1e7*23.5e-3^2/2 + 1e7*23.5e-3*5e-3 + 5e7*5e-3^2/2.
        let e = 0.5 * 1e7 * 23.5e-3f64.powi(2) + 1e7 * 23.5e-3 * 5e-3 + 0.5 * 5e7 * 25e-6;
        assert_close(c.energy(-0.03), e, 1e-12, 0.0);
        assert_eq!(c.energy(1e-3), 0.0);
        for d in [-0.04, -0.01, 2e-3, 0.02, 0.03] {
            assert_derivative(|d| c.energy(d), c.eval(d), d);
        }
    }

    #[test]
    fn coupler_damping_engaged_only_and_never_reverses() {
        let c = spec_coupler();
        // In the slack: no force whatever the rate.
        assert_eq!(c.eval_damped(1e-3, 5.0, 1e5), 0.0);
        // Engaged in compression, closing: spring plus damping.
        assert_close(c.eval_damped(2.5e-3, 0.1, 1e5), 10e3 + 1e4, 1e-12, 0.0);
        // Opening fast: the damper unloads the buffer to zero, never pulls.
        assert_eq!(c.eval_damped(2.5e-3, -1.0, 1e5), 0.0);
        // Tension (Delta < 0), stretching: -(spring + c |rate|).
        assert_close(c.eval_damped(-2.5e-3, -0.1, 1e5), -(10e3 + 1e4), 1e-12, 0.0);
        assert_eq!(c.eval_damped(-2.5e-3, 1.0, 1e5), 0.0);
        // Without damping it is the elastic law.
        assert_eq!(c.eval_damped(-0.03, 3.0, 0.0), c.eval(-0.03));
    }

    #[test]
    fn coupler_without_knee_region() {
        // x_knee = dx0: straight from slack to k2.
        let c = Coupler::new(1e7, 5e7, 1e-3, 1e-3).unwrap();
        assert_close(c.eval(3e-3), 5e7 * 2e-3, 1e-12, 0.0);
        assert!(matches!(
            Coupler::new(1e7, 5e7, 2e-3, 1e-3),
            Err(ParamError::Order {
                lower: "dx0",
                upper: "x_knee",
                ..
            })
        ));
        assert!(Coupler::new(-1.0, 5e7, 1e-3, 2e-3).is_err());
        assert!(Coupler::new(1.0, 5e7, -1e-3, 2e-3).is_err());
    }

    #[test]
    fn inter_car_damper_cases() {
        let d = spec_icd();
        // Damper alone, below and above V0.
        assert_close(d.eval(0.01, 0.01), 2.0e3, 1e-12, 0.0);
        assert_close(d.eval(0.01, -0.05), -(4.0e3 + 1.0e4 * 0.03), 1e-12, 0.0);
        // End stop alone: 1e7 * (0.06 - 0.05) = 100 kN, odd.
        assert_close(d.eval(0.06, 0.0), 1.0e5, 1e-9, 0.0);
        assert_close(d.eval(-0.06, 0.0), -1.0e5, 1e-9, 0.0);
        // Both in parallel (the case the seed leaves undefined).
        assert_close(d.eval(0.06, 0.01), 1.0e5 + 2.0e3, 1e-9, 0.0);
        assert_eq!(d.derivative_delta(0.04), 0.0);
        assert_eq!(d.derivative_delta(-0.06), 1e7);
        assert_eq!(d.derivative_delta_dot(0.01), 2e5);
        assert_eq!(d.derivative_delta_dot(-0.03), 1e4);
        for (x, v) in [(0.06, 0.01), (-0.07, -0.03), (0.01, 0.001)] {
            assert_derivative(|x| d.eval(x, v), d.derivative_delta(x), x);
            assert_derivative(|v| d.eval(x, v), d.derivative_delta_dot(v), v);
        }
        assert!(InterCarDamper::new(2e5, 1e4, 0.0, 1e7, 0.05).is_err());
        assert!(InterCarDamper::new(2e5, 1e4, 0.02, 1e7, -0.05).is_err());
    }

    proptest! {
        #[test]
        fn coupler_odd_and_resisting(delta in finite()) {
            let c = spec_coupler();
            let f = c.eval(delta);
            prop_assert!(!f.is_nan());
            prop_assert_eq!(c.eval(-delta), -f);
            prop_assert!(f * delta >= 0.0);
        }

        #[test]
        fn inter_car_damper_odd(delta in -1e6f64..1e6, rate in -1e6f64..1e6) {
            let d = spec_icd();
            let g = d.eval(delta, rate);
            prop_assert!(!g.is_nan());
            prop_assert_eq!(d.eval(-delta, -rate), -g);
        }
    }
}
