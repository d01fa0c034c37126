//! Filters of the average family (table 5).

mod mean_shift;

pub use mean_shift::mean_shift_image;

use super::{FilterInfo, StereoFilter};
use crate::PipelineError;

/// The filters of this family.
pub fn infos() -> Vec<FilterInfo> {
    vec![]
}

/// The filter `name` of this family, if it is one.
pub fn build(_name: &str, _params: &[(String, String)]) -> Option<Result<Box<dyn StereoFilter>, PipelineError>> {
    None
}
