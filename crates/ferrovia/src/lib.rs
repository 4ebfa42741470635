//! ferrovia: multibody dynamics of railway vehicles with declarative assembly.
//!
//! This facade re-exports the public API for downstream solvers:
//! load a model ([`load_model`]), compile it ([`System::new`]), evaluate
//! M(q, q', t) and F(q, q', t) into a preallocated [`Workspace`], solve for
//! q'' and read element forces by name.
//!
//! ```
//! use ferrovia::{System, load_model};
//!
//! let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/two-axle-wagon.yaml");
//! let (model, _warnings) = load_model(&path, &[]).map_err(|r| r.render()).expect("valid model");
//! let system = System::new(&model).expect("compiles");
//! let mut ws = system.workspace();
//!
//! // At rest on even track the static preloads balance gravity: q'' = 0.
//! let n = system.n();
//! system.accelerations(&mut ws, 0.0, &vec![0.0; n], &vec![0.0; n]).expect("solves");
//! assert!(ws.qdd.amax() < 1e-9);
//!
//! // Element outputs are reported by name.
//! let normal = system.force(&ws, "contact1", "N").expect("reported");
//! assert!(normal > 0.0);
//! ```
//!
//! A solver that evaluates the same model millions of times can have its
//! M and F compiled to native code once ([`codegen::jit`]; as a problem
//! for the integrators, [`run::EomProblem::compiled`]), five to seven times faster
//! than the interpreter for the wagon.

pub use ferrovia_codegen as codegen;
pub use ferrovia_elements as elements;
pub use ferrovia_eom::{
    DenseLu, EomError, Equilibrium, EquilibriumMethod, EquilibriumOptions, System, Workspace,
};
pub use ferrovia_expr as expr;
pub use ferrovia_graph as graph;
pub use ferrovia_model as model;
pub use ferrovia_model::{Model, Report, load_str};
pub use ferrovia_urdf as urdf;

mod validate;
pub use validate::{builder_refusal, check_model, check_scenarios, load_model, validate};

/// Reads a model file without compiling it: YAML, or URDF by its `.urdf`
/// extension (then the adapter's warnings are dropped; [`load_model`] keeps them).
pub fn load_file(path: &std::path::Path) -> Result<model::Loaded, Report> {
    if ferrovia_urdf::is_urdf(path) {
        ferrovia_urdf::load_file(path).map(|(loaded, _)| loaded)
    } else {
        ferrovia_model::load_file(path)
    }
}
pub use ferrovia_run as run;
pub use ferrovia_sim as sim;
pub use ferrovia_track as track;
