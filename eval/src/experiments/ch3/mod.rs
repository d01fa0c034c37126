//! The chapter 3 experiments: intensity alignment (section 3.4), the filter-selection sweeps
//! (section 3.5.1) and the feature distortion of the top filters (section 3.5.2).

mod alignment;
mod feature;
mod filters;

pub use alignment::Ch3AlignmentExperiment;
pub use feature::{Ch3FeatureExperiment, peak_width};
pub use filters::{
    Ch3FiltersBoundaryExperiment, Ch3FiltersObjectExperiment, Job, JobResult, Sweep, jobs, merge_sweeps,
};
