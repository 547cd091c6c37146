//! Two-way coupling: action and reaction per boundary particle (eqs. 23-24), momentum of
//! fluid + body conserved (eq. 25), volumes recomputed only where sets meet, rapier idle
//! without moving bodies.

use nalgebra::Vector2;
use sph_core::forces::{pressure_acceleration, Viscosity};
use sph_core::neighbors::{Neighbors, PairSlice};
use sph_core::{wcsph, BoundaryModel, SimulationBuilder, SolverKind};
use sph_coupling::rapier2d::prelude::*;
use sph_coupling::{d2, BodySpec, Coupled2, RigidWorld};

type V = Vector2<f64>;

/// Every boundary particle's stored reaction `f_b` (eq. 24) is the exact negative of the
/// forces its pairs exert on the fluid, recomputed here pair by pair from the fluid side
/// with one-pair neighbour views: `m_i a_ib = −m_i m̂_b (P_i + Π_ib) ∇W_ib` (eqs. 16, 18, 23).
#[test]
fn reactions_are_the_negative_of_fluid_forces() {
    let d = 0.01;
    let square: Vec<V> = (0..40)
        .map(|k| {
            let s = (k % 10) as f64 * d;
            match k / 10 {
                0 => V::new(0.15 + s, 0.15),
                1 => V::new(0.25, 0.15 + s),
                2 => V::new(0.25 - s, 0.25),
                _ => V::new(0.15, 0.25 - s),
            }
        })
        .collect();
    let mut builder = SimulationBuilder::<f64, 2>::new(d, 1000.0)
        .solver(SolverKind::Wcsph)
        .sound_speed(20.0)
        .viscosity(0.1)
        .gravity(V::new(0.0, -9.81))
        .fluid_block(V::new(0.0, 0.0), V::new(0.4, 0.14))
        .container(V::new(0.0, 0.0), V::new(0.4, 0.4), false)
        .moving_boundary("square", square.clone());
    // The square is pushed into the block below to load every kind of pair at once, which
    // compresses the fluid next to it past twice the rest density: beyond the blow-up
    // guard's default, which this synthetic state is not a case for.
    builder.params_mut().density_error_limit = 10.0;
    let mut sim = builder.build().unwrap();
    // Move the square down into the fluid with a velocity, so viscosity acts too.
    let moved: Vec<V> = square.iter().map(|x| x - V::new(0.0, 0.04)).collect();
    let vel = vec![V::new(0.1, -0.3); moved.len()];
    sim.move_boundary_set(1, &moved, &vel).unwrap();
    let mut before = sim.clone();
    before.refresh();
    sim.step().unwrap();

    let p = before.params();
    let (f, b) = (before.fluid(), before.boundary());
    let visc = Viscosity::new(p);
    let eos = wcsph::EquationOfState::new(p);
    let q: Vec<f64> = f
        .densities
        .iter()
        .map(|&r| eos.p_over_rho2(eos.pressure(r), r))
        .collect();
    let mut from_fluid = vec![V::zeros(); b.len()];
    let empty = PairSlice {
        index: &[],
        w: &[],
        grad: &[],
    };
    for i in 0..f.len() {
        let nbr = before.neighbors().of(i);
        for k in 0..nbr.boundary.len() {
            let one = Neighbors {
                fluid: empty,
                boundary: PairSlice {
                    index: &nbr.boundary.index[k..=k],
                    w: &nbr.boundary.w[k..=k],
                    grad: &nbr.boundary.grad[k..=k],
                },
                ..nbr
            };
            let a = pressure_acceleration(i, &one, f.mass, &q, &[], &b.masses, &[])
                + visc.acceleration(i, &one, f, b);
            from_fluid[nbr.boundary.index[k] as usize] += a * f.mass;
        }
    }
    let mut worst: f64 = 0.0;
    let mut scale: f64 = 0.0;
    for (fb, ff) in sim.boundary().forces.iter().zip(&from_fluid) {
        worst = worst.max((fb + ff).norm());
        scale = scale.max(fb.norm());
    }
    println!("largest |f_b + Σ m_i a_ib| = {worst:.3e} N for |f_b| up to {scale:.3e} N");
    assert!(scale > 0.0, "the square must touch the fluid");
    // Both sides evaluate the same products in a different order: round-off only.
    assert!(
        worst <= 1e-12 * scale,
        "action and reaction differ by {worst:e} N"
    );
}

fn free_body_scene(model: BoundaryModel, solver: SolverKind) -> Coupled2<f64> {
    free_body_scene_with(model, solver, sph_core::PressureGradient::Symmetric)
}

fn free_body_scene_with(
    model: BoundaryModel,
    solver: SolverKind,
    gradient: sph_core::PressureGradient,
) -> Coupled2<f64> {
    let d = 0.01;
    let mut world = d2::World::new();
    let body = world.physics.insert_body(
        RigidBodyBuilder::dynamic()
            .translation(Vector::new(0.3, 0.02))
            .rotation(0.3),
    );
    world.physics.insert_collider(
        ColliderBuilder::cuboid(0.05, 0.03).density(800.0).build(),
        Some(body),
    );
    // A blob flying at the body, off-centre so it spins: no gravity, no walls.
    let mut fluid = SimulationBuilder::<f64, 2>::new(d, 1000.0)
        .solver(solver)
        .sound_speed(30.0)
        .viscosity(0.1)
        .boundary_model(model)
        .gravity(V::zeros())
        .fluid_block_with_velocity(V::new(0.0, 0.0), V::new(0.12, 0.12), V::new(2.0, 0.0));
    fluid.params_mut().pressure_gradient = gradient;
    Coupled2::new(
        fluid,
        world,
        vec![BodySpec {
            handle: body,
            name: "box".into(),
            carve: false,
            motion: None,
        }],
    )
    .unwrap()
}

/// Steps `c` `steps` times and checks that the total linear and angular momentum of the
/// fluid and the body stay within `steps · 1e-7` of their first values (relative to `|p|`,
/// and to `0.3 m · |p|` for the angular momentum about the origin, |x| ~ 0.3 m), after the
/// blob hit the body. Prints the drifts under `label`.
fn check_momentum(label: &str, c: &mut Coupled2<f64>, steps: usize) {
    let first = c.step().unwrap().fluid.clone();
    let (p0, l0) = (
        V::new(first.linear_momentum[0], first.linear_momentum[1]),
        first.angular_momentum[2],
    );
    let (mut dp, mut dl, mut iterations, mut max_force) = (0.0f64, 0.0f64, 0usize, 0.0f64);
    for _ in 1..steps {
        let s = c.step().unwrap().fluid.clone();
        dp = dp.max((V::new(s.linear_momentum[0], s.linear_momentum[1]) - p0).norm());
        dl = dl.max((s.angular_momentum[2] - l0).abs());
        iterations += s.iterations as usize;
        max_force = max_force.max(c.bodies()[0].force.norm());
    }
    let state = c.world().state(c.bodies()[0].handle);
    println!(
        "{label}: |p0| = {:.4}, max |Δp| = {dp:.2e}, |L0| = {:.4}, max |ΔL| = {dl:.2e}, body v = {:.3?}, ω = {:.3}, max |F| = {max_force:.1} N, {:.1} iterations a step, t = {:.2} s",
        p0.norm(),
        l0.abs(),
        state.linear_velocity.as_slice(),
        state.angular_velocity.z,
        iterations as f64 / (steps - 1) as f64,
        c.fluid().time()
    );
    assert!(
        state.linear_velocity.norm() > 0.05,
        "the blob must have hit the body"
    );
    let bound = steps as f64 * 1e-7;
    assert!(dp <= bound * p0.norm(), "linear momentum drifted by {dp:e}");
    assert!(
        dl <= bound * 0.3 * p0.norm(),
        "angular momentum drifted by {dl:e}"
    );
}

/// A fluid blob hits a free box in empty space: the total linear and angular momentum of
/// fluid + body stay constant. The pair forces cancel exactly (eq. 23) and are central, so
/// the only drift is round-off, dominated by rapier's f32 body state: each step rounds
/// `v`, `ω` and the pose to 2^-24 relative, so over N steps the drift is bounded by about
/// `N · 6e-8 · |p|`; we allow `N · 1e-7 · |p|` (N = 600 here: 6e-5).
#[test]
fn momentum_of_fluid_and_body_is_conserved() {
    for model in [BoundaryModel::Single, BoundaryModel::Multi] {
        let mut c = free_body_scene(model, SolverKind::Wcsph);
        check_momentum(model.name(), &mut c, 600);
    }
}

/// The same under PCISPH with the strong coupling, over 1,000 steps: the body's velocity
/// is predicted inside the pressure iteration, but the force rapier receives is still the
/// sum of the converged pair reactions (eq. 24), each the negative of the fluid's pair
/// term, so the total momentum drifts by rapier's f32 round-off only (same bound as above).
#[test]
fn momentum_is_conserved_under_strong_coupling() {
    let mut c = free_body_scene(BoundaryModel::Single, SolverKind::pcisph(0.01));
    assert_eq!(c.mode(), sph_coupling::CouplingMode::Strong);
    check_momentum("PCISPH strong", &mut c, 1000);
}

/// The same with the renormalised pressure sums (`PressureGradient::Renormalised`): each
/// `P_i` enters weighted by its own `c_i`, but every pair term is still the negative of its
/// partner's (the sum `c_i P_i + c_j P_j` is symmetric), so the same round-off bound holds.
#[test]
fn momentum_is_conserved_with_renormalised_pressure_sums() {
    let mut c = free_body_scene_with(
        BoundaryModel::Single,
        SolverKind::pcisph(0.01),
        sph_core::PressureGradient::Renormalised,
    );
    check_momentum("PCISPH strong, renormalised", &mut c, 1000);
}

/// The same in 3D with a ball (isotropic inertia, so rapier's rotation update keeps `I ω`
/// exact): a blob hits it off-centre; same round-off bound as in 2D.
#[test]
fn momentum_is_conserved_in_3d() {
    use nalgebra::Vector3;
    use sph_coupling::rapier3d::prelude as r3;
    use sph_coupling::{d3, Coupled3};
    let mut world = d3::World::new();
    let ball = world.physics.insert_body(
        r3::RigidBodyBuilder::dynamic().translation(r3::Vector::new(0.17, 0.04, 0.06)),
    );
    world.physics.insert_collider(
        r3::ColliderBuilder::ball(0.04).density(800.0).build(),
        Some(ball),
    );
    let fluid = SimulationBuilder::<f64, 3>::new(0.01, 1000.0)
        .sound_speed(30.0)
        .viscosity(0.1)
        .gravity(Vector3::zeros())
        .fluid_block_with_velocity(
            Vector3::zeros(),
            Vector3::new(0.08, 0.08, 0.08),
            Vector3::new(2.0, 0.0, 0.0),
        );
    let mut c = Coupled3::new(
        fluid,
        world,
        vec![BodySpec {
            handle: ball,
            name: "ball".into(),
            carve: false,
            motion: None,
        }],
    )
    .unwrap();
    let first = c.step().unwrap().fluid.clone();
    let (p0, l0) = (
        Vector3::from(first.linear_momentum),
        Vector3::from(first.angular_momentum),
    );
    let steps = 300;
    let (mut dp, mut dl) = (0.0f64, 0.0f64);
    for _ in 1..steps {
        let s = c.step().unwrap().fluid.clone();
        dp = dp.max((Vector3::from(s.linear_momentum) - p0).norm());
        dl = dl.max((Vector3::from(s.angular_momentum) - l0).norm());
    }
    let state = c.world().state(c.bodies()[0].handle);
    println!("3D: |p0| = {:.4}, max |Δp| = {dp:.2e}, |L0| = {:.4}, max |ΔL| = {dl:.2e}, ball v = {:.3?}, ω = {:.3?}", p0.norm(), l0.norm(), state.linear_velocity.as_slice(), state.angular_velocity.as_slice());
    assert!(
        state.linear_velocity.norm() > 0.05,
        "the blob must have hit the ball"
    );
    let bound = steps as f64 * 1e-7;
    assert!(dp <= bound * p0.norm(), "linear momentum drifted by {dp:e}");
    assert!(
        dl <= bound * 0.2 * p0.norm(),
        "angular momentum drifted by {dl:e}"
    );
}

/// After a moving set moves, its volumes and those of the sets it meets are exactly those
/// a fresh build at the new positions computes: the contact-only update (cost ∝ particles
/// near other sets) misses nothing.
#[test]
fn contact_volumes_match_a_fresh_computation() {
    let d = 0.01;
    let bar: Vec<V> = (0..21).map(|k| V::new(0.1 + k as f64 * d, 0.1)).collect();
    let build = |pts: &[V]| {
        SimulationBuilder::<f64, 2>::new(d, 1000.0)
            .fluid_block(V::new(0.0, 0.2), V::new(0.1, 0.3))
            .container(V::new(0.0, 0.0), V::new(0.4, 0.4), false)
            .moving_boundary("bar", pts.to_vec())
            .build()
            .unwrap()
    };
    let mut sim = build(&bar);
    let zero = vec![V::zeros(); bar.len()];
    for k in 1..=12 {
        // Down towards the floor, through contact, then into the corner.
        let offset = V::new(-0.008 * k as f64, -0.0085 * k as f64);
        let pts: Vec<V> = bar.iter().map(|x| x + offset).collect();
        sim.move_boundary_set(1, &pts, &zero).unwrap();
        sim.refresh();
        let fresh = build(&pts);
        let worst = sim
            .boundary()
            .volumes
            .iter()
            .zip(&fresh.boundary().volumes)
            .map(|(a, b)| ((a - b) / b).abs())
            .fold(0.0, f64::max);
        assert!(
            worst < 1e-12,
            "step {k}: volumes differ by {worst:e} (relative)"
        );
        if k == 12 {
            assert!(
                !sim.boundary().contacts().is_empty(),
                "the bar must end in contact with the walls"
            );
        }
    }
}

/// A scene whose bodies are all fixed never steps rapier.
#[test]
fn fixed_bodies_never_step_rapier() {
    let mut world = d2::World::new();
    let plate = world
        .physics
        .insert_body(RigidBodyBuilder::fixed().translation(Vector::new(0.2, 0.1)));
    world.physics.insert_collider(
        ColliderBuilder::segment(Vector::new(-0.1, 0.0), Vector::new(0.1, 0.0)).build(),
        Some(plate),
    );
    let fluid = SimulationBuilder::<f64, 2>::new(0.01, 1000.0)
        .sound_speed(20.0)
        .gravity(V::new(0.0, -9.81))
        .fluid_block(V::new(0.1, 0.13), V::new(0.3, 0.25))
        .container(V::new(0.0, 0.0), V::new(0.4, 0.4), false);
    let mut c = Coupled2::new(
        fluid,
        world,
        vec![BodySpec {
            handle: plate,
            name: "plate".into(),
            carve: false,
            motion: None,
        }],
    )
    .unwrap();
    for _ in 0..20 {
        assert!(!c.step().unwrap().rigid_stepped);
    }
    assert_eq!(c.rigid_steps(), 0);
}

/// A ball falling from high above the tank is parked (its samples stay where they were
/// placed, no placement or volume work) until it comes within reach of the fluid; from then
/// on it is placed every step.
#[test]
fn far_bodies_are_parked_until_they_reach_the_fluid() {
    let mut world = d2::World::new();
    let ball = world.physics.insert_body(
        RigidBodyBuilder::dynamic()
            .translation(Vector::new(0.2, 0.9))
            .linvel(Vector::new(0.0, -3.0)),
    );
    world.physics.insert_collider(
        ColliderBuilder::ball(0.04).density(700.0).build(),
        Some(ball),
    );
    let fluid = SimulationBuilder::<f64, 2>::new(0.01, 1000.0)
        .sound_speed(20.0)
        .gravity(V::new(0.0, -9.81))
        .fluid_block(V::new(0.0, 0.0), V::new(0.4, 0.2))
        .container(V::new(0.0, 0.0), V::new(0.4, 1.0), false);
    let mut c = Coupled2::new(
        fluid,
        world,
        vec![BodySpec {
            handle: ball,
            name: "ball".into(),
            carve: false,
            motion: None,
        }],
    )
    .unwrap();
    let set = c.bodies()[0].set;
    let first =
        c.fluid().boundary().positions[c.fluid().boundary().sets[set].range.clone()].to_vec();
    let (mut parked, mut placed) = (0, 0);
    while c.fluid().time() < 0.25 {
        c.step().unwrap();
        let b = &c.bodies()[0];
        let now = &c.fluid().boundary().positions[c.fluid().boundary().sets[set].range.clone()];
        if b.parked {
            parked += 1;
            assert_eq!(now, &first[..], "a parked body's samples must not move");
        } else {
            placed += 1;
        }
    }
    let b = &c.bodies()[0];
    let state = c.world().state(b.handle);
    let y = state.translation[1];
    println!("{parked} steps parked, {placed} placed; ball at y = {y:.3} m");
    assert!(
        parked > 50 && placed > 50,
        "the ball must be parked high up and placed near the fluid"
    );
    assert!(!b.parked);
}
