//! The bad-input corpus (`tests/bad_inputs/`, cases in `cases.toml`): malformed and hostile
//! files and values of every class issue 22 names (memory, NaN/inf, unbounded work, bad
//! values, formats, unclear messages), each run through the command that reads it.

mod common;

use common::{files_under, smokebench, stderr, temp_dir};
use serde::Deserialize;
use std::path::Path;

#[derive(Deserialize)]
struct Cases {
    case: Vec<Case>,
}

#[derive(Deserialize)]
struct Case {
    name: String,
    class: String,
    args: Vec<String>,
    expect: Vec<String>,
}

fn corpus() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/bad_inputs"))
}

fn cases() -> Vec<Case> {
    let text = std::fs::read_to_string(corpus().join("cases.toml")).expect("cases.toml");
    toml::from_str::<Cases>(&text).expect("cases.toml parses").case
}

/// Property: every case fails cleanly: a non-zero exit that is neither a panic (101) nor a
/// signal (an abort), exactly one line on standard error, starting `error:` and naming what
/// the case expects (the file, and the line, field or pixel), and nothing written under its
/// output path. Every failing case is listed, not only the first.
#[test]
fn every_bad_input_fails_with_one_line_and_writes_nothing() {
    let scratch = temp_dir("bad-inputs", "all");
    let dir = corpus().display().to_string();
    let mut failures = Vec::new();
    for case in cases() {
        let out = scratch.join(&case.name);
        let out_text = out.display().to_string();
        let args: Vec<String> = case
            .args
            .iter()
            .map(|a| a.replace("{dir}", &dir).replace("{out}", &out_text))
            .collect();
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = smokebench(&refs);
        let err = stderr(&o);
        let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
        let mut wrong = Vec::new();
        match o.status.code() {
            None => wrong.push("killed by a signal (abort?)".to_string()),
            Some(0) => wrong.push("exit 0".to_string()),
            Some(101) => wrong.push("panicked (exit 101)".to_string()),
            Some(_) => {}
        }
        if lines.len() != 1 || !lines[0].starts_with("error:") {
            wrong.push(format!("{} lines on stderr, not one `error:` line", lines.len()));
        }
        for e in &case.expect {
            if !err.contains(e.as_str()) {
                wrong.push(format!("does not say {e:?}"));
            }
        }
        if err.len() > 600 {
            wrong.push(format!("a {}-byte message", err.len()));
        }
        let written = files_under(&out);
        if !written.is_empty() {
            wrong.push(format!("wrote {written:?}"));
        }
        if !wrong.is_empty() {
            failures.push(format!(
                "{} ({}): {}\n    stderr: {}",
                case.name,
                case.class,
                wrong.join("; "),
                err.trim()
            ));
        }
    }
    let _ = std::fs::remove_dir_all(&scratch);
    assert!(
        failures.is_empty(),
        "{} cases failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// Property: the corpus is what the issue asks for: at least 50 bad input files, each used by
/// a case, and every defect class represented.
#[test]
fn the_corpus_covers_every_class_with_at_least_fifty_files() {
    let all = cases();
    let mut files: Vec<String> = files_under(corpus())
        .into_iter()
        .filter(|p| !p.starts_with(corpus().join("good")))
        .map(|p| {
            p.strip_prefix(corpus())
                .map(|r| r.display().to_string())
                .unwrap_or_default()
        })
        .filter(|p| {
            !(matches!(p.as_str(), "cases.toml" | "make.py" | "scene.toml.in")
                || p.starts_with("scenario/") && p.ends_with(".csv"))
        })
        .collect();
    files.sort();
    assert!(files.len() >= 50, "only {} bad input files", files.len());
    for f in &files {
        assert!(
            all.iter().any(|c| c.args.iter().any(|a| a.ends_with(f.as_str()))),
            "{f} is used by no case"
        );
    }
    for class in ["memory", "nan", "work", "value", "format", "message"] {
        assert!(all.iter().any(|c| c.class == class), "no case of class {class}");
    }
}

/// Runs `smokebench args` with its address space limited to 2 GiB (`ulimit -v`, so an
/// allocation past it fails instead of being served from swap or overcommit).
fn smokebench_within_2_gib(args: &[String]) -> std::process::Output {
    std::process::Command::new("sh")
        .arg("-c")
        .arg("ulimit -v 2097152 && exec \"$@\"")
        .arg("sh")
        .arg(env!("CARGO_BIN_EXE_smokebench"))
        .args(args)
        .output()
        .expect("sh runs")
}

/// Property: under a 2 GiB address-space limit the worst inputs of the corpus (the memory
/// class: images and clouds whose headers claim billions of pixels or vertices, a camera of
/// 10^10 pixels, a scene time that would record a heating history without end) still fail with
/// their one-line error rather than an abort, and a full-size render of the hallway (every
/// camera and LIDAR of the large-scale test) completes within the limit.
#[test]
fn the_worst_inputs_fail_cleanly_within_2_gib() {
    let scratch = temp_dir("bad-inputs", "as-limit");
    let dir = corpus().display().to_string();
    let mut failures = Vec::new();
    let memory: Vec<Case> = cases().into_iter().filter(|c| c.class == "memory").collect();
    assert!(memory.len() >= 5, "{} memory cases", memory.len());
    for case in &memory {
        let out = scratch.join(&case.name).display().to_string();
        let args: Vec<String> = case
            .args
            .iter()
            .map(|a| a.replace("{dir}", &dir).replace("{out}", &out))
            .collect();
        let o = smokebench_within_2_gib(&args);
        let err = stderr(&o);
        if o.status.code().is_none_or(|c| c == 0 || c == 101) || !err.starts_with("error:") {
            failures.push(format!("{}: {:?} {}", case.name, o.status, err.trim()));
        }
    }
    let out = scratch.join("render").display().to_string();
    let o = smokebench_within_2_gib(&["render".into(), "hallway-large-scale".into(), "--out".into(), out]);
    if !o.status.success() {
        failures.push(format!(
            "render of the hallway: {:?} {}",
            o.status,
            stderr(&o).trim()
        ));
    }
    let _ = std::fs::remove_dir_all(&scratch);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
