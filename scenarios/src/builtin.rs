//! The scenarios and data files compiled into smokebench.

/// A built-in scenario.
#[derive(Clone, Copy, Debug)]
pub struct BuiltinScenario {
    /// Its name on the command line.
    pub name: &'static str,
    /// The TOML text.
    pub toml: &'static str,
}

const SCENARIOS: &[BuiltinScenario] = &[
    BuiltinScenario {
        name: "hallway-large-scale",
        toml: include_str!("../data/hallway-large-scale.toml"),
    },
    BuiltinScenario {
        name: "small-scale-apparatus",
        toml: include_str!("../data/small-scale-apparatus.toml"),
    },
    BuiltinScenario {
        name: "saffir-compartment",
        toml: include_str!("../data/saffir-compartment.toml"),
    },
    BuiltinScenario {
        name: "ch3-isothermal-room",
        toml: include_str!("../data/ch3-isothermal-room.toml"),
    },
    BuiltinScenario {
        name: "ch3-smoke-hallway",
        toml: include_str!("../data/ch3-smoke-hallway.toml"),
    },
    BuiltinScenario {
        name: "ch3-fire-scene",
        toml: include_str!("../data/ch3-fire-scene.toml"),
    },
    BuiltinScenario {
        name: "ch3-bulb",
        toml: include_str!("../data/ch3-bulb.toml"),
    },
    BuiltinScenario {
        name: "ch3-object-scene",
        toml: include_str!("../data/ch3-object-scene.toml"),
    },
];

/// Data files referenced by built-in scenarios and experiments, by path relative to
/// `scenarios/data/`.
const DATA: &[(&str, &str)] = &[
    (
        "timelines/hallway_latex_visibility.csv",
        include_str!("../data/timelines/hallway_latex_visibility.csv"),
    ),
    (
        "timelines/small_scale_latex_visibility.csv",
        include_str!("../data/timelines/small_scale_latex_visibility.csv"),
    ),
    (
        "timelines/small_scale_latex_temperature.csv",
        include_str!("../data/timelines/small_scale_latex_temperature.csv"),
    ),
    (
        "timelines/appA_latex_mass_concentration.csv",
        include_str!("../data/timelines/appA_latex_mass_concentration.csv"),
    ),
    (
        "timelines/appA_propane_mass_concentration.csv",
        include_str!("../data/timelines/appA_propane_mass_concentration.csv"),
    ),
    (
        "timelines/appA_wood_mass_concentration.csv",
        include_str!("../data/timelines/appA_wood_mass_concentration.csv"),
    ),
    (
        "timelines/appA_latex_heat_release.csv",
        include_str!("../data/timelines/appA_latex_heat_release.csv"),
    ),
    (
        "timelines/appA_propane_heat_release.csv",
        include_str!("../data/timelines/appA_propane_heat_release.csv"),
    ),
    (
        "timelines/appA_wood_heat_release.csv",
        include_str!("../data/timelines/appA_wood_heat_release.csv"),
    ),
    (
        "experiments/appA-smoke.toml",
        include_str!("../data/experiments/appA-smoke.toml"),
    ),
    (
        "suites/hallway-density.toml",
        include_str!("../data/suites/hallway-density.toml"),
    ),
    (
        "suites/saffir-density.toml",
        include_str!("../data/suites/saffir-density.toml"),
    ),
    (
        "suites/small-scale-density.toml",
        include_str!("../data/suites/small-scale-density.toml"),
    ),
    (
        "experiments/ch4.toml",
        include_str!("../data/experiments/ch4.toml"),
    ),
    (
        "timelines/ch4_hallway_visibility.csv",
        include_str!("../data/timelines/ch4_hallway_visibility.csv"),
    ),
    (
        "timelines/ch4_hallway_interface.csv",
        include_str!("../data/timelines/ch4_hallway_interface.csv"),
    ),
    (
        "experiments/ch3.toml",
        include_str!("../data/experiments/ch3.toml"),
    ),
    (
        "experiments/ch2.toml",
        include_str!("../data/experiments/ch2.toml"),
    ),
    (
        "timelines/small_scale_latex_fire.csv",
        include_str!("../data/timelines/small_scale_latex_fire.csv"),
    ),
    (
        "timelines/small_scale_propane_flame.csv",
        include_str!("../data/timelines/small_scale_propane_flame.csv"),
    ),
    (
        "timelines/small_scale_propane_visibility.csv",
        include_str!("../data/timelines/small_scale_propane_visibility.csv"),
    ),
    (
        "timelines/small_scale_propane_temperature.csv",
        include_str!("../data/timelines/small_scale_propane_temperature.csv"),
    ),
];

/// Every built-in scenario.
pub fn builtin_scenarios() -> &'static [BuiltinScenario] {
    SCENARIOS
}

/// Names of the built-in scenarios.
pub fn builtin_names() -> Vec<&'static str> {
    SCENARIOS.iter().map(|s| s.name).collect()
}

/// A built-in data file by its path relative to `scenarios/data/`.
pub fn builtin_data(relative: &str) -> Option<&'static str> {
    let relative = relative.trim_start_matches("./");
    DATA.iter().find(|(p, _)| *p == relative).map(|(_, t)| *t)
}
