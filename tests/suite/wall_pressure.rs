//! The pressure a wall carries, point by point, and the fluid's pressure next to it, in the
//! settled hydrostatic tanks: against `ρ0 g (H − y)` with the surface level `H` fixed before
//! the run from the fluid's volume (not read off the run).
//!
//! The readings are the study's ([`sph_study::hydrostatic`]): each wall point's reaction
//! (eq. 24) over the area it represents, which no balance law fixes point by point, unlike
//! the floor's total load. Both boundary pressure models are measured; the extrapolated
//! one is held to the targets, eq. (16)'s figures are printed for the record
//! (docs/results.md).

use crate::common;
use sph_study::hydrostatic::{FluidError, Hydrostatic, WallError};
use splashdown::core::{BoundaryPressure, DensityForm};
use splashdown::{Field, SceneSimulation};

/// The time-averaged wall profile and near-wall fluid, the last frame's interior.
#[derive(Debug)]
struct Profile {
    wall: WallError,
    fluid: FluidError,
}

fn profile(name: &str, solver: &str, model: BoundaryPressure) -> Profile {
    profile_with(name, solver, model, DensityForm::Summation, 0.0)
}

/// A larger smoothing length does not take eq. (16)'s near-wall overpressure away: the
/// shipped 2D tank at `h/d` = 1, 1.2 and 1.3 under each solver (the kernel gradient's moment
/// of a settled packing is within 0.1-1.3% of 1 from `h = 1.1 d`, docs/results.md, where
/// it is 0.982 at `h = d`). Measured: near-wall fluid +8.4 / +8.8 / +10.0% of `ρ0 g H`
/// (PCISPH), +9.1 / +9.4 / +11.7% (DFSPH), +9.5 / +9.7 / +11.1% (WCSPH); one frame's
/// interior 3.0 / 3.9 / 3.0% (PCISPH), 2.5 / 11.4 / 48.8% (DFSPH, its `[dfsph]` η of 0.1%),
/// 5.0 / 1.8 / 4.0% (WCSPH); wall profile 0.7-1.6% throughout. The overpressure is
/// asserted above 5% at every `h/d` (the bound of [`wall_pressure_2d`]). For docs/known-gaps.md:
/// `cargo test --test suite wall_pressure::larger_smoothing -- --ignored --nocapture`.
#[test]
#[ignore = "measurement: nine 2 s runs of the 2D tank, about a minute"]
fn larger_smoothing_lengths_at_the_walls() {
    for solver in ["pcisph", "dfsph", "wcsph"] {
        for ratio in [1.0, 1.2, 1.3] {
            let mut scene = common::scene("hydrostatic_2d");
            scene.smoothing_ratio = ratio;
            let label = format!("hydrostatic_2d at h/d = {ratio}");
            let p = profile_of(scene, &label, solver, BoundaryPressure::OneSided);
            assert!(
                p.fluid.near_wall_signed > 0.05,
                "{label}, {solver}: the near-wall overpressure is gone ({:+.4})",
                p.fluid.near_wall_signed
            );
        }
    }
}

/// Runs the shipped tank `name` to its end time and reads it, averaging over the last
/// 0.5 s (about eight periods of the column's acoustic mode, `4 H / c`).
fn profile_with(
    name: &str,
    solver: &str,
    model: BoundaryPressure,
    form: DensityForm,
    delta: f64,
) -> Profile {
    let mut scene = common::scene(name);
    scene.density_form = form;
    scene.density_diffusion = delta;
    profile_of(scene, name, solver, model)
}

/// [`profile_with`] for a `scene` read already, `name` its label in the printout.
fn profile_of(
    mut scene: splashdown::Scene,
    name: &str,
    solver: &str,
    model: BoundaryPressure,
) -> Profile {
    let form = scene.density_form;
    scene.solver = solver.parse().unwrap();
    scene.boundary_pressure = model;
    let mut sim = SceneSimulation::new(&scene).unwrap();
    let tank = Hydrostatic::new(&scene, &sim).unwrap();
    let end = scene.run.end_time.unwrap();
    let mut wall = Vec::new();
    let mut fluid = Vec::new();
    let mut samples = 0.0;
    let add = |sum: &mut Vec<f64>, v: Vec<f64>| {
        sum.resize(v.len(), 0.0);
        sum.iter_mut().zip(v).for_each(|(s, v)| *s += v);
    };
    sim.step_while(|s| {
        if s.time() > end - 0.5 {
            add(&mut wall, tank.wall_pressures(s));
            add(&mut fluid, s.field(Field::Pressures));
            samples += 1.0;
        }
        s.time() < end
    })
    .unwrap();
    let mean = |v: Vec<f64>| v.into_iter().map(|x| x / samples).collect::<Vec<_>>();
    let p = Profile {
        wall: tank.wall_error(&mean(wall)),
        fluid: tank.fluid_error(&sim, &mean(fluid)),
    };
    println!(
        "{name} {solver} {} {}: wall p/exact mean |err| {:.4} max {:.4} signed {:+.4} ({} points); \
         near-wall fluid signed {:+.4}, mean |err| {:.4} of rho0 g H; \
         interior single frame {:.4} of rho0 g H",
        model.name(),
        form.name(),
        p.wall.mean,
        p.wall.max,
        p.wall.signed,
        p.wall.points,
        p.fluid.near_wall_signed,
        p.fluid.near_wall_mean,
        p.fluid.interior_mean
    );
    p
}

/// Eq. (16)'s defect, and what the extrapolated wall pressure makes of it.
///
/// - Near-wall fluid (within 3 d of a wall, time-averaged): eq. (16) pushes with `p_i`
///   alone, so the near-wall rows compress until their pressure carries the column: a mean
///   overpressure of +8% to +10% of `ρ0 g H` (measured). Asserted above 5%, so that this
///   metric is shown to see the defect. With extrapolated wall pressures the mean must be
///   within 3% of `ρ0 g H` (the target; measured −1.0% WCSPH, −2.2% PCISPH).
/// - The wall's pressure profile (reactions over sample area, 130 samples away from corners
///   and the surface): mean relative error within 2% (the target; measured 1.0% WCSPH,
///   1.4% PCISPH; eq. (16) 1.2%, 1.6%: its compressed near-wall rows do carry the load).
#[test]
fn wall_pressure_2d() {
    for solver in ["wcsph", "pcisph"] {
        let one_sided = profile("hydrostatic_2d", solver, BoundaryPressure::OneSided);
        assert!(
            one_sided.fluid.near_wall_signed > 0.05,
            "{solver}: eq. (16) near-wall overpressure {:.4} no longer seen",
            one_sided.fluid.near_wall_signed
        );
        let p = profile("hydrostatic_2d", solver, BoundaryPressure::Extrapolated);
        assert!(
            p.fluid.near_wall_signed.abs() < 0.03,
            "{solver}: near-wall pressure off by {:.4} of rho0 g H",
            p.fluid.near_wall_signed
        );
        assert!(
            p.wall.mean < 0.02,
            "{solver}: wall pressure profile off by {:.4} on average",
            p.wall.mean
        );
    }
}

/// The 3D tank under PCISPH (17 spacings deep): the near-wall overpressure of eq. (16)
/// (measured +10% of `ρ0 g H`) falls within 3% with extrapolated wall pressures (measured
/// −0.5%). The wall profile is not held to 2% here: the extrapolated walls over-read by
/// 4.5% on average (eq. 16: 1.6%), a known gap (docs/modelling.md: in this small tank the
/// floor samples next to the side walls carry less than `ρ0 g H`, and those read, away
/// from the corners, more).
#[test]
fn wall_pressure_3d() {
    let one_sided = profile("hydrostatic_3d", "pcisph", BoundaryPressure::OneSided);
    assert!(one_sided.fluid.near_wall_signed > 0.05, "{one_sided:?}");
    let p = profile("hydrostatic_3d", "pcisph", BoundaryPressure::Extrapolated);
    assert!(p.fluid.near_wall_signed.abs() < 0.03, "{p:?}");
}

/// A single frame's interior pressure (more than 3 d from walls, floor and surface, at
/// t = 2 s) under WCSPH with the continuity form and δ-SPH diffusion: within 1% of `ρ0 g H`
/// (the target; measured 0.92% at the default δ = 0.5), against 3.6% with eq. (15)'s
/// densities (printed by `wall_pressure_2d`). Without the diffusion (δ = 0) the same frame
/// reads 1.9%, asserted above 1.5%: the metric sees the acoustic noise that the diffusion
/// damps, so the bound is the diffusion's doing. The wall targets of `wall_pressure_2d`
/// hold too (measured: near-wall +0.3%, wall profile 0.7%).
#[test]
fn continuity_pressure_noise_2d() {
    let delta = splashdown::core::SolverParams::<f64, 2>::new(1.0, 1.0).density_diffusion;
    let p = profile_with(
        "hydrostatic_2d",
        "wcsph",
        BoundaryPressure::Extrapolated,
        DensityForm::Continuity,
        delta,
    );
    assert!(p.fluid.interior_mean < 0.01, "{p:?}");
    assert!(p.fluid.near_wall_signed.abs() < 0.03, "{p:?}");
    assert!(p.wall.mean < 0.02, "{p:?}");
    let undamped = profile_with(
        "hydrostatic_2d",
        "wcsph",
        BoundaryPressure::Extrapolated,
        DensityForm::Continuity,
        0.0,
    );
    assert!(undamped.fluid.interior_mean > 0.015, "{undamped:?}");
}

/// The 3D tank under WCSPH with the continuity form and δ-SPH diffusion (extrapolated walls,
/// as the form requires), 17 spacings deep, at t = 1.6 s:
///
/// - one frame's interior pressure: measured 1.02% of `ρ0 g H`, against 3.0% with eq. (15)'s
///   densities and eq. (16)'s walls in the same frame (measured once; not rerun here to keep
///   the suite's time). Asserted below 1.5%, which the summation does not meet: the 1%
///   target itself is missed by a hair in 3D (docs/known-gaps.md);
/// - the near-wall fluid within 3% of hydrostatic (measured +0.6%; eq. 16: +11%).
///
/// The wall profile is not held to 2%: the extrapolated walls over-read it by 5.7% here
/// (eq. 16: 1.7%), the 3D gap of `wall_pressure_3d`.
#[test]
fn continuity_pressure_noise_3d() {
    let delta = splashdown::core::SolverParams::<f64, 3>::new(1.0, 1.0).density_diffusion;
    let p = profile_with(
        "hydrostatic_3d",
        "wcsph",
        BoundaryPressure::Extrapolated,
        DensityForm::Continuity,
        delta,
    );
    assert!(p.fluid.interior_mean < 0.015, "{p:?}");
    assert!(p.fluid.near_wall_signed.abs() < 0.03, "{p:?}");
}

/// One frame's interior pressure as the shipped 2D tank settles, a frame every 0.5 s to 6 s
/// under each solver's defaults (docs/known-gaps.md, "One frame's pressure noise").
/// Measured: WCSPH 8.6% of `ρ0 g H` at 0.5 s, 5.0% at 2 s, 1.7% at 6 s; PCISPH 2.0-3.0% to
/// 3 s, then 1.9%; DFSPH 3.5% at 0.5 s, 1.5% from 4 s on. What PCISPH and DFSPH keep is
/// frozen in the packing, not noise: it moves by less than 0.2 points of `ρ0 g H` between
/// 5 and 6 s (measured 0.00-0.03), asserted. Printed at 4 s: the pressure's spread within
/// rows of one spacing over the middle three fifths of the tank, from the floor up: WCSPH
/// 4-10% of `ρ0 g H` in rows 3-10, PCISPH 3-7% in rows 3-16, DFSPH 7-11% in rows 2-7 and
/// 2-4% to row 15; 0.5-1.6% above them under all three.
#[test]
#[ignore = "measurement: three 6 s runs of the 2D tank, about 90 seconds"]
fn one_frame_interior_as_the_tank_settles() {
    for solver in ["wcsph", "pcisph", "dfsph"] {
        let mut scene = common::scene("hydrostatic_2d");
        scene.solver = solver.parse().unwrap();
        let mut sim = SceneSimulation::new(&scene).unwrap();
        let tank = Hydrostatic::new(&scene, &sim).unwrap();
        let (d, scale) = (scene.spacing, tank.scale());
        let mut readings = Vec::new();
        let mut next = 0.5;
        sim.step_while(|s| {
            if s.time() >= next {
                let frame = s.field(Field::Pressures);
                readings.push(tank.fluid_error(s, &frame).interior_mean);
                if (next - 4.0f64).abs() < 1e-9 {
                    // Rows of one spacing over the middle three fifths of the tank.
                    let x = s.field(Field::Positions);
                    let rows = (tank.surface / d) as usize + 1;
                    let mut sums = vec![(0.0, 0.0, 0.0); rows];
                    for (i, c) in x.chunks(2).enumerate() {
                        let k = (c[1] / d) as usize;
                        if c[0] > 0.1 && c[0] < 0.4 && k < rows {
                            sums[k].0 += frame[i];
                            sums[k].1 += frame[i] * frame[i];
                            sums[k].2 += 1.0;
                        }
                    }
                    let spread: Vec<String> = sums
                        .iter()
                        .filter(|r| r.2 > 0.0)
                        .map(|&(s1, s2, n)| {
                            let mean = s1 / n;
                            format!("{:.3}", (s2 / n - mean * mean).max(0.0).sqrt() / scale)
                        })
                        .collect();
                    println!("{solver}: spread within rows at 4 s, floor upwards: {spread:?}");
                }
                next += 0.5;
            }
            s.time() < 6.0
        })
        .unwrap();
        let shown: Vec<String> = readings.iter().map(|r| format!("{:.4}", r)).collect();
        println!("{solver}: one frame's interior every 0.5 s to 6 s, of rho0 g H: {shown:?}");
        if solver != "wcsph" {
            let n = readings.len();
            assert!(
                (readings[n - 1] - readings[n - 3]).abs() < 0.002,
                "{solver}: {shown:?}"
            );
        }
    }
}
