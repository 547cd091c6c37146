//! Predictive-corrective incompressible SPH (Solenthaler & Pajarola 2009) with the boundary
//! terms of eq. (15) in its predicted density.
//!
//! Each iteration predicts `v*_i = v_i + Δt (a_i^np + a_i^p)` and the density at
//! `x_i + Δt v*_i`, corrects `p_i += δ_i (ρ*_i − ρ_lattice)` (clamped at the pressure floor:
//! `−p_b`, zero without a background pressure, for free surfaces; see
//! [`crate::wcsph::EquationOfState`]), and
//! recomputes the pressure accelerations (28) + (16) with `P_i = (p_i + p_b)/ρ0²`.
//!
//! `δ_i` is Solenthaler & Pajarola's prototype factor except where a particle's own
//! neighbourhood responds more strongly than the prototype's (see [`diagonal_sum`]): there
//! the prototype over-corrects, and a compressed particle with a one-sided neighbourhood
//! (a jet or a sheet against a wall, up to 3x the prototype's response) makes the iteration
//! oscillate from one iterate to the next without converging, which the next steps turn
//! into a blow-up. `δ_i` is capped at [`MAX_RELAXATION`] of a Jacobi step on the
//! particle's own diagonal.
//!
//! The predicted density is linearised about the current positions,
//! `ρ*_i = ρ_i + Δt [Σ_j m (v*_i − v*_j)·∇W_ij + Σ_b m̂_b (v*_i − v_b)·∇W_ib]`,
//! the first-order expansion of eq. (15) at the predicted positions. It reuses the kernel
//! gradients stored by the neighbour search, so an iteration costs two passes over the
//! stored pairs and no kernel evaluation.

use crate::forces::pressure_acceleration;
use crate::kernel::CubicSpline;
use crate::neighbors::{NeighborSearch, Neighbors};
use crate::params::DensityNorm;
use crate::rigid::RigidCoupling;
use crate::wall_pressure::WallPressure;
use crate::{real, Real, Vector};
use rayon::prelude::*;

/// The largest fraction of a Jacobi step on a particle's own diagonal ([`diagonal_sum`])
/// that its correction may take. The prototype's `δ` is ½ of one for a full neighbourhood
/// and `S_i / 2S` in general; the one-sided particles of a 3D dam break, at `S_i` = 2-3 S,
/// took 1-1.5 steps and oscillated. ¾ sits between; ½ (IISPH's relaxation) converged there
/// in as many iterations, but in the stress suite's pinch of fluid under a ball driven into
/// the floor (a chaotic case) it let the compression reach 29% against 15% at ¾.
pub const MAX_RELAXATION: f64 = 0.75;

/// Scratch array of the iteration, kept between steps.
#[derive(Clone, Debug, Default)]
pub struct PcisphState<T: Real> {
    /// `ρ*_i − ρ_target` per particle of the last iteration.
    density_error: Vec<T>,
    /// `δ_i/ρ0²` per particle: the gain of the correction on `P_i`.
    gain: Vec<T>,
}

/// `|Σ_j ∇W_ij|² + Σ_j |∇W_ij|²` for a prototype particle with a filled lattice
/// neighbourhood at spacing `d`: the step-independent part of the PCISPH factor.
pub fn prototype_sum<T: Real, const D: usize>(kernel: &CubicSpline<T, D>, d: T) -> T {
    let reach = (crate::to_f64(kernel.support() / d).ceil()) as i64;
    let side = (2 * reach + 1) as usize;
    let mut sum = Vector::<T, D>::zeros();
    let mut sum_sq = T::zero();
    for mut k in 0..side.pow(D as u32) {
        let mut r = Vector::<T, D>::zeros();
        for a in 0..D {
            r[a] = d * real::<T>((k % side) as f64 - reach as f64);
            k /= side;
        }
        let g = kernel.grad_w(&r);
        sum += g;
        sum_sq += g.norm_squared();
    }
    sum.norm_squared() + sum_sq
}

/// `d^D Σ_j W(x_j)` over a full lattice of spacing `d` (the particle itself included): the
/// density of a filled lattice of particles of mass `ρ0 d^D` is `ρ0` times this, `1.0008`
/// for the cubic spline at `h = d` in 2D. PCISPH drives densities to that lattice density,
/// not to `ρ0` itself: an iteration aiming at `ρ0` reads the offset as a compression and,
/// with `δ ∝ 1/Δt²`, turns it into a pressure (0.1-0.2 Pa in the Morris channels, 40x
/// their driving force) that no particle motion can relieve in a confined flow.
pub fn lattice_density_ratio<T: Real, const D: usize>(kernel: &CubicSpline<T, D>, d: T) -> T {
    let reach = (crate::to_f64(kernel.support() / d).ceil()) as i64;
    let mut sum = T::zero();
    crate::grid::for_each_coord([-reach; D], [reach; D], |c| {
        let r = Vector::<T, D>::from_fn(|a, _| d * real::<T>(c[a] as f64));
        sum += kernel.w(&r);
    });
    sum * d.powi(D as i32)
}

/// The PCISPH scaling factor `δ = ρ0² / (2 m² Δt² S)`, `S` from [`prototype_sum`] (or
/// from [`diagonal_sum`] where that is larger; see [`MAX_RELAXATION`]).
pub fn delta<T: Real>(sum: T, mass: T, rest_density: T, dt: T) -> T {
    let beta = real::<T>(2.0) * (mass * dt / rest_density).powi(2);
    T::one() / (beta * sum)
}

/// `|Σ_j ∇W_ij + Σ_b (m̂_b/m) ∇W_ib|² + Σ_j |∇W_ij|²` for particle `i`: the change of its
/// predicted density per unit of its own `P_i`, divided by `−(m Δt)²`, with the boundary
/// terms of (15) and (16). [`prototype_sum`] is this for a full fluid lattice; `δ` built on it
/// is a Jacobi step relaxed by ½ on the prototype's diagonal, and the diagonal of a
/// particle with a one-sided neighbourhood can be 3x larger (its `|Σ ∇W|²` no longer
/// cancels), where the prototype's step over-corrects.
pub fn diagonal_sum<T: Real, const D: usize>(
    nbr: &Neighbors<'_, T, D>,
    mass: T,
    boundary_masses: &[T],
) -> T {
    let mut sum = Vector::<T, D>::zeros();
    let mut sum_sq = T::zero();
    for (_, _, g) in nbr.fluid.iter() {
        sum += g;
        sum_sq += g.norm_squared();
    }
    for (b, _, g) in nbr.boundary.iter() {
        sum += g * (boundary_masses[b] / mass);
    }
    sum.norm_squared() + sum_sq
}

/// Outcome of one pressure solve.
pub struct Solve<T> {
    /// Iterations performed.
    pub iterations: u32,
    /// The predicted compressions `max(ρ*_i/ρ0 − 1, 0)` at the last iteration, in the
    /// problem's norm.
    pub density_error: T,
}

/// Inputs of one PCISPH pressure solve.
pub struct Problem<'a, T: Real, const D: usize> {
    /// Pairs with stored gradients.
    pub nb: &'a NeighborSearch<T, D>,
    /// Current velocities `v_i`.
    pub velocities: &'a [Vector<T, D>],
    /// Non-pressure accelerations `a_i^np` (viscosity, gravity).
    pub non_pressure: &'a [Vector<T, D>],
    /// Densities `ρ_i` (15) at the current positions.
    pub densities: &'a [T],
    /// Active boundary particles (eq. 26).
    pub active_boundary: &'a [u32],
    /// Boundary positions (for the bodies' torques under strong coupling).
    pub boundary_positions: &'a [Vector<T, D>],
    /// Gravity (for the bodies' predicted velocities under strong coupling).
    pub gravity: Vector<T, D>,
    /// Boundary velocities `v_b` and effective masses `m̂_b`.
    pub boundary_velocities: &'a [Vector<T, D>],
    /// Effective boundary masses.
    pub boundary_masses: &'a [T],
    /// Fluid particle mass.
    pub mass: T,
    /// Rest density `ρ0`: the stop criterion `max (ρ*_i/ρ0 − 1) < η` measures against it.
    pub rest_density: T,
    /// The density the pressure correction drives to: the full lattice's, `ρ0` times
    /// [`lattice_density_ratio`].
    pub target_density: T,
    /// Step.
    pub dt: T,
    /// The prototype's sum from [`prototype_sum`]; `δ_i` is [`delta`] of the larger of it
    /// and the particle's [`diagonal_sum`] over `2 MAX_RELAXATION`.
    pub prototype_sum: T,
    /// Target `η`.
    pub eta: T,
    /// The norm of the compressions that must fall below `η`.
    pub norm: DensityNorm,
    /// Background pressure `p_b` (Pa).
    pub background_pressure: T,
    /// The least pressure `p` ([`crate::SolverParams::pressure_floor`]): `−p_b`, or
    /// unbounded without a free surface.
    pub pressure_floor: T,
    /// Fraction `γ ∈ [0, 1)` of the previous step's pressures the iteration starts from.
    pub warm_start: T,
    /// Minimum iterations.
    pub min_iterations: u32,
    /// Maximum iterations.
    pub max_iterations: u32,
}

impl<T: Real> PcisphState<T> {
    /// Solves for pressures. On return `pressures` holds `p_i`, `p_over_rho2` holds
    /// `P_i = (p_i + p_b)/ρ0²` and `accelerations` the total `a_i^np + a_i^p`.
    ///
    /// An iteration is three parallel passes: the accelerations from the current
    /// pressures, the predicted density errors (the predicted velocities
    /// `v*_j = v_j + Δt a_j` formed on the fly), and the pressure correction with the
    /// stop criterion's reduction. The iteration updates `P_i` alone, clamped where
    /// `p_i` reaches the pressure floor; `p_i` follows once at the end.
    pub fn solve<const D: usize>(
        &mut self,
        pb: &Problem<'_, T, D>,
        pressures: &mut [T],
        p_over_rho2: &mut [T],
        accelerations: &mut [Vector<T, D>],
        mut wall: Option<&mut WallPressure<T>>,
        mut rigid: Option<&mut RigidCoupling<T, D>>,
    ) -> Solve<T> {
        let n = pb.velocities.len();
        self.density_error.resize(n, T::zero());
        let rho0_sq = pb.rest_density * pb.rest_density;
        let inv_rho0_sq = T::one() / rho0_sq;
        // Start from `γ p` of the previous step (γ = 0: Solenthaler & Pajarola's cold start).
        // A PCISPH pressure holds, besides the physical pressure, the correction that removed
        // last step's density error within that step; carried over, that part overshoots, so
        // a warm start (IISPH uses γ = ½) saves iterations in fast flows (27 -> 16 per step on
        // the 20k dam break) but feeds energy into a column at rest. γ = 1 would also
        // integrate the lattice's rest-density offset (+0.08% at h = d in 2D) without bound.
        let gamma = pb.warm_start;
        p_over_rho2
            .par_iter_mut()
            .zip(pressures.par_iter())
            .for_each(|(q, p)| {
                *q = (gamma * *p + pb.background_pressure) * inv_rho0_sq;
            });
        // With extrapolated wall pressures ([`crate::wall_pressure`]) the walls follow the
        // current iterate: `P_b = (Σ_i P_i W_ib + g·Σ_i ρ_i x_bi W_ib / ρ0²) / Σ_i W_ib`,
        // clamped like `P_i`, before every pass that reads it.
        let least = (pb.pressure_floor + pb.background_pressure) * inv_rho0_sq;
        let active = pb.active_boundary;
        let accelerate = |accelerations: &mut [Vector<T, D>],
                          q: &[T],
                          wall: &mut Option<&mut WallPressure<T>>| {
            let wall_q: &[T] = match wall {
                Some(w) => {
                    w.extrapolate(pb.nb, active, q, inv_rho0_sq, |v| {
                        let q = v.max(least);
                        (q * rho0_sq - pb.background_pressure, q)
                    });
                    &w.p_over_rho2
                }
                None => &[],
            };
            pb.nb.par_map(accelerations, |i, nbr| {
                pb.non_pressure[i]
                    + pressure_acceleration(i, &nbr, pb.mass, q, pb.boundary_masses, wall_q)
            });
        };
        if gamma == T::zero() && pb.background_pressure == T::zero() && wall.is_none() {
            // A cold start without background pressure and wall pressures: every `P_i` is
            // zero, and so are the pressure accelerations; no pass over the pairs needed.
            accelerations
                .par_iter_mut()
                .zip(pb.non_pressure.par_iter())
                .for_each(|(a, np)| *a = *np);
        } else {
            accelerate(accelerations, p_over_rho2, &mut wall);
        }
        // Strong coupling ([`crate::rigid`]): the bodies' predicted velocities follow every
        // pressure-acceleration pass.
        let spacing = crate::to_f64(pb.mass / pb.rest_density).powf(1.0 / D as f64);
        let (rho0_f, dt_f) = (crate::to_f64(pb.rest_density), crate::to_f64(pb.dt));
        let move_bodies =
            |rigid: &mut RigidCoupling<T, D>, q: &[T], wall: &Option<&mut WallPressure<T>>| {
                let wall_q: &[T] = wall.as_ref().map_or(&[], |w| &w.p_over_rho2);
                rigid.update(
                    pb.nb,
                    pb.mass,
                    q,
                    wall_q,
                    pb.boundary_masses,
                    pb.boundary_positions,
                    rho0_f,
                    dt_f,
                    &pb.gravity,
                )
            };
        let mut body_residual = 0.0;
        if let Some(r) = rigid.as_deref_mut() {
            r.begin(
                pb.boundary_velocities,
                pb.boundary_positions,
                pb.active_boundary,
            );
            body_residual = move_bodies(r, p_over_rho2, &wall);
        }
        // `δ_i (ρ*_i − ρ_target)` enters `P_i` divided by `ρ0²`.
        self.gain.resize(n, T::zero());
        pb.nb.par_map(&mut self.gain, |_, nbr| {
            let own =
                diagonal_sum(&nbr, pb.mass, pb.boundary_masses) / real::<T>(2.0 * MAX_RELAXATION);
            let sum = own.max(pb.prototype_sum);
            delta(sum, pb.mass, pb.rest_density, pb.dt) * inv_rho0_sq
        });
        let offset = pb.target_density - pb.rest_density;
        let mut iterations = 0;
        let mut err = T::zero();
        while iterations < pb.max_iterations {
            // Predicted density errors from the predicted velocities.
            let (a, v, dt) = (&*accelerations, pb.velocities, pb.dt);
            let vb: &[Vector<T, D>] = rigid
                .as_deref()
                .map_or(pb.boundary_velocities, |r| &r.velocities);
            pb.nb.par_map(&mut self.density_error, |i, nbr| {
                let vi = v[i] + a[i] * dt;
                let mut div = T::zero();
                for (j, _, g) in nbr.fluid.iter() {
                    div += pb.mass * (vi - v[j] - a[j] * dt).dot(g);
                }
                for (b, _, g) in nbr.boundary.iter() {
                    div += pb.boundary_masses[b] * (vi - vb[b]).dot(g);
                }
                pb.densities[i] + dt * div - pb.target_density
            });
            // Pressure correction and the norm of the compressions `max(ρ*_i/ρ0 − 1, 0)`.
            let corrections = p_over_rho2
                .par_iter_mut()
                .zip(self.density_error.par_iter())
                .zip(self.gain.par_iter());
            let compressions = corrections.map(|((q, &e), &gain)| {
                *q = (*q + gain * e).max(least);
                (e + offset).max(T::zero())
            });
            err = match pb.norm {
                DensityNorm::Max => compressions.reduce(T::zero, T::max),
                DensityNorm::Mean => {
                    compressions.reduce(T::zero, |a, b| a + b) / real::<T>(n.max(1) as f64)
                }
            } / pb.rest_density;
            iterations += 1;
            accelerate(accelerations, p_over_rho2, &mut wall);
            if let Some(r) = rigid.as_deref_mut() {
                body_residual = move_bodies(r, p_over_rho2, &wall);
            }
            let bodies_settled = body_residual * dt_f < crate::to_f64(pb.eta) * spacing;
            if iterations >= pb.min_iterations && err < pb.eta && bodies_settled {
                break;
            }
        }
        pressures
            .par_iter_mut()
            .zip(p_over_rho2.par_iter())
            .for_each(|(p, q)| *p = *q * rho0_sq - pb.background_pressure);
        Solve {
            iterations,
            density_error: err,
        }
    }
}
