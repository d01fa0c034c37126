//! Configuration of experiments that are data rather than code: which scenario, which
//! instruments, which smokes.

use crate::build::{Ctx, toml_error};
use crate::{EmbeddedSource, Scenario, ScenarioError, SmokeFile, build_smoke, builtin_data};
use glam::DVec3;
use serde::Deserialize;

/// The appendix A smoke characterisation experiment (`appA-smoke`).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AppASmokeFile {
    /// The built-in scenario the tests run in.
    pub scenario: String,
    /// The laser extinction instrument of that scenario to use.
    pub laser: String,
    /// Simulated duration of each test, s.
    pub duration_s: f64,
    /// Sampling interval of the photodiode and DRX, s.
    pub sample_interval_s: f64,
    /// Width of the centred moving average applied to the photodiode (figure 88), s.
    pub filter_window_s: f64,
    /// The smoke has arrived at the first of two consecutive raw readings this many noise
    /// standard deviations below the clear baseline.
    pub arrival_noise_sigmas: f64,
    /// Times after arrival of tables 11, 15 and 16, s.
    pub table_times_after_arrival_s: Vec<f64>,
    /// Gravimetric and DRX inlet, m.
    pub sampler_point_m: [f64; 3],
    /// DRX maximum, mg/m^3.
    pub drx_max_mg_m3: f64,
    /// DRX response (reported / true).
    pub drx_response: f64,
    /// Fraction of particulate the gravimetric filter keeps.
    pub gravimetric_capture_efficiency: f64,
    /// Delay after arrival of the latex DRX comparison, s.
    pub latex_drx_delay_s: f64,
    /// Mass-specific extinction assumed in the consistency analysis, m^2/g.
    pub assumed_sigma_s_m2_per_g: f64,
    /// The alternative value tried for propane, m^2/g.
    pub alternative_sigma_s_m2_per_g: f64,
    /// Jin's constant for visibility.
    pub visibility_constant: f64,
    /// The smokes.
    pub smokes: Vec<AppASmokeRunFile>,
}

/// One smoke of appendix A.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AppASmokeRunFile {
    /// `latex`, `propane` or `wood`.
    pub name: String,
    /// Photodiode noise, standard deviation of I/I0.
    pub laser_noise_std: f64,
    /// Gravimetric flow time, minutes (table 10).
    pub gravimetric_flow_min: f64,
    /// Fields replacing those of the scenario's `[smoke]` table.
    pub smoke: toml::Table,
}

/// The validated appendix A experiment: the configuration and one scenario per smoke.
#[derive(Debug)]
pub struct AppASmoke {
    /// The configuration as read.
    pub config: AppASmokeFile,
    /// Gravimetric and DRX inlet.
    pub sampler_point: DVec3,
    /// Per smoke: its configuration and the hallway with that smoke.
    pub runs: Vec<(AppASmokeRunFile, Scenario)>,
}

const FILE: &str = "scenarios/data/experiments/appA-smoke.toml";

impl AppASmoke {
    /// Loads the built-in configuration.
    pub fn builtin() -> Result<Self, ScenarioError> {
        let text = builtin_data("experiments/appA-smoke.toml")
            .ok_or_else(|| ScenarioError::new(FILE, None, None, "missing built-in file"))?;
        Self::from_toml(text, FILE)
    }

    /// Parses and validates a configuration.
    pub fn from_toml(text: &str, file: &str) -> Result<Self, ScenarioError> {
        let config: AppASmokeFile = toml::from_str(text).map_err(|e| toml_error(file, text, &e))?;
        let ctx = Ctx {
            file,
            text,
            source: &EmbeddedSource,
        };
        ctx.positive("duration_s", config.duration_s)?;
        ctx.positive("sample_interval_s", config.sample_interval_s)?;
        ctx.positive("filter_window_s", config.filter_window_s)?;
        ctx.positive("arrival_noise_sigmas", config.arrival_noise_sigmas)?;
        for (k, t) in config.table_times_after_arrival_s.iter().enumerate() {
            ctx.non_negative(&format!("table_times_after_arrival_s[{k}]"), *t)?;
        }
        let sampler_point = ctx.vec3("sampler_point_m", config.sampler_point_m)?;
        ctx.positive("drx_max_mg_m3", config.drx_max_mg_m3)?;
        ctx.positive("drx_response", config.drx_response)?;
        ctx.unit(
            "gravimetric_capture_efficiency",
            config.gravimetric_capture_efficiency,
        )?;
        ctx.non_negative("latex_drx_delay_s", config.latex_drx_delay_s)?;
        ctx.positive("assumed_sigma_s_m2_per_g", config.assumed_sigma_s_m2_per_g)?;
        ctx.positive(
            "alternative_sigma_s_m2_per_g",
            config.alternative_sigma_s_m2_per_g,
        )?;
        ctx.positive("visibility_constant", config.visibility_constant)?;
        let builtin = crate::builtin_scenarios()
            .iter()
            .find(|b| b.name == config.scenario)
            .ok_or_else(|| {
                ctx.err(
                    "scenario",
                    format!("unknown built-in scenario '{}'", config.scenario),
                )
            })?;
        let base_name = format!("{}.toml", builtin.name);
        let mut runs = Vec::new();
        for (k, run) in config.smokes.iter().enumerate() {
            ctx.non_negative(&format!("smokes[{k}].laser_noise_std"), run.laser_noise_std)?;
            ctx.positive(
                &format!("smokes[{k}].gravimetric_flow_min"),
                run.gravimetric_flow_min,
            )?;
            let mut scenario = Scenario::from_toml(builtin.toml, &base_name, &EmbeddedSource)?;
            if !scenario.laser_extinction.iter().any(|l| l.name == config.laser) {
                return Err(ctx.err(
                    "laser",
                    format!("scenario {} has no laser '{}'", builtin.name, config.laser),
                ));
            }
            let Some(base) = scenario.raw.smoke.clone() else {
                return Err(ctx.err(
                    "scenario",
                    format!("scenario {} has no [smoke] table", builtin.name),
                ));
            };
            let merged =
                merge_smoke(&base, &run.smoke).map_err(|m| ctx.err(&format!("smokes[{k}].smoke"), m))?;
            let smoke = build_smoke(
                &merged,
                &format!("smokes[{k}].smoke"),
                scenario.world.ambient_k,
                file,
                text,
                &EmbeddedSource,
            )?;
            scenario.set_smoke(smoke);
            runs.push((run.clone(), scenario));
        }
        Ok(Self {
            config,
            sampler_point,
            runs,
        })
    }
}

/// The scenario's smoke with the fields of `overrides` replaced; giving any concentration
/// field replaces all of the base's concentration fields.
fn merge_smoke(base: &SmokeFile, overrides: &toml::Table) -> Result<SmokeFile, String> {
    let mut table = toml::Table::try_from(base).map_err(|e| e.to_string())?;
    const CONCENTRATION: [&str; 4] = [
        "concentration_mg_m3",
        "concentration_timeline",
        "visibility_timeline",
        "visibility_constant",
    ];
    if overrides.keys().any(|k| CONCENTRATION.contains(&k.as_str())) {
        for k in CONCENTRATION {
            table.remove(k);
        }
    }
    for (k, v) in overrides {
        table.insert(k.clone(), v.clone());
    }
    toml::Value::Table(table)
        .try_into()
        .map_err(|e: toml::de::Error| e.message().to_string())
}
