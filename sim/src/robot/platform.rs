//! The robot base as a rapier3d rigid body among the scene's static colliders.

use crate::{Geometry, RigidTransform, SimError};
use glam::{DQuat, DVec3, Vec3};
use rapier3d::prelude::{
    ColliderBuilder, ColliderHandle, LockedAxes, PhysicsWorld, RigidBodyBuilder, RigidBodyHandle, SharedShape,
};

/// The base's body: a box riding at a fixed height above the floor (a wheeled platform on a
/// level floor: it moves in x, y and turns about z).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaseSpec {
    /// Half of the body's length, width and height, m (default: a Pioneer 3-DX-sized base,
    /// 455 x 381 x 237 mm, Adept MobileRobots datasheet).
    pub half_extents_m: DVec3,
    /// Gap between the floor and the body's underside, m (the wheels carry it; assumed, it
    /// only keeps the body off the floor collider).
    pub clearance_m: f64,
    /// Mass, kg (Pioneer 3-DX: 9 kg).
    pub mass_kg: f64,
}

impl Default for BaseSpec {
    fn default() -> Self {
        Self {
            half_extents_m: DVec3::new(0.2275, 0.1905, 0.1185),
            clearance_m: 0.03,
            mass_kg: 9.0,
        }
    }
}

impl BaseSpec {
    /// Checks the dimensions; `field` names the base in messages.
    pub fn validate(&self, field: &str) -> Result<(), SimError> {
        for (name, v) in [
            ("half_extents_m[0]", self.half_extents_m.x),
            ("half_extents_m[1]", self.half_extents_m.y),
            ("half_extents_m[2]", self.half_extents_m.z),
            ("mass_kg", self.mass_kg),
        ] {
            crate::error::check_positive(&format!("{field}.{name}"), v)?;
        }
        if !(self.clearance_m.is_finite() && self.clearance_m >= 0.0) {
            return Err(SimError::invalid(
                format!("{field}.clearance_m"),
                self.clearance_m,
                "must be finite and >= 0",
            ));
        }
        Ok(())
    }
}

/// The physics of the platform: a rapier3d world whose static colliders are the scene's
/// objects (the same parry3d shapes the ray caster uses: one source of geometry) and one
/// dynamic body, the base. The base frame has its origin on the floor under the body's centre,
/// x forward, z up. Each step sets the body's velocity from the commanded forward speed and
/// yaw rate; rapier's contact solver stops it at walls (it collides, it does not pass
/// through). Single-threaded with a fixed step: the same commands give the same trajectory.
pub struct Platform {
    physics: PhysicsWorld,
    body: RigidBodyHandle,
    collider: ColliderHandle,
    /// Height of the base frame's origin (the floor), m.
    floor_z: f64,
    dt_s: f64,
}

impl Platform {
    /// A platform in `geometry` with its base frame at `start` (only its position and yaw are
    /// used: the base stands level), stepping every `dt_s` seconds.
    pub fn new(
        geometry: &Geometry,
        spec: &BaseSpec,
        start: RigidTransform,
        dt_s: f64,
    ) -> Result<Self, SimError> {
        spec.validate("robot.base")?;
        crate::error::check_positive("robot.dt_s", dt_s)?;
        let mut physics = PhysicsWorld::new();
        physics.gravity = Vec3::ZERO;
        physics.integration_parameters.dt = dt_s as f32;
        for object in geometry.objects() {
            let (shape, world_from_parry) = object.parry_shape();
            physics.colliders.insert(
                ColliderBuilder::new(shape.clone())
                    .position(world_from_parry)
                    .friction(0.3),
            );
        }
        let yaw = yaw_of(start.rotation);
        let centre_z = spec.clearance_m + spec.half_extents_m.z;
        let centre = start.translation + DVec3::Z * centre_z;
        let body = physics.bodies.insert(
            RigidBodyBuilder::dynamic()
                .translation(centre.as_vec3())
                .rotation(Vec3::new(0.0, 0.0, yaw as f32))
                .locked_axes(
                    LockedAxes::TRANSLATION_LOCKED_Z
                        | LockedAxes::ROTATION_LOCKED_X
                        | LockedAxes::ROTATION_LOCKED_Y,
                )
                .can_sleep(false),
        );
        let he = spec.half_extents_m.as_vec3();
        let collider = physics.colliders.insert_with_parent(
            ColliderBuilder::new(SharedShape::cuboid(he.x, he.y, he.z))
                .mass(spec.mass_kg as f32)
                .friction(0.3),
            body,
            &mut physics.bodies,
        );
        // Colliders are invisible to queries and contacts until the first step.
        physics.detect_collisions(&(), &());
        Ok(Self {
            physics,
            body,
            collider,
            floor_z: start.translation.z,
            dt_s,
        })
    }

    /// The fixed step, s.
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// Advances one step with the base commanded to `forward_m_s` along its heading and to
    /// turn at `yaw_rate_rad_s`.
    pub fn step(&mut self, forward_m_s: f64, yaw_rate_rad_s: f64) {
        if let Some(b) = self.physics.bodies.get_mut(self.body) {
            let yaw = yaw_of(b.position().rotation.as_dquat());
            let v = DVec3::new(yaw.cos(), yaw.sin(), 0.0) * forward_m_s;
            b.set_linvel(v.as_vec3(), true);
            b.set_angvel(Vec3::new(0.0, 0.0, yaw_rate_rad_s as f32), true);
        }
        self.physics.step();
    }

    /// The base frame in the world now.
    pub fn world_from_base(&self) -> RigidTransform {
        let Some(b) = self.physics.bodies.get(self.body) else {
            return RigidTransform::IDENTITY;
        };
        let p = b.position();
        let c = p.translation.as_dvec3();
        RigidTransform::new(
            DQuat::from_rotation_z(yaw_of(p.rotation.as_dquat())),
            DVec3::new(c.x, c.y, self.floor_z),
        )
    }

    /// The base's forward speed and yaw rate now (what its wheels turn at).
    pub fn velocity(&self) -> (f64, f64) {
        let Some(b) = self.physics.bodies.get(self.body) else {
            return (0.0, 0.0);
        };
        let yaw = yaw_of(b.position().rotation.as_dquat());
        let v = b.linvel().as_dvec3();
        (v.x * yaw.cos() + v.y * yaw.sin(), f64::from(b.angvel().z))
    }

    /// Whether the base touches any of the scene's objects.
    pub fn in_contact(&self) -> bool {
        self.physics
            .narrow_phase
            .contact_pairs_with(self.collider)
            .any(|pair| pair.has_any_active_contact())
    }

    /// The deepest penetration of the base into any scene object now, m (0 without overlap).
    pub fn penetration_m(&self) -> f64 {
        let Some(base) = self.physics.colliders.get(self.collider) else {
            return 0.0;
        };
        let mut deepest = 0.0_f64;
        for (handle, other) in self.physics.colliders.iter() {
            if handle == self.collider {
                continue;
            }
            if let Ok(Some(c)) = rapier3d::parry::query::contact(
                base.position(),
                base.shape(),
                other.position(),
                other.shape(),
                0.0,
            ) {
                deepest = deepest.max(-f64::from(c.dist));
            }
        }
        deepest
    }
}

/// The heading of a rotation: the angle of its image of x in the world's x-y plane, rad.
pub fn yaw_of(q: DQuat) -> f64 {
    let x = q * DVec3::X;
    x.y.atan2(x.x)
}
