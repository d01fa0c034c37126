//! How the base is driven: a velocity command or a waypoint follower, both with acceleration
//! limits.

use crate::{RigidTransform, SimError};
use glam::DVec2;

/// The base's speed and acceleration limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionLimits {
    /// Largest forward speed, m/s.
    pub max_speed_m_s: f64,
    /// Largest forward acceleration and deceleration, m/s^2.
    pub max_accel_m_s2: f64,
    /// Largest yaw rate, rad/s.
    pub max_yaw_rate_rad_s: f64,
    /// Largest yaw acceleration, rad/s^2.
    pub max_yaw_accel_rad_s2: f64,
}

impl Default for MotionLimits {
    /// A Pioneer 3-DX-class base as its ARIA library configures it by default: 0.3 m/s^2
    /// forward acceleration, 100 deg/s^2 rotational acceleration, 100 deg/s rotational speed
    /// limit; forward speed 0.5 m/s (people walk at 0.3-0.5 m/s in dense smoke, 1.2 m/s in clear
    /// air: T. Jin, J. Fire & Flammability 9, 135-157 (1978); a robot searching ahead of a
    /// crew moves at their pace).
    fn default() -> Self {
        Self {
            max_speed_m_s: 0.5,
            max_accel_m_s2: 0.3,
            max_yaw_rate_rad_s: 100f64.to_radians(),
            max_yaw_accel_rad_s2: 100f64.to_radians(),
        }
    }
}

impl MotionLimits {
    /// Checks that every limit is finite and positive.
    pub fn validate(&self, field: &str) -> Result<(), SimError> {
        for (name, v) in [
            ("max_speed_m_s", self.max_speed_m_s),
            ("max_accel_m_s2", self.max_accel_m_s2),
            ("max_yaw_rate_rad_s", self.max_yaw_rate_rad_s),
            ("max_yaw_accel_rad_s2", self.max_yaw_accel_rad_s2),
        ] {
            crate::error::check_positive(&format!("{field}.{name}"), v)?;
        }
        Ok(())
    }

    /// The command `(v, w)` moved from `current` toward `wanted` within one step's
    /// acceleration limits (and within the speed limits).
    pub fn ramp(&self, current: (f64, f64), wanted: (f64, f64), dt_s: f64) -> (f64, f64) {
        let dv = self.max_accel_m_s2 * dt_s;
        let dw = self.max_yaw_accel_rad_s2 * dt_s;
        let v = wanted.0.clamp(-self.max_speed_m_s, self.max_speed_m_s);
        let w = wanted.1.clamp(-self.max_yaw_rate_rad_s, self.max_yaw_rate_rad_s);
        (
            current.0 + (v - current.0).clamp(-dv, dv),
            current.1 + (w - current.1).clamp(-dw, dw),
        )
    }
}

/// Follows waypoints in the floor plane: turns toward the next one (in place when it lies more
/// than `turn_in_place_rad` off the heading), drives at up to the speed limit while braking
/// in time to stop at it (`v <= sqrt(2 a d)`), and moves on within `tolerance_m`.
#[derive(Clone, Debug, PartialEq)]
pub struct WaypointController {
    /// Waypoints (world x, y), m.
    pub waypoints: Vec<DVec2>,
    /// A waypoint is reached within this distance, m.
    pub tolerance_m: f64,
    /// Heading errors above this turn the base in place, rad.
    pub turn_in_place_rad: f64,
    /// Proportional gain of the heading loop, 1/s.
    pub heading_gain: f64,
    next: usize,
}

impl WaypointController {
    /// A follower of `waypoints` (at least one, finite) reaching each within `tolerance_m`.
    pub fn new(waypoints: Vec<DVec2>, tolerance_m: f64) -> Result<Self, SimError> {
        if waypoints.is_empty() {
            return Err(SimError::invalid(
                "robot.waypoints",
                "[]",
                "needs at least one waypoint",
            ));
        }
        if let Some((k, w)) = waypoints.iter().enumerate().find(|(_, w)| !w.is_finite()) {
            return Err(SimError::invalid(
                format!("robot.waypoints[{k}]"),
                w,
                "must be finite",
            ));
        }
        crate::error::check_positive("robot.tolerance_m", tolerance_m)?;
        Ok(Self {
            waypoints,
            tolerance_m,
            turn_in_place_rad: 0.5,
            heading_gain: 2.0,
            next: 0,
        })
    }

    /// Whether every waypoint has been reached.
    pub fn done(&self) -> bool {
        self.next >= self.waypoints.len()
    }

    /// The index of the waypoint being driven to.
    pub fn next_index(&self) -> usize {
        self.next
    }

    /// The command wanted at pose `world_from_base` (before the acceleration limits).
    fn wanted(&mut self, world_from_base: &RigidTransform, limits: &MotionLimits) -> (f64, f64) {
        let p = world_from_base.translation.truncate();
        while let Some(w) = self.waypoints.get(self.next) {
            if (*w - p).length() <= self.tolerance_m {
                self.next += 1;
            } else {
                break;
            }
        }
        let Some(&target) = self.waypoints.get(self.next) else {
            return (0.0, 0.0);
        };
        let to = target - p;
        let heading = super::platform::yaw_of(world_from_base.rotation);
        let error = wrap(to.y.atan2(to.x) - heading);
        let w = self.heading_gain * error;
        let v = if error.abs() > self.turn_in_place_rad {
            0.0
        } else {
            let stop = (2.0 * limits.max_accel_m_s2 * (to.length() - 0.5 * self.tolerance_m).max(0.0)).sqrt();
            limits.max_speed_m_s.min(stop) * error.cos()
        };
        (v, w)
    }
}

/// An angle wrapped to (-pi, pi].
fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let r = (a + std::f64::consts::PI).rem_euclid(t) - std::f64::consts::PI;
    if r <= -std::f64::consts::PI { r + t } else { r }
}

/// What drives the base.
#[derive(Clone, Debug, PartialEq)]
pub enum Controller {
    /// A constant command: forward speed (m/s) and yaw rate (rad/s), reached within the
    /// acceleration limits.
    Velocity {
        /// Forward speed, m/s.
        forward_m_s: f64,
        /// Yaw rate, rad/s.
        yaw_rate_rad_s: f64,
    },
    /// Waypoints in order, then a stop.
    Waypoints(WaypointController),
}

impl Controller {
    /// The command for the next step from the current command `current` at pose
    /// `world_from_base`, within `limits`.
    pub fn command(
        &mut self,
        world_from_base: &RigidTransform,
        current: (f64, f64),
        limits: &MotionLimits,
        dt_s: f64,
    ) -> (f64, f64) {
        let wanted = match self {
            Controller::Velocity {
                forward_m_s,
                yaw_rate_rad_s,
            } => (*forward_m_s, *yaw_rate_rad_s),
            Controller::Waypoints(c) => c.wanted(world_from_base, limits),
        };
        limits.ramp(current, wanted, dt_s)
    }

    /// Whether a waypoint follower has reached its last waypoint (a velocity command never
    /// finishes).
    pub fn done(&self) -> bool {
        match self {
            Controller::Velocity { .. } => false,
            Controller::Waypoints(c) => c.done(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Wrapping keeps angles in (-pi, pi] and leaves small angles alone.
    #[test]
    fn wrap_range() {
        assert!((wrap(0.3) - 0.3).abs() < 1e-15);
        assert!((wrap(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-12);
        assert!((wrap(-3.5) - (-3.5 + std::f64::consts::TAU)).abs() < 1e-12);
    }

    /// The ramp never changes the command by more than one step's acceleration.
    #[test]
    fn ramp_respects_limits() {
        let l = MotionLimits::default();
        let (v, w) = l.ramp((0.0, 0.0), (5.0, -5.0), 0.01);
        assert!((v - 0.003).abs() < 1e-12, "{v}");
        assert!((w + 100f64.to_radians() * 0.01).abs() < 1e-12, "{w}");
        let mut c = (0.0, 0.0);
        for _ in 0..1000 {
            c = l.ramp(c, (5.0, 0.0), 0.01);
        }
        assert!((c.0 - l.max_speed_m_s).abs() < 1e-12, "speed limited: {}", c.0);
    }
}
