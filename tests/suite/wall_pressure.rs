//! The pressure a wall carries, point by point, and the fluid's pressure next to it, in the
//! settled hydrostatic tanks: against `ρ0 g (H − y)` with the surface level `H` fixed before
//! the run from the fluid's volume (not read off the run).
//!
//! The wall pressure is each wall sample's reaction (eq. 24) normal to its wall divided by
//! the area it represents, `d_w^(D−1)` (samples `d_w` apart): unlike the floor's total load,
//! which equals the column's weight by momentum balance whatever the model, its profile up a
//! side wall and its spread along the floor are not fixed by any balance law. Both boundary
//! pressure models are measured; the extrapolated one is held to the targets, eq. (16)'s
//! figures are printed for the record (docs/results.md).

use crate::common;
use splashdown::core::{
    pcisph::lattice_density_ratio, real, to_f64, BoundaryPressure, DensityForm, Real, Simulation,
};

const G: f64 = 9.81;

#[derive(Debug)]
struct Profile {
    /// Mean over wall samples away from corners and the surface of
    /// `|p_wall − ρ0 g (H − y)| / (ρ0 g (H − y))`.
    wall_mean_rel: f64,
    /// The largest such relative error.
    wall_max_rel: f64,
    /// Mean signed `(p_wall − p_exact)/p_exact`.
    wall_signed: f64,
    /// Mean of `(p_i − p_exact)/(ρ0 g H)` over fluid particles within 3 d of a wall.
    near_wall_signed: f64,
    /// Mean of `|p_i − p_exact| / (ρ0 g H)` over the same particles (time averages).
    near_wall_rel: f64,
    /// Interior (more than 3 d from walls and surface) mean `|p_i − p_exact| / (ρ0 g H)`,
    /// in the last frame alone.
    interior_frame: f64,
}

fn profile<T: Real, const D: usize>(name: &str, solver: &str, model: BoundaryPressure) -> Profile {
    profile_with::<T, D>(name, solver, model, DensityForm::Summation, 0.0)
}

fn profile_with<T: Real, const D: usize>(
    name: &str,
    solver: &str,
    model: BoundaryPressure,
    form: DensityForm,
    delta: f64,
) -> Profile {
    let mut scene = common::scene(name);
    scene.solver = solver.parse().unwrap();
    scene.boundary_pressure = model;
    scene.density_form = form;
    scene.density_diffusion = delta;
    let mut sim: Simulation<T, D> = scene.build().unwrap();
    let d = scene.spacing;
    let rho0 = scene.rest_density;
    let c = scene.sound_speed;
    let block = &scene.fluid[0];
    // The surface level from the fluid's volume, before the run: N d^D over the base of the
    // fluid region, times the ratio of the lattice density (what a lattice at spacing d
    // reads, PCISPH's target) to the column's mean density (WCSPH: compressed by
    // ρ0 g H/(2c²) on average, eq. 3). The walls keep the base's width fixed.
    let base: f64 = (0..D - 1).map(|a| block.max[a] - block.min[a]).product();
    let h0 = sim.fluid().len() as f64 * d.powi(D as i32) / base;
    let lattice = to_f64(lattice_density_ratio(sim.kernel(), real::<T>(d)));
    let mean_density = if solver == "wcsph" {
        1.0 + G * h0 / (2.0 * c * c)
    } else {
        lattice
    };
    // The continuity form starts at ρ0, not at the lattice's density, and conserves it.
    let start = if form == DensityForm::Continuity {
        1.0
    } else {
        lattice
    };
    let surface = block.min[D - 1] + h0 * start / mean_density;
    let exact = |y: f64| rho0 * G * (surface - y);
    let scale = rho0 * G * h0;

    let end = scene.run.end_time.unwrap();
    let avg_from = end - 0.5;
    let nb = sim.boundary().len();
    let nf = sim.fluid().len();
    let mut f_sum = vec![[0.0f64; 3]; nb];
    let mut p_sum = vec![0.0; nf];
    let mut samples = 0.0;
    common::run_until(&mut sim, end, |s| {
        if s.time() > avg_from {
            for (b, f) in s.boundary().forces.iter().enumerate() {
                for a in 0..D {
                    f_sum[b][a] += to_f64(f[a]);
                }
            }
            let fl = s.fluid();
            for i in 0..nf {
                p_sum[fl.ids[i] as usize] += to_f64(fl.pressures[i]);
            }
            samples += 1.0;
        }
    });
    // Wall samples: which face each lies on (floor or a side), from the container's fluid
    // region `[lo, hi]` (the faces the walls push on) and the first layer's box.
    let (wlo, whi) = sim.walls()[0];
    let (lo, hi) = (&scene.container[0].min, &scene.container[0].max);
    let area = (d * scene.wall_spacing).powi(D as i32 - 1);
    let (mut rel_sum, mut rel_n, mut rel_max, mut signed) = (0.0, 0.0, 0.0f64, 0.0);
    for (b, f_b) in f_sum.iter().enumerate() {
        let x: Vec<f64> = (0..D)
            .map(|a| to_f64(sim.boundary().positions[b][a]))
            .collect();
        let on = |a: usize, v: T| (x[a] - to_f64(v)).abs() < 0.25 * d;
        // The normal pressure on the face the sample lies on; corners and the lid skipped.
        let mut faces = Vec::new();
        if on(D - 1, wlo[D - 1]) {
            faces.push((D - 1, -1.0));
        }
        for a in 0..D - 1 {
            if on(a, wlo[a]) {
                faces.push((a, -1.0));
            }
            if on(a, whi[a]) {
                faces.push((a, 1.0));
            }
        }
        let [(axis, sign)] = faces[..] else { continue };
        // Three spacings from every other face and four below the surface: the corners'
        // and the surface's partly filled supports are not what this measures.
        let clear = (0..D).all(|a| {
            a == axis
                || (x[a] > lo[a] + 3.0 * d
                    && (a == D - 1 || x[a] < hi[a] - 3.0 * d)
                    && (a != D - 1 || x[a] < surface - 4.0 * d))
        });
        if !clear {
            continue;
        }
        let p_wall = sign * f_b[axis] / samples / area;
        let y = if axis == D - 1 { lo[D - 1] } else { x[D - 1] };
        let rel = (p_wall - exact(y)).abs() / exact(y);
        rel_sum += rel;
        signed += (p_wall - exact(y)) / exact(y);
        rel_n += 1.0;
        rel_max = rel_max.max(rel);
    }
    let fl = sim.fluid();
    let (mut nw_signed, mut nw_rel, mut nw_n) = (0.0, 0.0, 0.0);
    let (mut int_sum, mut int_n) = (0.0, 0.0);
    for i in 0..nf {
        let x: Vec<f64> = (0..D).map(|a| to_f64(fl.positions[i][a])).collect();
        let depth = surface - x[D - 1];
        if depth < 4.0 * d {
            continue;
        }
        let wall = (0..D - 1)
            .map(|a| (x[a] - lo[a]).min(hi[a] - x[a]))
            .fold(x[D - 1] - lo[D - 1], f64::min);
        let p_exact = exact(x[D - 1]);
        if wall < 3.0 * d {
            let p = p_sum[fl.ids[i] as usize] / samples;
            nw_signed += (p - p_exact) / scale;
            nw_rel += (p - p_exact).abs() / scale;
            nw_n += 1.0;
        } else {
            int_sum += (to_f64(fl.pressures[i]) - p_exact).abs() / scale;
            int_n += 1.0;
        }
    }
    let p = Profile {
        wall_mean_rel: rel_sum / rel_n,
        wall_max_rel: rel_max,
        wall_signed: signed / rel_n,
        near_wall_signed: nw_signed / nw_n,
        near_wall_rel: nw_rel / nw_n,
        interior_frame: int_sum / int_n,
    };
    println!(
        "{name} {solver} {} {}: wall p/exact mean |err| {:.4} max {:.4} signed {:+.4} ({rel_n} samples); \
         near-wall fluid signed {:+.4}, mean |err| {:.4} of rho0 g H; \
         interior single frame {:.4} of rho0 g H",
        model.name(),
        form.name(),
        p.wall_mean_rel,
        p.wall_max_rel,
        p.wall_signed,
        p.near_wall_signed,
        p.near_wall_rel,
        p.interior_frame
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
        let one_sided = profile::<f64, 2>("hydrostatic_2d", solver, BoundaryPressure::OneSided);
        assert!(
            one_sided.near_wall_signed > 0.05,
            "{solver}: eq. (16) near-wall overpressure {:.4} no longer seen",
            one_sided.near_wall_signed
        );
        let p = profile::<f64, 2>("hydrostatic_2d", solver, BoundaryPressure::Extrapolated);
        assert!(
            p.near_wall_signed.abs() < 0.03,
            "{solver}: near-wall pressure off by {:.4} of rho0 g H",
            p.near_wall_signed
        );
        assert!(
            p.wall_mean_rel < 0.02,
            "{solver}: wall pressure profile off by {:.4} on average",
            p.wall_mean_rel
        );
    }
}

/// The 3D tank under PCISPH (17 spacings deep): the near-wall overpressure of eq. (16)
/// (measured +10% of `ρ0 g H`) falls within 3% with extrapolated wall pressures (measured
/// −0.5%). The wall profile is not held to 2% here: the extrapolated walls over-read by
/// 4.5% on average (eq. 16: 1.6%), a known gap (docs/results.md): the single layer's
/// `Σ_b m̂_b ∇W_ib`, calibrated for the density sum (15), does not match the gradient sum
/// of the missing fluid in 3D.
#[test]
fn wall_pressure_3d() {
    let one_sided = profile::<f64, 3>("hydrostatic_3d", "pcisph", BoundaryPressure::OneSided);
    assert!(one_sided.near_wall_signed > 0.05, "{one_sided:?}");
    let p = profile::<f64, 3>("hydrostatic_3d", "pcisph", BoundaryPressure::Extrapolated);
    assert!(p.near_wall_signed.abs() < 0.03, "{p:?}");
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
    let p = profile_with::<f64, 2>(
        "hydrostatic_2d",
        "wcsph",
        BoundaryPressure::Extrapolated,
        DensityForm::Continuity,
        delta,
    );
    assert!(p.interior_frame < 0.01, "{p:?}");
    assert!(p.near_wall_signed.abs() < 0.03, "{p:?}");
    assert!(p.wall_mean_rel < 0.02, "{p:?}");
    let undamped = profile_with::<f64, 2>(
        "hydrostatic_2d",
        "wcsph",
        BoundaryPressure::Extrapolated,
        DensityForm::Continuity,
        0.0,
    );
    assert!(undamped.interior_frame > 0.015, "{undamped:?}");
}
