//! Finding the line of a field in a TOML document, for error messages.

use toml::de::{DeTable, DeValue};

/// The 1-based line of the value at `path` (for example `objects[2].size_m[1]`) in the TOML
/// `text`, or of the deepest part of the path that exists.
///
/// ```
/// let text = "a = 1\n[[objects]]\nname = 'x'\n[[objects]]\nsize_m = [1, 2,\n  -3]\n";
/// assert_eq!(scenarios::line_of(text, "objects[1].size_m[2]"), Some(6));
/// assert_eq!(scenarios::line_of(text, "objects[0].name"), Some(3));
/// assert_eq!(scenarios::line_of(text, "objects[0].missing"), Some(2));
/// ```
pub fn line_of(text: &str, path: &str) -> Option<usize> {
    let doc = DeTable::parse(text).ok()?;
    let mut best: Option<usize> = None;
    let mut table: Option<&DeTable> = Some(doc.get_ref());
    let mut value: Option<&toml::Spanned<DeValue>> = None;
    for segment in path.split('.') {
        let (key, indices) = split_indices(segment);
        let t = match (table, value) {
            (Some(t), _) => t,
            (None, Some(v)) => match v.get_ref() {
                DeValue::Table(t) => t,
                _ => break,
            },
            _ => break,
        };
        let Some((k, v)) = t.iter().find(|(k, _)| k.get_ref() == key) else {
            break;
        };
        let mut current = v;
        best = Some(if current.span().is_empty() {
            k.span().start
        } else {
            current.span().start
        });
        let mut ok = true;
        for i in indices {
            match current.get_ref() {
                DeValue::Array(items) if i < items.len() => {
                    current = &items[i];
                    best = Some(current.span().start);
                }
                _ => {
                    ok = false;
                    break;
                }
            }
        }
        if !ok {
            break;
        }
        table = None;
        value = Some(current);
    }
    best.map(|offset| line_at(text, offset))
}

/// The 1-based line of a byte offset.
pub(crate) fn line_at(text: &str, offset: usize) -> usize {
    text.as_bytes()[..offset.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

fn split_indices(segment: &str) -> (&str, Vec<usize>) {
    let key_end = segment.find('[').unwrap_or(segment.len());
    let key = &segment[..key_end];
    let indices = segment[key_end..]
        .split(['[', ']'])
        .filter(|s| !s.is_empty())
        .filter_map(|s| s.parse().ok())
        .collect();
    (key, indices)
}
