//! Ultrasonic rangefinders: time of flight through the true gas-temperature field.

use crate::geometry::Viewpoint;
use crate::{RigidTransform, WorldAt, ZERO_CELSIUS_K};
use glam::{DQuat, DVec3};

/// Speed of sound in air at `t_k`, m/s (seed eq. 3, `c = sqrt(gamma R T)` with gamma = 1.4,
/// R = 287.05 J/(kg K)).
pub fn speed_of_sound(t_k: f64) -> f64 {
    (1.4 * 287.05 * t_k).sqrt()
}

/// A sonar reading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SonarReading {
    /// Range as the sensor reports it: half the echo time times the speed of sound at 20 C, m.
    pub range_m: f64,
    /// The same time converted with the mean gas temperature along the path (the temperature
    /// correction), m.
    pub corrected_range_m: f64,
    /// The true distance to the echoing surface, m.
    pub true_range_m: f64,
    /// Mean gas temperature along the path, K.
    pub mean_temperature_k: f64,
}

/// A sonar: the first echo from any surface within its beam.
#[derive(Clone, Debug, PartialEq)]
pub struct Sonar {
    /// Name.
    pub name: String,
    /// Pose: the beam axis is the frame's +x.
    pub world_from_sonar: RigidTransform,
    /// Frequency, kHz.
    pub frequency_khz: f64,
    /// Half-angle of the beam, degrees.
    pub half_angle_deg: f64,
    /// Largest range, m.
    pub max_range_m: f64,
}

impl Sonar {
    /// A preset: `maxbotix_7092` (42 kHz, narrow beam, 10 deg half-angle, 10 m) or
    /// `senscomp_6500` (50 kHz, 15 deg half-angle, 10 m).
    pub fn preset(model: &str, name: &str, world_from_sonar: RigidTransform) -> Option<Self> {
        let (f, half) = match model {
            "maxbotix_7092" => (42.0, 10.0),
            "senscomp_6500" => (50.0, 15.0),
            _ => return None,
        };
        Some(Self {
            name: name.to_string(),
            world_from_sonar,
            frequency_khz: f,
            half_angle_deg: half,
            max_range_m: 10.0,
        })
    }

    /// One reading at the world's time: the nearest surface within the beam (rings of rays
    /// out to the half-angle), the echo time `2 integral ds / c(T(s))` along that ray
    /// (4-point Gauss-Legendre on every smoke piece and air gap, so temperature steps at layer
    /// boundaries are resolved), converted with the 20 C speed of sound.
    pub fn measure(&self, world: &WorldAt, view: &Viewpoint) -> Option<SonarReading> {
        let origin = self.world_from_sonar.translation;
        let half = self.half_angle_deg.to_radians();
        let mut nearest: Option<(f64, DVec3)> = None;
        for ring in 0..=6 {
            let theta = half * ring as f64 / 6.0;
            let n = if ring == 0 { 1 } else { 16 };
            for k in 0..n {
                let phi = std::f64::consts::TAU * k as f64 / n as f64;
                let dir = self.world_from_sonar.transform_vector(
                    DQuat::from_rotation_x(phi) * DVec3::new(theta.cos(), theta.sin(), 0.0),
                );
                if let Some(d) = view.closest_distance(dir, self.max_range_m)
                    && nearest.is_none_or(|n| d < n.0)
                {
                    nearest = Some((d, dir));
                }
            }
        }
        let (distance, dir) = nearest?;
        // Breakpoints: the smoke pieces' ends.
        let mut cuts = vec![0.0, distance];
        world
            .smoke
            .state
            .for_each_segment(origin, origin + dir * distance, &mut |p| {
                cuts.push(p.s_start);
                cuts.push(p.s_end);
            });
        cuts.sort_by(f64::total_cmp);
        cuts.dedup();
        const GL4: [(f64, f64); 4] = [
            (-0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
            (-0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
            (0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
            (0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
        ];
        let (mut slowness, mut temperature) = (0.0, 0.0);
        for w in cuts.windows(2) {
            let (a, b) = (w[0], w[1]);
            for (x, wt) in GL4 {
                let s = a + 0.5 * (b - a) * (x + 1.0);
                let t = world.smoke.state.gas_temperature(origin + dir * s);
                slowness += 0.5 * (b - a) * wt / speed_of_sound(t);
                temperature += 0.5 * (b - a) * wt * t;
            }
        }
        let one_way_time = slowness;
        let mean_t = temperature / distance.max(1e-9);
        Some(SonarReading {
            range_m: speed_of_sound(ZERO_CELSIUS_K + 20.0) * one_way_time,
            corrected_range_m: speed_of_sound(mean_t) * one_way_time,
            true_range_m: distance,
            mean_temperature_k: mean_t,
        })
    }
}
