//! The SPH sums shared by both solvers: density (15), pressure accelerations (28) + (16),
//! artificial viscosity (9)-(10) + (17)-(18), and the boundary reactions (19)-(22), (24).
//!
//! Pressure enters every pressure sum as `P_i = p_i/ρ_i²` (WCSPH) or `p_i/ρ0²` (PCISPH), so
//! the fluid's acceleration and the boundary's reaction use the very same value and
//! action equals reaction to round-off (eq. 23).

use crate::boundary::BoundaryParticles;
use crate::fluid::FluidParticles;
use crate::kernel::CubicSpline;
use crate::neighbors::{Neighbors, NeighborSearch};
use crate::{real, Real, Vector};

/// Density of every fluid particle, eq. (15):
/// `ρ_i = m W(0) + Σ_{j∈F(i)} m W_ij + Σ_{b∈B(i)} m̂_b W_ib`.
pub fn densities<T: Real, const D: usize>(
    nb: &NeighborSearch<T, D>,
    kernel: &CubicSpline<T, D>,
    mass: T,
    boundary_mass: &[T],
    out: &mut [T],
) {
    let self_w = kernel.w_of_distance(T::zero());
    nb.par_map(out, |_, n| density_of(&n, mass, self_w, boundary_mass));
}

/// Eq. (15) for one particle given its neighbours.
#[inline]
pub fn density_of<T: Real, const D: usize>(n: &Neighbors<'_, T, D>, mass: T, self_w: T, boundary_mass: &[T]) -> T {
    let fluid: T = n.fluid.w.iter().fold(self_w, |s, &w| s + w);
    let wall = n.boundary.iter().fold(T::zero(), |s, (b, w, _)| s + boundary_mass[b] * w);
    mass * fluid + wall
}

/// Pressure acceleration of particle `i`, eqs. (28) + (16):
/// `a_i = −Σ_j m (P_i + P_j) ∇W_ij − Σ_b m̂_b P_i ∇W_ib`.
#[inline]
pub fn pressure_acceleration<T: Real, const D: usize>(
    i: usize,
    n: &Neighbors<'_, T, D>,
    mass: T,
    p_over_rho2: &[T],
    boundary_mass: &[T],
) -> Vector<T, D> {
    let pi = p_over_rho2[i];
    let mut a = Vector::<T, D>::zeros();
    for (j, _, g) in n.fluid.iter() {
        a -= g * (mass * (pi + p_over_rho2[j]));
    }
    for (b, _, g) in n.boundary.iter() {
        a -= g * (boundary_mass[b] * pi);
    }
    a
}

/// Artificial viscosity constants: `ν = 2αhc/(ρ_i + ρ_j)` (eq. 9) and `εh²` with `ε = 10⁻²`.
#[derive(Clone, Copy, Debug)]
pub struct Viscosity<T: Real> {
    two_alpha_h_c: T,
    eps_h2: T,
    rest_density: T,
}

impl<T: Real> Viscosity<T> {
    /// Viscosity for `α`, smoothing length `h`, sound speed `c` and rest density `ρ0`.
    pub fn new(alpha: T, h: T, c: T, rest_density: T) -> Self {
        Viscosity { two_alpha_h_c: real::<T>(2.0) * alpha * h * c, eps_h2: real::<T>(0.01) * h * h, rest_density }
    }

    /// True when `α = 0` (no viscous pass at all).
    pub fn is_off(&self) -> bool {
        self.two_alpha_h_c == T::zero()
    }

    /// `Π` of eq. (9) (`rho_j` = ρ_j) or eq. (17) (`rho_j` = ρ0).
    #[inline(always)]
    pub fn pi<const D: usize>(&self, v_ij: &Vector<T, D>, x_ij: &Vector<T, D>, rho_i: T, rho_j: T) -> T {
        let vx = v_ij.dot(x_ij);
        if vx >= T::zero() {
            return T::zero();
        }
        let nu = self.two_alpha_h_c / (rho_i + rho_j);
        -nu * vx / (x_ij.norm_squared() + self.eps_h2)
    }

    /// Viscous acceleration of particle `i`, eqs. (10) + (18).
    #[inline]
    pub fn acceleration<const D: usize>(
        &self,
        i: usize,
        n: &Neighbors<'_, T, D>,
        fluid: &FluidParticles<T, D>,
        boundary: &BoundaryParticles<T, D>,
    ) -> Vector<T, D> {
        let (xi, vi, ri) = (fluid.positions[i], fluid.velocities[i], fluid.densities[i]);
        let mut a = Vector::<T, D>::zeros();
        for (j, _, g) in n.fluid.iter() {
            let p = self.pi(&(vi - fluid.velocities[j]), &(xi - fluid.positions[j]), ri, fluid.densities[j]);
            a -= g * (fluid.mass * p);
        }
        for (b, _, g) in n.boundary.iter() {
            let p = self.pi(&(vi - boundary.velocities[b]), &(xi - boundary.positions[b]), ri, self.rest_density);
            a -= g * (boundary.masses[b] * p);
        }
        a
    }

    /// Largest kinematic viscosity for the viscous step bound (31): `ρ ν = αhc` for
    /// `ρ_i = ρ_j`, i.e. eq. (9) made kinematic by the density it divides by.
    pub fn max_kinematic(&self) -> T {
        self.two_alpha_h_c * real::<T>(0.5)
    }
}

/// Reactions on boundary particles, eqs. (19)-(22) summed by (24):
/// `f_b = Σ_i m_i m̂_b (P_i + Π_ib) ∇W_ib`, the exact negative of what each fluid particle
/// received from `b`. Forces are written only for active boundary particles.
pub fn boundary_reactions<T: Real, const D: usize>(
    nb: &NeighborSearch<T, D>,
    fluid: &FluidParticles<T, D>,
    p_over_rho2: &[T],
    visc: &Viscosity<T>,
    boundary: &mut BoundaryParticles<T, D>,
) {
    let m = fluid.mass;
    let rho0 = visc.rest_density;
    nb.for_each_boundary_pair(|i, b, _, g| {
        let pi_visc = visc.pi(
            &(fluid.velocities[i] - boundary.velocities[b]),
            &(fluid.positions[i] - boundary.positions[b]),
            fluid.densities[i],
            rho0,
        );
        let f = g * (m * boundary.masses[b] * (p_over_rho2[i] + pi_visc));
        boundary.forces[b] += f;
    });
}
