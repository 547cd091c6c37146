//! A scene's simulation behind one type, whatever its dimension, precision and bodies: what
//! the command line runs and the Python package steps. Particle fields cross this edge as
//! `f64`, one row per particle in particle-id order (stable across the solver's internal
//! Z-order reorderings), rows of `dimension` components for vectors.

use crate::error::RunError;
use crate::fluid_state::{Field, FluidState};
use crate::scene::{Precision, Scene, SceneError};
use crate::stepper::{BodyReport, Stepper};
use crate::summary::{Accumulator, Summary};
use sph_core::{SphError, StepStats};
use sph_mcap::{LogReader, LogWriter};
use std::path::Path;
use std::time::{Duration, Instant};

/// An open MCAP log and what was last written to it.
struct Recording {
    writer: LogWriter,
    /// Step of the last frame and of the last checkpoint.
    frame_step: Option<u64>,
    checkpoint_step: Option<u64>,
}

/// The simulation of a [`Scene`] in its dimension and precision, coupled with its bodies
/// if it has any, optionally recording to an MCAP log, and summarising its steps.
pub struct SceneSimulation {
    inner: Box<dyn Stepper>,
    scene: Scene,
    recording: Option<Recording>,
    acc: Accumulator,
    wall: Duration,
    start: (u64, f64),
    nan_detected: bool,
    /// The mechanical energy the scene started with (or held when its state or a body's
    /// motion was last set), where nothing drives it: the energy guard's reference.
    start_energy: Option<f64>,
}

impl std::fmt::Debug for SceneSimulation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "SceneSimulation {{ scene: {:?}, fluid: {}, steps: {} }}",
            self.scene.name,
            self.state().fluid_len(),
            self.steps()
        )
    }
}

/// A stepper behind the one type [`SceneSimulation`] holds.
fn boxed(s: impl Stepper + 'static) -> Box<dyn Stepper> {
    Box::new(s)
}

impl SceneSimulation {
    /// The fluid's state.
    fn state(&self) -> &dyn FluidState {
        self.inner.fluid_state()
    }

    /// Builds the scene (checking it once, see [`Scene::build`]).
    pub fn new(scene: &Scene) -> Result<Self, SceneError> {
        use Precision::{F32, F64};
        let coupled = !scene.body.is_empty();
        let inner = match (scene.dimension, scene.precision, coupled) {
            (2, F32, false) => boxed(scene.build::<f32, 2>()?),
            (2, F64, false) => boxed(scene.build::<f64, 2>()?),
            (2, F32, true) => boxed(scene.build_coupled_2d::<f32>()?),
            (2, F64, true) => boxed(scene.build_coupled_2d::<f64>()?),
            (_, F32, false) => boxed(scene.build::<f32, 3>()?),
            (_, F64, false) => boxed(scene.build::<f64, 3>()?),
            (_, F32, true) => boxed(scene.build_coupled_3d::<f32>()?),
            (_, F64, true) => boxed(scene.build_coupled_3d::<f64>()?),
        };
        let start_energy = inner.mechanical_energy();
        Ok(SceneSimulation {
            inner,
            scene: scene.clone(),
            recording: None,
            acc: Accumulator::default(),
            wall: Duration::ZERO,
            start: (0, 0.0),
            nan_detected: false,
            start_energy,
        })
    }

    /// The energy guard: in a scene that nothing drives the mechanical energy (fluid and
    /// bodies, kinetic plus potential above the domain's floor) can only fall, so a rise to
    /// twice its start is a blown-up solve. The margin is the start itself: a solve that
    /// releases the compression it holds gives back a few percent of it
    /// (tests/suite/energy.rs), a blown-up one orders of magnitude (`paper_tank` under
    /// DFSPH's mean norm alone: 40 MJ/m from 11 kJ/m).
    fn energy_gain(&self) -> Option<SphError> {
        let start = self.start_energy.filter(|e| *e > 0.0)?;
        let energy = self.inner.mechanical_energy()?;
        (energy > 2.0 * start).then(|| SphError::EnergyGain {
            step: self.steps().saturating_sub(1),
            energy,
            start,
        })
    }

    /// The scene and last checkpoint a log was written from, to continue it.
    pub fn resume_point(log: impl AsRef<Path>) -> Result<(Scene, Vec<u8>), RunError> {
        Self::resume_point_in(&LogReader::open(&log)?)
    }

    /// [`Self::resume_point`] of a log already read.
    pub fn resume_point_in(reader: &LogReader) -> Result<(Scene, Vec<u8>), RunError> {
        let (_, text) = reader.metadata()?;
        let scene =
            serde_json::from_str::<Scene>(&text).map_err(|e| sph_mcap::LogError::Content {
                path: reader.path().to_string(),
                message: format!("scene metadata: {e}"),
            })?;
        Ok((scene, reader.last_checkpoint()?))
    }

    /// The scene of a log, built and restored to the log's last checkpoint.
    pub fn resume(log: impl AsRef<Path>) -> Result<Self, RunError> {
        let (scene, checkpoint) = Self::resume_point(log)?;
        let mut sim = SceneSimulation::new(&scene)?;
        sim.restore(&checkpoint)?;
        Ok(sim)
    }

    /// Encodes the current state as a checkpoint, the bytes [`Self::restore`] takes (and
    /// the log's `/checkpoint` messages hold).
    pub fn checkpoint(&mut self) -> Vec<u8> {
        self.inner.checkpoint()
    }

    /// Restores an encoded checkpoint; the summary counts from there.
    pub fn restore(&mut self, checkpoint: &[u8]) -> Result<(), RunError> {
        self.inner
            .restore(checkpoint)
            .map_err(|message| RunError::Resume { message })?;
        self.start = (self.steps(), self.time());
        self.acc = Accumulator::default();
        self.wall = Duration::ZERO;
        self.start_energy = self.inner.mechanical_energy();
        Ok(())
    }

    /// Starts logging to `path` with the scene's `[output]` settings, or with `output` in
    /// their place: the scene as metadata, the body shapes, and a frame (and checkpoint)
    /// now and whenever due after a step. A log already open is finished first.
    pub fn record(
        &mut self,
        path: impl AsRef<Path>,
        output: Option<crate::scene::OutputConfig>,
    ) -> Result<(), RunError> {
        self.stop_recording()?;
        if let Some(o) = output {
            let mut scene = self.scene.clone();
            scene.output = o;
            scene.log_options()?;
            self.scene = scene;
        }
        let scene_json = serde_json::to_string(&self.scene).map_err(|e| RunError::Resume {
            message: e.to_string(),
        })?;
        let writer = LogWriter::create(
            path,
            self.scene.log_options()?,
            &scene_json,
            env!("CARGO_PKG_VERSION"),
        )?;
        writer.shapes(self.state().time(), &self.inner.shapes());
        self.recording = Some(Recording {
            writer,
            frame_step: None,
            checkpoint_step: None,
        });
        self.write_log_or_stop(false)
    }

    /// Ends the log, if one is open: a last frame and checkpoint of the current state
    /// (unless this step's are written already), then the file's index.
    pub fn stop_recording(&mut self) -> Result<(), RunError> {
        self.write_log_or_stop(true)?;
        match self.recording.take() {
            Some(r) => Ok(r.writer.finish()?),
            None => Ok(()),
        }
    }

    /// True while a log is open.
    pub fn is_recording(&self) -> bool {
        self.recording.is_some()
    }

    /// [`Self::write_log`]; a log that cannot be written (a full disk, a file-size limit)
    /// is abandoned, so the error comes back once and the simulation steps on unlogged:
    /// its state is intact, to be checkpointed or recorded elsewhere. The file keeps every
    /// chunk completed before the failure.
    fn write_log_or_stop(&mut self, last: bool) -> Result<(), RunError> {
        let written = self.write_log(last);
        if written.is_err() {
            if let Some(r) = self.recording.take() {
                // The index cannot be written either; the file reads as a killed run's.
                let _ = r.writer.finish();
            }
        }
        written
    }

    fn write_log(&mut self, last: bool) -> Result<(), RunError> {
        let (t, step) = (self.state().time(), self.state().steps());
        let Some(r) = self.recording.as_mut() else {
            return Ok(());
        };
        if r.frame_step != Some(step) && (last || r.writer.frame_due(t)) {
            self.inner
                .fluid_state()
                .frame(&mut r.writer, &self.inner.poses())?;
            r.frame_step = Some(step);
        }
        if r.checkpoint_step != Some(step) && (last || r.writer.checkpoint_due(t)) {
            let bytes = self.inner.checkpoint();
            r.writer.checkpoint(t, &bytes)?;
            r.checkpoint_step = Some(step);
        }
        Ok(())
    }

    /// Advances one step (logging it when recording). A step that fails ends the log as a
    /// valid file holding every frame before it, and comes back as [`RunError::BlowUp`].
    pub fn step(&mut self) -> Result<&StepStats, RunError> {
        let started = Instant::now();
        let outcome = match self.inner.advance() {
            Ok(s) => {
                self.acc.add(s);
                if let Some(r) = &self.recording {
                    r.writer.stats(s);
                }
                self.energy_gain().map_or(Ok(()), Err)
            }
            Err(source) => Err(source),
        };
        match outcome {
            Ok(()) => {}
            Err(source) => {
                if let Some(r) = self.recording.take() {
                    r.writer.finish()?;
                }
                self.nan_detected = matches!(source, SphError::NonFinite { .. });
                self.wall += started.elapsed();
                return Err(RunError::BlowUp {
                    source,
                    summary: Box::new(self.summary()),
                });
            }
        }
        self.write_log_or_stop(false)?;
        self.wall += started.elapsed();
        Ok(self.acc.last())
    }

    /// Steps while `more(self)` holds (asked before every step), the whole loop on a worker
    /// of the thread pool: the step's parallel loops then start on that worker rather than
    /// each waking one from outside. Results are the same as stepping one at a time; on
    /// the 2-core VM a 121-particle tank runs 3x faster on one thread and 1.6x on two, a
    /// 20,000-particle one as fast (docs/results.md, "Small scenes").
    pub fn step_while(
        &mut self,
        mut more: impl FnMut(&SceneSimulation) -> bool + Send,
    ) -> Result<(), RunError> {
        rayon::scope(|_| {
            while more(self) {
                self.step()?;
            }
            Ok(())
        })
    }

    /// The scene it was built from.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// 2 or 3.
    pub fn dimension(&self) -> usize {
        self.scene.dimension
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.state().time()
    }

    /// Steps taken (counting those before a restored checkpoint).
    pub fn steps(&self) -> u64 {
        self.state().steps()
    }

    /// Number of fluid particles.
    pub fn fluid_len(&self) -> usize {
        self.state().fluid_len()
    }

    /// Number of boundary particles (walls and bodies).
    pub fn boundary_len(&self) -> usize {
        self.state().boundary_len()
    }

    /// Statistics of the last step (all zero before the first).
    pub fn stats(&self) -> &StepStats {
        self.acc.last()
    }

    /// Particle ids, ascending: the row order of [`Self::field`].
    pub fn ids(&self) -> Vec<u32> {
        self.state().ids()
    }

    /// A fluid field, flattened: `fluid_len` rows (of `dimension` values for vectors).
    pub fn field(&self, field: Field) -> Vec<f64> {
        self.state().field(field)
    }

    /// The mechanical energy of fluid and dynamic bodies, kinetic plus potential above the
    /// domain's floor (J, or J/m in 2D), which the energy guard follows; `None` where
    /// something drives the scene ([`crate::stepper::Stepper::mechanical_energy`]).
    pub fn mechanical_energy(&self) -> Option<f64> {
        self.inner.mechanical_energy()
    }

    /// Boundary particles' positions and the fluid's reaction forces on them (eq. 24; zero
    /// on inactive particles), flattened in rows of `dimension`, in boundary storage order
    /// (containers first, then bodies; fixed for the run). Summed over a wall they give the
    /// load the fluid puts on it.
    pub fn boundary_loads(&self) -> (Vec<f64>, Vec<f64>) {
        self.state().boundary_loads()
    }

    /// Replaces positions or velocities (rows in id order); refused unless every value is
    /// finite and there is one row per particle. New positions re-evaluate densities.
    pub fn set_field(&mut self, field: Field, values: &[f64]) -> Result<(), SphError> {
        self.inner.fluid_state_mut().set_field(field, values)?;
        // The state set is the energy guard's new start.
        self.start_energy = self.inner.mechanical_energy();
        Ok(())
    }

    /// The bodies, in scene order.
    pub fn bodies(&self) -> Vec<BodyReport> {
        self.inner.bodies()
    }

    /// Prescribes the velocities of kinematic body `body` (scene order) from the next step
    /// on, replacing any path: `linear` of `dimension` values, `angular` one value in 2D,
    /// three in 3D.
    pub fn set_motion(
        &mut self,
        body: usize,
        linear: &[f64],
        angular: &[f64],
    ) -> Result<(), SceneError> {
        self.inner
            .set_motion(body, linear, angular)
            .map_err(|m| self.scene.invalid(format!("body[{body}]"), m))?;
        self.start_energy = self.inner.mechanical_energy();
        Ok(())
    }

    /// The summary of the steps since the build (or the restored checkpoint): the keys of
    /// the command line's `--json` line.
    pub fn summary(&self) -> Summary {
        let (solver, boundary) = self.state().names();
        let mut s = Summary {
            scene: self.scene.name.clone(),
            dimension: self.scene.dimension,
            precision: crate::scene::name_of(&self.scene.precision),
            solver: solver.into(),
            boundary: boundary.into(),
            threads: rayon::current_num_threads(),
            fluid_particles: self.fluid_len(),
            boundary_particles: self.boundary_len(),
            nan_detected: self.nan_detected,
            ..Default::default()
        };
        self.acc.finish(&mut s);
        s.sim_time = self.time() - self.start.1;
        s.wall_time_s = self.wall.as_secs_f64();
        s.ns_per_particle_step =
            s.wall_time_s * 1e9 / (s.steps.max(1) as f64 * s.fluid_particles.max(1) as f64);
        s.wall_time_per_sim_second = if s.sim_time > 0.0 {
            s.wall_time_s / s.sim_time
        } else {
            0.0
        };
        s
    }

    /// Steps and simulated time at the start of the summary (build or restore).
    pub fn start(&self) -> (u64, f64) {
        self.start
    }
}

impl Drop for SceneSimulation {
    /// A log still open is closed as a valid file (errors cannot be reported here; call
    /// [`SceneSimulation::stop_recording`] to see them).
    fn drop(&mut self) {
        let _ = self.stop_recording();
    }
}
