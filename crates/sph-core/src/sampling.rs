//! Simple samplings for fluid blocks and box containers, and the rest gap of a wall model.
//! (General parry shapes are sampled in the coupling crate.)

use crate::boundary::BoundaryModel;
use crate::kernel::CubicSpline;
use crate::periodic::Periodic;
use crate::{real, to_f64, Real, Vector};

/// Points of the cubic lattice at spacing `d` filling the box `[min, max]`: one particle at
/// the centre of each `d`-cell that fits entirely inside (so a block of `n d` holds `n` rows).
pub fn lattice_block<T: Real, const D: usize>(
    min: &Vector<T, D>,
    max: &Vector<T, D>,
    d: T,
) -> Vec<Vector<T, D>> {
    let counts: [usize; D] = std::array::from_fn(|a| {
        let n = to_f64((max[a] - min[a]) / d);
        if n.is_finite() && n > 0.0 {
            (n + 1e-6).floor() as usize
        } else {
            0
        }
    });
    let total: usize = counts.iter().product();
    let half = d * real::<T>(0.5);
    (0..total)
        .map(|mut k| {
            let mut x = *min;
            for a in 0..D {
                x[a] += half + d * real::<T>((k % counts[a]) as f64);
                k /= counts[a];
            }
            x
        })
        .collect()
}

/// Points of the square lattice at spacing `d` turned by `atan(3/4)` (36.87°), with lattice
/// vectors `(4, 3) d/5` and `(−3, 4) d/5`, filling the 2D box `[min, max)`, one point offset
/// `d/10` from `min`. The lattice is periodic over any box whose sides are multiples of
/// `5 d`, since `(5d, 0) = 4 (4, 3) d/5 − 3 (−3, 4) d/5` and `(0, 5d) = 3 (4, 3) d/5 +
/// 4 (−3, 4) d/5` are lattice vectors: such a box holds exactly as many points as
/// [`lattice_block`] puts in it, and wrapped across its seams the lattice continues without
/// a defect. No lattice row lies along an axis, so a flow that compresses the fluid along
/// one axis (the stagnation points of the Taylor-Green vortex) does not press rows of
/// particles head-on into each other.
pub fn turned_lattice_block<T: Real>(
    min: &Vector<T, 2>,
    max: &Vector<T, 2>,
    d: T,
) -> Vec<Vector<T, 2>> {
    let (d, lo) = (to_f64(d), [to_f64(min[0]), to_f64(min[1])]);
    let size = [to_f64(max[0]) - lo[0], to_f64(max[1]) - lo[1]];
    if !(d > 0.0 && size[0] > 0.0 && size[1] > 0.0) {
        return Vec::new();
    }
    // Lattice point (a, b) sits at `a (4, 3) d/5 + b (−3, 4) d/5`; solving for the box's
    // corners bounds `a` and `b` by `(|x| + |y|)/d` each.
    let reach = ((size[0] + size[1]) / d).ceil() as i64 + 1;
    let mut out = Vec::new();
    for a in -reach..=reach {
        for b in -reach..=reach {
            let x = (4 * a - 3 * b) as f64 * d / 5.0 + 0.1 * d;
            let y = (3 * a + 4 * b) as f64 * d / 5.0 + 0.1 * d;
            if (0.0..size[0]).contains(&x) && (0.0..size[1]).contains(&y) {
                out.push(Vector::<T, 2>::new(real(lo[0] + x), real(lo[1] + y)));
            }
        }
    }
    out
}

/// Evenly spaced samples of the surface of the box `[min, max]`, at a spacing as close to
/// `spacing` as divides each edge evenly. Edges and corners are sampled once. With
/// `open_top`, the face at the top of the last axis is left out (its rim stays).
pub fn box_surface<T: Real, const D: usize>(
    min: &Vector<T, D>,
    max: &Vector<T, D>,
    spacing: T,
    open_top: bool,
) -> Vec<Vector<T, D>> {
    let n: [usize; D] =
        std::array::from_fn(|a| (to_f64((max[a] - min[a]) / spacing).round() as usize).max(1));
    let step: [T; D] = std::array::from_fn(|a| (max[a] - min[a]) / real::<T>(n[a] as f64));
    let mut out = Vec::new();
    // Enumerate the first D-1 indices; the last takes every value only where another index
    // is on a face, otherwise just its two faces.
    let lower: usize = n[..D - 1].iter().map(|k| k + 1).product();
    for mut k in 0..lower {
        let mut idx = [0usize; D];
        let mut on_side = false;
        for a in 0..D - 1 {
            idx[a] = k % (n[a] + 1);
            k /= n[a] + 1;
            on_side |= idx[a] == 0 || idx[a] == n[a];
        }
        let last = D - 1;
        let mut push = |il: usize| {
            idx[last] = il;
            let mut x = *min;
            for a in 0..D {
                x[a] += step[a] * real::<T>(idx[a] as f64);
            }
            out.push(x);
        };
        if on_side {
            (0..=n[last]).for_each(&mut push);
        } else {
            push(0);
            if !open_top {
                push(n[last]);
            }
        }
    }
    out
}

/// Distance from a flat wall of `model`, sampled at `wall_spacing`, at which the first row of
/// a fluid lattice at spacing `d` has the density of the lattice interior: the rest gap.
///
/// Fluid placed at this gap starts in equilibrium with the wall. For the volume-corrected
/// wall it is larger than `d` (about 1.11 d for `h = d`, 1.29 d for `h = 1.3 d`): the
/// corrected wall over-reads at distance `d`. The root is searched in `[d/2, 2d]`; a wall so
/// deficient that even `d/2` reads below the interior density (`single-uncorrected` with a
/// wide kernel) gets the geometric convention, a gap of `d`.
pub fn rest_gap<T: Real, const D: usize>(
    model: BoundaryModel,
    kernel: &CubicSpline<T, D>,
    d: T,
    wall_spacing: T,
) -> T {
    let kd = CubicSpline::<f64, D>::new(to_f64(kernel.h()));
    let (d, s) = (to_f64(d), to_f64(wall_spacing));
    let s = if model == BoundaryModel::Multi { d } else { s };
    let layers = model.layers(&kd, d);
    let reach = (kd.support() / d.min(s)).ceil() as i64 + 1;
    // Density over ρ0 of a fluid particle at height `g` above the wall line.
    let wall_volume = match model {
        BoundaryModel::Single => {
            let mut delta = 0.0;
            for_lattice::<D>(reach, |p| delta += kd.w_of_distance(s * norm(p)));
            1.0 / delta
        }
        _ => d.powi(D as i32),
    };
    let density = |g: f64| {
        let mut rho = 0.0;
        for_lattice::<D>(reach, |p| {
            let r2 = d * d * norm2(p);
            for k in 0..=reach {
                let y = d * k as f64; // fluid rows k spacings above the particle
                rho += d.powi(D as i32) * kd.w_of_distance((r2 + y * y).sqrt());
            }
        });
        let mut wall = 0.0;
        for_lattice::<D>(reach, |p| {
            let r2 = s * s * norm2(p);
            for l in 0..layers {
                let y = g + d * l as f64;
                wall += wall_volume * kd.w_of_distance((r2 + y * y).sqrt());
            }
        });
        rho + wall
    };
    let target = {
        let mut full = 0.0;
        for_lattice::<D>(reach, |p| {
            for k in -reach..=reach {
                let y = d * k as f64;
                full += d.powi(D as i32) * kd.w_of_distance((d * d * norm2(p) + y * y).sqrt());
            }
        });
        full
    };
    let (mut lo, mut hi) = (0.5 * d, 2.0 * d);
    if density(lo) < target {
        return real(d);
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if density(mid) > target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    real(0.5 * (lo + hi))
}

/// Calls `f` with every integer point of the `(D−1)`-dimensional lattice with `|p_a| ≤ reach`.
fn for_lattice<const D: usize>(reach: i64, mut f: impl FnMut(&[i64])) {
    let side = (2 * reach + 1) as usize;
    let total = side.pow((D - 1) as u32);
    let mut p = vec![0i64; D - 1];
    for mut k in 0..total {
        for c in p.iter_mut() {
            *c = (k % side) as i64 - reach;
            k /= side;
        }
        f(&p);
    }
}

fn norm2(p: &[i64]) -> f64 {
    p.iter().map(|&c| (c * c) as f64).sum()
}

fn norm(p: &[i64]) -> f64 {
    norm2(p).sqrt()
}

/// A static box container: `[min, max]` is the region the fluid may fill.
///
/// Its first boundary layer sits `gap − d/2` outside each face, `gap` being [`rest_gap`]:
/// a fluid block filling the box (particles at `d/2` from its faces) then starts at rest
/// against the walls. `Multi` adds layers every `d` further out. Along an axis of
/// `periodic` the box must span the period: its faces normal to that axis are left out and
/// the other walls wrap around (a channel).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxContainer<T: Real, const D: usize> {
    /// Lower corner of the fluid region.
    pub min: Vector<T, D>,
    /// Upper corner of the fluid region.
    pub max: Vector<T, D>,
    /// No lid: the face at the top of the last axis is left out.
    pub open_top: bool,
    /// Velocity of the lid (the face at the top of the last axis), a wall that slides in
    /// its own plane without moving: a lid-driven cavity, or the moving plate of Couette
    /// flow. It enters the viscous terms (18); zero for a wall at rest.
    pub lid_velocity: Vector<T, D>,
    /// Periodic axes of the domain.
    pub periodic: Periodic<T, D>,
}

impl<T: Real, const D: usize> BoxContainer<T, D> {
    /// A closed (or open-topped) box at rest in an open domain.
    pub fn new(min: Vector<T, D>, max: Vector<T, D>, open_top: bool) -> Self {
        BoxContainer {
            min,
            max,
            open_top,
            lid_velocity: Vector::zeros(),
            periodic: Periodic::default(),
        }
    }

    /// The box grown by `off` on every side but the periodic ones (an open top stays at
    /// `top`).
    fn grown(&self, off: T, top: T) -> (Vector<T, D>, Vector<T, D>) {
        let mut lo = self.min;
        let mut hi = self.max;
        for a in 0..D {
            if !self.periodic.wraps(a) {
                lo[a] -= off;
                hi[a] += off;
            }
        }
        if self.open_top {
            hi[D - 1] = top;
        }
        (lo, hi)
    }

    /// Distance from the fluid region's faces to the first boundary layer.
    fn first_offset(model: BoundaryModel, kernel: &CubicSpline<T, D>, d: T, wall_spacing: T) -> T {
        rest_gap(model, kernel, d, wall_spacing) - d * real::<T>(0.5)
    }

    /// Boundary samples of the walls for `model`, with their velocities (the lid's on the
    /// top face, zero elsewhere).
    pub fn samples(
        &self,
        model: BoundaryModel,
        kernel: &CubicSpline<T, D>,
        d: T,
        wall_spacing: T,
    ) -> Vec<(Vector<T, D>, Vector<T, D>)> {
        let first = Self::first_offset(model, kernel, d, wall_spacing);
        let spacing = if model == BoundaryModel::Multi {
            d
        } else {
            wall_spacing
        };
        let tol = spacing * real::<T>(1e-3);
        let mut out = Vec::new();
        for l in 0..model.layers(kernel, d) {
            let (lo, hi) = self.grown(first + d * real::<T>(l as f64), self.max[D - 1]);
            let near = |a: T, b: T| (a - b).abs() < tol;
            for x in box_surface(&lo, &hi, spacing, self.open_top) {
                // On a periodic axis, the samples at the upper end are the images of those at
                // the lower end, and faces normal to that axis do not exist.
                let on_wall = (0..D)
                    .any(|a| !self.periodic.wraps(a) && (near(x[a], lo[a]) || near(x[a], hi[a])));
                let image = (0..D).any(|a| self.periodic.wraps(a) && near(x[a], hi[a]));
                if on_wall && !image {
                    let lid = !self.open_top && near(x[D - 1], hi[D - 1]);
                    out.push((
                        x,
                        if lid {
                            self.lid_velocity
                        } else {
                            Vector::zeros()
                        },
                    ));
                }
            }
        }
        out
    }

    /// The box spanned by the first boundary layer: fluid beyond it is behind a wall.
    /// Unbounded along periodic axes.
    pub fn wall_box(
        &self,
        model: BoundaryModel,
        kernel: &CubicSpline<T, D>,
        d: T,
        wall_spacing: T,
    ) -> (Vector<T, D>, Vector<T, D>) {
        let top = T::max_value().unwrap_or_else(|| real(1e30));
        let (mut lo, mut hi) = self.grown(Self::first_offset(model, kernel, d, wall_spacing), top);
        for a in (0..D).filter(|&a| self.periodic.wraps(a)) {
            lo[a] = -top;
            hi[a] = top;
        }
        (lo, hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Over a box of 5 x 4 spacings by 5 x 2, the turned lattice holds as many points as the
    /// square one, and wrapped across the box's seams it is a perfect square lattice: every
    /// point has exactly four nearest neighbours, all at distance `d` (to round-off), and
    /// none closer.
    #[test]
    fn turned_lattice_is_periodic_over_multiples_of_five_spacings() {
        let d = 0.1;
        let (lo, hi) = (
            Vector::<f64, 2>::new(-0.3, 0.2),
            Vector::<f64, 2>::new(1.7, 1.2),
        );
        let points = turned_lattice_block(&lo, &hi, d);
        assert_eq!(points.len(), lattice_block(&lo, &hi, d).len());
        let size = hi - lo;
        for (i, p) in points.iter().enumerate() {
            let mut nearest = 0;
            for (j, q) in points.iter().enumerate().filter(|&(j, _)| j != i) {
                let mut r = p - q;
                for a in 0..2 {
                    r[a] -= size[a] * (r[a] / size[a]).round();
                }
                let dist = r.norm();
                assert!(dist > d * (1.0 - 1e-9), "points {i} and {j} {dist} apart");
                nearest += (dist < d * (1.0 + 1e-9)) as usize;
            }
            assert_eq!(nearest, 4, "point {i} at {p:?}");
        }
    }
}
