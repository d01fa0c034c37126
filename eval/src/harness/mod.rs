//! The frame pipeline of every chapter 4 experiment, the density suites and the moving robot
//! ([`MovingHead`]): a scene at time t with its rig goes through the LIDAR cloud, the separation, the
//! LWIR stereo pre-processing, the fusion variants and the scores against exact truth.
//!
//! One frame reads top-down in [`FramePipeline::run`]: [`FramePipeline::lidar`] (cloud and
//! separation) -> [`LwirHead::frame`] -> [`pipeline::fusion::FrameFusion`] per
//! [`MapRequest`] -> [`FramePipeline::score_maps`]. [`Stages`] times each stage for the log.

mod frame;
mod lidar_frame;
mod lwir_head;
mod moving_head;
mod stages;

pub use frame::{
    Frame, FramePipeline, FrameResult, LidarResult, MapKind, MapRequest, MapScore, PipelineSpec, Regions,
    STATES, fusion_for, score_states,
};
pub use lidar_frame::{clear_curve_of, lidar_frame};
pub use lwir_head::{LwirFrame, LwirHead};
pub use moving_head::MovingHead;
pub use stages::Stages;
