//! Weakly compressible SPH (Becker & Teschner 2007): pressure from the equation of state (3).

use crate::params::SolverParams;
use crate::Real;
use rayon::prelude::*;

/// Equation of state (3) with an optional background pressure `p_b`:
/// `p = max(c² (ρ − ρ0), p_min)`, entering the pressure sums as `P = (p + p_b)/ρ²`.
///
/// With a free surface ([`SolverParams::free_surface`], the default) `p_min = −p_b`, and with
/// `p_b = 0` (the default) the pressure is clamped at zero: a free-surface particle whose
/// support is only partly filled reads `ρ < ρ0`, and a negative pressure there would glue
/// the surface together (tensile instability) instead of letting it move freely. A flow
/// without a free surface whose pressure falls below its mean (the Taylor-Green vortex, a
/// closed channel) either sets `free_surface = false`, which lifts the clamp, or `p_b > 0`,
/// so that `p` can go negative down to `−p_b`. Pressures are reported as `p`, i.e.
/// relative to `p_b`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EquationOfState<T: Real> {
    rest_density: T,
    c2: T,
    background: T,
    floor: T,
}

impl<T: Real> EquationOfState<T> {
    /// The equation of state of `params` (rest density, sound speed, background pressure).
    pub fn new<const D: usize>(params: &SolverParams<T, D>) -> Self {
        let c = params.sound_speed;
        EquationOfState {
            rest_density: params.rest_density,
            c2: c * c,
            background: params.background_pressure,
            floor: params.pressure_floor(),
        }
    }

    /// `p(ρ)`, relative to the background pressure.
    #[inline]
    pub fn pressure(&self, rho: T) -> T {
        (self.c2 * (rho - self.rest_density)).max(self.floor)
    }

    /// The density at which eq. (3) gives `p` (above the clamp): `ρ0 + p/c²`.
    #[inline]
    pub fn density(&self, p: T) -> T {
        self.rest_density + p / self.c2
    }

    /// `P = (p + p_b)/ρ²` of a particle with pressure `p` and density `rho`.
    #[inline]
    pub fn p_over_rho2(&self, p: T, rho: T) -> T {
        (p + self.background) / (rho * rho)
    }

    /// Pressures and `P_i` from densities.
    pub fn pressures(&self, densities: &[T], p: &mut [T], p_over_rho2: &mut [T]) {
        p.par_iter_mut()
            .zip(p_over_rho2.par_iter_mut())
            .zip(densities.par_iter())
            .for_each(|((p, q), &rho)| {
                *p = self.pressure(rho);
                *q = self.p_over_rho2(*p, rho);
            });
    }
}
