//! # sph-core
//!
//! Smoothed Particle Hydrodynamics with single-layer boundary particles whose mass is
//! volume-corrected, after Hrytsyshyn & Trushevskyy, *Improved boundary sampling techniques
//! for SPH with rigid body coupling* (2025). Equation numbers in the docs are that paper's.
//!
//! One source serves 2D and 3D (`const D: usize` over nalgebra's [`SVector`]) and both
//! `f32` and `f64` (any [`Real`]). The crate knows no file format, no rigid-body engine and
//! no Python: scenes are built in code with [`SimulationBuilder`], stepped with
//! [`Simulation::step`], and read back through slices of particle fields.
//!
//! ```
//! use sph_core::{SimulationBuilder, SolverKind, BoundaryModel};
//! let mut sim = SimulationBuilder::<f64, 2>::new(0.02, 1000.0)
//!     .solver(SolverKind::Wcsph)
//!     .sound_speed(20.0)
//!     .boundary_model(BoundaryModel::Single)
//!     .fluid_block([0.0, 0.0].into(), [0.2, 0.2].into())
//!     .container([0.0, 0.0].into(), [0.4, 0.4].into(), false)
//!     .build()
//!     .unwrap();
//! let stats = sim.step().unwrap();
//! assert!(stats.dt > 0.0);
//! assert_eq!(sim.fluid().len(), 100);
//! ```

pub mod boundary;
pub mod budget;
pub mod builder;
pub mod continuity;
pub mod dfsph;
pub mod diagnostics;
pub mod error;
pub mod fluid;
pub mod forces;
pub mod grid;
pub mod kernel;
pub mod lanes;
pub mod neighbors;
pub mod params;
pub mod pcisph;
pub mod periodic;
pub mod pressure_solve;
pub mod rigid;
pub mod sampling;
pub mod simulation;
pub mod state;
pub mod stats;
pub mod timestep;
pub mod wall_pressure;
pub mod wcsph;

pub use boundary::{BoundaryModel, BoundaryParticles, BoundarySetInfo};
pub use builder::SimulationBuilder;
pub use continuity::DensityForm;
pub use error::SphError;
pub use fluid::FluidParticles;
pub use forces::PressureGradient;
pub use kernel::CubicSpline;
pub use nalgebra::SVector;
pub use params::{DensityNorm, PressureIteration, SolverKind, SolverParams};
pub use periodic::Periodic;
pub use rigid::{RigidBody, RigidContact};
pub use simulation::Simulation;
pub use state::SimulationState;
pub use stats::StepStats;
pub use wall_pressure::BoundaryPressure;

/// Floating-point type the solver runs in: `f32` or `f64`.
pub trait Real:
    nalgebra::RealField + lanes::Lanes + Copy + Default + Send + Sync + std::fmt::Debug + 'static
{
    /// Size of the type in bytes (for memory estimates).
    const BYTES: usize;
}
impl Real for f32 {
    const BYTES: usize = 4;
}
impl Real for f64 {
    const BYTES: usize = 8;
}

/// Converts an `f64` constant to the working precision.
#[inline(always)]
pub fn real<T: Real>(x: f64) -> T {
    nalgebra::convert(x)
}

/// Converts a working-precision value to `f64` (for statistics and output).
#[inline(always)]
pub fn to_f64<T: Real>(x: T) -> f64 {
    nalgebra::try_convert(x).unwrap_or(f64::NAN)
}

/// A point or vector in `D` dimensions.
pub type Vector<T, const D: usize> = SVector<T, D>;

/// `v` in three dimensions, in f64 (2D: `z = 0`).
pub(crate) fn lift<T: Real, const D: usize>(v: &Vector<T, D>) -> nalgebra::Vector3<f64> {
    let mut o = nalgebra::Vector3::zeros();
    for a in 0..D.min(3) {
        o[a] = to_f64(v[a]);
    }
    o
}
