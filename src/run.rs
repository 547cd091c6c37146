//! Running a scene to its end and summarising the run (the CLI's `--json` contract).

use crate::scene::{Scene, SceneError};
use crate::simulation::{SceneSimulation, Span};
use serde::Serialize;
use sph_core::{to_f64, Real, Simulation, SphError, StepStats};
use sph_mcap::{BodyCheckpoint, BodyPose, BodyShape};

/// How long to run and what to show.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Steps to take (overrides the scene).
    pub steps: Option<u64>,
    /// Simulated time to reach (overrides the scene).
    pub time: Option<f64>,
    /// Draw a progress bar on stderr.
    pub progress: bool,
    /// Write an MCAP log here (overrides the scene's `output.path`).
    pub out: Option<std::path::PathBuf>,
    /// Resume from the last checkpoint of this log instead of the scene's initial state.
    pub resume: Option<Vec<u8>>,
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
    /// Mean pressure iterations per step (DFSPH: of the constant-density solve).
    pub mean_iterations: f64,
    /// DFSPH: mean iterations of the divergence-free solve per step (0 otherwise).
    pub mean_divergence_iterations: f64,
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
    divergence_iterations: f64,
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
        self.divergence_iterations += s.divergence_iterations as f64;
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

    /// The last step's statistics.
    pub fn last(&self) -> &StepStats {
        &self.last
    }

    /// Fills the averaged fields of `out`.
    pub fn finish(&self, out: &mut Summary) {
        let n = self.n.max(1) as f64;
        out.steps = self.n;
        out.mean_dt = self.dt / n;
        out.mean_iterations = self.iterations / n;
        out.mean_divergence_iterations = self.divergence_iterations / n;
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

/// Something that steps a fluid: a plain simulation or one coupled with rigid bodies.
pub trait Stepper<T: Real, const D: usize> {
    /// Advances one step.
    fn advance(&mut self) -> Result<&StepStats, SphError>;
    /// The fluid simulation.
    fn simulation(&self) -> &Simulation<T, D>;
    /// The fluid simulation, to set particle fields.
    fn simulation_mut(&mut self) -> &mut Simulation<T, D>;
    /// The bodies' states and last loads.
    fn bodies(&self) -> Vec<crate::simulation::BodyReport> {
        Vec::new()
    }
    /// Prescribes the velocities of a kinematic body.
    fn set_motion(&mut self, body: usize, _linear: &[f64], _angular: &[f64]) -> Result<(), String> {
        Err(format!(
            "no such body: the scene has none (asked for body {body})"
        ))
    }
    /// Body poses for a log frame.
    fn poses(&self) -> Vec<BodyPose> {
        Vec::new()
    }
    /// Body shapes for the log.
    fn shapes(&self) -> Vec<BodyShape> {
        Vec::new()
    }
    /// A checkpoint, encoded (the next step rebuilds its lists, as a resumed run will).
    fn checkpoint(&mut self) -> Vec<u8>;
    /// Restores an encoded checkpoint.
    fn restore(&mut self, bytes: &[u8]) -> Result<(), String>;
}

impl<T: Real, const D: usize> Stepper<T, D> for Simulation<T, D> {
    fn advance(&mut self) -> Result<&StepStats, SphError> {
        self.step()
    }
    fn simulation(&self) -> &Simulation<T, D> {
        self
    }
    fn simulation_mut(&mut self) -> &mut Simulation<T, D> {
        self
    }
    fn checkpoint(&mut self) -> Vec<u8> {
        let state = Simulation::checkpoint(self);
        sph_mcap::checkpoint::encode(&state, &[])
    }
    fn restore(&mut self, bytes: &[u8]) -> Result<(), String> {
        let c = sph_mcap::checkpoint::decode::<T, D>(bytes)?;
        if !c.bodies.is_empty() {
            return Err(format!(
                "checkpoint has {} bodies, the scene none",
                c.bodies.len()
            ));
        }
        Simulation::restore(self, &c.state).map_err(|e| e.to_string())
    }
}

/// A body pose as a log frame wants it: translation and quaternion in 3D.
fn pose_of<const D: usize>(name: &str, s: &sph_coupling::BodyState<D>) -> BodyPose {
    let mut m = nalgebra::Matrix3::<f64>::identity();
    for r in 0..D {
        for c in 0..D {
            m[(r, c)] = s.rotation[(r, c)];
        }
    }
    let q = nalgebra::UnitQuaternion::from_rotation_matrix(
        &nalgebra::Rotation3::from_matrix_unchecked(m),
    );
    let t = sph_coupling::world::lift(&s.translation);
    BodyPose {
        name: name.into(),
        translation: [t.x, t.y, t.z],
        rotation: [q.i, q.j, q.k, q.w],
    }
}

impl<T: Real, W: sph_coupling::RigidWorld<D>, const D: usize> Stepper<T, D>
    for sph_coupling::Coupled<T, W, D>
{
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
    fn simulation_mut(&mut self) -> &mut Simulation<T, D> {
        self.fluid_mut()
    }
    fn bodies(&self) -> Vec<crate::simulation::BodyReport> {
        let angular = |w: &nalgebra::Vector3<f64>| {
            if D == 2 {
                vec![w.z]
            } else {
                w.iter().copied().collect()
            }
        };
        self.bodies()
            .iter()
            .map(|b| {
                let s = self.world().state(b.handle);
                let rotation = if D == 2 {
                    vec![s.rotation[(1, 0)].atan2(s.rotation[(0, 0)])]
                } else {
                    let m = nalgebra::Matrix3::from_fn(|r, c| s.rotation[(r, c)]);
                    nalgebra::Rotation3::from_matrix_unchecked(m)
                        .scaled_axis()
                        .iter()
                        .copied()
                        .collect()
                };
                crate::simulation::BodyReport {
                    name: b.name.clone(),
                    kind: b.kind.name(),
                    position: s.translation.iter().copied().collect(),
                    rotation,
                    linear_velocity: s.linear_velocity.iter().copied().collect(),
                    angular_velocity: angular(&s.angular_velocity),
                    force: b.force.iter().copied().collect(),
                    torque: angular(&b.torque),
                    penetrating: b.penetrating,
                }
            })
            .collect()
    }
    fn set_motion(&mut self, body: usize, linear: &[f64], angular: &[f64]) -> Result<(), String> {
        let spin = if D == 2 { 1 } else { 3 };
        if linear.len() != D || angular.len() != spin {
            return Err(format!(
                "linear_velocity needs {D} components and angular_velocity {spin}, got {} and {}",
                linear.len(),
                angular.len()
            ));
        }
        let mut w = nalgebra::Vector3::zeros();
        if D == 2 {
            w.z = angular[0];
        } else {
            w.copy_from_slice(angular);
        }
        let motion = sph_coupling::Motion {
            linear_velocity: nalgebra::SVector::<f64, D>::from_fn(|a, _| linear[a]),
            angular_velocity: w,
            path: Vec::new(),
        };
        self.set_motion(body, motion).map_err(|e| e.to_string())
    }
    fn poses(&self) -> Vec<BodyPose> {
        self.bodies()
            .iter()
            .map(|b| pose_of(&b.name, &self.world().state(b.handle)))
            .collect()
    }
    fn shapes(&self) -> Vec<BodyShape> {
        let size = to_f64(self.fluid().params().spacing);
        self.bodies()
            .iter()
            .map(|b| {
                let samples = b
                    .local_samples
                    .iter()
                    .map(|p| sph_coupling::world::lift(p).into())
                    .collect();
                BodyShape {
                    name: b.name.clone(),
                    samples,
                    size,
                }
            })
            .collect()
    }
    fn checkpoint(&mut self) -> Vec<u8> {
        let bodies: Vec<BodyCheckpoint> = self
            .bodies()
            .iter()
            .map(|b| {
                let s = self.world().state(b.handle);
                BodyCheckpoint {
                    name: b.name.clone(),
                    translation: s.translation.iter().copied().collect(),
                    rotation: s.rotation.transpose().iter().copied().collect(),
                    linear_velocity: s.linear_velocity.iter().copied().collect(),
                    angular_velocity: s.angular_velocity.iter().copied().collect(),
                }
            })
            .collect();
        let state = self.fluid_mut().checkpoint();
        sph_mcap::checkpoint::encode(&state, &bodies)
    }
    fn restore(&mut self, bytes: &[u8]) -> Result<(), String> {
        let c = sph_mcap::checkpoint::decode::<T, D>(bytes)?;
        if c.bodies.len() != self.bodies().len() {
            return Err(format!(
                "checkpoint has {} bodies, the scene {}",
                c.bodies.len(),
                self.bodies().len()
            ));
        }
        // Every body is checked before any is moved: a refused checkpoint changes nothing.
        for (k, bc) in c.bodies.iter().enumerate() {
            let b = &self.bodies()[k];
            if bc.name != b.name {
                return Err(format!(
                    "checkpoint body {k} (`{}`) does not match the scene's `{}`",
                    bc.name, b.name
                ));
            }
            for (field, values, n) in [
                ("translation", &bc.translation, D),
                ("rotation", &bc.rotation, D * D),
                ("linear_velocity", &bc.linear_velocity, D),
                ("angular_velocity", &bc.angular_velocity, 3),
            ] {
                if values.len() != n {
                    return Err(format!(
                        "checkpoint body {k} (`{}`): {field} has {} values, expected {n}",
                        bc.name,
                        values.len()
                    ));
                }
                if values.iter().any(|x| !x.is_finite()) {
                    return Err(format!(
                        "checkpoint body {k} (`{}`): {field} {values:?} is not finite",
                        bc.name
                    ));
                }
            }
            // A rotation within f32 round-off of orthonormal (rapier stores f32 poses), the
            // 2D one embedded in 3D.
            let r = nalgebra::Matrix3::<f64>::from_fn(|r, col| match (r < D, col < D) {
                (true, true) => bc.rotation[r * D + col],
                _ => f64::from(u8::from(r == col)),
            });
            let off = (r.transpose() * r - nalgebra::Matrix3::identity()).amax();
            let det = r.determinant();
            if off > 1e-4 || det < 0.0 {
                return Err(format!(
                    "checkpoint body {k} (`{}`): rotation is not a rotation matrix \
                     (|RᵀR − I| = {off:.2e}, det {det:.3})",
                    bc.name
                ));
            }
        }
        for (k, bc) in c.bodies.iter().enumerate() {
            let handle = self.bodies()[k].handle;
            let mut s = self.world().state(handle);
            s.translation = nalgebra::SVector::<f64, D>::from_fn(|a, _| bc.translation[a]);
            s.rotation = nalgebra::SMatrix::<f64, D, D>::from_fn(|r, col| bc.rotation[r * D + col]);
            s.linear_velocity = nalgebra::SVector::<f64, D>::from_fn(|a, _| bc.linear_velocity[a]);
            s.angular_velocity = nalgebra::Vector3::from_fn(|a, _| bc.angular_velocity[a]);
            self.world_mut().set_state(handle, &s);
        }
        self.fluid_mut()
            .restore(&c.state)
            .map_err(|e| e.to_string())
    }
}

/// Runs `scene` in its dimension and precision, with its bodies coupled if it has any, for
/// the duration of `opts` (or the scene's), logging if asked; returns the summary.
pub fn run(scene: &Scene, opts: &RunOptions) -> Result<Summary, RunError> {
    scene.check()?;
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
    let bar = opts.progress.then(|| {
        let unit = if matches!(span, Span::Steps(_)) {
            "steps"
        } else {
            "ms"
        };
        let b = indicatif::ProgressBar::new(span.progress(&sim, start).1);
        b.set_style(
            indicatif::ProgressStyle::with_template(&format!(
                "{{bar:40}} {{pos}}/{{len}} {unit} {{elapsed_precise}} eta {{eta}} {{msg}}"
            ))
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    });
    while !span.reached(&sim, start) {
        sim.step()?;
        if let Some(b) = &bar {
            b.set_position(span.progress(&sim, start).0);
        }
    }
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    sim.stop_recording()?;
    Ok(sim.summary())
}
