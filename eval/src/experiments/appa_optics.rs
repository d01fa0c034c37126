//! The smokes' optics by wavelength, as the particle model gives them (part of `appA-smoke`):
//! mass extinction, single-scattering albedo and lidar ratio from 0.4 to 14 um for each fuel,
//! with the band spanned by the built-in refractive-index sets and the measured range of
//! primary-particle diameters; the visible-to-LWIR extinction ratio behind the seed's
//! chapter 2 claim.

use crate::EvalError;
use crate::figures::{Panel, Series, line_chart};
use crate::output::ExperimentOutput;
use crate::summary::format_number;
use sim::radiometry::Band;
use sim::smoke::{FractalAggregates, SmokeOptics, SootIndexSet, wavelengths};

/// Primary diameters bounding the band: 30-47 nm, overfire soot of gaseous fuels (U. O. Koylu
/// and G. M. Faeth, Combust. Flame 89, 140-156 (1992)).
const PRIMARY_DIAMETER_BAND_NM: [f64; 2] = [30.0, 47.0];

/// Temperature weighting the LWIR band averages (the scene's ambient), K.
const LWIR_WEIGHT_K: f64 = 293.15;

/// The optics of one smoke and its variants across the band.
struct FuelOptics<'a> {
    name: &'a str,
    optics: &'a SmokeOptics,
    variants: Vec<SmokeOptics>,
}

impl FuelOptics<'_> {
    /// (central, low, high) of `f` over the smoke and its variants.
    fn band(&self, f: impl Fn(&SmokeOptics) -> f64) -> (f64, f64, f64) {
        let central = f(self.optics);
        let (lo, hi) = self
            .variants
            .iter()
            .map(&f)
            .fold((central, central), |(lo, hi), v| (lo.min(v), hi.max(v)));
        (central, lo, hi)
    }
}

fn visible_over_lwir(o: &SmokeOptics) -> f64 {
    o.mass_extinction(wavelengths::HENE_UM) / o.band_mass_extinction(Band::TAU_A35, LWIR_WEIGHT_K)
}

/// One summary row: metric, ours, seed, unit, note.
pub(super) type Row = (String, Option<f64>, Option<f64>, &'static str, String);

/// Writes `optics_spectra.csv` and `.png` for `smokes` (name and optics) and returns their
/// summary rows.
pub(super) fn write_optics(
    smokes: &[(&str, &SmokeOptics)],
    out: &ExperimentOutput,
) -> Result<Vec<Row>, EvalError> {
    let fuels = fuel_optics(smokes)?;
    let grid = wavelength_grid();
    write_spectra(&fuels, &grid, out)?;
    draw_spectra(&fuels, &grid, out)?;
    Ok(fuels.iter().flat_map(summary_rows).collect())
}

/// Each fuel's optics with its variants over the refractive-index sets and the primary
/// diameter band.
fn fuel_optics<'a>(smokes: &[(&'a str, &'a SmokeOptics)]) -> Result<Vec<FuelOptics<'a>>, EvalError> {
    smokes
        .iter()
        .map(|(name, optics)| {
            let mut variants = Vec::new();
            for index in SootIndexSet::ALL {
                for d in PRIMARY_DIAMETER_BAND_NM {
                    let aggregates = FractalAggregates {
                        primary_diameter_nm: d,
                        ..optics.aggregates
                    };
                    variants.push(SmokeOptics::from_particles(
                        optics.sigma_s_m2_per_g,
                        index,
                        aggregates,
                    )?);
                }
            }
            Ok(FuelOptics {
                name,
                optics,
                variants,
            })
        })
        .collect::<Result<_, sim::SimError>>()
        .map_err(|e| EvalError::Usage(format!("smoke optics: {e}")))
}

/// 120 wavelengths from 0.4 to 14 um, evenly spaced in their logarithm.
fn wavelength_grid() -> Vec<f64> {
    let n = 120;
    (0..n)
        .map(|i| (0.4f64.ln() + (14.0f64.ln() - 0.4f64.ln()) * i as f64 / (n - 1) as f64).exp())
        .collect()
}

/// `optics_spectra.csv`: each fuel's mass extinction, albedo and lidar ratio with their bands.
fn write_spectra(fuels: &[FuelOptics], grid: &[f64], out: &ExperimentOutput) -> Result<(), EvalError> {
    let mut rows = Vec::new();
    for f in fuels {
        for &l in grid {
            let (e, e_lo, e_hi) = f.band(|o| o.mass_extinction(l));
            let (a, a_lo, a_hi) = f.band(|o| o.albedo(l));
            let (s, s_lo, s_hi) = f.band(|o| o.lidar_ratio_sr(l));
            rows.push(vec![
                f.name.to_string(),
                format_number(l),
                format_number(e),
                format_number(e_lo),
                format_number(e_hi),
                format_number(a),
                format_number(a_lo),
                format_number(a_hi),
                format_number(s),
                format_number(s_lo),
                format_number(s_hi),
                format_number(f.optics.model_mass_extinction(l)),
            ]);
        }
    }
    out.write_text_csv(
        "optics_spectra.csv",
        &[
            "fuel",
            "wavelength_um",
            "mass_extinction_m2_g",
            "mass_extinction_low_m2_g",
            "mass_extinction_high_m2_g",
            "albedo",
            "albedo_low",
            "albedo_high",
            "lidar_ratio_sr",
            "lidar_ratio_low_sr",
            "lidar_ratio_high_sr",
            "model_mass_extinction_m2_g",
        ],
        &rows,
    )
}

/// Figure `optics_spectra.png`: the three spectra with their bands.
fn draw_spectra(fuels: &[FuelOptics], grid: &[f64], out: &ExperimentOutput) -> Result<(), EvalError> {
    // Fuels with identical particles share one curve (latex foam and wood do by default).
    let mut groups: Vec<(String, &FuelOptics)> = Vec::new();
    for f in fuels {
        match groups.iter_mut().find(|(_, g)| g.optics == f.optics) {
            Some((name, _)) => *name = format!("{name}, {}", f.name),
            None => groups.push((f.name.to_string(), f)),
        }
    }
    let series = |pick: &dyn Fn(&SmokeOptics, f64) -> f64| -> Vec<Series> {
        let mut out = Vec::new();
        for (k, (name, f)) in groups.iter().enumerate() {
            out.push(Series {
                name: name.clone(),
                points: grid.iter().map(|&l| (l, pick(f.optics, l))).collect(),
                color: k,
                ..Default::default()
            });
            for (side, name) in [(0, format!("{name}: band")), (1, String::new())] {
                out.push(Series {
                    name: if side == 0 { name } else { String::new() },
                    points: grid
                        .iter()
                        .map(|&l| {
                            let (_, lo, hi) = f.band(|o| pick(o, l));
                            (l, if side == 0 { lo } else { hi })
                        })
                        .collect(),
                    color: k,
                    thin: true,
                    ..Default::default()
                });
            }
        }
        out
    };
    line_chart(
        &out.path("optics_spectra.png"),
        &[
            Panel {
                title: "(a) mass extinction, scaled to the seed's sigma_s at 632.8 nm".into(),
                x_label: "wavelength [um]".into(),
                y_label: "mass extinction [m^2/g]".into(),
                series: series(&|o, l| o.mass_extinction(l)),
                x_log: true,
                y_log: true,
                ..Default::default()
            },
            Panel {
                title: "(b) single-scattering albedo (RDG-FA)".into(),
                x_label: "wavelength [um]".into(),
                y_label: "albedo".into(),
                series: series(&|o, l| o.albedo(l)),
                x_log: true,
                ..Default::default()
            },
            Panel {
                title: "(c) lidar ratio, extinction over backscatter (RDG-FA)".into(),
                x_label:
                    "wavelength [um]; thin lines: the band over the refractive-index sets and d_p 30-47 nm"
                        .into(),
                y_label: "lidar ratio [sr]".into(),
                series: series(&|o, l| o.lidar_ratio_sr(l)),
                x_log: true,
                y_log: true,
                // Room above the curves for the legend.
                y_range: Some((80.0, 1.0e5)),
                ..Default::default()
            },
        ],
        3,
        1,
        (1000, 1350),
    )
}

/// A fuel's summary rows: the visible/LWIR extinction ratio, albedo, lidar ratio, spectral
/// exponents and RDG-FA's own magnitude.
fn summary_rows(f: &FuelOptics) -> Vec<Row> {
    let mut summary: Vec<Row> = Vec::new();
    let range = |lo: f64, hi: f64| format!("band {}-{}", format_number(lo), format_number(hi));
    let name = f.name;
    let (r, lo, hi) = f.band(visible_over_lwir);
    summary.push((
        format!("{name}.extinction_ratio.visible_over_lwir"),
        Some(r),
        (name == "latex").then_some(20.0),
        "",
        format!(
            "mass extinction at 632.8 nm over the 8-14 um band's (Planck-weighted at 20 C): the LWIR visibility \
             when the visible one is 1 m; {}{}",
            range(lo, hi),
            if name == "latex" {
                "; seed: above 20 (section 2.4: 1 m visible visibility gives more than 20 m in the far infrared)"
            } else {
                ""
            }
        ),
    ));
    let (a, lo, hi) = f.band(|o| o.albedo(wavelengths::HENE_UM));
    summary.push((
        format!("{name}.albedo.hene"),
        Some(a),
        None,
        "",
        format!(
            "single-scattering albedo at 632.8 nm; {}; measured: scattering about 15% of soot extinction at \
             632 nm (Widmann et al. 2005), 0.18-0.29 at 514.5 nm for overfire soot (Koylu and Faeth 1994)",
            range(lo, hi)
        ),
    ));
    let (s, lo, hi) = f.band(|o| o.lidar_ratio_sr(wavelengths::LIDAR_UM));
    summary.push((
        format!("{name}.lidar_ratio_sr.905nm"),
        Some(s),
        None,
        "sr",
        format!(
            "extinction over backscatter at 905 nm for fresh, uncoated soot aggregates; {}; aged, coated \
             wildfire smoke measures 65-95 sr at 532-1064 nm (Haarig et al. 2018); the previous constant was 80",
            range(lo, hi)
        ),
    ));
    let (x, lo, hi) = f.band(|o| o.spectral_exponent(wavelengths::HENE_UM, 5.0));
    summary.push((
        format!("{name}.spectral_exponent.hene_to_5um"),
        Some(x),
        None,
        "",
        format!(
            "effective power-law exponent of mass extinction from 632.8 nm to 5 um; {}; measured for overfire \
             soot over 0.2-5.2 um: 0.83 (Koylu and Faeth 1996)",
            range(lo, hi)
        ),
    ));
    let (x, lo, hi) = f.band(|o| o.spectral_exponent(wavelengths::HENE_UM, 11.0));
    summary.push((
        format!("{name}.spectral_exponent.hene_to_11um"),
        Some(x),
        None,
        "",
        format!(
            "effective exponent from 632.8 nm to 11 um; {}; the previous fixed power law used 1.2",
            range(lo, hi)
        ),
    ));
    summary.push((
        format!("{name}.model_mass_extinction.hene_m2_g"),
        Some(f.optics.model_mass_extinction(wavelengths::HENE_UM)),
        Some(f.optics.sigma_s_m2_per_g),
        "m^2/g",
        "RDG-FA's own magnitude at 632.8 nm, reported, not used: the sensors take the seed's sigma_s (section \
         A.5.2) as the magnitude and the model's spectral shape, albedo and backscatter; RDG-FA with published \
         soot indices is known to fall short of measured soot extinction (Bond and Bergstrom 2006)"
            .into(),
    ));
    summary
}
