//! LIDAR device parameters and presets.

/// Which echoes a device reports per beam.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EchoSelection {
    /// The strongest echo only (single-echo devices).
    Strongest,
    /// Up to `max_echoes`, nearest first.
    Nearest,
}

/// Full divergence of the UTM-30LX's beam, degrees (along, across the scan). Assumed: no
/// datasheet or published value was found; taken equal to the scan's angular step, so
/// neighbouring footprints just touch (a round spot).
pub const UTM30LX_DIVERGENCE_DEG: [f64; 2] = [0.25, 0.25];

/// Full divergence of one IBEO Lux layer's beam, degrees (along, across the scan): 0.08 x
/// 0.784, the beam width and height of the Ibeo LUX 2010 profile of the openMSL
/// reflection-based lidar object model (TU Darmstadt); not checked against ibeo's datasheet.
pub const IBEO_LUX_DIVERGENCE_DEG: [f64; 2] = [0.08, 0.784];

/// A LIDAR's optics, receiver and scan pattern.
///
/// Receiver model: the waveform is in relative power units in which a Lambertian target of
/// reflectivity 1 at 1 m, normal incidence, peaks at `1 / pi`. Echoes are local maxima above
/// `detection_threshold` (a multiple of the receiver noise, `noise_std`). Intensity in sensor
/// units is `intensity_scale * (P / P_ref)^intensity_exponent` with `P_ref` that reference
/// target (a compressive receiver gain stage; the exponent below 1 reproduces the narrow span
/// of intensities a hallway gives, appendix G), clipped at `intensity_max`.
#[derive(Clone, Debug, PartialEq)]
pub struct LidarModel {
    /// Device name.
    pub name: String,
    /// Horizontal field of view, degrees (centred on the device's +x).
    pub fov_deg: f64,
    /// Angular step between beams, degrees.
    pub step_deg: f64,
    /// Elevations of the scan layers, degrees.
    pub layers_deg: Vec<f64>,
    /// Scans per second.
    pub scan_hz: f64,
    /// Echoes reported per beam at most.
    pub max_echoes: usize,
    /// Which echoes are reported.
    pub selection: EchoSelection,
    /// Largest range reported, m.
    pub max_range_m: f64,
    /// Half-power width of the laser pulse, s (the pulse is `sin^2` over twice this).
    pub pulse_half_width_s: f64,
    /// Below this range the receiver does not see the beam (bistatic overlap 0), m.
    pub blind_range_m: f64,
    /// Range from which the overlap is complete, m.
    pub full_overlap_m: f64,
    /// Receiver noise (standard deviation of the waveform), relative power.
    pub noise_std: f64,
    /// Detection threshold as a multiple of `noise_std`.
    pub threshold_sigmas: f64,
    /// Standard deviation of the range noise, m (8.8 mm, section 4.2.4.3.1).
    pub range_noise_m: f64,
    /// Intensity of the reference target, sensor units.
    pub intensity_scale: f64,
    /// Exponent of the receiver's compressive gain.
    pub intensity_exponent: f64,
    /// Largest intensity reported.
    pub intensity_max: f64,
    /// Relative standard deviation of intensity (speckle).
    pub intensity_noise: f64,
    /// Full divergence angles of the beam, degrees: along the scan (horizontal) and across it
    /// (vertical). The footprint is taken as a top-hat ellipse of these angles.
    pub divergence_deg: [f64; 2],
    /// Sub-rays sampling the footprint: a centred hexagonal number (1, 7, 19, 37, 61, ...;
    /// 1 is the beam's axis alone).
    pub sub_rays: usize,
}

/// The golden angle, rad: the turn between successive rings of the footprint's cells.
const GOLDEN_ANGLE: f64 = 2.399_963_229_728_653;

/// Whether `n` is a centred hexagonal number `1 + 3 m (m + 1)` (the sub-ray counts the
/// footprint's rings give).
pub fn is_hexagonal_count(n: usize) -> bool {
    (0..=64).any(|m| 1 + 3 * m * (m + 1) == n)
}

/// The sub-rays of a top-hat elliptical footprint of full angles `divergence_deg` sampled by
/// `n` equal-area cells (a centred hexagonal number; others are rounded down to one): `(d
/// azimuth, d elevation, share)` in radians, shares summing to 1. A centre disc and `m` rings
/// of `6 j` cells each (ring j), every cell of area `1 / n` of the ellipse, each sub-ray at its
/// cell's radial centroid and mid-angle, ring j turned by j golden angles (so no ring lines
/// its cells up with a scene's axis-aligned edges).
///
/// ```
/// let cells = sim::lidar::footprint_offsets([0.6, 0.6], 7);
/// assert_eq!(cells.len(), 7);
/// assert!((cells.iter().map(|c| c.2).sum::<f64>() - 1.0).abs() < 1e-12);
/// assert_eq!((cells[0].0, cells[0].1), (0.0, 0.0));
/// ```
pub fn footprint_offsets(divergence_deg: [f64; 2], n: usize) -> Vec<(f64, f64, f64)> {
    let rings = (0..=64usize)
        .take_while(|m| 3 * m * (m + 1) < n.max(1))
        .last()
        .unwrap_or(0);
    let count = 1 + 3 * rings * (rings + 1);
    let (half_h, half_v) = (
        0.5 * divergence_deg[0].to_radians(),
        0.5 * divergence_deg[1].to_radians(),
    );
    if rings == 0 || half_h <= 0.0 && half_v <= 0.0 {
        return vec![(0.0, 0.0, 1.0)];
    }
    let share = 1.0 / count as f64;
    let radius = |j: usize| ((1 + 3 * j * (j + 1)) as f64 / count as f64).sqrt();
    let mut out = Vec::with_capacity(count);
    out.push((0.0, 0.0, share));
    for j in 1..=rings {
        let (r0, r1) = (radius(j - 1), radius(j));
        let centroid = 2.0 / 3.0 * (r1.powi(3) - r0.powi(3)) / (r1 * r1 - r0 * r0);
        let cells = 6 * j;
        for i in 0..cells {
            let angle = std::f64::consts::TAU * i as f64 / cells as f64 + j as f64 * GOLDEN_ANGLE;
            out.push((
                centroid * angle.cos() * half_h,
                centroid * angle.sin() * half_v,
                share,
            ));
        }
    }
    out
}

impl LidarModel {
    /// The receiver's detection threshold, relative power.
    pub fn threshold(&self) -> f64 {
        self.noise_std * self.threshold_sigmas
    }

    /// Beam azimuths of one scan, radians, from `-fov/2` to `+fov/2`.
    pub fn azimuths(&self) -> Vec<f64> {
        let n = (self.fov_deg / self.step_deg).round() as usize + 1;
        (0..n)
            .map(|k| (-0.5 * self.fov_deg + k as f64 * self.step_deg).to_radians())
            .collect()
    }

    /// A preset by name: `utm30lx` (Hokuyo UTM-30LX: 270 deg, 0.25 deg, 40 Hz, single echo,
    /// 30 m), `utm30lx_ew` (the multi-echo UTM-30LX-EW, up to 3 echoes), `ibeo_lux` (IBEO Lux:
    /// 110 deg at 0.25 deg, 4 layers 0.8 deg apart, 12.5 Hz, 3 echoes, 200 m). Pulse half-power
    /// width 3 ns (0.45 m FWHM in range); receiver noise set so a white target (0.9) is
    /// detected to 30 m and a 10% one to about 10 m (the UTM-30LX range specifications), and
    /// for the IBEO Lux so a 10% target is detected to 50 m (its datasheet's range at 10%
    /// remission). The scenario builder replaces both by the constants table's
    /// `lidar.<family>.noise_std`.
    pub fn preset(name: &str) -> Option<Self> {
        let hokuyo = LidarModel {
            name: name.to_string(),
            fov_deg: 270.0,
            step_deg: 0.25,
            layers_deg: vec![0.0],
            scan_hz: 40.0,
            max_echoes: 1,
            selection: EchoSelection::Strongest,
            max_range_m: 30.0,
            pulse_half_width_s: 3.0e-9,
            blind_range_m: 0.05,
            full_overlap_m: 0.5,
            noise_std: 6.0e-5,
            threshold_sigmas: 5.0,
            range_noise_m: 0.0088,
            intensity_scale: 3000.0,
            intensity_exponent: 0.5,
            intensity_max: 10000.0,
            intensity_noise: 0.03,
            divergence_deg: UTM30LX_DIVERGENCE_DEG,
            sub_rays: 7,
        };
        Some(match name {
            "utm30lx" => hokuyo,
            "utm30lx_ew" => LidarModel {
                max_echoes: 3,
                selection: EchoSelection::Nearest,
                ..hokuyo
            },
            "ibeo_lux" => LidarModel {
                fov_deg: 110.0,
                layers_deg: vec![-1.2, -0.4, 0.4, 1.2],
                scan_hz: 12.5,
                max_echoes: 3,
                selection: EchoSelection::Nearest,
                max_range_m: 200.0,
                noise_std: 2.5e-6,
                full_overlap_m: 1.0,
                divergence_deg: IBEO_LUX_DIVERGENCE_DEG,
                ..hokuyo
            },
            _ => return None,
        })
    }

    /// Names of the presets.
    pub fn preset_names() -> &'static [&'static str] {
        &["utm30lx", "utm30lx_ew", "ibeo_lux"]
    }
}
