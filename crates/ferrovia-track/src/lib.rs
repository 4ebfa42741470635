//! Track unevenness for ferrovia: spectra, realisations, measured profiles.
//!
//! * [`psd`]: power spectral densities with their published constants
//!   (German high-speed, FRA classes 1–6, Chinese TB/T 3352-2014), all
//!   returned **one-sided in rad/m** (variance = integral over Omega > 0).
//! * [`realisation`]: [`HarmonicSuperposition`], a seeded random-phase
//!   realisation (seed eqs. 15–17 with one-sided amplitudes
//!   sqrt(2 S dOmega), SplitMix64 phases), bit-reproducible on every
//!   platform, with optional taper and scale.
//! * [`profile`]: the hot-path trait [`Profile`] (zeta, zeta', zeta'' in O(1),
//!   no allocation) and [`SampledProfile`] (quintic Hermite on exact node
//!   values, error bound in its docs), [`HarmonicProfile`], [`ZeroProfile`].
//! * [`measured`]: [`MeasuredProfile`] from CSV, natural cubic spline (C2).
//! * [`mod@welch`]: one-sided Welch PSD estimate for checking realisations.
//!
//! # Example
//! The trailer-car spec's vertical irregularity: German low interference,
//! wavelengths 1–80 m, seed 1, faded in over 20 m.
//! ```
//! use ferrovia_track::{
//!     GermanLevel, GermanSpectrum, HarmonicSuperposition, Profile, WavelengthBand,
//! };
//!
//! let spectrum = GermanSpectrum::vertical(GermanLevel::Low);
//! let band = WavelengthBand::new(1.0, 80.0)?;
//! let irregularity = HarmonicSuperposition::new(&spectrum, band, 2048, 1)?
//!     .with_taper(20.0)?;
//! assert!((irregularity.rms() - 2.074e-3).abs() < 1e-6); // band rms of the spec
//!
//! // O(1) evaluation on the hot path.
//! let profile = irregularity.sample(-1.0, 200.0)?;
//! let [z, dz, ddz] = profile.eval(55.5);
//! let direct = irregularity.eval_direct(55.5);
//! assert!((z - direct[0]).abs() < 2e-9 * irregularity.rms());
//! assert!(dz.is_finite() && ddz.is_finite());
//! assert_eq!(profile.eval(-0.5), [0.0; 3]); // before the taper starts
//! # Ok::<(), ferrovia_track::TrackError>(())
//! ```

pub mod detmath;
mod error;
pub mod measured;
pub mod profile;
pub mod psd;
pub mod realisation;
pub mod rng;
pub mod welch;

pub use error::TrackError;
pub use measured::{CsvOptions, MeasuredProfile};
pub use profile::{HarmonicProfile, Profile, SampledProfile, Tapered, ZeroProfile};
pub use psd::{
    ChineseComponent, ChineseHsrSpectrum, FraComponent, FraSpectrum, GermanComponent,
    GermanConstants, GermanLevel, GermanSpectrum, ScaledSpectrum, Sidedness, Spectrum,
    variance_in_band,
};
pub use realisation::{
    HarmonicSuperposition, MAX_BANDS, MAX_SAMPLING_WORK, Taper, WavelengthBand, set_interrupt,
};
pub use rng::SplitMix64;
pub use welch::{WelchEstimate, WelchOptions, welch, welch_with};
