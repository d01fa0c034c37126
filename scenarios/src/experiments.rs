//! Configuration of experiments that are data rather than code: which scenario, which
//! instruments, which smokes.

use crate::build::{Ctx, build_smoke_ctx};
use crate::{EmbeddedSource, Scenario, ScenarioError, SmokeFile, build_smoke, builtin_data};
use glam::DVec3;
use serde::Deserialize;

/// The appendix A smoke characterisation experiment (`appA-smoke`).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AppASmokeFile {
    /// The built-in scenario the tests run in.
    pub scenario: String,
    /// The laser extinction instrument of that scenario to use.
    pub laser: String,
    /// Simulated duration of each test, s.
    pub duration_s: f64,
    /// Sampling interval of the photodiode and DRX, s.
    pub sample_interval_s: f64,
    /// Width of the centred moving average applied to the photodiode (figure 88), s.
    pub filter_window_s: f64,
    /// The smoke has arrived at the first of two consecutive raw readings this many noise
    /// standard deviations below the clear baseline.
    pub arrival_noise_sigmas: f64,
    /// Times after arrival of tables 11, 15 and 16, s.
    pub table_times_after_arrival_s: Vec<f64>,
    /// Gravimetric and DRX inlet, m.
    pub sampler_point_m: [f64; 3],
    /// DRX maximum, mg/m^3.
    pub drx_max_mg_m3: f64,
    /// DRX response (reported / true).
    pub drx_response: f64,
    /// Fraction of particulate the gravimetric filter keeps.
    pub gravimetric_capture_efficiency: f64,
    /// Delay after arrival of the latex DRX comparison, s.
    pub latex_drx_delay_s: f64,
    /// Mass-specific extinction assumed in the consistency analysis, m^2/g.
    pub assumed_sigma_s_m2_per_g: f64,
    /// The alternative value tried for propane, m^2/g.
    pub alternative_sigma_s_m2_per_g: f64,
    /// Jin's constant for visibility.
    pub visibility_constant: f64,
    /// The fire room at the end of the hallway (figures 85-87 (a)).
    pub room: AppARoomFile,
    /// The smokes.
    pub smokes: Vec<AppASmokeRunFile>,
}

/// The fire room of appendix A's tests, for its ceiling gas temperatures (figures 85-87 (a)).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AppARoomFile {
    /// Floor dimensions, m.
    pub floor_m: [f64; 2],
    /// Ceiling height, m.
    pub height_m: f64,
    /// The doorway to the hallway: width and height, m.
    pub opening_m: [f64; 2],
    /// Thermal preset of the lining (`sim::thermal::PRESETS`).
    pub lining: String,
    /// The fire's place on the floor, world frame, m.
    pub fire_xy_m: [f64; 2],
    /// The ceiling thermocouples' places, world frame, m.
    pub thermocouples_xy_m: Vec<[f64; 2]>,
}

/// The largest number of room thermocouples.
pub const MAX_ROOM_THERMOCOUPLES: usize = 64;

/// One smoke of appendix A.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AppASmokeRunFile {
    /// `latex`, `propane` or `wood`.
    pub name: String,
    /// Photodiode noise, standard deviation of I/I0.
    pub laser_noise_std: f64,
    /// Gravimetric flow time, minutes (table 10).
    pub gravimetric_flow_min: f64,
    /// The fire's heat release rate history (CSV `t_s,heat_release_kw`, relative to
    /// `scenarios/data/`).
    pub heat_release_timeline: String,
    /// Ignition time, s (the room's lining starts to heat).
    pub ignition_s: f64,
    /// Height of the fire's base (the top of the fuel) above the floor, m.
    pub fire_base_m: f64,
    /// Fields replacing those of the scenario's `[smoke]` table (none: the scenario's smoke).
    #[serde(default)]
    pub smoke: toml::Table,
}

/// The validated appendix A experiment: the configuration and one scenario per smoke.
#[derive(Debug)]
pub struct AppASmoke {
    /// The configuration as read.
    pub config: AppASmokeFile,
    /// Gravimetric and DRX inlet.
    pub sampler_point: DVec3,
    /// Per smoke: its configuration and the hallway with that smoke.
    pub runs: Vec<(AppASmokeRunFile, Scenario)>,
    /// The fire room.
    pub room: sim::thermal::Room,
    /// Per smoke (as `runs`): the fire's heat release rate, kW.
    pub heat_release: Vec<sim::Timeline>,
}

/// The text of the built-in experiment configuration `name` (`scenarios/data/experiments/
/// <name>.toml`) and that path, for errors.
fn builtin_config(name: &str) -> Result<(&'static str, String), ScenarioError> {
    let file = format!("scenarios/data/experiments/{name}.toml");
    let text = builtin_data(&format!("experiments/{name}.toml"))
        .ok_or_else(|| ScenarioError::new(&file, None, None, "missing built-in file"))?;
    Ok((text, file))
}

impl AppASmoke {
    /// Draws every smoke's turbulent structure from the experiment's `seed`.
    pub fn set_seed(&mut self, seed: u64) {
        for (_, s) in &mut self.runs {
            s.set_seed(seed);
        }
    }

    /// Loads the built-in configuration.
    pub fn builtin() -> Result<Self, ScenarioError> {
        let (text, file) = builtin_config("appA-smoke")?;
        Self::from_toml(text, &file)
    }

    /// Parses and validates a configuration.
    pub fn from_toml(text: &str, file: &str) -> Result<Self, ScenarioError> {
        let config: AppASmokeFile = crate::toml_text::parse(text, file)?;
        let ctx = Ctx {
            file,
            text,
            source: &EmbeddedSource,
        };
        ctx.positive("duration_s", config.duration_s)?;
        ctx.positive("sample_interval_s", config.sample_interval_s)?;
        ctx.positive("filter_window_s", config.filter_window_s)?;
        ctx.positive("arrival_noise_sigmas", config.arrival_noise_sigmas)?;
        for (k, t) in config.table_times_after_arrival_s.iter().enumerate() {
            ctx.non_negative(&format!("table_times_after_arrival_s[{k}]"), *t)?;
        }
        let sampler_point = ctx.vec3("sampler_point_m", config.sampler_point_m)?;
        ctx.positive("drx_max_mg_m3", config.drx_max_mg_m3)?;
        ctx.positive("drx_response", config.drx_response)?;
        ctx.unit(
            "gravimetric_capture_efficiency",
            config.gravimetric_capture_efficiency,
        )?;
        ctx.non_negative("latex_drx_delay_s", config.latex_drx_delay_s)?;
        ctx.positive("assumed_sigma_s_m2_per_g", config.assumed_sigma_s_m2_per_g)?;
        ctx.positive(
            "alternative_sigma_s_m2_per_g",
            config.alternative_sigma_s_m2_per_g,
        )?;
        ctx.positive("visibility_constant", config.visibility_constant)?;
        let room = appa_room(&ctx, &config.room)?;
        // Fails early on an unknown scenario; each smoke then gets its own copy.
        load_builtin(&ctx, &config.scenario, "scenario")?;
        let mut runs = Vec::new();
        let mut heat_release = Vec::new();
        for (k, run) in config.smokes.iter().enumerate() {
            ctx.non_negative(&format!("smokes[{k}].laser_noise_std"), run.laser_noise_std)?;
            ctx.positive(
                &format!("smokes[{k}].gravimetric_flow_min"),
                run.gravimetric_flow_min,
            )?;
            ctx.non_negative(&format!("smokes[{k}].ignition_s"), run.ignition_s)?;
            let base = ctx.non_negative(&format!("smokes[{k}].fire_base_m"), run.fire_base_m)?;
            if base >= room.height_m {
                return Err(ctx.err(
                    &format!("smokes[{k}].fire_base_m"),
                    format!("{base} must lie below the room's {} m ceiling", room.height_m),
                ));
            }
            heat_release.push(ctx.timeline(
                &format!("smokes[{k}].heat_release_timeline"),
                &run.heat_release_timeline,
                "heat_release_kw",
                sim::ValueBound::AtLeast(0.0),
            )?);
            let mut scenario = load_builtin(&ctx, &config.scenario, "scenario")?;
            if !scenario.laser_extinction.iter().any(|l| l.name == config.laser) {
                return Err(ctx.err(
                    "laser",
                    format!("scenario {} has no laser '{}'", config.scenario, config.laser),
                ));
            }
            let base = single_smoke(&ctx, "scenario", &scenario)?;
            let merged =
                merge_smoke(&base, &run.smoke).map_err(|m| ctx.err(&format!("smokes[{k}].smoke"), m))?;
            let smoke = build_smoke(
                &merged,
                &format!("smokes[{k}].smoke"),
                scenario.world.ambient_k,
                file,
                text,
                &EmbeddedSource,
            )?;
            scenario.set_smoke(smoke);
            runs.push((run.clone(), scenario));
        }
        Ok(Self {
            config,
            sampler_point,
            runs,
            room,
            heat_release,
        })
    }
}

/// The fire room of an appendix A configuration, checked: sizes positive, the doorway within a
/// wall, a known lining, the fire and thermocouples given.
fn appa_room(ctx: &Ctx, r: &AppARoomFile) -> Result<sim::thermal::Room, ScenarioError> {
    for (k, v) in r.floor_m.iter().enumerate() {
        ctx.positive(&format!("room.floor_m[{k}]"), *v)?;
    }
    let height_m = ctx.positive("room.height_m", r.height_m)?;
    for (k, v) in r.opening_m.iter().enumerate() {
        ctx.positive(&format!("room.opening_m[{k}]"), *v)?;
    }
    if r.opening_m[0] > r.floor_m[0].max(r.floor_m[1]) || r.opening_m[1] > height_m {
        return Err(ctx.err(
            "room.opening_m",
            format!(
                "{:?} does not fit in a wall of the {:?} m x {height_m} m room",
                r.opening_m, r.floor_m
            ),
        ));
    }
    let Some(lining) = sim::thermal::PRESETS.iter().find(|p| p.name == r.lining) else {
        return Err(ctx.err(
            "room.lining",
            format!(
                "unknown thermal preset '{}' ({})",
                r.lining,
                sim::thermal::PRESETS.map(|p| p.name).join(", ")
            ),
        ));
    };
    for (k, v) in r.fire_xy_m.iter().enumerate() {
        ctx.finite(&format!("room.fire_xy_m[{k}]"), *v)?;
    }
    if r.thermocouples_xy_m.is_empty() || r.thermocouples_xy_m.len() > MAX_ROOM_THERMOCOUPLES {
        return Err(ctx.err(
            "room.thermocouples_xy_m",
            format!(
                "{} thermocouples: give 1 to {MAX_ROOM_THERMOCOUPLES}",
                r.thermocouples_xy_m.len()
            ),
        ));
    }
    for (k, p) in r.thermocouples_xy_m.iter().enumerate() {
        for (j, v) in p.iter().enumerate() {
            ctx.finite(&format!("room.thermocouples_xy_m[{k}][{j}]"), *v)?;
        }
    }
    Ok(sim::thermal::Room {
        floor_m: r.floor_m,
        height_m,
        opening_m: r.opening_m,
        lining: lining.properties,
    })
}

/// The built-in scenario `name`, loaded; an unknown name is an error on `field` of the
/// configuration `ctx` reads.
fn load_builtin(ctx: &Ctx, name: &str, field: &str) -> Result<Scenario, ScenarioError> {
    if let Some(builtin) = crate::builtin_scenarios().iter().find(|b| b.name == name) {
        return Scenario::from_toml(builtin.toml, &format!("{}.toml", builtin.name), &EmbeddedSource);
    }
    // A scenario file: as given, or beside the configuration file.
    let beside = std::path::Path::new(ctx.file)
        .parent()
        .map(|d| d.join(name))
        .filter(|p| p.is_file());
    let path = std::path::Path::new(name);
    match (path.is_file(), beside) {
        (true, _) => crate::load_file(path),
        (false, Some(p)) => crate::load_file(&p),
        (false, None) => Err(ctx.err(
            field,
            format!(
                "'{name}' is neither a built-in scenario ({}) nor a scenario file",
                crate::builtin_names().join(", ")
            ),
        )),
    }
}

/// The scenario's one `[smoke]` table, which a configuration changes; `field` names the
/// configuration's key in errors.
fn single_smoke(ctx: &Ctx, field: &str, scenario: &Scenario) -> Result<SmokeFile, ScenarioError> {
    match scenario.raw.smoke.as_slice() {
        [one] => Ok(one.clone()),
        [] => Err(ctx.err(
            field,
            format!("scenario {} has no [smoke] table to change", scenario.name),
        )),
        many => Err(ctx.err(
            field,
            format!(
                "the configuration changes one [smoke] table; scenario {} has {} superposed",
                scenario.name,
                many.len()
            ),
        )),
    }
}

/// The error for a rig without the sensors an experiment needs: names what is needed and
/// lists what the scenario has.
fn missing_sensors(
    ctx: &Ctx,
    field: &str,
    scenario: &Scenario,
    experiments: &str,
    lidar: &str,
    stereo: &str,
) -> ScenarioError {
    ctx.err(
        field,
        format!(
            "{experiments} needs a spinning LIDAR '{lidar}' and an LWIR stereo pair '{stereo}': scenario {} has \
             {} (name them with --set {field}=NAME)",
            scenario.name,
            scenario.sensor_inventory()
        ),
    )
}

/// The scenario's smoke with the fields of `overrides` replaced; giving any concentration
/// field replaces all of the base's concentration fields.
pub(crate) fn merge_smoke(base: &SmokeFile, overrides: &toml::Table) -> Result<SmokeFile, String> {
    let mut table = toml::Table::try_from(base).map_err(|e| e.to_string())?;
    const CONCENTRATION: [&str; 4] = [
        "concentration_mg_m3",
        "concentration_timeline",
        "visibility_timeline",
        "visibility_constant",
    ];
    if overrides.keys().any(|k| CONCENTRATION.contains(&k.as_str())) {
        for k in CONCENTRATION {
            table.remove(k);
        }
    }
    // Fields that exclude each other: giving one replaces the other.
    const EXCLUSIVE: [(&str, &str); 4] = [
        ("interface_height_m", "interface_timeline"),
        ("temperature_c", "temperature_timeline"),
        (
            "ceiling_temperature_source_c",
            "ceiling_temperature_source_timeline",
        ),
        ("ceiling_temperature_far_c", "ceiling_temperature_far_timeline"),
    ];
    for (a, b) in EXCLUSIVE {
        if overrides.contains_key(a) {
            table.remove(b);
        }
        if overrides.contains_key(b) {
            table.remove(a);
        }
    }
    for (k, v) in overrides {
        table.insert(k.clone(), v.clone());
    }
    toml::Value::Table(table)
        .try_into()
        .map_err(|e: toml::de::Error| e.message().to_string())
}

/// The chapter 4 experiments (`ch4-hallway`, `ch4-saffir`, `fusion-variants`).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Ch4File {
    /// The hallway fire test.
    pub hallway: Ch4HallwayFile,
    /// The LWIR pre-processing.
    pub lwir: Ch4LwirFile,
    /// The fusion models.
    pub fusion: Ch4FusionFile,
    /// The SAFFiR demonstration.
    pub saffir: Ch4SaffirFile,
    /// The moving robot in the hallway test (`moving-robot`; none: that experiment refuses
    /// the configuration).
    #[serde(default)]
    pub robot: Option<Ch4RobotFile>,
}

/// The moving robot of `moving-robot` (the seed's section 5.2): a wheeled base carrying the
/// hallway test's head (its spinning LIDAR and LWIR pair) into the hallway during the fire.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Ch4RobotFile {
    /// Scene time the robot starts to drive, s.
    pub enter_time_s: f64,
    /// Height of the floor under the head, m (the base frame's origin).
    pub floor_z_m: f64,
    /// Waypoints (world x, y) from the head's position, m.
    pub waypoints_m: Vec<[f64; 2]>,
    /// Waypoints of a `--quick` run (a short traversal).
    pub quick_waypoints_m: Vec<[f64; 2]>,
    /// A waypoint is reached within this distance, m.
    pub waypoint_tolerance_m: f64,
    /// Longest drive, s.
    pub max_duration_s: f64,
    /// Physics step, s.
    pub dt_s: f64,
    /// Largest forward speed, m/s.
    pub max_speed_m_s: f64,
    /// Largest forward acceleration, m/s^2.
    pub max_accel_m_s2: f64,
    /// Largest yaw rate, deg/s.
    pub max_yaw_rate_deg_s: f64,
    /// Largest yaw acceleration, deg/s^2.
    pub max_yaw_accel_deg_s2: f64,
    /// Length of a mapping frame, s.
    pub frame_s: f64,
    /// Odometry: systematic distance error, fraction.
    pub odometry_scale_error: f64,
    /// Odometry: systematic heading drift, deg/m.
    pub odometry_heading_drift_deg_per_m: f64,
    /// Odometry: random distance error, m per sqrt(m).
    pub odometry_distance_noise_m_per_sqrt_m: f64,
    /// Odometry: random heading error, deg per sqrt(m).
    pub odometry_heading_noise_deg_per_sqrt_m: f64,
    /// The fusion space: one level of cubic voxels of this size over the box below, m.
    pub voxel_m: f64,
    /// Minimum corner of the fusion space, m.
    pub space_lo_m: [f64; 3],
    /// Maximum corner of the fusion space, m.
    pub space_hi_m: [f64; 3],
    /// Truth free voxels within this distance of the LIDAR at some frame, m.
    pub truth_max_range_m: f64,
    /// A legged gait's lateral sway, half of peak to peak, m (0 or absent: a wheeled base).
    #[serde(default)]
    pub gait_sway_m: f64,
    /// The gait's sway cycles per second at the speed limit, Hz (with `gait_sway_m`).
    #[serde(default)]
    pub gait_sway_hz: f64,
}

/// The hallway test of section 4.3.2.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Ch4HallwayFile {
    /// Built-in scenario.
    pub scenario: String,
    /// Its spinning LIDAR.
    pub lidar: String,
    /// Its LWIR stereo pair.
    pub stereo: String,
    /// LIDAR frames.
    pub frames: usize,
    /// Length of a frame, s.
    pub frame_s: f64,
    /// Fusion on every n-th frame.
    pub fuse_every: usize,
    /// Frames of a `--quick` run.
    pub quick_frames: usize,
    /// Frames the separation curve is fitted from (phase `clear`).
    pub clear_frames: Vec<usize>,
    /// First and last frame of phase `dense`.
    pub dense_frames: [usize; 2],
    /// Height of the upper slice, m.
    pub upper_slice_z_m: f64,
    /// Height of the lower slice, m.
    pub lower_slice_z_m: f64,
    /// Height range of the fusion space, m.
    pub vertical_m: [f64; 2],
    /// Truth free voxels within this distance of the LIDAR, m.
    pub truth_max_range_m: f64,
    /// Frames drawn as occupied views.
    pub view_frames: Vec<usize>,
    /// Frames drawn as slices.
    pub slice_frames: Vec<usize>,
    /// Frames drawn as smoke-removal slices.
    pub removal_frames: Vec<usize>,
    /// The visual stereo pair whose left images figure 61 shows (none: no figure 61).
    #[serde(default)]
    pub visual_pair: Option<String>,
    /// The occupied views of figures 63-65.
    pub view: OccupiedViewFile,
    /// Fields replacing those of the scenario's `[smoke]` table (none: the scenario's smoke).
    #[serde(default)]
    pub smoke: toml::Table,
}

/// The LWIR pre-processing of section 4.2.4.2.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Ch4LwirFile {
    /// `none`, `offset`, `linear` or `auto`.
    pub align: AlignFile,
    /// Filter name (seed spelling).
    pub filter: String,
    /// Its parameters.
    pub filter_params: std::collections::BTreeMap<String, String>,
    /// SAD window.
    pub box_size: usize,
    /// Smallest disparity.
    pub min_disparity: usize,
    /// Largest disparity.
    pub max_disparity: usize,
    /// Match quality cutoff.
    pub match_quality_cutoff: f64,
    /// Left-right tolerance, px.
    pub lr_tolerance: u32,
    /// Diamond fill-in radius.
    pub fill_in_radius: usize,
    /// Diamond fill-in threshold.
    pub fill_in_threshold: f64,
}

/// The intensity alignment of a stereo pair (`pipeline::alignment::AlignMethod`, section
/// 3.4.2.1).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum AlignFile {
    /// The right image as it is.
    None,
    /// Offset alignment (eq. 4).
    Offset,
    /// Linear means fitting (eq. 5-8).
    Linear,
    /// Linear when the scene is thermally diverse, offset when it is nearly isothermal.
    Auto,
}

impl AlignFile {
    /// The pipeline's method.
    pub fn method(self) -> pipeline::alignment::AlignMethod {
        use pipeline::alignment::AlignMethod;
        match self {
            AlignFile::None => AlignMethod::None,
            AlignFile::Offset => AlignMethod::Offset,
            AlignFile::Linear => AlignMethod::Linear,
            AlignFile::Auto => AlignMethod::Auto,
        }
    }
}

/// The fusion models of section 4.2.4.3.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Ch4FusionFile {
    /// LIDAR return standard deviation, m.
    pub lidar_sigma_m: f64,
    /// Largest evidence.
    pub cap: f64,
    /// LWIR algorithm 3: cost of half evidence.
    pub lwir_cost_half: f64,
    /// LWIR algorithm 3: free evidence per point.
    pub lwir_free_per_point: f64,
    /// Occupied mass threshold.
    pub occupied_threshold: f64,
    /// Free mass threshold.
    pub free_threshold: f64,
    /// The separation of low- and high-attenuation returns (section 4.2.4.1).
    pub separation: Ch4SeparationFile,
}

/// The separation's settings (section 4.2.4.1): the radius outlier filter and the fit of the
/// intensity-distance threshold curve to the clear clouds. The seed gives none of these
/// numbers; ch4.toml says where each comes from.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Ch4SeparationFile {
    /// Outlier filter: neighbourhood radius, m.
    pub outlier_radius_m: f64,
    /// Outlier filter: least neighbours within the radius to keep a point.
    pub outlier_min_neighbors: usize,
    /// Threshold curve: distance bins.
    pub curve_bins: usize,
    /// Threshold curve: intensity quantile per bin taken as the envelope.
    pub curve_quantile: f64,
    /// Threshold curve: factor applied to the envelope.
    pub curve_margin: f64,
    /// Threshold curve: least points in a bin to make a knot.
    pub curve_min_points: usize,
}

impl Ch4SeparationFile {
    /// The outlier filter these settings describe.
    pub fn outlier_filter(&self) -> pipeline::fusion::OutlierFilter {
        pipeline::fusion::OutlierFilter {
            radius_m: self.outlier_radius_m,
            min_neighbors: self.outlier_min_neighbors,
        }
    }

    /// The threshold curve's fit these settings describe.
    pub fn curve_fit(&self) -> pipeline::fusion::CurveFit {
        pipeline::fusion::CurveFit {
            bins: self.curve_bins,
            quantile: self.curve_quantile,
            margin: self.curve_margin,
            min_points: self.curve_min_points,
        }
    }
}

/// The SAFFiR demonstration of section 4.3.3.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Ch4SaffirFile {
    /// Built-in scenario.
    pub scenario: String,
    /// Its spinning LIDAR.
    pub lidar: String,
    /// Its LWIR stereo pair.
    pub stereo: String,
    /// Start of the cloud and time of the pair, s.
    pub time_s: f64,
    /// The SAD cutoff used there.
    pub match_quality_cutoff: f64,
    /// Height of the upper slice, m.
    pub upper_slice_z_m: f64,
    /// Height of the lower slice, m.
    pub lower_slice_z_m: f64,
    /// Height range of the fusion space, m.
    pub vertical_m: [f64; 2],
    /// Truth free voxels within this distance of the LIDAR, m.
    pub truth_max_range_m: f64,
    /// The occupied views of figure 78.
    pub view: OccupiedViewFile,
}

/// An occupied view of fused maps (figures 63-65 and 78): a pinhole eye looking along +x.
/// Presentation settings: no score or summary value depends on them.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OccupiedViewFile {
    /// The eye's offset from the LIDAR along x and y, m.
    pub eye_offset_m: [f64; 2],
    /// The eye's height above the floor, m.
    pub eye_height_m: f64,
    /// Image width and height, px (each 1 to [`OccupiedViewFile::MAX_PX`]).
    pub size_px: [u32; 2],
    /// Horizontal field of view, deg (above 0, below 180).
    pub hfov_deg: f64,
}

impl OccupiedViewFile {
    /// The largest side of a view, px.
    pub const MAX_PX: u32 = 4096;

    /// The eye's placement, the image size and the field of view (`key`: the table's path).
    fn check(&self, ctx: &Ctx, key: &str) -> Result<(), ScenarioError> {
        for v in self.eye_offset_m {
            ctx.finite(&format!("{key}.eye_offset_m"), v)?;
        }
        ctx.finite(&format!("{key}.eye_height_m"), self.eye_height_m)?;
        if self.size_px.iter().any(|&n| n == 0 || n > Self::MAX_PX) {
            return Err(ctx.err(
                &format!("{key}.size_px"),
                format!("must be [width, height] with each in 1..={}", Self::MAX_PX),
            ));
        }
        if !(self.hfov_deg > 0.0 && self.hfov_deg < 180.0) {
            return Err(ctx.err(
                &format!("{key}.hfov_deg"),
                format!("{} must be above 0 and below 180", self.hfov_deg),
            ));
        }
        Ok(())
    }
}

/// The validated chapter 4 configuration with its two scenarios.
#[derive(Debug)]
pub struct Ch4 {
    /// The configuration as read.
    pub config: Ch4File,
    /// The hallway with the test's smoke.
    pub hallway: Scenario,
    /// The SAFFiR compartment.
    pub saffir: Scenario,
}

impl Ch4 {
    /// Draws every scenario's turbulent structure from the experiment's `seed`.
    pub fn set_seed(&mut self, seed: u64) {
        self.hallway.set_seed(seed);
        self.saffir.set_seed(seed);
    }

    /// Loads the built-in configuration.
    pub fn builtin() -> Result<Self, ScenarioError> {
        let (text, file) = builtin_config("ch4")?;
        Self::from_toml(text, &file)
    }

    /// Parses and validates a configuration.
    pub fn from_toml(text: &str, file: &str) -> Result<Self, ScenarioError> {
        let config: Ch4File = crate::toml_text::parse(text, file)?;
        Self::validated(config, text, file)
    }

    /// Validates a configuration changed in code (a parsed one with fields replaced) as
    /// [`Ch4::from_toml`] validates a file; errors name `file` and the field, without a line.
    ///
    /// ```
    /// use scenarios::experiments::Ch4;
    /// let mut config = Ch4::builtin().unwrap().config;
    /// config.hallway.fuse_every = 3;
    /// assert_eq!(Ch4::from_config(config.clone(), "test").unwrap().config.hallway.fuse_every, 3);
    /// config.hallway.fuse_every = 0;
    /// let e = Ch4::from_config(config, "test").unwrap_err().to_string();
    /// assert!(e.contains("hallway.fuse_every"), "{e}");
    /// ```
    pub fn from_config(config: Ch4File, file: &str) -> Result<Self, ScenarioError> {
        Self::validated(config, "", file)
    }

    fn validated(config: Ch4File, text: &str, file: &str) -> Result<Self, ScenarioError> {
        let ctx = Ctx {
            file,
            text,
            source: &EmbeddedSource,
        };
        config.hallway.check(&ctx)?;
        config.saffir.check(&ctx)?;
        config.lwir.check(&ctx)?;
        config.fusion.check(&ctx)?;
        if let Some(r) = &config.robot {
            r.check(&ctx)?;
        }
        let (hallway, saffir) = config.scenes(&ctx)?;
        Ok(Self {
            config,
            hallway,
            saffir,
        })
    }
}

impl Ch4HallwayFile {
    /// The hallway test's frames, slices and ranges.
    fn check(&self, ctx: &Ctx) -> Result<(), ScenarioError> {
        let h = self;
        if h.frames == 0 {
            return Err(ctx.err("hallway.frames", "must be at least 1"));
        }
        if h.fuse_every == 0 {
            return Err(ctx.err("hallway.fuse_every", "must be at least 1"));
        }
        if h.quick_frames == 0 || h.quick_frames > h.frames {
            return Err(ctx.err("hallway.quick_frames", format!("must be in 1..={}", h.frames)));
        }
        ctx.positive("hallway.frame_s", h.frame_s)?;
        if h.clear_frames.is_empty() || h.clear_frames.iter().any(|&f| f == 0 || f > h.quick_frames) {
            return Err(ctx.err(
                "hallway.clear_frames",
                format!("needs frames in 1..={} (within a --quick run)", h.quick_frames),
            ));
        }
        if h.dense_frames[0] == 0 || h.dense_frames[0] > h.dense_frames[1] {
            return Err(ctx.err(
                "hallway.dense_frames",
                "must be [first, last] with 1 <= first <= last",
            ));
        }
        ctx.finite("hallway.upper_slice_z_m", h.upper_slice_z_m)?;
        ctx.finite("hallway.lower_slice_z_m", h.lower_slice_z_m)?;
        low_high(ctx, "hallway.vertical_m", h.vertical_m)?;
        ctx.positive("hallway.truth_max_range_m", h.truth_max_range_m)?;
        h.view.check(ctx, "hallway.view")?;
        Ok(())
    }
}

impl Ch4SaffirFile {
    /// The SAFFiR demonstration's slices, ranges and time.
    fn check(&self, ctx: &Ctx) -> Result<(), ScenarioError> {
        ctx.finite("saffir.upper_slice_z_m", self.upper_slice_z_m)?;
        ctx.finite("saffir.lower_slice_z_m", self.lower_slice_z_m)?;
        low_high(ctx, "saffir.vertical_m", self.vertical_m)?;
        ctx.positive("saffir.truth_max_range_m", self.truth_max_range_m)?;
        ctx.non_negative("saffir.time_s", self.time_s)?;
        ctx.non_negative("saffir.match_quality_cutoff", self.match_quality_cutoff)?;
        self.view.check(ctx, "saffir.view")?;
        Ok(())
    }
}

/// A `[low, high]` pair, both finite, low below high.
fn low_high(ctx: &Ctx, name: &str, v: [f64; 2]) -> Result<(), ScenarioError> {
    if !(v[0].is_finite() && v[1].is_finite() && v[1] > v[0]) {
        return Err(ctx.err(name, "must be [low, high] with low < high"));
    }
    Ok(())
}

impl Ch4LwirFile {
    /// The stereo settings, and the filter with its parameters as the pipeline builds it.
    fn check(&self, ctx: &Ctx) -> Result<(), ScenarioError> {
        let l = self;
        if l.box_size == 0 || l.box_size.is_multiple_of(2) {
            return Err(ctx.err("lwir.box_size", format!("{} must be odd", l.box_size)));
        }
        if l.min_disparity > l.max_disparity {
            return Err(ctx.err("lwir.min_disparity", "must not exceed max_disparity"));
        }
        ctx.non_negative("lwir.match_quality_cutoff", l.match_quality_cutoff)?;
        ctx.unit("lwir.fill_in_threshold", l.fill_in_threshold)?;
        check_filter(ctx, "lwir.filter", &l.filter, &l.filter_params)
    }
}

/// A filter name and parameters the pipeline can build (`pipeline::filter::build`), checked
/// before any image is simulated.
fn check_filter(
    ctx: &Ctx,
    field: &str,
    name: &str,
    params: &std::collections::BTreeMap<String, String>,
) -> Result<(), ScenarioError> {
    let params: Vec<(String, String)> = params.iter().map(|(k, v)| (k.clone(), v.clone())).collect();
    pipeline::filter::build(name, &params)
        .map(|_| ())
        .map_err(|e| ctx.err(field, e.to_string()))
}

impl Ch4FusionFile {
    /// The fusion models' masses and thresholds, and the separation's settings under the rules
    /// of pipeline's `ThresholdCurve::fit`.
    fn check(&self, ctx: &Ctx) -> Result<(), ScenarioError> {
        let f = self;
        ctx.positive("fusion.lidar_sigma_m", f.lidar_sigma_m)?;
        ctx.unit("fusion.cap", f.cap)?;
        ctx.positive("fusion.lwir_cost_half", f.lwir_cost_half)?;
        ctx.unit("fusion.lwir_free_per_point", f.lwir_free_per_point)?;
        ctx.unit("fusion.occupied_threshold", f.occupied_threshold)?;
        ctx.unit("fusion.free_threshold", f.free_threshold)?;
        let sep = &f.separation;
        ctx.positive("fusion.separation.outlier_radius_m", sep.outlier_radius_m)?;
        if sep.curve_bins == 0 || sep.curve_bins > 10_000 {
            return Err(ctx.err("fusion.separation.curve_bins", "must be in 1..=10000"));
        }
        if !(0.0..1.0).contains(&sep.curve_quantile) {
            return Err(ctx.err(
                "fusion.separation.curve_quantile",
                format!("{} must be at least 0 and below 1", sep.curve_quantile),
            ));
        }
        ctx.positive("fusion.separation.curve_margin", sep.curve_margin)?;
        if sep.curve_min_points == 0 {
            return Err(ctx.err("fusion.separation.curve_min_points", "must be at least 1"));
        }
        Ok(())
    }
}

impl Ch4RobotFile {
    /// The robot's controller, odometry, drive and map settings, with the work they imply
    /// bounded (physics steps, waypoints, voxels).
    fn check(&self, ctx: &Ctx) -> Result<(), ScenarioError> {
        let r = self;
        for (name, v) in [
            ("robot.waypoint_tolerance_m", r.waypoint_tolerance_m),
            ("robot.max_duration_s", r.max_duration_s),
            ("robot.dt_s", r.dt_s),
            ("robot.max_speed_m_s", r.max_speed_m_s),
            ("robot.max_accel_m_s2", r.max_accel_m_s2),
            ("robot.max_yaw_rate_deg_s", r.max_yaw_rate_deg_s),
            ("robot.max_yaw_accel_deg_s2", r.max_yaw_accel_deg_s2),
            ("robot.frame_s", r.frame_s),
            ("robot.voxel_m", r.voxel_m),
            ("robot.truth_max_range_m", r.truth_max_range_m),
        ] {
            ctx.positive(name, v)?;
        }
        ctx.non_negative("robot.enter_time_s", r.enter_time_s)?;
        ctx.non_negative("robot.gait_sway_m", r.gait_sway_m)?;
        if r.gait_sway_m > 0.0 {
            ctx.positive("robot.gait_sway_hz", r.gait_sway_hz)?;
        }
        ctx.finite("robot.floor_z_m", r.floor_z_m)?;
        for (name, v) in [
            ("robot.odometry_scale_error", r.odometry_scale_error),
            (
                "robot.odometry_heading_drift_deg_per_m",
                r.odometry_heading_drift_deg_per_m,
            ),
        ] {
            ctx.finite(name, v)?;
        }
        ctx.non_negative(
            "robot.odometry_distance_noise_m_per_sqrt_m",
            r.odometry_distance_noise_m_per_sqrt_m,
        )?;
        ctx.non_negative(
            "robot.odometry_heading_noise_deg_per_sqrt_m",
            r.odometry_heading_noise_deg_per_sqrt_m,
        )?;
        if !(r.odometry_scale_error > -1.0) {
            return Err(ctx.err("robot.odometry_scale_error", "must be > -1"));
        }
        if r.dt_s > 0.1 {
            return Err(ctx.err(
                "robot.dt_s",
                "must be at most 0.1 s (the contact solver needs small steps)",
            ));
        }
        if r.max_duration_s / r.dt_s > 1e6 {
            return Err(ctx.err("robot.max_duration_s", "more than a million physics steps"));
        }
        for (name, w) in [
            ("robot.waypoints_m", &r.waypoints_m),
            ("robot.quick_waypoints_m", &r.quick_waypoints_m),
        ] {
            if w.is_empty() || w.len() > 1000 || w.iter().flatten().any(|v| !v.is_finite()) {
                return Err(ctx.err(name, "needs 1 to 1000 finite [x, y] points"));
            }
        }
        if (0..3).any(|a| {
            !(r.space_lo_m[a].is_finite() && r.space_hi_m[a].is_finite() && r.space_hi_m[a] > r.space_lo_m[a])
        }) {
            return Err(ctx.err(
                "robot.space_hi_m",
                "must exceed space_lo_m on every axis, both finite",
            ));
        }
        let voxels: f64 = (0..3)
            .map(|a| ((r.space_hi_m[a] - r.space_lo_m[a]) / r.voxel_m).ceil())
            .product();
        if voxels > 16e6 {
            return Err(ctx.err(
                "robot.voxel_m",
                format!("{voxels:.0} voxels: more than 16 million"),
            ));
        }
        Ok(())
    }
}

impl Ch4File {
    /// The hallway scene with the configuration's smoke merged into it, and the SAFFiR scene:
    /// each simulable over the times the experiments use and carrying the sensors they name.
    fn scenes(&self, ctx: &Ctx) -> Result<(Scenario, Scenario), ScenarioError> {
        let config = self;
        let h = &config.hallway;
        let mut hallway = load_builtin(ctx, &h.scenario, "hallway.scenario")?;
        if !h.smoke.is_empty() {
            let base = single_smoke(ctx, "hallway.smoke", &hallway)?;
            let merged = merge_smoke(&base, &h.smoke).map_err(|m| ctx.err("hallway.smoke", m))?;
            let smoke = build_smoke_ctx(&merged, "hallway.smoke", hallway.world.ambient_k, ctx)?;
            hallway.set_smoke(smoke);
            hallway.raw.smoke = vec![merged];
        }
        let saffir = load_builtin(ctx, &config.saffir.scenario, "saffir.scenario")?;
        if let Some(r) = &config.robot {
            hallway
                .check_time(r.enter_time_s + r.max_duration_s, "robot.max_duration_s")
                .map_err(|e| ctx.err("robot.max_duration_s", e.message))?;
        }
        // The scenes must be simulable over the test's times (heating memory is bounded).
        for (scenario, t, field) in [
            (&hallway, h.frame_s * h.frames as f64, "hallway.frames"),
            (&saffir, config.saffir.time_s + h.frame_s, "saffir.time_s"),
        ] {
            scenario
                .check_time(t, field)
                .map_err(|e| ctx.err(field, e.message))?;
        }
        for (scenario, s, field, experiments) in [
            (
                &hallway,
                (&h.lidar, &h.stereo),
                "hallway",
                "ch4-hallway (and fusion-variants)",
            ),
            (
                &saffir,
                (&config.saffir.lidar, &config.saffir.stereo),
                "saffir",
                "ch4-saffir",
            ),
        ] {
            let lidar_ok = scenario.spinning_lidar(s.0).is_some();
            let stereo_ok = scenario.lwir_pair(s.1).is_some();
            if !lidar_ok || !stereo_ok {
                let key = if lidar_ok { "stereo" } else { "lidar" };
                return Err(missing_sensors(
                    ctx,
                    &format!("{field}.{key}"),
                    scenario,
                    experiments,
                    s.0,
                    s.1,
                ));
            }
        }
        Ok((hallway, saffir))
    }
}

/// The chapter 2 configuration file (`experiments/ch2.toml`).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Ch2File {
    /// The small-scale apparatus tests.
    pub small_scale: Ch2SmallFile,
    /// The large-scale hallway test.
    pub large_scale: Ch2LargeFile,
}

/// The small-scale apparatus tests of sections 2.2.1 and 2.3.1.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Ch2SmallFile {
    /// Built-in scenario.
    pub scenario: String,
    /// Laser extinction instrument giving the visibility.
    pub laser: String,
    /// Sampling interval, s.
    pub sample_s: f64,
    /// Sampling interval with `--quick`, s.
    pub quick_sample_s: f64,
    /// Readings before this time form the clear baseline, s.
    pub baseline_until_s: f64,
    /// Edge metric threshold, fraction of full scale.
    pub edge_threshold_fraction: f64,
    /// Relative change counted as attenuation.
    pub attenuation_change: f64,
    /// Relative range change counted as failure.
    pub range_failure_change: f64,
    /// Image metric fraction of clear below which a camera has failed.
    pub image_failure_fraction: f64,
    /// Cone around straight up for the LIDAR signal, degrees.
    pub lidar_up_cone_deg: f64,
    /// The dense latex foam test.
    pub dense: Ch2TestFile,
    /// The light propane test.
    pub light: Ch2TestFile,
}

/// One small-scale test: its duration, smoke and fire temperatures.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Ch2TestFile {
    /// Duration, s.
    pub duration_s: f64,
    /// Fields replacing the scenario's `[smoke]` fields.
    pub smoke: toml::Table,
    /// Material name to a temperature timeline (path) or a constant temperature (Celsius).
    pub fire_temperatures: toml::Table,
}

/// A target of the large-scale stereo systems.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StereoTargetFile {
    /// Name in results.
    pub name: String,
    /// The scenario object.
    pub object: String,
    /// Its actual distance from the left camera, m.
    pub distance_m: f64,
}

/// A target of the large-scale LIDAR: the beam toward a point.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LidarTargetFile {
    /// Name in results.
    pub name: String,
    /// The point, world frame, m.
    pub point_m: [f64; 3],
}

/// The large-scale hallway test of sections 2.2.3-2.2.4 and 2.3.2.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Ch2LargeFile {
    /// Built-in scenario.
    pub scenario: String,
    /// Laser extinction instrument giving the visibility.
    pub laser: String,
    /// Thermal stereo pair.
    pub ir_stereo: String,
    /// Visual stereo pair.
    pub visual_stereo: String,
    /// Horizontal LIDAR.
    pub lidar: String,
    /// Radars (one per target).
    pub radars: Vec<String>,
    /// Duration, s.
    pub duration_s: f64,
    /// Sampling interval, s.
    pub sample_s: f64,
    /// Sampling interval with `--quick`, s.
    pub quick_sample_s: f64,
    /// Time of the clear stereo pairs, s.
    pub clear_time_s: f64,
    /// Time of the dense-smoke stereo pairs, s.
    pub dense_time_s: f64,
    /// Filter of the thermal pair.
    pub ir_filter: String,
    /// SAD box.
    pub sad_box: usize,
    /// SAD match-quality cutoff.
    pub sad_cutoff: f64,
    /// Largest disparity searched.
    pub max_disparity: usize,
    /// Fewest matched pixels over a target for a distance.
    pub min_valid_pixels: usize,
    /// Stereo targets.
    pub stereo_targets: Vec<StereoTargetFile>,
    /// LIDAR targets.
    pub lidar_targets: Vec<LidarTargetFile>,
}

/// The validated chapter 2 configuration with its scenarios.
#[derive(Debug)]
pub struct Ch2 {
    /// The configuration as read.
    pub config: Ch2File,
    /// The small-scale dense test.
    pub dense: Scenario,
    /// The small-scale light test.
    pub light: Scenario,
    /// The light test without the flame's light (the burner's flame at ambient temperature):
    /// separates flame-light effects.
    pub light_without_flame: Scenario,
    /// The light test with the gas at ambient temperature: separates gas-temperature effects.
    pub light_ambient_gas: Scenario,
    /// The large-scale hallway.
    pub hallway: Scenario,
}

impl Ch2 {
    /// Draws every scenario's turbulent structure from the experiment's `seed`.
    pub fn set_seed(&mut self, seed: u64) {
        for s in [
            &mut self.dense,
            &mut self.light,
            &mut self.light_without_flame,
            &mut self.light_ambient_gas,
            &mut self.hallway,
        ] {
            s.set_seed(seed);
        }
    }

    /// Loads the built-in configuration.
    pub fn builtin() -> Result<Self, ScenarioError> {
        let (text, file) = builtin_config("ch2")?;
        Self::from_toml(text, &file)
    }

    /// Parses and validates a configuration.
    pub fn from_toml(text: &str, file: &str) -> Result<Self, ScenarioError> {
        let config: Ch2File = crate::toml_text::parse(text, file)?;
        let ctx = Ctx {
            file,
            text,
            source: &EmbeddedSource,
        };
        config.small_scale.check(&ctx)?;
        config.large_scale.check(&ctx)?;
        let s = &config.small_scale;
        let l = &config.large_scale;
        let test = |t: &Ch2TestFile, field: &str, gas_ambient: bool, no_flame: bool| {
            small_scale_test(&ctx, s, t, field, gas_ambient, no_flame)
        };
        let dense = test(&s.dense, "small_scale.dense", false, false)?;
        let light = test(&s.light, "small_scale.light", false, false)?;
        let light_without_flame = test(&s.light, "small_scale.light", false, true)?;
        let light_ambient_gas = test(&s.light, "small_scale.light", true, false)?;
        let hallway = load_builtin(&ctx, &l.scenario, "large_scale.scenario")?;
        l.check_scene(&ctx, &hallway)?;
        Ok(Self {
            config,
            dense,
            light,
            light_without_flame,
            light_ambient_gas,
            hallway,
        })
    }
}

impl Ch2SmallFile {
    /// The apparatus's sampling, durations and criteria.
    fn check(&self, ctx: &Ctx) -> Result<(), ScenarioError> {
        let s = self;
        for (name, v) in [
            ("small_scale.sample_s", s.sample_s),
            ("small_scale.quick_sample_s", s.quick_sample_s),
            ("small_scale.dense.duration_s", s.dense.duration_s),
            ("small_scale.light.duration_s", s.light.duration_s),
            ("small_scale.lidar_up_cone_deg", s.lidar_up_cone_deg),
        ] {
            ctx.positive(name, v)?;
        }
        ctx.non_negative("small_scale.baseline_until_s", s.baseline_until_s)?;
        for (name, v) in [
            ("small_scale.edge_threshold_fraction", s.edge_threshold_fraction),
            ("small_scale.attenuation_change", s.attenuation_change),
            ("small_scale.range_failure_change", s.range_failure_change),
            ("small_scale.image_failure_fraction", s.image_failure_fraction),
        ] {
            ctx.unit(name, v)?;
        }
        Ok(())
    }
}

impl Ch2LargeFile {
    /// The hallway test's sampling, stereo settings, filter and targets.
    fn check(&self, ctx: &Ctx) -> Result<(), ScenarioError> {
        let l = self;
        for (name, v) in [
            ("large_scale.duration_s", l.duration_s),
            ("large_scale.sample_s", l.sample_s),
            ("large_scale.quick_sample_s", l.quick_sample_s),
        ] {
            ctx.positive(name, v)?;
        }
        ctx.non_negative("large_scale.clear_time_s", l.clear_time_s)?;
        ctx.non_negative("large_scale.dense_time_s", l.dense_time_s)?;
        ctx.non_negative("large_scale.sad_cutoff", l.sad_cutoff)?;
        if l.sad_box == 0 || l.sad_box.is_multiple_of(2) {
            return Err(ctx.err("large_scale.sad_box", format!("{} must be odd", l.sad_box)));
        }
        if l.max_disparity == 0 {
            return Err(ctx.err("large_scale.max_disparity", "must be at least 1"));
        }
        check_filter(ctx, "large_scale.ir_filter", &l.ir_filter, &Default::default())?;
        for (k, t) in l.stereo_targets.iter().enumerate() {
            ctx.positive(
                &format!("large_scale.stereo_targets[{k}].distance_m"),
                t.distance_m,
            )?;
        }
        for (k, t) in l.lidar_targets.iter().enumerate() {
            ctx.vec3(&format!("large_scale.lidar_targets[{k}].point_m"), t.point_m)?;
        }
        Ok(())
    }

    /// The hallway scene has the pairs, LIDAR, laser, radars and target objects the test names.
    fn check_scene(&self, ctx: &Ctx, hallway: &Scenario) -> Result<(), ScenarioError> {
        let l = self;
        for (field, name, ok) in [
            (
                "large_scale.ir_stereo",
                &l.ir_stereo,
                hallway.rig.stereo.iter().any(|p| p.name == l.ir_stereo),
            ),
            (
                "large_scale.visual_stereo",
                &l.visual_stereo,
                hallway.rig.stereo.iter().any(|p| p.name == l.visual_stereo),
            ),
            (
                "large_scale.lidar",
                &l.lidar,
                hallway.rig.lidars.iter().any(|x| x.name == l.lidar),
            ),
            (
                "large_scale.laser",
                &l.laser,
                hallway.laser_extinction.iter().any(|x| x.name == l.laser),
            ),
        ] {
            if !ok {
                return Err(ctx.err(field, format!("scenario {} has no '{name}'", l.scenario)));
            }
        }
        for (k, r) in l.radars.iter().enumerate() {
            if !hallway.rig.radars.iter().any(|x| &x.name == r) {
                return Err(ctx.err(
                    &format!("large_scale.radars[{k}]"),
                    format!("scenario {} has no radar '{r}'", l.scenario),
                ));
            }
        }
        for (k, t) in l.stereo_targets.iter().enumerate() {
            if !hallway.raw.objects.iter().any(|o| o.name == t.object) {
                return Err(ctx.err(
                    &format!("large_scale.stereo_targets[{k}].object"),
                    format!("scenario {} has no object '{}'", l.scenario, t.object),
                ));
            }
        }
        Ok(())
    }
}

/// One small-scale test: the apparatus with the test's smoke and fire temperatures (the gas
/// at the ambient temperature, or the fires at it, for the light test's two controls).
fn small_scale_test(
    ctx: &Ctx,
    s: &Ch2SmallFile,
    t: &Ch2TestFile,
    field: &str,
    gas_ambient: bool,
    no_flame: bool,
) -> Result<Scenario, ScenarioError> {
    let mut scenario = load_builtin(ctx, &s.scenario, "small_scale.scenario")?;
    let base = single_smoke(ctx, "small_scale.scenario", &scenario)?;
    let mut overrides = t.smoke.clone();
    if gas_ambient {
        overrides.insert(
            "temperature_c".into(),
            toml::Value::Float(scenario.raw.ambient_temperature_c),
        );
        overrides.remove("temperature_timeline");
    }
    let merged = merge_smoke(&base, &overrides).map_err(|m| ctx.err(&format!("{field}.smoke"), m))?;
    let smoke = build_smoke_ctx(&merged, &format!("{field}.smoke"), scenario.world.ambient_k, ctx)?;
    scenario.set_smoke(smoke);
    scenario.raw.smoke = vec![merged];
    for (name, value) in &t.fire_temperatures {
        let f = format!("{field}.fire_temperatures.{name}");
        let Some(m) = scenario.world.materials.iter_mut().find(|m| &m.name == name) else {
            return Err(ctx.err(&f, format!("scenario {} has no material '{name}'", s.scenario)));
        };
        m.temperature = match value {
            _ if no_flame => sim::Temperature::Constant(scenario.world.ambient_k),
            toml::Value::String(path) => sim::Temperature::Timeline(
                ctx.timeline(
                    &f,
                    path,
                    "temperature_c",
                    sim::ValueBound::Above(-sim::ZERO_CELSIUS_K),
                )?
                .map(|c| c + sim::ZERO_CELSIUS_K),
            ),
            toml::Value::Float(c) => sim::Temperature::Constant(ctx.celsius(&f, *c)?),
            toml::Value::Integer(c) => sim::Temperature::Constant(ctx.celsius(&f, *c as f64)?),
            other => {
                return Err(ctx.err(
                    &f,
                    format!("{other} is neither a timeline path nor a temperature in C"),
                ));
            }
        };
    }
    if !scenario.laser_extinction.iter().any(|x| x.name == s.laser) {
        return Err(ctx.err(
            "small_scale.laser",
            format!("scenario has no laser '{}'", s.laser),
        ));
    }
    Ok(scenario)
}

/// The chapter 3 configuration file (`experiments/ch3.toml`).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Ch3File {
    /// The intensity alignment scenes.
    pub alignment: Vec<AlignmentSceneFile>,
    /// A scene of the user's aligned instead of `alignment` (`run ch3-alignment --scenario
    /// FILE`); absent or with an empty `scenario`: the `alignment` scenes.
    #[serde(default)]
    pub own_scene: OwnSceneFile,
    /// A scene of the user's for the filter-selection sweeps instead of their built-in scenes
    /// (`run ch3-filters-object|ch3-filters-boundary --scenario FILE`); absent or with an
    /// empty `scenario`: the built-in scenes.
    #[serde(default)]
    pub sweep_scene: SweepSceneFile,
    /// A scene of the user's for the feature-distortion test instead of the heated bulb (`run
    /// ch3-feature --scenario FILE`); absent or with an empty `scenario`: the bulb.
    #[serde(default)]
    pub feature_scene: FeatureSceneFile,
}

/// `[feature_scene]`: a user's scene for the feature-distortion test (section 3.5.2).
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FeatureSceneFile {
    /// A built-in scenario name or a scenario file (set by `--scenario`); empty: none.
    #[serde(default)]
    pub scenario: String,
    /// Its LWIR stereo pair (its left camera's frames are filtered); empty: the first.
    #[serde(default)]
    pub stereo: String,
}

/// A user's scene with the LWIR pair an experiment uses, validated.
#[derive(Debug)]
pub struct SceneWithPair {
    /// The scenario.
    pub scenario: Scenario,
    /// Its LWIR stereo pair's name.
    pub stereo: String,
}

/// `[sweep_scene]`: a user's scene for the filter-selection sweeps (section 3.5.1).
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SweepSceneFile {
    /// A built-in scenario name or a scenario file (set by `--scenario`); empty: none.
    #[serde(default)]
    pub scenario: String,
    /// Its LWIR stereo pair; empty: the scenario's first LWIR pair.
    #[serde(default)]
    pub stereo: String,
    /// Object location: the scene's objects whose disparity is scored (table 7).
    #[serde(default)]
    pub targets: Vec<String>,
}

/// A user's scene for the filter-selection sweeps, validated.
#[derive(Debug)]
pub struct SweepScene {
    /// The scenario and its LWIR pair.
    pub scene: SceneWithPair,
    /// The objects scored by object location (empty: the scene cannot be used for it).
    pub targets: Vec<String>,
}

/// `[own_scene]`: a user's scene for the alignment test, its features derived from the scene
/// (the objects and flames both cameras see).
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OwnSceneFile {
    /// A built-in scenario name or a scenario file (set by `--scenario`); empty: none.
    #[serde(default)]
    pub scenario: String,
    /// Its LWIR stereo pair; empty: the scenario's first LWIR pair.
    #[serde(default)]
    pub stereo: String,
    /// Window side of every derived feature, pixels (default 10, table 4's size).
    #[serde(default = "default_feature_size")]
    pub feature_size: usize,
}

fn default_feature_size() -> usize {
    10
}

/// One scene of the intensity alignment test.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AlignmentSceneFile {
    /// Scene name in results (`isothermal`, `diverse`, `fire`).
    pub scene: String,
    /// Built-in scenario.
    pub scenario: String,
    /// Its stereo pair.
    pub stereo: String,
    /// The features compared.
    pub features: Vec<FeatureFile>,
}

/// A feature: a world point seen as a square window.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FeatureFile {
    /// Name in results.
    pub name: String,
    /// The point, world frame, m (or give `on_flame`).
    pub point_m: Option<[f64; 3]>,
    /// The feature lies on this flame's axis, at the lowest height whose window in the left
    /// image has at most one saturated pixel ("a location of the fire that had few maxed-out
    /// intensities", section 3.4.2); instead of `point_m`.
    pub on_flame: Option<String>,
    /// Window side, pixels.
    pub size: usize,
}

/// The validated chapter 3 configuration with its scenarios.
#[derive(Debug)]
pub struct Ch3 {
    /// The configuration as read; with an own scene, its `alignment` is that one scene, with
    /// no features listed.
    pub config: Ch3File,
    /// The scenario of each alignment scene, in order.
    pub alignment: Vec<Scenario>,
    /// With an own scene (`[own_scene]`): the window side of the features the experiment
    /// derives from it, pixels.
    pub derived_feature_size: Option<usize>,
    /// The sweeps' scene of the user's (`[sweep_scene]`), if one is given.
    pub sweep_scene: Option<SweepScene>,
    /// The feature test's scene of the user's (`[feature_scene]`), if one is given.
    pub feature_scene: Option<SceneWithPair>,
}

impl Ch3 {
    /// Draws every scenario's turbulent structure from the experiment's `seed`.
    pub fn set_seed(&mut self, seed: u64) {
        for s in &mut self.alignment {
            s.set_seed(seed);
        }
    }

    /// Loads the built-in configuration.
    pub fn builtin() -> Result<Self, ScenarioError> {
        let (text, file) = builtin_config("ch3")?;
        Self::from_toml(text, &file)
    }

    /// Parses and validates a configuration.
    pub fn from_toml(text: &str, file: &str) -> Result<Self, ScenarioError> {
        let config: Ch3File = crate::toml_text::parse(text, file)?;
        let ctx = Ctx {
            file,
            text,
            source: &EmbeddedSource,
        };
        let sweep_scene = Self::sweep_scene(&ctx, &config.sweep_scene)?;
        let feature_scene = Self::feature_scene(&ctx, &config.feature_scene)?;
        if !config.own_scene.scenario.is_empty() {
            return Self::own_scene(&ctx, config, sweep_scene, feature_scene);
        }
        let mut alignment = Vec::new();
        for (k, a) in config.alignment.iter().enumerate() {
            let f = |x: &str| format!("alignment[{k}].{x}");
            let scenario = load_builtin(&ctx, &a.scenario, &f("scenario"))?;
            if !scenario.rig.stereo.iter().any(|p| p.name == a.stereo) {
                return Err(ctx.err(
                    &f("stereo"),
                    format!("scenario {} has no stereo pair '{}'", a.scenario, a.stereo),
                ));
            }
            for (j, feature) in a.features.iter().enumerate() {
                match (&feature.point_m, &feature.on_flame) {
                    (Some(p), None) => {
                        ctx.vec3(&f(&format!("features[{j}].point_m")), *p)?;
                    }
                    (None, Some(name)) => {
                        if !scenario.world.flames.iter().any(|fl| &fl.spec().name == name) {
                            return Err(ctx.err(
                                &f(&format!("features[{j}].on_flame")),
                                format!("scenario {} has no flame '{name}'", a.scenario),
                            ));
                        }
                    }
                    _ => {
                        return Err(ctx.err(
                            &f(&format!("features[{j}]")),
                            "give exactly one of point_m and on_flame",
                        ));
                    }
                }
                if feature.size == 0 {
                    return Err(ctx.err(&f(&format!("features[{j}].size")), "must be at least 1"));
                }
            }
            alignment.push(scenario);
        }
        Ok(Self {
            config,
            alignment,
            derived_feature_size: None,
            sweep_scene,
            feature_scene,
        })
    }

    /// The configuration of `[own_scene]`: its scenario and LWIR pair as the one alignment
    /// scene, named after the scenario.
    fn own_scene(
        ctx: &Ctx,
        mut config: Ch3File,
        sweep_scene: Option<SweepScene>,
        feature_scene: Option<SceneWithPair>,
    ) -> Result<Self, ScenarioError> {
        let own = config.own_scene.clone();
        let SceneWithPair { scenario, stereo } =
            scene_with_pair(ctx, &own.scenario, &own.stereo, "own_scene", "ch3-alignment")?;
        if own.feature_size == 0 {
            return Err(ctx.err("own_scene.feature_size", "must be at least 1"));
        }
        config.alignment = vec![AlignmentSceneFile {
            scene: scenario.name.clone(),
            scenario: own.scenario.clone(),
            stereo,
            features: Vec::new(),
        }];
        Ok(Self {
            config,
            alignment: vec![scenario],
            derived_feature_size: Some(own.feature_size),
            sweep_scene,
            feature_scene,
        })
    }

    /// `[feature_scene]` validated: its scenario and LWIR pair; none when its `scenario` is
    /// empty.
    fn feature_scene(ctx: &Ctx, file: &FeatureSceneFile) -> Result<Option<SceneWithPair>, ScenarioError> {
        if file.scenario.is_empty() {
            return Ok(None);
        }
        scene_with_pair(ctx, &file.scenario, &file.stereo, "feature_scene", "ch3-feature").map(Some)
    }

    /// `[sweep_scene]` validated: its scenario, LWIR pair and targets (which must be objects of
    /// the scene); none when its `scenario` is empty.
    fn sweep_scene(ctx: &Ctx, file: &SweepSceneFile) -> Result<Option<SweepScene>, ScenarioError> {
        if file.scenario.is_empty() {
            return Ok(None);
        }
        let scene = scene_with_pair(
            ctx,
            &file.scenario,
            &file.stereo,
            "sweep_scene",
            "the ch3 filter sweeps",
        )?;
        let scenario = &scene.scenario;
        for (j, t) in file.targets.iter().enumerate() {
            if scenario.world.geometry.find(t).is_none() {
                return Err(ctx.err(
                    &format!("sweep_scene.targets[{j}]"),
                    format!(
                        "scenario {} has no object '{t}' (its objects: {})",
                        scenario.name,
                        scenario.object_names()
                    ),
                ));
            }
        }
        Ok(Some(SweepScene {
            scene,
            targets: file.targets.clone(),
        }))
    }
}

/// A user's scene for `experiment` from `<table>.scenario` (a built-in name or a scenario
/// file) with its LWIR stereo pair `stereo` (empty: the scenario's first LWIR pair), or an
/// error at `<table>.stereo` listing the scenario's sensors.
fn scene_with_pair(
    ctx: &Ctx,
    scenario: &str,
    stereo: &str,
    table: &str,
    experiment: &str,
) -> Result<SceneWithPair, ScenarioError> {
    let scenario = load_builtin(ctx, scenario, &format!("{table}.scenario"))?;
    let pair = if stereo.is_empty() {
        scenario.lwir_pairs().next()
    } else {
        scenario.lwir_pair(stereo)
    };
    match pair.map(|p| p.name.clone()) {
        Some(stereo) => Ok(SceneWithPair { scenario, stereo }),
        None => {
            let wanted = if stereo.is_empty() {
                "an LWIR stereo pair".to_string()
            } else {
                format!("the LWIR stereo pair '{stereo}'")
            };
            Err(ctx.err(
                &format!("{table}.stereo"),
                format!(
                    "{experiment} needs {wanted}: scenario {} has {} (name one with --set {table}.stereo=NAME)",
                    scenario.name,
                    scenario.sensor_inventory()
                ),
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn builtin_text() -> &'static str {
        builtin_data("experiments/ch4.toml").expect("built-in ch4.toml")
    }

    fn with(old: &str, new: &str) -> Result<Ch4, ScenarioError> {
        let text = builtin_text();
        assert!(text.contains(old), "{old} not in ch4.toml");
        Ch4::from_toml(&text.replacen(old, new, 1), "t.toml")
    }

    /// Property: the built-in chapter 4 configuration loads, with the test's smoke merged into
    /// the hallway (its front start replaced, the soffit height replaced by the timeline).
    #[test]
    fn builtin_loads_with_merged_smoke() {
        let ch4 = Ch4::builtin().unwrap();
        assert_eq!(ch4.config.hallway.frames, 121);
        let smoke = &ch4.hallway.raw.smoke[0];
        let crate::file::SmokeFieldFile::TwoZone(layer) = &smoke.field else {
            panic!("the hallway's smoke is a two-zone layer: {:?}", smoke.field);
        };
        assert_eq!(layer.front_start_time_s, Some(55.0));
        assert!(layer.interface_height_m.is_none() && layer.interface_timeline.is_some());
    }

    /// Property: appendix A's fire room is read as written (its lining the named preset, one
    /// heat release history per smoke), and bad room or fire values are refused naming the
    /// field.
    #[test]
    fn appa_room_is_read_and_checked() {
        let (text, _) = builtin_config("appA-smoke").unwrap();
        let exp = AppASmoke::from_toml(text, "a.toml").unwrap();
        assert_eq!(exp.room.opening_m, [0.9, 2.0]);
        assert_eq!(exp.room.lining.thickness_m, 0.016);
        assert_eq!(exp.heat_release.len(), exp.runs.len());
        // The propane burner's 35 kW (section A.3.2) between ignition and shut-off.
        assert_eq!(exp.heat_release[1].value_at(600.0), 35.0);
        for (old, new, field) in [
            ("height_m = 2.44", "height_m = 0.0", "room.height_m"),
            (
                "opening_m = [0.9, 2.0]",
                "opening_m = [0.9, 3.0]",
                "room.opening_m",
            ),
            (
                "lining = \"gypsum-board-16mm\"",
                "lining = \"cardboard\"",
                "room.lining",
            ),
            (
                "thermocouples_xy_m = [[7.85, 0.0], [8.75, 0.0], [9.65, 0.0]]",
                "thermocouples_xy_m = []",
                "room.thermocouples_xy_m",
            ),
            ("fire_base_m = 0.3", "fire_base_m = 2.5", "smokes[1].fire_base_m"),
            ("ignition_s = 30.0", "ignition_s = -1.0", "smokes[0].ignition_s"),
            (
                "timelines/appA_wood_heat_release.csv",
                "timelines/none.csv",
                "smokes[2].heat_release_timeline",
            ),
        ] {
            assert!(text.contains(old), "{old}");
            let e = AppASmoke::from_toml(&text.replacen(old, new, 1), "a.toml").unwrap_err();
            assert!(e.to_string().contains(field), "{new}: {e}");
        }
    }

    /// Property: the separation settings come from `[fusion.separation]` as written there (and
    /// equal the pipeline's defaults), and values the fit or the filter cannot use are refused
    /// naming the field and the line.
    #[test]
    fn separation_settings_are_read_and_checked() {
        let sep = Ch4::builtin().unwrap().config.fusion.separation;
        assert_eq!(sep.outlier_filter().radius_m, 0.1);
        assert_eq!(sep.curve_fit().bins, 24);
        // The pipeline's defaults (what `smokebench fuse` and library users get) are these
        // settings, so the two cannot drift apart.
        assert_eq!(sep.outlier_filter(), pipeline::fusion::OutlierFilter::default());
        assert_eq!(sep.curve_fit(), pipeline::fusion::CurveFit::default());
        for (old, new, field) in [
            (
                "curve_quantile = 0.005",
                "curve_quantile = 1.5",
                "fusion.separation.curve_quantile",
            ),
            (
                "curve_bins = 24",
                "curve_bins = 0",
                "fusion.separation.curve_bins",
            ),
            (
                "outlier_radius_m = 0.1",
                "outlier_radius_m = -0.1",
                "fusion.separation.outlier_radius_m",
            ),
            (
                "curve_min_points = 20",
                "curve_min_points = 0",
                "fusion.separation.curve_min_points",
            ),
        ] {
            let e = with(old, new).unwrap_err();
            assert_eq!(e.field.as_deref(), Some(field), "{e}");
            assert!(e.line.is_some(), "{e}");
        }
    }

    /// Property: the chapter 2 configuration loads its four small-scale variants (the light
    /// test without flame light has the burner at ambient), and bad values name the field.
    #[test]
    fn ch2_loads_and_rejects_bad_values() {
        let ch2 = Ch2::builtin().unwrap();
        let flame = |s: &Scenario, t: f64| {
            s.world
                .materials
                .iter()
                .find(|m| m.name == "propane_flame")
                .unwrap()
                .temperature
                .at(t)
        };
        assert!(flame(&ch2.light, 40.0) > 1000.0);
        assert!(flame(&ch2.light_without_flame, 40.0) < 300.0);
        assert!(flame(&ch2.dense, 40.0) < 300.0);
        let text = builtin_data("experiments/ch2.toml").unwrap();
        for (old, new, field) in [
            (
                "sample_s = 5.0\nquick",
                "sample_s = 0.0\nquick",
                "small_scale.sample_s",
            ),
            ("sad_box = 9", "sad_box = 4", "large_scale.sad_box"),
            (
                "latex_fire = 20.0",
                "no_such_material = 20.0",
                "fire_temperatures.no_such_material",
            ),
            (
                "object = \"target2\"",
                "object = \"nope\"",
                "stereo_targets[1].object",
            ),
            ("lidar = \"hokuyo\"", "lidar = \"nope\"", "large_scale.lidar"),
            (
                "attenuation_change = 0.10",
                "attenuation_change = 1.5",
                "small_scale.attenuation_change",
            ),
        ] {
            assert!(text.contains(old), "{old}");
            let e = Ch2::from_toml(&text.replacen(old, new, 1), "t2.toml").unwrap_err();
            assert!(
                e.to_string().contains("t2.toml") && e.to_string().contains(field),
                "{new}: {e}"
            );
        }
    }

    /// Property: bad values give an error naming the file and the field.
    #[test]
    fn bad_values_name_the_field() {
        for (old, new, field) in [
            ("frames = 121", "frames = 0", "hallway.frames"),
            ("quick_frames = 30", "quick_frames = 500", "hallway.quick_frames"),
            (
                "clear_frames = [5, 10]",
                "clear_frames = [5, 40]",
                "hallway.clear_frames",
            ),
            (
                "dense_frames = [15, 30]",
                "dense_frames = [30, 15]",
                "hallway.dense_frames",
            ),
            (
                "vertical_m = [0.0, 2.44]",
                "vertical_m = [2.44, 0.0]",
                "hallway.vertical_m",
            ),
            ("box_size = 5", "box_size = 4", "lwir.box_size"),
            (
                "align = \"offset\"",
                "align = \"median\"",
                "t.toml:61: field lwir.align: unknown variant `median`",
            ),
            (
                "filter = \"StereoWienFC\"",
                "filter = \"StereoWiener\"",
                "t.toml:62: field lwir.filter:",
            ),
            (
                "noise_level = \"32\"",
                "noise_level = \"loud\"",
                "t.toml:62: field lwir.filter: ",
            ),
            ("cap = 0.99", "cap = 1.5", "fusion.cap"),
            (
                "size_px = [260, 200]",
                "size_px = [260, 0]",
                "hallway.view.size_px",
            ),
            ("hfov_deg = 75.0", "hfov_deg = 180.0", "hallway.view.hfov_deg"),
            (
                "eye_height_m = 1.3",
                "eye_height_m = nan",
                "hallway.view.eye_height_m",
            ),
            (
                "size_px = [300, 230]",
                "size_px = [300, 5000]",
                "saffir.view.size_px",
            ),
            ("lidar = \"lidar_spin\"", "lidar = \"nope\"", "hallway.lidar"),
            (
                "scenario = \"hallway-large-scale\"",
                "scenario = \"nope\"",
                "hallway.scenario",
            ),
        ] {
            let e = with(old, new).unwrap_err();
            assert_eq!(e.file, "t.toml", "{e}");
            assert!(e.to_string().contains(field), "{new}: {e}");
        }
        let e = with("frame_s = 5.0", "frame_s = 5.0\nframes_per_second = 2").unwrap_err();
        assert!(e.to_string().contains("frames_per_second"), "{e}");
        let e = with("front_speed_m_s = 0.25", "front_speed_m_s = -1.0").unwrap_err();
        assert!(e.to_string().contains("front_speed_m_s"), "{e}");
    }
}
