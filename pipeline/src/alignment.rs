//! Intensity alignment of a non-radiometric LWIR pair (section 3.4): the offset method
//! (eq. 4), the linear means-fitting method (eq. 5-8), and the automatic choice between them by
//! the scene's thermal diversity (section 5.2).

use crate::{Image, PipelineError};

/// Which alignment to apply to the right image.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AlignMethod {
    /// Leave the right image as it is.
    None,
    /// `R' = R - mean(R) + mean(L)` (eq. 4).
    Offset,
    /// Upper/lower-half means fitting (eq. 5-8).
    Linear,
    /// [`AlignMethod::Linear`] when the scene is thermally diverse, [`AlignMethod::Offset`]
    /// when it is approximately isothermal.
    Auto,
}

impl AlignMethod {
    /// Parses `none`, `offset`, `linear`, `auto`.
    pub fn parse(s: &str) -> Result<Self, PipelineError> {
        Ok(match s {
            "none" => Self::None,
            "offset" => Self::Offset,
            "linear" => Self::Linear,
            "auto" => Self::Auto,
            other => {
                return Err(PipelineError::invalid(
                    "align",
                    other,
                    "must be none, offset, linear or auto",
                ));
            }
        })
    }
}

/// Settings of the alignment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AlignOptions {
    /// The saturation value of the raw images (16383 for 14-bit unsigned counts, -1 in the
    /// seed's convention).
    pub saturation: f32,
    /// The full scale of the raw values (16384 for 14 bits).
    pub full_scale: f32,
    /// Pixels within this fraction of the full scale below saturation are ignored in the
    /// statistics (6%, section 3.4.1).
    pub saturation_margin: f32,
    /// [`AlignMethod::Auto`] uses the linear method when the left image's upper and lower
    /// half-means differ by more than this (image units); 300 counts is about 10 K for the
    /// A35 and Tau class.
    pub diversity_threshold: f32,
}

impl Default for AlignOptions {
    fn default() -> Self {
        Self {
            saturation: 16383.0,
            full_scale: 16384.0,
            saturation_margin: 0.06,
            diversity_threshold: 300.0,
        }
    }
}

/// Means of an image over its unsaturated pixels: (all, upper half, lower half), the halves
/// split at the mean (eq. 5-6).
fn half_means(image: &Image<f32>, limit: f32) -> Result<(f64, f64, f64), PipelineError> {
    let valid: Vec<f64> = image
        .as_slice()
        .iter()
        .filter(|&&x| x < limit)
        .map(|&x| f64::from(x))
        .collect();
    if valid.is_empty() {
        return Err(PipelineError::invalid(
            "image",
            "saturated",
            "every pixel is within the saturation margin",
        ));
    }
    let mean = valid.iter().sum::<f64>() / valid.len() as f64;
    let (mut up, mut nu, mut low, mut nl) = (0.0, 0usize, 0.0, 0usize);
    for &x in &valid {
        if x >= mean {
            up += x;
            nu += 1;
        } else {
            low += x;
            nl += 1;
        }
    }
    let up = if nu > 0 { up / nu as f64 } else { mean };
    let low = if nl > 0 { low / nl as f64 } else { mean };
    Ok((mean, up, low))
}

/// The result of an alignment.
#[derive(Clone, Debug, PartialEq)]
pub struct Aligned {
    /// The aligned right image.
    pub right: Image<f32>,
    /// The method actually applied (never `Auto`).
    pub method: AlignMethod,
    /// `R' = gain R + offset`.
    pub gain: f64,
    /// See `gain`.
    pub offset: f64,
}

/// Aligns `right` to `left` (section 3.4). Statistics ignore, in each image, the pixels within
/// `saturation_margin` of saturation; the correction applies to every pixel.
///
/// ```
/// use pipeline::{Image, alignment::{align, AlignMethod, AlignOptions}};
/// let left = Image::from_vec(4, 1, vec![100.0, 200.0, 300.0, 400.0]).unwrap();
/// let right = left.map(|x| 1.1 * x + 170.0);
/// let a = align(&left, &right, AlignMethod::Linear, &AlignOptions::default()).unwrap();
/// assert!((a.right.get(0, 2) - 300.0).abs() < 1e-3);
/// ```
pub fn align(
    left: &Image<f32>,
    right: &Image<f32>,
    method: AlignMethod,
    options: &AlignOptions,
) -> Result<Aligned, PipelineError> {
    if left.width() != right.width() || left.height() != right.height() {
        return Err(PipelineError::SizeMismatch(
            "left and right images differ in size".into(),
        ));
    }
    let limit = options.saturation - options.saturation_margin * options.full_scale;
    let (lm, lu, ll) = half_means(left, limit)?;
    let (rm, ru, rl) = half_means(right, limit)?;
    let method = match method {
        AlignMethod::Auto => {
            if (lu - ll) as f32 > options.diversity_threshold {
                AlignMethod::Linear
            } else {
                AlignMethod::Offset
            }
        }
        m => m,
    };
    let (gain, offset) = match method {
        AlignMethod::None | AlignMethod::Auto => (1.0, 0.0),
        AlignMethod::Offset => (1.0, lm - rm),
        AlignMethod::Linear => {
            if (ru - rl).abs() < 1e-9 {
                (1.0, lm - rm)
            } else {
                // Eq. 8: R' = (R - R_low) (L_up - L_low) / (R_up - R_low) + L_low.
                let g = (lu - ll) / (ru - rl);
                (g, ll - g * rl)
            }
        }
    };
    Ok(Aligned {
        right: right.map(|x| (gain * f64::from(x) + offset) as f32),
        method,
        gain,
        offset,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: both methods recover a known offset; the linear method recovers a known gain
    /// and offset (the halves split the same pixels); saturated pixels do not bias either; auto
    /// picks linear for a diverse scene and offset for an isothermal one.
    #[test]
    fn alignment_recovers_gain_and_offset() {
        let left = Image::from_vec(
            8,
            8,
            (0..64)
                .map(|k| {
                    if k % 2 == 0 {
                        7000.0 + (k % 7) as f32
                    } else {
                        9000.0 + (k % 5) as f32
                    }
                })
                .collect(),
        )
        .unwrap();
        let right = left.map(|x| x + 170.0);
        let o = align(&left, &right, AlignMethod::Offset, &AlignOptions::default()).unwrap();
        assert!((o.offset + 170.0).abs() < 1e-6);
        let right = left.map(|x| 1.04 * x - 120.0);
        let l = align(&left, &right, AlignMethod::Linear, &AlignOptions::default()).unwrap();
        assert!((l.gain - 1.0 / 1.04).abs() < 1e-6, "{}", l.gain);
        for (a, b) in l.right.as_slice().iter().zip(left.as_slice()) {
            assert!((a - b).abs() < 1e-2);
        }
        // A saturated fire in the right image does not move the offset.
        let mut fire = left.map(|x| x + 170.0);
        fire.set(0, 0, 16383.0);
        let mut left_fire = left.clone();
        left_fire.set(0, 1, 16383.0);
        let f = align(&left_fire, &fire, AlignMethod::Offset, &AlignOptions::default()).unwrap();
        assert!((f.offset + 170.0).abs() < 40.0);
        assert_eq!(
            align(&left, &right, AlignMethod::Auto, &AlignOptions::default())
                .unwrap()
                .method,
            AlignMethod::Linear
        );
        let flat = Image::filled(8, 8, 7000.0_f32);
        assert_eq!(
            align(&flat, &flat, AlignMethod::Auto, &AlignOptions::default())
                .unwrap()
                .method,
            AlignMethod::Offset
        );
        assert!(
            align(
                &flat,
                &Image::filled(4, 4, 0.0),
                AlignMethod::Offset,
                &AlignOptions::default()
            )
            .is_err()
        );
    }
}
