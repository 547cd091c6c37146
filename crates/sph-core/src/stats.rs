//! Per-step statistics, always computed (they cost one reduction over the particles).

/// What one step did and the state it left.
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct StepStats {
    /// Index of the step (0 for the first).
    pub step: u64,
    /// Simulation time after the step (s).
    pub time: f64,
    /// Step size `Δt` (s).
    pub dt: f64,
    /// Pressure iterations (PCISPH, DFSPH's constant-density solve; 1 for WCSPH).
    pub iterations: u32,
    /// PCISPH, DFSPH: predicted density error at the last iteration, in the stop criterion's norm
    /// (`pcisph.norm`: max or mean; 0 for WCSPH).
    pub solver_density_error: f64,
    /// PCISPH, DFSPH: a pressure solve of the step (either of DFSPH's two) stopped at its
    /// `max_iterations` with its stop test unmet, so the step went on with a density (or
    /// divergence) error above `η`.
    #[cfg_attr(feature = "serde", serde(default))]
    pub capped: bool,
    /// DFSPH: iterations of the divergence-free solve (0 for the other solvers).
    pub divergence_iterations: u32,
    /// DFSPH: the divergence-free solve's `max(Δt Dρ/Dt, 0)/ρ0` at its last iteration, in
    /// the stop criterion's norm.
    pub divergence_error: f64,
    /// Fluid-fluid pairs evaluated (ordered pairs, self excluded).
    pub fluid_fluid_pairs: usize,
    /// Fluid-boundary pairs evaluated.
    pub fluid_boundary_pairs: usize,
    /// Boundary particles with at least one fluid neighbour (eq. 26).
    pub active_boundary: usize,
    /// Strong coupling ([`crate::rigid`]): fluid-body pairs evaluated inside the pressure
    /// solves to move the bodies, summed over their updates (one per pressure pass); 0 under
    /// the weak coupling. Beside `fluid_fluid_pairs` times the passes it is the coupling's
    /// share of the iteration's work.
    #[cfg_attr(feature = "serde", serde(default))]
    pub body_pair_evaluations: usize,
    /// `max_i max(ρ_i/ρ0 − 1, 0)`, from the densities (15) at the start of the step.
    /// Only compression counts: free-surface particles lack neighbours by nature, and that
    /// deficit is not a solver error (near-wall deficiency has its own measures).
    pub max_density_error: f64,
    /// Mean over particles of `max(ρ_i/ρ0 − 1, 0)`.
    pub mean_density_error: f64,
    /// Submerged near-wall particles: fluid particles with a boundary neighbour and more
    /// fluid neighbours than half a full lattice support (so not at the free surface).
    pub near_wall_particles: usize,
    /// Mean of `ρ_i/ρ0 − 1` over the submerged near-wall particles, signed: negative where
    /// walls under-count (particle deficiency), positive where they over-count (walls
    /// sampled denser than the fluid without correction).
    pub near_wall_density_error: f64,
    /// Kinetic energy of the fluid after the step (J; J/m in 2D).
    pub kinetic_energy: f64,
    /// Linear momentum of the fluid after the step (z = 0 in 2D).
    pub linear_momentum: [f64; 3],
    /// Angular momentum of the fluid about the origin after the step (only z in 2D).
    pub angular_momentum: [f64; 3],
    /// Fluid particles outside the domain (beyond the containers by more than a support radius).
    pub escaped_particles: usize,
    /// Fluid particles behind a container wall (past its first boundary layer).
    pub penetrating_particles: usize,
}
