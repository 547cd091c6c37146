//! Reading logs back: metadata, point-cloud frames, statistics, checkpoints. Damaged files
//! (a killed run) are read up to their last complete chunk.

use crate::{LogError, BODIES, CHECKPOINT, METADATA, PARTICLES, STATS};
use foxglove::messages::PointCloud;
use foxglove::Decode;
use mcap::io::MessageReader;
use mcap::read::{LinearReader, Options};
use mcap::records::Record;
use mcap::sans_io::LinearReaderOptions;
use std::collections::BTreeMap;
use std::path::Path;

/// One fluid frame, fields as `f64` (exact for `f32` logs).
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Simulated time (s).
    pub time: f64,
    /// Field name → values per particle (`x`, `y`, `z`, `vx`, ..., `density`, `pressure`).
    pub fields: BTreeMap<String, Vec<f64>>,
}

impl Frame {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.fields.values().next().map_or(0, Vec::len)
    }

    /// True without particles.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Summary of a log for `splashdown info`.
#[derive(Clone, Debug, PartialEq)]
pub struct LogInfo {
    /// Program version that wrote it.
    pub version: String,
    /// Simulated time of the last message (s).
    pub duration: f64,
    /// Fluid frames.
    pub frames: usize,
    /// Particles in the last frame.
    pub particles: usize,
    /// Bodies in the last `/bodies` message.
    pub bodies: usize,
    /// Messages per topic.
    pub topics: BTreeMap<String, usize>,
    /// File size (bytes).
    pub size: u64,
    /// True if the file ends early (a killed run): everything up to the last full chunk is read.
    pub truncated: bool,
}

/// An MCAP log held in memory.
pub struct LogReader {
    path: String,
    buf: Vec<u8>,
}

impl LogReader {
    /// Reads the file at `path`; fails if it is not MCAP at all.
    pub fn open(path: impl AsRef<Path>) -> Result<Self, LogError> {
        let p = path.as_ref().display().to_string();
        let buf = std::fs::read(path.as_ref()).map_err(|source| LogError::Io {
            path: p.clone(),
            source,
        })?;
        Self::from_bytes(p, buf)
    }

    /// A log already in memory; `name` labels its errors. Fails if it is not MCAP at all.
    pub fn from_bytes(name: impl Into<String>, buf: Vec<u8>) -> Result<Self, LogError> {
        let p = name.into();
        if !buf.starts_with(mcap::MAGIC) {
            return Err(LogError::NotMcap {
                path: p,
                message: "it does not start with the MCAP magic bytes".into(),
            });
        }
        LinearReader::new_with_options(&buf, Options::IgnoreEndMagic.into()).map_err(|e| {
            LogError::NotMcap {
                path: p.clone(),
                message: e.to_string(),
            }
        })?;
        Ok(LogReader { path: p, buf })
    }

    /// The path (or name) the log was read from.
    pub fn path(&self) -> &str {
        &self.path
    }

    fn content(&self, message: impl Into<String>) -> LogError {
        LogError::Content {
            path: self.path.clone(),
            message: message.into(),
        }
    }

    /// Calls `f(topic, log_time_ns, data)` for every readable message; returns true if the
    /// file ended early (damaged or still being written).
    ///
    /// Record lengths come from the file, so they are bounded before anything is allocated
    /// for them: by 256 times the file's size (LZ4 expands at most 255-fold) and by the
    /// memory available. A damaged length ends the reading there, as a truncation does.
    pub fn for_each_message(&self, mut f: impl FnMut(&str, u64, &[u8])) -> Result<bool, LogError> {
        let available = sph_core::budget::available_memory()
            .map_or(usize::MAX, |m| usize::try_from(m / 2).unwrap_or(usize::MAX));
        let limit = self
            .buf
            .len()
            .saturating_mul(256)
            .max(1 << 20)
            .min(available);
        let options = LinearReaderOptions::default()
            .with_skip_end_magic(true)
            .with_record_length_limit(limit);
        for m in MessageReader::new_with_options(self.buf.as_slice(), options) {
            match m {
                Ok(m) => f(&m.channel.topic, m.log_time, &m.data),
                Err(_) => return Ok(true),
            }
        }
        Ok(!self.buf.ends_with(mcap::MAGIC))
    }

    /// The `splashdown` metadata record: `(version, scene JSON)`.
    pub fn metadata(&self) -> Result<(String, String), LogError> {
        let reader = LinearReader::new_with_options(&self.buf, Options::IgnoreEndMagic.into())
            .map_err(|e| LogError::NotMcap {
                path: self.path.clone(),
                message: e.to_string(),
            })?;
        for r in reader {
            let Ok(r) = r else {
                return Err(self.content(format!(
                    "the file ends early (truncated) before its `{METADATA}` metadata record"
                )));
            };
            if let Record::Metadata(m) = r {
                if m.name == METADATA {
                    let get = |k: &str| {
                        m.metadata.get(k).cloned().ok_or_else(|| {
                            self.content(format!("metadata `{METADATA}` lacks `{k}`"))
                        })
                    };
                    return Ok((get("version")?, get("scene")?));
                }
            }
        }
        Err(self.content(format!(
            "no `{METADATA}` metadata record: not a splashdown log"
        )))
    }

    /// Summary for `splashdown info`.
    pub fn info(&self) -> Result<LogInfo, LogError> {
        let (version, _) = self.metadata()?;
        let mut topics = BTreeMap::new();
        let (mut duration, mut particles, mut bodies, mut frames) = (0u64, 0usize, 0usize, 0usize);
        let mut last_cloud: Option<Vec<u8>> = None;
        let truncated = self.for_each_message(|topic, t, data| {
            *topics.entry(topic.to_string()).or_insert(0) += 1;
            duration = duration.max(t);
            if topic == PARTICLES {
                frames += 1;
                last_cloud = Some(data.to_vec());
            } else if topic == BODIES {
                bodies = foxglove::messages::FrameTransforms::decode(data)
                    .map(|m| m.transforms.len())
                    .unwrap_or(0);
            }
        })?;
        if let Some(data) = last_cloud {
            let cloud = PointCloud::decode(data.as_slice())
                .map_err(|e| self.content(format!("{PARTICLES}: {e}")))?;
            particles = cloud.data.len() / (cloud.point_stride.max(1) as usize);
        }
        if frames == 0 {
            return Err(self.content(format!("no `{PARTICLES}` frames")));
        }
        let size = self.buf.len() as u64;
        Ok(LogInfo {
            version,
            duration: duration as f64 * 1e-9,
            frames,
            particles,
            bodies,
            topics,
            size,
            truncated,
        })
    }

    /// All fluid frames.
    pub fn frames(&self) -> Result<Vec<Frame>, LogError> {
        let mut out = Vec::new();
        let mut err = None;
        self.for_each_message(|topic, t, data| {
            if topic != PARTICLES || err.is_some() {
                return;
            }
            match decode_cloud(data) {
                Ok(fields) => out.push(Frame {
                    time: t as f64 * 1e-9,
                    fields,
                }),
                Err(e) => err = Some(e),
            }
        })?;
        if let Some(e) = err {
            return Err(self.content(format!("{PARTICLES}: {e}")));
        }
        if out.is_empty() {
            return Err(self.content(format!("no `{PARTICLES}` frames")));
        }
        Ok(out)
    }

    /// All `/stats` messages, decoded.
    pub fn stats(&self) -> Result<Vec<serde_json::Value>, LogError> {
        let mut out = Vec::new();
        self.for_each_message(|topic, _, data| {
            if topic == STATS {
                if let Ok(v) = serde_json::from_slice(data) {
                    out.push(v);
                }
            }
        })?;
        Ok(out)
    }

    /// The last complete checkpoint's bytes.
    pub fn last_checkpoint(&self) -> Result<Vec<u8>, LogError> {
        let mut last = None;
        self.for_each_message(|topic, _, data| {
            if topic == CHECKPOINT {
                last = Some(data.to_vec());
            }
        })?;
        last.ok_or_else(|| {
            self.content(format!(
                "no `{CHECKPOINT}` message: the log cannot be resumed"
            ))
        })
    }
}

/// Decodes a `foxglove.PointCloud` with float (and `u32` id) fields into named columns.
fn decode_cloud(data: &[u8]) -> Result<BTreeMap<String, Vec<f64>>, String> {
    let cloud = PointCloud::decode(data).map_err(|e| e.to_string())?;
    let stride = cloud.point_stride as usize;
    if stride == 0 || cloud.data.len() % stride != 0 {
        return Err(format!(
            "point stride {stride} does not divide {} bytes",
            cloud.data.len()
        ));
    }
    let n = cloud.data.len() / stride;
    let mut out = BTreeMap::new();
    for f in &cloud.fields {
        // foxglove NumericType: 5 UINT32, 7 FLOAT32, 8 FLOAT64.
        let size = match f.r#type {
            5 | 7 => 4,
            8 => 8,
            t => {
                return Err(format!(
                    "field `{}` has numeric type {t}, not UINT32/FLOAT32/FLOAT64",
                    f.name
                ))
            }
        };
        let kind = f.r#type;
        let off = f.offset as usize;
        if off + size > stride {
            return Err(format!(
                "field `{}` at offset {off} overruns the stride {stride}",
                f.name
            ));
        }
        let col = (0..n)
            .map(|i| {
                let b = &cloud.data[i * stride + off..i * stride + off + size];
                match kind {
                    8 => f64::from_le_bytes(b.try_into().expect("8 bytes")),
                    7 => f32::from_le_bytes(b.try_into().expect("4 bytes")) as f64,
                    _ => u32::from_le_bytes(b.try_into().expect("4 bytes")) as f64,
                }
            })
            .collect();
        out.insert(f.name.clone(), col);
    }
    Ok(out)
}
