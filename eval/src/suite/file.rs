//! The suite file: a scene, its sensors, the smoke levels and the variants to score.

use crate::EvalError;
use pipeline::fusion::Variant;
use scenarios::{ScenarioError, line_of};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The most levels a suite may have (each is a simulated frame).
pub const MAX_LEVELS: usize = 200;

/// A suite file as written (see `scenarios/data/suites/` for examples).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SuiteFile {
    /// Suite name: the output folder `DIR/<name>/` (letters, digits, `-`, `_`).
    pub name: String,
    /// One-line description.
    #[serde(default)]
    pub description: String,
    /// A built-in scenario name, or a scenario file path relative to the suite file.
    pub scenario: String,
    /// The scenario's LIDAR: a spinning one, or a fixed scanner, whose scan is then its field
    /// of regard (truth is scored only in the voxels its beams reach).
    pub lidar: String,
    /// The scenario's LWIR stereo pair (needed by every variant but `lidar-only`).
    pub stereo: Option<String>,
    /// Scene time of each level's frame, s: the LIDAR cloud starts there and the pair is
    /// exposed half a cloud later.
    pub time_s: f64,
    /// Smoke levels as visibilities at 632.8 nm, m (with the scenario's visibility constant).
    pub visibility_m: Option<Vec<f64>>,
    /// Smoke levels as mass concentrations, mg/m^3.
    pub concentration_mg_m3: Option<Vec<f64>>,
    /// Fusion variants scored at every level (names of `smokebench fuse --variant`).
    pub variants: Vec<String>,
    /// Heights of the horizontal slices scored besides the whole space, m.
    #[serde(default)]
    pub slices_z_m: Vec<f64>,
    /// Length of each level's LIDAR cloud, s (default 5, the seed's frame).
    pub frame_s: Option<f64>,
    /// Length of the cloud with `--quick`, s (default 2).
    pub quick_frame_s: Option<f64>,
    /// Height range of the fusion space, m (default: unclipped).
    pub vertical_m: Option<[f64; 2]>,
    /// Truth free voxels lie within this distance of the LIDAR, m (default 12).
    pub truth_max_range_m: Option<f64>,
    /// The experiment configuration whose `[lwir]` and `[fusion]` tables set the stereo
    /// pre-processing and the fusion models: `ch4` (built-in, the default) or a path relative
    /// to the suite file.
    pub config: Option<String>,
    /// Override of `[lwir].match_quality_cutoff`.
    pub match_quality_cutoff: Option<f64>,
    /// Where the seed's three fusion levels are laid out from, world frame, m (default: the
    /// LIDAR's emitter): the finest (0.1 m) spans 2 m along +x from it and 2 m across in y and
    /// z about it, the others 4 and 8 m ([`pipeline::fusion::FusionSpace::seed_levels`]).
    pub space_origin_m: Option<[f64; 3]>,
}

/// How the levels are given.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LevelKind {
    /// Visibility at 632.8 nm, m.
    Visibility,
    /// Mass concentration, mg/m^3.
    Concentration,
}

impl LevelKind {
    /// The key in the suite file.
    pub fn key(self) -> &'static str {
        match self {
            LevelKind::Visibility => "visibility_m",
            LevelKind::Concentration => "concentration_mg_m3",
        }
    }
}

/// A validated suite.
#[derive(Clone, Debug, PartialEq)]
pub struct Suite {
    /// The file as read.
    pub file: SuiteFile,
    /// Where it came from (a path, or `suites/<name>.toml` for a built-in).
    pub source: String,
    /// Folder its relative paths start from (none: built-in).
    pub dir: Option<PathBuf>,
    /// How the levels are given.
    pub level_kind: LevelKind,
    /// The levels, in file order.
    pub levels: Vec<f64>,
    /// The variants, in file order.
    pub variants: Vec<Variant>,
}

/// The built-in suites: (name, TOML text).
pub fn builtin_suites() -> Vec<(&'static str, &'static str)> {
    ["hallway-density", "saffir-density", "small-scale-density"]
        .into_iter()
        .filter_map(|n| scenarios::builtin_data(&format!("suites/{n}.toml")).map(|t| (n, t)))
        .collect()
}

impl Suite {
    /// Loads a built-in suite by name, or a suite file by path.
    pub fn load(name_or_path: &str) -> Result<Self, EvalError> {
        if let Some((name, text)) = builtin_suites().into_iter().find(|(n, _)| *n == name_or_path) {
            return Self::parse(text, &format!("suites/{name}.toml"), None);
        }
        let path = Path::new(name_or_path);
        if !path.is_file() {
            let names: Vec<&str> = builtin_suites().iter().map(|(n, _)| *n).collect();
            return Err(EvalError::Usage(format!(
                "{name_or_path}: no such suite file (built-in suites: {})",
                names.join(", ")
            )));
        }
        let text = std::fs::read_to_string(path).map_err(|e| EvalError::io(path, e))?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Self::parse(&text, &path.display().to_string(), Some(dir))
    }

    /// Parses and validates a suite's TOML `text` read from `source`.
    pub fn parse(text: &str, source: &str, dir: Option<PathBuf>) -> Result<Self, EvalError> {
        let err = |field: &str, message: String| -> EvalError {
            ScenarioError::new(source, line_of(text, field), Some(field), message).into()
        };
        let file: SuiteFile = scenarios::toml_text::parse(text, source)?;
        check_name(&file, &err)?;
        if !file.time_s.is_finite() {
            return Err(err("time_s", format!("{} is not a finite number", file.time_s)));
        }
        let (level_kind, levels) = levels_of(&file, &err)?;
        let variants = variants_of(&file, &err)?;
        check_settings(&file, &err)?;
        Ok(Self {
            source: source.to_string(),
            dir,
            level_kind,
            levels,
            variants,
            file,
        })
    }

    /// A path of the suite file (scenario, config) resolved beside it; built-in names as they
    /// are.
    pub fn resolve(&self, name_or_path: &str) -> String {
        match &self.dir {
            Some(dir) if Path::new(name_or_path).is_relative() && dir.join(name_or_path).is_file() => {
                dir.join(name_or_path).display().to_string()
            }
            _ => name_or_path.to_string(),
        }
    }

    /// Length of each level's LIDAR cloud, s (`quick_frame_s` with `--quick`).
    pub fn frame_s(&self, quick: bool) -> f64 {
        if quick {
            self.file.quick_frame_s.unwrap_or(2.0)
        } else {
            self.file.frame_s.unwrap_or(5.0)
        }
    }

    /// The level's label in results (`30`, `1.2`...).
    pub fn level_label(v: f64) -> String {
        format!("{v}")
    }
}

/// Makes the error of a suite file's field: file, line and field, with the message.
type FieldError<'a> = dyn Fn(&str, String) -> EvalError + 'a;

/// A suite's name: 1-64 letters, digits, '-' or '_' (it names the result folder).
fn check_name(file: &SuiteFile, err: &FieldError) -> Result<(), EvalError> {
    let valid_name = !file.name.is_empty()
        && file.name.len() <= 64
        && file
            .name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
    if !valid_name {
        return Err(err(
            "name",
            format!("'{}' must be 1-64 letters, digits, '-' or '_'", file.name),
        ));
    }
    Ok(())
}

/// The suite's smoke levels and their kind: exactly one of `visibility_m` (positive) and
/// `concentration_mg_m3` (non-negative), 1 to `MAX_LEVELS` of them, none twice.
fn levels_of(file: &SuiteFile, err: &FieldError) -> Result<(LevelKind, Vec<f64>), EvalError> {
    let (level_kind, levels) = match (&file.visibility_m, &file.concentration_mg_m3) {
        (Some(v), None) => (LevelKind::Visibility, v.clone()),
        (None, Some(c)) => (LevelKind::Concentration, c.clone()),
        _ => {
            return Err(err(
                "visibility_m",
                "give exactly one of visibility_m and concentration_mg_m3".into(),
            ));
        }
    };
    let key = level_kind.key();
    if levels.is_empty() || levels.len() > MAX_LEVELS {
        return Err(err(
            key,
            format!("needs 1 to {MAX_LEVELS} levels, has {}", levels.len()),
        ));
    }
    for (i, &v) in levels.iter().enumerate() {
        let ok = match level_kind {
            LevelKind::Visibility => v.is_finite() && v > 0.0,
            LevelKind::Concentration => v.is_finite() && v >= 0.0,
        };
        if !ok {
            return Err(err(
                &format!("{key}[{i}]"),
                format!(
                    "{v} is not a {} number",
                    if level_kind == LevelKind::Visibility {
                        "positive"
                    } else {
                        "non-negative"
                    }
                ),
            ));
        }
        if levels[..i].contains(&v) {
            return Err(err(&format!("{key}[{i}]"), format!("{v} is given twice")));
        }
    }
    Ok((level_kind, levels))
}

/// The suite's fusion variants: known names, none twice, not `ds-accumulated` (its levels are
/// independent frames), and a stereo pair named when any variant needs the LWIR.
fn variants_of(file: &SuiteFile, err: &FieldError) -> Result<Vec<Variant>, EvalError> {
    if file.variants.is_empty() {
        return Err(err("variants", "needs at least one variant".into()));
    }
    let mut variants = Vec::new();
    for (i, name) in file.variants.iter().enumerate() {
        let field = format!("variants[{i}]");
        let v = Variant::from_name(name).map_err(|e| err(&field, e.to_string()))?;
        if v == Variant::DsAccumulated {
            return Err(err(
                &field,
                "ds-accumulated accumulates over frames; a suite's levels are independent frames".into(),
            ));
        }
        if variants.contains(&v) {
            return Err(err(&field, format!("{name} is given twice")));
        }
        variants.push(v);
    }
    if file.stereo.is_none() && variants.iter().any(|&v| v != Variant::LidarOnly) {
        return Err(err(
            "stereo",
            "every variant but lidar-only needs an LWIR stereo pair: name one".into(),
        ));
    }
    Ok(variants)
}

/// The suite's other numbers: finite slice heights, frame lengths and truth range in (0, 3600],
/// a non-negative match-quality cutoff and a vertical range with low < high.
fn check_settings(file: &SuiteFile, err: &FieldError) -> Result<(), EvalError> {
    for (i, z) in file.slices_z_m.iter().enumerate() {
        if !z.is_finite() {
            return Err(err(
                &format!("slices_z_m[{i}]"),
                format!("{z} is not a finite number"),
            ));
        }
    }
    for (field, v) in [
        ("frame_s", file.frame_s),
        ("quick_frame_s", file.quick_frame_s),
        ("truth_max_range_m", file.truth_max_range_m),
    ] {
        if let Some(v) = v
            && !(v.is_finite() && v > 0.0 && v <= 3600.0)
        {
            return Err(err(field, format!("{v} must be in (0, 3600]")));
        }
    }
    if let Some(c) = file.match_quality_cutoff
        && !(c.is_finite() && c >= 0.0)
    {
        return Err(err(
            "match_quality_cutoff",
            format!("{c} must be a non-negative number"),
        ));
    }
    if let Some(v) = file.vertical_m
        && !(v[0].is_finite() && v[1].is_finite() && v[1] > v[0])
    {
        return Err(err("vertical_m", "must be [low, high] with low < high".into()));
    }
    if let Some(o) = file.space_origin_m
        && let Some(a) = o.iter().position(|v| !v.is_finite())
    {
        return Err(err(
            &format!("space_origin_m[{a}]"),
            format!("{} is not a finite number", o[a]),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
name = "t"
scenario = "hallway-large-scale"
lidar = "lidar_spin"
stereo = "a35"
time_s = 120.0
visibility_m = [10, 1]
variants = ["lidar-only", "ds"]
slices_z_m = [0.3]
"#;

    /// Property: the built-in suites and a minimal file parse; each bad value is refused with
    /// its field named.
    #[test]
    fn suites_validate() {
        for (name, text) in builtin_suites() {
            Suite::parse(text, name, None).unwrap();
        }
        assert_eq!(builtin_suites().len(), 3);
        let s = Suite::parse(GOOD, "t.toml", None).unwrap();
        assert_eq!(s.levels, vec![10.0, 1.0]);
        assert_eq!(s.level_kind, LevelKind::Visibility);
        for (from, to, field) in [
            (
                "visibility_m = [10, 1]",
                "visibility_m = [10, -1]",
                "visibility_m[1]",
            ),
            (
                "visibility_m = [10, 1]",
                "visibility_m = [10, 10]",
                "visibility_m[1]",
            ),
            ("visibility_m = [10, 1]", "", "visibility_m"),
            ("\"ds\"]", "\"dss\"]", "variants[1]"),
            ("\"ds\"]", "\"ds-accumulated\"]", "variants[1]"),
            ("name = \"t\"", "name = \"a/b\"", "name"),
            (
                "slices_z_m = [0.3]",
                "slices_z_m = [0.3]\nframe_s = -1",
                "frame_s",
            ),
            ("stereo = \"a35\"\n", "", "stereo"),
            (
                "slices_z_m = [0.3]",
                "slices_z_m = [0.3]\nspace_origin_m = [0.0, nan, 1.0]",
                "space_origin_m[1]",
            ),
        ] {
            let text = GOOD.replace(from, to);
            let e = Suite::parse(&text, "t.toml", None).unwrap_err().to_string();
            assert!(e.contains(field) && e.contains("t.toml"), "{to}: {e}");
        }
        let e = Suite::parse(&GOOD.replace("time_s", "tme_s"), "t.toml", None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("tme_s") && e.contains("t.toml"), "{e}");
    }
}
