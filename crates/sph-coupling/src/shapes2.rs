//! Sampling of 2D parry shapes into boundary particles (body frame).

use crate::sampling::{interior_layers, resample_chain, solid_inset, Point};
use rapier2d::parry::shape::{Shape, TypedShape};
use rapier2d::prelude::Vector;

fn p(v: Vector) -> Point<2> {
    Point::<2>::new(v.x as f64, v.y as f64)
}

/// Arc subdivisions per half turn for curved outlines before resampling (turning of
/// 2.8° per piece: far below the 30° corner threshold, and chords within 0.01% of arcs).
const ARC_PIECES: usize = 64;

/// Samples `shape` at spacing about `d` on its outline moved `inset` inwards (see
/// [`crate::sampling::solid_inset`]) and, for solids with `layers > 1`, adds interior
/// lattice layers below it (the multi-layer model). Segments and polylines are thin
/// plates: they have no interior, are sampled on their line and stay one layer under every
/// model.
pub fn sample(
    shape: &dyn Shape,
    d: f64,
    layers: usize,
    inset: f64,
) -> Result<Vec<Point<2>>, String> {
    let (chains, solid): (Vec<(Vec<Point<2>>, bool)>, bool) = match shape.as_typed_shape() {
        TypedShape::Ball(b) => {
            let r = b.radius as f64;
            let inset = solid_inset(inset, r);
            let r = r - inset;
            let n = ((std::f64::consts::TAU * r / d).round() as usize).max(3);
            let ring = (0..n).map(|k| k as f64 * std::f64::consts::TAU / n as f64).map(|t| Point::<2>::new(r * t.cos(), r * t.sin()));
            return with_interior(shape, ring.collect(), d, layers, inset);
        }
        TypedShape::Cuboid(c) => {
            let h = p(c.half_extents);
            (vec![(vec![Point::<2>::new(-h.x, -h.y), Point::<2>::new(h.x, -h.y), h, Point::<2>::new(-h.x, h.y)], true)], true)
        }
        TypedShape::Capsule(c) => {
            let (a, b, r) = (p(c.segment.a), p(c.segment.b), c.radius as f64);
            let axis = b - a;
            let u = if axis.norm() > 0.0 { axis.normalize() } else { Point::<2>::new(1.0, 0.0) };
            let base = u.y.atan2(u.x);
            let mut chain = Vec::new();
            // Half circle around b (from −normal to +normal), then around a.
            for (centre, start) in [(b, base - std::f64::consts::FRAC_PI_2), (a, base + std::f64::consts::FRAC_PI_2)] {
                for k in 0..=ARC_PIECES {
                    let t = start + std::f64::consts::PI * k as f64 / ARC_PIECES as f64;
                    chain.push(centre + Point::<2>::new(t.cos(), t.sin()) * r);
                }
            }
            (vec![(chain, true)], true)
        }
        TypedShape::ConvexPolygon(poly) => (vec![(poly.points().iter().map(|&v| p(v)).collect(), true)], true),
        TypedShape::Segment(s) => (vec![(vec![p(s.a), p(s.b)], false)], false),
        TypedShape::Polyline(line) => (chains_of(line.vertices(), line.indices()), false),
        TypedShape::Compound(c) => {
            let mut out = Vec::new();
            for (pose, part) in c.shapes() {
                for q in sample(part.as_ref(), d, layers, inset)? {
                    out.push(p(pose.transform_point(Vector::new(q.x as f32, q.y as f32))));
                }
            }
            return Ok(out);
        }
        _ => return Err(format!("cannot sample a {:?} in 2D (use ball, cuboid, capsule, convex polygon, segment, polyline or compound)", shape.shape_type())),
    };
    // Solids: each closed outline is moved inwards by the inset, limited by its inradius.
    let inset = if solid {
        chains
            .iter()
            .map(|(c, _)| solid_inset(inset, inradius(c)))
            .fold(inset, f64::min)
    } else {
        0.0
    };
    let mut surface = Vec::new();
    for (chain, closed) in &chains {
        let chain = if solid {
            offset_inwards(chain, inset)
        } else {
            chain.clone()
        };
        surface.extend(resample_chain(&chain, *closed, d));
    }
    dedup_close(&mut surface, 1e-9 * d.max(1e-300));
    if let Some(c) = shape.as_capsule() {
        // Samples taken on chords of the arcs go back onto the (inset) circle.
        let (a, b, r) = (p(c.segment.a), p(c.segment.b), c.radius as f64 - inset);
        for q in surface.iter_mut() {
            let t = ((*q - a).dot(&(b - a)) / (b - a).norm_squared().max(1e-300)).clamp(0.0, 1.0);
            let axis = a + (b - a) * t;
            *q = axis + (*q - axis).normalize() * r;
        }
    }
    if solid {
        with_interior(shape, surface, d, layers, inset)
    } else {
        Ok(surface)
    }
}

/// Adds the interior layers of a solid shape to its surface samples (taken `inset` below
/// its surface): lattice points from `d/2` below the surface layer.
fn with_interior(
    shape: &dyn Shape,
    mut surface: Vec<Point<2>>,
    d: f64,
    layers: usize,
    inset: f64,
) -> Result<Vec<Point<2>>, String> {
    let aabb = shape.compute_local_aabb();
    let depth = |q: &Point<2>| {
        let v = Vector::new(q.x as f32, q.y as f32);
        let proj = shape.project_local_point(v, false);
        proj.is_inside.then(|| (p(proj.point) - q).norm() - inset)
    };
    surface.extend(interior_layers(
        (p(aabb.mins), p(aabb.maxs)),
        Point::<2>::zeros(),
        d,
        layers,
        depth,
    ));
    Ok(surface)
}

/// Distance from the centroid of the closed convex outline `chain` to its nearest edge line:
/// the radius of the largest circle about the centroid inside it.
fn inradius(chain: &[Point<2>]) -> f64 {
    let n = chain.len();
    let centroid = chain.iter().sum::<Point<2>>() / n.max(1) as f64;
    (0..n)
        .filter_map(|k| {
            let (a, b) = (chain[k], chain[(k + 1) % n]);
            let e = b - a;
            (e.norm() > 0.0)
                .then(|| (e.x * (centroid.y - a.y) - e.y * (centroid.x - a.x)).abs() / e.norm())
        })
        .fold(f64::INFINITY, f64::min)
}

/// The closed convex outline `chain` with every edge moved `inset` inwards: each vertex
/// moves to where its two offset edges meet, `v + inset (n₁ + n₂)/(1 + n₁·n₂)` with `n₁`, `n₂`
/// the inward unit normals of its edges. Corners stay corners.
fn offset_inwards(chain: &[Point<2>], inset: f64) -> Vec<Point<2>> {
    let n = chain.len();
    if inset <= 0.0 || n < 3 {
        return chain.to_vec();
    }
    // Twice the signed area: positive for anticlockwise outlines, whose inside is on the left.
    let area2: f64 = (0..n)
        .map(|k| chain[k].x * chain[(k + 1) % n].y - chain[(k + 1) % n].x * chain[k].y)
        .sum();
    let side = area2.signum();
    let normal = |a: Point<2>, b: Point<2>| {
        let e = (b - a).normalize();
        Point::<2>::new(-e.y, e.x) * side
    };
    (0..n)
        .map(|k| {
            let (prev, v, next) = (chain[(k + n - 1) % n], chain[k], chain[(k + 1) % n]);
            let (n1, n2) = (normal(prev, v), normal(v, next));
            v + (n1 + n2) * (inset / (1.0 + n1.dot(&n2)))
        })
        .collect()
}

/// Splits polyline segments into connected chains (closed when they return to their start).
fn chains_of(vertices: &[Vector], indices: &[[u32; 2]]) -> Vec<(Vec<Point<2>>, bool)> {
    let mut chains: Vec<(Vec<Point<2>>, bool)> = Vec::new();
    let mut last_end: Option<u32> = None;
    let mut first: u32 = 0;
    for seg in indices {
        if last_end != Some(seg[0]) {
            first = seg[0];
            chains.push((vec![p(vertices[seg[0] as usize])], false));
        }
        let chain = chains.last_mut().expect("a chain was just started");
        if seg[1] == first && chain.0.len() > 2 {
            chain.1 = true;
        } else {
            chain.0.push(p(vertices[seg[1] as usize]));
        }
        last_end = Some(seg[1]);
    }
    chains
}

/// Removes samples that coincide (shared chain ends).
fn dedup_close(points: &mut Vec<Point<2>>, eps: f64) {
    let mut kept: Vec<Point<2>> = Vec::with_capacity(points.len());
    for q in points.drain(..) {
        if !kept.iter().rev().take(4).any(|k| (k - q).norm() <= eps)
            && kept.first().is_none_or(|k| (k - q).norm() > eps)
        {
            kept.push(q);
        }
    }
    *points = kept;
}
