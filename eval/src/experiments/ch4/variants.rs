//! `fusion-variants`: the ch4-hallway fused frames through every fusion variant (the fusion
//! issue's comparison: the seed's Dempster-Shafer fusion against single sensors, no
//! separation, Bayesian log-odds, Yager's rule, and accumulation over frames).

use super::hallway::{HallwayOptions, HallwayRun, PHASES, phase_mean, run_hallway};
use super::{REGIONS, STATES};
use crate::EvalError;
use crate::experiments::{Experiment, RunOptions, Scale};
use crate::figures::{BarPanel, bar_chart};
use crate::fusion_metrics::Measure;
use crate::output::ExperimentOutput;
use crate::summary::format_decimals;
use pipeline::fusion::Variant;
use scenarios::experiments::Ch4;
use std::time::Instant;

/// The `fusion-variants` experiment.
pub struct FusionVariantsExperiment;

impl Experiment for FusionVariantsExperiment {
    fn id(&self) -> &'static str {
        "fusion-variants"
    }

    fn description(&self) -> &'static str {
        "The hallway fire test's fused frames through every fusion variant (DS, no separation, Bayes, Yager, accumulated)"
    }

    fn config_name(&self) -> Option<&'static str> {
        Some("ch4")
    }

    fn scene_keys(&self) -> Option<crate::experiments::SceneKeys> {
        Some(super::HALLWAY_SCENE)
    }

    fn run(&self, options: &RunOptions, out: &mut ExperimentOutput) -> Result<(), EvalError> {
        let started = Instant::now();
        let (text, file) = options.config_text(self)?;
        let mut ch4 = Ch4::from_toml(&text, &file)?;
        ch4.set_seed(options.seed);
        let h = &ch4.config.hallway;
        let frames = match options.scale {
            Scale::Quick => h.quick_frames,
            _ => h.frames,
        };
        let variants: Vec<(&str, Variant)> = Variant::ALL.iter().map(|v| (v.name(), *v)).collect();
        let run = run_hallway(
            &ch4,
            &HallwayOptions {
                frames,
                seed: options.seed,
                variants: &variants,
                keep_figures: false,
                recorder: None,
            },
        )?;
        let t = Instant::now();
        write_variants_csv(&run, &variants, out)?;
        write_variants_figure(&run, &variants, out)?;
        push_summary(&run, &variants, out);
        out.note(&variant_notes(&run, &variants));
        let mut timings = run.timings.clone();
        timings.add("figures and files", t.elapsed().as_secs_f64());
        timings.log("fusion-variants", started);
        Ok(())
    }
}

/// variants.csv: every variant's accuracy and inaccuracy per state, region and phase, against
/// exact truth and by the seed's protocol.
fn write_variants_csv(
    run: &HallwayRun,
    variants: &[(&str, Variant)],
    out: &mut ExperimentOutput,
) -> Result<(), EvalError> {
    let mut rows = Vec::new();
    for (name, _) in variants {
        for state in STATES {
            for region in REGIONS {
                for phase in PHASES {
                    let get = |pick: fn(&crate::harness::MapScore) -> f64| {
                        phase_mean(run, name, state, region, phase, pick)
                            .map(|v| format!("{v:.5}"))
                            .unwrap_or_default()
                    };
                    rows.push(vec![
                        name.to_string(),
                        state.name().to_string(),
                        region.to_string(),
                        phase.to_string(),
                        get(|s| s.truth.accuracy),
                        get(|s| s.truth.inaccuracy),
                        get(|s| s.baseline.map_or(f64::NAN, |b| b.accuracy)),
                        get(|s| s.baseline.map_or(f64::NAN, |b| b.inaccuracy)),
                    ]);
                }
            }
        }
    }
    out.write_text_csv(
        "variants.csv",
        &[
            "variant",
            "state",
            "region",
            "phase",
            "accuracy",
            "inaccuracy",
            "seed_protocol_accuracy",
            "seed_protocol_inaccuracy",
        ],
        &rows,
    )?;
    Ok(())
}

/// variants.png: each state's accuracy and inaccuracy, overall, per variant and phase.
fn write_variants_figure(
    run: &HallwayRun,
    variants: &[(&str, Variant)],
    out: &ExperimentOutput,
) -> Result<(), EvalError> {
    let categories: Vec<String> = variants.iter().map(|(n, _)| n.to_string()).collect();
    let mut panels = Vec::new();
    for state in STATES {
        for metric in Measure::ALL {
            let series = PHASES
                .iter()
                .map(|phase| {
                    (
                        phase.to_string(),
                        variants
                            .iter()
                            .map(|(n, _)| {
                                phase_mean(run, n, state, "overall", phase, |s| metric.of(&s.truth))
                            })
                            .collect(),
                    )
                })
                .collect();
            panels.push(BarPanel {
                title: format!("{} {metric}, overall, by phase", state.name()),
                y_label: metric.name().into(),
                categories: categories.clone(),
                series,
                y_range: None,
            });
        }
    }
    bar_chart(&out.path("variants.png"), &panels, 2, 2, (1500, 900))?;
    Ok(())
}

/// The summary: every variant's overall accuracy and inaccuracy per state and phase.
fn push_summary(run: &HallwayRun, variants: &[(&str, Variant)], out: &mut ExperimentOutput) {
    for (name, _) in variants {
        for state in STATES {
            for metric in Measure::ALL {
                for phase in PHASES {
                    let ours = phase_mean(run, name, state, "overall", phase, |s| metric.of(&s.truth));
                    out.summary.push(
                        &format!("{name}.{}.overall.{metric}.{phase}", state.name()),
                        ours,
                        None,
                        "fraction",
                        "mean over the phase's fused frames, against exact truth",
                    );
                }
            }
        }
    }
}

fn variant_notes(run: &HallwayRun, variants: &[(&str, Variant)]) -> String {
    use pipeline::fusion::VoxelState;
    let g = |v: &str, state: VoxelState, metric: Measure, phase: &str| {
        phase_mean(run, v, state, "overall", phase, |s| metric.of(&s.truth))
    };
    let f = |v: Option<f64>| format_decimals(v, 3);
    let mut s = format!(
        "The {} fused frames of the hallway test (seed {} frames) through {} variants, scored against exact truth; \
         `ds-accumulated` combines each frame's fused evidence into one persistent map with Dempster's rule.\n\n",
        run.fused.len(),
        run.frames.len(),
        variants.len()
    );
    let occ = VoxelState::Occupied;
    for phase in ["dense", "all"] {
        let (ds, nosep) = (
            g("ds", occ, Measure::Inaccuracy, phase),
            g("ds-no-separation", occ, Measure::Inaccuracy, phase),
        );
        s.push_str(&format!(
            "- Occupied inaccuracy ({phase}): ds {}, ds-no-separation {} (seed: without separation, smoke \
             becomes false occupied voxels).\n",
            f(ds),
            f(nosep),
        ));
    }
    for state in [occ, VoxelState::Free] {
        let mut ranked: Vec<(&str, f64)> = variants
            .iter()
            .filter_map(|(n, _)| g(n, state, Measure::Accuracy, "all").map(|v| (*n, v)))
            .collect();
        ranked.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(b.0)));
        let listed: Vec<String> = ranked
            .iter()
            .map(|(n, v)| format!("{n} {v:.3} ({})", f(g(n, state, Measure::Inaccuracy, "all"))))
            .collect();
        let above_ds: Vec<&str> = match g("ds", state, Measure::Accuracy, "all") {
            Some(ds) => ranked.iter().filter(|(_, v)| *v > ds).map(|(n, _)| *n).collect(),
            None => Vec::new(),
        };
        s.push_str(&format!(
            "- {} accuracy over the whole test, highest first (inaccuracy in brackets): {}. {}\n",
            if state == occ { "Occupied" } else { "Free" },
            listed.join(", "),
            if above_ds.is_empty() {
                "No variant scores above ds.".to_string()
            } else {
                format!(
                    "Above ds, the seed's method: {} (this run's seed alone; `fusion-variants-seeds`, which `reproduce` and `run --seeds N` write, orders the variants only where the seeds separate them).",
                    above_ds.join(", ")
                )
            }
        ));
    }
    let same_scores = |a: &str, b: &str| {
        run.fused.iter().all(|f| {
            let pick = |n: &str| {
                f.scores
                    .iter()
                    .filter(|s| s.map == n)
                    .map(|s| (s.truth, s.baseline))
                    .collect::<Vec<_>>()
            };
            pick(a) == pick(b)
        })
    };
    if same_scores("ds", "yager") {
        s.push_str(
            "- `yager` scores exactly as `ds` in every frame: a state is the larger of the two masses when it \
             passes the 0.1 threshold, and the normalisation by 1 - K that separates the rules scales both \
             masses alike, so it changes a state only where the larger mass lies between 0.1 (1 - K) and 0.1; \
             in these frames that band holds no scored voxel whose state would change.\n",
        );
    }
    s
}
