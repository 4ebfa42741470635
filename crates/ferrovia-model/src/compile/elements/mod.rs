//! The elements section: parameters, attachments and references of each kind.

mod kinds;
mod profiles;

use super::*;

/// Compiles one element kind's spec into its def, collecting diagnostics in
/// `cx`; None when a name it needs does not resolve.
pub(super) trait CompileElement {
    type Def;
    fn compile(&self, cx: &mut Cx, path: &str, c: &ElemCx) -> Option<Self::Def>;
}

macro_rules! compile_dispatch {
    ($($V:ident $name:literal $Spec:ty, $Def:ty;)*) => {
        impl Cx<'_> {
            pub(super) fn element(
                &mut self,
                k: &spec::ElementKind,
                path: &str,
                c: &ElemCx,
            ) -> Option<ElementDef> {
                Some(match k {
                    $(spec::ElementKind::$V(s) => ElementDef::$V(s.compile(self, path, c)?),)*
                })
            }
        }
    };
}
crate::for_each_element_kind!(compile_dispatch);

impl Cx<'_> {
    pub(super) fn nonneg(&mut self, v: &Value, path: &str, p: &BTreeMap<String, f64>) -> f64 {
        let x = self.num(v, path, p);
        if x < 0.0 {
            self.push(Diagnostic::error(path, format!("must not be negative, found {x}")).expected("a value >= 0").hint("stiffness, damping and friction coefficients are magnitudes; the element's law fixes the sign"));
        }
        x
    }

    pub(super) fn positive(&mut self, v: &Value, path: &str, p: &BTreeMap<String, f64>) -> f64 {
        let x = self.num(v, path, p);
        if x <= 0.0 {
            self.push(
                Diagnostic::error(path, format!("must be positive, found {x}"))
                    .expected("a value > 0"),
            );
        }
        x
    }

    pub(super) fn nonneg3(
        &mut self,
        v: &[Value; 3],
        path: &str,
        p: &BTreeMap<String, f64>,
    ) -> [f64; 3] {
        [
            self.nonneg(&v[0], &format!("{path}[0]"), p),
            self.nonneg(&v[1], &format!("{path}[1]"), p),
            self.nonneg(&v[2], &format!("{path}[2]"), p),
        ]
    }

    pub(super) fn regularisation(
        &mut self,
        r: &Option<spec::RegularisationSpec>,
        path: &str,
        p: &BTreeMap<String, f64>,
    ) -> Regularisation {
        match r {
            None => Regularisation::default(),
            Some(spec::RegularisationSpec::Exact) => Regularisation::Exact,
            Some(spec::RegularisationSpec::Tanh { v_eps }) => Regularisation::Tanh {
                v_eps: self.positive(v_eps, &format!("{path}.v_eps"), p),
            },
            Some(spec::RegularisationSpec::Linear { v_eps }) => Regularisation::Linear {
                v_eps: self.positive(v_eps, &format!("{path}.v_eps"), p),
            },
        }
    }

    pub(super) fn body_ref(&mut self, name: &str, path: &str, c: &ElemCx) -> Option<usize> {
        match c.body_names.get(name) {
            // Its joint failed (reported): nothing more to say about it here.
            Some(&i) if c.failed.get(i) == Some(&true) => None,
            Some(&i) => Some(i),
            None if self.disabled_body(name, path, c) => None,
            None => {
                let link = self
                    .links
                    .iter()
                    .find(|(p, _, _)| path.starts_with(p.as_str()));
                let hint = if let Some((_, template, names)) = link {
                    let local = name.strip_prefix("next.").unwrap_or(name);
                    let suggestion = match closest(local, names.iter().map(String::as_str)) {
                        Some(s) if name.starts_with("next.") => {
                            format!("did you mean `next.{s}`? ")
                        }
                        Some(s) => format!("did you mean `{s}`? "),
                        None => String::new(),
                    };
                    format!(
                        "{suggestion}in a link, `NAME` is a body of this instance and `next.NAME` one of the next; bodies of template `{template}`: {}",
                        names.join(", ")
                    )
                } else {
                    match closest(name, c.body_names.keys().map(String::as_str)) {
                        Some(s) => format!("did you mean `{s}`?"),
                        None => format!(
                            "bodies of the model: {} (and `ground`, the track frame)",
                            sorted_names(c.body_names.keys())
                        ),
                    }
                };
                self.push(
                    Diagnostic::error(path, format!("unknown body `{name}`"))
                        .expected("the name of a body")
                        .hint(hint),
                );
                None
            }
        }
    }

    /// A body free in all six coordinates (`joint: { kind: spatial }`), as
    /// the wheelset elements need: they read its roll, yaw and lateral motion.
    pub(super) fn spatial_body(&mut self, name: &str, path: &str, c: &ElemCx) -> Option<usize> {
        let i = self.body_ref(name, path, c)?;
        let kind = c.bodies[i].joint.kind;
        if kind != JointKind::Spatial {
            self.push(
                Diagnostic::error(path, format!("body `{name}` has a `{}` joint", kind.name()))
                    .expected("a body with six coordinates (a `spatial` joint)")
                    .hint(format!("give `{name}` `joint: {{ kind: spatial }}`; this element reads its roll, yaw and lateral motion")),
            );
        }
        Some(i)
    }

    /// A wheel's rail: its speed and offset evaluated, its functions (of s)
    /// resolved. None when a function name does not resolve.
    pub(super) fn rail(&mut self, r: &spec::RailSpec, path: &str, c: &ElemCx) -> Option<RailDef> {
        let p = c.params;
        let func = |cx: &mut Self, name: &Option<spec::FunctionName>, key: &str| match name {
            None => Some(None),
            Some(n) => cx.function_ref(n, &format!("{path}.{key}"), 1, c).map(Some),
        };
        let vertical = func(self, &r.vertical, "vertical");
        let alignment = func(self, &r.alignment, "alignment");
        let cross_level = func(self, &r.cross_level, "cross_level");
        let def = RailDef {
            speed: self.positive(&r.speed, &format!("{path}.speed"), p),
            offset: self.num(&r.offset, &format!("{path}.offset"), p),
            vertical: vertical?,
            alignment: alignment?,
            cross_level: cross_level?,
            half_gauge: self.nonneg(&r.half_gauge, &format!("{path}.half_gauge"), p),
        };
        Some(def)
    }

    pub(super) fn attach(&mut self, a: &Attachment, path: &str, c: &ElemCx) -> Option<Point> {
        let (name, at, bpath) = match a {
            Attachment::Body(n) => (n.as_str(), None, path.to_string()),
            Attachment::Point(pr) => (pr.body.as_str(), pr.at.as_ref(), format!("{path}.body")),
        };
        let body = if name == GROUND {
            None
        } else {
            if !c.body_names.contains_key(name) && closest(name, [GROUND]).is_some() {
                self.push(
                    Diagnostic::error(bpath, format!("unknown body `{name}`"))
                        .expected("the name of a body, or `ground`")
                        .hint(format!("did you mean `{GROUND}`, the track frame?")),
                );
                return None;
            }
            Some(self.body_ref(name, &bpath, c)?)
        };
        let offset = match at {
            None => [0.0; 3],
            Some(PointAt::Offset(v)) => self.vec3(v, &format!("{path}.at"), c.params),
            Some(PointAt::Named(pn)) => {
                let Some(b) = body else {
                    self.push(
                        Diagnostic::error(
                            format!("{path}.at"),
                            format!("`ground` has no named point `{pn}`"),
                        )
                        .hint("give the ground point as an offset [x, y, z]"),
                    );
                    return None;
                };
                match c.bodies.get(b).and_then(|bd| bd.points.get(pn)) {
                    Some(v) => *v,
                    None => {
                        let known: Vec<&str> = c
                            .bodies
                            .get(b)
                            .map(|bd| bd.points.keys().map(String::as_str).collect())
                            .unwrap_or_default();
                        let hint = match closest(pn, known.iter().copied()) {
                            Some(s) => format!("did you mean `{s}`?"),
                            None if known.is_empty() => format!(
                                "body `{name}` has no named points; give an offset [x, y, z]"
                            ),
                            None => format!("points of `{name}`: {}", known.join(", ")),
                        };
                        self.push(
                            Diagnostic::error(
                                format!("{path}.at"),
                                format!("body `{name}` has no point `{pn}`"),
                            )
                            .expected(format!("a point listed under `points:` of `{name}`"))
                            .hint(hint),
                        );
                        return None;
                    }
                }
            }
        };
        if let Some(rail) = body.and_then(|b| c.rails.iter().position(|r| r.body == b)) {
            // [X, dy, dz]: the abscissa along the rail and the offset from its torsion centre.
            return self.rail_point(
                rail,
                offset[0],
                0.0,
                [offset[1], offset[2]],
                &format!("{path}.at"),
                c,
            );
        }
        Some(Point { body, offset })
    }

    pub(super) fn function_ref(
        &mut self,
        name: &str,
        path: &str,
        arity: usize,
        c: &ElemCx,
    ) -> Option<usize> {
        match c.fn_index.get(name) {
            Some(&i) => {
                let kind = &c.functions[i].kind;
                let ok = kind.arity() == arity
                    || (arity == 2
                        && matches!(
                            kind,
                            FunctionKind::Coulomb { .. }
                                | FunctionKind::Stribeck { .. }
                                | FunctionKind::Table1d { .. }
                        ));
                if !ok {
                    self.push(Diagnostic::error(path, format!("function `{name}` ({}) takes {} argument(s), this element needs {arity}", kind.kind_name(), kind.arity())).hint(if arity == 2 { "use a two-variable law (law, table2d) or a one-variable friction law of the sliding speed" } else { "use coulomb, stribeck or table1d" }));
                    return None;
                }
                Some(i)
            }
            None => {
                let hint = match closest(name, c.fn_index.keys().copied()) {
                    Some(s) => format!("did you mean `{s}`?"),
                    None if c.fn_index.is_empty() => {
                        "declare it under `functions:`, e.g. `mu: { kind: coulomb, mu: 0.3 }`"
                            .to_string()
                    }
                    None => format!(
                        "declare it under `functions:`; functions of the model: {}",
                        sorted_names(c.functions.iter().map(|f| &f.name))
                    ),
                };
                self.push(
                    Diagnostic::error(path, format!("unknown function `{name}`"))
                        .expected("the name of a function")
                        .hint(hint),
                );
                None
            }
        }
    }
}

pub(super) fn sorted_names<'a>(it: impl Iterator<Item = &'a String>) -> String {
    let mut v: Vec<&str> = it.map(String::as_str).collect();
    v.sort_unstable();
    v.join(", ")
}
