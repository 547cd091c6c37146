//! Fluid particle storage: structure of arrays, reordered along the Z-curve.

use crate::{Real, Vector};

/// Fluid particles as a structure of arrays. All particles share one mass `m = ρ0 d^D`.
///
/// The arrays are permuted every few steps into the Morton order of the neighbour grid
/// ([`FluidParticles::reorder`]) so that neighbours sit close in memory; [`FluidParticles::ids`]
/// keeps each particle's original index so users can follow particles across reorders.
#[derive(Clone, Debug)]
pub struct FluidParticles<T: Real, const D: usize> {
    /// Positions `x_i` (m).
    pub positions: Vec<Vector<T, D>>,
    /// Velocities `v_i` (m/s).
    pub velocities: Vec<Vector<T, D>>,
    /// Densities `ρ_i` from eq. (15) at the start of the last step (kg/m^D).
    pub densities: Vec<T>,
    /// Pressures `p_i` used in the last step (Pa in 3D).
    pub pressures: Vec<T>,
    /// Accelerations `a_i` of the last step, eq. (29) (m/s²).
    pub accelerations: Vec<Vector<T, D>>,
    /// Original index of each particle (stable under reordering).
    pub ids: Vec<u32>,
    /// Mass of every fluid particle (kg, or kg/m in 2D).
    pub mass: T,
}

impl<T: Real, const D: usize> FluidParticles<T, D> {
    /// Fluid particles at `positions` with `velocities`, each of mass `mass`.
    pub fn new(positions: Vec<Vector<T, D>>, velocities: Vec<Vector<T, D>>, mass: T) -> Self {
        let n = positions.len();
        FluidParticles {
            positions,
            velocities,
            densities: vec![T::zero(); n],
            pressures: vec![T::zero(); n],
            accelerations: vec![Vector::<T, D>::zeros(); n],
            ids: (0..n as u32).collect(),
            mass,
        }
    }

    /// Number of fluid particles.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// True when there is no fluid particle.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Permutes every per-particle array so that particle `k` becomes the old `order[k]`
    /// (`order` may also be a subset: the particles not in it are dropped).
    pub fn reorder(&mut self, order: &[u32]) {
        permute(&mut self.positions, order);
        permute(&mut self.velocities, order);
        permute(&mut self.densities, order);
        permute(&mut self.pressures, order);
        permute(&mut self.accelerations, order);
        permute(&mut self.ids, order);
    }
}

/// `v[k] ← v[order[k]]`: a per-particle field follows a reordering of the particles.
pub(crate) fn permute<X: Copy>(v: &mut Vec<X>, order: &[u32]) {
    let p: Vec<X> = order.iter().map(|&i| v[i as usize]).collect();
    *v = p;
}
