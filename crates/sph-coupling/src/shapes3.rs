//! Sampling of 3D parry shapes into boundary particles (body frame).

use crate::sampling::{interior_layers, sample_mesh, solid_inset, Point};
use rapier3d::parry::shape::{Shape, TriMesh, TriMeshFlags, TypedShape};
use rapier3d::prelude::Vector;
use std::f64::consts::{PI, TAU};

fn p(v: Vector) -> Point<3> {
    Point::<3>::new(v.x as f64, v.y as f64, v.z as f64)
}

fn v(q: &Point<3>) -> Vector {
    Vector::new(q.x as f32, q.y as f32, q.z as f32)
}

/// Two unit vectors completing `u` to an orthonormal frame.
fn frame(u: Point<3>) -> (Point<3>, Point<3>) {
    let helper = if u.x.abs() < 0.9 {
        Point::<3>::x()
    } else {
        Point::<3>::y()
    };
    let e1 = u.cross(&helper).normalize();
    (e1, u.cross(&e1))
}

/// A ring of radius `rho` around `centre` in the plane spanned by `e1`, `e2`, at spacing
/// about `d` (a single point when the ring is smaller than `d/2π`).
fn ring(
    out: &mut Vec<Point<3>>,
    centre: Point<3>,
    rho: f64,
    (e1, e2): (Point<3>, Point<3>),
    d: f64,
) {
    let n = (TAU * rho / d).round() as usize;
    if n <= 1 {
        out.push(centre);
        return;
    }
    out.extend(
        (0..n)
            .map(|k| k as f64 * TAU / n as f64)
            .map(|t| centre + (e1 * t.cos() + e2 * t.sin()) * rho),
    );
}

/// Latitude rings of a sphere of radius `r` around `centre` (pole along `u`) at polar
/// angles `θ_k = πk/m`, `m = round(πr/d)`, for `θ_k` in `range` (in units of π).
fn sphere_rings(
    out: &mut Vec<Point<3>>,
    centre: Point<3>,
    r: f64,
    u: Point<3>,
    d: f64,
    keep: impl Fn(usize, usize) -> bool,
) {
    let m = ((PI * r / d).round() as usize).max(1);
    let f = frame(u);
    for k in (0..=m).filter(|&k| keep(k, m)) {
        let t = PI * k as f64 / m as f64;
        ring(out, centre + u * (r * t.cos()), r * t.sin(), f, d);
    }
}

/// Signed distance to the surface of `shape`, negative inside.
fn signed_distance(shape: &dyn Shape, q: &Point<3>) -> f64 {
    let proj = shape.project_local_point(v(q), false);
    let dist = (p(proj.point) - q).norm();
    if proj.is_inside {
        -dist
    } else {
        dist
    }
}

/// Moves the surface samples `points` of a meshed solid onto the level set `−inset` of its
/// signed distance (its surface eroded by `inset`), `inset` limited by [`solid_inset`] with
/// the depth of the shape's local origin as its inner radius. Each sample takes Newton steps
/// `q ← q − n (s(q) + inset)` along the distance's gradient `n` (central differences
/// 0.01 d wide): one step on a face; a sample within `inset` of an edge or vertex takes a
/// second, which moves it off the neighbouring face too, as erosion does. Returns the inset
/// used.
fn inset_along_normals(shape: &dyn Shape, points: &mut [Point<3>], inset: f64, d: f64) -> f64 {
    let inset = solid_inset(
        inset,
        (-signed_distance(shape, &Point::<3>::zeros())).max(0.0),
    );
    if inset <= 0.0 {
        return 0.0;
    }
    let eps = 0.01 * d;
    for q in points.iter_mut() {
        for _ in 0..8 {
            let miss = signed_distance(shape, q) + inset;
            if miss.abs() < 1e-4 * d {
                break;
            }
            let grad = Point::<3>::from_fn(|a, _| {
                let e = Point::<3>::from_fn(|b, _| if a == b { eps } else { 0.0 });
                signed_distance(shape, &(*q + e)) - signed_distance(shape, &(*q - e))
            });
            if grad.norm() == 0.0 {
                break;
            }
            *q -= grad.normalize() * miss;
        }
    }
    inset
}

/// Samples the surface of `shape` moved `inset` inwards (see
/// [`crate::sampling::solid_inset`]) at spacing about `d` and, with `layers > 1`, adds
/// interior lattice layers below it (the multi-layer model). Triangle meshes are surfaces: a
/// closed, oriented mesh is a solid, an open one stays one layer on its surface (a shell).
pub fn sample(
    shape: &dyn Shape,
    d: f64,
    layers: usize,
    inset: f64,
) -> Result<Vec<Point<3>>, String> {
    let mut out = Vec::new();
    let mut solid = true;
    let mut inset = inset;
    match shape.as_typed_shape() {
        TypedShape::Ball(b) => {
            inset = solid_inset(inset, b.radius as f64);
            sphere_rings(&mut out, Point::<3>::zeros(), b.radius as f64 - inset, Point::<3>::z(), d, |_, _| true)
        }
        TypedShape::Cuboid(c) => {
            inset = solid_inset(inset, p(c.half_extents).min());
            let h = p(c.half_extents).add_scalar(-inset);
            let n: [usize; 3] = std::array::from_fn(|a| ((2.0 * h[a] / d).round() as usize).max(1));
            // The lattice points on the faces, in the order of a full sweep (inner rows
            // visit only their two end points): the work is the surface's, not the volume's.
            for i in 0..=n[0] {
                for j in 0..=n[1] {
                    let rim = i == 0 || i == n[0] || j == 0 || j == n[1];
                    let step = if rim { 1 } else { n[2] };
                    for k in (0..=n[2]).step_by(step) {
                        let idx = [i, j, k];
                        out.push(Point::<3>::from_fn(|a, _| -h[a] + 2.0 * h[a] * idx[a] as f64 / n[a] as f64));
                    }
                }
            }
        }
        TypedShape::Capsule(c) => {
            inset = solid_inset(inset, c.radius as f64);
            let (a, b, r) = (p(c.segment.a), p(c.segment.b), c.radius as f64 - inset);
            let len = (b - a).norm();
            let u = if len > 0.0 { (b - a) / len } else { Point::<3>::z() };
            let f = frame(u);
            let steps = ((len / d).round() as usize).max(1);
            for k in 0..=steps {
                ring(&mut out, a + (b - a) * (k as f64 / steps as f64), r, f, d);
            }
            // Hemispheres without their equators (the cylinder's end rings).
            sphere_rings(&mut out, b, r, u, d, |k, m| 2 * k < m);
            sphere_rings(&mut out, a, r, -u, d, |k, m| 2 * k < m);
        }
        TypedShape::Cylinder(c) => {
            inset = solid_inset(inset, (c.half_height as f64).min(c.radius as f64));
            let (hh, r) = (c.half_height as f64 - inset, c.radius as f64 - inset);
            let u = Point::<3>::y();
            let f = frame(u);
            let steps = ((2.0 * hh / d).round() as usize).max(1);
            for k in 0..=steps {
                ring(&mut out, u * (-hh + 2.0 * hh * k as f64 / steps as f64), r, f, d);
            }
            let m = (r / d).round() as usize;
            for end in [-hh, hh] {
                for k in 0..m {
                    ring(&mut out, u * end, r * k as f64 / m as f64, f, d);
                }
            }
        }
        TypedShape::ConvexPolyhedron(poly) => {
            let (vertices, triangles) = poly.to_trimesh();
            out = sample_mesh(&vertices.iter().map(|&q| p(q)).collect::<Vec<_>>(), &triangles, d);
            // Distances from the polyhedron's triangles: parry projects points near a convex
            // polyhedron's surface through GJK/EPA, too coarse for the normals below.
            let mesh = TriMesh::with_flags(vertices, triangles, TriMeshFlags::ORIENTED).map_err(|e| format!("convex polyhedron: {e:?}"))?;
            inset = inset_along_normals(&mesh, &mut out, inset, d);
        }
        TypedShape::TriMesh(mesh) => {
            out = sample_mesh(&mesh.vertices().iter().map(|&q| p(q)).collect::<Vec<_>>(), mesh.indices(), d);
            solid = mesh.pseudo_normals_if_oriented().is_some();
            inset = if solid { inset_along_normals(shape, &mut out, inset, d) } else { 0.0 };
        }
        TypedShape::Compound(c) => {
            for (pose, part) in c.shapes() {
                out.extend(sample(part.as_ref(), d, layers, inset)?.iter().map(|q| p(pose.transform_point(v(q)))));
            }
            return Ok(out);
        }
        _ => {
            return Err(format!(
                "cannot sample a {:?} in 3D (use ball, cuboid, capsule, cylinder, convex polyhedron, triangle mesh or compound)",
                shape.shape_type()
            ))
        }
    }
    if solid && layers > 1 {
        let aabb = shape.compute_local_aabb();
        let depth = |q: &Point<3>| {
            let proj = shape.project_local_point(v(q), false);
            proj.is_inside.then(|| (p(proj.point) - q).norm() - inset)
        };
        out.extend(interior_layers(
            (p(aabb.mins), p(aabb.maxs)),
            Point::<3>::zeros(),
            d,
            layers,
            depth,
        ));
    }
    Ok(out)
}
