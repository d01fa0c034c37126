//! The `smokebench` command line.

use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand, ValueEnum};
use eval::experiments::{self, RunOptions, Scale};
use std::path::PathBuf;
use std::process::ExitCode;

/// smokebench: a simulation-and-evaluation benchmark harness for robotic rangefinding in fire
/// smoke, reproducing "Rangefinding in Fire Smoke Environments".
/// `stereo --align`: the intensity alignment of the right image (seed sections 3.2.1, 3.4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum AlignArg {
    /// No alignment.
    None,
    /// The mean offset between the images.
    Offset,
    /// A linear fit of right to left intensities.
    Linear,
    /// Linear when the scene is thermally diverse, offset when it is about isothermal.
    Auto,
}

impl AlignArg {
    fn method(self) -> pipeline::alignment::AlignMethod {
        use pipeline::alignment::AlignMethod;
        match self {
            AlignArg::None => AlignMethod::None,
            AlignArg::Offset => AlignMethod::Offset,
            AlignArg::Linear => AlignMethod::Linear,
            AlignArg::Auto => AlignMethod::Auto,
        }
    }
}

/// `stereo --match`: what the SAD matcher compares.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum MatchOn {
    /// The (aligned, filtered) intensities.
    Intensity,
    /// The Sobel gradient magnitude (seed section 3.5.1.1.1, figure 52).
    Sobel,
}

#[derive(Parser, Debug)]
#[command(name = "smokebench", version, about, long_about = None)]
struct Cli {
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long, global = true, value_parser = clap::value_parser!(u16).range(1..))]
    threads: Option<u16>,
    /// Override a constant of scenarios/data/constants.toml for this run, NAME=VALUE
    /// (repeatable; recorded in each result's run.toml).
    #[arg(long = "constant", global = true, value_parser = parse_constant)]
    constants: Vec<(String, f64)>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
#[allow(
    clippy::large_enum_variant,
    reason = "parsed once per process: the size of its largest variant costs nothing, and boxing it would only obscure the clap derive"
)]
enum Command {
    /// List experiments (or built-in scenarios), one per line: id, tab, description.
    List {
        /// List built-in scenarios instead.
        #[arg(long, conflicts_with = "suites")]
        scenarios: bool,
        /// List built-in density suites instead.
        #[arg(long)]
        suites: bool,
    },
    /// Run one experiment into DIR/<id>/.
    Run(RunArgs),
    /// Run every experiment, then write DIR/REPORT.md.
    Reproduce(ReproduceArgs),
    /// Write a scenario's exact truth depth (and every sensor output that exists) at a time.
    Render(RenderArgs),
    /// Join the result folders of the shards of one sweep (`run ... --shard K/N`, `suite ...
    /// --shard K/N`, or a sweep folder of `smokebench sweep`) into one complete result in
    /// DIR/<id>/; refused while any shard is missing.
    Merge(MergeArgs),
    /// Write (and with --slurm submit) a sharded workload as a Slurm array job of N tasks
    /// and a merge job that runs once every task has succeeded: DIR/array.sh, merge.sh,
    /// submit.sh, sweep.toml; the tasks write DIR/shards/K/ (replicates DIR/seeds/S/).
    Sweep(SweepArgs),
    /// Run a density suite (a built-in name or SUITE.toml) into DIR/<name>/: scores.csv,
    /// summary.csv, figures; optionally check it against a golden scores.csv.
    Suite(SuiteArgs),
    /// Rewrite DIR/REPORT.md from the experiment folders in DIR.
    Report {
        /// Results folder.
        #[arg(long, default_value = "results")]
        out: PathBuf,
    },
    /// Run the LWIR stereo pipeline on a recorded (rectified) pair.
    Stereo(StereoArgs),
    /// Run one filter on one image (or list the filters with --list).
    Filter {
        /// List every filter with its parameters.
        #[arg(long)]
        list: bool,
        /// Filter name (seed spelling).
        #[arg(long, required_unless_present = "list")]
        name: Option<String>,
        /// Parameter key=value (repeatable).
        #[arg(long = "param", value_parser = eval::pipeline_cli::parse_param)]
        params: Vec<(String, String)>,
        /// Input image (PNG or PFM).
        #[arg(long = "in", required_unless_present = "list")]
        input: Option<PathBuf>,
        /// Output PFM.
        #[arg(long, required_unless_present = "list")]
        out: Option<PathBuf>,
    },
    /// Fuse a recorded LIDAR cloud (and an LWIR stereo cloud) into a multi-resolution voxel
    /// map (section 4.2): writes voxels.csv and PNG slices.
    Fuse(FuseArgs),
    /// Score a map (a voxels.csv in the format of `fuse`, from any producer) against the
    /// exact truth of a scene: accuracy and inaccuracy per state, overall and per slice.
    Score(ScoreArgs),
    /// Measure the speed of the hot paths on this machine.
    Bench {
        /// Fewer repetitions.
        #[arg(long)]
        quick: bool,
        /// Run only this group of benchmarks (repeatable; default: all).
        #[arg(long, value_name = "NAME",
              value_parser = clap::builder::PossibleValuesParser::new(eval::bench::BENCHMARKS.iter().map(|b| b.name)))]
        only: Vec<String>,
    },
}

/// The arguments of `smokebench run`.
#[derive(Args, Debug)]
struct RunArgs {
    /// Experiment id (see `smokebench list`).
    id: String,
    /// Results folder.
    #[arg(long, default_value = "results")]
    out: PathBuf,
    /// Experiment seed.
    #[arg(long, allow_negative_numbers = true, default_value_t = 1)]
    seed: u64,
    /// Small and fast (CI scale).
    #[arg(long, conflicts_with = "full")]
    quick: bool,
    /// Everything the seed did.
    #[arg(long)]
    full: bool,
    /// Run slice K of N of a sweep's jobs, e.g. 3/8.
    #[arg(long, value_parser = parse_shard)]
    shard: Option<(usize, usize)>,
    #[command(flatten)]
    changes: SceneChanges,
    /// Also write the run's frames as an MCAP recording of ROS 2 messages,
    /// DIR/<id>/recording.mcap (ch4-hallway, ch4-saffir, moving-robot).
    #[arg(long)]
    mcap: bool,
    /// Chunk compression of the recording: zstd, lz4 or none.
    #[arg(long, default_value = "zstd", requires = "mcap")]
    mcap_compression: String,
    /// Also run the next N - 1 seeds (from --seed on; 2 to 100) and join all N into
    /// DIR/<id>-seeds/: means, 95% intervals, per-seed values and, for the experiments
    /// that rank, rankings that order two items only where the seeds separate them.
    #[arg(long, conflicts_with_all = ["shard", "mcap"])]
    seeds: Option<usize>,
}

/// The arguments of `smokebench reproduce`.
#[derive(Args, Debug)]
struct ReproduceArgs {
    /// Results folder.
    #[arg(long, default_value = "results")]
    out: PathBuf,
    /// Experiment seed.
    #[arg(long, allow_negative_numbers = true, default_value_t = 1)]
    seed: u64,
    /// Small and fast (CI scale).
    #[arg(long, conflicts_with = "full")]
    quick: bool,
    /// Everything the seed did.
    #[arg(long)]
    full: bool,
    /// Seeds of the replicated experiments (ch3-filters-object, ch3-filters-boundary,
    /// ch4-hallway, fusion-variants), joined into DIR/<id>-seeds/ (default 5, 3 with
    /// --quick, 1 with --full; 1: no replicates).
    #[arg(long)]
    seeds: Option<usize>,
}

/// The arguments of `smokebench render`.
#[derive(Args, Debug)]
struct RenderArgs {
    /// Built-in scenario name or path to a scenario TOML file.
    scenario: String,
    /// Scenario time, s.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true, value_parser = parse_finite)]
    time: f64,
    /// Output folder.
    #[arg(long, default_value = "render")]
    out: PathBuf,
    /// Seed of the sensor noise and the smoke's turbulence.
    #[arg(long, allow_negative_numbers = true, default_value_t = 1)]
    seed: u64,
    /// Also write every LWIR camera's raw counts undistorted (PFM).
    #[arg(long, conflicts_with = "mcap")]
    undistort: bool,
    /// Write one MCAP recording of ROS 2 messages (images, camera info, clouds, truth
    /// depth, /tf_static) over --from..--to instead of the files.
    #[arg(long)]
    mcap: Option<PathBuf>,
    /// First frame of the recording, s (default: --time).
    #[arg(long, requires = "mcap", allow_negative_numbers = true, value_parser = parse_finite)]
    from: Option<f64>,
    /// Last frame of the recording at most, s (default: the first).
    #[arg(long, requires = "mcap", allow_negative_numbers = true, value_parser = parse_finite)]
    to: Option<f64>,
    /// Time between frames of the recording, s (each LIDAR cloud covers one step).
    #[arg(long, requires = "mcap", default_value_t = 1.0, allow_negative_numbers = true, value_parser = parse_finite)]
    step: f64,
    /// Chunk compression of the recording: zstd, lz4 or none.
    #[arg(long, default_value = "zstd")]
    mcap_compression: String,
}

/// The arguments of `smokebench merge`.
#[derive(Args, Debug)]
struct MergeArgs {
    /// The shards' result folders (each DIR/<id>/ of a `run --shard`), or one sweep folder
    /// (with its sweep.toml).
    #[arg(required = true)]
    shards: Vec<PathBuf>,
    /// Results folder (default: results; for a sweep folder, the sweep folder itself).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Only list the shards that are absent or incomplete and how to resubmit them (exit
    /// status 3 when any is, 0 when all are complete); merge nothing.
    #[arg(long)]
    missing: bool,
}

/// The arguments of `smokebench sweep`.
#[derive(Args, Debug)]
struct SweepArgs {
    /// An experiment with jobs (ch3-filters-object, ch3-filters-boundary, sensitivity),
    /// a suite (built-in name or SUITE.toml), or with --seeds any experiment; with
    /// --resubmit, the folder of an earlier sweep.
    workload: String,
    /// Tasks of the array job (shards), at most the workload's jobs.
    #[arg(long, allow_negative_numbers = true, required_unless_present = "resubmit")]
    tasks: Option<usize>,
    /// Seed replicates: run the experiment for this many seeds from --seed on (each a
    /// whole run), split over the tasks; merged into DIR/<id>-seeds/ (mean, sd, range).
    #[arg(long, allow_negative_numbers = true)]
    seeds: Option<usize>,
    /// Experiment seed (replicates: the first seed).
    #[arg(long, allow_negative_numbers = true, default_value_t = 1)]
    seed: u64,
    /// Small and fast (CI scale).
    #[arg(long, conflicts_with = "full")]
    quick: bool,
    /// Everything the seed did (the whole table 6 grid for the ch3 sweeps).
    #[arg(long)]
    full: bool,
    /// Submit through sbatch (the array, then the merge job with --dependency=afterok)
    /// and print the job ids; without it, only write the scripts.
    #[arg(long)]
    slurm: bool,
    /// Submit again only the tasks of the sweep folder WORKLOAD that are absent or
    /// incomplete, and a new merge job after them (needs --slurm; scheduler options
    /// given now replace the sweep's).
    #[arg(long, requires = "slurm")]
    resubmit: bool,
    /// Slurm partition.
    #[arg(long)]
    partition: Option<String>,
    /// Wall-clock limit of each task and of the merge job, HH:MM:SS or D-HH:MM:SS.
    #[arg(long)]
    time: Option<String>,
    /// CPUs of each task (its --threads); default 1.
    #[arg(long, allow_negative_numbers = true, value_parser = clap::value_parser!(u16).range(1..))]
    cpus_per_task: Option<u16>,
    /// Memory of each task, e.g. 2G (default: the cluster's).
    #[arg(long)]
    mem: Option<String>,
    /// Account charged.
    #[arg(long)]
    account: Option<String>,
    /// At most this many tasks of the array run at once (#SBATCH --array=1-N%M).
    #[arg(long, allow_negative_numbers = true)]
    max_running: Option<usize>,
    /// The sweep folder (default: sweeps/<name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// The smokebench binary the tasks run, as the compute nodes see it (default: this
    /// one).
    #[arg(long)]
    binary: Option<PathBuf>,
    /// The experiment's scene and configuration changes, passed on to every task's `run`.
    #[command(flatten)]
    changes: SceneChanges,
}

/// A user's scene and configuration changes to an experiment (`run`, and `sweep` for its
/// tasks).
#[derive(Args, Debug)]
struct SceneChanges {
    /// A scenario file replacing the experiment's scene (it names the sensors the
    /// experiment uses; its own smoke replaces the configuration's).
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// An experiment configuration replacing scenarios/data/experiments/<chapter>.toml.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Change one key of the configuration, KEY=VALUE (repeatable), e.g.
    /// --set hallway.frames=20.
    #[arg(long = "set", value_parser = parse_set)]
    set: Vec<(String, String)>,
}

/// The arguments of `smokebench suite`.
#[derive(Args, Debug)]
struct SuiteArgs {
    /// Built-in suite name (`smokebench list --suites`) or path to a suite TOML file.
    suite: String,
    /// Results folder.
    #[arg(long, default_value = "results")]
    out: PathBuf,
    /// Seed of the noise and the smoke's turbulence.
    #[arg(long, allow_negative_numbers = true, default_value_t = 1)]
    seed: u64,
    /// Shorter LIDAR clouds (the suite's quick_frame_s).
    #[arg(long)]
    quick: bool,
    /// Run slice K of N of the levels, e.g. 2/3 (join them with `smokebench merge`).
    #[arg(long, value_parser = parse_shard)]
    shard: Option<(usize, usize)>,
    /// A golden scores.csv: exit 3 when any accuracy falls more than the tolerance below
    /// it or any inaccuracy rises more than the tolerance above it.
    #[arg(long)]
    check: Option<PathBuf>,
    /// Tolerance of --check.
    #[arg(long, allow_negative_numbers = true, default_value_t = eval::suite::DEFAULT_TOLERANCE, value_parser = parse_tolerance)]
    tolerance: f64,
    /// Also write the scores to this file, as a golden for later --check runs.
    #[arg(long)]
    write_golden: Option<PathBuf>,
}

/// The arguments of `smokebench stereo`.
#[derive(Args, Debug)]
struct StereoArgs {
    /// Left image (PNG 8/16-bit or PFM).
    #[arg(long, required_unless_present = "mcap")]
    left: Option<PathBuf>,
    /// Right image.
    #[arg(long, required_unless_present = "mcap")]
    right: Option<PathBuf>,
    /// Match every pair of an MCAP recording instead (images, camera models and baseline
    /// from it): DIR/frame_NNNN/ per pair and DIR/frames.csv.
    #[arg(long, requires_all = ["left_topic", "right_topic"])]
    mcap: Option<PathBuf>,
    /// The recording's left Image topic, e.g. /a35_left/image_raw.
    #[arg(long, requires = "mcap")]
    left_topic: Option<String>,
    /// The recording's right Image topic.
    #[arg(long, requires = "mcap")]
    right_topic: Option<String>,
    /// Smallest disparity searched.
    #[arg(long, allow_negative_numbers = true, default_value_t = 0)]
    min_disparity: usize,
    /// Largest disparity searched.
    #[arg(long, allow_negative_numbers = true)]
    max_disparity: usize,
    /// SAD window size (odd).
    #[arg(long = "box", allow_negative_numbers = true)]
    box_size: usize,
    /// Match quality cutoff between best and second-best cost.
    #[arg(long, allow_negative_numbers = true, value_parser = parse_finite_f32)]
    cutoff: f32,
    /// Left-right consistency tolerance, px.
    #[arg(long, allow_negative_numbers = true, default_value_t = 1)]
    lr_tolerance: u32,
    /// Filter to apply to both images (seed name, e.g. StereoWienFC).
    #[arg(long)]
    filter: Option<String>,
    /// Filter parameter key=value (repeatable).
    #[arg(long = "param", value_parser = eval::pipeline_cli::parse_param)]
    params: Vec<(String, String)>,
    /// Intensity alignment of the right image.
    #[arg(long, value_enum, default_value_t = AlignArg::Offset)]
    align: AlignArg,
    /// Match on intensity or on the Sobel gradient magnitude.
    #[arg(long = "match", value_enum, default_value_t = MatchOn::Sobel)]
    match_on: MatchOn,
    /// Fill holes by diamond morphology.
    #[arg(long)]
    fill_in: bool,
    /// Diamond radius of the fill-in.
    #[arg(long, allow_negative_numbers = true, default_value_t = 2)]
    fill_radius: usize,
    /// Fraction of the diamond that must agree.
    #[arg(long, default_value_t = 0.5, allow_negative_numbers = true, value_parser = parse_finite)]
    fill_threshold: f64,
    /// Baseline, m (with --focal, writes cloud.ply).
    #[arg(long, allow_negative_numbers = true, value_parser = parse_finite)]
    baseline: Option<f64>,
    /// Focal length, px.
    #[arg(long, allow_negative_numbers = true, value_parser = parse_finite)]
    focal: Option<f64>,
    /// A sensors.toml (written by render): undistort the images with the pair's camera
    /// models and write cloud.ply in the world frame. Needs --pair.
    #[arg(long, requires = "pair")]
    sensors: Option<PathBuf>,
    /// The stereo pair of --sensors.
    #[arg(long, requires = "sensors")]
    pair: Option<String>,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
}

/// The arguments of `smokebench fuse`.
#[derive(Args, Debug)]
struct FuseArgs {
    /// LIDAR cloud: PLY with x y z intensity (ascii or binary).
    #[arg(long, required_unless_present = "mcap")]
    lidar: Option<PathBuf>,
    /// Fuse every LIDAR frame of an MCAP recording instead (clouds, transforms and poses
    /// from it): DIR/frame_NNNN/ per frame and DIR/frames.csv.
    #[arg(long, requires = "lidar_topic")]
    mcap: Option<PathBuf>,
    /// The recording's LIDAR PointCloud2 topic, e.g. /lidar_spin/points.
    #[arg(long, requires = "mcap")]
    lidar_topic: Option<String>,
    /// The recording's LWIR stereo cloud topic (x y z disparity cost), e.g. /a35/points.
    #[arg(long, requires = "mcap")]
    lwir_topic: Option<String>,
    /// Fit the separation curve from the recording's first N LIDAR frames (clear air),
    /// unless --curve or --baseline gives it.
    #[arg(long, allow_negative_numbers = true, requires = "mcap", default_value_t = 0)]
    baseline_frames: usize,
    /// Clear-condition LIDAR cloud to fit the separation curve from (writes curve.csv).
    #[arg(long)]
    baseline: Option<PathBuf>,
    /// A separation curve written by an earlier run.
    #[arg(long)]
    curve: Option<PathBuf>,
    /// LWIR stereo cloud: PLY with x y z disparity cost.
    #[arg(long)]
    lwir: Option<PathBuf>,
    /// Fusion variant: lidar-only, lwir-only, ds, ds-no-separation, bayes, yager,
    /// ds-accumulated.
    #[arg(long, default_value = "ds")]
    variant: String,
    /// Fusion frame from LIDAR frame: 16 numbers, row-major 4x4.
    #[arg(long, value_parser = eval::fuse_cli::parse_matrix, allow_hyphen_values = true)]
    world_from_lidar: Option<[[f64; 4]; 4]>,
    /// Fusion frame from left-camera frame: 16 numbers, row-major 4x4.
    #[arg(long, value_parser = eval::fuse_cli::parse_matrix, allow_hyphen_values = true)]
    world_from_camera: Option<[[f64; 4]; 4]>,
    /// Height range of the voxel space, LO,HI in m (fusion frame).
    #[arg(long, value_parser = eval::fuse_cli::parse_range, allow_hyphen_values = true)]
    vertical: Option<(f64, f64)>,
    /// Height of a PNG slice, m (repeatable; default the LIDAR's height).
    #[arg(long, allow_negative_numbers = true, value_parser = parse_finite)]
    slice_z: Vec<f64>,
    /// Fuse clouds even when most of their points fall outside the fusion space (by
    /// default refused as being in another frame).
    #[arg(long)]
    allow_outside: bool,
    /// The moving platform's poses (CSV t_s,x_m,y_m,z_m,qw,qx,qy,qz of world_from_base):
    /// the LIDAR cloud is then in the base frame (after --world-from-lidar, which is then
    /// base_from_lidar) with per-point `time`, and is deskewed beam by beam.
    #[arg(long)]
    poses: Option<PathBuf>,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
}

/// The arguments of `smokebench score`.
#[derive(Args, Debug)]
struct ScoreArgs {
    /// Built-in scenario name or path to a scenario TOML file.
    #[arg(long)]
    scenario: String,
    /// Scene time, s.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true, value_parser = parse_finite)]
    time: f64,
    /// The map: voxels.csv (level,ix,iy,iz,x,y,z,size,occupied,free,state).
    #[arg(long)]
    voxels: PathBuf,
    /// The fusion space's sensor origin X,Y,Z in m (default: the scenario's LIDAR).
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
    origin: Option<pipeline::Point3<f64>>,
    /// The LIDAR whose position is the origin (default: the first spinning one).
    #[arg(long)]
    lidar: Option<String>,
    /// Height range of the voxel space, LO,HI in m.
    #[arg(long, value_parser = eval::fuse_cli::parse_range, allow_hyphen_values = true)]
    vertical: Option<(f64, f64)>,
    /// Height of a slice scored besides the whole space, m (repeatable).
    #[arg(long, allow_negative_numbers = true, value_parser = parse_finite)]
    slice_z: Vec<f64>,
    /// Truth free voxels lie within this distance of the origin, m.
    #[arg(long, default_value_t = 12.0, allow_negative_numbers = true, value_parser = parse_finite)]
    truth_max_range: f64,
    /// Folder for scores.csv (default: print only).
    #[arg(long)]
    out: Option<PathBuf>,
}

fn parse_finite(s: &str) -> Result<f64, String> {
    s.trim()
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| format!("'{s}' is not a finite number"))
}

fn parse_finite_f32(s: &str) -> Result<f32, String> {
    parse_finite(s).and_then(|v| {
        let x = v as f32;
        x.is_finite()
            .then_some(x)
            .ok_or_else(|| format!("'{s}' is beyond the range of a 32-bit float"))
    })
}

fn parse_set(s: &str) -> Result<(String, String), String> {
    let (k, v) = s
        .split_once('=')
        .ok_or_else(|| format!("'{s}' is not KEY=VALUE (a key of the experiment's configuration)"))?;
    if k.trim().is_empty() {
        return Err(format!("'{s}' has no key"));
    }
    Ok((k.trim().to_string(), v.trim().to_string()))
}

fn parse_point(s: &str) -> Result<pipeline::Point3<f64>, String> {
    let v: Vec<&str> = s.split(',').collect();
    if v.len() != 3 {
        return Err(format!("'{s}' is not X,Y,Z"));
    }
    Ok(pipeline::Point3::new(
        parse_finite(v[0])?,
        parse_finite(v[1])?,
        parse_finite(v[2])?,
    ))
}

fn parse_tolerance(s: &str) -> Result<f64, String> {
    parse_finite(s).and_then(|v| {
        if (0.0..=1.0).contains(&v) {
            Ok(v)
        } else {
            Err(format!("'{s}' is not a tolerance in [0, 1]"))
        }
    })
}

fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let err = || format!("'{s}' is not K/N with 1 <= K <= N");
    let (k, n) = s.split_once('/').ok_or_else(err)?;
    let (k, n): (usize, usize) = (
        k.trim().parse().map_err(|_| err())?,
        n.trim().parse().map_err(|_| err())?,
    );
    if k == 0 || n == 0 || k > n {
        return Err(err());
    }
    Ok((k, n))
}

fn parse_constant(s: &str) -> Result<(String, f64), String> {
    let (name, value) = s
        .split_once('=')
        .ok_or_else(|| format!("'{s}' is not NAME=VALUE (a constant of scenarios/data/constants.toml)"))?;
    let v: f64 = value
        .trim()
        .parse()
        .map_err(|_| format!("'{value}' is not a number"))?;
    if !v.is_finite() {
        return Err(format!("'{value}' is not a finite number"));
    }
    Ok((name.trim().to_string(), v))
}

/// The scheduler options given on the command line (unset: the sweep's or the default).
struct SlurmGiven {
    partition: Option<String>,
    time: Option<String>,
    cpus_per_task: Option<u16>,
    mem: Option<String>,
    account: Option<String>,
    max_running: Option<usize>,
}

impl SlurmGiven {
    /// `base` with the given options replacing its own.
    fn over(self, base: eval::sweep::SlurmOptions) -> eval::sweep::SlurmOptions {
        eval::sweep::SlurmOptions {
            partition: self.partition.or(base.partition),
            time: self.time.or(base.time),
            cpus_per_task: self.cpus_per_task.unwrap_or(base.cpus_per_task),
            mem: self.mem.or(base.mem),
            account: self.account.or(base.account),
            max_running: self.max_running.or(base.max_running),
        }
    }
}

/// `path` made absolute against the current folder (without resolving links).
fn absolute(path: &std::path::Path) -> Result<PathBuf> {
    std::path::absolute(path).with_context(|| format!("cannot make {} absolute", path.display()))
}

/// The binary the tasks run: `--binary`, or this one.
fn task_binary(binary: Option<PathBuf>) -> Result<PathBuf> {
    let path = match binary {
        Some(b) => absolute(&b)?,
        None => std::env::current_exe().context("cannot find this smokebench binary (give --binary)")?,
    };
    if !path.is_file() {
        anyhow::bail!("--binary {}: no such file", path.display());
    }
    Ok(path)
}

/// The plan of `smokebench sweep WORKLOAD`.
#[allow(clippy::too_many_arguments)]
fn sweep_plan(
    workload: &str,
    tasks: usize,
    seeds: Option<usize>,
    seed: u64,
    scale: Scale,
    given: SlurmGiven,
    out: Option<PathBuf>,
    binary: Option<PathBuf>,
    constants: &[(String, f64)],
    overrides: eval::sweep::PlanOverrides,
) -> Result<eval::sweep::SweepPlan> {
    use eval::sweep::Workload;
    let workload = if let Some(seeds) = seeds {
        Workload::Replicates {
            id: workload.to_string(),
            seeds,
        }
    } else if experiments::find(workload).is_some() {
        Workload::Experiment {
            id: workload.to_string(),
        }
    } else if eval::suite::builtin_suites().iter().any(|(n, _)| *n == workload) {
        Workload::Suite {
            source: workload.to_string(),
            name: workload.to_string(),
        }
    } else if std::path::Path::new(workload).is_file() {
        let suite = eval::suite::Suite::load(workload)?;
        Workload::Suite {
            source: absolute(std::path::Path::new(workload))?.display().to_string(),
            name: suite.file.name,
        }
    } else {
        Workload::Experiment {
            id: workload.to_string(),
        }
    };
    let dir = absolute(&out.unwrap_or_else(|| PathBuf::from("sweeps").join(workload.result_name())))?;
    let mut plan = eval::sweep::SweepPlan::new(workload, tasks, seed, scale, task_binary(binary)?, dir)?;
    plan.slurm = given.over(plan.slurm);
    plan.constants = constants.iter().cloned().collect();
    plan.overrides = overrides;
    plan.check()?;
    Ok(plan)
}

/// Writes the sweep's scripts (refusing a folder that holds another sweep's results) and,
/// with `slurm`, submits it.
fn run_sweep(plan: &eval::sweep::SweepPlan, slurm: bool) -> Result<()> {
    let dir = &plan.dir;
    if dir.join("sweep.toml").is_file() {
        let old = eval::sweep::SweepPlan::read(dir)?;
        let same = old.workload == plan.workload
            && old.tasks == plan.tasks
            && old.seed == plan.seed
            && old.scale == plan.scale
            && old.constants == plan.constants;
        let has_results = dir.join("shards").exists() || dir.join("seeds").exists();
        if !same && has_results {
            anyhow::bail!(
                "{}: holds a sweep of {} ({} tasks, seed {}, {} scale) with results; choose another --out or remove it",
                dir.display(),
                old.workload.result_name(),
                old.tasks,
                old.seed,
                old.scale
            );
        }
    }
    let written = eval::sweep::write_scripts(plan)?;
    let units = plan.units()?;
    eprintln!(
        "sweep of {} ({} scale, seed {}): {units} {} in {} tasks of {} CPU(s) each; wrote {}",
        plan.workload.result_name(),
        plan.scale,
        plan.seed,
        plan.unit_name(),
        plan.tasks,
        plan.slurm.cpus_per_task,
        dir.display()
    );
    if slurm {
        let submitted = eval::sweep::submit(plan, None)?;
        record_submission(plan, &submitted);
        eprintln!(
            "submitted array job {} ({} tasks) and merge job {} (after every task succeeds); the merged result will be {}",
            submitted.array_job,
            plan.tasks,
            submitted.merge_job,
            dir.join(plan.workload.result_name()).display()
        );
        println!("array_job={}", submitted.array_job);
        println!("merge_job={}", submitted.merge_job);
    } else {
        for f in written {
            println!("{}", f.display());
        }
        eprintln!(
            "submit with {} (or smokebench sweep ... --slurm)",
            dir.join("submit.sh").display()
        );
    }
    Ok(())
}

/// Appends the job ids to DIR/jobs.log (best effort: the ids are printed anyway).
fn record_submission(plan: &eval::sweep::SweepPlan, s: &eval::sweep::Submitted) {
    use std::io::Write as _;
    let tasks: Vec<String> = s.tasks.iter().map(|k| k.to_string()).collect();
    if let Ok(mut f) = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(plan.dir.join("jobs.log"))
    {
        let _ = writeln!(
            f,
            "array_job={} merge_job={} tasks={}",
            s.array_job,
            s.merge_job,
            tasks.join(",")
        );
    }
}

/// `sweep DIR --resubmit --slurm`: submits the tasks of DIR that are absent or incomplete
/// and a merge job after them.
fn run_resubmit(dir: &std::path::Path, given: SlurmGiven, binary: Option<PathBuf>) -> Result<()> {
    let mut plan = eval::sweep::SweepPlan::read(dir)?;
    let report = eval::sweep::check_sweep(dir)?;
    let missing = report.missing_tasks();
    if missing.is_empty() {
        eprintln!("{}: nothing to resubmit", report.headline());
        return Ok(());
    }
    plan.slurm = given.over(plan.slurm);
    if binary.is_some() {
        plan.binary = task_binary(binary)?;
    }
    eval::sweep::write_scripts(&plan)?;
    let submitted = eval::sweep::submit(&plan, Some(&missing))?;
    record_submission(&plan, &submitted);
    eprintln!(
        "{}; resubmitted them as array job {} and merge job {}",
        report.headline(),
        submitted.array_job,
        submitted.merge_job
    );
    println!("array_job={}", submitted.array_job);
    println!("merge_job={}", submitted.merge_job);
    Ok(())
}

fn scale(quick: bool, full: bool) -> Scale {
    if quick {
        Scale::Quick
    } else if full {
        Scale::Full
    } else {
        Scale::Default
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                let _ = e.print();
                return if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                    ExitCode::from(2)
                } else {
                    ExitCode::SUCCESS
                };
            }
            eprintln!("{} (see smokebench --help)", one_line(&e.to_string()));
            return ExitCode::from(2);
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.downcast_ref::<eval::suite::CheckFailed>().is_some() => {
            eprintln!("check failed: {e}");
            ExitCode::from(3)
        }
        Err(e) if e.downcast_ref::<eval::sweep::Incomplete>().is_some() => {
            eprintln!("incomplete: {e}");
            ExitCode::from(3)
        }
        Err(e) => {
            // Each cause once: errors that print their source (a file's I/O error) are not
            // followed by it again.
            let mut message = String::new();
            for cause in e.chain().map(|c| c.to_string()) {
                if message.is_empty() {
                    message = cause;
                } else if !message.ends_with(&cause) {
                    message = format!("{message}: {cause}");
                }
            }
            eprintln!("error: {message}");
            ExitCode::from(1)
        }
    }
}

/// clap's error text as one line, not its usage block: the first line, and when it ends in a
/// colon (e.g. "the following required arguments were not provided:") the list under it.
fn one_line(text: &str) -> String {
    let mut lines = text.lines().skip_while(|l| l.trim().is_empty());
    let Some(first) = lines.next() else {
        return "invalid arguments".into();
    };
    if !first.trim_end().ends_with(':') {
        // A refused value names the values clap takes on a line of its own: keep them.
        return match text
            .lines()
            .map(str::trim)
            .find(|l| l.starts_with("[possible values:"))
        {
            Some(values) => format!("{first} {values}"),
            None => first.to_string(),
        };
    }
    let listed: Vec<&str> = lines
        .take_while(|l| !l.trim().is_empty())
        .map(str::trim)
        .collect();
    format!("{} {}", first.trim_end(), listed.join(", "))
}

fn run(cli: Cli) -> Result<()> {
    // A bad SMOKEBENCH_SIMD is refused before any work (the kernels would fall back silently).
    pipeline::simd_backend()?;
    if let Some(n) = cli.threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(usize::from(n))
            .build_global()
            .context("cannot set up the thread pool")?;
    }
    if !cli.constants.is_empty() {
        let mut overrides = std::collections::BTreeMap::new();
        for (name, v) in &cli.constants {
            if overrides.insert(name.clone(), *v).is_some() {
                anyhow::bail!("--constant {name} is given twice");
            }
        }
        scenarios::constants::set_overrides(&overrides)?;
    }
    match cli.command {
        Command::List { suites: true, .. } => {
            for (name, text) in eval::suite::builtin_suites() {
                let description = toml::from_str::<toml::Table>(text)
                    .ok()
                    .and_then(|t| t.get("description").and_then(|d| d.as_str()).map(str::to_string))
                    .unwrap_or_default();
                println!("{name}\t{description}");
            }
        }
        Command::List { scenarios: true, .. } => {
            for b in scenarios::builtin_scenarios() {
                let description = toml::from_str::<toml::Table>(b.toml)
                    .ok()
                    .and_then(|t| t.get("description").and_then(|d| d.as_str()).map(str::to_string))
                    .unwrap_or_default();
                println!("{}\t{}", b.name, description);
            }
        }
        Command::List { scenarios: false, .. } => {
            for e in experiments::all() {
                println!("{}\t{}", e.id(), e.description());
            }
        }
        Command::Run(a) => a.run()?,
        Command::Reproduce(a) => a.run()?,
        Command::Render(a) => a.run()?,
        Command::Merge(a) => a.run()?,
        Command::Sweep(a) => a.run(&cli.constants)?,
        Command::Suite(a) => a.run()?,
        Command::Score(a) => a.run()?,
        Command::Report { out } => {
            eval::report::write_report(
                &out,
                "Written by `smokebench report` from the experiment folders here.",
            )?;
            eprintln!("wrote {}", out.join("REPORT.md").display());
        }
        Command::Stereo(a) => a.run()?,
        Command::Filter { list: true, .. } => print!("{}", eval::pipeline_cli::filter_list()),
        Command::Filter {
            name,
            params,
            input,
            out,
            ..
        } => {
            let (Some(name), Some(input), Some(out)) = (name, input, out) else {
                anyhow::bail!("filter needs --name, --in and --out (or --list)");
            };
            eval::pipeline_cli::run_filter(&name, &params, &input, &out)?;
            println!("{}", out.display());
        }
        Command::Fuse(a) => a.run()?,
        Command::Bench { quick, only } => {
            for f in eval::bench::run(quick, &only)? {
                println!("{:<40} {:>10.2} {:<8} ({})", f.name, f.value, f.unit, f.detail);
            }
        }
    }
    Ok(())
}

impl RunArgs {
    /// Runs `smokebench run`.
    fn run(self) -> Result<()> {
        let Self {
            id,
            out,
            seed,
            quick,
            full,
            shard,
            changes:
                SceneChanges {
                    scenario,
                    config,
                    set,
                },
            mcap,
            mcap_compression,
            seeds,
        } = self;
        let record = mcap
            .then(|| eval::recording::Compression::from_name(&mcap_compression))
            .transpose()?;
        let Some(experiment) = experiments::find(&id) else {
            let known: Vec<&str> = experiments::all().iter().map(|e| e.id()).collect();
            anyhow::bail!("unknown experiment '{id}' (known: {})", known.join(", "));
        };
        let options = RunOptions {
            seed,
            scale: scale(quick, full),
            shard,
            overrides: experiments::ConfigOverrides {
                scenario,
                config,
                set,
            },
            record,
        };
        if let Some(n) = seeds {
            let dir = eval::replicates::run_replicates(
                experiment,
                &out,
                &options,
                n,
                eval::replicates::FirstSeed::Run,
                |s, secs| eprintln!("{id} seed {s}: {secs:.1} s"),
            )?;
            eprintln!("{id}: wrote {} and {}", out.join(&id).display(), dir.display());
            return Ok(());
        }
        let dir = experiments::run_into(experiment, &out, &options)?;
        eprintln!("{id}: wrote {}", dir.display());
        Ok(())
    }
}

impl ReproduceArgs {
    /// Runs `smokebench reproduce`.
    fn run(self) -> Result<()> {
        let Self {
            out,
            seed,
            quick,
            full,
            seeds,
        } = self;
        let options = eval::reproduce::ReproduceOptions {
            seed,
            scale: scale(quick, full),
            seeds,
        };
        eval::reproduce::reproduce(&out, &options, &mut |line| eprintln!("{line}"))?;
        Ok(())
    }
}

impl RenderArgs {
    /// Runs `smokebench render`.
    fn run(self) -> Result<()> {
        let Self {
            scenario,
            time,
            out,
            seed,
            undistort,
            mcap,
            from,
            to,
            step,
            mcap_compression,
        } = self;
        let compression = eval::recording::Compression::from_name(&mcap_compression)?;
        if let Some(path) = mcap {
            let from_s = from.unwrap_or(time);
            let range = eval::recording::TimeRange {
                from_s,
                to_s: to.unwrap_or(from_s),
                step_s: step,
            };
            let options = eval::recording::RecordingOptions {
                path: path.clone(),
                compression,
            };
            let summary = eval::recording::render_recording(&scenario, range, seed, &options)?;
            let messages: u64 = summary.messages.values().sum();
            eprintln!(
                "wrote {} ({messages} messages on {} topics, {} bytes)",
                path.display(),
                summary.messages.len(),
                summary.bytes
            );
            println!("{}", path.display());
        } else {
            let files = eval::render::render_with(&scenario, time, seed, &out, undistort)?;
            for f in files {
                println!("{}", f.display());
            }
        }
        Ok(())
    }
}

impl MergeArgs {
    /// Runs `smokebench merge`.
    fn run(self) -> Result<()> {
        let Self { shards, out, missing } = self;
        if missing {
            let report = eval::sweep::check(&shards)?;
            print!("{}", report.render());
            if !report.is_complete() {
                return Err(eval::sweep::Incomplete(report.headline()).into());
            }
            return Ok(());
        }
        if let [dir] = shards.as_slice()
            && dir.join("sweep.toml").is_file()
        {
            let path = eval::sweep::merge(dir, out.as_deref())?;
            eprintln!("merged the sweep {} into {}", dir.display(), path.display());
            println!("{}", path.display());
            return Ok(());
        }
        let out = out.unwrap_or_else(|| PathBuf::from("results"));
        let first = shards
            .first()
            .map(|d| eval::experiments::run_meta(d))
            .transpose()?;
        let path = match first {
            Some((id, _, _)) if id == "sensitivity" => eval::experiments::sensitivity::merge(&shards, &out)?,
            Some((id, _, _)) if id == "suite" => eval::suite::merge(&shards, &out)?,
            _ => eval::experiments::ch3::merge_sweeps(&shards, &out)?,
        };
        eprintln!("merged {} shards into {}", shards.len(), path.display());
        Ok(())
    }
}

impl SweepArgs {
    /// Runs `smokebench sweep`.
    fn run(self, constants: &[(String, f64)]) -> Result<()> {
        let Self {
            workload,
            tasks,
            seeds,
            seed,
            quick,
            full,
            slurm,
            resubmit,
            partition,
            time,
            cpus_per_task,
            mem,
            account,
            max_running,
            out,
            binary,
            changes:
                SceneChanges {
                    scenario,
                    config,
                    set,
                },
        } = self;
        let overrides = eval::sweep::PlanOverrides {
            scenario: scenario.as_deref().map(absolute).transpose()?,
            config: config.as_deref().map(absolute).transpose()?,
            set: set.into_iter().map(|(k, v)| format!("{k}={v}")).collect(),
        };
        let given = SlurmGiven {
            partition,
            time,
            cpus_per_task,
            mem,
            account,
            max_running,
        };
        if resubmit {
            if !overrides.is_empty() {
                anyhow::bail!(
                    "sweep --resubmit: --scenario, --config and --set are the sweep's own (its sweep.toml); give them to a new sweep"
                );
            }
            run_resubmit(&PathBuf::from(&workload), given, binary)?;
        } else {
            let tasks = tasks.context("--tasks is needed")?;
            let plan = sweep_plan(
                &workload,
                tasks,
                seeds,
                seed,
                scale(quick, full),
                given,
                out,
                binary,
                constants,
                overrides,
            )?;
            run_sweep(&plan, slurm)?;
        }
        Ok(())
    }
}

impl SuiteArgs {
    /// Runs `smokebench suite`.
    fn run(self) -> Result<()> {
        let Self {
            suite,
            out,
            seed,
            quick,
            shard,
            check,
            tolerance,
            write_golden,
        } = self;
        // The golden is read before the run, so a bad one fails fast.
        let golden = check
            .as_ref()
            .map(|p| eval::suite::read_scores(p).map(|g| (p, g)))
            .transpose()?;
        let loaded = eval::suite::Suite::load(&suite)?;
        let text = match eval::suite::builtin_suites()
            .into_iter()
            .find(|(n, _)| *n == suite)
        {
            Some((_, t)) => t.to_string(),
            None => std::fs::read_to_string(&suite).with_context(|| format!("cannot read {suite}"))?,
        };
        let options = eval::suite::SuiteOptions { quick, seed, shard };
        let (dir, scores) = eval::suite::run_into(&loaded, &text, &options, &out)?;
        eprintln!("suite {}: wrote {}", loaded.file.name, dir.display());
        if let Some(path) = write_golden {
            let from = dir.join("scores.csv");
            eval::output::atomic_write(&path, |p| {
                std::fs::copy(&from, p)
                    .map(|_| ())
                    .map_err(|e| eval::EvalError::io(p, e))
            })?;
            eprintln!("wrote golden {}", path.display());
        }
        if let Some((path, golden)) = golden {
            let regressions = eval::suite::check(&golden, &scores, tolerance);
            if !regressions.is_empty() {
                return Err(eval::suite::CheckFailed {
                    count: regressions.len(),
                    golden: path.display().to_string(),
                    table: eval::suite::table(&regressions),
                }
                .into());
            }
            eprintln!(
                "check: every score within {tolerance} of {} ({} rows)",
                path.display(),
                golden.len()
            );
        }
        Ok(())
    }
}

impl StereoArgs {
    /// Runs `smokebench stereo`.
    fn run(self) -> Result<()> {
        let Self {
            left,
            right,
            min_disparity,
            max_disparity,
            box_size,
            cutoff,
            lr_tolerance,
            filter,
            params,
            align,
            match_on,
            fill_in,
            fill_radius,
            fill_threshold,
            baseline,
            focal,
            sensors,
            pair,
            out,
            mcap,
            left_topic,
            right_topic,
        } = self;
        let recording = match (mcap, left_topic, right_topic) {
            (Some(path), Some(left_topic), Some(right_topic)) => Some(eval::pipeline_cli::StereoRecording {
                path,
                left_topic,
                right_topic,
            }),
            _ => None,
        };
        if filter.is_none() && !params.is_empty() {
            anyhow::bail!("--param needs --filter");
        }
        let geometry = match (baseline, focal) {
            (Some(b), Some(f)) if b > 0.0 && f > 0.0 && b.is_finite() && f.is_finite() => Some((b, f)),
            (None, None) => None,
            _ => anyhow::bail!("--baseline and --focal go together and must be positive"),
        };
        let args = eval::pipeline_cli::StereoArgs {
            left,
            right,
            recording,
            min_disparity,
            max_disparity,
            box_size,
            cutoff,
            lr_tolerance,
            filter: filter.map(|f| (f, params)),
            align: align.method(),
            sobel: match_on == MatchOn::Sobel,
            fill_in: fill_in.then_some((fill_radius, fill_threshold)),
            geometry,
            sensors: sensors.zip(pair),
            out,
        };
        for f in eval::pipeline_cli::run_stereo(&args)? {
            println!("{}", f.display());
        }
        Ok(())
    }
}

impl FuseArgs {
    /// Runs `smokebench fuse`.
    fn run(self) -> Result<()> {
        let Self {
            lidar,
            baseline,
            curve,
            lwir,
            variant,
            world_from_lidar,
            world_from_camera,
            vertical,
            slice_z,
            out,
            allow_outside,
            poses,
            mcap,
            lidar_topic,
            lwir_topic,
            baseline_frames,
        } = self;
        let recording = match (mcap, lidar_topic) {
            (Some(path), Some(lidar_topic)) => Some(eval::fuse_cli::RecordingInput {
                path,
                lidar_topic,
                lwir_topic,
                baseline_frames,
            }),
            _ => None,
        };
        let args = eval::fuse_cli::FuseArgs {
            lidar,
            recording,
            baseline,
            curve,
            lwir,
            variant,
            world_from_lidar,
            world_from_camera,
            vertical,
            slice_z,
            allow_outside,
            poses,
            out,
        };
        for f in eval::fuse_cli::run_fuse(&args)? {
            println!("{}", f.display());
        }
        Ok(())
    }
}

impl ScoreArgs {
    /// Runs `smokebench score`.
    fn run(self) -> Result<()> {
        let Self {
            scenario,
            time,
            voxels,
            origin,
            lidar,
            vertical,
            slice_z,
            truth_max_range,
            out,
        } = self;
        if truth_max_range <= 0.0 {
            anyhow::bail!("--truth-max-range {truth_max_range} must be positive");
        }
        let rows = eval::score_cli::run_score(&eval::score_cli::ScoreArgs {
            scenario,
            time_s: time,
            voxels,
            origin,
            lidar,
            vertical,
            slice_z,
            truth_max_range_m: truth_max_range,
            out: out.clone(),
        })?;
        print!("{}", eval::score_cli::score_table(&rows, "\t"));
        if let Some(dir) = out {
            eprintln!("wrote {}", dir.join("scores.csv").display());
        }
        Ok(())
    }
}
