//! Helpers shared by the integration tests.
#![allow(dead_code)]

use splashdown::core::{Real, Simulation};
use splashdown::Scene;

/// Path of a shipped scene.
pub fn scene_path(name: &str) -> String {
    format!("{}/scenes/{name}.toml", env!("CARGO_MANIFEST_DIR"))
}

/// Loads a shipped scene.
pub fn scene(name: &str) -> Scene {
    Scene::load(scene_path(name)).expect("shipped scene loads")
}

/// Path of a reference data file (copies of the project's reference data live in
/// `tests/data`, so the suite runs from any checkout).
pub fn data_path(file: &str) -> String {
    format!("{}/tests/data/{file}", env!("CARGO_MANIFEST_DIR"))
}

/// Steps `sim` until `t`, calling `f` after each step.
pub fn run_until<T: Real, const D: usize>(
    sim: &mut Simulation<T, D>,
    t: f64,
    mut f: impl FnMut(&Simulation<T, D>),
) {
    while sim.time() < t {
        sim.step().expect("step succeeds");
        f(sim);
    }
}

/// The fastest fluid particle's speed (m/s) of a 2D scene simulation.
pub fn fastest_speed_2d(sim: &splashdown::SceneSimulation) -> f64 {
    sim.field(splashdown::Field::Velocities)
        .chunks(2)
        .map(|c| (c[0] * c[0] + c[1] * c[1]).sqrt())
        .fold(0.0, f64::max)
}
