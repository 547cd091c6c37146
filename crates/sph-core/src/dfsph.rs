//! Divergence-free SPH (Bender & Koschier, SCA 2015 and IEEE TVCG 23(3), 2017) with the
//! volume-corrected single layer in its factors and sources.
//!
//! A DFSPH step (Algorithm 1 of the 2017 paper, in this crate's notation
//! `P_i = p_i/ρ0²` and eqs. 28 + 16 for the pressure acceleration):
//!
//! 1. after the neighbour search and the densities (15), the factors
//!    `α_i = 1 / (m² S_i)`, `S_i = |Σ_j ∇W_ij + Σ_b (m̂_b/m) ∇W_ib|² + Σ_j |∇W_ij|²`
//!    ([`crate::pcisph::diagonal_sum`]; the paper's eq. 14 with the boundary's
//!    volume-corrected masses in the first sum);
//! 2. the divergence-free solve: pressures `P^v` that make the density rate
//!    `Dρ_i/Dt = Σ_j m (v_i − v_j)·∇W_ij + Σ_b m̂_b (v_i − v_b)·∇W_ib` vanish for the
//!    velocities `v_i + Δt a^p_i(P^v)`, which replace `v_i` (the paper's eqs. 9-11 and
//!    Algorithm 3); it stops once the mean (or max) of `max(Δt Dρ_i/Dt, 0)/ρ0` is below
//!    `η_v`;
//! 3. the non-pressure accelerations (viscosity, gravity) on the divergence-free velocities;
//! 4. the constant-density solve: pressures `P^ρ` whose velocities
//!    `v*_i = v_i + Δt (a^np_i + a^p_i(P^ρ))` bring the predicted density to the full
//!    lattice's (the paper's eqs. 12-16 and Algorithm 2, with the target of our PCISPH);
//! 5. symplectic Euler (33) with `v*`.
//!
//! Both solves are the Jacobi iteration of [`crate::pressure_solve`] with the gain
//! `α_i/Δt²`, the paper's stiffness `κ_i = (ρ*_i − ρ0) α_i/Δt²` written on `P_i`. Departures
//! from the paper, each for a reason stated where it is made:
//!
//! - As in the paper, each iteration's correction is clamped at zero (pressures only grow
//!   within a solve). Letting it also lower the pressure, as our PCISPH does, made the
//!   undamped Jacobi step (`α_i`, relaxation 1) oscillate and blow up the 20k dam break
//!   within 7 steps; relaxed to ¾ it ran, but needed 67 iterations a step at η = 0.1%
//!   where the clamped form needs 47.
//! - The divergence-free solve's pressures are clamped at zero on free-surface flows (only
//!   compressing velocity fields are corrected, as in the paper) and unclamped without a free
//!   surface.
//! - Warm starts: the constant-density solve starts from `γ P^ρ` of the previous step, the
//!   divergence-free solve from `γ` times the previous step's impulse `Δt P^v` over the new
//!   `Δt` (`P^v` scales as `1/Δt`), `γ = ¼` by default (SPlisHSPlasH: ½). Since pressures
//!   only grow within a solve, `γ = 1` ratchets them up from step to step: the 2D
//!   hydrostatic tank left the domain after 750 steps. With `γ = ½` a 0.6 m x 0.3 m tank at
//!   rest (d = 1 cm, α = 0.05, c = 25 m/s) never settles: the constant-density solve stops
//!   on the mean norm with half of the carried-over pressure still to rebuild, and the two
//!   solves trade the column's load from step to step (kinetic energy 1.37 J/m after 2.5 s,
//!   4.0 iterations a step); with `γ = ¼` it reads 2.3e-3 J/m (6.2 iterations). On the 20k
//!   dam break's first 0.5 s `γ = ¼` takes 2.8 iterations a step against 2.2 (mean density
//!   error 0.89% against 0.80%), so the speed scenes ask for ½.
//! - Bodies coupled strongly ([`crate::rigid`]) move inside both solves; the impulse of the
//!   divergence-free solve is carried into the constant-density solve's start, and the
//!   reactions handed to the rigid solver after the step are those of `P^v + P^ρ`, which
//!   together moved the fluid. Leaving the bodies out of the divergence-free solve made a
//!   light box (0.1 ρ0) in the stress suite's tank compress the fluid by 90% and let it
//!   through a wall. With them in, two heavy boxes stacked on the floor reached a 38%
//!   compression while the prediction did not know rapier's contacts; with the contacts
//!   holding the predicted velocities ([`crate::rigid`]), 5.5-7.4%. Under the mean norm the
//!   film left under a single resting box still bursts now and then (docs/known-gaps.md,
//!   "DFSPH with bodies").

use crate::neighbors::NeighborSearch;
use crate::params::DensityNorm;
use crate::pcisph::diagonal_sum;
use crate::pressure_solve::{Iteration, Problem, Scratch, Solve, Source, Unknowns};
use crate::rigid::RigidCoupling;
use crate::{real, Real, Vector};
use rayon::prelude::*;

/// A particle whose `S_i` is below this fraction of the filled lattice's has (almost) no
/// neighbours: its factor is zero instead of unbounded (a lone splash particle has nothing to
/// push against).
const LONE_PARTICLE: f64 = 1e-3;

/// The fraction of a full support's neighbours below which a particle takes no part in the
/// divergence-free solve (SPlisHSPlasH: 7 of 12 in 2D, 20 of 32 in 3D at this support).
pub const DEFICIENT: f64 = 0.6;

/// Scratch arrays and the previous step's pressures, kept between steps.
#[derive(Clone, Debug, Default)]
pub struct DfsphState<T: Real, const D: usize> {
    /// `α_i/Δt²`: the gain of the constant-density solve.
    gain: Vec<T>,
    /// The same, zero where the neighbourhood is deficient ([`DEFICIENT`]): the
    /// divergence-free solve's.
    divergence_gain: Vec<T>,
    /// The iteration's scratch arrays.
    scratch: Scratch<T, D>,
    /// `P^v_i` of this step's divergence-free solve.
    divergence: Vec<T>,
    /// `Δt P^v_i` of the last step, for the warm start.
    impulse: Vec<T>,
    /// `p_i` of the last constant-density solve, for its warm start.
    constant_density: Vec<T>,
    /// Pressure accelerations of the divergence-free solve.
    acceleration: Vec<Vector<T, D>>,
}

impl<T: Real, const D: usize> DfsphState<T, D> {
    /// Step 1: the factors `α_i/Δt²` for the step `dt` (`prototype` is the filled lattice's
    /// `S`, [`crate::pcisph::prototype_sum`]; `full_support` the neighbours of a particle
    /// inside a filled lattice).
    ///
    /// As in SPlisHSPlasH, the divergence-free solve leaves particles with fewer than
    /// [`DEFICIENT`] of `full_support` neighbours (fluid and boundary) alone: at a free
    /// surface or a front, only compressing velocity fields are corrected, and correcting a
    /// partly filled support pushes the surface outwards. On the Martin & Moyce dam break
    /// the divergence-free solve sped the front up (RMS error against the experiment at every
    /// tabulated time 8.8% without it, 10.9% with it on every particle, 10.5% with this rule).
    pub fn factors(
        &mut self,
        nb: &NeighborSearch<T, D>,
        mass: T,
        boundary_masses: &[T],
        prototype: T,
        full_support: usize,
        dt: T,
    ) {
        let n = nb.n_fluid();
        self.gain.resize(n, T::zero());
        self.divergence_gain.resize(n, T::zero());
        let lone = prototype * real::<T>(LONE_PARTICLE);
        let scale = T::one() / (mass * mass * dt * dt);
        let enough = (DEFICIENT * full_support as f64).ceil() as usize;
        self.gain
            .par_iter_mut()
            .zip(self.divergence_gain.par_iter_mut())
            .enumerate()
            .for_each(|(i, (g, gv))| {
                let nbr = nb.of(i);
                let s = diagonal_sum(&nbr, mass, boundary_masses);
                *g = if s > lone { scale / s } else { T::zero() };
                let count = nbr.fluid.len() + nbr.boundary.len();
                *gv = if count >= enough { *g } else { T::zero() };
            });
    }

    /// Step 2: the divergence-free solve on `velocities` (replaced by
    /// `v_i + Δt a^p_i(P^v)`). `pb` gives the pairs, the boundary, `Δt`, the norm, the warm
    /// start, the bound `η_v` on the norm of `max(Δt Dρ_i/Dt, 0)/ρ0` (as `eta`), the
    /// iteration bounds (`max_iterations = 0`: no divergence-free solve) and the least `P^v`
    /// (`pressure_floor`: 0 at a free surface, where only compressions are corrected); its
    /// densities, non-pressure accelerations, target and background pressure are not read.
    pub fn divergence_solve(
        &mut self,
        pb: &Problem<'_, T, D>,
        velocities: &mut [Vector<T, D>],
        mut rigid: Option<&mut RigidCoupling<T, D>>,
    ) -> Solve<T> {
        let n = velocities.len();
        self.divergence.resize(n, T::zero());
        self.acceleration.resize(n, Vector::<T, D>::zeros());
        if pb.max_iterations == 0 {
            self.divergence.fill(T::zero());
            self.impulse.clear();
            return Solve::default();
        }
        let gamma = pb.warm_start;
        let warm = gamma > T::zero() && self.impulse.len() == n;
        let inv_dt = T::one() / pb.dt;
        if warm {
            self.divergence
                .par_iter_mut()
                .zip(self.impulse.par_iter())
                .for_each(|(q, j)| *q = gamma * *j * inv_dt);
        } else {
            self.divergence.fill(T::zero());
        }
        let iteration = Iteration {
            nb: pb.nb,
            velocities,
            non_pressure: None,
            source: Source::Divergence,
            gain: &self.divergence_gain,
            monotone: true,
            active_boundary: pb.active_boundary,
            boundary_positions: pb.boundary_positions,
            boundary_velocities: pb.boundary_velocities,
            boundary_masses: pb.boundary_masses,
            correction: pb.correction,
            body_acceleration: Vector::<T, D>::zeros(),
            mass: pb.mass,
            rest_density: pb.rest_density,
            dt: pb.dt,
            eta: pb.eta,
            norm: pb.norm,
            peak_eta: pb.peak_eta,
            background_pressure: T::zero(),
            pressure_floor: pb.pressure_floor,
            min_iterations: pb.min_iterations,
            max_iterations: pb.max_iterations,
        };
        let solve = iteration.run(
            &mut self.divergence,
            &mut self.acceleration,
            &mut self.scratch,
            !warm,
            None,
            rigid.as_deref_mut(),
        );
        if let Some(r) = rigid {
            r.carry_over();
        }
        let dt = pb.dt;
        velocities
            .par_iter_mut()
            .zip(self.acceleration.par_iter())
            .for_each(|(v, a)| *v += a * dt);
        self.impulse.resize(n, T::zero());
        self.impulse
            .par_iter_mut()
            .zip(self.divergence.par_iter())
            .for_each(|(j, q)| *j = *q * dt);
        solve
    }

    /// Step 4: the constant-density solve. On return `out.accelerations` holds the total
    /// `a^np_i + a^p_i(P^ρ)`, `out.p_over_rho2` the `P^v_i + P^ρ_i` that together moved the
    /// fluid in this step, whose reactions (eq. 24) the walls and bodies receive, and
    /// `out.pressures` its `p_i`: at rest the two solves share the load of gravity (a pressure
    /// field the constant-density solve leaves short, the divergence-free solve makes up at
    /// the next step), so neither alone is the fluid's pressure. The warm start reads the
    /// constant-density part, kept here (or `pressures` after a [`Self::reset`]).
    pub fn density_solve(&mut self, pb: &Problem<'_, T, D>, out: Unknowns<'_, T, D>) -> Solve<T> {
        let Unknowns {
            pressures,
            p_over_rho2,
            accelerations,
            wall,
            rigid,
        } = out;
        if self.constant_density.len() != pressures.len() {
            self.constant_density.clear();
            self.constant_density.extend_from_slice(pressures);
        }
        let constant_density = Unknowns {
            pressures: &mut self.constant_density,
            p_over_rho2: &mut *p_over_rho2,
            accelerations,
            wall,
            rigid,
        };
        let solve = pb.solve_density(&self.gain, true, &mut self.scratch, constant_density);
        let rho0_sq = pb.rest_density * pb.rest_density;
        let divergence = (self.divergence.len() == p_over_rho2.len()).then_some(&self.divergence);
        p_over_rho2
            .par_iter_mut()
            .zip(pressures.par_iter_mut())
            .enumerate()
            .for_each(|(i, (q, p))| {
                if let Some(v) = divergence {
                    *q += v[i];
                }
                *p = *q * rho0_sq - pb.background_pressure;
            });
        solve
    }

    /// The per-particle memory follows a reordering of the fluid particles
    /// ([`crate::FluidParticles::reorder`]).
    pub(crate) fn reorder(&mut self, order: &[u32]) {
        for v in [&mut self.impulse, &mut self.constant_density] {
            if v.len() == order.len() {
                crate::fluid::permute(v, order);
            } else {
                v.clear();
            }
        }
    }

    /// Forgets the previous step's pressures (after particles are removed or restored).
    pub fn reset(&mut self) {
        *self = DfsphState::default();
    }
}

/// The default norm of DFSPH's stop tests: the mean, as in Bender & Koschier.
pub const DEFAULT_NORM: DensityNorm = DensityNorm::Mean;
