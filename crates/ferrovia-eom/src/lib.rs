//! The generic equations-of-motion builder of ferrovia.
//!
//! A validated [`ferrovia_model::Model`] compiles into an immutable
//! [`System`]; a [`Workspace`] holds every buffer. [`System::evaluate`] fills
//! M(q, q', t) and F(q, q', t) of M q'' = F for any topology, dense
//! (nalgebra) or sparse ([`System::evaluate_sparse`], sprs CSR with a pattern
//! built once), and [`System::solve`] gives q'' (faer LU). The derivation is
//! in [`system`]'s documentation.

mod dense;
pub mod equilibrium;
mod kinematics;
pub mod linearize;
mod rail;
mod schedule;
pub mod system;
mod trace;
mod tree;

pub use dense::DenseLu;
pub use equilibrium::{Equilibrium, EquilibriumMethod, EquilibriumOptions};
pub use linearize::{Kink, LinearWorkspace, Linearization, LinearizeError, SparseLinearization};
pub use system::{System, Workspace};
pub use trace::{SparseTrace, Trace};

/// Why a model cannot be compiled, evaluated, traced or brought to rest:
/// one variant per cause, each naming what is involved (as Clarabel's
/// `error_types.rs`), one message each.
#[derive(Debug, thiserror::Error)]
pub enum EomError {
    #[error("body `{body}`: kinematic map: {message}")]
    Kinematics { body: String, message: String },
    /// A function of the model (profile, table, friction law) is refused.
    #[error(transparent)]
    Function(#[from] ferrovia_elements::functions::FunctionError),
    /// An element's parameters are refused by its law.
    #[error(transparent)]
    ElementParameters(#[from] ferrovia_elements::elements::BuildError),
    /// A time signal an element declares (a brake force command) reads
    /// a coordinate.
    #[error("element `{element}`: a time signal may depend on t only")]
    SignalDependsOnState { element: String },
    /// Two rigid contacts load one support body.
    #[error(
        "elements `{element}` and `{other}` both load body `{support}`, the support of `{element}`: a support may carry only one rigid contact"
    )]
    SharedSupport {
        element: String,
        other: String,
        support: String,
    },
    /// A body of a tree model without a tree joint.
    #[error(
        "body `{body}` is not a tree body: mixing tree bodies with small-displacement joints is not supported yet"
    )]
    MixedTree { body: String },
    /// The kinematic tree is refused by the recursive algorithms.
    #[error(transparent)]
    Tree(#[from] ferrovia_rigid::TreeError),
    /// An element kind the tree path does not take.
    #[error(
        "element `{element}`: kind `{kind}` on tree bodies is not supported yet (tree models take `joint_damping` only)"
    )]
    TreeElement { element: String, kind: &'static str },
    /// An element that cannot be recorded for code generation yet.
    #[error(transparent)]
    Untraceable(#[from] ferrovia_elements::Untraceable),
    /// A tree model asked for a trace.
    #[error("models of tree bodies (URDF joints) cannot be traced for code generation yet")]
    TreeNotTraceable,
    /// The sparse LU's symbolic analysis refused the pattern of M.
    #[error("symbolic sparse LU: {0}")]
    SymbolicLu(String),
    /// M's pattern lacks an entry the assembly writes (a bug).
    #[error("sparsity pattern is inconsistent")]
    Pattern,
    /// A workspace used with a system other than its own.
    #[error("the workspace was made by another system")]
    ForeignWorkspace,
    #[error("state has {q} coordinates and {qd} velocities, the model has {expected}")]
    Dimension {
        expected: usize,
        q: usize,
        qd: usize,
    },
    #[error("the mass matrix is singular at t = {t} s")]
    Singular { t: f64 },
    /// An element explains why F is not finite (`ForceElement::diagnose`).
    #[error("element `{element}` at t = {t} s: {message}")]
    Element {
        element: String,
        t: f64,
        message: String,
    },
    #[error(
        "this workspace is for the sparse path only (System::sparse_workspace): use evaluate_sparse and solve_sparse, or System::workspace"
    )]
    SparseWorkspace,
    /// The equilibrium QP needs convex static laws.
    #[error(
        "element `{element}`: its static energy is not convex (a hinge with k = {k}, c = {c}), so the equilibrium QP does not apply; use Newton"
    )]
    NonConvex { element: String, k: f64, c: f64 },
    /// A piecewise element on a rigid contact's support (the QP's
    /// reaction would depend on it).
    #[error(
        "element `{element}` loads the support of a rigid contact, whose reaction then depends on it: the equilibrium QP does not apply; use Newton"
    )]
    KinkOnSupport { element: String },
    /// Newton found no rest state.
    #[error("static equilibrium not found in {iterations} iterations (max |F| = {residual:.3e})")]
    NoEquilibrium { iterations: usize, residual: f64 },
    /// The QP iteration found no rest state.
    #[error(
        "static equilibrium (QP) not found in {iterations} iterations (max |F| = {residual:.3e})"
    )]
    NoEquilibriumQp { iterations: usize, residual: f64 },
    /// Clarabel refused to set the equilibrium QP up.
    #[error("equilibrium QP could not be set up: {0}")]
    QpSetup(String),
    /// Clarabel ended without a solution.
    #[error("equilibrium QP failed at t = {t} s: {status}")]
    QpFailed { t: f64, status: String },
}
