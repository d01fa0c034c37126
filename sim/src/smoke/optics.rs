//! Optical properties of smoke particulate by wavelength (appendix A, DESIGN.md physics).

use crate::SimError;

/// Wavelengths of the sensors, micrometres.
pub mod wavelengths {
    /// HeNe laser of the laser extinction system.
    pub const HENE_UM: f64 = 0.6328;
    /// LIDAR (Hokuyo, IBEO).
    pub const LIDAR_UM: f64 = 0.905;
    /// Kinect structured-light projector.
    pub const KINECT_UM: f64 = 0.830;
    /// Centre of the visible band used for visual cameras.
    pub const VISIBLE_UM: f64 = 0.55;
    /// Centre of the 8-14 um LWIR band.
    pub const LWIR_UM: f64 = 11.0;
    /// 26 GHz radar (c / f).
    pub const RADAR_26GHZ_UM: f64 = 299_792_458.0 / 26.0e9 * 1e6;
}

/// The fuels of the seed's smoke characterisation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SmokeKind {
    /// Latex foam: dense, sooty, low temperature.
    Latex,
    /// Propane: light, small primary particles, hot.
    Propane,
    /// Wood crib.
    Wood,
}

impl SmokeKind {
    /// Parses `latex`, `propane` or `wood`.
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "latex" => Some(Self::Latex),
            "propane" => Some(Self::Propane),
            "wood" => Some(Self::Wood),
            _ => None,
        }
    }

    /// The name used in files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Latex => "latex",
            Self::Propane => "propane",
            Self::Wood => "wood",
        }
    }

    /// Mass-specific extinction at 632.8 nm the seed found consistent (section A.5.2):
    /// 9 m^2/g for latex foam and wood, 6.5 m^2/g for propane.
    pub fn sigma_s_m2_per_g(self) -> f64 {
        match self {
            Self::Latex | Self::Wood => 9.0,
            Self::Propane => 6.5,
        }
    }
}

/// How a smoke's particulate extinguishes light at every wavelength.
///
/// Extinction is `beta(lambda) = sigma_s * M_s * (lambda / lambda_ref)^(-alpha)` (seed eq. 28-29
/// at the reference, a power law beyond it), split into scattering `omega * beta` and
/// absorption `(1 - omega) * beta` (eq. 26) by a single-scattering albedo `omega(lambda)`
/// interpolated in log-wavelength.
///
/// Defaults and sources: `alpha = 1.2`, inside the 0.95-1.3 range that extrapolates flaming
/// soot's 8.7 m^2/g at 632.8 nm (Mulholland and Croarkin) to the 0.24-0.63 m^2/g reported
/// near 10 um, and above the 1.09 that the seed's chapter 2 observation needs (1 m visible
/// visibility giving more than 20 m LWIR visibility). Albedo 0.2 at 0.4 um, 0.15 at 632.8 nm
/// and 905 nm (about 15% of soot extinction is scattering in the red and near infrared),
/// 0.01 in the LWIR, where soot is a Rayleigh absorber.
///
/// ```
/// use sim::smoke::{SmokeOptics, SmokeKind, wavelengths};
/// let optics = SmokeOptics::for_kind(SmokeKind::Latex);
/// assert_eq!(optics.mass_extinction(wavelengths::HENE_UM), 9.0);
/// // 1 m visibility in the visible is over 20 m in the LWIR.
/// let ratio = optics.mass_extinction(wavelengths::HENE_UM) / optics.mass_extinction(10.0);
/// assert!(ratio > 20.0);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct SmokeOptics {
    /// Mass-specific extinction coefficient at the reference wavelength, m^2/g (seed `sigma_s`).
    pub sigma_s_m2_per_g: f64,
    /// Reference wavelength, um (632.8 nm, the HeNe laser).
    pub reference_wavelength_um: f64,
    /// Angstrom exponent of the extinction power law.
    pub angstrom_exponent: f64,
    /// Single-scattering albedo at wavelengths (um), increasing wavelengths.
    pub albedo_table: Vec<(f64, f64)>,
}

impl SmokeOptics {
    /// The default optics for a fuel.
    pub fn for_kind(kind: SmokeKind) -> Self {
        Self::new(kind.sigma_s_m2_per_g(), 1.2, Self::default_albedo_table())
            .unwrap_or_else(|_| unreachable!("default smoke optics are valid"))
    }

    /// The default albedo table (see the type's documentation for the sources).
    pub fn default_albedo_table() -> Vec<(f64, f64)> {
        vec![
            (0.4, 0.2),
            (0.6328, 0.15),
            (0.905, 0.15),
            (8.0, 0.01),
            (1.0e5, 0.0),
        ]
    }

    /// Validated optics with the 632.8 nm reference wavelength.
    pub fn new(
        sigma_s_m2_per_g: f64,
        angstrom_exponent: f64,
        albedo_table: Vec<(f64, f64)>,
    ) -> Result<Self, SimError> {
        crate::error::check_positive("sigma_s_m2_per_g", sigma_s_m2_per_g)?;
        crate::error::check_non_negative("angstrom_exponent", angstrom_exponent)?;
        if albedo_table.is_empty() {
            return Err(SimError::invalid(
                "albedo_table",
                "[]",
                "needs at least one point",
            ));
        }
        for (k, &(l, w)) in albedo_table.iter().enumerate() {
            crate::error::check_positive(&format!("albedo_table[{k}].wavelength_um"), l)?;
            crate::error::check_unit_interval(&format!("albedo_table[{k}].albedo"), w)?;
            if k > 0 && l <= albedo_table[k - 1].0 {
                return Err(SimError::invalid(
                    format!("albedo_table[{k}].wavelength_um"),
                    l,
                    "wavelengths must increase",
                ));
            }
        }
        Ok(Self {
            sigma_s_m2_per_g,
            reference_wavelength_um: wavelengths::HENE_UM,
            angstrom_exponent,
            albedo_table,
        })
    }

    /// Mass-specific extinction at `wavelength_um`, m^2/g.
    #[inline]
    pub fn mass_extinction(&self, wavelength_um: f64) -> f64 {
        if wavelength_um == self.reference_wavelength_um {
            return self.sigma_s_m2_per_g;
        }
        self.sigma_s_m2_per_g * (wavelength_um / self.reference_wavelength_um).powf(-self.angstrom_exponent)
    }

    /// Single-scattering albedo at `wavelength_um`.
    pub fn albedo(&self, wavelength_um: f64) -> f64 {
        let t = &self.albedo_table;
        if wavelength_um <= t[0].0 {
            return t[0].1;
        }
        if wavelength_um >= t[t.len() - 1].0 {
            return t[t.len() - 1].1;
        }
        let i = t.partition_point(|p| p.0 <= wavelength_um);
        let (l0, w0) = t[i - 1];
        let (l1, w1) = t[i];
        let f = (wavelength_um.ln() - l0.ln()) / (l1.ln() - l0.ln());
        w0 + (w1 - w0) * f
    }

    /// Mass-specific absorption at `wavelength_um`, m^2/g (the `kappa` part of eq. 26).
    pub fn mass_absorption(&self, wavelength_um: f64) -> f64 {
        (1.0 - self.albedo(wavelength_um)) * self.mass_extinction(wavelength_um)
    }

    /// Mass-specific scattering at `wavelength_um`, m^2/g (the `sigma` part of eq. 26).
    pub fn mass_scattering(&self, wavelength_um: f64) -> f64 {
        self.albedo(wavelength_um) * self.mass_extinction(wavelength_um)
    }
}
