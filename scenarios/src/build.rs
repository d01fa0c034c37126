//! Turning a parsed scenario file into a simulated world and sensor rig, validating every
//! value on the way.

use crate::file::{
    BackFaceFile, CameraFile, CameraModelFile, ConcentrationFields, DistributionFile, GridFile, LaserFile,
    LidarFile, LwirCameraFile, MaterialFile, ObjectFile, RangefinderFile, RawConventionFile, ScenarioFile,
    ShapeFile, SmokeFieldFile, SmokeFile, StereoFile, ThermalFile, TurbulenceFile, TwoZoneFile,
    VisualCameraFile,
};
use crate::{DataSource, EmbeddedSource, ScenarioError, line_of};
use glam::{DQuat, DVec3};
use pipeline::{GridSpec, PinholeCamera, Point3, Vector3};
use sim::camera::{CameraKind, CameraParams, RawConvention, model_names, preset};
use sim::flames::{
    DEFAULT_FLAME_TURBULENCE_INTENSITY, DEFAULT_PUFFING_AMPLITUDE, FlameSpec, FlameVolume,
    heskestad_flame_height_m,
};
use sim::instruments::LaserExtinction;
use sim::lighting::{Distribution, Luminaire};
use sim::smoke::{
    AxisBox, FractalAggregates, NoSmoke, Smoke, SmokeKind, SmokeOptics, SootIndexSet, Turbulence,
    TurbulenceSpec, TwoZoneLayer, UniformLayer, VoxelGridSmoke,
};
use sim::thermal::{BackFace, HeatingConfig, PRESETS, SurfaceHeating, TextureSpec, ThermalProperties};
use sim::{
    CameraMount, Geometry, Material, ObjectSpec, Rig, RigidTransform, ShapeKind, SimError, SootDeposit,
    StereoRig, Temperature, Timeline, World, ZERO_CELSIUS_K,
};

/// A loaded scenario: the world, the sensor rig and the instruments.
#[derive(Debug)]
pub struct Scenario {
    /// Name.
    pub name: String,
    /// One-line description.
    pub description: String,
    /// The file it came from.
    pub file: String,
    /// Geometry, materials and smoke.
    pub world: World,
    /// Cameras and stereo pairs.
    pub rig: Rig,
    /// Laser extinction instruments.
    pub laser_extinction: Vec<LaserExtinction>,
    /// The parsed file, for tools that derive variants of it.
    pub raw: ScenarioFile,
    /// Where its relative data files are read (none: the built-in data).
    pub data_dir: Option<std::path::PathBuf>,
}

/// The largest coordinate or size of a scene, m: the ray caster and its bounding-volume
/// hierarchy work in single precision (a millimetre is still resolved at 10 km), and a
/// coordinate of 1e39 m would be infinite there.
pub const MAX_SCENE_M: f64 = 10_000.0;

/// Validation context: the file being read, its text (for line numbers) and where its data
/// files live.
pub(crate) struct Ctx<'a> {
    pub file: &'a str,
    pub text: &'a str,
    pub source: &'a dyn DataSource,
}

impl Ctx<'_> {
    pub fn err(&self, field: &str, message: impl Into<String>) -> ScenarioError {
        ScenarioError::new(self.file, line_of(self.text, field), Some(field), message)
    }

    fn check(&self, field: &str, ok: bool, value: f64, what: &str) -> Result<f64, ScenarioError> {
        if ok {
            Ok(value)
        } else {
            Err(self.err(field, format!("{value} {what}")))
        }
    }

    pub fn finite(&self, field: &str, v: f64) -> Result<f64, ScenarioError> {
        self.check(field, v.is_finite(), v, "is not a finite number")
    }

    pub fn positive(&self, field: &str, v: f64) -> Result<f64, ScenarioError> {
        self.check(field, v.is_finite() && v > 0.0, v, "must be a finite number > 0")
    }

    pub fn non_negative(&self, field: &str, v: f64) -> Result<f64, ScenarioError> {
        self.check(
            field,
            v.is_finite() && v >= 0.0,
            v,
            "must be a finite number >= 0",
        )
    }

    pub fn unit(&self, field: &str, v: f64) -> Result<f64, ScenarioError> {
        self.check(
            field,
            v.is_finite() && (0.0..=1.0).contains(&v),
            v,
            "must lie in [0, 1]",
        )
    }

    /// A Celsius temperature, returned in kelvin.
    pub fn celsius(&self, field: &str, v: f64) -> Result<f64, ScenarioError> {
        self.check(
            field,
            v.is_finite() && v > -ZERO_CELSIUS_K,
            v,
            "is not a physical temperature (Celsius)",
        )
        .map(|c| c + ZERO_CELSIUS_K)
    }

    /// A finite number within the scene bound [`MAX_SCENE_M`] of zero.
    fn bounded(&self, field: &str, v: f64) -> Result<f64, ScenarioError> {
        self.finite(field, v)?;
        self.check(
            field,
            v.abs() <= MAX_SCENE_M,
            v,
            &format!("lies beyond the scene bound of {MAX_SCENE_M} m (the geometry is single precision)"),
        )
    }

    /// A length: a finite number > 0 within the scene bound.
    pub fn length(&self, field: &str, v: f64) -> Result<f64, ScenarioError> {
        self.positive(field, v).and_then(|v| self.bounded(field, v))
    }

    /// A 3-vector (a position, direction, angle triple or velocity), each component finite and
    /// within the scene bound.
    pub fn vec3(&self, field: &str, v: [f64; 3]) -> Result<DVec3, ScenarioError> {
        for (k, x) in v.iter().enumerate() {
            self.bounded(&format!("{field}[{k}]"), *x)?;
        }
        Ok(DVec3::from(v))
    }

    /// A 3-vector of sizes, each > 0 and within the scene bound.
    pub fn positive_vec3(&self, field: &str, v: [f64; 3]) -> Result<DVec3, ScenarioError> {
        for (k, x) in v.iter().enumerate() {
            self.length(&format!("{field}[{k}]"), *x)?;
        }
        Ok(DVec3::from(v))
    }

    /// Reads a two-column timeline, checking its value column's name.
    pub fn timeline(
        &self,
        field: &str,
        relative: &str,
        column: &str,
        bound: sim::ValueBound,
    ) -> Result<Timeline, ScenarioError> {
        let (text, shown) = self.source.read(relative, self.file).map_err(|mut e| {
            e.line = line_of(self.text, field);
            e.field = Some(field.to_string());
            e
        })?;
        let (timeline, found) =
            Timeline::parse_csv_within(&text, &shown, bound).map_err(|e| sim_error(&shown, e))?;
        if found != column {
            return Err(ScenarioError::new(
                &shown,
                Some(first_content_line(&text)),
                Some(&found),
                format!(
                    "value column must be '{column}' (referenced by {} field {field})",
                    self.file
                ),
            ));
        }
        Ok(timeline)
    }
}

fn first_content_line(text: &str) -> usize {
    text.lines()
        .position(|l| !l.trim().is_empty() && !l.trim().starts_with('#'))
        .map_or(1, |k| k + 1)
}

/// Converts a simulator error about a data file into a scenario error.
fn sim_error(file: &str, e: SimError) -> ScenarioError {
    match e {
        SimError::DataFile {
            source_name,
            line,
            message,
        } => ScenarioError::new(&source_name, Some(line), None, message),
        SimError::InvalidParameter { field, value, reason } => {
            ScenarioError::new(file, None, Some(&field), format!("{value} {reason}"))
        }
        other => ScenarioError::new(file, None, None, other.to_string()),
    }
}

impl Scenario {
    /// Parses and builds a scenario from TOML text.
    pub fn from_toml(text: &str, file: &str, source: &dyn DataSource) -> Result<Self, ScenarioError> {
        let raw: ScenarioFile = crate::toml_text::parse(text, file)?;
        let ctx = Ctx { file, text, source };
        build(raw, &ctx)
    }

    /// Replaces the scenario's smoke (for experiments that run one scene with several smokes).
    pub fn set_smoke(&mut self, smoke: Smoke) {
        self.world.smoke = smoke;
        if let Some(h) = &self.world.heating {
            h.reset();
        }
    }

    /// Checks that scene time `t` (s) can be simulated: its surfaces' heating is recorded up to
    /// [`sim::thermal::SurfaceHeating::horizon_s`] (memory bounded before it is allocated);
    /// `field` names the time in the error.
    pub fn check_time(&self, t: f64, field: &str) -> Result<(), ScenarioError> {
        if let Some(h) = &self.world.heating {
            let horizon = h.horizon_s();
            if t > horizon {
                return Err(ScenarioError::new(
                    &self.file,
                    None,
                    Some(field),
                    format!(
                        "{t} s is beyond the {horizon:.0} s this scene's heated surfaces can be simulated to ({} \
                         patches recorded every {} s, at most {} patch-records)",
                        h.patches().patches().len(),
                        h.config().record_interval_s,
                        sim::thermal::MAX_HEAT_RECORD_VALUES
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The rig's spinning LIDAR `name` (what builds a cloud of a fusion space).
    pub fn spinning_lidar(&self, name: &str) -> Option<&sim::lidar::Lidar> {
        self.rig
            .lidars
            .iter()
            .find(|l| l.name == name && l.spin.is_some())
    }

    /// The rig's LWIR stereo pair `name`.
    pub fn lwir_pair(&self, name: &str) -> Option<&StereoRig> {
        self.lwir_pairs().find(|p| p.name == name)
    }

    /// The rig's LWIR stereo pairs, in the scenario's order.
    pub fn lwir_pairs(&self) -> impl Iterator<Item = &StereoRig> {
        self.rig
            .stereo
            .iter()
            .filter(|p| matches!(p.left.params.kind, CameraKind::Lwir(_)))
    }

    /// The scene's object names, comma-separated, for messages: `floor, ceiling, radiator`.
    pub fn object_names(&self) -> String {
        let names: Vec<&str> = self
            .world
            .geometry
            .objects()
            .iter()
            .map(|o| o.spec.name.as_str())
            .collect();
        names.join(", ")
    }

    /// The rig's LIDARs and stereo pairs for messages: `lidars [a (spinning), b] and stereo
    /// [c (LWIR)]`.
    pub fn sensor_inventory(&self) -> String {
        let lidars: Vec<String> = self
            .rig
            .lidars
            .iter()
            .map(|l| format!("{}{}", l.name, if l.spin.is_some() { " (spinning)" } else { "" }))
            .collect();
        let pairs: Vec<String> = self
            .rig
            .stereo
            .iter()
            .map(|p| {
                let lwir = matches!(p.left.params.kind, CameraKind::Lwir(_));
                format!("{}{}", p.name, if lwir { " (LWIR)" } else { "" })
            })
            .collect();
        format!("lidars [{}] and stereo [{}]", lidars.join(", "), pairs.join(", "))
    }

    /// Replaces fields of every `[smoke]` table of the scenario by those of `overrides`
    /// (giving any concentration field replaces all of a table's) and rebuilds the smoke;
    /// `field` names the overrides in errors.
    ///
    /// ```
    /// let mut s = scenarios::load("hallway-large-scale").unwrap();
    /// let mut clear = toml::Table::new();
    /// clear.insert("concentration_mg_m3".into(), toml::Value::Float(0.0));
    /// s.override_smoke(&clear, "level").unwrap();
    /// let c = s.raw.smoke[0].field.concentration().unwrap();
    /// assert_eq!(c.concentration_mg_m3, Some(0.0));
    /// ```
    pub fn override_smoke(&mut self, overrides: &toml::Table, field: &str) -> Result<(), ScenarioError> {
        if self.raw.smoke.is_empty() {
            return Err(ScenarioError::new(
                &self.file,
                None,
                Some(field),
                "the scenario has no [smoke] table to change",
            ));
        }
        let merged: Vec<SmokeFile> = self
            .raw
            .smoke
            .iter()
            .map(|base| crate::experiments::merge_smoke(base, overrides))
            .collect::<Result<_, _>>()
            .map_err(|m| ScenarioError::new(&self.file, None, Some(field), m))?;
        let dir_source;
        let source: &dyn DataSource = match &self.data_dir {
            Some(dir) => {
                dir_source = crate::DirSource { dir: dir.clone() };
                &dir_source
            }
            None => &EmbeddedSource,
        };
        let ctx = Ctx {
            file: &self.file,
            text: "",
            source,
        };
        let smoke = scene_smoke(&merged, self.world.ambient_k, &ctx).map_err(|mut e| {
            e.field = Some(field.to_string());
            e
        })?;
        self.set_smoke(smoke);
        self.raw.smoke = merged;
        Ok(())
    }

    /// Draws the smoke's turbulent structure, the surfaces' thermal texture and the flames'
    /// puffing phase and structure from the experiment's `seed`.
    pub fn set_seed(&mut self, seed: u64) {
        self.world.smoke.set_seed(seed);
        if let Some(h) = &mut self.world.heating {
            h.set_seed(seed);
        }
        for f in &mut self.world.flames {
            f.set_seed(seed);
        }
    }
}

fn build(raw: ScenarioFile, ctx: &Ctx) -> Result<Scenario, ScenarioError> {
    let ambient_k = ctx.celsius("ambient_temperature_c", raw.ambient_temperature_c)?;
    let materials = materials_of(&raw, ambient_k, ctx)?;
    let geometry = geometry_of(&raw, ctx)?;
    let smoke = scene_smoke(&raw.smoke, ambient_k, ctx)?;
    let flames = flames(&raw, ambient_k, &smoke.optics, ctx)?;
    let heating = heating(&raw, &geometry, &materials, &flames, ambient_k, ctx)?;
    let luminaires = luminaires(&raw, &geometry, ctx)?;
    let mut rig = cameras_of(&raw, &geometry, ambient_k, ctx)?;
    let lasers = raw
        .laser_extinction
        .iter()
        .enumerate()
        .map(|(k, l)| laser(l, k, ctx))
        .collect::<Result<_, _>>()?;
    rangefinders_of(&raw, &geometry, &mut rig, ctx)?;
    Ok(Scenario {
        name: raw.name.clone(),
        description: raw.description.clone(),
        file: ctx.file.to_string(),
        data_dir: None,
        world: World {
            geometry,
            materials,
            smoke,
            ambient_k,
            heating,
            flames,
            luminaires,
        },
        rig,
        laser_extinction: lasers,
        raw,
    })
}

/// The scene's materials, each name defined once.
fn materials_of(raw: &ScenarioFile, ambient_k: f64, ctx: &Ctx) -> Result<Vec<Material>, ScenarioError> {
    let mut materials = Vec::new();
    for (k, m) in raw.materials.iter().enumerate() {
        if raw.materials[..k].iter().any(|o| o.name == m.name) {
            return Err(ctx.err(
                &format!("materials[{k}].name"),
                format!("material '{}' is defined twice", m.name),
            ));
        }
        materials.push(material(m, k, ambient_k, ctx)?);
    }
    Ok(materials)
}

/// The scene's objects, each name defined once.
fn geometry_of(raw: &ScenarioFile, ctx: &Ctx) -> Result<Geometry, ScenarioError> {
    let mut specs = Vec::new();
    for (k, o) in raw.objects.iter().enumerate() {
        if raw.objects[..k].iter().any(|p| p.name == o.name) {
            return Err(ctx.err(
                &format!("objects[{k}].name"),
                format!("object '{}' is defined twice", o.name),
            ));
        }
        specs.push(object(o, k, &raw.materials, ctx)?);
    }
    Geometry::new(specs).map_err(|e| sim_error(ctx.file, e))
}

/// The rig's single cameras and stereo pairs: named once each, none inside a solid, the main
/// camera one of them.
fn cameras_of(
    raw: &ScenarioFile,
    geometry: &Geometry,
    ambient_k: f64,
    ctx: &Ctx,
) -> Result<Rig, ScenarioError> {
    let mut rig = Rig::default();
    for (k, c) in raw.cameras.iter().enumerate() {
        let field = format!("cameras[{k}]");
        let Some(name) = c.name.clone() else {
            return Err(ctx.err(&field, "a camera needs a name"));
        };
        rig.cameras.push(camera(c, &name, &field, ctx)?);
    }
    for (k, s) in raw.stereo.iter().enumerate() {
        rig.stereo.push(stereo_pair(s, &format!("stereo[{k}]"), ctx)?);
    }
    // Every LWIR camera's gain turns about the room's air temperature: an isothermal scene
    // there reads the camera's offset from nominal (how a pair's offset is measured).
    let mounts = rig
        .cameras
        .iter_mut()
        .chain(rig.stereo.iter_mut().flat_map(|s| [&mut s.left, &mut s.right]));
    for c in mounts {
        if let CameraKind::Lwir(p) = &mut c.params.kind {
            p.gain_pivot_k = ambient_k;
        }
    }
    let mut names = std::collections::HashSet::new();
    for c in rig.all_cameras() {
        if !names.insert(c.name.clone()) {
            return Err(ctx.err("cameras", format!("camera name '{}' is used twice", c.name)));
        }
        if let Some(id) = geometry.solid_containing(c.origin_in_world()) {
            return Err(ctx.err(
                "cameras",
                format!(
                    "camera '{}' sits inside object '{}'",
                    c.name,
                    geometry.object(id).spec.name
                ),
            ));
        }
    }
    if let Some(main) = &raw.main_camera {
        if rig.camera(main).is_none() {
            return Err(ctx.err(
                "main_camera",
                format!("no camera named '{main}' (cameras: {})", names_of(&rig)),
            ));
        }
        rig.main_camera = Some(main.clone());
    }
    Ok(rig)
}

/// A stereo pair at `field`: its left camera, the baseline, and an LWIR right camera's
/// differences from the left.
fn stereo_pair(s: &StereoFile, field: &str, ctx: &Ctx) -> Result<StereoRig, ScenarioError> {
    if s.camera.name.is_some() {
        return Err(ctx.err(
            &format!("{field}.camera.name"),
            "stereo cameras are named after their rig",
        ));
    }
    let baseline = ctx.positive(&format!("{field}.baseline_m"), s.baseline_m)?;
    let left = camera(&s.camera, &s.name, &format!("{field}.camera"), ctx)?;
    let mut pair = StereoRig::new(&s.name, left, baseline).map_err(|e| sim_error(ctx.file, e))?;
    let right_given = s.right_gain_ratio.is_some()
        || s.right_offset_counts.is_some()
        || s.right_drift_counts_per_min.is_some();
    match &mut pair.right.params.kind {
        CameraKind::Lwir(p) => {
            if let Some(v) = s.right_gain_ratio {
                p.gain_ratio *= ctx.positive(&format!("{field}.right_gain_ratio"), v)?;
            }
            if let Some(v) = s.right_offset_counts {
                p.offset_counts += ctx.finite(&format!("{field}.right_offset_counts"), v)?;
            }
            if let Some(v) = s.right_drift_counts_per_min {
                p.drift_counts_per_s = ctx.finite(&format!("{field}.right_drift_counts_per_min"), v)? / 60.0;
            }
        }
        CameraKind::Visual(_) | CameraKind::Depth(_) if right_given => {
            return Err(ctx.err(
                &format!("{field}.right_gain_ratio"),
                "right-camera counts apply to LWIR pairs only",
            ));
        }
        CameraKind::Visual(_) | CameraKind::Depth(_) => {}
    }
    Ok(pair)
}

/// The rig's LIDARs, radars and sonars: one name each across the three lists, none inside a
/// solid.
fn rangefinders_of(
    raw: &ScenarioFile,
    geometry: &Geometry,
    rig: &mut Rig,
    ctx: &Ctx,
) -> Result<(), ScenarioError> {
    let mut names = std::collections::HashSet::new();
    let mut placed = |r: &RangefinderFile, f: &str| -> Result<RigidTransform, ScenarioError> {
        if !names.insert(r.name.clone()) {
            return Err(ctx.err(
                &format!("{f}.name"),
                format!("sensor name '{}' is used twice", r.name),
            ));
        }
        let pose = forward_pose(r, f, ctx)?;
        if let Some(id) = geometry.solid_containing(pose.translation) {
            return Err(ctx.err(
                &format!("{f}.position_m"),
                format!(
                    "sensor '{}' sits inside object '{}'",
                    r.name,
                    geometry.object(id).spec.name
                ),
            ));
        }
        Ok(pose)
    };
    for (k, r) in raw.lidars.iter().enumerate() {
        let f = format!("lidars[{k}]");
        let pose = placed(&r.mount(), &f)?;
        rig.lidars.push(lidar(r, &f, pose, ctx)?);
    }
    for (k, r) in raw.radars.iter().enumerate() {
        let f = format!("radars[{k}]");
        let pose = placed(r, &f)?;
        let Some(mut radar) = sim::rangefinder::Radar::preset(&r.model, &r.name, pose) else {
            return Err(ctx.err(
                &format!("{f}.model"),
                format!("unknown radar '{}' (micropilot_m, fmcw_24ghz)", r.model),
            ));
        };
        apply_radar_constants(&mut radar, &r.model)?;
        rig.radars.push(radar);
    }
    for (k, r) in raw.sonars.iter().enumerate() {
        let f = format!("sonars[{k}]");
        let pose = placed(r, &f)?;
        let Some(sonar) = sim::rangefinder::Sonar::preset(&r.model, &r.name, pose) else {
            return Err(ctx.err(
                &format!("{f}.model"),
                format!("unknown sonar '{}' (maxbotix_7092, senscomp_6500)", r.model),
            ));
        };
        rig.sonars.push(sonar);
    }
    Ok(())
}

/// A LIDAR at `f`: its preset with the constants table's values, its footprint's sub-rays and
/// its spin.
fn lidar(
    r: &LidarFile,
    f: &str,
    pose: RigidTransform,
    ctx: &Ctx,
) -> Result<sim::lidar::Lidar, ScenarioError> {
    let Some(mut model) = sim::lidar::LidarModel::preset(&r.model) else {
        return Err(ctx.err(
            &format!("{f}.model"),
            format!(
                "unknown LIDAR '{}' ({})",
                r.model,
                sim::lidar::LidarModel::preset_names().join(", ")
            ),
        ));
    };
    apply_lidar_constants(&r.model, &mut model)?;
    if let Some(n) = r.sub_rays {
        if !sim::lidar::is_hexagonal_count(n) {
            return Err(ctx.err(
                &format!("{f}.sub_rays"),
                format!("{n} is not a centred hexagonal number (1, 7, 19, 37, 61, ...)"),
            ));
        }
        model.sub_rays = n;
    }
    let spin = match r.spin_rev_per_s {
        Some(v) => Some(sim::lidar::Spin {
            axis_in_lidar: DVec3::X,
            rev_per_s: ctx.positive(&format!("{f}.spin_rev_per_s"), v)?,
        }),
        None => None,
    };
    Ok(sim::lidar::Lidar {
        name: r.name.clone(),
        model,
        world_from_lidar: pose,
        spin,
    })
}

fn names_of(rig: &Rig) -> String {
    rig.all_cameras()
        .iter()
        .map(|c| c.name.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The luminaires of `[[luminaires]]`.
fn luminaires(raw: &ScenarioFile, geometry: &Geometry, ctx: &Ctx) -> Result<Vec<Luminaire>, ScenarioError> {
    let mut out = Vec::with_capacity(raw.luminaires.len());
    for (k, l) in raw.luminaires.iter().enumerate() {
        let field = |n: &str| format!("luminaires[{k}].{n}");
        if raw.luminaires[..k].iter().any(|o| o.name == l.name) {
            return Err(ctx.err(&field("name"), format!("duplicate luminaire name '{}'", l.name)));
        }
        let position = ctx.vec3(&field("position_m"), l.position_m)?;
        if let Some(id) = geometry.solid_containing(position) {
            return Err(ctx.err(
                &field("position_m"),
                format!(
                    "{:?} lies inside object '{}'; a luminaire must sit in the air",
                    l.position_m,
                    geometry.object(id).spec.name
                ),
            ));
        }
        let aim = ctx.vec3(&field("aim"), l.aim.unwrap_or([0.0, 0.0, -1.0]))?;
        if aim.length() <= 1e-9 {
            return Err(ctx.err(
                &field("aim"),
                format!("{:?} has no direction", l.aim.unwrap_or_default()),
            ));
        }
        let distribution = match l.distribution {
            None | Some(DistributionFile::Lambertian) => Distribution::Lambertian,
            Some(DistributionFile::Isotropic) => Distribution::Isotropic,
        };
        out.push(Luminaire {
            name: l.name.clone(),
            position,
            aim: aim.normalize(),
            flux_lm: ctx.positive(&field("flux_lm"), l.flux_lm)?,
            distribution,
        });
    }
    Ok(out)
}

/// The flames of `[[flames]]`, their soot set against the scene's smoke optics.
fn flames(
    raw: &ScenarioFile,
    ambient_k: f64,
    optics: &SmokeOptics,
    ctx: &Ctx,
) -> Result<Vec<FlameVolume>, ScenarioError> {
    let mut out = Vec::with_capacity(raw.flames.len());
    for (k, f) in raw.flames.iter().enumerate() {
        let field = |n: &str| format!("flames[{k}].{n}");
        if raw.flames[..k].iter().any(|o| o.name == f.name) {
            return Err(ctx.err(&field("name"), format!("duplicate flame name '{}'", f.name)));
        }
        let diameter_m = ctx.positive(&field("diameter_m"), f.diameter_m)?;
        let spec = FlameSpec {
            name: f.name.clone(),
            base_center: ctx.vec3(&field("base_center_m"), f.base_center_m)?,
            diameter_m,
            heat_release_kw: ctx.positive(&field("heat_release_kw"), f.heat_release_kw)?,
            absorption_per_m: match (f.absorption_per_m, f.fuel) {
                (Some(v), _) => ctx.non_negative(&field("absorption_per_m"), v)?,
                (None, Some(fuel)) => non_negative_constant(fuel.absorption_constant())?,
                (None, None) => {
                    return Err(ctx.err(
                        &field("absorption_per_m"),
                        "give absorption_per_m (1/m) or the fuel (wood_crib, heptane) whose coefficient \
                         the constants table holds",
                    ));
                }
            },
            puffing_amplitude: match f.puffing_amplitude {
                Some(a) if (0.0..1.0).contains(&a) => a,
                Some(a) => {
                    return Err(ctx.err(&field("puffing_amplitude"), format!("{a} must lie in [0, 1)")));
                }
                None => DEFAULT_PUFFING_AMPLITUDE,
            },
            turbulence_intensity: f
                .turbulence_intensity
                .map_or(Ok(DEFAULT_FLAME_TURBULENCE_INTENSITY), |v| {
                    ctx.non_negative(&field("turbulence_intensity"), v)
                })?,
            turbulence_length_m: f.turbulence_length_m.map_or(Ok(0.25 * diameter_m), |v| {
                ctx.positive(&field("turbulence_length_m"), v)
            })?,
        };
        if heskestad_flame_height_m(spec.heat_release_kw, spec.diameter_m) <= 0.0 {
            return Err(ctx.err(
                &field("heat_release_kw"),
                format!(
                    "{} kW over a {} m fire gives no flame height (Heskestad: 0.235 Q^(2/5) - 1.02 D <= 0)",
                    spec.heat_release_kw, spec.diameter_m
                ),
            ));
        }
        out.push(FlameVolume::new(
            spec,
            ambient_k,
            |t| sim::thermal::planck_mean_mass_absorption(optics, t),
            0,
        ));
    }
    Ok(out)
}

/// The surfaces that heat: those whose material has `thermal` properties, discretised by the
/// file's `[thermal]` table.
fn heating(
    raw: &ScenarioFile,
    geometry: &Geometry,
    materials: &[Material],
    flames: &[FlameVolume],
    ambient_k: f64,
    ctx: &Ctx,
) -> Result<Option<SurfaceHeating>, ScenarioError> {
    let mut properties = Vec::with_capacity(raw.materials.len());
    for (k, m) in raw.materials.iter().enumerate() {
        properties.push(match &m.thermal {
            Some(t) => Some(thermal_properties(t, &format!("materials[{k}].thermal"), ctx)?),
            None => None,
        });
        if m.thermal.is_some() && (m.temperature_c.is_some() || m.temperature_timeline.is_some()) {
            return Err(ctx.err(
                &format!("materials[{k}].thermal"),
                "a material that heats has its temperature computed: remove temperature_c / temperature_timeline",
            ));
        }
    }
    if properties.iter().all(Option::is_none) {
        if raw.thermal.is_some() {
            return Err(ctx.err("thermal", "no material has thermal properties"));
        }
        return Ok(None);
    }
    let d = HeatingConfig::default();
    let t = raw.thermal.clone().unwrap_or_default();
    let f = |n: &str| format!("thermal.{n}");
    let rays = match t.rays_per_patch {
        Some(r) if (1..=1024).contains(&r) => r as usize,
        Some(r) => return Err(ctx.err(&f("rays_per_patch"), format!("{r} must lie in 1..1024"))),
        None => d.rays_per_patch,
    };
    let positive = |name: &str, v: Option<f64>, default: f64| -> Result<f64, ScenarioError> {
        v.map_or(Ok(default), |v| ctx.positive(&f(name), v))
    };
    let config = HeatingConfig {
        patch_vertical_m: positive("patch_vertical_m", t.patch_vertical_m, d.patch_vertical_m)?,
        patch_horizontal_m: positive("patch_horizontal_m", t.patch_horizontal_m, d.patch_horizontal_m)?,
        step_s: positive("step_s", t.step_s, d.step_s)?,
        radiation_interval_s: positive(
            "radiation_interval_s",
            t.radiation_interval_s,
            d.radiation_interval_s,
        )?,
        rays_per_patch: rays,
        record_interval_s: positive("record_interval_s", t.record_interval_s, d.record_interval_s)?,
        start_s: t
            .start_s
            .map_or(Ok(d.start_s), |v| ctx.finite(&f("start_s"), v))?,
        source_element_m: positive("source_element_m", t.source_element_m, d.source_element_m)?,
        convection_scale: positive_constant("thermal.convection_scale")?,
        texture: match &t.texture {
            Some(x) if x.enabled == Some(false) => None,
            x => {
                let x = x.clone().unwrap_or_default();
                let d = TextureSpec::default();
                let g = |n: &str| format!("thermal.texture.{n}");
                Some(TextureSpec {
                    stratification_k_per_m: x
                        .stratification_k_per_m
                        .map_or(Ok(d.stratification_k_per_m), |v| {
                            ctx.finite(&g("stratification_k_per_m"), v)
                        })?,
                    temperature_std_k: x.temperature_std_k.map_or(Ok(d.temperature_std_k), |v| {
                        ctx.non_negative(&g("temperature_std_k"), v)
                    })?,
                    temperature_length_m: x.temperature_length_m.map_or(Ok(d.temperature_length_m), |v| {
                        ctx.positive(&g("temperature_length_m"), v)
                    })?,
                    emissivity_std: x.emissivity_std.map_or(Ok(d.emissivity_std), |v| {
                        ctx.non_negative(&g("emissivity_std"), v)
                    })?,
                    emissivity_length_m: x.emissivity_length_m.map_or(Ok(d.emissivity_length_m), |v| {
                        ctx.positive(&g("emissivity_length_m"), v)
                    })?,
                })
            }
        },
    };
    // Hot sources: surfaces held 10 K or more above the ambient at some time (fires,
    // heaters), whose radiation the heating samples explicitly.
    let hot: Vec<bool> = materials
        .iter()
        .map(|m| match &m.temperature {
            Temperature::Constant(k) => *k > ambient_k + 10.0,
            Temperature::Timeline(tl) => tl.max_value() > ambient_k + 10.0,
        })
        .collect();
    SurfaceHeating::new(geometry, properties, hot, flames, config)
        .map(Some)
        .map_err(|e| match e {
            SimError::InvalidParameter { field, value, reason } => {
                ctx.err(&field, format!("{value} {reason}"))
            }
            other => sim_error(ctx.file, other),
        })
}

/// A material's thermal properties from its preset and explicit values.
fn thermal_properties(t: &ThermalFile, field: &str, ctx: &Ctx) -> Result<ThermalProperties, ScenarioError> {
    let f = |n: &str| format!("{field}.{n}");
    let base = match &t.preset {
        Some(name) => Some(
            ThermalProperties::preset(name)
                .ok_or_else(|| {
                    ctx.err(
                        &f("preset"),
                        format!(
                            "unknown thermal preset '{name}' ({})",
                            PRESETS.map(|p| p.name).join(", ")
                        ),
                    )
                })?
                .properties,
        ),
        None => None,
    };
    let value = |name: &str, v: Option<f64>, from: Option<f64>| -> Result<f64, ScenarioError> {
        match (v, from) {
            (Some(v), _) => ctx.positive(&f(name), v),
            (None, Some(b)) => Ok(b),
            (None, None) => Err(ctx.err(field, format!("needs {name} (or a preset)"))),
        }
    };
    let back = match (t.back, base) {
        (Some(BackFaceFile::Insulated), _) => BackFace::Insulated,
        (Some(BackFaceFile::Ambient), _) => BackFace::Ambient,
        (None, Some(b)) => b.back,
        (None, None) => BackFace::Insulated,
    };
    let p = ThermalProperties {
        conductivity_w_mk: value(
            "conductivity_w_mk",
            t.conductivity_w_mk,
            base.map(|b| b.conductivity_w_mk),
        )?,
        density_kg_m3: value("density_kg_m3", t.density_kg_m3, base.map(|b| b.density_kg_m3))?,
        specific_heat_j_kgk: value(
            "specific_heat_j_kgk",
            t.specific_heat_j_kgk,
            base.map(|b| b.specific_heat_j_kgk),
        )?,
        thickness_m: value("thickness_m", t.thickness_m, base.map(|b| b.thickness_m))?,
        back,
    };
    p.validate(field).map_err(|e| match e {
        SimError::InvalidParameter { field, value, reason } => ctx.err(&field, format!("{value} {reason}")),
        other => sim_error(ctx.file, other),
    })?;
    Ok(p)
}

fn material(m: &MaterialFile, k: usize, ambient_k: f64, ctx: &Ctx) -> Result<Material, ScenarioError> {
    let f = |name: &str| format!("materials[{k}].{name}");
    let temperature = match (&m.temperature_timeline, m.temperature_c) {
        (Some(path), _) => {
            let tl = ctx.timeline(
                &f("temperature_timeline"),
                path,
                "temperature_c",
                sim::ValueBound::Above(-sim::ZERO_CELSIUS_K),
            )?;
            Temperature::Timeline(tl.map(|c| c + ZERO_CELSIUS_K))
        }
        (None, Some(c)) => Temperature::Constant(ctx.celsius(&f("temperature_c"), c)?),
        (None, None) => Temperature::Constant(ambient_k),
    };
    let soot = match &m.soot {
        Some(s) => Some(SootDeposit {
            above_z_m: ctx.finite(&f("soot.above_z_m"), s.above_z_m)?,
            reflectivity_905: ctx.unit(&f("soot.reflectivity_905"), s.reflectivity_905)?,
            albedo: ctx.unit(&f("soot.albedo"), s.albedo)?,
        }),
        None => None,
    };
    Ok(Material {
        name: m.name.clone(),
        emissivity: ctx.unit(&f("emissivity"), m.emissivity)?,
        temperature,
        reflectivity_905: ctx.unit(&f("reflectivity_905"), m.reflectivity_905)?,
        albedo: ctx.unit(&f("albedo"), m.albedo)?,
        radar_reflectivity: match m.radar_reflectivity {
            Some(r) => ctx.unit(&f("radar_reflectivity"), r)?,
            None => 0.3,
        },
        soot,
    })
}

fn rotation_from_deg(ctx: &Ctx, field: &str, r: [f64; 3]) -> Result<DQuat, ScenarioError> {
    let r = ctx.vec3(field, r)?;
    Ok(DQuat::from_euler(
        glam::EulerRot::ZYX,
        r.z.to_radians(),
        r.y.to_radians(),
        r.x.to_radians(),
    ))
}

fn object(
    o: &ObjectFile,
    k: usize,
    materials: &[MaterialFile],
    ctx: &Ctx,
) -> Result<ObjectSpec, ScenarioError> {
    let f = |name: &str| format!("objects[{k}].{name}");
    let Some(material) = materials.iter().position(|m| m.name == o.material) else {
        let known: Vec<&str> = materials.iter().map(|m| m.name.as_str()).collect();
        return Err(ctx.err(
            &f("material"),
            format!(
                "unknown material '{}' (materials: {})",
                o.material,
                known.join(", ")
            ),
        ));
    };
    let shape = match &o.shape {
        ShapeFile::Cuboid { size_m } => ShapeKind::Cuboid {
            half_extents: ctx.positive_vec3(&f("size_m"), *size_m)? * 0.5,
        },
        ShapeFile::Cylinder { radius_m, height_m } => ShapeKind::Cylinder {
            half_height: ctx.length(&f("height_m"), *height_m)? * 0.5,
            radius: ctx.length(&f("radius_m"), *radius_m)?,
        },
        ShapeFile::Ball { radius_m } => ShapeKind::Ball {
            radius: ctx.length(&f("radius_m"), *radius_m)?,
        },
        ShapeFile::Mesh {
            vertices_m,
            triangles,
        } => {
            let mut v = Vec::with_capacity(vertices_m.len());
            for (i, p) in vertices_m.iter().enumerate() {
                v.push(ctx.vec3(&f(&format!("vertices_m[{i}]")), *p)?);
            }
            for (i, t) in triangles.iter().enumerate() {
                if t.iter().any(|&x| x as usize >= v.len()) {
                    return Err(ctx.err(
                        &f(&format!("triangles[{i}]")),
                        format!("{t:?} refers to a vertex beyond the {} given", v.len()),
                    ));
                }
            }
            ShapeKind::TriMesh {
                vertices: v,
                indices: triangles.clone(),
            }
        }
    };
    let rotation = rotation_from_deg(ctx, &f("rotation_deg"), o.rotation_deg)?;
    Ok(ObjectSpec {
        name: o.name.clone(),
        shape,
        world_from_object: RigidTransform::new(rotation, ctx.vec3(&f("center_m"), o.center_m)?),
        material,
    })
}

fn camera(c: &CameraFile, name: &str, field: &str, ctx: &Ctx) -> Result<CameraMount, ScenarioError> {
    let f = |n: &str| format!("{field}.{n}");
    if c.width <= 0 {
        return Err(ctx.err(
            &f("width"),
            format!("{} must be a positive number of pixels", c.width),
        ));
    }
    if c.height <= 0 {
        return Err(ctx.err(
            &f("height"),
            format!("{} must be a positive number of pixels", c.height),
        ));
    }
    let (w, h) = (c.width as usize, c.height as usize);
    if w.saturating_mul(h) > pipeline::MAX_IMAGE_PIXELS {
        return Err(ctx.err(
            &f("width"),
            format!(
                "{w}x{h} pixels exceed the limit of {} pixels per image",
                pipeline::MAX_IMAGE_PIXELS
            ),
        ));
    }
    let camera = match (c.focal_length_px, c.focal_length_mm, c.pixel_pitch_um) {
        (Some(px), None, None) => PinholeCamera::new(w, h, ctx.positive(&f("focal_length_px"), px)?, px),
        (None, Some(mm), Some(um)) => PinholeCamera::from_lens(
            w,
            h,
            ctx.positive(&f("focal_length_mm"), mm)? * 1e-3,
            ctx.positive(&f("pixel_pitch_um"), um)? * 1e-6,
        ),
        _ => {
            return Err(ctx.err(
                field,
                "give either focal_length_px, or focal_length_mm with pixel_pitch_um",
            ));
        }
    }
    .map_err(|e| ctx.err(field, e.to_string()))?;
    let eye = ctx.vec3(&f("position_m"), c.position_m)?;
    let world_from_camera = match (c.look_at_m, c.yaw_pitch_roll_deg) {
        (Some(target), None) => {
            let target = ctx.vec3(&f("look_at_m"), target)?;
            if target.distance(eye) < 1e-9 {
                return Err(ctx.err(&f("look_at_m"), "must differ from position_m"));
            }
            RigidTransform::looking_at(eye, target, DVec3::Z)
        }
        (None, Some(ypr)) => {
            let ypr = ctx.vec3(&f("yaw_pitch_roll_deg"), ypr)?;
            let (yaw, pitch, roll) = (ypr.x.to_radians(), ypr.y.to_radians(), ypr.z.to_radians());
            let forward = DVec3::new(pitch.cos() * yaw.cos(), pitch.cos() * yaw.sin(), pitch.sin());
            let base = RigidTransform::looking_at(eye, eye + forward, DVec3::Z);
            RigidTransform::new((base.rotation * DQuat::from_rotation_z(roll)).normalize(), eye)
        }
        _ => return Err(ctx.err(field, "give either look_at_m or yaw_pitch_roll_deg")),
    };
    Ok(CameraMount {
        name: name.to_string(),
        model: c.model.name().to_string(),
        camera,
        world_from_camera,
        params: camera_params(c, field, ctx)?,
    })
}

/// An error in a value of the constants table (or its override).
fn constant_error(name: &str, message: impl Into<String>) -> ScenarioError {
    ScenarioError::new(crate::constants::FILE, None, Some(name), message)
}

/// A positive constant of the table.
fn positive_constant(name: &str) -> Result<f64, ScenarioError> {
    let v = crate::constants::known(name);
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(constant_error(name, format!("{v} must be a finite number > 0")))
    }
}

/// A non-negative constant of the table.
fn non_negative_constant(name: &str) -> Result<f64, ScenarioError> {
    let v = crate::constants::known(name);
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(constant_error(name, format!("{v} must be a finite number >= 0")))
    }
}

/// The radar constants of the table (`radar.<model>.range_noise_m`) on a preset.
fn apply_radar_constants(radar: &mut sim::rangefinder::Radar, model_name: &str) -> Result<(), ScenarioError> {
    let name = format!("radar.{model_name}.range_noise_m");
    if crate::constants::table().contains_key(&name) {
        radar.range_noise_m = non_negative_constant(&name)?;
    }
    Ok(())
}

/// The LIDAR constants of the table (`lidar.<family>.*`) on a preset of that family.
fn apply_lidar_constants(model_name: &str, model: &mut sim::lidar::LidarModel) -> Result<(), ScenarioError> {
    let family = match model_name {
        "utm30lx" | "utm30lx_ew" => "utm30lx",
        "ibeo_lux" => "ibeo_lux",
        _ => return Ok(()),
    };
    let name = format!("lidar.{family}.full_overlap_m");
    let overlap = positive_constant(&name)?;
    if overlap <= model.blind_range_m {
        return Err(constant_error(
            &name,
            format!("{overlap} must exceed the blind range {} m", model.blind_range_m),
        ));
    }
    model.full_overlap_m = overlap;
    model.noise_std = positive_constant(&format!("lidar.{family}.noise_std"))?;
    if family == "utm30lx" {
        let d = positive_constant("lidar.utm30lx.divergence_deg")?;
        model.divergence_deg = [d, d];
    }
    Ok(())
}

/// The model's preset with the constants table's values and the file's overrides.
fn camera_params(c: &CameraFile, field: &str, ctx: &Ctx) -> Result<CameraParams, ScenarioError> {
    let f = |n: &str| format!("{field}.{n}");
    let model = c.model.name();
    let Some(mut params) = preset(model) else {
        return Err(ctx.err(
            &f("model"),
            format!(
                "built-in data: camera model '{model}' has no preset ({})",
                model_names().join(", ")
            ),
        ));
    };
    if let Some(k1) = c.k1 {
        params.lens.k1 = ctx.finite(&f("k1"), k1)?;
    }
    if let Some(k2) = c.k2 {
        params.lens.k2 = ctx.finite(&f("k2"), k2)?;
    }
    if let Some(b) = c.blur_px {
        params.lens.blur_px = ctx.non_negative(&f("blur_px"), b)?;
    }
    use CameraModelFile as M;
    match (&c.model, &mut params.kind) {
        (M::Tau324(l) | M::Tau320(l) | M::A35(l), CameraKind::Lwir(p)) => {
            p.netd_k = positive_constant("lwir.netd_k")?;
            let fpn = crate::constants::known("lwir.fpn_offset_counts");
            if !(fpn.is_finite() && fpn >= 0.0) {
                return Err(constant_error(
                    "lwir.fpn_offset_counts",
                    format!("{fpn} must be a finite number >= 0"),
                ));
            }
            p.fpn_offset_counts = fpn;
            lwir_overrides(l, p, field, ctx)?;
        }
        (M::Sc655(l), CameraKind::Lwir(p)) => lwir_overrides(l, p, field, ctx)?,
        (M::Webcam(v) | M::KinectRgb(v) | M::Bumblebee2(v), CameraKind::Visual(p)) => {
            p.read_noise_e = non_negative_constant("visual.cmos.read_noise_e")?;
            visual_overrides(v, p, field, ctx)?;
        }
        (M::AtnNightVision(v), CameraKind::Visual(p)) => {
            p.read_noise_e = non_negative_constant("visual.night_vision.read_noise_e")?;
            p.ambient_radiance = positive_constant("visual.night_vision.ambient_radiance")?;
            visual_overrides(v, p, field, ctx)?;
        }
        (M::KinectDepth(_), CameraKind::Depth(_)) => {}
        _ => {
            return Err(ctx.err(
                &f("model"),
                format!("built-in data: camera model '{model}' has a preset of another kind of sensor"),
            ));
        }
    }
    Ok(params)
}

/// An LWIR camera's fields over its preset.
fn lwir_overrides(
    c: &LwirCameraFile,
    p: &mut sim::camera::LwirParams,
    field: &str,
    ctx: &Ctx,
) -> Result<(), ScenarioError> {
    let f = |n: &str| format!("{field}.{n}");
    if let Some(v) = c.netd_mk {
        p.netd_k = ctx.non_negative(&f("netd_mk"), v)? / 1000.0;
    }
    if let Some(v) = c.gain_ratio {
        p.gain_ratio = ctx.positive(&f("gain_ratio"), v)?;
    }
    if let Some(v) = c.offset_counts {
        p.offset_counts = ctx.finite(&f("offset_counts"), v)?;
    }
    if let Some(v) = c.drift_counts_per_min {
        p.drift_counts_per_s = ctx.finite(&f("drift_counts_per_min"), v)? / 60.0;
    }
    if let Some(v) = c.nuc_interval_s {
        p.nuc_interval_s = ctx.non_negative(&f("nuc_interval_s"), v)?;
    }
    if let Some(v) = c.nuc_step_counts {
        p.nuc_step_counts = ctx.non_negative(&f("nuc_step_counts"), v)?;
    }
    if let Some(v) = c.fpn_gain_std {
        p.fpn_gain_std = ctx.non_negative(&f("fpn_gain_std"), v)?;
    }
    if let Some(v) = c.fpn_offset_counts {
        p.fpn_offset_counts = ctx.non_negative(&f("fpn_offset_counts"), v)?;
    }
    if let Some(v) = c.scene_min_c {
        p.scene_min_k = ctx.celsius(&f("scene_min_c"), v)?;
    }
    if let Some(v) = c.scene_max_c {
        p.scene_max_k = ctx.celsius(&f("scene_max_c"), v)?;
    }
    if p.scene_max_k <= p.scene_min_k {
        return Err(ctx.err(&f("scene_max_c"), "must exceed scene_min_c"));
    }
    if let Some(conv) = c.raw_convention {
        p.raw_convention = match conv {
            RawConventionFile::Unsigned => RawConvention::Unsigned,
            RawConventionFile::Seed => RawConvention::Seed,
        };
    }
    Ok(())
}

/// A visual camera's fields over its preset.
fn visual_overrides(
    c: &VisualCameraFile,
    p: &mut sim::camera::VisualParams,
    field: &str,
    ctx: &Ctx,
) -> Result<(), ScenarioError> {
    let f = |n: &str| format!("{field}.{n}");
    if let Some(v) = c.auto_exposure {
        p.auto_exposure = v;
    }
    if let Some(v) = c.ambient_radiance {
        p.ambient_radiance = ctx.positive(&f("ambient_radiance"), v)?;
    }
    if let Some(v) = c.read_noise_e {
        p.read_noise_e = ctx.non_negative(&f("read_noise_e"), v)?;
    }
    Ok(())
}

/// The pose of an x-forward, y-left, z-up sensor frame.
fn forward_pose(r: &RangefinderFile, field: &str, ctx: &Ctx) -> Result<RigidTransform, ScenarioError> {
    let f = |n: &str| format!("{field}.{n}");
    let eye = ctx.vec3(&f("position_m"), r.position_m)?;
    let (yaw, pitch, roll) = match (r.look_at_m, r.yaw_pitch_roll_deg) {
        (Some(target), None) => {
            let d = ctx.vec3(&f("look_at_m"), target)? - eye;
            if d.length() < 1e-9 {
                return Err(ctx.err(&f("look_at_m"), "must differ from position_m"));
            }
            let d = d.normalize();
            (d.y.atan2(d.x), d.z.clamp(-1.0, 1.0).asin(), 0.0)
        }
        (None, Some(ypr)) => {
            let v = ctx.vec3(&f("yaw_pitch_roll_deg"), ypr)?;
            (v.x.to_radians(), v.y.to_radians(), v.z.to_radians())
        }
        _ => return Err(ctx.err(field, "give either look_at_m or yaw_pitch_roll_deg")),
    };
    Ok(RigidTransform::new(
        DQuat::from_euler(glam::EulerRot::ZYX, yaw, -pitch, roll),
        eye,
    ))
}

fn laser(l: &LaserFile, k: usize, ctx: &Ctx) -> Result<LaserExtinction, ScenarioError> {
    let f = |n: &str| format!("laser_extinction[{k}].{n}");
    let from = ctx.vec3(&f("from_m"), l.from_m)?;
    let to = ctx.vec3(&f("to_m"), l.to_m)?;
    if from.distance(to) < 1e-6 {
        return Err(ctx.err(&f("to_m"), "the beam needs a positive length"));
    }
    Ok(LaserExtinction::hene(
        &l.name,
        from,
        to,
        ctx.non_negative(&f("noise_std"), l.noise_std)?,
    ))
}

/// The scene's smoke from its `[smoke]` tables: none (clear air), one, or several superposed
/// (they must share one particulate's optics).
fn scene_smoke(tables: &[SmokeFile], ambient_k: f64, ctx: &Ctx) -> Result<Smoke, ScenarioError> {
    match tables {
        [] => Ok(Smoke::laminar(
            Box::new(NoSmoke { ambient_k }),
            SmokeOptics::for_kind(SmokeKind::Latex),
        )),
        [one] => build_smoke_ctx(one, "smoke", ambient_k, ctx),
        [first, rest @ ..] => {
            let base = build_smoke_ctx(first, "smoke[0]", ambient_k, ctx)?;
            let optics = base.optics.clone();
            let mut fields = vec![(base.field, base.structure)];
            for (k, table) in rest.iter().enumerate() {
                let field = format!("smoke[{}]", k + 1);
                let smoke = build_smoke_ctx(table, &field, ambient_k, ctx)?;
                if smoke.optics != optics {
                    return Err(ctx.err(
                        &format!("{field}.kind"),
                        format!(
                            "superposed smoke fields must share one particulate's optics: smoke[0] is {} ({} m^2/g), \
                             this one {} ({} m^2/g) or has other particle parameters",
                            first.kind.name(),
                            optics.sigma_s_m2_per_g,
                            table.kind.name(),
                            smoke.optics.sigma_s_m2_per_g
                        ),
                    ));
                }
                fields.push((smoke.field, smoke.structure));
            }
            Ok(Smoke {
                field: Box::new(sim::smoke::SuperposedField::new(fields, ambient_k)),
                optics,
                structure: None,
            })
        }
    }
}

/// Builds a smoke from a `[smoke]` table found at `field` of the TOML `text` of `file`.
pub fn build_smoke(
    smoke: &SmokeFile,
    field: &str,
    ambient_k: f64,
    file: &str,
    text: &str,
    source: &dyn DataSource,
) -> Result<Smoke, ScenarioError> {
    build_smoke_ctx(smoke, field, ambient_k, &Ctx { file, text, source })
}

/// [`build_smoke`] in a loader's context.
pub(crate) fn build_smoke_ctx(
    s: &SmokeFile,
    field: &str,
    ambient_k: f64,
    ctx: &Ctx,
) -> Result<Smoke, ScenarioError> {
    let optics = smoke_optics(s, s.kind.to_sim(), field, ctx)?;
    let sigma = optics.sigma_s_m2_per_g;
    let field_box: Box<dyn sim::SmokeField> = match &s.field {
        SmokeFieldFile::None {} => Box::new(NoSmoke { ambient_k }),
        SmokeFieldFile::UniformLayer(l) => Box::new(UniformLayer {
            region: layer_region(l.region_min_m, l.region_max_m, false, field, ctx)?,
            concentration: layer_concentration(l.concentration(), sigma, field, ctx)?,
            temperature: gas_temperature(
                l.temperature_c,
                &l.temperature_timeline,
                "temperature",
                ambient_k,
                field,
                ctx,
            )?,
            ambient_k,
        }),
        SmokeFieldFile::TwoZone(l) => {
            let concentration = layer_concentration(l.concentration(), sigma, field, ctx)?;
            Box::new(two_zone_layer(l, concentration, ambient_k, field, ctx)?)
        }
        SmokeFieldFile::Grid(g) => Box::new(grid_smoke(g, ambient_k, field, ctx)?),
    };
    let structure = match s.field.turbulence() {
        Some(t) => turbulence(t, field_box.as_ref(), &format!("{field}.turbulence"), ctx)?,
        None => None,
    };
    Ok(Smoke {
        field: field_box,
        optics,
        structure,
    })
}

/// A layer's mass concentration history, kg/m^3, from exactly one of its concentration fields.
fn layer_concentration(
    c: ConcentrationFields,
    sigma_s_m2_per_g: f64,
    field: &str,
    ctx: &Ctx,
) -> Result<Timeline, ScenarioError> {
    let f = |n: &str| format!("{field}.{n}");
    let constant = c
        .visibility_constant
        .map(|v| ctx.positive(&f("visibility_constant"), v))
        .transpose()?;
    match (
        c.concentration_mg_m3,
        c.concentration_timeline,
        c.visibility_timeline,
    ) {
        (Some(m), None, None) => Ok(Timeline::constant(
            ctx.non_negative(&f("concentration_mg_m3"), m)? / 1000.0,
        )),
        (None, Some(path), None) => {
            let tl = ctx.timeline(
                &f("concentration_timeline"),
                path,
                "mass_concentration_mg_m3",
                sim::ValueBound::AtLeast(0.0),
            )?;
            Ok(tl.map(|m| m / 1000.0))
        }
        (None, None, Some(path)) => {
            let tl = ctx.timeline(
                &f("visibility_timeline"),
                path,
                "visibility_m",
                sim::ValueBound::Above(0.0),
            )?;
            let constant = constant.unwrap_or(sim::smoke::visibility::C_APPENDIX_A);
            // V = C / beta and beta = sigma_s * M_s at 632.8 nm (eq. 28-29, 32).
            Ok(
                tl.map(|v| {
                    sim::smoke::visibility::extinction_from_visibility(v, constant) / sigma_s_m2_per_g
                }),
            )
        }
        _ => Err(ctx.err(
            &f("field"),
            "give exactly one of concentration_mg_m3, concentration_timeline, visibility_timeline",
        )),
    }
}

/// A gas temperature history, K, from `<name>_timeline`, else `<name>_c`, else the ambient air.
fn gas_temperature(
    value: Option<f64>,
    timeline: &Option<String>,
    name: &str,
    ambient_k: f64,
    field: &str,
    ctx: &Ctx,
) -> Result<Timeline, ScenarioError> {
    match (timeline, value) {
        (Some(path), _) => Ok(ctx
            .timeline(
                &format!("{field}.{name}_timeline"),
                path,
                "temperature_c",
                sim::ValueBound::Above(-sim::ZERO_CELSIUS_K),
            )?
            .map(|c| c + ZERO_CELSIUS_K)),
        (None, Some(c)) => Ok(Timeline::constant(ctx.celsius(&format!("{field}.{name}_c"), c)?)),
        (None, None) => Ok(Timeline::constant(ambient_k)),
    }
}

/// The box a layer fills; a two-zone layer's must be finite (its front runs along x).
fn layer_region(
    lo: [f64; 3],
    hi: [f64; 3],
    finite_required: bool,
    field: &str,
    ctx: &Ctx,
) -> Result<AxisBox, ScenarioError> {
    for a in 0..3 {
        let (fl, fh) = (
            format!("{field}.region_min_m[{a}]"),
            format!("{field}.region_max_m[{a}]"),
        );
        if lo[a].is_nan() || (finite_required && !lo[a].is_finite()) {
            return Err(ctx.err(&fl, format!("{} is not a finite number", lo[a])));
        }
        if hi[a].is_nan() || (finite_required && !hi[a].is_finite()) {
            return Err(ctx.err(&fh, format!("{} is not a finite number", hi[a])));
        }
        if lo[a] >= hi[a] {
            return Err(ctx.err(
                &fh,
                format!("{} must exceed region_min_m[{a}] = {}", hi[a], lo[a]),
            ));
        }
    }
    Ok(AxisBox::new(DVec3::from(lo), DVec3::from(hi)))
}

/// A two-zone layer (`field = "two-zone"`).
fn two_zone_layer(
    l: &TwoZoneFile,
    concentration: Timeline,
    ambient_k: f64,
    field: &str,
    ctx: &Ctx,
) -> Result<TwoZoneLayer, ScenarioError> {
    let f = |n: &str| format!("{field}.{n}");
    let region = layer_region(l.region_min_m, l.region_max_m, true, field, ctx)?;
    let interface_height = match (&l.interface_timeline, l.interface_height_m) {
        (Some(path), None) => ctx.timeline(
            &f("interface_timeline"),
            path,
            "interface_height_m",
            sim::ValueBound::Any,
        )?,
        (None, Some(z)) => Timeline::constant(ctx.finite(&f("interface_height_m"), z)?),
        _ => {
            return Err(ctx.err(
                &f("field"),
                "a two-zone field needs exactly one of interface_height_m, interface_timeline",
            ));
        }
    };
    let front_source_x = match l.front_source_x_m {
        Some(x) => {
            let x = ctx.finite(&f("front_source_x_m"), x)?;
            if x < region.lo.x || x > region.hi.x {
                return Err(ctx.err(
                    &f("front_source_x_m"),
                    format!("{x} lies outside the region's x range"),
                ));
            }
            x
        }
        None => region.hi.x,
    };
    Ok(TwoZoneLayer {
        region,
        interface_height,
        concentration,
        lower_layer_fraction: match l.lower_layer_fraction {
            Some(v) => ctx.unit(&f("lower_layer_fraction"), v)?,
            None => 0.0,
        },
        front_source_x,
        front_speed_m_s: ctx.positive(&f("front_speed_m_s"), l.front_speed_m_s)?,
        front_start_time_s: match l.front_start_time_s {
            Some(t) => ctx.finite(&f("front_start_time_s"), t)?,
            None => 0.0,
        },
        ambient_k,
        ceiling_temperature_source: gas_temperature(
            l.ceiling_temperature_source_c,
            &l.ceiling_temperature_source_timeline,
            "ceiling_temperature_source",
            ambient_k,
            field,
            ctx,
        )?,
        ceiling_temperature_far: gas_temperature(
            l.ceiling_temperature_far_c,
            &l.ceiling_temperature_far_timeline,
            "ceiling_temperature_far",
            ambient_k,
            field,
            ctx,
        )?,
    })
}

/// A voxel grid read from its file (`field = "grid"`), at most 50 million voxels.
fn grid_smoke(g: &GridFile, ambient_k: f64, field: &str, ctx: &Ctx) -> Result<VoxelGridSmoke, ScenarioError> {
    let f = |n: &str| format!("{field}.{n}");
    let origin = ctx.vec3(&f("origin_m"), g.origin_m)?;
    let size = ctx.positive_vec3(&f("voxel_size_m"), g.voxel_size_m)?;
    let mut n = [0usize; 3];
    for a in 0..3 {
        if g.dims[a] <= 0 {
            return Err(ctx.err(
                &f(&format!("dims[{a}]")),
                format!("{} must be a positive number of voxels", g.dims[a]),
            ));
        }
        n[a] = g.dims[a] as usize;
    }
    if n.iter().product::<usize>() > 50_000_000 {
        return Err(ctx.err(&f("dims"), format!("{n:?} is more than 50 million voxels")));
    }
    let grid = GridSpec::new(Point3::from(origin), Vector3::from(size), n)
        .map_err(|e| ctx.err(&f("dims"), e.to_string()))?;
    let scale = match &g.scale_timeline {
        Some(p) => ctx.timeline(&f("scale_timeline"), p, "scale", sim::ValueBound::AtLeast(0.0))?,
        None => Timeline::constant(1.0),
    };
    let (text, shown) = ctx.source.read(&g.file, ctx.file).map_err(|mut e| {
        e.line = line_of(ctx.text, &f("file"));
        e.field = Some(f("file"));
        e
    })?;
    VoxelGridSmoke::parse_csv(&text, &shown, grid, ambient_k, scale).map_err(|e| sim_error(&shown, e))
}

/// A simulator parameter error as a scenario error at `prefix.field`.
fn param_error(ctx: &Ctx, prefix: &str, e: SimError) -> ScenarioError {
    match e {
        SimError::InvalidParameter { field, value, reason } => {
            let field = format!("{prefix}.{}", field.trim_start_matches("turbulence."));
            ctx.err(&field, format!("{value} {reason}"))
        }
        other => ctx.err(prefix, other.to_string()),
    }
}

/// The smoke's particle optics: the fuel's defaults with the file's overrides.
fn smoke_optics(
    s: &SmokeFile,
    kind: SmokeKind,
    field: &str,
    ctx: &Ctx,
) -> Result<SmokeOptics, ScenarioError> {
    let f = |n: &str| format!("{field}.{n}");
    let sigma = match s.sigma_s_m2_per_g {
        Some(v) => ctx.positive(&f("sigma_s_m2_per_g"), v)?,
        None => kind.sigma_s_m2_per_g(),
    };
    let index = match &s.refractive_index {
        Some(name) => SootIndexSet::parse(name).map_err(|_| {
            ctx.err(
                &f("refractive_index"),
                format!(
                    "unknown soot refractive-index set '{name}' ({})",
                    SootIndexSet::ALL.map(|i| i.name()).join(", ")
                ),
            )
        })?,
        None => SootIndexSet::ChangCharalampopoulos1990,
    };
    let d = FractalAggregates::for_kind(kind);
    let aggregates = FractalAggregates::new(
        s.primary_diameter_nm.unwrap_or(d.primary_diameter_nm),
        match s.fractal_dimension {
            Some(v) => v,
            None => crate::constants::known("soot.fractal_dimension"),
        },
        s.fractal_prefactor.unwrap_or(d.fractal_prefactor),
        match s.aggregate_geometric_mean_primaries {
            Some(v) => v,
            None => crate::constants::known("soot.aggregate_geometric_mean_primaries"),
        },
        s.aggregate_geometric_std.unwrap_or(d.geometric_std),
        s.soot_density_g_cm3.unwrap_or(d.density_g_cm3),
    )
    .map_err(|e| param_error(ctx, field, e))?;
    SmokeOptics::from_particles(sigma, index, aggregates).map_err(|e| param_error(ctx, field, e))
}

/// The turbulent structure of a layer field; `None` when it has neither fluctuation nor
/// interface displacement (laminar).
fn turbulence(
    t: &TurbulenceFile,
    mean: &dyn sim::SmokeField,
    field: &str,
    ctx: &Ctx,
) -> Result<Option<Turbulence>, ScenarioError> {
    let f = |n: &str| format!("{field}.{n}");
    let intensity = match t.intensity {
        Some(v) => ctx.non_negative(&f("intensity"), v)?,
        None => {
            let v = crate::constants::known("smoke.turbulence_intensity");
            if !(v.is_finite() && v >= 0.0) {
                return Err(constant_error(
                    "smoke.turbulence_intensity",
                    format!("{v} must be a finite number >= 0"),
                ));
            }
            v
        }
    };
    let length = match t.length_scale_m {
        Some(v) => ctx.positive(&f("length_scale_m"), v)?,
        None => positive_constant("smoke.turbulence_length_scale_m")?,
    };
    let region = mean.bounds();
    let width = match t.interface_width_m {
        Some(v) => ctx.non_negative(&f("interface_width_m"), v)?,
        None => {
            let fraction = non_negative_constant("smoke.interface_width_fraction")?;
            let Some(ceiling_m) = region.map(|r| r.hi.z).filter(|z| *z > 0.0) else {
                return Err(ctx.err(
                    field,
                    "the layer has no ceiling above the floor z = 0 to scale the default interface \
                     width by: give interface_width_m",
                ));
            };
            fraction * ceiling_m
        }
    };
    if intensity == 0.0 && width == 0.0 {
        return Ok(None);
    }
    let Some(region) = region else {
        return Err(ctx.err(field, "this smoke field cannot carry a turbulent structure"));
    };
    let velocity = match t.velocity_m_s {
        Some(v) => ctx.vec3(&f("velocity_m_s"), v)?,
        None => mean.mean_velocity_m_s(),
    };
    let ratio = match t.velocity_fluctuation_ratio {
        Some(r) => ctx.positive(&f("velocity_fluctuation_ratio"), r)?,
        None => DEFAULT_VELOCITY_FLUCTUATION_RATIO,
    };
    let renewal = match t.renewal_time_s {
        Some(r) => ctx.positive(&f("renewal_time_s"), r)?,
        None => {
            let speed = velocity.length();
            if speed <= 0.0 {
                return Err(ctx.err(
                    field,
                    "the layer has no mean flow: give velocity_m_s or renewal_time_s",
                ));
            }
            length / (ratio * speed)
        }
    };
    let spec = TurbulenceSpec {
        intensity,
        length_scale_m: length,
        velocity_m_s: velocity,
        renewal_time_s: renewal,
        interface_std_m: width / std::f64::consts::SQRT_2,
    };
    Turbulence::new(spec, region, 3.0 * spec.interface_std_m, 0)
        .map(Some)
        .map_err(|e| param_error(ctx, field, e))
}

/// Velocity fluctuation over mean velocity on the axis of a turbulent buoyant plume, 0.33
/// (A. Shabbir and W. K. George, J. Fluid Mech. 275, 1-32 (1994)): the default that turns a
/// layer's speed into its eddy-turnover time.
pub const DEFAULT_VELOCITY_FLUCTUATION_RATIO: f64 = 0.33;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{EmbeddedSource, builtin_scenarios};

    /// Property: every built-in scenario loads, has a main camera in air, and a smoke.
    #[test]
    fn builtins_load() {
        for b in builtin_scenarios() {
            let s = Scenario::from_toml(b.toml, b.name, &EmbeddedSource).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(s.name, b.name);
            assert!(s.rig.main().is_some(), "{}", b.name);
            assert!(!s.world.geometry.objects().is_empty());
        }
        crate::experiments::AppASmoke::builtin().unwrap_or_else(|e| panic!("{e}"));
    }

    const GOOD: &str = r#"name = "t"
description = "test"
ambient_temperature_c = 20.0

[[materials]]
name = "m"
emissivity = 0.9
reflectivity_905 = 0.5
albedo = 0.5

[[objects]]
name = "box"
material = "m"
shape = "cuboid"
size_m = [1.0, 1.0, 1.0]
center_m = [5.0, 0.0, 0.0]

[smoke]
kind = "latex"
field = "uniform-layer"
concentration_mg_m3 = 100.0
region_min_m = [-10.0, -10.0, 0.5]
region_max_m = [10.0, 10.0, 2.0]

[[cameras]]
name = "cam"
model = "tau320"
width = 32
height = 24
focal_length_px = 40.0
position_m = [0.0, 0.0, 0.0]
look_at_m = [1.0, 0.0, 0.0]
"#;

    fn load(text: &str) -> Result<Scenario, ScenarioError> {
        Scenario::from_toml(text, "t.toml", &EmbeddedSource)
    }

    /// Property: the schema's camera models are exactly the simulator's presets, each taking
    /// the fields of its preset's kind of sensor: a model loads with a field of its own kind
    /// and is refused, naming the field, with one of another kind.
    #[test]
    fn camera_models_are_the_presets_with_their_own_fields() {
        // The match in `CameraModelFile::name` has one arm per variant, in the presets' order.
        assert_eq!(
            model_names().len(),
            9,
            "a preset was added or removed: change CameraModelFile"
        );
        for &name in model_names() {
            let kind = preset(name).map(|p| p.kind);
            let (own, other) = match kind {
                Some(CameraKind::Lwir(_)) => ("netd_mk = 40.0", "read_noise_e = 2.0"),
                Some(CameraKind::Visual(_)) => ("read_noise_e = 2.0", "netd_mk = 40.0"),
                Some(CameraKind::Depth(_)) => ("", "netd_mk = 40.0"),
                None => panic!("no preset for the schema's model {name}"),
            };
            let with =
                |extra: &str| GOOD.replace("model = \"tau320\"", &format!("model = \"{name}\"\n{extra}"));
            let s = load(&with(own)).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(s.rig.cameras[0].model, name);
            let e = load(&with(other)).expect_err(name).to_string();
            let key = other.split(' ').next().unwrap_or_default();
            assert!(
                e.starts_with(&format!(
                    "t.toml:28: field cameras[0].{key}: unknown field `{key}`"
                )),
                "{name}: {e}"
            );
        }
    }

    /// Property: where a scenario leaves them out, a flame's absorption comes from its fuel's
    /// constant, a radar's range noise, a visual camera's read noise and the night vision's
    /// ambient light from the constants table, and a turbulent layer's length scale too; a
    /// value the file gives wins, and a flame with neither value nor fuel is refused naming
    /// its field.
    #[test]
    fn constants_fill_what_the_file_leaves_out() {
        let known = crate::constants::known;
        let flame = |extra: &str| {
            format!(
                "{GOOD}\n[[flames]]\nname = \"f\"\nbase_center_m = [3.0, 0.0, 0.0]\ndiameter_m = 0.4\n\
                 heat_release_kw = 200.0\n{extra}"
            )
        };
        let s = load(&flame("fuel = \"heptane\"\n")).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            s.world.flames[0].spec().absorption_per_m,
            known("flame.heptane.absorption_per_m")
        );
        let s = load(&flame("fuel = \"wood_crib\"\n")).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            s.world.flames[0].spec().absorption_per_m,
            known("flame.wood_crib.absorption_per_m")
        );
        let s =
            load(&flame("fuel = \"heptane\"\nabsorption_per_m = 0.3\n")).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(s.world.flames[0].spec().absorption_per_m, 0.3);
        let e = load(&flame("")).unwrap_err().to_string();
        assert!(
            e.contains("field flames[0].absorption_per_m: give absorption_per_m"),
            "{e}"
        );
        let e = load(&flame("fuel = \"peat\"\n")).unwrap_err().to_string();
        assert!(e.contains("peat"), "{e}");

        let sensors = format!(
            "{GOOD}\n[[radars]]\nname = \"r\"\nmodel = \"fmcw_24ghz\"\nposition_m = [0.0, 0.0, 0.0]\n\
             yaw_pitch_roll_deg = [0.0, 0.0, 0.0]\n\
             [[cameras]]\nname = \"nv\"\nmodel = \"atn_night_vision\"\nwidth = 32\nheight = 24\n\
             focal_length_px = 40.0\nposition_m = [0.0, 0.0, 0.0]\nlook_at_m = [1.0, 0.0, 0.0]\n\
             [[cameras]]\nname = \"web\"\nmodel = \"webcam\"\nwidth = 32\nheight = 24\n\
             focal_length_px = 40.0\nposition_m = [0.0, 0.0, 0.0]\nlook_at_m = [1.0, 0.0, 0.0]\n\
             read_noise_e = 9.0\n"
        );
        let s = load(&sensors).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            s.rig.radars[0].range_noise_m,
            known("radar.fmcw_24ghz.range_noise_m")
        );
        let visual = |name: &str| match s.rig.camera(name).map(|m| &m.params.kind) {
            Some(sim::camera::CameraKind::Visual(v)) => *v,
            _ => panic!("{name} is a visual camera"),
        };
        assert_eq!(
            visual("nv").read_noise_e,
            known("visual.night_vision.read_noise_e")
        );
        assert_eq!(
            visual("nv").ambient_radiance,
            known("visual.night_vision.ambient_radiance")
        );
        assert_eq!(visual("web").read_noise_e, 9.0);
        assert_ne!(
            known("visual.cmos.read_noise_e"),
            9.0,
            "the file's value must differ to be seen"
        );
    }

    /// Property: `[[smoke]]` tables superpose (optical depth exactly the sum of the fields'),
    /// the single `[smoke]` table still loads, a second table of other optics is refused with
    /// its field and line named, and a suite-style override changes every table.
    #[test]
    fn smoke_tables_superpose() {
        let layer = |lo: f64, hi: f64, mg: f64, kind: &str| {
            format!(
                "[[smoke]]\nkind = \"{kind}\"\nfield = \"uniform-layer\"\nconcentration_mg_m3 = {mg}\n\
                 region_min_m = [-10.0, -10.0, {lo}]\nregion_max_m = [10.0, 10.0, {hi}]\n"
            )
        };
        let start = GOOD.find("[smoke]").unwrap();
        let end = GOOD.find("[[cameras]]").unwrap();
        let with = |tables: &str| format!("{}{tables}\n{}", &GOOD[..start], &GOOD[end..]);
        let one = load(&GOOD.replace("concentration_mg_m3 = 100.0", "concentration_mg_m3 = 30.0")).unwrap();
        let two = load(&with(
            &(layer(0.5, 2.0, 30.0, "latex") + &layer(1.0, 3.0, 50.0, "latex")),
        ))
        .unwrap();
        assert_eq!(two.raw.smoke.len(), 2);
        let (a, b) = (DVec3::new(0.0, 0.0, 0.0), DVec3::new(3.0, 1.0, 4.0));
        let single = |mg: f64, lo: f64, hi: f64| {
            let s = load(&with(&layer(lo, hi, mg, "latex"))).unwrap();
            s.world.smoke.at(0.0).optical_depth(a, b, 0.6328)
        };
        let sum = single(30.0, 0.5, 2.0) + single(50.0, 1.0, 3.0);
        let tau = two.world.smoke.at(0.0).optical_depth(a, b, 0.6328);
        assert!((tau - sum).abs() < 1e-12 * sum.max(1.0), "{tau} vs {sum}");
        assert!((one.world.smoke.at(0.0).optical_depth(a, b, 0.6328) - single(30.0, 0.5, 2.0)).abs() < 1e-12);
        let e = load(&with(
            &(layer(0.5, 2.0, 30.0, "latex") + &layer(1.0, 3.0, 50.0, "propane")),
        ))
        .unwrap_err()
        .to_string();
        assert!(e.contains("smoke[1].kind") && e.contains("t.toml:"), "{e}");
        let mut two = two;
        let mut clear = toml::Table::new();
        clear.insert("concentration_mg_m3".into(), toml::Value::Float(0.0));
        two.override_smoke(&clear, "level").unwrap();
        assert_eq!(two.world.smoke.at(0.0).optical_depth(a, b, 0.6328), 0.0);
        assert!(
            two.raw
                .smoke
                .iter()
                .all(|s| s.field.concentration().and_then(|c| c.concentration_mg_m3) == Some(0.0))
        );
    }

    /// Property: a turbulence table gives the smoke a structure with the file's parameters (the
    /// interface width as sqrt(2) sigma_eta), and zero intensity and width leave it laminar.
    #[test]
    fn turbulence_table_builds_a_structure() {
        let text = GOOD.replacen(
            "region_max_m = [10.0, 10.0, 2.0]",
            "region_max_m = [10.0, 10.0, 2.0]\n[smoke.turbulence]\nintensity = 0.3\nlength_scale_m = 0.4\n\
             interface_width_m = 0.2\nvelocity_m_s = [0.5, 0.0, 0.0]",
            1,
        );
        let s = load(&text).unwrap();
        let t = s.world.smoke.structure.as_ref().expect("a structure");
        assert_eq!(t.spec().intensity, 0.3);
        assert!((t.spec().interface_std_m - 0.2 / std::f64::consts::SQRT_2).abs() < 1e-15);
        // Default renewal: L / (0.33 |U|).
        assert!((t.spec().renewal_time_s - 0.4 / (0.33 * 0.5)).abs() < 1e-12);
        let text = GOOD.replacen(
            "region_max_m = [10.0, 10.0, 2.0]",
            "region_max_m = [10.0, 10.0, 2.0]\n[smoke.turbulence]\nintensity = 0.0\nlength_scale_m = 0.4\n\
             interface_width_m = 0.0",
            1,
        );
        assert!(load(&text).unwrap().world.smoke.structure.is_none());
        // Without intensity and length scale, the constants table's.
        let text = GOOD.replacen(
            "region_max_m = [10.0, 10.0, 2.0]",
            "region_max_m = [10.0, 10.0, 2.0]\n[smoke.turbulence]\ninterface_width_m = 0.2\n\
             velocity_m_s = [0.5, 0.0, 0.0]",
            1,
        );
        let s = load(&text).unwrap();
        let t = s.world.smoke.structure.as_ref().expect("a structure");
        assert_eq!(
            t.spec().intensity,
            crate::constants::known("smoke.turbulence_intensity")
        );
        assert_eq!(
            t.spec().length_scale_m,
            crate::constants::known("smoke.turbulence_length_scale_m")
        );
        // Without an interface width, the constants table's fraction of the 2 m ceiling.
        let text = GOOD.replacen(
            "region_max_m = [10.0, 10.0, 2.0]",
            "region_max_m = [10.0, 10.0, 2.0]\n[smoke.turbulence]\nvelocity_m_s = [0.5, 0.0, 0.0]",
            1,
        );
        let s = load(&text).unwrap();
        let t = s.world.smoke.structure.as_ref().expect("a structure");
        let width_m = crate::constants::known("smoke.interface_width_fraction") * 2.0;
        assert!(width_m > 0.0);
        assert!((t.spec().interface_std_m - width_m / std::f64::consts::SQRT_2).abs() < 1e-15);
    }

    /// Property: each kind of bad input gives an error naming file, line and field.
    #[test]
    fn bad_inputs_name_file_line_and_field() {
        assert!(load(GOOD).is_ok());
        let cases: &[(&str, &str, &str)] = &[
            (
                "size_m = [1.0, 1.0, 1.0]",
                "size_m = [1.0, -1.0, 1.0]",
                "t.toml:15: field objects[0].size_m[1]: -1 must be a finite number > 0",
            ),
            (
                "concentration_mg_m3 = 100.0",
                "concentration_mg_m3 = -3.0",
                "t.toml:21: field smoke.concentration_mg_m3: -3 must be a finite number >= 0",
            ),
            (
                "concentration_mg_m3 = 100.0",
                "concentration_mg_m3 = nan",
                "t.toml:21: field smoke.concentration_mg_m3: nan is not a finite number",
            ),
            (
                "width = 32",
                "width = 0",
                "t.toml:28: field cameras[0].width: 0 must be a positive number of pixels",
            ),
            (
                "emissivity = 0.9",
                "emissivity = 1.5",
                "t.toml:7: field materials[0].emissivity: 1.5 must lie in [0, 1]",
            ),
            (
                "material = \"m\"",
                "material = \"nope\"",
                "t.toml:13: field objects[0].material: unknown material 'nope' (materials: m)",
            ),
            (
                "shape = \"cuboid\"",
                "shape = \"cone\"",
                "t.toml:14: field objects[0].shape: unknown variant `cone`, expected one of `cuboid`, `cylinder`, `ball`, `mesh`",
            ),
            (
                "width = 32",
                "width = \"wide\"",
                "t.toml:28: field cameras[0].width: invalid type: string \"wide\", expected i64",
            ),
            (
                "albedo = 0.5\n",
                "albedo = 0.5\ncolour = 3\n",
                "t.toml:10: field materials[0].colour: unknown field `colour`",
            ),
            (
                "position_m = [0.0, 0.0, 0.0]",
                "position_m = [5.0, 0.0, 0.0]",
                "camera 'cam' sits inside object 'box'",
            ),
            (
                "field = \"uniform-layer\"",
                "field = \"fog\"",
                "t.toml:20: field smoke.field: unknown variant `fog`, expected one of `none`, `uniform-layer`, `two-zone`, `grid`",
            ),
            (
                "kind = \"latex\"",
                "kind = \"diesel\"",
                "t.toml:19: field smoke.kind: unknown variant `diesel`, expected one of `latex`, `propane`, `wood`",
            ),
            (
                "region_max_m = [10.0, 10.0, 2.0]",
                "region_max_m = [10.0, 10.0, 0.1]",
                "t.toml:23: field smoke.region_max_m[2]: 0.1 must exceed",
            ),
            (
                "concentration_mg_m3 = 100.0",
                "concentration_timeline = \"nope.csv\"",
                "t.toml:21: field smoke.concentration_timeline: no built-in data file 'nope.csv'",
            ),
            (
                "region_max_m = [10.0, 10.0, 2.0]",
                "region_max_m = [10.0, 10.0, 2.0]\ninterface_height_m = 1.0",
                "t.toml:24: field smoke.interface_height_m: unknown field `interface_height_m`",
            ),
            ("name = \"t\"", "name = \"t", "t.toml:1:"),
            (
                "look_at_m = [1.0, 0.0, 0.0]\n",
                "look_at_m = [1.0, 0.0, 0.0]\n[[radars]]\nname = \"r\"\nmodel = \"micropilot_m\"\n\
                 position_m = [0.0, 1.0, 1.0]\nyaw_pitch_roll_deg = [0.0, 0.0, 0.0]\nspin_rev_per_s = 0.5\n",
                "t.toml:38: field radars[0].spin_rev_per_s: unknown field `spin_rev_per_s`",
            ),
            (
                "albedo = 0.5\n",
                "albedo = 0.5\nthermal = { preset = \"cardboard\" }\n",
                "t.toml:10: field materials[0].thermal.preset: unknown thermal preset 'cardboard'",
            ),
            (
                "albedo = 0.5\n",
                "albedo = 0.5\ntemperature_c = 40.0\nthermal = { preset = \"plywood-13mm\" }\n",
                "field materials[0].thermal: a material that heats has its temperature computed",
            ),
            (
                "albedo = 0.5\n",
                "albedo = 0.5\nthermal = { conductivity_w_mk = 0.2 }\n",
                "field materials[0].thermal: needs density_kg_m3 (or a preset)",
            ),
            (
                "albedo = 0.5\n",
                "albedo = 0.5\nthermal = { preset = \"plywood-13mm\", thickness_m = -1.0 }\n",
                "field materials[0].thermal.thickness_m: -1 must be a finite number > 0",
            ),
            (
                "kind = \"latex\"",
                "kind = \"latex\"\nrefractive_index = \"graphite\"",
                "t.toml:20: field smoke.refractive_index: unknown soot refractive-index set 'graphite'",
            ),
            (
                "kind = \"latex\"",
                "kind = \"latex\"\nprimary_diameter_nm = -5.0",
                "field smoke.primary_diameter_nm: -5 must be a finite number > 0",
            ),
            (
                "kind = \"latex\"",
                "kind = \"latex\"\nangstrom_exponent = 1.2",
                "t.toml:20: field smoke.angstrom_exponent: unknown field `angstrom_exponent`",
            ),
            (
                "region_max_m = [10.0, 10.0, 2.0]",
                "region_max_m = [10.0, 10.0, 2.0]\n[smoke.turbulence]\nintensity = -0.2\nlength_scale_m = 0.2\ninterface_width_m = 0.1\nvelocity_m_s = [0.1, 0.0, 0.0]",
                "t.toml:25: field smoke.turbulence.intensity: -0.2 must be a finite number >= 0",
            ),
            (
                "region_max_m = [10.0, 10.0, 2.0]",
                "region_max_m = [10.0, 10.0, 2.0]\n[smoke.turbulence]\nintensity = 0.4\nlength_scale_m = 0.2\ninterface_width_m = 0.1",
                "field smoke.turbulence: the layer has no mean flow: give velocity_m_s or renewal_time_s",
            ),
            (
                "region_max_m = [10.0, 10.0, 2.0]",
                "region_max_m = [10.0, 10.0, 2.0]\n[smoke.turbulence]\nintensity = 0.4\nlength_scale_m = 0.001\ninterface_width_m = 0.1\nrenewal_time_s = 2.0",
                "field smoke.turbulence.length_scale_m: 0.001 gives",
            ),
        ];
        for (from, to, expected) in cases {
            assert!(GOOD.contains(from), "{from}");
            let text = GOOD.replacen(from, to, 1);
            let e = load(&text).expect_err(to).to_string();
            assert!(
                e.contains(expected),
                "for '{to}':\n  got      {e}\n  expected {expected}"
            );
        }
    }
}
