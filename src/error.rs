//! What can stop a run.

use crate::scene::SceneError;
use crate::summary::Summary;
use sph_core::SphError;

/// Errors of a run.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The scene is invalid.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// Neither steps nor an end time were given.
    #[error("no duration: give --steps or --time, or set run.steps / run.end_time in the scene")]
    NoDuration,
    /// The duration asked for is not one.
    #[error("invalid duration: {0}")]
    BadDuration(String),
    /// The log could not be written or read.
    #[error(transparent)]
    Log(#[from] sph_mcap::LogError),
    /// A checkpoint does not fit the scene.
    #[error("cannot resume: {message}")]
    Resume {
        /// What does not fit.
        message: String,
    },
    /// The simulation blew up; the summary up to that step is attached.
    #[error("run stopped: {source}")]
    BlowUp {
        /// Cause.
        source: SphError,
        /// Summary of the steps before.
        summary: Box<Summary>,
    },
}
