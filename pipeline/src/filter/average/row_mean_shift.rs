//! RowMeanShift: the row-based mean shift filter of the seed's chapter 2.

use super::super::{FilterInfo, ParamInfo, Params, StereoFilter, current};
use super::mean_shift::mean_shift_image;
use super::positive;
use crate::{Image, PipelineError};

/// RowMeanShift: the row-based mean shift filter the seed's chapter 2 applies to the thermal
/// images of the large-scale experiments (section 2.2.4; the seed's reference \[3\] filters
/// LWIR stereo images with it). The seed gives no formula or parameters for it; here it is the
/// one-dimensional form of StereoMeanShift: [`mean_shift_image`] over a 1 x `window` window
/// along each row (clipped at the row's ends), range kernel `exp(-0.5 ((y - L) / h)^2)`, no
/// spatial weight, `passes` passes. Rows never mix.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RowMeanShift {
    /// Window length along the row (odd).
    pub window: usize,
    /// Colour closeness strength `h` (> 0).
    pub color_closeness_strength: f64,
    /// Passes.
    pub passes: usize,
}

impl Default for RowMeanShift {
    /// A 9-pixel window, h = 8, 10 passes (the seed gives no setting; the pass count is that
    /// of its other mean shift filters).
    fn default() -> Self {
        Self {
            window: 9,
            color_closeness_strength: 8.0,
            passes: 10,
        }
    }
}

impl RowMeanShift {
    /// Name, parameters and defaults (not in table 6: the seed gives none).
    pub const INFO: FilterInfo = FilterInfo {
        name: "RowMeanShift",
        description: "row-based mean shift (chapter 2): 1-D mean shift along each row",
        params: &[
            ParamInfo {
                key: "window",
                table6: "not in table 6 (odd)",
                default: "9",
            },
            ParamInfo {
                key: "color_closeness_strength",
                table6: "not in table 6",
                default: "8",
            },
            ParamInfo {
                key: "passes",
                table6: "not in table 6",
                default: "10",
            },
        ],
        temporal: false,
    };

    /// Reads `window` (odd), `color_closeness_strength` and `passes`; unset ones take the
    /// defaults.
    pub fn read(p: &mut Params) -> Result<Self, PipelineError> {
        let d = Self::default();
        Ok(Self {
            window: p.odd("window", d.window, 1)?,
            color_closeness_strength: positive(
                p,
                Self::INFO.name,
                "color_closeness_strength",
                d.color_closeness_strength,
            )?,
            passes: p.usize_min("passes", d.passes, 0)?,
        })
    }
}

impl StereoFilter for RowMeanShift {
    fn name(&self) -> &'static str {
        Self::INFO.name
    }
    fn apply(&self, frames: &[&Image<f32>]) -> Result<Image<f32>, PipelineError> {
        let img = current(frames)?;
        // The window runs along a row only: it must fit the width, not the height.
        if self.window > img.width() {
            return Err(PipelineError::invalid(
                &format!("{}.window", self.name()),
                self.window,
                &format!("is longer than the image's {} columns", img.width()),
            ));
        }
        Ok(mean_shift_image(
            img,
            1,
            self.window,
            self.color_closeness_strength,
            false,
            1.0,
            self.passes,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: rows never mix: an image whose rows are constant but differ by less than h
    /// is unchanged (a 2-D mean shift would blend the rows).
    #[test]
    fn rows_never_mix() {
        let mut img = Image::filled(12, 5, 0.0_f32);
        for u in 0..5 {
            for v in 0..12 {
                img.set(u, v, 100.0 + u as f32);
            }
        }
        let f = RowMeanShift::default();
        assert_eq!(f.apply(&[&img]).unwrap(), img);
        let blended = mean_shift_image(&img, 3, 3, 8.0, false, 1.0, 10);
        assert_ne!(blended, img);
    }

    /// Property: with a huge h and one pass, a pixel becomes the mean of its clipped row
    /// window (hand-computed); a constant image stays constant.
    #[test]
    fn huge_h_one_pass_is_the_row_mean() {
        let img = Image::from_vec(5, 2, vec![1.0, 2.0, 3.0, 10.0, 20.0, 5.0, 5.0, 5.0, 5.0, 5.0]).unwrap();
        let f = RowMeanShift {
            window: 3,
            color_closeness_strength: 1e9,
            passes: 1,
        };
        let out = f.apply(&[&img]).unwrap();
        assert!((out.get(0, 0) - 1.5).abs() < 1e-5);
        assert!((out.get(0, 2) - 5.0).abs() < 1e-5);
        assert!((out.get(0, 4) - 15.0).abs() < 1e-5);
        assert!(out.row(1).iter().all(|&x| (x - 5.0).abs() < 1e-6));
        let flat = Image::filled(10, 3, 17.0_f32);
        assert_eq!(RowMeanShift::default().apply(&[&flat]).unwrap(), flat);
    }

    /// Property: the window must fit the width (not the height): a 9-pixel window works on
    /// a 9x2 image and is refused on an 8x20 one, naming the parameter.
    #[test]
    fn window_fits_the_width() {
        let f = RowMeanShift::default();
        assert!(f.apply(&[&Image::filled(9, 2, 1.0_f32)]).is_ok());
        let e = f
            .apply(&[&Image::filled(8, 20, 1.0_f32)])
            .unwrap_err()
            .to_string();
        assert!(e.contains("RowMeanShift.window"), "{e}");
    }
}
