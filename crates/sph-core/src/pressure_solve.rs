//! The pressure iteration shared by PCISPH ([`crate::pcisph`]) and DFSPH ([`crate::dfsph`]).
//!
//! Both solvers look for pressures `P_i = (p_i + p_b)/ρ0²` such that the velocities they
//! produce over one step,
//!
//! `v*_i = v_i + Δt (a_i^np + a_i^p)`, `a_i^p` from eqs. (28) + (16),
//!
//! leave no compression behind. The iteration is a relaxed Jacobi method on that condition:
//! predict the source `s_i` from the current `P`, correct `P_i += g_i s_i` (each solver
//! chooses its gain `g_i`, and whether only positive `s_i` correct), clamped at the pressure floor, recompute the accelerations, and
//! stop once the norm of the compressions is below `η`. The source is either
//!
//! - the predicted density error `ρ_i + Δt [Σ_j m (v*_i − v*_j)·∇W_ij + Σ_b m̂_b (v*_i − v*_b)·∇W_ib] − ρ_target`
//!   (PCISPH; DFSPH's constant-density solve), the first-order expansion of eq. (15) at
//!   the predicted positions, or
//! - the same without `ρ_i − ρ_target`: the density change the velocities alone would make
//!   in one step (DFSPH's divergence-free solve), with `a^np = 0`.
//!
//! The divergence reuses the kernel gradients stored by the neighbour search, so an
//! iteration costs two passes over the stored pairs and no kernel evaluation. Bodies coupled
//! strongly ([`crate::rigid`]) update their predicted velocities after every
//! pressure-acceleration pass, and the iteration also waits for them to settle.

use crate::forces::pressure_acceleration;
use crate::neighbors::NeighborSearch;
use crate::params::DensityNorm;
use crate::rigid::RigidCoupling;
use crate::wall_pressure::WallPressure;
use crate::{real, Real, Vector};
use rayon::prelude::*;

/// Outcome of one pressure solve.
#[derive(Clone, Copy, Debug, Default)]
pub struct Solve<T> {
    /// Iterations performed.
    pub iterations: u32,
    /// The predicted compressions `max(ρ*_i/ρ0 − 1, 0)` at the last iteration (for the
    /// divergence source: `max(Δt ρ̇_i/ρ0, 0)`), in the problem's norm.
    pub density_error: T,
    /// True when the iteration stopped at its cap with its stop test unmet (false for a
    /// solve that was not run).
    pub capped: bool,
}

/// What a constant-density solve writes (`pressures` holding the previous step's `p_i` on
/// entry, for the warm start) and the couplings it drives: the walls' extrapolated
/// pressures ([`crate::wall_pressure`]) and the strongly coupled bodies ([`crate::rigid`]).
pub struct Unknowns<'s, T: Real, const D: usize> {
    /// `p_i` (Pa, relative to `p_b`).
    pub pressures: &'s mut [T],
    /// `P_i = (p_i + p_b)/ρ0²`.
    pub p_over_rho2: &'s mut [T],
    /// The total `a_i^np + a_i^p`.
    pub accelerations: &'s mut [Vector<T, D>],
    /// Wall pressures extrapolated inside the iteration, or eq. (16).
    pub wall: Option<&'s mut WallPressure<T>>,
    /// Bodies moving inside the iteration, or none (weak coupling).
    pub rigid: Option<&'s mut RigidCoupling<T, D>>,
}

/// Scratch arrays of the iteration, kept between steps by each solver.
#[derive(Clone, Debug, Default)]
pub struct Scratch<T: Real, const D: usize> {
    /// The sources `s_i` of the last iteration.
    pub residual: Vec<T>,
    /// The predicted velocities `v*_i = v_i + Δt a_i`, formed once per iteration so the
    /// source pass reads one array per neighbour.
    predicted: Vec<Vector<T, D>>,
}

/// What the iteration drives to zero (see the module documentation).
#[derive(Clone, Copy, Debug)]
pub enum Source<'a, T> {
    /// The predicted density error against `target` from the current `densities` (15).
    Density {
        /// `ρ_i` at the current positions.
        densities: &'a [T],
        /// The density the correction drives to (the full lattice's, see
        /// [`crate::pcisph::lattice_density_ratio`]).
        target: T,
    },
    /// The density change of one step from the predicted velocities alone.
    Divergence,
}

/// Inputs of one incompressible pressure solve (PCISPH, DFSPH).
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
    /// Boundary velocities `v_b`.
    pub boundary_velocities: &'a [Vector<T, D>],
    /// Effective boundary masses `m̂_b`.
    pub boundary_masses: &'a [T],
    /// The pressure sums' corrections `c_i` ([`crate::forces::gradient_corrections`]);
    /// empty for eq. (28) as it stands.
    pub correction: &'a [T],
    /// Fluid particle mass.
    pub mass: T,
    /// Rest density `ρ0`: the stop criterion measures compressions `ρ*_i/ρ0 − 1` against it.
    pub rest_density: T,
    /// The density the pressure correction drives to: the full lattice's, `ρ0` times
    /// [`crate::pcisph::lattice_density_ratio`].
    pub target_density: T,
    /// Step.
    pub dt: T,
    /// Target `η`.
    pub eta: T,
    /// The norm of the compressions that must fall below `η`.
    pub norm: DensityNorm,
    /// Bound on the largest compression beside `η` in `norm` (∞: none).
    pub peak_eta: T,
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

impl<'a, T: Real, const D: usize> Problem<'a, T, D> {
    /// The constant-density solve with the per-particle `gain` (and `monotone` as in
    /// [`Iteration::monotone`]): starts from `γ p` of the
    /// previous step (`out.pressures` on entry), runs the [`Iteration`] on the predicted
    /// density error, and fills `out` ([`Unknowns`]). The iteration updates `P_i` alone,
    /// clamped where `p_i` reaches the pressure floor; `p_i` follows once at the end.
    pub fn solve_density(
        &self,
        gain: &[T],
        monotone: bool,
        scratch: &mut Scratch<T, D>,
        out: Unknowns<'_, T, D>,
    ) -> Solve<T> {
        let Unknowns {
            pressures,
            p_over_rho2,
            accelerations,
            wall,
            rigid,
        } = out;
        let rho0_sq = self.rest_density * self.rest_density;
        let inv_rho0_sq = T::one() / rho0_sq;
        // Start from `γ p` of the previous step (γ = 0: a cold start). A pressure of the
        // incompressible solvers holds, besides the physical pressure, the correction that
        // removed last step's density error within that step; carried over, that part
        // overshoots, so a warm start (IISPH uses γ = ½) saves iterations in fast flows
        // (PCISPH: 27 -> 16 per step on the 20k dam break) but feeds energy into a column at
        // rest.
        let gamma = self.warm_start;
        p_over_rho2
            .par_iter_mut()
            .zip(pressures.par_iter())
            .for_each(|(q, p)| {
                *q = (gamma * *p + self.background_pressure) * inv_rho0_sq;
            });
        let iteration = Iteration {
            nb: self.nb,
            velocities: self.velocities,
            non_pressure: Some(self.non_pressure),
            source: Source::Density {
                densities: self.densities,
                target: self.target_density,
            },
            gain,
            monotone,
            active_boundary: self.active_boundary,
            boundary_positions: self.boundary_positions,
            boundary_velocities: self.boundary_velocities,
            boundary_masses: self.boundary_masses,
            correction: self.correction,
            body_acceleration: self.gravity,
            mass: self.mass,
            rest_density: self.rest_density,
            dt: self.dt,
            eta: self.eta,
            norm: self.norm,
            peak_eta: self.peak_eta,
            background_pressure: self.background_pressure,
            pressure_floor: self.pressure_floor,
            min_iterations: self.min_iterations,
            max_iterations: self.max_iterations,
        };
        let zero_start = gamma == T::zero() && self.background_pressure == T::zero();
        let solve = iteration.run(p_over_rho2, accelerations, scratch, zero_start, wall, rigid);
        pressures
            .par_iter_mut()
            .zip(p_over_rho2.par_iter())
            .for_each(|(p, q)| *p = *q * rho0_sq - self.background_pressure);
        solve
    }
}

/// Inputs of one pressure iteration.
pub struct Iteration<'a, T: Real, const D: usize> {
    /// Pairs with stored gradients.
    pub nb: &'a NeighborSearch<T, D>,
    /// Velocities `v_i` at the start of the solve.
    pub velocities: &'a [Vector<T, D>],
    /// Non-pressure accelerations `a_i^np` (viscosity, gravity); `None` for zero.
    pub non_pressure: Option<&'a [Vector<T, D>]>,
    /// The source term.
    pub source: Source<'a, T>,
    /// Gain `g_i` of the correction `P_i += g_i s_i`.
    pub gain: &'a [T],
    /// True where only positive sources correct (`P_i += g_i max(s_i, 0)`: pressures grow
    /// monotonically within the solve, Bender & Koschier's DFSPH); false where the correction
    /// may also lower `P_i` (PCISPH).
    pub monotone: bool,
    /// Active boundary particles (eq. 26).
    pub active_boundary: &'a [u32],
    /// Boundary positions (for the bodies' torques under strong coupling).
    pub boundary_positions: &'a [Vector<T, D>],
    /// Boundary velocities `v_b`.
    pub boundary_velocities: &'a [Vector<T, D>],
    /// Effective boundary masses `m̂_b`.
    pub boundary_masses: &'a [T],
    /// The pressure sums' corrections `c_i` ([`crate::forces::gradient_corrections`]);
    /// empty for eq. (28) as it stands.
    pub correction: &'a [T],
    /// Acceleration of free bodies besides the fluid's (gravity; zero for the divergence
    /// source, whose step adds no external force).
    pub body_acceleration: Vector<T, D>,
    /// Fluid particle mass.
    pub mass: T,
    /// Rest density `ρ0`: compressions are measured against it.
    pub rest_density: T,
    /// Step.
    pub dt: T,
    /// Target `η`.
    pub eta: T,
    /// The norm of the compressions that must fall below `η`.
    pub norm: DensityNorm,
    /// Bound on the largest compression beside `η` in `norm` (∞: none).
    pub peak_eta: T,
    /// Background pressure `p_b` (Pa).
    pub background_pressure: T,
    /// The least pressure `p` ([`crate::SolverParams::pressure_floor`]).
    pub pressure_floor: T,
    /// Minimum iterations.
    pub min_iterations: u32,
    /// Maximum iterations.
    pub max_iterations: u32,
}

impl<T: Real, const D: usize> Iteration<'_, T, D> {
    /// Runs the iteration from the pressures `q` (`P_i`; all zero and no walls' pressures
    /// when `zero_start`, which skips the first pressure pass). On return `q` holds the
    /// last `P_i` and `accelerations` the total `a_i^np + a_i^p`.
    /// With `wall`, the walls' pressures are extrapolated from the current iterate before
    /// every pass that reads them ([`crate::wall_pressure`]); with `rigid`, the bodies move
    /// inside the iteration.
    pub fn run(
        &self,
        q: &mut [T],
        accelerations: &mut [Vector<T, D>],
        scratch: &mut Scratch<T, D>,
        zero_start: bool,
        mut wall: Option<&mut WallPressure<T>>,
        mut rigid: Option<&mut RigidCoupling<T, D>>,
    ) -> Solve<T> {
        let n = self.velocities.len();
        let Scratch {
            residual,
            predicted,
        } = scratch;
        residual.resize(n, T::zero());
        predicted.resize(n, Vector::<T, D>::zeros());
        let rho0_sq = self.rest_density * self.rest_density;
        let inv_rho0_sq = T::one() / rho0_sq;
        // `P_b = (Σ_i P_i W_ib + g·Σ_i ρ_i x_bi W_ib / ρ0²) / Σ_i W_ib`, clamped like `P_i`.
        let least = (self.pressure_floor + self.background_pressure) * inv_rho0_sq;
        let active = self.active_boundary;
        let accelerate = |accelerations: &mut [Vector<T, D>],
                          q: &[T],
                          wall: &mut Option<&mut WallPressure<T>>| {
            let wall_q: &[T] = match wall {
                Some(w) => {
                    w.extrapolate(self.nb, active, q, inv_rho0_sq, |v| {
                        let q = v.max(least);
                        (q * rho0_sq - self.background_pressure, q)
                    });
                    &w.p_over_rho2
                }
                None => &[],
            };
            let (m, mb, c) = (self.mass, self.boundary_masses, self.correction);
            match self.non_pressure {
                Some(np) => self.nb.par_map(accelerations, |i, nbr| {
                    np[i] + pressure_acceleration(i, &nbr, m, q, c, mb, wall_q)
                }),
                None => self.nb.par_map(accelerations, |i, nbr| {
                    pressure_acceleration(i, &nbr, m, q, c, mb, wall_q)
                }),
            }
        };
        if zero_start && wall.is_none() {
            // Every `P_i` is zero, and so are the pressure accelerations.
            match self.non_pressure {
                Some(np) => accelerations
                    .par_iter_mut()
                    .zip(np.par_iter())
                    .for_each(|(a, np)| *a = *np),
                None => accelerations
                    .par_iter_mut()
                    .for_each(|a| *a = Vector::<T, D>::zeros()),
            }
        } else {
            accelerate(accelerations, q, &mut wall);
        }
        // Strong coupling ([`crate::rigid`]): the bodies' predicted velocities follow every
        // pressure-acceleration pass.
        let spacing = crate::to_f64(self.mass / self.rest_density).powf(1.0 / D as f64);
        let (rho0_f, dt_f) = (crate::to_f64(self.rest_density), crate::to_f64(self.dt));
        let move_bodies =
            |rigid: &mut RigidCoupling<T, D>, q: &[T], wall: &Option<&mut WallPressure<T>>| {
                let wall_q: &[T] = wall.as_ref().map_or(&[], |w| &w.p_over_rho2);
                rigid.update(
                    self.mass,
                    q,
                    self.correction,
                    wall_q,
                    self.boundary_masses,
                    self.boundary_positions,
                    rho0_f,
                    dt_f,
                    &self.body_acceleration,
                )
            };
        let mut body_residual = 0.0;
        if let Some(r) = rigid.as_deref_mut() {
            r.begin(
                self.nb,
                self.boundary_velocities,
                self.boundary_positions,
                self.active_boundary,
            );
            body_residual = move_bodies(r, q, &wall);
        }
        let (offset, densities, target) = match self.source {
            Source::Density { densities, target } => {
                (target - self.rest_density, Some(densities), target)
            }
            Source::Divergence => (T::zero(), None, T::zero()),
        };
        let mut iterations = 0;
        let mut err = T::zero();
        let mut capped = true;
        while iterations < self.max_iterations {
            // The sources from the predicted velocities.
            let (a, v, dt) = (&*accelerations, self.velocities, self.dt);
            predicted
                .par_iter_mut()
                .zip(v.par_iter().zip(a.par_iter()))
                .for_each(|(p, (v, a))| *p = v + a * dt);
            let vb: &[Vector<T, D>] = rigid
                .as_deref()
                .map_or(self.boundary_velocities, |r| &r.velocities);
            let (mb, m, vs) = (self.boundary_masses, self.mass, &*predicted);
            self.nb.par_map(residual, |i, nbr| {
                let vi = vs[i];
                let mut fluid = T::zero();
                for (j, _, g) in nbr.fluid.iter() {
                    fluid += (vi - vs[j]).dot(g);
                }
                let mut div = m * fluid;
                for (b, _, g) in nbr.boundary.iter() {
                    div += mb[b] * (vi - vb[b]).dot(g);
                }
                match densities {
                    Some(rho) => rho[i] + dt * div - target,
                    None => dt * div,
                }
            });
            // Pressure correction and the norm of the compressions.
            let corrections = q
                .par_iter_mut()
                .zip(residual.par_iter())
                .zip(self.gain.par_iter());
            let monotone = self.monotone;
            let compressions = corrections.map(|((q, &e), &gain)| {
                let step = if monotone { e.max(T::zero()) } else { e };
                *q = (*q + gain * step).max(least);
                (e + offset).max(T::zero())
            });
            let (sum, peak) = compressions
                .map(|e| (e, e))
                .reduce(|| (T::zero(), T::zero()), |a, b| (a.0 + b.0, a.1.max(b.1)));
            err = match self.norm {
                DensityNorm::Max => peak,
                DensityNorm::Mean => sum / real::<T>(n.max(1) as f64),
            } / self.rest_density;
            let peak_held = peak / self.rest_density < self.peak_eta;
            iterations += 1;
            accelerate(accelerations, q, &mut wall);
            if let Some(r) = rigid.as_deref_mut() {
                body_residual = move_bodies(r, q, &wall);
            }
            let bodies_settled = body_residual * dt_f < crate::to_f64(self.eta) * spacing;
            if iterations >= self.min_iterations && err < self.eta && peak_held && bodies_settled {
                capped = false;
                break;
            }
        }
        Solve {
            iterations,
            density_error: err,
            capped,
        }
    }
}
