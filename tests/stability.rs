//! The blow-up guard: a run whose state breaks down stops with an error naming the step,
//! the particle and the quantity, and its log keeps every frame before the failure.

mod common;
use splashdown::core::SphError;
use splashdown::mcap::LogReader;
use splashdown::{run, RunError, RunOptions};

/// The hydrostatic tank starts with densities up to +0.34% (wall corners at the rest gap)
/// and compresses by a further g H / c² = 0.5% at the bottom as gravity ramps in: with the
/// limit set at 0.5% the guard must stop it where the first particle passes 0.5% (a step
/// adds well under 0.01% there), and the log must hold the frames up to that step.
#[test]
fn density_guard_stops_the_run_and_keeps_the_log() {
    let mut scene = common::scene("hydrostatic_2d");
    scene.density_error_limit = 0.005;
    scene.output.frame_interval = 0.01;
    let log = std::env::temp_dir().join(format!("splashdown-guard-{}.mcap", std::process::id()));
    let opts = RunOptions { time: Some(1.0), out: Some(log.clone()), ..Default::default() };
    let Err(RunError::BlowUp { source, summary }) = run(&scene, &opts) else { panic!("the guard did not stop the run") };
    let SphError::DensityLimit { step, particle, density_error, limit } = source.clone() else { panic!("stopped by {source}") };
    println!("{source}; summary: {} steps, max density error {:.5}", summary.steps, summary.max_density_error);
    assert_eq!(limit, 0.005);
    assert!(density_error > 0.005 && density_error < 0.0051, "stopped at the first crossing, not later: {density_error}");
    assert_eq!(summary.steps, step, "the failing step is not counted");
    assert!(summary.max_density_error <= 0.005 && summary.steps > 100, "every completed step was within the limit");
    assert!((particle as usize) < 2500);
    let message = source.to_string();
    assert!(message.contains(&format!("step {step}")) && message.contains(&format!("particle {particle}")) && message.contains("density"), "{message}");
    let frames = LogReader::open(&log).unwrap().frames().unwrap();
    let last = frames.last().unwrap().time;
    assert!(frames.len() >= 2 && last <= summary.sim_time + 1e-12, "{} frames, last at {last}", frames.len());
    std::fs::remove_file(&log).ok();
}

/// The default limit (twice the rest density) leaves the validation scenes alone and
/// catches a breakdown: two blocks thrown at each other at 15 times the sound speed.
#[test]
fn default_guard_catches_a_head_on_collision() {
    let mut scene = common::scene("hydrostatic_2d");
    assert_eq!(scene.density_error_limit, 1.0);
    scene.gravity = Some(vec![0.0, 0.0]);
    scene.sound_speed = 2.0;
    scene.viscosity = 0.0;
    let block = |x0: f64, v: f64| splashdown::scene::FluidBlock { min: vec![x0, 0.1], max: vec![x0 + 0.2, 0.3], velocity: Some(vec![v, 0.0]), taylor_green_speed: None };
    scene.fluid = vec![block(0.02, 30.0), block(0.28, -30.0)];
    let opts = RunOptions { time: Some(0.05), ..Default::default() };
    match run(&scene, &opts) {
        Err(RunError::BlowUp { source: SphError::DensityLimit { density_error, .. }, .. }) => assert!(density_error > 1.0),
        other => panic!("expected the density guard, got {other:?}"),
    }
}
