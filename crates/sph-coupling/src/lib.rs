//! # sph-coupling
//!
//! Two-way coupling of [`sph_core`] fluids with rapier rigid bodies (Sections 6-8 of
//! Hrytsyshyn & Trushevskyy 2025): every collider shape of a body is sampled into one
//! surface layer of boundary particles (or the multi-layer variant) at about the fluid
//! spacing, in the body frame; each step the body's pose places them, the fluid's
//! reactions on them (eqs. 19-24) are summed into a force and a torque (eq. 25) and rapier
//! steps the bodies with their contacts.
//!
//! [`d2::World`] wraps rapier2d and [`d3::World`] rapier3d; [`Coupled`] is the loop,
//! generic over the dimension through [`RigidWorld`]. rapier and parry use glam `f32`
//! types; this crate converts at its edge and keeps `f64` body-frame samples.
//!
//! ```
//! use sph_coupling::{d2, BodySpec, Coupled};
//! use sph_coupling::rapier2d::prelude::*;
//! use sph_core::SimulationBuilder;
//!
//! let mut world = d2::World::new();
//! let ball = world.physics.insert_body(RigidBodyBuilder::dynamic().translation(Vector::new(0.2, 0.35)));
//! world.physics.insert_collider(ColliderBuilder::ball(0.05).density(500.0).build(), Some(ball));
//! let fluid = SimulationBuilder::<f64, 2>::new(0.01, 1000.0)
//!     .sound_speed(20.0)
//!     .gravity([0.0, -9.81].into())
//!     .fluid_block([0.0, 0.0].into(), [0.4, 0.2].into())
//!     .container([0.0, 0.0].into(), [0.4, 0.5].into(), false);
//! let spec = BodySpec { handle: ball, name: "ball".into(), carve: false, motion: None };
//! let mut coupled = Coupled::new(fluid, world, vec![spec]).unwrap();
//! coupled.step().unwrap();
//! assert!(coupled.bodies()[0].local_samples.len() > 20);
//! ```

mod coupled;
pub mod d2;
pub mod d3;
pub mod sampling;
pub mod shapes2;
pub mod shapes3;
pub mod world;

pub use coupled::{
    body_contact_skin, BodySpec, Coupled, CoupledBody, CoupledStats, CouplingMode, Motion,
    CONTACT_SKIN, SURFACE_INSET,
};
pub use rapier2d;
pub use rapier3d;
pub use world::{BodyContact, BodyKind, BodyState, RigidWorld};

/// A fluid coupled with rapier2d bodies.
pub type Coupled2<T> = Coupled<T, d2::World, 2>;
/// A fluid coupled with rapier3d bodies.
pub type Coupled3<T> = Coupled<T, d3::World, 3>;

/// An error from setting up or stepping a coupled simulation.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum CouplingError {
    /// A body cannot be coupled as given.
    #[error("body `{body}`: {reason}")]
    Body {
        /// The body's name.
        body: String,
        /// What is wrong.
        reason: String,
    },
    /// The fluid simulation refused the set-up or blew up.
    #[error(transparent)]
    Fluid(#[from] sph_core::SphError),
}
