//! Water at rest in a closed tank (WCSPH, PCISPH and DFSPH in 2D, PCISPH and DFSPH in 3D): pressure follows
//! ρ0 g (H − y), the column keeps its height, walls neither starve nor spike the density next
//! to them, no particle crosses a wall, and the motion of the loading transient dies out.

use crate::common;
use splashdown::core::{Real, Simulation, SimulationBuilder, SolverKind, Vector};

const G: f64 = 9.81;

struct Report {
    interior_pressure_error: f64,
    wall_pressure_ratio: f64,
    height_error_in_d: f64,
    worst_wall_density: f64,
    min_gap: f64,
    max_gap: f64,
    penetrating: usize,
    ke_peak: f64,
    ke_end: f64,
    max_density_error_last: f64,
    mean_density_error_last: f64,
    divergence_error_last: f64,
    solver_density_error: f64,
}

fn hydrostatic<T: Real, const D: usize>(name: &str, solver: Option<&str>) -> Report {
    let mut scene = common::scene(name);
    if let Some(s) = solver {
        scene.solver = s.parse().unwrap();
    }
    let mut sim: Simulation<T, D> = scene.build().unwrap();
    let d = scene.spacing;
    let rho0 = scene.rest_density;
    let c = scene.sound_speed;
    let h_col = scene.fluid[0].max[D - 1] - scene.fluid[0].min[D - 1];
    let end = scene.run.end_time.unwrap();
    let interior_margin = if D == 2 { 4.0 } else { 6.0 };
    // WCSPH pressure rings at the acoustic period 4H/c (a few tens of ms) with little
    // damping; the equilibrium is the time average. Average over the last 0.5 s: several
    // periods, after the 0.3 s gravity ramp and a settling interval.
    let avg_from = end - 0.5;
    let n = sim.fluid().len();
    let mut p_sum = vec![0.0; n];
    let mut samples = 0.0;
    let (mut ke_peak, mut ke_end) = (0.0f64, 0.0);
    let mut penetrating = 0;
    let mut max_err_last: f64 = 0.0;
    let (mut mean_err_last, mut div_err_last) = (0.0f64, 0.0f64);
    let mut solver_err: f64 = 0.0;
    common::run_until(&mut sim, end, |s| {
        let st = s.stats();
        ke_peak = ke_peak.max(st.kinetic_energy);
        penetrating = penetrating.max(st.penetrating_particles);
        if st.time > avg_from {
            let f = s.fluid();
            for i in 0..n {
                p_sum[f.ids[i] as usize] += splashdown::core::to_f64(f.pressures[i]);
            }
            samples += 1.0;
            ke_end += st.kinetic_energy;
            max_err_last = max_err_last.max(st.max_density_error);
            mean_err_last = mean_err_last.max(st.mean_density_error);
            div_err_last = div_err_last.max(st.divergence_error);
            solver_err = solver_err.max(st.solver_density_error);
        }
    });
    ke_end /= samples;
    let f = sim.fluid();
    let (lo, hi) = sim.walls()[0];
    let lo: Vec<f64> = (0..D).map(|a| splashdown::core::to_f64(lo[a])).collect();
    let hi: Vec<f64> = (0..D).map(|a| splashdown::core::to_f64(hi[a])).collect();
    let pos = |i: usize| -> Vec<f64> {
        (0..D)
            .map(|a| splashdown::core::to_f64(f.positions[i][a]))
            .collect()
    };
    let top = (0..n).map(|i| pos(i)[D - 1]).fold(f64::MIN, f64::max) + 0.5 * d;
    let incompressible = sim.params().solver.is_incompressible();
    let (mut err_sum, mut err_n) = (0.0, 0.0);
    let (mut wall_p, mut wall_exact) = (0.0, 0.0);
    let mut worst_wall_density: f64 = 0.0;
    let (mut min_gap, mut max_gap) = (f64::MAX, 0.0f64);
    // Nearest-particle gap to each wall line (bottom and the sides; the lid is above the fluid).
    let mut nearest = vec![f64::MAX; 2 * D - 1];
    for i in 0..n {
        let x = pos(i);
        // Depth below the settled free surface: the corrected walls let the column sink by a
        // fraction of a spacing as the near-wall rows close in under load (measured below).
        let depth = top - x[D - 1];
        let exact = rho0 * G * depth;
        let p_avg = p_sum[f.ids[i] as usize] / samples;
        let wall_dist = (0..D - 1)
            .map(|a| (x[a] - lo[a]).min(hi[a] - x[a]))
            .fold(x[D - 1] - lo[D - 1], f64::min);
        let mut k = 0;
        for a in 0..D {
            nearest[k] = nearest[k].min(x[a] - lo[a]);
            k += 1;
            if a < D - 1 {
                nearest[k] = nearest[k].min(hi[a] - x[a]);
                k += 1;
            }
        }
        if depth < 4.0 * d {
            continue; // the free surface: partly filled supports
        }
        // Interior: away from the walls by `interior_margin`. Next to a wall the one-sided
        // wall force of eq. (16), which carries p_i but no wall pressure, is balanced by a
        // near-wall overpressure (reported as `near-wall p / exact`, +13% to +20%) that
        // relaxes over two support radii in 2D and three in 3D (measured: the signed error
        // profile of the 3D tank is -7% three rows above the floor and under 1% from six
        // rows up). The density there is checked separately below.
        if wall_dist > interior_margin * d {
            err_sum += (p_avg - exact).abs();
            err_n += 1.0;
        } else {
            wall_p += p_avg;
            wall_exact += exact;
        }
        if wall_dist < 2.0 * d {
            // Hydrostatic density at this depth: ρ0 (1 + g depth / c²) for the equation of
            // state (3); ρ0 for PCISPH, which holds ρ at ρ0 within η.
            let rho_h = if incompressible {
                rho0
            } else {
                rho0 * (1.0 + G * depth / (c * c))
            };
            let rho = splashdown::core::to_f64(f.densities[i]);
            worst_wall_density = worst_wall_density.max((rho / rho_h - 1.0).abs());
        }
    }
    for g in nearest {
        min_gap = min_gap.min(g);
        max_gap = max_gap.max(g);
    }
    Report {
        interior_pressure_error: err_sum / err_n / (rho0 * G * h_col),
        wall_pressure_ratio: wall_p / wall_exact,
        height_error_in_d: (top - h_col) / d,
        worst_wall_density,
        min_gap: min_gap / d,
        max_gap: max_gap / d,
        penetrating,
        ke_peak,
        ke_end,
        max_density_error_last: max_err_last,
        mean_density_error_last: mean_err_last,
        divergence_error_last: div_err_last,
        solver_density_error: solver_err,
    }
}

/// What the incompressible solver promises at rest: the norm its stop test bounds by `η`.
enum Promise {
    /// WCSPH: nothing (its compression follows the equation of state).
    None,
    /// PCISPH in the max norm: every particle's compression below `η`.
    Max(f64),
    /// DFSPH in the mean norm: the mean compression below `η`, and the divergence-free
    /// solve's density change per step below `η_v`.
    Mean { eta: f64, divergence_eta: f64 },
}

fn check(name: &str, r: &Report, promise: Promise) {
    println!(
        "{name}: interior |p - rho0 g (H-y)| / (rho0 g H) = {:.4}, near-wall p / exact = {:.4}, height error {:.3} d, \
         worst near-wall density error {:.5}, wall gaps {:.3}..{:.3} d, KE peak {:.4e} end {:.4e}, max density error {:.5}, \
         mean {:.2e}, solver error {:.5}, divergence error {:.2e}",
        r.interior_pressure_error, r.wall_pressure_ratio, r.height_error_in_d, r.worst_wall_density, r.min_gap, r.max_gap,
        r.ke_peak, r.ke_end, r.max_density_error_last, r.mean_density_error_last, r.solver_density_error,
        r.divergence_error_last
    );
    // 2% of ρ0 g H: the symmetric SPH pressure gradient at h = d carries a lattice-sum error
    // of about 1.3% (computed for the square lattice), plus the residual of the ring-down.
    // DFSPH's pressure also holds the divergence-free solve's, which corrects only
    // compressing velocity fields, so its noise at rest adds a positive part: in 2D 1.84%
    // without that solve and 2.12% with it at a warm start of ½ (3D: 2.15%); reporting the
    // constant-density pressure alone, which leaves part of the load to the divergence-free
    // solve, read 5.4% in 3D. At the default warm start of ¼ (a tank at rest settles,
    // `dfsph_tank_settles_at_its_defaults`) each step rebuilds more of its pressure within
    // the iteration, whose mean-norm stop leaves its residual in the field: 2D 2.52%. The
    // bound for DFSPH is 3%, a point above PCISPH's for the divergence-free solve's share.
    let bound = if matches!(promise, Promise::Mean { .. }) {
        0.03
    } else {
        0.02
    };
    assert!(
        r.interior_pressure_error < bound,
        "{name}: interior pressure error {}",
        r.interior_pressure_error
    );
    assert!(
        r.height_error_in_d.abs() < 1.0,
        "{name}: height error {} d",
        r.height_error_in_d
    );
    assert!(
        r.worst_wall_density < 0.01,
        "{name}: near-wall density error {}",
        r.worst_wall_density
    );
    assert!(
        r.min_gap > 0.5 && r.max_gap < 1.5,
        "{name}: wall gap {}..{} d",
        r.min_gap,
        r.max_gap
    );
    assert_eq!(r.penetrating, 0, "{name}: particles behind a wall");
    assert!(
        r.ke_end < 0.2 * r.ke_peak,
        "{name}: kinetic energy {} did not decay from {}",
        r.ke_end,
        r.ke_peak
    );
    match promise {
        Promise::None => {}
        Promise::Max(eta) => {
            // PCISPH stops iterating once the predicted max density error is below η; the
            // measured densities at the next step then stay below η as well.
            assert!(
                r.max_density_error_last < eta,
                "{name}: max density error {} >= eta {eta}",
                r.max_density_error_last
            );
        }
        Promise::Mean {
            eta,
            divergence_eta,
        } => {
            // DFSPH stops once the predicted mean compression is below η: the measured
            // mean at the next step stays below 1.05 η, the linearisation's miss measured
            // on the collapsing column (`pcisph_and_dfsph_realise_the_predicted_compression`;
            // 3D at rest: 1.013 η). The divergence-free solve stops once its mean density
            // change per step is below η_v; the reported value is that of its last
            // iteration.
            assert!(
                r.mean_density_error_last < 1.05 * eta,
                "{name}: mean density error {} >= eta {eta}",
                r.mean_density_error_last
            );
            assert!(
                r.divergence_error_last < divergence_eta,
                "{name}: divergence error {} >= {divergence_eta}",
                r.divergence_error_last
            );
        }
    }
}

#[test]
fn hydrostatic_2d_wcsph() {
    let r = hydrostatic::<f64, 2>("hydrostatic_2d", Some("wcsph"));
    check("2D WCSPH", &r, Promise::None);
}

#[test]
fn hydrostatic_2d_pcisph() {
    let eta = common::scene("hydrostatic_2d").pcisph.eta;
    let r = hydrostatic::<f64, 2>("hydrostatic_2d", Some("pcisph"));
    check("2D PCISPH", &r, Promise::Max(eta));
}

#[test]
fn hydrostatic_3d_pcisph() {
    let eta = common::scene("hydrostatic_3d").pcisph.eta;
    let r = hydrostatic::<f64, 3>("hydrostatic_3d", None);
    check("3D PCISPH", &r, Promise::Max(eta));
}

fn dfsph_promise(name: &str) -> Promise {
    let c = common::scene(name).dfsph;
    assert_eq!(c.norm, splashdown::core::DensityNorm::Mean);
    Promise::Mean {
        eta: c.eta,
        divergence_eta: c.divergence_eta,
    }
}

#[test]
fn hydrostatic_2d_dfsph() {
    let r = hydrostatic::<f64, 2>("hydrostatic_2d", Some("dfsph"));
    check("2D DFSPH", &r, dfsph_promise("hydrostatic_2d"));
}

#[test]
fn hydrostatic_3d_dfsph() {
    let r = hydrostatic::<f64, 3>("hydrostatic_3d", Some("dfsph"));
    check("3D DFSPH", &r, dfsph_promise("hydrostatic_3d"));
}

/// DFSPH at its defaults (mean norm, η = η_v = 1%, warm start ¼) lets a tank at rest settle:
/// a 0.6 m x 0.3 m column (d = 1 cm, α = 0.05, c = 25 m/s, no gravity ramp, so the loading
/// transient is a sharp one) whose fastest particle over 2-2.5 s stays below 5% of
/// `√(2 g H)` (2.43 m/s; the bound of the heavy bodies' settling tests), measured 1.6%.
/// The same tank with the warm start of ½ (SPlisHSPlasH's, the former default) is asserted
/// above it, measured 26%: its constant-density solve stops on the mean norm with part of
/// the carried-over pressure still to rebuild, and the two solves trade the column's load
/// from step to step.
#[test]
fn dfsph_tank_settles_at_its_defaults() {
    let fastest = |warm_start: Option<f64>| {
        let warm = warm_start.map_or(String::new(), |w| format!("[dfsph]\nwarm_start = {w}\n"));
        let text = format!(
            "dimension = 2\nspacing = 0.01\nsound_speed = 25.0\nviscosity = 0.05\n\
             solver = \"dfsph\"\n{warm}[[container]]\nmin = [0.0, 0.0]\nmax = [0.6, 0.4]\n\
             [[fluid]]\nmin = [0.0, 0.0]\nmax = [0.6, 0.3]\n"
        );
        let scene = splashdown::Scene::from_toml_str(&text, "tank at rest").unwrap();
        let mut sim = splashdown::SceneSimulation::new(&scene).unwrap();
        let mut vmax = 0.0f64;
        while sim.time() < 2.5 {
            sim.step().unwrap();
            if sim.time() > 2.0 {
                vmax = vmax.max(common::fastest_speed_2d(&sim));
            }
        }
        vmax / (2.0 * G * 0.3f64).sqrt()
    };
    let defaults = fastest(None);
    let half = fastest(Some(0.5));
    println!(
        "DFSPH tank at rest, fastest particle over 2-2.5 s: {defaults:.4} √(2gH) at the \
         defaults, {half:.4} with a warm start of 1/2"
    );
    assert!(
        defaults < 0.05,
        "the tank does not settle: {defaults:.4} √(2gH)"
    );
    assert!(
        half > 0.05,
        "the warm start of 1/2 now settles too: {half:.4} √(2gH)"
    );
}

/// The compression PCISPH predicts is the one the step realises, in either norm of its
/// stop criterion: on a collapsing dam-break column (3,200 particles, 0.1 s, the front
/// reaching the far wall), each converged step leaves the next step's measured compression
/// `max(ρ_i/ρ0 − 1, 0)`, in the same norm, below a bound on `η`. The reported norm is taken
/// before the iteration's last correction, which lowers it further; what can exceed `η` is
/// the linearisation of the predicted density (its second-order term in the step's
/// displacement). Averaged over the fluid it is small: the mean stays below `1.05 η`
/// (measured 1.002). One particle hit by the front at the far wall misses by more: the max
/// stays below `1.5 η` (measured 1.29, at t = 0.07 s; the stress suite's impacts show the
/// same miss).
///
/// DFSPH's constant-density solve makes the same promise in its mean norm, after the
/// divergence-free solve has moved the velocities; the same bound holds.
#[test]
fn pcisph_and_dfsph_realise_the_predicted_compression() {
    for (solver, norm, factor) in [
        ("pcisph", "max", 1.5),
        ("pcisph", "mean", 1.05),
        ("dfsph", "mean", 1.05),
    ] {
        let mut scene = common::scene("dam_break_2d");
        scene.solver = solver.parse().unwrap();
        scene.pcisph.norm = splashdown::scene::parse_name(norm).unwrap();
        scene.pcisph.eta = 0.01;
        scene.dfsph.eta = 0.01;
        let eta = 0.01;
        let max_iterations = if solver == "dfsph" {
            scene.dfsph.max_iterations
        } else {
            scene.pcisph.max_iterations
        };
        let mut sim: Simulation<f64, 2> = scene.build().unwrap();
        let (mut promised, mut worst, mut steps) = (false, 0.0f64, 0);
        common::run_until(&mut sim, 0.1, |s| {
            let st = s.stats();
            // The statistics measure the densities this step started from: the previous
            // step's result.
            let measured = if norm == "max" {
                st.max_density_error
            } else {
                st.mean_density_error
            };
            if promised {
                assert!(
                    measured < factor * eta,
                    "{solver} {norm}: step {} measures {measured:.3e} >= {factor} eta",
                    st.step
                );
                worst = worst.max(measured / eta);
                steps += 1;
            }
            promised = st.iterations < max_iterations;
            assert!(promised || st.solver_density_error >= eta);
        });
        println!("{solver} {norm}: {steps} steps checked, worst measured / eta = {worst:.3}");
        assert!(steps > 100, "{solver} {norm}: only {steps} steps checked");
    }
}

/// PCISPH converges where a particle's neighbourhood is one-sided and compressed: a 3D dam
/// break (2,000 particles, the closed tank of the step benchmark) spreads into the tank's
/// width, strikes the side and far walls, and sloshes. The prototype's `δ` over-corrects
/// such particles (their own response to `P_i` reaches 3x the prototype's): there the
/// iteration oscillated between two iterates and stopped at its cap from t = 0.80 s on,
/// the error growing from step to step until the density guard ended the run (the f32
/// step benchmark's 10k case the same way at t = 0.86 s). With `δ_i` bounded by the particle's own
/// diagonal every step to 1.5 s must converge (fewer than `max_iterations`) and leave a
/// mean compression below `η` (the max norm holds every particle's predicted compression
/// below `η`, so their mean too, up to the linearisation's miss).
///
/// The max compression is reported, not bounded: it reaches 16% at t = 0.10 s when the
/// thin front meets the side wall at 1.6 m/s with `Δt` = 3.2 ms (half a spacing per step).
/// The linearised prediction does not see a neighbour that enters the kernel support during
/// the step; that is the price of its kernel-free iterations (README, known gaps).
#[test]
fn pcisph_converges_on_one_sided_neighbourhoods_3d() {
    let (d, eta) = (0.01, 0.01);
    let side = 2000f64.cbrt() * d;
    let block = Vector::<f64, 3>::new(side, side, side);
    let tank = Vector::<f64, 3>::new(3.0 * side, 1.5 * side, 1.5 * side);
    let mut sim = SimulationBuilder::<f64, 3>::new(d, 1000.0)
        .solver(SolverKind::pcisph(eta))
        .sound_speed(10.0 * (2.0 * G * side).sqrt())
        .viscosity(0.05)
        .fluid_block(Vector::zeros(), block)
        .container(Vector::zeros(), tank, false)
        .build()
        .unwrap();
    let max_iterations = match sim.params().solver {
        SolverKind::Pcisph { max_iterations, .. } => max_iterations,
        _ => unreachable!("built with PCISPH"),
    };
    let (mut worst_max, mut worst_mean, mut most) = (0.0f64, 0.0f64, 0);
    common::run_until(&mut sim, 1.5, |s| {
        let st = s.stats();
        assert!(
            st.iterations < max_iterations,
            "step {} (t = {:.3} s) hit the cap at error {:.3e}",
            st.step,
            st.time,
            st.solver_density_error
        );
        assert!(
            st.mean_density_error < eta,
            "step {}: mean compression {:.3e}",
            st.step,
            st.mean_density_error
        );
        worst_max = worst_max.max(st.max_density_error);
        worst_mean = worst_mean.max(st.mean_density_error);
        most = most.max(st.iterations);
    });
    println!("{} steps, at most {most} iterations, worst mean compression {worst_mean:.2e}, worst max {worst_max:.3}", sim.steps());
}

/// A 1 m x 0.3 m pool (d = 1 cm, PCISPH, α = 0.5 to damp the loading's sloshing; the
/// pressures at rest do not depend on α) with the scene keys `extra`, settled for 2 s, then
/// sampled every 20 steps for 1 s over the interior (farther than 20 d from the side walls,
/// 5 d from the floor and the surface): the fitted pressure gradient over `ρ0 g`
/// ([`sph_study::zero_pressure_fit`]), and the kernel gradient moment
/// `M = Σ_j V_j (y_j − y_i) ∂W_ij/∂y_i` of the settled packing averaged over the same
/// particles (`V_j = m/ρ_j`; 1 for an exact gradient).
fn settled_pool(extra: &str) -> (f64, f64) {
    let (d, rho0, g) = (0.01, 1000.0, G);
    let text = format!(
        "dimension = 2\nspacing = {d}\nsound_speed = 25.0\nviscosity = 0.5\n\
         gravity = [0.0, -{g}]\ngravity_ramp = 0.3\nsolver = \"pcisph\"\n{extra}\n\
         [[container]]\nmin = [0.0, 0.0]\nmax = [1.0, 0.6]\n\
         [[fluid]]\nmin = [0.0, 0.0]\nmax = [1.0, 0.3]\n"
    );
    let scene = splashdown::Scene::from_toml_str(&text, "pool.toml").unwrap();
    let mut sim = splashdown::SceneSimulation::new(&scene).unwrap();
    while sim.time() < 2.0 {
        sim.step().unwrap();
    }
    let interior = |x: &[f64]| x[0] > 0.2 && x[0] < 0.8 && x[1] > 0.05 && x[1] < 0.25;
    let kernel = splashdown::core::CubicSpline::<f64, 2>::new(scene.smoothing_ratio * d);
    let (mut samples, mut moment, mut counted) = (Vec::new(), 0.0, 0.0);
    while sim.time() < 3.0 {
        for _ in 0..20 {
            sim.step().unwrap();
        }
        let x = sim.field(splashdown::Field::Positions);
        let (p, rho) = (
            sim.field(splashdown::Field::Pressures),
            sim.field(splashdown::Field::Densities),
        );
        for (i, xi) in x.chunks(2).enumerate().filter(|(_, xi)| interior(xi)) {
            samples.push((xi[1], p[i]));
            for (xj, rj) in x.chunks(2).zip(&rho) {
                let r = nalgebra::Vector2::new(xi[0] - xj[0], xi[1] - xj[1]);
                if r.norm_squared() < kernel.support_sq() && r.norm_squared() > 0.0 {
                    let (_, grad) = kernel.w_and_grad(&r, r.norm_squared());
                    moment -= rho0 * d * d / rj * r.y * grad.y;
                }
            }
            counted += 1.0;
        }
    }
    let (_, gradient) = sph_study::zero_pressure_fit(samples.into_iter(), rho0 * g).unwrap();
    (gradient, moment / counted)
}

/// The settled pressure is as steep as eq. (28)'s discrete gradient needs it to be to carry
/// gravity, and at `h = d` that is about 2% steeper than `ρ0 g` ([`settled_pool`]). In the
/// interior eq. (28) turns a pressure field of gradient `G ρ0 g` into the acceleration
/// `(ρ0/ρ) M G g` (a linear field, `Σ_j V_j ∇W_ij = 0`), so at rest `M G = ρ/ρ0`: asserted
/// to 1%, the margin for `ρ/ρ0` (1.001-1.003 here) and the sampling noise of the fit, while a
/// pressure that followed `ρ0 g` exactly (`G = 1`) would miss it by `|M − 1|`, asserted
/// above 1%. Measured: M = 0.982 (a square lattice at `h = d` gives 1.013, a hexagonal one
/// 0.978), G = 1.022. With `pressure_gradient = "renormalised"` every `P_i` is weighted by
/// `1/M_i` and the same pool's pressure follows `ρ0 g`: `G` within 1% of 1 (the same
/// margin), where the symmetric form's is 2% off. Every level read as `y + p/(ρ0 g)`
/// inherits the symmetric form's 2% (`sph_study::FreeSurface::zero_pressure`).
#[test]
fn settled_pool_carries_gravity_with_its_discrete_gradient() {
    let (gradient, moment) = settled_pool("");
    let (renormalised, _) = settled_pool("pressure_gradient = \"renormalised\"");
    println!(
        "settled pool, h = d: pressure gradient {gradient:.4} ρ0 g, kernel gradient moment \
         {moment:.4}, product {:.4}; renormalised: pressure gradient {renormalised:.4} ρ0 g",
        gradient * moment
    );
    assert!(
        (gradient * moment - 1.0).abs() < 0.01,
        "the pressure gradient {gradient:.4} ρ0 g is not what the discrete gradient \
         ({moment:.4}) needs to carry gravity"
    );
    assert!(
        (moment - 1.0).abs() > 0.01,
        "the settled packing's gradient moment {moment:.4} is within 1% of exact: the \
         2% steeper pressure documented here is gone"
    );
    assert!(
        (renormalised - 1.0).abs() < 0.01,
        "renormalised: the pressure gradient is {renormalised:.4} ρ0 g"
    );
}

/// A pressure solve that stops at its cap says so: a 0.3 m column (30 spacings, d = 1 cm)
/// at rest needs about 50 PCISPH iterations a step at the defaults (max norm, η = 1%; see
/// `deep_columns_at_rest`), so with `max_iterations = 5` every step after the gravity ramp
/// stops at the cap with its error above η and is counted in the summary's `capped_steps`,
/// and with the default cap of 100 none is (each step's flag agreeing with its iterations
/// and error).
#[test]
fn capped_pressure_solves_are_counted() {
    let run = |cap: u32| {
        let text = format!(
            "dimension = 2\nspacing = 0.01\nsound_speed = 25.0\nviscosity = 0.05\n\
             solver = \"pcisph\"\ngravity_ramp = 0.2\n[pcisph]\nmax_iterations = {cap}\n\
             [[container]]\nmin = [0.0, 0.0]\nmax = [0.6, 0.4]\n[[fluid]]\nmin = [0.0, 0.0]\n\
             max = [0.6, 0.3]\n"
        );
        let scene = splashdown::Scene::from_toml_str(&text, "capped column").unwrap();
        let mut sim = splashdown::SceneSimulation::new(&scene).unwrap();
        let mut capped_after_ramp = 0;
        let mut steps_after_ramp = 0;
        while sim.time() < 0.5 {
            sim.step().unwrap();
            let st = sim.stats();
            let unmet = st.iterations >= cap && st.solver_density_error >= 0.01;
            assert_eq!(
                st.capped, unmet,
                "step {}: flag against the iteration",
                st.step
            );
            if sim.time() > 0.3 {
                steps_after_ramp += 1;
                capped_after_ramp += st.capped as u64;
            }
        }
        let summary = sim.summary();
        (summary.capped_steps, capped_after_ramp, steps_after_ramp)
    };
    let (total, after, steps) = run(5);
    println!("cap 5: {total} capped steps, {after} of {steps} after the ramp");
    assert_eq!(after, steps, "with a cap of 5 some steps converged");
    assert!(total >= after);
    let (total, _, _) = run(100);
    println!("cap 100: {total} capped steps");
    assert_eq!(total, 0, "the default cap was reached");
}

/// Columns at rest of three depths (30, 45 and 65 spacings; 1.62 m wide, d = 1 cm, α = 0.05,
/// c = 25 m/s, a 0.2 s gravity ramp) under PCISPH and DFSPH at their defaults: the mean
/// iterations per step and the steps at the iteration cap over 2-3 s, and the fastest
/// particle over 2.5-3 s against `√(2 g H)`. PCISPH's cold-started Jacobi iteration carries
/// the column's load up by about a support per iteration, so its iterations grow with the
/// depth; DFSPH's warm start keeps its iterations few, and its stop test on the mean lets
/// the deepest column stir. A measurement for docs/known-gaps.md: `cargo test --test suite
/// hydrostatic::deep_columns_at_rest -- --ignored --nocapture` (about 2 minutes).
#[test]
#[ignore = "a measurement of about 2 minutes; its figures are in docs/known-gaps.md"]
fn deep_columns_at_rest() {
    for depth in [0.3, 0.45, 0.65] {
        for solver in ["pcisph", "dfsph"] {
            let c = deep_column(depth, solver, "");
            println!(
                "{solver}, {:.0} spacings deep: {:.1} iterations per step over 2-3 s, {} of \
                 {} steps at the cap, fastest particle over 2.5-3 s {:.4} √(2gH), stopped: {:?}",
                depth / 0.01,
                c.iterations,
                c.capped,
                c.steps,
                c.fastest,
                c.stopped
            );
        }
    }
}

/// What a column at rest did over its last second ([`deep_column`]).
struct ColumnAtRest {
    /// Mean iterations per step over 2-3 s.
    iterations: f64,
    /// Steps over 2-3 s, and those at the iteration cap.
    steps: u64,
    capped: u64,
    /// The fastest particle over 2.5-3 s over `√(2 g H)`.
    fastest: f64,
    /// The time and error of a run a blow-up guard stopped.
    stopped: Option<(f64, String)>,
}

/// A column `depth` deep, 1.62 m wide, at d = 1 cm (c = 25 m/s, α = 0.05, a 0.2 s gravity
/// ramp) under `solver`, run 3 s with the scene text `extra` appended.
fn deep_column(depth: f64, solver: &str, extra: &str) -> ColumnAtRest {
    deep_column_at(0.01, depth, solver, extra)
}

/// [`deep_column`] at spacing `d` (the tank 30 spacings taller than the column).
fn deep_column_at(d: f64, depth: f64, solver: &str, extra: &str) -> ColumnAtRest {
    let text = format!(
        "dimension = 2\nspacing = {d}\nsound_speed = 25.0\nviscosity = 0.05\n\
         solver = \"{solver}\"\ngravity_ramp = 0.2\n[[container]]\nmin = [0.0, 0.0]\n\
         max = [1.62, {}]\n[[fluid]]\nmin = [0.0, 0.0]\nmax = [1.62, {depth}]\n{extra}",
        depth + 30.0 * d
    );
    let scene = splashdown::Scene::from_toml_str(&text, "deep column").unwrap();
    let mut sim = splashdown::SceneSimulation::new(&scene).unwrap();
    let (mut iterations, mut steps, mut capped, mut vmax) = (0u64, 0u64, 0u64, 0.0f64);
    let mut stopped = None;
    while sim.time() < 3.0 {
        if let Err(e) = sim.step() {
            stopped = Some((sim.time(), e.to_string()));
            break;
        }
        if sim.time() > 2.0 {
            let st = sim.stats();
            iterations += st.iterations as u64;
            steps += 1;
            capped += st.capped as u64;
        }
        if sim.time() > 2.5 {
            vmax = vmax.max(common::fastest_speed_2d(&sim));
        }
    }
    ColumnAtRest {
        iterations: iterations as f64 / steps as f64,
        steps,
        capped,
        fastest: vmax / (2.0 * G * depth).sqrt(),
        stopped,
    }
}

/// The head bound holds deep columns at rest, whatever their size: 65 spacings deep, which
/// stir under PCISPH's defaults (0.37 `√(2 g H)`, capped steps) and burst under DFSPH's (1.6),
/// at d = 1 cm and 2 cm, with `[time_step] head = 0.25` (`Π = |g| H Δt²/h² ≤ 1/16`; the
/// steps are then 1.0 and 1.4 ms). Bounds: no step at the iteration cap over 2-3 s, and the
/// fastest particle over 2.5-3 s below 0.1 `√(2 g H)`: the shallower columns that settle at
/// the defaults jitter at 0.02-0.04, the failing ones move at 0.37 and faster, so 0.1 lies a
/// factor of 2.5 or more from either. (Before the bound, `max_dt = 0.001` was the remedy at
/// d = 1 cm; in seconds, it does not carry over to other spacings.)
#[test]
fn deep_columns_hold_under_the_head_bound() {
    for (d, solver) in [
        (0.01, "pcisph"),
        (0.01, "dfsph"),
        (0.02, "pcisph"),
        (0.02, "dfsph"),
    ] {
        let c = deep_column_at(d, 65.0 * d, solver, "[time_step]\nhead = 0.25\n");
        println!(
            "{solver}, d = {d} m, 65 spacings deep, head = 0.25: {:.1} iterations per step, {} \
             of {} steps capped, fastest particle {:.4} √(2gH)",
            c.iterations, c.capped, c.steps, c.fastest
        );
        assert_eq!(c.stopped, None, "{solver}, d = {d}");
        assert_eq!(c.capped, 0, "{solver}, d = {d}: steps at the iteration cap");
        assert!(
            c.fastest < 0.1,
            "{solver}, d = {d}: the column stirs ({:.3} √(2gH))",
            c.fastest
        );
    }
}

/// The kernel sum (eq. 15) of a settled packing against its counted number density: a pool
/// 0.6 m wide without a body, settled for 3 s, then 2 s sampled every ten steps. The bulk's
/// number density is the slope of the count of particles below a horizontal cut against the
/// cut's height (cuts every 0.1 d from 6 d above the floor to 6 d below the surface), and
/// the kernel density is the mean `ρ` of the particles in that band more than 4 d from the
/// side walls. The level the kernel volumes `m/max(ρ, ρ0)` fill is set beside the level the
/// counted density gives (the cuts' line extrapolated to no particle, plus the count over
/// the counted density): the readings of a floating body's draft
/// (`sph_study::FreeSurface::filled`) scale the kernel volumes by the bulk's packing factor
/// for this reason. Beside it, the mean pressure of the particles within d/2 of each cut
/// (more than 4 d from the side walls) over the weight of the fluid above the cut per unit
/// width, `m g N_above / B`, averaged over the cuts: the pressure the particles carry
/// against the pressure the column transmits. A measurement for docs/results.md, "Light bodies released under
/// water": `cargo test --test suite hydrostatic::kernel_sum_of_a_settled_packing --
/// --ignored --nocapture`.
#[test]
#[ignore = "five settled pools, about a minute"]
fn kernel_sum_of_a_settled_packing() {
    for (d, depth, solver, extra) in [
        (0.01, 0.3, "pcisph", ""),
        (0.005, 0.3, "pcisph", ""),
        (0.01, 0.6, "pcisph", "[pcisph]\nhead = 0.25\n"),
        (0.01, 0.3, "wcsph", ""),
        (0.01, 0.3, "dfsph", ""),
    ] {
        let (rho0, width, settle) = (1000.0, 0.6, 3.0);
        let text = format!(
            "dimension = 2\nspacing = {d}\nsound_speed = 25.0\nviscosity = 0.05\n\
             gravity_ramp = 0.2\nsolver = \"{solver}\"\n{extra}\
             [[container]]\nmin = [0.0, 0.0]\nmax = [{width}, {}]\n\
             [[fluid]]\nmin = [0.0, 0.0]\nmax = [{width}, {depth}]\n",
            1.6 * depth
        );
        let scene = splashdown::Scene::from_toml_str(&text, "pool").unwrap();
        let mut sim = splashdown::SceneSimulation::new(&scene).unwrap();
        while sim.time() < settle {
            sim.step().unwrap();
        }
        let m = rho0 * d * d;
        let cuts: Vec<f64> = (0..)
            .map(|k| 6.0 * d + 0.1 * d * k as f64)
            .take_while(|y| *y < depth - 6.0 * d)
            .collect();
        let mut below = vec![0.0; cuts.len()];
        let (mut at_cut, mut at_cut_n) = (vec![0.0; cuts.len()], vec![0.0; cuts.len()]);
        let (mut rho_sum, mut rho_n, mut kernel_level, mut frames) = (0.0, 0.0, 0.0, 0.0);
        let particles = sim.fluid_len() as f64;
        while sim.time() < settle + 2.0 {
            for _ in 0..10 {
                sim.step().unwrap();
            }
            let x = sim.field(splashdown::Field::Positions);
            let rho = sim.field(splashdown::Field::Densities);
            let mut heights: Vec<f64> = x.chunks(2).map(|p| p[1]).collect();
            heights.sort_by(f64::total_cmp);
            for (n, y) in below.iter_mut().zip(&cuts) {
                *n += heights.partition_point(|h| h < y) as f64;
            }
            let pressures = sim.field(splashdown::Field::Pressures);
            for (p, pressure) in x.chunks(2).zip(&pressures) {
                if p[0] > 4.0 * d && p[0] < width - 4.0 * d {
                    let k = ((p[1] - cuts[0]) / (0.1 * d)).round();
                    // The cuts within d/2 of the particle, five either side of the nearest.
                    for j in (k as i64 - 5).max(0)..=(k as i64 + 5) {
                        let j = j as usize;
                        if j < cuts.len() && (p[1] - cuts[j]).abs() < 0.5 * d {
                            at_cut[j] += pressure;
                            at_cut_n[j] += 1.0;
                        }
                    }
                }
            }
            for (p, r) in x.chunks(2).zip(&rho) {
                let in_band = p[1] > cuts[0] && p[1] < cuts[cuts.len() - 1];
                if in_band && p[0] > 4.0 * d && p[0] < width - 4.0 * d {
                    rho_sum += r;
                    rho_n += 1.0;
                }
            }
            kernel_level += rho.iter().map(|r| m / r.max(rho0)).sum::<f64>() / width;
            frames += 1.0;
        }
        let counts: Vec<f64> = below.iter().map(|n| n / frames).collect();
        let k = cuts.len() as f64;
        // Where the count's line meets zero, and its particles per metre of height across
        // the width (the line fitted as a falling one, through the negated counts).
        let (floor, slope) =
            sph_study::zero_pressure_fit(cuts.iter().zip(&counts).map(|(y, n)| (*y, -n)), 1.0)
                .expect("the count grows with the cut's height");
        let counted_level = floor + particles / slope;
        let (kernel_density, counted_density) = (rho_sum / rho_n, slope / width * m);
        // The pressure carried at each cut over the weight above it per unit width.
        let g = 9.81;
        let carried: f64 = (0..cuts.len())
            .map(|j| (at_cut[j] / at_cut_n[j]) / (m * g * (particles - counts[j]) / width))
            .sum::<f64>()
            / k;
        println!(
            "{solver}, d = {d} m, {depth} m deep ({:.0} d): bulk kernel density {kernel_density:.1}, \
             counted n m {counted_density:.1} kg/m³, kernel sum short by {:.2}%, kernel-volume \
             level {:+.3} d above the counted one; pressure over the weight above {carried:.4}",
            depth / d,
            100.0 * (counted_density / kernel_density - 1.0),
            (kernel_level / frames - counted_level) / d
        );
    }
}
