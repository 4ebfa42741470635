//! ferrovia's model format: the YAML document, loading with located errors,
//! parameters, templates and validation.
//!
//! Data flow: YAML text -> [`spec::Document`] (serde, exactly what the user
//! wrote) -> [`compile()`] -> [`Model`] (numbers evaluated, names resolved,
//! validated). Every problem is a [`Diagnostic`] with file, line, column,
//! document path, what was expected and a hint.
//!
//! ```
//! let text = r#"
//! version: 1
//! name: mass on a spring
//! parameters: { m: 10, k: 1000 }
//! coordinates: [z]
//! bodies:
//!   - name: mass
//!     mass: m
//!     joint: { kind: map, z: z }
//! elements:
//!   - { name: spring, kind: spring_damper, first: mass, second: ground, stiffness: [0, 0, k] }
//! "#;
//! let loaded = ferrovia_model::load_str("example.yaml", text).expect("parses");
//! let (model, warnings) = ferrovia_model::compile(&loaded, &[]).expect("valid");
//! assert_eq!(model.coordinates, ["z"]);
//! assert!(!warnings.has_errors());
//! ```

mod kinds;

pub mod compile;
pub mod diagnostic;
pub mod load;
pub mod model;
pub mod scenario;
pub mod source;
pub mod spec;

pub use compile::{GROUND, ModelPaths, compile, compile_scenario, compile_with_paths, glob_match};
pub use diagnostic::{Diagnostic, Report, Severity, elide, pad_left, pad_right, shown_name};
pub use load::{Loaded, limits, load_file, load_str};
pub use model::*;
pub use source::{Loc, Source, SourceMap};

/// Loads and compiles a model file in one step.
pub fn load_model(
    path: &std::path::Path,
    overrides: &[(String, f64)],
) -> Result<(Model, Report), Report> {
    let loaded = load_file(path)?;
    compile(&loaded, overrides)
}
