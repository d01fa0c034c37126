//! The TOML schema of scenario files (serde). Units are in the field names: `_m`, `_mm`, `_um`,
//! `_c` (Celsius), `_s`, `_mg_m3`, `_deg`.

use serde::{Deserialize, Serialize};

/// A whole scenario file.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Scenario name.
    pub name: String,
    /// One-line description.
    pub description: String,
    /// Ambient air temperature, Celsius.
    pub ambient_temperature_c: f64,
    /// Materials referenced by objects.
    #[serde(default)]
    pub materials: Vec<MaterialFile>,
    /// Scene objects.
    #[serde(default)]
    pub objects: Vec<ObjectFile>,
    /// The smoke fields: one `[smoke]` table, or several `[[smoke]]` tables superposed (their
    /// concentrations add; they must share one particulate's optics). None when absent.
    #[serde(default, deserialize_with = "one_or_many")]
    pub smoke: Vec<SmokeFile>,
    /// Single cameras.
    #[serde(default)]
    pub cameras: Vec<CameraFile>,
    /// Stereo pairs.
    #[serde(default)]
    pub stereo: Vec<StereoFile>,
    /// Name of the main camera (default: the first).
    pub main_camera: Option<String>,
    /// Laser extinction instruments.
    #[serde(default)]
    pub laser_extinction: Vec<LaserFile>,
    /// LIDARs.
    #[serde(default)]
    pub lidars: Vec<LidarFile>,
    /// Radars.
    #[serde(default)]
    pub radars: Vec<RangefinderFile>,
    /// Sonars.
    #[serde(default)]
    pub sonars: Vec<RangefinderFile>,
    /// The discretisation of surfaces that heat (defaults of `sim::thermal::HeatingConfig`);
    /// surfaces heat when their material has `thermal` properties.
    pub thermal: Option<HeatingFile>,
    /// Flames (semi-transparent emitting volumes, `sim::flames::FlameVolume`).
    #[serde(default)]
    pub flames: Vec<FlameFile>,
    /// The room lighting's luminaires (`sim::lighting`); none: a uniform room light.
    #[serde(default)]
    pub luminaires: Vec<LuminaireFile>,
}

/// A luminaire of the room lighting.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LuminaireFile {
    /// Name.
    pub name: String,
    /// Position (a point source), m.
    pub position_m: [f64; 3],
    /// Luminous flux, lm.
    pub flux_lm: f64,
    /// `lambertian` (default: a troffer or downlight facing `aim`) or `isotropic` (a bare lamp).
    pub distribution: Option<DistributionFile>,
    /// Direction the luminaire faces (default straight down, `[0, 0, -1]`).
    pub aim: Option<[f64; 3]>,
}

/// How a luminaire's intensity is distributed (`sim::lighting::Distribution`).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum DistributionFile {
    /// A Lambertian emitter facing `aim`.
    Lambertian,
    /// The same intensity in every direction.
    Isotropic,
}

/// A fire's flame.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FlameFile {
    /// Name.
    pub name: String,
    /// Centre of the fire's base (the top of the burning fuel), m.
    pub base_center_m: [f64; 3],
    /// Fire diameter (of the circle of the fuel's area), m.
    pub diameter_m: f64,
    /// Heat release rate, kW.
    pub heat_release_kw: f64,
    /// The luminous flame's effective absorption coefficient, 1/m (default: the constants
    /// table's `flame.<fuel>.absorption_per_m` of the flame's `fuel`).
    pub absorption_per_m: Option<f64>,
    /// The fuel, naming the constants table's absorption coefficient when `absorption_per_m`
    /// is not given.
    pub fuel: Option<FlameFuel>,
    /// Relative amplitude of the flame height's puffing (default `sim::flames` value).
    pub puffing_amplitude: Option<f64>,
    /// Relative standard deviation of the soot's turbulent fluctuation.
    pub turbulence_intensity: Option<f64>,
    /// Correlation length of that fluctuation, m (default a quarter of the diameter).
    pub turbulence_length_m: Option<f64>,
}

/// A flame's fuel, for the constants table's absorption coefficient of its flames.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum FlameFuel {
    /// A wood crib (`flame.wood_crib.absorption_per_m`).
    WoodCrib,
    /// A heptane pool (`flame.heptane.absorption_per_m`).
    Heptane,
}

impl FlameFuel {
    /// The constant of the table holding this fuel's flame absorption coefficient.
    pub fn absorption_constant(self) -> &'static str {
        match self {
            FlameFuel::WoodCrib => "flame.wood_crib.absorption_per_m",
            FlameFuel::Heptane => "flame.heptane.absorption_per_m",
        }
    }
}

/// How surfaces that heat are discretised (every field optional).
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct HeatingFile {
    /// Patch height on near-vertical surfaces and size along vertical axes, m.
    pub patch_vertical_m: Option<f64>,
    /// Patch size along horizontal axes, m.
    pub patch_horizontal_m: Option<f64>,
    /// Conduction time step, s.
    pub step_s: Option<f64>,
    /// Interval between radiation updates, s.
    pub radiation_interval_s: Option<f64>,
    /// Rays over each patch's hemisphere.
    pub rays_per_patch: Option<i64>,
    /// Interval between stored temperatures, s.
    pub record_interval_s: Option<f64>,
    /// Time the surfaces start from equilibrium with the ambient air, s.
    pub start_s: Option<f64>,
    /// Edge of the elements hot sources are cut into for their radiation, m.
    pub source_element_m: Option<f64>,
    /// The surfaces' thermal texture (on by default with `sim::thermal::TextureSpec`'s values).
    pub texture: Option<TextureFile>,
}

/// The thermal texture of the surfaces (every field optional).
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TextureFile {
    /// `false` turns the texture off.
    pub enabled: Option<bool>,
    /// Vertical gradient of the room air, K/m.
    pub stratification_k_per_m: Option<f64>,
    /// Standard deviation of local temperature offsets, K.
    pub temperature_std_k: Option<f64>,
    /// Their correlation length, m.
    pub temperature_length_m: Option<f64>,
    /// Standard deviation of emissivity about the material's.
    pub emissivity_std: Option<f64>,
    /// Its correlation length, m.
    pub emissivity_length_m: Option<f64>,
}

/// A material's thermal properties: a preset of `sim::thermal::PRESETS` and/or explicit
/// values (which override the preset's).
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ThermalFile {
    /// Preset name, e.g. `gypsum-board-16mm`.
    pub preset: Option<String>,
    /// Conductivity, W/(m K).
    pub conductivity_w_mk: Option<f64>,
    /// Density, kg/m^3.
    pub density_kg_m3: Option<f64>,
    /// Specific heat, J/(kg K).
    pub specific_heat_j_kgk: Option<f64>,
    /// Thickness, m.
    pub thickness_m: Option<f64>,
    /// Back face: `insulated`, or `ambient` (open to room air and surroundings).
    pub back: Option<BackFaceFile>,
}

/// A wall's back face (`sim::thermal::BackFace`).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum BackFaceFile {
    /// No heat crosses it.
    Insulated,
    /// Open to room air and surroundings at the ambient temperature.
    Ambient,
}

/// A radar or sonar. Its frame has x forward (the beam axis), y left, z up.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RangefinderFile {
    /// Unique name.
    pub name: String,
    /// Device: `micropilot_m`, `fmcw_24ghz`; `maxbotix_7092`, `senscomp_6500`.
    pub model: String,
    /// Emitter position, m.
    pub position_m: [f64; 3],
    /// A point on the forward axis, m.
    pub look_at_m: Option<[f64; 3]>,
    /// Yaw (from +x toward +y), pitch (up positive), roll about the forward axis, degrees.
    pub yaw_pitch_roll_deg: Option<[f64; 3]>,
}

/// A LIDAR. Its frame has x forward (the centre of its scan), y left, z up.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LidarFile {
    /// Unique name (among all rangefinders).
    pub name: String,
    /// Device: `utm30lx`, `utm30lx_ew`, `ibeo_lux`.
    pub model: String,
    /// Emitter position, m.
    pub position_m: [f64; 3],
    /// A point on the forward axis, m.
    pub look_at_m: Option<[f64; 3]>,
    /// Yaw (from +x toward +y), pitch (up positive), roll about the forward axis, degrees.
    pub yaw_pitch_roll_deg: Option<[f64; 3]>,
    /// Spin about the forward axis, revolutions per second (chapter 4: 0.5).
    pub spin_rev_per_s: Option<f64>,
    /// Sub-rays sampling each beam's footprint (a centred hexagonal number; the preset's by
    /// default, 1 for the axis alone).
    pub sub_rays: Option<usize>,
}

impl LidarFile {
    /// The placement fields it shares with the other rangefinders.
    pub fn mount(&self) -> RangefinderFile {
        RangefinderFile {
            name: self.name.clone(),
            model: self.model.clone(),
            position_m: self.position_m,
            look_at_m: self.look_at_m,
            yaw_pitch_roll_deg: self.yaw_pitch_roll_deg,
        }
    }
}

/// A material.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MaterialFile {
    /// Name referenced by objects.
    pub name: String,
    /// LWIR emissivity, 0..1.
    pub emissivity: f64,
    /// Constant surface temperature, Celsius (default: ambient).
    pub temperature_c: Option<f64>,
    /// Surface temperature history: a CSV `t_s,temperature_c` (overrides `temperature_c`).
    pub temperature_timeline: Option<String>,
    /// 905 nm reflectivity, 0..1.
    pub reflectivity_905: f64,
    /// Visible albedo, 0..1.
    pub albedo: f64,
    /// Radar reflectivity, 0..1 (default 0.3).
    pub radar_reflectivity: Option<f64>,
    /// Soot deposit on the upper part of the surface.
    pub soot: Option<SootFile>,
    /// Thermal properties: the surfaces of this material heat (their temperature is computed,
    /// so `temperature_c` and `temperature_timeline` are not allowed with it).
    pub thermal: Option<ThermalFile>,
}

/// A soot deposit.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SootFile {
    /// Height above which the surface is soot-covered, m.
    pub above_z_m: f64,
    /// 905 nm reflectivity there.
    pub reflectivity_905: f64,
    /// Visible albedo there.
    pub albedo: f64,
}

/// A scene object. Its `shape` key chooses the [`ShapeFile`] and with it the fields the table
/// may hold besides the common ones.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct ObjectFile {
    /// Unique name.
    pub name: String,
    /// Material name.
    pub material: String,
    /// The shape (`shape = "cuboid"`, `"cylinder"`, `"ball"` or `"mesh"`) with its dimensions.
    #[serde(flatten)]
    pub shape: ShapeFile,
    /// Centre of the object in the world, m.
    pub center_m: [f64; 3],
    /// Roll, pitch, yaw about the object's x, y, z, degrees.
    #[serde(default)]
    pub rotation_deg: [f64; 3],
}

/// An object's shape, tagged by its `shape` key; each kind takes exactly its own dimensions
/// (any other key of the object's table is refused, naming the key).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(tag = "shape", rename_all = "lowercase", deny_unknown_fields)]
pub enum ShapeFile {
    /// A box.
    Cuboid {
        /// Edge lengths, m.
        size_m: [f64; 3],
    },
    /// A cylinder along the object's z.
    Cylinder {
        /// Radius, m.
        radius_m: f64,
        /// Height, m.
        height_m: f64,
    },
    /// A sphere.
    Ball {
        /// Radius, m.
        radius_m: f64,
    },
    /// A triangle mesh.
    Mesh {
        /// Vertices in the object frame, m.
        vertices_m: Vec<[f64; 3]>,
        /// Triangles as vertex indices.
        triangles: Vec<[u32; 3]>,
    },
}

/// The smoke of a scenario: the particulate (`kind` and its optics) and the field that carries
/// it, whose `field` key chooses the [`SmokeFieldFile`] and with it the fields the table may
/// hold besides the optics.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
pub struct SmokeFile {
    /// Fuel: `latex`, `propane` or `wood` (sets the default optics).
    pub kind: SmokeKindFile,
    /// The field (`field = "none"`, `"uniform-layer"`, `"two-zone"` or `"grid"`) with its
    /// fields.
    #[serde(flatten)]
    pub field: SmokeFieldFile,
    /// Override of the 632.8 nm mass-specific extinction, m^2/g.
    pub sigma_s_m2_per_g: Option<f64>,
    /// Soot's refractive-index data set (`chang-charalampopoulos-1990`, the default;
    /// `chang-charalampopoulos-1990-table`; `dalzell-sarofim-1969-propane`).
    pub refractive_index: Option<String>,
    /// Override of the fuel's primary particle diameter, nm.
    pub primary_diameter_nm: Option<f64>,
    /// Override of the aggregates' fractal dimension.
    pub fractal_dimension: Option<f64>,
    /// Override of the fractal prefactor (`N = k_f (R_g / d_p)^D_f`).
    pub fractal_prefactor: Option<f64>,
    /// Override of the geometric mean number of primaries per aggregate.
    pub aggregate_geometric_mean_primaries: Option<f64>,
    /// Override of the geometric standard deviation of primaries per aggregate.
    pub aggregate_geometric_std: Option<f64>,
    /// Override of the soot material density, g/cm^3.
    pub soot_density_g_cm3: Option<f64>,
}

/// The fuel whose smoke it is (`sim::smoke::SmokeKind`).
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum SmokeKindFile {
    /// Flexible polyurethane (latex) foam.
    Latex,
    /// Propane.
    Propane,
    /// Wood.
    Wood,
}

impl SmokeKindFile {
    /// The simulator's kind.
    pub fn to_sim(self) -> sim::smoke::SmokeKind {
        match self {
            SmokeKindFile::Latex => sim::smoke::SmokeKind::Latex,
            SmokeKindFile::Propane => sim::smoke::SmokeKind::Propane,
            SmokeKindFile::Wood => sim::smoke::SmokeKind::Wood,
        }
    }

    /// The name a file gives it.
    pub fn name(self) -> &'static str {
        self.to_sim().name()
    }
}

/// A smoke field, tagged by its `field` key; each kind takes exactly its own fields.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(tag = "field", rename_all = "kebab-case", deny_unknown_fields)]
pub enum SmokeFieldFile {
    /// Clear air.
    None {},
    /// A layer of uniform concentration filling a box (`sim::smoke::UniformLayer`).
    UniformLayer(UniformLayerFile),
    /// A hot upper layer over a cleaner lower one, filling from a source end
    /// (`sim::smoke::TwoZoneLayer`).
    TwoZone(TwoZoneFile),
    /// A voxel grid read from a CSV file (`sim::smoke::VoxelGridSmoke`).
    Grid(GridFile),
}

/// The concentration fields of a layer, borrowed from its table. Both layer kinds list these
/// fields themselves (serde cannot flatten a shared struct into a kind that refuses unknown
/// fields); [`UniformLayerFile::concentration`] and [`TwoZoneFile::concentration`] give them
/// as one value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConcentrationFields<'a> {
    /// Constant mass concentration, mg/m^3.
    pub concentration_mg_m3: Option<f64>,
    /// Mass concentration history file.
    pub concentration_timeline: Option<&'a str>,
    /// Visibility history file.
    pub visibility_timeline: Option<&'a str>,
    /// Jin's constant for the visibility history.
    pub visibility_constant: Option<f64>,
}

impl SmokeFieldFile {
    /// The `field` key's value.
    pub fn name(&self) -> &'static str {
        match self {
            SmokeFieldFile::None {} => "none",
            SmokeFieldFile::UniformLayer(_) => "uniform-layer",
            SmokeFieldFile::TwoZone(_) => "two-zone",
            SmokeFieldFile::Grid(_) => "grid",
        }
    }

    /// A layer's concentration fields (none for clear air and grids).
    pub fn concentration(&self) -> Option<ConcentrationFields<'_>> {
        match self {
            SmokeFieldFile::UniformLayer(l) => Some(l.concentration()),
            SmokeFieldFile::TwoZone(l) => Some(l.concentration()),
            SmokeFieldFile::None {} | SmokeFieldFile::Grid(_) => None,
        }
    }

    /// A layer's turbulent structure, when it has one.
    pub fn turbulence(&self) -> Option<&TurbulenceFile> {
        match self {
            SmokeFieldFile::UniformLayer(l) => l.turbulence.as_ref(),
            SmokeFieldFile::TwoZone(l) => l.turbulence.as_ref(),
            SmokeFieldFile::None {} | SmokeFieldFile::Grid(_) => None,
        }
    }
}

/// A uniform layer's fields (`field = "uniform-layer"`).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct UniformLayerFile {
    /// Constant mass concentration, mg/m^3.
    pub concentration_mg_m3: Option<f64>,
    /// Mass concentration history: CSV `t_s,mass_concentration_mg_m3`.
    pub concentration_timeline: Option<String>,
    /// Visibility history at 632.8 nm: CSV `t_s,visibility_m`.
    pub visibility_timeline: Option<String>,
    /// Jin's constant used to convert a visibility timeline (default 3, appendix A).
    pub visibility_constant: Option<f64>,
    /// Minimum corner of the region the smoke can fill, m.
    pub region_min_m: [f64; 3],
    /// Maximum corner of that region, m.
    pub region_max_m: [f64; 3],
    /// Gas temperature, Celsius (default: ambient).
    pub temperature_c: Option<f64>,
    /// Gas temperature history, CSV `t_s,temperature_c`.
    pub temperature_timeline: Option<String>,
    /// The layer's turbulent structure; laminar without it.
    pub turbulence: Option<TurbulenceFile>,
}

impl UniformLayerFile {
    /// Its concentration fields.
    pub fn concentration(&self) -> ConcentrationFields<'_> {
        ConcentrationFields {
            concentration_mg_m3: self.concentration_mg_m3,
            concentration_timeline: self.concentration_timeline.as_deref(),
            visibility_timeline: self.visibility_timeline.as_deref(),
            visibility_constant: self.visibility_constant,
        }
    }
}

/// A two-zone layer's fields (`field = "two-zone"`).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TwoZoneFile {
    /// Constant mass concentration, mg/m^3.
    pub concentration_mg_m3: Option<f64>,
    /// Mass concentration history: CSV `t_s,mass_concentration_mg_m3`.
    pub concentration_timeline: Option<String>,
    /// Visibility history at 632.8 nm: CSV `t_s,visibility_m`.
    pub visibility_timeline: Option<String>,
    /// Jin's constant used to convert a visibility timeline (default 3, appendix A).
    pub visibility_constant: Option<f64>,
    /// Minimum corner of the region the smoke can fill, m.
    pub region_min_m: [f64; 3],
    /// Maximum corner of that region, m.
    pub region_max_m: [f64; 3],
    /// Height of the layer bottom, m.
    pub interface_height_m: Option<f64>,
    /// History of the layer bottom, CSV `t_s,interface_height_m`.
    pub interface_timeline: Option<String>,
    /// Lower-layer concentration as a fraction of the upper, 0..1 (default 0).
    pub lower_layer_fraction: Option<f64>,
    /// x where smoke enters, m (default: the region's high x).
    pub front_source_x_m: Option<f64>,
    /// Front speed, m/s.
    pub front_speed_m_s: f64,
    /// Time the front leaves the source, s (default 0).
    pub front_start_time_s: Option<f64>,
    /// Ceiling gas temperature at the source end, Celsius.
    pub ceiling_temperature_source_c: Option<f64>,
    /// Its history, CSV `t_s,temperature_c`.
    pub ceiling_temperature_source_timeline: Option<String>,
    /// Ceiling gas temperature at the far end, Celsius.
    pub ceiling_temperature_far_c: Option<f64>,
    /// Its history, CSV `t_s,temperature_c`.
    pub ceiling_temperature_far_timeline: Option<String>,
    /// The layer's turbulent structure; laminar without it.
    pub turbulence: Option<TurbulenceFile>,
}

impl TwoZoneFile {
    /// Its concentration fields.
    pub fn concentration(&self) -> ConcentrationFields<'_> {
        ConcentrationFields {
            concentration_mg_m3: self.concentration_mg_m3,
            concentration_timeline: self.concentration_timeline.as_deref(),
            visibility_timeline: self.visibility_timeline.as_deref(),
            visibility_constant: self.visibility_constant,
        }
    }
}

/// A voxel grid's fields (`field = "grid"`).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GridFile {
    /// Corner of voxel (0, 0, 0), m.
    pub origin_m: [f64; 3],
    /// Voxel edge lengths, m.
    pub voxel_size_m: [f64; 3],
    /// Voxels along x, y, z.
    pub dims: [i64; 3],
    /// The voxel file, CSV `ix,iy,iz,mass_concentration_mg_m3,temperature_c`.
    pub file: String,
    /// Concentration multiplier history, CSV `t_s,scale`.
    pub scale_timeline: Option<String>,
}

/// The turbulent structure of a smoke layer (`sim::smoke::Turbulence`).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TurbulenceFile {
    /// Relative standard deviation of the concentration (0: no concentration fluctuation;
    /// default: `smoke.turbulence_intensity` of the constants table).
    pub intensity: Option<f64>,
    /// Integral length scale of the fluctuations, m (default: `smoke.turbulence_length_scale_m`
    /// of the constants table).
    pub length_scale_m: Option<f64>,
    /// Width `w` of the interface's time-mean profile `(1 + erf((z - z_i) / w)) / 2`, m (0: a
    /// flat interface; default: `smoke.interface_width_fraction` of the constants table times
    /// the height of the layer's ceiling, the top of its region, above the floor z = 0).
    pub interface_width_m: Option<f64>,
    /// Mean velocity advecting the structure, m/s (default: the field's own flow; a two-zone
    /// layer flows from its source at its front speed).
    pub velocity_m_s: Option<[f64; 3]>,
    /// Eddy-turnover time over which the structure renews, s (default: the length scale over
    /// `velocity_fluctuation_ratio` times the speed).
    pub renewal_time_s: Option<f64>,
    /// Velocity fluctuation over mean speed, for the default renewal time (default 0.33).
    pub velocity_fluctuation_ratio: Option<f64>,
}

/// Intrinsics and pose of a camera. Its `model` key chooses the [`CameraModelFile`] and with
/// it the sensor fields the table may hold besides the common ones.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct CameraFile {
    /// Unique name (single cameras only; stereo cameras are named after their rig).
    pub name: Option<String>,
    /// The device model (`model = "a35"`, ...) with its sensor's fields.
    #[serde(flatten)]
    pub model: CameraModelFile,
    /// Columns.
    pub width: i64,
    /// Rows.
    pub height: i64,
    /// Lens focal length, mm (with `pixel_pitch_um`).
    pub focal_length_mm: Option<f64>,
    /// Pixel pitch, um.
    pub pixel_pitch_um: Option<f64>,
    /// Focal length in pixels (instead of lens and pitch).
    pub focal_length_px: Option<f64>,
    /// Optical centre, m.
    pub position_m: [f64; 3],
    /// A point the optical axis passes through, m.
    pub look_at_m: Option<[f64; 3]>,
    /// Yaw (from +x toward +y), pitch (up positive), roll, degrees (instead of `look_at_m`).
    pub yaw_pitch_roll_deg: Option<[f64; 3]>,
    /// Lens: radial distortion coefficient of r^2 (default: the model's).
    pub k1: Option<f64>,
    /// Lens: radial distortion coefficient of r^4.
    pub k2: Option<f64>,
    /// Lens: Gaussian blur, pixels.
    pub blur_px: Option<f64>,
}

/// A camera's device model, tagged by its `model` key (the presets of
/// `sim::camera::preset`); each kind of sensor takes exactly its own fields.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(tag = "model", rename_all = "snake_case")]
pub enum CameraModelFile {
    /// FLIR Tau 324 (chapter 2 stereo).
    Tau324(LwirCameraFile),
    /// FLIR Tau 320.
    Tau320(LwirCameraFile),
    /// FLIR A35 (chapter 3-4 stereo).
    A35(LwirCameraFile),
    /// FLIR SC655.
    Sc655(LwirCameraFile),
    /// HP webcam (auto exposure).
    Webcam(VisualCameraFile),
    /// Kinect colour camera.
    KinectRgb(VisualCameraFile),
    /// Point Grey Bumblebee2 (visual stereo).
    Bumblebee2(VisualCameraFile),
    /// ATN night vision.
    AtnNightVision(VisualCameraFile),
    /// Kinect structured-light depth.
    KinectDepth(DepthCameraFile),
}

impl CameraModelFile {
    /// The `model` key's value: the name of the simulator's preset, whose list
    /// (`sim::camera::model_names`) has the variants' order.
    pub fn name(&self) -> &'static str {
        let k = match self {
            CameraModelFile::Tau324(_) => 0,
            CameraModelFile::Tau320(_) => 1,
            CameraModelFile::A35(_) => 2,
            CameraModelFile::Sc655(_) => 3,
            CameraModelFile::Webcam(_) => 4,
            CameraModelFile::KinectRgb(_) => 5,
            CameraModelFile::Bumblebee2(_) => 6,
            CameraModelFile::AtnNightVision(_) => 7,
            CameraModelFile::KinectDepth(_) => 8,
        };
        sim::camera::model_names()[k]
    }
}

/// The fields of an LWIR (microbolometer) camera; every one optional, over the model's preset.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LwirCameraFile {
    /// NETD, mK.
    pub netd_mk: Option<f64>,
    /// Gain relative to the model's nominal.
    pub gain_ratio: Option<f64>,
    /// Offset relative to the model's nominal, counts.
    pub offset_counts: Option<f64>,
    /// Offset drift between NUCs, counts per minute.
    pub drift_counts_per_min: Option<f64>,
    /// Time between NUCs, s (0 = none).
    pub nuc_interval_s: Option<f64>,
    /// Standard deviation of the NUC offset step, counts.
    pub nuc_step_counts: Option<f64>,
    /// Fixed-pattern gain non-uniformity (relative).
    pub fpn_gain_std: Option<f64>,
    /// Fixed-pattern offset non-uniformity, counts.
    pub fpn_offset_counts: Option<f64>,
    /// Scene temperature at count 0, Celsius.
    pub scene_min_c: Option<f64>,
    /// Scene temperature at count 16383, Celsius.
    pub scene_max_c: Option<f64>,
    /// How raw values are presented (default: the model's).
    pub raw_convention: Option<RawConventionFile>,
}

/// How an LWIR camera presents raw values (`sim::camera::RawConvention`).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum RawConventionFile {
    /// 0 to 16383.
    Unsigned,
    /// -16384 to -1, as the seed read its cameras (section 3.4.2).
    Seed,
}

/// The fields of a visual (or night-vision) camera; every one optional, over the model's
/// preset.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct VisualCameraFile {
    /// Re-expose every frame (webcam AGC).
    pub auto_exposure: Option<bool>,
    /// Radiance of a white surface under the room lighting (relative).
    pub ambient_radiance: Option<f64>,
    /// Read noise, electrons.
    pub read_noise_e: Option<f64>,
}

/// A depth camera takes no sensor fields of its own.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DepthCameraFile {}

/// A stereo pair.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StereoFile {
    /// Rig name; its cameras are `<name>_left` and `<name>_right`.
    pub name: String,
    /// Baseline, m.
    pub baseline_m: f64,
    /// LWIR: the right camera's gain relative to the left's (default 1).
    pub right_gain_ratio: Option<f64>,
    /// LWIR: the right camera's offset relative to the left's, counts (default 0).
    pub right_offset_counts: Option<f64>,
    /// LWIR: the right camera's offset drift, counts per minute (default: the left's).
    pub right_drift_counts_per_min: Option<f64>,
    /// The left camera.
    pub camera: CameraFile,
}

/// A laser extinction instrument.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LaserFile {
    /// Name.
    pub name: String,
    /// Laser aperture, m.
    pub from_m: [f64; 3],
    /// Photodiode, m.
    pub to_m: [f64; 3],
    /// Standard deviation of the photodiode's I/I0 reading.
    pub noise_std: f64,
}

/// `[smoke]` (one table) or `[[smoke]]` (an array of tables), as a list.
fn one_or_many<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<SmokeFile>, D::Error> {
    struct V;
    impl<'de> serde::de::Visitor<'de> for V {
        type Value = Vec<SmokeFile>;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a [smoke] table or [[smoke]] tables")
        }
        fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<Self::Value, A::Error> {
            Ok(vec![SmokeFile::deserialize(
                serde::de::value::MapAccessDeserializer::new(map),
            )?])
        }
        fn visit_seq<A: serde::de::SeqAccess<'de>>(self, seq: A) -> Result<Self::Value, A::Error> {
            Vec::<SmokeFile>::deserialize(serde::de::value::SeqAccessDeserializer::new(seq))
        }
    }
    d.deserialize_any(V)
}
