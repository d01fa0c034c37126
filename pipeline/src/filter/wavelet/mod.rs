//! Filters of the wavelet family (table 5): the image is taken to the Haar wavelet domain at
//! every pixel ([`Haar`]), each level is filtered as an image of its own (Wiener filter
//! StereoWienFWv, average StereoAvgWv, weighted mean StereoWMeanWv) and the data is
//! transformed back (seed appendix C).

mod avg_wv;
mod haar;
mod wien_fwv;
mod wmean_wv;

pub use avg_wv::StereoAvgWv;
pub use haar::Haar;
pub use wien_fwv::StereoWienFWv;
pub use wmean_wv::StereoWMeanWv;

use super::{FilterInfo, ParamInfo, Params, StereoFilter};
use crate::PipelineError;

/// Table 6's "Box size (wavelet size)", shared by the three filters (default: tables 17, 19).
const WAVELET_SIZE: ParamInfo = ParamInfo {
    key: "box_size",
    table6: "4,8",
    default: "4",
};

/// Fails unless the wavelet size `box_size` of `filter` is 4 or 8 (table 6).
fn check_wavelet_size(filter: &str, box_size: usize) -> Result<(), PipelineError> {
    if box_size != 4 && box_size != 8 {
        return Err(PipelineError::invalid(
            &format!("{filter}.box_size"),
            box_size,
            "must be 4 or 8 (the Haar wavelet size)",
        ));
    }
    Ok(())
}

/// Fails on an even box in the wavelet domain (`filter.key`).
fn check_odd_box(filter: &str, key: &str, b: usize) -> Result<(), PipelineError> {
    if b.is_multiple_of(2) {
        return Err(PipelineError::invalid(
            &format!("{filter}.{key}"),
            b,
            "must be odd (a symmetric window)",
        ));
    }
    Ok(())
}

const INFOS: [FilterInfo; 3] = [wien_fwv::INFO, avg_wv::INFO, wmean_wv::INFO];

/// The filters of this family.
pub fn infos() -> Vec<FilterInfo> {
    INFOS.to_vec()
}

/// The filter `name` of this family, if it is one; every parameter is read, then unknown keys
/// are refused.
pub fn build(name: &str, pairs: &[(String, String)]) -> Option<Result<Box<dyn StereoFilter>, PipelineError>> {
    Params::build_in(&INFOS, name, pairs, |name, p| {
        Ok(match name {
            "StereoWienFWv" => Box::new(StereoWienFWv::from_params(p)?),
            "StereoAvgWv" => Box::new(StereoAvgWv::from_params(p)?),
            _ => Box::new(StereoWMeanWv::from_params(p)?),
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Image;

    fn pairs(kv: &[(&str, &str)]) -> Vec<(String, String)> {
        kv.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect()
    }

    /// Property: the three filters are listed and built by name; a constant image stays
    /// constant through each (away from wiener2's zero-padded border for StereoWienFWv);
    /// wavelet size 5 and unknown keys are refused, naming the parameter.
    #[test]
    fn build_by_name_constants_and_bad_parameters() {
        let names: Vec<&str> = infos().iter().map(|i| i.name).collect();
        assert_eq!(names, ["StereoWienFWv", "StereoAvgWv", "StereoWMeanWv"]);
        let flat = Image::filled(24, 20, 800.0_f32);
        for name in names {
            for size in ["4", "8"] {
                let f = build(name, &pairs(&[("box_size", size)])).unwrap().unwrap();
                assert_eq!((f.name(), f.frames_needed()), (name, 1));
                let out = f.apply(&[&flat]).unwrap();
                let margin = if name == "StereoWienFWv" { 1 } else { 0 };
                for u in margin..20 - margin {
                    for v in margin..24 - margin {
                        assert!(
                            (out.get(u, v) - 800.0).abs() < 1e-2,
                            "{name} {size} ({u}, {v}): {}",
                            out.get(u, v)
                        );
                    }
                }
            }
            let e = build(name, &pairs(&[("box_size", "5")]))
                .unwrap()
                .unwrap_err()
                .to_string();
            assert!(
                e.contains(&format!("{name}.box_size")) && e.contains("4 or 8"),
                "{e}"
            );
            let e = build(name, &pairs(&[("wavelet_size", "4")]))
                .unwrap()
                .unwrap_err()
                .to_string();
            assert!(
                e.contains(&format!("{name}.wavelet_size")) && e.contains("unknown parameter"),
                "{e}"
            );
        }
        assert!(build("StereoFrS", &[]).is_none());
    }
}
