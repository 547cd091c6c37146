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

/// Reads a two-column CSV with `#` comments and a header line.
pub fn read_csv2(file: &str) -> Vec<(f64, f64)> {
    let text = std::fs::read_to_string(data_path(file)).expect("reference data present");
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .skip(1)
        .map(|l| {
            let mut it = l
                .split(',')
                .map(|v| v.trim().parse::<f64>().expect("number"));
            (it.next().unwrap(), it.next().unwrap())
        })
        .collect()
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
