//! Writing an experiment's results: staged in a temporary folder, renamed into place only when
//! everything succeeded; single files written to a temporary name, then renamed.

use crate::{EvalError, Summary};
use pipeline::Image;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Distinguishes temporary names of concurrent writers in one process.
static UNIQUE: AtomicU64 = AtomicU64::new(0);

/// A name suffix unique to this process and call (`pid-counter`).
pub(crate) fn unique_suffix() -> String {
    format!(
        "{}-{}",
        std::process::id(),
        UNIQUE.fetch_add(1, Ordering::Relaxed)
    )
}

/// Writes `path` by calling `write` on a temporary sibling, then renaming it over `path`.
pub fn atomic_write(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), EvalError>,
) -> Result<(), EvalError> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_else(|| "out".into());
    let ext = path.extension().map(|e| e.to_string_lossy().to_string());
    let tmp_name = match ext {
        // Keep the extension: some encoders choose the format from it.
        Some(ext) => format!(".{name}.tmp-{}.{ext}", unique_suffix()),
        None => format!(".{name}.tmp-{}", unique_suffix()),
    };
    let tmp = path.with_file_name(tmp_name);
    match write(&tmp) {
        Ok(()) => std::fs::rename(&tmp, path).map_err(|e| EvalError::io(path, e)),
        Err(e) => {
            std::fs::remove_file(&tmp).ok();
            Err(e)
        }
    }
}

/// Moves every entry of `staging` into `out` (in name order), replacing a folder of the same
/// name (a previous run's frame folder); the paths moved to.
pub fn move_staged_into(staging: &Path, out: &Path) -> Result<Vec<PathBuf>, EvalError> {
    let entries = std::fs::read_dir(staging).map_err(|e| EvalError::io(staging, e))?;
    let mut names: Vec<_> = entries.filter_map(|e| e.ok().map(|e| e.file_name())).collect();
    names.sort();
    let mut moved = Vec::with_capacity(names.len());
    for name in names {
        let to = out.join(&name);
        if to.is_dir() {
            std::fs::remove_dir_all(&to).map_err(|e| EvalError::io(&to, e))?;
        }
        std::fs::rename(staging.join(&name), &to).map_err(|e| EvalError::io(&to, e))?;
        moved.push(to);
    }
    Ok(moved)
}

/// The folder an experiment writes into while it runs.
pub struct ExperimentOutput {
    id: String,
    final_dir: PathBuf,
    staging: PathBuf,
    committed: bool,
    /// The experiment's metrics, written as `summary.csv` on [`ExperimentOutput::commit`].
    pub summary: Summary,
    notes: String,
}

impl ExperimentOutput {
    /// Starts the output of experiment `id` under `out_dir` (creating it).
    pub fn begin(out_dir: &Path, id: &str) -> Result<Self, EvalError> {
        std::fs::create_dir_all(out_dir).map_err(|e| EvalError::io(out_dir, e))?;
        let staging = out_dir.join(format!(".{id}.partial-{}", unique_suffix()));
        if staging.exists() {
            std::fs::remove_dir_all(&staging).map_err(|e| EvalError::io(&staging, e))?;
        }
        std::fs::create_dir_all(&staging).map_err(|e| EvalError::io(&staging, e))?;
        Ok(Self {
            id: id.to_string(),
            final_dir: out_dir.join(id),
            staging,
            committed: false,
            summary: Summary::default(),
            notes: String::new(),
        })
    }

    /// The experiment's id.
    pub fn id(&self) -> &str {
        &self.id
    }

    /// The path of a file in the (staging) output folder.
    pub fn path(&self, name: &str) -> PathBuf {
        self.staging.join(name)
    }

    /// Writes a CSV file with a header and rows of numbers (`None` and NaN as empty fields).
    pub fn write_csv(&self, name: &str, header: &[&str], rows: &[Vec<Option<f64>>]) -> Result<(), EvalError> {
        let path = self.path(name);
        let mut w = csv::Writer::from_path(&path).map_err(|e| EvalError::io(&path, e))?;
        w.write_record(header).map_err(|e| EvalError::io(&path, e))?;
        for row in rows {
            let fields: Vec<String> = row
                .iter()
                .map(|v| match v {
                    Some(x) if !x.is_nan() => crate::summary::format_number(*x),
                    _ => String::new(),
                })
                .collect();
            w.write_record(&fields).map_err(|e| EvalError::io(&path, e))?;
        }
        w.flush().map_err(|e| EvalError::io(&path, e))
    }

    /// Writes a CSV file of text fields.
    pub fn write_text_csv(&self, name: &str, header: &[&str], rows: &[Vec<String>]) -> Result<(), EvalError> {
        let path = self.path(name);
        let mut w = csv::Writer::from_path(&path).map_err(|e| EvalError::io(&path, e))?;
        w.write_record(header).map_err(|e| EvalError::io(&path, e))?;
        for row in rows {
            w.write_record(row).map_err(|e| EvalError::io(&path, e))?;
        }
        w.flush().map_err(|e| EvalError::io(&path, e))
    }

    /// Writes an 8-bit grayscale PNG.
    pub fn write_png8(&self, name: &str, image: &Image<u8>) -> Result<(), EvalError> {
        pipeline::io::write_gray8(&self.path(name), image).map_err(EvalError::from)
    }

    /// Writes a 16-bit grayscale PNG.
    pub fn write_png16(&self, name: &str, image: &Image<u16>) -> Result<(), EvalError> {
        pipeline::io::write_gray16(&self.path(name), image).map_err(EvalError::from)
    }

    /// Appends Markdown to `notes.md` (shown in REPORT.md under the experiment).
    pub fn note(&mut self, markdown: &str) {
        self.notes.push_str(markdown);
        if !markdown.ends_with('\n') {
            self.notes.push('\n');
        }
    }

    /// Writes `summary.csv` and `notes.md`, then moves the folder into place (replacing an
    /// older result of the same experiment).
    pub fn commit(mut self) -> Result<PathBuf, EvalError> {
        self.summary.write(&self.path("summary.csv"))?;
        if !self.notes.is_empty() {
            let p = self.path("notes.md");
            std::fs::write(&p, &self.notes).map_err(|e| EvalError::io(&p, e))?;
        }
        let old = self
            .final_dir
            .with_file_name(format!(".{}.old-{}", self.id, unique_suffix()));
        if self.final_dir.exists() {
            std::fs::rename(&self.final_dir, &old).map_err(|e| EvalError::io(&self.final_dir, e))?;
        }
        std::fs::rename(&self.staging, &self.final_dir).map_err(|e| EvalError::io(&self.final_dir, e))?;
        if old.exists() {
            std::fs::remove_dir_all(&old).ok();
        }
        self.committed = true;
        Ok(self.final_dir.clone())
    }
}

impl Drop for ExperimentOutput {
    fn drop(&mut self) {
        if !self.committed {
            std::fs::remove_dir_all(&self.staging).ok();
        }
    }
}
