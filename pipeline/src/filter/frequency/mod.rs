//! Filters of the frequency family (table 5): StereoFrS (spatial) and StereoFrT (temporal),
//! seed appendix C.

mod band;
mod fr_s;
mod fr_t;

pub use band::FrequencyType;
pub use fr_s::StereoFrS;
pub use fr_t::StereoFrT;

use super::{FilterInfo, Params, StereoFilter};
use crate::PipelineError;

const INFOS: [FilterInfo; 2] = [fr_s::INFO, fr_t::INFO];

/// The filters of this family.
pub fn infos() -> Vec<FilterInfo> {
    INFOS.to_vec()
}

/// The filter `name` of this family, if it is one; every parameter is read, then unknown keys
/// are refused.
pub fn build(name: &str, pairs: &[(String, String)]) -> Option<Result<Box<dyn StereoFilter>, PipelineError>> {
    Params::build_in(&INFOS, name, pairs, |name, p| {
        Ok(match name {
            "StereoFrS" => Box::new(StereoFrS::from_params(p)?),
            _ => Box::new(StereoFrT::from_params(p)?),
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

    /// Property: both filters are listed and built by name with their defaults; unknown keys
    /// are refused, naming the key; other names are not this family's.
    #[test]
    fn build_by_name() {
        let names: Vec<&str> = infos().iter().map(|i| i.name).collect();
        assert_eq!(names, ["StereoFrS", "StereoFrT"]);
        let s = build("StereoFrS", &[]).unwrap().unwrap();
        assert_eq!((s.name(), s.frames_needed()), ("StereoFrS", 1));
        let t = build(
            "StereoFrT",
            &pairs(&[("type", "Band-Pass"), ("cut_frequency_2", "5")]),
        )
        .unwrap()
        .unwrap();
        assert_eq!((t.name(), t.frames_needed()), ("StereoFrT", 11));
        let e = build("StereoFrS", &pairs(&[("fcut1", "2")]))
            .unwrap()
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("StereoFrS.fcut1") && e.contains("unknown parameter"),
            "{e}"
        );
        assert!(build("StereoWienF", &[]).is_none());
        let flat = Image::filled(16, 16, 3.0_f32);
        assert!(
            s.apply(&[&flat])
                .unwrap()
                .as_slice()
                .iter()
                .all(|&x| (x - 3.0).abs() < 1e-4)
        );
    }
}
