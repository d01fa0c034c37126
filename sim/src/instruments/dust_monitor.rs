//! An aerosol photometer like the TSI DustTrak DRX (section A.3.3.4).

use crate::smoke::SmokeSnapshot;
use glam::DVec3;

/// A reading of the photometer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DustReading {
    /// Reported mass concentration, g/m^3 (clipped at the instrument maximum).
    pub mass_g_m3: f64,
    /// True when the instrument is at its maximum and the reading is not useful.
    pub saturated: bool,
}

/// A photometer at one point: reports `response` times the local mass concentration, up to
/// `max_g_m3` (150 mg/m^3 for the DRX, which the latex foam smoke exceeded).
#[derive(Clone, Debug, PartialEq)]
pub struct DustMonitor {
    /// Inlet, world frame.
    pub point: DVec3,
    /// Ratio of reported to true mass concentration (1 for an ideal instrument).
    pub response: f64,
    /// Instrument maximum, g/m^3.
    pub max_g_m3: f64,
}

impl DustMonitor {
    /// One reading of the smoke at this time.
    pub fn measure(&self, smoke: &SmokeSnapshot) -> DustReading {
        let m = self.response * smoke.state.mass_concentration(self.point);
        DustReading {
            mass_g_m3: m.min(self.max_g_m3),
            saturated: m >= self.max_g_m3,
        }
    }
}
