//! Periodic domains: axes along which the fluid wraps around, as in a channel of infinite
//! length or the Taylor-Green vortex.
//!
//! Particles are kept inside the period `[min, min + L)` and every pair sees the nearest
//! image of its partner (the minimum-image convention), so the SPH sums (15), (28), (10) and
//! the boundary terms need no ghost particles: the neighbour search finds partners across a
//! seam by querying the grid at the shifted position, and [`Periodic::image`] turns each
//! pair's separation into the nearest one. A period must span at least twice the search
//! radius, so that no particle meets two images of the same partner.

use crate::{Real, Vector};

/// Which axes wrap, and their periods. The default wraps none and costs one branch per pair.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Periodic<T: Real, const D: usize> {
    /// Lower end of the period along each axis (unused on open axes).
    pub min: Vector<T, D>,
    /// Period length `L` along each axis; zero on open axes.
    pub length: Vector<T, D>,
    any: bool,
}

impl<T: Real, const D: usize> Default for Periodic<T, D> {
    fn default() -> Self {
        Periodic {
            min: Vector::zeros(),
            length: Vector::zeros(),
            any: false,
        }
    }
}

impl<T: Real, const D: usize> Periodic<T, D> {
    /// Makes `axis` wrap over `[min, max)`; the caller has checked `max > min`.
    pub fn with_axis(mut self, axis: usize, min: T, max: T) -> Self {
        self.min[axis] = min;
        self.length[axis] = max - min;
        self.any = true;
        self
    }

    /// True if some axis wraps.
    #[inline(always)]
    pub fn is_periodic(&self) -> bool {
        self.any
    }

    /// True if `axis` wraps.
    #[inline(always)]
    pub fn wraps(&self, axis: usize) -> bool {
        self.length[axis] > T::zero()
    }

    /// The nearest image of the separation `r = x_i − x_j`.
    #[inline(always)]
    pub fn image(&self, mut r: Vector<T, D>) -> Vector<T, D> {
        if self.any {
            for a in 0..D {
                let l = self.length[a];
                if l > T::zero() {
                    let k = (r[a] / l).round();
                    r[a] -= l * k;
                }
            }
        }
        r
    }

    /// Brings `x` back into the period along every wrapping axis.
    #[inline]
    pub fn wrap(&self, x: &mut Vector<T, D>) {
        if self.any {
            for a in 0..D {
                let l = self.length[a];
                if l > T::zero() {
                    let u = x[a] - self.min[a];
                    let k = (u / l).floor();
                    x[a] = self.min[a] + (u - l * k);
                }
            }
        }
    }

    /// Calls `f(s)` for every non-zero shift `s` (a combination of `0, ±L` over the wrapping
    /// axes) such that points `x_j + s` of the period can come within `reach` of the box
    /// `[lo, hi]`: the box lies within `reach` of a seam. Searching the grid around
    /// `[lo − s, hi − s]` then finds the partners across that seam, at `x_j + s`.
    pub fn for_each_shift(
        &self,
        lo: &Vector<T, D>,
        hi: &Vector<T, D>,
        reach: T,
        mut f: impl FnMut(Vector<T, D>),
    ) {
        if !self.any {
            return;
        }
        // Options per axis: index 0 is no shift, then −L (box near the lower seam) and/or +L.
        let mut options = [[T::zero(); 3]; D];
        let mut count = [1usize; D];
        for a in 0..D {
            let l = self.length[a];
            if l <= T::zero() {
                continue;
            }
            if lo[a] - reach < self.min[a] {
                options[a][count[a]] = -l;
                count[a] += 1;
            }
            if hi[a] + reach >= self.min[a] + l {
                options[a][count[a]] = l;
                count[a] += 1;
            }
        }
        let total: usize = count.iter().product();
        for k in 1..total {
            let mut s = Vector::<T, D>::zeros();
            let mut r = k;
            for a in 0..D {
                s[a] = options[a][r % count[a]];
                r /= count[a];
            }
            f(s);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn image_and_wrap() {
        let p = Periodic::<f64, 2>::default().with_axis(0, 0.0, 1.0);
        let r = p.image(Vector::<f64, 2>::new(0.9, 0.9));
        assert!((r[0] + 0.1).abs() < 1e-15 && r[1] == 0.9, "{r:?}");
        let mut x = Vector::<f64, 2>::new(1.25, 3.0);
        p.wrap(&mut x);
        assert!((x[0] - 0.25).abs() < 1e-15 && x[1] == 3.0);
        let mut x = Vector::<f64, 2>::new(-0.25, 0.0);
        p.wrap(&mut x);
        assert!((x[0] - 0.75).abs() < 1e-15);
    }

    #[test]
    fn shifts_only_near_seams() {
        let p = Periodic::<f64, 2>::default()
            .with_axis(0, 0.0, 1.0)
            .with_axis(1, 0.0, 2.0);
        let collect = |lo: [f64; 2], hi: [f64; 2]| {
            let mut v = Vec::new();
            p.for_each_shift(&lo.into(), &hi.into(), 0.1, |s| v.push((s[0], s[1])));
            v
        };
        assert!(collect([0.4, 0.9], [0.5, 1.0]).is_empty());
        assert_eq!(collect([0.05, 1.0], [0.06, 1.0]), vec![(-1.0, 0.0)]);
        // A corner: both axes and the diagonal.
        let mut c = collect([0.95, 1.95], [0.96, 1.96]);
        c.sort_by(|a, b| a.partial_cmp(b).unwrap());
        assert_eq!(c, vec![(0.0, 2.0), (1.0, 0.0), (1.0, 2.0)]);
        assert!(
            Periodic::<f64, 2>::default().image(Vector::<f64, 2>::new(5.0, 5.0))
                == Vector::<f64, 2>::new(5.0, 5.0)
        );
    }
}
