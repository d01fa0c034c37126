//! Radiative transfer along one camera ray: what a pixel sees through the smoke.

use super::DepthParams;
use crate::WorldAt;
use crate::flames::{GLOW_THRESHOLD_K, HotSource, cross_flame, illumination};
use crate::geometry::Viewpoint;
use crate::lighting::{REFERENCE_ILLUMINANCE_LX, RoomLight};
use crate::radiometry::{Band, BandTable};
use glam::DVec3;

/// Gauss-Legendre nodes and weights on [-1, 1], 4 points (exact for polynomials of degree 7).
const GL4: [(f64, f64); 4] = [
    (-0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
    (-0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
];

/// Largest optical depth and length of one quadrature panel where the gas temperature varies
/// along a smoke piece; 4-point Gauss-Legendre on such panels keeps the relative error of the
/// path emission below 1e-6 (tested).
const PANEL_TAU: f64 = 0.5;
const PANEL_M: f64 = 1.0;

/// `1 - e^(-x)` for `x >= 0`: a degree-7 Taylor polynomial below 0.05 (relative error under
/// 2e-14; most smoke pieces of a turbulent layer are that thin in the LWIR), else `exp_m1`.
#[inline(always)]
fn one_minus_exp_neg(x: f64) -> f64 {
    if x < 0.05 {
        x * (1.0
            - x * (0.5
                - x * (1.0 / 6.0 - x * (1.0 / 24.0 - x * (1.0 / 120.0 - x * (1.0 / 720.0 - x / 5040.0))))))
    } else {
        -(-x).exp_m1()
    }
}

/// Most spectral slices an LWIR camera's band is cut into.
pub const MAX_LWIR_SLICES: usize = 16;

/// One spectral slice of an LWIR camera's band: its band-radiance table and the smoke's
/// extinction and absorption there (see [`crate::smoke::SmokeOptics::lwir_sub_bands`]).
#[derive(Clone, Copy, Debug)]
pub struct LwirSlice<'a> {
    /// Blackbody radiance of the slice.
    pub table: &'a BandTable,
    /// Mass-specific extinction over the slice, m^2/g.
    pub mass_extinction: f64,
    /// Mass-specific absorption over the slice, m^2/g.
    pub mass_absorption: f64,
}

/// The LWIR band radiance (W / (m^2 sr)) reaching the viewpoint's origin along the unit
/// direction `dir`, summed over the band's spectral `slices` (at most [`MAX_LWIR_SLICES`]):
///
/// `L = sum over slices of tau_i (eps Lb_i(T_s) + (1 - eps) Lb_i(T_surr)) + integral of
/// kappa_i Lb_i(T_gas) tau_i(0, s) ds`
///
/// where `tau_i` is the slice's transmittance to the first surface (Beer-Lambert, eq. 25, with
/// the smoke's extinction over the slice), `kappa_i` the absorption part of that extinction
/// (eq. 26), `Lb_i` the slice's share of the band radiance of eq. 24 and the integral the
/// smoke's own emission. Soot's extinction falls by about 40% across 8-14 um, so one
/// wavelength for the whole band would misstate the transmittance of a thick layer. Over a
/// smoke piece of constant concentration and temperature the emission integral is exact,
/// `kappa Lb (1 - e^(-beta L)) / beta`; where the temperature varies it is integrated by
/// 4-point Gauss-Legendre panels of optical depth at most 0.5. A ray meeting nothing sees the
/// surroundings at `surroundings_k` through the smoke. `T_surr` is the blackbody temperature of
/// the LWIR radiance incident on the surface where the world's heating traced it (with
/// `reflection`, the 8-14 um band's table), else `surroundings_k`. Flame volumes on the way
/// ([`crate::flames::cross_flame`]) add their soot's emission per slice, attenuated by the
/// smoke before them, and dim the surface behind them.
#[inline]
pub fn lwir_radiance_along(
    world: &WorldAt,
    view: &Viewpoint,
    slices: &[LwirSlice],
    dir: DVec3,
    max_range_m: f64,
    surroundings_k: f64,
    reflection: Option<&BandTable>,
) -> f64 {
    let n = slices.len().min(MAX_LWIR_SLICES);
    let slices = &slices[..n];
    let origin = view.origin();
    let mut surface = [0.0_f64; MAX_LWIR_SLICES];
    let end = surface_radiance(
        world,
        view,
        slices,
        (dir, max_range_m),
        surroundings_k,
        reflection,
        &mut surface,
    );
    let mut path = [0.0_f64; MAX_LWIR_SLICES];
    let mass_path = smoke_emission(world, origin, dir, end, slices, &mut path);
    for i in 0..n {
        surface[i] *= (-slices[i].mass_extinction * mass_path).exp();
    }
    // Flames in front of the surface (the smoke's own emission is taken as in front of them).
    if !world.flames.is_empty() {
        let mut absorption = [0.0_f64; MAX_LWIR_SLICES];
        let mut extinction = [0.0_f64; MAX_LWIR_SLICES];
        for ((a, e), slice) in absorption.iter_mut().zip(extinction.iter_mut()).zip(slices) {
            (*a, *e) = (slice.mass_absorption, slice.mass_extinction);
        }
        through_flames(
            world,
            origin,
            dir,
            end,
            &absorption[..n],
            &extinction[..n],
            |i, t| slices[i].table.radiance(t),
            &mut surface[..n],
        );
    }
    (0..n).map(|i| surface[i] + path[i]).sum()
}

/// The radiance per slice leaving the first surface along `dir` (within `max_range_m`) toward
/// the viewpoint, into `surface`: emitted plus reflected, the reflected part the radiance incident
/// on the surface where the heating traced it (with `reflection`), else the surroundings'; the
/// surroundings' where the ray meets nothing. Returns the distance to the surface (`max_range_m` if none).
#[inline(always)]
fn surface_radiance(
    world: &WorldAt,
    view: &Viewpoint,
    slices: &[LwirSlice],
    (dir, max_range_m): (DVec3, f64),
    surroundings_k: f64,
    reflection: Option<&BandTable>,
    surface: &mut [f64; MAX_LWIR_SLICES],
) -> f64 {
    match view.closest_hit(dir, max_range_m) {
        Some(hit) => {
            let s = world.surface(&hit);
            // Reflected: the radiance actually incident where the heating traced it (the hot
            // layer and warm surfaces in view), as the blackbody temperature of its 8-14 um
            // band radiance; the uniform surroundings elsewhere.
            let reflected_k = match (reflection, world.incident_lwir(&hit)) {
                (Some(table), Some(l)) => table.temperature(l),
                _ => surroundings_k,
            };
            for (out, slice) in surface.iter_mut().zip(slices) {
                *out = s.emissivity * slice.table.radiance(s.temperature_k)
                    + (1.0 - s.emissivity) * slice.table.radiance(reflected_k);
            }
            hit.distance
        }
        None => {
            for (out, slice) in surface.iter_mut().zip(slices) {
                *out = slice.table.radiance(surroundings_k);
            }
            max_range_m
        }
    }
}

/// The smoke's own emission per slice reaching `origin` along `dir` from before `end`, added
/// to `path`: exact over a piece of constant temperature, by Gauss-Legendre panels where it
/// varies (see [`lwir_radiance_along`]). Returns the mass path to `end` (g/m^2).
#[inline(always)]
fn smoke_emission(
    world: &WorldAt,
    origin: DVec3,
    dir: DVec3,
    end: f64,
    slices: &[LwirSlice],
    path: &mut [f64; MAX_LWIR_SLICES],
) -> f64 {
    let k_max = slices.iter().map(|s| s.mass_extinction).fold(0.0, f64::max);
    let state = &world.smoke.state;
    // Mass path so far (g/m^2): slice i's optical depth is its extinction times this; and
    // each slice's transmittance from the origin, carried piece to piece (one exponential
    // per piece and slice).
    let mut mass_path = 0.0_f64;
    let mut transmittance = [1.0_f64; MAX_LWIR_SLICES];
    state.for_each_segment(origin, origin + dir * end, &mut |piece| {
        let c = piece.mass_concentration;
        let length = piece.s_end - piece.s_start;
        match piece.temperature_k {
            Some(t) => {
                for ((acc, before), slice) in path.iter_mut().zip(transmittance.iter_mut()).zip(slices) {
                    let beta = slice.mass_extinction * c;
                    let optical = beta * length;
                    let absorbed = one_minus_exp_neg(optical);
                    let factor = if optical > 1e-9 {
                        absorbed / beta
                    } else {
                        length * (1.0 - 0.5 * optical)
                    };
                    *acc += slice.mass_absorption * c * slice.table.radiance(t) * *before * factor;
                    *before *= 1.0 - absorbed;
                }
            }
            None => {
                let beta_max = k_max * c;
                let panels = ((beta_max * length / PANEL_TAU).max(length / PANEL_M).ceil() as usize).max(1);
                let h = length / panels as f64;
                for p in 0..panels {
                    let a = p as f64 * h;
                    for (x, w) in GL4 {
                        let s = a + 0.5 * h * (x + 1.0);
                        let t = state.gas_temperature(origin + dir * (piece.s_start + s));
                        let m = mass_path + c * s;
                        for (acc, slice) in path.iter_mut().zip(slices) {
                            *acc += 0.5
                                * h
                                * w
                                * slice.mass_absorption
                                * c
                                * slice.table.radiance(t)
                                * (-slice.mass_extinction * m).exp();
                        }
                    }
                }
                for (before, slice) in transmittance.iter_mut().zip(slices) {
                    *before *= (-slice.mass_extinction * c * length).exp();
                }
            }
        }
        mass_path += c * length;
    });
    mass_path
}

/// The flames of `world` crossed by the ray `origin + s dir` before `end`, per spectral slice:
/// each dims `behind[i]` (the radiance from beyond it) by its optical depth at the soot's mass
/// absorption `absorption[i]` and adds its emission (`radiance(i, T)`), attenuated by the
/// smoke between the origin and the flame (mass extinction `extinction[i]`).
#[allow(clippy::too_many_arguments)]
fn through_flames(
    world: &WorldAt,
    origin: DVec3,
    dir: DVec3,
    end: f64,
    absorption: &[f64],
    extinction: &[f64],
    radiance: impl Fn(usize, f64) -> f64,
    behind: &mut [f64],
) {
    for flame in world.flames {
        let Some(chord) = flame.chord(origin, dir, end) else {
            continue;
        };
        let crossing = cross_flame(
            flame,
            origin,
            dir,
            chord,
            world.t,
            flame.step_m(),
            absorption,
            &radiance,
        );
        if crossing.optical_depth[0] <= 0.0 {
            continue;
        }
        let before = world.smoke.state.mass_path(origin, origin + dir * chord.0);
        for (i, l) in behind.iter_mut().enumerate() {
            *l = *l * (-crossing.optical_depth[i]).exp()
                + crossing.emission[i] * (-extinction[i] * before).exp();
        }
    }
}

/// Visible band radiance, W / (m^2 sr), of a white surface under the reference room lighting
/// ([`REFERENCE_ILLUMINANCE_LX`], 500 lux): the unit of relative visual radiance.
pub const WHITE_SURFACE_W_M2_SR: f64 = 0.23;

/// The visible radiance (relative: a white Lambertian surface under [`REFERENCE_ILLUMINANCE_LX`]
/// seen by a camera of `ambient` 1 is 1) reaching the origin along `dir`, by Koschmieder's law
/// generalised to a varying medium and a room light that varies in space:
/// `L = tau (albedo ambient E / E_ref + incandescence) + integral of omega beta ambient
/// E_0 / (4 E_ref) tau(0, s) ds`, where `E` is the illuminance on the surface and `E_0` the
/// scalar illuminance in the smoke ([`RoomLight`]: uniform without luminaires, `E = E_ref`,
/// `E_0 = 4 E_ref`; with luminaires their direct light with occlusion and extinction plus the
/// interreflected light), the smoke scattering isotropically with its single-scattering albedo
/// `omega`. Over each smoke piece the in-scattered light is exact for a uniform light,
/// `omega ambient (1 - e^(-beta L))` attenuated by what lies before it; with luminaires the
/// piece is cut into steps of the tabulated field's spacing, each exact for its midpoint's
/// light. Surfaces hotter than 700 K add their Planck incandescence in `band`, and hot sources
/// light every surface (flame light, [`crate::flames::illumination`]). Flame volumes on the way
/// add their soot's incandescence and dim what lies behind them.
#[allow(clippy::too_many_arguments)]
pub fn visual_radiance_along(
    world: &WorldAt,
    view: &Viewpoint,
    dir: DVec3,
    max_range_m: f64,
    mass_extinction: f64,
    albedo: f64,
    ambient: f64,
    light: &RoomLight,
    background: f64,
    band: Band,
    sources: &[HotSource],
) -> f64 {
    let origin = view.origin();
    let (end, surface) = match view.closest_hit(dir, max_range_m) {
        Some(hit) => {
            let s = world.surface(&hit);
            let glow = if s.temperature_k > GLOW_THRESHOLD_K {
                s.emissivity * band.radiance(s.temperature_k) / WHITE_SURFACE_W_M2_SR
            } else {
                0.0
            };
            let flame_light = if sources.is_empty() {
                0.0
            } else {
                illumination(
                    world,
                    sources,
                    hit.point_in_world,
                    hit.normal_in_world,
                    band,
                    mass_extinction,
                ) / WHITE_SURFACE_W_M2_SR
            };
            let room = if light.is_uniform() {
                ambient
            } else {
                ambient * light.illuminance_lx(world, hit.point_in_world, hit.normal_in_world)
                    / REFERENCE_ILLUMINANCE_LX
            };
            (hit.distance, s.albedo * (room + flame_light) + glow)
        }
        None => (max_range_m, background),
    };
    let mut tau = 0.0_f64;
    let mut airlight = 0.0;
    let uniform = light.is_uniform();
    let spacing = light.field_spacing_m();
    world
        .smoke
        .state
        .for_each_segment(origin, origin + dir * end, &mut |piece| {
            let length = piece.s_end - piece.s_start;
            let optical = mass_extinction * piece.mass_concentration * length;
            if uniform {
                airlight += albedo * ambient * (-tau).exp() * -(-optical).exp_m1();
                tau += optical;
                return;
            }
            if optical <= 0.0 {
                return;
            }
            let steps = ((length / spacing).ceil() as usize).clamp(1, 64);
            let (h, step_optical) = (length / steps as f64, optical / steps as f64);
            let transmitted = -(-step_optical).exp_m1();
            for k in 0..steps {
                let mid = origin + dir * (piece.s_start + (k as f64 + 0.5) * h);
                let scalar = light.scalar_illuminance_lx(mid);
                airlight +=
                    albedo * ambient * scalar / (4.0 * REFERENCE_ILLUMINANCE_LX) * (-tau).exp() * transmitted;
                tau += step_optical;
            }
        });
    // Flames: the soot's incandescence in the band (absorption = the smoke optics' soot at
    // the band, extinction times one minus the albedo), as for the LWIR.
    let mut through = [surface * (-tau).exp()];
    through_flames(
        world,
        origin,
        dir,
        end,
        &[mass_extinction * (1.0 - albedo)],
        &[mass_extinction],
        |_, t| band.radiance(t) / WHITE_SURFACE_W_M2_SR,
        &mut through,
    );
    let [through] = through;
    through + airlight
}

/// What a structured-light pixel sees: the depth it decodes, if any.
///
/// Pattern signal `S = rho cos T^2 / (pi R^2)` (the projector beside the camera, two-way
/// transmittance at the projector's wavelength); smoke backscatter of the pattern
/// `B = integral of beta_pi T^2 / r^2 dr` (midpoint panels of optical depth and length at most
/// 0.25 over each smoke piece); ambient near-infrared `A` (the surface's own incandescence and
/// the flame light it reflects, in units of `ambient_unit_w_m2_sr`). The surface's depth is
/// decoded when `S >= min_signal` and `S >= min_contrast (B + A)`; a dense smoke layer is
/// decoded instead when its backscatter wins the same way, at the range where the two-way
/// transmittance has fallen to a quarter. Returns the range along the ray, m.
#[allow(clippy::too_many_arguments)]
pub fn structured_light_range(
    world: &WorldAt,
    view: &Viewpoint,
    dir: DVec3,
    p: &DepthParams,
    mass_extinction: f64,
    mass_backscatter: f64,
    sources: &[HotSource],
) -> Option<f64> {
    let origin = view.origin();
    let hit = view.closest_hit(dir, p.max_depth_m * 2.0);
    let end = hit.map_or(p.max_depth_m * 2.0, |h| h.distance);
    let mut pieces: [(f64, f64, f64); 4] = [(0.0, 0.0, 0.0); 4];
    let mut n = 0;
    world
        .smoke
        .state
        .for_each_segment(origin, origin + dir * end, &mut |s| {
            if n < pieces.len() {
                pieces[n] = (s.s_start.max(0.05), s.s_end, s.mass_concentration);
                n += 1;
            }
        });
    let mut tau = 0.0_f64;
    let mut backscatter = 0.0_f64;
    let mut quarter_range = None;
    for &(a, b, m) in &pieces[..n] {
        if b <= a {
            continue;
        }
        let alpha = mass_extinction * m;
        let beta_pi = mass_backscatter * m;
        let panels = ((alpha * (b - a) / 0.25).max((b - a) / 0.25).ceil() as usize).clamp(1, 200);
        let h = (b - a) / panels as f64;
        for k in 0..panels {
            let r = a + (k as f64 + 0.5) * h;
            let t2 = (-2.0 * (tau + alpha * (r - a))).exp();
            backscatter += beta_pi * t2 / (r * r) * h;
            if quarter_range.is_none() && t2 < 0.25 {
                quarter_range = Some(r);
            }
        }
        tau += alpha * (b - a);
    }
    let (signal, ambient) = match hit {
        Some(h) => {
            let s = world.surface(&h);
            let cos = h.normal_in_world.dot(-dir).clamp(0.0, 1.0);
            let t2 = (-2.0 * tau).exp();
            let glow = if s.temperature_k > GLOW_THRESHOLD_K {
                s.emissivity * p.band.radiance(s.temperature_k)
            } else {
                0.0
            };
            let reflected = if sources.is_empty() {
                0.0
            } else {
                s.reflectivity_905
                    * illumination(
                        world,
                        sources,
                        h.point_in_world,
                        h.normal_in_world,
                        p.band,
                        mass_extinction,
                    )
            };
            (
                s.reflectivity_905 * cos * t2 / (std::f64::consts::PI * h.distance * h.distance),
                (glow + reflected) * t2.sqrt() / p.ambient_unit_w_m2_sr,
            )
        }
        None => (0.0, 0.0),
    };
    if signal >= p.min_signal && signal >= p.min_contrast * (backscatter + ambient) {
        return hit.map(|h| h.distance);
    }
    if backscatter >= p.min_signal && backscatter >= p.min_contrast * (signal + ambient) {
        return quarter_range;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::smoke::{AxisBox, Smoke, SmokeKind, SmokeOptics, TwoZoneLayer};
    use crate::{Geometry, Material, ObjectSpec, RigidTransform, ShapeKind, Temperature, Timeline, World};

    /// Property: the series for `1 - e^(-x)` agrees with `exp_m1` to 2e-14 relative on both
    /// sides of its switch and at tiny depths.
    #[test]
    fn one_minus_exp_neg_is_exact() {
        for k in 0..=2000 {
            let x = if k == 0 { 1e-12 } else { 0.1 * k as f64 / 2000.0 };
            let exact = -(-x).exp_m1();
            let got = one_minus_exp_neg(x);
            assert!((got - exact).abs() <= 2e-14 * exact, "{x}: {got} vs {exact}");
        }
    }

    fn wall_world(temperature_k: f64, smoke: Smoke) -> World {
        World {
            geometry: Geometry::new(vec![ObjectSpec {
                name: "wall".into(),
                shape: ShapeKind::Cuboid {
                    half_extents: DVec3::new(0.1, 10.0, 10.0),
                },
                world_from_object: RigidTransform::from_translation(DVec3::new(6.1, 0.0, 1.0)),
                material: 0,
            }])
            .unwrap(),
            materials: vec![Material {
                name: "black".into(),
                emissivity: 1.0,
                temperature: Temperature::Constant(temperature_k),
                reflectivity_905: 0.1,
                albedo: 0.5,
                radar_reflectivity: 0.3,
                soot: None,
            }],
            smoke,
            ambient_k: 293.15,
            heating: None,
            flames: Vec::new(),
            luminaires: Vec::new(),
        }
    }

    /// The band radiance from a black wall at 310 K along `dir`, by midpoint integration of
    /// the point concentration and temperature over `n` steps: (radiance, path emission).
    fn fine_radiance(
        at: &WorldAt,
        view: &Viewpoint,
        dir: DVec3,
        k_ext: f64,
        k_abs: f64,
        n: usize,
    ) -> (f64, f64) {
        let origin = view.origin();
        let hit = view.closest_hit(dir, 100.0).unwrap();
        let h = hit.distance / n as f64;
        let (mut tau, mut path) = (0.0, 0.0);
        for k in 0..n {
            let p = origin + dir * ((k as f64 + 0.5) * h);
            let m = at.smoke.state.mass_concentration(p);
            let beta = k_ext * m;
            path += k_abs
                * m
                * Band::TAU_A35.radiance(at.smoke.state.gas_temperature(p))
                * (-(tau + 0.5 * beta * h)).exp()
                * h;
            tau += beta * h;
        }
        (Band::TAU_A35.radiance(310.0) * (-tau).exp() + path, path)
    }

    /// Property: the path emission through a two-zone layer (temperature varying along the
    /// ray) matches a fine numerical integral of `kappa Lb(T(s)) tau(0, s)` to 1e-6, and the
    /// transmitted surface term is exact.
    #[test]
    fn path_emission_matches_fine_integral() {
        let smoke = Smoke {
            field: Box::new(TwoZoneLayer {
                region: AxisBox::new(DVec3::new(0.0, -5.0, 0.0), DVec3::new(6.0, 5.0, 2.44)),
                interface_height: Timeline::constant(1.0),
                concentration: Timeline::constant(0.47),
                lower_layer_fraction: 0.0,
                front_source_x: 6.0,
                front_speed_m_s: 1.0,
                front_start_time_s: -100.0,
                ambient_k: 293.15,
                ceiling_temperature_source: Timeline::constant(400.0),
                ceiling_temperature_far: Timeline::constant(330.0),
            }),
            optics: SmokeOptics::for_kind(SmokeKind::Latex),
            structure: None,
        };
        let world = wall_world(310.0, smoke);
        let at = world.at(0.0);
        let origin = DVec3::new(0.0, 0.0, 0.8);
        let view = Viewpoint::new(&world.geometry, origin);
        let table = BandTable::new(Band::TAU_A35);
        let lambda = Band::TAU_A35.effective_wavelength_um();
        let (k_ext, k_abs) = (
            at.smoke.optics.mass_extinction(lambda),
            at.smoke.optics.mass_absorption(lambda),
        );
        let slice = [LwirSlice {
            table: &table,
            mass_extinction: k_ext,
            mass_absorption: k_abs,
        }];
        let dir = DVec3::new(6.0, 0.3, 1.5).normalize();
        let got = lwir_radiance_along(&at, &view, &slice, dir, 100.0, 293.15, None);
        let (expected, path) = fine_radiance(&at, &view, dir, k_ext, k_abs, 200_000);
        assert!(path > 0.05 * expected, "the test must exercise the emission term");
        assert!((got / expected - 1.0).abs() < 1e-6, "{got} vs {expected}");
    }

    /// Property (the analytic solution of the transfer equation for an isothermal, homogeneous
    /// slab, not a quadrature): one spectral slice through a uniform layer of extinction
    /// `beta` and absorption `kappa` in front of a black wall gives
    /// `tau Lb(T_wall) + (kappa / beta) Lb(T_gas) (1 - tau)`, `tau = exp(-beta L)` with `L`
    /// the layer's chord, to 1e-7 (the ray caster's precision in the wall's distance); and a
    /// non-scattering layer at the wall's temperature gives
    /// the wall's blackbody radiance whatever its depth (Kirchhoff's law: an isothermal
    /// absorber neither adds nor removes radiance).
    #[test]
    fn isothermal_slab_matches_the_analytic_solution() {
        use crate::smoke::UniformLayer;
        let slab = |mass: f64, gas_k: f64| {
            Smoke::laminar(
                Box::new(UniformLayer {
                    region: AxisBox::new(DVec3::new(1.0, -5.0, 0.0), DVec3::new(6.5, 5.0, 2.44)),
                    concentration: Timeline::constant(mass),
                    temperature: Timeline::constant(gas_k),
                    ambient_k: 293.15,
                }),
                SmokeOptics::for_kind(SmokeKind::Latex),
            )
        };
        let table = BandTable::new(Band::TAU_A35);
        let origin = DVec3::new(0.0, 0.0, 0.8);
        let dir = DVec3::new(6.0, 0.5, 0.4).normalize();
        // The layer fills x from 1.0 m to the wall's face at 6.0 m along the ray.
        let chord = 5.0 / dir.x;
        let radiance = |mass: f64, gas_k: f64, k_ext: f64, k_abs: f64| {
            let world = wall_world(310.0, slab(mass, gas_k));
            let at = world.at(0.0);
            let view = Viewpoint::new(&world.geometry, origin);
            let slice = [LwirSlice {
                table: &table,
                mass_extinction: k_ext,
                mass_absorption: k_abs,
            }];
            lwir_radiance_along(&at, &view, &slice, dir, 100.0, 293.15, None)
        };
        for (mass, gas_k, k_ext, k_abs) in [
            (0.3, 350.0, 1.2, 0.9),
            (1.0, 420.0, 1.0, 1.0),
            (2.0, 300.0, 0.8, 0.5),
            (0.02, 600.0, 1.1, 0.7),
        ] {
            let got = radiance(mass, gas_k, k_ext, k_abs);
            let tau = (-k_ext * mass * chord).exp();
            let expected = tau * table.radiance(310.0) + k_abs / k_ext * table.radiance(gas_k) * (1.0 - tau);
            assert!(
                (got / expected - 1.0).abs() < 1e-7,
                "mass {mass} g/m3, gas {gas_k} K: {got} vs {expected}"
            );
        }
        for mass in [0.01, 0.5, 5.0] {
            let got = radiance(mass, 310.0, 1.3, 1.3);
            assert!(
                (got / table.radiance(310.0) - 1.0).abs() < 1e-9,
                "mass {mass}: {got} vs the blackbody's {}",
                table.radiance(310.0)
            );
        }
    }

    /// Property: six 1-um slices give the band radiance through a dense layer within 0.1% of
    /// 16 slices (the spectral quadrature converged), and in clear air the slices sum to the
    /// band's blackbody radiance.
    #[test]
    fn band_slices_converge() {
        let layer = || {
            Box::new(TwoZoneLayer {
                region: AxisBox::new(DVec3::new(0.0, -5.0, 0.0), DVec3::new(6.0, 5.0, 2.44)),
                interface_height: Timeline::constant(0.5),
                concentration: Timeline::constant(1.0),
                lower_layer_fraction: 0.0,
                front_source_x: 6.0,
                front_speed_m_s: 1.0,
                front_start_time_s: -100.0,
                ambient_k: 293.15,
                ceiling_temperature_source: Timeline::constant(360.0),
                ceiling_temperature_far: Timeline::constant(330.0),
            })
        };
        let optics = SmokeOptics::for_kind(SmokeKind::Latex);
        let radiance = |n: usize, smoky: bool| {
            let smoke = if smoky {
                Smoke::laminar(layer(), optics.clone())
            } else {
                Smoke::laminar(
                    Box::new(crate::smoke::NoSmoke { ambient_k: 293.15 }),
                    optics.clone(),
                )
            };
            let world = wall_world(310.0, smoke);
            let at = world.at(0.0);
            let view = Viewpoint::new(&world.geometry, DVec3::new(0.0, 0.0, 0.8));
            let subs = optics.lwir_sub_bands(Band::TAU_A35, n, 293.15);
            let tables: Vec<BandTable> = subs.iter().map(|s| BandTable::new(s.band)).collect();
            let slices: Vec<LwirSlice> = subs
                .iter()
                .zip(&tables)
                .map(|(s, t)| LwirSlice {
                    table: t,
                    mass_extinction: s.mass_extinction,
                    mass_absorption: s.mass_absorption,
                })
                .collect();
            let dir = DVec3::new(6.0, 0.0, 0.8).normalize();
            let tau_ref = optics.band_mass_extinction(Band::TAU_A35, 293.15)
                * at.smoke.state.mass_path(view.origin(), view.origin() + dir * 6.1);
            (
                lwir_radiance_along(&at, &view, &slices, dir, 100.0, 293.15, None),
                tau_ref,
            )
        };
        let ((six, tau), (sixty, _)) = (radiance(6, true), radiance(16, true));
        assert!(tau > 1.5, "the test must cross an optically thick layer: {tau}");
        assert!((six / sixty - 1.0).abs() < 1e-3, "{six} vs {sixty}");
        let (clear, _) = radiance(6, false);
        assert!((clear / Band::TAU_A35.radiance(310.0) - 1.0).abs() < 1e-5);
    }

    /// Property: through a turbulent layer (voxel pieces whose gas temperature is taken at their
    /// midpoints) the LWIR radiance matches a fine numerical integral of the point
    /// concentration and point temperature to 1e-4: the midpoint temperature costs less than
    /// that, and optical depth stays exact.
    #[test]
    fn turbulent_path_emission_matches_fine_integral() {
        let layer = TwoZoneLayer {
            region: AxisBox::new(DVec3::new(0.0, -5.0, 0.0), DVec3::new(6.0, 5.0, 2.44)),
            interface_height: Timeline::constant(1.0),
            concentration: Timeline::constant(0.47),
            lower_layer_fraction: 0.1,
            front_source_x: 6.0,
            front_speed_m_s: 1.0,
            front_start_time_s: -100.0,
            ambient_k: 293.15,
            ceiling_temperature_source: Timeline::constant(400.0),
            ceiling_temperature_far: Timeline::constant(330.0),
        };
        let region = layer.region;
        let structure = crate::smoke::Turbulence::new(
            crate::smoke::TurbulenceSpec {
                intensity: 0.4,
                length_scale_m: 0.2,
                velocity_m_s: DVec3::new(-1.0, 0.0, 0.0),
                renewal_time_s: 0.6,
                interface_std_m: 0.14,
            },
            region,
            0.42,
            3,
        )
        .unwrap();
        let smoke = Smoke {
            field: Box::new(layer),
            optics: SmokeOptics::for_kind(SmokeKind::Latex),
            structure: Some(structure),
        };
        let world = wall_world(310.0, smoke);
        let at = world.at(2.0);
        let origin = DVec3::new(0.0, 0.0, 0.8);
        let view = Viewpoint::new(&world.geometry, origin);
        let table = BandTable::new(Band::TAU_A35);
        let (k_ext, k_abs) = (
            at.smoke.optics.mass_extinction(11.0),
            at.smoke.optics.mass_absorption(11.0),
        );
        let slice = [LwirSlice {
            table: &table,
            mass_extinction: k_ext,
            mass_absorption: k_abs,
        }];
        for dir in [
            DVec3::new(6.0, 0.3, 1.5).normalize(),
            DVec3::new(6.0, -0.8, 0.5).normalize(),
        ] {
            let got = lwir_radiance_along(&at, &view, &slice, dir, 100.0, 293.15, None);
            let (expected, path) = fine_radiance(&at, &view, dir, k_ext, k_abs, 400_000);
            assert!(path > 0.05 * expected, "the test must exercise the emission term");
            assert!((got / expected - 1.0).abs() < 1e-4, "{got} vs {expected}");
        }
    }
}
