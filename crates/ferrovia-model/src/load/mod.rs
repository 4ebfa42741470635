//! Reading a model file: size and structure limits, YAML syntax, typed
//! deserialisation with document paths.
//!
//! Every failure becomes one located [`Diagnostic`] that says what is wrong,
//! where, what was expected and how to fix it. serde stops at the first
//! problem of the YAML shape; the semantic checks in [`crate::compile`] then
//! collect all remaining problems at once.

use std::cell::RefCell;
use std::io::Read;
use std::path::Path;

use serde_saphyr::budget::BudgetBreach;
use serde_saphyr::{Budget, Error as YamlError, ExternalMessageSource, Options};

use crate::diagnostic::{Diagnostic, Report, closest};
use crate::source::{Loc, Source, SourceMap};
use crate::spec::Document;

mod diagnostics;
mod syntax;
use diagnostics::*;
use syntax::*;

/// Limits that keep hostile or broken input in bounded time and memory.
///
/// Every limit is far above what a railway vehicle model needs (the planar
/// two-axle wagon in `models/` is 8 KB and nests 5 levels deep).
/// A file beyond a limit is refused with an error that names the limit.
///
/// | Limit | Value | Guards against |
/// |---|---|---|
/// | `MAX_FILE_BYTES` | 16 MiB | huge files; checked from the file size before reading |
/// | `MAX_DEPTH` | 64 levels | deeply nested lists/mappings (stack, time) |
/// | `MAX_NODES` | 500 000 | files with very many values (memory, time) |
/// | `MAX_ALIASES` | 1 000 | floods of YAML aliases `*name` |
/// | `MAX_ANCHORS` | 1 000 | floods of YAML anchors `&name` |
/// | `MAX_REPLAYED_EVENTS` | 100 000 | alias bombs ("billion laughs") |
/// | `MAX_NAME_CHARS` | 256 characters | huge names (tables, messages, memory) |
/// | `MAX_TABLE_ENTRIES` | 100 000 | huge `table1d`/`table2d` functions |
/// | `MAX_INSTANCES` | 10 000 | templates instantiated too often |
///
/// Expressions have their own limits in `ferrovia_expr` (nesting depth 256).
pub mod limits {
    /// Largest model file, in bytes (16 MiB). [`crate::load_file`] compares
    /// the file size with it before reading and never reads more than this;
    /// [`crate::load_str`] checks the length of the text. Measured track
    /// profiles and other large data belong in CSV files referenced by the
    /// model (`kind: measured`).
    pub const MAX_FILE_BYTES: usize = 16 * 1024 * 1024;
    /// Deepest nesting of YAML lists and mappings (64 levels). A model nests
    /// at most about 7 levels (`templates.bogie.elements[0].first.at[0]`).
    pub const MAX_DEPTH: usize = 64;
    /// Most YAML values in one file, counting every scalar, list and mapping
    /// (500 000).
    pub const MAX_NODES: usize = 500_000;
    /// Most alias uses (`*name`) in one file (1 000).
    pub const MAX_ALIASES: usize = 1_000;
    /// Most anchors (`&name`) in one file (1 000).
    pub const MAX_ANCHORS: usize = 1_000;
    /// Most YAML events that expanding aliases may produce in one file
    /// (100 000): the guard against alias bombs ("billion laughs"), where a
    /// few lines of nested aliases expand to billions of values.
    pub const MAX_REPLAYED_EVENTS: usize = 100_000;
    /// Most entries of one table function (100 000): the points of each
    /// axis of a `table1d`, the grid `x` by `y` of a `table2d`.
    pub const MAX_TABLE_ENTRIES: usize = 100_000;
    /// Most template instances in one model, summed over `instances` (10 000).
    pub const MAX_INSTANCES: usize = 10_000;
    /// Longest name, in characters (256): of bodies, elements, coordinates,
    /// instances, and of every mapping key (parameters, functions, points,
    /// templates, scenarios). Names are printed in tables and messages; the
    /// longest in `models/` has 20 characters.
    pub const MAX_NAME_CHARS: usize = 256;
    /// Most coordinates one body's kinematic map may depend on (256): the
    /// builder stores a body's coordinate indices in bytes
    /// (`ferrovia_eom`'s packed kinematics); a wagon body uses at most 6.
    pub const MAX_BODY_COORDINATES: usize = 256;
    /// Modes per motion of one flexible rail (`modal_rail`): its modal
    /// coordinates enter M's diagonal only, so the body limit above does
    /// not apply to them.
    pub const MAX_BODY_MODES: usize = 100_000;
}

fn options() -> Options {
    let mut budget = Budget::default();
    budget.max_reader_input_bytes = Some(limits::MAX_FILE_BYTES);
    budget.max_depth = limits::MAX_DEPTH;
    budget.max_nodes = limits::MAX_NODES;
    budget.max_aliases = limits::MAX_ALIASES;
    budget.max_anchors = limits::MAX_ANCHORS;
    budget.max_events = 4 * limits::MAX_NODES;
    budget.max_total_scalar_bytes = limits::MAX_FILE_BYTES;
    // The alias/anchor ratio heuristic refused 500 aliases of one anchor,
    // below the documented MAX_ALIASES, and at the end of the file: the cost
    // of aliases is bounded by MAX_ALIASES and MAX_REPLAYED_EVENTS instead.
    budget.enforce_alias_anchor_ratio = false;
    let mut o = Options::default();
    o.budget = Some(budget);
    o.with_snippet = false;
    // YAML 1.2 booleans only: `y`, `n`, `yes`, `no`, `on`, `off` stay strings,
    // so that `y: y` in a joint and `count: n` mean coordinates and parameters.
    o.strict_booleans = true;
    o.alias_limits.max_total_replayed_events = limits::MAX_REPLAYED_EVENTS;
    // A tag such as `!!python/name:os.system` on a value was read as null and
    // silently dropped the value: refuse every tag serde-saphyr does not know.
    o.reject_unsupported_tags = true;
    o
}

/// Options of the second, untyped pass that locates values: the same
/// limits, but NaN, infinity and duplicate keys pass, so that the source map
/// exists for the errors about them.
fn map_options() -> Options {
    let mut o = options();
    o.non_finite_float_policy = serde_saphyr::NonFiniteFloatPolicy::PassThrough;
    o.duplicate_keys = serde_saphyr::DuplicateKeyPolicy::FirstWins;
    o
}

/// A document read from a file, with what is needed to locate its values.
#[derive(Debug, Clone)]
pub struct Loaded {
    pub document: Document,
    pub source: Source,
    pub map: SourceMap,
}

/// Reads and deserialises a model file.
///
/// The file size is checked before reading, and at most
/// [`limits::MAX_FILE_BYTES`] + 1 bytes are read (for files whose size the
/// file system does not report, such as pipes).
pub fn load_file(path: &Path) -> Result<Loaded, Report> {
    let name = path.display().to_string();
    let fail = |msg: String, hint: &str| Report {
        source: Some(Source {
            name: name.clone(),
            text: String::new(),
        }),
        diagnostics: vec![Diagnostic::error("", msg).hint(hint)],
    };
    let too_large = |bytes: u64| {
        fail(
            format!(
                "`{name}` is {}, more than the limit of {} for a model file (MAX_FILE_BYTES)",
                size(bytes),
                size(limits::MAX_FILE_BYTES as u64)
            ),
            "large data (measured track profiles, big tables) belongs in CSV files referenced by the model",
        )
    };
    let meta = std::fs::metadata(path)
        .map_err(|e| fail(format!("cannot read `{name}`: {e}"), "check the path"))?;
    if meta.is_dir() {
        return Err(fail(
            format!("`{name}` is a folder, not a model file"),
            "give the path of a .yaml file",
        ));
    }
    if meta.len() > limits::MAX_FILE_BYTES as u64 {
        return Err(too_large(meta.len()));
    }
    let file = std::fs::File::open(path)
        .map_err(|e| fail(format!("cannot read `{name}`: {e}"), "check the path"))?;
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(limits::MAX_FILE_BYTES as u64 + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| {
            fail(
                format!("cannot read `{name}`: {e}"),
                "check the path and the permissions",
            )
        })?;
    if bytes.len() > limits::MAX_FILE_BYTES {
        return Err(too_large(bytes.len() as u64));
    }
    let text = String::from_utf8(bytes).map_err(|e| {
        fail(
            format!(
                "`{name}` is not UTF-8 text (invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            ),
            "save the file as UTF-8",
        )
    })?;
    load_str(&name, &text)
}

fn size(bytes: u64) -> String {
    const MIB: u64 = 1024 * 1024;
    if bytes >= MIB && bytes.is_multiple_of(MIB) {
        format!("{} MiB", bytes / MIB)
    } else if bytes >= MIB {
        format!("{:.1} MiB", bytes as f64 / MIB as f64)
    } else {
        format!("{bytes} bytes")
    }
}

/// Deserialises a model from text; `name` is used in diagnostics.
pub fn load_str(name: &str, text: &str) -> Result<Loaded, Report> {
    let text = &*normalise_line_breaks(text);
    let source = Source {
        name: name.to_string(),
        text: text.to_string(),
    };
    let fail = |d: Diagnostic, source: Source| Report {
        source: Some(source),
        diagnostics: vec![d],
    };
    if text.len() > limits::MAX_FILE_BYTES {
        let d = Diagnostic::error(
            "",
            format!(
                "the model is {}, more than the limit of {} for a model file (MAX_FILE_BYTES)",
                size(text.len() as u64),
                size(limits::MAX_FILE_BYTES as u64)
            ),
        )
        .hint("large data (measured track profiles, big tables) belongs in CSV files referenced by the model");
        return Err(fail(d, source));
    }
    if text
        .lines()
        .all(|l| l.trim().is_empty() || l.trim_start().starts_with('#'))
    {
        let d = Diagnostic::error("", "the model file is empty")
            .expected("a model: `version: 1`, `name`, `bodies`, `elements`, ...")
            .hint("start from a model in models/, e.g. models/two-axle-wagon.yaml");
        return Err(fail(d, source));
    }
    let path_cell: RefCell<Option<String>> = RefCell::new(None);
    let result = serde_saphyr::with_deserializer_from_str_with_options(text, options(), |de| {
        serde_path_to_error::deserialize::<_, Document>(de).map_err(|e| {
            *path_cell.borrow_mut() = Some(e.path().to_string());
            e.into_inner()
        })
    });
    match result {
        Ok(document) => {
            let map = SourceMap::build(text, map_options()).unwrap_or_default();
            let long = long_names(&map, text);
            if !long.is_empty() {
                return Err(Report {
                    source: Some(source),
                    diagnostics: long,
                });
            }
            Ok(Loaded {
                document,
                source,
                map,
            })
        }
        Err(err) => {
            let path = clean_path(&path_cell.into_inner().unwrap_or_default());
            let d = yaml_diagnostic(&err, &path, text);
            Err(fail(d, source))
        }
    }
}
