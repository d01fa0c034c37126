//! The gravimetric filter sampler (section A.3.3.2): smoke drawn through a filter for a flow
//! time, weighed to give the mean mass concentration over that time.

use crate::smoke::Smoke;
use glam::DVec3;

/// A filter sampling the smoke at one point. `capture_efficiency` is the fraction of the
/// particulate mass the filter keeps (1 for an ideal filter; the seed suspects its 1-um
/// filters passed part of the sub-micron propane and wood soot, section A.5.1).
#[derive(Clone, Debug, PartialEq)]
pub struct GravimetricSampler {
    /// Sampling inlet, world frame.
    pub point: DVec3,
    /// Fraction of the particulate mass retained, 0..1.
    pub capture_efficiency: f64,
}

impl GravimetricSampler {
    /// The mean mass concentration (g/m^3) the filter reports for a flow from `start_s`
    /// lasting `duration_s`: the time average of the concentration at the inlet (trapezoid
    /// rule at 1 s, the DRX's sampling interval) times the capture efficiency.
    pub fn measure(&self, smoke: &Smoke, start_s: f64, duration_s: f64) -> f64 {
        let steps = duration_s.ceil().max(1.0) as usize;
        let dt = duration_s / steps as f64;
        let c = |t: f64| smoke.at(t).state.mass_concentration(self.point);
        let mut sum = 0.5 * (c(start_s) + c(start_s + duration_s));
        for k in 1..steps {
            sum += c(start_s + k as f64 * dt);
        }
        self.capture_efficiency * sum / steps as f64
    }
}
