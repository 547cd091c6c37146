//! Fuzzes the log reader on damaged logs: any bytes, read as an MCAP log, give what
//! `info`, `replay` and `resume` read (metadata, frames, statistics, the last checkpoint)
//! or an error; a log that resumes is built (under a 64 MiB memory limit) and stepped, and
//! its frames are rendered at a small width.
//! Run: `fuzz/run.sh 600 log_reader` (seeds: fuzz/seeds/log_reader, short logs of
//! fuzz/seeds/*.toml).
#![no_main]

use libfuzzer_sys::fuzz_target;
use splashdown::mcap::{render, LogReader};
use splashdown::SceneSimulation;

fuzz_target!(|data: &[u8]| {
    let Ok(reader) = LogReader::from_bytes("fuzz.mcap", data.to_vec()) else {
        return;
    };
    let _ = reader.info();
    let _ = reader.stats();
    if let Ok(frames) = reader.frames() {
        if frames.len() <= 4 {
            let dir = std::env::temp_dir().join(format!("fuzz-render-{}", std::process::id()));
            let opts = render::RenderOptions {
                width: 16,
                ..Default::default()
            };
            let _ = render::render_frames(&reader, &dir, &opts, |_, _| {});
        }
    }
    let Ok((mut scene, checkpoint)) = SceneSimulation::resume_point_in(&reader) else {
        return;
    };
    scene.memory_limit_mib = Some(64);
    scene.output.path = None;
    if let Ok(mut sim) = SceneSimulation::new(&scene) {
        if sim.restore(&checkpoint).is_ok() {
            let _ = sim.step();
        }
    }
});
