//! Inserting a scene's rigid bodies into a rapier world: every number checked (in the
//! rigid solver's single precision), every error naming its `body[k].key`.

use crate::scene::{name_of, Body, Scene, SceneError, Shape as ShapeKind};
use sph_coupling::BodyKind;

/// Checked numbers of one body, shared by the 2D and 3D builders.
pub(crate) struct BodyCheck<'a> {
    scene: &'a Scene,
    k: usize,
    body: &'a Body,
}

impl<'a> BodyCheck<'a> {
    pub(crate) fn new(scene: &'a Scene, k: usize) -> Self {
        BodyCheck {
            scene,
            k,
            body: &scene.body[k],
        }
    }

    pub(crate) fn name(&self) -> String {
        if self.body.name.is_empty() {
            format!("body {}", self.k)
        } else {
            self.body.name.clone()
        }
    }

    pub(crate) fn err(&self, key: &str, message: impl Into<String>) -> SceneError {
        self.scene
            .invalid(format!("body[{}].{key}", self.k), message)
    }

    /// A required positive length.
    pub(crate) fn length(&self, key: &str, v: Option<f64>) -> Result<f32, SceneError> {
        match v {
            Some(x) if (x as f32).is_finite() && x as f32 > 0.0 => Ok(x as f32),
            Some(x) => Err(self.err(
                key,
                format!("{x} must be finite and > 0 in single precision (the rigid solver's)"),
            )),
            None => Err(self.err(
                key,
                format!("missing: a {} needs it", name_of(&self.body.shape)),
            )),
        }
    }

    /// A vector of `n` finite components.
    pub(crate) fn vector(&self, key: &str, v: &[f64], n: usize) -> Result<Vec<f32>, SceneError> {
        if v.len() != n {
            return Err(self.err(key, format!("expected {n} components, got {}", v.len())));
        }
        if v.iter().any(|&x| !(x as f32).is_finite()) {
            return Err(self.err(
                key,
                format!("{v:?} is not finite in single precision (the rigid solver's)"),
            ));
        }
        Ok(v.iter().map(|&x| x as f32).collect())
    }

    /// An optional vector, zero when absent.
    pub(crate) fn vector_or_zero(
        &self,
        key: &str,
        v: &Option<Vec<f64>>,
        n: usize,
    ) -> Result<Vec<f32>, SceneError> {
        v.as_deref()
            .map(|v| self.vector(key, v, n))
            .unwrap_or_else(|| Ok(vec![0.0; n]))
    }

    /// Vertices with `n` components each, at least `min` of them.
    pub(crate) fn points(&self, n: usize, min: usize) -> Result<Vec<Vec<f32>>, SceneError> {
        let pts = self.body.points.as_ref().ok_or_else(|| {
            self.err(
                "points",
                format!("missing: a {} needs vertices", name_of(&self.body.shape)),
            )
        })?;
        if pts.len() < min {
            return Err(self.err(
                "points",
                format!(
                    "a {} needs at least {min} vertices, got {}",
                    name_of(&self.body.shape),
                    pts.len()
                ),
            ));
        }
        pts.iter()
            .enumerate()
            .map(|(i, p)| self.vector(&format!("points[{i}]"), p, n))
            .collect()
    }

    pub(crate) fn density(&self) -> Result<f32, SceneError> {
        let rho = self.body.density.unwrap_or(self.scene.rest_density);
        if !((rho as f32).is_finite() && rho as f32 > 0.0) {
            return Err(self.err("density", format!("{rho} must be finite and > 0")));
        }
        Ok(rho as f32)
    }

    pub(crate) fn friction(&self) -> Result<f32, SceneError> {
        let f = self.body.friction.unwrap_or(0.5);
        if !((f as f32).is_finite() && f >= 0.0) {
            return Err(self.err("friction", format!("{f} must be finite and >= 0")));
        }
        Ok(f as f32)
    }

    /// The prescribed motion of a kinematic body (velocities, or a path).
    pub(crate) fn motion<const D: usize>(
        &self,
        ang: usize,
    ) -> Result<Option<sph_coupling::Motion<D>>, SceneError> {
        if self.body.kind != BodyKind::Kinematic {
            if self.body.path.is_some() {
                return Err(self.err("path", "only kinematic bodies follow a path"));
            }
            return Ok(None);
        }
        let lin = self.vector_or_zero("linear_velocity", &self.body.linear_velocity, D)?;
        let w = self.vector_or_zero("angular_velocity", &self.body.angular_velocity, ang)?;
        let mut motion = sph_coupling::Motion::<D> {
            linear_velocity: nalgebra::SVector::<f64, D>::from_fn(|a, _| lin[a] as f64),
            angular_velocity: nalgebra::Vector3::from_fn(|a, _| {
                if ang == 1 {
                    if a == 2 {
                        w[0] as f64
                    } else {
                        0.0
                    }
                } else {
                    w[a] as f64
                }
            }),
            path: Vec::new(),
        };
        if let Some(path) = &self.body.path {
            let mut last = f64::NEG_INFINITY;
            for (i, row) in path.iter().enumerate() {
                let v = self.vector(&format!("path[{i}]"), row, D + 1)?;
                let t = row[0];
                if t <= last {
                    return Err(
                        self.err(&format!("path[{i}]"), format!("time {t} does not increase"))
                    );
                }
                last = t;
                motion.path.push((
                    t,
                    nalgebra::SVector::<f64, D>::from_fn(|a, _| v[a + 1] as f64),
                ));
            }
        }
        Ok(Some(motion))
    }

    pub(crate) fn body(&self) -> &Body {
        self.body
    }
}

/// Inserts a scene's bodies into a rapier world of one dimension; the shape constructors
/// and rotation types are the dimension's own.
macro_rules! insert_bodies {
    ($fn_name:ident, $world:ty, $D:literal, $ang:literal) => {
        /// Inserts the scene's bodies into a new world; returns it with their specs.
        pub(crate) fn $fn_name(
            scene: &Scene,
        ) -> Result<($world, Vec<sph_coupling::BodySpec<RigidBodyHandle, $D>>), SceneError> {
            let mut world = <$world>::new();
            let mut specs = Vec::new();
            for k in 0..scene.body.len() {
                let c = BodyCheck::new(scene, k);
                let b = c.body();
                let vec = |v: Vec<f32>| Vector::from_array(std::array::from_fn(|a| v[a]));
                let shape = shape(&c)?;
                let kind = b.kind;
                let mut rb = match kind {
                    BodyKind::Dynamic => RigidBodyBuilder::dynamic(),
                    BodyKind::Fixed => RigidBodyBuilder::fixed(),
                    BodyKind::Kinematic => RigidBodyBuilder::kinematic_velocity_based(),
                };
                rb = rb.translation(vec(c.vector("position", &b.position, $D)?));
                let rot = c.vector_or_zero("rotation", &b.rotation, $ang)?;
                rb = rb.rotation(angular(&rot));
                if kind == BodyKind::Dynamic {
                    rb = rb
                        .linvel(vec(c.vector_or_zero(
                            "linear_velocity",
                            &b.linear_velocity,
                            $D,
                        )?))
                        .angvel(angular(&c.vector_or_zero(
                            "angular_velocity",
                            &b.angular_velocity,
                            $ang,
                        )?));
                }
                let motion = c.motion::<$D>($ang)?;
                let handle = world.physics.insert_body(rb);
                let collider = ColliderBuilder::new(shape)
                    .density(c.density()?)
                    .friction(c.friction()?)
                    .build();
                world.physics.insert_collider(collider, Some(handle));
                specs.push(sph_coupling::BodySpec {
                    handle,
                    name: c.name(),
                    carve: b.carve,
                    motion,
                });
            }
            Ok((world, specs))
        }
    };
}

pub(crate) mod dim2 {
    use super::*;
    use sph_coupling::rapier2d::prelude::*;

    fn angular(v: &[f32]) -> f32 {
        v[0]
    }

    pub(crate) fn shape(c: &BodyCheck<'_>) -> Result<SharedShape, SceneError> {
        let b = c.body();
        let v = |p: &Vec<f32>| Vector::new(p[0], p[1]);
        Ok(match b.shape {
            ShapeKind::Ball => SharedShape::ball(c.length("radius", b.radius)?),
            ShapeKind::Cuboid => {
                let h = c.vector("half_extents", b.half_extents.as_deref().unwrap_or(&[]), 2)?;
                if h.iter().any(|&x| x <= 0.0) {
                    return Err(c.err("half_extents", format!("{h:?} must be > 0")));
                }
                SharedShape::cuboid(h[0], h[1])
            }
            ShapeKind::Capsule => SharedShape::capsule_y(
                c.length("half_height", b.half_height)?,
                c.length("radius", b.radius)?,
            ),
            ShapeKind::Convex => {
                SharedShape::convex_hull(&c.points(2, 3)?.iter().map(v).collect::<Vec<_>>())
                    .ok_or_else(|| {
                        c.err("points", "the convex hull is degenerate (collinear points)")
                    })?
            }
            ShapeKind::Segment => {
                let p = c.points(2, 2)?;
                if p.len() != 2 || (v(&p[0]) - v(&p[1])).length() == 0.0 {
                    return Err(c.err("points", "a segment needs two distinct points"));
                }
                SharedShape::segment(v(&p[0]), v(&p[1]))
            }
            ShapeKind::Polyline => {
                SharedShape::polyline(c.points(2, 2)?.iter().map(v).collect(), None)
            }
            s @ (ShapeKind::Cylinder | ShapeKind::Trimesh) => {
                return Err(c.err(
                    "shape",
                    format!(
                        "`{}` is not a 2D shape (ball, cuboid, capsule, convex, segment, polyline)",
                        name_of(&s)
                    ),
                ))
            }
        })
    }

    insert_bodies!(insert, sph_coupling::d2::World, 2, 1);
}

pub(crate) mod dim3 {
    use super::*;
    use sph_coupling::rapier3d::prelude::*;

    fn angular(v: &[f32]) -> Vector {
        Vector::new(v[0], v[1], v[2])
    }

    pub(crate) fn shape(c: &BodyCheck<'_>) -> Result<SharedShape, SceneError> {
        let b = c.body();
        let v = |p: &Vec<f32>| Vector::new(p[0], p[1], p[2]);
        Ok(match b.shape {
            ShapeKind::Ball => SharedShape::ball(c.length("radius", b.radius)?),
            ShapeKind::Cuboid => {
                let h = c.vector("half_extents", b.half_extents.as_deref().unwrap_or(&[]), 3)?;
                if h.iter().any(|&x| x <= 0.0) {
                    return Err(c.err("half_extents", format!("{h:?} must be > 0")));
                }
                SharedShape::cuboid(h[0], h[1], h[2])
            }
            ShapeKind::Capsule => SharedShape::capsule_y(
                c.length("half_height", b.half_height)?,
                c.length("radius", b.radius)?,
            ),
            ShapeKind::Cylinder => SharedShape::cylinder(
                c.length("half_height", b.half_height)?,
                c.length("radius", b.radius)?,
            ),
            ShapeKind::Convex => {
                SharedShape::convex_hull(&c.points(3, 4)?.iter().map(v).collect::<Vec<_>>())
                    .ok_or_else(|| {
                        c.err("points", "the convex hull is degenerate (coplanar points)")
                    })?
            }
            ShapeKind::Trimesh => {
                let pts: Vec<Vector> = c.points(3, 3)?.iter().map(v).collect();
                let tris = b
                    .triangles
                    .clone()
                    .ok_or_else(|| c.err("triangles", "missing: a trimesh needs triangles"))?;
                if let Some(t) = tris
                    .iter()
                    .find(|t| t.iter().any(|&i| i as usize >= pts.len()))
                {
                    return Err(c.err(
                        "triangles",
                        format!("{t:?} refers to a vertex beyond the {} given", pts.len()),
                    ));
                }
                SharedShape::trimesh_with_flags(
                    pts,
                    tris,
                    TriMeshFlags::ORIENTED | TriMeshFlags::MERGE_DUPLICATE_VERTICES,
                )
                .map_err(|e| c.err("triangles", e.to_string()))?
            }
            s @ (ShapeKind::Segment | ShapeKind::Polyline) => {
                return Err(c.err(
                    "shape",
                    format!(
                        "`{}` is not a 3D shape (ball, cuboid, capsule, cylinder, convex, trimesh)",
                        name_of(&s)
                    ),
                ))
            }
        })
    }

    insert_bodies!(insert, sph_coupling::d3::World, 3, 3);
}
