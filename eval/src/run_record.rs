//! The `run.toml` of a result folder, read once for every command that checks where a result
//! came from (`merge`, `merge --missing`, the replicates' join, `sensitivity`'s merge).
//!
//! Every result folder records the experiment (or `suite`, or `replicates`), the seed, the scale
//! and, for a shard, `shard = "K/N"`; the readers differ only in which fields they require.

use crate::{EvalError, Scale};
use std::path::{Path, PathBuf};

/// A result folder's `run.toml`, parsed.
///
/// ```
/// let dir = std::env::temp_dir().join(format!("run-record-doc-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// std::fs::write(dir.join("run.toml"), "experiment = \"ch4-hallway\"\nseed = 3\nscale = \"quick\"\n").unwrap();
/// let run = eval::run_record::RunRecord::read(&dir).unwrap();
/// assert_eq!(run.experiment().unwrap(), "ch4-hallway");
/// assert_eq!(run.seed().unwrap(), 3);
/// assert_eq!(run.scale().unwrap(), eval::Scale::Quick);
/// assert_eq!(run.shard(), None);
/// std::fs::remove_dir_all(&dir).unwrap();
/// ```
#[derive(Clone, Debug)]
pub struct RunRecord {
    path: PathBuf,
    table: toml::Table,
}

impl RunRecord {
    /// Reads `dir/run.toml`; an unreadable or malformed file is an error naming it.
    pub fn read(dir: &Path) -> Result<Self, EvalError> {
        let path = dir.join("run.toml");
        let text = std::fs::read_to_string(&path).map_err(|e| EvalError::io(&path, e))?;
        let table = toml::from_str(&text).map_err(|e| EvalError::data(&path, e.message()))?;
        Ok(Self { path, table })
    }

    /// The file read (`dir/run.toml`).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Every field, as written.
    pub fn table(&self) -> &toml::Table {
        &self.table
    }

    /// Field `key` as text (a string as it is, any other value as TOML writes it; empty when
    /// absent), for comparing runs field by field.
    pub fn text(&self, key: &str) -> String {
        match self.table.get(key) {
            Some(toml::Value::String(s)) => s.clone(),
            Some(v) => v.to_string(),
            None => String::new(),
        }
    }

    /// The string field `key`, if the file has one.
    pub fn str(&self, key: &str) -> Option<&str> {
        self.table.get(key).and_then(|v| v.as_str())
    }

    /// The experiment id (`suite` or `replicates` for those folders).
    pub fn experiment(&self) -> Result<&str, EvalError> {
        self.str("experiment")
            .ok_or_else(|| EvalError::data(&self.path, "no experiment"))
    }

    /// The experiment seed.
    pub fn seed(&self) -> Result<u64, EvalError> {
        match self.table.get("seed") {
            Some(toml::Value::Integer(i)) if *i >= 0 => Ok(*i as u64),
            _ => Err(EvalError::data(&self.path, "no seed")),
        }
    }

    /// The scale the run was made at.
    pub fn scale(&self) -> Result<Scale, EvalError> {
        match self.str("scale") {
            Some("quick") => Ok(Scale::Quick),
            Some("default") => Ok(Scale::Default),
            Some("full") => Ok(Scale::Full),
            _ => Err(EvalError::data(&self.path, "no scale")),
        }
    }

    /// The shard `(K, N)` of a sharded run; `None` for a whole run or a field that is not `K/N`.
    pub fn shard(&self) -> Option<(usize, usize)> {
        let (k, n) = self.str("shard")?.split_once('/')?;
        Some((k.parse().ok()?, n.parse().ok()?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(text: &str) -> Result<RunRecord, EvalError> {
        let dir = std::env::temp_dir().join(format!(
            "run-record-{}-{}",
            std::process::id(),
            crate::output::unique_suffix()
        ));
        std::fs::create_dir_all(&dir).map_err(|e| EvalError::io(&dir, e))?;
        std::fs::write(dir.join("run.toml"), text).map_err(|e| EvalError::io(&dir, e))?;
        let r = RunRecord::read(&dir);
        let _ = std::fs::remove_dir_all(&dir);
        r
    }

    /// Property: the fields a run records are read back typed; a missing or malformed field is
    /// an error naming run.toml, and `text` gives every field comparable text.
    #[test]
    fn fields_are_read_and_checked() {
        let r = record("experiment = \"suite\"\nsuite = \"hallway-density\"\nseed = 7\nscale = \"full\"\nshard = \"2/4\"\n")
            .unwrap();
        assert_eq!(r.experiment().unwrap(), "suite");
        assert_eq!(r.str("suite"), Some("hallway-density"));
        assert_eq!(r.seed().unwrap(), 7);
        assert_eq!(r.scale().unwrap(), Scale::Full);
        assert_eq!(r.shard(), Some((2, 4)));
        assert_eq!(r.text("seed"), "7");
        assert_eq!(r.text("absent"), "");
        let bad = record("experiment = \"x\"\nseed = -1\nscale = \"huge\"\nshard = \"two\"\n").unwrap();
        for e in [bad.seed().unwrap_err(), bad.scale().unwrap_err()] {
            assert!(e.to_string().contains("run.toml"), "{e}");
        }
        assert_eq!(bad.shard(), None);
        let e = record("experiment = ").unwrap_err();
        assert!(e.to_string().contains("run.toml"), "{e}");
    }
}
