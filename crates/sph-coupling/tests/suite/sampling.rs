//! Surface sampling of every supported shape: samples lie on the surface, and their
//! nearest-neighbour spacing is close to the requested one (reported per shape).

use sph_coupling::sampling::{spacing_report, Point, SpacingReport};
use sph_coupling::{rapier2d, rapier3d, shapes2, shapes3};

const D: f64 = 0.01;

fn report(name: &str, r: &SpacingReport) {
    println!(
        "{name:<22} {:>6} samples, nearest-neighbour spacing {:.3} d .. {:.3} d",
        r.count,
        r.min / D,
        r.max / D
    );
}

/// Structured samplings (outline resampling, rings, face grids) space samples at `L/round(L/d)`
/// along each edge or ring: for features of at least 5 d that is within 10% of d; curved
/// rings add the latitude/longitude mismatch, under 25% for radii of 5 d and more. Corners of
/// a polygon with edges not a multiple of d and ring poles bring the minimum down to 0.7 d.
fn check<const N: usize>(
    name: &str,
    pts: &[Point<N>],
    min: f64,
    max: f64,
    on_surface: impl Fn(&Point<N>) -> f64,
) {
    let r = spacing_report(pts);
    report(name, &r);
    assert!(
        r.min >= min * D && r.max <= max * D,
        "{name}: spacing {:.3} d .. {:.3} d outside [{min}, {max}] d",
        r.min / D,
        r.max / D
    );
    let worst = pts
        .iter()
        .map(&on_surface)
        .fold(0.0f64, |a, b| a.max(b.abs()));
    // Samples are on the surface to f32 round-off of parry's projection (shapes are f32).
    assert!(
        worst < 1e-5,
        "{name}: a sample lies {worst:.2e} m off the surface"
    );
}

#[test]
fn shapes_2d() {
    use rapier2d::prelude::*;
    let v = |x: f64, y: f64| Vector::new(x as f32, y as f32);
    let shapes: Vec<(&str, SharedShape, f64, f64)> = vec![
        ("ball r=0.1", SharedShape::ball(0.1), 0.95, 1.05),
        ("cuboid 0.2x0.1", SharedShape::cuboid(0.1, 0.05), 0.99, 1.01),
        (
            "cuboid 0.203x0.117",
            SharedShape::cuboid(0.1015, 0.0585),
            0.9,
            1.1,
        ),
        (
            "capsule r=0.05",
            SharedShape::capsule_y(0.1, 0.05),
            0.9,
            1.1,
        ),
        (
            "convex hexagon",
            SharedShape::convex_hull(
                &(0..6)
                    .map(|k| {
                        let t = k as f64 * std::f64::consts::TAU / 6.0;
                        v(0.1 * t.cos(), 0.1 * t.sin())
                    })
                    .collect::<Vec<_>>(),
            )
            .unwrap(),
            0.95,
            1.05,
        ),
        (
            "segment (plate)",
            SharedShape::segment(v(-0.2, 0.0), v(0.2, 0.0)),
            0.99,
            1.01,
        ),
        (
            "polyline (shell)",
            SharedShape::polyline(
                vec![v(0.0, 0.0), v(0.1, 0.0), v(0.2, 0.05), v(0.3, 0.05)],
                None,
            ),
            0.85,
            1.15,
        ),
    ];
    for (name, shape, min, max) in shapes {
        let pts = shapes2::sample(shape.as_ref(), D, 1, 0.0).unwrap();
        // parry projects onto convex polygons through GJK/EPA, which is unreliable for points
        // exactly on the boundary: measure their distance to the outline as a polyline.
        let outline = shape.as_convex_polygon().map(|poly| {
            let n = poly.points().len() as u32;
            SharedShape::polyline(
                poly.points().to_vec(),
                Some((0..n).map(|k| [k, (k + 1) % n]).collect()),
            )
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
        (
            "cuboid 0.1x0.06x0.08",
            SharedShape::cuboid(0.05, 0.03, 0.04),
            0.99,
            1.01,
        ),
        (
            "capsule r=0.05",
            SharedShape::capsule_y(0.05, 0.05),
            0.7,
            1.25,
        ),
        (
            "cylinder r=0.06",
            SharedShape::cylinder(0.05, 0.06),
            0.7,
            1.25,
        ),
        (
            "convex polyhedron",
            SharedShape::convex_hull(&cv).unwrap(),
            0.85,
            1.7,
        ),
        (
            "trimesh (closed cube)",
            SharedShape::trimesh(cv.clone(), ci.clone()).unwrap(),
            0.85,
            1.7,
        ),
    ];
    for (name, shape, min, max) in shapes {
        let pts = shapes3::sample(shape.as_ref(), D, 1, 0.0).unwrap();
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
    let one = shapes2::sample(shape.as_ref(), D, 1, 0.0).unwrap().len();
    let three = shapes2::sample(shape.as_ref(), D, 3, 0.0).unwrap().len();
    println!("cuboid 0.2x0.2: {one} samples single, {three} with 3 layers");
    // Layers at depths d and 2d of a 20 d square: perimeters 72 d and 64 d on top of 80 d.
    assert_eq!(three - one, 72 + 64);
}

/// Solids are sampled `inset` below their surface, on every side: each sample's depth is
/// the inset, to 2e-5 m (0.002 d: the f32 round-off of parry's projections, and for meshed
/// solids the 1e-4 d at which their Newton steps onto the eroded surface stop). Plates stay
/// on their line, and a body thinner than the inset is inset by half its inner radius.
#[test]
fn solids_are_sampled_inset() {
    let inset = 0.6 * D;
    let depth_2d = |shape: &rapier2d::prelude::SharedShape, q: &Point<2>| {
        let v = rapier2d::prelude::Vector::new(q.x as f32, q.y as f32);
        let proj = shape.project_local_point(v, false);
        let dist = (proj.point - v).length() as f64;
        if proj.is_inside {
            dist
        } else {
            -dist
        }
    };
    {
        use rapier2d::prelude::*;
        let v = |x: f64, y: f64| Vector::new(x as f32, y as f32);
        let hexagon = SharedShape::convex_hull(
            &(0..6)
                .map(|k| {
                    let t = k as f64 * std::f64::consts::TAU / 6.0;
                    v(0.1 * t.cos(), 0.1 * t.sin())
                })
                .collect::<Vec<_>>(),
        )
        .unwrap();
        for (name, shape) in [
            ("ball", SharedShape::ball(0.1)),
            ("cuboid", SharedShape::cuboid(0.1, 0.05)),
            ("capsule", SharedShape::capsule_y(0.1, 0.05)),
            ("hexagon", hexagon),
        ] {
            let pts = shapes2::sample(shape.as_ref(), D, 1, inset).unwrap();
            let (lo, hi) = pts
                .iter()
                .map(|q| depth_2d(&shape, q))
                .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)));
            println!(
                "2D {name}: {} samples, depth {:.4} d .. {:.4} d",
                pts.len(),
                lo / D,
                hi / D
            );
            // The hexagon's corners: parry's GJK projection onto polygons is good to 1e-5 m.
            assert!(
                (lo - inset).abs() < 2e-5 && (hi - inset).abs() < 2e-5,
                "2D {name}: depth {lo:.3e} .. {hi:.3e}, inset {inset:.3e}"
            );
            let r = spacing_report(&pts);
            assert!(
                r.min >= 0.7 * D && r.max <= 1.1 * D,
                "2D {name}: spacing {:.3} d .. {:.3} d",
                r.min / D,
                r.max / D
            );
        }
        let plate = SharedShape::segment(v(-0.2, 0.0), v(0.2, 0.0));
        assert!(
            shapes2::sample(plate.as_ref(), D, 1, inset)
                .unwrap()
                .iter()
                .all(|q| q.y.abs() < 1e-9),
            "plates stay on their line"
        );
        let thin = SharedShape::cuboid(0.1, (0.2 * D) as f32);
        let pts = shapes2::sample(thin.as_ref(), D, 1, inset).unwrap();
        assert!(
            pts.iter().all(|q| (q.y.abs() - 0.1 * D).abs() < 1e-9),
            "a thin cuboid is inset by half its half-thickness"
        );
    }
    use rapier3d::prelude::*;
    let cube = SharedShape::cuboid(0.05, 0.05, 0.05);
    let (cv, ci) = cube.as_cuboid().unwrap().to_trimesh();
    let shapes: Vec<(&str, SharedShape, bool)> = vec![
        ("ball", SharedShape::ball(0.08), false),
        ("cuboid", SharedShape::cuboid(0.05, 0.03, 0.04), false),
        ("capsule", SharedShape::capsule_y(0.05, 0.05), false),
        ("cylinder", SharedShape::cylinder(0.05, 0.06), false),
        (
            "convex polyhedron",
            SharedShape::convex_hull(&cv).unwrap(),
            true,
        ),
        (
            "trimesh (closed cube)",
            SharedShape::trimesh_with_flags(cv.clone(), ci.clone(), TriMeshFlags::ORIENTED)
                .unwrap(),
            true,
        ),
    ];
    // Depths measured on the cube's oriented triangle mesh: parry's GJK/EPA projection onto
    // a convex polyhedron is too coarse near its surface.
    let cube_mesh = SharedShape::trimesh_with_flags(cv, ci, TriMeshFlags::ORIENTED).unwrap();
    for (name, shape, cube) in shapes {
        let pts = shapes3::sample(shape.as_ref(), D, 1, inset).unwrap();
        let surface = if cube { &cube_mesh } else { &shape };
        let depth = |q: &Point<3>| {
            let v = Vector::new(q.x as f32, q.y as f32, q.z as f32);
            let proj = surface.project_local_point(v, false);
            let dist = (proj.point - v).length() as f64;
            if proj.is_inside {
                dist
            } else {
                -dist
            }
        };
        let (lo, hi) = pts
            .iter()
            .map(depth)
            .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)));
        println!(
            "3D {name}: {} samples, depth {:.4} d .. {:.4} d",
            pts.len(),
            lo / D,
            hi / D
        );
        assert!(
            (lo - inset).abs() < 2e-5 && (hi - inset).abs() < 2e-5,
            "3D {name}: depth {lo:.3e} .. {hi:.3e}, inset {inset:.3e}"
        );
    }
}
