//! Every experiment's scene, sensor rig and timeline, as TOML data files plus their loaders.
//!
//! A scenario file holds materials, objects (parry3d primitives with poses), the smoke field
//! with its timelines (two-column CSV files beside it), the sensor rig and the laser
//! extinction instruments. [`load`] accepts a built-in name (see [`builtin_names`]) or a path;
//! every error names the file, the line and the field.
//!
//! ```
//! let scenario = scenarios::load("hallway-large-scale").unwrap();
//! assert!(scenario.rig.main().is_some());
//! assert!(scenarios::load("no-such-scenario").is_err());
//! ```

mod build;
mod builtin;
pub mod config_edit;
pub mod constants;
mod error;
pub mod experiments;
pub mod file;
mod locate;
mod source;
pub mod toml_text;

pub use build::{MAX_SCENE_M, Scenario, build_smoke};
pub use builtin::{BuiltinScenario, builtin_data, builtin_names, builtin_scenarios};
pub use error::ScenarioError;
pub use file::{ScenarioFile, SmokeFile};
pub use locate::line_of;
pub use source::{DataSource, DirSource, EmbeddedSource};

use std::path::Path;

/// Loads a built-in scenario by name, or a scenario file by path.
pub fn load(name_or_path: &str) -> Result<Scenario, ScenarioError> {
    if let Some(b) = builtin_scenarios().iter().find(|b| b.name == name_or_path) {
        return Scenario::from_toml(b.toml, &format!("{}.toml", b.name), &EmbeddedSource);
    }
    let path = Path::new(name_or_path);
    if path.is_file() {
        return load_file(path);
    }
    // Say why a path is not a scenario; a bare name is an unknown built-in.
    let looks_like_path = name_or_path.contains(std::path::MAIN_SEPARATOR) || name_or_path.ends_with(".toml");
    let why = if path.is_dir() {
        "is a folder, not a scenario file".to_string()
    } else if looks_like_path {
        "no such file".to_string()
    } else {
        format!(
            "unknown scenario (built-in: {}; or a path to a .toml file)",
            builtin_names().join(", ")
        )
    };
    Err(ScenarioError::new(name_or_path, None, None, why))
}

/// Loads a scenario file; relative data paths in it are resolved beside it.
pub fn load_file(path: &Path) -> Result<Scenario, ScenarioError> {
    let display = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| ScenarioError::new(&display, None, None, format!("cannot read: {e}")))?;
    let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
    let mut scenario = Scenario::from_toml(&text, &display, &DirSource { dir: dir.clone() })?;
    scenario.data_dir = Some(dir);
    Ok(scenario)
}
