//! Writing a run: frames at a set interval of simulated time, statistics every step,
//! checkpoints at a set interval.

use crate::{
    LogError, BODIES, CHECKPOINT, CHECKPOINT_ENCODING, METADATA, PARTICLES, SHAPES, STATS,
};
use foxglove::messages::{
    packed_element_field::NumericType, FrameTransform, FrameTransforms, PackedElementField,
    PointCloud, Pose, Quaternion, SceneEntity, SceneUpdate, SpherePrimitive, Timestamp, Vector3,
};
use foxglove::{
    Channel, ChannelBuilder, Context, McapWriteOptions, McapWriter, McapWriterHandle,
    PartialMetadata, RawChannel, Schema,
};
use sph_core::{to_f64, Real, Simulation, StepStats};
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;
use std::sync::Arc;

/// Chunk compression.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Compression {
    /// LZ4 (the default: fast).
    #[default]
    Lz4,
    /// Zstandard (smaller, slower).
    Zstd,
    /// None.
    None,
}

/// What to log and how often.
#[derive(Clone, Debug, PartialEq)]
pub struct LogOptions {
    /// Simulated time between frames (s); the first and last states are always written.
    pub frame_interval: f64,
    /// Simulated time between checkpoints (s); the last state is always checkpointed.
    pub checkpoint_interval: f64,
    /// Chunk compression.
    pub compression: Compression,
    /// Write velocities into the point clouds.
    pub velocities: bool,
    /// Write densities and pressures into the point clouds.
    pub densities: bool,
}

impl Default for LogOptions {
    fn default() -> Self {
        LogOptions {
            frame_interval: 1.0 / 60.0,
            checkpoint_interval: 0.5,
            compression: Compression::Lz4,
            velocities: true,
            densities: true,
        }
    }
}

/// Pose of a body for the `/bodies` topic (world frame).
#[derive(Clone, Debug, PartialEq)]
pub struct BodyPose {
    /// Body name (its frame id).
    pub name: String,
    /// Origin (z = 0 in 2D).
    pub translation: [f64; 3],
    /// Orientation quaternion `[x, y, z, w]`.
    pub rotation: [f64; 4],
}

/// Shape of a body for the `/bodies/shapes` topic: its boundary samples in its own frame.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyShape {
    /// Body name (its frame id).
    pub name: String,
    /// Samples in the body frame (z = 0 in 2D).
    pub samples: Vec<[f64; 3]>,
    /// Drawn diameter of each sample (m): the spacing.
    pub size: f64,
}

/// An open log.
pub struct LogWriter {
    path: String,
    options: LogOptions,
    handle: Option<McapWriterHandle<BufWriter<File>>>,
    _context: Arc<Context>,
    particles: Channel<PointCloud>,
    bodies: Channel<FrameTransforms>,
    shapes: Channel<SceneUpdate>,
    stats: Arc<RawChannel>,
    checkpoint: Arc<RawChannel>,
    next_frame: f64,
    next_checkpoint: f64,
    frames: u64,
}

fn nanos(t: f64) -> u64 {
    (t.max(0.0) * 1e9).round() as u64
}

fn stamp(t: f64) -> Timestamp {
    let n = nanos(t);
    Timestamp::new((n / 1_000_000_000) as u32, (n % 1_000_000_000) as u32)
}

const STATS_SCHEMA: &str = r#"{"type":"object","title":"splashdown.StepStats","properties":{
"step":{"type":"integer"},"time":{"type":"number"},"dt":{"type":"number"},"iterations":{"type":"integer"},
"solver_density_error":{"type":"number"},"capped":{"type":"boolean"},"divergence_iterations":{"type":"integer"},"divergence_error":{"type":"number"},
"fluid_fluid_pairs":{"type":"integer"},"fluid_boundary_pairs":{"type":"integer"},
"active_boundary":{"type":"integer"},"body_pair_evaluations":{"type":"integer"},"max_density_error":{"type":"number"},"mean_density_error":{"type":"number"},
"near_wall_particles":{"type":"integer"},"near_wall_density_error":{"type":"number"},"kinetic_energy":{"type":"number"},
"linear_momentum":{"type":"array","items":{"type":"number"}},"angular_momentum":{"type":"array","items":{"type":"number"}},
"escaped_particles":{"type":"integer"},"penetrating_particles":{"type":"integer"}}}"#;

impl LogWriter {
    /// Creates (or replaces) the log at `path`, writing the metadata record with `scene`
    /// (JSON text) and the program `version`.
    pub fn create(
        path: impl AsRef<Path>,
        options: LogOptions,
        scene: &str,
        version: &str,
    ) -> Result<Self, LogError> {
        let p = path.as_ref().display().to_string();
        let werr = |e: foxglove::FoxgloveError| LogError::Write {
            path: p.clone(),
            message: e.to_string(),
        };
        for (key, v) in [
            ("frame_interval", options.frame_interval),
            ("checkpoint_interval", options.checkpoint_interval),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(LogError::Content {
                    path: p.clone(),
                    message: format!("{key} = {v}: must be finite and > 0"),
                });
            }
        }
        let file = File::create(path.as_ref()).map_err(|source| LogError::Io {
            path: p.clone(),
            source,
        })?;
        let compression = match options.compression {
            Compression::Lz4 => Some(mcap::Compression::Lz4),
            Compression::Zstd => Some(mcap::Compression::Zstd),
            Compression::None => None,
        };
        let context = Context::new();
        let handle = McapWriter::with_options(
            McapWriteOptions::new()
                .compression(compression)
                .chunk_size(Some(4 << 20)),
        )
        .context(&context)
        .create(BufWriter::new(file))
        .map_err(werr)?;
        let mut meta = std::collections::BTreeMap::new();
        meta.insert("version".to_string(), version.to_string());
        meta.insert("scene".to_string(), scene.to_string());
        handle.write_metadata(METADATA, meta).map_err(werr)?;
        let particles = ChannelBuilder::new(PARTICLES)
            .context(&context)
            .build::<PointCloud>();
        let bodies = ChannelBuilder::new(BODIES)
            .context(&context)
            .build::<FrameTransforms>();
        let shapes = ChannelBuilder::new(SHAPES)
            .context(&context)
            .build::<SceneUpdate>();
        let stats = ChannelBuilder::new(STATS)
            .context(&context)
            .message_encoding("json")
            .schema(Schema::new(
                "splashdown.StepStats",
                "jsonschema",
                STATS_SCHEMA.as_bytes().to_vec(),
            ))
            .build_raw()
            .map_err(werr)?;
        let checkpoint = ChannelBuilder::new(CHECKPOINT)
            .context(&context)
            .message_encoding(CHECKPOINT_ENCODING)
            .build_raw()
            .map_err(werr)?;
        Ok(LogWriter {
            path: p,
            options,
            handle: Some(handle),
            _context: context,
            particles,
            bodies,
            shapes,
            stats,
            checkpoint,
            next_frame: f64::NEG_INFINITY,
            next_checkpoint: f64::NEG_INFINITY,
            frames: 0,
        })
    }

    fn flush(&self) -> Result<(), LogError> {
        if let Some(h) = &self.handle {
            h.flush().map_err(|e| LogError::Write {
                path: self.path.clone(),
                message: e.to_string(),
            })?;
        }
        Ok(())
    }

    /// Writes the statistics of a step.
    pub fn stats(&self, s: &StepStats) {
        let json = crate::stats_json(s);
        let bytes = serde_json::to_vec(&json).expect("statistics serialise");
        self.stats
            .log_with_meta(&bytes, PartialMetadata::with_log_time(nanos(s.time)));
    }

    /// True when the frame interval has passed since the last frame.
    pub fn frame_due(&self, time: f64) -> bool {
        time >= self.next_frame - 1e-12
    }

    /// True when the checkpoint interval has passed since the last checkpoint.
    pub fn checkpoint_due(&self, time: f64) -> bool {
        time >= self.next_checkpoint - 1e-12
    }

    /// Writes the body shapes (once, at the start).
    pub fn shapes(&self, time: f64, shapes: &[BodyShape]) {
        if shapes.is_empty() {
            return;
        }
        let entities = shapes
            .iter()
            .map(|s| SceneEntity {
                timestamp: Some(stamp(time)),
                frame_id: s.name.clone(),
                id: s.name.clone(),
                frame_locked: true,
                spheres: s
                    .samples
                    .iter()
                    .map(|p| SpherePrimitive {
                        pose: Some(Pose {
                            position: Some(Vector3 {
                                x: p[0],
                                y: p[1],
                                z: p[2],
                            }),
                            orientation: Some(Quaternion {
                                x: 0.0,
                                y: 0.0,
                                z: 0.0,
                                w: 1.0,
                            }),
                        }),
                        size: Some(Vector3 {
                            x: s.size,
                            y: s.size,
                            z: s.size,
                        }),
                        color: Some(foxglove::messages::Color {
                            r: 0.6,
                            g: 0.6,
                            b: 0.6,
                            a: 1.0,
                        }),
                    })
                    .collect(),
                ..Default::default()
            })
            .collect();
        self.shapes.log_with_time(
            &SceneUpdate {
                deletions: Vec::new(),
                entities,
            },
            nanos(time),
        );
    }

    /// Writes a frame: the fluid point cloud (in the run's precision) and the body poses.
    pub fn frame<T: Real, const D: usize>(
        &mut self,
        sim: &Simulation<T, D>,
        bodies: &[BodyPose],
    ) -> Result<(), LogError> {
        let t = sim.time();
        let f = sim.fluid();
        let numeric = if T::BYTES == 4 {
            NumericType::Float32
        } else {
            NumericType::Float64
        };
        let axes = ["x", "y", "z"];
        let mut names: Vec<String> = axes[..D].iter().map(|s| s.to_string()).collect();
        if self.options.velocities {
            names.extend(axes[..D].iter().map(|a| format!("v{a}")));
        }
        if self.options.densities {
            names.extend(["density".to_string(), "pressure".to_string()]);
        }
        let mut fields: Vec<PackedElementField> = names
            .iter()
            .enumerate()
            .map(|(k, n)| PackedElementField {
                name: n.clone(),
                offset: (k * T::BYTES) as u32,
                r#type: numeric as i32,
            })
            .collect();
        // The particle id last, so readers can follow particles across frames (rows are in
        // the solver's storage order, which changes as it reorders).
        let floats = names.len() * T::BYTES;
        fields.push(PackedElementField {
            name: "id".into(),
            offset: floats as u32,
            r#type: NumericType::Uint32 as i32,
        });
        let stride = floats + 4;
        let mut data = Vec::with_capacity(f.len() * stride);
        let put = |data: &mut Vec<u8>, v: T| {
            if T::BYTES == 4 {
                data.extend_from_slice(&(to_f64(v) as f32).to_le_bytes());
            } else {
                data.extend_from_slice(&to_f64(v).to_le_bytes());
            }
        };
        for i in 0..f.len() {
            f.positions[i].iter().for_each(|&c| put(&mut data, c));
            if self.options.velocities {
                f.velocities[i].iter().for_each(|&c| put(&mut data, c));
            }
            if self.options.densities {
                put(&mut data, f.densities[i]);
                put(&mut data, f.pressures[i]);
            }
            data.extend_from_slice(&f.ids[i].to_le_bytes());
        }
        let cloud = PointCloud {
            timestamp: Some(stamp(t)),
            frame_id: "world".into(),
            pose: Some(Pose {
                position: Some(Vector3::default()),
                orientation: Some(Quaternion {
                    x: 0.0,
                    y: 0.0,
                    z: 0.0,
                    w: 1.0,
                }),
            }),
            point_stride: stride as u32,
            fields,
            data: data.into(),
        };
        self.particles.log_with_time(&cloud, nanos(t));
        if !bodies.is_empty() {
            let transforms = bodies
                .iter()
                .map(|b| FrameTransform {
                    timestamp: Some(stamp(t)),
                    parent_frame_id: "world".into(),
                    child_frame_id: b.name.clone(),
                    translation: Some(Vector3 {
                        x: b.translation[0],
                        y: b.translation[1],
                        z: b.translation[2],
                    }),
                    rotation: Some(Quaternion {
                        x: b.rotation[0],
                        y: b.rotation[1],
                        z: b.rotation[2],
                        w: b.rotation[3],
                    }),
                })
                .collect();
            self.bodies
                .log_with_time(&FrameTransforms { transforms }, nanos(t));
        }
        self.frames += 1;
        self.next_frame = t + self.options.frame_interval;
        self.flush()
    }

    /// Writes a checkpoint (encoded by [`crate::checkpoint::encode`]) at time `t`.
    pub fn checkpoint(&mut self, t: f64, bytes: &[u8]) -> Result<(), LogError> {
        self.checkpoint
            .log_with_meta(bytes, PartialMetadata::with_log_time(nanos(t)));
        self.next_checkpoint = t + self.options.checkpoint_interval;
        self.flush()
    }

    /// Frames written so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// Finishes the file (summary and footer).
    pub fn finish(mut self) -> Result<(), LogError> {
        if let Some(h) = self.handle.take() {
            h.close().map_err(|e| LogError::Write {
                path: self.path.clone(),
                message: e.to_string(),
            })?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    /// The `/stats` schema names exactly the keys the messages carry: a field added to
    /// `StepStats` without its schema entry fails here.
    #[test]
    fn stats_schema_matches_the_messages() {
        let schema: serde_json::Value = serde_json::from_str(super::STATS_SCHEMA).unwrap();
        let mut documented: Vec<&String> =
            schema["properties"].as_object().unwrap().keys().collect();
        let message = crate::stats_json(&sph_core::StepStats::default());
        let mut sent: Vec<&String> = message.as_object().unwrap().keys().collect();
        documented.sort();
        sent.sort();
        assert_eq!(documented, sent);
    }
}
