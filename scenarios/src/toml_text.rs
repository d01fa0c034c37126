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
    let doc = DeTable::parse(text).ok();
    if let (Some(doc), Some(span)) = (&doc, e.span())
        && offset == Some(span.start)
        && let Some((at, path)) = place_in_table(doc.get_ref(), span, &message)
    {
        return ScenarioError::new(file, Some(line_at(text, at)), Some(&path), message);
    }
    let line = offset.map(|o| line_at(text, o));
    if let (Some(doc), Some(at)) = (&doc, offset)
        && e.span().is_some_and(|s| !s.is_empty())
        && let Some(path) = path_of_value_at(doc.get_ref(), at)
    {
        return ScenarioError::new(file, line, Some(&path), message);
    }
    let key = line.and_then(|l| text.lines().nth(l - 1)).and_then(|l| {
        let (k, _) = l.split_once('=')?;
        let k = k.trim();
        (!k.is_empty() && !k.starts_with('[')).then(|| k.to_string())
    });
    ScenarioError::new(file, line, key.as_deref(), message)
}

/// Where in the table spanning bytes `span` an error the parser could place only on that
/// whole table belongs: the byte offset and dotted path of the key or value the `message`
/// names, else of the table itself. None when no table of the document `doc` spans exactly
/// `span`.
///
/// The fields of a tagged kind (an object's `shape`, a smoke's `field`, a camera's `model`)
/// reach serde as one buffered table, so the parser's span for an error among them is the
/// table's; serde's message names the key (`unknown field`), the tag's value (`unknown
/// variant`) or the value (`invalid type: string "x"`), which is found here.
fn place_in_table(doc: &DeTable, span: std::ops::Range<usize>, message: &str) -> Option<(usize, String)> {
    let mut tables = Vec::new();
    tables_of(doc, "", &mut tables);
    let (path, table, table_span) = tables.into_iter().find(|(_, _, s)| *s == span)?;
    let table_at = table_span.start;
    let mut leaves = Vec::new();
    leaves_of(table, &path, &mut leaves);
    let quoted = |prefix: &str| -> Option<String> {
        let rest = message.split_once(prefix)?.1;
        let rest = rest.strip_prefix('`')?;
        Some(rest[..rest.find('`')?].to_string())
    };
    let found = if let Some(key) = quoted("unknown field ") {
        leaves
            .iter()
            .filter(|l| l.path.rsplit('.').next() == Some(key.as_str()))
            .min_by_key(|l| l.key_at)
            .map(|l| (l.key_at, l.path.clone()))
    } else if let Some(value) = quoted("unknown variant ") {
        leaves
            .iter()
            .filter(|l| matches!(l.value, Leaf::String(ref s) if *s == value))
            .min_by_key(|l| l.value_at)
            .map(|l| (l.value_at, l.path.clone()))
    } else if let Some(unexpected) = message
        .strip_prefix("invalid type: ")
        .or_else(|| message.strip_prefix("invalid value: "))
        .and_then(|m| m.split_once(", expected"))
        .map(|(u, _)| u)
    {
        let wanted = Leaf::from_unexpected(unexpected);
        leaves
            .iter()
            .filter(|l| wanted.as_ref() == Some(&l.value))
            .min_by_key(|l| l.value_at)
            .map(|l| (l.value_at, l.path.clone()))
    } else {
        None
    };
    Some(found.unwrap_or((table_at, path)))
}

/// The dotted path of the innermost value or key of the document whose text holds byte `at`
/// (a key's value or an array element).
fn path_of_value_at(doc: &DeTable, at: usize) -> Option<String> {
    let mut leaves = Vec::new();
    leaves_of(doc, "", &mut leaves);
    leaves
        .into_iter()
        .filter_map(|l| {
            let within = |a: usize, b: usize| (a <= at && at < b).then_some(b - a);
            within(l.value_at, l.value_end)
                .or_else(|| within(l.key_at, l.key_end))
                .map(|size| (size, l.path))
        })
        .min_by_key(|(size, _)| *size)
        .map(|(_, path)| path)
}

/// A scalar TOML value as serde describes an unexpected one.
#[derive(Debug, PartialEq)]
enum Leaf {
    String(String),
    Integer(i64),
    Float(f64),
    Boolean(bool),
    Other,
}

impl Leaf {
    /// The value of serde's `Unexpected` text (`string "x"`, ``integer `5` ``, ``floating point
    /// `1.5` ``, ``boolean `true` ``); None for compound values.
    fn from_unexpected(u: &str) -> Option<Leaf> {
        let ticked = |prefix: &str| {
            u.strip_prefix(prefix)
                .and_then(|r| r.strip_prefix('`')?.strip_suffix('`'))
        };
        if let Some(s) = u.strip_prefix("string \"").and_then(|r| r.strip_suffix('"')) {
            Some(Leaf::String(s.to_string()))
        } else if let Some(i) = ticked("integer ") {
            i.parse().ok().map(Leaf::Integer)
        } else if let Some(f) = ticked("floating point ") {
            f.parse().ok().map(Leaf::Float)
        } else if let Some(b) = ticked("boolean ") {
            b.parse().ok().map(Leaf::Boolean)
        } else {
            None
        }
    }
}

/// A key of a table (at any depth) with its value.
struct Located {
    path: String,
    key_at: usize,
    key_end: usize,
    value_at: usize,
    value_end: usize,
    value: Leaf,
}

/// A table with its path and the bytes it spans.
type Spanned<'a> = (String, &'a DeTable<'a>, std::ops::Range<usize>);

/// Every table of the document (at any depth, inline ones and array elements included) with
/// its path and the bytes it spans.
fn tables_of<'a>(table: &'a DeTable<'a>, prefix: &str, out: &mut Vec<Spanned<'a>>) {
    for (key, value) in table.iter() {
        let path = join(prefix, key.get_ref());
        tables_in_value(value, &path, out);
    }
}

fn tables_in_value<'a>(value: &'a toml::Spanned<DeValue<'a>>, path: &str, out: &mut Vec<Spanned<'a>>) {
    match value.get_ref() {
        DeValue::Table(t) => {
            out.push((path.to_string(), t, value.span()));
            tables_of(t, path, out);
        }
        DeValue::Array(items) => {
            for (i, item) in items.iter().enumerate() {
                tables_in_value(item, &format!("{path}[{i}]"), out);
            }
        }
        _ => {}
    }
}

/// Every key under `table` (at any depth; array elements as `key[i]`) with its value.
fn leaves_of(table: &DeTable, prefix: &str, out: &mut Vec<Located>) {
    for (key, value) in table.iter() {
        leaves_in_value(value, &join(prefix, key.get_ref()), key.span(), out);
    }
}

fn leaves_in_value(
    value: &toml::Spanned<DeValue>,
    path: &str,
    key: std::ops::Range<usize>,
    out: &mut Vec<Located>,
) {
    let leaf = match value.get_ref() {
        DeValue::String(s) => Leaf::String(s.to_string()),
        DeValue::Integer(i) => i64::from_str_radix(&i.as_str().replace('_', ""), i.radix())
            .map(Leaf::Integer)
            .unwrap_or(Leaf::Other),
        DeValue::Float(f) => f
            .as_str()
            .replace('_', "")
            .parse()
            .map(Leaf::Float)
            .unwrap_or(Leaf::Other),
        DeValue::Boolean(b) => Leaf::Boolean(*b),
        DeValue::Datetime(_) => Leaf::Other,
        DeValue::Array(items) => {
            for (i, item) in items.iter().enumerate() {
                leaves_in_value(item, &format!("{path}[{i}]"), key.clone(), out);
            }
            Leaf::Other
        }
        DeValue::Table(t) => {
            leaves_of(t, path, out);
            Leaf::Other
        }
    };
    out.push(Located {
        path: path.to_string(),
        key_at: key.start,
        key_end: key.end,
        value_at: value.span().start,
        value_end: value.span().end,
        value: leaf,
    });
}

fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_string()
    } else {
        format!("{prefix}.{key}")
    }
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

    /// Property: an error serde reports on a whole tagged table (the fields of a kind) is placed
    /// on the key it names (unknown field, unknown variant, a wrong value's type), with the
    /// table's path; a missing field names the table; errors elsewhere keep the parser's place.
    #[test]
    fn errors_inside_a_tagged_table_are_placed_on_their_key() {
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/data/hallway-large-scale.toml"
        ))
        .expect("built-in scenario");
        // The line the edit appended to the scenario starts on.
        let first = line_at(&format!("{text}\n"), text.len() + 1);
        let at = |edit: &str| -> (String, String) {
            let e = parse::<crate::ScenarioFile>(&format!("{text}\n{edit}"), "s.toml").unwrap_err();
            (e.to_string(), e.field.unwrap_or_default())
        };
        let object = |body: &str| {
            format!("[[objects]]\nname = 'extra'\nmaterial = 'wall'\ncenter_m = [1.0, 1.0, 1.0]\n{body}")
        };
        let objects = text.matches("[[objects]]").count();
        let cases = [
            (
                object("shape = 'ball'\nradius_m = 1.0\nsize_m = [1, 2, 3]\n"),
                "size_m",
                7,
                "unknown field `size_m`",
            ),
            (object("shape = 'cone'\n"), "shape", 5, "unknown variant `cone`"),
            (
                object("shape = 'ball'\nradius_m = 'big'\n"),
                "radius_m",
                6,
                "expected f64",
            ),
            (
                object("shape = 'cylinder'\nradius_m = 1.0\nheight_m = true\n"),
                "height_m",
                7,
                "boolean",
            ),
            (object("shape = 'ball'\n"), "", 1, "missing field `radius_m`"),
        ];
        for (edit, key, line, says) in cases {
            let (e, field) = at(&edit);
            let path = if key.is_empty() {
                format!("objects[{objects}]")
            } else {
                format!("objects[{objects}].{key}")
            };
            assert_eq!(field, path, "{e}");
            assert!(
                e.starts_with(&format!("s.toml:{}: field {path}: ", first + line - 1)),
                "{e}"
            );
            assert!(e.contains(says), "{e}");
        }
        // An inline table, and a key inside a nested table of a tagged kind.
        let (e, field) = at(
            "[[stereo]]\nname = 'x'\nbaseline_m = 0.1\ncamera = { model = 'a35', width = 8, height = 8, \
             focal_length_px = 8.0, position_m = [1.0, 1.0, 1.0], look_at_m = [2.0, 1.0, 1.0], read_noise_e = 2.0 }\n",
        );
        assert_eq!(
            field,
            format!(
                "stereo[{}].camera.read_noise_e",
                text.matches("[[stereo]]").count()
            ),
            "{e}"
        );
        assert!(e.contains("unknown field `read_noise_e`"), "{e}");
        let smoke = text.replace("[smoke.turbulence]", "[smoke.turbulence]\nintensty = 0.1");
        let e = parse::<crate::ScenarioFile>(&smoke, "s.toml").unwrap_err();
        let line = smoke.lines().position(|l| l.starts_with("intensty")).unwrap() + 1;
        assert_eq!(e.field.as_deref(), Some("smoke.turbulence.intensty"), "{e}");
        assert_eq!(e.line, Some(line), "{e}");
        // A missing top-level field is not put on the first table.
        let material = "[[materials]]\nname = 'm'\nemissivity = 0.9\nreflectivity_905 = 0.5\nalbedo = 0.5\n";
        let e = parse::<crate::ScenarioFile>(material, "s.toml").unwrap_err();
        assert!(e.message.contains("missing field `name`"), "{e}");
        assert_ne!(e.field.as_deref(), Some("materials[0]"), "{e}");
    }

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
