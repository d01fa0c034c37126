//! Filters of the average family (table 5: spatial, temporal and spatial-temporal averages;
//! appendix C), and the row-based mean shift filter of chapter 2.
//!
//! ```
//! use pipeline::{Image, filter};
//! let f = filter::average::build("StereoAvgT", &[("number_of_frames".into(), "3".into())]).unwrap().unwrap();
//! assert_eq!(f.frames_needed(), 3);
//! let (a, b) = (Image::filled(4, 4, 1.0_f32), Image::filled(4, 4, 3.0_f32));
//! assert_eq!(f.apply(&[&a, &b]).unwrap(), Image::filled(4, 4, 2.0_f32));
//! assert!(filter::average::build("StereoWienF", &[]).is_none());
//! ```

mod avg_s;
mod avg_st;
mod avg_t;
mod block;
mod mean_shift;
mod row_mean_shift;
mod stereo_mean_shift;
mod wmean_st;
mod wmean_t;

pub use avg_s::StereoAvgS;
pub use avg_st::StereoAvgST;
pub use avg_t::StereoAvgT;
pub use mean_shift::{MEAN_SHIFT_PASSES, mean_shift_image, mean_shift_stack};
pub use row_mean_shift::RowMeanShift;
pub use stereo_mean_shift::StereoMeanShift;
pub use wmean_st::StereoWMeanST;
pub use wmean_t::StereoWMeanT;

use super::{FilterInfo, Params, StereoFilter};
use crate::PipelineError;

/// The filters of this family, in the order of table 5, then RowMeanShift.
pub fn infos() -> Vec<FilterInfo> {
    vec![
        StereoAvgS::INFO,
        StereoMeanShift::INFO,
        StereoAvgT::INFO,
        StereoWMeanT::INFO,
        StereoAvgST::INFO,
        StereoWMeanST::INFO,
        RowMeanShift::INFO,
    ]
}

/// The filter `name` of this family with `key=value` parameters (unset ones take their
/// defaults; unknown keys are errors), or `None` when `name` is not in this family.
pub fn build(
    name: &str,
    params: &[(String, String)],
) -> Option<Result<Box<dyn StereoFilter>, PipelineError>> {
    Params::build_in(&infos(), name, params, |name, p| {
        Ok(match name {
            "StereoAvgS" => Box::new(StereoAvgS::read(p)?),
            "StereoMeanShift" => Box::new(StereoMeanShift::read(p)?),
            "StereoAvgT" => Box::new(StereoAvgT::read(p)?),
            "StereoWMeanT" => Box::new(StereoWMeanT::read(p)?),
            "StereoAvgST" => Box::new(StereoAvgST::read(p)?),
            "StereoWMeanST" => Box::new(StereoWMeanST::read(p)?),
            _ => Box::new(RowMeanShift::read(p)?),
        })
    })
}

/// Reads a number `> 0` (a closeness strength or a power).
fn positive(p: &mut Params, filter: &str, key: &'static str, default: f64) -> Result<f64, PipelineError> {
    let x = p.f64(key, default)?;
    if x <= 0.0 {
        return Err(PipelineError::invalid(
            &format!("{filter}.{key}"),
            x,
            "must be positive",
        ));
    }
    Ok(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Image;

    fn kv(pairs: &[(&str, &str)]) -> Vec<(String, String)> {
        pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect()
    }

    fn noise(w: usize, h: usize, seed: u64) -> Image<f32> {
        crate::test_input::image(&mut crate::test_input::Lcg::new(seed), w, h, |_, state| {
            1000.0 + ((state >> 40) % 4) as f32
        })
    }

    /// Property: every filter of the family is listed once, with the names the seed spells,
    /// builds from its name alone, and reports its own name.
    #[test]
    fn all_seven_build() {
        let names: Vec<&str> = infos().iter().map(|i| i.name).collect();
        assert_eq!(
            names,
            [
                "StereoAvgS",
                "StereoMeanShift",
                "StereoAvgT",
                "StereoWMeanT",
                "StereoAvgST",
                "StereoWMeanST",
                "RowMeanShift"
            ]
        );
        for info in infos() {
            let f = build(info.name, &[]).unwrap().unwrap();
            assert_eq!(f.name(), info.name);
            assert_eq!(f.frames_needed() > 1, info.temporal, "{}", info.name);
        }
        assert!(build("StereoWienF", &[]).is_none());
    }

    /// Property: the listed defaults are the defaults used (building with every listed
    /// default spelled out gives the same filter as building with none), and the listed keys
    /// are exactly the keys the builder reads, in order.
    #[test]
    fn listed_defaults_and_keys_are_the_real_ones() {
        for info in infos() {
            let given: Vec<(String, String)> = info
                .params
                .iter()
                .map(|p| (p.key.to_string(), p.default.to_string()))
                .collect();
            let explicit = build(info.name, &given).unwrap().unwrap();
            let implicit = build(info.name, &[]).unwrap().unwrap();
            assert_eq!(format!("{explicit:?}"), format!("{implicit:?}"), "{}", info.name);
            let e = build(info.name, &kv(&[("no_such_key", "1")]))
                .unwrap()
                .unwrap_err()
                .to_string();
            let keys: Vec<&str> = info.params.iter().map(|p| p.key).collect();
            assert!(e.contains(&format!("{}.no_such_key", info.name)), "{e}");
            assert!(
                e.contains(&format!("(known: {})", keys.join(", "))),
                "{}: {e}",
                info.name
            );
        }
    }

    /// Property: a constant image, and a constant stream, stay constant for every filter
    /// with its default setting (borders included).
    #[test]
    fn constants_stay_for_every_filter() {
        let flat = Image::filled(24, 16, 1234.0_f32);
        for info in infos() {
            let f = build(info.name, &[]).unwrap().unwrap();
            for n in [1, 3, 12] {
                let out = f.apply(&vec![&flat; n]).unwrap();
                let worst = out
                    .as_slice()
                    .iter()
                    .map(|x| (x - 1234.0).abs())
                    .fold(0.0, f32::max);
                assert!(worst < 1e-3, "{} with {n} frames: off by {worst}", info.name);
            }
        }
    }

    /// Property: every filter smooths noise (of an amplitude near the default closeness
    /// strengths): the output's variance is well below the input's.
    #[test]
    fn every_filter_smooths_noise() {
        let frames: Vec<Image<f32>> = (0..11).map(|k| noise(24, 16, k + 1)).collect();
        let refs: Vec<&Image<f32>> = frames.iter().collect();
        let var = |i: &Image<f32>| {
            let m = i.as_slice().iter().map(|&x| f64::from(x)).sum::<f64>() / i.as_slice().len() as f64;
            i.as_slice()
                .iter()
                .map(|&x| (f64::from(x) - m).powi(2))
                .sum::<f64>()
        };
        for info in infos() {
            let f = build(info.name, &[]).unwrap().unwrap();
            let out = f.apply(&refs).unwrap();
            assert!(var(&out) < 0.6 * var(&frames[10]), "{}", info.name);
        }
    }

    /// Property: an even box size, a box larger than the image, a non-positive strength, a
    /// bad method and an unknown key are refused with the filter and parameter named.
    #[test]
    fn bad_parameters_are_refused() {
        for name in ["StereoAvgS", "StereoMeanShift", "StereoAvgST", "StereoWMeanST"] {
            let e = build(name, &kv(&[("box_size", "4")]))
                .unwrap()
                .unwrap_err()
                .to_string();
            assert!(
                e.contains(&format!("{name}.box_size")) && e.contains("odd"),
                "{e}"
            );
            let f = build(name, &kv(&[("box_size", "9")])).unwrap().unwrap();
            let e = f
                .apply(&[&Image::filled(20, 8, 0.0_f32)])
                .unwrap_err()
                .to_string();
            assert!(
                e.contains(&format!("{name}.box_size")) && e.contains("larger than"),
                "{e}"
            );
            assert!(f.apply(&[&Image::filled(9, 9, 0.0_f32)]).is_ok());
        }
        let e = build("RowMeanShift", &kv(&[("window", "8")]))
            .unwrap()
            .unwrap_err()
            .to_string();
        assert!(e.contains("RowMeanShift.window") && e.contains("odd"), "{e}");
        for (name, key) in [
            ("StereoMeanShift", "color_closeness_strength"),
            ("StereoMeanShift", "power_of_color_closeness"),
            ("StereoWMeanT", "color_closeness_value"),
            ("StereoWMeanST", "power_of_temporal_color_closeness"),
            ("RowMeanShift", "color_closeness_strength"),
        ] {
            let e = build(name, &kv(&[(key, "0")])).unwrap().unwrap_err().to_string();
            assert!(
                e.contains(&format!("{name}.{key}")) && e.contains("positive"),
                "{e}"
            );
        }
        let e = build("StereoAvgT", &kv(&[("method", "average")]))
            .unwrap()
            .unwrap_err()
            .to_string();
        assert!(e.contains("StereoAvgT.method"), "{e}");
        let e = build("StereoAvgT", &kv(&[("number_of_frames", "0")]))
            .unwrap()
            .unwrap_err()
            .to_string();
        assert!(e.contains("StereoAvgT.number_of_frames"), "{e}");
        let e = build("StereoWMeanST", &kv(&[("temporal_color_closeness_used", "2")]))
            .unwrap()
            .unwrap_err();
        assert!(
            e.to_string()
                .contains("StereoWMeanST.temporal_color_closeness_used"),
            "{e}"
        );
        let e = build("StereoAvgS", &kv(&[("boxsize", "3")]))
            .unwrap()
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("StereoAvgS.boxsize") && e.contains("unknown parameter"),
            "{e}"
        );
        // Parameters are case-insensitive only in their values.
        let f = build("StereoAvgS", &kv(&[("method", "Median")]))
            .unwrap()
            .unwrap();
        assert!(format!("{f:?}").contains("Median"));
    }

    /// Property: frames of different sizes, and an empty history, are refused by every
    /// filter (spatial ones too: the history is checked).
    #[test]
    fn mismatched_or_missing_frames_are_refused() {
        let (a, b) = (Image::filled(12, 10, 1.0_f32), Image::filled(12, 11, 1.0_f32));
        for info in infos() {
            let f = build(info.name, &[]).unwrap().unwrap();
            let e = f.apply(&[&a, &b]).unwrap_err();
            assert!(matches!(e, PipelineError::SizeMismatch(_)), "{}: {e}", info.name);
            assert!(f.apply(&[]).is_err(), "{}", info.name);
        }
    }
}
