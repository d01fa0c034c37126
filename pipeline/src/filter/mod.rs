//! The image filters of the seed's chapter 3 (section 3.5, table 5, appendix C), each with the
//! parameters of table 6, and the row-based mean shift filter of chapter 2.
//!
//! A [`StereoFilter`] filters one camera's stream: spatial filters use the current frame,
//! temporal ones its history. [`build`] makes a filter from its seed name and `key=value`
//! parameters (keys are the snake_case of table 6's names); [`filter_infos`] lists them all;
//! [`apply_to_pair`] filters both images of a stereo pair and times it.
//!
//! ```
//! use pipeline::{Image, filter};
//! let f = filter::build("StereoWienF", &[("box_size".into(), "3".into()), ("noise_level".into(), "256".into())]).unwrap();
//! let flat = Image::filled(16, 8, 1000.0_f32);
//! let out = f.apply(&[&flat]).unwrap();
//! // Zero padding darkens the border (MATLAB wiener2); the interior of a constant image stays.
//! assert!((out.get(4, 8) - 1000.0).abs() < 1e-3);
//! assert!(filter::build("StereoWienF", &[("box_size".into(), "4".into())]).is_err());
//! ```

pub mod average;
pub mod box_stats;
pub mod frequency;
mod noise_variance;
mod params;
mod special;
pub mod wavelet;

pub use noise_variance::{Llmmse, Wiener, WienerConsecutive, wiener2};
pub use params::{FilterInfo, Method, ParamInfo, Params};
pub use special::{AnisotropicDiffusion, Diffusion, NlMeans};

use crate::{Image, PipelineError};
use std::time::{Duration, Instant};

/// A filter of one camera's image stream.
pub trait StereoFilter: Send + Sync + std::fmt::Debug {
    /// The seed's function name, e.g. `StereoWienF`.
    fn name(&self) -> &'static str;
    /// Frames used, the current one included (1 for spatial filters).
    fn frames_needed(&self) -> usize {
        1
    }
    /// The filtered current frame. `frames` is the history, oldest first, current last; at
    /// the start of a stream it may hold fewer than [`StereoFilter::frames_needed`] frames and
    /// the filter uses what there is. All frames must have the same size.
    fn apply(&self, frames: &[&Image<f32>]) -> Result<Image<f32>, PipelineError>;
}

/// Checks a frame history: not empty, equal sizes; returns the current frame.
pub fn current<'a>(frames: &[&'a Image<f32>]) -> Result<&'a Image<f32>, PipelineError> {
    let Some(last) = frames.last() else {
        return Err(PipelineError::invalid(
            "frames",
            "[]",
            "a filter needs at least one frame",
        ));
    };
    if frames
        .iter()
        .any(|f| f.width() != last.width() || f.height() != last.height())
    {
        return Err(PipelineError::SizeMismatch(
            "frames of a stream differ in size".into(),
        ));
    }
    Ok(last)
}

/// Fails when a window of `box_size` does not fit in the image.
pub fn check_window(
    filter: &str,
    key: &str,
    box_size: usize,
    image: &Image<f32>,
) -> Result<(), PipelineError> {
    if box_size > image.width() || box_size > image.height() {
        return Err(PipelineError::invalid(
            &format!("{filter}.{key}"),
            box_size,
            &format!("is larger than the {}x{} image", image.width(), image.height()),
        ));
    }
    Ok(())
}

/// Every filter, in the order of table 5, then the chapter 2 row mean shift.
pub fn filter_infos() -> Vec<FilterInfo> {
    let mut all = Vec::new();
    all.extend(average::infos());
    all.extend(frequency::infos());
    all.extend(noise_variance::infos());
    all.extend(wavelet::infos());
    all.extend(special::infos());
    let order = [
        "StereoAvgS",
        "StereoMeanShift",
        "StereoAvgT",
        "StereoWMeanT",
        "StereoAvgST",
        "StereoWMeanST",
        "StereoFrS",
        "StereoFrT",
        "StereoLLMMSE",
        "StereoWienF",
        "StereoWienFWv",
        "StereoAvgWv",
        "StereoWMeanWv",
        "StereoAniDif",
        "StereoWienFC",
        "StereoNLMeans",
        "RowMeanShift",
    ];
    all.sort_by_key(|i| order.iter().position(|n| *n == i.name).unwrap_or(order.len()));
    all
}

/// The filter `name` with `key=value` parameters (unset ones take their defaults).
pub fn build(name: &str, params: &[(String, String)]) -> Result<Box<dyn StereoFilter>, PipelineError> {
    for (k, (key, value)) in params.iter().enumerate() {
        if params[..k].iter().any(|(other, _)| other == key) {
            return Err(PipelineError::invalid(key, value, "is given twice"));
        }
    }
    for family in [
        average::build,
        frequency::build,
        noise_variance::build,
        wavelet::build,
        special::build,
    ] {
        if let Some(f) = family(name, params) {
            return f;
        }
    }
    let names: Vec<&str> = filter_infos().iter().map(|i| i.name).collect();
    Err(PipelineError::invalid(
        "filter",
        name,
        &format!("unknown filter (filters: {})", names.join(", ")),
    ))
}

/// Filters both images of a pair (each with its own history) and returns the results and the
/// time taken.
pub fn apply_to_pair(
    filter: &dyn StereoFilter,
    left: &[&Image<f32>],
    right: &[&Image<f32>],
) -> Result<(Image<f32>, Image<f32>, Duration), PipelineError> {
    let start = Instant::now();
    let (l, r) = rayon::join(|| filter.apply(left), || filter.apply(right));
    let elapsed = start.elapsed();
    let (l, r) = (l?, r?);
    if l.width() != r.width() || l.height() != r.height() {
        return Err(PipelineError::SizeMismatch(format!(
            "left {}x{} and right {}x{} images",
            l.width(),
            l.height(),
            r.width(),
            r.height()
        )));
    }
    Ok((l, r, elapsed))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Property: a parameter given twice is refused, naming it, rather than the last one
    /// silently winning.
    #[test]
    fn duplicate_parameters_are_refused() {
        let params = [
            ("box_size".to_string(), "3".to_string()),
            ("box_size".to_string(), "5".to_string()),
        ];
        let Err(err) = build("StereoAvgS", &params) else {
            panic!("refused")
        };
        let err = err.to_string();
        assert!(err.contains("box_size") && err.contains("given twice"), "{err}");
        assert!(build("StereoAvgS", &params[..1]).is_ok());
    }

    /// Property: no parameter makes a filter's work unbounded: counts above
    /// [`params::MAX_COUNT`] and windows above [`params::MAX_WINDOW`] are refused naming the
    /// bound (issue 22, item 4), while table 6's largest settings are taken.
    #[test]
    fn parameters_beyond_the_work_bounds_are_refused() {
        let one = |k: &str, v: &str| [(k.to_string(), v.to_string())];
        for (name, key, huge, largest) in [
            ("StereoNLMeans", "search_area_box_size", "100000", "80"),
            ("StereoNLMeans", "box_size", "100001", "11"),
            ("StereoAniDif", "iterations", "1000000000", "200"),
        ] {
            let Err(err) = build(name, &one(key, huge)) else {
                panic!("refused")
            };
            let err = err.to_string();
            assert!(err.contains(key) && err.contains("must be at most"), "{err}");
            assert!(build(name, &one(key, largest)).is_ok(), "{name} {key}={largest}");
        }
    }
}
