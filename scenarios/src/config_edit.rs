//! Changes a user makes to an experiment's configuration: another file (`--config FILE`), a
//! key set from the command line (`--set KEY=VALUE`), a scene of their own (`--scenario FILE`).

use crate::ScenarioError;
use crate::builtin::builtin_data;
use std::path::Path;

/// One change to a configuration.
#[derive(Clone, Debug, PartialEq)]
pub enum Edit {
    /// `KEY=VALUE` from the command line: the key must exist, the value is TOML (a bare word
    /// is a string) of the key's type.
    Set(String, String),
    /// A key set to a path (a scenario file, say).
    SetPath(String, String),
    /// A table emptied (the configuration's smoke override when the user brings a scene).
    Clear(String),
}

/// The text and file name of experiment configuration `name` (`scenarios/data/experiments/
/// <name>.toml`, or `file` when given) with `edits` applied.
///
/// ```
/// use scenarios::config_edit::{Edit, edited_config};
/// let (text, _) = edited_config("ch4", None, &[Edit::Set("hallway.frames".into(), "7".into())]).unwrap();
/// assert!(text.contains("frames = 7"));
/// let e = edited_config("ch4", None, &[Edit::Set("hallway.framez".into(), "7".into())]).unwrap_err();
/// assert!(e.to_string().contains("hallway.framez"));
/// ```
pub fn edited_config(
    name: &str,
    file: Option<&Path>,
    edits: &[Edit],
) -> Result<(String, String), ScenarioError> {
    let (text, shown) = match file {
        Some(path) => {
            let shown = path.display().to_string();
            let text = std::fs::read_to_string(path)
                .map_err(|e| ScenarioError::new(&shown, None, None, format!("cannot read: {e}")))?;
            (text, shown)
        }
        None => {
            let shown = format!("scenarios/data/experiments/{name}.toml");
            let text = builtin_data(&format!("experiments/{name}.toml"))
                .ok_or_else(|| ScenarioError::new(&shown, None, None, "missing built-in file"))?;
            (text.to_string(), shown)
        }
    };
    if edits.is_empty() {
        return Ok((text, shown));
    }
    let mut table: toml::Table = toml::from_str(&text).map_err(|e| {
        ScenarioError::new(
            &shown,
            None,
            None,
            e.message().lines().next().unwrap_or("invalid TOML").to_string(),
        )
    })?;
    for edit in edits {
        apply(&mut table, edit, &shown)?;
    }
    let text = toml::to_string(&table)
        .map_err(|e| ScenarioError::new(&shown, None, None, format!("cannot write the edited file: {e}")))?;
    Ok((text, format!("{shown} (as changed on the command line)")))
}

fn apply(table: &mut toml::Table, edit: &Edit, shown: &str) -> Result<(), ScenarioError> {
    let (key, flag) = match edit {
        Edit::Set(k, _) => (k, "--set"),
        Edit::SetPath(k, _) => (k, "--scenario"),
        Edit::Clear(k) => (k, "--scenario"),
    };
    let err = |m: String| ScenarioError::new(shown, None, Some(key), format!("{flag}: {m}"));
    let parts: Vec<&str> = key.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(err("is not a dotted key like hallway.frames".into()));
    }
    let (last, parents) = parts.split_last().ok_or_else(|| err("is empty".into()))?;
    let mut t = table;
    for (i, p) in parents.iter().enumerate() {
        let keys: Vec<String> = t.keys().cloned().collect();
        t = match t.get_mut(*p) {
            Some(toml::Value::Table(inner)) => inner,
            Some(_) => return Err(err(format!("{} is not a table", parts[..=i].join(".")))),
            None => {
                return Err(err(format!(
                    "no key {} (keys there: {})",
                    parts[..=i].join("."),
                    keys.join(", ")
                )));
            }
        };
    }
    let keys: Vec<String> = t.keys().cloned().collect();
    let Some(old) = t.get(*last) else {
        return Err(err(format!("no such key (keys there: {})", keys.join(", "))));
    };
    let new = match edit {
        Edit::Clear(_) => toml::Value::Table(toml::Table::new()),
        Edit::SetPath(_, p) => toml::Value::String(p.clone()),
        Edit::Set(_, raw) => {
            let parsed = toml::from_str::<toml::Table>(&format!("v = {raw}"))
                .ok()
                .and_then(|mut t| t.remove("v"))
                .unwrap_or_else(|| toml::Value::String(raw.clone()));
            match (old, parsed) {
                (toml::Value::Float(_), toml::Value::Integer(i)) => toml::Value::Float(i as f64),
                (o, n) if std::mem::discriminant(o) == std::mem::discriminant(&n) => n,
                (o, n) => {
                    let a = |t: &str| {
                        if t.starts_with(['a', 'e', 'i', 'o', 'u']) {
                            "an"
                        } else {
                            "a"
                        }
                    };
                    let (nt, ot) = (n.type_str(), o.type_str());
                    return Err(err(format!(
                        "'{raw}' is {} {nt}, the key takes {} {ot}",
                        a(nt),
                        a(ot)
                    )));
                }
            }
        }
    };
    if let toml::Value::Float(v) = &new
        && !v.is_finite()
    {
        return Err(err(format!("{v} is not a finite number")));
    }
    t.insert(last.to_string(), new);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: keys must exist and values keep the key's type; integers widen to floats.
    #[test]
    fn edits_are_checked() {
        let set = |k: &str, v: &str| edited_config("ch4", None, &[Edit::Set(k.into(), v.into())]);
        assert!(set("fusion.cap", "1").unwrap().0.contains("cap = 1.0"));
        assert!(
            set("lwir.filter", "StereoMedFC")
                .unwrap()
                .0
                .contains("StereoMedFC")
        );
        for (k, v, needle) in [
            ("hallway.frames", "\"ten\"", "string"),
            ("nope.frames", "3", "no key nope"),
            ("hallway.frames.x", "3", "not a table"),
            ("fusion.cap", "nan", "finite"),
            ("hallway..frames", "3", "dotted"),
        ] {
            let e = set(k, v).unwrap_err().to_string();
            assert!(e.contains(needle) && e.contains(k), "{k}={v}: {e}");
        }
        let (text, _) = edited_config("ch4", None, &[Edit::Clear("hallway.smoke".into())]).unwrap();
        let t: toml::Table = toml::from_str(&text).unwrap();
        assert!(t["hallway"]["smoke"].as_table().unwrap().is_empty());
    }
}
