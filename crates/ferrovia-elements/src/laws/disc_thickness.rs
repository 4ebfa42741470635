//! Thickness variation of a brake disc face (trailer-car spec, seed 001):
//! each face stands out by
//!
//! `u(theta) = sum_k a_k cos(k theta)` (m),
//!
//! theta the disc's rotation angle (rad; the trailer car's
//! `Omega0 t + beta + 2 pi j/8`), k the order (per revolution), a_k its
//! amplitude. Its rate at the angular velocity theta' (rad/s) is
//! `u' = -theta' sum_k k a_k sin(k theta)` (m/s).

use ferrovia_expr::Scalar;

use super::{ParamError, non_negative};

#[derive(Debug, Clone, PartialEq, Default)]
pub struct DiscThickness {
    /// (order k >= 1, amplitude a_k in m >= 0).
    pub harmonics: Vec<(u32, f64)>,
}

impl DiscThickness {
    pub fn new(harmonics: Vec<(u32, f64)>) -> Result<Self, ParamError> {
        for &(k, a) in &harmonics {
            non_negative("a_k", a)?;
            if k == 0 {
                return Err(ParamError::OutOfRange {
                    name: "k",
                    value: 0.0,
                    min: 1.0,
                    max: f64::from(u32::MAX),
                });
            }
        }
        Ok(Self { harmonics })
    }

    /// (u, u') at angle `theta` (rad) and angular velocity `theta_dot` (rad/s).
    ///
    /// One `sin_cos(theta)`; cos(k theta) and sin(k theta) of the orders up
    /// to [`CHAIN_MAX`] follow by the angle-addition recurrence
    /// e^{i(m+1) theta} = e^{i m theta} e^{i theta} (a few ulp per step,
    /// and no rounding of k theta as in a direct `sin_cos(k theta)`); a
    /// higher order, or one below the last (unsorted harmonics), takes its
    /// own `sin_cos`.
    pub fn eval<S: Scalar>(&self, theta: S, theta_dot: S) -> (S, S) {
        let mut u = S::c(0.0);
        let mut slope = S::c(0.0);
        let mut unit = None;
        // e^{i m theta} = (cos, sin) of the last order m reached (m = 0: none).
        let (mut m, mut sin_m, mut cos_m) = (0u32, S::c(0.0), S::c(1.0));
        for &(k, a) in &self.harmonics {
            if k < m || k > CHAIN_MAX {
                (sin_m, cos_m) = (theta * f64::from(k)).sin_cos();
                m = k;
            } else {
                let (s1, c1) = *unit.get_or_insert_with(|| theta.sin_cos());
                while m < k {
                    (sin_m, cos_m) = if m == 0 {
                        (s1, c1)
                    } else {
                        (sin_m * c1 + cos_m * s1, cos_m * c1 - sin_m * s1)
                    };
                    m += 1;
                }
            }
            u += cos_m * a;
            slope += sin_m * (a * f64::from(k));
        }
        (u, -(theta_dot * slope))
    }
}

/// Highest order [`DiscThickness::eval`] reaches by the recurrence (a
/// chain of at most this many complex products: round-off below 1e-15 of
/// the amplitudes).
const CHAIN_MAX: u32 = 16;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::laws::testing::{assert_close, central_difference};

    /// The trailer car's disc: a_1, a_2, a_3, a_6 = 50, 20, 10, 10 um.
    fn disc() -> DiscThickness {
        DiscThickness::new(vec![(1, 50e-6), (2, 20e-6), (3, 10e-6), (6, 10e-6)]).unwrap()
    }

    #[test]
    fn closed_form() {
        let d = disc();
        // theta = 0: every cosine is 1.
        assert_close(d.eval(0.0, 181.0).0, 90e-6, 1e-15, 0.0);
        assert_eq!(d.eval(0.0, 181.0).1, 0.0);
        // theta = pi/2: cos = 0, -1, 0, -1 and sin = 1, 0, -1, 0.
        let (u, ud) = d.eval(std::f64::consts::FRAC_PI_2, 2.0);
        assert_close(u, -30e-6, 0.0, 1e-20);
        assert_close(ud, -2.0 * (50e-6 - 3.0 * 10e-6), 1e-12, 1e-20);
        // No harmonics: a flat face.
        assert_eq!(DiscThickness::default().eval(1.3, 180.0), (0.0, 0.0));
    }

    /// u' is the time derivative of u(theta(t)) at theta(t) = Omega0 t + beta.
    #[test]
    fn rate_is_the_time_derivative() {
        let d = disc();
        let om = 181.159;
        for t in [0.0, 0.013, 0.4, 1.0] {
            let fd = central_difference(|t| d.eval(om * t + 0.3, om).0, t, 1e-7);
            assert_close(d.eval(om * t + 0.3, om).1, fd, 1e-6, 1e-12);
        }
    }

    /// The sum written out with one `sin_cos(k theta)` per harmonic, k theta
    /// carried with its rounding error (k theta = p + e exactly, by a fused
    /// multiply-add; sin(p + e) = sin p + e cos p to far below an ulp), so
    /// that it stays accurate at the angles of a whole run (theta ~ 10^3 rad).
    fn direct(d: &DiscThickness, theta: f64, theta_dot: f64) -> (f64, f64) {
        let (mut u, mut slope) = (0.0, 0.0);
        for &(k, a) in &d.harmonics {
            let k = f64::from(k);
            let p = k * theta;
            let e = k.mul_add(theta, -p);
            let (s, c) = p.sin_cos();
            u += a * (c - e * s);
            slope += a * k * (s + e * c);
        }
        (u, -theta_dot * slope)
    }

    /// The recurrence against the accurate direct sum to 1e-15 of the
    /// amplitudes (u) and of theta' sum k a_k (u'): the car's disc, unsorted
    /// and repeated orders, orders past the recurrence's reach, over angles
    /// from 0 to those of a 5 s run at 181 rad/s and negative ones. An order
    /// past [`CHAIN_MAX`] takes `sin_cos(k theta)` as before, whose argument
    /// carries the rounding of k theta (half an ulp of k |theta|): that much
    /// more is allowed for it.
    #[test]
    fn recurrence_matches_the_direct_sum() {
        let discs = [
            disc(),
            DiscThickness::new(vec![(6, 1e-5), (2, 2e-5), (2, 1e-6), (1, 5e-5), (16, 3e-6)])
                .unwrap(),
            DiscThickness::new(vec![(3, 1e-5), (17, 2e-6), (40, 1e-6), (5, 4e-6)]).unwrap(),
            DiscThickness::new((1..=16).map(|k| (k, 1e-5 / f64::from(k))).collect()).unwrap(),
        ];
        let om = 181.159;
        for d in &discs {
            let amp: f64 = d.harmonics.iter().map(|h| h.1).sum();
            let rate: f64 = d.harmonics.iter().map(|h| h.1 * f64::from(h.0)).sum();
            for i in 0..400 {
                let theta = -3.0 + f64::from(i) * 2.3;
                let (u, ud) = d.eval(theta, om);
                let (u0, ud0) = direct(d, theta, om);
                // The rounding of k theta in the orders past the chain.
                let (mut du, mut dud) = (0.0, 0.0);
                for &(k, a) in d.harmonics.iter().filter(|h| h.0 > CHAIN_MAX) {
                    let arg = 0.5 * f64::EPSILON * (f64::from(k) * theta).abs();
                    du += a * arg;
                    dud += a * f64::from(k) * om * arg;
                }
                assert!(
                    (u - u0).abs() <= 1e-15 * amp + du,
                    "theta {theta}: u {u} vs {u0}"
                );
                assert!(
                    (ud - ud0).abs() <= 1e-15 * om * rate + dud,
                    "theta {theta}: u' {ud} vs {ud0}"
                );
            }
        }
    }

    #[test]
    fn invalid_parameters() {
        assert!(DiscThickness::new(vec![(0, 1e-6)]).is_err());
        assert!(DiscThickness::new(vec![(1, -1e-6)]).is_err());
        assert!(DiscThickness::new(vec![(1, f64::NAN)]).is_err());
    }
}
