//! The fusion process on recorded data: `smokebench fuse`.

use crate::EvalError;
use crate::fusion_view::{slice_image, slice_origin, with_metre_axes, write_rgb};
use crate::output::atomic_write;
use pipeline::fusion::{
    CurveFit, Frame, FrameFusion, Fusion, FusionSpace, OutlierFilter, ThresholdCurve, Variant, VoxelState,
    isometry_from_matrix, separate, transform_lidar, transform_stereo,
};
use std::path::{Path, PathBuf};

/// What `smokebench fuse` does.
#[derive(Clone, Debug)]
pub struct FuseArgs {
    /// LIDAR cloud (PLY with x y z intensity).
    pub lidar: PathBuf,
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

/// Parses 16 numbers (comma or space separated) as a row-major 4x4 matrix.
pub fn parse_matrix(s: &str) -> Result<[[f64; 4]; 4], String> {
    let v: Vec<f64> = s
        .split(|c: char| c == ',' || c.is_whitespace())
        .filter(|t| !t.is_empty())
        .map(|t| t.parse::<f64>().map_err(|_| format!("'{t}' is not a number")))
        .collect::<Result<_, _>>()?;
    if v.len() != 16 {
        return Err(format!("a 4x4 matrix needs 16 numbers, got {}", v.len()));
    }
    Ok(std::array::from_fn(|r| std::array::from_fn(|c| v[4 * r + c])))
}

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

/// Runs the fusion process of figure 49 on recorded clouds; writes `voxels.csv`, one PNG per
/// slice height and, when the curve was fitted here, `curve.csv` (reuse it with `--curve`).
pub fn run_fuse(args: &FuseArgs) -> Result<Vec<PathBuf>, EvalError> {
    let variant = Variant::from_name(&args.variant)?;
    let world_from_lidar = args.world_from_lidar.map(isometry_from_matrix).transpose()?;
    let world_from_camera = args.world_from_camera.map(isometry_from_matrix).transpose()?;
    let read_lidar = |path: &Path| -> Result<pipeline::PointCloud, EvalError> {
        let cloud = pipeline::io::read_lidar_ply(path)?;
        if cloud.points.is_empty() {
            return Err(EvalError::Usage(format!(
                "{}: the cloud has no points",
                path.display()
            )));
        }
        Ok(match &world_from_lidar {
            Some(t) => transform_lidar(&cloud, t),
            None => cloud,
        })
    };
    let cloud = read_lidar(&args.lidar)?;
    // A moving platform's cloud: each return placed by the pose at its beam time, each with
    // its own emitter.
    let (cloud, origins) = match &args.poses {
        Some(path) => {
            let poses = pipeline::motion::PoseStream::load(path)?;
            let (t0, t1) = poses.span();
            let (lo, hi) = cloud
                .points
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                    (a.min(p.time_s), b.max(p.time_s))
                });
            if lo < t0 - 1.0 || hi > t1 + 1.0 {
                return Err(EvalError::Usage(format!(
                    "{}: beam times {lo}..{hi} s fall outside the poses of {} ({t0}..{t1} s): the cloud needs a                      `time` property on the poses' clock",
                    args.lidar.display(),
                    path.display()
                )));
            }
            let moving = pipeline::motion::deskew(&cloud, &poses, pipeline::motion::Deskew::PerBeam);
            (moving.cloud, Some(moving.origins))
        }
        None => (cloud, None),
    };
    let mut written = Vec::new();
    // (Nothing is written until the inputs have passed every check.)
    let mut fitted = false;
    let curve = match (&args.curve, &args.baseline) {
        (Some(_), Some(_)) => return Err(EvalError::Usage("give --curve or --baseline, not both".into())),
        (Some(path), None) => Some(ThresholdCurve::load(path)?),
        (None, Some(path)) => {
            let baseline = read_lidar(path)?;
            let curve = ThresholdCurve::fit(&baseline, &CurveFit::default())
                .map_err(|e| EvalError::Usage(format!("{}: {e}", path.display())))?;
            fitted = true;
            Some(curve)
        }
        (None, None) => None,
    };
    let needs_curve = !matches!(variant, Variant::DsNoSeparation | Variant::LwirOnly);
    let frame_points = match (&curve, needs_curve) {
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
    if lwir.is_none() && variant == Variant::LwirOnly {
        return Err(EvalError::Usage("variant lwir-only needs --lwir".into()));
    }
    let space = FusionSpace::seed_levels(cloud.origin, args.vertical)?;
    // A cloud mostly outside the fusion space is in another frame: refuse it, naming the
    // transform that is likely missing.
    if let (Some(path), Some(c), false) = (&args.lwir, &lwir, args.allow_outside) {
        let (outside, finite) = outside_of(&space, c.points.iter().map(|p| p.position));
        if finite > 0 && outside * 2 > finite {
            return Err(EvalError::Usage(format!(
                "{}: {outside} of {finite} LWIR points fall outside the fusion space (the seed's levels ahead of the \
                 LIDAR at {:?}): the cloud is likely in the camera frame; give --world-from-camera M16 (or make it \
                 with `stereo --sensors sensors.toml --pair NAME`, which writes it in the world frame; \
                 --allow-outside fuses it as it is)",
                path.display(),
                cloud.origin
            )));
        }
    }
    if variant != Variant::LwirOnly && !args.allow_outside {
        let (outside, finite) = outside_of(&space, cloud.points.iter().map(|p| p.position));
        if finite > 0 && outside * 10 > finite * 9 {
            return Err(EvalError::Usage(format!(
                "{}: {outside} of {finite} LIDAR points fall outside the fusion space around its origin {:?}: the \
                 cloud is likely in another frame than its origin; give --world-from-lidar M16 (--allow-outside \
                 fuses it as it is)",
                args.lidar.display(),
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
    let ff = FrameFusion::new(&fusion, &frame);
    let fused = ff.fuse(variant, &mut None)?;
    std::fs::create_dir_all(&args.out).map_err(|e| EvalError::io(&args.out, e))?;
    if let (true, Some(curve)) = (fitted, &curve) {
        let out = args.out.join("curve.csv");
        curve.save(&out)?;
        written.push(out);
    }
    // voxels.csv: every place once (finest level covering it), unknown voxels omitted.
    let path = args.out.join("voxels.csv");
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
        vec![cloud.origin[2]]
    } else {
        args.slice_z.clone()
    };
    for z in heights {
        let path = args.out.join(format!("slice_z{z:.2}.png"));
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

/// Of the finite `points`, how many lie outside every level of `space`, and how many there are.
fn outside_of(space: &FusionSpace, points: impl Iterator<Item = [f64; 3]>) -> (usize, usize) {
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
