//! The checks of a compiled model that need the layers above the model
//! crate, located in the document like the compiler's own: each element's
//! law ([`ferrovia_elements::elements::BuildElement`]), the functions the
//! builder makes, and ground connectivity ([`ferrovia_graph::Topology`]).
//! [`validate`] adds [`System::new`] as a last safety net, its refusal
//! located by the body, element or function it names.

use ferrovia_elements::elements::BuildElement;
use ferrovia_elements::laws::ParamError;
use ferrovia_eom::{EomError, System};
use ferrovia_model::{Diagnostic, Loaded, Model, ModelPaths, Report};

/// Document paths of a model that has none (a URDF's translation): every
/// diagnostic then names the file but no line.
fn no_paths(model: &Model) -> ModelPaths {
    ModelPaths {
        bodies: vec![String::new(); model.bodies.len()],
        elements: vec![String::new(); model.elements.len()],
    }
}

macro_rules! build_each {
    ($($V:ident $name:literal $Spec:ty, $Def:ty;)*) => {
        /// The law of one compiled element, as the builder makes it.
        fn build_law(
            def: &ferrovia_model::ElementDef,
            name: &str,
            model: &Model,
        ) -> Result<(), ParamError> {
            match def {
                $(ferrovia_model::ElementDef::$V(d) => d.build(name.to_string(), model).map(|_| ()),)*
            }
        }
    };
}
ferrovia_model::for_each_element_kind!(build_each);

/// What a law expected instead of the value it refused.
fn expected(e: &ParamError) -> String {
    match *e {
        ParamError::NotFinite { .. } => "a finite number".into(),
        ParamError::NotPositive { .. } => "a value > 0".into(),
        ParamError::Negative { .. } => "a value >= 0".into(),
        ParamError::Order { lower, upper, .. } => format!("`{lower}` <= `{upper}`"),
        ParamError::OutOfRange { name, min, max, .. } => {
            format!("`{name}` in [{min}, {max}]")
        }
    }
}

/// The law's own symbol, when the element has a key of that name.
fn symbol(e: &ParamError) -> &'static str {
    match *e {
        ParamError::NotFinite { name, .. }
        | ParamError::NotPositive { name, .. }
        | ParamError::Negative { name, .. }
        | ParamError::OutOfRange { name, .. } => name,
        ParamError::Order { lower, .. } => lower,
    }
}

/// Every problem of a compiled model the model crate cannot see: element
/// laws that refuse their parameters (one diagnostic per element), a
/// function the builder refuses, and bodies not connected to ground. Paths
/// (from [`ferrovia_model::compile_with_paths`]) locate them in `loaded`.
pub fn check_model(loaded: Option<&Loaded>, model: &Model, paths: &ModelPaths) -> Vec<Diagnostic> {
    let locate = |d: Diagnostic| {
        let loc = loaded.and_then(|l| l.map.locate(&d.path));
        d.at(loc)
    };
    let mut out = Vec::new();
    if let Err(e) = ferrovia_elements::Functions::from_model(model) {
        out.push(locate(
            Diagnostic::error(format!("functions.{}", e.name), e.to_string())
                .expected("a function the builder can evaluate")
                .hint("check the function's values against the error"),
        ));
    }
    // The tree path applies only `joint_damping`, which has no law to build.
    for (i, el) in model.elements.iter().enumerate() {
        let Err(e) = build_law(&el.def, &el.name, model) else {
            continue;
        };
        let base = paths.elements.get(i).cloned().unwrap_or_default();
        let key = format!("{base}.{}", symbol(&e));
        let path = match loaded {
            Some(l) if l.map.contains(&key) => key,
            _ => base,
        };
        out.push(locate(
            Diagnostic::error(path, format!("element `{}`: {e}", el.name))
                .expected(expected(&e))
                .hint(format!(
                    "the `{}` law is built from this element's values (and its bodies' geometry): one of them is outside what the law takes",
                    el.def.kind_name()
                )),
        ));
    }
    // One diagnostic per free body, at the body (`Topology::connected_to_ground`).
    for b in ferrovia_graph::Topology::new(model).disconnected() {
        let name = &model.bodies[b].name;
        let path = paths.bodies.get(b).cloned().unwrap_or_default();
        out.push(locate(
            Diagnostic::error(path, format!("body `{name}` is not connected to ground: no force element or joint ties it to the ground or to a body that is"))
                .expected("a body held by a force element, or by a joint without degrees of freedom")
                .hint("it would move under gravity alone: attach it with a force element (spring_damper, rigid_contact, ...) to the ground or to a connected body"),
        ));
    }
    out
}

/// A compiled model with what locates it.
struct Located {
    model: Model,
    report: Report,
    loaded: Option<Loaded>,
    paths: ModelPaths,
}

fn load_located(path: &std::path::Path, overrides: &[(String, f64)]) -> Result<Located, Report> {
    let mut l = if ferrovia_urdf::is_urdf(path) {
        let (model, report) = ferrovia_urdf::load_model(path, overrides)?;
        let paths = no_paths(&model);
        Located {
            model,
            report,
            loaded: None,
            paths,
        }
    } else {
        let loaded = ferrovia_model::load_file(path)?;
        let (model, report, paths) = ferrovia_model::compile_with_paths(&loaded, overrides)?;
        Located {
            model,
            report,
            loaded: Some(loaded),
            paths,
        }
    };
    let more = check_model(l.loaded.as_ref(), &l.model, &l.paths);
    l.report.diagnostics.extend(more);
    match l.report.has_errors() {
        true => Err(l.report),
        false => Ok(l),
    }
}

/// Loads and compiles a model file (YAML, or URDF by its `.urdf` extension)
/// with the compiler's checks and [`check_model`]'s: every check of
/// `ferrovia validate` but the builder's own safety net ([`validate`]).
pub fn load_model(
    path: &std::path::Path,
    overrides: &[(String, f64)],
) -> Result<(Model, Report), Report> {
    load_located(path, overrides).map(|l| (l.model, l.report))
}

/// [`load_model`], then [`System::new`]: a model that passes is one the
/// builder takes. A refusal of the builder that the checks before missed
/// (a bug) is reported located at the body, element or function it names.
pub fn validate(
    path: &std::path::Path,
    overrides: &[(String, f64)],
) -> Result<(Model, Report), Report> {
    let mut l = load_located(path, overrides)?;
    let system = match System::new(&l.model) {
        Ok(s) => s,
        Err(e) => {
            let d = builder_refusal(&e, &l.model, &l.paths);
            let loc = l.loaded.as_ref().and_then(|s| s.map.locate(&d.path));
            l.report.diagnostics.push(d.at(loc));
            return Err(l.report);
        }
    };
    if let Some(loaded) = &l.loaded {
        let more = check_scenarios(loaded, overrides, &l.report, &system);
        l.report.diagnostics.extend(more);
    }
    match l.report.has_errors() {
        true => Err(l.report),
        false => Ok((l.model, l.report)),
    }
}

/// Every scenario of the document as `ferrovia simulate` takes it: compiled
/// ([`ferrovia_model::compile_scenario`]: its values, coordinates and
/// functions), its run within the budgets ([`ferrovia_run::check_budget`]),
/// and a warning for each `record:` or statistics pattern that matches no
/// channel of `system`, with the nearest channel. Diagnostics already in
/// `base` (the model's own) are not repeated.
pub fn check_scenarios(
    loaded: &Loaded,
    overrides: &[(String, f64)],
    base: &Report,
    system: &System,
) -> Vec<Diagnostic> {
    let mut out: Vec<Diagnostic> = Vec::new();
    let add = |out: &mut Vec<Diagnostic>, d: Diagnostic| {
        if !base.diagnostics.contains(&d) && !out.contains(&d) {
            out.push(d);
        }
    };
    let channels = ferrovia_run::record::Channels::selected_with(system, &[], &[], true).names;
    for name in loaded.document.scenarios.keys() {
        let p = format!("scenarios.{name}");
        let at = |d: Diagnostic| {
            let loc = loaded.map.locate(&d.path);
            d.at(loc)
        };
        let sc = match ferrovia_model::compile_scenario(loaded, overrides, Some(name)) {
            Ok((_, sc, report)) => {
                report
                    .diagnostics
                    .into_iter()
                    .for_each(|d| add(&mut out, d));
                sc
            }
            Err(report) => {
                report
                    .diagnostics
                    .into_iter()
                    .for_each(|d| add(&mut out, d));
                continue;
            }
        };
        if let Err(e) = ferrovia_run::check_budget(sc.integrator, sc.dt, sc.t_end, sc.output_every)
        {
            let message = e.to_string();
            let key = if message.contains("output rows") {
                "output_every"
            } else if message.contains("steps") {
                "integrator.dt"
            } else {
                "t_end"
            };
            add(
                &mut out,
                at(Diagnostic::error(format!("{p}.{key}"), message)
                    .expected("a run within the output and step budgets")
                    .hint("`ferrovia simulate` refuses this run before it starts")),
            );
        }
        let mut patterns: Vec<(String, &String)> = Vec::new();
        for (k, r) in sc.record.iter().enumerate() {
            patterns.push((format!("{p}.record[{k}]"), r));
        }
        if let Some(st) = &sc.statistics {
            for (k, c) in st.channels.iter().enumerate() {
                patterns.push((format!("{p}.statistics.channels[{k}]"), c));
            }
            for (k, c) in st.spectra.iter().enumerate() {
                patterns.push((format!("{p}.statistics.spectra.channels[{k}]"), c));
            }
        }
        for (path, pattern) in patterns {
            if channels
                .iter()
                .any(|c| ferrovia_model::glob_match(pattern, c))
            {
                continue;
            }
            // The nearest channel to the pattern with its stars dropped.
            let bare = pattern.replace('*', "");
            let hint = match ferrovia_model::diagnostic::closest(
                &bare,
                channels.iter().map(String::as_str),
            ) {
                Some(c) => format!(
                    "did you mean `{c}`? `ferrovia simulate` records nothing for this pattern"
                ),
                None => format!(
                    "channels are `t`, the coordinates, their rates `NAME'` and accelerations `NAME''`, and element outputs `ELEMENT.QUANTITY`, e.g. `{}`",
                    channels.get(1).map_or("t", String::as_str)
                ),
            };
            add(
                &mut out,
                at(
                    Diagnostic::warning(path, format!("`{pattern}` matches no channel"))
                        .expected("a channel name, or a pattern where `*` stands for any text")
                        .hint(hint),
                ),
            );
        }
    }
    out
}

/// A refusal of [`System::new`] as a diagnostic at what it names.
pub fn builder_refusal(e: &EomError, model: &Model, paths: &ModelPaths) -> Diagnostic {
    let body = |name: &str| {
        model
            .body_index(name)
            .and_then(|i| paths.bodies.get(i).cloned())
            .unwrap_or_default()
    };
    let element = |name: &str| {
        model
            .elements
            .iter()
            .position(|e| e.name == name)
            .and_then(|i| paths.elements.get(i).cloned())
            .unwrap_or_default()
    };
    let path = match e {
        EomError::Kinematics { body: b, .. } => format!("{}.joint", body(b)),
        EomError::MixedTree { body: b } => body(b),
        EomError::Function(f) => format!("functions.{}", f.name),
        EomError::ElementParameters(b) => element(&b.element),
        EomError::SignalDependsOnState { element: el }
        | EomError::SharedSupport { element: el, .. }
        | EomError::TreeElement { element: el, .. } => element(el),
        _ => String::new(),
    };
    Diagnostic::error(path, format!("cannot build the equations of motion: {e}"))
        .expected("a model the builder takes")
        .hint("the model checks let this through: please report it as a bug of `ferrovia validate`, with the model")
}
