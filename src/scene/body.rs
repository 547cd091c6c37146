//! A rigid body of a scene (a `[[body]]` table): shape, pose, kind and prescribed motion,
//! as data; [`crate::build`] inserts it into a rapier world.

use serde::{Deserialize, Serialize};
use sph_coupling::BodyKind;

/// The shape of a body: a parry shape; which keys each needs is listed in `scenes/README.md`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Shape {
    /// A disc (2D) or sphere (3D) of `radius`.
    #[default]
    Ball,
    /// A box of `half_extents`.
    Cuboid,
    /// A capsule along y: `half_height` and `radius`.
    Capsule,
    /// The convex hull of `points`.
    Convex,
    /// 2D: the segment between two `points`.
    Segment,
    /// 2D: the open polyline through `points`.
    Polyline,
    /// 3D: a cylinder along y: `half_height` and `radius`.
    Cylinder,
    /// 3D: a closed triangle mesh of `points` and `triangles`.
    Trimesh,
}

/// One rigid body. Which keys a shape needs is listed in `scenes/README.md`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Body {
    /// Name for reports and errors (default `body N`).
    #[serde(default)]
    pub name: String,
    /// `"dynamic"` (default), `"fixed"` or `"kinematic"`.
    #[serde(default)]
    pub kind: BodyKind,
    /// `"ball"`, `"cuboid"`, `"capsule"`, `"convex"`, `"segment"`, `"polyline"`,
    /// `"cylinder"` (3D) or `"trimesh"` (3D).
    pub shape: Shape,
    /// Radius of a ball, capsule or cylinder (m).
    #[serde(default)]
    pub radius: Option<f64>,
    /// Half extents of a cuboid (m).
    #[serde(default)]
    pub half_extents: Option<Vec<f64>>,
    /// Half length of a capsule's or cylinder's axis (along y) (m).
    #[serde(default)]
    pub half_height: Option<f64>,
    /// Vertices (body frame) of a convex hull, segment (two), polyline or triangle mesh (m).
    #[serde(default)]
    pub points: Option<Vec<Vec<f64>>>,
    /// Triangles of a triangle mesh (vertex indices).
    #[serde(default)]
    pub triangles: Option<Vec<[u32; 3]>>,
    /// Position of the body origin (m).
    pub position: Vec<f64>,
    /// Orientation: an angle (rad) in 2D, a scaled rotation axis `[x, y, z]` (rad) in 3D.
    #[serde(default)]
    pub rotation: Option<Vec<f64>>,
    /// Density (kg/m^D); default: the fluid's rest density.
    #[serde(default)]
    pub density: Option<f64>,
    /// Initial (dynamic) or prescribed (kinematic) linear velocity (m/s).
    #[serde(default)]
    pub linear_velocity: Option<Vec<f64>>,
    /// Initial or prescribed angular velocity (rad/s): one value in 2D, three in 3D.
    #[serde(default)]
    pub angular_velocity: Option<Vec<f64>>,
    /// Kinematic path: rows `[t, x, y(, z)]` of the body origin, increasing in t.
    #[serde(default)]
    pub path: Option<Vec<Vec<f64>>>,
    /// Contact friction coefficient (default 0.5).
    #[serde(default)]
    pub friction: Option<f64>,
    /// Remove fluid inside the body or within the wall rest gap of it (default false:
    /// overlapping fluid is an error).
    #[serde(default)]
    pub carve: bool,
}
