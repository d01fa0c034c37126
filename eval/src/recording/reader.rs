//! Reading an MCAP recording back: messages of a topic in log-time order, decoded from CDR,
//! and the transforms of `/tf_static` and `/tf`.

use super::convert::isometry_of;
use super::ros2::{RosMessage, TfMessage, decode};
use crate::EvalError;
use nalgebra::Isometry3;
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

/// Largest recording read, bytes (it is read whole into memory).
pub const MAX_RECORDING_BYTES: u64 = 1 << 30;

/// A recording opened for reading.
pub struct RecordingReader {
    path: PathBuf,
    bytes: Vec<u8>,
    topics: Vec<TopicInfo>,
}

/// A topic of a recording.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TopicInfo {
    /// The topic.
    pub topic: String,
    /// Its schema's name (`sensor_msgs/msg/PointCloud2`...).
    pub schema: String,
    /// Its message encoding (`cdr`).
    pub encoding: String,
    /// Messages on it.
    pub messages: u64,
}

impl RecordingReader {
    /// Opens `path` (at most [`MAX_RECORDING_BYTES`]).
    pub fn open(path: &Path) -> Result<Self, EvalError> {
        let len = std::fs::metadata(path).map_err(|e| EvalError::io(path, e))?.len();
        if len > MAX_RECORDING_BYTES {
            return Err(EvalError::data(
                path,
                format!("{len} bytes: recordings of more than {MAX_RECORDING_BYTES} bytes are not read"),
            ));
        }
        let bytes = std::fs::read(path).map_err(|e| EvalError::io(path, e))?;
        let mut reader = Self {
            path: path.to_path_buf(),
            bytes,
            topics: Vec::new(),
        };
        // One walk over every message: a corrupt file fails here, and the topics are listed.
        let mut topics: BTreeMap<String, TopicInfo> = BTreeMap::new();
        let stream = mcap::MessageStream::new(&reader.bytes).map_err(|e| EvalError::format(path, e))?;
        for message in stream {
            let m = message.map_err(|e| EvalError::format(path, e))?;
            let entry = topics
                .entry(m.channel.topic.clone())
                .or_insert_with(|| TopicInfo {
                    topic: m.channel.topic.clone(),
                    schema: m
                        .channel
                        .schema
                        .as_ref()
                        .map_or(String::new(), |s| s.name.clone()),
                    encoding: m.channel.message_encoding.clone(),
                    messages: 0,
                });
            entry.messages += 1;
        }
        reader.topics = topics.into_values().collect();
        Ok(reader)
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Every message in file order: (topic, schema name, log time s, data).
    fn for_each_raw(
        &self,
        mut f: impl FnMut(&str, &str, f64, &[u8]) -> Result<(), EvalError>,
    ) -> Result<(), EvalError> {
        let stream = mcap::MessageStream::new(&self.bytes).map_err(|e| EvalError::format(&self.path, e))?;
        for message in stream {
            let m = message.map_err(|e| EvalError::format(&self.path, e))?;
            let schema = m.channel.schema.as_ref().map_or("", |s| s.name.as_str());
            if m.channel.message_encoding != "cdr" {
                continue;
            }
            f(&m.channel.topic, schema, m.log_time as f64 * 1e-9, &m.data)?;
        }
        Ok(())
    }

    /// The topics with their schema and message counts, by name.
    pub fn topics(&self) -> &[TopicInfo] {
        &self.topics
    }

    /// Whether the recording has messages on `topic`.
    pub fn has(&self, topic: &str) -> bool {
        self.topics.iter().any(|t| t.topic == topic)
    }

    /// The encoded messages on `topic` (checked to be of type `M`), in log-time order (file
    /// order among equal times): decode each with [`super::ros2::decode`]. A topic of another
    /// type, or none at all, is an error that lists the topics there are.
    pub fn raw_messages<M: RosMessage>(&self, topic: &str) -> Result<Vec<(f64, Vec<u8>)>, EvalError> {
        let mut found: Vec<(f64, usize, Vec<u8>)> = Vec::new();
        let mut wrong = None;
        self.for_each_raw(|t, schema, time, data| {
            if t == topic {
                if schema != M::NAME {
                    wrong = Some(schema.to_string());
                } else {
                    found.push((time, found.len(), data.to_vec()));
                }
            }
            Ok(())
        })?;
        if let Some(schema) = wrong {
            return Err(EvalError::data(
                &self.path,
                format!("topic {topic} carries {schema}, not {}", M::NAME),
            ));
        }
        if found.is_empty() {
            let names: Vec<String> = self
                .topics
                .iter()
                .map(|t| format!("{} ({})", t.topic, t.schema))
                .collect();
            return Err(EvalError::data(
                &self.path,
                format!("no messages on topic {topic} (topics: {})", names.join(", ")),
            ));
        }
        found.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        Ok(found.into_iter().map(|(t, _, d)| (t, d)).collect())
    }

    /// Calls `f(log time s, message)` for every message on `topic`, in log-time order,
    /// decoding one at a time; the number of messages.
    pub fn for_each<M: RosMessage>(
        &self,
        topic: &str,
        mut f: impl FnMut(f64, M) -> Result<(), EvalError>,
    ) -> Result<usize, EvalError> {
        let raw = self.raw_messages::<M>(topic)?;
        let n = raw.len();
        for (k, (time, data)) in raw.into_iter().enumerate() {
            f(time, decode::<M>(&data, &self.what(topic, k))?)?;
        }
        Ok(n)
    }

    /// How message `k` of `topic` is named in errors.
    pub fn what(&self, topic: &str, k: usize) -> String {
        format!("{}: {topic} message {k}", self.path.display())
    }

    /// Every message on `topic`, in log-time order.
    pub fn messages<M: RosMessage>(&self, topic: &str) -> Result<Vec<(f64, M)>, EvalError> {
        let mut out = Vec::new();
        self.for_each::<M>(topic, |t, m| {
            out.push((t, m));
            Ok(())
        })?;
        Ok(out)
    }

    /// The static transforms (`/tf_static`; none when the topic is absent).
    pub fn static_transforms(&self) -> Result<TfTree, EvalError> {
        let mut tree = TfTree::default();
        if self.has("/tf_static") {
            self.for_each::<TfMessage>("/tf_static", |_, m| {
                tree.add(&m, &self.path.display().to_string())
            })?;
        }
        Ok(tree)
    }

    /// The poses of `child` in `parent` over time from `/tf` (`parent_from_child` per stamp,
    /// in stamp order); empty when the topic or the pair is absent.
    pub fn dynamic_poses(&self, parent: &str, child: &str) -> Result<Vec<(f64, Isometry3<f64>)>, EvalError> {
        let mut out = Vec::new();
        if !self.has("/tf") {
            return Ok(out);
        }
        self.for_each::<TfMessage>("/tf", |_, m| {
            for t in &m.transforms {
                if t.header.frame_id.0 == parent && t.child_frame_id.0 == child {
                    let what = format!("{}: /tf {parent} -> {child}", self.path.display());
                    out.push((t.header.stamp.seconds(), isometry_of(&t.transform, &what)?));
                }
            }
            Ok(())
        })?;
        out.sort_by(|a, b| a.0.total_cmp(&b.0));
        Ok(out)
    }
}

/// A tree of static transforms: each child frame with its parent and `parent_from_child`.
#[derive(Clone, Debug, Default)]
pub struct TfTree {
    edges: HashMap<String, (String, Isometry3<f64>)>,
}

impl TfTree {
    /// Adds a message's transforms (a later one for a child replaces an earlier one).
    pub fn add(&mut self, m: &TfMessage, what: &str) -> Result<(), EvalError> {
        for t in &m.transforms {
            let iso = isometry_of(
                &t.transform,
                &format!("{what}: {} -> {}", t.header.frame_id.0, t.child_frame_id.0),
            )?;
            self.edges
                .insert(t.child_frame_id.0.clone(), (t.header.frame_id.0.clone(), iso));
        }
        Ok(())
    }

    /// The root above `frame` (the frame itself when it has no parent) and `root_from_frame`.
    pub fn root_of(&self, frame: &str) -> (String, Isometry3<f64>) {
        let mut out = Isometry3::identity();
        let mut at = frame.to_string();
        for _ in 0..=self.edges.len() {
            let Some((parent, parent_from_at)) = self.edges.get(&at) else {
                break;
            };
            out = parent_from_at * out;
            at = parent.clone();
        }
        (at, out)
    }

    /// `ancestor_from_frame`, composed up the tree from `frame` to `ancestor` (the identity
    /// when they are the same frame); an error when `ancestor` is not above `frame`.
    pub fn lookup(&self, ancestor: &str, frame: &str) -> Result<Isometry3<f64>, EvalError> {
        let mut out = Isometry3::identity();
        let mut at = frame.to_string();
        for _ in 0..=self.edges.len() {
            if at == ancestor {
                return Ok(out);
            }
            let Some((parent, parent_from_at)) = self.edges.get(&at) else {
                break;
            };
            out = parent_from_at * out;
            at = parent.clone();
        }
        let mut frames: Vec<&str> = self.edges.keys().map(String::as_str).collect();
        frames.sort_unstable();
        Err(EvalError::Usage(format!(
            "no static transform from frame '{frame}' up to '{ancestor}' (frames in /tf_static: {})",
            frames.join(", ")
        )))
    }
}
