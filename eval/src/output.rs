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

/// Runs `write` on a fresh staging folder inside `out` (`.<tag>.partial-<pid>-<n>`, after
/// cleaning what dead processes left there), then moves everything it wrote into `out`; the
/// staging folder is removed whatever happens, so a failure leaves nothing new in `out`.
/// Returns `write`'s value and the paths moved into `out`.
pub fn staged_into<T>(
    out: &Path,
    tag: &str,
    write: impl FnOnce(&Path) -> Result<T, EvalError>,
) -> Result<(T, Vec<PathBuf>), EvalError> {
    std::fs::create_dir_all(out).map_err(|e| EvalError::io(out, e))?;
    clean_stale(out);
    let staging = out.join(format!(".{tag}.partial-{}", unique_suffix()));
    let outcome = std::fs::create_dir_all(&staging)
        .map_err(|e| EvalError::io(&staging, e))
        .and_then(|()| write(&staging))
        .and_then(|value| Ok((value, move_staged_into(&staging, out)?)));
    let _ = std::fs::remove_dir_all(&staging);
    outcome
}

/// The renames and removals of [`swap_into_place`] (a seam for tests that inject failures).
pub trait FsOps {
    /// `std::fs::rename`.
    fn rename(&self, from: &Path, to: &Path) -> std::io::Result<()>;
    /// `std::fs::remove_dir_all`.
    fn remove_dir_all(&self, dir: &Path) -> std::io::Result<()>;
}

/// The real file system.
pub struct RealFs;

impl FsOps for RealFs {
    fn rename(&self, from: &Path, to: &Path) -> std::io::Result<()> {
        std::fs::rename(from, to)
    }
    fn remove_dir_all(&self, dir: &Path) -> std::io::Result<()> {
        std::fs::remove_dir_all(dir)
    }
}

/// Moves the complete folder `staging` to `final_dir`, replacing an older result: the old one
/// is renamed aside (`.<id>.old-<pid>-<n>`), the new one renamed in, the old one removed. If
/// the new one cannot be renamed in, the old one is renamed back, so the path keeps its old
/// result; if the process dies between the two renames, the next run in the folder
/// ([`clean_stale`]) renames the old result back. A failure to remove the old result leaves
/// it aside (removed by the next run), not an error.
pub fn swap_into_place(fs: &dyn FsOps, staging: &Path, final_dir: &Path, id: &str) -> Result<(), EvalError> {
    let old = final_dir.with_file_name(format!(".{id}.old-{}", unique_suffix()));
    let had_old = final_dir.exists();
    if had_old {
        fs.rename(final_dir, &old)
            .map_err(|e| EvalError::io(final_dir, e))?;
    }
    if let Err(e) = fs.rename(staging, final_dir) {
        if had_old && let Err(back) = fs.rename(&old, final_dir) {
            return Err(EvalError::data(
                final_dir,
                format!(
                    "{e}; and the old result could not be moved back from {}: {back}",
                    old.display()
                ),
            ));
        }
        return Err(EvalError::io(final_dir, e));
    }
    if had_old {
        let _ = fs.remove_dir_all(&old);
    }
    Ok(())
}

/// The process id in a staging name `.<name>.<tag>-<pid>-<n>[...]`, for `tag` one of
/// `partial`, `old`, `tmp`.
fn staging_pid(name: &str) -> Option<(&'static str, u32)> {
    for tag in ["partial", "old", "tmp"] {
        if let Some(i) = name.rfind(&format!(".{tag}-")) {
            let rest = &name[i + tag.len() + 2..];
            let pid = rest.split('-').next()?.parse().ok()?;
            return Some((tag, pid));
        }
    }
    None
}

/// Whether process `pid` is running (Linux: `/proc/<pid>`; elsewhere every process counts as
/// running, so nothing is cleaned).
fn is_running(pid: u32) -> bool {
    if cfg!(target_os = "linux") {
        pid == std::process::id() || Path::new("/proc").join(pid.to_string()).exists()
    } else {
        true
    }
}

/// Cleans what dead processes left in `dir`: their staging folders and temporary files
/// (`.<name>.partial-<pid>-<n>`, `.<name>.tmp-<pid>-<n>`) are removed; an old result set aside
/// (`.<id>.old-<pid>-<n>`) is renamed back to `<id>` when nothing took its place (the process
/// died between the two renames of [`swap_into_place`]), else removed. Entries of running
/// processes are left alone. Best effort: errors are ignored.
pub fn clean_stale(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut names: Vec<String> = entries
        .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().to_string()))
        .filter(|n| n.starts_with('.'))
        .collect();
    names.sort();
    for name in names {
        let Some((tag, pid)) = staging_pid(&name) else {
            continue;
        };
        if is_running(pid) {
            continue;
        }
        let path = dir.join(&name);
        let remove = |p: &Path| {
            let _ = if p.is_dir() {
                std::fs::remove_dir_all(p)
            } else {
                std::fs::remove_file(p)
            };
        };
        if tag == "old" {
            // `.<id>.old-<pid>-<n>`: the result of `<id>` set aside.
            let id = name.rfind(".old-").map_or("", |i| &name[1..i]);
            let target = dir.join(id);
            if !id.is_empty() && !target.exists() && std::fs::rename(&path, &target).is_ok() {
                continue;
            }
        }
        remove(&path);
    }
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
        clean_stale(out_dir);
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
        let mut w = csv::Writer::from_path(&path).map_err(|e| EvalError::format(&path, e))?;
        w.write_record(header).map_err(|e| EvalError::format(&path, e))?;
        for row in rows {
            let fields: Vec<String> = row
                .iter()
                .map(|v| match v {
                    Some(x) if !x.is_nan() => crate::summary::format_number(*x),
                    _ => String::new(),
                })
                .collect();
            w.write_record(&fields).map_err(|e| EvalError::format(&path, e))?;
        }
        w.flush().map_err(|e| EvalError::io(&path, e))
    }

    /// Writes a CSV file of text fields.
    pub fn write_text_csv(&self, name: &str, header: &[&str], rows: &[Vec<String>]) -> Result<(), EvalError> {
        let path = self.path(name);
        let mut w = csv::Writer::from_path(&path).map_err(|e| EvalError::format(&path, e))?;
        w.write_record(header).map_err(|e| EvalError::format(&path, e))?;
        for row in rows {
            w.write_record(row).map_err(|e| EvalError::format(&path, e))?;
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
        swap_into_place(&RealFs, &self.staging, &self.final_dir, &self.id)?;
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

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;

    /// The real file system, failing its `fail_at`-th operation (0-based).
    struct FailingFs {
        fail_at: usize,
        calls: Cell<usize>,
    }

    impl FailingFs {
        fn step(&self) -> std::io::Result<()> {
            let k = self.calls.get();
            self.calls.set(k + 1);
            if k == self.fail_at {
                Err(std::io::Error::other("injected failure"))
            } else {
                Ok(())
            }
        }
    }

    impl FsOps for FailingFs {
        fn rename(&self, from: &Path, to: &Path) -> std::io::Result<()> {
            self.step()?;
            std::fs::rename(from, to)
        }
        fn remove_dir_all(&self, dir: &Path) -> std::io::Result<()> {
            self.step()?;
            std::fs::remove_dir_all(dir)
        }
    }

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("smokebench-output-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).expect("scratch");
        d
    }

    fn result(dir: &Path, content: &str) {
        std::fs::create_dir_all(dir).expect("dir");
        std::fs::write(dir.join("summary.csv"), content).expect("write");
    }

    fn content(dir: &Path) -> String {
        std::fs::read_to_string(dir.join("summary.csv")).unwrap_or_default()
    }

    /// Property: whichever step of the swap fails (setting the old result aside, renaming the
    /// new one in, removing the old one), the path holds a complete result: the old one when
    /// the new one could not be put in place, the new one otherwise.
    #[test]
    fn a_failed_swap_keeps_the_old_result_in_place() {
        for fail_at in 0..3 {
            let d = scratch(&format!("swap{fail_at}"));
            let final_dir = d.join("exp");
            result(&final_dir, "old");
            let staging = d.join(".exp.partial-1-1");
            result(&staging, "new");
            let fs = FailingFs {
                fail_at,
                calls: Cell::new(0),
            };
            let outcome = swap_into_place(&fs, &staging, &final_dir, "exp");
            match fail_at {
                0 | 1 => {
                    let e = outcome.expect_err("the swap fails").to_string();
                    assert!(e.contains("injected failure"), "{e}");
                    assert_eq!(content(&final_dir), "old", "step {fail_at}");
                }
                _ => {
                    outcome.expect("removing the old result is not an error");
                    assert_eq!(content(&final_dir), "new");
                }
            }
            let _ = std::fs::remove_dir_all(&d);
        }
        // Without an older result and without failures the new one simply moves in.
        let d = scratch("swap-new");
        result(&d.join(".exp.partial-1-2"), "new");
        swap_into_place(&RealFs, &d.join(".exp.partial-1-2"), &d.join("exp"), "exp").expect("swap");
        assert_eq!(content(&d.join("exp")), "new");
        let _ = std::fs::remove_dir_all(&d);
    }

    /// Property: what a dead process left in an output folder is cleaned by the next run: its
    /// staging folders and temporary files are removed, an old result it had set aside is
    /// renamed back when nothing took its place (and removed when something did); a running
    /// process's entries are left alone.
    #[test]
    fn stale_staging_of_dead_processes_is_cleaned() {
        let d = scratch("stale");
        // Above Linux's largest pid (2^22): no such process.
        let dead = 4_194_999u32;
        let me = std::process::id();
        result(&d.join(format!(".exp.partial-{dead}-0")), "half");
        std::fs::write(d.join(format!(".voxels.csv.tmp-{dead}-3.csv")), "x").expect("write");
        result(&d.join(format!(".lost.old-{dead}-1")), "old");
        result(&d.join("kept"), "new");
        result(&d.join(format!(".kept.old-{dead}-2")), "older");
        result(&d.join(format!(".mine.partial-{me}-0")), "running");
        clean_stale(&d);
        let mut names: Vec<String> = std::fs::read_dir(&d)
            .expect("dir")
            .map(|e| e.expect("entry").file_name().to_string_lossy().to_string())
            .collect();
        names.sort();
        if cfg!(target_os = "linux") {
            assert_eq!(
                names,
                [format!(".mine.partial-{me}-0"), "kept".into(), "lost".into()]
            );
            assert_eq!(content(&d.join("lost")), "old");
            assert_eq!(content(&d.join("kept")), "new");
        }
        let _ = std::fs::remove_dir_all(&d);
    }
}
