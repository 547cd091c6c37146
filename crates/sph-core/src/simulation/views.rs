//! Read-only views of a running simulation: its clock, the last step's statistics, the
//! particles, the parameters and the neighbour pairs, and the fluid-fluid forces (a
//! diagnostic of eqs. (10) and (28)).

use super::Simulation;
use crate::boundary::BoundaryParticles;
use crate::fluid::FluidParticles;
use crate::forces::pressure_acceleration;
use crate::kernel::CubicSpline;
use crate::neighbors::NeighborSearch;
use crate::params::SolverParams;
use crate::stats::StepStats;
use crate::{sampling, wcsph, Real, Vector};

impl<T: Real, const D: usize> Simulation<T, D> {
    /// Statistics of the last step.
    pub fn stats(&self) -> &StepStats {
        &self.stats
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Fluid particles (in storage order; see [`FluidParticles::ids`]).
    pub fn fluid(&self) -> &FluidParticles<T, D> {
        &self.fluid
    }

    /// Boundary particles, with their volumes, masses and the last reactions (eq. 24).
    pub fn boundary(&self) -> &BoundaryParticles<T, D> {
        &self.boundary
    }

    /// Pressures `p_b` (Pa) the active boundary particles carried in the last step with
    /// [`crate::BoundaryPressure::Extrapolated`], indexed like [`Self::boundary`]; empty with
    /// eq. (16), whose walls carry none.
    pub fn boundary_pressures(&self) -> &[T] {
        &self.wall_pressure.pressures
    }

    /// Parameters.
    pub fn params(&self) -> &SolverParams<T, D> {
        &self.params
    }

    /// The kernel.
    pub fn kernel(&self) -> &CubicSpline<T, D> {
        &self.kernel
    }

    /// Neighbour lists of the last refresh.
    pub fn neighbors(&self) -> &NeighborSearch<T, D> {
        &self.nb
    }

    /// The containers of a built scene, in the order of [`Self::walls`] (boundary sets
    /// `0..n`); empty for simulations assembled with [`Self::from_parts`].
    pub fn containers(&self) -> &[sampling::BoxContainer<T, D>] {
        &self.containers
    }

    /// Container wall boxes (spanned by each container's first boundary layer).
    pub fn walls(&self) -> &[(Vector<T, D>, Vector<T, D>)] {
        &self.walls
    }

    /// The domain a fluid particle may not leave (the escape guard's box): the wall boxes'
    /// hull grown by two support radii, unbounded above open tops and along periodic axes;
    /// `None` without containers.
    pub fn domain(&self) -> Option<&(Vector<T, D>, Vector<T, D>)> {
        self.domain.as_ref()
    }

    /// Per-particle fluid-fluid pressure and viscous forces `m a_i` of the current state,
    /// without boundary or gravity terms: their sum vanishes by the symmetry of (28), (10).
    pub fn fluid_fluid_forces(&self) -> Vec<Vector<T, D>> {
        let f = &self.fluid;
        let eos = wcsph::EquationOfState::new(&self.params);
        let q: Vec<T> = f
            .densities
            .iter()
            .map(|&r| eos.p_over_rho2(eos.pressure(r), r))
            .collect();
        let visc = &self.viscosity;
        let mut out = vec![Vector::<T, D>::zeros(); f.len()];
        self.nb.par_map(&mut out, |i, n| {
            let fluid_only = crate::neighbors::Neighbors {
                boundary: crate::neighbors::PairSlice {
                    index: &[],
                    w: &[],
                    grad: &[],
                },
                ..n
            };
            let no_boundary = BoundaryParticles::default();
            (pressure_acceleration(i, &fluid_only, f.mass, &q, &[], &[], &[])
                + visc.acceleration(i, &fluid_only, f, &no_boundary))
                * f.mass
        });
        out
    }
}
