//! The pose a robot believes from its wheel odometry.

use super::Trajectory;
use super::platform::yaw_of;
use crate::rng::stream;
use crate::{RigidTransform, SimError};
use glam::{DQuat, DVec3};
use rand_distr::{Distribution, StandardNormal};

/// Wheel odometry's errors, per metre travelled. Uncalibrated differential-drive platforms
/// return from Borenstein and Feng's 4 m UMBmark square (16 m of path) with position errors of
/// the order of 0.1-0.3 m, about 1-2% of the distance, mostly from wheel-diameter and wheelbase
/// errors (J. Borenstein and L. Feng, "Measurement and correction of systematic odometry
/// errors in mobile robots", IEEE Trans. Robot. Autom. 12(6), 869-880 (1996)). The defaults sit
/// in that band; the split between the terms is assumed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OdometryModel {
    /// Systematic distance error (wheel-diameter error), fraction of the distance.
    pub scale_error: f64,
    /// Systematic heading drift (wheelbase error), rad per metre.
    pub heading_drift_rad_per_m: f64,
    /// Random distance error, m per square root of metre.
    pub distance_noise_m_per_sqrt_m: f64,
    /// Random heading error, rad per square root of metre.
    pub heading_noise_rad_per_sqrt_m: f64,
}

impl Default for OdometryModel {
    fn default() -> Self {
        Self {
            scale_error: 0.01,
            heading_drift_rad_per_m: 0.005,
            distance_noise_m_per_sqrt_m: 0.01,
            heading_noise_rad_per_sqrt_m: 0.005,
        }
    }
}

impl OdometryModel {
    /// Odometry without error (the believed pose is the true one).
    pub const PERFECT: Self = Self {
        scale_error: 0.0,
        heading_drift_rad_per_m: 0.0,
        distance_noise_m_per_sqrt_m: 0.0,
        heading_noise_rad_per_sqrt_m: 0.0,
    };

    /// Checks that every term is finite (the noises also >= 0).
    pub fn validate(&self, field: &str) -> Result<(), SimError> {
        for (name, v, nonneg) in [
            ("scale_error", self.scale_error, false),
            ("heading_drift_rad_per_m", self.heading_drift_rad_per_m, false),
            (
                "distance_noise_m_per_sqrt_m",
                self.distance_noise_m_per_sqrt_m,
                true,
            ),
            (
                "heading_noise_rad_per_sqrt_m",
                self.heading_noise_rad_per_sqrt_m,
                true,
            ),
        ] {
            if !v.is_finite() || (nonneg && v < 0.0) || self.scale_error <= -1.0 {
                return Err(SimError::invalid(
                    format!("{field}.{name}"),
                    v,
                    "must be finite (noises >= 0, scale_error > -1)",
                ));
            }
        }
        Ok(())
    }
}

/// The believed trajectory: each step's true motion in the base frame (distance along the
/// motion, heading change) measured with `model`'s errors, composed from the true start pose.
/// Noise is drawn from `seed`'s `odometry` stream, one pair per step.
pub fn odometry(truth: &Trajectory, model: &OdometryModel, seed: u64) -> Trajectory {
    let mut rng = stream(seed, 0, "odometry");
    let Some(&(t0, start)) = truth.samples.first() else {
        return Trajectory::default();
    };
    let mut believed = start;
    let mut out = Vec::with_capacity(truth.samples.len());
    out.push((t0, believed));
    for w in truth.samples.windows(2) {
        let ((_, a), (t, b)) = (w[0], w[1]);
        let step = a.inverse() * b;
        let d = step.translation.truncate().length();
        let dyaw = yaw_of(step.rotation);
        let (zd, zh): (f64, f64) = (StandardNormal.sample(&mut rng), StandardNormal.sample(&mut rng));
        let measured_d = d * (1.0 + model.scale_error) + model.distance_noise_m_per_sqrt_m * d.sqrt() * zd;
        let measured_yaw =
            dyaw + model.heading_drift_rad_per_m * d + model.heading_noise_rad_per_sqrt_m * d.sqrt() * zh;
        let dir = if d > 0.0 {
            step.translation / d
        } else {
            DVec3::ZERO
        };
        let measured = RigidTransform::new(DQuat::from_rotation_z(measured_yaw), dir * measured_d);
        believed = believed * measured;
        out.push((t, believed));
    }
    Trajectory { samples: out }
}
