//! The search's distance tests: which candidates lie within the support, tested several
//! at a time into bit masks ([`crate::lanes`]), and which neighbour cells a particle can
//! reach at all.

use super::NONE;
use crate::{Real, Vector};

/// A neighbour `j` at separation `r = x_i − x_j` with `|r|²`.
pub(super) type Near<T, const D: usize> = (Vector<T, D>, T, u32);

/// Grows `near` to hold `n` candidates. Grown, never shrunk: a shorter list leaves the
/// slots beyond it as they are.
#[inline]
pub(super) fn make_room<T: Real, const D: usize>(near: &mut Vec<Near<T, D>>, n: usize) {
    if near.len() < n {
        near.resize(n, (Vector::zeros(), T::zero(), 0));
    }
}

/// Appends to `near`, after its first `m` entries, the candidates `start + k` marked by bit
/// `k` of `mask`, except one with `id = skip` (the particle itself), as `(r, |r|², id)`
/// with `r = separation(start + k)`, in the candidates' order, and returns the new length.
///
/// The tests that set the mask are independent of each other, with no store between
/// them; only the kept candidates are visited here, their separations computed again (the
/// same operations, so the same values): between a third (grid sweep) and three quarters
/// (Verlet lists across periodic seams) of the candidates pass, in no order a branch
/// predictor could learn, so neither a branch per candidate nor a store of every candidate
/// (a selection advancing the write position) is paid. Against that selection, a step of
/// the 20k dam break takes 12-14% less under DFSPH and 10% less under WCSPH (alternating
/// one-thread runs, docs/results.md).
#[inline(always)]
pub(super) fn push_marked<T: Real, const D: usize>(
    near: &mut [Near<T, D>],
    mut m: usize,
    mut mask: u64,
    start: usize,
    skip: u32,
    separation: impl Fn(usize) -> Vector<T, D>,
    id: impl Fn(usize) -> u32,
) -> usize {
    while mask != 0 {
        let k = start + mask.trailing_zeros() as usize;
        mask &= mask - 1;
        if id(k) == skip {
            continue;
        }
        let r = separation(k);
        near[m] = (r, r.norm_squared(), id(k));
        m += 1;
    }
    m
}

/// Writes to the front of `near` the candidates `k < n` whose separation
/// `r = separation(k)` has `|r|² < r2max`, as `(r, |r|², id(k))` in the candidates' order,
/// and returns their number; `near` must have room for `n` entries. The candidates are
/// tested one by one, 64 at a time, into a bit mask ([`push_marked`]).
#[inline(always)]
pub(super) fn select_within<T: Real, const D: usize>(
    near: &mut [Near<T, D>],
    n: usize,
    r2max: T,
    separation: impl Fn(usize) -> Vector<T, D>,
    id: impl Fn(usize) -> u32,
) -> usize {
    let mut m = 0;
    for start in (0..n).step_by(64) {
        let end = (start + 64).min(n);
        let mut mask = 0u64;
        for k in start..end {
            mask |= ((separation(k).norm_squared() < r2max) as u64) << (k - start);
        }
        m = push_marked(near, m, mask, start, NONE, &separation, &id);
    }
    m
}

/// Appends to `near`, after its first `m` entries, the candidates `a..b` of a gathered cell
/// neighbourhood (positions by axis in `axes`, indices in `ids`) that lie within `√r2max`
/// of `xi`, except `skip` (the particle itself), as `(r, |r|², j)` in the candidates' order,
/// and returns the new length. `near` must have room for `m + b − a` entries and every
/// `axes[a]` [`lanes::PAD`] entries past `b`.
///
/// Up to 64 candidates at a time are tested into a bit mask by [`lanes::Lanes::within_mask`]
/// (several per instruction), then the kept ones are visited ([`push_marked`]): a third of
/// the candidates pass in 2D, a sixth in 3D.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn select_gathered<T: Real, const D: usize>(
    near: &mut [Near<T, D>],
    mut m: usize,
    xi: &Vector<T, D>,
    axes: &[Vec<T>; D],
    ids: &[u32],
    (a, b): (usize, usize),
    r2max: T,
    skip: u32,
) -> usize {
    let x: [T; D] = std::array::from_fn(|c| xi[c]);
    let separation = |k: usize| Vector::<T, D>::from_fn(|c, _| xi[c] - axes[c][k]);
    let mut start = a;
    while start < b {
        let n = (b - start).min(64);
        let mask = T::within_mask(&x, std::array::from_fn(|c| &axes[c][start..]), n, r2max);
        m = push_marked(near, m, mask, start, skip, separation, |k| ids[k]);
        start += n;
    }
    m
}

/// Squared distances, per axis, from `x` to the three cells of its own cell's row along
/// that axis: `out[a][o]` for the cell `o − 1` cells along axis `a`, whose lowest corner is
/// `lo[a][o]` (edge `edge`). A neighbour cell at offsets `o` lies farther than `√r2max`
/// from `x` when `Σ_a out[a][o_a] ≥ r2max`: none of its points can be a neighbour. The
/// boxes are widened by a ten-thousandth of their edge, so that the rounding of `lo`
/// (computed from the cells' integer coordinates, in `T`) never culls a point the grid put
/// inside its cell.
#[inline(always)]
pub(super) fn axis_distances<T: Real, const D: usize>(
    x: &Vector<T, D>,
    lo: &[[T; 3]; D],
    edge: T,
) -> [[T; 3]; D] {
    let margin = edge * crate::real::<T>(1e-4);
    std::array::from_fn(|a| {
        std::array::from_fn(|o| {
            let below = lo[a][o] - margin - x[a];
            let above = x[a] - (lo[a][o] + edge + margin);
            let e = below.max(above).max(T::zero());
            e * e
        })
    })
}

/// Whether the grid sweep skips, particle by particle, the neighbour cells beyond the
/// support: in 3D a particle reaches about 21 of its 27 cells (the 8 corners with
/// probability π/6, the 12 edges with π/4), so the test saves a quarter of the candidates;
/// in 2D it would skip 0.9 of 9 cells, less than the tests cost.
pub(super) const fn culls_cells(d: usize) -> bool {
    d >= 3
}
