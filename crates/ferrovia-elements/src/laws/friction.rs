//! Friction and force-connection coefficients (dimensionless).
//!
//! Every law here returns a coefficient, not a force: the element multiplies
//! it by its normal force (pad force, block force F_t, wheel load N).
//! Signed forms (`eval`) have the sign of the sliding or creep speed passed
//! in, so the friction force that opposes the sliding is `-eval * normal`
//! on the body whose speed it is. Magnitudes (`mu`, `mu_max`) are even in
//! the speed and non-negative.

use ferrovia_expr::Scalar;

use super::sign::SignRegularisation;
use super::{ParamError, non_negative, sign0};

/// Coulomb friction `mu * sign(v)`, with a regularised sign so that
/// integrators do not chatter at v = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coulomb {
    /// Friction coefficient, >= 0.
    pub mu: f64,
    /// How sign(v) is evaluated near 0.
    pub sign: SignRegularisation,
}

impl Coulomb {
    pub fn new(mu: f64, sign: SignRegularisation) -> Result<Self, ParamError> {
        sign.validate()?;
        Ok(Self {
            mu: non_negative("mu", mu)?,
            sign,
        })
    }

    /// `mu * sign(v)`, v the sliding speed (m/s).
    pub fn eval<S: Scalar>(&self, v: S) -> S {
        self.sign.sign(v) * self.mu
    }

    /// d eval / dv (0 for the exact sign).
    pub fn derivative(&self, v: f64) -> f64 {
        self.mu * self.sign.derivative(v)
    }
}

/// Stribeck friction, seed 001 eqs. 4 and 6 (trailer-car spec):
/// `mu(v) = mu_k + (mu_s - mu_k)*exp(-alpha_s*|v|)`, from the static value
/// `mu_s` at rest to the kinetic value `mu_k` at high sliding speed.
///
/// The trailer-car pads use the magnitude [`Stribeck::mu`] with the
/// direction of the 2D sliding velocity; [`Stribeck::eval`] is the 1D
/// signed form of eq. 4.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stribeck {
    /// Static coefficient, >= 0.
    pub mu_s: f64,
    /// Kinetic coefficient, >= 0 (may exceed `mu_s`).
    pub mu_k: f64,
    /// Decay rate, s/m, >= 0 (0: constant `mu_s`).
    pub alpha_s: f64,
    /// Sign used by [`Stribeck::eval`].
    pub sign: SignRegularisation,
}

impl Stribeck {
    pub fn new(
        mu_s: f64,
        mu_k: f64,
        alpha_s: f64,
        sign: SignRegularisation,
    ) -> Result<Self, ParamError> {
        sign.validate()?;
        Ok(Self {
            mu_s: non_negative("mu_s", mu_s)?,
            mu_k: non_negative("mu_k", mu_k)?,
            alpha_s: non_negative("alpha_s", alpha_s)?,
            sign,
        })
    }

    /// Coefficient magnitude mu(|v|), v the sliding speed (m/s).
    pub fn mu<S: Scalar>(&self, v: S) -> S {
        stribeck(self.mu_s, self.mu_k, self.alpha_s, v)
    }

    /// d mu / dv (with d|v|/dv = 0 at v = 0).
    pub fn mu_derivative(&self, v: f64) -> f64 {
        -self.alpha_s * (self.mu_s - self.mu_k) * (-self.alpha_s * v.abs()).exp() * sign0(v)
    }

    /// Signed coefficient `mu(|v|) * sign(v)` (eq. 4).
    pub fn eval<S: Scalar>(&self, v: S) -> S {
        self.mu(v) * self.sign.sign(v)
    }

    /// d eval / dv.
    pub fn derivative(&self, v: f64) -> f64 {
        self.mu_derivative(v) * self.sign.sign(v) + self.mu(v) * self.sign.derivative(v)
    }
}

/// `mu_k + (mu_s - mu_k)*exp(-alpha_s*|v|)`: the Stribeck magnitude, shared
/// by [`Stribeck::mu`] and the model's named Stribeck functions.
#[inline]
pub fn stribeck<S: Scalar>(mu_s: f64, mu_k: f64, alpha_s: f64, v: S) -> S {
    (v.abs() * -alpha_s).exp() * (mu_s - mu_k) + mu_k
}

/// Karwatzki's block friction coefficient for cast-iron P10 brake blocks,
/// the mu_t of the block force `S_ij = mu_t*sign(v_ij)*F_t` (seed 000; the
/// seed gives mu_t as measurements, the two-axle-wagon spec fixes this
/// formula): `mu_t = 0.6 * (1.6*K + 100)/(8*K + 100) * (V + 100)/(5*V + 100)`,
/// K = block force in kN, V = sliding speed in km/h. (The literature writes
/// 16*K/80*K with K in tonnes-force.)
///
/// Arguments are in SI: `f_t` in N, `v` in m/s; the law converts. The block
/// friction force of the spec is `S = eval(f_t, v) * f_t`. A negative block
/// force (a block cannot pull) is treated as 0.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct KarwatzkiP10 {
    /// Sign used by [`KarwatzkiP10::eval`].
    pub sign: SignRegularisation,
}

impl KarwatzkiP10 {
    pub fn new(sign: SignRegularisation) -> Result<Self, ParamError> {
        sign.validate()?;
        Ok(Self { sign })
    }

    /// The force factor (1.6K + 100)/(8K + 100) and its derivative in 1/N.
    fn force_factor(f_t: f64) -> (f64, f64) {
        let den = 8.0 * (f_t.max(0.0) / 1000.0) + 100.0;
        let d = if f_t > 0.0 {
            -640.0 / (den * den) / 1000.0
        } else {
            0.0
        };
        (Self::force_value(f_t), d)
    }

    /// (1.6K + 100)/(8K + 100) written as 0.2 + 80/(8K + 100): finite for
    /// every finite force (the quotient form is inf/inf = NaN near f64::MAX).
    #[inline]
    fn force_value<S: Scalar>(f_t: S) -> S {
        let den = f_t.max(S::c(0.0)) / 1000.0 * 8.0 + 100.0;
        S::c(80.0) / den + 0.2
    }

    /// (V + 100)/(5V + 100) = 0.2 + 80/(5V + 100), finite for every finite v.
    #[inline]
    fn speed_value<S: Scalar>(v: S) -> S {
        let den = v.abs() * 3.6 * 5.0 + 100.0;
        S::c(80.0) / den + 0.2
    }

    /// The speed factor (V + 100)/(5V + 100) and its derivative in s/m
    /// (with respect to signed v).
    fn speed_factor(v: f64) -> (f64, f64) {
        let den = 5.0 * (3.6 * v.abs()) + 100.0;
        (Self::speed_value(v), -400.0 / (den * den) * 3.6 * sign0(v))
    }

    /// Coefficient magnitude mu_t(F_t, |v|), in (0, 0.6]. Generic: the
    /// same formula evaluates numbers or records a trace.
    ///
    /// ```
    /// use ferrovia_elements::laws::KarwatzkiP10;
    /// use ferrovia_expr::{NoUserFunctions, Sym, trace};
    ///
    /// let k = KarwatzkiP10::default();
    /// let (mu, graph) = trace(|| k.mu(Sym::var(0), Sym::var(1)));
    /// let tape = graph.tape(&[mu]);
    /// let mut buf = tape.buffer();
    /// tape.eval(&[40e3, 27.78], &NoUserFunctions, &mut buf);
    /// // Equal up to rounding: the trace folds constant factors together.
    /// let (traced, numeric) = (buf[tape.root(0)], k.mu(40e3, 27.78));
    /// assert!((traced - numeric).abs() <= 1e-15 * numeric);
    /// ```
    pub fn mu<S: Scalar>(&self, f_t: S, v: S) -> S {
        Self::force_value(f_t) * 0.6 * Self::speed_value(v)
    }

    /// Signed coefficient `mu_t(F_t, |v|) * sign(v)`.
    pub fn eval<S: Scalar>(&self, f_t: S, v: S) -> S {
        self.mu(f_t, v) * self.sign.sign(v)
    }

    /// d eval / dv (s/m).
    pub fn derivative_v(&self, f_t: f64, v: f64) -> f64 {
        let (ff, _) = Self::force_factor(f_t);
        let (sf, dsf) = Self::speed_factor(v);
        0.6 * ff * (dsf * self.sign.sign(v) + sf * self.sign.derivative(v))
    }

    /// d eval / dF_t (1/N; 0 for F_t <= 0).
    pub fn derivative_f_t(&self, f_t: f64, v: f64) -> f64 {
        let (_, dff) = Self::force_factor(f_t);
        0.6 * dff * Self::speed_factor(v).0 * self.sign.sign(v)
    }
}

/// Curtius-Kniffler wheel-rail force-connection coefficient, the mu_s of
/// the creep force `F_i = mu_si*N_i` (seed 000; measured there, this formula
/// is the two-axle-wagon spec's):
/// `mu_s(v, w) = mu_max(v) * 2*(w/w_p)/(1 + (w/w_p)^2)`, with
/// `mu_max(v) = 0.161 + 7.5/(3.6*v + 44)` and `w_p = 0.05 + 0.01*v`.
///
/// v is the travelling speed (m/s; |v| is used), w the creep speed (m/s).
/// The literature writes 7.5/(V + 44) with V in km/h; 3.6*v converts. The
/// coefficient rises linearly from w = 0, peaks at w = w_p with the value
/// mu_max and falls off beyond. The formula is odd in w, so [`eval`]
/// at signed w equals the spec's `mu_s(v, |w|) * sign(w)` and needs no
/// regularisation.
///
/// [`eval`]: CurtiusKniffler::eval
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CurtiusKniffler;

impl CurtiusKniffler {
    /// Adhesion limit mu_max(v).
    pub fn mu_max<S: Scalar>(&self, v: S) -> S {
        S::c(7.5) / (v.abs() * 3.6 + 44.0) + 0.161
    }

    /// Creep speed of the peak, w_p(v) (m/s), >= 0.05.
    pub fn w_p<S: Scalar>(&self, v: S) -> S {
        v.abs() * 0.01 + 0.05
    }

    /// Signed coefficient mu_s(v, w), odd and smooth in w: at w = 0 its
    /// generic (dual-number) evaluation gives the slope 2 mu_max / w_p,
    /// which `mu_s(v, |w|) * sign(w)` would lose (|w| and sign(w) have
    /// slope 0 there), so an element should call it with the signed w.
    pub fn eval<S: Scalar>(&self, v: S, w: S) -> S {
        self.mu_max(v) * creep_value(w / self.w_p(v))
    }

    /// d mu_s / dw (s/m).
    pub fn derivative_w(&self, v: f64, w: f64) -> f64 {
        let w_p = self.w_p(v);
        self.mu_max(v) * creep_shape(w / w_p).1 / w_p
    }

    /// d mu_s / dv (s/m), v the travelling speed (d|v|/dv = 0 at v = 0).
    pub fn derivative_v(&self, v: f64, w: f64) -> f64 {
        let w_p = self.w_p(v);
        let (g, _, x_dg) = creep_shape(w / w_p);
        let den = 3.6 * v.abs() + 44.0;
        let d_mu_max = -7.5 * 3.6 / (den * den) * sign0(v);
        let d_w_p = 0.01 * sign0(v);
        // d/dv g(w/w_p) = g'(x) * (-x/w_p) * w_p'
        d_mu_max * g - self.mu_max(v) * x_dg * d_w_p / w_p
    }
}

/// g(x) = 2x/(1 + x^2), odd in x, as 2/(x + 1/x) (no overflow: a huge x
/// gives 2/x), and as its tangent 2x where |x| < 1e-150 (x = 0 included).
///
/// The tangent is for the derivative, not the value: over dual numbers
/// 2/(x + 1/x) passes through 1/0 = inf at x = 0 and its derivative comes
/// out NaN (and overflows below |x| = 1e-154), while the true slope there is
/// g'(0) = 2. The switch is `1/x^2 >= 1e300`, which is +inf at x = 0, so
/// the linearisation's kink scan does not see a switch at zero slip (the
/// law is smooth there). Values are those of 2/(x + 1/x) bit for bit for
/// |x| >= 1e-150; below, 2x is the exact value the old form rounded.
#[inline]
fn creep_value<S: Scalar>(x: S) -> S {
    S::select(
        S::c(1.0) / (x * x) - 1e300,
        || x * 2.0,
        || S::c(2.0) / (x + S::c(1.0) / x),
    )
}

/// g(x) = 2x/(1 + x^2), g'(x) and x*g'(x), written so that no finite x
/// overflows into NaN.
fn creep_shape(x: f64) -> (f64, f64, f64) {
    if x.abs() <= 1.0 {
        let q = 1.0 + x * x;
        let dg = 2.0 * (1.0 - x * x) / (q * q);
        (2.0 * x / q, dg, x * dg)
    } else {
        // In r = 1/x: g = 2r/(1 + r^2), g' = 2r^2(r^2 - 1)/(1 + r^2)^2.
        let r = 1.0 / x;
        let q = 1.0 + r * r;
        let x_dg = 2.0 * r * (r * r - 1.0) / (q * q);
        (2.0 * r / q, x_dg * r, x_dg)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::laws::testing::{assert_close, assert_derivative, finite};
    use proptest::prelude::*;

    #[test]
    fn coulomb_is_mu_times_sign() {
        let c = Coulomb::new(0.3, SignRegularisation::tanh(1e-3).unwrap()).unwrap();
        assert_close(c.eval(1.0), 0.3, 1e-15, 0.0);
        assert_close(c.eval(-1e-3), -0.3 * 1f64.tanh(), 1e-15, 0.0);
        assert_eq!(c.eval(0.0), 0.0);
        for v in [-2e-3, 0.0, 5e-4] {
            assert_derivative(|v| c.eval(v), c.derivative(v), v);
        }
        assert!(Coulomb::new(-0.1, SignRegularisation::Exact).is_err());
        assert!(Coulomb::new(0.1, SignRegularisation::Tanh { v_eps: -1.0 }).is_err());
    }

    #[test]
    fn stribeck_closed_form() {
        let s = Stribeck::new(0.5, 0.3, 2.0, SignRegularisation::Exact).unwrap();
        assert_close(s.mu(0.0), 0.5, 1e-15, 0.0);
        assert_close(s.mu(-1.0), 0.3 + 0.2 * (-2f64).exp(), 1e-15, 0.0);
        assert_close(s.mu(1e3), 0.3, 1e-15, 0.0);
        assert_close(s.eval(-1.0), -s.mu(1.0), 1e-15, 0.0);
        assert_eq!(s.eval(0.0), 0.0);
        for v in [-3.0, -0.2, 0.4, 2.0] {
            assert_derivative(|v| s.mu(v), s.mu_derivative(v), v);
            assert_derivative(|v| s.eval(v), s.derivative(v), v);
        }
        let r = Stribeck::new(0.5, 0.3, 2.0, SignRegularisation::tanh(0.01).unwrap()).unwrap();
        for v in [-0.02, 0.0, 0.003, 0.5] {
            assert_derivative(|v| r.eval(v), r.derivative(v), v);
        }
        assert!(Stribeck::new(0.5, 0.3, -1.0, SignRegularisation::Exact).is_err());
        assert!(Stribeck::new(f64::NAN, 0.3, 1.0, SignRegularisation::Exact).is_err());
    }

    #[test]
    fn stribeck_trailer_car_is_constant() {
        // trailer-car: mu_k = mu_s = 0.37, alpha_s = 0.
        let s = Stribeck::new(0.37, 0.37, 0.0, SignRegularisation::Exact).unwrap();
        assert_eq!(s.mu(45.3), 0.37);
        assert_eq!(s.eval(-45.3), -0.37);
        assert_eq!(s.mu_derivative(45.3), 0.0);
    }

    #[test]
    fn karwatzki_hand_values() {
        let k = KarwatzkiP10::default();
        // F_t = 40 kN, v = 0: 0.6 * 164/420 * 100/100.
        assert_close(k.mu(40e3, 0.0), 0.6 * 164.0 / 420.0, 1e-15, 0.0);
        assert_close(k.mu(40e3, 0.0), 0.234_285_714_285_714_3, 1e-14, 0.0);
        // v = 27.78 m/s: V = 100.008 km/h, (V + 100)/(5V + 100) = 200.008/600.04.
        let expected = 0.6 * 164.0 / 420.0 * 200.008 / 600.04;
        assert_close(k.mu(40e3, 27.78), expected, 1e-14, 0.0);
        assert_close(k.mu(40e3, 27.78), 0.078_093_16, 1e-7, 0.0);
        // No block force: K = 0 gives 0.6 at rest; negative F_t counts as 0.
        assert_close(k.mu(0.0, 0.0), 0.6, 1e-15, 0.0);
        assert_eq!(k.mu(-5e3, 3.0), k.mu(0.0, 3.0));
        // Even in v, odd in eval.
        assert_eq!(k.mu(40e3, -10.0), k.mu(40e3, 10.0));
        assert_eq!(k.eval(40e3, -10.0), -k.mu(40e3, 10.0));
        assert_eq!(k.eval(40e3, 0.0), 0.0);
        // Limits: 0.6 * 0.2 * 0.2 at very high force and speed.
        assert_close(k.mu(1e12, 1e9), 0.6 * 0.2 * 0.2, 1e-6, 0.0);
    }

    #[test]
    fn karwatzki_derivatives() {
        let k = KarwatzkiP10::new(SignRegularisation::tanh(0.01).unwrap()).unwrap();
        for (f_t, v) in [(40e3, 27.78), (10e3, -3.0), (40e3, 0.004), (1e3, 0.0)] {
            assert_derivative(|v| k.eval(f_t, v), k.derivative_v(f_t, v), v);
            assert_derivative(|f| k.eval(f, v), k.derivative_f_t(f_t, v), f_t);
        }
        assert_eq!(k.derivative_f_t(-1.0, 5.0), 0.0);
    }

    #[test]
    fn curtius_kniffler_hand_values() {
        let ck = CurtiusKniffler;
        // v = 27.78 m/s: mu_max = 0.161 + 7.5/(100.008 + 44), w_p = 0.3278.
        let mu_max = 0.161 + 7.5 / 144.008;
        assert_close(ck.mu_max(27.78), mu_max, 1e-15, 0.0);
        assert_close(ck.mu_max(27.78), 0.213_080_44, 1e-7, 0.0);
        assert_close(ck.w_p(27.78), 0.3278, 1e-14, 0.0);
        // Peak at w = w_p equals mu_max; half the peak creep gives 0.8*mu_max.
        assert_close(ck.eval(27.78, 0.3278), mu_max, 1e-14, 0.0);
        assert_close(ck.eval(27.78, 0.5 * 0.3278), 0.8 * mu_max, 1e-14, 0.0);
        assert_close(ck.derivative_w(27.78, 0.3278), 0.0, 0.0, 1e-15);
        // At rest: mu_max = 0.161 + 7.5/44, w_p = 0.05.
        assert_close(ck.eval(0.0, 0.05), 0.161 + 7.5 / 44.0, 1e-15, 0.0);
        // Odd in w: eval(v, w) = mu_s(v, |w|) * sign(w); |v| is used.
        assert_eq!(ck.eval(10.0, -0.08), -ck.eval(10.0, 0.08));
        assert_eq!(ck.eval(-10.0, 0.08), ck.eval(10.0, 0.08));
        assert_eq!(ck.eval(10.0, 0.0), 0.0);
        // Slip speed of the reference state S0: w = 27.78 - 27.70.
        let w = 27.78 - 27.70;
        let x: f64 = w / 0.3278;
        assert_close(
            ck.eval(27.78, w),
            mu_max * 2.0 * x / (1.0 + x * x),
            1e-14,
            0.0,
        );
    }

    #[test]
    fn curtius_kniffler_derivatives() {
        let ck = CurtiusKniffler;
        for (v, w) in [
            (27.78, 0.08),
            (27.78, -0.5),
            (5.0, 0.0),
            (-12.0, 0.2),
            (0.3, 3.0),
        ] {
            assert_derivative(|w| ck.eval(v, w), ck.derivative_w(v, w), w);
            assert_derivative(|v| ck.eval(v, w), ck.derivative_v(v, w), v);
        }
        // Initial slope 2*mu_max/w_p.
        assert_close(
            ck.derivative_w(27.78, 0.0),
            2.0 * ck.mu_max(27.78) / 0.3278,
            1e-14,
            0.0,
        );
    }

    /// The spec's mu_s(v, |w|) * sign(w) with the earlier branch-free
    /// shape 2/(a + 1/a), a = |w|/w_p: the values the law must keep.
    fn magnitude_times_sign(v: f64, w: f64) -> f64 {
        let ck = CurtiusKniffler;
        let a = w.abs() / ck.w_p(v.abs());
        let sign = if w > 0.0 {
            1.0
        } else if w < 0.0 {
            -1.0
        } else {
            w
        };
        ck.mu_max(v.abs()) * (2.0 / (a + 1.0 / a)) * sign
    }

    #[test]
    fn curtius_kniffler_keeps_its_values_bit_for_bit() {
        let ck = CurtiusKniffler;
        for v in [0.0, 0.3, 5.0, -12.0, 27.78, 83.3] {
            let w_p = ck.w_p(v);
            for w in [
                0.0, 1e-150, 3.7e-12, 1e-6, 0.01, 0.08, 0.1639, 0.3278, 0.5, 3.0, 1e3, 1e200,
            ] {
                for w in [w * w_p / 0.3278, -w * w_p / 0.3278, w] {
                    if w != 0.0 && w.abs() / w_p < 1e-150 {
                        continue;
                    }
                    assert_eq!(
                        ck.eval(v, w).to_bits(),
                        magnitude_times_sign(v, w).to_bits(),
                        "v = {v}, w = {w}"
                    );
                }
            }
        }
    }

    /// The bug this guards against: through |w| and sign(w) the dual slope
    /// at w = 0 is 0 (and 2/(x + 1/x) alone gives NaN there); the law's
    /// slope is d mu_s/dw = mu_max 2 (1 - x^2)/(1 + x^2)^2 / w_p, x = w/w_p,
    /// 2 mu_max / w_p at zero slip.
    #[test]
    fn curtius_kniffler_dual_slope_is_the_closed_form_at_zero_slip_too() {
        use ferrovia_expr::{Dual, DualCalls, NoUserFunctions, Sym, trace};
        let ck = CurtiusKniffler;
        let (traced, graph) = trace(|| ck.eval(Sym::var(0), Sym::var(1)));
        let tape = graph.tape(&[traced]);
        let mut buf = tape.buffer::<Dual<1>>();
        for v in [0.0, 5.0, 27.78] {
            let (mu_max, w_p) = (ck.mu_max(v), ck.w_p(v));
            for w in [0.0, 1e-160, 1e-6, 0.01, -0.08, w_p, -1.7 * w_p, 3.0] {
                let x = w / w_p;
                let closed = mu_max * 2.0 * (1.0 - x * x) / ((1.0 + x * x) * (1.0 + x * x)) / w_p;
                let generic = ck.eval(Dual::<1>::constant(v), Dual::<1>::seed(w, 0)).d[0];
                tape.eval(
                    &[Dual::constant(v), Dual::seed(w, 0)],
                    &DualCalls(&NoUserFunctions),
                    &mut buf,
                );
                let on_tape = buf[tape.root(0)].d[0];
                let h = 1e-5 * w_p;
                let fd = (ck.eval(v, w + h) - ck.eval(v, w - h)) / (2.0 * h);
                for (what, d) in [("generic", generic), ("tape", on_tape), ("fd", fd)] {
                    let tol = if what == "fd" { 1e-8 } else { 1e-14 };
                    assert_close(d, closed, tol, tol * mu_max / w_p);
                }
                assert_close(ck.derivative_w(v, w), closed, 1e-14, 1e-14 * mu_max / w_p);
            }
            assert_close(
                ck.eval(Dual::<1>::constant(v), Dual::<1>::seed(0.0, 0)).d[0],
                2.0 * mu_max / w_p,
                1e-15,
                0.0,
            );
        }
    }

    proptest! {
        #[test]
        fn coefficients_bounded(f_t in -1e6f64..1e7, v in -200f64..200.0, w in -300f64..300.0) {
            let k = KarwatzkiP10::default();
            let mu_t = k.mu(f_t, v);
            prop_assert!(mu_t > 0.0 && mu_t <= 0.6);
            let ck = CurtiusKniffler;
            let mu_s = ck.eval(v, w);
            prop_assert!(mu_s.abs() <= ck.mu_max(v) * (1.0 + 1e-15));
            prop_assert!(mu_s * w >= 0.0);
        }

        #[test]
        fn finite_in_finite_out(f_t in finite(), v in finite(), w in finite()) {
            let k = KarwatzkiP10::default();
            prop_assert!(k.eval(f_t, v).is_finite());
            prop_assert!(k.derivative_v(f_t, v).is_finite());
            prop_assert!(k.derivative_f_t(f_t, v).is_finite());
            let ck = CurtiusKniffler;
            prop_assert!(ck.eval(v, w).is_finite());
            prop_assert!(ck.derivative_w(v, w).is_finite());
            prop_assert!(ck.derivative_v(v, w).is_finite());
            let s = Stribeck::new(0.5, 0.3, 2.0, SignRegularisation::tanh(1e-3).unwrap()).unwrap();
            prop_assert!(s.eval(v).is_finite() && s.derivative(v).is_finite());
        }
    }
}
