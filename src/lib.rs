//! # splashdown
//!
//! Fast, accurate SPH fluids with single-layer, volume-corrected boundary particles
//! (Hrytsyshyn & Trushevskyy 2025), in WCSPH, PCISPH and DFSPH, 2D and 3D, `f32` and `f64`.
//!
//! This crate re-exports the solver ([`core`], the `sph-core` crate), the rigid-body
//! coupling ([`coupling`], the `sph-coupling` crate, with rapier) and the logs ([`mcap`]),
//! reads scene files ([`Scene`]), builds them ([`SceneSimulation`]) and runs them
//! ([`run()`]). A scene can be built in code as well:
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
//!
//! Modules, each depending only on those above it: [`scene`] (the data of a scene file),
//! `build` (a simulation from a scene), [`fluid_state`] (a fluid's state in `f64`, id
//! order), [`stepper`] (plain or coupled stepping),
//! [`summary`], [`error`], [`simulation`] (a scene's simulation behind one type), [`mod@run`],
//! [`surfaces`] (a logged run's free surfaces as mesh files).

mod build;
pub mod error;
pub mod fluid_state;
pub mod run;
pub mod scene;
pub mod simulation;
pub mod stepper;
pub mod summary;
pub mod surfaces;

pub use error::RunError;
pub use fluid_state::Field;
pub use run::{run, RunOptions, Span};
pub use scene::{Scene, SceneError};
pub use simulation::SceneSimulation;
pub use sph_core as core;
pub use sph_coupling as coupling;
pub use sph_mcap as mcap;
pub use sph_surface as surface;
pub use stepper::BodyReport;
pub use summary::Summary;
