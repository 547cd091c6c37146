//! The blow-up guards' verdicts: which particle tripped them and why, and what the end of
//! a step reads from the new state (non-finite values, escapes, particles behind a wall,
//! energy and momenta).

use super::Simulation;
use crate::error::SphError;
use crate::{lift, to_f64, Real, Vector};

/// The compression `max(ρ/ρ0 − 1, 0)` the density guard and statistics read from the
/// signed density error; a non-finite density reads as infinitely compressed (so that the
/// guard trips on it: `f64::max` would turn a NaN into 0).
pub(super) fn compression(signed: f64) -> f64 {
    if signed.is_finite() {
        signed.max(0.0)
    } else {
        f64::INFINITY
    }
}

#[cfg(test)]
mod guard_tests {
    #[test]
    fn a_nan_density_is_not_read_as_rest_density() {
        assert_eq!(super::compression(f64::NAN), f64::INFINITY);
        assert_eq!(super::compression(f64::INFINITY), f64::INFINITY);
        assert_eq!(super::compression(-0.01), 0.0);
        assert_eq!(super::compression(0.02), 0.02);
    }
}

impl<T: Real, const D: usize> Simulation<T, D> {
    /// The blow-up guard's error once some fluid position or velocity is not finite: the
    /// first such particle, named by id.
    pub(super) fn non_finite_error(&self) -> SphError {
        let f = &self.fluid;
        let bad = |v: &Vector<T, D>| v.iter().any(|c| !to_f64(*c).is_finite());
        let at = |field: &[Vector<T, D>]| field.iter().position(bad);
        let (i, quantity) = match (at(&f.positions), at(&f.velocities)) {
            (Some(i), _) => (i, "position"),
            (None, Some(i)) => (i, "velocity"),
            (None, None) => (
                f.densities
                    .iter()
                    .position(|r| !to_f64(*r).is_finite())
                    .unwrap_or(0),
                "density",
            ),
        };
        SphError::NonFinite {
            step: self.steps,
            particle: f.ids[i],
            quantity,
        }
    }

    /// The blow-up guard's error, once the step's density statistics (computed anyway)
    /// show some particle compressed beyond [`SolverParams::density_error_limit`]: the
    /// first such particle, named by id.
    pub(super) fn density_limit_error(&self) -> SphError {
        let rho0 = self.params.rest_density;
        let error = |r: &T| to_f64(*r / rho0 - T::one());
        let limit = to_f64(self.params.density_error_limit);
        let i = self
            .fluid
            .densities
            .iter()
            .position(|r| error(r) > limit)
            .unwrap_or(0);
        SphError::DensityLimit {
            step: self.steps,
            particle: self.fluid.ids[i],
            density_error: error(&self.fluid.densities[i]),
            limit,
        }
    }

    /// The blow-up guard's error for the first fluid particle outside the domain.
    pub(super) fn escape_error(&self) -> SphError {
        let i = self
            .domain
            .and_then(|domain| {
                self.fluid
                    .positions
                    .iter()
                    .position(|x| !in_box(x, &domain))
            })
            .unwrap_or(0);
        let position = self.fluid.positions[i].iter().map(|c| to_f64(*c)).collect();
        SphError::Escaped {
            step: self.steps,
            particle: self.fluid.ids[i],
            position,
        }
    }
}

/// True if `x` lies in the box `[lo, hi]` (faces included).
pub(super) fn in_box<T: Real, const D: usize>(
    x: &Vector<T, D>,
    (lo, hi): &(Vector<T, D>, Vector<T, D>),
) -> bool {
    (0..D).all(|a| x[a] >= lo[a] && x[a] <= hi[a])
}

/// What the end of a step reads from each particle's new state, summed over particles:
/// the blow-up guards (non-finite values, escapes from the domain, particles behind a
/// container wall) and the fluid's kinetic energy, linear and angular momentum (about the
/// origin).
#[derive(Default)]
pub(super) struct EndOfStep {
    pub(super) non_finite: usize,
    pub(super) escaped: usize,
    pub(super) penetrating: usize,
    pub(super) kinetic_energy: f64,
    pub(super) linear_momentum: nalgebra::Vector3<f64>,
    pub(super) angular_momentum: nalgebra::Vector3<f64>,
}

impl EndOfStep {
    /// One particle at `x` with velocity `v` and mass `m`; `domain` and `walls` as in
    /// [`Simulation`] (no domain: nothing can escape).
    #[inline]
    pub(super) fn of<T: Real, const D: usize>(
        x: &Vector<T, D>,
        v: &Vector<T, D>,
        m: f64,
        domain: Option<&(Vector<T, D>, Vector<T, D>)>,
        walls: &[(Vector<T, D>, Vector<T, D>)],
    ) -> Self {
        let (x3, v3) = (lift(x), lift(v));
        let non_finite = !(x3.iter().chain(v3.iter()).all(|c| c.is_finite()));
        let escaped = !walls.is_empty() && domain.is_some_and(|d| !in_box(x, d));
        let behind = !walls.is_empty() && !escaped && !walls.iter().any(|w| in_box(x, w));
        EndOfStep {
            non_finite: non_finite as usize,
            escaped: escaped as usize,
            penetrating: behind as usize,
            kinetic_energy: 0.5 * m * v3.norm_squared(),
            linear_momentum: v3 * m,
            angular_momentum: x3.cross(&v3) * m,
        }
    }

    pub(super) fn add(self, o: Self) -> Self {
        EndOfStep {
            non_finite: self.non_finite + o.non_finite,
            escaped: self.escaped + o.escaped,
            penetrating: self.penetrating + o.penetrating,
            kinetic_energy: self.kinetic_energy + o.kinetic_energy,
            linear_momentum: self.linear_momentum + o.linear_momentum,
            angular_momentum: self.angular_momentum + o.angular_momentum,
        }
    }
}
