//! Hertzian wheel-rail normal contact (seed 001 eq. 13, trailer-car spec).
//!
//! `N = (delta/G)^1.5` for delta > 0, else 0.
//!
//! delta is the normal compression (m, positive when the bodies approach),
//! N (N) >= 0 the compressive normal force, G the contact constant in
//! m/N^(2/3). The 3/2 power is Hertz's for two elastic bodies of curved
//! profile: the contact patch grows with the load, so the contact stiffens.

use ferrovia_expr::Scalar;

use super::{ParamError, positive};

/// Contact constant of a worn tread, `G = 3.86e-8 * R0^-0.115` m/N^(2/3),
/// R0 the wheel rolling radius in m (trailer-car spec, from Zhai's tables).
pub fn g_worn_tread(r0: f64) -> f64 {
    3.86e-8 * r0.powf(-0.115)
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hertz {
    /// Contact constant, m/N^(2/3), > 0.
    pub g: f64,
}

impl Hertz {
    pub fn new(g: f64) -> Result<Self, ParamError> {
        Ok(Self {
            g: positive("G", g)?,
        })
    }

    /// The worn-tread contact of a wheel of rolling radius `r0` (m).
    pub fn worn_tread(r0: f64) -> Result<Self, ParamError> {
        Self::new(g_worn_tread(positive("R0", r0)?))
    }

    /// Normal force N(delta), N.
    pub fn eval<S: Scalar>(&self, delta: S) -> S {
        // -delta >= 0: no contact.
        S::select(-delta, || S::c(0.0), || (delta / self.g).powf(S::c(1.5)))
    }

    /// Contact stiffness dN/ddelta = 1.5*N/delta = 1.5*sqrt(delta/G)/G
    /// (N/m), written without the 0/0 at delta = 0; 0 without contact.
    pub fn derivative(&self, delta: f64) -> f64 {
        if delta > 0.0 {
            1.5 * (delta / self.g).sqrt() / self.g
        } else {
            0.0
        }
    }

    /// Inverse: the compression `delta = G*N^(2/3)` that carries the normal
    /// force `n` (0 for n <= 0). Gives the static preload delta0 from N0.
    pub fn compression(&self, n: f64) -> f64 {
        if n > 0.0 {
            self.g * n.powf(2.0 / 3.0)
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::laws::testing::{assert_close, assert_derivative};
    use proptest::prelude::*;

    #[test]
    fn trailer_car_derived_values() {
        // R0 = 0.46 m, N0 = 69486.2 N -> delta0 = 7.1335e-5 m, 1.5*N0/delta0 = 1.4611e9 N/m.
        let h = Hertz::worn_tread(0.46).unwrap();
        assert_close(h.g, 3.86e-8 * 0.46f64.powf(-0.115), 1e-15, 0.0);
        let n0 = 69486.2;
        let delta0 = h.compression(n0);
        // Within half a unit of the spec's last digit.
        assert_close(delta0, 7.1335e-5, 0.0, 0.00005e-5);
        assert_close(h.eval(delta0), n0, 1e-12, 0.0);
        assert_close(h.derivative(delta0), 1.4611e9, 0.0, 0.00005e9);
        assert_close(h.derivative(delta0), 1.5 * n0 / delta0, 1e-12, 0.0);
    }

    #[test]
    fn closed_form() {
        let h = Hertz::new(1e-8).unwrap();
        // delta = G * 1e6^(2/3) = 1e-4 m carries 1e6 N.
        assert_close(h.eval(1e-4), 1e6, 1e-12, 0.0);
        assert_eq!(h.eval(0.0), 0.0);
        assert_eq!(h.eval(-1e-4), 0.0);
        assert_eq!(h.derivative(0.0), 0.0);
        assert_eq!(h.derivative(-1.0), 0.0);
        assert_eq!(h.compression(0.0), 0.0);
        assert_eq!(h.compression(-5.0), 0.0);
        for d in [1e-7, 3e-5, 1e-4, 1e-3] {
            assert_derivative(|d| h.eval(d), h.derivative(d), d);
        }
    }

    #[test]
    fn invalid_parameters() {
        assert!(Hertz::new(0.0).is_err());
        assert!(Hertz::new(-1e-8).is_err());
        assert!(Hertz::worn_tread(0.0).is_err());
        assert!(Hertz::worn_tread(f64::NAN).is_err());
    }

    proptest! {
        #[test]
        fn inverse_round_trip(n in 1e-3f64..1e7) {
            let h = Hertz::worn_tread(0.46).unwrap();
            let back = h.eval(h.compression(n));
            prop_assert!((back - n).abs() <= 1e-12 * n);
        }

        #[test]
        fn never_pulls(delta in -1.0f64..1.0) {
            let h = Hertz::worn_tread(0.46).unwrap();
            prop_assert!(h.eval(delta) >= 0.0);
            prop_assert!(h.derivative(delta) >= 0.0);
        }
    }
}
