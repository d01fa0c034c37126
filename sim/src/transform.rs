//! Rigid transforms between frames, named by the frames they join (`world_from_camera`).

use glam::{DQuat, DVec3};

/// A rotation followed by a translation: `world_from_x * point_in_x = point_in_world`.
///
/// ```
/// use glam::DVec3;
/// use sim::RigidTransform;
/// let world_from_camera = RigidTransform::looking_at(
///     DVec3::new(0.0, 0.0, 1.0), DVec3::new(5.0, 0.0, 1.0), DVec3::Z);
/// // The optical axis (camera +z) points down world +x; camera +x (right) is world -y.
/// let forward = world_from_camera.transform_vector(DVec3::Z);
/// assert!((forward - DVec3::X).length() < 1e-12);
/// let right = world_from_camera.transform_vector(DVec3::X);
/// assert!((right + DVec3::Y).length() < 1e-12);
/// let down = world_from_camera.transform_vector(DVec3::Y);
/// assert!((down + DVec3::Z).length() < 1e-12);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidTransform {
    /// Rotation part.
    pub rotation: DQuat,
    /// Translation part: the origin of the source frame in the target frame.
    pub translation: DVec3,
}

impl Default for RigidTransform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl RigidTransform {
    /// The identity.
    pub const IDENTITY: Self = Self {
        rotation: DQuat::IDENTITY,
        translation: DVec3::ZERO,
    };

    /// From a rotation and a translation.
    pub fn new(rotation: DQuat, translation: DVec3) -> Self {
        Self {
            rotation,
            translation,
        }
    }

    /// The same transform as the pipeline's type (nalgebra), for handing poses to `pipeline`.
    pub fn to_isometry(&self) -> nalgebra::Isometry3<f64> {
        let q = self.rotation;
        nalgebra::Isometry3::from_parts(
            nalgebra::Translation3::new(self.translation.x, self.translation.y, self.translation.z),
            nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z)),
        )
    }

    /// A pure translation.
    pub fn from_translation(translation: DVec3) -> Self {
        Self::new(DQuat::IDENTITY, translation)
    }

    /// From intrinsic roll, pitch, yaw in radians about the object's x, y, z axes (applied as
    /// `Rz(yaw) * Ry(pitch) * Rx(roll)`), placed at `translation`.
    pub fn from_euler(roll: f64, pitch: f64, yaw: f64, translation: DVec3) -> Self {
        Self::new(
            DQuat::from_euler(glam::EulerRot::ZYX, yaw, pitch, roll),
            translation,
        )
    }

    /// The camera pose (optical frame: z forward, x right, y down) of a camera at `eye`
    /// looking at `target`, with `up` giving the world's up direction. When the view direction
    /// is parallel to `up`, world +x is used as the image's "up" instead.
    pub fn looking_at(eye: DVec3, target: DVec3, up: DVec3) -> Self {
        let forward = (target - eye).normalize();
        let mut right = forward.cross(up);
        if right.length_squared() < 1e-12 {
            right = forward.cross(DVec3::X);
        }
        let right = right.normalize();
        let down = forward.cross(right);
        let rotation = DQuat::from_mat3(&glam::DMat3::from_cols(right, down, forward));
        Self::new(rotation.normalize(), eye)
    }

    /// Maps a point of the source frame into the target frame.
    #[inline]
    pub fn transform_point(&self, point: DVec3) -> DVec3 {
        self.rotation * point + self.translation
    }

    /// Maps a direction of the source frame into the target frame.
    #[inline]
    pub fn transform_vector(&self, vector: DVec3) -> DVec3 {
        self.rotation * vector
    }

    /// The inverse transform (`x_from_world` from `world_from_x`).
    pub fn inverse(&self) -> Self {
        let inv = self.rotation.inverse();
        Self::new(inv, -(inv * self.translation))
    }

    /// Composition: `(a_from_b * b_from_c)` maps points of c into a.
    pub fn then(&self, b_from_c: &RigidTransform) -> RigidTransform {
        RigidTransform::new(
            (self.rotation * b_from_c.rotation).normalize(),
            self.transform_point(b_from_c.translation),
        )
    }
}

impl std::ops::Mul for RigidTransform {
    type Output = RigidTransform;
    fn mul(self, rhs: RigidTransform) -> RigidTransform {
        self.then(&rhs)
    }
}

impl std::ops::Mul<DVec3> for RigidTransform {
    type Output = DVec3;
    fn mul(self, rhs: DVec3) -> DVec3 {
        self.transform_point(rhs)
    }
}
