//! The Martin & Moyce (1952) dam break, n² = 2: the surge front against the experiment
//! (shared/data/dam_break_martin_moyce_1952_n2_2.csv), and no particle leaves the tank.

use crate::common;
use sph_study as study;
use splashdown::core::Simulation;

/// The front `Z = x_front / a` every [`study::FRONT_SAMPLE_DT`] of `T = t √(2g/a)` up to the
/// experiment's last time, for `solver`; the column height at the back wall over its
/// initial height against `τ = T/√2`; and the most escaped and penetrating particles.
type Histories = (Vec<(f64, f64)>, Vec<(f64, f64)>, usize, usize);

fn front_history<T: splashdown::core::Real>(solver: &str) -> Histories {
    let mut scene = common::scene("dam_break_2d");
    scene.solver = solver.parse().unwrap();
    front_history_of::<T>(&scene)
}

fn front_history_of<T: splashdown::core::Real>(scene: &splashdown::Scene) -> Histories {
    let a = scene.fluid[0].max[0] - scene.fluid[0].min[0];
    let d = scene.spacing;
    let end = study::martin_moyce().last().unwrap().0;
    let mut sim: Simulation<T, 2> = scene.build().unwrap();
    let scale = (2.0 * 9.81 / a).sqrt();
    let mut out = Vec::new();
    let mut heights = Vec::new();
    let height = scene.fluid[0].max[1] - scene.fluid[0].min[1];
    let (mut escaped, mut penetrating) = (0, 0);
    for k in 1..=(end / study::FRONT_SAMPLE_DT).ceil() as usize {
        let t = k as f64 * study::FRONT_SAMPLE_DT;
        common::run_until(&mut sim, t / scale, |s| {
            escaped = escaped.max(s.stats().escaped_particles);
            penetrating = penetrating.max(s.stats().penetrating_particles);
        });
        // The front is the leading particle's outer edge (half a spacing past its centre).
        let front = sim
            .fluid()
            .positions
            .iter()
            .map(|x| splashdown::core::to_f64(x[0]))
            .fold(f64::MIN, f64::max)
            + 0.5 * d;
        out.push((t, front / a));
        // The column's top at the back wall: the highest particle within 2 d of it.
        let top = sim
            .fluid()
            .positions
            .iter()
            .filter(|x| splashdown::core::to_f64(x[0]) < scene.fluid[0].min[0] + 2.0 * d)
            .map(|x| splashdown::core::to_f64(x[1]))
            .fold(f64::MIN, f64::max)
            + 0.5 * d;
        heights.push((t / 2f64.sqrt(), (top - scene.fluid[0].min[1]) / height));
    }
    (out, heights, escaped, penetrating)
}

fn check(solver: &str) {
    let (hist, heights, escaped, penetrating) = front_history::<f64>(solver);
    let fit = study::front_error(&hist).unwrap();
    let height = study::height_error(&heights).unwrap();
    for (tau, he) in study::martin_moyce_height() {
        if let Some(hs) = study::interpolate(&heights, tau) {
            println!(
                "{solver}: tau = {tau:.2}  H exp {he:.2}  sim {hs:.3}  ({:+.1}%)",
                100.0 * (hs / he - 1.0)
            );
        }
    }
    println!(
        "{solver}: no fitted parameter: front RMS {:.2}% over every tabulated T, column height RMS {:.2}%",
        100.0 * fit.rms_all,
        100.0 * height
    );
    // Ritter's ideal shallow-water release, Z = 1 + 2T (front speed 2 √(g 2a)), bounds any
    // front from above: a real front is slowed by its non-hydrostatic tip and the floor.
    assert!(
        hist.iter().all(|&(t, z)| z <= 1.0 + 2.0 * t),
        "{solver}: the front outruns Ritter's ideal release"
    );
    for (t, ze) in study::martin_moyce() {
        let zs = study::interpolate(&hist, t - fit.lag).unwrap_or(f64::NAN);
        println!(
            "{solver}: T = {t:.2}  Z exp {ze:.2}  sim at T - lag {zs:.3}  ({:+.1}%)",
            100.0 * (zs / ze - 1.0)
        );
    }
    println!(
        "{solver}: lag {:.3} (early data: {:.3}), relative RMS front error for T >= 1.4: {:.2}% ({:.2}% without the lag)",
        fit.lag,
        fit.early_lag,
        100.0 * fit.rms,
        100.0 * fit.rms_unshifted
    );
    // The experiment's early lag (study::front_error): its gate lifted in finite time, so
    // its front starts late and then runs at the release's speed. The fitted delay must be
    // one the early data show (at most their delay at T = 0.84), and with it the front
    // must meet the study's 3% target. The front is read to half a spacing (d/2a = 1.25%
    // of a, 0.3-0.8% of Z over T >= 1.4), well inside that.
    assert!(
        fit.lag <= fit.early_lag,
        "{solver}: fitted lag {} above the early data's {}",
        fit.lag,
        fit.early_lag
    );
    assert!(fit.rms < 0.03, "{solver}: front RMS error {}", fit.rms);
    // The front moves forward monotonically.
    assert!(hist.windows(2).all(|w| w[1].1 >= w[0].1 - 0.02));
    assert_eq!(escaped, 0, "{solver}: particles left the tank");
    assert_eq!(penetrating, 0, "{solver}: particles crossed a wall");
}

#[test]
fn dam_break_front_wcsph() {
    check("wcsph");
}

/// The walls' viscosity is friction the surge feels: with free-slip walls
/// (`boundary_viscosity = 0`, the walls push through pressure alone) the front must lead
/// the shipped no-slip front at every tabulated time from T = 1.4 on by more than one
/// spacing (the front is read to half a spacing; measured: 0.09 a = 3.6 d at T = 1.98,
/// 0.18 a = 7 d at T = 2.98). A factor the fluid-wall pairs ignored would leave the two
/// fronts equal.
#[test]
fn free_slip_walls_let_the_front_run_ahead() {
    let mut scene = common::scene("dam_break_2d");
    let (no_slip, ..) = front_history_of::<f64>(&scene);
    scene.boundary_viscosity = 0.0;
    let (free_slip, ..) = front_history_of::<f64>(&scene);
    let a = scene.fluid[0].max[0] - scene.fluid[0].min[0];
    for (t, _) in study::martin_moyce().into_iter().filter(|&(t, _)| t >= 1.4) {
        let (Some(z0), Some(z1)) = (
            study::interpolate(&no_slip, t),
            study::interpolate(&free_slip, t),
        ) else {
            continue;
        };
        println!("T = {t:.2}: Z no-slip {z0:.3}, free-slip {z1:.3}");
        assert!(
            z1 - z0 > scene.spacing / a,
            "T = {t}: free-slip front {z1:.3} not a spacing ahead of no-slip {z0:.3}"
        );
    }
}

#[test]
fn dam_break_front_pcisph() {
    check("pcisph");
}

/// DFSPH's front against the experiment, as the other solvers': at its default warm start
/// of ¼ the lag the fit needs is 0.186 (the early data's 0.200), the RMS error for T ≥ 1.4
/// with it 1.6%, and without a fitted parameter 9.0% (PCISPH: 8.8%). With the warm start
/// of ½ the lag was 0.205 and the test failed (10.5% without the lag): the divergence-free
/// solve, which corrects only compressing velocity fields, pushes the front (8.8% with it
/// turned off), the more the more pressure it carries over.
#[test]
fn dam_break_front_dfsph() {
    check("dfsph");
}

/// DFSPH's longer steps (`[dfsph] cfl = 0.6`, the 2D speed scene's setting, and 0.8, the
/// 3D one's, against the default 0.4) leave the flow where it was: the front and
/// column-height errors against Martin & Moyce, with no fitted parameter, move by less
/// than one point each. A point is 0.4 spacings of front at T = 3 (a/d = 40, Z ≈ 3.2), the
/// same order as reading the front to half a spacing, and a tenth of the front's 8-11% lead
/// that the study reports; a step change that moved the flow would show as a lead or lag of
/// several points, as the divergence-free solve's 2 points do (`dam_break_front_dfsph`).
#[test]
fn dfsph_longer_steps_keep_the_flow() {
    let mut errors = Vec::new();
    for cfl in [None, Some(0.6), Some(0.8)] {
        let mut scene = common::scene("dam_break_2d");
        scene.solver = "dfsph".parse().unwrap();
        scene.dfsph.cfl = cfl;
        let (hist, heights, escaped, penetrating) = front_history_of::<f64>(&scene);
        let front = study::front_error(&hist).unwrap().rms_all;
        let height = study::height_error(&heights).unwrap();
        println!(
            "dfsph cfl {:.1}: front RMS {:.2}%, column height RMS {:.2}% (no fitted parameter)",
            scene.step_cfl(),
            100.0 * front,
            100.0 * height
        );
        assert_eq!(
            (escaped, penetrating),
            (0, 0),
            "cfl {cfl:?}: particles left the fluid"
        );
        errors.push((front, height));
    }
    let (f0, h0) = errors[0];
    for &(f1, h1) in &errors[1..] {
        assert!((f1 - f0).abs() < 0.01, "front error {f0} -> {f1}");
        assert!((h1 - h0).abs() < 0.01, "height error {h0} -> {h1}");
    }
}

/// The 3D speed scene's steps (`[dfsph] cfl = 0.8`) against 0.6 and the default 0.4, on
/// `scenes/dam_break_3d.toml` at twice its spacing (8,000 particles), over its first
/// 0.5 s: no particle leaves the fluid, and the front (the 99th percentile of `x` among the
/// particles within 4 d of the floor, so that one splash particle does not decide it) lies
/// within half a spacing of the default steps' at 0.25 s and 0.5 s. Half a spacing is how
/// well a front of particles is read; the flow's own speed (`√(2 g H)` = 4.4 m/s, 0.9 m
/// in 0.2 s) would carry a front that a step change delayed by one step of 4 ms 0.35 d
/// further. Measured (steps 141, 114, 106 at 0.4, 0.6, 0.8): 1.330, 1.332, 1.334 m at
/// 0.25 s and 2.115, 2.112, 2.102 m at 0.5 s, within 0.26 d of each other.
#[test]
fn dfsph_longer_steps_keep_the_3d_flow() {
    let mut fronts = Vec::new();
    for cfl in [None, Some(0.6), Some(0.8)] {
        let mut scene = common::scene("dam_break_3d");
        scene.spacing *= 2.0;
        scene.dfsph.cfl = cfl;
        let d = scene.spacing;
        let mut sim: Simulation<f64, 3> = scene.build().unwrap();
        let mut left = 0;
        let mut at = Vec::new();
        for t in [0.25, 0.5] {
            common::run_until(&mut sim, t, |s| {
                left = left.max(s.stats().escaped_particles + s.stats().penetrating_particles);
            });
            let mut xs: Vec<f64> = sim
                .fluid()
                .positions
                .iter()
                .filter(|x| x[2] < 4.0 * d)
                .map(|x| x[0])
                .collect();
            xs.sort_by(f64::total_cmp);
            at.push(xs[(0.99 * xs.len() as f64) as usize]);
        }
        println!(
            "3D dam break, d = {d} m, dfsph cfl {:.1}: {} steps, front (99th percentile on \
             the floor) {:.4} m at 0.25 s, {:.4} m at 0.5 s",
            scene.step_cfl(),
            sim.steps(),
            at[0],
            at[1]
        );
        assert_eq!(left, 0, "cfl {cfl:?}: particles left the fluid");
        fronts.push((d, at));
    }
    let (d, base) = &fronts[0];
    for (_, at) in &fronts[1..] {
        for (a, b) in at.iter().zip(base) {
            assert!((a - b).abs() < 0.5 * d, "front {b} -> {a}");
        }
    }
}

/// Single precision follows double precision: the same scene in f32 gives the same front
/// within 2% of the travelled distance at every tabulated time (f32 round-off over 5,000
/// steps perturbs individual particles, not the bulk flow).
#[test]
fn dam_break_f32_matches_f64() {
    let (h64, ..) = front_history::<f64>("wcsph");
    let (h32, _, escaped, _) = front_history::<f32>("wcsph");
    for ((t, z64), (_, z32)) in h64.iter().zip(&h32) {
        println!("T = {t:.2}: Z f64 {z64:.3}  f32 {z32:.3}");
        assert!(
            (z32 - z64).abs() < 0.02 * z64,
            "T = {t}: f32 {z32} vs f64 {z64}"
        );
    }
    assert_eq!(escaped, 0);
}

/// What sets the front's lead over Martin & Moyce, one change at a time from the shipped
/// scene (WCSPH, a/d = 40, α = 0.05, no-slip walls): the walls' viscosity (free-slip
/// `boundary_viscosity = 0`, four times rougher), the artificial viscosity everywhere, a
/// laminar viscosity, the sound speed, and the resolution. A measurement for
/// docs/results.md (no fitted parameter; the front over every tabulated T and over
/// T >= 1.4, and the column height), not a bound: `cargo test --release --test suite
/// dam_break::what_sets_the_front -- --ignored --nocapture`.
#[test]
#[ignore = "a measurement of a few minutes; its figures are in docs/results.md"]
fn what_sets_the_front() {
    let base = common::scene("dam_break_2d");
    let a = base.fluid[0].max[0] - base.fluid[0].min[0];
    type Change = fn(&mut splashdown::Scene);
    let cases: [(&str, Change); 9] = [
        ("shipped", |_| {}),
        ("free-slip walls", |s| s.boundary_viscosity = 0.0),
        ("walls 4x rougher", |s| s.boundary_viscosity = 4.0),
        ("alpha 0.02", |s| s.viscosity = 0.02),
        ("alpha 0.2", |s| s.viscosity = 0.2),
        ("laminar nu = 1e-4 m2/s", |s| s.kinematic_viscosity = 1e-4),
        ("c x 2", |s| s.sound_speed *= 2.0),
        ("a/d = 20", |s| s.spacing *= 2.0),
        ("a/d = 80", |s| s.spacing *= 0.5),
    ];
    for (label, change) in cases {
        let mut scene = base.clone();
        change(&mut scene);
        let (hist, heights, escaped, _) = front_history_of::<f64>(&scene);
        let fit = study::front_error(&hist).unwrap();
        let height = study::height_error(&heights).unwrap();
        let z_at = |t: f64| study::interpolate(&hist, t).unwrap_or(f64::NAN);
        println!(
            "{label} (a/d = {:.0}): front RMS {:.2}% (T >= 1.4: {:.2}%), height RMS {:.2}%, \
             Z(0.84) {:.3} Z(1.98) {:.3} Z(2.98) {:.3}, escaped {escaped}",
            a / scene.spacing,
            100.0 * fit.rms_all,
            100.0 * fit.rms_unshifted,
            100.0 * height,
            z_at(0.84),
            z_at(1.98),
            z_at(2.98)
        );
    }
}
