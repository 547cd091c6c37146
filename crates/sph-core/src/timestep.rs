//! Step size control, eqs. (30)-(32).

use crate::forces::Viscosity;
use crate::params::{SolverKind, SolverParams};
use crate::{Real, Vector};

/// The bounds that set one step's `Δt`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepBounds<T: Real> {
    /// CFL bound (30): `C_cfl h / (c + max|v|)` for WCSPH; `C_cfl h / max|v|` for PCISPH and DFSPH,
    /// whose pressure iteration, not the sound speed, enforces incompressibility.
    pub cfl: T,
    /// Viscous bound (31): `C_ν h² / ν_max`.
    pub viscous: T,
    /// PCISPH and DFSPH only: force bound `C_f √(h / max|a|)` (Ihmsen et al. 2010).
    pub force: T,
    /// The chosen step (32), also bounded by `max_dt`.
    pub dt: T,
}

/// `Δt = min(Δt_cfl, Δt_ν, ...)` (eq. 32) from the current velocities and, for PCISPH, the
/// accelerations of the previous step.
///
/// `max|v|` in (30) is the largest speed of a fluid particle or of a boundary particle
/// (`boundary_speed`: moving bodies, sliding lids): a body moving into fluid at rest must
/// not cross more than `C_cfl h` per step either. Without it, PCISPH, whose step is not
/// bounded by the sound speed, let a body rising at 2.6 m/s move 0.6 d into the fluid in one
/// step (61% density error and fluid inside the body in the stress suite).
pub fn step_bounds<T: Real, const D: usize>(
    params: &SolverParams<T, D>,
    visc: &Viscosity<T>,
    velocities: &[Vector<T, D>],
    boundary_speed: T,
    accelerations: &[Vector<T, D>],
) -> StepBounds<T> {
    use rayon::prelude::*;
    let h = params.h();
    let inf = T::max_value().unwrap_or_else(|| crate::real(1e30));
    let vmax = velocities
        .par_iter()
        .map(|v| v.norm())
        .reduce(T::zero, T::max)
        .max(boundary_speed);
    let nu = visc.max_kinematic();
    let viscous = if nu > T::zero() {
        params.viscous_cfl * h * h / nu
    } else {
        inf
    };
    let (cfl, force) = match params.solver {
        SolverKind::Wcsph => (params.cfl * h / (params.sound_speed + vmax), inf),
        SolverKind::Pcisph { .. } | SolverKind::Dfsph { .. } => {
            let amax = accelerations
                .par_iter()
                .map(|a| a.norm())
                .reduce(T::zero, T::max)
                .max(params.gravity.norm());
            let cfl = if vmax > T::zero() {
                params.cfl * h / vmax
            } else {
                inf
            };
            let force = if amax > T::zero() {
                params.force_cfl * (h / amax).sqrt()
            } else {
                inf
            };
            (cfl, force)
        }
    };
    let dt = cfl.min(viscous).min(force).min(params.max_dt);
    StepBounds {
        cfl,
        viscous,
        force,
        dt,
    }
}
