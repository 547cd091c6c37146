//! The SPH sums shared by both solvers: density (15), pressure accelerations (28) + (16),
//! artificial viscosity (9)-(10) + (17)-(18), and the boundary reactions (19)-(22), (24).
//!
//! Pressure enters every pressure sum as `P_i = p_i/ρ_i²` (WCSPH) or `p_i/ρ0²` (PCISPH), so
//! the fluid's acceleration and the boundary's reaction use the very same value and
//! action equals reaction to round-off (eq. 23).

use crate::boundary::BoundaryParticles;
use crate::fluid::FluidParticles;
use crate::kernel::CubicSpline;
use crate::neighbors::{NeighborSearch, Neighbors};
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
pub fn density_of<T: Real, const D: usize>(
    n: &Neighbors<'_, T, D>,
    mass: T,
    self_w: T,
    boundary_mass: &[T],
) -> T {
    let fluid: T = n.fluid.w.iter().fold(self_w, |s, &w| s + w);
    let wall = n
        .boundary
        .iter()
        .fold(T::zero(), |s, (b, w, _)| s + boundary_mass[b] * w);
    mass * fluid + wall
}

/// Pressure acceleration of particle `i`, eqs. (28) + (16):
/// `a_i = −Σ_j m (P_i + P_j) ∇W_ij − Σ_b m̂_b (P_i + P_b) ∇W_ib`, with `P_b = 0` (eq. 16
/// itself) when `boundary_p_over_rho2` is empty, or the boundary pressures of
/// [`crate::wall_pressure`] otherwise.
#[inline]
pub fn pressure_acceleration<T: Real, const D: usize>(
    i: usize,
    n: &Neighbors<'_, T, D>,
    mass: T,
    p_over_rho2: &[T],
    boundary_mass: &[T],
    boundary_p_over_rho2: &[T],
) -> Vector<T, D> {
    let pi = p_over_rho2[i];
    let mut a = Vector::<T, D>::zeros();
    for (j, _, g) in n.fluid.iter() {
        a -= g * (mass * (pi + p_over_rho2[j]));
    }
    if boundary_p_over_rho2.is_empty() {
        for (b, _, g) in n.boundary.iter() {
            a -= g * (boundary_mass[b] * pi);
        }
    } else {
        for (b, _, g) in n.boundary.iter() {
            a -= g * (boundary_mass[b] * (pi + boundary_p_over_rho2[b]));
        }
    }
    a
}

/// Viscosity: the artificial viscosity of eqs. (9) and (17), acting between approaching
/// particles, `Π_ij = −ν_ij v_ij·x_ij/(|x_ij|² + εh²)` with `ν_ij = 2αhc/(ρ_i + ρ_j)`, plus an
/// optional laminar (physical) viscosity `ν` in the form of Morris, Fox & Zhu (1997),
/// `a_i = Σ_j m_j ν (ρ_i + ρ_j)/(ρ_i ρ_j) (x_ij·∇W_ij)/(|x_ij|² + εh²) v_ij`, a Laplacian
/// that stays accurate with the few neighbours of `h = d`; `ε = 10⁻²`. Both are
/// antisymmetric in `i, j`, so fluid-fluid forces cancel and walls get the exact reaction.
#[derive(Clone, Copy, Debug)]
pub struct Viscosity<T: Real> {
    two_alpha_h_c: T,
    laminar: T,
    /// `2(D+2)ν`: the laminar viscosity as the artificial one's `αhc` (step bound only).
    laminar_as_alpha_h_c: T,
    eps_h2: T,
    rest_density: T,
    /// Factor on the fluid-boundary terms ([`crate::SolverParams::boundary_viscosity`]).
    boundary_factor: T,
}

impl<T: Real> Viscosity<T> {
    /// The viscosity of `params`: `α`, the laminar `ν`, `h`, `c` and `ρ0`.
    pub fn new<const D: usize>(params: &crate::SolverParams<T, D>) -> Self {
        let h = params.h();
        let nu = params.kinematic_viscosity;
        Viscosity {
            two_alpha_h_c: real::<T>(2.0) * params.viscosity_alpha * h * params.sound_speed,
            laminar: nu,
            laminar_as_alpha_h_c: real::<T>(2.0 * (D as f64 + 2.0)) * nu,
            eps_h2: real::<T>(0.01) * h * h,
            rest_density: params.rest_density,
            boundary_factor: params.boundary_viscosity,
        }
    }

    /// True when `α = 0` and `ν = 0` (no viscous pass at all).
    pub fn is_off(&self) -> bool {
        self.two_alpha_h_c == T::zero() && self.laminar == T::zero()
    }

    /// Acceleration of `i` per unit mass of partner `j`, eqs. (10) and (18) plus the
    /// laminar term: `−Π_ij ∇W_ij + ν (ρ_i + ρ_j)/(ρ_i ρ_j) (x_ij·∇W_ij)/(|x_ij|² + εh²) v_ij`,
    /// with `rho_j = ρ0` for a boundary partner (eq. 17).
    ///
    /// `Π_ij` is evaluated for every pair and zeroed for receding ones by a selection, not a
    /// branch: about half the pairs approach, in no order a branch predictor could learn.
    /// Each term takes one division (their latency, not the multiplications, sets the cost
    /// of the pass).
    #[inline(always)]
    pub fn pair<const D: usize>(
        &self,
        v_ij: &Vector<T, D>,
        x_ij: &Vector<T, D>,
        grad: &Vector<T, D>,
        rho_i: T,
        rho_j: T,
    ) -> Vector<T, D> {
        let vx = v_ij.dot(x_ij);
        let r2 = x_ij.norm_squared() + self.eps_h2;
        let mut a = Vector::<T, D>::zeros();
        if self.two_alpha_h_c > T::zero() {
            let pi = -self.two_alpha_h_c * vx / ((rho_i + rho_j) * r2);
            a -= grad * if vx < T::zero() { pi } else { T::zero() };
        }
        if self.laminar > T::zero() {
            a += v_ij * (self.laminar * (rho_i + rho_j) * x_ij.dot(grad) / (rho_i * rho_j * r2));
        }
        a
    }

    /// [`Self::pair`] for a boundary partner `b` (eq. 18, `ρ_b = ρ0` by eq. 17), times the
    /// boundary viscosity factor; the same value is the fluid's acceleration and, with the
    /// opposite sign, the boundary's reaction.
    #[inline(always)]
    pub fn boundary_pair<const D: usize>(
        &self,
        v_ib: &Vector<T, D>,
        x_ib: &Vector<T, D>,
        grad: &Vector<T, D>,
        rho_i: T,
    ) -> Vector<T, D> {
        self.pair(v_ib, x_ib, grad, rho_i, self.rest_density) * self.boundary_factor
    }

    /// Viscous acceleration of particle `i`, eqs. (10) + (18) and the laminar term.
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
            let x_ij = n.separation(&xi, &fluid.positions[j]);
            a += self.pair(
                &(vi - fluid.velocities[j]),
                &x_ij,
                g,
                ri,
                fluid.densities[j],
            ) * fluid.mass;
        }
        for (b, _, g) in n.boundary.iter() {
            let x_ib = n.separation(&xi, &boundary.positions[b]);
            a += self.boundary_pair(&(vi - boundary.velocities[b]), &x_ib, g, ri)
                * boundary.masses[b];
        }
        a
    }

    /// Kinematic viscosity for the viscous step bound (31): the coefficient `αhc` of
    /// eq. (9) for `ρ_i = ρ_j`, plus the laminar `ν` expressed the same way, `2(D+2)ν` (the
    /// `αhc` whose artificial viscosity dissipates like `ν`, Monaghan 2005). `C_ν = 0.4`
    /// then bounds `Δt` by `0.05 h²/ν` in 2D, within Morris et al.'s `0.125 h²/ν`.
    pub fn max_kinematic(&self) -> T {
        self.two_alpha_h_c * real::<T>(0.5) + self.laminar_as_alpha_h_c
    }
}

/// Reactions on boundary particles, eqs. (19)-(22) summed by (24):
/// `f_b = Σ_i m_i m̂_b ((P_i + P_b) ∇W_ib − a^visc_ib)` (`P_b` as in
/// [`pressure_acceleration`]) (`a^visc` of [`Viscosity::pair`]: `−Π_ib ∇W_ib`
/// plus the laminar term), the exact negative of what each fluid particle
/// received from `b`. Forces are written only for active boundary particles.
pub fn boundary_reactions<T: Real, const D: usize>(
    nb: &NeighborSearch<T, D>,
    fluid: &FluidParticles<T, D>,
    p_over_rho2: &[T],
    boundary_p_over_rho2: &[T],
    visc: &Viscosity<T>,
    boundary: &mut BoundaryParticles<T, D>,
) {
    let wall = |b: usize| boundary_p_over_rho2.get(b).copied().unwrap_or(T::zero());
    let m = fluid.mass;
    let periodic = nb.periodic();
    nb.for_each_boundary_pair(|i, b, _, g| {
        let x_ib = periodic.image(fluid.positions[i] - boundary.positions[b]);
        let v_ib = fluid.velocities[i] - boundary.velocities[b];
        let viscous = visc.boundary_pair(&v_ib, &x_ib, g, fluid.densities[i]);
        boundary.forces[b] += (g * (p_over_rho2[i] + wall(b)) - viscous) * (m * boundary.masses[b]);
    });
}
