//! An MCAP file being written: one channel per topic, log times from the simulation clock,
//! chunked and compressed, with a summary section so readers can seek.

use super::ros2::{RosMessage, encode, nanoseconds};
use crate::EvalError;
use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// Chunk compression.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Compression {
    /// Zstandard (the default).
    #[default]
    Zstd,
    /// LZ4 (faster, larger).
    Lz4,
    /// None.
    None,
}

impl Compression {
    /// `zstd`, `lz4` or `none`.
    pub fn from_name(name: &str) -> Result<Self, EvalError> {
        match name {
            "zstd" => Ok(Self::Zstd),
            "lz4" => Ok(Self::Lz4),
            "none" => Ok(Self::None),
            other => Err(EvalError::Usage(format!(
                "--mcap-compression {other}: not a compression (zstd, lz4, none)"
            ))),
        }
    }

    fn to_mcap(self) -> Option<mcap::Compression> {
        match self {
            Self::Zstd => Some(mcap::Compression::Zstd),
            Self::Lz4 => Some(mcap::Compression::Lz4),
            Self::None => None,
        }
    }
}

/// Where a recording goes and how it is compressed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RecordingOptions {
    /// The MCAP file.
    pub path: PathBuf,
    /// Chunk compression.
    pub compression: Compression,
}

/// What a finished recording holds.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RecordingSummary {
    /// Messages per topic.
    pub messages: BTreeMap<String, u64>,
    /// Size of the file, bytes.
    pub bytes: u64,
}

/// An MCAP recording being written. Messages go to a partial file beside the target, renamed
/// into place by [`Recorder::finish`]; a recorder dropped unfinished removes its partial file.
pub struct Recorder {
    writer: Option<mcap::Writer<BufWriter<File>>>,
    schemas: HashMap<&'static str, u16>,
    channels: HashMap<String, u16>,
    counts: BTreeMap<String, u64>,
    sequence: u32,
    path: PathBuf,
    partial: PathBuf,
}

/// Target size of an uncompressed chunk, bytes (readers decompress one at a time).
const CHUNK_BYTES: u64 = 4 << 20;

impl Recorder {
    /// Starts a recording at `options.path`.
    pub fn create(options: &RecordingOptions) -> Result<Self, EvalError> {
        let path = options.path.clone();
        let name = path
            .file_name()
            .ok_or_else(|| EvalError::Usage(format!("--mcap {}: not a file name", path.display())))?;
        let partial = path.with_file_name(format!(
            ".{}.partial-{}",
            name.to_string_lossy(),
            crate::output::unique_suffix()
        ));
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| EvalError::io(dir, e))?;
            crate::output::clean_stale(dir);
        }
        let file = File::create(&partial).map_err(|e| EvalError::io(&path, e))?;
        let writer = mcap::WriteOptions::new()
            .compression(options.compression.to_mcap())
            .chunk_size(Some(CHUNK_BYTES))
            .profile("ros2")
            .library(concat!("smokebench ", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(file))
            .map_err(|e| EvalError::format(&path, e))?;
        Ok(Self {
            writer: Some(writer),
            schemas: HashMap::new(),
            channels: HashMap::new(),
            counts: BTreeMap::new(),
            sequence: 0,
            path,
            partial,
        })
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Writes `message` on `topic` at log time `t_s` (simulation clock, s). A topic carries one
    /// message type.
    pub fn write<M: RosMessage>(&mut self, topic: &str, t_s: f64, message: &M) -> Result<(), EvalError> {
        let data = encode(message)?;
        let path = self.path.clone();
        let writer = self
            .writer
            .as_mut()
            .ok_or_else(|| EvalError::data(&path, "the recording is finished"))?;
        let channel = match self.channels.get(topic) {
            Some(&c) => c,
            None => {
                let schema = match self.schemas.get(M::NAME) {
                    Some(&s) => s,
                    None => {
                        let s = writer
                            .add_schema(M::NAME, "ros2msg", M::schema().as_bytes())
                            .map_err(|e| EvalError::format(&path, e))?;
                        self.schemas.insert(M::NAME, s);
                        s
                    }
                };
                let c = writer
                    .add_channel(schema, topic, "cdr", &BTreeMap::new())
                    .map_err(|e| EvalError::format(&path, e))?;
                self.channels.insert(topic.to_string(), c);
                c
            }
        };
        let t = nanoseconds(t_s);
        writer
            .write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id: channel,
                    sequence: self.sequence,
                    log_time: t,
                    publish_time: t,
                },
                &data,
            )
            .map_err(|e| EvalError::format(&path, e))?;
        self.sequence = self.sequence.wrapping_add(1);
        *self.counts.entry(topic.to_string()).or_insert(0) += 1;
        Ok(())
    }

    /// Writes the summary and moves the file into place (a failure removes the partial file).
    pub fn finish(mut self) -> Result<RecordingSummary, EvalError> {
        let path = self.path.clone();
        let writer = self
            .writer
            .take()
            .ok_or_else(|| EvalError::data(&path, "the recording is finished"))?;
        let outcome = Self::close(writer, &self.partial, &path);
        if outcome.is_err() {
            let _ = std::fs::remove_file(&self.partial);
        }
        Ok(RecordingSummary {
            messages: std::mem::take(&mut self.counts),
            bytes: outcome?,
        })
    }

    /// Finishes `writer`'s file at `partial` and renames it to `path`; its size.
    fn close(
        mut writer: mcap::Writer<BufWriter<File>>,
        partial: &Path,
        path: &Path,
    ) -> Result<u64, EvalError> {
        writer.finish().map_err(|e| EvalError::format(path, e))?;
        let file = writer
            .into_inner()
            .into_inner()
            .map_err(|e| EvalError::io(path, e.into_error()))?;
        file.sync_all().map_err(|e| EvalError::io(path, e))?;
        drop(file);
        std::fs::rename(partial, path).map_err(|e| EvalError::io(path, e))?;
        Ok(std::fs::metadata(path).map_err(|e| EvalError::io(path, e))?.len())
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        if self.writer.take().is_some() {
            let _ = std::fs::remove_file(&self.partial);
        }
    }
}
