//! Dimension-generic pieces of surface sampling: resampling a 2D chain at even spacing,
//! the interior layers of the multi-layer model, even point sets on triangle meshes, and
//! the nearest-neighbour spacing report.

use nalgebra::SVector;

/// A point in the body frame, in `f64`.
pub type Point<const D: usize> = SVector<f64, D>;

/// How far below a solid's surface its boundary particles are placed: `inset`
/// ([`crate::SURFACE_INSET`] spacings), limited to half the solid's inner radius
/// `inradius` so thin solids keep two opposite sides.
///
/// A fluid particle stands for the volume within `d/2` of it; with the particles `d/2`
/// inside the surface, the surface is where the fluid's volume would end if they were
/// fluid. Sampled on the surface, a body displaces fluid as if it were larger all round: a
/// floating 2:1 box at 32 spacings across floated 33% above its Archimedes draft.
pub fn solid_inset(inset: f64, inradius: f64) -> f64 {
    inset.min(0.5 * inradius).max(0.0)
}

/// Smallest and largest distance from a sample to its nearest other sample: how even a
/// sampling is (a perfect one has both equal to its spacing).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpacingReport {
    /// Number of samples.
    pub count: usize,
    /// Minimum nearest-neighbour distance.
    pub min: f64,
    /// Maximum nearest-neighbour distance.
    pub max: f64,
}

/// Nearest-neighbour spacing of `points` (quadratic in the count; for reports and tests).
pub fn spacing_report<const D: usize>(points: &[Point<D>]) -> SpacingReport {
    let nearest = |i: usize| {
        points
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != i)
            .map(|(_, q)| (points[i] - q).norm())
            .fold(f64::INFINITY, f64::min)
    };
    let (min, max) = (0..points.len())
        .map(nearest)
        .fold((f64::INFINITY, 0.0f64), |(a, b), r| (a.min(r), b.max(r)));
    SpacingReport {
        count: points.len(),
        min,
        max,
    }
}

/// Resamples the polyline `chain` (closed if `closed`) at a spacing as close to `d` as an
/// integer count allows. The chain is split at sharp corners (turning by more than 30°),
/// which are always sampled, and each piece gets `max(1, round(L/d))` equal arc-length steps,
/// so straight edges are sampled exactly evenly and corners are not cut.
pub fn resample_chain(chain: &[Point<2>], closed: bool, d: f64) -> Vec<Point<2>> {
    let n = chain.len();
    if n == 0 {
        return Vec::new();
    }
    if n == 1 {
        return chain.to_vec();
    }
    let corner = |k: usize| -> bool {
        if !closed && (k == 0 || k == n - 1) {
            return true;
        }
        let (a, b, c) = (chain[(k + n - 1) % n], chain[k], chain[(k + 1) % n]);
        let (u, v) = ((b - a).normalize(), (c - b).normalize());
        u.dot(&v) < 30f64.to_radians().cos()
    };
    let corners: Vec<usize> = (0..n).filter(|&k| corner(k)).collect();
    let mut out = Vec::new();
    // Pieces run between consecutive corners (around the loop for closed chains).
    let pieces: Vec<Vec<Point<2>>> = if corners.is_empty() {
        // A smooth closed loop: one piece all the way round, its end point dropped below.
        vec![chain
            .iter()
            .copied()
            .chain(std::iter::once(chain[0]))
            .collect()]
    } else {
        let m = corners.len();
        let count = if closed { m } else { m - 1 };
        (0..count)
            .map(|p| {
                let (s, e) = (corners[p], corners[(p + 1) % m]);
                let len = if e > s { e - s } else { e + n - s };
                (0..=len).map(|k| chain[(s + k) % n]).collect()
            })
            .collect()
    };
    for (p, piece) in pieces.iter().enumerate() {
        let lengths: Vec<f64> = piece.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
        let total: f64 = lengths.iter().sum();
        let steps = ((total / d).round() as usize).max(1);
        // Each piece contributes its start and interior samples; the end of the last
        // piece of an open chain is its final vertex.
        let (mut seg, mut acc) = (0usize, 0.0);
        for k in 0..steps {
            let s = total * k as f64 / steps as f64;
            while seg + 1 < lengths.len() && acc + lengths[seg] < s {
                acc += lengths[seg];
                seg += 1;
            }
            let t = if lengths[seg] > 0.0 {
                ((s - acc) / lengths[seg]).clamp(0.0, 1.0)
            } else {
                0.0
            };
            out.push(piece[seg] + (piece[seg + 1] - piece[seg]) * t);
        }
        if !closed && p + 1 == pieces.len() {
            out.push(*piece.last().expect("pieces have two or more points"));
        }
    }
    out
}

/// The inner layers of the multi-layer model: points of the lattice of spacing `d` (in the
/// body frame, offset so that the centre `centre` is a lattice point) inside the shape at a
/// depth between `d/2` and `(layers − ½) d`, where `depth(p)` is `Some(depth)` for points
/// inside the shape. Together with the surface layer they fill the kernel support.
pub fn interior_layers<const D: usize>(
    (lo, hi): (Point<D>, Point<D>),
    centre: Point<D>,
    d: f64,
    layers: usize,
    depth: impl Fn(&Point<D>) -> Option<f64>,
) -> Vec<Point<D>> {
    if layers <= 1 {
        return Vec::new();
    }
    let first: [i64; D] = std::array::from_fn(|a| ((lo[a] - centre[a]) / d).floor() as i64);
    let last: [i64; D] = std::array::from_fn(|a| ((hi[a] - centre[a]) / d).ceil() as i64);
    let max_depth = (layers as f64 - 0.5) * d;
    let mut out = Vec::new();
    sph_core::grid::for_each_coord(first, last, |c| {
        let p = centre + Point::<D>::from_fn(|a, _| c[a] as f64 * d);
        if depth(&p).is_some_and(|depth| depth >= 0.5 * d && depth <= max_depth) {
            out.push(p);
        }
    });
    out
}

/// An even point set at spacing about `d` on a triangle mesh surface (3D): dense
/// area-weighted candidates (deterministic), thinned greedily so no two kept points are
/// closer than `0.85 d` (sample elimination, as in Poisson-disk sampling). Used for
/// convex polyhedra and triangle meshes, which have no structured parametrisation.
pub fn sample_mesh(vertices: &[Point<3>], triangles: &[[u32; 3]], d: f64) -> Vec<Point<3>> {
    let r = 0.85 * d;
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut rnd = move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    // Vertices first (corners and edges are kept), then 20 candidates per d² of area.
    let mut candidates: Vec<Point<3>> = vertices.to_vec();
    for t in triangles {
        let [a, b, c] = t.map(|k| vertices[k as usize]);
        let area = 0.5 * (b - a).cross(&(c - a)).norm();
        let n = (20.0 * area / (d * d)).ceil() as usize;
        for _ in 0..n {
            let (mut u, mut v) = (rnd(), rnd());
            if u + v > 1.0 {
                (u, v) = (1.0 - u, 1.0 - v);
            }
            candidates.push(a + (b - a) * u + (c - a) * v);
        }
    }
    // Greedy elimination with a hash grid of cell r.
    let mut grid: std::collections::HashMap<[i64; 3], Vec<usize>> = Default::default();
    let cell = |p: &Point<3>| -> [i64; 3] { std::array::from_fn(|a| (p[a] / r).floor() as i64) };
    let mut kept: Vec<Point<3>> = Vec::new();
    for p in candidates {
        let c = cell(&p);
        let mut clear = true;
        'search: for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(list) = grid.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) {
                        if list.iter().any(|&k| (kept[k] - p).norm() < r) {
                            clear = false;
                            break 'search;
                        }
                    }
                }
            }
        }
        if clear {
            grid.entry(c).or_default().push(kept.len());
            kept.push(p);
        }
    }
    kept
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_resamples_exactly() {
        let sq = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]].map(Point::<2>::from);
        let pts = resample_chain(&sq, true, 0.1);
        assert_eq!(pts.len(), 40);
        let r = spacing_report(&pts);
        assert!(
            (r.min - 0.1).abs() < 1e-12 && (r.max - 0.1).abs() < 1e-12,
            "{r:?}"
        );
    }

    #[test]
    fn open_segment_keeps_both_ends() {
        let seg = [[0.0, 0.0], [1.0, 0.0]].map(Point::<2>::from);
        let pts = resample_chain(&seg, false, 0.1);
        assert_eq!(pts.len(), 11);
        assert_eq!(pts[10], Point::<2>::new(1.0, 0.0));
    }
}
