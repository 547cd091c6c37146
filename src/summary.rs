//! The summary of a run (the keys of the command line's `--json` line) and the running
//! totals it is made from.

use serde::Serialize;
use sph_core::StepStats;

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
    /// PCISPH, DFSPH: steps whose pressure solve stopped at its `max_iterations` with its
    /// stop test unmet (`StepStats::capped`).
    pub capped_steps: u64,
    /// DFSPH: mean iterations of the divergence-free solve per step (0 otherwise).
    pub mean_divergence_iterations: f64,
    /// Mean fluid-fluid pairs per step.
    pub mean_fluid_fluid_pairs: f64,
    /// Mean fluid-boundary pairs per step.
    pub mean_fluid_boundary_pairs: f64,
    /// Mean active boundary particles per step.
    pub mean_active_boundary: f64,
    /// Mean fluid-body pair evaluations per step inside the pressure solves (strong
    /// coupling's share of the iteration; 0 under weak coupling or without bodies).
    pub mean_body_pair_evaluations: f64,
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
    capped: u64,
    ff: f64,
    fb: f64,
    active: f64,
    body_pairs: f64,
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
        self.capped += s.capped as u64;
        self.ff += s.fluid_fluid_pairs as f64;
        self.fb += s.fluid_boundary_pairs as f64;
        self.active += s.active_boundary as f64;
        self.body_pairs += s.body_pair_evaluations as f64;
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
        out.capped_steps = self.capped;
        out.mean_fluid_fluid_pairs = self.ff / n;
        out.mean_fluid_boundary_pairs = self.fb / n;
        out.mean_active_boundary = self.active / n;
        out.mean_body_pair_evaluations = self.body_pairs / n;
        out.max_density_error = self.max_err;
        out.mean_density_error = self.mean_err / n;
        out.mean_near_wall_density_error = self.near_wall / n;
        out.escaped_particles = self.escaped;
        out.penetrating_particles = self.penetrating;
        out.final_kinetic_energy = self.last.kinetic_energy;
    }
}
