//! The rapier side of the coupling: one trait over rapier2d and rapier3d worlds, with the
//! glam ↔ nalgebra conversions at this edge (rapier and parry use glam, sph-core nalgebra).

use crate::sampling::Point;
use nalgebra::{SMatrix, Vector3};

/// Pose and velocities of a rigid body, in `f64`, world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyState<const D: usize> {
    /// Position of the body frame's origin.
    pub translation: Point<D>,
    /// Orientation of the body frame.
    pub rotation: SMatrix<f64, D, D>,
    /// Centre of mass `x_cm`.
    pub center_of_mass: Point<D>,
    /// Linear velocity `v` of the centre of mass.
    pub linear_velocity: Point<D>,
    /// Angular velocity `ω` (2D: along z).
    pub angular_velocity: Vector3<f64>,
}

impl<const D: usize> BodyState<D> {
    /// World position of a body-frame point.
    pub fn to_world(&self, local: &Point<D>) -> Point<D> {
        self.rotation * local + self.translation
    }

    /// Rigid velocity at world point `x`: `v + ω × (x − x_cm)`.
    pub fn velocity_at(&self, x: &Point<D>) -> Point<D> {
        let w = self
            .angular_velocity
            .cross(&lift(&(x - self.center_of_mass)));
        self.linear_velocity + Point::<D>::from_fn(|a, _| w[a])
    }
}

/// A point or vector lifted to 3D (z = 0 in 2D), for cross products.
pub fn lift<const D: usize>(v: &Point<D>) -> Vector3<f64> {
    Vector3::from_fn(|a, _| if a < D { v[a] } else { 0.0 })
}

/// A contact point of a body with another collider, as the rigid solver found it in its
/// last step (world frame, `f64`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyContact<const D: usize> {
    /// The contact point on the body.
    pub point: Point<D>,
    /// Unit normal from the other collider into the body.
    pub normal: Point<D>,
    /// The points' distance along the normal minus the two contact skins: what the point
    /// may still close before the rigid solver pushes back (negative inside the skins).
    pub gap: f64,
    /// The other collider's velocity at the point (zero for fixed ones).
    pub obstacle_velocity: Point<D>,
    /// The contact's friction coefficient (the two colliders' materials combined).
    pub friction: f64,
}

/// How a body moves.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "lowercase")
)]
pub enum BodyKind {
    /// Never moves: sampled into a static boundary set.
    Fixed,
    /// Moved by the fluid load, gravity and contacts (the default).
    #[default]
    Dynamic,
    /// Moved along a prescribed velocity; pushes fluid and bodies, is not pushed back.
    Kinematic,
}

impl BodyKind {
    /// The kind as scenes spell it: `"dynamic"`, `"fixed"` or `"kinematic"`.
    pub fn name(self) -> &'static str {
        match self {
            BodyKind::Dynamic => "dynamic",
            BodyKind::Fixed => "fixed",
            BodyKind::Kinematic => "kinematic",
        }
    }
}

/// A rigid-body world the coupling can drive: rapier2d's (`D = 2`) or rapier3d's (`D = 3`).
pub trait RigidWorld<const D: usize> {
    /// Body handle.
    type Body: Copy + std::fmt::Debug + PartialEq + Send + Sync;
    /// Pose and velocities of `body`.
    fn state(&self, body: Self::Body) -> BodyState<D>;
    /// Kind of `body`.
    fn kind(&self, body: Self::Body) -> BodyKind;
    /// True if the body may have moved in the last rigid step (awake and not fixed).
    fn is_moving(&self, body: Self::Body) -> bool;
    /// Mass and angular momentum `I ω` about the centre of mass.
    fn mass_and_spin(&self, body: Self::Body) -> (f64, Vector3<f64>);
    /// Inverse inertia about the centre of mass in the world frame (2D: `zz` only; zero
    /// where an axis has no inertia).
    fn inverse_inertia(&self, body: Self::Body) -> nalgebra::Matrix3<f64>;
    /// Volume (area in 2D) of the body's colliders.
    fn volume(&self, body: Self::Body) -> f64;
    /// Surface measure (perimeter in 2D, area in 3D) bounding the body's colliders' sampled
    /// surface: exact for polylines and triangle meshes, the bounding box's for convex
    /// shapes (at most 1.3x theirs for a ball). Sizes the sampling before it runs.
    fn surface_bound(&self, body: Self::Body) -> f64;
    /// Replaces the external force and torque on `body` (about its centre of mass) with the
    /// fluid load, waking it when the load is non-zero.
    fn set_fluid_load(&mut self, body: Self::Body, force: Point<D>, torque: Vector3<f64>);
    /// Sets the velocities of a kinematic body.
    fn set_velocity(&mut self, body: Self::Body, linear: Point<D>, angular: Vector3<f64>);
    /// Puts `body` at `state`'s pose with its velocities (resuming a run). Contact caches
    /// of the rigid solver are not part of the state and start afresh.
    fn set_state(&mut self, body: Self::Body, state: &BodyState<D>);
    /// Advances the bodies by `dt` under `gravity`, with their contacts.
    fn step(&mut self, dt: f64, gravity: Point<D>);
    /// Samples of the body's colliders in the body frame at spacing about `d`, `inset` below
    /// the surface of solids (see [`crate::sampling::solid_inset`]), with `layers` layers for
    /// solids (multi-layer model).
    fn samples(
        &self,
        body: Self::Body,
        d: f64,
        layers: usize,
        inset: f64,
    ) -> Result<Vec<Point<D>>, String>;
    /// World bounding box of the body's colliders.
    fn aabb(&self, body: Self::Body) -> (Point<D>, Point<D>);
    /// Signed distance from world point `x` to the body's colliders (negative inside).
    fn signed_distance(&self, body: Self::Body, x: &Point<D>) -> f64;
    /// The contact points of `body`'s colliders with other colliders found by the last
    /// rigid step (within the contact skins and rapier's prediction distance).
    fn contacts(&self, body: Self::Body) -> Vec<BodyContact<D>>;
    /// Adds a fixed box collider spanning `[lo, hi]` (container walls for body contacts)
    /// with contact skin `skin`.
    fn add_fixed_box(&mut self, lo: Point<D>, hi: Point<D>, skin: f64);
    /// Sets the contact skin of every collider of `body`: rapier keeps colliders the sum
    /// of their skins apart.
    fn set_contact_skin(&mut self, body: Self::Body, skin: f64);
}

/// Implements [`RigidWorld`] for one rapier crate; the per-dimension glue (angular
/// quantities, inertia) comes from the invoking module.
macro_rules! rapier_world {
    ($rapier:ident, $D:literal, $shapes:ident) => {
        use crate::sampling::Point;
        use crate::world::{BodyContact, BodyKind, BodyState, RigidWorld};
        use nalgebra::Vector3;
        use $rapier::prelude::*;

        fn glam(v: &Point<$D>) -> Vector {
            Vector::from_array(std::array::from_fn(|a| v[a] as f32))
        }

        fn na(v: Vector) -> Point<$D> {
            Point::<$D>::from(v.to_array().map(f64::from))
        }

        /// A rapier world with the state the coupling needs.
        pub struct World {
            /// The rapier world: bodies, colliders, joints and pipeline. Insert bodies here.
            pub physics: PhysicsWorld,
        }

        impl Default for World {
            fn default() -> Self {
                World::new()
            }
        }

        impl World {
            /// An empty world. Gravity is set from the fluid scene at each step.
            pub fn new() -> Self {
                let mut physics = PhysicsWorld::default();
                physics.gravity = Vector::ZERO;
                World { physics }
            }
        }

        /// A copy of the world's state: bodies, colliders, joints, islands, the broad and
        /// narrow phases (so the contacts and their warm-start impulses carry over) and the
        /// CCD solver; the pipelines are workspaces and start empty.
        impl Clone for World {
            fn clone(&self) -> Self {
                let w = &self.physics;
                World {
                    physics: PhysicsWorld {
                        gravity: w.gravity,
                        integration_parameters: w.integration_parameters,
                        physics_pipeline: PhysicsPipeline::new(),
                        collision_pipeline: CollisionPipeline::new(),
                        islands: w.islands.clone(),
                        broad_phase: w.broad_phase.clone(),
                        narrow_phase: w.narrow_phase.clone(),
                        bodies: w.bodies.clone(),
                        colliders: w.colliders.clone(),
                        impulse_joints: w.impulse_joints.clone(),
                        multibody_joints: w.multibody_joints.clone(),
                        soft_bodies: w.soft_bodies.clone(),
                        ccd_solver: w.ccd_solver.clone(),
                    },
                }
            }
        }

        impl std::fmt::Debug for World {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                write!(
                    f,
                    "World {{ bodies: {}, colliders: {} }}",
                    self.physics.bodies.len(),
                    self.physics.colliders.len()
                )
            }
        }

        impl RigidWorld<$D> for World {
            type Body = RigidBodyHandle;

            fn state(&self, body: RigidBodyHandle) -> BodyState<$D> {
                let rb = &self.physics.bodies[body];
                let pose = rb.position();
                let rotation = nalgebra::SMatrix::<f64, $D, $D>::from_fn(|r, c| {
                    let mut e = Point::<$D>::zeros();
                    e[c] = 1.0;
                    na(pose.transform_vector(glam(&e)))[r]
                });
                BodyState {
                    translation: na(pose.translation),
                    rotation,
                    center_of_mass: na(rb.center_of_mass()),
                    linear_velocity: na(rb.linvel()),
                    angular_velocity: angular_to_3(rb.angvel()),
                }
            }

            fn kind(&self, body: RigidBodyHandle) -> BodyKind {
                let rb = &self.physics.bodies[body];
                if rb.is_dynamic() {
                    BodyKind::Dynamic
                } else if rb.is_kinematic() {
                    BodyKind::Kinematic
                } else {
                    BodyKind::Fixed
                }
            }

            fn is_moving(&self, body: RigidBodyHandle) -> bool {
                let rb = &self.physics.bodies[body];
                !rb.is_fixed() && !rb.is_sleeping()
            }

            fn mass_and_spin(&self, body: RigidBodyHandle) -> (f64, Vector3<f64>) {
                let rb = &self.physics.bodies[body];
                (rb.mass() as f64, spin(rb))
            }

            fn inverse_inertia(&self, body: RigidBodyHandle) -> nalgebra::Matrix3<f64> {
                inverse_inertia(&self.physics.bodies[body])
            }

            fn surface_bound(&self, body: RigidBodyHandle) -> f64 {
                let rb = &self.physics.bodies[body];
                rb.colliders()
                    .iter()
                    .map(|&c| surface_bound(self.physics.colliders[c].shape()))
                    .sum()
            }

            fn volume(&self, body: RigidBodyHandle) -> f64 {
                let rb = &self.physics.bodies[body];
                rb.colliders()
                    .iter()
                    .map(|&c| {
                        self.physics.colliders[c]
                            .shape()
                            .mass_properties(1.0)
                            .mass() as f64
                    })
                    .sum()
            }

            fn set_fluid_load(
                &mut self,
                body: RigidBodyHandle,
                force: Point<$D>,
                torque: Vector3<f64>,
            ) {
                let rb = &mut self.physics.bodies[body];
                let load = force.norm() > 0.0 || torque.norm() > 0.0;
                rb.reset_forces(false);
                rb.reset_torques(false);
                rb.add_force(glam(&force), load);
                rb.add_torque(angular_from_3(&torque), load);
            }

            fn set_velocity(
                &mut self,
                body: RigidBodyHandle,
                linear: Point<$D>,
                angular: Vector3<f64>,
            ) {
                let rb = &mut self.physics.bodies[body];
                rb.set_linvel(glam(&linear), true);
                rb.set_angvel(angular_from_3(&angular), true);
            }

            fn set_state(&mut self, body: RigidBodyHandle, state: &BodyState<$D>) {
                let rb = &mut self.physics.bodies[body];
                rb.set_position(
                    Pose::from_parts(glam(&state.translation), rotation_from(&state.rotation)),
                    true,
                );
                rb.set_linvel(glam(&state.linear_velocity), true);
                rb.set_angvel(angular_from_3(&state.angular_velocity), true);
            }

            fn step(&mut self, dt: f64, gravity: Point<$D>) {
                self.physics.gravity = glam(&gravity);
                self.physics.integration_parameters.dt = dt as f32;
                self.physics.step();
            }

            fn samples(
                &self,
                body: RigidBodyHandle,
                d: f64,
                layers: usize,
                inset: f64,
            ) -> Result<Vec<Point<$D>>, String> {
                let rb = &self.physics.bodies[body];
                let mut out = Vec::new();
                for &c in rb.colliders() {
                    let col = &self.physics.colliders[c];
                    let local = col.position_wrt_parent().copied().unwrap_or_default();
                    for q in $shapes::sample(col.shape(), d, layers, inset)? {
                        out.push(na(local.transform_point(glam(&q))));
                    }
                }
                if out.is_empty() {
                    return Err("the body has no collider to sample".into());
                }
                Ok(out)
            }

            fn aabb(&self, body: RigidBodyHandle) -> (Point<$D>, Point<$D>) {
                let rb = &self.physics.bodies[body];
                let mut b = (
                    Point::<$D>::repeat(f64::INFINITY),
                    Point::<$D>::repeat(f64::NEG_INFINITY),
                );
                for &c in rb.colliders() {
                    let aabb = self.physics.colliders[c].compute_aabb();
                    b = (b.0.inf(&na(aabb.mins)), b.1.sup(&na(aabb.maxs)));
                }
                b
            }

            fn signed_distance(&self, body: RigidBodyHandle, x: &Point<$D>) -> f64 {
                let rb = &self.physics.bodies[body];
                let p = glam(x);
                rb.colliders()
                    .iter()
                    .map(|&c| {
                        let col = &self.physics.colliders[c];
                        let proj = col.shape().project_point(col.position(), p, false);
                        let dist = (proj.point - p).length() as f64;
                        if proj.is_inside {
                            -dist
                        } else {
                            dist
                        }
                    })
                    .fold(f64::INFINITY, f64::min)
            }

            fn set_contact_skin(&mut self, body: RigidBodyHandle, skin: f64) {
                let colliders: Vec<ColliderHandle> = self.physics.bodies[body].colliders().to_vec();
                for c in colliders {
                    self.physics.colliders[c].set_contact_skin(skin as f32);
                }
            }

            fn contacts(&self, body: RigidBodyHandle) -> Vec<BodyContact<$D>> {
                let w = &self.physics;
                let mut out = Vec::new();
                // A manifold's points and normal are in its shapes' frames: the collider's,
                // or a composite collider's subshape's.
                let frame = |co: &Collider, sub: Option<&Pose>| {
                    sub.map_or(*co.position(), |s| *co.position() * *s)
                };
                for &c in w.bodies[body].colliders() {
                    for pair in w.contact_pairs_with(c) {
                        let first = pair.collider1 == c;
                        let (Some(co1), Some(co2)) = (
                            w.colliders.get(pair.collider1),
                            w.colliders.get(pair.collider2),
                        ) else {
                            continue;
                        };
                        let skins = f64::from(co1.contact_skin() + co2.contact_skin());
                        let other = if first { co2 } else { co1 };
                        let other_body = other.parent().and_then(|h| w.bodies.get(h));
                        for m in pair.manifolds() {
                            let (f1, f2) =
                                (frame(co1, m.subshape_pos1()), frame(co2, m.subshape_pos2()));
                            // `local_n1` points out of the first collider.
                            let n12 = f1.transform_vector(m.local_n1).normalize_or_zero();
                            if n12 == Vector::ZERO {
                                continue;
                            }
                            let normal = if first { -n12 } else { n12 };
                            for p in &m.points {
                                let x = if first {
                                    f1.transform_point(p.local_p1)
                                } else {
                                    f2.transform_point(p.local_p2)
                                };
                                let u = other_body
                                    .filter(|rb| !rb.is_fixed())
                                    .map_or(Vector::ZERO, |rb| rb.velocity_at_point(x));
                                out.push(BodyContact {
                                    point: na(x),
                                    normal: na(normal),
                                    gap: f64::from(p.dist) - skins,
                                    obstacle_velocity: na(u),
                                    friction: f64::from(m.data.friction),
                                });
                            }
                        }
                    }
                }
                out
            }

            fn add_fixed_box(&mut self, lo: Point<$D>, hi: Point<$D>, skin: f64) {
                let centre = (lo + hi) * 0.5;
                let half = (hi - lo) * 0.5;
                let shape = SharedShape::new(Cuboid::new(glam(&half)));
                let body = self
                    .physics
                    .insert_body(RigidBodyBuilder::fixed().translation(glam(&centre)));
                self.physics.insert_collider(
                    ColliderBuilder::new(shape)
                        .contact_skin(skin as f32)
                        .build(),
                    Some(body),
                );
            }
        }
    };
}
pub(crate) use rapier_world;
