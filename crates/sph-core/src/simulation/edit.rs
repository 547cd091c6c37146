//! Changing a running simulation from outside its step: moving boundary sets, the rigid
//! bodies coupled strongly, the fluid's positions and velocities, removing particles, and
//! forcing a fresh neighbour search. Each change is checked before it is applied and takes
//! effect at the next step.

use super::Simulation;
use crate::error::SphError;
use crate::pcisph::PcisphState;
use crate::rigid::RigidBody;
use crate::{to_f64, Real, Vector};

impl<T: Real, const D: usize> Simulation<T, D> {
    /// Places the particles of the moving boundary set `set` at world `positions` with
    /// world `velocities` (in the set's particle order), e.g. from a rigid body's pose:
    /// `x_b = R x_b⁰ + t`, `v_b = v + ω × (x_b − x_cm)`. Takes effect at the next step; `V_b`
    /// is recomputed only where sets come within the support of each other.
    pub fn move_boundary_set(
        &mut self,
        set: usize,
        positions: &[Vector<T, D>],
        velocities: &[Vector<T, D>],
    ) -> Result<(), SphError> {
        let Some(info) = self.boundary.sets.get(set) else {
            return Err(SphError::param(
                "boundary set",
                set,
                format!("no such set (the scene has {})", self.boundary.sets.len()),
            ));
        };
        if info.is_static {
            return Err(SphError::param(
                "boundary set",
                info.name.clone(),
                "is static and cannot move",
            ));
        }
        let n = info.range.len();
        if positions.len() != n || velocities.len() != n {
            return Err(SphError::param(
                "boundary set",
                info.name.clone(),
                format!(
                    "needs {n} positions and velocities, got {} and {}",
                    positions.len(),
                    velocities.len()
                ),
            ));
        }
        let finite = |v: &Vector<T, D>| v.iter().all(|c| to_f64(*c).is_finite());
        if let Some(k) = positions.iter().chain(velocities).position(|v| !finite(v)) {
            return Err(SphError::param(
                "boundary set",
                format!("{}[{}]", info.name, k % n),
                "position and velocity must be finite",
            ));
        }
        self.boundary.move_set(set, positions, velocities);
        if !self.moved_sets.contains(&set) {
            self.moved_sets.push(set);
        }
        Ok(())
    }

    /// Couples `bodies` strongly with the PCISPH or DFSPH pressure solves from the next step
    /// on (see [`crate::rigid`]): their samples move inside the iteration. An empty list returns to
    /// the weak coupling. WCSPH steps ignore them (its explicit pressure needs no
    /// iteration). Each body's set must be a moving one, each at most once, with a finite
    /// positive mass and finite state.
    pub fn set_rigid_bodies(&mut self, bodies: Vec<RigidBody>) -> Result<(), SphError> {
        let mut seen = vec![false; self.boundary.sets.len()];
        for b in &bodies {
            let Some(info) = self.boundary.sets.get(b.set) else {
                return Err(SphError::param("rigid body", b.set, "no such boundary set"));
            };
            if info.is_static || std::mem::replace(&mut seen[b.set], true) {
                return Err(SphError::param(
                    "rigid body",
                    info.name.clone(),
                    "must be a moving boundary set, coupled at most once",
                ));
            }
            let finite = b.inverse_inertia.iter().all(|v| v.is_finite())
                && b.center_of_mass.iter().all(|v| v.is_finite())
                && b.linear_velocity.iter().all(|v| v.is_finite())
                && b.angular_velocity.iter().all(|v| v.is_finite());
            if !(b.mass.is_finite()
                && b.mass > 0.0
                && b.volume.is_finite()
                && b.volume >= 0.0
                && finite)
            {
                return Err(SphError::param(
                    "rigid body",
                    info.name.clone(),
                    "needs a finite mass > 0, a finite volume >= 0 and a finite state",
                ));
            }
            if let Some(k) = b.contacts.iter().position(|c| !c.is_valid()) {
                return Err(SphError::param(
                    "rigid body contact",
                    format!("{} #{k}", info.name),
                    "needs a finite point, gap and obstacle velocity and a unit normal",
                ));
            }
        }
        let ranges: Vec<_> = self.boundary.sets.iter().map(|s| s.range.clone()).collect();
        self.rigid.set_bodies(bodies, &ranges, self.boundary.len());
        Ok(())
    }

    /// The strongly coupled bodies of [`Self::set_rigid_bodies`].
    pub fn rigid_bodies(&self) -> &[RigidBody] {
        self.rigid.bodies()
    }

    /// Replaces the fluid positions (one per particle, in storage order: see
    /// [`crate::FluidParticles::ids`]; wrapped into periodic domains); neighbours, activation and
    /// densities are re-evaluated at once, so [`Self::fluid`] reads consistent densities
    /// before the next step.
    pub fn set_fluid_positions(&mut self, positions: &[Vector<T, D>]) -> Result<(), SphError> {
        self.check_fluid_field("fluid positions", positions)?;
        self.fluid.positions.copy_from_slice(positions);
        let periodic = *self.nb.periodic();
        self.fluid
            .positions
            .iter_mut()
            .for_each(|x| periodic.wrap(x));
        self.nb.invalidate();
        self.refresh();
        Ok(())
    }

    /// Replaces the fluid velocities (one per particle, in storage order).
    pub fn set_fluid_velocities(&mut self, velocities: &[Vector<T, D>]) -> Result<(), SphError> {
        self.check_fluid_field("fluid velocities", velocities)?;
        self.fluid.velocities.copy_from_slice(velocities);
        Ok(())
    }

    fn check_fluid_field(
        &self,
        name: &'static str,
        values: &[Vector<T, D>],
    ) -> Result<(), SphError> {
        let n = self.fluid.len();
        if values.len() != n {
            return Err(SphError::param(
                name,
                values.len(),
                format!("need one value per fluid particle ({n})"),
            ));
        }
        match values
            .iter()
            .position(|v| v.iter().any(|c| !to_f64(*c).is_finite()))
        {
            Some(i) => Err(SphError::param(
                name,
                format!("{:?} at row {i}", values[i].as_slice()),
                "must be finite",
            )),
            None => Ok(()),
        }
    }

    /// Keeps only the fluid particles for which `keep(position)` holds (e.g. to carve the
    /// volume of a body out of a fluid block) and refreshes neighbours and densities.
    pub fn retain_fluid(&mut self, keep: impl Fn(&Vector<T, D>) -> bool) -> Result<(), SphError> {
        let kept: Vec<u32> = (0..self.fluid.len() as u32)
            .filter(|&i| keep(&self.fluid.positions[i as usize]))
            .collect();
        if kept.is_empty() {
            return Err(SphError::EmptyFluid);
        }
        self.fluid.reorder(&kept);
        let n = kept.len();
        self.p_over_rho2 = vec![T::zero(); n];
        self.non_pressure = vec![Vector::<T, D>::zeros(); n];
        self.pcisph = PcisphState::default();
        self.dfsph.reset();
        self.refresh();
        Ok(())
    }

    /// Step of the last Z-order reordering.
    pub fn reordered_at(&self) -> u64 {
        self.reordered_at
    }

    /// Makes the next step rebuild its neighbour candidate lists.
    pub fn invalidate_neighbor_lists(&mut self) {
        self.nb.invalidate();
    }

    /// Puts a checked [`crate::SimulationState`] in place (see [`Self::restore`]).
    pub(crate) fn restore_parts(&mut self, s: &crate::SimulationState<T, D>) {
        let n = s.positions.len();
        self.time = s.time;
        self.steps = s.steps;
        self.reordered_at = s.reordered_at;
        let f = &mut self.fluid;
        f.positions.clone_from(&s.positions);
        f.velocities.clone_from(&s.velocities);
        f.accelerations.clone_from(&s.accelerations);
        f.pressures.clone_from(&s.pressures);
        f.ids.clone_from(&s.ids);
        f.densities = if s.densities.len() == n {
            s.densities.clone()
        } else {
            vec![T::zero(); n]
        };
        self.p_over_rho2 = vec![T::zero(); n];
        self.non_pressure = vec![Vector::<T, D>::zeros(); n];
        self.pcisph = PcisphState::default();
        self.dfsph.reset();
        self.boundary.positions.clone_from(&s.boundary_positions);
        self.boundary.velocities.clone_from(&s.boundary_velocities);
        let moving: Vec<usize> = (0..self.boundary.sets.len())
            .filter(|&k| !self.boundary.sets[k].is_static)
            .collect();
        for &k in &moving {
            let r = self.boundary.sets[k].range.clone();
            let (x, v) = (
                self.boundary.positions[r.clone()].to_vec(),
                self.boundary.velocities[r].to_vec(),
            );
            self.boundary.move_set(k, &x, &v);
        }
        if !moving.is_empty() {
            self.nb.boundary_moved();
        }
        self.moved_sets = moving;
        self.nb.invalidate();
    }

    /// Index of the boundary set called `name`.
    pub fn boundary_set(&self, name: &str) -> Option<usize> {
        self.boundary.sets.iter().position(|s| s.name == name)
    }
}
