//! The fluid's state behind one object-safe trait: what the scene's simulation reads and
//! sets, converted to `f64` and ordered by particle id at this edge.

use sph_core::{real, to_f64, Real, Simulation, SphError, Vector};
use sph_mcap::{BodyPose, LogWriter};

/// A per-particle field of the fluid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Field {
    /// Positions x (m), `dimension` components.
    Positions,
    /// Velocities v (m/s), `dimension` components.
    Velocities,
    /// Densities ρ (kg/m^D), eq. (15).
    Densities,
    /// Pressures p (Pa).
    Pressures,
}

impl Field {
    /// The field's name, as the Python package spells it.
    pub fn name(self) -> &'static str {
        match self {
            Field::Positions => "positions",
            Field::Velocities => "velocities",
            Field::Densities => "densities",
            Field::Pressures => "pressures",
        }
    }
}

/// A fluid's state in the scene's conventions, whatever its precision and dimension: `f64`
/// values, one row per particle in particle-id order (stable across the solver's Z-order
/// reorderings), rows of `dimension` components for vectors.
pub trait FluidState: Send {
    /// Simulated time (s).
    fn time(&self) -> f64;
    /// Steps taken.
    fn steps(&self) -> u64;
    /// Fluid particles.
    fn fluid_len(&self) -> usize;
    /// Boundary particles (walls and bodies).
    fn boundary_len(&self) -> usize;
    /// The solver's and the boundary model's names.
    fn names(&self) -> (&'static str, &'static str);
    /// Particle ids, ascending: the row order of [`Self::field`].
    fn ids(&self) -> Vec<u32>;
    /// A fluid field, flattened.
    fn field(&self, field: Field) -> Vec<f64>;
    /// Boundary positions and reactions (eq. 24), flattened, in storage order.
    fn boundary_loads(&self) -> (Vec<f64>, Vec<f64>);
    /// Replaces positions or velocities (rows in id order).
    fn set_field(&mut self, field: Field, values: &[f64]) -> Result<(), SphError>;
    /// Writes a log frame of the fluid with the bodies at `poses`.
    fn frame(&self, log: &mut LogWriter, poses: &[BodyPose]) -> Result<(), sph_mcap::LogError>;
}

/// Storage index of each particle, in id order (ids are unique, as restoring checks;
/// carving leaves gaps, so the ids are sorted rather than used as slots).
fn id_order(ids: &[u32]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..ids.len()).collect();
    order.sort_unstable_by_key(|&i| ids[i]);
    order
}

impl<T: Real, const D: usize> FluidState for Simulation<T, D> {
    fn time(&self) -> f64 {
        self.time()
    }
    fn steps(&self) -> u64 {
        self.steps()
    }
    fn fluid_len(&self) -> usize {
        self.fluid().len()
    }
    fn boundary_len(&self) -> usize {
        self.boundary().len()
    }
    fn names(&self) -> (&'static str, &'static str) {
        let p = self.params();
        (p.solver.name(), p.boundary_model.name())
    }
    fn ids(&self) -> Vec<u32> {
        let ids = &self.fluid().ids;
        id_order(ids).into_iter().map(|i| ids[i]).collect()
    }
    fn field(&self, field: Field) -> Vec<f64> {
        let f = self.fluid();
        let order = id_order(&f.ids);
        let vectors = |v: &[Vector<T, D>]| {
            order
                .iter()
                .flat_map(|&i| v[i].iter().map(|&c| to_f64(c)))
                .collect()
        };
        let scalars = |s: &[T]| order.iter().map(|&i| to_f64(s[i])).collect();
        match field {
            Field::Positions => vectors(&f.positions),
            Field::Velocities => vectors(&f.velocities),
            Field::Densities => scalars(&f.densities),
            Field::Pressures => scalars(&f.pressures),
        }
    }
    fn boundary_loads(&self) -> (Vec<f64>, Vec<f64>) {
        let b = self.boundary();
        let flat = |v: &[Vector<T, D>]| {
            v.iter()
                .flat_map(|x| x.iter().map(|&c| to_f64(c)))
                .collect()
        };
        (flat(&b.positions), flat(&b.forces))
    }
    fn set_field(&mut self, field: Field, values: &[f64]) -> Result<(), SphError> {
        let sim = self;
        let n = sim.fluid().len();
        if values.len() != n * D {
            return Err(SphError::param(
                field.name(),
                values.len() / D.max(1),
                format!("rows given; need {n} rows of {D}"),
            ));
        }
        if let Some(k) = values.iter().position(|x| !x.is_finite()) {
            return Err(SphError::param(
                field.name(),
                format!("{:?}", &values[k - k % D..][..D]),
                format!("row {} is not finite", k / D),
            ));
        }
        let order = id_order(&sim.fluid().ids);
        let mut rows = vec![Vector::<T, D>::zeros(); n];
        for (k, &i) in order.iter().enumerate() {
            rows[i] = Vector::<T, D>::from_fn(|a, _| real(values[k * D + a]));
        }
        match field {
            Field::Positions => sim.set_fluid_positions(&rows),
            Field::Velocities => sim.set_fluid_velocities(&rows),
            _ => Err(SphError::param(
                field.name(),
                "",
                "is computed by the solver and cannot be set",
            )),
        }
    }
    fn frame(&self, log: &mut LogWriter, poses: &[BodyPose]) -> Result<(), sph_mcap::LogError> {
        log.frame(self, poses)
    }
}
