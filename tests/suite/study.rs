//! Periodic domains, laminar viscosity and the validation scenes of the runtime-vs-error
//! study, against exact solutions; and the study's quick mode.

use crate::common;
use sph_study::{self as study, Channel, Mode};
use splashdown::core::{BoundaryModel, SimulationBuilder, Vector};
use splashdown::scene::{Precision, Solver};
use splashdown::{Field, SceneSimulation};
use std::f64::consts::PI;

type V2 = Vector<f64, 2>;

/// A lattice filling a doubly periodic box has no surface: every particle has the full
/// neighbourhood, so every density equals the lattice's to round-off (a seam missing
/// partners would read several percent low), and with no force anywhere nothing moves.
#[test]
fn periodic_lattice_is_uniform() {
    let mut sim = SimulationBuilder::<f64, 2>::new(0.02, 1000.0)
        .gravity(V2::zeros())
        .fluid_block(V2::zeros(), V2::new(0.2, 0.3))
        .periodic(0, 0.0, 0.2)
        .periodic(1, 0.0, 0.3)
        .build()
        .unwrap();
    let rho = &sim.fluid().densities;
    let (lo, hi) = rho
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &r| (a.min(r), b.max(r)));
    assert!((hi - lo) / lo < 1e-12, "densities {lo}..{hi}");
    for _ in 0..20 {
        sim.step().unwrap();
    }
    let speed = sim
        .fluid()
        .velocities
        .iter()
        .map(|v| v.norm())
        .fold(0.0, f64::max);
    assert!(speed < 1e-12, "max speed {speed}");
}

/// Minimum images and wrapping: a particle leaving through one face re-enters through the
/// other, keeps its neighbours across the seam, and the fluid's momentum is conserved.
#[test]
fn particles_cross_the_seam() {
    let u = 1.0;
    let mut sim = SimulationBuilder::<f64, 2>::new(0.02, 1000.0)
        .gravity(V2::zeros())
        .fluid_block_with_velocity(V2::zeros(), V2::new(0.2, 0.2), V2::new(u, 0.3))
        .periodic(0, 0.0, 0.2)
        .periodic(1, 0.0, 0.2)
        .build()
        .unwrap();
    let rho0 = sim.fluid().densities[0];
    while sim.time() < 0.3 {
        sim.step().unwrap();
    }
    let x = &sim.fluid().positions;
    assert!(x
        .iter()
        .all(|p| (0.0..0.2).contains(&p[0]) && (0.0..0.2).contains(&p[1])));
    // The block translated by 1.5 periods; a uniform translation changes no density
    // (pair counts may change at exactly 2h, where W = 0, by round-off).
    let worst = sim
        .fluid()
        .densities
        .iter()
        .map(|r| (r / rho0 - 1.0).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-12, "density changed by {worst}");
    let p = sim.stats().linear_momentum;
    let m = sim.fluid().mass * sim.fluid().len() as f64;
    assert!(
        (p[0] / m - u).abs() < 1e-12 && (p[1] / m - 0.3).abs() < 1e-12,
        "{p:?}"
    );
}

/// A shear wave `u = U sin(ky)` in a periodic box decays as `exp(−ν k² t)` (the viscous
/// term alone: no pressure gradient, no walls). The laminar viscosity's Laplacian is
/// second-order accurate; at 50 particles per wavelength and h = 1.3 d its discretisation
/// error stays below 1% of ν, so the amplitude after one e-folding agrees within 1%. The
/// particles sit on the axis-aligned lattice, whose rows the shear slides past each other
/// undeformed (on the vortex's turned lattice, without shifting, the shear disorders the
/// particles at once and the wave decays at twice the rate).
#[test]
fn shear_wave_decays_at_the_laminar_rate() {
    let mut scene = common::scene("taylor_green_2d");
    scene.fluid[0].taylor_green_speed = None;
    scene.fluid[0].lattice = splashdown::scene::Lattice::Square;
    scene.particle_shifting = 0.0;
    let mut sim = SceneSimulation::new(&scene).unwrap();
    let k = 2.0 * PI;
    let x = sim.field(Field::Positions);
    let v: Vec<f64> = x.chunks(2).flat_map(|p| [(k * p[1]).sin(), 0.0]).collect();
    sim.set_field(Field::Velocities, &v).unwrap();
    let nu = scene.kinematic_viscosity;
    let t_end = 1.0 / (nu * k * k);
    while sim.time() < t_end {
        sim.step().unwrap();
    }
    let (x, v) = (sim.field(Field::Positions), sim.field(Field::Velocities));
    let n = x.len() / 2;
    let amplitude = 2.0
        * (0..n)
            .map(|i| v[2 * i] * (k * x[2 * i + 1]).sin())
            .sum::<f64>()
        / n as f64;
    let exact = (-nu * k * k * sim.time()).exp();
    println!("shear wave amplitude {amplitude:.5}, exact {exact:.5}");
    assert!(
        (amplitude / exact - 1.0).abs() < 0.01,
        "amplitude {amplitude}, exact {exact}"
    );
}

/// The Taylor-Green vortex fills its box, and its exact pressure
/// `p = −ρ0 U²/4 (cos 2kx + cos 2ky)` falls `ρ0 U²/2` below the mean in the vortex cores:
/// `δρ/ρ0 = −U²/(2c²) = −0.5%` at `c = 10 U`. Started from a lattice at rest density (zero
/// pressure), the field builds up as a sound wave, which overshoots by at most as much
/// again (−1.0%; measured −0.98% at 30 per side). The bound, `0.985 ρ0` over the first
/// 0.1 s, leaves half as much again for the discrete start (15 particles per wavelength of
/// the pressure field). With the clamp of a free surface the cores lose that suction and
/// cavitate at once (0.93 ρ0), which the same bound must catch.
#[test]
fn taylor_green_cores_hold_tension_without_free_surface() {
    let least_density = |free_surface: bool| {
        let mut scene = common::scene("taylor_green_2d");
        scene.spacing = 1.0 / 30.0;
        scene.free_surface = free_surface;
        let mut sim = SceneSimulation::new(&scene).unwrap();
        let mut least = f64::INFINITY;
        while sim.time() < 0.1 {
            sim.step().unwrap();
            least = sim
                .field(Field::Densities)
                .into_iter()
                .fold(least, f64::min);
        }
        least / scene.rest_density
    };
    let (open, closed) = (least_density(false), least_density(true));
    println!("least density over rho0 up to t = 0.1 s: {open:.4} unclamped, {closed:.4} clamped");
    assert!(open > 0.985, "unclamped: least density {open} rho0");
    assert!(
        closed < 0.985,
        "clamped: least density {closed} rho0 (the check cannot see cavitation)"
    );
}

/// The Taylor-Green vortex starts on a lattice turned by 36.87° (`lattice = "turned"`). On
/// the axis-aligned lattice the inflow at the four stagnation points presses rows of
/// particles head-on into each other, and at 50 per side they burst out at t ≈ 0.13 s
/// (single particles 35% compressed, kinetic energy 3.3x the exact one at 0.15 s and 10%
/// short of it at 0.3 s). Turned, the vortex's own density range is `±U²/(2c²) = ±0.5%`,
/// doubled by the start from zero pressure: a compression bound of 3% leaves room for
/// particle-scale noise and catches such a burst. The kinetic energy at t = 0.3 s must be
/// within the study's 5% of the exact `E0 exp(−4νk²t)` (measured +2.6%).
#[test]
fn taylor_green_vortex_keeps_its_lattice_at_the_stagnation_points() {
    let mut scene = common::scene("taylor_green_2d");
    scene.spacing = 1.0 / 50.0;
    let mut sim = SceneSimulation::new(&scene).unwrap();
    let mut worst = 0.0f64;
    while sim.time() < 0.3 {
        worst = worst.max(sim.step().unwrap().max_density_error);
    }
    let k = 2.0 * PI;
    let e0 = 0.25 * scene.rest_density * 1.0;
    let exact = e0 * (-4.0 * scene.kinematic_viscosity * k * k * sim.time()).exp();
    let ratio = sim.stats().kinetic_energy / exact;
    println!(
        "max compression {worst:.4}, E/E_exact {ratio:.4} at t = {:.3} s",
        sim.time()
    );
    assert!(worst < 0.03, "max compression {worst}");
    assert!((ratio - 1.0).abs() < 0.05, "E/E_exact = {ratio}");
}

/// The exact series used for the channels reproduces the tabulated Morris et al. (1997)
/// profiles (their 4-digit rounding: within 1e-4 in units of 1e-5 m/s).
#[test]
fn channel_series_matches_the_tabulated_solution() {
    let text =
        std::fs::read_to_string(common::data_path("poiseuille_couette_morris1997.csv")).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let times: Vec<f64> = header[2..]
        .iter()
        .map(|h| h.trim_start_matches("t=").parse().unwrap_or(f64::INFINITY))
        .collect();
    let mut checked = 0;
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        let couette = cells[0] == "couette";
        let y: f64 = cells[1].parse::<f64>().unwrap() * 1e-3;
        for (t, cell) in times.iter().zip(&cells[2..]) {
            let t = if t.is_finite() { *t } else { 1e3 };
            let channel = Channel {
                couette,
                height: 1e-3,
                spacing: 0.0,
                nu: 1e-6,
                force: 1e-4,
                lid: 1.25e-5,
            };
            let (u, _) = channel.velocity(y, t);
            let table: f64 = cell.parse().unwrap();
            assert!(
                (u / 1e-5 - table).abs() < 1e-4,
                "{} y/L = {} t = {t}: {} vs {table}",
                cells[0],
                cells[1],
                u / 1e-5
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 2 * 11 * 5);
}

/// Poiseuille and Couette channels against the exact transients at the tabulated times,
/// walls half a spacing beyond the fluid region's faces (the convention of
/// `study::Channel`). The study's target is a 2% RMS error of the profile (relative
/// to the peak speed); at 20 particles across the channel it is near 0.5% here.
#[test]
fn channels_follow_the_exact_transients() {
    for name in ["poiseuille_2d", "couette_2d"] {
        let scene = common::scene(name);
        let mut sim = SceneSimulation::new(&scene).unwrap();
        for t in [0.0225, 0.045, 0.1125, 0.225] {
            while sim.time() < t {
                sim.step().unwrap();
            }
            let l2 = study::channel_profile_error(&sim, &scene).unwrap();
            println!("{name} t = {t}: L2 {:.3}%", 100.0 * l2);
            assert!(l2 < 0.02, "{name} at t = {t}: L2 error {l2}");
        }
        assert_eq!(
            sim.stats().escaped_particles + sim.stats().penetrating_particles,
            0
        );
    }
}

/// The study's quick mode: a row per configuration, every error finite, errors that fall
/// with resolution for the hydrostatic tank (the corrected `single` model) and the
/// Poiseuille channel, and a wall pressure metric that sees the uncorrected model.
#[test]
fn quick_study() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let rows = study::run(Mode::Quick, &dir, |_| ()).unwrap();
    // hydrostatic 2 + Poiseuille 2 + Couette 1 + dam break 1 resolutions with walls, the
    // floating box and the paper's tank 1 each with walls and bodies, Taylor-Green 1
    // without either.
    let expected = 6 * study::configurations(true, false).len()
        + 2 * study::configurations(true, true).len()
        + study::configurations(false, false).len();
    assert_eq!(rows.len(), expected);
    for r in &rows {
        assert!(r.error.is_finite() && r.failure.is_empty(), "{r:?}");
        // Where a scene has a second metric, every run reports it.
        assert!(
            r.secondary_metric.is_empty() || r.secondary_error.is_finite(),
            "{r:?}"
        );
    }
    assert!(rows.iter().any(|r| r.pareto));
    let path =
        std::env::temp_dir().join(format!("splashdown-quick-study-{}.csv", std::process::id()));
    study::write_csv(&rows, &path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(text.lines().count(), rows.len() + 1);
    // Every line has the header's 16 fields (commas inside quoted fields do not count).
    let fields = |l: &str| {
        1 + l
            .chars()
            .scan(false, |quoted, c| {
                *quoted ^= c == '"';
                Some(c == ',' && !*quoted)
            })
            .filter(|&sep| sep)
            .count()
    };
    assert!(
        text.lines().all(|l| fields(l) == 16),
        "a CSV line without 16 fields"
    );
    // The file reads back to the same rows (a partial rerun keeps the others from it), and
    // a damaged line is named.
    let back = study::parse_csv(&text).unwrap();
    assert_eq!(study::csv_lines(&back), study::csv_lines(&rows));
    let damaged = text.replacen('\n', "\nnot,a,row\n", 1);
    let e = study::parse_csv(&damaged).unwrap_err();
    assert!(e.contains("line 2"), "{e}");
    std::fs::remove_file(&path).ok();
    for scene in ["hydrostatic_2d", "poiseuille_2d"] {
        for (setting, boundary, precision) in study::configurations(true, false) {
            // PCISPH and DFSPH in f32 on the channel sit at their round-off floor from the
            // start (PCISPH 0.10% at 10 across, 0.13% at 20, DFSPH 0.11% and 0.13%; 0.04% in
            // f64): a kernel sum carries a relative round-off of ~1e-7, which the pressure
            // factors δ and α/Δt², both ∝ 1/Δt², turn into pressure gradients comparable
            // with the channel's driving force of 1e-4 m/s². Both are far inside the 2%
            // target; the error cannot fall there.
            if scene == "poiseuille_2d"
                && setting.solver != Solver::Wcsph
                && precision == Precision::F32
            {
                continue;
            }
            // The wall pressure point by point converges with the corrected single layer;
            // the uncorrected one and `multi` at h = d (measured 3.3% and 2.9% at 10
            // across, 4.1% and 3.2% at 20, WCSPH) do not, which the next check uses.
            if scene == "hydrostatic_2d" && boundary != BoundaryModel::Single {
                continue;
            }
            let errors: Vec<(u32, f64)> = rows
                .iter()
                .filter(|r| {
                    r.scene == scene
                        && r.solver == setting.label
                        && r.boundary == boundary.name()
                        && r.precision == precision.to_string()
                })
                .map(|r| (r.resolution, r.error))
                .collect();
            assert!(
                errors.len() >= 2 && errors.windows(2).all(|w| w[1].1 < w[0].1),
                "{scene} {} {} {precision}: {errors:?}",
                setting.label,
                boundary.name()
            );
        }
    }
    // The metric tells the paper's corrected layer from the uncorrected one: under every
    // eq. (16) setting in f64 the uncorrected wall reads its pressure profile worse, at
    // both resolutions (measured 1.6-4.5 times the corrected error; 1.3 asked), where the floor's
    // total load, the metric it replaces, is the column's weight for both.
    for r in rows.iter().filter(|r| {
        r.scene == "hydrostatic_2d"
            && r.boundary == BoundaryModel::SingleUncorrected.name()
            && r.precision == "f64"
    }) {
        let corrected = rows
            .iter()
            .find(|c| {
                c.scene == r.scene
                    && c.resolution == r.resolution
                    && c.solver == r.solver
                    && c.boundary == BoundaryModel::Single.name()
                    && c.precision == "f64"
            })
            .unwrap();
        assert!(
            r.error > 1.3 * corrected.error,
            "{r:?} against {corrected:?}"
        );
    }
    let orders = study::convergence_orders(&rows);
    assert!(orders.iter().any(|o| o.0 == "hydrostatic_2d" && o.4 > 0.0));
}
