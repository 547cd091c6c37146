//! Weakly compressible SPH (Becker & Teschner 2007): pressure from the equation of state (3).

use crate::Real;
use rayon::prelude::*;

/// Equation of state (3), `p = c² (ρ − ρ0)`, clamped at zero: a free-surface particle whose
/// support is only partly filled reads `ρ < ρ0`, and a negative pressure there would glue the
/// surface together (tensile instability) instead of letting it move freely.
#[inline]
pub fn pressure<T: Real>(rho: T, rest_density: T, sound_speed: T) -> T {
    (sound_speed * sound_speed * (rho - rest_density)).max(T::zero())
}

/// Pressures and `P_i = p_i/ρ_i²` from densities.
pub fn pressures<T: Real>(densities: &[T], rest_density: T, sound_speed: T, p: &mut [T], p_over_rho2: &mut [T]) {
    p.par_iter_mut().zip(p_over_rho2.par_iter_mut()).zip(densities.par_iter()).for_each(|((p, q), &rho)| {
        *p = pressure(rho, rest_density, sound_speed);
        *q = *p / (rho * rho);
    });
}

