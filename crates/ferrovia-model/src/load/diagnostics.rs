//! serde-saphyr errors as located diagnostics: what is wrong, where, what
//! was expected and a hint (unknown keys, missing keys, bad values, syntax,
//! limits).

use super::*;

/// Old Mac line breaks (a CR alone) become LF. YAML reads a lone CR as a
/// line break, but our checks, excerpts and line numbers count LF: a file
/// with CR-only line endings was one long comment line, "empty". The byte
/// length and offsets stay the same; CRLF is left alone.
pub(super) fn normalise_line_breaks(text: &str) -> std::borrow::Cow<'_, str> {
    let b = text.as_bytes();
    let lone = |i: usize| b[i] == b'\r' && b.get(i + 1) != Some(&b'\n');
    if !(0..b.len()).any(lone) {
        return std::borrow::Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len());
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        if c == '\r' && chars.peek() != Some(&'\n') {
            out.push('\n');
        } else {
            out.push(c);
        }
    }
    std::borrow::Cow::Owned(out)
}

/// Paths whose scalar value is a name the model declares.
fn is_name_path(path: &str) -> bool {
    let last = last_key(path);
    last == "name" || last.starts_with("coordinates[")
}

fn too_long(path: &str, what: &str, chars: usize, loc: Option<Loc>) -> Diagnostic {
    Diagnostic::error(
        path,
        format!(
            "{what} has {chars} characters, more than the limit of {} for a name (MAX_NAME_CHARS)",
            limits::MAX_NAME_CHARS
        ),
    )
    .expected(format!("at most {} characters", limits::MAX_NAME_CHARS))
    .hint("choose a shorter name: names are printed in tables, outputs and messages")
    .at(loc)
}

/// Names longer than [`limits::MAX_NAME_CHARS`]: every mapping key and every
/// declared name (`name`, `coordinates`), in file order (at most 20).
pub(super) fn long_names(map: &SourceMap, text: &str) -> Vec<Diagnostic> {
    let chars = |loc: &Loc| {
        text.get(loc.offset..loc.offset + loc.len)
            .map_or(0, |t| t.trim().trim_matches(['"', '\'']).chars().count())
    };
    let mut found: Vec<(usize, Diagnostic)> = Vec::new();
    for (path, loc) in map.keys() {
        let n = chars(&loc);
        if n > limits::MAX_NAME_CHARS {
            found.push((loc.offset, too_long(path, "a key", n, Some(loc))));
        }
    }
    for (path, loc) in map.values() {
        if !is_name_path(path) || !map.is_scalar(path) {
            continue;
        }
        let n = chars(&loc);
        if n > limits::MAX_NAME_CHARS {
            found.push((loc.offset, too_long(path, "the name", n, Some(loc))));
        }
    }
    found.sort_by_key(|(o, _)| *o);
    found.truncate(20);
    found.into_iter().map(|(_, d)| d).collect()
}

/// serde_path_to_error writes `.` for the root and `?` for unknown segments.
pub(super) fn clean_path(path: &str) -> String {
    let kept: Vec<&str> = path
        .split('.')
        .filter(|s| !s.is_empty() && *s != "?")
        .collect();
    kept.join(".")
}

/// The innermost error behind alias and snippet wrappers.
pub(super) fn original(mut err: &YamlError) -> &YamlError {
    loop {
        match err {
            YamlError::AliasError { error, .. } | YamlError::WithSnippet { error, .. } => {
                err = error
            }
            _ => return err,
        }
    }
}

/// Lazily built source map: only the diagnostics that locate document paths need it.
pub(super) struct LazyMap<'t> {
    text: &'t str,
    map: Option<SourceMap>,
}

impl LazyMap<'_> {
    fn get(&mut self) -> &SourceMap {
        let text = self.text;
        self.map
            .get_or_insert_with(|| SourceMap::build(text, map_options()).unwrap_or_default())
    }
}

/// Turns a YAML or serde error into a located diagnostic with a hint.
pub(super) fn yaml_diagnostic(err: &YamlError, path: &str, text: &str) -> Diagnostic {
    let saphyr_loc = err.location().and_then(|l| Loc::from_saphyr(&l, text));
    let mut map = LazyMap { text, map: None };
    let raw = strip_location_suffix(&err.without_snippet().to_string());
    let inner = original(err);
    match inner {
        YamlError::Budget { breach, .. } => {
            // Point at the first alias or anchor over the limit, not at the
            // place the parser noticed (often the end of the file).
            let over = match breach {
                BudgetBreach::Aliases { .. } => nth_token(text, b'*', limits::MAX_ALIASES + 1),
                BudgetBreach::Anchors { .. } => nth_token(text, b'&', limits::MAX_ANCHORS + 1),
                _ => None,
            };
            let loc = over.map(|o| {
                let len = text[o + 1..]
                    .find(|c: char| c.is_whitespace() || matches!(c, ',' | ']' | '}'))
                    .map_or(text.len() - o, |l| l + 1);
                loc_at(text, o, len)
            });
            budget_diagnostic(breach, &raw).at(loc.or(saphyr_loc))
        }
        YamlError::UnsupportedTag { tag, .. } => {
            Diagnostic::error(path, format!("the YAML tag `{tag}` is not supported"))
                .expected("a value without a tag")
                .hint("ferrovia reads numbers, expressions, names, lists and mappings: remove the tag (an unknown tag would otherwise turn the value into null and drop it)")
                .at(tag_loc(text, tag, saphyr_loc).or_else(|| map.get().locate(path)))
        }
        YamlError::AliasReplayLimitExceeded { .. }
        | YamlError::AliasExpansionLimitExceeded { .. }
        | YamlError::AliasReplayStackDepthExceeded { .. }
        | YamlError::AliasReplayCounterOverflow { .. } => Diagnostic::error(
            path,
            format!(
                "YAML aliases expand to more than {} values: alias-expansion limit (MAX_REPLAYED_EVENTS) exceeded",
                limits::MAX_REPLAYED_EVENTS
            ),
        )
        .expected("a model without alias bombs")
        .hint(ALIAS_HINT)
        .at(saphyr_loc),
        YamlError::NonFiniteFloat { value, .. } => {
            Diagnostic::error(path, format!("`{value}` is not a finite number"))
                .expected("a finite number")
                .hint("NaN and infinity are not valid model values: write a number or an expression of parameters")
                .at(saphyr_loc.or_else(|| map.get().locate(path)))
        }
        YamlError::SerdeUnknownField { field, expected, .. } => unknown_key(field, expected, path, &mut map, saphyr_loc),
        YamlError::SerdeMissingField { field, .. } => missing_key(field, path, &mut map, saphyr_loc),
        YamlError::SerdeUnknownVariant { variant, expected, .. } => {
            unknown_variant(variant, expected, path, &mut map, saphyr_loc)
        }
        YamlError::Unexpected { expected, .. } => {
            let want = match *expected {
                "sequence start" => "a list",
                "mapping start" => "a mapping",
                other => other,
            };
            let loc = saphyr_loc.or_else(|| map.get().locate(path));
            let found = loc.map_or_else(|| "something else".to_string(), |l| found_at(text, l.offset));
            if path.is_empty() && want == "a mapping" {
                return Diagnostic::error("", format!("a model file is a mapping of keys, found {found}"))
                    .expected("keys such as `version: 1` and `name: ...` at the start of the lines")
                    .hint("start from a model in models/, e.g. models/two-axle-wagon.yaml")
                    .at(loc);
            }
            let hint = match want {
                "a list" => "write a YAML list: `[a, b, c]` or one `- item` per line",
                "a mapping" => "write `key: value` pairs, e.g. `{ kind: map, z: z }` or one `key: value` per line",
                _ => SCHEMA_HINT,
            };
            Diagnostic::error(path, format!("expected {want}, found {found}")).expected(want).hint(hint).at(loc)
        }
        YamlError::SerdeInvalidType { unexpected, expected, .. } => {
            let loc = map.get().locate(path).or(saphyr_loc);
            Diagnostic::error(path, format!("expected {expected}, found {unexpected}"))
                .expected(expected.clone())
                .hint(SCHEMA_HINT)
                .at(loc)
        }
        YamlError::ExternalMessage { source, msg, .. } if matches!(**source, ExternalMessageSource::Parser(_)) => {
            syntax_diagnostic(msg, path, text, saphyr_loc)
        }
        YamlError::Eof { .. } => syntax_diagnostic("the file ends in the middle of a value", path, text, saphyr_loc),
        YamlError::DuplicateMappingKey { key, .. } => {
            let within = if path.is_empty() { "at the top level of the model".to_string() } else { format!("in {}", describe(path, &mut map)) };
            let key = key.as_deref().map_or_else(|| "a key".to_string(), |k| format!("the key `{k}`"));
            Diagnostic::error(path, format!("{key} appears twice {within}"))
                .expected("each key once")
                .hint("remove one of them: ferrovia refuses duplicate keys so that no value is silently dropped")
                .at(saphyr_loc)
        }
        YamlError::MultipleDocuments { .. } => Diagnostic::error("", "the file holds more than one YAML document")
            .expected("one model per file")
            .hint("remove the `---` line and what follows, or move it to its own file")
            .at(saphyr_loc),
        _ => other_diagnostic(&raw, path, text, &mut map, saphyr_loc),
    }
}

const SCHEMA_HINT: &str = "see schemas/model.schema.json for the expected shape; editors with a YAML language server complete keys from it";

const ALIAS_HINT: &str = "this looks like an alias bomb (\"billion laughs\"): anchors `&a` whose aliases `*a` \
     repeat other aliases. ferrovia refuses it to bound memory and time; write the values out, or use templates";

pub(super) fn budget_diagnostic(breach: &BudgetBreach, raw: &str) -> Diagnostic {
    let bounded = "ferrovia refuses such files to bound memory and time";
    let (message, hint) = match breach {
        BudgetBreach::Depth { .. } => (
            format!(
                "the YAML nests lists and mappings deeper than {} levels: depth limit (MAX_DEPTH) exceeded",
                limits::MAX_DEPTH
            ),
            format!("a model nests at most about 7 levels; {bounded}"),
        ),
        BudgetBreach::Nodes { .. } | BudgetBreach::Events { .. } => (
            format!(
                "the model has more than {} YAML values: size limit (MAX_NODES) exceeded",
                limits::MAX_NODES
            ),
            format!(
                "tables hold at most {} entries (MAX_TABLE_ENTRIES); larger data such as measured track profiles belongs in CSV files (`kind: measured`)",
                limits::MAX_TABLE_ENTRIES
            ),
        ),
        BudgetBreach::Aliases { .. } => (
            format!(
                "the model uses more than {} YAML aliases `*name`: alias limit (MAX_ALIASES) exceeded",
                limits::MAX_ALIASES
            ),
            ALIAS_HINT.to_string(),
        ),
        BudgetBreach::Anchors { .. } => (
            format!(
                "the model defines more than {} YAML anchors `&name`: anchor limit (MAX_ANCHORS) exceeded",
                limits::MAX_ANCHORS
            ),
            format!("use templates for repeated parts; {bounded}"),
        ),
        BudgetBreach::AliasAnchorRatio { aliases, anchors } => (
            format!("{aliases} YAML aliases for {anchors} anchors: alias-expansion limit exceeded"),
            ALIAS_HINT.to_string(),
        ),
        BudgetBreach::ScalarBytes { .. } => (
            format!(
                "the text values of the model exceed {} bytes: size limit (MAX_FILE_BYTES) exceeded",
                limits::MAX_FILE_BYTES
            ),
            "large data belongs in CSV files referenced by the model".to_string(),
        ),
        BudgetBreach::Documents { .. } => (
            "the file holds too many YAML documents".to_string(),
            "one model per file: remove the `---` lines".to_string(),
        ),
        _ => (
            format!("the model exceeds a YAML budget: {raw}"),
            bounded.to_string(),
        ),
    };
    Diagnostic::error("", message).hint(hint)
}

/// What the user wrote at a location, for "found ..." in messages.
pub(super) fn found_at(text: &str, offset: usize) -> String {
    let rest = text.get(offset..).unwrap_or_default();
    let line = rest.lines().next().unwrap_or_default();
    let line = line.split(" #").next().unwrap_or_default().trim();
    let token = line
        .split([',', '}', ']'])
        .next()
        .unwrap_or_default()
        .trim();
    match line.chars().next() {
        None => "nothing".into(),
        Some('[') => "a list".into(),
        Some('{') => "a mapping".into(),
        Some('-') if line == "-" || line.starts_with("- ") => "a list".into(),
        _ if line.contains(": ") || line.ends_with(':') => "a mapping".into(),
        _ => {
            let shown: String = token.chars().take(40).collect();
            let more = if token.chars().count() > 40 {
                "..."
            } else {
                ""
            };
            format!("`{shown}{more}`")
        }
    }
}

/// `bodies[1]` -> "body `axle`", for messages; the name is read from the text.
pub(super) fn describe(path: &str, map: &mut LazyMap) -> String {
    let text = map.text;
    let name = map
        .get()
        .scalar_text(&format!("{path}.name"), text)
        .map(str::to_string);
    let last = path.rsplit('.').next().unwrap_or_default();
    let named = |what: &str| match &name {
        Some(n) => format!("{what} `{n}`"),
        None => format!("`{path}`"),
    };
    if path.is_empty() {
        "the model".into()
    } else if last.starts_with("bodies[") {
        named("body")
    } else if last.starts_with("elements[") {
        named("element")
    } else if last.starts_with("instances[") {
        named("instance")
    } else if last == "joint" {
        let body = crate::source::parent_path(path).unwrap_or_default();
        match map.get().scalar_text(&format!("{body}.name"), text) {
            Some(n) => format!("the joint of body `{n}`"),
            None => format!("`{path}`"),
        }
    } else if let Some(f) = path.strip_prefix("functions.").filter(|f| !f.contains('.')) {
        format!("function `{f}`")
    } else {
        format!("`{path}`")
    }
}

pub(super) fn unknown_key(
    field: &str,
    expected: &[&str],
    path: &str,
    map: &mut LazyMap,
    saphyr_loc: Option<Loc>,
) -> Diagnostic {
    // The path may or may not already end with the unknown key.
    let (parent, key_path) = if path == field || path.ends_with(&format!(".{field}")) {
        (
            crate::source::parent_path(path)
                .unwrap_or_default()
                .to_string(),
            path.to_string(),
        )
    } else if path.is_empty() {
        (String::new(), field.to_string())
    } else {
        (path.to_string(), format!("{path}.{field}"))
    };
    let mut allowed: Vec<String> = Vec::new();
    // Keys that serde handles outside the struct: the element name (flattened)
    // and the `kind` tag of kinds.
    let is_element = parent
        .rsplit('.')
        .next()
        .is_some_and(|s| s.starts_with("elements["));
    if is_element {
        allowed.push("name".into());
    }
    if is_element || map.get().contains(&format!("{parent}.kind")) {
        allowed.push("kind".into());
    }
    for e in expected {
        if !allowed.iter().any(|a| a == e) {
            allowed.push(e.to_string());
        }
    }
    let loc = map.get().locate_key(&key_path).or(saphyr_loc);
    let within = if parent.is_empty() {
        "at the top level of the model".to_string()
    } else {
        format!("in {}", describe(&parent, map))
    };
    let suggestion = closest(field, allowed.iter().map(String::as_str));
    let list = allowed
        .iter()
        .map(|s| format!("`{s}`"))
        .collect::<Vec<_>>()
        .join(", ");
    let hint = match suggestion {
        Some(s) => format!("did you mean `{s}`? allowed keys here: {list}"),
        None if allowed.is_empty() => "remove this key".to_string(),
        None => format!("allowed keys here: {list}"),
    };
    Diagnostic::error(key_path, format!("unknown key `{field}` {within}"))
        .expected("a known key")
        .hint(hint)
        .at(loc)
}

pub(super) fn missing_key(
    field: &str,
    path: &str,
    map: &mut LazyMap,
    saphyr_loc: Option<Loc>,
) -> Diagnostic {
    let within = describe(path, map);
    let loc = map.get().locate(path).or(saphyr_loc);
    let hint = match field {
        "joint" => "every body needs a joint: how it moves relative to the track frame, e.g. \
                    `joint: { kind: map, z: zk }`, or `joint: { kind: fixed }`"
            .to_string(),
        "mass" => "give the mass in kg: a number or a parameter, e.g. `mass: m_axle`".to_string(),
        "version" => "start the file with `version: 1`".to_string(),
        "kind" => "say which kind this is, e.g. `kind: spring_damper`; the schema lists the kinds"
            .to_string(),
        "name" => "give it a unique `name`: it is used in outputs and references".to_string(),
        f => format!(
            "add `{f}: ...`; the schema in schemas/model.schema.json lists the keys each part needs"
        ),
    };
    Diagnostic::error(path, format!("{within} has no `{field}`"))
        .expected(format!("the key `{field}`"))
        .hint(hint)
        .at(loc)
}

pub(super) fn unknown_variant(
    variant: &str,
    expected: &[&str],
    path: &str,
    map: &mut LazyMap,
    saphyr_loc: Option<Loc>,
) -> Diagnostic {
    // Internally tagged kinds report the tag's path, flattened ones (elements) their parent.
    let path = if !path.ends_with(".kind") && map.get().contains(&format!("{path}.kind")) {
        format!("{path}.kind")
    } else {
        path.to_string()
    };
    let last = path.rsplit('.').next().unwrap_or_default();
    let what = match last {
        "kind" => {
            let owner = crate::source::parent_path(&path).unwrap_or_default();
            let owner_last = owner.rsplit('.').next().unwrap_or_default();
            if owner_last == "joint" {
                "joint kind"
            } else if owner_last.starts_with("elements[") {
                "element kind"
            } else if owner_last == "regularisation" {
                "regularisation kind"
            } else if owner.starts_with("functions.") {
                "function kind"
            } else {
                "kind"
            }
        }
        "axis" => "axis",
        "side" => "side",
        "law" => "law",
        _ => "value",
    };
    let list = expected
        .iter()
        .map(|s| format!("`{s}`"))
        .collect::<Vec<_>>()
        .join(", ");
    let hint = match closest(variant, expected.iter().copied()) {
        Some(s) => format!("did you mean `{s}`? {what}s: {list}"),
        None => format!("{what}s: {list}"),
    };
    let loc = map.get().locate(&path).or(saphyr_loc);
    Diagnostic::error(path.clone(), format!("unknown {what} `{variant}`"))
        .expected(format!("one of {list}"))
        .hint(hint)
        .at(loc)
}

pub(super) fn other_diagnostic(
    raw: &str,
    path: &str,
    text: &str,
    map: &mut LazyMap,
    saphyr_loc: Option<Loc>,
) -> Diagnostic {
    // Elements, joints and functions are read through a buffer (flattened or
    // `kind`-tagged), which loses the path below them: find the culprit.
    let refined = if raw.contains("untagged enum Attachment") {
        find_bad_attachment(path, map.get())
    } else if raw.contains("untagged enum Value") {
        find_bad_value(path, map.get())
    } else {
        None
    };
    let path = refined.as_deref().unwrap_or(path);
    let loc = map.get().locate(path).or(saphyr_loc);
    let found = loc.map_or_else(
        || "something else".to_string(),
        |l| found_at(text, l.offset),
    );
    let d = Diagnostic::error(path, raw.to_string()).at(loc);
    if let Some(ty) = ["u8", "u32", "u64", "i64", "f64"]
        .iter()
        .find(|t| raw == format!("invalid {t}"))
    {
        let what = if *ty == "f64" {
            "a number"
        } else {
            "a whole number"
        };
        Diagnostic {
            message: format!("expected {what}, found {found}"),
            ..d
        }
        .expected(what)
        .hint(if path == "version" {
            "write `version: 1`"
        } else {
            "write the number in digits, e.g. `1`"
        })
    } else if let Some(rest) = raw.strip_prefix("invalid length ") {
        let n = rest.split(',').next().unwrap_or("?");
        Diagnostic {
            message: format!("expected three components [x, y, z], found {n}"),
            ..d
        }
        .expected("[x, y, z]")
        .hint("positions, offsets, axes and vector stiffnesses have three components in track axes: x forward, y left, z up")
    } else if raw.contains("untagged enum Value") {
        Diagnostic {
            message: format!("expected a number or an expression, found {found}"),
            ..d
        }
        .expected("a number or an expression")
        .hint("write a number (`22000`) or an expression of parameters (`l2/(l1+l2)`)")
    } else if raw.contains("untagged enum Attachment") {
        Diagnostic {
            message: format!("expected a body name or a point of a body, found {found}"),
            ..d
        }
        .expected("`BODY`, `ground` or `{ body: BODY, at: POINT }`")
        .hint(
            "`at` is a named point of the body or an offset `[x, y, z]` from its centre of gravity",
        )
    } else if raw.contains("untagged enum PointAt") {
        Diagnostic {
            message: format!("expected a point name or an offset [x, y, z], found {found}"),
            ..d
        }
        .expected("a named point of the body or `[x, y, z]`")
        .hint("named points are listed under the body's `points:`")
    } else if raw.contains("invalid length") {
        d.hint("vectors have three components `[x, y, z]`")
    } else {
        d.hint(SCHEMA_HINT)
    }
}

/// Keys whose value is one number or expression, and keys whose value is a list of them.
const SCALAR_KEYS: &[&str] = &[
    "mass",
    "x",
    "y",
    "z",
    "rx",
    "ry",
    "rz",
    "ixx",
    "iyy",
    "izz",
    "ixy",
    "ixz",
    "iyz",
    "c1",
    "c2",
    "v0",
    "slack",
    "knee",
    "k1",
    "k2",
    "g",
    "initial_penetration",
    "normal_force",
    "radius",
    "delta",
    "force",
    "coefficient",
    "v_eps",
    "amplitude",
    "wavelength",
    "phase",
    "mu",
    "mu_s",
    "mu_k",
    "alpha",
    "count",
    "scale",
    "from",
    "to",
];
const VECTOR_KEYS: &[&str] = &[
    "stiffness",
    "damping",
    "preload",
    "bearing",
    "total",
    "axis",
    "cg",
    "offset",
    "gravity",
];

pub(super) fn last_key(path: &str) -> &str {
    path.rsplit('.').next().unwrap_or_default()
}

/// Below `path`, the first value where a number or expression was expected
/// but a list or mapping was written.
pub(super) fn find_bad_value(path: &str, map: &SourceMap) -> Option<String> {
    for child in map.children(path) {
        let key = last_key(&child);
        if SCALAR_KEYS.contains(&key) && !map.children(&child).is_empty() {
            return Some(child);
        }
        let nested = || {
            map.children(&child)
                .into_iter()
                .find(|c| !map.children(c).is_empty())
        };
        if VECTOR_KEYS.contains(&key) || key == "regularisation" {
            let bad = nested();
            if bad.is_some() {
                return bad;
            }
        }
    }
    None
}

/// Below `path`, the first attachment that is neither `BODY` nor `{ body, at }`.
pub(super) fn find_bad_attachment(path: &str, map: &SourceMap) -> Option<String> {
    map.children(path).into_iter().find(|child| {
        if !["first", "second", "wheel", "carrier", "at"].contains(&last_key(child)) {
            return false;
        }
        let keys = map.children(child);
        if keys.is_empty() {
            return false;
        }
        let point_ok = |p: &String| {
            let items = map.children(p);
            items.is_empty()
                || (items.len() == 3
                    && items
                        .iter()
                        .all(|i| i.ends_with(']') && map.children(i).is_empty()))
        };
        !keys.iter().all(|k| {
            let k_last = last_key(k);
            k_last == "body" && map.children(k).is_empty() || k_last == "at" && point_ok(k)
        })
    })
}
