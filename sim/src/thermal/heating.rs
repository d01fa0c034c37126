//! Surfaces that heat: every patch of every surface with thermal properties integrated over
//! the experiment's time, from its start, under convection from the local gas and radiation
//! from the smoke, the other surfaces and the openings.

use super::conduction::{FaceFlux, Slab, SlabGrid, SlabScratch};
use super::patches::{Patch, SurfacePatches};
use super::radiation::{
    PlanckMeanTable, REFLECTION_BAND, STEFAN_BOLTZMANN, hemisphere_directions, through_smoke, transmittance,
};
use super::texture::{PatchTexture, TextureSpec};
use super::{BackFace, ThermalProperties};
use crate::radiometry::BandTable;
use crate::{Geometry, Hit, SimError, SmokeState, World};

use rayon::prelude::*;
use std::sync::{Arc, Mutex};

/// How the heating is discretised.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeatingConfig {
    /// Patch height on surfaces closer to vertical than 45 degrees (and the patch size along
    /// vertical axes), m.
    pub patch_vertical_m: f64,
    /// Patch size along horizontal axes, m.
    pub patch_horizontal_m: f64,
    /// Time step of the implicit conduction, s.
    pub step_s: f64,
    /// Interval between updates of the radiation each patch receives, s.
    pub radiation_interval_s: f64,
    /// Rays over each patch's hemisphere for its radiation.
    pub rays_per_patch: usize,
    /// Interval between stored temperatures (interpolated in between), s.
    pub record_interval_s: f64,
    /// Time the surfaces start from equilibrium with the ambient air, s.
    pub start_s: f64,
    /// Edge of the elements hot sources (fires, heaters: surfaces of prescribed temperature)
    /// are cut into for their explicit radiation, m.
    pub source_element_m: f64,
    /// The surfaces' thermal texture (`None`: perfectly uniform materials).
    pub texture: Option<TextureSpec>,
    /// Factor on the natural-convection coefficient of [`natural_convection_h`] (1: the
    /// correlation as published).
    pub convection_scale: f64,
}

impl Default for HeatingConfig {
    fn default() -> Self {
        Self {
            patch_vertical_m: 0.05,
            patch_horizontal_m: 0.2,
            step_s: 1.0,
            radiation_interval_s: 10.0,
            rays_per_patch: 16,
            record_interval_s: 5.0,
            start_s: 0.0,
            source_element_m: 0.1,
            texture: Some(TextureSpec::default()),
            convection_scale: 1.0,
        }
    }
}

impl HeatingConfig {
    /// Validates the values (names as in scenario files).
    pub fn validate(&self) -> Result<(), SimError> {
        for (name, v) in [
            ("thermal.patch_vertical_m", self.patch_vertical_m),
            ("thermal.patch_horizontal_m", self.patch_horizontal_m),
            ("thermal.step_s", self.step_s),
            ("thermal.radiation_interval_s", self.radiation_interval_s),
            ("thermal.record_interval_s", self.record_interval_s),
            ("thermal.source_element_m", self.source_element_m),
            ("thermal.convection_scale", self.convection_scale),
        ] {
            crate::error::check_positive(name, v)?;
        }
        crate::error::check_finite("thermal.start_s", self.start_s)?;
        if !(1..=1024).contains(&self.rays_per_patch) {
            return Err(SimError::invalid(
                "thermal.rays_per_patch",
                self.rays_per_patch,
                "must lie in 1..1024",
            ));
        }
        if let Some(t) = &self.texture {
            t.validate()?;
        }
        if self.step_s > self.record_interval_s {
            return Err(SimError::invalid(
                "thermal.step_s",
                self.step_s,
                "must not exceed record_interval_s",
            ));
        }
        Ok(())
    }
}

/// Natural-convection heat transfer coefficient, W/(m^2 K): `C |dT|^(1/3)` with `C = 1.31`
/// for vertical and `1.52` for horizontal surfaces (J. P. Holman, Heat Transfer; the
/// correlation of the FDS Technical Reference Guide, NIST SP 1018).
pub fn natural_convection_h(vertical: bool, delta_t: f64) -> f64 {
    let c = if vertical { 1.31 } else { 1.52 };
    c * delta_t.abs().cbrt()
}

/// Most patch-records a heating history may hold (two `f32` each: 512 MiB; extending a
/// history copies it, so 1 GiB at the peak). It bounds how far in time a scene with heated
/// surfaces can be simulated ([`SurfaceHeating::horizon_s`]).
pub const MAX_HEAT_RECORD_VALUES: usize = 1 << 26;

/// The record of a heating run: face temperatures and incident LWIR radiance per patch at
/// regular times, and the state to continue from.
#[derive(Clone, Debug)]
pub struct HeatHistory {
    start_s: f64,
    record_interval_s: f64,
    /// Face temperature per record and patch, K.
    temperature: Vec<Vec<f32>>,
    /// Diffuse LWIR radiance incident on each patch (irradiance over pi), W/(m^2 sr), per
    /// record and patch.
    incident_lwir: Vec<Vec<f32>>,
    state: IntegrationState,
    /// The surfaces' texture (offsets per patch), if any.
    texture: Option<Arc<PatchTexture>>,
    /// The room air's temperature at each patch (ambient, stratified), K.
    air_k: Arc<Vec<f64>>,
    /// Heat taken in by all patches' exposed and back faces since the start, J.
    pub heat_in_j: f64,
}

#[derive(Clone, Debug)]
struct IntegrationState {
    t: f64,
    slabs: Vec<Slab>,
    g_total: Vec<f64>,
    g_lwir: Vec<f64>,
    next_radiation: f64,
    /// Per patch, its rays and what they meet (the geometry is static, so rays are cast once).
    rays: Arc<Vec<Vec<CachedRay>>>,
    /// Per patch, the hot-source elements it sees (cast once).
    source_rays: Arc<Vec<Vec<SourceRay>>>,
    /// Per patch, the flame points it sees (cast once).
    flame_rays: Arc<Vec<Vec<SourceRay>>>,
    /// Patches that see nothing but the open surroundings (every ray escapes the scene
    /// without crossing the smoke's region, no hot source in view): their radiation stays
    /// ambient.
    exterior: Arc<Vec<bool>>,
}

/// The line from a patch to one element of a hot source it sees, cast once.
#[derive(Clone, Copy, Debug, PartialEq)]
struct SourceRay {
    /// The source element (index into the heating's sources).
    element: u32,
    dir: glam::DVec3,
    distance: f64,
    /// Irradiance per unit radiance of the element, `cos_r cos_s A / (r^2 + A / pi)`, sr.
    factor: f64,
    /// Whether the line crosses the smoke's region.
    crosses_smoke: bool,
}

/// One point of a mean flame: position, volume, temperature and soot.
#[derive(Clone, Copy, Debug, PartialEq)]
struct FlamePoint {
    position: glam::DVec3,
    volume_m3: f64,
    temperature_k: f64,
    soot_g_m3: f64,
}

/// Most (patch, hot-source element or flame point) pairs of a scene (bounds memory before
/// allocation).
pub const MAX_SOURCE_PAIRS: usize = 20_000_000;

/// What one of a patch's rays meets.
#[derive(Clone, Copy, Debug, PartialEq)]
enum RayEnd {
    /// A heated patch.
    Patch(u32),
    /// A surface of prescribed temperature (its material).
    Prescribed(u32),
    /// The open surroundings.
    Open,
}

/// One ray of a patch's hemisphere, cast once.
#[derive(Clone, Copy, Debug, PartialEq)]
struct CachedRay {
    dir: glam::DVec3,
    distance: f64,
    end: RayEnd,
    /// Whether the ray crosses the smoke's region (else the smoke cannot touch it).
    crosses_smoke: bool,
}

impl HeatHistory {
    /// The time up to which the record reaches, s.
    pub fn end_s(&self) -> f64 {
        self.start_s + (self.temperature.len().saturating_sub(1)) as f64 * self.record_interval_s
    }

    /// Interpolation of the record at `t`: (index, weight of the next record).
    fn slot(&self, t: f64) -> (usize, f32) {
        let x = ((t - self.start_s) / self.record_interval_s).max(0.0);
        let last = self.temperature.len() - 1;
        if x >= last as f64 {
            return (last, 0.0);
        }
        let k = x as usize;
        (k, (x - k as f64) as f32)
    }

    /// Heat stored in all slabs above their initial temperature (the room air's), J.
    pub fn heat_stored_j(&self, heating: &SurfaceHeating) -> f64 {
        self.state
            .slabs
            .iter()
            .zip(heating.patches.patches())
            .zip(self.air_k.iter())
            .map(
                |((s, p), air)| match (&heating.properties[p.material], &heating.grids[p.material]) {
                    (Some(props), Some(grid)) => s.stored_heat(props, grid, *air) * p.area_m2,
                    _ => 0.0,
                },
            )
            .sum()
    }
}

/// Surfaces that heat (see the module documentation): the patches, their materials'
/// properties, and the record, computed lazily as far as it is asked for.
#[derive(Debug)]
pub struct SurfaceHeating {
    config: HeatingConfig,
    patches: SurfacePatches,
    /// Elements of the hot sources' surfaces.
    sources: SurfacePatches,
    /// Per material, whether its surfaces are hot sources.
    source_materials: Vec<bool>,
    /// Points filling the mean flames, for their radiation.
    flame_points: Vec<FlamePoint>,
    properties: Vec<Option<ThermalProperties>>,
    grids: Vec<Option<SlabGrid>>,
    seed: u64,
    history: Mutex<Option<Arc<HeatHistory>>>,
}

/// The heating at one time: what [`crate::WorldAt`] asks about surfaces.
#[derive(Clone, Debug)]
pub struct HeatAt<'a> {
    heating: &'a SurfaceHeating,
    history: Arc<HeatHistory>,
    slot: (usize, f32),
}

impl HeatAt<'_> {
    /// The patch of a ray hit, if its surface heats.
    pub fn patch_of(&self, geometry: &Geometry, hit: &Hit) -> Option<usize> {
        if self.heating.properties.get(hit.material)?.is_none() {
            return None;
        }
        self.heating.patches.patch_of(geometry, hit)
    }

    fn lerp(&self, v: &[Vec<f32>], patch: usize) -> f64 {
        let (k, w) = self.slot;
        let a = v[k][patch];
        let b = v.get(k + 1).map_or(a, |r| r[patch]);
        f64::from(a + (b - a) * w)
    }

    /// A patch's face temperature (with its texture's offset), K.
    pub fn temperature(&self, patch: usize) -> f64 {
        let offset = self
            .history
            .texture
            .as_ref()
            .map_or(0.0, |t| f64::from(t.temperature_offset_k[patch]));
        self.lerp(&self.history.temperature, patch) + offset
    }

    /// A patch's emissivity offset from its texture (0 without one).
    pub fn emissivity_offset(&self, patch: usize) -> f64 {
        self.history
            .texture
            .as_ref()
            .map_or(0.0, |t| f64::from(t.emissivity_offset[patch]))
    }

    /// The diffuse LWIR (8-14 um) radiance incident on a patch, W/(m^2 sr).
    pub fn incident_lwir(&self, patch: usize) -> f64 {
        self.lerp(&self.history.incident_lwir, patch)
    }

    /// The record behind this time.
    pub fn history(&self) -> &HeatHistory {
        &self.history
    }
}

/// The radiance `(total, LWIR band)` leaving a surface of emissivity `e` at `t_s` that
/// reflects ambient surroundings at `amb`, W/(m^2 sr).
fn surface_radiance(e: f64, t_s: f64, amb: f64, lwir: &BandTable) -> (f64, f64) {
    (
        (e * t_s.powi(4) + (1.0 - e) * amb.powi(4)) * STEFAN_BOLTZMANN / std::f64::consts::PI,
        e * lwir.radiance(t_s) + (1.0 - e) * lwir.radiance(amb),
    )
}

impl SurfaceHeating {
    /// The heating of `geometry`'s surfaces whose material has `properties[material]`.
    ///
    /// The surfaces of the materials with `hot_sources[material]` (prescribed temperatures
    /// well above the ambient: fires, heaters) are radiation sources sampled explicitly, each
    /// cut into elements of `config.source_element_m` and seen from each patch along its own
    /// line with occlusion and smoke attenuation; the hemisphere rays see them at the
    /// ambient. (Sampled only by hemisphere rays, a small hot source lands on some patches
    /// and misses their neighbours, painting its silhouette along each ray's direction.)
    ///
    /// The `flames` radiate too: their mean luminous volume (no puffing: the surfaces respond
    /// over seconds), as points of a cylindrical grid, each emitting `kappa_P(T) c sigma T^4 /
    /// pi` per unit volume and solid angle (its soot's Planck-mean absorption; the flame taken
    /// as optically thin, which overstates the emission of its core by the order of its
    /// self-absorption, 10-30% for the built-in fires), seen along its own line with occlusion
    /// and smoke attenuation.
    pub fn new(
        geometry: &Geometry,
        properties: Vec<Option<ThermalProperties>>,
        hot_sources: Vec<bool>,
        flames: &[crate::flames::FlameVolume],
        config: HeatingConfig,
    ) -> Result<Self, SimError> {
        config.validate()?;
        for (k, p) in properties.iter().enumerate() {
            if let Some(p) = p {
                p.validate(&format!("materials[{k}].thermal"))?;
            }
        }
        let patches = SurfacePatches::new(
            geometry,
            |m| properties.get(m).is_some_and(Option::is_some),
            config.patch_vertical_m,
            config.patch_horizontal_m,
        )?;
        let source_materials: Vec<bool> = (0..properties.len())
            .map(|m| hot_sources.get(m).copied().unwrap_or(false) && properties[m].is_none())
            .collect();
        let sources = SurfacePatches::new(
            geometry,
            |m| source_materials.get(m).copied().unwrap_or(false),
            config.source_element_m,
            config.source_element_m,
        )?;
        let flame_points: Vec<FlamePoint> = flames
            .iter()
            .flat_map(|f| f.mean_points(12, 4, 8))
            .map(|(position, volume_m3, s)| FlamePoint {
                position,
                volume_m3,
                temperature_k: s.temperature_k,
                soot_g_m3: s.soot_g_m3,
            })
            .collect();
        let emitters = sources.len() + flame_points.len();
        if patches.len().saturating_mul(emitters) > MAX_SOURCE_PAIRS {
            return Err(SimError::invalid(
                "thermal.source_element_m",
                config.source_element_m,
                &format!(
                    "gives {} hot-source elements and flame points for {} patches: more than {MAX_SOURCE_PAIRS} pairs",
                    emitters,
                    patches.len()
                ),
            ));
        }
        let grids = properties
            .iter()
            .map(|p| p.as_ref().map(ThermalProperties::grid))
            .collect();
        Ok(Self {
            config,
            patches,
            sources,
            source_materials,
            flame_points,
            properties,
            grids,
            seed: 0,
            history: Mutex::new(None),
        })
    }

    /// Forgets the record (after the world's smoke or materials change).
    pub fn reset(&self) {
        *self.history.lock().unwrap_or_else(|p| p.into_inner()) = None;
    }

    /// Draws the texture from `seed` (the experiment's seed) and forgets the record.
    pub fn set_seed(&mut self, seed: u64) {
        if seed != self.seed {
            self.seed = seed;
            self.reset();
        }
    }

    /// The discretisation.
    pub fn config(&self) -> &HeatingConfig {
        &self.config
    }

    /// The patches.
    pub fn patches(&self) -> &SurfacePatches {
        &self.patches
    }

    /// The heating at time `t` of `world` (integrating as far as `t` first if needed; the
    /// record is the same whatever order times are asked in).
    pub fn at<'a>(&'a self, world: &World, t: f64) -> HeatAt<'a> {
        let history = self.history_until(world, t);
        let slot = history.slot(t);
        HeatAt {
            heating: self,
            history,
            slot,
        }
    }

    /// The latest scene time the heating can be simulated to within
    /// [`MAX_HEAT_RECORD_VALUES`] (with the minute of margin [`SurfaceHeating::history_until`]
    /// integrates beyond what is asked), s.
    pub fn horizon_s(&self) -> f64 {
        let records = MAX_HEAT_RECORD_VALUES / self.patches.patches().len().max(1);
        self.config.start_s + records.saturating_sub(1) as f64 * self.config.record_interval_s
            - 60.0
            - self.config.record_interval_s
    }

    /// The record, extended to at least `t` (in whole minutes beyond what is asked, so a run
    /// over many times integrates once).
    pub fn history_until(&self, world: &World, t: f64) -> Arc<HeatHistory> {
        let mut guard = self.history.lock().unwrap_or_else(|p| p.into_inner());
        let current = match guard.as_ref() {
            Some(h) if h.end_s() >= t => return h.clone(),
            Some(h) => (**h).clone(),
            None => self.initial(world),
        };
        let target = self.config.start_s
            + ((t - self.config.start_s) / 60.0).ceil().max(0.0) * 60.0
            + self.config.record_interval_s;
        let extended = Arc::new(self.integrate(world, current, target));
        *guard = Some(extended.clone());
        extended
    }

    fn initial(&self, world: &World) -> HeatHistory {
        let patches = self.patches.patches();
        // The room air, stratified about the area-weighted mean height of the surfaces; the
        // surfaces start in equilibrium with it.
        let gradient = self.config.texture.map_or(0.0, |t| t.stratification_k_per_m);
        let (za, a) = patches.iter().fold((0.0, 0.0), |(za, a), p| {
            (za + p.center.z * p.area_m2, a + p.area_m2)
        });
        let z_ref = if a > 0.0 { za / a } else { 0.0 };
        let air_k: Vec<f64> = patches
            .iter()
            .map(|p| world.ambient_k + gradient * (p.center.z - z_ref))
            .collect();
        let slabs: Vec<Slab> = patches
            .iter()
            .zip(&air_k)
            .map(|(p, air)| match &self.grids[p.material] {
                Some(grid) => Slab::uniform(grid.len(), *air),
                None => Slab::uniform(2, *air),
            })
            .collect();
        let texture = self
            .config
            .texture
            .map(|t| Arc::new(PatchTexture::new(&t, patches, self.seed)));
        let rays = self.cast_rays(world);
        let source_rays = self.cast_source_rays(world);
        let flame_rays = self.cast_flame_rays(world);
        let exterior = rays
            .iter()
            .zip(&source_rays)
            .zip(&flame_rays)
            .map(|((r, s), f)| {
                s.is_empty() && f.is_empty() && r.iter().all(|c| c.end == RayEnd::Open && !c.crosses_smoke)
            })
            .collect();
        let n = slabs.len();
        let lwir_amb = BandTable::shared(REFLECTION_BAND).radiance(world.ambient_k) as f32;
        let g_amb = STEFAN_BOLTZMANN * world.ambient_k.powi(4);
        HeatHistory {
            start_s: self.config.start_s,
            record_interval_s: self.config.record_interval_s,
            temperature: vec![slabs.iter().map(|s| s.face() as f32).collect()],
            incident_lwir: vec![vec![lwir_amb; n]],
            state: IntegrationState {
                t: self.config.start_s,
                slabs,
                g_total: vec![g_amb; n],
                g_lwir: vec![f64::from(lwir_amb) * std::f64::consts::PI; n],
                next_radiation: self.config.start_s,
                rays: Arc::new(rays),
                source_rays: Arc::new(source_rays),
                flame_rays: Arc::new(flame_rays),
                exterior: Arc::new(exterior),
            },
            texture,
            air_k: Arc::new(air_k),
            heat_in_j: 0.0,
        }
    }

    /// Every patch's hemisphere rays and what they meet.
    fn cast_rays(&self, world: &World) -> Vec<Vec<CachedRay>> {
        let bounds = world.smoke.field.bounds();
        let max_range = 100.0;
        self.patches
            .patches()
            .par_iter()
            .map(|p| {
                let origin = p.center + p.normal * 1e-4;
                hemisphere_directions(p.normal, self.config.rays_per_patch)
                    .into_iter()
                    .map(|dir| {
                        let hit = world.geometry.closest_hit(origin, dir, max_range);
                        let (distance, end) = match hit {
                            Some(h) => (
                                h.distance,
                                match self.properties.get(h.material) {
                                    Some(Some(_)) => self
                                        .patches
                                        .patch_of(&world.geometry, &h)
                                        .map_or(RayEnd::Prescribed(h.material as u32), |k| {
                                            RayEnd::Patch(k as u32)
                                        }),
                                    _ => RayEnd::Prescribed(h.material as u32),
                                },
                            ),
                            None => (max_range, RayEnd::Open),
                        };
                        CachedRay {
                            dir,
                            distance,
                            end,
                            crosses_smoke: bounds
                                .is_some_and(|b| b.chord(origin, origin + dir * distance).is_some()),
                        }
                    })
                    .collect()
            })
            .collect()
    }

    /// Every patch's lines to the hot-source elements it sees: both faces turned toward each
    /// other and nothing else in between.
    fn cast_source_rays(&self, world: &World) -> Vec<Vec<SourceRay>> {
        let elements = self.sources.patches();
        self.rays_to(
            world,
            elements,
            |e| e.center,
            |p, e, origin, dir, r| {
                let (cos_r, cos_s) = (dir.dot(p.normal), -dir.dot(e.normal));
                if cos_r <= 0.0 || cos_s <= 0.0 {
                    return None;
                }
                let visible = match world.geometry.closest_hit(origin, dir, r + 1e-3) {
                    None => true,
                    Some(h) => h.object == e.object || h.distance >= r - 1e-4,
                };
                // On-axis irradiance of a disc of the element's area: exact as r -> 0 and the
                // point-source law far away.
                visible.then(|| cos_r * cos_s * e.area_m2 / (r * r + e.area_m2 / std::f64::consts::PI))
            },
        )
    }

    /// Every patch's lines to the flame points it sees (in front of it, nothing between).
    fn cast_flame_rays(&self, world: &World) -> Vec<Vec<SourceRay>> {
        self.rays_to(
            world,
            &self.flame_points,
            |f| f.position,
            |p, f, origin, dir, r| {
                let cos_r = dir.dot(p.normal);
                if cos_r <= 0.0 || world.geometry.closest_hit(origin, dir, r).is_some() {
                    return None;
                }
                // Irradiance per unit emission (W/(m^3 sr)): cos / r^2 times the point's volume, r
                // held at the cell's size near the flame.
                Some(cos_r * f.volume_m3 / (r * r).max(f.volume_m3.powf(2.0 / 3.0)))
            },
        )
    }

    /// For every patch (in parallel, in patch order), the lines from just off its front face
    /// to each target's `position` (in target order) where `factor(patch, target, origin, dir,
    /// distance)` gives the line's irradiance factor (none: not seen); a target closer than
    /// 1 um is skipped.
    fn rays_to<T: Sync>(
        &self,
        world: &World,
        targets: &[T],
        position: impl Fn(&T) -> glam::DVec3 + Sync,
        factor: impl Fn(&Patch, &T, glam::DVec3, glam::DVec3, f64) -> Option<f64> + Sync,
    ) -> Vec<Vec<SourceRay>> {
        let bounds = world.smoke.field.bounds();
        self.patches
            .patches()
            .par_iter()
            .map(|p| {
                let origin = p.center + p.normal * 1e-4;
                let mut out = Vec::new();
                for (k, target) in targets.iter().enumerate() {
                    let at = position(target);
                    let to = at - origin;
                    let r = to.length();
                    if r < 1e-6 {
                        continue;
                    }
                    let dir = to / r;
                    let Some(factor) = factor(p, target, origin, dir, r) else {
                        continue;
                    };
                    out.push(SourceRay {
                        element: k as u32,
                        dir,
                        distance: r,
                        factor,
                        crosses_smoke: bounds.is_some_and(|b| b.chord(origin, at).is_some()),
                    });
                }
                out
            })
            .collect()
    }

    /// Integrates `history` on to `t_end`.
    fn integrate(&self, world: &World, mut history: HeatHistory, t_end: f64) -> HeatHistory {
        let cfg = self.config;
        let tables = RadiationTables {
            lwir: BandTable::shared(REFLECTION_BAND),
            planck_mean: PlanckMeanTable::new(&world.smoke.optics),
            lwir_absorption: world
                .smoke
                .optics
                .band_mass_absorption(REFLECTION_BAND, world.ambient_k),
        };
        let steps_per_record = (cfg.record_interval_s / cfg.step_s).round().max(1.0) as usize;
        let dt = cfg.record_interval_s / steps_per_record as f64;
        while history.end_s() < t_end {
            for _ in 0..steps_per_record {
                if history.state.t >= history.state.next_radiation - 1e-9 {
                    self.update_radiation(world, &tables, &mut history.state);
                    history.state.next_radiation += cfg.radiation_interval_s;
                }
                let heat = self.conduction_step(world, &mut history, dt);
                // Summed in patch order: the same for any thread count.
                history.heat_in_j += heat.iter().sum::<f64>();
                history.state.t += dt;
            }
            let state = &history.state;
            history
                .temperature
                .push(state.slabs.iter().map(|s| s.face() as f32).collect());
            history.incident_lwir.push(
                state
                    .g_lwir
                    .iter()
                    .map(|g| (g / std::f64::consts::PI) as f32)
                    .collect(),
            );
        }
        history
    }

    /// Every patch's incident irradiance (total and LWIR band) at the state's time, from the
    /// laminar mean smoke: the structure's fluctuations average out over the minutes a wall
    /// takes to warm.
    fn update_radiation(&self, world: &World, tables: &RadiationTables, state: &mut IntegrationState) {
        let t = state.t;
        let amb = world.ambient_k;
        let lwir = &*tables.lwir;
        let g_amb = STEFAN_BOLTZMANN * amb.powi(4);
        let lwir_amb = lwir.radiance(amb);
        let open = (g_amb / std::f64::consts::PI, lwir_amb);
        // The hot sources' radiance over the ambient's, and the mass absorption
        // (Planck mean at the source's temperature) their radiation meets.
        let excess: Vec<(f64, f64, f64)> = self
            .sources
            .patches()
            .iter()
            .map(|e| {
                let m = &world.materials[e.material];
                let t_s = m.temperature.at(t);
                let (a, b) = surface_radiance(m.emissivity, t_s, amb, lwir);
                (a - open.0, b - open.1, tables.planck_mean.at(t_s))
            })
            .collect();
        // The flame points' emission per unit volume and solid angle (total, band)
        // and the Planck-mean absorption their radiation meets in the smoke.
        let flame_emission: Vec<(f64, f64, f64)> = self
            .flame_points
            .iter()
            .map(|f| {
                let kappa = tables.planck_mean.at(f.temperature_k);
                (
                    kappa * f.soot_g_m3 * STEFAN_BOLTZMANN * f.temperature_k.powi(4) / std::f64::consts::PI,
                    tables.lwir_absorption * f.soot_g_m3 * lwir.radiance(f.temperature_k),
                    kappa,
                )
            })
            .collect();
        let at = RadiationAt {
            world,
            tables,
            smoke: world.smoke.field.at(t),
            t,
            open,
            faces: state.slabs.iter().map(Slab::face).collect(),
            excess,
            flame_emission,
        };
        let patches = self.patches.patches();
        let received: Vec<(f64, f64)> = patches
            .par_iter()
            .zip(state.rays.par_iter())
            .zip(state.source_rays.par_iter())
            .zip(state.flame_rays.par_iter())
            .zip(state.exterior.par_iter())
            .map(|((((p, rays), source_rays), flame_rays), exterior)| {
                if *exterior {
                    return (g_amb, lwir_amb * std::f64::consts::PI);
                }
                self.received(&at, p, rays, [source_rays, flame_rays])
            })
            .collect();
        for (i, (g, b)) in received.into_iter().enumerate() {
            state.g_total[i] = g;
            state.g_lwir[i] = b;
        }
    }

    /// The irradiance (total, LWIR band) patch `p` receives along its hemisphere's `rays` and
    /// its rays to the hot surfaces' elements and the flame points (`sources`).
    fn received(
        &self,
        at: &RadiationAt,
        p: &Patch,
        rays: &[CachedRay],
        sources: [&Vec<SourceRay>; 2],
    ) -> (f64, f64) {
        let (world, tables, smoke) = (at.world, at.tables, at.smoke.as_ref());
        let (amb, lwir) = (world.ambient_k, &*tables.lwir);
        let patches = self.patches.patches();
        let origin = p.center + p.normal * 1e-4;
        let (mut total, mut band) = (0.0, 0.0);
        for r in rays {
            let leaving = match r.end {
                RayEnd::Open => at.open,
                RayEnd::Patch(k) => {
                    let q = &patches[k as usize];
                    surface_radiance(
                        world.materials[q.material].emissivity,
                        at.faces[k as usize],
                        amb,
                        lwir,
                    )
                }
                // Hot sources come in below, explicitly.
                RayEnd::Prescribed(m) if self.source_materials[m as usize] => at.open,
                RayEnd::Prescribed(m) => {
                    let m = &world.materials[m as usize];
                    surface_radiance(m.emissivity, m.temperature.at(at.t), amb, lwir)
                }
            };
            let (a, b) = if r.crosses_smoke {
                through_smoke(
                    smoke,
                    &tables.planck_mean,
                    lwir,
                    tables.lwir_absorption,
                    origin,
                    r.dir,
                    r.distance,
                    leaving,
                )
            } else {
                leaving
            };
            total += a;
            band += b;
        }
        let k = std::f64::consts::PI / rays.len().max(1) as f64;
        let (mut src_total, mut src_band) = (0.0, 0.0);
        // Hot surfaces' elements and flame points: the same sum over their rays, each with its
        // own emission table.
        for (rays, emission) in [(sources[0], &at.excess[..]), (sources[1], &at.flame_emission[..])] {
            for r in rays {
                let (e_total, e_band, kappa_total) = emission[r.element as usize];
                let (t_total, t_band) = if r.crosses_smoke {
                    transmittance(
                        smoke,
                        kappa_total,
                        tables.lwir_absorption,
                        origin,
                        r.dir,
                        r.distance,
                    )
                } else {
                    (1.0, 1.0)
                };
                src_total += e_total * t_total * r.factor;
                src_band += e_band * t_band * r.factor;
            }
        }
        (total * k + src_total, band * k + src_band)
    }

    /// One conduction step of `dt` of every patch's slab under convection from the local gas
    /// (the smoke's at the step's middle, over the room air's stratification) and the
    /// radiation last computed; the heat each patch took in, J.
    fn conduction_step(&self, world: &World, history: &mut HeatHistory, dt: f64) -> Vec<f64> {
        let amb = world.ambient_k;
        let patches = self.patches.patches();
        let state = &mut history.state;
        let smoke = world.smoke.field.at(state.t + 0.5 * dt);
        let g_amb = STEFAN_BOLTZMANN * amb.powi(4);
        let air_k = history.air_k.clone();
        state
            .slabs
            .par_iter_mut()
            .zip(patches.par_iter())
            .zip(state.g_total.par_iter())
            .zip(air_k.par_iter())
            .map_init(SlabScratch::default, |scratch, (((slab, p), g), air)| {
                let (Some(props), Some(grid)) = (&self.properties[p.material], &self.grids[p.material])
                else {
                    return 0.0;
                };
                let eps = world.materials[p.material].emissivity;
                let t_s = slab.face();
                // The smoke's gas temperature, over the room air's stratification.
                let t_gas = smoke.gas_temperature(p.center + p.normal * 0.02) + (air - amb);
                // At rest with its air, surroundings and core: nothing changes.
                if (t_gas - air).abs() < 1e-6 && (g - g_amb).abs() < 1e-6 * g_amb && slab.is_at(*air, 1e-9) {
                    return 0.0;
                }
                let vertical = p.normal.z.abs() < std::f64::consts::FRAC_1_SQRT_2;
                let h = self.config.convection_scale * natural_convection_h(vertical, t_gas - t_s);
                let front = FaceFlux {
                    flux: h * (t_gas - t_s) + eps * (g - STEFAN_BOLTZMANN * t_s.powi(4)),
                    derivative: -4.0 / 3.0 * h - 4.0 * eps * STEFAN_BOLTZMANN * t_s.powi(3),
                };
                // An exposed back face: natural convection and radiation to the
                // ambient air and surroundings, linearised (one coefficient).
                let back_h = match props.back {
                    BackFace::Insulated => 0.0,
                    BackFace::Ambient => {
                        let t_b = slab.back();
                        let radiative = eps * STEFAN_BOLTZMANN * (t_b * t_b + air * air) * (t_b + air);
                        self.config.convection_scale * natural_convection_h(vertical, t_b - air) + radiative
                    }
                };
                let (f, b) = slab.step(props, grid, dt, front, back_h, *air, scratch);
                (f + b) * dt * p.area_m2
            })
            .collect()
    }
}

/// The tables the radiation update reads: the LWIR band's radiance, the smoke's Planck-mean
/// absorption by temperature, and its LWIR band mass absorption (m^2/g).
struct RadiationTables {
    lwir: Arc<BandTable>,
    planck_mean: PlanckMeanTable,
    lwir_absorption: f64,
}

/// What every patch's radiation reads at one instant `t`: the laminar smoke, the open
/// surroundings' radiance (total, band), the heated patches' face temperatures, and the hot
/// sources' and flame points' emission with the absorption their radiation meets.
struct RadiationAt<'a> {
    world: &'a World,
    tables: &'a RadiationTables,
    smoke: Box<dyn SmokeState + 'a>,
    t: f64,
    open: (f64, f64),
    faces: Vec<f64>,
    excess: Vec<(f64, f64, f64)>,
    flame_emission: Vec<(f64, f64, f64)>,
}
