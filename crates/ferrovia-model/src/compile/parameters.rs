//! The parameters section: expressions, overrides, cycles, evaluation.

use super::*;

impl Cx<'_> {
    /// Every parameter's value; one that fails (bad syntax, unknown name,
    /// cycle, not finite) is reported once and *poisoned*: it reads as NaN
    /// ([`POISONED`]), and every value that uses it is dropped silently
    /// ([`Cx::eval_ast`]), so the rest of the file is still checked without
    /// a cascade of consequences.
    pub(super) fn parameters(
        &mut self,
        doc: &Document,
        overrides: &[(String, f64)],
        scenario: ScenarioParameters,
    ) -> Option<BTreeMap<String, f64>> {
        let mut sources: BTreeMap<String, Value> = doc.parameters.clone();
        // A scenario's parameters replace the model's (derived ones follow);
        // `--set` below wins over both. Every scenario's names are checked,
        // so that `validate` finds a misspelt one.
        for (sname, sc) in &doc.scenarios {
            for (p, v) in &sc.parameters {
                let path = format!("scenarios.{sname}.parameters.{p}");
                if !doc.parameters.contains_key(p) {
                    let hint = match closest(p, doc.parameters.keys().map(String::as_str)) {
                        Some(s) => format!("did you mean `{s}`? a scenario overrides parameters of the model"),
                        None => "a scenario overrides parameters of the model: declare it under `parameters:` first".to_string(),
                    };
                    self.push(
                        Diagnostic::error(path, format!("the model has no parameter `{p}`"))
                            .expected("a parameter of the model")
                            .hint(hint),
                    );
                } else if scenario == Some(sname.as_str()) {
                    sources.insert(p.clone(), v.clone());
                    self.param_paths.insert(p.clone(), path);
                }
            }
        }
        for (name, v) in overrides {
            if !sources.contains_key(name) {
                let known: Vec<&str> = doc.parameters.keys().map(String::as_str).collect();
                let mut d = Diagnostic::error(
                    "parameters",
                    format!("`--set {name}=...`: the model has no parameter `{name}`"),
                );
                d = match closest(name, known.iter().copied()) {
                    Some(s) => d.hint(format!("did you mean `{s}`?")),
                    None => d.hint("`ferrovia validate` lists the parameters of a model"),
                };
                self.diags.push(d);
            } else {
                sources.insert(name.clone(), Value::Number(*v));
            }
        }
        // Parse and find dependencies.
        let mut asts: BTreeMap<String, Ast> = BTreeMap::new();
        let mut deps: BTreeMap<String, Vec<String>> = BTreeMap::new();
        let mut values: BTreeMap<String, f64> = BTreeMap::new();
        for (name, v) in &sources {
            let path = self.param_path(name);
            if !is_identifier(name) {
                self.push(
                    Diagnostic::error(path, format!("`{name}` is not a valid parameter name"))
                        .expected("letters, digits and `_`, starting with a letter")
                        .hint("parameter names are used in expressions: rename it, e.g. `m_car`"),
                );
                values.insert(name.clone(), POISONED);
                continue;
            }
            match self.parse_value(v, &path) {
                Some(ast) => {
                    let mut d: Vec<String> = Vec::new();
                    let mut known = true;
                    for (var, span) in ast.variables() {
                        if var == "pi" && !sources.contains_key("pi") {
                            continue;
                        }
                        if !sources.contains_key(&var) {
                            let hint = match closest(&var, sources.keys().map(String::as_str)) {
                                Some(s) => format!(
                                    "did you mean `{s}`? parameters may use only other parameters and `pi`"
                                ),
                                None => {
                                    "parameters may use only other parameters and `pi`".to_string()
                                }
                            };
                            let loc = self.expr_loc(v, &path, span);
                            self.push(
                                Diagnostic::error(
                                    path.clone(),
                                    format!("unknown name `{var}` in parameter `{name}`"),
                                )
                                .expected("a parameter name")
                                .hint(hint)
                                .at(loc),
                            );
                            known = false;
                        } else if !d.contains(&var) {
                            d.push(var);
                        }
                    }
                    if known {
                        deps.insert(name.clone(), d);
                        asts.insert(name.clone(), ast);
                    } else {
                        values.insert(name.clone(), POISONED);
                    }
                }
                None => {
                    values.insert(name.clone(), POISONED);
                }
            }
        }
        // Topological order with cycle detection; a parameter that fails is
        // poisoned, and so is every one that depends on it (reported once).
        let mut state: HashMap<String, u8> = HashMap::new(); // 1 visiting, 2 done
        let names: Vec<String> = asts.keys().cloned().collect();
        for name in &names {
            let mut stack: Vec<String> = Vec::new();
            if !self.visit_param(name, &deps, &asts, &mut state, &mut stack, &mut values) {
                values.entry(name.clone()).or_insert(POISONED);
            }
        }
        Some(values)
    }

    #[allow(clippy::too_many_arguments)]
    pub(super) fn visit_param(
        &mut self,
        name: &str,
        deps: &BTreeMap<String, Vec<String>>,
        asts: &BTreeMap<String, Ast>,
        state: &mut HashMap<String, u8>,
        stack: &mut Vec<String>,
        values: &mut BTreeMap<String, f64>,
    ) -> bool {
        match state.get(name) {
            Some(2) => return !is_poisoned(values.get(name)),
            Some(1) => {
                let start = stack.iter().position(|s| s == name).unwrap_or(0);
                let mut cycle: Vec<String> = stack[start..].to_vec();
                cycle.push(name.to_string());
                self.push(
                    Diagnostic::error(self.param_path(name), format!("parameters depend on each other in a cycle: {}", cycle.join(" -> ")))
                        .hint("give one of them a number, or an expression of parameters outside the cycle"),
                );
                // Every member of the cycle is poisoned: reported once, here.
                for member in &cycle {
                    values.insert(member.clone(), POISONED);
                    state.insert(member.clone(), 2);
                }
                return false;
            }
            _ => {}
        }
        if values.contains_key(name) {
            // Already poisoned before evaluation (bad name, syntax, unknown name).
            state.insert(name.to_string(), 2);
            return !is_poisoned(values.get(name));
        }
        state.insert(name.to_string(), 1);
        stack.push(name.to_string());
        let mut ok = true;
        for d in deps.get(name).map(Vec::as_slice).unwrap_or(&[]) {
            if !self.visit_param(d, deps, asts, state, stack, values) {
                ok = false;
            }
        }
        stack.pop();
        if state.get(name) == Some(&2) {
            // Poisoned as a member of a cycle found below it.
            return false;
        }
        state.insert(name.to_string(), 2);
        let path = self.param_path(name);
        let value = match (ok, asts.get(name)) {
            (true, Some(ast)) => self.eval_ast(ast, None, &path, values),
            // A dependency failed: a consequence, not reported again.
            _ => None,
        };
        values.insert(name.to_string(), value.unwrap_or(POISONED));
        value.is_some()
    }

    /// Where parameter `name` is written: `parameters.NAME`, or the scenario's entry.
    fn param_path(&self, name: &str) -> String {
        self.param_paths
            .get(name)
            .cloned()
            .unwrap_or_else(|| format!("parameters.{name}"))
    }

    pub(super) fn parse_value(&mut self, v: &Value, path: &str) -> Option<Ast> {
        match v {
            Value::Number(x) => {
                if !x.is_finite() {
                    self.push(Diagnostic::error(path, format!("{x} is not a finite number")).expected("a finite number").hint("NaN and infinity are not valid model values: write a number or an expression of parameters"));
                    return None;
                }
                ferrovia_expr::parse(&format!("{x:?}")).ok()
            }
            Value::Expr(s) => match ferrovia_expr::parse(s) {
                Ok(a) => Some(a),
                Err(e) => {
                    let loc = self.expr_loc(v, path, e.span);
                    let message = columns_in_message(
                        &e.message,
                        loc.map(|l| {
                            l.column as usize - s[..e.span.start.min(s.len())].chars().count()
                        }),
                    );
                    self.push(
                        Diagnostic::error(path, format!("cannot parse expression `{s}`: {message}"))
                            .expected("a number or an expression such as `l2/(l1+l2)`")
                            .hint("expressions use + - * / ^, parentheses, parameters and functions such as sqrt, sin, min")
                            .at(loc),
                    );
                    None
                }
            },
        }
    }

    /// Evaluates a parameter-only expression.
    pub(super) fn eval_ast(
        &mut self,
        ast: &Ast,
        v: Option<&Value>,
        path: &str,
        env: &BTreeMap<String, f64>,
    ) -> Option<f64> {
        if ast
            .variables()
            .iter()
            .any(|(name, _)| is_poisoned(env.get(name)))
        {
            // Uses a parameter already reported: no second diagnostic.
            return None;
        }
        let compiled = Expr::compile(
            ast,
            &|name: &str| env.get(name).map(|v| Symbol::Const(*v)),
            &|_: &str| None,
        );
        match compiled {
            Ok(e) => match e.eval_const() {
                Some(v) if v.is_finite() => Some(v),
                Some(v) => {
                    self.push(
                        Diagnostic::error(path, format!("evaluates to {v}"))
                            .expected("a finite number")
                            .hint("check for a division by zero or a negative square root"),
                    );
                    None
                }
                None => {
                    self.push(
                        Diagnostic::error(path, "expected a value that depends only on parameters")
                            .hint(
                                "coordinates and `t` are allowed only in joints and time functions",
                            ),
                    );
                    None
                }
            },
            Err(errs) => {
                let names: Vec<&str> = env.keys().map(String::as_str).collect();
                let v = v.cloned().unwrap_or(Value::Number(0.0));
                for er in errs {
                    self.resolve_error(
                        &er,
                        &v,
                        path,
                        "parameter",
                        "only parameters, numbers, `pi` and built-in functions are allowed here",
                        &names,
                        &[],
                    );
                }
                None
            }
        }
    }

    pub(super) fn num(&mut self, v: &Value, path: &str, env: &BTreeMap<String, f64>) -> f64 {
        self.parse_value(v, path)
            .and_then(|a| self.eval_ast(&a, Some(v), path, env))
            .unwrap_or(f64::NAN)
    }

    pub(super) fn vec3(
        &mut self,
        v: &spec::Vec3,
        path: &str,
        env: &BTreeMap<String, f64>,
    ) -> [f64; 3] {
        [
            self.num(&v[0], &format!("{path}[0]"), env),
            self.num(&v[1], &format!("{path}[1]"), env),
            self.num(&v[2], &format!("{path}[2]"), env),
        ]
    }
}

/// The value of a parameter that failed to evaluate (already reported):
/// NaN, which no evaluated parameter holds (each is checked finite).
pub(super) const POISONED: f64 = f64::NAN;

/// Whether a parameter's value is [`POISONED`].
pub(super) fn is_poisoned(v: Option<&f64>) -> bool {
    v.is_some_and(|x| x.is_nan())
}

/// Replaces byte positions `at N` in an expression parser message by file
/// columns (when the expression starts at column `start`) or character numbers.
pub(super) fn columns_in_message(message: &str, start: Option<usize>) -> String {
    let mut out = String::new();
    let mut rest = message;
    while let Some(i) = rest.find(" at ") {
        let after = &rest[i + 4..];
        let digits = after.len() - after.trim_start_matches(|c: char| c.is_ascii_digit()).len();
        out.push_str(&rest[..i]);
        match after[..digits].parse::<usize>() {
            Ok(n) => {
                match start {
                    Some(c) => out.push_str(&format!(" at column {}", c + n)),
                    None => out.push_str(&format!(" at character {} of the expression", n + 1)),
                }
                rest = &after[digits..];
            }
            Err(_) => {
                out.push_str(" at ");
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out
}
