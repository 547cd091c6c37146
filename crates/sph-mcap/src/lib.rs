//! # sph-mcap
//!
//! Runs logged to MCAP, so Foxglove opens them with no set-up and a run can be inspected,
//! replayed and resumed. Written with the `foxglove` crate (no async runtime), read back with
//! `mcap`. Log time is simulation time in nanoseconds.
//!
//! | topic | schema | what |
//! | --- | --- | --- |
//! | `/fluid/particles` | `foxglove.PointCloud` | fields `x, y, (z), vx, vy, (vz), density, pressure` in the run's precision, then the particle `id` (u32) |
//! | `/bodies` | `foxglove.FrameTransforms` | one transform `world → body name` per body |
//! | `/bodies/shapes` | `foxglove.SceneUpdate` | each body's boundary samples as spheres, locked to its frame (once) |
//! | `/stats` | JSON (`jsonschema`) | the per-step statistics, every step |
//! | `/checkpoint` | `splashdown.checkpoint.v1` | lossless state for resuming (see [`checkpoint`]) |
//!
//! The scene (as JSON) and the program version are in the metadata record `splashdown`.
//! Frames and checkpoints are flushed as written, each closing its chunk, so a killed run
//! keeps everything but the chunk it was writing.

pub mod checkpoint;
pub mod export;
pub mod plot;
pub mod reader;
pub mod render;
pub mod writer;

pub use checkpoint::{BodyCheckpoint, Checkpoint};
pub use reader::{Frame, LogInfo, LogReader};
pub use writer::{BodyPose, BodyShape, Compression, LogOptions, LogWriter};

/// Topic of the fluid point clouds.
pub const PARTICLES: &str = "/fluid/particles";
/// Topic of the body poses.
pub const BODIES: &str = "/bodies";
/// Topic of the body shapes.
pub const SHAPES: &str = "/bodies/shapes";
/// Topic of the per-step statistics.
pub const STATS: &str = "/stats";
/// Topic of the checkpoints.
pub const CHECKPOINT: &str = "/checkpoint";
/// Message encoding of checkpoints.
pub const CHECKPOINT_ENCODING: &str = "splashdown.checkpoint.v1";
/// Name of the metadata record holding the scene and version.
pub const METADATA: &str = "splashdown";

/// An error reading or writing a log.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    /// The file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// File.
        path: String,
        /// Cause.
        source: std::io::Error,
    },
    /// Not a valid MCAP file, or one damaged beyond its first records.
    #[error("{path}: not a readable MCAP file: {message}")]
    NotMcap {
        /// File.
        path: String,
        /// The reader's message.
        message: String,
    },
    /// A valid MCAP file that lacks what a splashdown log holds.
    #[error("{path}: {message}")]
    Content {
        /// File.
        path: String,
        /// What is missing or wrong.
        message: String,
    },
    /// The writer failed.
    #[error("{path}: writing the log failed: {message}")]
    Write {
        /// File.
        path: String,
        /// The writer's message.
        message: String,
    },
}

/// The statistics of a step as the JSON object of the `/stats` topic: one key per
/// [`StepStats`](sph_core::StepStats) field, serialised from its definition.
pub fn stats_json(s: &sph_core::StepStats) -> serde_json::Value {
    // Serialising a struct of numbers into a `Value` cannot fail (only maps with non-string
    // keys can); non-finite numbers become null.
    serde_json::to_value(s).unwrap_or_default()
}
