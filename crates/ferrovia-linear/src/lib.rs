//! Linear analysis of ferrovia models, on the exact linearisation
//! M dq'' + C dq' + K dq = 0 of `ferrovia_eom::System::linearize`:
//!
//! - [`modes`]: eigenvalues and eigenvectors of the first-order matrix
//!   A = [[0, I], [-M^-1 K, -M^-1 C]] (faer's dense non-symmetric
//!   eigensolver), natural frequency |Im lambda| / 2 pi, damping ratio
//!   -Re lambda / |lambda|, rigid-body modes flagged, participation of each
//!   body and coordinate as its share of the mode's kinetic energy;
//! - [`sparse`]: the modes nearest a shift (or below a frequency) of large
//!   models, by shift-invert Arnoldi over a sparse LU, without forming A;
//! - [`frf`]: the receptance H(omega) = (K + i omega C - omega^2 M)^-1
//!   between coordinates, and transfer functions from a unit force along an
//!   element's axis to any element quantity;
//! - [`critical`]: the lowest parameter value where a mode's real part
//!   crosses zero (root locus, then bisection);
//! - [`plot`]: PNG mode shapes, frequency-damping chart, root locus.

pub mod critical;
pub mod frf;
pub mod modes;
pub mod plot;
pub mod sparse;

pub use critical::{CriticalOptions, CriticalSpeed, LocusPoint, critical_value};
pub use ferrovia_eom::{Kink, LinearWorkspace, Linearization, LinearizeError, SparseLinearization};
pub use frf::{FrfPoint, OutputRow, element_input, element_output, receptance, transfer};
pub use modes::{Mode, ModeKind, modes};
pub use sparse::{SparseOptions, sparse_modes};

/// Why an analysis failed.
#[derive(Debug, thiserror::Error)]
pub enum LinearError {
    #[error(transparent)]
    Linearize(#[from] ferrovia_eom::LinearizeError),
    #[error(transparent)]
    Eom(#[from] ferrovia_eom::EomError),
    #[error("the eigenvalue solver did not converge: {0}")]
    Eigen(String),
    #[error("{0}")]
    Input(String),
    #[error("plot `{path}`: {message}")]
    Plot { path: String, message: String },
}
