//! Where the search leaves its pairs: per block of particles, in compressed-row form, with
//! each pair's kernel value and gradient ([`PairBlock`]), and the views the passes read one
//! particle's neighbours through ([`PairSlice`], [`Neighbors`]).

use super::select::Near;
use crate::kernel::CubicSpline;
use crate::lanes;
use crate::periodic::Periodic;
use crate::{Real, Vector};

/// Pairs of a block of particles in compressed-row form.
///
/// The arrays only grow: a step writes its pairs over the previous step's from the front
/// and `len` marks how many are this step's, so filling a row costs its evaluations, not
/// a zero fill of the row first (a `Vec` resized per row clears the new slots, two small
/// `memset` calls per particle: 6% of a WCSPH step on the 20k dam break, one thread).
#[derive(Clone, Debug, Default)]
pub struct PairBlock<T: Real, const D: usize> {
    pub(super) offsets: Vec<u32>,
    index: Vec<u32>,
    w: Vec<T>,
    grad: Vec<Vector<T, D>>,
    len: usize,
}

impl<T: Real, const D: usize> PairBlock<T, D> {
    pub(super) fn clear(&mut self) {
        self.offsets.clear();
        self.offsets.push(0);
        self.len = 0;
    }

    /// Makes room for `extra` more pairs after the `len` written ones.
    #[inline]
    fn reserve_pairs(&mut self, extra: usize) {
        let need = self.len + extra;
        if self.index.len() < need {
            let grow = need.max(2 * self.index.len());
            self.index.resize(grow, 0);
            self.w.resize(grow, T::zero());
            self.grad.resize(grow, Vector::zeros());
        }
    }

    #[inline]
    pub(super) fn push(&mut self, j: u32, w: T, g: Vector<T, D>) {
        self.reserve_pairs(1);
        let k = self.len;
        (self.index[k], self.w[k], self.grad[k]) = (j, w, g);
        self.len += 1;
    }

    #[inline]
    pub(super) fn close_row(&mut self) {
        self.offsets.push(self.len as u32);
    }

    /// Appends one row: the pairs `(r, |r|², j)` of `near`, with their kernel values.
    /// The values are written in place rather than pushed one by one, which leaves the
    /// evaluations of a row independent of each other (no length update between them).
    #[inline]
    pub(super) fn push_row(&mut self, kernel: &CubicSpline<T, D>, near: &[Near<T, D>]) {
        self.reserve_pairs(near.len());
        let (start, end) = (self.len, self.len + near.len());
        for (((j, w), g), (r, r2, nj)) in self.index[start..end]
            .iter_mut()
            .zip(&mut self.w[start..end])
            .zip(&mut self.grad[start..end])
            .zip(near)
        {
            *j = *nj;
            (*w, *g) = kernel.w_and_grad(r, *r2);
        }
        self.len = end;
        self.close_row();
    }

    /// Appends one row: the listed candidates `js` (positions `xs`) within `√r2max` of
    /// `xi`, with their kernel values, tested and evaluated several per instruction
    /// ([`lanes::Lanes::kernel_mask`]: the values [`CubicSpline::w_and_grad`] gives).
    ///
    /// The kernel is evaluated for every candidate, kept or not: three quarters of a
    /// Verlet list's candidates are kept, and evaluating them in lanes costs less than the
    /// test, a visit of the kept ones and a pass of the kernel over them. (The grid sweep
    /// keeps a sixth in 3D and a third in 2D, and does not gain from it.)
    #[inline]
    pub(super) fn push_listed_row(
        &mut self,
        spline: &lanes::SplineConstants<T>,
        r2max: T,
        xi: &Vector<T, D>,
        (js, xs): (&[u32], &[Vector<T, D>]),
        kernel: &mut lanes::KernelLanes<T, D>,
    ) {
        self.reserve_pairs(js.len());
        let x: [T; D] = std::array::from_fn(|a| xi[a]);
        let (start, end) = (self.len, self.len + js.len());
        let (index, w, grad) = (
            &mut self.index[start..end],
            &mut self.w[start..end],
            &mut self.grad[start..end],
        );
        let mut m = 0;
        for block in js.chunks(64) {
            let last = block.len() - 1;
            let coordinate = |a: usize, k: usize| xs[block[k.min(last)] as usize][a];
            let mut mask = T::kernel_mask(&x, block.len(), r2max, spline, kernel, coordinate);
            while mask != 0 {
                let k = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                index[m] = block[k];
                w[m] = kernel.w[k];
                grad[m] = Vector::from_fn(|a, _| kernel.grad[a][k]);
                m += 1;
            }
        }
        self.len = start + m;
        self.close_row();
    }

    #[inline]
    pub(super) fn row(&self, li: usize) -> PairSlice<'_, T, D> {
        let (a, b) = (self.offsets[li] as usize, self.offsets[li + 1] as usize);
        PairSlice {
            index: &self.index[a..b],
            w: &self.w[a..b],
            grad: &self.grad[a..b],
        }
    }

    /// Number of pairs in the block.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True if the block holds no pair.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

/// The neighbours of one particle: indices with their `W` and `∇_i W` (self excluded).
#[derive(Clone, Copy, Debug)]
pub struct PairSlice<'a, T: Real, const D: usize> {
    /// Neighbour indices.
    pub index: &'a [u32],
    /// Kernel values `W(x_i − x_j)`.
    pub w: &'a [T],
    /// Kernel gradients `∇_i W(x_i − x_j)`.
    pub grad: &'a [Vector<T, D>],
}

impl<T: Real, const D: usize> PairSlice<'_, T, D> {
    /// Iterates `(j, W_ij, ∇W_ij)`.
    #[inline]
    pub fn iter(&self) -> impl Iterator<Item = (usize, T, &Vector<T, D>)> + '_ {
        // The arrays sliced to the row's length, so that the compiler sees one length and
        // the loops over the row test one bound per pair.
        let n = self.index.len();
        self.index
            .iter()
            .zip(&self.w[..n])
            .zip(&self.grad[..n])
            .map(|((&j, &w), g)| (j as usize, w, g))
    }

    /// Number of neighbours.
    pub fn len(&self) -> usize {
        self.index.len()
    }

    /// True without neighbours.
    pub fn is_empty(&self) -> bool {
        self.index.is_empty()
    }
}

/// Fluid and boundary neighbours of one fluid particle.
#[derive(Clone, Copy, Debug)]
pub struct Neighbors<'a, T: Real, const D: usize> {
    /// Fluid neighbours `F(i)` (without `i`).
    pub fluid: PairSlice<'a, T, D>,
    /// Boundary neighbours `B(i)`.
    pub boundary: PairSlice<'a, T, D>,
    /// The domain's periodic axes, for pair separations.
    pub periodic: &'a Periodic<T, D>,
}

impl<T: Real, const D: usize> Neighbors<'_, T, D> {
    /// Separation `x_ij = x_i − x_j` of a pair, the nearest image across periodic seams.
    #[inline(always)]
    pub fn separation(&self, xi: &Vector<T, D>, xj: &Vector<T, D>) -> Vector<T, D> {
        self.periodic.image(xi - xj)
    }
}
