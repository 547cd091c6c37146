//! Fuzzes the scene parser: any bytes, read as TOML and as JSON, must give a scene or an
//! error, never a panic; a scene that parses is checked, built (under a 64 MiB memory
//! limit, so the fuzzer cannot ask for millions of particles) and stepped once.
//! Run: `cargo +nightly fuzz run scene_parser fuzz/corpus/scene_parser` (seeds: scenes/).
#![no_main]

use libfuzzer_sys::fuzz_target;
use splashdown::{Scene, SceneSimulation};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    for parsed in [
        Scene::from_toml_str(text, "fuzz.toml"),
        Scene::from_json_str(text, "fuzz.json"),
    ] {
        let Ok(mut scene) = parsed else { continue };
        scene.memory_limit_mib = Some(64);
        scene.output.path = None;
        if let Ok(mut sim) = SceneSimulation::new(&scene) {
            let _ = sim.step();
        }
    }
});
