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
    /// PCISPH and DFSPH only, where `C_H > 0`: head bound `C_H h / √(|g| H)`.
    pub head: T,
    /// The chosen step (32), also bounded by `max_dt`.
    pub dt: T,
}

/// `Δt = min(Δt_cfl, Δt_ν, ...)` (eq. 32) from the current velocities and, for PCISPH, the
/// accelerations of the previous step.
///
/// The head bound `Δt ≤ C_H h/√(|g| H)` (`H` the extent of the fluid `positions` along
/// gravity, an upper bound on the hydrostatic head) is ours, beyond the paper: it bounds
/// `Π = |g| H Δt²/h² ≤ C_H²`. A pressure iteration that starts from no pressure (or a
/// fraction of the last) must carry a column's weight within the step from the density
/// error it predicts, and that error grows as `Π`: at rest PCISPH's iterations at
/// `η = 1%` were `(1.8-2.1)·10² Π` over 30-90 spacings of depth and 0.5-2 cm spacings
/// (docs/known-gaps.md, "Deep columns at rest"), so the bound holds them to a count that
/// no longer grows with the depth.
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
    positions: &[Vector<T, D>],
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
    let (cfl, force, head) = match params.solver {
        SolverKind::Wcsph => (params.cfl * h / (params.sound_speed + vmax), inf, inf),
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
            (cfl, force, head_bound(params, h, positions, inf))
        }
    };
    let dt = cfl.min(viscous).min(force).min(head).min(params.max_dt);
    StepBounds {
        cfl,
        viscous,
        force,
        head,
        dt,
    }
}

/// `C_H h/√(|g| H)` for the fluid at `positions`, `inf` when `C_H = 0`, without gravity or
/// with the fluid level across it.
fn head_bound<T: Real, const D: usize>(
    params: &SolverParams<T, D>,
    h: T,
    positions: &[Vector<T, D>],
    inf: T,
) -> T {
    use rayon::prelude::*;
    let g = params.gravity.norm();
    if params.head_cfl <= T::zero() || g <= T::zero() || positions.is_empty() {
        return inf;
    }
    let up = -params.gravity / g;
    let (lo, hi) = positions
        .par_iter()
        .map(|x| {
            let z = x.dot(&up);
            (z, z)
        })
        .reduce(|| (inf, -inf), |a, b| (a.0.min(b.0), a.1.max(b.1)));
    let extent = hi - lo;
    if extent > T::zero() {
        params.head_cfl * h / (g * extent).sqrt()
    } else {
        inf
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The head bound is `C_H h/√(|g| H)` with `H` the fluid's extent along gravity, so it
    /// bounds `Π = |g| H Δt²/h²` by `C_H²`; it is left out at `C_H = 0`, under WCSPH and
    /// without gravity.
    #[test]
    fn head_bound_holds_the_head_number() {
        let mut p = SolverParams::<f64, 2>::new(0.01, 1000.0);
        p.solver = SolverKind::pcisph(0.01);
        p.max_dt = 1.0;
        p.head_cfl = 0.25;
        // A column 0.65 m deep at rest, gravity along −y, tilted slightly in x.
        let x: Vec<Vector<f64, 2>> = (0..66)
            .map(|k| Vector::<f64, 2>::new(0.001 * k as f64, 0.01 * k as f64))
            .collect();
        let v = vec![Vector::<f64, 2>::zeros(); x.len()];
        let a = v.clone();
        let visc = Viscosity::new(&p);
        let b = step_bounds(&p, &visc, &v, 0.0, &a, &x);
        let (g, h, depth): (f64, f64, f64) = (9.81, p.h(), 0.65);
        assert!((b.head - 0.25 * h / (g * depth).sqrt()).abs() < 1e-15);
        let pi = g * depth * b.dt * b.dt / (h * h);
        assert!(pi <= 0.0625 * (1.0 + 1e-12), "Π = {pi}");
        p.head_cfl = 0.0;
        assert!(step_bounds(&p, &visc, &v, 0.0, &a, &x).head > 1e29);
        p.head_cfl = 0.25;
        p.solver = SolverKind::Wcsph;
        assert!(step_bounds(&p, &visc, &v, 0.0, &a, &x).head > 1e29);
        p.solver = SolverKind::dfsph(0.01);
        p.gravity = Vector::<f64, 2>::zeros();
        assert!(step_bounds(&p, &visc, &v, 0.0, &a, &x).head > 1e29);
    }
}
