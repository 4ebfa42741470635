//! Force elements of ferrovia and the scalar laws they are built from.
//!
//! [`laws`] holds the pure scalar laws; [`elements`] the force elements, one
//! file each, all implementing [`ForceElement`]; [`element`] the interface and
//! the kinematic notation they share; [`functions`] the named functions
//! (profiles, tables, friction laws) of a model.
//!
//! Every element and closed-form law is written once over
//! [`ferrovia_expr::Scalar`]: [`ForceElement::apply`] evaluates it on
//! numbers, [`ForceElement::trace`] records the same arithmetic (every branch
//! a select) for code generation. Measured tables and sampled profiles stay
//! numeric: a trace calls them opaquely through [`Functions::call`]
//! (friction laws with the reserved order [`functions::FRICTION_ORDER`]).

pub mod element;
pub mod elements;
pub mod functions;
pub mod laws;

pub use element::*;
pub use elements::build;
pub use functions::Functions;
