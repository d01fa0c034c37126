//! MCAP recordings with ROS 2 messages: what a robot would have written, for Foxglove, RViz
//! and ROS 2 stacks, and recorded data read back into the pipeline.
//!
//! [`Recorder`] writes an MCAP file (chunked, zstd or lz4, with a summary section) of
//! CDR-encoded ROS 2 messages ([`ros2`]) with `ros2msg` schemas; log times and header stamps
//! are the simulation clock. [`RigRecorder`] names frames and topics after the rig's sensors
//! and writes `/tf_static`, `/tf`, clouds, images, camera models and maps ([`convert`] makes
//! the messages). [`RecordingReader`] reads a recording back, topic by topic, with its
//! transforms.
//!
//! ```
//! use eval::recording::{Compression, Recorder, RecordingOptions, RecordingReader, ros2};
//! let path = std::env::temp_dir().join(format!("doc-{}.mcap", std::process::id()));
//! let options = RecordingOptions { path: path.clone(), compression: Compression::Zstd };
//! let mut recorder = Recorder::create(&options)?;
//! let image = pipeline::Image::filled(4, 3, 1234.0_f32);
//! recorder.write("/cam/image_raw", 0.5, &eval::recording::convert::counts_mono16(&image, 0.5, "cam_optical"))?;
//! let summary = recorder.finish()?;
//! assert_eq!(summary.messages["/cam/image_raw"], 1);
//! let back = RecordingReader::open(&path)?.messages::<ros2::Image>("/cam/image_raw")?;
//! assert_eq!(back[0].1.encoding.0, "mono16");
//! assert_eq!(eval::recording::convert::image_of(&back[0].1, "image")?.get(2, 3), 1234.0);
//! # std::fs::remove_file(&path).ok();
//! # Ok::<(), eval::EvalError>(())
//! ```

pub mod convert;
pub mod reader;
pub mod rig;
pub mod ros2;
pub mod scene;
pub mod writer;

pub use reader::{MAX_RECORDING_BYTES, RecordingReader, TfTree, TopicInfo};
pub use rig::{
    BASE_LINK, RigRecorder, TRUTH_TOPIC, WORLD, beams_per_layer, camera_frame, image_topic, lidar_topic,
    map_topic, stereo_topic,
};
pub use scene::{TimeRange, render_recording};
pub use writer::{Compression, Recorder, RecordingOptions, RecordingSummary};
