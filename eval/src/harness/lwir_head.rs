//! The simulated robot head's LWIR stereo pair and its pre-processing (section 4.2.4.2).

use crate::EvalError;
use pipeline::alignment::{AlignMethod, AlignOptions, align};
use pipeline::calibration::{Remap, undistort_map};
use pipeline::stereo::{BiSad, StereoCloud, disparity_to_cloud, fill_in_diamond, sobel_magnitude};
use scenarios::experiments::Ch4LwirFile;
use sim::camera::{CameraKind, CameraRenderer, Microbolometer};
use sim::{StereoRig, World};

/// The simulated robot head's LWIR pair with the pre-processing of section 4.2.4.2: rendered
/// radiance, microbolometer exposure, intensity alignment, undistortion, filtering, Sobel,
/// bi-directional SAD, fill-in, and the cloud in the world frame.
pub struct LwirHead<'a> {
    pair: &'a StereoRig,
    left: CameraRenderer<'a>,
    right: CameraRenderer<'a>,
    bolometers: (Microbolometer, Microbolometer),
    undistort: (Remap, Remap),
    align: AlignMethod,
    filter: Box<dyn pipeline::StereoFilter>,
    sad: BiSad,
    fill: (usize, f64),
}

/// One pre-processed LWIR frame.
#[derive(Clone, Debug)]
pub struct LwirFrame {
    /// The cloud in the world frame (left camera origin).
    pub cloud: StereoCloud,
    /// Valid disparities after fill-in.
    pub valid: usize,
    /// The left camera's raw counts (figure 62).
    pub raw_left: pipeline::Image<f32>,
    /// The right camera's raw counts (before alignment).
    pub raw_right: pipeline::Image<f32>,
    /// The left image after undistortion and filtering (figure 77).
    pub filtered_left: pipeline::Image<f32>,
}

impl<'a> LwirHead<'a> {
    /// The head for `pair` in `world`, with the configuration's pre-processing and SAD cutoff.
    pub fn new(
        world: &'a World,
        pair: &'a StereoRig,
        lwir: &Ch4LwirFile,
        cutoff: f64,
        seed: u64,
    ) -> Result<Self, EvalError> {
        let bolometer = |m: &sim::CameraMount| match m.params.kind {
            CameraKind::Lwir(p) => Ok(Microbolometer::new(
                p,
                &m.name,
                m.camera.width,
                m.camera.height,
                sim::rng::stream_seed(seed, 0, &m.name),
            )),
            _ => Err(EvalError::Scene(format!("stereo pair {} is not LWIR", pair.name))),
        };
        let params: Vec<(String, String)> = lwir
            .filter_params
            .iter()
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect();
        Ok(Self {
            pair,
            left: CameraRenderer::new(&world.geometry, &pair.left),
            right: CameraRenderer::new(&world.geometry, &pair.right),
            bolometers: (bolometer(&pair.left)?, bolometer(&pair.right)?),
            undistort: (
                undistort_map(&pair.left.camera_model()),
                undistort_map(&pair.right.camera_model()),
            ),
            align: lwir.align.method(),
            filter: pipeline::filter::build(&lwir.filter, &params)?,
            sad: BiSad {
                box_size: lwir.box_size,
                min_disparity: lwir.min_disparity,
                max_disparity: lwir.max_disparity,
                match_quality_cutoff: cutoff as f32,
                lr_tolerance: lwir.lr_tolerance,
            },
            fill: (lwir.fill_in_radius, lwir.fill_in_threshold),
        })
    }

    /// The stereo pair.
    pub fn pair(&self) -> &StereoRig {
        self.pair
    }

    /// Renders and pre-processes the pair at time `t` (noise of frame `frame`).
    pub fn frame(&self, world: &World, t: f64, frame: u64) -> Result<LwirFrame, EvalError> {
        let at = world.at(t);
        let (l, r) = rayon::join(|| self.left.lwir_radiance(&at), || self.right.lwir_radiance(&at));
        let (Some(l), Some(r)) = (l, r) else {
            return Err(EvalError::Scene(format!(
                "stereo pair {} is not LWIR",
                self.pair.name
            )));
        };
        let raw_l = self.bolometers.0.expose(&l, t, frame, true).values();
        let raw_r = self.bolometers.1.expose(&r, t, frame, true).values();
        let aligned = align(&raw_l, &raw_r, self.align, &AlignOptions::default())?;
        let (ul, ur) = rayon::join(
            || self.undistort.0.apply(&raw_l, 0.0),
            || self.undistort.1.apply(&aligned.right, 0.0),
        );
        let (fl, fr, _) = pipeline::filter::apply_to_pair(self.filter.as_ref(), &[&ul], &[&ur])?;
        let (sl, sr) = rayon::join(|| sobel_magnitude(&fl), || sobel_magnitude(&fr));
        let d = self.sad.compute(&sl, &sr)?;
        let filled = fill_in_diamond(&d.disparity, self.fill.0, self.fill.1)?;
        // Filled-in pixels have no matching cost of their own: 0 (they give free space, and
        // occupied evidence only through their neighbours' costs).
        let cost = d.cost.map(|c| if c.is_finite() { c } else { 0.0 });
        let cloud = disparity_to_cloud(
            &filled,
            &cost,
            &self.pair.left.camera,
            self.pair.baseline_m,
            &self.pair.left.world_from_camera.to_isometry(),
        );
        let valid = cloud.points.len();
        Ok(LwirFrame {
            cloud,
            valid,
            raw_left: raw_l,
            raw_right: raw_r,
            filtered_left: fl,
        })
    }
}
