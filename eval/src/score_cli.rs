//! Scoring any map against exact truth: `smokebench score`. The map is a `voxels.csv` in the
//! format `smokebench fuse` writes (`level,ix,iy,iz,x,y,z,size,occupied,free,state`; every
//! place once, at the finest level covering it; voxels not listed are unknown), from any
//! producer.

use crate::EvalError;
use crate::fusion_metrics::{StateScore, truth_states};
use crate::harness::{Regions, score_states};
use pipeline::Point3;
use pipeline::fusion::{FusionSpace, StateMap, VoxelState};
use std::path::{Path, PathBuf};

/// The header of `voxels.csv`.
pub const VOXELS_HEADER: &str = "level,ix,iy,iz,x,y,z,size,occupied,free,state";

/// Bytes a `voxels.csv` row may take on average (a file larger than this times the space's
/// voxels is refused before it is read).
const MAX_ROW_BYTES: u64 = 256;

/// What `smokebench score` does.
#[derive(Clone, Debug)]
pub struct ScoreArgs {
    /// Built-in scenario name or scenario file.
    pub scenario: String,
    /// Scene time, s.
    pub time_s: f64,
    /// The map.
    pub voxels: PathBuf,
    /// The fusion space's sensor origin (default: the scenario's LIDAR).
    pub origin: Option<Point3<f64>>,
    /// The LIDAR whose position is the origin (default: the first spinning one).
    pub lidar: Option<String>,
    /// Height range of the fusion space, m.
    pub vertical: Option<(f64, f64)>,
    /// Heights of slices scored besides the whole space, m.
    pub slice_z: Vec<f64>,
    /// Truth free voxels lie within this distance of the origin, m.
    pub truth_max_range_m: f64,
    /// Output folder for `scores.csv` (none: print only).
    pub out: Option<PathBuf>,
}

/// One score of the map.
#[derive(Clone, Debug, PartialEq)]
pub struct MapScoreRow {
    /// State.
    pub state: VoxelState,
    /// `overall` or `slice_z<height>`.
    pub region: String,
    /// The score.
    pub score: StateScore,
}

/// Reads a `voxels.csv` made on `space`; every row must be a voxel of the space (level,
/// indices, centre and size agree), listed once, and not covered by a finer level.
pub fn read_voxels(path: &Path, space: &FusionSpace) -> Result<StateMap, EvalError> {
    let limit = MAX_ROW_BYTES * space.voxel_count() as u64 + 4096;
    let size = std::fs::metadata(path).map_err(|e| EvalError::io(path, e))?.len();
    if size > limit {
        return Err(EvalError::data(
            path,
            format!(
                "{size} bytes is more than a map of this fusion space's {} voxels can take ({limit} bytes)",
                space.voxel_count()
            ),
        ));
    }
    let text = std::fs::read_to_string(path).map_err(|e| EvalError::io(path, e))?;
    let mut lines = text.lines();
    let header = lines.next().unwrap_or_default().trim();
    if header != VOXELS_HEADER {
        return Err(EvalError::data(
            path,
            format!(
                "line 1: header is '{header}', expected '{VOXELS_HEADER}' (the format of smokebench fuse)"
            ),
        ));
    }
    let levels = space.levels();
    let mut states = StateMap {
        levels: levels
            .iter()
            .map(|g| vec![VoxelState::Unknown; g.len()])
            .collect(),
    };
    let mut listed: Vec<Vec<bool>> = levels.iter().map(|g| vec![false; g.len()]).collect();
    for (n, line) in lines.enumerate() {
        let line_no = n + 2;
        if line.trim().is_empty() {
            continue;
        }
        let bad = |what: String| EvalError::data(path, format!("line {line_no}: {what}"));
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        if f.len() != 11 {
            return Err(bad(format!("{} fields, expected 11", f.len())));
        }
        let int = |i: usize, name: &str| -> Result<usize, EvalError> {
            f[i].parse::<usize>()
                .map_err(|_| bad(format!("{name} '{}' is not a whole number", f[i])))
        };
        let num = |i: usize, name: &str| -> Result<f64, EvalError> {
            f[i].parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(format!("{name} '{}' is not a finite number", f[i])))
        };
        let level = int(0, "level")?;
        let Some(grid) = levels.get(level) else {
            return Err(bad(format!(
                "level {level}: the fusion space has levels 0..{}",
                levels.len() - 1
            )));
        };
        let index = [int(1, "ix")?, int(2, "iy")?, int(3, "iz")?];
        if (0..3).any(|a| index[a] >= grid.dims[a]) {
            return Err(bad(format!(
                "voxel {index:?} of level {level} is outside its {:?} voxels: the map was made on another \
                 fusion space (check --origin and --vertical)",
                grid.dims
            )));
        }
        let centre = [num(4, "x")?, num(5, "y")?, num(6, "z")?];
        let expected = grid.center(index);
        let size = num(7, "size")?;
        if (0..3).any(|a| (centre[a] - expected[a]).abs() > 0.01 * grid.voxel_size[a])
            || (size - grid.voxel_size[0]).abs() > 1e-6 * grid.voxel_size[0].max(1.0)
        {
            return Err(bad(format!(
                "voxel {index:?} of level {level} has centre {centre:?} and size {size}; the fusion space's is \
                 {:?} with size {}: the map was made on another fusion space (check --origin and --vertical)",
                expected.map(|v| (v * 1000.0).round() / 1000.0),
                grid.voxel_size[0]
            )));
        }
        num(8, "occupied")?;
        num(9, "free")?;
        let Some(state) = state_named(f[10]) else {
            return Err(bad(format!("state '{}' is not occupied, free or unknown", f[10])));
        };
        let li = grid.linear(index);
        if space.is_covered(level, li) {
            return Err(bad(format!(
                "voxel {index:?} of level {level} is covered by a finer level (list each place once, at the \
                 finest level)"
            )));
        }
        if std::mem::replace(&mut listed[level][li], true) {
            return Err(bad(format!("voxel {index:?} of level {level} is listed twice")));
        }
        states.levels[level][li] = state;
    }
    Ok(states)
}

/// The voxel state a voxels.csv names in its `state` column.
fn state_named(name: &str) -> Option<VoxelState> {
    match name {
        "occupied" => Some(VoxelState::Occupied),
        "free" => Some(VoxelState::Free),
        "unknown" => Some(VoxelState::Unknown),
        _ => None,
    }
}

/// Scores `map` against `truth` per state over the whole space and each slice.
pub fn score_all(space: &FusionSpace, map: &StateMap, truth: &StateMap, slice_z: &[f64]) -> Vec<MapScoreRow> {
    let slices: Vec<(String, f64)> = slice_z
        .iter()
        .map(|&z| (crate::suite::slice_name(z), z))
        .collect();
    let names: Vec<(&str, f64)> = slices.iter().map(|(n, z)| (n.as_str(), *z)).collect();
    score_states(space, map, truth, &Regions::overall_and(&names))
        .into_iter()
        .map(|(state, region, score)| MapScoreRow { state, region, score })
        .collect()
}

/// Runs `smokebench score`: the truth of the scene at the time, the map read, the scores
/// (written to `scores.csv` under `out` when given).
pub fn run_score(args: &ScoreArgs) -> Result<Vec<MapScoreRow>, EvalError> {
    if !args.time_s.is_finite() {
        return Err(EvalError::Usage(format!(
            "--time {} is not a finite number",
            args.time_s
        )));
    }
    let scenario = scenarios::load(&args.scenario)?;
    let origin = match (args.origin, &args.lidar) {
        (Some(o), None) => o,
        (Some(_), Some(_)) => return Err(EvalError::Usage("give --origin or --lidar, not both".into())),
        (None, name) => {
            let lidar = scenario
                .rig
                .lidars
                .iter()
                .find(|l| name.as_ref().map_or(l.spin.is_some(), |n| &l.name == n));
            match lidar {
                Some(l) => Point3::from(l.origin_in_world()),
                None => {
                    let names: Vec<&str> = scenario.rig.lidars.iter().map(|l| l.name.as_str()).collect();
                    return Err(EvalError::Usage(format!(
                        "{}: {} (lidars [{}]); give --origin X,Y,Z (the fusion space's sensor origin)",
                        scenario.file,
                        match name {
                            Some(n) => format!("no LIDAR '{n}'"),
                            None => "no spinning LIDAR to place the fusion space at".into(),
                        },
                        names.join(", ")
                    )));
                }
            }
        }
    };
    let space = FusionSpace::seed_levels(origin, args.vertical)?;
    let map = read_voxels(&args.voxels, &space)?;
    // Truth of the scene's geometry at the time (static in every scene today; the time is
    // there for scenes whose objects move).
    let truth = truth_states(
        &scenario.world.geometry,
        &space,
        origin,
        args.truth_max_range_m,
        true,
    );
    let rows = score_all(&space, &map, &truth, &args.slice_z);
    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir).map_err(|e| EvalError::io(dir, e))?;
        let path = dir.join("scores.csv");
        crate::output::atomic_write(&path, |p| {
            std::fs::write(p, score_table(&rows, ",")).map_err(|e| EvalError::io(p, e))
        })?;
    }
    Ok(rows)
}

/// The rows of `score` as a table with a header, fields separated by `sep` (`,` for
/// `scores.csv`, a tab for the terminal): `state region accuracy inaccuracy truth_voxels
/// matched mismatched`, the two scores to 5 decimals.
pub fn score_table(rows: &[MapScoreRow], sep: &str) -> String {
    let header = [
        "state",
        "region",
        "accuracy",
        "inaccuracy",
        "truth_voxels",
        "matched",
        "mismatched",
    ];
    let mut text = header.join(sep) + "\n";
    for r in rows {
        let fields = [
            r.state.name().to_string(),
            r.region.to_string(),
            format!("{:.5}", r.score.accuracy),
            format!("{:.5}", r.score.inaccuracy),
            r.score.truth.to_string(),
            r.score.matched.to_string(),
            r.score.mismatched.to_string(),
        ];
        text.push_str(&(fields.join(sep) + "\n"));
    }
    text
}
