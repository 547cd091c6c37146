//! Surface sampling of every supported shape: samples lie on the surface, and their
//! nearest-neighbour spacing is close to the requested one (reported per shape).

use sph_coupling::sampling::{spacing_report, Point, SpacingReport};
use sph_coupling::{rapier2d, rapier3d, shapes2, shapes3};

const D: f64 = 0.01;

fn report(name: &str, r: &SpacingReport) {
    println!("{name:<22} {:>6} samples, nearest-neighbour spacing {:.3} d .. {:.3} d", r.count, r.min / D, r.max / D);
}

/// Structured samplings (outline resampling, rings, face grids) space samples at `L/round(L/d)`
/// along each edge or ring: for features of at least 5 d that is within 10% of d; curved
/// rings add the latitude/longitude mismatch, under 25% for radii of 5 d and more. Corners of
/// a polygon with edges not a multiple of d and ring poles bring the minimum down to 0.7 d.
fn check<const N: usize>(name: &str, pts: &[Point<N>], min: f64, max: f64, on_surface: impl Fn(&Point<N>) -> f64) {
    let r = spacing_report(pts);
    report(name, &r);
    assert!(r.min >= min * D && r.max <= max * D, "{name}: spacing {:.3} d .. {:.3} d outside [{min}, {max}] d", r.min / D, r.max / D);
    let worst = pts.iter().map(&on_surface).fold(0.0f64, |a, b| a.max(b.abs()));
    // Samples are on the surface to f32 round-off of parry's projection (shapes are f32).
    assert!(worst < 1e-5, "{name}: a sample lies {worst:.2e} m off the surface");
}

#[test]
fn shapes_2d() {
    use rapier2d::prelude::*;
    let v = |x: f64, y: f64| Vector::new(x as f32, y as f32);
    let shapes: Vec<(&str, SharedShape, f64, f64)> = vec![
        ("ball r=0.1", SharedShape::ball(0.1), 0.95, 1.05),
        ("cuboid 0.2x0.1", SharedShape::cuboid(0.1, 0.05), 0.99, 1.01),
        ("cuboid 0.203x0.117", SharedShape::cuboid(0.1015, 0.0585), 0.9, 1.1),
        ("capsule r=0.05", SharedShape::capsule_y(0.1, 0.05), 0.9, 1.1),
        ("convex hexagon", SharedShape::convex_hull(&(0..6).map(|k| { let t = k as f64 * std::f64::consts::TAU / 6.0; v(0.1 * t.cos(), 0.1 * t.sin()) }).collect::<Vec<_>>()).unwrap(), 0.95, 1.05),
        ("segment (plate)", SharedShape::segment(v(-0.2, 0.0), v(0.2, 0.0)), 0.99, 1.01),
        ("polyline (shell)", SharedShape::polyline(vec![v(0.0, 0.0), v(0.1, 0.0), v(0.2, 0.05), v(0.3, 0.05)], None), 0.85, 1.15),
    ];
    for (name, shape, min, max) in shapes {
        let pts = shapes2::sample(shape.as_ref(), D, 1).unwrap();
        // parry projects onto convex polygons through GJK/EPA, which is unreliable for points
        // exactly on the boundary: measure their distance to the outline as a polyline.
        let outline = shape.as_convex_polygon().map(|poly| {
            let n = poly.points().len() as u32;
            SharedShape::polyline(poly.points().to_vec(), Some((0..n).map(|k| [k, (k + 1) % n]).collect()))
        });
        let surface = outline.as_ref().unwrap_or(&shape);
        check(name, &pts, min, max, |p| {
            let q = Vector::new(p.x as f32, p.y as f32);
            let proj = surface.project_local_point(q, false);
            (proj.point - q).length() as f64
        });
    }
}

#[test]
fn shapes_3d() {
    use rapier3d::prelude::*;
    let cube = SharedShape::cuboid(0.05, 0.05, 0.05);
    let (cv, ci) = cube.as_cuboid().unwrap().to_trimesh();
    let shapes: Vec<(&str, SharedShape, f64, f64)> = vec![
        ("ball r=0.08", SharedShape::ball(0.08), 0.75, 1.25),
        ("cuboid 0.1x0.06x0.08", SharedShape::cuboid(0.05, 0.03, 0.04), 0.99, 1.01),
        ("capsule r=0.05", SharedShape::capsule_y(0.05, 0.05), 0.7, 1.25),
        ("cylinder r=0.06", SharedShape::cylinder(0.05, 0.06), 0.7, 1.25),
        ("convex polyhedron", SharedShape::convex_hull(&cv).unwrap(), 0.85, 1.7),
        ("trimesh (closed cube)", SharedShape::trimesh(cv.clone(), ci.clone()).unwrap(), 0.85, 1.7),
    ];
    for (name, shape, min, max) in shapes {
        let pts = shapes3::sample(shape.as_ref(), D, 1).unwrap();
        check(name, &pts, min, max, |p| {
            let q = Vector::new(p.x as f32, p.y as f32, p.z as f32);
            let proj = shape.project_local_point(q, false);
            (proj.point - q).length() as f64
        });
    }
}

/// The multi-layer model adds interior layers at lattice spacing: about `layers` times the
/// surface count for a body much larger than the support.
#[test]
fn multi_layer_fills_the_support() {
    use rapier2d::prelude::*;
    let shape = SharedShape::cuboid(0.1, 0.1);
    let one = shapes2::sample(shape.as_ref(), D, 1).unwrap().len();
    let three = shapes2::sample(shape.as_ref(), D, 3).unwrap().len();
    println!("cuboid 0.2x0.2: {one} samples single, {three} with 3 layers");
    // Layers at depths d and 2d of a 20 d square: perimeters 72 d and 64 d on top of 80 d.
    assert_eq!(three - one, 72 + 64);
}
