//! The blow-up guard: a run whose state breaks down stops with an error naming the step,
//! the particle and the quantity, and its log keeps every frame before the failure.

use crate::common;
use splashdown::core::SphError;
use splashdown::mcap::LogReader;
use splashdown::scene::Solver;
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
    let opts = RunOptions {
        time: Some(1.0),
        out: Some(log.clone()),
        ..Default::default()
    };
    let Err(RunError::BlowUp { source, summary }) = run(&scene, &opts) else {
        panic!("the guard did not stop the run")
    };
    let SphError::DensityLimit {
        step,
        particle,
        density_error,
        limit,
    } = source.clone()
    else {
        panic!("stopped by {source}")
    };
    println!(
        "{source}; summary: {} steps, max density error {:.5}",
        summary.steps, summary.max_density_error
    );
    assert_eq!(limit, 0.005);
    assert!(
        density_error > 0.005 && density_error < 0.0051,
        "stopped at the first crossing, not later: {density_error}"
    );
    assert_eq!(summary.steps, step, "the failing step is not counted");
    assert!(
        summary.max_density_error <= 0.005 && summary.steps > 100,
        "every completed step was within the limit"
    );
    assert!((particle as usize) < 2500);
    let message = source.to_string();
    assert!(
        message.contains(&format!("step {step}"))
            && message.contains(&format!("particle {particle}"))
            && message.contains("density"),
        "{message}"
    );
    let frames = LogReader::open(&log).unwrap().frames().unwrap();
    let last = frames.last().unwrap().time;
    assert!(
        frames.len() >= 2 && last <= summary.sim_time + 1e-12,
        "{} frames, last at {last}",
        frames.len()
    );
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
    let block = |x0: f64, v: f64| splashdown::scene::FluidBlock {
        min: vec![x0, 0.1],
        max: vec![x0 + 0.2, 0.3],
        velocity: Some(vec![v, 0.0]),
        taylor_green_speed: None,
        lattice: splashdown::scene::Lattice::Square,
    };
    scene.fluid = vec![block(0.02, 30.0), block(0.28, -30.0)];
    let opts = RunOptions {
        time: Some(0.05),
        ..Default::default()
    };
    match run(&scene, &opts) {
        Err(RunError::BlowUp {
            source: SphError::DensityLimit { density_error, .. },
            ..
        }) => assert!(density_error > 1.0),
        other => panic!("expected the density guard, got {other:?}"),
    }
}

// ---------------------------------------------------------------------------------------
// The stress suite, WCSPH and PCISPH. Every case: no NaN or Inf (the guard would stop the
// run), no particle leaving the domain (the escape guard stops it), no fluid particle behind
// a container wall or more than half a spacing inside a body, the step size within the CFL
// and viscous bounds (30), (31) at every step, the density error within the solver's bound,
// speeds below the sound speed, and, where no body puts energy in, the fluid's energy
// (kinetic + potential + WCSPH's internal energy) never above its start. `SPLASHDOWN_STRESS=long` runs each case ten
// times longer (the README's stress table).
//
// WCSPH density bound: an impact at speed v raises the pressure by ρ0 c v (water hammer),
// i.e. the density by v/c, and a rigid wall reflecting the pulse doubles it: 2 v_max / c;
// the weight of a column H compresses it by g H / c², doubled when gravity is applied at
// once (a suddenly applied load overshoots to twice its static deflection); and a lattice
// starts up to 0.35% dense at the container's corners (the rest gap is computed for flat
// walls). Bound: 2 v_max / c + 2 g H / c² + 0.5%.
//
// PCISPH density bound: the iteration drives the *linearised* predicted density below η
// (`PcisphState::solve`); the density measured at the next step differs from it by the
// second-order terms of a step's relative displacements, which the CFL bound (30) keeps
// below C_cfl h. At rest that is nothing: bound 1.05 η (the 5% are the stop criterion's
// tolerance against the measured value: 1.02 η is seen at η = 1%). Under an impact a
// particle next to a wall or body moves up to 0.4 h towards it in a step, which the
// linearisation misses by up to ½ W''(r) δ² per pair: 10-16% measured over the impact
// cases; bound 20%, an empirical bound, not a derived one.

/// What a stress run reached.
#[derive(Debug, Default)]
struct Extremes {
    steps: u64,
    max_density_error: f64,
    max_speed: f64,
    penetrating: usize,
    energy_rise: f64,
    /// The largest mean compression of a step (DFSPH's stop test bounds it).
    max_mean_density_error: f64,
    /// PCISPH and DFSPH steps whose iteration stopped at `max_iterations`.
    capped_steps: u64,
}

/// The solvers of the stress suite.
const SOLVERS: [&str; 3] = ["wcsph", "pcisph", "dfsph"];

fn long_mode() -> bool {
    std::env::var("SPLASHDOWN_STRESS").is_ok_and(|v| v == "long")
}

/// What a stress case does to the fluid.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Load {
    /// A column settling under gravity: no body puts energy in, no impact.
    Rest,
    /// Something falls or is thrown into fluid; no body puts energy in (fixed bodies only),
    /// so the fluid's energy may not rise.
    ClosedImpact,
    /// Moving bodies exchange energy with the fluid.
    Bodies,
}

/// Runs `text` with `solver` for `time` (ten times longer in long mode), checking the time
/// step against eqs. (30)-(31) before every step, and returns the extremes.
fn stress(name: &str, text: &str, solver: &str, time: f64, load: Load) -> Extremes {
    let mut scene = splashdown::Scene::from_toml_str(text, name).unwrap();
    scene.solver = solver.parse().unwrap();
    let closed = load != Load::Bodies;
    let mut sim = splashdown::SceneSimulation::new(&scene).unwrap();
    let end = if long_mode() { 10.0 * time } else { time };
    let dim = scene.dimension;
    let h = scene.spacing * scene.smoothing_ratio;
    let g = 9.81;
    let m = scene.rest_density * scene.spacing.powi(dim as i32);
    let nu_max = scene.viscosity * h * scene.sound_speed
        + 2.0 * (dim as f64 + 2.0) * scene.kinematic_viscosity;
    // PCISPH and DFSPH: incompressible, their steps bounded by the flow's speed.
    let pcisph = scene.solver != Solver::Wcsph;
    let dfsph = scene.solver == Solver::Dfsph;
    let cap = if dfsph {
        scene.dfsph.max_iterations
    } else {
        scene.pcisph.max_iterations
    };
    // Kinetic + potential + (WCSPH) internal energy: the equation of state p = c² (ρ − ρ0),
    // zero below ρ0, stores e(ρ) = ∫ p/ρ² dρ = c² (ln(ρ/ρ0) + ρ0/ρ − 1) per unit mass, which
    // the symmetric pressure force (28) exchanges with the kinetic energy. Without it, a
    // lattice released from a slightly compressed start (corners, a column loaded at once)
    // shows its elastic energy as a "rise" of up to 6e-4 of the start.
    let (rho0, c2) = (scene.rest_density, scene.sound_speed * scene.sound_speed);
    let internal = |r: f64| {
        if r > rho0 {
            c2 * ((r / rho0).ln() + rho0 / r - 1.0)
        } else {
            0.0
        }
    };
    let energy = |sim: &splashdown::SceneSimulation| {
        let x = sim.field(splashdown::Field::Positions);
        let elastic = if pcisph {
            0.0
        } else {
            sim.field(splashdown::Field::Densities)
                .iter()
                .map(|&r| m * internal(r))
                .sum::<f64>()
        };
        sim.stats().kinetic_energy
            + m * g * x.chunks(dim).map(|p| p[dim - 1]).sum::<f64>()
            + elastic
    };
    let e0 = energy(&sim);
    let mut out = Extremes::default();
    while sim.time() < end {
        let v = sim.field(splashdown::Field::Velocities);
        let vmax = v
            .chunks(dim)
            .map(|c| c.iter().map(|x| x * x).sum::<f64>().sqrt())
            .fold(0.0, f64::max);
        out.max_speed = out.max_speed.max(vmax);
        let stats = match sim.step() {
            Ok(s) => s.clone(),
            Err(e) => panic!("{name}: {e}"),
        };
        // (30): the sound speed bounds WCSPH's step; PCISPH's only the flow's speed.
        let cfl = if pcisph {
            scene.step_cfl() * h / vmax.max(1e-300)
        } else {
            scene.step_cfl() * h / (scene.sound_speed + vmax)
        };
        assert!(
            stats.dt > 0.0 && stats.dt.is_finite() && stats.dt <= cfl * (1.0 + 1e-9),
            "{name}: dt {} above the CFL bound {cfl}",
            stats.dt
        );
        if nu_max > 0.0 {
            let viscous = scene.time_step.viscous * h * h / nu_max;
            assert!(
                stats.dt <= viscous * (1.0 + 1e-9),
                "{name}: dt {} above the viscous bound {viscous}",
                stats.dt
            );
        }
        out.max_density_error = out.max_density_error.max(stats.max_density_error);
        out.max_mean_density_error = out.max_mean_density_error.max(stats.mean_density_error);
        out.capped_steps += (pcisph && stats.iterations >= cap) as u64;
        out.penetrating = out
            .penetrating
            .max(sim.bodies().iter().map(|b| b.penetrating).sum());
        assert_eq!(
            stats.penetrating_particles, 0,
            "{name}: fluid behind a container wall or more than d/2 inside a body"
        );
        if closed && sim.steps().is_multiple_of(20) {
            out.energy_rise = out.energy_rise.max(energy(&sim) - e0);
        }
    }
    out.steps = sim.steps();
    let rise = out.energy_rise / e0.abs().max(1e-300);
    println!(
        "| {name} | {} | {:.2}% | {:.2} m/s | 0 | {} | no | {} | {} | {} |",
        scene.solver,
        100.0 * out.max_density_error,
        out.max_speed,
        out.penetrating,
        out.steps,
        if closed {
            format!("{:+.2e}", rise)
        } else {
            "(body input)".into()
        },
        out.capped_steps
    );
    assert_eq!(
        out.penetrating, 0,
        "{name}: fluid inside a body by more than d/2"
    );
    let depth = scene
        .fluid
        .iter()
        .map(|b| b.max[dim - 1])
        .fold(f64::MIN, f64::max)
        - scene
            .fluid
            .iter()
            .map(|b| b.min[dim - 1])
            .fold(f64::MAX, f64::min);
    let bound = match (pcisph, load) {
        (false, _) => 2.0 * out.max_speed / scene.sound_speed + 2.0 * g * depth / c2 + 0.005,
        // PCISPH's max norm bounds every particle at rest; DFSPH's mean norm only their
        // mean (below), its single particles held by the impact bound.
        (true, Load::Rest) if !dfsph => 1.05 * scene.pcisph.eta,
        (true, _) => 0.20,
    };
    if dfsph && load == Load::Rest {
        // 1.05 η: the linearisation's miss, as in tests/suite/hydrostatic.rs.
        assert!(
            out.max_mean_density_error < 1.05 * scene.dfsph.eta,
            "{name}: mean density error {} above 1.05 eta",
            out.max_mean_density_error
        );
    }
    assert!(
        out.max_density_error < bound,
        "{name}: density error {} above the water-hammer bound {bound}",
        out.max_density_error
    );
    assert!(
        out.max_speed < scene.sound_speed,
        "{name}: speed {} beyond the sound speed",
        out.max_speed
    );
    // Energy: the viscosities only dissipate; 1e-4 of the start allows the integrator's
    // bounded (symplectic) energy error.
    assert!(
        rise < 1e-4,
        "{name}: the fluid's energy rose by {rise:e} of its start"
    );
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
    for solver in SOLVERS {
        stress(
            "ball from 10 H",
            &tank(10.0 * v, &ball),
            solver,
            0.1,
            Load::Bodies,
        );
    }
}

/// Very heavy (density ratio 10) and very light (0.1) boxes: the heavy one sinks to the
/// floor, the light one, held under at first, shoots up.
///
/// Both solvers. Under PCISPH this needs the strong coupling (the default, `sph_core::rigid`):
/// with the explicit one the light body goes unstable (the added-mass instability of
/// staggered coupling: the force changed sign and grew 8x per step from the 10th step).
/// Measured with strong coupling: 0.4 s (quick mode) and 4 s (long mode) without error,
/// 1 and 2 steps at the iteration cap.
#[test]
fn stress_heavy_and_light_bodies() {
    let heavy = "[[body]]\nname = \"heavy\"\nshape = \"cuboid\"\nhalf_extents = [0.04, 0.02]\nposition = [0.15, 0.2]\ndensity = 10000.0\n";
    let light = "[[body]]\nname = \"light\"\nshape = \"cuboid\"\nhalf_extents = [0.04, 0.02]\nposition = [0.45, 0.07]\ndensity = 100.0\ncarve = true\n";
    for solver in SOLVERS {
        stress(
            "heavy (10) and light (0.1) boxes",
            &tank(30.0, &format!("{heavy}{light}")),
            solver,
            0.4,
            Load::Bodies,
        );
    }
}

/// A kinematic paddle spinning at 20 rad/s (tip speed 1.4 m/s) in the water.
#[test]
fn stress_fast_kinematic_stirrer() {
    let paddle = "[[body]]\nname = \"paddle\"\nkind = \"kinematic\"\nshape = \"cuboid\"\nhalf_extents = [0.07, 0.01]\nposition = [0.3, 0.08]\nangular_velocity = [20.0]\ncarve = true\n";
    for solver in SOLVERS {
        stress(
            "stirrer at 20 rad/s",
            &tank(30.0, paddle),
            solver,
            0.3,
            Load::Bodies,
        );
    }
}

const STACK: &str = "[[body]]\nname = \"lower\"\nshape = \"cuboid\"\nhalf_extents = [0.05, 0.02]\nposition = [0.3, 0.025]\ndensity = 2500.0\ncarve = true\n\
                     [[body]]\nname = \"upper\"\nshape = \"cuboid\"\nhalf_extents = [0.05, 0.02]\nposition = [0.3, 0.075]\ndensity = 2500.0\ncarve = true\n";

/// Two boxes stacked on the floor under the water column: rapier's contact holds them while
/// the fluid presses on both (every solver; under PCISPH and DFSPH the contacts also hold
/// the bodies' predicted velocities inside the pressure solves, `sph_core::rigid`).
#[test]
fn stress_stacked_bodies_under_water() {
    for solver in SOLVERS {
        stress(
            "stacked boxes under water",
            &tank(20.0, STACK),
            solver,
            0.4,
            Load::Bodies,
        );
    }
}

/// A water column falling on a one-particle-thick fixed plate (the shipped scene): a fixed
/// body puts no energy in.
#[test]
fn stress_thin_plate_under_a_column() {
    let text = std::fs::read_to_string(common::scene_path("thin_plate_2d")).unwrap();
    for solver in SOLVERS {
        stress(
            "thin plate under a column",
            &text,
            solver,
            0.3,
            Load::ClosedImpact,
        );
    }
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
        for solver in SOLVERS {
            stress(
                &format!("hydrostatic {size} m at d = {d}"),
                &text,
                solver,
                0.4,
                Load::Rest,
            );
        }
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
    assert!(
        late < 0.5 * peak,
        "kinetic energy does not decay: peak {peak}, last fifth {late}"
    );
}

/// Resident memory of this process (kB), from `/proc/self/status`.
fn resident_kb() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// Soak: the shipped hydrostatic tank stepped with a log for 3,000 steps (a million in long
/// mode, outside CI): the resident memory after the first tenth and at the end are printed
/// and must stay flat (a leak of one allocation per step, 64 bytes, would add 64 MB over a
/// million steps; the bound allows 10% plus 16 MiB of allocator noise), the particle count
/// never changes, and the log reads back whole: its frames, and one `/stats` message per
/// step.
#[test]
fn soak_hydrostatic_with_log() {
    let steps: u64 = if long_mode() { 1_000_000 } else { 3_000 };
    let mut scene = common::scene("hydrostatic_2d");
    scene.run.end_time = None;
    let dir = std::env::temp_dir().join(format!("splashdown-soak-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let log = dir.join("soak.mcap");
    let mut output = scene.output.clone();
    // A frame every 1 s and a checkpoint every 10 s of simulated time (about 10,000 and
    // 100,000 steps at Δt ≈ 1e-4 s), plus the first and last.
    output.frame_interval = 1.0;
    output.checkpoint_interval = 10.0;
    let mut sim = splashdown::SceneSimulation::new(&scene).unwrap();
    let n = sim.fluid_len();
    sim.record(&log, Some(output)).unwrap();
    let started = std::time::Instant::now();
    let mut early = None;
    for k in 0..steps {
        sim.step().unwrap();
        if k + 1 == steps / 10 {
            early = resident_kb();
        }
        assert_eq!(sim.fluid_len(), n);
    }
    let late = resident_kb();
    sim.stop_recording().unwrap();
    let r = splashdown::mcap::LogReader::open(&log).unwrap();
    let info = r.info().unwrap();
    let stats = info.topics.get("/stats").copied().unwrap_or(0);
    println!(
        "| soak: hydrostatic_2d with a log, {steps} steps | RSS {} kB after {} steps, {} kB \
         at the end | log {:.1} MB, {} frames, {stats} stats | {:.0} s wall |",
        early.unwrap_or(0),
        steps / 10,
        late.unwrap_or(0),
        info.size as f64 / 1e6,
        info.frames,
        started.elapsed().as_secs_f64()
    );
    assert!(!info.truncated && info.particles == n);
    assert_eq!(stats as u64, steps);
    assert!(info.frames >= 2);
    if let (Some(a), Some(b)) = (early, late) {
        assert!(
            b <= a + a / 10 + 16 * 1024,
            "memory grew from {a} kB to {b} kB"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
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
    let bullet = sim.fluid().ids[sim
        .fluid()
        .positions
        .iter()
        .position(|x| x[0] > 0.3)
        .unwrap()];
    for _ in 0..1000 {
        match sim.step() {
            Ok(_) => continue,
            Err(SphError::Escaped {
                step,
                particle,
                position,
            }) => {
                assert_eq!(particle, bullet);
                assert!(position[0] > 0.4 && step > 0, "{position:?} at step {step}");
                return;
            }
            Err(e) => panic!("stopped by {e}, not the escape guard"),
        }
    }
    panic!("the particle never left the domain");
}

// Random scenes (proptest): a tank of random size and resolution, a random fluid block in
// its corner (a dam break or a layer), random sound speed, viscosity, boundary model and
// solver, and optionally one dynamic body (ball or rotated box) of random size, place and
// density, carved out of the fluid where it overlaps. Ranges are the documented ones
// (scenes/README.md) restricted to what a stress run can afford: 0.2-0.6 m tanks at 15-30
// spacings across, c = 10-20 √(2 g H), α = 0.02-0.2, bodies 0.1-10 times the fluid's density
// under both solvers. (Under PCISPH's explicit coupling the band had to be 0.5-0.9: light
// bodies went unstable, and a body settling onto a wall pinched the fluid left in the gap
// until a particle was expelled at 83 m/s. The strong coupling and the fluid row kept
// between resting layers, docs/modelling.md, removed both.)
// Every scene runs 0.3 s through `stress`, with all of its checks. CI runs a fixed seed (the
// same scenes every time); `SPLASHDOWN_STRESS=long` draws new scenes, 64 of them.

/// One random body: shape, size as a fraction of the tank width, place as fractions of the
/// free space, density ratio and rotation.
#[derive(Clone, Debug)]
struct RandomBody {
    ball: bool,
    size: f64,
    aspect: f64,
    at: (f64, f64),
    density_ratio: f64,
    angle: f64,
}

/// One random scene: tank width (m), spacings across it, fluid block as fractions of the
/// tank, sound speed as a multiple of √(2 g H), α, boundary model and body.
#[derive(Clone, Debug)]
struct RandomScene {
    width: f64,
    across: usize,
    block: (f64, f64),
    c_factor: f64,
    alpha: f64,
    boundary: &'static str,
    body: Option<RandomBody>,
}

impl RandomScene {
    fn text(&self, solver: &str) -> String {
        let RandomScene {
            width,
            across,
            block,
            c_factor,
            alpha,
            boundary,
            ref body,
        } = *self;
        let height = 0.8 * width;
        let d = width / across as f64;
        let (bw, bh) = (block.0 * width, block.1 * height);
        let c = c_factor * (2.0 * 9.81 * bh).sqrt();
        let mut text = format!(
            "dimension = 2\nspacing = {d}\nsound_speed = {c}\nviscosity = {alpha}\nsolver = \"{solver}\"\nboundary = \"{boundary}\"\n\
             [[container]]\nmin = [0.0, 0.0]\nmax = [{width}, {height}]\n[[fluid]]\nmin = [0.0, 0.0]\nmax = [{bw}, {bh}]\n"
        );
        if let Some(b) = body {
            let r = b.size * width;
            let reach = if b.ball {
                r
            } else {
                r * (1.0 + b.aspect * b.aspect).sqrt()
            };
            // Keep the body's bounding circle two spacings off the walls.
            let margin = reach + 2.0 * d;
            let x = margin + b.at.0 * (width - 2.0 * margin);
            let y = margin + b.at.1 * (height - 2.0 * margin);
            let shape = if b.ball {
                format!("shape = \"ball\"\nradius = {r}")
            } else {
                format!(
                    "shape = \"cuboid\"\nhalf_extents = [{r}, {}]\nrotation = [{}]",
                    b.aspect * r,
                    b.angle
                )
            };
            text += &format!("[[body]]\nname = \"random\"\n{shape}\nposition = [{x}, {y}]\ndensity = {}\ncarve = true\n", 1000.0 * b.density_ratio);
        }
        text
    }
}

/// Random scenes with bodies `min_ratio..max_ratio` times the fluid's density.
fn random_scene(
    min_ratio: f64,
    max_ratio: f64,
) -> impl proptest::strategy::Strategy<Value = RandomScene> {
    use proptest::prelude::*;
    let body = proptest::option::of(
        (
            any::<bool>(),
            0.05f64..0.12,
            0.3f64..1.0,
            (0.0f64..1.0, 0.0f64..1.0),
            min_ratio.ln()..max_ratio.ln(),
            0.0f64..std::f64::consts::PI,
        )
            .prop_map(|(ball, size, aspect, at, ln_ratio, angle)| RandomBody {
                ball,
                size,
                aspect,
                at,
                density_ratio: ln_ratio.exp(),
                angle,
            }),
    );
    let boundary = proptest::sample::select(vec!["single", "single-uncorrected", "multi"]);
    (
        0.2f64..0.6,
        15usize..30,
        (0.3f64..1.0, 0.2f64..0.6),
        10.0f64..20.0,
        0.02f64..0.2,
        boundary,
        body,
    )
        .prop_map(
            |(width, across, block, c_factor, alpha, boundary, body)| RandomScene {
                width,
                across,
                block,
                c_factor,
                alpha,
                boundary,
                body,
            },
        )
}

fn random_config() -> proptest::test_runner::Config {
    let long = long_mode();
    proptest::test_runner::Config {
        cases: if long {
            64
        } else if std::env::var("HUNT").is_ok() {
            40
        } else {
            8
        },
        rng_seed: if long || std::env::var("HUNT").is_ok() {
            proptest::test_runner::RngSeed::Random
        } else {
            proptest::test_runner::RngSeed::Fixed(20261215)
        },
        failure_persistence: None,
        // A failing scene is reported as drawn, with a few shrinking steps at most: each
        // costs a stress run.
        max_shrink_iters: 8,
        ..Default::default()
    }
}

fn random_case(scene: &RandomScene, solver: &str) {
    let text = scene.text(solver);
    let load = if scene.body.is_some() {
        Load::Bodies
    } else if scene.block.0 < 0.999 {
        Load::ClosedImpact
    } else {
        Load::Rest
    };
    let result = std::panic::catch_unwind(|| stress("random scene", &text, solver, 0.3, load));
    if let Err(e) = result {
        let why = e
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default();
        panic!("random scene failed: {why}\n{text}");
    }
}

proptest::proptest! {
    #![proptest_config(random_config())]
    #[test]
    fn stress_random_scenes_wcsph(scene in random_scene(0.1, 10.0)) {
        random_case(&scene, "wcsph");
    }

    #[test]
    fn stress_random_scenes_pcisph(scene in random_scene(0.1, 10.0)) {
        random_case(&scene, "pcisph");
    }
}
