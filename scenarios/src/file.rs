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
    pub lidars: Vec<RangefinderFile>,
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
    pub distribution: Option<String>,
    /// Direction the luminaire faces (default straight down, `[0, 0, -1]`).
    pub aim: Option<[f64; 3]>,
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
    pub back: Option<String>,
}

/// A LIDAR, radar or sonar. Its frame has x forward (the beam axis, or the centre of a LIDAR's
/// scan), y left, z up.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RangefinderFile {
    /// Unique name.
    pub name: String,
    /// Device: `utm30lx`, `utm30lx_ew`, `ibeo_lux`; `micropilot_m`, `fmcw_24ghz`;
    /// `maxbotix_7092`, `senscomp_6500`.
    pub model: String,
    /// Emitter position, m.
    pub position_m: [f64; 3],
    /// A point on the forward axis, m.
    pub look_at_m: Option<[f64; 3]>,
    /// Yaw (from +x toward +y), pitch (up positive), roll about the forward axis, degrees.
    pub yaw_pitch_roll_deg: Option<[f64; 3]>,
    /// LIDAR only: spin about the forward axis, revolutions per second (chapter 4: 0.5).
    pub spin_rev_per_s: Option<f64>,
    /// LIDAR only: sub-rays sampling each beam's footprint (a centred hexagonal number; the
    /// preset's by default, 1 for the axis alone).
    pub sub_rays: Option<usize>,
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

/// A scene object.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ObjectFile {
    /// Unique name.
    pub name: String,
    /// Material name.
    pub material: String,
    /// `cuboid`, `cylinder`, `ball` or `mesh`.
    pub shape: String,
    /// Cuboid edge lengths, m.
    pub size_m: Option<[f64; 3]>,
    /// Cylinder or ball radius, m.
    pub radius_m: Option<f64>,
    /// Cylinder height (along the object's z), m.
    pub height_m: Option<f64>,
    /// Mesh vertices in the object frame, m.
    pub vertices_m: Option<Vec<[f64; 3]>>,
    /// Mesh triangles as vertex indices.
    pub triangles: Option<Vec<[u32; 3]>>,
    /// Centre of the object in the world, m.
    pub center_m: [f64; 3],
    /// Roll, pitch, yaw about the object's x, y, z, degrees.
    #[serde(default)]
    pub rotation_deg: [f64; 3],
}

/// The smoke of a scenario.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SmokeFile {
    /// Fuel: `latex`, `propane` or `wood` (sets the default optics).
    pub kind: String,
    /// Field type: `none`, `uniform-layer`, `two-zone` or `grid`.
    pub field: String,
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
    /// The layer's turbulent structure (uniform-layer and two-zone fields); laminar without it.
    pub turbulence: Option<TurbulenceFile>,
    /// Jin's constant used to convert a visibility timeline (default 3, appendix A).
    pub visibility_constant: Option<f64>,
    /// Constant mass concentration, mg/m^3.
    pub concentration_mg_m3: Option<f64>,
    /// Mass concentration history: CSV `t_s,mass_concentration_mg_m3`.
    pub concentration_timeline: Option<String>,
    /// Visibility history at 632.8 nm: CSV `t_s,visibility_m`.
    pub visibility_timeline: Option<String>,
    /// Minimum corner of the region the smoke can fill, m.
    pub region_min_m: Option<[f64; 3]>,
    /// Maximum corner of that region, m.
    pub region_max_m: Option<[f64; 3]>,
    /// Uniform layer: gas temperature, Celsius.
    pub temperature_c: Option<f64>,
    /// Uniform layer: gas temperature history, CSV `t_s,temperature_c`.
    pub temperature_timeline: Option<String>,
    /// Two-zone: height of the layer bottom, m.
    pub interface_height_m: Option<f64>,
    /// Two-zone: history of the layer bottom, CSV `t_s,interface_height_m`.
    pub interface_timeline: Option<String>,
    /// Two-zone: lower-layer concentration as a fraction of the upper, 0..1.
    pub lower_layer_fraction: Option<f64>,
    /// Two-zone: x where smoke enters, m.
    pub front_source_x_m: Option<f64>,
    /// Two-zone: front speed, m/s.
    pub front_speed_m_s: Option<f64>,
    /// Two-zone: time the front leaves the source, s.
    pub front_start_time_s: Option<f64>,
    /// Two-zone: ceiling gas temperature at the source end, Celsius.
    pub ceiling_temperature_source_c: Option<f64>,
    /// Two-zone: its history, CSV `t_s,temperature_c`.
    pub ceiling_temperature_source_timeline: Option<String>,
    /// Two-zone: ceiling gas temperature at the far end, Celsius.
    pub ceiling_temperature_far_c: Option<f64>,
    /// Two-zone: its history, CSV `t_s,temperature_c`.
    pub ceiling_temperature_far_timeline: Option<String>,
    /// Grid: corner of voxel (0, 0, 0), m.
    pub origin_m: Option<[f64; 3]>,
    /// Grid: voxel edge lengths, m.
    pub voxel_size_m: Option<[f64; 3]>,
    /// Grid: voxels along x, y, z.
    pub dims: Option<[i64; 3]>,
    /// Grid: the voxel file, CSV `ix,iy,iz,mass_concentration_mg_m3,temperature_c`.
    pub file: Option<String>,
    /// Grid: concentration multiplier history, CSV `t_s,scale`.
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

/// Intrinsics and pose of a camera.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CameraFile {
    /// Unique name (single cameras only; stereo cameras are named after their rig).
    pub name: Option<String>,
    /// Device model, e.g. `tau324`, `a35`, `sc655`, `webcam`.
    pub model: String,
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
    /// LWIR: NETD, mK.
    pub netd_mk: Option<f64>,
    /// LWIR: gain relative to the model's nominal.
    pub gain_ratio: Option<f64>,
    /// LWIR: offset relative to the model's nominal, counts.
    pub offset_counts: Option<f64>,
    /// LWIR: offset drift between NUCs, counts per minute.
    pub drift_counts_per_min: Option<f64>,
    /// LWIR: time between NUCs, s (0 = none).
    pub nuc_interval_s: Option<f64>,
    /// LWIR: standard deviation of the NUC offset step, counts.
    pub nuc_step_counts: Option<f64>,
    /// LWIR: fixed-pattern gain non-uniformity (relative).
    pub fpn_gain_std: Option<f64>,
    /// LWIR: fixed-pattern offset non-uniformity, counts.
    pub fpn_offset_counts: Option<f64>,
    /// LWIR: scene temperature at count 0, Celsius.
    pub scene_min_c: Option<f64>,
    /// LWIR: scene temperature at count 16383, Celsius.
    pub scene_max_c: Option<f64>,
    /// LWIR: `unsigned` (0..16383) or `seed` (-16384..-1).
    pub raw_convention: Option<String>,
    /// Visual: re-expose every frame (webcam AGC).
    pub auto_exposure: Option<bool>,
    /// Visual: radiance of a white surface under the room lighting (relative).
    pub ambient_radiance: Option<f64>,
    /// Visual: read noise, electrons.
    pub read_noise_e: Option<f64>,
}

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
