//! The pipeline on recorded data: `smokebench stereo` and `smokebench filter`.

use crate::EvalError;
use crate::output::atomic_write;
use pipeline::alignment::{AlignMethod, AlignOptions, align};
use pipeline::stereo::{BiSad, disparity_to_cloud, fill_in_diamond, sobel_magnitude};
use pipeline::{Image, PinholeCamera};
use std::path::{Path, PathBuf};

/// Reads a grayscale image: PFM, or PNG (8/16-bit; colour converted to luminance).
pub fn read_image(path: &Path) -> Result<Image<f32>, EvalError> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    Ok(match ext.as_str() {
        "pfm" => pipeline::io::read_pfm(path)?,
        "png" => pipeline::io::read_gray(path)?,
        other => {
            return Err(EvalError::Usage(format!(
                "{}: unsupported image type '{other}' (png or pfm)",
                path.display()
            )));
        }
    })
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

/// What `smokebench stereo` does.
#[derive(Clone, Debug)]
pub struct StereoArgs {
    /// Left image.
    pub left: PathBuf,
    /// Right image.
    pub right: PathBuf,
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
pub fn run_stereo(args: &StereoArgs) -> Result<Vec<PathBuf>, EvalError> {
    let left = read_image(&args.left)?;
    let right = read_image(&args.right)?;
    if (left.width(), left.height()) != (right.width(), right.height()) {
        return Err(EvalError::Usage(format!(
            "{} is {}x{} but {} is {}x{}",
            args.left.display(),
            left.width(),
            left.height(),
            args.right.display(),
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
            for (c, image, p) in [(l, &left, &args.left), (r, &right, &args.right)] {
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
    std::fs::create_dir_all(&args.out).map_err(|e| EvalError::io(&args.out, e))?;
    let mut written = Vec::new();
    for (name, image) in [("disparity.pfm", &d.disparity), ("cost.pfm", &d.cost)] {
        let path = args.out.join(name);
        atomic_write(&path, |p| {
            pipeline::io::write_pfm(p, image).map_err(EvalError::from)
        })?;
        written.push(path);
    }
    let geometry = match (frame, args.geometry) {
        (Some(f), _) => Some(f),
        (None, Some((baseline, focal))) => Some((
            PinholeCamera::new(left.width(), left.height(), focal, focal)?,
            baseline,
            nalgebra::Isometry3::identity(),
        )),
        (None, None) => None,
    };
    if let Some((camera, baseline, frame_from_camera)) = geometry {
        let cost = d.cost.map(|c| if c.is_finite() { c } else { 0.0 });
        let cloud = disparity_to_cloud(&d.disparity, &cost, &camera, baseline, &frame_from_camera);
        let path = args.out.join("cloud.ply");
        atomic_write(&path, |p| {
            pipeline::io::write_stereo_ply(p, &cloud).map_err(EvalError::from)
        })?;
        written.push(path);
    }
    Ok(written)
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
