//! Running a scene to its end and summarising the run (the CLI's `--json` contract).

use crate::scene::{Scene, SceneError};
use serde::Serialize;
use sph_core::{Real, Simulation, SphError, StepStats};
use std::time::Instant;

/// How long to run and what to show.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Steps to take (overrides the scene).
    pub steps: Option<u64>,
    /// Simulated time to reach (overrides the scene).
    pub time: Option<f64>,
    /// Draw a progress bar on stderr.
    pub progress: bool,
}

/// The summary of a run: the keys of the CLI's JSON line.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct Summary {
    /// Scene name.
    pub scene: String,
    /// 2 or 3.
    pub dimension: usize,
    /// `f32` or `f64`.
    pub precision: String,
    /// `wcsph` or `pcisph`.
    pub solver: String,
    /// Boundary model name.
    pub boundary: String,
    /// Rayon threads.
    pub threads: usize,
    /// Fluid particles.
    pub fluid_particles: usize,
    /// Boundary particles.
    pub boundary_particles: usize,
    /// Steps taken.
    pub steps: u64,
    /// Simulated time (s).
    pub sim_time: f64,
    /// Wall-clock time of the stepping loop (s).
    pub wall_time_s: f64,
    /// Wall time per fluid particle per step (ns).
    pub ns_per_particle_step: f64,
    /// Wall time per simulated second (s).
    pub wall_time_per_sim_second: f64,
    /// Mean Δt (s).
    pub mean_dt: f64,
    /// Mean pressure iterations per step.
    pub mean_iterations: f64,
    /// Mean fluid-fluid pairs per step.
    pub mean_fluid_fluid_pairs: f64,
    /// Mean fluid-boundary pairs per step.
    pub mean_fluid_boundary_pairs: f64,
    /// Mean active boundary particles per step.
    pub mean_active_boundary: f64,
    /// Max over steps of the max density error.
    pub max_density_error: f64,
    /// Mean over steps of the mean density error.
    pub mean_density_error: f64,
    /// Mean over steps of the signed mean density deviation of fluid particles next to a
    /// boundary (negative: deficiency; see `StepStats::near_wall_density_error`).
    pub mean_near_wall_density_error: f64,
    /// Max over steps of escaped fluid particles.
    pub escaped_particles: usize,
    /// Max over steps of fluid particles behind a wall.
    pub penetrating_particles: usize,
    /// True if the run stopped on a non-finite state.
    pub nan_detected: bool,
    /// Final kinetic energy.
    pub final_kinetic_energy: f64,
}

/// Accumulates per-step statistics into a [`Summary`].
#[derive(Clone, Debug, Default)]
pub struct Accumulator {
    n: u64,
    dt: f64,
    iterations: f64,
    ff: f64,
    fb: f64,
    active: f64,
    max_err: f64,
    mean_err: f64,
    near_wall: f64,
    escaped: usize,
    penetrating: usize,
    last: StepStats,
}

impl Accumulator {
    /// Adds one step.
    pub fn add(&mut self, s: &StepStats) {
        self.n += 1;
        self.dt += s.dt;
        self.iterations += s.iterations as f64;
        self.ff += s.fluid_fluid_pairs as f64;
        self.fb += s.fluid_boundary_pairs as f64;
        self.active += s.active_boundary as f64;
        self.max_err = self.max_err.max(s.max_density_error);
        self.mean_err += s.mean_density_error;
        self.near_wall += s.near_wall_density_error;
        self.escaped = self.escaped.max(s.escaped_particles);
        self.penetrating = self.penetrating.max(s.penetrating_particles);
        self.last = s.clone();
    }

    /// Fills the averaged fields of `out`.
    pub fn finish(&self, out: &mut Summary) {
        let n = self.n.max(1) as f64;
        out.steps = self.n;
        out.mean_dt = self.dt / n;
        out.mean_iterations = self.iterations / n;
        out.mean_fluid_fluid_pairs = self.ff / n;
        out.mean_fluid_boundary_pairs = self.fb / n;
        out.mean_active_boundary = self.active / n;
        out.max_density_error = self.max_err;
        out.mean_density_error = self.mean_err / n;
        out.mean_near_wall_density_error = self.near_wall / n;
        out.escaped_particles = self.escaped;
        out.penetrating_particles = self.penetrating;
        out.final_kinetic_energy = self.last.kinetic_energy;
    }
}

/// Errors of a run.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The scene is invalid.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// Neither steps nor an end time were given.
    #[error("no duration: give --steps or --time, or set run.steps / run.end_time in the scene")]
    NoDuration,
    /// The simulation blew up; the summary up to that step is attached.
    #[error("run stopped: {source}")]
    BlowUp {
        /// Cause.
        source: SphError,
        /// Summary of the steps before.
        summary: Box<Summary>,
    },
}

/// Something that steps a fluid: a plain simulation or one coupled with rigid bodies.
pub trait Stepper<T: Real, const D: usize> {
    /// Advances one step.
    fn advance(&mut self) -> Result<&StepStats, SphError>;
    /// The fluid simulation.
    fn simulation(&self) -> &Simulation<T, D>;
}

impl<T: Real, const D: usize> Stepper<T, D> for Simulation<T, D> {
    fn advance(&mut self) -> Result<&StepStats, SphError> {
        self.step()
    }
    fn simulation(&self) -> &Simulation<T, D> {
        self
    }
}

impl<T: Real, W: sph_coupling::RigidWorld<D>, const D: usize> Stepper<T, D> for sph_coupling::Coupled<T, W, D> {
    fn advance(&mut self) -> Result<&StepStats, SphError> {
        match self.step() {
            Ok(s) => Ok(&s.fluid),
            Err(sph_coupling::CouplingError::Fluid(e)) => Err(e),
            Err(e) => Err(SphError::param("body", e, "the coupling failed")),
        }
    }
    fn simulation(&self) -> &Simulation<T, D> {
        self.fluid()
    }
}

/// Runs `scene` in its dimension and precision, with its bodies coupled if it has any.
pub fn run(scene: &Scene, opts: &RunOptions) -> Result<Summary, RunError> {
    scene.check()?;
    let coupled = !scene.body.is_empty();
    match (scene.dimension, scene.precision.as_str(), coupled) {
        (2, "f32", false) => run_in(scene, opts, scene.build::<f32, 2>()?),
        (2, _, false) => run_in(scene, opts, scene.build::<f64, 2>()?),
        (3, "f32", false) => run_in(scene, opts, scene.build::<f32, 3>()?),
        (3, _, false) => run_in(scene, opts, scene.build::<f64, 3>()?),
        (2, "f32", true) => run_in(scene, opts, scene.build_coupled_2d::<f32>()?),
        (2, _, true) => run_in(scene, opts, scene.build_coupled_2d::<f64>()?),
        (3, "f32", true) => run_in(scene, opts, scene.build_coupled_3d::<f32>()?),
        (_, _, _) => run_in(scene, opts, scene.build_coupled_3d::<f64>()?),
    }
}

fn run_in<T: Real, const D: usize, S: Stepper<T, D>>(scene: &Scene, opts: &RunOptions, mut stepper: S) -> Result<Summary, RunError> {
    let steps = opts.steps.or(if opts.time.is_some() { None } else { scene.run.steps });
    let end_time = opts.time.or(scene.run.end_time);
    if steps.is_none() && end_time.is_none() {
        return Err(RunError::NoDuration);
    }
    let sim = stepper.simulation();
    let mut summary = Summary {
        scene: scene.name.clone(),
        dimension: D,
        precision: scene.precision.clone(),
        solver: sim.params().solver.name().into(),
        boundary: sim.params().boundary_model.name().into(),
        threads: rayon::current_num_threads(),
        fluid_particles: sim.fluid().len(),
        boundary_particles: sim.boundary().len(),
        ..Default::default()
    };
    let bar = opts.progress.then(|| {
        let (len, unit) = match steps {
            Some(n) => (n, "steps"),
            None => ((end_time.unwrap_or(0.0) * 1000.0).ceil() as u64, "ms"),
        };
        let b = indicatif::ProgressBar::new(len);
        b.set_style(
            indicatif::ProgressStyle::with_template(&format!("{{bar:40}} {{pos}}/{{len}} {unit} {{elapsed_precise}} eta {{eta}} {{msg}}"))
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    });
    let mut acc = Accumulator::default();
    let start = Instant::now();
    let done = |sim: &Simulation<T, D>| match steps {
        Some(n) => sim.steps() >= n,
        None => sim.time() >= end_time.unwrap_or(0.0) - 1e-12,
    };
    while !done(stepper.simulation()) {
        match stepper.advance() {
            Ok(s) => acc.add(s),
            Err(source) => {
                acc.finish(&mut summary);
                summary.nan_detected = matches!(source, SphError::NonFinite { .. });
                summary.wall_time_s = start.elapsed().as_secs_f64();
                return Err(RunError::BlowUp { source, summary: Box::new(summary) });
            }
        }
        if let Some(b) = &bar {
            let sim = stepper.simulation();
            b.set_position(if steps.is_some() { sim.steps() } else { (sim.time() * 1000.0) as u64 });
        }
    }
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    acc.finish(&mut summary);
    summary.sim_time = stepper.simulation().time();
    summary.wall_time_s = start.elapsed().as_secs_f64();
    summary.ns_per_particle_step = summary.wall_time_s * 1e9 / (summary.steps.max(1) as f64 * summary.fluid_particles as f64);
    summary.wall_time_per_sim_second = if summary.sim_time > 0.0 { summary.wall_time_s / summary.sim_time } else { 0.0 };
    Ok(summary)
}
