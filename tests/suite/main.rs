//! The integration tests of splashdown, in one test binary (one link against rapier instead
//! of one per file). `cargo test --test suite hydrostatic::` runs one module.
//!
//! Physics is tested against physics: exact solutions and hydrostatics (`hydrostatic`,
//! `wall_pressure`, `flat_wall`, `kernel`, `symmetry`), experiments (`dam_break`), Archimedes
//! and conservation laws (`bodies`, `strong_coupling`, `floating_stability`), the study's
//! quick mode (`study`), energy budgets (`energy`), numerical stability (`stability`); bad input and damaged files
//! get errors, never panics (`bad_input`, `logs`).

mod common;

mod bad_input;
mod bodies;
mod dam_break;
mod energy;
mod flat_wall;
mod floating_stability;
mod hydrostatic;
mod kernel;
mod logs;
mod stability;
mod strong_coupling;
mod study;
mod surface;
mod symmetry;
mod wall_pressure;
