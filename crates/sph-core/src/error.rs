//! Errors for everything a user can cause. The library never panics on user input.

use thiserror::Error;

/// An error from building or stepping a simulation.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SphError {
    /// A parameter is outside its valid range (NaN, non-positive, ...).
    #[error("invalid parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        /// Parameter name as it appears in scenes and the builder.
        name: &'static str,
        /// The offending value, formatted.
        value: String,
        /// What the valid range is.
        reason: String,
    },
    /// The scene holds no fluid particle.
    #[error("the scene has no fluid particles (every fluid block is empty or absent)")]
    EmptyFluid,
    /// The scene would need more memory than allowed.
    #[error(
        "the scene needs about {needed_mib} MiB ({fluid} fluid + {boundary} boundary particles), \
         more than the {limit_mib} MiB available"
    )]
    OutOfMemory {
        /// Estimated requirement in MiB.
        needed_mib: u64,
        /// Limit in MiB.
        limit_mib: u64,
        /// Fluid particle count.
        fluid: usize,
        /// Boundary particle count.
        boundary: usize,
    },
    /// The state became non-finite: the run stops instead of writing garbage.
    #[error("non-finite {quantity} of fluid particle {particle} at step {step}")]
    NonFinite {
        /// Step index at which it was detected.
        step: u64,
        /// Particle id (stable across reordering).
        particle: u32,
        /// Which field (position, velocity, density, ...).
        quantity: &'static str,
    },
    /// The blow-up guard: a density error beyond
    /// [`SolverParams::density_error_limit`](crate::SolverParams::density_error_limit).
    #[error("density error {density_error:.5} of fluid particle {particle} at step {step} exceeds the limit {limit} (density_error_limit)")]
    DensityLimit {
        /// Step index at which it was detected.
        step: u64,
        /// Particle id (stable across reordering).
        particle: u32,
        /// Its `ρ/ρ0 − 1`.
        density_error: f64,
        /// The limit.
        limit: f64,
    },
    /// The blow-up guard: a fluid particle left the domain (the containers' walls plus two
    /// support radii; open tops and periodic axes are unbounded), i.e. it leaked through a
    /// wall or was flung out by a blown-up state.
    #[error("fluid particle {particle} left the domain at step {step}: position {position:?}")]
    Escaped {
        /// Step index at which it was detected.
        step: u64,
        /// Particle id (stable across reordering).
        particle: u32,
        /// Its position.
        position: Vec<f64>,
    },
    /// The blow-up guard: the mechanical energy of a scene that nothing drives (fluid and
    /// bodies, kinetic plus potential above the domain's floor) rose to more than twice its
    /// start; physics lets it only fall, so the method put the energy in.
    #[error("the mechanical energy reached {energy:.4e} J (per metre of depth in 2D) at step {step}, more than twice the {start:.4e} the scene started with, though nothing drives it: the solve blew up (see docs/known-gaps.md; for bodies resting on walls give DFSPH peak_eta or norm = \"max\")")]
    EnergyGain {
        /// Step index at which it was detected.
        step: u64,
        /// The mechanical energy after the step (J, or J/m in 2D).
        energy: f64,
        /// The mechanical energy at the start (or since the state was last set).
        start: f64,
    },
    /// The step size came out zero, negative or non-finite (a non-finite or huge speed or
    /// acceleration): the run stops instead of integrating with it.
    #[error("step size {dt} at step {step} is not finite and positive (CFL bound {cfl}, viscous bound {viscous}, force bound {force})")]
    TimeStep {
        /// Step index.
        step: u64,
        /// The step size.
        dt: f64,
        /// The CFL bound (30).
        cfl: f64,
        /// The viscous bound (31).
        viscous: f64,
        /// The PCISPH force bound.
        force: f64,
    },
    /// Particle counts exceed the index type.
    #[error("{count} particles exceed the supported maximum of {max}")]
    TooManyParticles {
        /// Requested count.
        count: usize,
        /// Supported maximum.
        max: usize,
    },
}

impl SphError {
    /// An [`SphError::InvalidParameter`].
    pub fn param(
        name: &'static str,
        value: impl std::fmt::Display,
        reason: impl Into<String>,
    ) -> Self {
        SphError::InvalidParameter {
            name,
            value: value.to_string(),
            reason: reason.into(),
        }
    }
}
