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

// ---------------------------------------------------------------------------------------
// The stress suite (WCSPH). Every case: no NaN or Inf (the guard would stop the run), no
// particle leaving the domain (the escape guard stops it), no fluid particle more than half
// a spacing inside a body, the step size within the CFL and viscous bounds (30), (31) at
// every step, the density error within the water-hammer bound, speeds below the sound
// speed, and, where no body puts energy in, the fluid's energy (kinetic + potential) never
// above its start. `SPLASHDOWN_STRESS=long` runs each case ten times longer (the README's
// stress table).
//
// Density bound: an impact at speed v raises the pressure by ρ0 c v (water hammer), i.e.
// the density by v/c, and a rigid wall reflecting the pulse doubles it: 2 v_max / c; the
// weight of a column H compresses it by g H / c², doubled when gravity is applied at once
// (a suddenly applied load overshoots to twice its static deflection); and a lattice
// starts up to 0.35% dense at the container's corners (the rest gap is computed for flat
// walls). Bound: 2 v_max / c + 2 g H / c² + 0.5%.

/// What a stress run reached.
#[derive(Debug, Default)]
struct Extremes {
    steps: u64,
    max_density_error: f64,
    max_speed: f64,
    penetrating: usize,
    energy_rise: f64,
}

fn long_mode() -> bool {
    std::env::var("SPLASHDOWN_STRESS").is_ok_and(|v| v == "long")
}

/// Runs `scene` for `time` (ten times longer in long mode), checking the time step against
/// eqs. (30)-(31) before every step, and returns the extremes. `closed`: no body puts
/// energy in, so the fluid's energy may not rise.
fn stress(name: &str, text: &str, time: f64, closed: bool) -> Extremes {
    let scene = splashdown::Scene::from_toml_str(text, name).unwrap();
    let mut sim = splashdown::SceneSimulation::new(&scene).unwrap();
    let end = if long_mode() { 10.0 * time } else { time };
    let dim = scene.dimension;
    let h = scene.spacing * scene.smoothing_ratio;
    let g = 9.81;
    let m = scene.rest_density * scene.spacing.powi(dim as i32);
    let nu_max = scene.viscosity * h * scene.sound_speed + 2.0 * (dim as f64 + 2.0) * scene.kinematic_viscosity;
    let energy = |sim: &splashdown::SceneSimulation| {
        let x = sim.field(splashdown::Field::Positions);
        sim.stats().kinetic_energy + m * g * x.chunks(dim).map(|p| p[dim - 1]).sum::<f64>()
    };
    let e0 = energy(&sim);
    let mut out = Extremes::default();
    while sim.time() < end {
        let v = sim.field(splashdown::Field::Velocities);
        let vmax = v.chunks(dim).map(|c| c.iter().map(|x| x * x).sum::<f64>().sqrt()).fold(0.0, f64::max);
        out.max_speed = out.max_speed.max(vmax);
        let stats = match sim.step() {
            Ok(s) => s.clone(),
            Err(e) => panic!("{name}: {e}"),
        };
        let cfl = scene.time_step.cfl * h / (scene.sound_speed + vmax);
        assert!(stats.dt > 0.0 && stats.dt.is_finite() && stats.dt <= cfl * (1.0 + 1e-9), "{name}: dt {} above the CFL bound {cfl}", stats.dt);
        if nu_max > 0.0 {
            let viscous = scene.time_step.viscous * h * h / nu_max;
            assert!(stats.dt <= viscous * (1.0 + 1e-9), "{name}: dt {} above the viscous bound {viscous}", stats.dt);
        }
        out.max_density_error = out.max_density_error.max(stats.max_density_error);
        out.penetrating = out.penetrating.max(sim.bodies().iter().map(|b| b.penetrating).sum());
        assert_eq!(stats.penetrating_particles, 0, "{name}: fluid behind a container wall");
        if closed && sim.steps().is_multiple_of(20) {
            out.energy_rise = out.energy_rise.max(energy(&sim) - e0);
        }
    }
    out.steps = sim.steps();
    let rise = out.energy_rise / e0.abs().max(1e-300);
    println!(
        "| {name} | {:.2}% | {:.2} m/s | 0 | {} | no | {} | {} |",
        100.0 * out.max_density_error,
        out.max_speed,
        out.penetrating,
        out.steps,
        if closed { format!("{:+.2e}", rise) } else { "input".into() }
    );
    assert_eq!(out.penetrating, 0, "{name}: fluid inside a body by more than d/2");
    let depth = scene.fluid.iter().map(|b| b.max[dim - 1]).fold(f64::MIN, f64::max) - scene.fluid.iter().map(|b| b.min[dim - 1]).fold(f64::MAX, f64::min);
    let c2 = scene.sound_speed * scene.sound_speed;
    let bound = 2.0 * out.max_speed / scene.sound_speed + 2.0 * g * depth / c2 + 0.005;
    assert!(out.max_density_error < bound, "{name}: density error {} above the water-hammer bound {bound}", out.max_density_error);
    assert!(out.max_speed < scene.sound_speed, "{name}: speed {} beyond the sound speed", out.max_speed);
    // Energy: the viscosities only dissipate; 1e-4 of the start allows the integrator's
    // bounded (symplectic) energy error.
    assert!(rise < 1e-4, "{name}: the fluid's energy rose by {rise:e} of its start");
    out
}

/// A 2D tank 0.6 m x 0.4 m, water 0.15 m deep, spacing 0.01 m, with `extra` appended.
fn tank(c: f64, extra: &str) -> String {
    format!(
        "dimension = 2\nspacing = 0.01\nsound_speed = {c}\nviscosity = 0.05\n\
         [[container]]\nmin = [0.0, 0.0]\nmax = [0.6, 0.4]\n[[fluid]]\nmin = [0.0, 0.0]\nmax = [0.6, 0.15]\n{extra}"
    )
}

/// A ball dropped from ten times the tank height (4 m): it enters at its free-fall speed
/// √(2 g · 3.6 m) = 8.4 m/s (started just above the tank with that speed; air is not
/// simulated). The sound speed is ten times that speed.
#[test]
fn stress_ball_dropped_from_ten_tank_heights() {
    let v = (2.0f64 * 9.81 * 3.6).sqrt();
    let ball = format!("[[body]]\nname = \"ball\"\nshape = \"ball\"\nradius = 0.04\nposition = [0.3, 0.3]\ndensity = 1000.0\nlinear_velocity = [0.0, -{v}]\n");
    stress("ball from 10 H", &tank(10.0 * v, &ball), 0.1, false);
}

/// Very heavy (density ratio 10) and very light (0.1) boxes: the heavy one sinks to the
/// floor, the light one, held under at first, shoots up.
#[test]
fn stress_heavy_and_light_bodies() {
    let bodies = "[[body]]\nname = \"heavy\"\nshape = \"cuboid\"\nhalf_extents = [0.04, 0.02]\nposition = [0.15, 0.2]\ndensity = 10000.0\n\
                  [[body]]\nname = \"light\"\nshape = \"cuboid\"\nhalf_extents = [0.04, 0.02]\nposition = [0.45, 0.07]\ndensity = 100.0\ncarve = true\n";
    stress("heavy (10) and light (0.1) boxes", &tank(30.0, bodies), 0.4, false);
}

/// A kinematic paddle spinning at 20 rad/s (tip speed 1.4 m/s) in the water.
#[test]
fn stress_fast_kinematic_stirrer() {
    let paddle = "[[body]]\nname = \"paddle\"\nkind = \"kinematic\"\nshape = \"cuboid\"\nhalf_extents = [0.07, 0.01]\nposition = [0.3, 0.08]\nangular_velocity = [20.0]\ncarve = true\n";
    stress("stirrer at 20 rad/s", &tank(30.0, paddle), 0.3, false);
}

/// Two boxes stacked on the floor under the water column: rapier's contact holds them while
/// the fluid presses on both.
#[test]
fn stress_stacked_bodies_under_water() {
    let stack = "[[body]]\nname = \"lower\"\nshape = \"cuboid\"\nhalf_extents = [0.05, 0.02]\nposition = [0.3, 0.025]\ndensity = 2500.0\ncarve = true\n\
                 [[body]]\nname = \"upper\"\nshape = \"cuboid\"\nhalf_extents = [0.05, 0.02]\nposition = [0.3, 0.075]\ndensity = 2500.0\ncarve = true\n";
    stress("stacked boxes under water", &tank(20.0, stack), 0.4, false);
}

/// A water column falling on a one-particle-thick fixed plate (the shipped scene): a fixed
/// body puts no energy in.
#[test]
fn stress_thin_plate_under_a_column() {
    let text = std::fs::read_to_string(common::scene_path("thin_plate_2d")).unwrap();
    stress("thin plate under a column", &text, 0.3, true);
}

/// Tank sizes and resolutions: the hydrostatic column at half and twice the size, at two
/// spacings, each with a sound speed of 10 √(2 g H), gravity applied at once (so the
/// fluid's energy is defined from the start).
#[test]
fn stress_tank_sizes_and_resolutions() {
    for (size, d) in [(0.25, 0.01), (0.25, 0.005), (1.0, 0.02), (1.0, 0.04)] {
        let c = 10.0 * (2.0f64 * 9.81 * size).sqrt();
        let text = format!(
            "dimension = 2\nspacing = {d}\nsound_speed = {c}\nviscosity = 0.1\n\
             [[container]]\nmin = [0.0, 0.0]\nmax = [{size}, {}]\n[[fluid]]\nmin = [0.0, 0.0]\nmax = [{size}, {size}]\n",
            1.6 * size
        );
        stress(&format!("hydrostatic {size} m at d = {d}"), &text, 0.4, true);
    }
}
/// A long rest: the hydrostatic tank for 5,000 steps (50,000 in long mode): the kinetic
/// energy of the loading transient stays bounded and decays.
#[test]
fn stress_long_hydrostatic_rest() {
    let mut scene = common::scene("hydrostatic_2d");
    scene.run.end_time = None;
    let mut sim = splashdown::SceneSimulation::new(&scene).unwrap();
    let steps = if long_mode() { 100_000 } else { 5_000 };
    let (mut peak, mut late) = (0.0f64, 0.0f64);
    for k in 0..steps {
        let ke = sim.step().unwrap().kinetic_energy;
        peak = peak.max(ke);
        if k >= steps - steps / 5 {
            late = late.max(ke);
        }
    }
    println!("| hydrostatic rest, {steps} steps | {:.2}% | - | 0 | 0 | no | {steps} | (KE peak {peak:.3e} J, last fifth {late:.3e} J)", 100.0 * sim.stats().max_density_error);
    assert!(late < 0.5 * peak, "kinetic energy does not decay: peak {peak}, last fifth {late}");
}

/// The escape guard: a particle shot through a wall at 500 m/s (far beyond anything the
/// wall's pressure can stop within a step) stops the run once it is outside the domain,
/// naming the step, that particle and its position.
#[test]
fn escape_guard_names_the_particle() {
    use splashdown::core::{SimulationBuilder, Vector};
    type V = Vector<f64, 2>;
    let mut sim = SimulationBuilder::<f64, 2>::new(0.02, 1000.0)
        .fluid_block(V::new(0.0, 0.0), V::new(0.2, 0.2))
        .fluid_particles([(V::new(0.39, 0.1), V::new(500.0, 0.0))])
        .container(V::new(0.0, 0.0), V::new(0.4, 0.4), false)
        .build()
        .unwrap();
    let bullet = sim.fluid().ids[sim.fluid().positions.iter().position(|x| x[0] > 0.3).unwrap()];
    for _ in 0..1000 {
        match sim.step() {
            Ok(_) => continue,
            Err(SphError::Escaped { step, particle, position }) => {
                assert_eq!(particle, bullet);
                assert!(position[0] > 0.4 && step > 0, "{position:?} at step {step}");
                return;
            }
            Err(e) => panic!("stopped by {e}, not the escape guard"),
        }
    }
    panic!("the particle never left the domain");
}
