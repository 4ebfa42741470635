//! Templates and instances: expansion and renaming of local names.

use super::*;

impl Cx<'_> {
    #[allow(clippy::type_complexity)]
    pub(super) fn expand(
        &mut self,
        doc: &Document,
        params: &BTreeMap<String, f64>,
    ) -> (
        Vec<Flat<spec::BodySpec>>,
        Vec<Flat<spec::ElementSpec>>,
        Vec<(String, String)>,
    ) {
        let mut bodies: Vec<Flat<spec::BodySpec>> = doc
            .bodies
            .iter()
            .enumerate()
            .map(|(i, b)| Flat {
                item: b.clone(),
                path: format!("bodies[{i}]"),
                offset: [0.0; 3],
            })
            .collect();
        let mut elements: Vec<Flat<spec::ElementSpec>> = doc
            .elements
            .iter()
            .enumerate()
            .map(|(i, e)| Flat {
                item: e.clone(),
                path: format!("elements[{i}]"),
                offset: [0.0; 3],
            })
            .collect();
        let mut coords: Vec<(String, String)> = doc
            .coordinates
            .iter()
            .enumerate()
            .map(|(i, c)| (c.clone(), format!("coordinates[{i}]")))
            .collect();
        let mut total = 0usize;
        for (k, inst) in doc.instances.iter().enumerate() {
            let ipath = format!("instances[{k}]");
            let Some(t) = doc.templates.get(&inst.template) else {
                let hint = match closest(&inst.template, doc.templates.keys().map(String::as_str)) {
                    Some(s) => format!("did you mean `{s}`?"),
                    None if doc.templates.is_empty() => {
                        "this model defines no templates: add it under `templates:`".to_string()
                    }
                    None => format!(
                        "templates of the model: {}",
                        doc.templates.keys().cloned().collect::<Vec<_>>().join(", ")
                    ),
                };
                self.push(
                    Diagnostic::error(
                        format!("{ipath}.template"),
                        format!("unknown template `{}`", inst.template),
                    )
                    .expected("the name of a template under `templates:`")
                    .hint(hint),
                );
                continue;
            };
            let count = self.num(&inst.count, &format!("{ipath}.count"), params);
            if count.is_nan() {
                continue; // reported where it came from (a poisoned parameter)
            }
            if !(count.is_finite() && count >= 0.0 && count.fract() == 0.0) {
                self.push(
                    Diagnostic::error(
                        format!("{ipath}.count"),
                        format!("count must be a whole number >= 0, found {count}"),
                    )
                    .expected("0, 1, 2, ...")
                    .hint(
                        "the number of instances: a whole number or a parameter such as `n_wagons`",
                    ),
                );
                continue;
            }
            let count = count as usize;
            total += count;
            if total > limits::MAX_INSTANCES {
                self.push(Diagnostic::error(format!("{ipath}.count"), format!("more than {} template instances in the model: instance limit (MAX_INSTANCES) exceeded", limits::MAX_INSTANCES)).hint("ferrovia refuses larger models to bound memory and time"));
                break;
            }
            let tpath = format!("templates.{}", inst.template);
            // Local names: coordinates (renamed inside expressions) and bodies
            // (renamed where elements refer to them).
            let mut local_coordinates: HashSet<String> = t.coordinates.iter().cloned().collect();
            for b in &t.bodies {
                local_coordinates.extend(created_coordinates(b));
            }
            let local_bodies: HashSet<String> = t.bodies.iter().map(|b| b.name.clone()).collect();
            let prefix_of = |i: usize| {
                if inst.name.contains("{i}") {
                    inst.name.replace("{i}", &i.to_string())
                } else if count > 1 {
                    format!("{}{i}", inst.name)
                } else {
                    inst.name.clone()
                }
            };
            if !inst.links.is_empty() {
                let mut names: Vec<String> = t.bodies.iter().map(|b| b.name.clone()).collect();
                names.sort();
                self.links
                    .push((format!("{ipath}.links["), inst.template.clone(), names));
            }
            for i in 1..=count {
                let prefix = prefix_of(i);
                let next = prefix_of(i + 1);
                let mut env = params.clone();
                env.insert("i".into(), i as f64);
                let offset = self.vec3(&inst.offset, &format!("{ipath}.offset"), &env);
                let rn = Renamer {
                    prefix: &prefix,
                    coordinates: &local_coordinates,
                    bodies: &local_bodies,
                    i,
                    next: (i < count).then_some(next.as_str()),
                };
                for (j, c) in t.coordinates.iter().enumerate() {
                    coords.push((format!("{prefix}.{c}"), format!("{tpath}.coordinates[{j}]")));
                }
                for (j, b) in t.bodies.iter().enumerate() {
                    bodies.push(Flat {
                        item: rn.body(b),
                        path: format!("{tpath}.bodies[{j}]"),
                        offset,
                    });
                }
                for (j, e) in t.elements.iter().enumerate() {
                    elements.push(Flat {
                        item: rn.element(e),
                        path: format!("{tpath}.elements[{j}]"),
                        offset,
                    });
                }
                if i < count {
                    for (j, e) in inst.links.iter().enumerate() {
                        elements.push(Flat {
                            item: rn.link(e),
                            path: format!("{ipath}.links[{j}]"),
                            offset,
                        });
                    }
                }
            }
        }
        (bodies, elements, coords)
    }
}

/// Renames local names of a template instance.
pub(crate) struct Renamer<'a> {
    prefix: &'a str,
    /// Local coordinates: renamed in expressions and joints.
    coordinates: &'a HashSet<String>,
    /// Local bodies: renamed in element attachments.
    bodies: &'a HashSet<String>,
    i: usize,
    /// Prefix of instance i + 1 for the `next.` names of a link.
    next: Option<&'a str>,
}

impl Renamer<'_> {
    pub(super) fn name(&self, n: &str) -> String {
        format!("{}.{n}", self.prefix)
    }

    /// `next.NAME` of a link: NAME in instance i + 1, if NAME is local.
    pub(super) fn next_name(&self, n: &str, local: &HashSet<String>) -> Option<String> {
        let rest = n.strip_prefix("next.")?;
        let next = self.next?;
        local.contains(rest).then(|| format!("{next}.{rest}"))
    }

    pub(super) fn body_name(&self, n: &str) -> String {
        if let Some(r) = self.next_name(n, self.bodies) {
            r
        } else if self.bodies.contains(n) {
            self.name(n)
        } else {
            n.to_string()
        }
    }

    pub(super) fn coordinate_name(&self, n: &str) -> String {
        if let Some(r) = self.next_name(n, self.coordinates) {
            r
        } else if self.coordinates.contains(n) {
            self.name(n)
        } else {
            n.to_string()
        }
    }

    pub(super) fn value(&self, v: &Value) -> Value {
        match v {
            Value::Number(_) => v.clone(),
            Value::Expr(s) => Value::Expr(self.expr(s)),
        }
    }

    pub(super) fn expr(&self, s: &str) -> String {
        let Ok(ast) = ferrovia_expr::parse(s) else {
            return s.to_string();
        };
        let mut out = String::new();
        let mut last = 0;
        for (name, span) in ast.variables() {
            let replacement = if name == "i" {
                Some(format!("{}", self.i))
            } else if let Some(r) = self.next_name(&name, self.coordinates) {
                Some(r)
            } else if self.coordinates.contains(&name) {
                Some(self.name(&name))
            } else {
                None
            };
            if let Some(r) = replacement {
                if span.start < last || span.end > s.len() {
                    continue;
                }
                out.push_str(&s[last..span.start]);
                out.push_str(&r);
                last = span.end;
            }
        }
        out.push_str(&s[last..]);
        out
    }

    pub(super) fn vec3(&self, v: &spec::Vec3) -> spec::Vec3 {
        [self.value(&v[0]), self.value(&v[1]), self.value(&v[2])]
    }

    pub(super) fn body(&self, b: &spec::BodySpec) -> spec::BodySpec {
        use spec::JointSpec as J;
        let mut out = b.clone();
        out.name = self.name(&b.name);
        out.enabled = b.enabled.as_ref().map(|v| self.value(v));
        out.mass = self.value(&b.mass);
        out.cg = self.vec3(&b.cg);
        let i = &b.inertia;
        out.inertia = spec::InertiaSpec {
            ixx: self.value(&i.ixx),
            iyy: self.value(&i.iyy),
            izz: self.value(&i.izz),
            ixy: self.value(&i.ixy),
            ixz: self.value(&i.ixz),
            iyz: self.value(&i.iyz),
        };
        for p in out.points.values_mut() {
            *p = self.vec3(p);
        }
        let opt = |o: &Option<Value>| o.as_ref().map(|v| self.value(v));
        out.joint = match &b.joint {
            J::Prismatic { axis, coordinate } => J::Prismatic {
                axis: self.vec3(axis),
                coordinate: coordinate.as_ref().map(|c| self.coordinate_name(c)),
            },
            J::Revolute { axis, coordinate } => J::Revolute {
                axis: self.vec3(axis),
                coordinate: coordinate.as_ref().map(|c| self.coordinate_name(c)),
            },
            J::Map {
                x,
                y,
                z,
                rx,
                ry,
                rz,
            } => J::Map {
                x: opt(x),
                y: opt(y),
                z: opt(z),
                rx: opt(rx),
                ry: opt(ry),
                rz: opt(rz),
            },
            J::Tree {
                parent,
                name,
                motion,
                origin,
                axis,
                coordinate,
                limits,
                mimic,
            } => J::Tree {
                parent: parent.as_ref().map(|p| self.body_name(p)),
                name: name.as_ref().map(|n| self.name(n)),
                motion: *motion,
                origin: spec::OriginSpec {
                    xyz: self.vec3(&origin.xyz),
                    rpy: self.vec3(&origin.rpy),
                },
                axis: axis.as_ref().map(|a| self.vec3(a)),
                coordinate: coordinate.as_ref().map(|c| self.coordinate_name(c)),
                limits: limits.as_ref().map(|l| spec::LimitsSpec {
                    lower: opt(&l.lower),
                    upper: opt(&l.upper),
                    effort: opt(&l.effort),
                    velocity: opt(&l.velocity),
                }),
                mimic: mimic.as_ref().map(|m| spec::MimicSpec {
                    coordinate: self.coordinate_name(&m.coordinate),
                    multiplier: self.value(&m.multiplier),
                    offset: self.value(&m.offset),
                }),
            },
            other => other.clone(),
        };
        out
    }

    pub(super) fn attach(&self, a: &Attachment) -> Attachment {
        match a {
            Attachment::Body(n) => Attachment::Body(self.body_name(n)),
            Attachment::Point(p) => Attachment::Point(spec::PointRef {
                body: self.body_name(&p.body),
                at: match &p.at {
                    Some(PointAt::Offset(v)) => Some(PointAt::Offset(self.vec3(v))),
                    other => other.clone(),
                },
            }),
        }
    }

    /// A link element between instance i and i + 1: named `NAME{i}`.
    pub(super) fn link(&self, e: &spec::ElementSpec) -> spec::ElementSpec {
        let mut out = self.element(e);
        out.name = if e.name.contains("{i}") {
            e.name.replace("{i}", &self.i.to_string())
        } else {
            format!("{}{}", e.name, self.i)
        };
        out
    }

    pub(super) fn element(&self, e: &spec::ElementSpec) -> spec::ElementSpec {
        spec::ElementSpec {
            name: self.name(&e.name),
            enabled: e.enabled.as_ref().map(|v| self.value(v)),
            kind: e.kind.rename(self),
        }
    }
}

/// A spec value inside a template instance with its local names renamed.
/// The element spec structs implement it field by field (`element_spec!`),
/// so each field's type says what it names.
pub(crate) trait Rename {
    fn rename(&self, r: &Renamer) -> Self;
}

impl Rename for Value {
    fn rename(&self, r: &Renamer) -> Self {
        r.value(self)
    }
}

impl<T: Rename> Rename for [T; 3] {
    fn rename(&self, r: &Renamer) -> Self {
        [self[0].rename(r), self[1].rename(r), self[2].rename(r)]
    }
}

impl<T: Rename> Rename for [T; 2] {
    fn rename(&self, r: &Renamer) -> Self {
        [self[0].rename(r), self[1].rename(r)]
    }
}

impl<T: Rename> Rename for Vec<T> {
    fn rename(&self, r: &Renamer) -> Self {
        self.iter().map(|x| x.rename(r)).collect()
    }
}

impl<T: Rename> Rename for Option<T> {
    fn rename(&self, r: &Renamer) -> Self {
        self.as_ref().map(|x| x.rename(r))
    }
}

impl Rename for Attachment {
    fn rename(&self, r: &Renamer) -> Self {
        r.attach(self)
    }
}

impl Rename for spec::BodyName {
    fn rename(&self, r: &Renamer) -> Self {
        spec::BodyName(r.body_name(self))
    }
}

impl Rename for spec::CoordinateName {
    fn rename(&self, r: &Renamer) -> Self {
        spec::CoordinateName(r.coordinate_name(self))
    }
}

/// Kept as written: functions are global, axes and sides are not names, and a
/// regularisation is parameters only.
macro_rules! rename_as_is {
    ($($t:ty),*) => {$(
        impl Rename for $t {
            fn rename(&self, _: &Renamer) -> Self {
                self.clone()
            }
        }
    )*};
}
rename_as_is!(
    spec::FunctionName,
    spec::Axis,
    spec::Side,
    spec::RailSide,
    spec::RegularisationSpec
);
