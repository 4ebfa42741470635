//! Document -> validated [`Model`]: parameters, templates, names, checks.
//!
//! Every check collects its problems instead of stopping at the first, so a
//! user sees all of them at once; an error in one place suppresses only the
//! checks that depend on it.

use std::collections::{BTreeMap, HashMap, HashSet};

use ferrovia_expr::{Ast, Expr, Symbol, UserFn};

use crate::diagnostic::{Diagnostic, Report, closest};
use crate::load::{Loaded, limits};
use crate::model::*;
use crate::source::{Loc, SourceMap};
use crate::spec::{self, Attachment, Document, PointAt, Value};

mod bodies;
mod checks;
mod elements;
mod enabled;
mod functions;
mod parameters;
mod rails;
mod scenario;
mod templates;
mod trees;

pub use scenario::compile_scenario;
pub(crate) use templates::{Rename, Renamer};

/// Reports a problem inside a template once, not once per instance: later
/// diagnostics at the same template path and location are dropped, and the
/// first says how many instances share it.
fn once_per_template(diags: Vec<Diagnostic>) -> Vec<Diagnostic> {
    let mut out: Vec<Diagnostic> = Vec::with_capacity(diags.len());
    // (severity, path, line and column) -> (index in `out`, occurrences)
    type Key = (crate::Severity, String, Option<(u32, u32)>);
    let mut seen: HashMap<Key, (usize, usize)> = HashMap::new();
    for d in diags {
        if d.path.starts_with("templates.") || d.path.contains(".links[") {
            let key = (
                d.severity,
                d.path.clone(),
                d.loc.map(|l| (l.line, l.column)),
            );
            if let Some((_, n)) = seen.get_mut(&key) {
                *n += 1;
                continue;
            }
            seen.insert(key, (out.len(), 1));
        }
        out.push(d);
    }
    for (index, n) in seen.into_values() {
        if n > 1 {
            let d = &mut out[index];
            let more = if d.path.contains(".links[") {
                format!("the same problem occurs in {n} links")
            } else {
                format!("the same problem occurs in {n} instances of the template")
            };
            d.hint = Some(match d.hint.take() {
                Some(h) => format!("{h} ({more})"),
                None => more,
            });
        }
    }
    out
}

/// Format versions this build reads.
pub const SUPPORTED_VERSIONS: &[u32] = &[1];

/// Name of the fixed reference: the (moving) track frame.
pub const GROUND: &str = "ground";

/// Compiles a loaded document with parameter overrides (`--set NAME=VALUE`).
///
/// Returns the model and its warnings, or every problem found.
pub fn compile(loaded: &Loaded, overrides: &[(String, f64)]) -> Result<(Model, Report), Report> {
    compile_full(loaded, overrides, None).map(|(model, report, _, _)| (model, report))
}

/// Where each compiled body and element was written: its document path, to
/// locate checks made on the compiled [`Model`] by the layers above (the
/// element laws, ground connectivity: `ferrovia::validate`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ModelPaths {
    /// `Model::bodies[i]` came from `bodies[i]` of this list (`bodies[2]`,
    /// `templates.bogie.bodies[0]`, ...).
    pub bodies: Vec<String>,
    /// `Model::elements[i]` came from `elements[i]` of this list.
    pub elements: Vec<String>,
}

/// [`compile`], also returning the document path of each body and element.
pub fn compile_with_paths(
    loaded: &Loaded,
    overrides: &[(String, f64)],
) -> Result<(Model, Report, ModelPaths), Report> {
    compile_full(loaded, overrides, None).map(|(model, report, paths, _)| (model, report, paths))
}

/// The scenario whose `parameters:` apply over the model's parameters (and
/// under the `--set` overrides), if any.
pub(crate) type ScenarioParameters<'s> = Option<&'s str>;

/// [`compile`] with a scenario's parameters; also returns the coordinates
/// that disabled bodies removed (a scenario may name them).
pub(crate) fn compile_with(
    loaded: &Loaded,
    overrides: &[(String, f64)],
    scenario: ScenarioParameters,
) -> Result<(Model, Report, HashSet<String>), Report> {
    compile_full(loaded, overrides, scenario)
        .map(|(model, report, _, dropped)| (model, report, dropped))
}

/// [`compile_with`] and [`compile_with_paths`] in one.
pub(crate) fn compile_full(
    loaded: &Loaded,
    overrides: &[(String, f64)],
    scenario: ScenarioParameters,
) -> Result<(Model, Report, ModelPaths, HashSet<String>), Report> {
    let mut cx = Cx {
        diags: Vec::new(),
        map: &loaded.map,
        source_name: loaded.source.name.clone(),
        links: Vec::new(),
        param_paths: HashMap::new(),
        dropped: HashSet::new(),
    };
    let model = cx.compile(&loaded.document, overrides, scenario, &loaded.source.name);
    let report = Report {
        source: Some(loaded.source.clone()),
        diagnostics: once_per_template(cx.diags),
    };
    match model {
        Some((m, paths)) if !report.has_errors() => Ok((m, report, paths, cx.dropped)),
        _ => Err(report),
    }
}

struct Cx<'a> {
    diags: Vec<Diagnostic>,
    map: &'a SourceMap,
    source_name: String,
    /// Instances with links: (path prefix `instances[k].links[`, template,
    /// its body names), for the hints of unknown `next.` bodies.
    links: Vec<(String, String, Vec<String>)>,
    /// Document paths of parameters given elsewhere than under `parameters:`
    /// (a scenario's `parameters:`), for their diagnostics.
    param_paths: HashMap<String, String>,
    /// Coordinates removed with disabled bodies.
    dropped: HashSet<String>,
}

/// A body or element after template expansion, with the path it came from.
struct Flat<T> {
    item: T,
    path: String,
    /// Offset added to nominal positions (instances).
    offset: [f64; 3],
}

impl Cx<'_> {
    fn push(&mut self, d: Diagnostic) {
        let loc = self.map.locate(&d.path);
        self.diags.push(d.at(loc));
    }

    /// "`bodies[1]` (line 24)": where the first of two duplicates is.
    fn first_at(&self, path: &str) -> String {
        match self.map.locate(path) {
            Some(l) => format!("`{path}` (line {})", l.line),
            None => format!("`{path}`"),
        }
    }

    /// Location of `span` inside the expression `v` written at `path`, when
    /// the text there is the expression as written (not renamed by a template).
    fn expr_loc(&self, v: &Value, path: &str, span: ferrovia_expr::Span) -> Option<Loc> {
        let Value::Expr(s) = v else { return None };
        let mut l = self.map.locate_scalar_text(path)?;
        if l.len != s.len() || span.start > s.len() || !s.is_char_boundary(span.start) {
            return None;
        }
        l.offset += span.start;
        l.column += s[..span.start].chars().count() as u32;
        l.len = span.end.min(s.len()).saturating_sub(span.start);
        Some(l)
    }

    /// A name-resolution error of the expression `v` at `path`, located at
    /// the name, with a did-you-mean from `names` (variables) and `functions`.
    /// `what` names what a variable may be here ("parameter", "coordinate or parameter").
    #[allow(clippy::too_many_arguments)]
    fn resolve_error(
        &mut self,
        er: &ferrovia_expr::ResolveError,
        v: &Value,
        path: &str,
        what: &str,
        allowed: &str,
        names: &[&str],
        functions: &[&str],
    ) {
        use ferrovia_expr::ResolveErrorKind as K;
        let (message, expected, hint) = match er.kind {
            K::UnknownVariable => {
                let hint = match (&er.hint, closest(&er.name, names.iter().copied())) {
                    (Some(h), _) => h.clone(),
                    (None, Some(s)) => format!("did you mean `{s}`? {allowed}"),
                    (None, None) => allowed.to_string(),
                };
                (
                    format!("unknown {what} `{}`", er.name),
                    format!("a {what}"),
                    hint,
                )
            }
            K::UnknownFunction => {
                let ours = (!functions.is_empty())
                    .then(|| format!("functions of the model: {}", functions.join(", ")));
                let hint = match (closest(&er.name, functions.iter().copied()), &er.hint, ours) {
                    (Some(s), _, _) => format!("did you mean `{s}`?"),
                    (None, Some(h), Some(o)) => format!("{h}; {o}"),
                    (None, Some(h), None) => h.clone(),
                    (None, None, Some(o)) => o,
                    (None, None, None) => "declare it under `functions:`".to_string(),
                };
                (
                    format!("unknown function `{}`", er.name),
                    "a built-in function or one under `functions:`".to_string(),
                    hint,
                )
            }
            _ => (
                er.message.clone(),
                "a valid expression".to_string(),
                er.hint.clone().unwrap_or_else(|| allowed.to_string()),
            ),
        };
        let loc = self.expr_loc(v, path, er.span);
        self.push(
            Diagnostic::error(path, message)
                .expected(expected)
                .hint(hint)
                .at(loc),
        );
    }

    fn compile(
        &mut self,
        doc: &Document,
        overrides: &[(String, f64)],
        scenario: ScenarioParameters,
        source_name: &str,
    ) -> Option<(Model, ModelPaths)> {
        if !SUPPORTED_VERSIONS.contains(&doc.version) {
            self.push(
                Diagnostic::error(
                    "version",
                    format!("unsupported format version {}", doc.version),
                )
                .expected(format!(
                    "version {}",
                    SUPPORTED_VERSIONS
                        .iter()
                        .map(u32::to_string)
                        .collect::<Vec<_>>()
                        .join(" or ")
                ))
                .hint("this build of ferrovia reads `version: 1`"),
            );
            return None;
        }
        let params = self.parameters(doc, overrides, scenario)?;
        let gravity = match &doc.gravity {
            Some(g) => self.vec3(g, "gravity", &params),
            None => [0.0, 0.0, -params.get("g").copied().unwrap_or(9.81)],
        };

        let (bodies, elements, declared) = self.expand(doc, &params);
        let enabled::Expanded {
            bodies,
            elements,
            declared,
            disabled,
        } = self.drop_disabled(bodies, elements, declared, &params);
        let functions = self.functions(doc, &params);

        // Coordinates: declared first, then those joints create.
        let mut coordinates: Vec<String> = Vec::new();
        let mut seen = HashSet::new();
        for (name, path) in &declared {
            if !seen.insert(name.clone()) {
                self.push(
                    Diagnostic::error(
                        path.clone(),
                        format!("coordinate `{name}` is declared twice"),
                    )
                    .hint("every generalized coordinate needs a unique name"),
                );
            } else if !is_identifier(name) {
                self.push(
                    Diagnostic::error(
                        path.clone(),
                        format!("`{name}` is not a valid coordinate name"),
                    )
                    .expected("letters, digits, `_` and `.`, starting with a letter")
                    .hint("coordinate names are used in expressions"),
                );
            } else {
                coordinates.push(name.clone());
            }
        }
        let mut rail_counts = rails::ModeCounts::new();
        for b in &bodies {
            let mut created = created_coordinates(&b.item);
            created.extend(self.rail_coordinates(b, &params, &mut rail_counts));
            for c in created {
                if seen.insert(c.clone()) {
                    coordinates.push(c);
                }
            }
        }

        // Body names.
        let mut body_names: HashMap<String, usize> = HashMap::new();
        for (i, b) in bodies.iter().enumerate() {
            let name = &b.item.name;
            if name == GROUND {
                self.push(
                    Diagnostic::error(
                        format!("{}.name", b.path),
                        "`ground` is reserved for the track frame",
                    )
                    .hint("choose another body name"),
                );
            } else if let Some(&first) = body_names.get(name) {
                let first = self.first_at(&bodies[first].path);
                self.push(
                    Diagnostic::error(format!("{}.name", b.path), format!("duplicate body name `{name}`"))
                        .expected("a name no other body has")
                        .hint(format!("the first body `{name}` is {first}; body names must be unique (templates prefix theirs with the instance name)")),
                );
            } else {
                body_names.insert(name.clone(), i);
            }
        }

        let n = coordinates.len();
        let coord_index: HashMap<&str, usize> = coordinates
            .iter()
            .enumerate()
            .map(|(i, c)| (c.as_str(), i))
            .collect();
        let fn_index: HashMap<&str, usize> = functions
            .iter()
            .enumerate()
            .map(|(i, f)| (f.name.as_str(), i))
            .collect();

        // A body whose joint fails (reported) stays as a stand-in, so the
        // elements are still checked; those on it are skipped (`ElemCx::failed`).
        let mut out_bodies = Vec::new();
        let mut failed = vec![false; bodies.len()];
        for (i, b) in bodies.iter().enumerate() {
            match self.body(b, &params, &coord_index, &fn_index, &functions, n) {
                Some(body) => out_bodies.push(body),
                None => {
                    failed[i] = true;
                    out_bodies.push(stand_in(&b.item.name));
                }
            }
        }
        let any_failed = failed.contains(&true);

        let is_tree =
            self.tree_joints(&bodies, &mut out_bodies, &body_names, &coord_index, &params);
        let mut out_rails = Vec::new();
        for (i, b) in bodies.iter().enumerate() {
            let mass = out_bodies[i].mass;
            if let Some(r) = self.modal_rail(b, i, mass, &params, &coord_index, &rail_counts) {
                out_rails.push(r);
            }
        }
        // Every coordinate must move some body, or M is singular.
        let mut used = vec![false; n];
        for c in out_rails.iter().flat_map(ModalRail::all_coordinates) {
            used[c] = true;
        }
        for b in &out_bodies {
            for c in b.joint.coordinates(n) {
                used[c] = true;
            }
            for d in b.tree.iter().flat_map(|t| &t.dofs) {
                if let TreeDof::Coordinate(c) = d {
                    used[*c] = true;
                }
            }
        }
        for (i, u) in used.iter().enumerate() {
            // A failed joint's coordinates are unknown: no guess.
            if !u && !any_failed {
                let path = declared
                    .iter()
                    .find(|(c, _)| *c == coordinates[i])
                    .map_or("coordinates".to_string(), |(_, p)| p.clone());
                self.push(
                    Diagnostic::error(
                        path,
                        format!("coordinate `{}` moves no body", coordinates[i]),
                    )
                    .hint(
                        "use it in a body's joint, or remove it: the mass matrix would be singular",
                    ),
                );
            }
        }

        let rail_points = rails::RailPoints::default();
        let mut out_elements = Vec::new();
        let mut element_paths = Vec::new();
        let mut element_names: HashMap<String, String> = HashMap::new();
        for e in &elements {
            if e.item.name == "gravity" {
                self.push(
                    Diagnostic::error(
                        format!("{}.name", e.path),
                        "`gravity` is reserved for the weight forces",
                    )
                    .expected("another element name")
                    .hint("element names are output keys; choose another name"),
                );
                continue;
            }
            if let Some(first) = element_names.get(&e.item.name) {
                let first = self.first_at(first);
                self.push(
                    Diagnostic::error(format!("{}.name", e.path), format!("duplicate element name `{}`", e.item.name))
                        .expected("a name no other element has")
                        .hint(format!("the first element `{}` is {first}; element names are output keys and must be unique", e.item.name)),
                );
                continue;
            }
            element_names.insert(e.item.name.clone(), e.path.clone());
            if is_tree != matches!(e.item.kind, spec::ElementKind::JointDamping(_)) {
                let msg = if is_tree {
                    format!(
                        "element kind `{}` on tree bodies is not supported yet",
                        e.item.kind.kind_name()
                    )
                } else {
                    "`joint_damping` acts on tree joints (`kind: tree`), and this model has none"
                        .to_string()
                };
                self.push(
                    Diagnostic::error(format!("{}.kind", e.path), msg)
                        .expected(if is_tree { "`joint_damping`" } else { "a body element" })
                        .hint("tree models (URDF) take joint-space elements only: `joint_damping`; body elements need the small-displacement joints"),
                );
                continue;
            }
            let ctx = ElemCx {
                coords: &coord_index,
                params: &params,
                body_names: &body_names,
                bodies: &out_bodies,
                fn_index: &fn_index,
                functions: &functions,
                failed: &failed,
                disabled: &disabled,
                rails: &out_rails,
                rail_points: &rail_points,
            };
            if let Some(def) = self.element(&e.item.kind, &e.path, &ctx) {
                out_elements.push(Element {
                    name: e.item.name.clone(),
                    def,
                });
                element_paths.push(e.path.clone());
            }
        }
        self.checks(&out_bodies, &bodies);
        let mut body_paths: Vec<String> = bodies.iter().map(|b| b.path.clone()).collect();
        let out_rail_points =
            rails::rail_point_bodies(&rail_points, &out_rails, &mut out_bodies, &mut body_paths);
        self.support_conflicts(&out_elements, &element_paths, &out_bodies);
        if any_failed {
            return None;
        }

        let paths = ModelPaths {
            bodies: body_paths,
            elements: element_paths,
        };
        let model = Model {
            name: doc.name.clone(),
            source_name: source_name.to_string(),
            parameters: params,
            gravity,
            coordinates,
            functions,
            bodies: out_bodies,
            elements: out_elements,
            rails: out_rails,
            rail_points: out_rail_points,
        };
        Some((model, paths))
    }
}

struct ElemCx<'a> {
    coords: &'a HashMap<&'a str, usize>,
    params: &'a BTreeMap<String, f64>,
    body_names: &'a HashMap<String, usize>,
    bodies: &'a [Body],
    fn_index: &'a HashMap<&'a str, usize>,
    functions: &'a [Function],
    /// Bodies whose joint failed (already reported): elements on them are
    /// not checked further, so their stand-ins raise nothing.
    failed: &'a [bool],
    /// Disabled bodies: name -> path of their `enabled:` key.
    disabled: &'a HashMap<String, String>,
    /// The flexible rails, and the rail points the elements create.
    rails: &'a [ModalRail],
    rail_points: &'a rails::RailPoints,
}

/// What stands in for a body whose joint failed: fixed, no values.
fn stand_in(name: &str) -> Body {
    Body {
        name: name.to_string(),
        mass: f64::NAN,
        inertia: [[f64::NAN; 3]; 3],
        cg: [f64::NAN; 3],
        points: BTreeMap::new(),
        joint: Joint {
            kind: JointKind::Fixed,
            u: std::array::from_fn(|_| Expr::constant(0.0)),
        },
        tree: None,
    }
}

/// A number with 4 significant digits, without trailing zeros: 22000, 0.1234, 7.63e4.
fn sig4(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let e = x.abs().log10().floor();
    if (-3.0..6.0).contains(&e) {
        let decimals = (3.0 - e).max(0.0) as usize;
        let s = format!("{x:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        let m = x / 10f64.powf(e);
        let s = format!("{m:.3}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        format!("{s}e{e}")
    }
}

const DOFS: [&str; 6] = ["x", "y", "z", "rx", "ry", "rz"];

/// Coordinates a joint creates (not declared in `coordinates:`).
fn created_coordinates(b: &spec::BodySpec) -> Vec<String> {
    use spec::JointSpec as J;
    match &b.joint {
        J::Prismatic { coordinate, .. } => {
            vec![coordinate.clone().unwrap_or(format!("{}.s", b.name))]
        }
        J::Revolute { coordinate, .. } => {
            vec![coordinate.clone().unwrap_or(format!("{}.angle", b.name))]
        }
        J::Planar => ["x", "z", "ry"]
            .iter()
            .map(|d| format!("{}.{d}", b.name))
            .collect(),
        J::Spatial => DOFS.iter().map(|d| format!("{}.{d}", b.name)).collect(),
        J::Tree {
            motion,
            mimic: None,
            ..
        } => {
            let c = tree_coordinate(b);
            match motion {
                spec::TreeJointType::Fixed => Vec::new(),
                spec::TreeJointType::Planar => ["x", "y", "angle"]
                    .iter()
                    .map(|d| format!("{c}.{d}"))
                    .collect(),
                spec::TreeJointType::Floating => ["x", "y", "z", "rz", "ry", "rx"]
                    .iter()
                    .map(|d| format!("{c}.{d}"))
                    .collect(),
                _ => vec![c],
            }
        }
        J::Fixed | J::Map { .. } | J::Tree { .. } | J::ModalRail(_) => Vec::new(),
    }
}

fn tree_motion(t: spec::TreeJointType) -> TreeMotion {
    use spec::TreeJointType as T;
    match t {
        T::Fixed => TreeMotion::Fixed,
        T::Revolute => TreeMotion::Revolute,
        T::Continuous => TreeMotion::Continuous,
        T::Prismatic => TreeMotion::Prismatic,
        T::Planar => TreeMotion::Planar,
        T::Floating => TreeMotion::Floating,
    }
}

/// Name of a tree joint's coordinate (or prefix of its coordinates).
fn tree_coordinate(b: &spec::BodySpec) -> String {
    match &b.joint {
        spec::JointSpec::Tree {
            coordinate: Some(c),
            ..
        } => c.clone(),
        spec::JointSpec::Tree { name: Some(n), .. } => n.clone(),
        _ => format!("{}.q", b.name),
    }
}

pub(crate) fn is_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '.')
        && !s.ends_with('.')
}

/// Eigenvalues of a symmetric 3x3 matrix, ascending (closed form, Smith 1961).
pub fn symmetric_eigenvalues(a: &[[f64; 3]; 3]) -> [f64; 3] {
    let p1 = a[0][1].powi(2) + a[0][2].powi(2) + a[1][2].powi(2);
    let mut e = if p1 == 0.0 {
        [a[0][0], a[1][1], a[2][2]]
    } else {
        let q = (a[0][0] + a[1][1] + a[2][2]) / 3.0;
        let p2 = (a[0][0] - q).powi(2) + (a[1][1] - q).powi(2) + (a[2][2] - q).powi(2) + 2.0 * p1;
        let p = (p2 / 6.0).sqrt();
        let mut b = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                b[i][j] = (a[i][j] - if i == j { q } else { 0.0 }) / p;
            }
        }
        let det = b[0][0] * (b[1][1] * b[2][2] - b[1][2] * b[2][1])
            - b[0][1] * (b[1][0] * b[2][2] - b[1][2] * b[2][0])
            + b[0][2] * (b[1][0] * b[2][1] - b[1][1] * b[2][0]);
        let r = (det / 2.0).clamp(-1.0, 1.0);
        let phi = r.acos() / 3.0;
        let e1 = q + 2.0 * p * phi.cos();
        let e3 = q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos();
        [e1, 3.0 * q - e1 - e3, e3]
    };
    e.sort_by(f64::total_cmp);
    e
}

/// Whether `text` matches `pattern`, where `*` stands for any text (also none).
pub fn glob_match(pattern: &str, text: &str) -> bool {
    let parts: Vec<&str> = pattern.split('*').collect();
    let (first, rest) = match parts.split_first() {
        Some(x) => x,
        None => return text.is_empty(),
    };
    let Some(mut tail) = text.strip_prefix(first) else {
        return false;
    };
    let Some((last, middle)) = rest.split_last() else {
        return tail.is_empty();
    };
    for m in middle {
        match tail.find(m) {
            Some(k) => tail = &tail[k + m.len()..],
            None => return false,
        }
    }
    tail.len() >= last.len() && tail.ends_with(last)
}

#[cfg(test)]
mod glob_tests {
    use super::glob_match;

    #[test]
    fn star_matches_any_text() {
        assert!(glob_match("wagon*.x", "wagon12.x"));
        assert!(glob_match("wagon*.x", "wagon.x"));
        assert!(!glob_match("wagon*.x", "wagon1.xk"));
        assert!(!glob_match("wagon*.x", "loco1.x"));
        assert!(glob_match("*.phik*", "wagon3.phik2"));
        assert!(glob_match("x", "x") && !glob_match("x", "xx"));
        assert!(glob_match("a*b*a", "abba") && !glob_match("a*ba", "aba1"));
    }
}
