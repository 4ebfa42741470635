//! Running resistances of the two-axle-wagon spec (seed 000).
//!
//! Both laws return a magnitude with the sign of the motion; the element
//! applies it *against* the motion. The sign can be regularised to keep
//! the resistance from chattering at standstill.

use ferrovia_expr::Scalar;

use super::sign::SignRegularisation;
use super::{ParamError, non_negative, positive, sign0};

/// Bearing and rolling-resistance torque (seed 000 eqs. 13-14):
/// `M = (a + b*|v| + c*v^2)*sign(omega)`, v = r*omega the peripheral speed.
///
/// omega is the wheelset's spin rate (rad/s), M (N m) has its sign: the
/// torque on the wheelset is -M. With (a, b, c) the bearing friction alone
/// this is the wagon spec's M_wi (its reaction acts on the body); with
/// (a', b', c') it is M'_wi, bearing plus rolling friction. The sign is
/// evaluated on v, so a regularisation's `v_eps` is in m/s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BearingTorque {
    /// Constant part, N m, >= 0.
    pub a: f64,
    /// Linear coefficient, N s, >= 0.
    pub b: f64,
    /// Quadratic coefficient, N s^2/m, >= 0.
    pub c: f64,
    /// Wheel radius, m, > 0.
    pub r: f64,
    pub sign: SignRegularisation,
}

impl BearingTorque {
    pub fn new(
        a: f64,
        b: f64,
        c: f64,
        r: f64,
        sign: SignRegularisation,
    ) -> Result<Self, ParamError> {
        sign.validate()?;
        Ok(Self {
            a: non_negative("a", a)?,
            b: non_negative("b", b)?,
            c: non_negative("c", c)?,
            r: positive("r", r)?,
            sign,
        })
    }

    /// M(omega), N m.
    pub fn eval<S: Scalar>(&self, omega: S) -> S {
        let v = omega * self.r;
        (v.abs() * self.b + self.a + v * self.c * v) * self.sign.sign(v)
    }

    /// dM/domega, N m s (the exact sign's Dirac at 0 is left out).
    pub fn derivative(&self, omega: f64) -> f64 {
        let v = self.r * omega;
        let magnitude = self.a + self.b * v.abs() + self.c * v * v;
        let d_magnitude = self.b * sign0(v) + 2.0 * self.c * v;
        self.r * (d_magnitude * self.sign.sign(v) + magnitude * self.sign.derivative(v))
    }
}

/// Air drag (seed 000 eq. 11): `F = c_air*v^2*sign(v)`, v the travelling
/// speed (m/s), F (N) with the sign of v, applied against the motion.
/// Already continuous at v = 0 with the exact sign (F = c_air*v*|v|); a
/// regularisation only smooths its second derivative away.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AirDrag {
    /// Drag coefficient, N s^2/m^2, >= 0.
    pub c_air: f64,
    pub sign: SignRegularisation,
}

impl AirDrag {
    pub fn new(c_air: f64, sign: SignRegularisation) -> Result<Self, ParamError> {
        sign.validate()?;
        Ok(Self {
            c_air: non_negative("c_air", c_air)?,
            sign,
        })
    }

    /// F(v), N.
    pub fn eval<S: Scalar>(&self, v: S) -> S {
        v * self.c_air * v * self.sign.sign(v)
    }

    /// dF/dv, N s/m.
    pub fn derivative(&self, v: f64) -> f64 {
        self.c_air * v * (2.0 * self.sign.sign(v) + v * self.sign.derivative(v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::laws::testing::{assert_close, assert_derivative};
    use proptest::prelude::*;

    #[test]
    fn bearing_wagon_values() {
        // Parameter set A: a, b, c = 5, 2, 0.05; r_1 = 0.46; S0: phik1' = 27.70/r_1.
        let m = BearingTorque::new(5.0, 2.0, 0.05, 0.46, SignRegularisation::Exact).unwrap();
        let omega = 27.70 / 0.46;
        assert_close(
            m.eval(omega),
            5.0 + 2.0 * 27.70 + 0.05 * 27.70 * 27.70,
            1e-14,
            0.0,
        );
        assert_close(
            m.eval(-omega),
            -(5.0 + 2.0 * 27.70 + 0.05 * 27.70 * 27.70),
            1e-14,
            0.0,
        );
        assert_eq!(m.eval(0.0), 0.0);
        // dM/domega = r*(b + 2*c*v) for omega > 0.
        assert_close(m.derivative(omega), 0.46 * (2.0 + 0.1 * 27.70), 1e-14, 0.0);
        for w in [-60.0, -1.0, 3.0, 60.0] {
            assert_derivative(|w| m.eval(w), m.derivative(w), w);
        }
    }

    #[test]
    fn bearing_regularised() {
        let m = BearingTorque::new(
            40.0,
            4.0,
            0.1,
            0.455,
            SignRegularisation::tanh(1e-3).unwrap(),
        )
        .unwrap();
        assert_eq!(m.eval(0.0), 0.0);
        // At v = v_eps: a*tanh(1) to first order.
        let omega = 1e-3 / 0.455;
        assert_close(
            m.eval(omega),
            (40.0 + 4e-3 + 1e-7) * 1f64.tanh(),
            1e-14,
            0.0,
        );
        for w in [-0.01, -1e-3, 0.0, 5e-4, 0.01, 50.0] {
            assert_derivative(|w| m.eval(w), m.derivative(w), w);
        }
        assert!(BearingTorque::new(1.0, 1.0, 1.0, 0.0, SignRegularisation::Exact).is_err());
        assert!(BearingTorque::new(-1.0, 1.0, 1.0, 0.5, SignRegularisation::Exact).is_err());
        assert!(
            BearingTorque::new(
                1.0,
                1.0,
                1.0,
                0.5,
                SignRegularisation::Linear { v_eps: 0.0 }
            )
            .is_err()
        );
    }

    #[test]
    fn air_drag_values() {
        // c_air = 6 N s^2/m^2 at 100 km/h.
        let d = AirDrag::new(6.0, SignRegularisation::Exact).unwrap();
        let v = 100.0 / 3.6;
        assert_close(d.eval(v), 6.0 * v * v, 1e-14, 0.0);
        assert_close(d.eval(-v), -6.0 * v * v, 1e-14, 0.0);
        assert_close(d.derivative(-v), 12.0 * v, 1e-14, 0.0);
        assert_eq!(d.eval(0.0), 0.0);
        let r = AirDrag::new(6.0, SignRegularisation::linear(0.1).unwrap()).unwrap();
        assert_close(r.eval(0.05), 6.0 * 0.05f64.powi(3) / 0.1, 1e-14, 0.0);
        for v in [-30.0, -0.05, 0.02, 27.78] {
            assert_derivative(|v| d.eval(v), d.derivative(v), v);
        }
        // (The exact form's second derivative jumps at 0, so the central
        // difference there is only O(h) accurate: check the regularised one.)
        for v in [-30.0, -0.05, 0.0, 0.02, 27.78] {
            assert_derivative(|v| r.eval(v), r.derivative(v), v);
        }
        assert!(AirDrag::new(-6.0, SignRegularisation::Exact).is_err());
    }

    proptest! {
        #[test]
        fn resist_motion(w in -500f64..500.0) {
            let m = BearingTorque::new(5.0, 2.0, 0.05, 0.46, SignRegularisation::tanh(1e-3).unwrap())
                .unwrap();
            prop_assert!(m.eval(w) * w >= 0.0);
            prop_assert_eq!(m.eval(-w), -m.eval(w));
            let d = AirDrag::new(6.0, SignRegularisation::Exact).unwrap();
            prop_assert!(d.eval(w) * w >= 0.0);
            prop_assert!(d.derivative(w) >= 0.0);
        }
    }
}
