//! The functions section: tables, splines, unevenness.

use super::*;

impl Cx<'_> {
    pub(super) fn functions(
        &mut self,
        doc: &Document,
        params: &BTreeMap<String, f64>,
    ) -> Vec<Function> {
        let mut out = Vec::new();
        for (name, f) in &doc.functions {
            let path = format!("functions.{name}");
            let kind = match f {
                spec::FunctionSpec::Harmonic {
                    amplitude,
                    wavelength,
                    phase,
                    ..
                } => {
                    let amplitude = self.num(amplitude, &format!("{path}.amplitude"), params);
                    let wavelength = self.num(wavelength, &format!("{path}.wavelength"), params);
                    let phase = self.num(phase, &format!("{path}.phase"), params);
                    if wavelength.is_finite() && wavelength <= 0.0 {
                        self.push(
                            Diagnostic::error(
                                format!("{path}.wavelength"),
                                format!("wavelength must be > 0, found {wavelength}"),
                            )
                            .hint("a wavelength in metres, e.g. 8"),
                        );
                    }
                    FunctionKind::Harmonic {
                        amplitude,
                        wavelength,
                        phase,
                    }
                }
                spec::FunctionSpec::Expression { expr, .. } => {
                    let p = format!("{path}.expr");
                    match self.parse_value(&Value::Expr(expr.clone()), &p) {
                        Some(ast) => {
                            let c = Expr::compile(
                                &ast,
                                &|n: &str| {
                                    if n == "s" {
                                        Some(Symbol::Var(0))
                                    } else {
                                        params.get(n).map(|v| Symbol::Const(*v))
                                    }
                                },
                                &|_: &str| None,
                            );
                            match c {
                                Ok(e0) => {
                                    let e1 = e0.derivative(0);
                                    let e2 = e1.as_ref().ok().map(|e| e.derivative(0));
                                    match (e1, e2) {
                                        (Ok(e1), Some(Ok(e2))) => {
                                            FunctionKind::Expression { expr: [e0, e1, e2] }
                                        }
                                        _ => {
                                            self.push(Diagnostic::error(p, "cannot differentiate this expression twice").hint("use functions with derivatives (sin, exp, ...)"));
                                            continue;
                                        }
                                    }
                                }
                                Err(errs) => {
                                    let mut names: Vec<&str> =
                                        params.keys().map(String::as_str).collect();
                                    names.push("s");
                                    let v = Value::Expr(expr.clone());
                                    for er in errs {
                                        self.resolve_error(&er, &v, &p, "name", "a function expression may use its argument `s` and parameters", &names, &[]);
                                    }
                                    continue;
                                }
                            }
                        }
                        None => continue,
                    }
                }
                spec::FunctionSpec::Table1d { x, y } => {
                    self.check_axis(x, &format!("{path}.x"));
                    if x.len() != y.len() {
                        self.push(
                            Diagnostic::error(
                                format!("{path}.y"),
                                format!("table has {} abscissae but {} values", x.len(), y.len()),
                            )
                            .hint("give one value per abscissa"),
                        );
                    }
                    self.check_finite(y, &format!("{path}.y"));
                    FunctionKind::Table1d {
                        x: x.clone(),
                        y: y.clone(),
                    }
                }
                spec::FunctionSpec::Table2d { x, y, values } => {
                    self.check_axis(x, &format!("{path}.x"));
                    self.check_axis(y, &format!("{path}.y"));
                    if x.len().saturating_mul(y.len()) > limits::MAX_TABLE_ENTRIES {
                        self.push(Diagnostic::error(path.clone(), format!("table `{name}` has {} x {} entries, more than the table limit of {} (MAX_TABLE_ENTRIES)", x.len(), y.len(), limits::MAX_TABLE_ENTRIES)).hint("ferrovia refuses larger tables to bound memory; use a coarser grid"));
                    }
                    if values.len() != x.len() {
                        self.push(Diagnostic::error(format!("{path}.values"), format!("expected {} rows (one per x), found {}", x.len(), values.len())).expected(format!("{} rows", x.len())).hint("`values[i][j]` is the value at (x[i], y[j]): one row per entry of `x`"));
                    }
                    for (i, row) in values.iter().enumerate() {
                        if row.len() != y.len() {
                            self.push(Diagnostic::error(format!("{path}.values[{i}]"), format!("row {i} of table `{name}` has {} values, expected {} (one per y)", row.len(), y.len())).expected(format!("{} values", y.len())).hint("`values[i][j]` is the value at (x[i], y[j]): every row has one value per entry of `y`"));
                        }
                        self.check_finite(row, &format!("{path}.values[{i}]"));
                    }
                    FunctionKind::Table2d {
                        x: x.clone(),
                        y: y.clone(),
                        values: values.clone(),
                    }
                }
                spec::FunctionSpec::Law { law } => match law {
                    spec::LawName::Karwatzki => FunctionKind::Karwatzki,
                    spec::LawName::CurtiusKniffler => FunctionKind::CurtiusKniffler,
                },
                spec::FunctionSpec::Coulomb { mu } => FunctionKind::Coulomb {
                    mu: self.num(mu, &format!("{path}.mu"), params),
                },
                spec::FunctionSpec::Stribeck { mu_s, mu_k, alpha } => FunctionKind::Stribeck {
                    mu_s: self.num(mu_s, &format!("{path}.mu_s"), params),
                    mu_k: self.num(mu_k, &format!("{path}.mu_k"), params),
                    alpha: self.num(alpha, &format!("{path}.alpha"), params),
                },
                spec::FunctionSpec::Unevenness {
                    spectrum,
                    wavelengths,
                    bands,
                    seed,
                    scale,
                    from,
                    to,
                    ..
                } => {
                    match self.unevenness(
                        spectrum,
                        wavelengths,
                        bands,
                        *seed,
                        scale,
                        from,
                        to,
                        &path,
                        params,
                    ) {
                        Some(u) => FunctionKind::Unevenness(u),
                        None => continue,
                    }
                }
                spec::FunctionSpec::Measured {
                    path: file, scale, ..
                } => {
                    let base = std::path::Path::new(&self.source_name)
                        .parent()
                        .map(|p| p.to_path_buf())
                        .unwrap_or_default();
                    let full = base.join(file);
                    if !full.is_file() {
                        self.push(
                            Diagnostic::error(
                                format!("{path}.path"),
                                format!("measured profile `{}` not found", full.display()),
                            )
                            .hint("the path is relative to the model file"),
                        );
                    }
                    FunctionKind::Measured {
                        path: full,
                        scale: self.num(scale, &format!("{path}.scale"), params),
                    }
                }
            };
            let kind = match taper_of(f) {
                Some(v) => {
                    let tpath = format!("{path}.taper");
                    let length = self.num(v, &tpath, params);
                    if length <= 0.0 {
                        self.push(
                            Diagnostic::error(tpath, format!("taper length must be > 0, found {length}"))
                                .expected("a fade-in length > 0 m")
                                .hint("the length in metres over which the profile fades in from s = 0, e.g. 20; leave `taper:` out for none"),
                        );
                    }
                    FunctionKind::Tapered {
                        length,
                        profile: Box::new(kind),
                    }
                }
                None => kind,
            };
            out.push(Function {
                name: name.clone(),
                kind,
            });
        }
        out
    }

    #[allow(clippy::too_many_arguments)]
    pub(super) fn unevenness(
        &mut self,
        sp: &spec::SpectrumSpec,
        wavelengths: &[Value; 2],
        bands: &Value,
        seed: u64,
        scale: &Value,
        from: &Value,
        to: &Value,
        path: &str,
        params: &BTreeMap<String, f64>,
    ) -> Option<Unevenness> {
        use spec::{SpectrumFamily as F, TrackComponentSpec as C};
        let component = match sp.component {
            C::Vertical => TrackComponent::Vertical,
            C::Alignment => TrackComponent::Alignment,
            C::CrossLevel => TrackComponent::CrossLevel,
            C::Gauge => TrackComponent::Gauge,
        };
        let spath = format!("{path}.spectrum");
        let spectrum = match sp.family {
            F::German => {
                let Some(level) = sp.level else {
                    self.push(
                        Diagnostic::error(
                            spath,
                            "the German spectra need `level: low` or `level: high`",
                        )
                        .hint("low or high interference (track quality)"),
                    );
                    return None;
                };
                SpectrumChoice::German {
                    high: level == spec::GermanLevelSpec::High,
                    component,
                }
            }
            F::Fra => match sp.class {
                Some(c @ 1..=6) => SpectrumChoice::Fra {
                    class: c,
                    component,
                },
                other => {
                    self.push(
                        Diagnostic::error(
                            format!("{spath}.class"),
                            format!("FRA track class must be 1 to 6, found {other:?}"),
                        )
                        .expected("class: 1..6"),
                    );
                    return None;
                }
            },
            F::Chinese => SpectrumChoice::Chinese { component },
        };
        let lambda_min = self.positive(&wavelengths[0], &format!("{path}.wavelengths[0]"), params);
        let lambda_max = self.positive(&wavelengths[1], &format!("{path}.wavelengths[1]"), params);
        if lambda_max <= lambda_min {
            self.push(
                Diagnostic::error(
                    format!("{path}.wavelengths"),
                    format!("wavelength band [{lambda_min}, {lambda_max}] m is empty"),
                )
                .expected("[shortest, longest] with shortest < longest"),
            );
        }
        let bands_v = self.positive(bands, &format!("{path}.bands"), params);
        if !(bands_v.fract() == 0.0 && bands_v <= 1.0e6) {
            self.push(Diagnostic::error(
                format!("{path}.bands"),
                format!("bands must be a whole number up to 1e6, found {bands_v}"),
            ));
            return None;
        }
        let from_v = self.num(from, &format!("{path}.from"), params);
        let to_v = self.num(to, &format!("{path}.to"), params);
        if to_v <= from_v {
            self.push(
                Diagnostic::error(
                    format!("{path}.to"),
                    format!("sampled range [{from_v}, {to_v}] m is empty"),
                )
                .expected("to > from"),
            );
        } else if (to_v - from_v) / lambda_min * 32.0 > 5.0e7 {
            self.push(Diagnostic::error(format!("{path}.to"), format!("sampled range of {} m at wavelengths down to {lambda_min} m needs more than 5e7 nodes", to_v - from_v)).hint("shorten the range or raise the shortest wavelength"));
        }
        let half_gauge = match &sp.half_gauge {
            Some(v) => self.positive(v, &format!("{spath}.half_gauge"), params),
            None => 0.75,
        };
        Some(Unevenness {
            spectrum,
            lambda_min,
            lambda_max,
            bands: bands_v as usize,
            seed,
            scale: self.num(scale, &format!("{path}.scale"), params),
            from: from_v,
            to: to_v,
            half_gauge,
        })
    }

    pub(super) fn check_axis(&mut self, x: &[f64], path: &str) {
        if x.len() < 2 {
            self.push(
                Diagnostic::error(
                    path,
                    format!("a table axis needs at least 2 points, found {}", x.len()),
                )
                .expected("at least 2 increasing values")
                .hint("for a constant, use an expression function or a parameter"),
            );
        }
        if x.len() > limits::MAX_TABLE_ENTRIES {
            self.push(Diagnostic::error(path, format!("table axis has {} points, more than the table limit of {} entries (MAX_TABLE_ENTRIES)", x.len(), limits::MAX_TABLE_ENTRIES)).hint("ferrovia refuses larger tables to bound memory; measured profiles belong in CSV files (`kind: measured`)"));
            return;
        }
        self.check_finite(x, path);
        if let Some(k) = x.windows(2).position(|w| w[1] <= w[0]) {
            self.push(
                Diagnostic::error(
                    format!("{path}[{}]", k + 1),
                    format!(
                        "table axis must increase strictly: {} follows {}",
                        x[k + 1],
                        x[k]
                    ),
                )
                .expected(format!("a value > {}", x[k]))
                .hint("sort the axis (and its values with it) and remove duplicates"),
            );
        }
    }

    pub(super) fn check_finite(&mut self, v: &[f64], path: &str) {
        if let Some(k) = v.iter().position(|x| !x.is_finite()) {
            self.push(
                Diagnostic::error(
                    format!("{path}[{k}]"),
                    format!("{} is not a finite number", v[k]),
                )
                .expected("a finite number")
                .hint("NaN and infinity are not valid table values"),
            );
        }
    }
}

/// The `taper:` of a profile function.
fn taper_of(f: &spec::FunctionSpec) -> Option<&Value> {
    use spec::FunctionSpec as F;
    match f {
        F::Harmonic { taper, .. }
        | F::Expression { taper, .. }
        | F::Unevenness { taper, .. }
        | F::Measured { taper, .. } => taper.as_ref(),
        _ => None,
    }
}
