//! Builds a scene in code (no file), steps it, and reads particle fields and statistics.
//!
//! Run with `cargo run --release --example build_in_code`.

use splashdown::core::{BoundaryModel, SimulationBuilder, SolverKind, Vector};

fn main() -> Result<(), splashdown::core::SphError> {
    // A 0.4 m x 0.3 m water block at the left of a 1 m x 0.6 m tank: a small dam break.
    let mut sim = SimulationBuilder::<f64, 2>::new(0.01, 1000.0)
        .solver(SolverKind::pcisph(0.01))
        .boundary_model(BoundaryModel::Single)
        .sound_speed(25.0)
        .viscosity(0.05)
        .fluid_block(
            Vector::<f64, 2>::new(0.0, 0.0),
            Vector::<f64, 2>::new(0.4, 0.3),
        )
        .container(
            Vector::<f64, 2>::new(0.0, 0.0),
            Vector::<f64, 2>::new(1.0, 0.6),
            false,
        )
        .build()?;
    println!(
        "{} fluid and {} boundary particles",
        sim.fluid().len(),
        sim.boundary().len()
    );
    while sim.time() < 0.3 {
        let s = sim.step()?;
        if s.step % 50 == 0 {
            println!(
                "t = {:.3} s  dt = {:.2e} s  iterations {}  max density error {:.4}  fluid-boundary pairs {}",
                s.time, s.dt, s.iterations, s.max_density_error, s.fluid_boundary_pairs
            );
        }
    }
    let front = sim
        .fluid()
        .positions
        .iter()
        .map(|x| x[0])
        .fold(f64::MIN, f64::max);
    let mean_p = sim.fluid().pressures.iter().sum::<f64>() / sim.fluid().len() as f64;
    println!(
        "after {:.2} s the front is at x = {front:.3} m; mean pressure {mean_p:.1} Pa",
        sim.time()
    );
    Ok(())
}
