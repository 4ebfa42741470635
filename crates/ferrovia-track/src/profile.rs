//! Hot-path evaluation of irregularity profiles: zeta, zeta', zeta'' in O(1).

use std::f64::consts::TAU;
use std::sync::Arc;

use crate::detmath::sin_cos;
use crate::error::{TrackError, finite, positive};
use crate::realisation::{Modulation, Taper};

/// An irregularity as a function of the track coordinate s \[m\].
///
/// `eval` must be cheap (O(1) or O(log n)), allocation-free and callable from
/// several threads.
pub trait Profile: Send + Sync {
    /// [zeta, d zeta/ds, d^2 zeta/ds^2] at s.
    fn eval(&self, s: f64) -> [f64; 3];

    /// The range [start, end] where the profile holds data, `None` when it is
    /// defined everywhere. Outside it each profile documents what `eval` does.
    fn range(&self) -> Option<(f64, f64)> {
        None
    }
}

impl<P: Profile + ?Sized> Profile for &P {
    fn eval(&self, s: f64) -> [f64; 3] {
        (**self).eval(s)
    }
    fn range(&self) -> Option<(f64, f64)> {
        (**self).range()
    }
}

impl<P: Profile + ?Sized> Profile for Box<P> {
    fn eval(&self, s: f64) -> [f64; 3] {
        (**self).eval(s)
    }
    fn range(&self) -> Option<(f64, f64)> {
        (**self).range()
    }
}

impl<P: Profile + ?Sized> Profile for Arc<P> {
    fn eval(&self, s: f64) -> [f64; 3] {
        (**self).eval(s)
    }
    fn range(&self) -> Option<(f64, f64)> {
        (**self).range()
    }
}

/// Even track: zeta = 0 everywhere.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ZeroProfile;

impl Profile for ZeroProfile {
    fn eval(&self, _s: f64) -> [f64; 3] {
        [0.0; 3]
    }
}

/// A single harmonic zeta = amp cos(2 pi s / wavelength + phase) with exact
/// derivatives (the wagon spec's harmonic unevenness; a sine is phase = -pi/2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HarmonicProfile {
    /// Amplitude \[m\] (or \[rad\] for an angle).
    pub amp: f64,
    /// Wavelength \[m\], > 0.
    pub wavelength: f64,
    /// Phase \[rad\].
    pub phase: f64,
}

impl HarmonicProfile {
    /// Checks that amp and phase are finite and the wavelength finite and > 0.
    pub fn new(amp: f64, wavelength: f64, phase: f64) -> Result<Self, TrackError> {
        Ok(HarmonicProfile {
            amp: finite("amp", amp)?,
            wavelength: positive("wavelength", wavelength)?,
            phase: finite("phase", phase)?,
        })
    }
}

impl Profile for HarmonicProfile {
    fn eval(&self, s: f64) -> [f64; 3] {
        let k = TAU / self.wavelength;
        let (sn, cs) = sin_cos(k * s + self.phase);
        [self.amp * cs, -self.amp * k * sn, -self.amp * k * k * cs]
    }
}

/// A profile faded in by a [`Taper`]: w(s) zeta(s), with its derivatives by
/// the product rule ([`Taper::apply`]). For harmonics, expressions and
/// measured profiles; a [`crate::HarmonicSuperposition`] carries its own taper
/// (`with_taper`), applied exactly on top of its sampled interpolant.
#[derive(Debug, Clone)]
pub struct Tapered<P> {
    profile: P,
    taper: Taper,
}

impl<P: Profile> Tapered<P> {
    /// `profile` times the window of `taper`.
    pub fn new(profile: P, taper: Taper) -> Self {
        Tapered { profile, taper }
    }

    /// The taper.
    pub fn taper(&self) -> Taper {
        self.taper
    }
}

impl<P: Profile> Profile for Tapered<P> {
    #[inline]
    fn eval(&self, s: f64) -> [f64; 3] {
        if s < 0.0 {
            return [0.0; 3];
        }
        self.taper.apply(s, self.profile.eval(s))
    }

    fn range(&self) -> Option<(f64, f64)> {
        self.profile.range()
    }
}

/// Quintic Hermite interpolation on [0, 1] of nodes [y, y', y''] (derivatives
/// with respect to s, spacing h); returns derivatives with respect to s.
#[inline]
fn hermite5(p0: &[f64; 3], p1: &[f64; 3], h: f64, inv_h: f64, t: f64) -> [f64; 3] {
    let h2 = h * h;
    let (y0, m0, c0) = (p0[0], p0[1] * h, p0[2] * h2);
    let (y1, m1, c1) = (p1[0], p1[1] * h, p1[2] * h2);
    let d = y1 - y0;
    let a2 = 0.5 * c0;
    let a3 = 10.0 * d - 6.0 * m0 - 4.0 * m1 - 1.5 * c0 + 0.5 * c1;
    let a4 = -15.0 * d + 8.0 * m0 + 7.0 * m1 + 1.5 * c0 - c1;
    let a5 = 6.0 * d - 3.0 * (m0 + m1) - 0.5 * (c0 - c1);
    let z = y0 + t * (m0 + t * (a2 + t * (a3 + t * (a4 + t * a5))));
    let zt = m0 + t * (2.0 * a2 + t * (3.0 * a3 + t * (4.0 * a4 + t * (5.0 * a5))));
    let ztt = 2.0 * a2 + t * (6.0 * a3 + t * (12.0 * a4 + t * (20.0 * a5)));
    [z, zt * inv_h, ztt * inv_h * inv_h]
}

/// A profile stored as exact [zeta, zeta', zeta''] at nodes
/// s_i = s_start + i h and interpolated by quintic Hermite polynomials: C2,
/// O(1) per evaluation, no allocation.
///
/// # Error bound
/// Quintic Hermite interpolation of a harmonic of wavenumber Omega errs by at
/// most (Omega h)^6/46080 of its amplitude in zeta (the remainder
/// f^(6) h^6 t^3 (1-t)^3 / 6!), with corresponding O(h^5), O(h^4) terms in
/// zeta', zeta''. With the default spacing h = lambda_min/32
/// ([`crate::HarmonicSuperposition::sample`]) Omega h <= pi/16, and the
/// maximum error at any s, relative to the rms of the same quantity, is
/// bounded by
///
/// | quantity | bound (h = lambda_min/32) | largest seen in the tests |
/// |---|---|---|
/// | zeta   | 2e-9 | 1.8e-10 |
/// | zeta'  | 1e-7 | 1.5e-8 |
/// | zeta'' | 1e-5 | 9.3e-7 |
///
/// (verified against direct summation at random points for German, FRA and
/// Chinese spectra with 2048 bands; the errors scale as h^6, h^5, h^4 for
/// another spacing). Node values come from the angle-addition recurrence,
/// which adds ~1e-13 relative. The taper is applied exactly on top of the interpolant, so its
/// jumps in zeta'' at s = 0 and s = L cost no accuracy.
///
/// # Outside the range
/// For s before the first node `eval` holds the first node's zeta with zero
/// derivatives, after the last node the last node's zeta with zero
/// derivatives (then the taper and scale, so s < 0 under a taper gives 0).
/// Check [`Profile::range`] or use [`SampledProfile::try_eval`] to catch it.
#[derive(Debug, Clone)]
pub struct SampledProfile {
    s0: f64,
    h: f64,
    inv_h: f64,
    nodes: Vec<[f64; 3]>,
    modulation: Modulation,
}

impl SampledProfile {
    /// A profile from nodes [zeta, zeta', zeta''] at s_start + i h
    /// (at least 2 nodes, all values finite).
    pub fn from_nodes(s_start: f64, h: f64, nodes: Vec<[f64; 3]>) -> Result<Self, TrackError> {
        Self::from_parts(s_start, h, nodes, Modulation::IDENTITY)
    }

    pub(crate) fn from_parts(
        s_start: f64,
        h: f64,
        nodes: Vec<[f64; 3]>,
        modulation: Modulation,
    ) -> Result<Self, TrackError> {
        finite("s_start", s_start)?;
        positive("h", h)?;
        if nodes.len() < 2 {
            return Err(TrackError::TooFewPoints { found: nodes.len() });
        }
        if let Some(i) = nodes.iter().position(|n| n.iter().any(|x| !x.is_finite())) {
            return Err(TrackError::invalid(
                "nodes",
                format!("node {i} is not finite: {:?}", nodes[i]),
            ));
        }
        Ok(SampledProfile {
            s0: s_start,
            h,
            inv_h: 1.0 / h,
            nodes,
            modulation,
        })
    }

    /// Node spacing h \[m\].
    pub fn step(&self) -> f64 {
        self.h
    }

    /// The node values [zeta, zeta', zeta''] (before taper and scale).
    pub fn nodes(&self) -> &[[f64; 3]] {
        &self.nodes
    }

    /// The taper applied on top of the nodes, if any.
    pub fn taper(&self) -> Option<Taper> {
        self.modulation.taper
    }

    /// First and last node.
    pub fn start_end(&self) -> (f64, f64) {
        (self.s0, self.s0 + (self.nodes.len() - 1) as f64 * self.h)
    }

    /// As [`Profile::eval`], but an error outside [`Profile::range`].
    pub fn try_eval(&self, s: f64) -> Result<[f64; 3], TrackError> {
        let (start, end) = self.start_end();
        if s >= start && s <= end {
            Ok(self.eval(s))
        } else {
            Err(TrackError::OutOfRange { s, start, end })
        }
    }

    #[inline]
    fn interpolate(&self, s: f64) -> [f64; 3] {
        // Half a nanometre per kilometre of slack so that s_end itself, whose
        // scaled position may round just past the last node, interpolates.
        const SLACK: f64 = 1e-9;
        let last = self.nodes.len() - 1;
        let x = (s - self.s0) * self.inv_h;
        if x < -SLACK {
            return [self.nodes[0][0], 0.0, 0.0];
        }
        if x > last as f64 + SLACK {
            return [self.nodes[last][0], 0.0, 0.0];
        }
        if x.is_nan() {
            return [f64::NAN; 3];
        }
        let x = x.clamp(0.0, last as f64);
        // x >= 0 here, so the cast truncates towards the interval index.
        let i = x as usize;
        let t = x - i as f64;
        if t == 0.0 {
            // Exactly on a node (including the last): the exact values.
            return self.nodes[i];
        }
        hermite5(&self.nodes[i], &self.nodes[i + 1], self.h, self.inv_h, t)
    }
}

impl Profile for SampledProfile {
    #[inline]
    fn eval(&self, s: f64) -> [f64; 3] {
        if self.modulation.vanishes_at(s) {
            return [0.0; 3];
        }
        self.modulation.apply(s, self.interpolate(s))
    }

    fn range(&self) -> Option<(f64, f64)> {
        Some(self.start_end())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hermite_reproduces_quintics() {
        // p(s) = 1 + 2s - s^2 + 0.5 s^3 - 0.25 s^4 + 0.1 s^5
        let p = |s: f64| {
            [
                1.0 + 2.0 * s - s * s + 0.5 * s.powi(3) - 0.25 * s.powi(4) + 0.1 * s.powi(5),
                2.0 - 2.0 * s + 1.5 * s * s - s.powi(3) + 0.5 * s.powi(4),
                -2.0 + 3.0 * s - 3.0 * s * s + 2.0 * s.powi(3),
            ]
        };
        let h = 0.37;
        let nodes: Vec<_> = (0..6).map(|i| p(-0.5 + i as f64 * h)).collect();
        let prof = SampledProfile::from_nodes(-0.5, h, nodes).unwrap();
        for j in 0..=100 {
            let s = -0.5 + 5.0 * h * j as f64 / 100.0;
            let (a, b) = (prof.eval(s), p(s));
            for c in 0..3 {
                assert!(
                    (a[c] - b[c]).abs() < 1e-12,
                    "s = {s}, c = {c}: {a:?} vs {b:?}"
                );
            }
        }
    }

    #[test]
    fn outside_the_range() {
        let nodes = vec![[1.0, 0.5, 0.1], [2.0, 0.5, 0.1], [3.0, -1.0, 0.2]];
        let p = SampledProfile::from_nodes(10.0, 1.0, nodes).unwrap();
        assert_eq!(p.range(), Some((10.0, 12.0)));
        assert_eq!(p.eval(9.0), [1.0, 0.0, 0.0]);
        assert_eq!(p.eval(13.0), [3.0, 0.0, 0.0]);
        assert_eq!(p.eval(12.0), [3.0, -1.0, 0.2]);
        assert_eq!(p.eval(10.0), [1.0, 0.5, 0.1]);
        assert!(matches!(
            p.try_eval(12.5),
            Err(TrackError::OutOfRange { .. })
        ));
        assert!(p.try_eval(11.5).is_ok());
        assert!(SampledProfile::from_nodes(0.0, 1.0, vec![[0.0; 3]]).is_err());
        assert!(
            SampledProfile::from_nodes(0.0, 1.0, vec![[0.0; 3], [f64::NAN, 0.0, 0.0]]).is_err()
        );
    }

    #[test]
    fn harmonic_and_zero() {
        let h = HarmonicProfile::new(2e-3, 8.0, 0.3).unwrap();
        let s = 1.3;
        let k = TAU / 8.0;
        let e = h.eval(s);
        assert!((e[0] - 2e-3 * (k * s + 0.3).cos()).abs() < 1e-18);
        assert!((e[1] + 2e-3 * k * (k * s + 0.3).sin()).abs() < 1e-17);
        assert!((e[2] + 2e-3 * k * k * (k * s + 0.3).cos()).abs() < 1e-16);
        assert!(HarmonicProfile::new(1.0, 0.0, 0.0).is_err());
        assert_eq!(ZeroProfile.eval(5.0), [0.0; 3]);
        let dynp: Box<dyn Profile> = Box::new(h);
        assert_eq!(dynp.eval(s), e);
        assert_eq!(dynp.range(), None);
    }
}

#[cfg(test)]
mod tapered_tests {
    use super::*;
    use std::f64::consts::PI;

    /// w(s) = (1 - cos(pi s/L))/2 on [0, L], 0 before, 1 after, against
    /// values written out by hand; and w zeta for zeta = A cos(k s) against
    /// its derivatives in closed form:
    /// (w zeta)'  = A (pi/(2L) sin(pi s/L) cos(k s) - w k sin(k s)),
    /// (w zeta)'' = A (pi^2/(2L^2) cos(pi s/L) cos(k s)
    ///              - pi k/L sin(pi s/L) sin(k s) - w k^2 cos(k s)).
    #[test]
    fn taper_window_and_product_in_closed_form() {
        let l = 20.0;
        let t = Taper::new(l).unwrap();
        assert_eq!(t.window(-1e-12), [0.0; 3]);
        assert_eq!(t.window(-5.0), [0.0; 3]);
        assert_eq!(t.window(l), [1.0, 0.0, 0.0]);
        assert_eq!(t.window(1e3), [1.0, 0.0, 0.0]);
        let [w, w1, w2] = t.window(l / 2.0);
        assert!((w - 0.5).abs() < 1e-15);
        assert!((w1 - PI / (2.0 * l)).abs() < 1e-15);
        assert!(w2.abs() < 1e-15);
        let [w, _, w2] = t.window(l / 3.0);
        assert!((w - 0.25).abs() < 1e-15); // (1 - cos(pi/3))/2
        assert!((w2 - PI * PI / (2.0 * l * l) * 0.5).abs() < 1e-15);
        assert_eq!(t.window(0.0), [0.0, 0.0, PI * PI / (2.0 * l * l)]);

        let (a, wl) = (2e-3, 7.0);
        let k = 2.0 * PI / wl;
        let p = Tapered::new(HarmonicProfile::new(a, wl, 0.0).unwrap(), t);
        assert_eq!(p.eval(-0.3), [0.0; 3]);
        for s in [0.0, 1.3, 9.9, 17.0, 19.999] {
            let (c, sn) = ((PI * s / l).cos(), (PI * s / l).sin());
            let w = 0.5 * (1.0 - c);
            let z = [
                a * w * (k * s).cos(),
                a * (PI / (2.0 * l) * sn * (k * s).cos() - w * k * (k * s).sin()),
                a * (PI * PI / (2.0 * l * l) * c * (k * s).cos()
                    - PI * k / l * sn * (k * s).sin()
                    - w * k * k * (k * s).cos()),
            ];
            let got = p.eval(s);
            for i in 0..3 {
                assert!(
                    (got[i] - z[i]).abs() < 1e-14,
                    "s = {s}, order {i}: {} vs {}",
                    got[i],
                    z[i]
                );
            }
        }
        // Beyond L the profile is unchanged.
        let h = HarmonicProfile::new(a, wl, 0.0).unwrap();
        assert_eq!(p.eval(31.7), h.eval(31.7));
    }
}
