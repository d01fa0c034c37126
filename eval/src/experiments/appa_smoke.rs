//! `appA-smoke`: the smoke characterisation tests of appendix A (laser extinction, gravimetric
//! and DRX concentrations, the consistency analysis of section A.5.2), simulated in the
//! large-scale hallway.

use super::{Experiment, RunOptions};
use crate::EvalError;
use crate::figures::{Panel, Series, line_chart};
use crate::output::ExperimentOutput;
use scenarios::Scenario;
use scenarios::experiments::{AppASmoke, AppASmokeRunFile};
use sim::instruments::{DustMonitor, GravimetricSampler};
use sim::smoke::visibility::{
    extinction_from_intensity_ratio, mass_intensity_ratio, visibility_from_extinction,
};

/// The appendix A experiment.
pub struct AppASmokeExperiment;

/// The seed's reference values (tables 11, 15, 16 and section A.5.2), for the seed column only.
mod seed {
    pub const PROPANE_LASER: [f64; 5] = [0.74, 0.69, 0.64, 0.66, 0.81];
    pub const WOOD_LASER: [f64; 5] = [0.90, 0.80, 0.79, 0.76, 0.78];
    pub const PROPANE_DRX_MG: [f64; 5] = [50.0, 54.0, 54.0, 54.0, 54.0];
    pub const PROPANE_DRX_RATIO: [f64; 5] = [0.51, 0.48, 0.48, 0.48, 0.48];
    pub const WOOD_DRX_MG: [f64; 5] = [6.0, 9.0, 28.0, 30.0, 40.0];
    pub const WOOD_DRX_RATIO: [f64; 5] = [0.92, 0.89, 0.69, 0.67, 0.58];
}

/// Distances into the hallway of the ceiling temperature probes of figures 85-87, m.
const CEILING_X_M: [f64; 4] = [1.0, 3.0, 5.0, 7.0];

/// Height of those probes: 0.1 m below the hallway's 2.44 m ceiling, m.
const CEILING_PROBE_Z_M: f64 = 2.34;

/// Everything simulated for one smoke.
struct SmokeRun {
    name: String,
    times: Vec<f64>,
    true_ratio: Vec<f64>,
    /// The exact transmittance of the same smoke without its turbulent structure.
    laminar_ratio: Vec<f64>,
    raw: Vec<f64>,
    filtered: Vec<f64>,
    drx_mg: Vec<f64>,
    drx_saturated: Vec<bool>,
    /// Gas temperature 0.1 m below the hallway ceiling at [`CEILING_X_M`], C, per time.
    ceiling_c: Vec<[f64; 4]>,
    /// The fire's heat release rate, kW, per time.
    heat_release_kw: Vec<f64>,
    /// Gas temperature at the room's ceiling thermocouples, C, per time.
    room_c: Vec<Vec<f64>>,
    arrival_s: Option<f64>,
    gravimetric_mg: Option<f64>,
    baseline_std: Option<f64>,
    noise_std: f64,
    path_m: f64,
    window: usize,
}

impl SmokeRun {
    fn index_at(&self, t: f64) -> Option<usize> {
        let dt = self.times.get(1).map_or(1.0, |t1| t1 - self.times[0]);
        let k = (t / dt).round();
        (k >= 0.0 && (k as usize) < self.times.len()).then_some(k as usize)
    }

    fn filtered_at(&self, t: f64) -> Option<f64> {
        self.index_at(t).map(|k| self.filtered[k])
    }

    fn laminar_at(&self, t: f64) -> Option<f64> {
        self.index_at(t).map(|k| self.laminar_ratio[k])
    }

    fn drx_at(&self, t: f64) -> Option<f64> {
        self.index_at(t).map(|k| self.drx_mg[k])
    }

    /// Filtered reading's noise, the floor below which the photodiode sees nothing.
    fn noise_floor(&self) -> f64 {
        2.0 * self.noise_std / (self.window as f64).sqrt()
    }
}

/// Figures 85-87: (a) the room's ceiling gas temperatures from each fire's heat release (MQH's
/// layer and Alpert's jet) and (b) the smoke layer's gas temperature along the hallway ceiling.
fn write_ceiling_temperatures(
    runs: &[SmokeRun],
    exp: &AppASmoke,
    out: &ExperimentOutput,
) -> Result<(), EvalError> {
    let room_tcs = &exp.config.room.thermocouples_xy_m;
    write_ceiling_csv(runs, room_tcs.len(), out)?;
    let series = |name: String, color: usize, values: Vec<(f64, f64)>| Series {
        name,
        points: values,
        color,
        ..Default::default()
    };
    let [fx, fy] = exp.config.room.fire_xy_m;
    let mut panels = Vec::with_capacity(2 * runs.len());
    for (i, r) in runs.iter().enumerate() {
        panels.push(Panel {
            title: format!(
                "(figure {}a) {}: room ceiling gas (MQH layer + Alpert jet, peak {:.0} kW)",
                85 + i,
                r.name,
                r.heat_release_kw.iter().cloned().fold(0.0, f64::max)
            ),
            x_label: "time [s]".into(),
            y_label: "gas temperature [C]".into(),
            series: room_tcs
                .iter()
                .enumerate()
                .map(|(j, [x, y])| {
                    series(
                        format!("{:.2} m from the plume", (x - fx).hypot(y - fy)),
                        j,
                        r.times
                            .iter()
                            .zip(&r.room_c)
                            .step_by(5)
                            .map(|(t, c)| (*t, c[j]))
                            .collect(),
                    )
                })
                .collect(),
            ..Default::default()
        });
        panels.push(Panel {
            title: format!(
                "(figure {}b) {}: hallway layer gas {:.1} m below the ceiling",
                85 + i,
                r.name,
                2.44 - CEILING_PROBE_Z_M
            ),
            x_label: "time [s]".into(),
            y_label: "gas temperature [C]".into(),
            series: CEILING_X_M
                .iter()
                .enumerate()
                .map(|(j, x)| {
                    series(
                        format!("{x:.0} m into the hallway"),
                        j,
                        r.times
                            .iter()
                            .zip(&r.ceiling_c)
                            .step_by(5)
                            .map(|(t, c)| (*t, c[j]))
                            .collect(),
                    )
                })
                .collect(),
            ..Default::default()
        });
    }
    line_chart(
        &out.path("figures85_87_ceiling_temperatures.png"),
        &panels,
        runs.len(),
        2,
        (1500, 1000),
    )
}

/// figures85_87_ceiling_temperatures.csv: every fifth sample of each run's heat release, room
/// thermocouples (`room_thermocouples` of them) and hallway ceiling gas.
fn write_ceiling_csv(
    runs: &[SmokeRun],
    room_thermocouples: usize,
    out: &ExperimentOutput,
) -> Result<(), EvalError> {
    let mut header = vec!["t_s".to_string()];
    for r in runs {
        header.push(format!("{}_heat_release_kw", r.name));
        for k in 0..room_thermocouples {
            header.push(format!("{}_room_tc{}_c", r.name, k + 1));
        }
        for x in CEILING_X_M {
            header.push(format!("{}_x{x:.0}m_c", r.name));
        }
    }
    let rows: Vec<Vec<Option<f64>>> = (0..runs[0].times.len())
        .step_by(5)
        .map(|k| {
            let mut row = vec![Some(runs[0].times[k])];
            for r in runs {
                row.push(Some(r.heat_release_kw[k]));
                row.extend(r.room_c[k].iter().map(|v| Some(*v)));
                row.extend(r.ceiling_c[k].iter().map(|v| Some(*v)));
            }
            row
        })
        .collect();
    let header_refs: Vec<&str> = header.iter().map(String::as_str).collect();
    out.write_csv("figures85_87_ceiling_temperatures.csv", &header_refs, &rows)
}

/// The known reason for a difference from the seed, by metric.
fn difference_reason(metric: &str) -> Option<&'static str> {
    const PROPANE: &str = "one reading of a steady smoke: our propane history follows the seed's DRX (50-54 mg/m^3, \
        steady), and the laser follows the layer's turbulence around its mean; the seed's laser wandered between 0.64 \
        and 0.81 over the test, the fire's own variation over minutes, which the history does not contain";
    const FILTER: &str = "our filter is ideal, so it reads the time-averaged true concentration; the seed's 1-um filters \
        read 24 mg/m^3 where its DRX read 54, which it attributes to sub-micron soot passing the filters (section A.5.1)";
    const WOOD: &str = "our wood history follows the seed's DRX, which rose to 40 mg/m^3 by 750 s; the seed's laser \
        stayed near 0.78, so its laser and DRX disagree late in the test (its DRX +/- is 0.30)";
    const STEADY: &str = "our propane history is steady between two short rises, so the spread here is the layer's \
        turbulence along the laser path (without it: about 0.02); the seed's laser wandered between 0.64 and 0.81, \
        the fire's own variation over minutes, which the history does not contain";
    const INTERMITTENT: &str = "the DRX takes 1-s point readings 0.16 m above the mean interface, inside the mixing \
        zone (error-function width 0.195 m, from room tests): the moving interface makes them intermittent. The seed's \
        propane DRX read a steady 50-54 mg/m^3, so its layer's interface was steadier (or lower) at its sampler than \
        the room-test mixing zone puts it";
    const EARLY: &str = "15 s after the latex smoke's arrival the layer is still filling: our 1-s readings at the \
        sampler (0.16 m above the mean interface) are intermittent, and the input history's 100 mg/m^3 there is a mean \
        the moving interface samples only part of the time";
    match metric {
        "propane.laser.two_sigma" => Some(STEADY),
        "propane.drx.two_sigma" | "propane.drx.intensity_ratio" | "propane.drx.mass_concentration_mg_m3" => {
            Some(INTERMITTENT)
        }
        m if m.starts_with("propane.laser.") => Some(PROPANE),
        m if m.starts_with("propane.gravimetric.") || m.starts_with("propane.sigma6_5.gravimetric") => {
            Some(FILTER)
        }
        m if m.starts_with("wood.laser.") => Some(WOOD),
        "latex.laser_at_drx100.one_second_change" => Some(
            "the seed gives an order of magnitude ('on the order of 0.1'); ours is of that order, from the layer's \
             turbulence along the laser path (the photodiode noise alone gives about 0.005)",
        ),
        m if m.starts_with("latex.drx100") || m.starts_with("latex.laser_at_drx100") => Some(EARLY),
        m if m.ends_with(".model_mass_extinction.hene_m2_g") => Some(
            "RDG-FA with published soot indices falls short of measured soot extinction (Bond and Bergstrom 2006); \
             the sensors use the seed's sigma_s, so this row only documents the model's own magnitude",
        ),
        m if m.ends_with(".room.peak_ceiling_c") => Some(
            "the room's temperatures are computed from heat release histories partly assumed (the wood's density and \
             spread time, the latex block's density, heat of combustion and burning time; the timeline CSVs say which), \
             by quasi-steady correlations (MQH's layer, Alpert's jet added on it) at assumed thermocouple places; the \
             seed gives only the peaks, not the fires' heat release",
        ),
        "latex.laser.intensity_ratio" => Some(
            "the mean over the 5-minute flow includes the first 30 s after arrival, while the layer thickens; \
             the seed quotes the noise-floor reading of the dense period",
        ),
        _ => None,
    }
}

fn moving_average(x: &[f64], window: usize) -> Vec<f64> {
    let half = window / 2;
    let mut prefix = vec![0.0; x.len() + 1];
    for (k, v) in x.iter().enumerate() {
        prefix[k + 1] = prefix[k] + v;
    }
    (0..x.len())
        .map(|k| {
            let lo = k.saturating_sub(half);
            let hi = (k + half + 1).min(x.len());
            (prefix[hi] - prefix[lo]) / (hi - lo) as f64
        })
        .collect()
}

fn mean(x: &[f64]) -> Option<f64> {
    (!x.is_empty()).then(|| x.iter().sum::<f64>() / x.len() as f64)
}

/// Two sample standard deviations (the seed's "+/- for 2 standard deviations").
fn two_sigma(x: &[f64]) -> Option<f64> {
    let m = mean(x)?;
    (x.len() > 1)
        .then(|| 2.0 * (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (x.len() - 1) as f64).sqrt())
}

impl Experiment for AppASmokeExperiment {
    fn id(&self) -> &'static str {
        "appA-smoke"
    }

    fn description(&self) -> &'static str {
        "Appendix A: laser extinction, gravimetric and DRX concentrations of latex, propane and wood smoke in the hallway (fig. 88, tables 11, 15, 16)"
    }

    fn config_name(&self) -> Option<&'static str> {
        Some("appA-smoke")
    }

    fn scene_keys(&self) -> Option<crate::experiments::SceneKeys> {
        Some(crate::experiments::SceneKeys {
            scenario: "scenario",
            clear: &[],
        })
    }

    fn run(&self, options: &RunOptions, out: &mut ExperimentOutput) -> Result<(), EvalError> {
        let (text, file) = options.config_text(self)?;
        let mut exp = AppASmoke::from_toml(&text, &file)?;
        exp.set_seed(options.seed);
        let c = &exp.config;
        let dt = c.sample_interval_s;
        let n = (c.duration_s / dt).floor() as usize + 1;
        let times: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
        let window = ((c.filter_window_s / dt).round() as usize).max(1) | 1;
        let progress = crate::progress::bar(exp.runs.len() as u64, "appA-smoke");

        let mut runs = Vec::new();
        for (run, fire) in exp.runs.iter().zip(&exp.heat_release) {
            runs.push(simulate_run(&exp, run, fire, &times, window, options.seed)?);
            progress.inc(1);
        }
        progress.finish_and_clear();
        write_outputs(&runs, &exp, out)
    }
}

/// One fuel's test: the laser, the DRX-100 and the room's thermocouples sampled at `times`
/// (every `sample_interval_s`), the filtered photodiode, the smoke's arrival and the
/// gravimetric filter from it.
fn simulate_run(
    exp: &AppASmoke,
    (run, scenario): &(AppASmokeRunFile, Scenario),
    fire: &sim::Timeline,
    times: &[f64],
    window: usize,
    seed: u64,
) -> Result<SmokeRun, EvalError> {
    let c = &exp.config;
    let n = times.len();
    let Some(base_laser) = scenario.laser_extinction.iter().find(|l| l.name == c.laser) else {
        return Err(EvalError::Scene(format!(
            "no laser {} in {}",
            c.laser, scenario.name
        )));
    };
    let mut laser = base_laser.clone();
    laser.noise_std = run.laser_noise_std;
    let drx = DustMonitor {
        point: exp.sampler_point,
        response: c.drx_response,
        max_g_m3: c.drx_max_mg_m3 / 1000.0,
    };
    let mut rng = sim::rng::stream(seed, 0, &format!("appA-smoke/{}/photodiode", run.name));
    let (mut true_ratio, mut laminar_ratio, mut raw, mut drx_mg, mut drx_saturated) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    let mut ceiling_c = Vec::with_capacity(n);
    let (mut heat_release_kw, mut room_c) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let ambient_c = scenario.world.ambient_k - sim::ZERO_CELSIUS_K;
    for &t in times {
        let q = fire.value_at(t);
        heat_release_kw.push(q);
        room_c.push(room_thermocouples_c(exp, run, ambient_c, q, t));
        let smoke = scenario.world.smoke.at(t);
        ceiling_c.push(CEILING_X_M.map(|x| {
            smoke.gas_temperature(glam::DVec3::new(x, 0.0, CEILING_PROBE_Z_M)) - sim::ZERO_CELSIUS_K
        }));
        true_ratio.push(laser.true_ratio(&smoke));
        laminar_ratio.push(laser.true_ratio(&sim::smoke::SmokeSnapshot {
            state: scenario.world.smoke.field.at(t),
            optics: &scenario.world.smoke.optics,
        }));
        raw.push(laser.measure(&smoke, &mut rng));
        let reading = drx.measure(&smoke);
        drx_mg.push(reading.mass_g_m3 * 1000.0);
        drx_saturated.push(reading.saturated);
    }
    let filtered = moving_average(&raw, window);
    // Arrival: the first of two consecutive raw readings well below the clear baseline
    // (the centred filter would anticipate it).
    let drop = 1.0 - c.arrival_noise_sigmas * laser.noise_std.max(1e-4);
    let arrival_s = raw
        .windows(2)
        .position(|w| w[0] < drop && w[1] < drop)
        .map(|k| times[k]);
    let gravimetric_mg = arrival_s.map(|t0| {
        GravimetricSampler {
            point: exp.sampler_point,
            capture_efficiency: c.gravimetric_capture_efficiency,
        }
        .measure(&scenario.world.smoke, t0, run.gravimetric_flow_min * 60.0)
            * 1000.0
    });
    let baseline: Vec<f64> = raw
        .iter()
        .zip(&true_ratio)
        .filter(|(_, t)| **t > 1.0 - 1e-12)
        .map(|(r, _)| *r)
        .collect();
    let baseline_std = two_sigma(&baseline).map(|s| s / 2.0);
    Ok(SmokeRun {
        name: run.name.clone(),
        times: times.to_vec(),
        true_ratio,
        laminar_ratio,
        raw,
        filtered,
        drx_mg,
        drx_saturated,
        ceiling_c,
        heat_release_kw,
        room_c,
        arrival_s,
        gravimetric_mg,
        baseline_std,
        noise_std: laser.noise_std,
        path_m: laser.path_length(),
        window,
    })
}

/// The room's ceiling thermocouples at time `t` with the fire at `q_kw`, C: MQH's layer and
/// Alpert's jet, quasi-steady in the fire's heat release.
fn room_thermocouples_c(
    exp: &AppASmoke,
    run: &AppASmokeRunFile,
    ambient_c: f64,
    q_kw: f64,
    t: f64,
) -> Vec<f64> {
    let [fx, fy] = exp.config.room.fire_xy_m;
    exp.config
        .room
        .thermocouples_xy_m
        .iter()
        .map(|[x, y]| {
            let r = (x - fx).hypot(y - fy);
            ambient_c
                + exp
                    .room
                    .ceiling_excess_k(q_kw, t - run.ignition_s, run.fire_base_m, r)
        })
        .collect()
}

/// (metric, ours, seed, unit, note) of one summary row.
type Row = (String, Option<f64>, Option<f64>, &'static str, String);

/// The run of the smoke `name`.
fn find<'a>(runs: &'a [SmokeRun], name: &str) -> Option<&'a SmokeRun> {
    runs.iter().find(|r| r.name == name)
}

/// A number for a table cell (empty when missing).
fn fmt(x: Option<f64>) -> String {
    x.map(crate::summary::format_number).unwrap_or_default()
}

/// The filtered laser ratio and the DRX reading at the table times after arrival `tt`.
fn table_values(r: &SmokeRun, tt: &[f64]) -> (Vec<Option<f64>>, Vec<Option<f64>>) {
    let laser = tt
        .iter()
        .map(|t| r.arrival_s.and_then(|a| r.filtered_at(a + t)))
        .collect();
    let drx = tt
        .iter()
        .map(|t| r.arrival_s.and_then(|a| r.drx_at(a + t)))
        .collect();
    (laser, drx)
}

/// Writes every output: figures 85-88, the DRX histories, tables 11, 15 and 16, the summary
/// (with the known reason of each difference from the seed) and the notes.
fn write_outputs(runs: &[SmokeRun], exp: &AppASmoke, out: &mut ExperimentOutput) -> Result<(), EvalError> {
    write_figure88(runs, out)?;
    write_ceiling_temperatures(runs, exp, out)?;
    write_drx_histories(runs, out)?;
    let tt = &exp.config.table_times_after_arrival_s;
    write_table11(runs, tt, out)?;
    let mut summary_rows = consistency_tables(runs, exp, out)?;
    summary_rows.extend(latex_rows(runs, exp));
    summary_rows.extend(visibility_rows(runs, &exp.config));
    summary_rows.extend(room_rows(runs));
    // ---- The smokes' optics from the particles ----
    let smokes: Vec<(&str, &sim::smoke::SmokeOptics)> = exp
        .runs
        .iter()
        .map(|(run, s)| (run.name.as_str(), &s.world.smoke.optics))
        .collect();
    summary_rows.extend(super::appa_optics::write_optics(&smokes, out)?);

    for (metric, ours, seed, unit, note) in summary_rows {
        out.summary.push(&metric, ours, seed, unit, &note);
    }
    // Why ours differs from the seed's, where it does.
    for row in &mut out.summary.rows {
        if crate::report::differs(row).is_none() {
            continue;
        }
        if let Some(reason) = difference_reason(&row.metric) {
            row.note = format!("{}. Differs: {reason}", row.note);
        }
    }

    out.note(&notes(runs, exp, out));
    Ok(())
}

/// Figure 88: the photodiode's raw and filtered intensity ratio and the exact transmittance.
fn write_figure88(runs: &[SmokeRun], out: &ExperimentOutput) -> Result<(), EvalError> {
    let mut header = vec!["t_s".to_string()];
    for r in runs {
        for col in ["true", "raw", "filtered"] {
            header.push(format!("{}_{col}_intensity_ratio", r.name));
        }
    }
    let rows: Vec<Vec<Option<f64>>> = (0..runs[0].times.len())
        .map(|k| {
            let mut row = vec![Some(runs[0].times[k])];
            for r in runs {
                row.extend([Some(r.true_ratio[k]), Some(r.raw[k]), Some(r.filtered[k])]);
            }
            row
        })
        .collect();
    let header_refs: Vec<&str> = header.iter().map(String::as_str).collect();
    out.write_csv("figure88_intensity_ratio.csv", &header_refs, &rows)?;
    let panels: Vec<Panel> = runs
        .iter()
        .enumerate()
        .map(|(i, r)| Panel {
            title: format!("({}) {} smoke", ["a", "b", "c"].get(i).unwrap_or(&""), r.name),
            x_label: "time [s]".into(),
            y_label: "I/I0 (632.8 nm)".into(),
            series: vec![
                Series {
                    name: "photodiode (raw)".into(),
                    points: r.times.iter().zip(&r.raw).map(|(t, v)| (*t, *v)).collect(),
                    color: 5,
                    thin: true,
                    ..Default::default()
                },
                Series {
                    name: format!("filtered ({} s)", r.window),
                    points: r.times.iter().zip(&r.filtered).map(|(t, v)| (*t, *v)).collect(),
                    color: 0,
                    ..Default::default()
                },
                Series {
                    name: "exact transmittance".into(),
                    points: r.times.iter().zip(&r.true_ratio).map(|(t, v)| (*t, *v)).collect(),
                    color: 1,
                    thin: true,
                    ..Default::default()
                },
            ],
            y_range: Some((-0.05, 1.08)),
            ..Default::default()
        })
        .collect();
    line_chart(
        &out.path("figure88_intensity_ratio.png"),
        &panels,
        panels.len(),
        1,
        (900, 1100),
    )?;
    Ok(())
}

/// The DustTrak DRX histories (figures 92, 95, 98).
fn write_drx_histories(runs: &[SmokeRun], out: &ExperimentOutput) -> Result<(), EvalError> {
    let mut drx_header = vec!["t_s".to_string()];
    for r in runs {
        drx_header.push(format!("{}_drx_mg_m3", r.name));
        drx_header.push(format!("{}_drx_saturated", r.name));
    }
    let drx_rows: Vec<Vec<Option<f64>>> = (0..runs[0].times.len())
        .map(|k| {
            let mut row = vec![Some(runs[0].times[k])];
            for r in runs {
                row.push(Some(r.drx_mg[k]));
                row.push(Some(if r.drx_saturated[k] { 1.0 } else { 0.0 }));
            }
            row
        })
        .collect();
    let drx_refs: Vec<&str> = drx_header.iter().map(String::as_str).collect();
    out.write_csv("drx_concentration.csv", &drx_refs, &drx_rows)?;
    line_chart(
        &out.path("drx_concentration.png"),
        &[Panel {
            title: "DustTrak DRX at 1.2 m in, 1.6 m up (figures 92, 95, 98)".into(),
            x_label: "time [s]".into(),
            y_label: "mass concentration [mg/m^3]".into(),
            series: runs
                .iter()
                .enumerate()
                .map(|(i, r)| Series {
                    name: r.name.clone(),
                    points: r.times.iter().zip(&r.drx_mg).map(|(t, v)| (*t, *v)).collect(),
                    color: i,
                    ..Default::default()
                })
                .collect(),
            ..Default::default()
        }],
        1,
        1,
        (900, 450),
    )?;
    Ok(())
}

/// Table 11: the filtered laser ratio of propane and wood at the table times.
fn write_table11(runs: &[SmokeRun], tt: &[f64], out: &ExperimentOutput) -> Result<(), EvalError> {
    let (propane, wood) = (find(runs, "propane"), find(runs, "wood"));
    if let (Some(p), Some(w)) = (propane, wood) {
        let (pl, _) = table_values(p, tt);
        let (wl, _) = table_values(w, tt);
        let rows: Vec<Vec<Option<f64>>> = tt
            .iter()
            .enumerate()
            .map(|(k, t)| {
                vec![
                    Some(*t),
                    pl[k],
                    seed::PROPANE_LASER.get(k).copied(),
                    wl[k],
                    seed::WOOD_LASER.get(k).copied(),
                ]
            })
            .collect();
        out.write_csv(
            "table11.csv",
            &[
                "time_after_arrival_s",
                "propane_ours",
                "propane_seed",
                "wood_ours",
                "wood_seed",
            ],
            &rows,
        )?;
    }
    Ok(())
}

/// Tables 15 and 16 (propane and wood: the laser, gravimetric and DRX routes of the
/// consistency analysis, section A.5.1) and their summary rows.
/// The seed's table 15 or 16: one fuel's laser, DRX and gravimetric readings.
struct SeedTable {
    /// The fuel's run.
    fuel: &'static str,
    /// The table's file.
    file: &'static str,
    /// Laser I/I0 at the five table times.
    laser: [f64; 5],
    /// DRX-100 mass concentration at the table times, mg/m^3.
    drx_mg: [f64; 5],
    /// Eq. 28's I/I0 from the DRX readings.
    drx_ratio: [f64; 5],
    /// Gravimetric mass concentration, mg/m^3.
    grav_mg: f64,
    /// Eq. 28's I/I0 from it.
    grav_ratio: f64,
    /// Two standard deviations of the laser's and the DRX's ratios.
    two_sigma: (f64, f64),
}

/// Tables 15 (propane) and 16 (wood) of the seed.
const SEED_TABLES: [SeedTable; 2] = [
    SeedTable {
        fuel: "propane",
        file: "table15_propane.csv",
        laser: seed::PROPANE_LASER,
        drx_mg: seed::PROPANE_DRX_MG,
        drx_ratio: seed::PROPANE_DRX_RATIO,
        grav_mg: 24.0,
        grav_ratio: 0.72,
        two_sigma: (0.14, 0.03),
    },
    SeedTable {
        fuel: "wood",
        file: "table16_wood.csv",
        laser: seed::WOOD_LASER,
        drx_mg: seed::WOOD_DRX_MG,
        drx_ratio: seed::WOOD_DRX_RATIO,
        grav_mg: 15.0,
        grav_ratio: 0.82,
        two_sigma: (0.11, 0.30),
    },
];

/// One fuel's readings at the table times: the laser's I/I0, the DRX's concentrations and
/// eq. 28's I/I0 from them and from the gravimetric concentration.
struct FuelReadings {
    laser: Vec<Option<f64>>,
    drx: Vec<Option<f64>>,
    drx_ratio: Vec<Option<f64>>,
    grav_ratio: Option<f64>,
}

impl FuelReadings {
    fn of(r: &SmokeRun, tt: &[f64], sigma: f64) -> Self {
        let (laser, drx) = table_values(r, tt);
        let l = r.path_m;
        let grav_ratio = r
            .gravimetric_mg
            .map(|m| mass_intensity_ratio(sigma, m / 1000.0, l));
        let drx_ratio = drx
            .iter()
            .map(|m| m.map(|m| mass_intensity_ratio(sigma, m / 1000.0, l)))
            .collect();
        Self {
            laser,
            drx,
            drx_ratio,
            grav_ratio,
        }
    }

    /// The laser's ratios that have a value.
    fn laser_values(&self) -> Vec<f64> {
        self.laser.iter().flatten().copied().collect()
    }

    /// The DRX's ratios that have a value.
    fn drx_values(&self) -> Vec<f64> {
        self.drx_ratio.iter().flatten().copied().collect()
    }
}

/// Tables 15 and 16 (the propane and wood tests' laser, DRX and gravimetric consistency), and
/// their summary rows.
fn consistency_tables(
    runs: &[SmokeRun],
    exp: &AppASmoke,
    out: &ExperimentOutput,
) -> Result<Vec<Row>, EvalError> {
    let c = &exp.config;
    let tt = &c.table_times_after_arrival_s;
    let mut summary_rows: Vec<Row> = Vec::new();
    for table in &SEED_TABLES {
        let Some(r) = find(runs, table.fuel) else {
            continue;
        };
        let readings = FuelReadings::of(r, tt, c.assumed_sigma_s_m2_per_g);
        write_consistency_table(table, r, &readings, tt, out)?;
        summary_rows.extend(consistency_rows(table, r, &readings, exp));
    }
    Ok(summary_rows)
}

/// One fuel's table (15 or 16): ours beside the seed's at each table time, the average and
/// two standard deviations.
fn write_consistency_table(
    table: &SeedTable,
    r: &SmokeRun,
    readings: &FuelReadings,
    tt: &[f64],
    out: &ExperimentOutput,
) -> Result<(), EvalError> {
    let FuelReadings {
        laser,
        drx,
        drx_ratio,
        grav_ratio,
    } = readings;
    let grav_ratio = *grav_ratio;
    let (seed_laser, seed_drx_mg, seed_drx_ratio) = (table.laser, table.drx_mg, table.drx_ratio);
    let (seed_grav_mg, seed_grav_ratio, seed_two_sigma) = (table.grav_mg, table.grav_ratio, table.two_sigma);
    let mut rows: Vec<Vec<String>> = Vec::new();
    for k in 0..tt.len() {
        rows.push(vec![
            fmt(Some(tt[k])),
            fmt(laser[k]),
            fmt(seed_laser.get(k).copied()),
            fmt(r.gravimetric_mg),
            fmt(Some(seed_grav_mg)),
            fmt(grav_ratio),
            fmt(Some(seed_grav_ratio)),
            fmt(drx[k]),
            fmt(seed_drx_mg.get(k).copied()),
            fmt(drx_ratio[k]),
            fmt(seed_drx_ratio.get(k).copied()),
        ]);
    }
    let laser_v: Vec<f64> = laser.iter().flatten().copied().collect();
    let drx_v: Vec<f64> = drx_ratio.iter().flatten().copied().collect();
    let seed_avg = |x: &[f64]| mean(x);
    rows.push(vec![
        "average".into(),
        fmt(mean(&laser_v)),
        fmt(seed_avg(&seed_laser)),
        String::new(),
        String::new(),
        fmt(grav_ratio),
        fmt(Some(seed_grav_ratio)),
        String::new(),
        String::new(),
        fmt(mean(&drx_v)),
        fmt(seed_avg(&seed_drx_ratio)),
    ]);
    rows.push(vec![
        "two_sigma".into(),
        fmt(two_sigma(&laser_v)),
        fmt(Some(seed_two_sigma.0)),
        String::new(),
        String::new(),
        String::new(),
        String::new(),
        String::new(),
        String::new(),
        fmt(two_sigma(&drx_v)),
        fmt(Some(seed_two_sigma.1)),
    ]);
    out.write_text_csv(
        table.file,
        &[
            "time_after_arrival_s",
            "laser_ratio_ours",
            "laser_ratio_seed",
            "gravimetric_mg_m3_ours",
            "gravimetric_mg_m3_seed",
            "gravimetric_ratio_ours",
            "gravimetric_ratio_seed",
            "drx_mg_m3_ours",
            "drx_mg_m3_seed",
            "drx_ratio_ours",
            "drx_ratio_seed",
        ],
        &rows,
    )?;
    Ok(())
}

/// One fuel's summary rows of tables 15 and 16.
fn consistency_rows(table: &SeedTable, r: &SmokeRun, readings: &FuelReadings, exp: &AppASmoke) -> Vec<Row> {
    let c = &exp.config;
    let (sigma, sigma_alt) = (c.assumed_sigma_s_m2_per_g, c.alternative_sigma_s_m2_per_g);
    let tt = &c.table_times_after_arrival_s;
    let l = r.path_m;
    let (seed_laser, seed_drx_mg, seed_drx_ratio) = (table.laser, table.drx_mg, table.drx_ratio);
    let (seed_grav_mg, seed_grav_ratio, seed_two_sigma) = (table.grav_mg, table.grav_ratio, table.two_sigma);
    let FuelReadings {
        laser,
        drx,
        grav_ratio,
        ..
    } = readings;
    let grav_ratio = *grav_ratio;
    let (laser_v, drx_v) = (readings.laser_values(), readings.drx_values());
    let seed_avg = |x: &[f64]| mean(x);
    let mut summary_rows: Vec<Row> = Vec::new();
    let name = &r.name;
    let by_construction = "the DRX's input concentration history is built from the seed's DRX readings, so \
        agreement of the mean is by construction; the layer's turbulence makes our 1-s readings fluctuate about it";
    summary_rows.push((
        format!("{name}.laser.intensity_ratio"),
        mean(&laser_v),
        seed_avg(&seed_laser),
        "",
        "mean filtered photodiode I/I0 at the five table times".into(),
    ));
    summary_rows.push((
        format!("{name}.laser.two_sigma"),
        two_sigma(&laser_v),
        Some(seed_two_sigma.0),
        "",
        "2 sample standard deviations over the five table times".into(),
    ));
    let laminar: Vec<f64> = tt
        .iter()
        .filter_map(|t| r.arrival_s.and_then(|a| r.laminar_at(a + t)))
        .collect();
    summary_rows.push((
        format!("{name}.laser.intensity_ratio_laminar"),
        mean(&laminar),
        None,
        "",
        "exact I/I0 at the five table times of the same smoke without its turbulent structure (a counterfactual: \
         the mean concentration, a flat interface)"
            .into(),
    ));
    summary_rows.push(gravimetric_mass_row(r, seed_grav_mg, exp));
    summary_rows.push((
        format!("{name}.gravimetric.intensity_ratio"),
        grav_ratio,
        Some(seed_grav_ratio),
        "",
        format!("eq. 28 with sigma_s = {sigma} m^2/g, L_p = {} m", fmt(Some(l))),
    ));
    summary_rows.push((
        format!("{name}.drx.mass_concentration_mg_m3"),
        mean(&drx.iter().flatten().copied().collect::<Vec<_>>()),
        seed_avg(&seed_drx_mg),
        "mg/m^3",
        by_construction.into(),
    ));
    summary_rows.push((
        format!("{name}.drx.intensity_ratio"),
        mean(&drx_v),
        seed_avg(&seed_drx_ratio),
        "",
        format!("eq. 28 with sigma_s = {sigma} m^2/g; {by_construction}"),
    ));
    summary_rows.push((
        format!("{name}.drx.two_sigma"),
        two_sigma(&drx_v),
        Some(seed_two_sigma.1),
        "",
        by_construction.into(),
    ));
    if name == "propane" {
        summary_rows.extend(alternative_sigma_rows(r, drx, sigma_alt, by_construction));
    }
    for (k, t) in tt.iter().enumerate() {
        summary_rows.push((
            format!("{name}.laser.t{}.intensity_ratio", *t as i64),
            laser[k],
            seed_laser.get(k).copied(),
            "",
            "table 11: filtered photodiode I/I0".into(),
        ));
    }
    summary_rows
}

/// A fuel's gravimetric mass concentration: the filter's time average over its flow.
fn gravimetric_mass_row(r: &SmokeRun, seed_grav_mg: f64, exp: &AppASmoke) -> Row {
    let name = &r.name;
    let flow_min = exp
        .runs
        .iter()
        .find(|(f, _)| &f.name == name)
        .map_or(0.0, |(f, _)| f.gravimetric_flow_min);
    (
        format!("{name}.gravimetric.mass_concentration_mg_m3"),
        r.gravimetric_mg,
        Some(seed_grav_mg),
        "mg/m^3",
        format!(
            "time average over the {} min flow from arrival; ideal filter (capture efficiency {})",
            fmt(Some(flow_min)),
            exp.config.gravimetric_capture_efficiency
        ),
    )
}

/// The propane test's gravimetric and DRX intensity ratios by eq. 28 with the seed's alternative
/// scattering coefficient (`sigma_alt`, 6.5 m^2/g), beside the seed's 0.79 and 0.59.
fn alternative_sigma_rows(
    r: &SmokeRun,
    drx: &[Option<f64>],
    sigma_alt: f64,
    by_construction: &str,
) -> Vec<Row> {
    let l = r.path_m;
    let g = r
        .gravimetric_mg
        .map(|m| mass_intensity_ratio(sigma_alt, m / 1000.0, l));
    let d: Vec<f64> = drx
        .iter()
        .flatten()
        .map(|m| mass_intensity_ratio(sigma_alt, m / 1000.0, l))
        .collect();
    vec![
        (
            "propane.sigma6_5.gravimetric.intensity_ratio".into(),
            g,
            Some(0.79),
            "",
            format!("eq. 28 with sigma_s = {sigma_alt} m^2/g"),
        ),
        (
            "propane.sigma6_5.drx.intensity_ratio".into(),
            mean(&d),
            Some(0.59),
            "",
            format!("eq. 28 with sigma_s = {sigma_alt} m^2/g; {by_construction}"),
        ),
    ]
}

/// The latex foam analysis of section A.5.2: gravimetric, laser and DRX-100 rows.
fn latex_rows(runs: &[SmokeRun], exp: &AppASmoke) -> Vec<Row> {
    let c = &exp.config;
    let sigma = c.assumed_sigma_s_m2_per_g;
    let path_of = |r: &SmokeRun| r.path_m;
    let mut summary_rows: Vec<Row> = Vec::new();
    if let Some(r) = find(runs, "latex") {
        let l = path_of(r);
        let grav_ratio = r
            .gravimetric_mg
            .map(|m| mass_intensity_ratio(sigma, m / 1000.0, l));
        let flow = exp
            .runs
            .iter()
            .find(|(f, _)| f.name == "latex")
            .map_or(5.0, |(f, _)| f.gravimetric_flow_min);
        let window = filtered_over_flow(r, flow);
        let at_drx = r.arrival_s.map(|a| a + c.latex_drx_delay_s);
        let drx_mg = at_drx.and_then(|t| r.drx_at(t));
        summary_rows.push((
            "latex.gravimetric.mass_concentration_mg_m3".into(),
            r.gravimetric_mg,
            Some(470.0),
            "mg/m^3",
            format!(
                "time average over the {} min flow from arrival (ideal filter)",
                fmt(Some(flow))
            ),
        ));
        summary_rows.push((
            "latex.gravimetric.intensity_ratio".into(),
            grav_ratio,
            Some(0.002),
            "",
            format!("eq. 28 with sigma_s = {sigma} m^2/g, L_p = {} m", fmt(Some(l))),
        ));
        summary_rows.push((
            "latex.laser.intensity_ratio".into(),
            mean(&window),
            Some(0.0),
            "",
            "mean filtered I/I0 over the gravimetric flow (seed: 0 +0.008, in the noise floor)".into(),
        ));
        summary_rows.push((
            "latex.drx100.mass_concentration_mg_m3".into(),
            drx_mg,
            Some(100.0),
            "mg/m^3",
            format!(
                "DRX {} s after arrival; our input history was built from this seed reading, so agreement is by construction",
                fmt(Some(c.latex_drx_delay_s))
            ),
        ));
        summary_rows.push((
            "latex.drx100.intensity_ratio".into(),
            drx_mg.map(|m| mass_intensity_ratio(sigma, m / 1000.0, l)),
            Some(0.26),
            "",
            "eq. 28 with the DRX reading 15 s after arrival (an input history built from the seed's reading: by construction)".into(),
        ));
        summary_rows.push((
            "latex.laser_at_drx100.intensity_ratio".into(),
            at_drx.and_then(|t| r.filtered_at(t)),
            Some(0.24),
            "",
            "filtered photodiode I/I0 15 s after arrival".into(),
        ));
        // Section A.5.2: "the precision of the laser intensity ratio in time is low, with change
        // by one second causing a variation on the order of 0.1" (at I/I0 about 0.24).
        let one_second = at_drx.and_then(|t| one_second_change(r, t));
        summary_rows.push((
            "latex.laser_at_drx100.one_second_change".into(),
            one_second,
            Some(0.1),
            "",
            "mean absolute change of the raw photodiode I/I0 from one 1-s reading to the next over the 20 s around \
             the DRX-100 time (the seed: 'on the order of 0.1'; the photodiode noise alone gives about 0.005)"
                .into(),
        ));
        let saturated = r.drx_saturated.iter().any(|s| *s);
        summary_rows.push((
            "latex.drx.saturated".into(),
            Some(if saturated { 1.0 } else { 0.0 }),
            Some(1.0),
            "",
            "1 when the DRX reached its 150 mg/m^3 maximum (the seed's did); by construction (the latex concentration history is built from the seed's readings, which saturated)".into(),
        ));
    }
    summary_rows
}

/// The filtered photodiode readings over the gravimetric filter's flow of `flow_min` minutes
/// from the smoke's arrival (none when it never arrives).
fn filtered_over_flow(r: &SmokeRun, flow_min: f64) -> Vec<f64> {
    r.arrival_s
        .map(|a| {
            r.times
                .iter()
                .zip(&r.filtered)
                .filter(|(t, _)| **t >= a && **t <= a + flow_min * 60.0)
                .map(|(_, v)| *v)
                .collect()
        })
        .unwrap_or_default()
}

/// The mean absolute change of the raw photodiode I/I0 from one 1-s reading to the next over
/// the 20 readings around time `t_s`.
fn one_second_change(r: &SmokeRun, t_s: f64) -> Option<f64> {
    let k = r.index_at(t_s)?;
    let (lo, hi) = (k.saturating_sub(10), (k + 10).min(r.raw.len() - 1));
    let steps: Vec<f64> = (lo..hi).map(|i| (r.raw[i + 1] - r.raw[i]).abs()).collect();
    mean(&steps)
}

/// Visibility, optical thickness, photodiode noise and arrival of each smoke (sections A.4.2,
/// A.5.3).
fn visibility_rows(runs: &[SmokeRun], c: &scenarios::experiments::AppASmokeFile) -> Vec<Row> {
    let vis_c = c.visibility_constant;
    let path_of = |r: &SmokeRun| r.path_m;
    let mut summary_rows: Vec<Row> = Vec::new();
    for r in runs {
        let l = path_of(r);
        let floor = r.noise_floor();
        let min_filtered = r.filtered.iter().copied().fold(f64::INFINITY, f64::min);
        let measured_vis =
            visibility_from_extinction(extinction_from_intensity_ratio(min_filtered.max(floor), l), vis_c);
        let min_true = r.true_ratio.iter().copied().fold(f64::INFINITY, f64::min);
        let true_vis = visibility_from_extinction(extinction_from_intensity_ratio(min_true, l), vis_c);
        let seed_note = match r.name.as_str() {
            "latex" => "seed: below 1 m",
            "propane" => "seed: above 10 m except two momentary decreases",
            _ => "seed: above 10 m",
        };
        let floor_note = if min_filtered <= floor {
            "; the photodiode reached its noise floor, so this bounds the true minimum from above"
        } else {
            ""
        };
        summary_rows.push((
            format!("{}.min_visibility_m", r.name),
            Some(measured_vis),
            None,
            "m",
            format!("C = {vis_c}, from the filtered photodiode{floor_note}; {seed_note}"),
        ));
        summary_rows.push((
            format!("{}.min_visibility_true_m", r.name),
            Some(true_vis),
            None,
            "m",
            "from the exact optical depth".into(),
        ));
        summary_rows.push((
            format!("{}.max_optical_thickness", r.name),
            Some(-min_true.ln()),
            None,
            "",
            format!(
                "eq. 31 over the {} m path; {}",
                fmt(Some(l)),
                if r.name == "latex" {
                    "seed: well over 1 (optically thick)"
                } else {
                    "seed: well below 1 (optically thin)"
                }
            ),
        ));
        let seed_std = match r.name.as_str() {
            "latex" => 0.0041,
            "propane" => 0.0014,
            _ => 0.0020,
        };
        summary_rows.push((format!("{}.laser.baseline_std", r.name), r.baseline_std, Some(seed_std), "",
            "standard deviation of the raw reading before the smoke arrives: the configured noise, the seed's baseline standard deviation (calibration), recovered by construction".into()));
        summary_rows.push((
            format!("{}.arrival_s", r.name),
            r.arrival_s,
            None,
            "s",
            format!(
                "first of two consecutive raw readings {} noise standard deviations below the clear baseline",
                c.arrival_noise_sigmas
            ),
        ));
    }
    summary_rows
}

/// The room's ceiling temperature peaks against the seed's (section A.4.1: 107, 117 and
/// 254 C) and the fires' peak heat release.
fn room_rows(runs: &[SmokeRun]) -> Vec<Row> {
    let mut summary_rows: Vec<Row> = Vec::new();
    for r in runs {
        let seed_peak = match r.name.as_str() {
            "latex" => Some(107.0),
            "propane" => Some(117.0),
            "wood" => Some(254.0),
            _ => None,
        };
        let peak = r
            .room_c
            .iter()
            .flat_map(|row| row.iter().copied())
            .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))));
        summary_rows.push((
            format!("{}.room.peak_ceiling_c", r.name),
            peak,
            seed_peak,
            "C",
            "peak gas temperature at the room's ceiling thermocouples: MQH's hot layer plus Alpert's ceiling jet \
             (sim::thermal::Room) from the fire's heat release history (derived from the seed's fuel, with assumed \
             properties: the timeline CSVs say which), computed, not an input"
                .into(),
        ));
        summary_rows.push((
            format!("{}.room.peak_heat_release_kw", r.name),
            Some(r.heat_release_kw.iter().cloned().fold(0.0, f64::max)),
            None,
            "kW",
            "peak of the fire's heat release history (an input)".into(),
        ));
    }
    summary_rows
}

/// The experiment's notes.
fn notes(runs: &[SmokeRun], exp: &AppASmoke, out: &ExperimentOutput) -> String {
    format!(
        "The three tests run in the `{}` scenario with its two-zone smoke layer; the laser crosses the hallway \
         ({} m path) 1.1 m in at 1.5 m height, the gravimetric sampler and DRX sit 1.2 m in at 1.6 m. \
         The concentration histories are inputs built from the seed's own measurements (latex: the gravimetric \
         average and the DRX reading 15 s after arrival; propane and wood: the DRX readings of tables 15-16), \
         with the true mass-specific extinction of DESIGN.md (9 m^2/g for latex and wood, 6.5 for propane). \
         The photodiode, the filters and the DRX are simulated: ideal filters and an ideal DRX response.\n\n\
         {}\n\n\
         What this shows: without the turbulence (the `_laminar` rows, a counterfactual) the laser, gravimetric and \
         DRX routes of section A.5.2 agree with each other for one smoke, up to photodiode noise and time \
         averaging. With it, the laser sees more light than the mean concentration implies (propane: I/I0 {} against \
         {} laminar; the seed's laser read {}, above its DRX's 0.49-0.59): the interface dips below the beam part of \
         the time and exp is convex, so path-averaged extinction under-reads the mean concentration near an \
         interface, a mechanism that could explain part of the seed's laser-DRX disagreement. The point DRX becomes intermittent \
         where the seed's was steady. The seed's instruments also disagreed for propane's filters (24 mg/m^3 \
         where its DRX read 54); the seed attributes this to sub-micron soot passing its 1-um filters, which our \
         ideal filters do not model. Rows marked as built from the DRX agree by construction in their mean.\n\n\
         Figures 85-87 (b) give the layer's instantaneous gas temperature at points 0.1 m below the hallway ceiling \
         (the two-zone layer's ceiling temperatures of appA-smoke.toml with the turbulent structure on top, no \
         thermocouple lag, so the spikes are sharper than a thermocouple's). For propane and wood the layer's \
         temperature at the fire-room end is the seed's own room peak (117 and 254 C), an input, so the hallway half \
         repeats it by construction. Figures 85-87 (a) compute the room's ceiling gas instead, from each fire's \
         heat release history (the seed's 35 kW propane burner; the wood crib's rate from its stick geometry by \
         Babrauskas's crib correlation; the latex block's energy over an assumed burning time): McCaffrey, \
         Quintiere and Harkleroad's hot-layer correlation for the 3 m x 3 m gypsum room with its doorway, plus \
         Alpert's ceiling jet at each thermocouple's distance from the plume. Both are quasi-steady (the gas \
         follows the heat release without lag and cools as soon as the fire dies), the jet is added to the layer as \
         if the plume entrained ambient air (an upper estimate near the plume), and the room's thermocouple places \
         are assumed. The `room.peak_ceiling_c` rows compare the computed peaks with the seed's (section A.4.1).",
        exp.runs
            .first()
            .map_or("hallway-large-scale", |(_, s)| s.name.as_str()),
        crate::summary::format_number(runs[0].path_m),
        match exp
            .runs
            .first()
            .and_then(|(_, s)| s.world.smoke.structure.as_ref())
        {
            Some(t) => format!(
                "The layer is turbulent (the scenario's `[smoke.turbulence]`: concentration fluctuations of intensity \
                 {} and integral scale {} m, a wavy interface whose time-mean profile is an error function of width {} m, \
                 advected with the layer's flow), and the instruments sit just above the mean interface, in its mixing \
                 zone.",
                crate::summary::format_number(t.spec().intensity),
                crate::summary::format_number(t.spec().length_scale_m),
                crate::summary::format_number(t.spec().interface_std_m * std::f64::consts::SQRT_2),
            ),
            None => "The layer is laminar.".to_string(),
        },
        out.summary
            .ours("propane.laser.intensity_ratio")
            .map_or("-".into(), crate::summary::format_number),
        out.summary
            .ours("propane.laser.intensity_ratio_laminar")
            .map_or("-".into(), crate::summary::format_number),
        mean(&seed::PROPANE_LASER).map_or("-".into(), crate::summary::format_number),
    )
}
