//! Running a scene to its end: how long ([`Span`]), with what output ([`RunOptions`]), and
//! the loop ([`run`]).

use crate::error::RunError;
use crate::scene::Scene;
use crate::simulation::SceneSimulation;
use crate::summary::Summary;

/// How long to run and what to show.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Steps to take (overrides the scene).
    pub steps: Option<u64>,
    /// Simulated time to reach (overrides the scene).
    pub time: Option<f64>,
    /// Write an MCAP log here (overrides the scene's `output.path`).
    pub out: Option<std::path::PathBuf>,
    /// Resume from the last checkpoint of this log instead of the scene's initial state.
    pub resume: Option<Vec<u8>>,
}

/// How long to step: a number of steps or a span of simulated time, counted from a start
/// state (the build's, or a restored checkpoint's).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Span {
    /// This many steps.
    Steps(u64),
    /// This much simulated time (s).
    Time(f64),
}

impl Span {
    /// The span asked for (`steps` or `time`, at most one), or else the scene's `[run]`
    /// table (`steps` before `end_time`).
    pub fn resolve(steps: Option<u64>, time: Option<f64>, scene: &Scene) -> Result<Span, RunError> {
        let span = match (steps, time) {
            (Some(_), Some(_)) => {
                return Err(RunError::BadDuration(
                    "give a number of steps or a time, not both".into(),
                ))
            }
            (Some(n), None) => Span::Steps(n),
            (None, Some(t)) => Span::Time(t),
            (None, None) => match (scene.run.steps, scene.run.end_time) {
                (Some(n), _) => Span::Steps(n),
                (None, Some(t)) => Span::Time(t),
                (None, None) => return Err(RunError::NoDuration),
            },
        };
        if let Span::Time(t) = span {
            if !(t.is_finite() && t > 0.0) {
                return Err(RunError::BadDuration(format!(
                    "time {t} must be finite and > 0"
                )));
            }
        }
        Ok(span)
    }

    /// True once `sim` has stepped through the span from `start` (steps, time).
    pub fn reached(&self, sim: &SceneSimulation, start: (u64, f64)) -> bool {
        match *self {
            Span::Steps(n) => sim.steps() >= start.0 + n,
            Span::Time(t) => sim.time() >= start.1 + t - 1e-12,
        }
    }

    /// Progress through the span from `start`, as (done, total) in steps or milliseconds.
    pub fn progress(&self, sim: &SceneSimulation, start: (u64, f64)) -> (u64, u64) {
        match *self {
            Span::Steps(n) => (sim.steps() - start.0, n),
            Span::Time(t) => (
                ((sim.time() - start.1) * 1000.0) as u64,
                (t * 1000.0).ceil() as u64,
            ),
        }
    }
}

/// How far a run has come: `done` of `total` steps, or milliseconds of simulated time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Progress {
    /// Steps or simulated milliseconds done.
    pub done: u64,
    /// Steps or simulated milliseconds to do.
    pub total: u64,
    /// `"steps"` or `"ms"`.
    pub unit: &'static str,
}

/// Runs `scene` in its dimension and precision, with its bodies coupled if it has any, for
/// the duration of `opts` (or the scene's), logging if asked; returns the summary.
pub fn run(scene: &Scene, opts: &RunOptions) -> Result<Summary, RunError> {
    run_with_progress(scene, opts, |_| ())
}

/// [`run`], calling `progress` before the first step and after every step (from a worker
/// of the thread pool, hence `Send`).
pub fn run_with_progress(
    scene: &Scene,
    opts: &RunOptions,
    mut progress: impl FnMut(Progress) + Send,
) -> Result<Summary, RunError> {
    let span = Span::resolve(opts.steps, opts.time, scene)?;
    let mut sim = SceneSimulation::new(scene)?;
    if let Some(bytes) = &opts.resume {
        sim.restore(bytes)?;
    }
    if let Some(path) = opts
        .out
        .clone()
        .or_else(|| scene.output.path.clone().map(Into::into))
    {
        sim.record(path, None)?;
    }
    // Durations count from the start state (the checkpoint's, when resuming).
    let start = sim.start();
    let unit = match span {
        Span::Steps(_) => "steps",
        Span::Time(_) => "ms",
    };
    let report = |sim: &SceneSimulation| {
        let (done, total) = span.progress(sim, start);
        Progress { done, total, unit }
    };
    sim.step_while(|sim| {
        progress(report(sim));
        !span.reached(sim, start)
    })?;
    sim.stop_recording()?;
    Ok(sim.summary())
}
