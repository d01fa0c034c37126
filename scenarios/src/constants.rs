//! The table of physical constants that are not the seed's own measurements
//! (`data/constants.toml`): value, plausible range, kind and source. The scenario builder reads
//! its values through [`value`]; a run may override them ([`set_overrides`]) to test how much a
//! result depends on each one.

use crate::ScenarioError;
use std::collections::BTreeMap;
use std::sync::{OnceLock, RwLock};

/// The table's file name (embedded in the binary).
pub const FILE: &str = "constants.toml";

const TOML: &str = include_str!("../data/constants.toml");

/// Where a constant's value comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// A published value.
    Literature,
    /// A manufacturer's specification.
    Datasheet,
    /// Our estimate (no measurement found).
    Assumed,
    /// The seed's own measurement of its apparatus: outputs that repeat it are by construction.
    Calibration,
}

/// One constant of the table.
#[derive(Clone, Debug, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Constant {
    /// A short name for figures.
    pub label: String,
    /// The value the scenarios use.
    pub value: f64,
    /// Low end of its plausible range.
    pub low: f64,
    /// High end of its plausible range.
    pub high: f64,
    /// Unit (empty for ratios).
    pub unit: String,
    /// Where the value comes from.
    pub kind: Kind,
    /// The citation, or the reasoning of an assumed value.
    pub source: String,
    /// What it is used for.
    pub applies_to: String,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct TableFile {
    constants: BTreeMap<String, Constant>,
}

/// Parses and validates a constants table: every value finite and within its range, the range
/// ordered, the source given.
pub fn parse(text: &str, file: &str) -> Result<BTreeMap<String, Constant>, ScenarioError> {
    let table: TableFile = crate::toml_text::parse(text, file)?;
    for (name, c) in &table.constants {
        let field = format!("constants.\"{name}\"");
        let line = text
            .find(&format!("[constants.\"{name}\"]"))
            .map(|at| crate::locate::line_at(text, at));
        let err = |m: String| ScenarioError::new(file, line, Some(&field), m);
        if !(c.value.is_finite() && c.low.is_finite() && c.high.is_finite()) {
            return Err(err("value, low and high must be finite numbers".into()));
        }
        if !(c.low <= c.value && c.value <= c.high) {
            return Err(err(format!(
                "value {} is outside its range [{}, {}]",
                c.value, c.low, c.high
            )));
        }
        if c.source.trim().is_empty() {
            return Err(err("a constant needs its source".into()));
        }
    }
    Ok(table.constants)
}

/// The built-in table.
pub fn table() -> &'static BTreeMap<String, Constant> {
    static TABLE: OnceLock<BTreeMap<String, Constant>> = OnceLock::new();
    TABLE.get_or_init(|| {
        parse(TOML, FILE).unwrap_or_else(|e| panic!("the built-in constants table is invalid: {e}"))
    })
}

fn overrides() -> &'static RwLock<BTreeMap<String, f64>> {
    static OVERRIDES: OnceLock<RwLock<BTreeMap<String, f64>>> = OnceLock::new();
    OVERRIDES.get_or_init(|| RwLock::new(BTreeMap::new()))
}

/// The value of constant `name`: the override when one is set, else the table's.
///
/// ```
/// assert_eq!(scenarios::constants::value("smoke.turbulence_intensity"), Some(0.4));
/// assert_eq!(scenarios::constants::value("no.such.constant"), None);
/// ```
pub fn value(name: &str) -> Option<f64> {
    if let Some(v) = overrides().read().ok().and_then(|o| o.get(name).copied()) {
        return Some(v);
    }
    table().get(name).map(|c| c.value)
}

/// [`value`] of a constant the builder knows to exist.
pub(crate) fn known(name: &str) -> f64 {
    value(name).unwrap_or_else(|| panic!("constant {name} is not in {FILE}"))
}

/// Replaces the overrides (process-wide: set before a run, not during one). Each name must be
/// in the table and each value finite; the scenario builder still checks each value's physical
/// validity where it uses it.
pub fn set_overrides(values: &BTreeMap<String, f64>) -> Result<(), ScenarioError> {
    for (name, v) in values {
        if !table().contains_key(name) {
            return Err(ScenarioError::new(
                FILE,
                None,
                None,
                format!(
                    "unknown constant '{name}' (known: {})",
                    table().keys().cloned().collect::<Vec<_>>().join(", ")
                ),
            ));
        }
        if !v.is_finite() {
            return Err(ScenarioError::new(
                FILE,
                None,
                Some(name),
                format!("{v} is not a finite number"),
            ));
        }
    }
    let mut o = overrides()
        .write()
        .map_err(|_| ScenarioError::new(FILE, None, None, "the overrides lock is poisoned"))?;
    *o = values.clone();
    Ok(())
}

/// The overrides in force.
pub fn current_overrides() -> BTreeMap<String, f64> {
    overrides().read().map(|o| o.clone()).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: the built-in table parses, and every constant lies within its range.
    #[test]
    fn builtin_table_is_valid() {
        assert!(table().len() >= 8);
        for (name, c) in table() {
            assert!(c.low <= c.value && c.value <= c.high, "{name}");
        }
    }

    /// Property: a value outside its range, an unknown field and an empty source are refused,
    /// naming the file, line and constant.
    #[test]
    fn bad_tables_are_refused() {
        let base = "[constants.\"a.b\"]\nlabel = \"ab\"\nvalue = 2.0\nlow = 1.0\nhigh = 3.0\nunit = \"\"\nkind = \"assumed\"\nsource = \"x\"\napplies_to = \"y\"\n";
        assert!(parse(base, "c.toml").is_ok());
        let e = parse(&base.replace("value = 2.0", "value = 4.0"), "c.toml").unwrap_err();
        assert_eq!(
            e.to_string(),
            "c.toml:1: field constants.\"a.b\": value 4 is outside its range [1, 3]"
        );
        let e = parse(&base.replace("source = \"x\"", "source = \" \""), "c.toml").unwrap_err();
        assert!(e.to_string().contains("needs its source"), "{e}");
        let e = parse(&format!("{base}colour = 1\n"), "c.toml").unwrap_err();
        assert!(e.to_string().starts_with("c.toml:10: "), "{e}");
        let e = parse(&base.replace("\"assumed\"", "\"guessed\""), "c.toml").unwrap_err();
        assert!(e.to_string().contains("guessed"), "{e}");
    }

    /// Property: the table's value of each LIDAR and camera constant is the sim preset's own, so
    /// the table and the presets cannot drift apart.
    #[test]
    fn table_matches_the_presets() {
        let utm = sim::lidar::LidarModel::preset("utm30lx").expect("utm30lx");
        let ibeo = sim::lidar::LidarModel::preset("ibeo_lux").expect("ibeo_lux");
        assert_eq!(known("lidar.utm30lx.full_overlap_m"), utm.full_overlap_m);
        assert_eq!(known("lidar.ibeo_lux.full_overlap_m"), ibeo.full_overlap_m);
        assert_eq!(known("lidar.utm30lx.divergence_deg"), utm.divergence_deg[0]);
        assert_eq!(known("lidar.utm30lx.noise_std"), utm.noise_std);
        assert_eq!(known("lidar.ibeo_lux.noise_std"), ibeo.noise_std);
        let pose = sim::transform::RigidTransform::IDENTITY;
        for model in ["micropilot_m", "fmcw_24ghz"] {
            let radar = sim::rangefinder::Radar::preset(model, model, pose).expect("radar preset");
            assert_eq!(
                known(&format!("radar.{model}.range_noise_m")),
                radar.range_noise_m
            );
        }
        let visual = |model: &str| match sim::camera::preset(model) {
            Some(sim::camera::CameraParams {
                kind: sim::camera::CameraKind::Visual(v),
                ..
            }) => v,
            _ => panic!("{model} is a visual preset"),
        };
        for model in ["webcam", "kinect_rgb", "bumblebee2"] {
            assert_eq!(known("visual.cmos.read_noise_e"), visual(model).read_noise_e);
        }
        let nv = visual("atn_night_vision");
        assert_eq!(known("visual.night_vision.read_noise_e"), nv.read_noise_e);
        assert_eq!(known("visual.night_vision.ambient_radiance"), nv.ambient_radiance);
        let Some(sim::camera::CameraParams {
            kind: sim::camera::CameraKind::Lwir(lwir),
            ..
        }) = sim::camera::preset("a35")
        else {
            panic!("a35 is an LWIR preset");
        };
        assert_eq!(known("lwir.netd_k"), lwir.netd_k);
        assert_eq!(known("lwir.fpn_offset_counts"), lwir.fpn_offset_counts);
        let d = sim::smoke::FractalAggregates::for_kind(sim::smoke::SmokeKind::Latex);
        assert_eq!(known("soot.fractal_dimension"), d.fractal_dimension);
        assert_eq!(
            known("soot.aggregate_geometric_mean_primaries"),
            d.geometric_mean_primaries
        );
    }
}
