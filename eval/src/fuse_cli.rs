//! The fusion process on recorded data: `smokebench fuse`.

use crate::EvalError;
use crate::fusion_view::{slice_image, slice_origin, with_metre_axes, write_rgb};
use crate::output::atomic_write;
use pipeline::Point3;
use pipeline::fusion::{
    CurveFit, Frame, FrameFusion, Fusion, FusionSpace, OutlierFilter, ThresholdCurve, Variant, VoxelState,
    isometry_from_matrix, separate, transform_lidar, transform_stereo,
};
use std::path::{Path, PathBuf};

/// What `smokebench fuse` does.
#[derive(Clone, Debug)]
pub struct FuseArgs {
    /// LIDAR cloud (PLY with x y z intensity); none with a recording.
    pub lidar: Option<PathBuf>,
    /// Clouds from an MCAP recording instead of PLY files.
    pub recording: Option<RecordingInput>,
    /// A clear-condition cloud to fit the separation curve from.
    pub baseline: Option<PathBuf>,
    /// A stored separation curve (CSV written by an earlier run).
    pub curve: Option<PathBuf>,
    /// LWIR stereo cloud (PLY with x y z disparity cost).
    pub lwir: Option<PathBuf>,
    /// Fusion variant name.
    pub variant: String,
    /// Fusion frame from LIDAR frame, 4x4 row-major.
    pub world_from_lidar: Option<[[f64; 4]; 4]>,
    /// Fusion frame from left-camera frame, 4x4 row-major.
    pub world_from_camera: Option<[[f64; 4]; 4]>,
    /// Height range of the voxel space.
    pub vertical: Option<(f64, f64)>,
    /// Heights of the PNG slices.
    pub slice_z: Vec<f64>,
    /// Fuse clouds that fall mostly outside the fusion space (refused otherwise).
    pub allow_outside: bool,
    /// A moving platform's poses (`world_from_base` over time): the LIDAR cloud is then in the
    /// base frame with beam times, deskewed beam by beam before separation.
    pub poses: Option<PathBuf>,
    /// Output folder.
    pub out: PathBuf,
}

pub use pipeline::fusion::parse_matrix;

/// Parses `a,b` as a height range with a < b.
pub fn parse_range(s: &str) -> Result<(f64, f64), String> {
    let (a, b) = s.split_once(',').ok_or_else(|| format!("'{s}' is not LO,HI"))?;
    let (a, b): (f64, f64) = (
        a.trim().parse().map_err(|_| format!("'{a}' is not a number"))?,
        b.trim().parse().map_err(|_| format!("'{b}' is not a number"))?,
    );
    if !(a.is_finite() && b.is_finite() && b > a) {
        return Err(format!("'{s}' needs finite LO < HI"));
    }
    Ok((a, b))
}

/// Where `smokebench fuse` takes its clouds from a recording (`--mcap`).
#[derive(Clone, Debug)]
pub struct RecordingInput {
    /// The MCAP file.
    pub path: PathBuf,
    /// The LIDAR's `PointCloud2` topic (one frame per message).
    pub lidar_topic: String,
    /// The LWIR stereo cloud's `PointCloud2` topic (fields x y z disparity cost), if any: each
    /// LIDAR frame takes the stereo cloud stamped within it.
    pub lwir_topic: Option<String>,
    /// Fit the separation curve from the first this many LIDAR frames (clear frames), unless
    /// `--curve` or `--baseline` gives it.
    pub baseline_frames: usize,
}

/// One frame's clouds in the fusion frame, with what names them in errors.
struct FrameInput {
    cloud: pipeline::PointCloud,
    /// Each return's emitter (a moving platform's deskewed cloud).
    origins: Option<Vec<Point3<f64>>>,
    lwir: Option<pipeline::stereo::StereoCloud>,
    lidar_name: String,
    lwir_name: String,
}

/// A fused frame, ready to write.
struct FusedFrame {
    fusion: Fusion,
    fused: pipeline::fusion::Fused,
    origin: Point3<f64>,
}

/// Runs the fusion process of figure 49 on recorded clouds; writes `voxels.csv`, one PNG per
/// slice height and, when the curve was fitted here, `curve.csv` (reuse it with `--curve`).
/// With a recording (`args.recording`), every LIDAR frame of it is fused into
/// `frame_NNNN/` (see [`run_fuse_recording`]).
pub fn run_fuse(args: &FuseArgs) -> Result<Vec<PathBuf>, EvalError> {
    if let Some(input) = &args.recording {
        return run_fuse_recording(args, input);
    }
    let Some(lidar_path) = &args.lidar else {
        return Err(EvalError::Usage(
            "fuse needs --lidar CLOUD.ply or --mcap RECORDING.mcap".into(),
        ));
    };
    let variant = Variant::from_name(&args.variant)?;
    let world_from_lidar = args.world_from_lidar.map(isometry_from_matrix).transpose()?;
    let world_from_camera = args.world_from_camera.map(isometry_from_matrix).transpose()?;
    let cloud = read_lidar(lidar_path, world_from_lidar.as_ref())?;
    // A moving platform's cloud: each return placed by the pose at its beam time, each with
    // its own emitter.
    let (cloud, origins) = match &args.poses {
        Some(path) => {
            let poses = pipeline::motion::PoseStream::load(path)?;
            let what = format!("{} and {}", lidar_path.display(), path.display());
            let moving = deskew_checked(&cloud, &poses, &what)?;
            (moving.cloud, Some(moving.origins))
        }
        None => (cloud, None),
    };
    // (Nothing is written until the inputs have passed every check.)
    let (curve, fitted) = curve_of(args, None)?;
    let lwir = match &args.lwir {
        Some(path) => {
            let c = pipeline::io::read_stereo_ply(path)?;
            Some(match &world_from_camera {
                Some(t) => transform_stereo(&c, t),
                None => c,
            })
        }
        None => None,
    };
    let input = FrameInput {
        cloud,
        origins,
        lwir,
        lidar_name: lidar_path.display().to_string(),
        lwir_name: args
            .lwir
            .as_ref()
            .map(|p| p.display().to_string())
            .unwrap_or_default(),
    };
    let frame = fuse_frame(args, variant, input, curve.as_ref())?;
    // Staged: a failure while writing leaves nothing new in the output folder.
    let ((), written) = crate::output::staged_into(&args.out, "fuse", |staging| {
        if let (true, Some(curve)) = (fitted, &curve) {
            curve.save(&staging.join("curve.csv"))?;
        }
        write_fused(args, &frame, staging)?;
        Ok(())
    })?;
    Ok(written)
}

/// A LIDAR PLY, mapped by `world_from_lidar` when given; an empty cloud is an error.
fn read_lidar(
    path: &Path,
    world_from_lidar: Option<&nalgebra::Isometry3<f64>>,
) -> Result<pipeline::PointCloud, EvalError> {
    let cloud = pipeline::io::read_lidar_ply(path)?;
    if cloud.points.is_empty() {
        return Err(EvalError::Usage(format!(
            "{}: the cloud has no points",
            path.display()
        )));
    }
    Ok(match world_from_lidar {
        Some(t) => transform_lidar(&cloud, t),
        None => cloud,
    })
}

/// `cloud_in_base` deskewed beam by beam with `poses`; beam times outside the poses' span (by
/// more than 1 s) are an error naming `what`.
fn deskew_checked(
    cloud_in_base: &pipeline::PointCloud,
    poses: &pipeline::motion::PoseStream,
    what: &str,
) -> Result<pipeline::motion::MovingCloud, EvalError> {
    let (t0, t1) = poses.span();
    let (lo, hi) = cloud_in_base
        .points
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.time_s), b.max(p.time_s))
        });
    if lo < t0 - 1.0 || hi > t1 + 1.0 {
        return Err(EvalError::Usage(format!(
            "{what}: beam times {lo}..{hi} s fall outside the poses ({t0}..{t1} s): the cloud needs a `time` \
             property on the poses' clock"
        )));
    }
    Ok(pipeline::motion::deskew(
        cloud_in_base,
        poses,
        pipeline::motion::Deskew::PerBeam,
    ))
}

/// The separation curve from `--curve`, `--baseline`, or (with a recording) the union of its
/// first clear frames in `clear`; whether it was fitted here.
fn curve_of(
    args: &FuseArgs,
    clear: Option<(&pipeline::PointCloud, &str)>,
) -> Result<(Option<ThresholdCurve>, bool), EvalError> {
    let fit = |cloud: &pipeline::PointCloud, what: &str| {
        ThresholdCurve::fit(cloud, &CurveFit::default()).map_err(|e| EvalError::Usage(format!("{what}: {e}")))
    };
    match (&args.curve, &args.baseline, clear) {
        (Some(_), Some(_), _) => Err(EvalError::Usage("give --curve or --baseline, not both".into())),
        (Some(path), None, _) => Ok((Some(ThresholdCurve::load(path)?), false)),
        (None, Some(path), _) => {
            let baseline = read_lidar(path, None)?;
            Ok((Some(fit(&baseline, &path.display().to_string())?), true))
        }
        (None, None, Some((cloud, what))) => Ok((Some(fit(cloud, what)?), true)),
        (None, None, None) => Ok((None, false)),
    }
}

/// Checks one frame's clouds against the fusion space, separates and fuses them (nothing is
/// written).
fn fuse_frame(
    args: &FuseArgs,
    variant: Variant,
    input: FrameInput,
    curve: Option<&ThresholdCurve>,
) -> Result<FusedFrame, EvalError> {
    let FrameInput {
        cloud,
        origins,
        lwir,
        lidar_name,
        lwir_name,
    } = input;
    let needs_curve = !matches!(variant, Variant::DsNoSeparation | Variant::LwirOnly);
    let frame_points = match (curve, needs_curve) {
        (Some(curve), _) => {
            let sep = separate(&cloud, &OutlierFilter::default(), curve);
            let (lo, ho) = match &origins {
                Some(o) => (sep.low_of(o), sep.high_of(o)),
                None => (Vec::new(), Vec::new()),
            };
            (sep.low_points(&cloud), sep.high_points(&cloud), lo, ho)
        }
        (None, false) => (
            cloud.points.iter().map(|p| p.position).collect(),
            Vec::new(),
            origins.clone().unwrap_or_default(),
            Vec::new(),
        ),
        (None, true) => {
            return Err(EvalError::Usage(format!(
                "variant {} separates high-attenuation returns: give --baseline CLEAR.ply or --curve CURVE.csv \
                 (or use --variant ds-no-separation)",
                variant.name()
            )));
        }
    };
    if lwir.is_none() && variant == Variant::LwirOnly {
        return Err(EvalError::Usage("variant lwir-only needs --lwir".into()));
    }
    let space = FusionSpace::seed_levels(cloud.origin, args.vertical)?;
    // A cloud mostly outside the fusion space is in another frame: refuse it, naming the
    // transform that is likely missing.
    if let (Some(c), false) = (&lwir, args.allow_outside) {
        let (outside, finite) = outside_of(&space, c.points.iter().map(|p| p.position));
        if finite > 0 && outside * 2 > finite {
            return Err(EvalError::Usage(format!(
                "{lwir_name}: {outside} of {finite} LWIR points fall outside the fusion space (the seed's levels ahead of the \
                 LIDAR at {:?}): the cloud is likely in the camera frame; give --world-from-camera M16 (or make it \
                 with `stereo --sensors sensors.toml --pair NAME`, which writes it in the world frame; \
                 --allow-outside fuses it as it is)",
                cloud.origin
            )));
        }
    }
    if variant != Variant::LwirOnly && !args.allow_outside {
        let (outside, finite) = outside_of(&space, cloud.points.iter().map(|p| p.position));
        if finite > 0 && outside * 10 > finite * 9 {
            return Err(EvalError::Usage(format!(
                "{lidar_name}: {outside} of {finite} LIDAR points fall outside the fusion space around its origin {:?}: the \
                 cloud is likely in another frame than its origin; give --world-from-lidar M16 (--allow-outside \
                 fuses it as it is)",
                cloud.origin
            )));
        }
    }
    let fusion = Fusion::new(space);
    let frame = Frame {
        lidar_origin: cloud.origin,
        low: frame_points.0,
        high: frame_points.1,
        low_origins: frame_points.2,
        high_origins: frame_points.3,
        lwir,
    };
    let fused = FrameFusion::new(&fusion, &frame).fuse(variant, &mut None)?;
    Ok(FusedFrame {
        fusion,
        fused,
        origin: cloud.origin,
    })
}

/// Writes a fused frame into `out`: `voxels.csv` and the slices.
fn write_fused(args: &FuseArgs, frame: &FusedFrame, out: &Path) -> Result<Vec<PathBuf>, EvalError> {
    let FusedFrame {
        fusion,
        fused,
        origin,
    } = frame;
    let mut written = Vec::new();
    // voxels.csv: every place once (finest level covering it), unknown voxels omitted.
    let path = out.join("voxels.csv");
    atomic_write(&path, |p| {
        let mut text = format!("{}\n", crate::score_cli::VOXELS_HEADER);
        for (k, grid) in fusion.space.levels().iter().enumerate() {
            for li in 0..grid.len() {
                let state = fused.states.levels[k][li];
                if state == VoxelState::Unknown || fusion.space.is_covered(k, li) {
                    continue;
                }
                let i = grid.unlinear(li);
                let c = grid.center(i);
                let (o, f) = match &fused.evidence {
                    Some(e) => (e.occupied[k][li], e.free[k][li]),
                    None => (
                        (state == VoxelState::Occupied) as u8 as f32,
                        (state == VoxelState::Free) as u8 as f32,
                    ),
                };
                text.push_str(&format!(
                    "{k},{},{},{},{:.3},{:.3},{:.3},{},{o:.4},{f:.4},{}\n",
                    i[0],
                    i[1],
                    i[2],
                    c[0],
                    c[1],
                    c[2],
                    grid.voxel_size[0],
                    state.name()
                ));
            }
        }
        std::fs::write(p, text).map_err(|e| EvalError::io(p, e))
    })?;
    written.push(path);
    let heights = if args.slice_z.is_empty() {
        vec![origin[2]]
    } else {
        args.slice_z.clone()
    };
    for z in heights {
        let path = out.join(format!("slice_z{z:.2}.png"));
        write_rgb(
            &path,
            &with_metre_axes(
                &slice_image(&fusion.space, &fused.states, z, 40.0),
                slice_origin(&fusion.space),
                40.0,
            )?,
        )?;
        written.push(path);
    }
    Ok(written)
}

/// Fuses every LIDAR frame of an MCAP recording (`smokebench fuse --mcap`): frame k's cloud
/// (message k on the LIDAR topic) is placed in the world by `/tf_static` (its frame under
/// `world`), or, when its frame rides `base_link` and `/tf` carries `world -> base_link`,
/// deskewed beam by beam with those poses (the points need their `time` field); the LWIR cloud
/// stamped within the frame (before the next LIDAR frame) joins it, placed by its own frame.
/// Writes `frame_NNNN/voxels.csv` and slices per frame, `frames.csv` (per frame: time, points,
/// voxels per state) and, when fitted here, `curve.csv`. Every frame is staged and moved into
/// place only when all are fused.
pub fn run_fuse_recording(args: &FuseArgs, input: &RecordingInput) -> Result<Vec<PathBuf>, EvalError> {
    if args.lidar.is_some()
        || args.lwir.is_some()
        || args.poses.is_some()
        || args.world_from_lidar.is_some()
        || args.world_from_camera.is_some()
    {
        return Err(EvalError::Usage(
            "--mcap takes the clouds, transforms and poses from the recording: give none of --lidar, --lwir, \
             --poses, --world-from-lidar, --world-from-camera"
                .into(),
        ));
    }
    let variant = Variant::from_name(&args.variant)?;
    let recorded = RecordedClouds::open(input)?;
    // The separation curve: given, or from the first clear frames.
    let clear = match (&args.curve, &args.baseline) {
        (None, None) if input.baseline_frames > 0 => Some(recorded.union(input.baseline_frames)?),
        _ => None,
    };
    let clear_name = format!(
        "the first {} frames of {}",
        input.baseline_frames, input.lidar_topic
    );
    let (curve, fitted) = curve_of(args, clear.as_ref().map(|c| (c, clear_name.as_str())))?;
    drop(clear);
    let ((), written) = crate::output::staged_into(&args.out, "fuse", |staging| {
        let mut rows = String::from("frame,t_s,lidar_points,lwir_points,occupied_voxels,free_voxels\n");
        for k in 0..recorded.frames() {
            let (t, cloud, origins) = recorded.lidar(k)?;
            let (lwir, lwir_name) = match recorded.lwir(k)? {
                Some((c, name)) => (Some(c), name),
                None => (None, String::new()),
            };
            let lwir_points = lwir.as_ref().map_or(0, |c| c.points.len());
            let lidar_points = cloud.points.len();
            let fused = fuse_frame(
                args,
                variant,
                FrameInput {
                    cloud,
                    origins,
                    lwir,
                    lidar_name: recorded.rec.what(&input.lidar_topic, k),
                    lwir_name,
                },
                curve.as_ref(),
            )?;
            let dir = staging.join(format!("frame_{k:04}"));
            std::fs::create_dir_all(&dir).map_err(|e| EvalError::io(&dir, e))?;
            write_fused(args, &fused, &dir)?;
            let count = |s: VoxelState| fused.fused.states.count(&fused.fusion.space, s);
            rows.push_str(&format!(
                "{k},{},{lidar_points},{lwir_points},{},{}\n",
                crate::summary::format_number(t),
                count(VoxelState::Occupied),
                count(VoxelState::Free)
            ));
        }
        let table = staging.join("frames.csv");
        std::fs::write(&table, rows).map_err(|e| EvalError::io(&table, e))?;
        if let (true, Some(curve)) = (fitted, &curve) {
            curve.save(&staging.join("curve.csv"))?;
        }
        Ok(())
    })?;
    Ok(written)
}

/// A frame's LIDAR cloud placed in the world: (stamp, cloud, each return's emitter when the
/// sensor moved).
type Placed = (f64, pipeline::PointCloud, Option<Vec<Point3<f64>>>);

/// A recording's LIDAR frames and LWIR clouds with the transforms and poses that place them
/// in the world.
struct RecordedClouds<'a> {
    input: &'a RecordingInput,
    rec: crate::recording::RecordingReader,
    tf: crate::recording::TfTree,
    lidar_raw: Vec<(f64, Vec<u8>)>,
    lwir_msgs: Vec<(f64, crate::recording::ros2::PointCloud2)>,
    poses: Option<pipeline::motion::PoseStream>,
}

impl<'a> RecordedClouds<'a> {
    /// Reads the recording's static transforms, LIDAR and LWIR topics and base poses.
    fn open(input: &'a RecordingInput) -> Result<Self, EvalError> {
        use crate::recording::{BASE_LINK, RecordingReader, WORLD, ros2};
        let rec = RecordingReader::open(&input.path)?;
        let tf = rec.static_transforms()?;
        let lidar_raw = rec.raw_messages::<ros2::PointCloud2>(&input.lidar_topic)?;
        let lwir_msgs = match &input.lwir_topic {
            Some(topic) => rec.messages::<ros2::PointCloud2>(topic)?,
            None => Vec::new(),
        };
        let poses = rec.dynamic_poses(WORLD, BASE_LINK)?;
        let poses = if poses.is_empty() {
            None
        } else {
            Some(pipeline::motion::PoseStream::new(poses)?)
        };
        Ok(Self {
            input,
            rec,
            tf,
            lidar_raw,
            lwir_msgs,
            poses,
        })
    }

    /// LIDAR frames in the recording.
    fn frames(&self) -> usize {
        self.lidar_raw.len()
    }

    /// Frame `k`'s cloud in the world: by a static transform, or deskewed by the base's poses
    /// when the LIDAR rides the base.
    fn lidar(&self, k: usize) -> Result<Placed, EvalError> {
        use crate::recording::{BASE_LINK, WORLD, convert, ros2};
        let what = self.rec.what(&self.input.lidar_topic, k);
        let msg: ros2::PointCloud2 = ros2::decode(&self.lidar_raw[k].1, &what)?;
        let cloud = convert::cloud_of(&msg, &what)?;
        if cloud.points.is_empty() {
            return Err(EvalError::Usage(format!("{what}: the cloud has no points")));
        }
        let frame = msg.header.frame_id.0.as_str();
        let stamp = convert::stamp_s(&msg.header);
        if let Ok(world_from_sensor) = self.tf.lookup(WORLD, frame) {
            return Ok((stamp, transform_lidar(&cloud, &world_from_sensor), None));
        }
        match (&self.poses, self.tf.lookup(BASE_LINK, frame)) {
            (Some(poses), Ok(base_from_sensor)) => {
                let moving = deskew_checked(&transform_lidar(&cloud, &base_from_sensor), poses, &what)?;
                Ok((stamp, moving.cloud, Some(moving.origins)))
            }
            (None, Ok(_)) => Err(EvalError::Usage(format!(
                "{what}: frame '{frame}' rides {BASE_LINK} but /tf has no {WORLD} -> {BASE_LINK} poses"
            ))),
            (_, Err(e)) => Err(EvalError::Usage(format!("{what}: {e}"))),
        }
    }

    /// The first `n` frames' clouds (at most all) as one, for the separation curve.
    fn union(&self, n: usize) -> Result<pipeline::PointCloud, EvalError> {
        let mut union = pipeline::PointCloud::default();
        for k in 0..n.min(self.frames()) {
            let (_, c, _) = self.lidar(k)?;
            union.origin = c.origin;
            union.points.extend(c.points);
        }
        Ok(union)
    }

    /// The LWIR cloud logged within frame `k` (before the next LIDAR frame), in the world, with
    /// what names it in errors.
    fn lwir(&self, k: usize) -> Result<Option<(pipeline::stereo::StereoCloud, String)>, EvalError> {
        use crate::recording::{WORLD, convert};
        let (log_t, log_next) = (
            self.lidar_raw[k].0,
            self.lidar_raw.get(k + 1).map_or(f64::INFINITY, |m| m.0),
        );
        let Some((j, (_, m))) = self
            .lwir_msgs
            .iter()
            .enumerate()
            .find(|(_, (lt, _))| (log_t..log_next).contains(lt))
        else {
            return Ok(None);
        };
        let what = self
            .rec
            .what(self.input.lwir_topic.as_deref().unwrap_or_default(), j);
        let c = convert::stereo_cloud_of(m, &what)?;
        let world_from_frame = self
            .tf
            .lookup(WORLD, &m.header.frame_id.0)
            .map_err(|e| EvalError::Usage(format!("{what}: {e}")))?;
        Ok(Some((transform_stereo(&c, &world_from_frame), what)))
    }
}

/// Of the finite `points`, how many lie outside every level of `space`, and how many there are.
fn outside_of(space: &FusionSpace, points: impl Iterator<Item = Point3<f64>>) -> (usize, usize) {
    let (mut outside, mut finite) = (0, 0);
    for p in points.filter(|p| p.iter().all(|x| x.is_finite())) {
        finite += 1;
        if space.levels().iter().all(|g| g.index_of(p).is_none()) {
            outside += 1;
        }
    }
    (outside, finite)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: matrices and ranges parse, with clear messages for bad input.
    #[test]
    fn parsers() {
        let m = parse_matrix("1,0,0,0.5 0,1,0,0 0,0,1,0.09 0,0,0,1").unwrap();
        assert_eq!(m[0][3], 0.5);
        assert!(parse_matrix("1,2,3").unwrap_err().contains("16 numbers"));
        assert!(
            parse_matrix("1,0,0,x,0,1,0,0,0,0,1,0,0,0,0,1")
                .unwrap_err()
                .contains("'x'")
        );
        assert_eq!(parse_range("0,2.44").unwrap(), (0.0, 2.44));
        assert!(parse_range("2,1").is_err());
    }
}
