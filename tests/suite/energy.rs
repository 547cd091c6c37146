//! Energy budgets: in a closed tank under gravity, the mechanical energy of fluid and
//! bodies can only fall (viscosity, the walls' friction and the pressure solves dissipate;
//! nothing drives the flow). A solver or a coupling that puts energy in fails here, where
//! a mean or a final state could still look right.

use splashdown::{Field, Scene, SceneSimulation};

/// The mechanical energy of fluid and bodies, with WCSPH's elastic energy
/// ([`sph_study::energy::mechanical_energy`]).
fn mechanical_energy(sim: &SceneSimulation, scene: &Scene) -> f64 {
    sph_study::energy::mechanical_energy(sim, scene).expect("nothing drives the scene")
}

/// `scenes/paper_tank.toml` under `solver` with `[coupling] mode`.
fn paper_tank(solver: &str, mode: &str) -> Scene {
    let text = std::fs::read_to_string(crate::common::scene_path("paper_tank")).unwrap();
    let text = text.replacen(
        "boundary = \"single\"",
        &format!("boundary = \"single\"\nsolver = \"{solver}\""),
        1,
    ) + &format!("\n[coupling]\nmode = \"{mode}\"\n");
    Scene::from_toml_str(&text, "paper_tank").unwrap()
}

/// What a run of `paper_tank` did with its energy over its first `end` seconds.
struct Budget {
    /// The largest rise of the mechanical energy over its lowest value before (J/m).
    rebound: f64,
    /// The most a pressure solve holding every compression below `η` can store and give
    /// back: the work `η ∫ p dV` of the hydrostatic column, `η Σ_i m g (H − y_i)` (J/m).
    bound: f64,
    /// The highest each body rose above its start, in spacings.
    rise: Vec<f64>,
    escaped: usize,
    penetrating: usize,
    /// Steps whose pressure solve stopped at its iteration cap.
    capped: usize,
}

fn budget(scene: &Scene, end: f64) -> Budget {
    let solver = splashdown::scene::name_of(&scene.solver);
    let mode = splashdown::scene::name_of(&scene.coupling.mode);
    let mut sim = SceneSimulation::new(scene).unwrap();
    let (eta, cap) = if solver == "dfsph" {
        (scene.dfsph.eta, scene.dfsph.max_iterations)
    } else {
        (scene.pcisph.eta, scene.pcisph.max_iterations)
    };
    let g = 9.81;
    let m = scene.rest_density * scene.spacing * scene.spacing;
    let y: Vec<f64> = sim
        .field(Field::Positions)
        .chunks(2)
        .map(|c| c[1])
        .collect();
    let top = y.iter().copied().fold(f64::MIN, f64::max) + 0.5 * scene.spacing;
    let bound = eta * y.iter().map(|y| m * g * (top - y)).sum::<f64>();
    let start = mechanical_energy(&sim, scene);
    let y0: Vec<f64> = sim.bodies().iter().map(|b| b.position[1]).collect();
    let mut out = Budget {
        rebound: 0.0,
        bound,
        rise: vec![0.0; y0.len()],
        escaped: 0,
        penetrating: 0,
        capped: 0,
    };
    // The energy gained since the start after each step, from 0 (the start itself).
    let (mut gains, mut next) = (vec![0.0], 0.0);
    while sim.time() < end {
        sim.step().unwrap();
        let gain = mechanical_energy(&sim, scene) - start;
        gains.push(gain);
        for (r, (b, y)) in out.rise.iter_mut().zip(sim.bodies().iter().zip(&y0)) {
            *r = r.max((b.position[1] - y) / scene.spacing);
        }
        let st = sim.stats();
        out.escaped = out.escaped.max(st.escaped_particles);
        out.penetrating = out.penetrating.max(st.penetrating_particles);
        out.capped += (solver != "wcsph" && st.iterations >= cap) as usize;
        if sim.time() >= next {
            println!(
                "{solver} {mode} t {:.2}: fluid kinetic {:.1}, total {gain:+.1} J/m",
                sim.time(),
                st.kinetic_energy,
            );
            next += 0.1;
        }
    }
    out.rebound = sph_study::energy::largest_rise(gains);
    println!(
        "{solver} {mode}: energy rose by up to {:.2} J/m over its running minimum (bound {:.1}); \
         bodies rose by up to {:.3?} d; {} capped steps",
        out.rebound, out.bound, out.rise, out.capped
    );
    out
}

/// `paper_tank` under `solver` with strong coupling, and its twin with the boxes at the
/// exact rest gap of the study's placement ([`sph_study::energy::rest_boxes_on_the_floor`]:
/// y = 0.061118 m against the scene's rounded 0.0611, 0.0018 d higher). A run whose pinched
/// fluid rows burst or not on such a difference is chaotic, so a budget counts as met only
/// if both twins meet it.
fn twins(solver: &str) -> [Scene; 2] {
    let scene = paper_tank(solver, "strong");
    let mut twin = scene.clone();
    sph_study::energy::rest_boxes_on_the_floor(&mut twin);
    assert!(
        twin.body[0].position[1] > scene.body[0].position[1],
        "the twin differs"
    );
    [scene, twin]
}

/// The paper's tank (the disc released 0.15 m above the surface, its impact at 0.17 s, the
/// splash against the walls, the boxes resting on the floor): nothing drives this closed
/// tank, so its mechanical energy (fluid and bodies, kinetic and potential) can only fall,
/// and a rise over its lowest value so far is energy put in by the method. Incompressible
/// solvers hold compressions of about `η` (1%, PCISPH's max norm, DFSPH's mean) without an
/// equation of state, and a compressed column may give the work of its compression back:
/// about `η ∫ p dV`, 88 J/m here, under three times the disc's drop energy (32 J/m).
/// Asserted under PCISPH with strong coupling and the scene's `[pcisph] head` over the
/// whole 1.5 s, both twins, with no capped step (docs/results.md).
#[test]
fn paper_tank_creates_no_energy_under_pcisph() {
    both_twins_hold_the_budget("pcisph");
}

/// Both twins of `paper_tank` under `solver` ([`twins`]) over the whole 1.5 s: the energy
/// put in below the bound, no escape, no penetration, no step at the iteration cap.
fn both_twins_hold_the_budget(solver: &str) {
    for (k, scene) in twins(solver).iter().enumerate() {
        let b = budget(scene, 1.5);
        assert!(
            b.rebound < b.bound,
            "{solver} twin {k}: {:.1} J/m put in",
            b.rebound
        );
        assert_eq!(
            (b.escaped, b.penetrating, b.capped),
            (0, 0, 0),
            "{solver} twin {k}"
        );
    }
}

/// DFSPH with the scene's settings (`peak_eta = 0.01`, `max_iterations = 300`) over the
/// whole 1.5 s, both twins: within the same bound, with no step at the iteration cap.
/// Measured: 20.3 and 15.6 J/m, 0 capped steps (docs/results.md).
#[test]
fn paper_tank_creates_no_energy_under_dfsph() {
    both_twins_hold_the_budget("dfsph");
}

/// The same at DFSPH's default cap of 100 iterations: the twin at the exact rest gap has 6
/// capped steps and puts 93.3 J/m in, over the bound (the shipped scene 8.5 J/m, 7 capped).
/// A measurement: `cargo test --test suite energy::paper_tank_energy_under_dfsph_at_the_default_cap
/// -- --ignored --nocapture`.
#[test]
#[ignore = "measurement, about 50 s"]
fn paper_tank_energy_under_dfsph_at_the_default_cap() {
    for scene in twins("dfsph").iter_mut() {
        scene.dfsph.max_iterations =
            splashdown::Scene::from_toml_str("dimension = 2\nspacing = 0.01\n", "defaults")
                .unwrap()
                .dfsph
                .max_iterations;
        budget(scene, 1.5);
    }
}

/// The metric can fail: PCISPH with the weak coupling at the default steps (the scene's
/// head bound taken out) puts 366 J/m in at the disc's impact, 11 times the drop's energy.
#[test]
fn the_budget_fails_the_weak_coupling_at_the_default_steps() {
    let mut scene = paper_tank("pcisph", "weak");
    scene.pcisph.head = None;
    let b = budget(&scene, 0.5);
    assert!(b.rebound > b.bound, "weak coupling: {:.1} J/m", b.rebound);
}

/// PCISPH with strong coupling at the default steps (the scene's head bound taken out):
/// within the bound for its first 0.5 s (9.8 J/m), it puts 633 J/m in at 0.65-0.7 s. The
/// boxes rest on their pinched fluid rows, whose compression crosses `η` every other step;
/// those steps reach the iteration cap (33 of the run's 1,362) and push the box up, the
/// others let it fall, and the chatter grows until the row under the second box bursts
/// (the fluid's kinetic energy jumps from 9 to 486 J/m, the box is thrown 6.6 d up).
/// Measured, not asserted: docs/results.md, "`paper_tank` under the incompressible solvers".
#[test]
#[ignore = "measurement, about 40 s"]
fn paper_tank_energy_under_pcisph_at_the_default_steps() {
    let mut scene = paper_tank("pcisph", "strong");
    scene.pcisph.head = None;
    let b = budget(&scene, 1.5);
    assert_eq!((b.escaped, b.penetrating), (0, 0));
}

/// The same under WCSPH, with the elastic energy of eq. (3) in the budget: the method
/// conserves energy up to its dissipation, so the rise is the integrator's round-off.
#[test]
#[ignore = "measurement, about 50 s"]
fn paper_tank_energy_under_wcsph() {
    let b = budget(&paper_tank("wcsph", "weak"), 0.5);
    assert!(b.rebound < 1e-2 * b.bound, "{:.3} J/m put in", b.rebound);
}

/// The energy guard ([`splashdown::core::SphError::EnergyGain`]): `paper_tank` under DFSPH's
/// mean norm alone, without the scene's bound on the largest compression, blows up at
/// 0.054 s (the fluid rows under the resting boxes pinched unseen by the mean; the fluid's
/// kinetic energy reached 40 MJ/m, from a start of 11 kJ/m above the floor, without any
/// other guard tripping: docs/known-gaps.md, "DFSPH with bodies"). The run must stop with
/// the energy named, within a few steps of the blow-up.
#[test]
fn a_solve_that_blows_up_is_stopped_by_the_energy_guard() {
    let mut scene = paper_tank("dfsph", "strong");
    scene.dfsph.peak_eta = None;
    let mut sim = SceneSimulation::new(&scene).unwrap();
    let err = loop {
        match sim.step() {
            Ok(_) => assert!(sim.time() < 0.1, "no error by t = 0.1 s"),
            Err(e) => break e,
        }
    };
    let text = err.to_string();
    println!("stopped at t = {:.4} s: {text}", sim.time());
    assert!(text.contains("mechanical energy"), "{text}");
    assert!(
        sim.time() > 0.05,
        "stopped before the blow-up, at {}",
        sim.time()
    );
}
