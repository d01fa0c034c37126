//! A LIDAR in the world: scans, the spinning mount, point clouds.

use super::footprint_offsets;
use super::waveform::{BeamEcho, EchoSource, SubRay, WaveformScratch, beam_echoes};
use super::{EchoSelection, LidarModel};
use crate::geometry::{RayCaster, RaysFrom, Viewpoint};
use crate::rng::{SimRng, stream};
use crate::smoke::wavelengths;
use crate::{RigidTransform, World};
use glam::{DQuat, DVec3};
use pipeline::{LidarPoint, Point3, PointCloud, ReturnLabel};
use rand_distr::{Distribution, StandardNormal};
use rayon::prelude::*;

/// A motor turning the scanner about an axis through its emitter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spin {
    /// Rotation axis in the LIDAR frame (unit).
    pub axis_in_lidar: DVec3,
    /// Revolutions per second (0.5 in chapter 4).
    pub rev_per_s: f64,
}

/// A LIDAR mounted in the world. The LIDAR frame has x forward (the centre of the scan), y
/// left, z up; beams sweep the x-y plane from -fov/2 to +fov/2 (azimuth toward +y).
#[derive(Clone, Debug, PartialEq)]
pub struct Lidar {
    /// Name (noise streams are named after it).
    pub name: String,
    /// The device.
    pub model: LidarModel,
    /// Pose of the LIDAR frame at spin angle 0.
    pub world_from_lidar: RigidTransform,
    /// The spinning mount, if any.
    pub spin: Option<Spin>,
}

impl Lidar {
    /// The emitter's position in the world.
    pub fn origin_in_world(&self) -> DVec3 {
        self.world_from_lidar.translation
    }

    /// World direction of the beam at `azimuth`, `elevation` (radians) fired at time `t`.
    pub fn beam_direction(&self, azimuth: f64, elevation: f64, t: f64) -> DVec3 {
        let d = DVec3::new(
            elevation.cos() * azimuth.cos(),
            elevation.cos() * azimuth.sin(),
            elevation.sin(),
        );
        self.world_from_lidar.transform_vector(self.spin_at(t) * d)
    }

    /// The world directions of every beam of one scan (every layer, every azimuth, layer by
    /// layer as [`Lidar::scan`] fires them), the mount frozen at time `t`: the central ray of
    /// each beam, without its footprint. For a fixed scanner, its field of regard.
    pub fn scan_directions(&self, t: f64) -> Vec<DVec3> {
        let azimuths = self.model.azimuths();
        self.model
            .layers_deg
            .iter()
            .flat_map(|el| {
                azimuths
                    .iter()
                    .map(move |&az| self.beam_direction(az, el.to_radians(), t))
            })
            .collect()
    }

    /// The spin mount's rotation at time `t` (in the LIDAR frame; identity without a spin).
    fn spin_at(&self, t: f64) -> DQuat {
        match self.spin {
            Some(s) => DQuat::from_axis_angle(s.axis_in_lidar, std::f64::consts::TAU * s.rev_per_s * t),
            None => DQuat::IDENTITY,
        }
    }

    /// The returns of scan number `scan` starting at `t_start`: every beam of every layer, the
    /// device's echo selection, range noise of `range_noise_m`, intensity in sensor units with
    /// speckle, detection decided against the threshold with the receiver noise drawn per
    /// echo. The smoke is frozen at the scan's start; the spin advances beam by beam.
    pub fn scan(
        &self,
        world: &World,
        view: &Viewpoint,
        t_start: f64,
        scan: u32,
        seed: u64,
    ) -> Vec<LidarPoint> {
        let world_from_lidar = self.world_from_lidar;
        self.scan_with(world, t_start, scan, seed, |_| (world_from_lidar, None), |_| view)
    }

    /// [`Lidar::scan`] of a LIDAR carried by a moving platform: each beam leaves from the pose
    /// `path` gives at its own time (`world_from_base(t) * base_from_lidar`, spun), its
    /// closest hits found from that emitter through the BVH, and each return is reported in the
    /// base frame at its beam time, as the platform's driver reports it (the motion distortion
    /// of a real spinning LIDAR on a moving robot).
    pub fn scan_moving(
        &self,
        world: &World,
        path: &dyn Fn(f64) -> RigidTransform,
        base_from_lidar: RigidTransform,
        t_start: f64,
        scan: u32,
        seed: u64,
    ) -> Vec<LidarPoint> {
        let geometry = &world.geometry;
        self.scan_with(
            world,
            t_start,
            scan,
            seed,
            |t| {
                let world_from_base = path(t);
                (world_from_base * base_from_lidar, Some(world_from_base.inverse()))
            },
            |origin| RaysFrom { geometry, origin },
        )
    }

    /// One scan with, at each beam time, the LIDAR frame's pose and the frame the returns are
    /// reported in (`frames_at`: `world_from_lidar` and `output_from_world`, none: the world),
    /// found once per beam, and a ray caster from each emitter position (`caster_at`).
    fn scan_with<C: RayCaster>(
        &self,
        world: &World,
        t_start: f64,
        scan: u32,
        seed: u64,
        frames_at: impl Fn(f64) -> (RigidTransform, Option<RigidTransform>),
        caster_at: impl Fn(DVec3) -> C,
    ) -> Vec<LidarPoint> {
        let m = &self.model;
        let at = world.at(t_start);
        let (k_ext, k_back) = (
            at.smoke.optics.mass_extinction(wavelengths::LIDAR_UM),
            at.smoke.optics.mass_backscatter(wavelengths::LIDAR_UM),
        );
        let mut rng = stream(seed, u64::from(scan), &format!("lidar/{}", self.name));
        let azimuths = m.azimuths();
        let sweep_s = (m.fov_deg / 360.0) / m.scan_hz;
        let mut scratch = WaveformScratch::default();
        let mut echoes: Vec<BeamEcho> = Vec::with_capacity(8);
        let mut points = Vec::with_capacity(azimuths.len() * m.layers_deg.len());
        // The footprint's cells as (cos, sin) of their azimuth and elevation offsets, and
        // their shares: a sub-ray's direction by the angle-addition formulas, no trigonometry
        // per beam.
        let footprint: Vec<[f64; 5]> = footprint_offsets(m.divergence_deg, m.sub_rays)
            .into_iter()
            .map(|(da, de, share)| [da.cos(), da.sin(), de.cos(), de.sin(), share])
            .collect();
        let mut sub_rays: Vec<SubRay> = Vec::with_capacity(footprint.len());
        let p_ref = 1.0 / std::f64::consts::PI;
        for (layer, elevation) in m.layers_deg.iter().enumerate() {
            for (k, az) in azimuths.iter().enumerate() {
                let t = t_start + sweep_s * k as f64 / azimuths.len().max(1) as f64;
                let el = elevation.to_radians();
                let (world_from_lidar, output_from_world) = frames_at(t);
                let spin = self.spin_at(t);
                let local = DVec3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin());
                let dir = world_from_lidar.transform_vector(spin * local);
                let origin = world_from_lidar.translation;
                let caster = caster_at(origin);
                sub_rays.clear();
                if footprint.len() > 1 {
                    footprint_rays(
                        &footprint,
                        world_from_lidar.rotation * spin,
                        *az,
                        el,
                        &mut sub_rays,
                    );
                }
                beam_echoes(
                    &at,
                    &caster,
                    dir,
                    &sub_rays,
                    m,
                    k_ext,
                    k_back,
                    &mut scratch,
                    &mut echoes,
                );
                detect(m, &mut echoes, &mut rng);
                for (e, echo) in echoes.iter().enumerate() {
                    let z: f64 = StandardNormal.sample(&mut rng);
                    let range = (echo.range_m + z * m.range_noise_m).max(0.0);
                    if range > m.max_range_m {
                        continue;
                    }
                    let z: f64 = StandardNormal.sample(&mut rng);
                    let intensity = (m.intensity_scale
                        * (echo.amplitude / p_ref).powf(m.intensity_exponent)
                        * (1.0 + m.intensity_noise * z))
                        .clamp(0.0, m.intensity_max);
                    points.push(LidarPoint {
                        position: match &output_from_world {
                            Some(f) => Point3::from(f.transform_point(origin + dir * range)),
                            None => Point3::from(origin + dir * range),
                        },
                        range_m: range,
                        intensity: intensity as f32,
                        echo: e as u8,
                        scan,
                        beam: (layer * azimuths.len() + k) as u32,
                        time_s: t,
                        label: match echo.source {
                            EchoSource::Surface(id) => ReturnLabel::Surface(id),
                            EchoSource::Smoke => ReturnLabel::Smoke,
                        },
                    });
                }
            }
        }
        points
    }

    /// Every scan that starts in `[t0, t0 + duration)` (scans every `1 / scan_hz`), merged
    /// into one cloud in the world frame, scans in parallel; the same seed gives the same
    /// cloud for any number of threads. Scan numbers count from `first_scan`.
    pub fn cloud(&self, world: &World, t0: f64, duration: f64, first_scan: u32, seed: u64) -> PointCloud {
        let view = Viewpoint::new(&world.geometry, self.origin_in_world());
        PointCloud {
            points: self.scans(t0, duration, first_scan, |t, scan| {
                self.scan(world, &view, t, scan, seed)
            }),
            origin: Point3::from(self.origin_in_world()),
        }
    }

    /// The returns of every scan that starts in `[t0, t0 + duration)`, made by `scan(start,
    /// number)` in parallel and concatenated in scan order.
    fn scans(
        &self,
        t0: f64,
        duration: f64,
        first_scan: u32,
        scan: impl Fn(f64, u32) -> Vec<LidarPoint> + Sync,
    ) -> Vec<LidarPoint> {
        let n = (duration * self.model.scan_hz).round().max(1.0) as u32;
        let scans: Vec<Vec<LidarPoint>> = (0..n)
            .into_par_iter()
            .map(|k| scan(t0 + f64::from(k) / self.model.scan_hz, first_scan + k))
            .collect();
        scans.into_iter().flatten().collect()
    }

    /// Every scan that starts in `[t0, t0 + duration)` of the LIDAR carried along `path`
    /// (`world_from_base(t)`) at `base_from_lidar` ([`Lidar::scan_moving`]), in the base frame
    /// with beam times; the cloud's origin is the emitter in the base frame. Scans in parallel;
    /// the same seed gives the same cloud for any number of threads.
    #[allow(clippy::too_many_arguments)]
    pub fn cloud_moving(
        &self,
        world: &World,
        path: &(dyn Fn(f64) -> RigidTransform + Sync),
        base_from_lidar: RigidTransform,
        t0: f64,
        duration: f64,
        first_scan: u32,
        seed: u64,
    ) -> PointCloud {
        PointCloud {
            points: self.scans(t0, duration, first_scan, |t, scan| {
                self.scan_moving(world, path, base_from_lidar, t, scan, seed)
            }),
            origin: Point3::from(base_from_lidar.translation),
        }
    }
}

/// The directions and energy shares of a beam's sub-rays into `sub_rays`: the footprint's
/// cells (cos and sin of their azimuth and elevation offsets, and their shares) about the beam
/// at azimuth `az` and elevation `el` (radians) of the frame `world_from_beam`, by the
/// angle-addition formulas.
#[inline]
fn footprint_rays(
    footprint: &[[f64; 5]],
    world_from_beam: DQuat,
    az: f64,
    el: f64,
    sub_rays: &mut Vec<SubRay>,
) {
    let ((sa, ca), (se, ce)) = (az.sin_cos(), el.sin_cos());
    sub_rays.extend(footprint.iter().map(|&[cda, sda, cde, sde, share]| {
        let (c_az, s_az) = (ca * cda - sa * sda, sa * cda + ca * sda);
        let (c_el, s_el) = (ce * cde - se * sde, se * cde + ce * sde);
        let local = DVec3::new(c_el * c_az, c_el * s_az, s_el);
        (world_from_beam * local, share)
    }));
}

/// Detection against the receiver noise, as the device reports: each echo is kept where its
/// amplitude plus the noise (one draw of `rng` per echo, in order) reaches the threshold; then
/// the strongest alone if the device selects it; at most `max_echoes`.
#[inline]
fn detect(m: &LidarModel, echoes: &mut Vec<BeamEcho>, rng: &mut SimRng) {
    echoes.retain(|e| {
        let z: f64 = StandardNormal.sample(rng);
        e.amplitude + z * m.noise_std >= m.threshold()
    });
    if m.selection == EchoSelection::Strongest && echoes.len() > 1 {
        let best = echoes
            .iter()
            .copied()
            .fold(echoes[0], |a, b| if b.amplitude > a.amplitude { b } else { a });
        echoes.clear();
        echoes.push(best);
    }
    echoes.truncate(m.max_echoes);
}
