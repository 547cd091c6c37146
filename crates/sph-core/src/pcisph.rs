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

use crate::kernel::CubicSpline;
use crate::neighbors::Neighbors;
use crate::pressure_solve::Scratch;
pub use crate::pressure_solve::{Problem, Solve, Unknowns};
use crate::{real, Real, Vector};

/// The largest fraction of a Jacobi step on a particle's own diagonal ([`diagonal_sum`])
/// that its correction may take. The prototype's `δ` is ½ of one for a full neighbourhood
/// and `S_i / 2S` in general; the one-sided particles of a 3D dam break, at `S_i` = 2-3 S,
/// took 1-1.5 steps and oscillated. ¾ sits between; ½ (IISPH's relaxation) converged there
/// in as many iterations, but in the stress suite's pinch of fluid under a ball driven into
/// the floor (a chaotic case) it let the compression reach 29% against 15% at ¾.
pub const MAX_RELAXATION: f64 = 0.75;

/// Scratch array of the iteration, kept between steps.
#[derive(Clone, Debug, Default)]
pub struct PcisphState<T: Real, const D: usize> {
    /// The iteration's scratch arrays.
    scratch: Scratch<T, D>,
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

impl<T: Real, const D: usize> PcisphState<T, D> {
    /// Solves for pressures with the gain `δ_i/ρ0²` of [`delta`] on the larger of
    /// `prototype_sum` ([`prototype_sum`]) and the particle's [`diagonal_sum`] over
    /// `2 MAX_RELAXATION`, filling `out` ([`Problem::solve_density`]).
    pub fn solve(
        &mut self,
        pb: &Problem<'_, T, D>,
        prototype_sum: T,
        out: Unknowns<'_, T, D>,
    ) -> Solve<T> {
        let inv_rho0_sq = T::one() / (pb.rest_density * pb.rest_density);
        // `δ_i (ρ*_i − ρ_target)` enters `P_i` divided by `ρ0²`.
        self.gain.resize(pb.velocities.len(), T::zero());
        pb.nb.par_map(&mut self.gain, |_, nbr| {
            let own =
                diagonal_sum(&nbr, pb.mass, pb.boundary_masses) / real::<T>(2.0 * MAX_RELAXATION);
            let sum = own.max(prototype_sum);
            delta(sum, pb.mass, pb.rest_density, pb.dt) * inv_rho0_sq
        });
        pb.solve_density(&self.gain, false, &mut self.scratch, out)
    }
}
