//! Fuzzes the checkpoint decoder and restore: any bytes, decoded as a 2D and a 3D
//! checkpoint in both precisions, give a checkpoint or an error; one that decodes is
//! restored into a small 2D scene with a body and into one without, which must accept it
//! or refuse it with a message, and then step.
//! Run: `fuzz/run.sh 600 checkpoint_decoder` (seeds: fuzz/seeds/checkpoint_decoder).
#![no_main]

use libfuzzer_sys::fuzz_target;
use splashdown::{Scene, SceneSimulation};
use std::sync::OnceLock;

const TANK: &str = r#"
dimension = 2
spacing = 0.05
sound_speed = 10.0
memory_limit_mib = 64
[[fluid]]
min = [0.0, 0.0]
max = [0.3, 0.2]
[[container]]
min = [0.0, 0.0]
max = [0.6, 0.6]
"#;

const BODY: &str = r#"
[[body]]
name = "box"
shape = "cuboid"
half_extents = [0.05, 0.05]
position = [0.45, 0.4]
density = 500.0
"#;

fn scenes() -> &'static [Scene; 2] {
    static S: OnceLock<[Scene; 2]> = OnceLock::new();
    S.get_or_init(|| {
        [
            Scene::from_toml_str(TANK, "tank.toml").expect("a valid scene"),
            Scene::from_toml_str(&format!("{TANK}{BODY}"), "body.toml").expect("a valid scene"),
        ]
    })
}

fuzz_target!(|data: &[u8]| {
    let _ = splashdown::mcap::checkpoint::decode::<f64, 3>(data);
    let _ = splashdown::mcap::checkpoint::decode::<f32, 3>(data);
    let _ = splashdown::mcap::checkpoint::decode::<f32, 2>(data);
    if splashdown::mcap::checkpoint::decode::<f64, 2>(data).is_err() {
        return;
    }
    for scene in scenes() {
        let mut sim = SceneSimulation::new(scene).expect("the scene builds");
        if sim.restore(data).is_ok() {
            let _ = sim.step();
            let _ = sim.summary();
        }
    }
});
