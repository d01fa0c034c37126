//! The smoke-field interface: mass concentration and gas temperature at a point and time, and
//! exact mass paths along segments.

use super::{AxisBox, SmokeOptics, Turbulence, TurbulenceAt};
use glam::DVec3;

/// A piece of a segment over which the smoke's mass concentration is constant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MediumSegment {
    /// Start, m from the segment's origin.
    pub s_start: f64,
    /// End, m from the segment's origin.
    pub s_end: f64,
    /// Mass concentration over the piece, g/m^3.
    pub mass_concentration: f64,
    /// The gas temperature over the piece, K, when it is constant there; `None` when it
    /// varies (sample it with [`SmokeState::gas_temperature`]).
    pub temperature_k: Option<f64>,
}

/// A smoke field frozen at one time.
///
/// Fields are piecewise constant in mass concentration, so the mass path along any segment is
/// an exact sum over pieces; gas temperature may vary within a piece and is sampled with
/// [`SmokeState::gas_temperature`].
pub trait SmokeState: Send + Sync {
    /// Smoke mass concentration `M_s` at a point, g/m^3.
    fn mass_concentration(&self, point: DVec3) -> f64;
    /// Gas temperature at a point, K.
    fn gas_temperature(&self, point: DVec3) -> f64;
    /// The mass path `integral of M_s ds` along the segment, g/m^2, exact.
    fn mass_path(&self, from: DVec3, to: DVec3) -> f64;
    /// Visits the pieces of the segment that hold smoke, in order along it.
    fn for_each_segment(&self, from: DVec3, to: DVec3, visit: &mut dyn FnMut(MediumSegment));
}

/// A smoke field that evolves over time.
pub trait SmokeField: Send + Sync + std::fmt::Debug {
    /// The field frozen at time `t` (s), with the turbulent structure `turbulence` frozen at
    /// the same time on top of its mean (fields without structure ignore it).
    fn at_with<'a>(&'a self, t: f64, turbulence: Option<TurbulenceAt<'a>>) -> Box<dyn SmokeState + 'a>;

    /// The laminar field frozen at time `t` (s).
    fn at(&self, t: f64) -> Box<dyn SmokeState + '_> {
        self.at_with(t, None)
    }

    /// The region a turbulent structure must cover, if the field can carry one.
    fn bounds(&self) -> Option<AxisBox> {
        None
    }

    /// The field's mean flow velocity (what advects its structure), m/s.
    fn mean_velocity_m_s(&self) -> DVec3 {
        DVec3::ZERO
    }

    /// Draws the structures the field holds itself (a superposition's) from `seed`; nothing
    /// to do for a field without any.
    fn set_seed(&mut self, _seed: u64) {}
}

/// Clear air at a fixed temperature.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NoSmoke {
    /// Air temperature, K.
    pub ambient_k: f64,
}

impl SmokeState for NoSmoke {
    fn mass_concentration(&self, _: DVec3) -> f64 {
        0.0
    }
    fn gas_temperature(&self, _: DVec3) -> f64 {
        self.ambient_k
    }
    fn mass_path(&self, _: DVec3, _: DVec3) -> f64 {
        0.0
    }
    fn for_each_segment(&self, _: DVec3, _: DVec3, _: &mut dyn FnMut(MediumSegment)) {}
}

impl SmokeField for NoSmoke {
    fn at_with<'a>(&'a self, _: f64, _: Option<TurbulenceAt<'a>>) -> Box<dyn SmokeState + 'a> {
        Box::new(*self)
    }
}

/// A smoke: a field, the optics of its particulate, and optionally a turbulent structure on
/// top of the field's mean (laminar without one).
#[derive(Debug)]
pub struct Smoke {
    /// Where the smoke is and how hot (its mean).
    pub field: Box<dyn SmokeField>,
    /// How its particulate extinguishes light by wavelength.
    pub optics: SmokeOptics,
    /// The turbulent structure, `None` for a laminar smoke.
    pub structure: Option<Turbulence>,
}

impl Smoke {
    /// A laminar smoke.
    pub fn laminar(field: Box<dyn SmokeField>, optics: SmokeOptics) -> Self {
        Self {
            field,
            optics,
            structure: None,
        }
    }

    /// The smoke frozen at time `t`.
    pub fn at(&self, t: f64) -> SmokeSnapshot<'_> {
        SmokeSnapshot {
            state: self.field.at_with(t, self.structure.as_ref().map(|s| s.at(t))),
            optics: &self.optics,
        }
    }

    /// Draws the turbulent structure from `seed` (the experiment's seed); nothing to do for a
    /// laminar smoke.
    pub fn set_seed(&mut self, seed: u64) {
        if let Some(s) = &mut self.structure {
            s.set_seed(seed);
        }
        self.field.set_seed(seed);
    }
}

/// A smoke at one time, with the optical quantities sensors need.
pub struct SmokeSnapshot<'a> {
    /// The field's state.
    pub state: Box<dyn SmokeState + 'a>,
    /// The particulate's optics.
    pub optics: &'a SmokeOptics,
}

impl SmokeSnapshot<'_> {
    /// Optical depth `tau` along the segment at a wavelength (exact; seed eq. 31 generalised
    /// to a varying medium).
    #[inline]
    pub fn optical_depth(&self, from: DVec3, to: DVec3, wavelength_um: f64) -> f64 {
        self.optics.mass_extinction(wavelength_um) * self.state.mass_path(from, to)
    }

    /// Transmittance `exp(-tau)` along the segment (Beer-Lambert, eq. 25).
    #[inline]
    pub fn transmittance(&self, from: DVec3, to: DVec3, wavelength_um: f64) -> f64 {
        (-self.optical_depth(from, to, wavelength_um)).exp()
    }

    /// Extinction coefficient at a point, 1/m.
    pub fn extinction(&self, point: DVec3, wavelength_um: f64) -> f64 {
        self.optics.mass_extinction(wavelength_um) * self.state.mass_concentration(point)
    }

    /// Absorption coefficient at a point, 1/m.
    pub fn absorption(&self, point: DVec3, wavelength_um: f64) -> f64 {
        self.optics.mass_absorption(wavelength_um) * self.state.mass_concentration(point)
    }

    /// Scattering coefficient at a point, 1/m.
    pub fn scattering(&self, point: DVec3, wavelength_um: f64) -> f64 {
        self.optics.mass_scattering(wavelength_um) * self.state.mass_concentration(point)
    }

    /// Gas temperature at a point, K.
    pub fn gas_temperature(&self, point: DVec3) -> f64 {
        self.state.gas_temperature(point)
    }
}

/// The mass path of `state` from `from` to `to` by midpoint integration of the point
/// concentration over `n` steps (a reference for the exact sums, in tests).
#[cfg(test)]
pub(crate) fn numeric_mass_path(state: &dyn SmokeState, from: DVec3, to: DVec3, n: usize) -> f64 {
    let len = from.distance(to);
    let step = len / n as f64;
    let dir = (to - from) / len;
    (0..n)
        .map(|k| state.mass_concentration(from + dir * ((k as f64 + 0.5) * step)) * step)
        .sum()
}
