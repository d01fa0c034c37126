//! The hallway two-zone layer: a hot smoky upper layer over a clear lower layer, with a front
//! advancing from the fire room and a vertical temperature gradient (sections 2.2.3, 2.3.2).

use super::{AxisBox, MediumSegment, SmokeField, SmokeState};
use crate::Timeline;
use glam::DVec3;

/// A two-zone smoke layer in a corridor-like region.
///
/// Smoke fills the part of `region` above `interface_height` (the upper layer, concentration
/// `concentration`) and, optionally, below it at `lower_layer_fraction` of that
/// concentration, but only between the advancing front and `front_source_x`: the front leaves
/// the source at `front_start_time_s` and moves toward the region's other end at
/// `front_speed_m_s`. Gas temperature in the upper layer rises linearly from ambient at the
/// interface to the ceiling temperature at the top of the region (the profile 3.6 m into the
/// hallway of figure 14b); the ceiling temperature varies linearly along x from
/// `ceiling_temperature_far` to `ceiling_temperature_source` (figure 14a). Concentration is
/// uniform in each zone, so optical depth is exact: concentration times chord length.
#[derive(Clone, Debug, PartialEq)]
pub struct TwoZoneLayer {
    /// The space the smoke can fill (x along the corridor, z from floor to ceiling).
    pub region: AxisBox,
    /// Height of the layer bottom (world z), m.
    pub interface_height: Timeline,
    /// Upper-layer mass concentration, g/m^3.
    pub concentration: Timeline,
    /// Lower-layer concentration as a fraction of the upper layer's, 0..1.
    pub lower_layer_fraction: f64,
    /// x where the smoke enters (the fire-room end), m.
    pub front_source_x: f64,
    /// Speed of the front, m/s (> 0).
    pub front_speed_m_s: f64,
    /// Time the front leaves the source, s.
    pub front_start_time_s: f64,
    /// Air temperature, K.
    pub ambient_k: f64,
    /// Ceiling gas temperature at the source end, K.
    pub ceiling_temperature_source: Timeline,
    /// Ceiling gas temperature at the far end (the corridor's exit), K.
    pub ceiling_temperature_far: Timeline,
}

impl TwoZoneLayer {
    /// x of the far end (the end opposite the source).
    fn far_x(&self) -> f64 {
        if (self.front_source_x - self.region.hi.x).abs() <= (self.front_source_x - self.region.lo.x).abs() {
            self.region.lo.x
        } else {
            self.region.hi.x
        }
    }

    /// Position of the front at time `t`, m.
    pub fn front_x(&self, t: f64) -> f64 {
        let far = self.far_x();
        let travelled = (self.front_speed_m_s * (t - self.front_start_time_s)).max(0.0);
        let span = (far - self.front_source_x).abs();
        self.front_source_x + (far - self.front_source_x).signum() * travelled.min(span)
    }
}

#[derive(Clone, Copy, Debug)]
struct TwoZoneState {
    upper: AxisBox,
    lower: AxisBox,
    mass_upper: f64,
    mass_lower: f64,
    interface_z: f64,
    ceiling_z: f64,
    source_x: f64,
    far_x: f64,
    rise_source_k: f64,
    rise_far_k: f64,
    ambient_k: f64,
}

impl SmokeState for TwoZoneState {
    fn mass_concentration(&self, p: DVec3) -> f64 {
        if self.upper.contains(p) {
            self.mass_upper
        } else if self.lower.contains(p) {
            self.mass_lower
        } else {
            0.0
        }
    }

    fn gas_temperature(&self, p: DVec3) -> f64 {
        if !self.upper.contains(p) {
            return self.ambient_k;
        }
        let along = ((p.x - self.far_x) / (self.source_x - self.far_x)).clamp(0.0, 1.0);
        let rise = self.rise_far_k + (self.rise_source_k - self.rise_far_k) * along;
        let depth = self.ceiling_z - self.interface_z;
        let height = if depth > 0.0 {
            ((p.z - self.interface_z) / depth).clamp(0.0, 1.0)
        } else {
            1.0
        };
        self.ambient_k + rise * height
    }

    #[inline]
    fn mass_path(&self, from: DVec3, to: DVec3) -> f64 {
        let mut m = 0.0;
        if self.mass_upper > 0.0 {
            m += self.mass_upper * self.upper.chord_length(from, to);
        }
        if self.mass_lower > 0.0 {
            m += self.mass_lower * self.lower.chord_length(from, to);
        }
        m
    }

    fn for_each_segment(&self, from: DVec3, to: DVec3, visit: &mut dyn FnMut(MediumSegment)) {
        let mut pieces: [Option<MediumSegment>; 2] = [None, None];
        let zones = [
            (self.upper, self.mass_upper, None),
            (self.lower, self.mass_lower, Some(self.ambient_k)),
        ];
        for (k, (zone, mass, temperature_k)) in zones.into_iter().enumerate() {
            if mass > 0.0
                && let Some((s0, s1)) = zone.chord(from, to)
            {
                pieces[k] = Some(MediumSegment {
                    s_start: s0,
                    s_end: s1,
                    mass_concentration: mass,
                    temperature_k,
                });
            }
        }
        // At most two pieces: visit them in order along the segment, allocating nothing.
        match pieces {
            [Some(a), Some(b)] if b.s_start < a.s_start => {
                visit(b);
                visit(a);
            }
            [a, b] => {
                for piece in [a, b].into_iter().flatten() {
                    visit(piece);
                }
            }
        }
    }
}

impl SmokeField for TwoZoneLayer {
    fn at(&self, t: f64) -> Box<dyn SmokeState + '_> {
        let front = self.front_x(t);
        let (x_lo, x_hi) = if front <= self.front_source_x {
            (front, self.front_source_x)
        } else {
            (self.front_source_x, front)
        };
        let z_i = self
            .interface_height
            .value_at(t)
            .clamp(self.region.lo.z, self.region.hi.z);
        let upper = AxisBox::new(
            DVec3::new(x_lo, self.region.lo.y, z_i),
            DVec3::new(x_hi, self.region.hi.y, self.region.hi.z),
        );
        let lower = AxisBox::new(
            DVec3::new(x_lo, self.region.lo.y, self.region.lo.z),
            DVec3::new(x_hi, self.region.hi.y, z_i),
        );
        let mass_upper = self.concentration.value_at(t).max(0.0);
        Box::new(TwoZoneState {
            upper,
            lower,
            mass_upper,
            mass_lower: mass_upper * self.lower_layer_fraction,
            interface_z: z_i,
            ceiling_z: self.region.hi.z,
            source_x: self.front_source_x,
            far_x: self.far_x(),
            rise_source_k: self.ceiling_temperature_source.value_at(t) - self.ambient_k,
            rise_far_k: self.ceiling_temperature_far.value_at(t) - self.ambient_k,
            ambient_k: self.ambient_k,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hallway() -> TwoZoneLayer {
        TwoZoneLayer {
            region: AxisBox::new(DVec3::new(0.0, -0.75, 0.0), DVec3::new(7.3, 0.75, 2.44)),
            interface_height: Timeline::constant(1.44),
            concentration: Timeline::constant(0.2),
            lower_layer_fraction: 0.1,
            front_source_x: 7.3,
            front_speed_m_s: 0.1,
            front_start_time_s: 10.0,
            ambient_k: 293.15,
            ceiling_temperature_source: Timeline::constant(348.15),
            ceiling_temperature_far: Timeline::constant(323.15),
        }
    }

    /// Property: the front advances from the source at the given speed, stops at the far end,
    /// and bounds the smoke.
    #[test]
    fn front_advances_and_bounds_the_smoke() {
        let h = hallway();
        assert_eq!(h.front_x(0.0), 7.3);
        assert!((h.front_x(30.0) - 5.3).abs() < 1e-12);
        assert_eq!(h.front_x(1e6), 0.0);
        let s = h.at(30.0);
        assert_eq!(s.mass_concentration(DVec3::new(6.0, 0.0, 2.0)), 0.2);
        assert_eq!(s.mass_concentration(DVec3::new(5.0, 0.0, 2.0)), 0.0);
        assert!((s.mass_concentration(DVec3::new(6.0, 0.0, 1.0)) - 0.02).abs() < 1e-15);
    }

    /// Property: the mass path is exact for a segment crossing both zones and the front, and
    /// transmittance multiplies over splits.
    #[test]
    fn mass_path_exact_across_zones_and_front() {
        let h = hallway();
        let s = h.at(30.0); // front at x = 5.3
        let from = DVec3::new(0.0, 0.0, 0.44);
        let to = DVec3::new(7.0, 0.0, 2.44);
        // Parametrise: x = 7u, z = 0.44 + 2u. Front at u = 5.3/7; interface at u = 0.5.
        let length = (49.0_f64 + 4.0).sqrt();
        let u_front = 5.3 / 7.0;
        let expected = 0.2 * (1.0 - u_front) * length; // all beyond the front is above z = 1.44
        let m = s.mass_path(from, to);
        assert!((m / expected - 1.0).abs() < 1e-9, "{m} vs {expected}");
        let mid = from + (to - from) * 0.8;
        assert!((s.mass_path(from, mid) + s.mass_path(mid, to) - m).abs() < 1e-12);
        let mut total = 0.0;
        s.for_each_segment(from, to, &mut |seg| {
            total += seg.mass_concentration * (seg.s_end - seg.s_start)
        });
        assert!((total - m).abs() < 1e-12);
    }

    /// Property: temperature is ambient at the interface, hottest at the source ceiling.
    #[test]
    fn temperature_profile() {
        let h = hallway();
        let s = h.at(1e6);
        assert!((s.gas_temperature(DVec3::new(7.3, 0.0, 2.44)) - 348.15).abs() < 1e-9);
        assert!((s.gas_temperature(DVec3::new(0.0, 0.0, 2.44)) - 323.15).abs() < 1e-9);
        assert!((s.gas_temperature(DVec3::new(3.0, 0.0, 1.44)) - 293.15).abs() < 1e-9);
        assert_eq!(s.gas_temperature(DVec3::new(3.0, 0.0, 1.0)), 293.15);
    }
}
