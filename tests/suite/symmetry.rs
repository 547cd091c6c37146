//! Pairwise symmetry: fluid-fluid pressure (28) and viscous (10) forces cancel in sum, so
//! the fluid's internal forces change neither its linear momentum (to round-off).

use splashdown::core::{SimulationBuilder, Vector};

#[test]
fn fluid_fluid_forces_sum_to_zero() {
    // A compressed block (spacing 0.9 d) with pseudo-random velocities in a closed box
    // without gravity: pressures and viscous terms are all non-zero.
    let d = 0.01;
    let mut seed = 12345u64;
    let mut rnd = move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let particles: Vec<_> = (0..40)
        .flat_map(|i| (0..40).map(move |j| (i, j)))
        .map(|(i, j)| {
            let x = Vector::<f64, 2>::new(0.05 + 0.9 * d * i as f64, 0.05 + 0.9 * d * j as f64);
            (x, Vector::<f64, 2>::new(0.0, 0.0))
        })
        .collect::<Vec<_>>()
        .into_iter()
        .map(|(x, _)| {
            (
                x + Vector::<f64, 2>::new(0.1 * d * rnd(), 0.1 * d * rnd()),
                Vector::<f64, 2>::new(rnd(), rnd()),
            )
        })
        .collect();
    let sim = SimulationBuilder::<f64, 2>::new(d, 1000.0)
        .gravity(Vector::<f64, 2>::zeros())
        .viscosity(0.5)
        .fluid_particles(particles)
        .container(
            Vector::<f64, 2>::new(0.0, 0.0),
            Vector::<f64, 2>::new(0.5, 0.5),
            false,
        )
        .build()
        .unwrap();
    let forces = sim.fluid_fluid_forces();
    let total: Vector<f64, 2> = forces.iter().sum();
    let scale: f64 = forces.iter().map(|f| f.norm()).sum();
    println!("|sum f| = {:.3e}, sum |f| = {:.3e}", total.norm(), scale);
    assert!(scale > 1.0, "forces are non-trivial");
    // Each pair contributes +f and -f computed from the same stored gradient (up to its
    // sign), so the sum is round-off: a few ulps of the largest terms, times sqrt(pairs).
    assert!(
        total.norm() < 1e-12 * scale,
        "net internal force {:e} of {:e}",
        total.norm(),
        scale
    );
}
