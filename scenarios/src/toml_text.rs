//! Reading TOML text under the project's input policy: every float finite, and syntax errors
//! placed on the line the mistake is on.
//!
//! TOML has `nan` and `inf` literals. No scenario, experiment configuration, suite or
//! constants value may be one (README, "Bad input"): [`check_finite`] walks the document and
//! names the first non-finite value by file, line and field. [`parse`] is `toml::from_str` with
//! that check first and errors as [`ScenarioError`]s.
//!
//! ```
//! let e = scenarios::toml_text::check_finite("a = 1.0\n[b]\nc = [1.0, nan]\n", "x.toml").unwrap_err();
//! assert_eq!(e.to_string(), "x.toml:3: field b.c[1]: nan is not a finite number");
//! assert!(scenarios::toml_text::check_finite("a = 1e3\n", "x.toml").is_ok());
//! ```

use crate::ScenarioError;
use crate::locate::line_at;
use serde::de::DeserializeOwned;
use toml::de::{DeTable, DeValue};

/// Refuses the first `nan` or `inf` float of TOML `text` (any sign), naming its line and its
/// dotted field path. Text that does not parse as TOML passes: the parser that follows reports
/// the syntax error.
pub fn check_finite(text: &str, file: &str) -> Result<(), ScenarioError> {
    let Ok(doc) = DeTable::parse(text) else {
        return Ok(());
    };
    let mut found: Option<(String, usize, String)> = None;
    walk_table(doc.get_ref(), "", &mut found);
    match found {
        None => Ok(()),
        Some((path, offset, raw)) => Err(ScenarioError::new(
            file,
            Some(line_at(text, offset)),
            Some(&path),
            format!("{raw} is not a finite number"),
        )),
    }
}

fn walk_table(table: &DeTable, prefix: &str, found: &mut Option<(String, usize, String)>) {
    for (key, value) in table.iter() {
        if found.is_some() {
            return;
        }
        let path = if prefix.is_empty() {
            key.get_ref().to_string()
        } else {
            format!("{prefix}.{}", key.get_ref())
        };
        walk_value(value, &path, found);
    }
}

fn walk_value(value: &toml::Spanned<DeValue>, path: &str, found: &mut Option<(String, usize, String)>) {
    match value.get_ref() {
        DeValue::Float(f) => {
            let raw = f.as_str();
            let lower = raw.to_ascii_lowercase();
            if lower.contains("nan") || lower.contains("inf") {
                *found = Some((path.to_string(), value.span().start, raw.to_string()));
            }
        }
        DeValue::Array(items) => {
            for (i, item) in items.iter().enumerate() {
                if found.is_some() {
                    return;
                }
                walk_value(item, &format!("{path}[{i}]"), found);
            }
        }
        DeValue::Table(t) => walk_table(t, path, found),
        _ => {}
    }
}

/// Deserialises TOML `text` of `file` into `T` after [`check_finite`]; a syntax or type error
/// names the line and the key on it (an unclosed array the line it was opened on).
pub fn parse<T: DeserializeOwned>(text: &str, file: &str) -> Result<T, ScenarioError> {
    check_finite(text, file)?;
    toml::from_str(text).map_err(|e| syntax_error(file, text, &e))
}

/// A TOML syntax or type error, with the line and the key on it. An error inside an array
/// that was never closed (the parser notices it only at the next line's tokens) is placed on
/// the line of the unclosed `[`, with its key.
pub fn syntax_error(file: &str, text: &str, e: &toml::de::Error) -> ScenarioError {
    let mut offset = e.span().map(|s| s.start);
    let mut message = e.message().lines().next().unwrap_or("invalid TOML").to_string();
    if let Some(at) = offset
        && message.contains("array")
        && let Some(open) = unclosed_bracket_before(text, at)
        && line_at(text, open) < line_at(text, at)
    {
        message = format!(
            "unclosed array: this `[` has no `]` before line {} ({message})",
            line_at(text, at)
        );
        offset = Some(open);
    }
    let line = offset.map(|o| line_at(text, o));
    let key = line.and_then(|l| text.lines().nth(l - 1)).and_then(|l| {
        let (k, _) = l.split_once('=')?;
        let k = k.trim();
        (!k.is_empty() && !k.starts_with('[')).then(|| k.to_string())
    });
    ScenarioError::new(file, line, key.as_deref(), message)
}

/// The byte offset of the innermost `[` of a value that is still open at byte `at` of `text`
/// (strings and comments skipped; table headers `[x]` at a line's start are not values).
fn unclosed_bracket_before(text: &str, at: usize) -> Option<usize> {
    let bytes = text.as_bytes();
    let end = at.min(bytes.len());
    let mut stack: Vec<usize> = Vec::new();
    let mut i = 0;
    let mut line_start = true;
    while i < end {
        let b = bytes[i];
        match b {
            b'\n' => {
                line_start = true;
                i += 1;
                continue;
            }
            b' ' | b'\t' | b'\r' => {
                i += 1;
                continue;
            }
            b'#' => {
                while i < end && bytes[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            b'"' | b'\'' => {
                let triple = bytes.get(i..i + 3) == Some(&[b, b, b][..]);
                i += if triple { 3 } else { 1 };
                while i < end {
                    if b == b'"' && bytes[i] == b'\\' {
                        i += 2;
                        continue;
                    }
                    if triple {
                        if bytes.get(i..i + 3) == Some(&[b, b, b][..]) {
                            i += 3;
                            break;
                        }
                    } else if bytes[i] == b || bytes[i] == b'\n' {
                        i += 1;
                        break;
                    }
                    i += 1;
                }
            }
            b'[' if line_start && stack.is_empty() => {
                // A table header: skip to the end of its line.
                while i < end && bytes[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            b'[' => {
                stack.push(i);
                i += 1;
            }
            b']' => {
                stack.pop();
                i += 1;
            }
            _ => i += 1,
        }
        line_start = false;
    }
    stack.pop()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: every spelling of a non-finite float is refused with its field and line;
    /// finite floats, integers and strings containing "nan" pass.
    #[test]
    fn non_finite_floats_are_named() {
        for (text, field, line) in [
            ("x = nan\n", "x", 1),
            ("x = 1\ny = -inf\n", "y", 2),
            ("[a]\nb = { c = +nan }\n", "a.b.c", 2),
            ("[[o]]\ns = [1.0, 2.0]\n[[o]]\ns = [1.0,\n inf]\n", "o[1].s[1]", 5),
        ] {
            let e = check_finite(text, "f.toml").unwrap_err();
            assert_eq!(e.field.as_deref(), Some(field), "{text}");
            assert_eq!(e.line, Some(line), "{text}");
        }
        assert!(check_finite("name = 'nan inf'\nx = 1e308\nn = 3\n", "f.toml").is_ok());
    }

    /// Property: an array left open is reported on the line of its `[` (the parser's own span
    /// is on the next line), with its key; other errors keep the parser's line.
    #[test]
    fn an_unclosed_array_is_placed_on_its_own_line() {
        let text = "[[objects]]\nname = 'floor'\nsize_m = [13.0, 5.0, 0.1\ncenter_m = [1.0, 2.0, 3.0]\n";
        let e = parse::<toml::Table>(text, "s.toml").unwrap_err();
        assert_eq!(e.line, Some(3), "{e}");
        assert_eq!(e.field.as_deref(), Some("size_m"), "{e}");
        assert!(e.message.contains("unclosed array"), "{e}");
        // A bracket inside a string or comment does not count.
        let text = "a = 'x[' # [\nb = [1, 2\nc = 3\n";
        let e = parse::<toml::Table>(text, "s.toml").unwrap_err();
        assert_eq!(e.line, Some(2), "{e}");
        let e = parse::<toml::Table>("a = 1\nb = = 2\n", "s.toml").unwrap_err();
        assert_eq!(e.line, Some(2), "{e}");
    }
}
