//! # splashdown
//!
//! Fast, accurate SPH fluids with single-layer, volume-corrected boundary particles
//! (Hrytsyshyn & Trushevskyy 2025), in WCSPH and PCISPH, 2D and 3D, `f32` and `f64`.
//!
//! This crate re-exports the solver ([`core`], the `sph-core` crate) and the rigid-body
//! coupling ([`coupling`], the `sph-coupling` crate, with rapier), reads scene files
//! ([`Scene`]) and runs them ([`run()`]). A scene can be built in code as well:
//!
//! ```
//! use splashdown::core::{SimulationBuilder, SolverKind};
//! let mut sim = SimulationBuilder::<f64, 2>::new(0.02, 1000.0)
//!     .solver(SolverKind::pcisph(0.01))
//!     .fluid_block([0.0, 0.0].into(), [0.2, 0.4].into())
//!     .container([0.0, 0.0].into(), [0.6, 0.6].into(), false)
//!     .build()?;
//! for _ in 0..10 {
//!     sim.step()?;
//! }
//! let heights: Vec<f64> = sim.fluid().positions.iter().map(|x| x[1]).collect();
//! assert!(heights.iter().all(|&y| y > 0.0));
//! println!("max density error {:.4}", sim.stats().max_density_error);
//! # Ok::<(), splashdown::core::SphError>(())
//! ```

pub mod bodies;
pub mod run;
pub mod scene;
pub mod simulation;
pub mod study;

pub use run::{run, RunError, RunOptions, Summary};
pub use scene::{Scene, SceneError};
pub use simulation::{BodyReport, Field, SceneSimulation, Span};
pub use sph_core as core;
pub use sph_coupling as coupling;
pub use sph_mcap as mcap;
