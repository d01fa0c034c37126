//! Extrinsics: LIDAR and LWIR data brought to one frame by homogeneous transforms (appendix D).

use crate::stereo::StereoCloud;
use crate::{PipelineError, PointCloud};
use nalgebra::{Isometry3, Matrix3, Matrix4, Point3, Rotation3, Translation3, UnitQuaternion};

/// A rigid transform from a 4x4 homogeneous matrix (row-major): the upper-left 3x3 block must
/// be a rotation (orthonormal, determinant +1, within 1e-6) and the last row `0 0 0 1`.
///
/// ```
/// use pipeline::fusion::isometry_from_matrix;
/// let t = isometry_from_matrix([[1.0, 0.0, 0.0, 0.5], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.09], [0.0, 0.0, 0.0, 1.0]]).unwrap();
/// assert!((t.translation.vector.z - 0.09).abs() < 1e-12);
/// assert!(isometry_from_matrix([[2.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]]).is_err());
/// ```
pub fn isometry_from_matrix(m: [[f64; 4]; 4]) -> Result<Isometry3<f64>, PipelineError> {
    let h = Matrix4::from_fn(|r, c| m[r][c]);
    if h.iter().any(|x| !x.is_finite()) {
        return Err(PipelineError::invalid(
            "transform",
            format!("{m:?}"),
            "has a non-finite entry",
        ));
    }
    if (h[(3, 0)], h[(3, 1)], h[(3, 2)], h[(3, 3)]) != (0.0, 0.0, 0.0, 1.0) {
        return Err(PipelineError::invalid(
            "transform",
            format!("{:?}", m[3]),
            "the last row must be 0 0 0 1",
        ));
    }
    let r: Matrix3<f64> = h.fixed_view::<3, 3>(0, 0).into();
    let err = (r.transpose() * r - Matrix3::identity()).abs().max();
    if err > 1e-6 || (r.determinant() - 1.0).abs() > 1e-6 {
        return Err(PipelineError::invalid(
            "transform",
            format!("{m:?}"),
            "the 3x3 block is not a rotation (orthonormal with determinant 1)",
        ));
    }
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    Ok(Isometry3::from_parts(
        Translation3::new(h[(0, 3)], h[(1, 3)], h[(2, 3)]),
        rotation,
    ))
}

/// Parses 16 finite numbers (comma or space separated) as a row-major 4x4 matrix, the text
/// form of [`isometry_from_matrix`]'s argument on the command line.
///
/// ```
/// let m = pipeline::fusion::parse_matrix("1,0,0,0.5 0,1,0,0 0,0,1,0.09 0,0,0,1").unwrap();
/// assert_eq!(m[0][3], 0.5);
/// assert!(pipeline::fusion::parse_matrix("1,0,0,0 0,1,0,0 0,0,1,0 0,0,0,nan").is_err());
/// ```
pub fn parse_matrix(s: &str) -> Result<[[f64; 4]; 4], String> {
    let v: Vec<f64> = s
        .split(|c: char| c == ',' || c.is_whitespace())
        .filter(|t| !t.is_empty())
        .take(17)
        .map(|t| {
            t.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| format!("'{t}' is not a finite number"))
        })
        .collect::<Result<_, _>>()?;
    if v.len() != 16 {
        let n = s
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|t| !t.is_empty())
            .count();
        return Err(format!("a 4x4 matrix needs 16 numbers, got {n}"));
    }
    Ok(std::array::from_fn(|r| std::array::from_fn(|c| v[4 * r + c])))
}

/// A LIDAR cloud mapped into another frame: `frame_from_lidar * point_in_lidar`, origin too.
pub fn transform_lidar(cloud: &PointCloud, frame_from_lidar: &Isometry3<f64>) -> PointCloud {
    let map = |p: Point3<f64>| frame_from_lidar.transform_point(&p);
    PointCloud {
        points: cloud
            .points
            .iter()
            .map(|p| crate::LidarPoint {
                position: map(p.position),
                ..*p
            })
            .collect(),
        origin: map(cloud.origin),
    }
}

/// A stereo cloud mapped into another frame: `frame_from_camera * point_in_camera`, origin too.
pub fn transform_stereo(cloud: &StereoCloud, frame_from_camera: &Isometry3<f64>) -> StereoCloud {
    let map = |p: Point3<f64>| frame_from_camera.transform_point(&p);
    StereoCloud {
        points: cloud
            .points
            .iter()
            .map(|p| crate::stereo::StereoPoint {
                position: map(p.position),
                ..*p
            })
            .collect(),
        origin: map(cloud.origin),
    }
}
