//! YAML syntax errors located at their likely cause (an unclosed bracket,
//! a bracket in a plain value, a tag), and the byte-offset helpers they use.

use super::*;

/// A YAML syntax error, with the location moved to the likely cause where we can.
pub(super) fn syntax_diagnostic(
    msg: &str,
    path: &str,
    text: &str,
    saphyr_loc: Option<Loc>,
) -> Diagnostic {
    let msg = strip_location_suffix(msg);
    let at = saphyr_loc.map_or(text.len(), |l| l.offset);
    let noticed = saphyr_loc.map_or_else(String::new, |l| {
        format!(
            " (the parser stopped at line {}, column {}: {msg})",
            l.line, l.column
        )
    });
    if msg.contains("recursion limit") {
        return Diagnostic::error(path, format!("the YAML nests lists and mappings deeper than {} levels: depth limit (MAX_DEPTH) exceeded", limits::MAX_DEPTH))
            .hint("a model nests at most about 7 levels; ferrovia refuses such files to bound memory and time")
            .at(saphyr_loc);
    }
    if msg.contains("tab") {
        // The scanner reports the start of the token; the tab is at the start of a later line.
        let tab = text
            .get(at..)
            .and_then(|rest| {
                rest.find("\n\t")
                    .or_else(|| rest.find('\t').map(|i| i.saturating_sub(1)))
            })
            .map(|i| at + i + 1);
        let loc = tab.map(|o| loc_at(text, o, 1)).or(saphyr_loc);
        return Diagnostic::error(path, "a tab is used for indentation")
            .expected("spaces")
            .hint("YAML indents with spaces only: replace the tab with spaces (editors can be set to insert spaces)")
            .at(loc);
    }
    if let Some(open) = unclosed_bracket(text, at) {
        let loc = loc_at(text, open, 1);
        let error_line = saphyr_loc.map_or(u32::MAX, |l| l.line);
        if loc.line < error_line {
            let (bracket, close) = if text.as_bytes()[open] == b'[' {
                ("[", "]")
            } else {
                ("{", "}")
            };
            return Diagnostic::error(path, format!("`{bracket}` is never closed"))
                .expected(format!("a closing `{close}`"))
                .hint(format!(
                    "close it with `{close}`, usually on the same line{noticed}"
                ))
                .at(Some(loc));
        }
    }
    let hint = if msg.contains("mapping values are not allowed") {
        "this `key: value` is indented deeper than the line above it allows, or a plain value contains `: `: \
         align the keys of one mapping in the same column, or quote the value"
    } else if msg.contains("did not find expected key") || msg.contains("block") {
        "check the indentation: keys of one mapping start in the same column, list items `- ` too"
    } else if msg.contains("flow") || msg.contains("','") {
        if let Some(token) = bracket_in_plain_value(text, at) {
            return Diagnostic::error(path, format!("YAML syntax error: `{token}` inside `{{ }}` or `[ ]` must be quoted"))
                .expected(format!("\"{token}\""))
                .hint(format!("inside `{{ }}` and `[ ]`, the characters `{{`, `}}`, `[`, `]` and `,` end a value: write \"{token}\" in quotes"))
                .at(saphyr_loc);
        }
        "inside `{ }` and `[ ]` separate items with `,`, and quote values that contain `{`, `}`, `[`, `]`, `,` or `: `"
    } else if msg.contains("quote") || msg.contains("quoted") {
        "close the quote on the same value; inside \"...\" write \\\" for a quote"
    } else if msg.contains("cannot start any token") {
        "quote values that start with `@`, `` ` `` or `%`"
    } else {
        "check the YAML syntax here: indentation (spaces only), brackets and quotes"
    };
    Diagnostic::error(path, format!("YAML syntax error: {msg}"))
        .hint(hint)
        .at(saphyr_loc)
}

/// A plain value such as `ws{i}` around byte `at`, where a bracket follows
/// letters: the parser took the bracket as the start of a collection.
pub(super) fn bracket_in_plain_value(text: &str, at: usize) -> Option<&str> {
    let b = text.as_bytes();
    if !matches!(b.get(at), Some(b'{' | b'[')) || at == 0 || !b[at - 1].is_ascii_alphanumeric() {
        return None;
    }
    let start = text[..at]
        .rfind([' ', ':', ',', '{', '['])
        .map_or(0, |i| i + 1);
    let close = if b[at] == b'{' { '}' } else { ']' };
    let end = text[at..].find(close).map(|i| at + i + 1)?;
    let end = text[end..]
        .find([',', ' ', '}', ']', '\n'])
        .map_or(text.len(), |i| end + i);
    let token = &text[start..end];
    (!token.is_empty() && token.len() <= 80 && !token.contains('\n')).then_some(token)
}

/// Location of byte `offset` (1-based line and column).
pub(super) fn loc_at(text: &str, offset: usize, len: usize) -> Loc {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    Loc {
        line: u32::try_from(line).unwrap_or(u32::MAX),
        column: u32::try_from(column).unwrap_or(u32::MAX),
        offset,
        len,
    }
}

/// The tag as written just before the value the parser points at (the
/// parser reports the value after the tag).
pub(super) fn tag_loc(text: &str, tag: &str, value: Option<Loc>) -> Option<Loc> {
    let value = value?;
    let end = value.offset.min(text.len());
    let from = text[..end]
        .rfind('\n')
        .map_or(0, |i| i + 1)
        .max(end.saturating_sub(4096));
    let from = (from..=end).find(|&i| text.is_char_boundary(i))?;
    match text[from..end].rfind(tag) {
        Some(i) => Some(loc_at(text, from + i, tag.len())),
        None => Some(value),
    }
}

/// Byte offset of the `n`-th (1-based) alias `*name` (`marker` `*`) or
/// anchor `&name` (`&`) of the text: markers at the start of a token,
/// outside comments and quotes (`2 * m` is a plain value, not an alias).
pub(super) fn nth_token(text: &str, marker: u8, n: usize) -> Option<usize> {
    let b = text.as_bytes();
    let mut seen = 0;
    let mut prev = b'\n';
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        let token_start = matches!(prev, b'\n' | b':' | b'-' | b'?' | b'[' | b'{' | b',');
        match c {
            b'#' if i == 0 || matches!(b[i - 1], b' ' | b'\t' | b'\n') => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            b'"' | b'\'' if token_start => {
                i += 1;
                while i < b.len() && b[i] != c {
                    if c == b'"' && b[i] == b'\\' {
                        i += 1;
                    }
                    i += 1;
                }
            }
            _ if c == marker && token_start => {
                seen += 1;
                if seen == n {
                    return Some(i);
                }
            }
            _ => {}
        }
        if c == b'\n' {
            prev = b'\n';
        } else if !c.is_ascii_whitespace() {
            prev = c;
        }
        i += 1;
    }
    None
}

/// The innermost `[` or `{` before `upto` that opens a flow collection and is
/// never closed: the usual cause of errors that the parser reports later.
pub(super) fn unclosed_bracket(text: &str, upto: usize) -> Option<usize> {
    let b = text.as_bytes();
    let upto = upto.min(b.len());
    let mut stack: Vec<usize> = Vec::new();
    // Last non-blank byte, b'\n' at the start of a line.
    let mut prev = b'\n';
    let mut i = 0;
    while i < upto {
        let c = b[i];
        let token_start = matches!(prev, b'\n' | b':' | b'-' | b'?' | b'[' | b'{' | b',');
        match c {
            b'#' if i == 0 || matches!(b[i - 1], b' ' | b'\t' | b'\n') => {
                while i < upto && b[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            b'"' | b'\'' if token_start => {
                i += 1;
                while i < upto && b[i] != c {
                    if c == b'"' && b[i] == b'\\' {
                        i += 1;
                    }
                    i += 1;
                }
            }
            b'[' | b'{' if !stack.is_empty() || token_start => stack.push(i),
            b']' | b'}' if !stack.is_empty() => {
                stack.pop();
            }
            _ => {}
        }
        if c == b'\n' {
            prev = b'\n';
        } else if !c.is_ascii_whitespace() {
            prev = c;
        }
        i += 1;
    }
    stack.last().copied()
}

pub(super) fn strip_location_suffix(s: &str) -> String {
    let s = s.trim();
    if let Some(i) = s.rfind(" at line ") {
        return s[..i].to_string();
    }
    s.to_string()
}
