//! Scenes with rigid bodies: the paper's tank counts, a floating box (Archimedes), a held
//! box's buoyancy, a thin plate that deflects fluid without leaking, a kinematic stirrer.

use crate::common;
use common::scene;
use splashdown::coupling::RigidWorld;

/// The paper's comparison (Section 8): the single layer needs fewer boundary particles and
/// fewer fluid-boundary pairs than the multi-layer sampling of the same scene.
#[test]
fn paper_tank_single_layer_has_fewer_pairs() {
    let mut counts = Vec::new();
    for model in ["single", "multi"] {
        let mut s = scene("paper_tank");
        s.boundary = splashdown::scene::parse_name(model).unwrap();
        let mut c = s.build_coupled_2d::<f32>().unwrap();
        let mut pairs = 0usize;
        for _ in 0..24 {
            pairs += c.step().unwrap().fluid.fluid_boundary_pairs;
        }
        let (nf, nb) = (c.fluid().fluid().len(), c.fluid().boundary().len());
        println!(
            "{model}: {nf} fluid, {nb} boundary particles, {:.0} fluid-boundary pairs per step",
            pairs as f64 / 24.0
        );
        counts.push((nb, pairs));
    }
    // h = d: the multi model has 2 layers, so about twice the particles (corners add a few).
    assert!(counts[1].0 as f64 > 1.8 * counts[0].0 as f64);
    assert!(
        counts[0].1 < counts[1].1,
        "single must have fewer pairs: {counts:?}"
    );
}

/// A box of half the water's density, started at its Archimedes draft (half its height),
/// floats there: its draft below the level where the fluid's hydrostatic pressure
/// extrapolates to zero far from the box ([`sph_study::FreeSurface::zero_pressure`]),
/// averaged over 0.25-1 s (one heave period, 0.75 s with the added mass), is within 4% of
/// ρ_b/ρ0 · H = 0.05 m = 5 d. That level is the one buoyancy follows: a box held still
/// feels Archimedes' force from it to 0.01 d of depth ([`held_box_feels_archimedes_buoyancy`]).
/// The bound: the particles under and beside the box settle into packings whose equilibria
/// differ by up to 0.12 d (the f32 and f64 twins of the study at 24-32 across), 2.4% of
/// this draft, and one period's window leaves up to 1.5% of the heave. The draft below the
/// level the fluid's volume fills ([`sph_study::draft`]) is printed beside it: that level
/// reads the fluid as filling the nominal tank and box widths, and lies 0.27-0.34 d below
/// the zero-pressure one (the box 6.0-6.7% high from it).
#[test]
fn floating_box_holds_its_archimedes_draft() {
    for solver in ["wcsph", "pcisph"] {
        let mut s = scene("floating_box_2d");
        s.solver = solver.parse().unwrap();
        let mut sim = splashdown::SceneSimulation::new(&s).unwrap();
        let (mut sum, mut filled, mut levels, mut n, mut penetrating) =
            (0.0, 0.0, [0.0; 2], 0.0, 0);
        while sim.time() < 1.0 {
            sim.step().unwrap();
            penetrating = penetrating.max(sim.stats().penetrating_particles);
            if sim.time() > 0.25 {
                let surface = sph_study::free_surface(&sim, &s).unwrap();
                let drafts = sph_study::drafts(&sim, &s);
                filled += drafts[0];
                sum += drafts[1];
                levels[0] += (surface.zero_pressure - surface.filled) / s.spacing;
                levels[1] += (surface.top - surface.filled) / s.spacing;
                n += 1.0;
            }
        }
        let (draft, filled) = (sum / n, filled / n);
        let body = &sim.bodies()[0];
        println!(
            "{solver}: mean draft {draft:.4} m below the zero-pressure level (Archimedes 0.0500, {:+.1}%), {filled:.4} m below the filled level ({:+.1}%), angle {:.3} rad; zero-pressure level {:+.2} d, top row + d/2 {:+.2} d from the filled level",
            100.0 * (draft / 0.05 - 1.0),
            100.0 * (filled / 0.05 - 1.0),
            body.rotation[0],
            levels[0] / n,
            levels[1] / n
        );
        assert!(
            (draft - 0.05).abs() <= 0.04 * 0.05,
            "{solver}: mean draft {draft} m"
        );
        assert_eq!(penetrating, 0);
    }
}

/// A column falls on a fixed, one-particle-thick inclined plate: no fluid particle crosses
/// the plate where it is (any particle near the plate line switching sides is a leak),
/// and the fluid is deflected down the slope (it leaves past the plate's lower end).
#[test]
fn thin_plate_deflects_without_leaking() {
    let s = scene("thin_plate_2d");
    let mut c = s.build_coupled_2d::<f64>().unwrap();
    let (a, b) = (
        nalgebra::Vector2::new(0.0, 0.5),
        nalgebra::Vector2::new(0.6, 0.35),
    );
    let t = (b - a).normalize();
    let n = nalgebra::Vector2::new(-t.y, t.x);
    let d = s.spacing;
    let side = |x: &nalgebra::Vector2<f64>| {
        let along = (x - a).dot(&t);
        let off = (x - a).dot(&n);
        (along > 0.0 && along < (b - a).norm() && off.abs() < 3.0 * d).then_some(off > 0.0)
    };
    let mut last: Vec<Option<bool>> = vec![None; c.fluid().fluid().len()];
    let mut leaks = 0;
    while c.fluid().time() < 0.45 {
        c.step().unwrap();
        let f = c.fluid().fluid();
        for (x, &id) in f.positions.iter().zip(&f.ids) {
            let now = side(x);
            if let (Some(before), Some(after)) = (last[id as usize], now) {
                leaks += (before && !after) as usize;
            }
            last[id as usize] = now;
        }
    }
    let past_end = c
        .fluid()
        .fluid()
        .positions
        .iter()
        .filter(|x| x[0] > 0.6)
        .count();
    println!("{leaks} crossings; {past_end} particles past the plate's lower end");
    assert_eq!(leaks, 0);
    assert!(
        past_end > 100,
        "the plate must deflect the column down its slope"
    );
}

/// A kinematic paddle turning about z stirs the fluid: the fluid gains angular momentum
/// about the tank axis in the paddle's sense, and no fluid ends up inside the paddle.
#[test]
fn kinematic_stirrer_spins_the_fluid() {
    let s = scene("stirrer_3d");
    let mut c = s.build_coupled_3d::<f32>().unwrap();
    let mut max_penetrating = 0;
    while c.fluid().time() < 0.3 {
        max_penetrating = max_penetrating.max(c.step().unwrap().fluid.penetrating_particles);
    }
    let f = c.fluid().fluid();
    let centre = nalgebra::Vector3::new(0.25f32, 0.25, 0.0);
    let lz: f32 = f
        .positions
        .iter()
        .zip(&f.velocities)
        .map(|(x, v)| (x - centre).cross(v).z)
        .sum::<f32>()
        * f.mass;
    println!("fluid angular momentum about the tank axis {lz:.4} kg m²/s; max penetrating {max_penetrating}");
    assert!(
        lz > 0.0,
        "the paddle turns counter-clockwise and must drag the fluid with it"
    );
    assert_eq!(max_penetrating, 0);
    assert_eq!(
        c.world().state(c.bodies()[0].handle).angular_velocity.z,
        3.0
    );
}

/// A kinematic body following a path reaches its keyframes: velocity-driven, it is at the
/// last keyframe once the path is over (to within one step of motion) and holds still.
#[test]
fn kinematic_path_is_followed() {
    let text = r#"
dimension = 2
spacing = 0.01
sound_speed = 20.0
[[container]]
min = [0.0, 0.0]
max = [0.6, 0.4]
[[fluid]]
min = [0.0, 0.0]
max = [0.6, 0.15]
[[body]]
name = "piston"
kind = "kinematic"
shape = "cuboid"
half_extents = [0.02, 0.08]
position = [0.1, 0.3]
path = [[0.0, 0.1, 0.3], [0.1, 0.1, 0.2], [0.2, 0.3, 0.2]]
"#;
    let s = splashdown::Scene::from_toml_str(text, "piston.toml").unwrap();
    let mut c = s.build_coupled_2d::<f64>().unwrap();
    let mut max_step = 0.0f64;
    while c.fluid().time() < 0.3 {
        max_step = max_step.max(c.step().unwrap().fluid.dt);
    }
    let x = c.world().state(c.bodies()[0].handle).translation;
    println!(
        "piston at {:.4?} (path end [0.3, 0.2]); largest step {max_step:.2e} s",
        x.as_slice()
    );
    // Keyframe crossings fall inside a step: the error is at most |v| Δt per crossing
    // (|v| = 2 m/s on the second leg) plus rapier's f32 position round-off.
    let tol = 2.0 * 2.0 * max_step + 1e-5;
    assert!(
        (x - nalgebra::Vector2::new(0.3, 0.2)).norm() <= tol,
        "piston at {x:?}"
    );
}

/// The held box's pool: spacing, `ρ0`, `g`, the box's width and height, the water level.
const HELD: (f64, f64, f64, f64, f64, f64) = (0.01, 1000.0, 9.81, 0.16, 0.08, 0.3);

/// Archimedes for a held body, with no coupling dynamics in the way: a 16 d x 8 d box held
/// still (kinematic, at rest) with its bottom `depth` spacings below the water level, in a
/// 1 m x 0.3 m pool (d = 1 cm, PCISPH, α = 0.5 to damp the sloshing that carving the box out
/// starts: the pressures at rest do not depend on α), settled for 3 s. Returns the running
/// simulation and the box's bottom (m).
fn held_box(depth: f64, boundary_pressure: &str) -> (splashdown::SceneSimulation, f64) {
    let (sim, _, bottom) = held_box_at(depth, boundary_pressure, HELD.0);
    (sim, bottom)
}

/// [`held_box`] at spacing `d` (m), `depth` in those spacings, with its scene.
fn held_box_at(
    depth: f64,
    boundary_pressure: &str,
    d: f64,
) -> (splashdown::SceneSimulation, splashdown::Scene, f64) {
    let (_, _, g, b, h, level) = HELD;
    let bottom = level - depth * d;
    let text = format!(
        r#"
dimension = 2
spacing = {d}
sound_speed = 25.0
viscosity = 0.5
gravity = [0.0, -{g}]
gravity_ramp = 0.3
solver = "pcisph"
boundary_pressure = "{boundary_pressure}"
[[container]]
min = [0.0, 0.0]
max = [1.0, 0.6]
[[fluid]]
min = [0.0, 0.0]
max = [1.0, {level}]
[[body]]
name = "held"
kind = "kinematic"
shape = "cuboid"
half_extents = [{}, {}]
position = [0.5, {}]
carve = true
"#,
        b / 2.0,
        h / 2.0,
        bottom + h / 2.0
    );
    let s = splashdown::Scene::from_toml_str(&text, "held.toml").unwrap();
    let mut sim = splashdown::SceneSimulation::new(&s).unwrap();
    while sim.time() < 3.0 {
        sim.step().unwrap();
    }
    (sim, s, bottom)
}

/// The water level away from the held box: the zero of the hydrostatic fit `p/(ρ0 g) + y`
/// in the fluid beside the side walls, averaged over both sides (the pool's first sloshing
/// mode moves them in opposition and has its node at the box).
fn far_level(sim: &splashdown::SceneSimulation) -> f64 {
    let (_, rho0, g, ..) = HELD;
    let (x, p) = (
        sim.field(splashdown::Field::Positions),
        sim.field(splashdown::Field::Pressures),
    );
    let mut sides = [(0.0, 0.0); 2];
    for (xi, pi) in x.chunks(2).zip(&p) {
        let side = match xi[0] {
            x if x > 0.05 && x < 0.3 => 0,
            x if x > 0.7 && x < 0.95 => 1,
            _ => continue,
        };
        if xi[1] > 0.05 && xi[1] < 0.2 {
            sides[side].0 += pi / (rho0 * g) + xi[1];
            sides[side].1 += 1.0;
        }
    }
    0.5 * (sides[0].0 / sides[0].1 + sides[1].0 / sides[1].1)
}

/// The shortfall of the fluid's vertical force on the held box ([`held_box`]) against
/// `ρ0 g b z` over 2 s (100 samples; z: the bottom's depth below [`far_level`]), as a depth:
/// `(ρ0 g b z − F) / (ρ0 g b d)` spacings.
fn held_box_buoyancy_deficit(depth: f64, boundary_pressure: &str) -> f64 {
    held_box_buoyancy_deficit_at(depth, boundary_pressure, HELD.0).0
}

/// [`held_box_buoyancy_deficit`] at spacing `d` (m), `depth` and the result in spacings,
/// and beside it the same with z the depth below the level the pool's volume fills
/// ([`sph_study::FreeSurface::filled`]).
fn held_box_buoyancy_deficit_at(depth: f64, boundary_pressure: &str, d: f64) -> (f64, f64) {
    let (_, rho0, g, b, ..) = HELD;
    let (mut sim, scene, bottom) = held_box_at(depth, boundary_pressure, d);
    let (mut deficit, mut below_filled, mut samples) = (0.0, 0.0, 0.0);
    while sim.time() < 5.0 {
        for _ in 0..20 {
            sim.step().unwrap();
        }
        let force = sim.bodies()[0].force[1];
        let shortfall = |level: f64| (rho0 * g * b * (level - bottom) - force) / (rho0 * g * b * d);
        deficit += shortfall(far_level(&sim));
        below_filled += shortfall(sph_study::free_surface(&sim, &scene).unwrap().filled);
        samples += 1.0;
    }
    (deficit / samples, below_filled / samples)
}

/// A held box 8 spacings deep feels Archimedes' buoyancy within 3% (0.24 d of depth: the
/// floating-draft target of the strong-coupling work applied to the force that sets the
/// draft), under eq. (16) and with extrapolated wall pressures. Measured: short by −0.009 d
/// under eq. (16) and −0.069 d (a surplus) extrapolated, with the body's particles half a
/// spacing inside its surface (`sph_coupling::SURFACE_INSET`). With them the rest gap less
/// d/2 inside (0.61 d), eq. (16) fell 0.26 d short and the test fails: the light floating
/// boxes then sat 0.25-0.37 d too deep (the depths' table:
/// [`held_box_buoyancy_at_three_depths`]).
#[test]
fn held_box_feels_archimedes_buoyancy() {
    let extrapolated = held_box_buoyancy_deficit(8.0, "extrapolated");
    let one_sided = held_box_buoyancy_deficit(8.0, "one-sided");
    println!(
        "held box 8 d deep: buoyancy short by {extrapolated:+.3} d of depth with extrapolated \
         wall pressures, {one_sided:+.3} d under eq. (16)"
    );
    for (wall, deficit) in [("extrapolated", extrapolated), ("eq. (16)", one_sided)] {
        assert!(
            deficit.abs() < 0.03 * 8.0,
            "{wall}: buoyancy off by {deficit:+.3} d of the 8 d depth"
        );
    }
}

/// The held box's buoyancy shortfall at 2, 4 and 8 spacings deep under both wall pressures,
/// for docs/results.md: `cargo test --test suite bodies::held_box_buoyancy_at -- --ignored
/// --nocapture`.
#[test]
#[ignore = "six held-box runs, about 2 minutes; the suite runs the 8 d case"]
fn held_box_buoyancy_at_three_depths() {
    for depth in [2.0, 4.0, 8.0] {
        for wall in ["one-sided", "extrapolated"] {
            let (deficit, below_filled) = held_box_buoyancy_deficit_at(depth, wall, HELD.0);
            println!(
                "held box {depth} d deep, {wall}: buoyancy short by {deficit:+.3} d of depth \
                 ({:+.1}% of Archimedes); against the filled level {below_filled:+.3} d",
                100.0 * deficit / depth
            );
        }
    }
}

/// The held box as shallow as the light floating box of density ratio 0.1 (12.5 mm, its
/// Archimedes draft with the water on its top) at d = 1 cm and 5 mm: whether the buoyancy
/// shortfall, in millimetres, grows with resolution as that floating box's draft error does
/// (docs/results.md). A measurement: `cargo test --test suite bodies::held_box_shallow --
/// --ignored --nocapture`.
#[test]
#[ignore = "a measurement of several minutes; its figures are in docs/results.md"]
fn held_box_shallow_at_two_resolutions() {
    for d in [0.01, 0.005] {
        for wall in ["one-sided", "extrapolated"] {
            let (deficit, below_filled) = held_box_buoyancy_deficit_at(0.0125 / d, wall, d);
            println!(
                "held box 12.5 mm deep, d = {d} m, {wall}: buoyancy short by {deficit:+.3} d = \
                 {:+.2} mm of depth ({:+.1}% of Archimedes); against the filled level \
                 {below_filled:+.3} d = {:+.2} mm",
                1000.0 * deficit * d,
                100.0 * deficit * d / 0.0125,
                1000.0 * below_filled * d
            );
        }
    }
}

/// Where the held box's fluid rests: the distance from the box's boundary particles (set
/// inside its surface by the inset, `sph_coupling::sampling::solid_inset`: the rest gap
/// minus d/2) to the first fluid row under its bottom and beside its sides, 8 d deep, over
/// 2 s. The inset assumes the fluid rests one rest gap off (1.11 d for `single` at h = d);
/// resting closer, it leaves the box displacing as if smaller on every face. For
/// docs/results.md: `cargo test --test suite bodies::held_box_standoff -- --ignored
/// --nocapture`.
#[test]
#[ignore = "a measurement of about a minute; its figures are in docs/results.md"]
fn held_box_standoff() {
    let (d, _, _, b, ..) = HELD;
    for wall in ["one-sided", "extrapolated"] {
        let (mut sim, bottom) = held_box(8.0, wall);
        // The box's particles are the boundary particles inside its outline.
        let (positions, _) = sim.boundary_loads();
        let inside: Vec<&[f64]> = positions
            .chunks(2)
            .filter(|q| (q[0] - 0.5).abs() < b / 2.0 && q[1] > bottom && q[1] < bottom + 0.08)
            .collect();
        let row = inside.iter().map(|q| q[1]).fold(f64::MAX, f64::min);
        let side = inside
            .iter()
            .map(|q| (q[0] - 0.5).abs())
            .fold(0.0, f64::max);
        let (mut under, mut beside) = ((0.0, 0.0), (0.0, 0.0));
        while sim.time() < 5.0 {
            for _ in 0..20 {
                sim.step().unwrap();
            }
            for x in sim.field(splashdown::Field::Positions).chunks(2) {
                let across = (x[0] - 0.5).abs();
                if across < 0.05 && x[1] < row && row - x[1] < 1.6 * d {
                    under.0 += row - x[1];
                    under.1 += 1.0;
                }
                let level_with_sides = x[1] > bottom + 0.01 && x[1] < bottom + 0.06;
                if level_with_sides && across > side && across - side < 1.6 * d {
                    beside.0 += across - side;
                    beside.1 += 1.0;
                }
            }
        }
        println!(
            "held box 8 d deep, {wall}: particles {:.3} d inside the surface; first fluid row \
             {:.3} d off them under the bottom, {:.3} d beside the sides",
            (row - bottom) / d,
            under.0 / under.1 / d,
            beside.0 / beside.1 / d
        );
    }
}
