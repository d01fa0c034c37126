//! A uniform smoke layer: one box of constant concentration and temperature (the small-scale
//! apparatus of section 2.2.1).

use super::{AxisBox, MediumSegment, SmokeField, SmokeState};
use crate::Timeline;
use glam::DVec3;

/// A box of smoke whose concentration and temperature follow timelines and are uniform
/// inside it; clear air at ambient temperature outside.
#[derive(Clone, Debug, PartialEq)]
pub struct UniformLayer {
    /// The region the layer fills.
    pub region: AxisBox,
    /// Mass concentration history, g/m^3.
    pub concentration: Timeline,
    /// Gas temperature history inside the layer, K.
    pub temperature: Timeline,
    /// Air temperature outside the layer, K.
    pub ambient_k: f64,
}

#[derive(Clone, Copy, Debug)]
struct UniformLayerState {
    region: AxisBox,
    mass: f64,
    temperature_k: f64,
    ambient_k: f64,
}

impl SmokeState for UniformLayerState {
    fn mass_concentration(&self, point: DVec3) -> f64 {
        if self.region.contains(point) {
            self.mass
        } else {
            0.0
        }
    }
    fn gas_temperature(&self, point: DVec3) -> f64 {
        if self.region.contains(point) {
            self.temperature_k
        } else {
            self.ambient_k
        }
    }
    #[inline]
    fn mass_path(&self, from: DVec3, to: DVec3) -> f64 {
        if self.mass == 0.0 {
            return 0.0;
        }
        self.mass * self.region.chord_length(from, to)
    }
    fn for_each_segment(&self, from: DVec3, to: DVec3, visit: &mut dyn FnMut(MediumSegment)) {
        if self.mass > 0.0
            && let Some((s0, s1)) = self.region.chord(from, to)
        {
            visit(MediumSegment {
                s_start: s0,
                s_end: s1,
                mass_concentration: self.mass,
                temperature_k: Some(self.temperature_k),
            });
        }
    }
}

impl SmokeField for UniformLayer {
    fn at(&self, t: f64) -> Box<dyn SmokeState + '_> {
        Box::new(UniformLayerState {
            region: self.region,
            mass: self.concentration.value_at(t).max(0.0),
            temperature_k: self.temperature.value_at(t),
            ambient_k: self.ambient_k,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layer(mass: f64) -> UniformLayer {
        UniformLayer {
            region: AxisBox::new(DVec3::new(-0.61, -0.61, 0.53), DVec3::new(0.61, 0.61, 1.83)),
            concentration: Timeline::constant(mass),
            temperature: Timeline::constant(330.0),
            ambient_k: 293.15,
        }
    }

    /// Property: optical depth through the layer equals the analytic chord length times beta
    /// to 1e-9 relative, for vertical and slanted rays.
    #[test]
    fn mass_path_equals_analytic_chord() {
        let l = layer(0.47);
        let s = l.at(0.0);
        // Vertical ray from below through the whole 1.3 m layer.
        let m = s.mass_path(DVec3::new(0.0, 0.0, 0.2), DVec3::new(0.0, 0.0, 3.0));
        assert!((m / (0.47 * 1.3) - 1.0).abs() < 1e-9);
        // Slanted at 30 degrees from vertical, staying inside the box in x, y.
        let dir = DVec3::new(0.5, 0.0, 3f64.sqrt() / 2.0);
        let from = DVec3::new(-0.3, 0.0, 0.53);
        let to = from + dir * (1.3 / dir.z);
        let m = s.mass_path(from, to);
        let chord = 1.3 / (3f64.sqrt() / 2.0);
        assert!((m / (0.47 * chord) - 1.0).abs() < 1e-9, "{m}");
        // Partial: the segment ends half way up the layer.
        let m = s.mass_path(DVec3::new(0.0, 0.0, 0.0), DVec3::new(0.0, 0.0, 1.18));
        assert!((m / (0.47 * 0.65) - 1.0).abs() < 1e-9);
    }

    /// Property: transmittance is multiplicative over split segments.
    #[test]
    fn transmittance_multiplies_over_splits() {
        let l = layer(0.3);
        let s = l.at(0.0);
        let (a, c) = (DVec3::new(-1.0, 0.2, 0.1), DVec3::new(0.5, -0.3, 2.5));
        let k = 9.0;
        let t = |p: DVec3, q: DVec3| (-k * s.mass_path(p, q)).exp();
        for f in [0.1, 0.37, 0.5, 0.93] {
            let mid = a + (c - a) * f;
            assert!((t(a, c) - t(a, mid) * t(mid, c)).abs() < 1e-12);
        }
    }
}
