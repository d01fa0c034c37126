//! The received waveform of one LIDAR beam and its echoes.
//!
//! Linear-system model of Rasshofer, Spies and Spies (2011, "Influences of weather phenomena
//! on automotive laser radar systems", Adv. Radio Sci. 9), as used by Hahner et al.'s fog
//! simulation, implemented from the equations: the received power is the transmitted pulse
//! convolved with the channel's spatial impulse response,
//!
//! `P_R(R) = C integral of P_T(t) H(R - c t / 2) dt`,
//! `H(r) = T^2(r) xi(r) / r^2 * (rho cos(theta) / pi delta(r - R0) + beta_pi(r))`,
//!
//! with the two-way transmittance `T^2 = exp(-2 tau)`, the bistatic overlap `xi`, the hard
//! target of reflectivity `rho` at `R0` (Lambertian, incidence `theta`) and the smoke's volume
//! backscatter `beta_pi` (its mass-specific backscatter, from the particle optics of
//! [`crate::smoke::SmokeOptics::mass_backscatter`], times the mass concentration). The pulse is `sin^2` over twice its
//! half-power width. In range units, with `L = c tau_H` the pulse's extent, a hard target
//! contributes `A p(R - R0)` with `A = rho cos / pi T^2 xi / R0^2` and `p(x) = sin^2(pi x / L)`
//! on `[0, L]`; the reported range of a peak at `R` is `R - L / 2`.

use super::LidarModel;
use crate::WorldAt;
use crate::geometry::RayCaster;
use glam::DVec3;

/// Speed of light, m/s.
const C: f64 = 299_792_458.0;

/// What produced an echo.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EchoSource {
    /// The hard target, with its object id.
    Surface(u32),
    /// Smoke volume backscatter.
    Smoke,
}

/// One detected echo.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BeamEcho {
    /// Range (before range noise), m.
    pub range_m: f64,
    /// Peak received power, relative (a reflectivity-1 target at 1 m gives 1/pi).
    pub amplitude: f64,
    /// What it came from.
    pub source: EchoSource,
}

/// Reusable buffers of [`beam_echoes`], so the per-beam work allocates nothing.
#[derive(Clone, Debug, Default)]
pub struct WaveformScratch {
    pieces: Vec<(f64, f64, f64, f64)>,
    hits: Vec<(f64, f64, u32, f64)>,
    targets: Vec<(f64, f64, u32)>,
    weights: Vec<f64>,
    wave: Vec<f64>,
    target: Vec<f64>,
    target_max: Vec<f64>,
    target_id: Vec<u32>,
}

impl WaveformScratch {
    /// Zeroes the sampled waveform's buffers for `n` samples.
    fn reset_samples(&mut self, n: usize) {
        for v in [&mut self.wave, &mut self.target, &mut self.target_max] {
            v.clear();
            v.resize(n, 0.0);
        }
        self.target_id.clear();
        self.target_id.resize(n, 0);
    }
}

/// One sub-ray of a beam's footprint: its unit direction and its share of the beam's energy
/// (see [`super::footprint_offsets`]).
pub type SubRay = (DVec3, f64);

/// Bistatic overlap: 0 in the blind zone, a smooth step to 1 at full overlap.
#[inline]
fn overlap(model: &LidarModel, r: f64) -> f64 {
    if r <= model.blind_range_m {
        return 0.0;
    }
    if r >= model.full_overlap_m {
        return 1.0;
    }
    let x = (r - model.blind_range_m) / (model.full_overlap_m - model.blind_range_m);
    x * x * (3.0 - 2.0 * x)
}

#[inline]
fn pulse(x: f64, extent: f64) -> f64 {
    if x <= 0.0 || x >= extent {
        0.0
    } else {
        let s = (std::f64::consts::PI * x / extent).sin();
        s * s
    }
}

/// The echoes of the beam from the viewpoint's origin along unit `dir`, nearest first, before
/// the device's selection and noise.
///
/// The beam's footprint is sampled by `sub_rays` (directions and energy shares; empty: the
/// axis alone): each sub-ray's hard target contributes its share of the pulse, so a beam
/// split between a near edge and a far wall receives both (two echoes when they lie more
/// than half a pulse apart, one merged echo otherwise), and the smoke's volume return is
/// weighted by the share of the beam not yet intercepted. The smoke's extinction and
/// backscatter are taken along the axis for the whole footprint (a few centimetres across,
/// below the 0.1 m structure of the turbulent layers). The waveform of the module docs is
/// sampled at 1/40 of the pulse extent where smoke or several targets contribute; a single
/// target alone (or sub-rays meeting one surface within one sample of range) analytically.
/// `mass_extinction` (m^2/g) and `mass_backscatter` (m^2/(g sr)) are the smoke's at 905 nm.
#[allow(clippy::too_many_arguments)]
pub fn beam_echoes<C: RayCaster>(
    world: &WorldAt,
    view: &C,
    dir: DVec3,
    sub_rays: &[SubRay],
    model: &LidarModel,
    mass_extinction: f64,
    mass_backscatter: f64,
    scratch: &mut WaveformScratch,
    out: &mut Vec<BeamEcho>,
) {
    out.clear();
    let origin = view.origin();
    let extent = C * model.pulse_half_width_s;
    let h = extent / TAPS as f64;
    let threshold = model.threshold();
    let axis_only = [(dir, 1.0)];
    let sub_rays = if sub_rays.is_empty() {
        &axis_only[..]
    } else {
        sub_rays
    };
    let end = sub_ray_hits(world, view, sub_rays, model, &mut scratch.hits);

    // Smoke pieces along the beam: (start, end, extinction, backscatter).
    scratch.pieces.clear();
    let pieces = &mut scratch.pieces;
    world
        .smoke
        .state
        .for_each_segment(origin, origin + dir * end, &mut |p| {
            let alpha = mass_extinction * p.mass_concentration;
            let beta_pi = mass_backscatter * p.mass_concentration;
            pieces.push((p.s_start, p.s_end, alpha, beta_pi));
        });
    hard_targets(model, h, scratch);

    // Can the smoke be seen at all? Bound its echo by its backscatter over half a pulse at the
    // nearest point of each piece, with no attenuation.
    let volume_bound = scratch
        .pieces
        .iter()
        .map(|&(a, _, _, beta_pi)| {
            let r = a.max(model.blind_range_m).max(1e-3);
            beta_pi * 0.5 * extent / (r * r)
        })
        .fold(0.0, f64::max);
    if volume_bound < 0.05 * threshold {
        pulses_alone(0, extent, threshold, scratch, out);
        return;
    }

    let r_lo = volume_weights(model, end, extent, scratch);
    let n_out = scratch.weights.len() + TAPS + 1;
    scratch.reset_samples(n_out);
    convolve_pulse(&scratch.weights, &mut scratch.wave);
    let sampled_to = r_lo + (n_out - 1) as f64 * h;
    // The targets whose pulse ends within the sampled stretch join the waveform.
    let inside = scratch
        .targets
        .iter()
        .take_while(|t| t.0 + extent <= sampled_to)
        .count();
    add_targets_and_detect(scratch, 0..inside, r_lo, h, extent, threshold, out);
    // Targets beyond the sampled stretch are still seen if strong enough.
    pulses_alone(inside, extent, threshold, scratch, out);
}

/// The sub-rays' hard targets into `hits`, nearest first: (range, share, object, reflectivity
/// cos / pi). Returns how far the beam must be followed: the farthest hit, or the maximum
/// range where a sub-ray meets nothing.
fn sub_ray_hits<C: RayCaster>(
    world: &WorldAt,
    view: &C,
    sub_rays: &[SubRay],
    model: &LidarModel,
    hits: &mut Vec<(f64, f64, u32, f64)>,
) -> f64 {
    hits.clear();
    let mut end = 0.0_f64;
    for &(d, share) in sub_rays {
        match view.closest_hit(d, model.max_range_m) {
            Some(hit) => {
                let (reflectivity_905, _) = world.reflectance(&hit);
                let cos = hit.normal_in_world.dot(-d).clamp(0.0, 1.0);
                hits.push((
                    hit.distance,
                    share,
                    hit.object,
                    reflectivity_905 * cos / std::f64::consts::PI,
                ));
                end = end.max(hit.distance);
            }
            None => end = model.max_range_m,
        }
    }
    hits.sort_by(|a, b| a.0.total_cmp(&b.0));
    end
}

/// The optical depth (at the smoke pieces' extinction) from the origin to range `r`.
#[inline]
fn optical_depth_to(r: f64, pieces: &[(f64, f64, f64, f64)]) -> f64 {
    pieces
        .iter()
        .map(|&(a, b, alpha, _)| alpha * (r.min(b) - a).max(0.0))
        .sum()
}

/// The hard targets' peak amplitudes into `scratch.targets`, nearest first, from the
/// sub-rays' hits through the smoke pieces; sub-rays meeting one surface within one sample
/// `h` of range make one target (their shares summed, the range share-weighted).
fn hard_targets(model: &LidarModel, h: f64, scratch: &mut WaveformScratch) {
    scratch.targets.clear();
    for &(r0, share, id, reflectance) in &scratch.hits {
        let t2 = (-2.0 * optical_depth_to(r0, &scratch.pieces)).exp();
        let r = r0.max(1e-6);
        let amplitude = share * reflectance * t2 * overlap(model, r) / (r * r);
        if amplitude <= 0.0 {
            continue;
        }
        match scratch.targets.last_mut() {
            Some(last) if last.2 == id && r0 - last.0 < h => {
                let total = last.1 + amplitude;
                last.0 = (last.0 * last.1 + r0 * amplitude) / total;
                last.1 = total;
            }
            _ => scratch.targets.push((r0, amplitude, id)),
        }
    }
}

/// The smoke's volume return sampled every `extent / TAPS` into `scratch.weights`, from the
/// first smoke to where nothing more can be seen (or `end`); the return at range r is
/// weighted by the share of the beam not intercepted before r. Returns the first sample's
/// range.
fn volume_weights(model: &LidarModel, end: f64, extent: f64, scratch: &mut WaveformScratch) -> f64 {
    let h = extent / TAPS as f64;
    let threshold = model.threshold();
    let beta_pi_max = scratch.pieces.iter().map(|p| p.3).fold(0.0, f64::max);
    let r_lo = scratch
        .pieces
        .first()
        .map_or(0.0, |p| p.0)
        .max(model.blind_range_m);
    scratch.weights.clear();
    let mut tau = optical_depth_to(r_lo, &scratch.pieces);
    let mut r = r_lo;
    let mut piece = 0;
    let (mut next_hit, mut unblocked) = (0, 1.0_f64);
    while r < end && unblocked > 1e-12 {
        let mid = r + 0.5 * h;
        while piece < scratch.pieces.len() && scratch.pieces[piece].1 <= mid {
            piece += 1;
        }
        while next_hit < scratch.hits.len() && scratch.hits[next_hit].0 <= mid {
            unblocked -= scratch.hits[next_hit].1;
            next_hit += 1;
        }
        let (alpha, beta_pi) = match scratch.pieces.get(piece) {
            Some(&(a, _, alpha, beta_pi)) if a <= mid => (alpha, beta_pi),
            _ => (0.0, 0.0),
        };
        let step = h.min(end - r);
        let tau_mid = tau + alpha * 0.5 * step;
        let t2 = (-2.0 * tau_mid).exp();
        scratch
            .weights
            .push(unblocked.max(0.0) * beta_pi * t2 * overlap(model, mid) / (mid * mid) * step);
        tau += alpha * step;
        r += h;
        // Stop where what remains of the smoke can no longer show: neither an echo of its own
        // nor a measurable change to the targets'.
        if beta_pi_max * 0.5 * extent * (-2.0 * tau).exp() / (r * r) < 0.02 * threshold {
            break;
        }
    }
    r_lo
}

/// The echoes of `scratch.targets[first..]` without smoke: one target (or none) analytically,
/// several by sampling the sum of their pulses; appended to `out`.
fn pulses_alone(
    first: usize,
    extent: f64,
    threshold: f64,
    scratch: &mut WaveformScratch,
    out: &mut Vec<BeamEcho>,
) {
    let targets = &scratch.targets[first..];
    match targets {
        [] => {}
        [(r0, amplitude, id)] => {
            if *amplitude >= threshold {
                out.push(BeamEcho {
                    range_m: *r0,
                    amplitude: *amplitude,
                    source: EchoSource::Surface(*id),
                });
            }
        }
        _ => {
            let h = extent / TAPS as f64;
            // Sample from one step before the nearest pulse starts.
            let r_lo = targets[0].0 - h;
            let r_hi = targets[targets.len() - 1].0 + extent + h;
            let n = (((r_hi - r_lo) / h).ceil() as usize + 1).min(MAX_ALONE_SAMPLES);
            scratch.reset_samples(n);
            let all = first..scratch.targets.len();
            add_targets_and_detect(scratch, all, r_lo, h, extent, threshold, out);
        }
    }
}

/// Adds the pulses of `scratch.targets[which]` to the sampled waveform ([`add_target_pulses`])
/// and appends the echoes its peaks give ([`detect_peaks`]).
fn add_targets_and_detect(
    scratch: &mut WaveformScratch,
    which: std::ops::Range<usize>,
    r_lo: f64,
    h: f64,
    extent: f64,
    threshold: f64,
    out: &mut Vec<BeamEcho>,
) {
    add_target_pulses(scratch, which, r_lo, h, extent);
    detect_peaks(
        &scratch.wave,
        &scratch.target,
        &scratch.target_id,
        r_lo,
        h,
        extent,
        threshold,
        out,
    );
}

/// Adds the pulses of the hard targets `scratch.targets[which]` (`(r0, amplitude, object)`;
/// each zero outside `(r0, r0 + extent)`) to the waveform sampled at `r_lo + j h`: their sum
/// to `wave` and `target`, the largest one's object to `target_id`.
fn add_target_pulses(
    scratch: &mut WaveformScratch,
    which: std::ops::Range<usize>,
    r_lo: f64,
    h: f64,
    extent: f64,
) {
    let WaveformScratch {
        targets,
        wave,
        target,
        target_max,
        target_id,
        ..
    } = scratch;
    let n = wave.len();
    for &(r0, amplitude, id) in &targets[which] {
        let j0 = (((r0 - r_lo) / h).floor().max(0.0) as usize).min(n);
        let j1 = ((((r0 + extent - r_lo) / h).ceil() as usize) + 1).min(n);
        for j in j0..j1 {
            let p = amplitude * pulse(r_lo + j as f64 * h - r0, extent);
            if p > target_max[j] {
                target_max[j] = p;
                target_id[j] = id;
            }
            target[j] += p;
            wave[j] += p;
        }
    }
}

/// Most samples of a targets-only waveform (a 30 m spread of sub-ray ranges at 1/40 of a
/// 0.9 m pulse needs about 1,400).
const MAX_ALONE_SAMPLES: usize = 1 << 16;

/// Peaks of the sampled `wave` (sample j at range `r_lo + j h`) above `threshold`, refined by
/// a parabola and merged within half a pulse, appended to `out`; a peak is a surface where
/// the hard targets' pulses (`target[j]`, their sum) make more than half of it, labelled by
/// the one contributing most there (`target_id[j]`), else smoke.
#[allow(clippy::too_many_arguments)]
fn detect_peaks(
    w: &[f64],
    target: &[f64],
    target_id: &[u32],
    r_lo: f64,
    h: f64,
    extent: f64,
    threshold: f64,
    out: &mut Vec<BeamEcho>,
) {
    for j in 1..w.len().saturating_sub(1) {
        if !(w[j] >= threshold && w[j] >= w[j - 1] && w[j] > w[j + 1]) {
            continue;
        }
        let denom = w[j - 1] - 2.0 * w[j] + w[j + 1];
        let shift = if denom < 0.0 {
            0.5 * (w[j - 1] - w[j + 1]) / denom
        } else {
            0.0
        };
        let r_peak = r_lo + (j as f64 + shift) * h;
        let amplitude = w[j] - 0.25 * (w[j - 1] - w[j + 1]) * shift;
        let source = if target[j] > 0.5 * w[j] {
            EchoSource::Surface(target_id[j])
        } else {
            EchoSource::Smoke
        };
        let echo = BeamEcho {
            range_m: r_peak - 0.5 * extent,
            amplitude,
            source,
        };
        match out.last_mut() {
            Some(last) if echo.range_m - last.range_m < 0.5 * extent => {
                if echo.amplitude > last.amplitude {
                    *last = echo;
                }
            }
            _ => out.push(echo),
        }
    }
}

/// Taps of the pulse per extent: samples are `extent / TAPS` apart.
const TAPS: usize = 40;

/// Adds to `wave[j]` the sampled pulse response of `weights`: `sum over tap in 1..=TAPS of
/// weights[j - tap] p((tap - 1/2) h)` with `p(x) = sin^2(pi x / L)` and `h = L / TAPS`.
/// Since `sin^2 = (1 - cos) / 2`, the sum is a box running sum and a complex running sum of
/// `w_k exp(-i theta k)` (theta = 2 pi / TAPS) over the last TAPS samples: O(1) per output
/// sample instead of TAPS multiplications and sines. `wave` needs `weights.len() + TAPS + 1`
/// entries.
fn convolve_pulse(weights: &[f64], wave: &mut [f64]) {
    use std::f64::consts::PI;
    let theta = 2.0 * PI / TAPS as f64;
    // exp(-i theta k) and exp(i theta (j - 1/2)) repeat every TAPS samples.
    let rot: [(f64, f64); TAPS] = std::array::from_fn(|k| {
        let a = theta * k as f64;
        (a.cos(), -a.sin())
    });
    let out_phase: [(f64, f64); TAPS] = std::array::from_fn(|j| {
        let a = theta * (j as f64 - 0.5);
        (a.cos(), a.sin())
    });
    let (mut box_sum, mut re, mut im) = (0.0f64, 0.0f64, 0.0f64);
    let n = weights.len();
    for j in 1..wave.len() {
        // Window: samples j - TAPS ..= j - 1.
        let k_in = j - 1;
        if k_in < n {
            let w = weights[k_in];
            let (c, s) = rot[k_in % TAPS];
            box_sum += w;
            re += w * c;
            im += w * s;
        }
        if j > TAPS {
            let k_out = j - TAPS - 1;
            if k_out < n {
                let w = weights[k_out];
                let (c, s) = rot[k_out % TAPS];
                box_sum -= w;
                re -= w * c;
                im -= w * s;
            }
        }
        if k_in >= n && j > TAPS + n {
            break;
        }
        let (pc, ps) = out_phase[j % TAPS];
        // Re(exp(i theta (j - 1/2)) * (re + i im)).
        let cos_part = pc * re - ps * im;
        let v = 0.5 * (box_sum - cos_part);
        // Running sums leave rounding residue where the exact sum is 0.
        wave[j] += if v > 1e-15 * box_sum.abs().max(1e-300) {
            v
        } else {
            0.0
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Viewpoint;
    use crate::smoke::{AxisBox, NoSmoke, Smoke, SmokeKind, SmokeOptics, UniformLayer};
    use crate::{Geometry, Material, ObjectSpec, RigidTransform, ShapeKind, Temperature, Timeline, World};

    /// A Lambertian wall of 905 nm reflectivity `rho` whose face, normal to x, is at `face_x`,
    /// and `smoke` (or clear air): a LIDAR at the origin looks along +x.
    fn wall_world(face_x: f64, rho: f64, smoke: Option<UniformLayer>) -> World {
        World {
            geometry: Geometry::new(vec![ObjectSpec {
                name: "wall".into(),
                shape: ShapeKind::Cuboid {
                    half_extents: DVec3::new(0.1, 20.0, 20.0),
                },
                world_from_object: RigidTransform::from_translation(DVec3::new(face_x + 0.1, 0.0, 0.0)),
                material: 0,
            }])
            .unwrap(),
            materials: vec![Material {
                name: "wall".into(),
                emissivity: 0.9,
                temperature: Temperature::Constant(293.15),
                reflectivity_905: rho,
                albedo: 0.5,
                radar_reflectivity: 0.3,
                soot: None,
            }],
            smoke: match smoke {
                Some(layer) => Smoke::laminar(Box::new(layer), SmokeOptics::for_kind(SmokeKind::Latex)),
                None => Smoke::laminar(
                    Box::new(NoSmoke { ambient_k: 293.15 }),
                    SmokeOptics::for_kind(SmokeKind::Latex),
                ),
            },
            ambient_k: 293.15,
            heating: None,
            flames: Vec::new(),
            luminaires: Vec::new(),
        }
    }

    fn layer(x0: f64, x1: f64, mass: f64) -> UniformLayer {
        UniformLayer {
            region: AxisBox::new(DVec3::new(x0, -20.0, -20.0), DVec3::new(x1, 20.0, 20.0)),
            concentration: Timeline::constant(mass),
            temperature: Timeline::constant(293.15),
            ambient_k: 293.15,
        }
    }

    fn echoes(world: &World, dir: DVec3, extinction: f64, backscatter: f64) -> Vec<BeamEcho> {
        let model = LidarModel::preset("utm30lx_ew").unwrap();
        let at = world.at(0.0);
        let view = Viewpoint::new(&world.geometry, DVec3::ZERO);
        let (mut scratch, mut out) = (WaveformScratch::default(), Vec::new());
        beam_echoes(
            &at,
            &view,
            dir,
            &[],
            &model,
            extinction,
            backscatter,
            &mut scratch,
            &mut out,
        );
        out
    }

    /// Property (the LIDAR equation's hard-target term, analytic): a Lambertian wall of
    /// reflectivity `rho` at range `R` beyond full overlap, met at incidence `theta` through a
    /// medium of extinction `alpha`, returns one echo at `R` of peak power
    /// `rho cos(theta) / (pi R^2) exp(-2 alpha R)` (1e-6 relative, the ray caster's precision): the inverse square, the
    /// cosine and the two-way Beer-Lambert loss.
    #[test]
    fn hard_target_echo_has_the_lidar_equation_amplitude() {
        for (face_x, rho, theta_deg, mass) in [
            (4.0, 0.5, 0.0, 0.0),
            (4.0, 0.5, 30.0, 0.0),
            (7.5, 0.9, 10.0, 0.12),
            (2.0, 0.5, 45.0, 0.2),
        ] {
            let smoke = (mass > 0.0).then(|| layer(-1.0, face_x, mass));
            let world = wall_world(face_x, rho, smoke);
            let theta = f64::to_radians(theta_deg);
            let dir = DVec3::new(theta.cos(), theta.sin(), 0.0);
            let extinction = 1.3;
            // No backscatter: the smoke only attenuates.
            let out = echoes(&world, dir, extinction, 0.0);
            let r = face_x / theta.cos();
            let expected =
                rho * theta.cos() / (std::f64::consts::PI * r * r) * (-2.0 * extinction * mass * r).exp();
            assert_eq!(out.len(), 1, "{out:?}");
            assert!(
                (out[0].range_m - r).abs() < 1e-6 * r,
                "range {} vs {r}",
                out[0].range_m
            );
            assert!(
                (out[0].amplitude / expected - 1.0).abs() < 1e-6,
                "wall at {r} m, {theta_deg} deg, {mass} g/m3: {} vs {expected}",
                out[0].amplitude
            );
            assert_eq!(out[0].source, EchoSource::Surface(0));
        }
    }

    /// Property (the LIDAR equation's volume term): a homogeneous cloud of extinction `alpha`
    /// and backscatter `beta` starting at `r_a` returns one smoke echo whose peak power is the
    /// maximum over `R` of `integral of beta exp(-2 alpha (r - r_a)) / r^2 p(R - r) dr` (the
    /// pulse `p = sin^2` over its extent `L`, full overlap), evaluated here by brute force on
    /// a grid 25 times finer than the simulator's, within 0.1%, at the range `R_peak - L / 2`
    /// within one sample; and with twice the backscatter, twice the power.
    #[test]
    fn volume_echo_has_the_lidar_equation_amplitude() {
        let model = LidarModel::preset("utm30lx_ew").unwrap();
        let extent = C * model.pulse_half_width_s;
        let (r_a, mass, extinction) = (2.0, 0.5, 1.0);
        let alpha = extinction * mass;
        let world = wall_world(25.0, 0.5, Some(layer(r_a, 20.0, mass)));
        let brute = |beta: f64| {
            let (mut best, mut at) = (0.0_f64, 0.0);
            let (n_r, n_s) = (1500, 4000);
            for i in 0..=n_r {
                let big_r = r_a + 1.5 * extent * i as f64 / n_r as f64;
                let lo = r_a.max(big_r - extent);
                let h = (big_r - lo) / n_s as f64;
                let w: f64 = (0..n_s)
                    .map(|k| {
                        let r = lo + (k as f64 + 0.5) * h;
                        let s = (std::f64::consts::PI * (big_r - r) / extent).sin();
                        beta * (-2.0 * alpha * (r - r_a)).exp() / (r * r) * s * s * h
                    })
                    .sum();
                if w > best {
                    (best, at) = (w, big_r);
                }
            }
            (best, at)
        };
        let mut amplitudes = Vec::new();
        for lidar_ratio in [20.0, 10.0] {
            let backscatter = extinction / lidar_ratio;
            let out = echoes(&world, DVec3::X, extinction, backscatter);
            let (expected, peak_r) = brute(backscatter * mass);
            eprintln!(
                "lidar ratio {lidar_ratio}: echo {:.6e} at {:.4} m, the equation's {expected:.6e} at {:.4} m",
                out.first().map_or(f64::NAN, |e| e.amplitude),
                out.first().map_or(f64::NAN, |e| e.range_m),
                peak_r - 0.5 * extent
            );
            assert_eq!(out.len(), 1, "{out:?}");
            assert_eq!(out[0].source, EchoSource::Smoke);
            assert!(
                expected > 3.0 * model.threshold(),
                "the echo must be well above the threshold"
            );
            assert!(
                (out[0].amplitude / expected - 1.0).abs() < 1e-3,
                "lidar ratio {lidar_ratio}: {} vs {expected}",
                out[0].amplitude
            );
            assert!(
                (out[0].range_m - (peak_r - 0.5 * extent)).abs() < extent / TAPS as f64,
                "range {} vs {}",
                out[0].range_m,
                peak_r - 0.5 * extent
            );
            amplitudes.push(out[0].amplitude);
        }
        assert!((amplitudes[1] / amplitudes[0] - 2.0).abs() < 1e-9);
    }

    /// Property: the running-sum convolution equals the direct sum of the sampled pulse
    /// taps, to rounding, for random weights with gaps of zeros.
    #[test]
    fn running_sum_convolution_matches_direct() {
        let mut lcg = pipeline::test_input::Lcg::new(12345);
        let mut next = || lcg.uniform();
        for n in [0usize, 1, 5, 39, 40, 41, 300] {
            let weights: Vec<f64> = (0..n)
                .map(|i| if i % 7 == 3 { 0.0 } else { next() * 1e-3 })
                .collect();
            let mut fast = vec![0.0; n + TAPS + 1];
            convolve_pulse(&weights, &mut fast);
            let mut direct = vec![0.0; n + TAPS + 1];
            for (k, w) in weights.iter().enumerate() {
                for tap in 1..=TAPS {
                    direct[k + tap] += w * pulse((tap as f64 - 0.5) / TAPS as f64, 1.0);
                }
            }
            let scale = weights.iter().fold(0.0f64, |m, w| m.max(*w));
            for j in 0..fast.len() {
                assert!(
                    (fast[j] - direct[j]).abs() <= 1e-12 * scale.max(1e-30) * TAPS as f64,
                    "n {n} j {j}: {} vs {}",
                    fast[j],
                    direct[j]
                );
            }
        }
    }
}
