//! The paper's point (Section 5): a single layer whose mass is volume-corrected (eqs. 4, 13,
//! 14) contributes to the fluid density (eq. 15) independently of how densely the wall is
//! sampled; an uncorrected layer does not, and a multi-layer wall fills the support.

use splashdown::core::{BoundaryModel, SimulationBuilder, Vector};

const D_SPACING: f64 = 0.01;
const RHO0: f64 = 1000.0;

/// Density of the central fluid particle at distance `gap` above a flat wall at y = 0 sampled
/// at `wall_spacing`, with `layers` layers (spacing d) below it.
fn density_above_wall(
    model: BoundaryModel,
    smoothing_ratio: f64,
    wall_spacing: f64,
    layers: usize,
    gap: f64,
) -> f64 {
    let d = D_SPACING;
    let width = 1.0;
    let fluid: Vec<_> = (0..8)
        .flat_map(|k| {
            let n = (width / d) as i64;
            (-n / 2..=n / 2).map(move |i| {
                (
                    Vector::<f64, 2>::new(i as f64 * d, gap + k as f64 * d),
                    Vector::zeros(),
                )
            })
        })
        .collect();
    let n_wall = (1.2 * width / wall_spacing) as i64;
    let wall: Vec<_> = (0..layers)
        .flat_map(|l| {
            (-n_wall / 2..=n_wall / 2)
                .map(move |i| Vector::<f64, 2>::new(i as f64 * wall_spacing, -(l as f64) * d))
        })
        .collect();
    let mut b = SimulationBuilder::<f64, 2>::new(d, RHO0)
        .boundary_model(model)
        .fluid_particles(fluid)
        .static_boundary("wall", wall);
    b.params_mut().smoothing_ratio = smoothing_ratio;
    let sim = b.build().unwrap();
    let f = sim.fluid();
    let i = (0..f.len())
        .min_by(|&a, &b| {
            let da = f.positions[a][0].abs() + f.positions[a][1];
            let db = f.positions[b][0].abs() + f.positions[b][1];
            da.partial_cmp(&db).unwrap()
        })
        .unwrap();
    assert!(f.positions[i][0].abs() < 1e-12 && (f.positions[i][1] - gap).abs() < 1e-12);
    f.densities[i] / RHO0
}

#[test]
fn corrected_single_layer_is_independent_of_wall_sampling() {
    let d = D_SPACING;
    for h in [1.0, 1.3] {
        let rho: Vec<f64> = [1.0, 0.75, 0.5]
            .iter()
            .map(|s| density_above_wall(BoundaryModel::Single, h, s * d, 1, d))
            .collect();
        let spread = (rho.iter().cloned().fold(f64::MIN, f64::max)
            - rho.iter().cloned().fold(f64::MAX, f64::min))
            / rho[0];
        println!(
            "single, h = {h} d: rho/rho0 at distance d for wall spacing d, 0.75d, 0.5d: {rho:?}"
        );
        // The paper's claim: the corrected wall does not depend on its sampling density.
        assert!(spread < 0.01, "spread {spread}");
        // And it over-reads at distance d by the amount computed by hand for the cubic
        // spline: +7.5% at h = d, +19% at h = 1.3 d (so fluid rests further out, see rest_gap).
        let expected = if h == 1.0 { 1.075 } else { 1.19 };
        assert!(
            (rho[0] - expected).abs() < 0.01,
            "rho {} vs {expected}",
            rho[0]
        );
    }
}

#[test]
fn uncorrected_single_layer_depends_on_sampling_and_is_deficient() {
    let d = D_SPACING;
    let coarse = density_above_wall(BoundaryModel::SingleUncorrected, 1.0, d, 1, d);
    let fine = density_above_wall(BoundaryModel::SingleUncorrected, 1.0, 0.5 * d, 1, d);
    println!("single-uncorrected, h = d: rho/rho0 {coarse} (wall at d), {fine} (wall at 0.5 d)");
    // Twice the samples, each with the full fluid mass: the wall term doubles (+16% in total).
    assert!(fine / coarse - 1.0 > 0.10, "change {}", fine / coarse - 1.0);
    // With h = 1.3 d the support (2.6 d) reaches a second layer at 2 d that is not there:
    // its share of the sum, about 1% (the multi-layer wall below reads 0.99995 with it), is
    // missing. The lattice interior reads 1.0000 within 1e-4, so 0.5% is a clear margin.
    let wide = density_above_wall(BoundaryModel::SingleUncorrected, 1.3, d, 1, d);
    println!("single-uncorrected, h = 1.3 d: rho/rho0 {wide}");
    assert!(wide < 0.995, "rho/rho0 {wide}");
}

#[test]
fn multi_layer_fills_the_support() {
    let d = D_SPACING;
    // Two layers fill the support 2h = 2d (three for h = 1.3 d): the first fluid row then
    // sees a continued lattice and reads the interior density (lattice sum within 0.1%).
    for (h, layers) in [(1.0, 2), (1.3, 3)] {
        let rho = density_above_wall(BoundaryModel::Multi, h, d, layers, d);
        println!("multi, h = {h} d: rho/rho0 = {rho}");
        assert!((rho - 1.0).abs() < 0.01, "rho/rho0 {rho}");
    }
}
