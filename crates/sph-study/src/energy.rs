//! Energy budgets of closed tanks that nothing drives (the paper's `paper_tank`): the
//! mechanical energy of fluid and bodies can only fall (viscosity, the walls' friction and
//! the pressure solves dissipate), so any rise over its lowest value so far is energy the
//! method put in, where a mean or a final state could still look right.

use crate::Probe;
use splashdown::core::{sampling::rest_gap, CubicSpline};
use splashdown::scene::{name_of, Shape};
use splashdown::{Field, Scene, SceneSimulation};

/// Mechanical energy of the fluid and the dynamic bodies of a scene (J; J/m in 2D): kinetic
/// plus potential above the domain's floor ([`SceneSimulation::mechanical_energy`], the
/// energy guard's measure), and under WCSPH the elastic energy `Σ m e(ρ)`,
/// `e = c² (ln(ρ/ρ0) + ρ0/ρ − 1)` for `p = c² (ρ − ρ0)` (eq. 3, clamped at zero below `ρ0`).
/// `None` where something drives the scene (see the guard).
pub fn mechanical_energy(sim: &SceneSimulation, scene: &Scene) -> Option<f64> {
    let mut energy = sim.mechanical_energy()?;
    if name_of(&scene.solver) == "wcsph" {
        let m = scene.rest_density * scene.spacing.powi(scene.dimension as i32);
        let (rho0, c2) = (scene.rest_density, scene.sound_speed * scene.sound_speed);
        for rho in sim.field(Field::Densities) {
            if rho > rho0 {
                energy += m * c2 * ((rho / rho0).ln() + rho0 / rho - 1.0);
            }
        }
    }
    Some(energy)
}

/// The largest rise of a series over its lowest value before (the energy put in).
pub fn largest_rise(series: impl IntoIterator<Item = f64>) -> f64 {
    let (mut low, mut rise) = (f64::INFINITY, 0.0f64);
    for e in series {
        low = low.min(e);
        rise = rise.max(e - low);
    }
    rise
}

/// The study's `paper_tank` at its spacing: every cuboid that the scene rests on the
/// container's floor (its bottom less than a box height above it) placed where rapier holds a
/// resting solid, its face one rest gap ([`rest_gap`], 1.11 d for `single` at `h = d`) above
/// the floor's fluid face. The shipped scene places its boxes so at its own spacing; at
/// another spacing they would start inside the contact skins, and rapier would lift them
/// out without a force (energy from nowhere, which this budget measures).
pub fn rest_boxes_on_the_floor(scene: &mut Scene) {
    let Some(floor) = scene.container.first().map(|c| c.min[scene.dimension - 1]) else {
        return;
    };
    let d = scene.spacing;
    let gap = match scene.dimension {
        2 => rest_gap::<f64, 2>(
            scene.boundary,
            &CubicSpline::new(scene.smoothing_ratio * d),
            d,
            d,
        ),
        _ => rest_gap::<f64, 3>(
            scene.boundary,
            &CubicSpline::new(scene.smoothing_ratio * d),
            d,
            d,
        ),
    };
    let up = scene.dimension - 1;
    for body in &mut scene.body {
        let (Shape::Cuboid, Some(half)) = (body.shape, body.half_extents.as_ref()) else {
            continue;
        };
        let half = half[up];
        if body.position[up] - half - floor < 2.0 * half {
            body.position[up] = floor + gap + half;
        }
    }
}

/// Probe times: every 2 ms of the run (a burst that puts energy in lasts tens of them).
pub(crate) fn energy_times(scene: &Scene) -> Vec<f64> {
    let end = scene.run.end_time.unwrap_or(1.0);
    (1..=(end / 2e-3).floor() as usize)
        .map(|k| k as f64 * 2e-3)
        .collect()
}

/// The probe: the mechanical energy ([`mechanical_energy`]; NaN where something drives the
/// scene), then each cuboid's height above its start over its height.
pub(crate) fn energy_probe(sim: &SceneSimulation, scene: &Scene) -> Probe {
    let up = scene.dimension - 1;
    let mut probe = vec![mechanical_energy(sim, scene).unwrap_or(f64::NAN)];
    for (body, spec) in sim.bodies().iter().zip(&scene.body) {
        if let (Shape::Cuboid, Some(half)) = (spec.shape, spec.half_extents.as_ref()) {
            probe.push((body.position[up] - spec.position[up]) / (2.0 * half[up]));
        }
    }
    probe
}

/// The energy put in over the run ([`largest_rise`] of the probed energy) over the fluid's
/// and bodies' mechanical energy at the first probe: 0 for a method that creates none.
pub(crate) fn energy_gain(_: &SceneSimulation, _: &Scene, probes: &[Probe]) -> Result<f64, String> {
    let energy: Vec<f64> = probes.iter().filter_map(|p| p.first().copied()).collect();
    let start = *energy.first().ok_or("the energy was not sampled")?;
    if energy.iter().any(|e| !e.is_finite()) || start <= 0.0 {
        return Err("the scene's mechanical energy is not defined (something drives it)".into());
    }
    Ok(largest_rise(energy) / start)
}

/// The boxes' largest rise above their start over the run, in box heights.
pub(crate) fn box_rise(_: &SceneSimulation, _: &Scene, probes: &[Probe]) -> Result<f64, String> {
    Ok(probes
        .iter()
        .flat_map(|p| p.iter().skip(1).copied())
        .fold(0.0, f64::max))
}

#[cfg(test)]
mod tests {
    use super::largest_rise;

    /// The rise is measured from the lowest value before it, not from the start or the
    /// overall minimum.
    #[test]
    fn largest_rise_follows_the_running_minimum() {
        assert_eq!(largest_rise([5.0, 4.0, 3.0]), 0.0);
        assert_eq!(largest_rise([5.0, 2.0, 4.0, 1.0, 2.5]), 2.0);
        assert_eq!(largest_rise([1.0, 3.0, 0.0]), 2.0);
    }
}
