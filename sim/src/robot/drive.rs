//! Driving the platform through a scene and recording its trajectory.

use super::{BaseSpec, Controller, MotionLimits, Platform, Trajectory};
use crate::{Geometry, RigidTransform, SimError};

/// How a drive is set up.
#[derive(Clone, Debug, PartialEq)]
pub struct DriveSpec {
    /// The base's body.
    pub base: BaseSpec,
    /// Speed and acceleration limits.
    pub limits: MotionLimits,
    /// What drives it.
    pub controller: Controller,
    /// The base frame at the start (on the floor; position and heading used).
    pub start: RigidTransform,
    /// Scene time of the start, s.
    pub t_start_s: f64,
    /// Longest drive, s (a waypoint drive ends earlier when its last waypoint is reached).
    pub max_duration_s: f64,
    /// Physics step, s.
    pub dt_s: f64,
    /// A legged gait's side-to-side sway of the body (none: a wheeled base).
    pub sway: Option<GaitSway>,
}

/// The lateral sway of a walking body: the base frame is offset along its own y by
/// `amplitude_m sin(phase)`, the phase advancing at `step_hz` steps per second scaled by the
/// forward speed's share of the speed limit (no sway standing still), on top of the rigid
/// body's planar motion (which alone meets the walls). Human walking moves the centre of mass
/// side to side by about 4-7 cm peak to peak, less at higher speed (M. S. Orendurff et al.,
/// J. Rehabil. Res. Dev. 41(6A), 829-834 (2004)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GaitSway {
    /// Half of the peak-to-peak lateral excursion, m.
    pub amplitude_m: f64,
    /// Sway cycles per second at the speed limit (one per stride: two steps), Hz.
    pub step_hz: f64,
}

/// What a drive gave.
#[derive(Clone, Debug, PartialEq)]
pub struct DriveResult {
    /// `world_from_base` at every step.
    pub trajectory: Trajectory,
    /// Times the base came into contact with the scene (each start of a contact counts once).
    pub collisions: usize,
    /// Deepest penetration of the base into any object over the drive, m.
    pub max_penetration_m: f64,
    /// Whether a waypoint drive reached its last waypoint and stopped.
    pub finished: bool,
}

/// Drives the base from `spec.start` at scene time `spec.t_start_s`, one physics step every
/// `spec.dt_s`, recording the pose at each step; the same spec gives the same trajectory.
pub fn drive(geometry: &Geometry, spec: &DriveSpec) -> Result<DriveResult, SimError> {
    spec.limits.validate("robot.limits")?;
    crate::error::check_positive("robot.max_duration_s", spec.max_duration_s)?;
    if !spec.t_start_s.is_finite() {
        return Err(SimError::invalid(
            "robot.t_start_s",
            spec.t_start_s,
            "must be finite",
        ));
    }
    let steps = (spec.max_duration_s / spec.dt_s).ceil();
    if steps.is_nan() || steps > 10_000_000.0 {
        return Err(SimError::invalid(
            "robot.max_duration_s",
            spec.max_duration_s,
            "more than 10 million physics steps",
        ));
    }
    if let Some(g) = &spec.sway {
        if !(g.amplitude_m.is_finite() && g.amplitude_m >= 0.0 && g.amplitude_m < 1.0) {
            return Err(SimError::invalid(
                "robot.sway.amplitude_m",
                g.amplitude_m,
                "must be in [0, 1) m",
            ));
        }
        crate::error::check_positive("robot.sway.step_hz", g.step_hz)?;
    }
    let mut platform = Platform::new(geometry, &spec.base, spec.start, spec.dt_s)?;
    let mut phase = 0.0_f64;
    let swayed = |pose: RigidTransform, phase: f64| match &spec.sway {
        Some(g) => pose * RigidTransform::from_translation(glam::DVec3::Y * (g.amplitude_m * phase.sin())),
        None => pose,
    };
    let mut controller = spec.controller.clone();
    let mut command = (0.0, 0.0);
    let mut samples = Vec::with_capacity(steps as usize + 1);
    samples.push((spec.t_start_s, platform.world_from_base()));
    let (mut collisions, mut touching, mut deepest) = (0, false, 0.0_f64);
    let mut finished = false;
    for k in 1..=steps as u64 {
        let pose = platform.world_from_base();
        command = controller.command(&pose, command, &spec.limits, spec.dt_s);
        platform.step(command.0, command.1);
        let now = platform.in_contact();
        if now && !touching {
            collisions += 1;
        }
        touching = now;
        if now {
            deepest = deepest.max(platform.penetration_m());
        }
        if let Some(g) = &spec.sway {
            let share = (platform.velocity().0.abs() / spec.limits.max_speed_m_s).min(1.0);
            phase += std::f64::consts::TAU * g.step_hz * share * spec.dt_s;
        }
        samples.push((
            spec.t_start_s + k as f64 * spec.dt_s,
            swayed(platform.world_from_base(), phase),
        ));
        if controller.done() && command.0.abs() < 1e-6 && command.1.abs() < 1e-6 {
            finished = true;
            break;
        }
    }
    Ok(DriveResult {
        trajectory: Trajectory { samples },
        collisions,
        max_penetration_m: deepest,
        finished,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::WaypointController;
    use crate::{ObjectSpec, ShapeKind};
    use glam::{DVec2, DVec3};

    /// A floor and a wall across x = 2 (its face at x = 1.9).
    fn room() -> Geometry {
        let boxed = |name: &str, c: DVec3, h: DVec3| ObjectSpec {
            name: name.into(),
            shape: ShapeKind::Cuboid { half_extents: h },
            world_from_object: RigidTransform::from_translation(c),
            material: 0,
        };
        Geometry::new(vec![
            boxed("floor", DVec3::new(0.0, 0.0, -0.05), DVec3::new(5.0, 5.0, 0.05)),
            boxed("wall", DVec3::new(2.0, 0.0, 1.0), DVec3::new(0.1, 5.0, 1.0)),
        ])
        .unwrap()
    }

    fn spec(controller: Controller, duration: f64) -> DriveSpec {
        DriveSpec {
            base: BaseSpec::default(),
            limits: MotionLimits::default(),
            controller,
            start: RigidTransform::IDENTITY,
            t_start_s: 10.0,
            max_duration_s: duration,
            dt_s: 0.01,
            sway: None,
        }
    }

    /// Driven into a wall, the base stops at it: one collision, its front no further than the
    /// contact tolerance past the wall face, and it stays there.
    #[test]
    fn stops_at_a_wall() {
        let r = drive(
            &room(),
            &spec(
                Controller::Velocity {
                    forward_m_s: 0.5,
                    yaw_rate_rad_s: 0.0,
                },
                8.0,
            ),
        )
        .unwrap();
        let front = |p: &RigidTransform| p.translation.x + BaseSpec::default().half_extents_m.x;
        let last = r.trajectory.samples.last().unwrap().1;
        assert_eq!(r.collisions, 1, "one contact start");
        assert!(
            r.max_penetration_m < 0.005,
            "penetration {} m",
            r.max_penetration_m
        );
        assert!(
            (front(&last) - 1.9).abs() < 0.005,
            "front at {} m, wall face at 1.9 m",
            front(&last)
        );
        // Without the wall it would have gone 0.5 m/s x 8 s less the ramp: about 3.6 m.
        assert!(r.trajectory.path_length_m() < 1.8);
    }

    /// A waypoint path is followed: every waypoint is passed within the tolerance and the base
    /// stops at the last one, with the same trajectory on a second run.
    #[test]
    fn follows_waypoints_deterministically() {
        let ways = vec![DVec2::new(1.0, 0.0), DVec2::new(1.0, 1.0), DVec2::new(-0.5, 0.5)];
        let c = Controller::Waypoints(WaypointController::new(ways.clone(), 0.05).unwrap());
        let a = drive(&room(), &spec(c.clone(), 60.0)).unwrap();
        assert!(a.finished, "reached the last waypoint");
        assert_eq!(a.collisions, 0);
        for w in &ways {
            let closest = a
                .trajectory
                .samples
                .iter()
                .map(|(_, p)| (p.translation.truncate() - *w).length())
                .fold(f64::INFINITY, f64::min);
            assert!(closest <= 0.05, "waypoint {w} missed by {closest} m");
        }
        let b = drive(&room(), &spec(c, 60.0)).unwrap();
        assert_eq!(a, b, "same spec, same trajectory");
    }

    /// Odometry without error is the true trajectory; with the default errors it drifts.
    #[test]
    fn perfect_odometry_is_the_truth() {
        use crate::robot::{OdometryModel, odometry};
        let ways = vec![DVec2::new(1.5, 0.0), DVec2::new(1.0, 1.0)];
        let c = Controller::Waypoints(WaypointController::new(ways, 0.05).unwrap());
        let truth = drive(&room(), &spec(c, 60.0)).unwrap().trajectory;
        let same = odometry(&truth, &OdometryModel::PERFECT, 7);
        for ((_, a), (_, b)) in truth.samples.iter().zip(&same.samples) {
            assert!((a.translation - b.translation).length() < 1e-9);
            assert!((a.rotation * DVec3::X - b.rotation * DVec3::X).length() < 1e-9);
        }
        let drifted = odometry(&truth, &OdometryModel::default(), 7);
        let end = |t: &crate::robot::Trajectory| t.samples.last().unwrap().1.translation;
        let err = (end(&truth) - end(&drifted)).length();
        assert!(
            err > 1e-3 && err < 0.1 * truth.path_length_m(),
            "end error {err} m"
        );
    }
}

#[cfg(test)]
mod sway_tests {
    use super::*;
    use crate::{ObjectSpec, ShapeKind};
    use glam::DVec3;

    /// Property: a walking body sways side to side by its amplitude at its step rate while it
    /// moves (about 0.9 Hz x the time at speed cycles), and not while it stands.
    #[test]
    fn gait_sway_while_walking_only() {
        let g = Geometry::new(vec![ObjectSpec {
            name: "floor".into(),
            shape: ShapeKind::Cuboid {
                half_extents: DVec3::new(20.0, 5.0, 0.05),
            },
            world_from_object: RigidTransform::from_translation(DVec3::new(0.0, 0.0, -0.05)),
            material: 0,
        }])
        .unwrap();
        let sway = GaitSway {
            amplitude_m: 0.03,
            step_hz: 0.9,
        };
        let spec = DriveSpec {
            base: BaseSpec::default(),
            limits: MotionLimits::default(),
            controller: Controller::Velocity {
                forward_m_s: 0.5,
                yaw_rate_rad_s: 0.0,
            },
            start: RigidTransform::IDENTITY,
            t_start_s: 0.0,
            max_duration_s: 12.0,
            dt_s: 0.01,
            sway: Some(sway),
        };
        let r = drive(&g, &spec).unwrap();
        let ys: Vec<f64> = r
            .trajectory
            .samples
            .iter()
            .map(|(_, p)| p.translation.y)
            .collect();
        let peak = ys.iter().fold(0.0_f64, |m, y| m.max(y.abs()));
        assert!((peak - 0.03).abs() < 0.002, "sway peak {peak} m");
        let crossings = ys.windows(2).filter(|w| w[0] < 0.0 && w[1] >= 0.0).count();
        // About 10 s at full speed after the 1.7-s ramp: 9-11 cycles.
        assert!((8..=11).contains(&crossings), "{crossings} cycles");
        let standing = DriveSpec {
            controller: Controller::Velocity {
                forward_m_s: 0.0,
                yaw_rate_rad_s: 0.0,
            },
            ..spec
        };
        let r = drive(&g, &standing).unwrap();
        assert!(
            r.trajectory.samples.iter().all(|(_, p)| p.translation.y == 0.0),
            "no sway standing"
        );
    }
}
