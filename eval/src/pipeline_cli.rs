//! The pipeline on recorded data: `smokebench stereo` and `smokebench filter`.

use crate::EvalError;
use crate::output::atomic_write;
use pipeline::alignment::{AlignMethod, AlignOptions, align};
use pipeline::calibration::{CameraModel, RadialDistortion};
use pipeline::stereo::{BiSad, disparity_to_cloud, fill_in_diamond, sobel_magnitude};
use pipeline::{Image, PinholeCamera};
use std::path::{Path, PathBuf};

/// Reads a grayscale intensity image: PFM, or PNG (8/16-bit; colour converted to luminance).
/// Every pixel must be finite (a NaN or infinite pixel is refused naming the file and the
/// pixel).
pub fn read_image(path: &Path) -> Result<Image<f32>, EvalError> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let image = match ext.as_str() {
        "pfm" => pipeline::io::read_pfm(path)?,
        "png" => pipeline::io::read_gray(path)?,
        other => {
            return Err(EvalError::Usage(format!(
                "{}: unsupported image type '{other}' (png or pfm)",
                path.display()
            )));
        }
    };
    image.require_finite(path)?;
    Ok(image)
}

/// Parses `key=value`.
pub fn parse_param(s: &str) -> Result<(String, String), String> {
    let (k, v) = s
        .split_once('=')
        .ok_or_else(|| format!("'{s}' is not key=value"))?;
    if k.trim().is_empty() {
        return Err(format!("'{s}' has an empty key"));
    }
    Ok((k.trim().to_string(), v.trim().to_string()))
}

/// Where `smokebench stereo` takes its image pairs from a recording (`--mcap`).
#[derive(Clone, Debug)]
pub struct StereoRecording {
    /// The MCAP file.
    pub path: PathBuf,
    /// The left camera's `Image` topic (its `CameraInfo` on the sibling `camera_info`).
    pub left_topic: String,
    /// The right camera's `Image` topic.
    pub right_topic: String,
}

/// What `smokebench stereo` does.
#[derive(Clone, Debug)]
pub struct StereoArgs {
    /// Left image (none with a recording).
    pub left: Option<PathBuf>,
    /// Right image.
    pub right: Option<PathBuf>,
    /// Image pairs from an MCAP recording instead of files.
    pub recording: Option<StereoRecording>,
    /// Smallest disparity.
    pub min_disparity: usize,
    /// Largest disparity.
    pub max_disparity: usize,
    /// SAD window.
    pub box_size: usize,
    /// Match quality cutoff.
    pub cutoff: f32,
    /// Left-right tolerance.
    pub lr_tolerance: u32,
    /// Filter name and parameters.
    pub filter: Option<(String, Vec<(String, String)>)>,
    /// Intensity alignment.
    pub align: AlignMethod,
    /// Match on Sobel gradient magnitude instead of intensity.
    pub sobel: bool,
    /// Diamond fill-in (radius, threshold).
    pub fill_in: Option<(usize, f64)>,
    /// Baseline (m) and focal length (px) for the cloud.
    pub geometry: Option<(f64, f64)>,
    /// A `sensors.toml` and the pair in it: the images are undistorted with its cameras'
    /// models and the cloud is written in the world frame.
    pub sensors: Option<(PathBuf, String)>,
    /// Output folder.
    pub out: PathBuf,
}

/// Runs the stereo pipeline on a rectified pair: (undistort, with `--sensors`), align, filter,
/// (Sobel), bi-directional SAD, (fill-in); writes `disparity.pfm`, `cost.pfm` and, with
/// baseline and focal (in the camera frame) or the pair's sensors (in the world frame),
/// `cloud.ply`.
///
/// With a recording (`args.recording`), every pair of it is matched ([`run_stereo_recording`]).
pub fn run_stereo(args: &StereoArgs) -> Result<Vec<PathBuf>, EvalError> {
    if let Some(r) = &args.recording {
        return run_stereo_recording(args, r);
    }
    let (Some(left_path), Some(right_path)) = (&args.left, &args.right) else {
        return Err(EvalError::Usage(
            "stereo needs --left and --right (or --mcap RECORDING.mcap)".into(),
        ));
    };
    let left = read_image(left_path)?;
    let right = read_image(right_path)?;
    if (left.width(), left.height()) != (right.width(), right.height()) {
        return Err(EvalError::Usage(format!(
            "{} is {}x{} but {} is {}x{}",
            left_path.display(),
            left.width(),
            left.height(),
            right_path.display(),
            right.width(),
            right.height()
        )));
    }
    // With the pair's sensors: undistort both images, and the cloud's geometry and frame.
    let mut frame = None;
    let (left, right) = match &args.sensors {
        Some((path, name)) => {
            if args.geometry.is_some() {
                return Err(EvalError::Usage(
                    "give --sensors or --baseline and --focal, not both (the sensors file has both)".into(),
                ));
            }
            let file = crate::sensors_file::SensorsFile::read(path)?;
            let (pair, l, r) = file.pair(name)?;
            for (c, image, p) in [(l, &left, left_path), (r, &right, right_path)] {
                if (image.width(), image.height()) != (c.width, c.height) {
                    return Err(EvalError::Usage(format!(
                        "{} is {}x{} but camera {} of {} is {}x{}",
                        p.display(),
                        image.width(),
                        image.height(),
                        c.name,
                        path.display(),
                        c.width,
                        c.height
                    )));
                }
            }
            let (ml, mr) = (l.model()?, r.model()?);
            frame = Some((ml.camera, pair.baseline_m, l.world_from_camera()?));
            let (ul, ur) = rayon::join(
                || pipeline::calibration::undistort_map(&ml).apply(&left, 0.0),
                || pipeline::calibration::undistort_map(&mr).apply(&right, 0.0),
            );
            (ul, ur)
        }
        None => (left, right),
    };
    let geometry = match (frame, args.geometry) {
        (Some(f), _) => Some(f),
        (None, Some((baseline, focal))) => Some((
            PinholeCamera::new(left.width(), left.height(), focal, focal)?,
            baseline,
            nalgebra::Isometry3::identity(),
        )),
        (None, None) => None,
    };
    // Staged: a failure while writing leaves nothing new in the output folder.
    let (_, written) = crate::output::staged_into(&args.out, "stereo", |staging| {
        match_pair(args, left, right, geometry, staging)
    })?;
    Ok(written)
}

/// The matching of one (undistorted) pair: align, filter, (Sobel), bi-directional SAD,
/// (fill-in); writes `disparity.pfm`, `cost.pfm` and, with a geometry (camera, baseline,
/// `frame_from_camera`), `cloud.ply` into `out`; the counts of what it found.
fn match_pair(
    args: &StereoArgs,
    left: Image<f32>,
    right: Image<f32>,
    geometry: Option<(PinholeCamera, f64, nalgebra::Isometry3<f64>)>,
    out: &Path,
) -> Result<Matched, EvalError> {
    let right = align(&left, &right, args.align, &AlignOptions::default())?.right;
    let (left, right) = match &args.filter {
        Some((name, params)) => {
            let f = pipeline::filter::build(name, params)?;
            let (l, r, _) = pipeline::filter::apply_to_pair(f.as_ref(), &[&left], &[&right])?;
            (l, r)
        }
        None => (left, right),
    };
    let (left, right) = if args.sobel {
        (sobel_magnitude(&left), sobel_magnitude(&right))
    } else {
        (left, right)
    };
    let sad = BiSad {
        box_size: args.box_size,
        min_disparity: args.min_disparity,
        max_disparity: args.max_disparity,
        match_quality_cutoff: args.cutoff,
        lr_tolerance: args.lr_tolerance,
    };
    let mut d = sad.compute(&left, &right)?;
    if let Some((radius, threshold)) = args.fill_in {
        d.disparity = fill_in_diamond(&d.disparity, radius, threshold)?;
    }
    for (name, image) in [("disparity.pfm", &d.disparity), ("cost.pfm", &d.cost)] {
        let path = out.join(name);
        atomic_write(&path, |p| {
            pipeline::io::write_pfm(p, image).map_err(EvalError::from)
        })?;
    }
    let mut points = 0;
    if let Some((camera, baseline, frame_from_camera)) = geometry {
        let cost = d.cost.map(|c| if c.is_finite() { c } else { 0.0 });
        let cloud = disparity_to_cloud(&d.disparity, &cost, &camera, baseline, &frame_from_camera);
        points = cloud.points.len();
        let path = out.join("cloud.ply");
        atomic_write(&path, |p| {
            pipeline::io::write_stereo_ply(p, &cloud).map_err(EvalError::from)
        })?;
    }
    Ok(Matched {
        valid: d.disparity.as_slice().iter().filter(|v| v.is_finite()).count(),
        points,
    })
}

/// What one matched pair gave.
struct Matched {
    /// Valid disparities.
    valid: usize,
    /// Points of the cloud (0 without a geometry).
    points: usize,
}

/// The camera model of a `CameraInfo` (pinhole from `k`; `plumb_bob` with only k1, k2, the
/// seed's radial model, or no distortion); `what` names it in errors.
fn camera_model_of(info: &crate::recording::ros2::CameraInfo, what: &str) -> Result<CameraModel, EvalError> {
    let k = &info.k;
    let mut camera = PinholeCamera::new(info.width as usize, info.height as usize, k[0], k[4])
        .map_err(|e| EvalError::Usage(format!("{what}: {e}")))?;
    camera.cx = k[2];
    camera.cy = k[5];
    let d = &info.d;
    let model = info.distortion_model.0.as_str();
    let radial_only = d.iter().skip(2).all(|v| *v == 0.0);
    if !(matches!(model, "plumb_bob" | "rational_polynomial" | "")
        && radial_only
        && k.iter().all(|v| v.is_finite()))
    {
        return Err(EvalError::Usage(format!(
            "{what}: distortion model '{model}' with coefficients {d:?}: only radial k1, k2 (plumb_bob with \
             t1 = t2 = k3 = 0) is modelled, with finite intrinsics"
        )));
    }
    Ok(CameraModel {
        camera,
        distortion: RadialDistortion {
            k1: d.first().copied().unwrap_or(0.0),
            k2: d.get(1).copied().unwrap_or(0.0),
        },
    })
}

/// The `camera_info` topic beside an image topic (`/cam/image_raw` -> `/cam/camera_info`).
pub fn camera_info_topic(image_topic: &str) -> String {
    match image_topic.rsplit_once('/') {
        Some((parent, _)) => format!("{parent}/camera_info"),
        None => "camera_info".into(),
    }
}

/// Matches every stereo pair of an MCAP recording (`smokebench stereo --mcap`): the left and
/// right images of equal stamps (within 1 ms), undistorted with the cameras' `CameraInfo`
/// (beside each image topic); the baseline from `/tf_static` between the two optical frames
/// (a rectified pair: the right camera along the left one's x axis); each cloud in the world
/// frame (a pair on `base_link` placed by the `/tf` pose at the image's stamp). Writes `frame_NNNN/` (disparity, cost, cloud) per pair and `frames.csv`, staged and
/// moved into place when every pair is matched.
pub fn run_stereo_recording(args: &StereoArgs, input: &StereoRecording) -> Result<Vec<PathBuf>, EvalError> {
    use crate::recording::{RecordingReader, convert, ros2};
    if args.left.is_some() || args.right.is_some() || args.sensors.is_some() || args.geometry.is_some() {
        return Err(EvalError::Usage(
            "--mcap takes the images, cameras and baseline from the recording: give none of --left, --right, \
             --sensors, --baseline, --focal"
                .into(),
        ));
    }
    let rec = RecordingReader::open(&input.path)?;
    let tf = rec.static_transforms()?;
    let lefts = rec.raw_messages::<ros2::Image>(&input.left_topic)?;
    let rights = rec.messages::<ros2::Image>(&input.right_topic)?;
    let info = |topic: &str| -> Result<(CameraModel, String), EvalError> {
        let t = camera_info_topic(topic);
        let (_, first) = rec
            .messages::<ros2::CameraInfo>(&t)?
            .into_iter()
            .next()
            .ok_or_else(|| EvalError::data(&input.path, format!("no CameraInfo on {t}")))?;
        Ok((
            camera_model_of(&first, &rec.what(&t, 0))?,
            first.header.frame_id.0,
        ))
    };
    let ((ml, left_frame), (mr, right_frame)) = (info(&input.left_topic)?, info(&input.right_topic)?);
    // Both cameras under one root: the world (fixed) or a moving base (placed by /tf).
    let ((root, root_from_left), (right_root, root_from_right)) =
        (tf.root_of(&left_frame), tf.root_of(&right_frame));
    if root != right_root {
        return Err(EvalError::data(
            &input.path,
            format!("/tf_static puts {left_frame} under '{root}' but {right_frame} under '{right_root}'"),
        ));
    }
    let poses = root_poses(&rec, &root, &left_frame, &input.path)?;
    let baseline = rectified_baseline(
        &root_from_left,
        &root_from_right,
        (&left_frame, &right_frame),
        &input.path,
    )?;
    let (undistort_l, undistort_r) = (
        pipeline::calibration::undistort_map(&ml),
        pipeline::calibration::undistort_map(&mr),
    );
    let ((), written) = crate::output::staged_into(&args.out, "stereo", |staging| {
        let mut rows = String::from("frame,t_s,valid_disparities,cloud_points\n");
        let mut pairs = 0;
        for (k, (_, data)) in lefts.iter().enumerate() {
            let what = rec.what(&input.left_topic, k);
            let l: ros2::Image = ros2::decode(data, &what)?;
            let t = convert::stamp_s(&l.header);
            let Some((j, (_, r))) = rights
                .iter()
                .enumerate()
                .find(|(_, (_, r))| (convert::stamp_s(&r.header) - t).abs() <= 1e-3)
            else {
                continue;
            };
            let (li, ri) = (
                convert::image_of(&l, &what)?,
                convert::image_of(r, &rec.what(&input.right_topic, j))?,
            );
            for (image, model, name) in [(&li, &ml, &input.left_topic), (&ri, &mr, &input.right_topic)] {
                check_image_size(image, model, name, t, &input.path)?;
            }
            let (ul, ur) = rayon::join(|| undistort_l.apply(&li, 0.0), || undistort_r.apply(&ri, 0.0));
            let dir = staging.join(format!("frame_{pairs:04}"));
            std::fs::create_dir_all(&dir).map_err(|e| EvalError::io(&dir, e))?;
            let world_from_left = match &poses {
                Some(p) => p.at(t) * root_from_left,
                None => root_from_left,
            };
            let m = match_pair(args, ul, ur, Some((ml.camera, baseline, world_from_left)), &dir)?;
            rows.push_str(&format!(
                "{pairs},{},{},{}\n",
                crate::summary::format_number(t),
                m.valid,
                m.points
            ));
            pairs += 1;
        }
        if pairs == 0 {
            return Err(EvalError::data(
                &input.path,
                format!(
                    "no image of {} has one of {} at the same stamp (within 1 ms)",
                    input.left_topic, input.right_topic
                ),
            ));
        }
        let table = staging.join("frames.csv");
        std::fs::write(&table, rows).map_err(|e| EvalError::io(&table, e))?;
        Ok(())
    })?;
    Ok(written)
}

/// The poses of the cameras' root frame: none for the world, the base's from `/tf` for a
/// moving base.
fn root_poses(
    rec: &crate::recording::RecordingReader,
    root: &str,
    left_frame: &str,
    path: &Path,
) -> Result<Option<pipeline::motion::PoseStream>, EvalError> {
    use crate::recording::{BASE_LINK, WORLD};
    Ok(match root {
        WORLD => None,
        BASE_LINK => Some(
            pipeline::motion::PoseStream::new(rec.dynamic_poses(WORLD, BASE_LINK)?).map_err(|_| {
                EvalError::data(
                    path,
                    format!("{left_frame} rides {BASE_LINK} but /tf has no {WORLD} -> {BASE_LINK} poses"),
                )
            })?,
        ),
        other => {
            return Err(EvalError::data(
                path,
                format!("{left_frame} is under '{other}', not {WORLD} or {BASE_LINK}"),
            ));
        }
    })
}

/// The baseline of a rectified pair (the right camera along the left one's +x axis, not
/// turned), m; any other placement is refused.
fn rectified_baseline(
    root_from_left: &nalgebra::Isometry3<f64>,
    root_from_right: &nalgebra::Isometry3<f64>,
    (left_frame, right_frame): (&str, &str),
    path: &Path,
) -> Result<f64, EvalError> {
    let left_from_right = root_from_left.inverse() * root_from_right;
    let offset = left_from_right.translation.vector;
    let baseline = offset.x;
    if !(baseline > 0.0
        && offset.y.abs().max(offset.z.abs()) <= 0.01 * baseline
        && left_from_right.rotation.angle() < 1e-3)
    {
        return Err(EvalError::data(
            path,
            format!(
                "{right_frame} sits at {:?} m and {:.4} rad from {left_frame}: not a rectified pair (the right camera \
                 along the left one's +x axis)",
                offset.as_slice(),
                left_from_right.rotation.angle()
            ),
        ));
    }
    Ok(baseline)
}

/// An image of the size its CameraInfo gives.
fn check_image_size(
    image: &pipeline::Image<f32>,
    model: &CameraModel,
    name: &str,
    t: f64,
    path: &Path,
) -> Result<(), EvalError> {
    if (image.width(), image.height()) != (model.camera.width, model.camera.height) {
        return Err(EvalError::data(
            path,
            format!(
                "{name} at {t} s is {}x{} but its CameraInfo says {}x{}",
                image.width(),
                image.height(),
                model.camera.width,
                model.camera.height
            ),
        ));
    }
    Ok(())
}

/// Runs one filter on one image, in the image's own units; writes PFM.
pub fn run_filter(
    name: &str,
    params: &[(String, String)],
    input: &Path,
    output: &Path,
) -> Result<(), EvalError> {
    let image = read_image(input)?;
    let f = pipeline::filter::build(name, params)?;
    let out = f.apply(&[&image])?;
    if output
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        != Some("pfm".into())
    {
        return Err(EvalError::Usage(format!(
            "{}: the output must be a .pfm file",
            output.display()
        )));
    }
    atomic_write(output, |p| {
        pipeline::io::write_pfm(p, &out).map_err(EvalError::from)
    })
}

/// The text of `smokebench filter --list`.
pub fn filter_list() -> String {
    let mut s = String::new();
    for info in pipeline::filter::filter_infos() {
        s.push_str(&format!(
            "{}\t{}{}\n",
            info.name,
            info.description,
            if info.temporal { " (temporal)" } else { "" }
        ));
        for p in info.params {
            s.push_str(&format!(
                "  {}\ttable 6: {}\tdefault: {}\n",
                p.key, p.table6, p.default
            ));
        }
    }
    s
}
