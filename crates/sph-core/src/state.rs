//! The dynamic state of a simulation, for checkpoints and resuming (the file format
//! lives elsewhere: this is plain data).

use crate::error::SphError;
use crate::simulation::Simulation;
use crate::{to_f64, Real, Vector};

/// Everything a step reads that earlier steps wrote: fluid positions, velocities,
/// accelerations (the force bound of Δt uses them) and pressures (PCISPH warm start), in
/// storage order with their ids, the boundary particles' positions and velocities (moving
/// sets), the clock and the reordering phase.
#[derive(Clone, Debug, PartialEq)]
pub struct SimulationState<T: Real, const D: usize> {
    /// Simulated time (s).
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// Step of the last Z-order reordering.
    pub reordered_at: u64,
    /// Fluid positions.
    pub positions: Vec<Vector<T, D>>,
    /// Fluid velocities.
    pub velocities: Vec<Vector<T, D>>,
    /// Fluid accelerations of the last step.
    pub accelerations: Vec<Vector<T, D>>,
    /// Fluid pressures of the last step.
    pub pressures: Vec<T>,
    /// Fluid densities: state under the continuity form ([`crate::continuity`]), which
    /// cannot restore without them; eq. (15) recomputes them (empty is accepted there).
    pub densities: Vec<T>,
    /// Fluid particle ids.
    pub ids: Vec<u32>,
    /// Boundary positions.
    pub boundary_positions: Vec<Vector<T, D>>,
    /// Boundary velocities.
    pub boundary_velocities: Vec<Vector<T, D>>,
}

impl<T: Real, const D: usize> Simulation<T, D> {
    /// Takes a checkpoint of the dynamic state and makes the next step rebuild its
    /// neighbour lists, exactly as a simulation restored from this checkpoint will: the
    /// two then continue bitwise identically (same thread count, same build).
    pub fn checkpoint(&mut self) -> SimulationState<T, D> {
        self.invalidate_neighbor_lists();
        let (f, b) = (self.fluid(), self.boundary());
        SimulationState {
            time: self.time(),
            steps: self.steps(),
            reordered_at: self.reordered_at(),
            positions: f.positions.clone(),
            velocities: f.velocities.clone(),
            accelerations: f.accelerations.clone(),
            pressures: f.pressures.clone(),
            densities: f.densities.clone(),
            ids: f.ids.clone(),
            boundary_positions: b.positions.clone(),
            boundary_velocities: b.velocities.clone(),
        }
    }

    /// Restores a checkpoint taken from a simulation of the same scene. The boundary must
    /// have the same particle count; the fluid may differ from the built one (its count is
    /// the checkpoint's).
    pub fn restore(&mut self, s: &SimulationState<T, D>) -> Result<(), SphError> {
        let n = s.positions.len();
        if n == 0 {
            return Err(SphError::EmptyFluid);
        }
        if [
            s.velocities.len(),
            s.accelerations.len(),
            s.pressures.len(),
            s.ids.len(),
        ]
        .iter()
        .any(|&k| k != n)
        {
            return Err(SphError::param(
                "checkpoint",
                n,
                "fluid arrays of different lengths",
            ));
        }
        let continuity = self.params().density_form == crate::DensityForm::Continuity;
        if s.densities.len() != n && (continuity || !s.densities.is_empty()) {
            return Err(SphError::param(
                "checkpoint",
                s.densities.len(),
                format!(
                    "holds {} densities for {n} fluid particles{}",
                    s.densities.len(),
                    if continuity {
                        " (density_form = \"continuity\" carries them as state)"
                    } else {
                        ""
                    }
                ),
            ));
        }
        if s.densities
            .iter()
            .any(|r| !(to_f64(*r) > 0.0 && to_f64(*r).is_finite()))
        {
            return Err(SphError::param(
                "checkpoint",
                "densities",
                "must be finite and > 0",
            ));
        }
        let mut ids = s.ids.clone();
        ids.sort_unstable();
        if let Some(w) = ids.windows(2).find(|w| w[0] == w[1]) {
            return Err(SphError::param(
                "checkpoint",
                w[0],
                "particle id appears more than once (ids must be unique)",
            ));
        }
        let nb = self.boundary().len();
        if s.boundary_positions.len() != nb || s.boundary_velocities.len() != nb {
            return Err(SphError::param(
                "checkpoint",
                s.boundary_positions.len(),
                format!("boundary particle count differs from the scene's {nb}"),
            ));
        }
        let finite = |v: &Vector<T, D>| v.iter().all(|c| to_f64(*c).is_finite());
        if !(s
            .positions
            .iter()
            .chain(&s.velocities)
            .chain(&s.accelerations)
            .all(finite)
            && s.time.is_finite())
        {
            return Err(SphError::param(
                "checkpoint",
                "state",
                "holds non-finite values",
            ));
        }
        self.restore_parts(s);
        Ok(())
    }
}
