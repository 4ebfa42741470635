//! `enabled:` on bodies and elements: optional parts of a model switched by a
//! parameter (`enabled: brakes`, `--set brakes=0`).
//!
//! A disabled body leaves the model with its joint, and so do the declared
//! coordinates that only its joint uses (a coordinate that an enabled body
//! also uses stays): the coordinates of the rest keep their order. A disabled
//! element simply leaves. An enabled element on a disabled body is an error
//! at the element, with the body's `enabled:` as the hint (see
//! [`Cx::disabled_body`]).

use super::*;

/// The items of a model after template expansion, before compilation.
pub(super) struct Expanded {
    pub bodies: Vec<Flat<spec::BodySpec>>,
    pub elements: Vec<Flat<spec::ElementSpec>>,
    /// Declared coordinates: (name, document path).
    pub declared: Vec<(String, String)>,
    /// Disabled bodies: name -> path of their `enabled:` key.
    pub disabled: HashMap<String, String>,
}

impl Cx<'_> {
    /// Whether an item with `enabled` at `path` stays: nonzero keeps it, 0
    /// drops it; an expression that does not evaluate (reported) keeps it.
    fn is_enabled(
        &mut self,
        enabled: Option<&Value>,
        path: &str,
        params: &BTreeMap<String, f64>,
    ) -> bool {
        match enabled {
            None => true,
            Some(v) => self.num(v, path, params) != 0.0,
        }
    }

    /// Drops the disabled bodies and elements and the declared coordinates
    /// only disabled bodies use.
    pub(super) fn drop_disabled(
        &mut self,
        bodies: Vec<Flat<spec::BodySpec>>,
        elements: Vec<Flat<spec::ElementSpec>>,
        declared: Vec<(String, String)>,
        params: &BTreeMap<String, f64>,
    ) -> Expanded {
        let mut kept = Vec::with_capacity(bodies.len());
        let mut disabled = HashMap::new();
        let mut used_by_kept: HashSet<String> = HashSet::new();
        let mut used_by_dropped: HashSet<String> = HashSet::new();
        for b in bodies {
            let path = format!("{}.enabled", b.path);
            if self.is_enabled(b.item.enabled.as_ref(), &path, params) {
                used_by_kept.extend(joint_names(&b.item));
                kept.push(b);
            } else {
                used_by_dropped.extend(joint_names(&b.item));
                self.dropped.extend(created_coordinates(&b.item));
                disabled.insert(b.item.name.clone(), path);
            }
        }
        let mut kept_elements = Vec::with_capacity(elements.len());
        for e in elements {
            let path = format!("{}.enabled", e.path);
            if self.is_enabled(e.item.enabled.as_ref(), &path, params) {
                kept_elements.push(e);
            }
        }
        let (declared, dropped): (Vec<_>, Vec<_>) = declared
            .into_iter()
            .partition(|(c, _)| !used_by_dropped.contains(c) || used_by_kept.contains(c));
        self.dropped.extend(dropped.into_iter().map(|(c, _)| c));
        Expanded {
            bodies: kept,
            elements: kept_elements,
            declared,
            disabled,
        }
    }

    /// The error for an enabled element that names a disabled body, or false
    /// when `name` is not a disabled body.
    pub(super) fn disabled_body(&mut self, name: &str, path: &str, c: &ElemCx) -> bool {
        let Some(at) = c.disabled.get(name) else {
            return false;
        };
        let at = self.first_at(at);
        self.push(
            Diagnostic::error(path, format!("body `{name}` is disabled"))
                .expected("an enabled body")
                .hint(format!(
                    "`{name}` is dropped by its {at}; give this element the same `enabled:` so both leave together, or enable the body"
                )),
        );
        true
    }
}

/// Every name a body's joint uses as a coordinate: the ones it creates and
/// the variables of its map expressions (parameters and `t` included; only
/// declared coordinates are looked up in the result).
fn joint_names(b: &spec::BodySpec) -> Vec<String> {
    let mut out = created_coordinates(b);
    if let spec::JointSpec::Map {
        x,
        y,
        z,
        rx,
        ry,
        rz,
    } = &b.joint
    {
        for v in [x, y, z, rx, ry, rz].into_iter().flatten() {
            if let Value::Expr(s) = v
                && let Ok(ast) = ferrovia_expr::parse(s)
            {
                out.extend(ast.variables().into_iter().map(|(n, _)| n));
            }
        }
    }
    out
}
