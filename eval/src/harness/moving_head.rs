//! The robot head on a moving base: its spinning LIDAR sampled per beam along the base's
//! trajectory, its LWIR pair exposed at the pose of its exposure time.

use super::{LwirFrame, LwirHead};
use crate::EvalError;
use pipeline::{Point3, PointCloud};
use scenarios::experiments::Ch4LwirFile;
use sim::lidar::Lidar;
use sim::robot::Trajectory;
use sim::{RigidTransform, StereoRig, World};

/// A scenario's head (its spinning LIDAR and LWIR pair, where the scenario places them) put on
/// a base: the fixed mounts `base_from_lidar` and `base_from_camera` follow from the rig's
/// pose and the base frame under it.
pub struct MovingHead<'a> {
    world: &'a World,
    lidar: &'a Lidar,
    pair: &'a StereoRig,
    lwir: &'a Ch4LwirFile,
    cutoff: f64,
    seed: u64,
    /// The LIDAR's mount on the base (its frame at spin angle 0).
    pub base_from_lidar: RigidTransform,
    /// The left camera's mount on the base (optical frame).
    pub base_from_left: RigidTransform,
    /// The right camera's mount on the base.
    pub base_from_right: RigidTransform,
}

impl<'a> MovingHead<'a> {
    /// The head of `lidar` and `pair` on a base whose frame sits at `world_from_base` (on the
    /// floor under the LIDAR, heading along it) when the rig is where the scenario put it.
    pub fn new(
        world: &'a World,
        lidar: &'a Lidar,
        pair: &'a StereoRig,
        lwir: &'a Ch4LwirFile,
        cutoff: f64,
        world_from_base: RigidTransform,
        seed: u64,
    ) -> Self {
        let base_from_world = world_from_base.inverse();
        Self {
            world,
            lidar,
            pair,
            lwir,
            cutoff,
            seed,
            base_from_lidar: base_from_world * lidar.world_from_lidar,
            base_from_left: base_from_world * pair.left.world_from_camera,
            base_from_right: base_from_world * pair.right.world_from_camera,
        }
    }

    /// The base frame under the scenario's LIDAR: on the floor at `floor_z`, heading along the
    /// LIDAR's forward axis.
    pub fn base_under(lidar: &Lidar, floor_z: f64) -> RigidTransform {
        let o = lidar.origin_in_world();
        RigidTransform::new(
            glam::DQuat::from_rotation_z(sim::robot::yaw_of(lidar.world_from_lidar.rotation)),
            glam::DVec3::new(o.x, o.y, floor_z),
        )
    }

    /// The frame's cloud from `t0` for `duration` s along `path`, in the base frame with beam
    /// times (furthest return per beam), noise of (seed, `frame`).
    pub fn cloud(&self, path: &Trajectory, t0: f64, duration: f64, frame: u64) -> PointCloud {
        let first_scan = (t0 * self.lidar.model.scan_hz).round().max(0.0) as u32;
        let world_from_base = |t: f64| path.world_from_base(t);
        self.lidar
            .cloud_moving(
                self.world,
                &world_from_base,
                self.base_from_lidar,
                t0,
                duration,
                first_scan,
                sim::rng::stream_seed(self.seed, frame, &self.lidar.name),
            )
            .furthest_per_beam()
    }

    /// The LWIR pair exposed at `t` from the pose `path` gives then, pre-processed; its cloud
    /// is in the world frame by that (true) pose.
    pub fn lwir(&self, path: &Trajectory, t: f64, frame: u64) -> Result<LwirFrame, EvalError> {
        let world_from_base = path.world_from_base(t);
        let mut moved = self.pair.clone();
        moved.left.world_from_camera = world_from_base * self.base_from_left;
        moved.right.world_from_camera = world_from_base * self.base_from_right;
        let head = LwirHead::new(self.world, &moved, self.lwir, self.cutoff, self.seed)?;
        head.frame(self.world, t, frame)
    }

    /// The LIDAR emitter in the world at time `t` on `path`.
    pub fn emitter_at(&self, path: &Trajectory, t: f64) -> Point3<f64> {
        Point3::from((path.world_from_base(t) * self.base_from_lidar).translation)
    }
}
