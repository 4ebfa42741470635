//! The scenario section: a scenario's functions and values on top of the model.

use super::*;

/// Compiles a model for one of its scenarios: the scenario's functions
/// replace the model's, then the scenario's values are evaluated with the
/// model's parameters. `name` None picks the scenario marked `default: true`
/// (or the only one).
pub fn compile_scenario(
    loaded: &Loaded,
    overrides: &[(String, f64)],
    name: Option<&str>,
) -> Result<(Model, crate::scenario::Scenario, Report), Report> {
    let doc = &loaded.document;
    let fail = |d: Diagnostic| Report {
        source: Some(loaded.source.clone()),
        diagnostics: vec![d.at(loaded.map.locate("scenarios"))],
    };
    let names: Vec<&str> = doc.scenarios.keys().map(String::as_str).collect();
    let chosen = match name {
        Some(n) => {
            if !doc.scenarios.contains_key(n) {
                let hint = match closest(n, names.iter().copied()) {
                    Some(s) => format!("did you mean `{s}`? scenarios: {}", names.join(", ")),
                    None if names.is_empty() => "this model declares no scenarios".to_string(),
                    None => format!("scenarios: {}", names.join(", ")),
                };
                return Err(fail(
                    Diagnostic::error("scenarios", format!("the model has no scenario `{n}`"))
                        .hint(hint),
                ));
            }
            n.to_string()
        }
        None => {
            let defaults: Vec<&String> = doc
                .scenarios
                .iter()
                .filter(|(_, s)| s.default)
                .map(|(k, _)| k)
                .collect();
            match (defaults.as_slice(), names.as_slice()) {
                ([one], _) => (*one).clone(),
                ([], [only]) => only.to_string(),
                ([], []) => {
                    return Err(fail(
                        Diagnostic::error("scenarios", "the model declares no scenarios").hint(
                            "add a `scenarios:` section (see models/two-axle-wagon.yaml), \
                                 or pass `--t-end SECONDS` to `simulate` for the free motion \
                                 from the zero state",
                        ),
                    ));
                }
                _ => {
                    return Err(fail(
                        Diagnostic::error("scenarios", "no single default scenario").hint(format!(
                            "pass --scenario NAME ({}) or mark one `default: true`",
                            names.join(", ")
                        )),
                    ));
                }
            }
        }
    };
    let spec = &doc.scenarios[&chosen];
    let mut with = loaded.clone();
    for (k, f) in &spec.functions {
        with.document.functions.insert(k.clone(), f.clone());
    }
    // A problem in a function the scenario replaces is in the scenario's
    // text (issue 20: it pointed at the model's function of that name).
    let relocate = |mut r: Report| {
        for d in &mut r.diagnostics {
            let Some(rest) = d.path.strip_prefix("functions.") else {
                continue;
            };
            let key = rest.split(['.', '[']).next().unwrap_or(rest);
            if spec.functions.contains_key(key) {
                d.path = format!("scenarios.{chosen}.functions.{rest}");
                d.loc = loaded.map.locate(&d.path);
            }
        }
        r
    };
    let (model, report, dropped) =
        compile_with(&with, overrides, Some(&chosen)).map_err(relocate)?;
    let mut report = relocate(report);
    let mut cx = Cx {
        diags: Vec::new(),
        map: &loaded.map,
        source_name: loaded.source.name.clone(),
        links: Vec::new(),
        param_paths: HashMap::new(),
        dropped: HashSet::new(),
    };
    let p = format!("scenarios.{chosen}");
    let params = &model.parameters;
    let coord = |cx: &mut Cx, name: &str, path: String| -> Option<usize> {
        match model.coordinate_index(name) {
            Some(i) => Some(i),
            // A coordinate of a disabled body: nothing to set.
            None if dropped.contains(name) => None,
            None => {
                let hint = match closest(name, model.coordinates.iter().map(String::as_str)) {
                    Some(s) => format!("did you mean `{s}`?"),
                    None => format!("coordinates: {}", model.coordinates.join(", ")),
                };
                cx.push(Diagnostic::error(path, format!("unknown coordinate `{name}`")).hint(hint));
                None
            }
        }
    };
    // A name with `*` sets every coordinate it matches (`wagon*.x`: the x
    // of every wagon of a train whose length is a parameter).
    let coords = |cx: &mut Cx, name: &str, path: String| -> Vec<usize> {
        if !name.contains('*') {
            return coord(cx, name, path).into_iter().collect();
        }
        let hits: Vec<usize> = (0..model.coordinates.len())
            .filter(|&i| glob_match(name, &model.coordinates[i]))
            .collect();
        // A pattern for the coordinates of disabled bodies only sets nothing.
        if hits.is_empty() && !dropped.iter().any(|c| glob_match(name, c)) {
            let shown: Vec<&str> = model
                .coordinates
                .iter()
                .take(12)
                .map(String::as_str)
                .collect();
            cx.push(
                Diagnostic::error(path, format!("`{name}` matches no coordinate"))
                    .expected("a coordinate name, or a pattern where `*` stands for any text")
                    .hint(format!(
                        "coordinates: {}{}",
                        shown.join(", "),
                        if model.coordinates.len() > shown.len() {
                            ", ..."
                        } else {
                            ""
                        }
                    )),
            );
        }
        hits
    };
    let mut q0 = Vec::new();
    for (k, v) in &spec.initial.q {
        let path = format!("{p}.initial.q.{k}");
        let x = cx.num(v, &path, params);
        for i in coords(&mut cx, k, path) {
            q0.push((i, x));
        }
    }
    let mut qd0 = Vec::new();
    for (k, v) in &spec.initial.qd {
        let path = format!("{p}.initial.qd.{k}");
        let x = cx.num(v, &path, params);
        for i in coords(&mut cx, k, path) {
            qd0.push((i, x));
        }
    }
    let dt = cx.positive(&spec.integrator.dt, &format!("{p}.integrator.dt"), params);
    let rtol = cx.positive(
        &spec.integrator.rtol,
        &format!("{p}.integrator.rtol"),
        params,
    );
    let atol = cx.positive(
        &spec.integrator.atol,
        &format!("{p}.integrator.atol"),
        params,
    );
    let t_end = cx.positive(&spec.t_end, &format!("{p}.t_end"), params);
    let output_every = cx.positive(&spec.output_every, &format!("{p}.output_every"), params);
    let standstill = match &spec.standstill {
        Some(s) => {
            let speed = cx.positive(&s.speed, &format!("{p}.standstill.speed"), params);
            coord(&mut cx, &s.coordinate, format!("{p}.standstill.coordinate")).map(|i| (i, speed))
        }
        None => None,
    };
    let statistics = spec.statistics.as_ref().map(|st| {
        let sp = format!("{p}.statistics");
        let t0 = cx.num(&st.window[0], &format!("{sp}.window[0]"), params);
        let t1 = cx.num(&st.window[1], &format!("{sp}.window[1]"), params);
        if t0.is_finite() && t1.is_finite() && t0 >= t1 {
            cx.push(
                Diagnostic::error(
                    format!("{sp}.window"),
                    format!("the window [{t0}, {t1}] is empty"),
                )
                .expected("[t0, t1] with t0 < t1")
                .hint("the statistics window in seconds, e.g. [1, 5]"),
            );
        }
        let (spectra, lines, tolerance) = match &st.spectra {
            Some(s) => (
                s.channels.clone(),
                s.lines
                    .iter()
                    .enumerate()
                    .map(|(k, v)| cx.positive(v, &format!("{sp}.spectra.lines[{k}]"), params))
                    .collect(),
                cx.positive(&s.tolerance, &format!("{sp}.spectra.tolerance"), params),
            ),
            None => (Vec::new(), Vec::new(), 0.5),
        };
        let sums = st
            .sums
            .iter()
            .enumerate()
            .map(|(j, sum)| {
                let path = format!("{sp}.sums[{j}]");
                if sum.name.trim().is_empty() {
                    cx.push(
                        Diagnostic::error(format!("{path}.name"), "the summed channel has no name")
                            .expected("a channel name")
                            .hint("e.g. name: track_shift_w1"),
                    );
                }
                if sum.channels.is_empty() {
                    cx.push(
                        Diagnostic::error(format!("{path}.channels"), "nothing to sum")
                            .expected("at least one recorded channel")
                            .hint("e.g. channels: [contact_w1L.Y, contact_w1R.Y]"),
                    );
                }
                let gains = if sum.gains.is_empty() {
                    vec![1.0; sum.channels.len()]
                } else {
                    if sum.gains.len() != sum.channels.len() {
                        cx.push(
                            Diagnostic::error(
                                format!("{path}.gains"),
                                format!(
                                    "{} gains for {} channels",
                                    sum.gains.len(),
                                    sum.channels.len()
                                ),
                            )
                            .expected("one gain per channel")
                            .hint("leave gains out for a plain sum"),
                        );
                    }
                    sum.gains
                        .iter()
                        .enumerate()
                        .map(|(k, v)| cx.num(v, &format!("{path}.gains[{k}]"), params))
                        .collect()
                };
                let sliding_mean = sum
                    .sliding_mean
                    .as_ref()
                    .map(|v| cx.positive(v, &format!("{path}.sliding_mean"), params));
                crate::scenario::Sum {
                    name: sum.name.clone(),
                    channels: sum.channels.clone(),
                    gains,
                    sliding_mean,
                }
            })
            .collect();
        for (k, pattern) in st.plots.iter().enumerate() {
            if pattern.trim().is_empty() {
                cx.push(
                    Diagnostic::error(
                        format!("{sp}.plots[{k}]"),
                        "an empty channel pattern".to_string(),
                    )
                    .expected("a channel name or a pattern with `*`")
                    .hint("e.g. `contact_w1*.Q`: one plot panel with every match"),
                );
            }
        }
        let plots = if st.plots.is_empty() {
            spectra.clone()
        } else {
            st.plots.clone()
        };
        (
            crate::scenario::Statistics {
                window: (t0, t1),
                channels: st.channels.clone(),
                spectra,
                lines,
                tolerance,
                sums,
            },
            plots,
        )
    });
    let (statistics, plots) = match statistics {
        Some((s, p)) => (Some(s), p),
        None => (None, Vec::new()),
    };
    report.diagnostics.extend(cx.diags);
    if report.has_errors() {
        return Err(report);
    }
    let scenario = crate::scenario::Scenario {
        name: chosen,
        description: spec.description.clone(),
        equilibrium: spec.initial.equilibrium,
        q0,
        qd0,
        integrator: spec.integrator.kind,
        dt,
        rtol,
        atol,
        t_end,
        standstill,
        output_every,
        record: spec.record.clone(),
        statistics,
        plots,
    };
    Ok((model, scenario, report))
}
