//! Stepping a fluid whatever carries it: the plain simulation, or the simulation coupled
//! with rigid bodies through rapier. The rapier-side conversions (poses, checkpointed body
//! states) live here, at the edge where the coupling's types meet the log's.

use crate::fluid_state::FluidState;
use sph_core::{to_f64, Real, Simulation, SphError, StepStats};
use sph_mcap::{BodyCheckpoint, BodyPose, BodyShape};

/// A rigid body's state and its last fluid load, in the scene's conventions.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyReport {
    /// Name (the scene's, or `body N`).
    pub name: String,
    /// `"dynamic"`, `"fixed"` or `"kinematic"`.
    pub kind: &'static str,
    /// Position of the body origin (m).
    pub position: Vec<f64>,
    /// Orientation: `[angle]` (rad) in 2D, the scaled rotation axis (rad) in 3D, as the
    /// scene's `rotation` key.
    pub rotation: Vec<f64>,
    /// Linear velocity of the body origin's frame (m/s).
    pub linear_velocity: Vec<f64>,
    /// Angular velocity (rad/s): one value in 2D, three in 3D.
    pub angular_velocity: Vec<f64>,
    /// Fluid force of the last step, eq. (25) (N).
    pub force: Vec<f64>,
    /// Fluid torque about the centre of mass of the last step, eq. (25) (N m; one value in 2D).
    pub torque: Vec<f64>,
    /// Fluid particles more than half a spacing inside the body in the last step.
    pub penetrating: usize,
}

/// Something that steps a fluid, a plain simulation or one coupled with rigid bodies,
/// whatever its precision and dimension (the trait is object-safe: the scene's simulation
/// holds a `Box<dyn Stepper>`).
pub trait Stepper: Send {
    /// Advances one step.
    fn advance(&mut self) -> Result<&StepStats, SphError>;
    /// The fluid's state.
    fn fluid_state(&self) -> &dyn FluidState;
    /// The fluid's state, to set particle fields.
    fn fluid_state_mut(&mut self) -> &mut dyn FluidState;
    /// The bodies' states and last loads.
    fn bodies(&self) -> Vec<BodyReport> {
        Vec::new()
    }
    /// Prescribes the velocities of a kinematic body.
    fn set_motion(&mut self, body: usize, _linear: &[f64], _angular: &[f64]) -> Result<(), String> {
        Err(format!(
            "no such body: the scene has none (asked for body {body})"
        ))
    }
    /// Body poses for a log frame.
    fn poses(&self) -> Vec<BodyPose> {
        Vec::new()
    }
    /// Body shapes for the log.
    fn shapes(&self) -> Vec<BodyShape> {
        Vec::new()
    }
    /// The mechanical energy of fluid and bodies, kinetic plus potential above the
    /// domain's floor ([`sph_core::diagnostics::mechanical_energy`]); `None` where something
    /// drives the scene (a sliding lid, a kinematic body, gravity along an unbounded axis).
    fn mechanical_energy(&self) -> Option<f64>;
    /// A checkpoint, encoded (the next step rebuilds its lists, as a resumed run will).
    fn checkpoint(&mut self) -> Vec<u8>;
    /// Restores an encoded checkpoint.
    fn restore(&mut self, bytes: &[u8]) -> Result<(), String>;
}

impl<T: Real, const D: usize> Stepper for Simulation<T, D> {
    fn advance(&mut self) -> Result<&StepStats, SphError> {
        self.step()
    }
    fn fluid_state(&self) -> &dyn FluidState {
        self
    }
    fn fluid_state_mut(&mut self) -> &mut dyn FluidState {
        self
    }
    fn mechanical_energy(&self) -> Option<f64> {
        sph_core::diagnostics::mechanical_energy(self)
    }
    fn checkpoint(&mut self) -> Vec<u8> {
        let state = Simulation::checkpoint(self);
        sph_mcap::checkpoint::encode(&state, &[])
    }
    fn restore(&mut self, bytes: &[u8]) -> Result<(), String> {
        let c = sph_mcap::checkpoint::decode::<T, D>(bytes)?;
        if !c.bodies.is_empty() {
            return Err(format!(
                "checkpoint has {} bodies, the scene none",
                c.bodies.len()
            ));
        }
        Simulation::restore(self, &c.state).map_err(|e| e.to_string())
    }
}

/// A body pose as a log frame wants it: translation and quaternion in 3D.
fn pose_of<const D: usize>(name: &str, s: &sph_coupling::BodyState<D>) -> BodyPose {
    let mut m = nalgebra::Matrix3::<f64>::identity();
    for r in 0..D {
        for c in 0..D {
            m[(r, c)] = s.rotation[(r, c)];
        }
    }
    let q = nalgebra::UnitQuaternion::from_rotation_matrix(
        &nalgebra::Rotation3::from_matrix_unchecked(m),
    );
    let t = sph_coupling::world::lift(&s.translation);
    BodyPose {
        name: name.into(),
        translation: [t.x, t.y, t.z],
        rotation: [q.i, q.j, q.k, q.w],
    }
}

impl<T: Real, W: sph_coupling::RigidWorld<D> + Send, const D: usize> Stepper
    for sph_coupling::Coupled<T, W, D>
{
    fn advance(&mut self) -> Result<&StepStats, SphError> {
        match self.step() {
            Ok(s) => Ok(&s.fluid),
            Err(sph_coupling::CouplingError::Fluid(e)) => Err(e),
            Err(e) => Err(SphError::param("body", e, "the coupling failed")),
        }
    }
    fn fluid_state(&self) -> &dyn FluidState {
        self.fluid()
    }
    fn fluid_state_mut(&mut self) -> &mut dyn FluidState {
        self.fluid_mut()
    }
    fn mechanical_energy(&self) -> Option<f64> {
        let fluid = self.fluid();
        let mut energy = sph_core::diagnostics::mechanical_energy(fluid)?;
        let floor = sph_core::diagnostics::potential_floor(fluid)?;
        let g = fluid.params().gravity.map(to_f64);
        for b in self.bodies() {
            match b.kind {
                sph_coupling::BodyKind::Fixed => continue,
                sph_coupling::BodyKind::Kinematic => return None,
                sph_coupling::BodyKind::Dynamic => {}
            }
            let s = self.world().state(b.handle);
            let (mass, spin) = self.world().mass_and_spin(b.handle);
            energy += 0.5 * mass * s.linear_velocity.norm_squared()
                + 0.5 * spin.dot(&s.angular_velocity)
                + mass * (-g.dot(&s.center_of_mass) - floor);
        }
        Some(energy)
    }
    fn bodies(&self) -> Vec<BodyReport> {
        let angular = |w: &nalgebra::Vector3<f64>| {
            if D == 2 {
                vec![w.z]
            } else {
                w.iter().copied().collect()
            }
        };
        self.bodies()
            .iter()
            .map(|b| {
                let s = self.world().state(b.handle);
                let rotation = if D == 2 {
                    vec![s.rotation[(1, 0)].atan2(s.rotation[(0, 0)])]
                } else {
                    let m = nalgebra::Matrix3::from_fn(|r, c| s.rotation[(r, c)]);
                    nalgebra::Rotation3::from_matrix_unchecked(m)
                        .scaled_axis()
                        .iter()
                        .copied()
                        .collect()
                };
                BodyReport {
                    name: b.name.clone(),
                    kind: b.kind.name(),
                    position: s.translation.iter().copied().collect(),
                    rotation,
                    linear_velocity: s.linear_velocity.iter().copied().collect(),
                    angular_velocity: angular(&s.angular_velocity),
                    force: b.force.iter().copied().collect(),
                    torque: angular(&b.torque),
                    penetrating: b.penetrating,
                }
            })
            .collect()
    }
    fn set_motion(&mut self, body: usize, linear: &[f64], angular: &[f64]) -> Result<(), String> {
        let spin = if D == 2 { 1 } else { 3 };
        if linear.len() != D || angular.len() != spin {
            return Err(format!(
                "linear_velocity needs {D} components and angular_velocity {spin}, got {} and {}",
                linear.len(),
                angular.len()
            ));
        }
        let mut w = nalgebra::Vector3::zeros();
        if D == 2 {
            w.z = angular[0];
        } else {
            w.copy_from_slice(angular);
        }
        let motion = sph_coupling::Motion {
            linear_velocity: nalgebra::SVector::<f64, D>::from_fn(|a, _| linear[a]),
            angular_velocity: w,
            path: Vec::new(),
        };
        self.set_motion(body, motion).map_err(|e| e.to_string())
    }
    fn poses(&self) -> Vec<BodyPose> {
        self.bodies()
            .iter()
            .map(|b| pose_of(&b.name, &self.world().state(b.handle)))
            .collect()
    }
    fn shapes(&self) -> Vec<BodyShape> {
        let size = to_f64(self.fluid().params().spacing);
        self.bodies()
            .iter()
            .map(|b| {
                let samples = b
                    .local_samples
                    .iter()
                    .map(|p| sph_coupling::world::lift(p).into())
                    .collect();
                BodyShape {
                    name: b.name.clone(),
                    samples,
                    size,
                }
            })
            .collect()
    }
    fn checkpoint(&mut self) -> Vec<u8> {
        let bodies: Vec<BodyCheckpoint> = self
            .bodies()
            .iter()
            .map(|b| {
                let s = self.world().state(b.handle);
                BodyCheckpoint {
                    name: b.name.clone(),
                    translation: s.translation.iter().copied().collect(),
                    rotation: s.rotation.transpose().iter().copied().collect(),
                    linear_velocity: s.linear_velocity.iter().copied().collect(),
                    angular_velocity: s.angular_velocity.iter().copied().collect(),
                }
            })
            .collect();
        let state = self.fluid_mut().checkpoint();
        sph_mcap::checkpoint::encode(&state, &bodies)
    }
    fn restore(&mut self, bytes: &[u8]) -> Result<(), String> {
        let c = sph_mcap::checkpoint::decode::<T, D>(bytes)?;
        if c.bodies.len() != self.bodies().len() {
            return Err(format!(
                "checkpoint has {} bodies, the scene {}",
                c.bodies.len(),
                self.bodies().len()
            ));
        }
        // Every body is checked before any is moved: a refused checkpoint changes nothing.
        for (k, bc) in c.bodies.iter().enumerate() {
            let b = &self.bodies()[k];
            if bc.name != b.name {
                return Err(format!(
                    "checkpoint body {k} (`{}`) does not match the scene's `{}`",
                    bc.name, b.name
                ));
            }
            for (field, values, n) in [
                ("translation", &bc.translation, D),
                ("rotation", &bc.rotation, D * D),
                ("linear_velocity", &bc.linear_velocity, D),
                ("angular_velocity", &bc.angular_velocity, 3),
            ] {
                if values.len() != n {
                    return Err(format!(
                        "checkpoint body {k} (`{}`): {field} has {} values, expected {n}",
                        bc.name,
                        values.len()
                    ));
                }
                if values.iter().any(|x| !x.is_finite()) {
                    return Err(format!(
                        "checkpoint body {k} (`{}`): {field} {values:?} is not finite",
                        bc.name
                    ));
                }
            }
            // A rotation within f32 round-off of orthonormal (rapier stores f32 poses), the
            // 2D one embedded in 3D.
            let r = nalgebra::Matrix3::<f64>::from_fn(|r, col| match (r < D, col < D) {
                (true, true) => bc.rotation[r * D + col],
                _ => f64::from(u8::from(r == col)),
            });
            let off = (r.transpose() * r - nalgebra::Matrix3::identity()).amax();
            let det = r.determinant();
            if off > 1e-4 || det < 0.0 {
                return Err(format!(
                    "checkpoint body {k} (`{}`): rotation is not a rotation matrix \
                     (|RᵀR − I| = {off:.2e}, det {det:.3})",
                    bc.name
                ));
            }
        }
        for (k, bc) in c.bodies.iter().enumerate() {
            let handle = self.bodies()[k].handle;
            let mut s = self.world().state(handle);
            s.translation = nalgebra::SVector::<f64, D>::from_fn(|a, _| bc.translation[a]);
            s.rotation = nalgebra::SMatrix::<f64, D, D>::from_fn(|r, col| bc.rotation[r * D + col]);
            s.linear_velocity = nalgebra::SVector::<f64, D>::from_fn(|a, _| bc.linear_velocity[a]);
            s.angular_velocity = nalgebra::Vector3::from_fn(|a, _| bc.angular_velocity[a]);
            self.world_mut().set_state(handle, &s);
        }
        self.fluid_mut()
            .restore(&c.state)
            .map_err(|e| e.to_string())
    }
}
