//! WCSPH densities from the continuity equation, with δ-SPH density diffusion.
//!
//! The paper's density is the summation (15), recomputed from the positions every step. The
//! alternative every engineering WCSPH code uses (DualSPHysics, the δ-SPH family) carries
//! the density as state and advances it with the SPH continuity equation,
//!
//! `dρ_i/dt = Σ_j m (v_i − v_j)·∇W_ij + Σ_b m̂_b (v_i − v_b)·∇W_ib + D_i`,
//!
//! the wall term with the volume-corrected masses of eq. (15), so that a wall approached
//! raises the density as the summation's wall term would. The walls push through the
//! extrapolated wall pressures ([`crate::wall_pressure`]), which the form requires: under
//! eq. (16) the push is the particle's own pressure, which only grows as fast as it closes
//! in, and the settled tank's floor corners leak (measured at δ = 0.1 and 0.5). A free surface keeps
//! `ρ = ρ0` (the summation reads a deficiency there), and particle disorder no longer
//! writes itself into the density: what is left of the pressure noise is acoustic, and `D_i`
//! damps it (Molteni & Colagrossi 2009; Antuono et al. 2010):
//!
//! `D_i = 2 δ h c Σ_j (ψ_ij) (x_j − x_i)·∇W_ij / (|x_ij|² + εh²) m/ρ_j`,
//!
//! with `ψ_ij = (ρ_j − ρ_i) − (ρ_j^H − ρ_i^H)`: the density difference less its hydrostatic
//! part `ρ_j^H − ρ_i^H = ρ0 g·(x_j − x_i)/c²` (eq. 3 applied to `ρ0 g·x`), the form of
//! Fourtakas, Dominguez, Vacondio & Rogers (2019). Without the hydrostatic part the term
//! diffuses the hydrostatic density gradient itself, and near walls, where the fluid sum
//! is one-sided, drives a spurious flux that sinks the column (Fourtakas et al. Fig. 3).
//! The diffusion acts between fluid particles only: walls take no part (as in
//! DualSPHysics' dynamic boundaries). `ε = 10⁻²`; `δ = 0.1` is the literature's value, 0.5
//! our default (measured, [`crate::SolverParams::density_diffusion`]).
//! The term is antisymmetric in `i, j` (the `m/ρ_j` weights aside), so it moves density
//! between particles without creating mass.

use crate::fluid::FluidParticles;
use crate::neighbors::NeighborSearch;
use crate::{real, Real, Vector};

/// How WCSPH finds its densities.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum DensityForm {
    /// Eq. (15) from the positions every step, the paper's.
    #[default]
    Summation,
    /// The continuity equation above, integrated with the velocities; the densities are
    /// state (they go into checkpoints).
    Continuity,
}

impl DensityForm {
    /// Name used in scenes: `"summation"` or `"continuity"`.
    pub fn name(self) -> &'static str {
        match self {
            DensityForm::Summation => "summation",
            DensityForm::Continuity => "continuity",
        }
    }
}

/// The constants of `dρ/dt` for one step.
#[derive(Clone, Copy, Debug)]
pub struct Continuity<T: Real, const D: usize> {
    /// `2 δ h c`.
    pub two_delta_h_c: T,
    /// `ε h²`.
    pub eps_h2: T,
    /// `ρ0 g / c²`: the hydrostatic density gradient.
    pub hydrostatic: Vector<T, D>,
}

impl<T: Real, const D: usize> Continuity<T, D> {
    /// The constants for diffusion coefficient `delta`, smoothing length `h`, sound speed
    /// `c`, rest density `rho0` and gravity `g`.
    pub fn new(delta: T, h: T, c: T, rho0: T, g: Vector<T, D>) -> Self {
        Continuity {
            two_delta_h_c: real::<T>(2.0) * delta * h * c,
            eps_h2: real::<T>(0.01) * h * h,
            hydrostatic: g * (rho0 / (c * c)),
        }
    }

    /// `dρ_i/dt` of every fluid particle into `out`.
    pub fn rates(
        &self,
        nb: &NeighborSearch<T, D>,
        fluid: &FluidParticles<T, D>,
        boundary_masses: &[T],
        boundary_velocities: &[Vector<T, D>],
        out: &mut [T],
    ) {
        let (x, v, rho, m) = (
            &fluid.positions,
            &fluid.velocities,
            &fluid.densities,
            fluid.mass,
        );
        let diffuse = self.two_delta_h_c > T::zero();
        nb.par_map(out, |i, n| {
            let (xi, vi, ri) = (x[i], v[i], rho[i]);
            let mut div = T::zero();
            let mut diffusion = T::zero();
            for (j, _, g) in n.fluid.iter() {
                div += (vi - v[j]).dot(g);
                if diffuse {
                    // x_ji = x_j − x_i; ψ_ij less its hydrostatic part ρ0 g·x_ji / c².
                    let x_ji = -n.separation(&xi, &x[j]);
                    let psi = (rho[j] - ri) - self.hydrostatic.dot(&x_ji);
                    let r2 = x_ji.norm_squared();
                    diffusion += psi * x_ji.dot(g) / ((r2 + self.eps_h2) * rho[j]);
                }
            }
            let mut wall = T::zero();
            for (b, _, g) in n.boundary.iter() {
                wall += boundary_masses[b] * (vi - boundary_velocities[b]).dot(g);
            }
            m * div + wall + self.two_delta_h_c * m * diffusion
        });
    }
}
