//! Running an experiment for several seeds on this machine and joining them (`reproduce`,
//! `run <id> --seeds N`); a cluster runs the same seeds as an array job (`sweep --seeds N`).

use super::join::join_seeds;
use crate::EvalError;
use crate::experiments::{Experiment, RunOptions, Scale, run_into};
use std::path::{Path, PathBuf};

/// The experiments `reproduce` replicates over seeds: those whose conclusions are rankings
/// (the ch3 filter tables, the hallway's sensors and fused map, the fusion variants).
pub const REPRODUCE_REPLICATED: [&str; 4] = [
    "ch3-filters-object",
    "ch3-filters-boundary",
    "ch4-hallway",
    "fusion-variants",
];

/// The most seeds one `--seeds` run takes on one machine (a cluster sweep takes more).
pub const MAX_LOCAL_SEEDS: usize = 100;

/// The seeds `reproduce` runs of each experiment of [`REPRODUCE_REPLICATED`] by default: 5 at
/// the default scale, 3 at quick scale (enough for an interval, short enough for CI), 1 (none)
/// at full scale, whose filter grids are a cluster's work (`sweep <id> --full --seeds R`).
pub fn default_seeds(scale: Scale) -> usize {
    match scale {
        Scale::Quick => 3,
        Scale::Default => 5,
        Scale::Full => 1,
    }
}

/// Whether the first seed's result is already in `out_dir/<id>/` (written by this same
/// process with the same options) or must be run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FirstSeed {
    /// `out_dir/<id>/` holds it (checked against its `run.toml`).
    Done,
    /// Run it into `out_dir/<id>/` first.
    Run,
}

/// Runs `experiment` for `seeds` consecutive seeds from `options.seed`, the first into
/// `out_dir/<id>/` and the others into `out_dir/.replicates-<id>/` (removed once joined, or on
/// failure), and joins them into `out_dir/<id>-seeds/`. `progress` hears of each seed run
/// (seed, seconds). Same seeds, same result, whatever the thread count.
pub fn run_replicates(
    experiment: &dyn Experiment,
    out_dir: &Path,
    options: &RunOptions,
    seeds: usize,
    first: FirstSeed,
    mut progress: impl FnMut(u64, f64),
) -> Result<PathBuf, EvalError> {
    let id = experiment.id();
    if !(2..=MAX_LOCAL_SEEDS).contains(&seeds) {
        return Err(EvalError::Usage(format!(
            "--seeds {seeds}: replicates need 2 to {MAX_LOCAL_SEEDS} seeds on one machine (`smokebench sweep {id} --seeds N` splits more over a cluster)"
        )));
    }
    if options.shard.is_some() || options.record.is_some() {
        return Err(EvalError::Usage(format!(
            "--seeds: replicates of {id} run whole, unrecorded experiments (not --shard or --mcap)"
        )));
    }
    let last = (seeds as u64 - 1).checked_add(options.seed).ok_or_else(|| {
        EvalError::Usage(format!(
            "--seed {} --seeds {seeds}: the seeds overflow",
            options.seed
        ))
    })?;
    let work = out_dir.join(format!(".replicates-{id}"));
    if work.exists() {
        std::fs::remove_dir_all(&work).map_err(|e| EvalError::io(&work, e))?;
    }
    let result = (|| {
        let mut runs = Vec::with_capacity(seeds);
        for seed in options.seed..=last {
            let seed_options = RunOptions {
                seed,
                ..options.clone()
            };
            let started = std::time::Instant::now();
            let dir = if seed == options.seed {
                match first {
                    FirstSeed::Done => out_dir.join(id),
                    FirstSeed::Run => run_into(experiment, out_dir, &seed_options)?,
                }
            } else {
                run_into(
                    experiment,
                    &work.join("seeds").join(seed.to_string()),
                    &seed_options,
                )?
            };
            if seed != options.seed || first == FirstSeed::Run {
                progress(seed, started.elapsed().as_secs_f64());
            }
            runs.push((seed, dir));
        }
        join_seeds(id, options.scale, &runs, 1, out_dir)
    })();
    if work.exists() {
        std::fs::remove_dir_all(&work).map_err(|e| EvalError::io(&work, e))?;
    }
    result
}
