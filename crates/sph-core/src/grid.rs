//! Uniform cell grid with cell size equal to the kernel support, storing only non-empty
//! cells, ordered along a Z-order (Morton) curve.
//!
//! Points are sorted by the Morton key of their cell, so each cell is a contiguous range of
//! [`CellGrid::order`], and points in nearby cells sit close together in memory once the
//! particle arrays are permuted by that order (see [`crate::fluid::FluidParticles::reorder`]).

use crate::{to_f64, Real, Vector};
use rayon::prelude::*;
use rustc_hash::FxHashMap;

/// Bits per axis in the Morton key (2D: 31, 3D: 21); coordinates are offset to be non-negative.
const fn bits_per_axis(d: usize) -> u32 {
    if d <= 2 {
        31
    } else {
        21
    }
}

/// Morton (Z-order) key of an integer cell coordinate: the bits of the (offset, non-negative)
/// coordinates interleaved.
#[inline]
pub fn morton_key<const D: usize>(cell: [i64; D]) -> u64 {
    let bits = bits_per_axis(D);
    let offset = 1i64 << (bits - 1);
    let mask = (1u64 << bits) - 1;
    let mut key = 0u64;
    for (a, &c) in cell.iter().enumerate() {
        let u = ((c + offset) as u64) & mask;
        key |= if D <= 2 { spread2(u) } else { spread3(u) } << a;
    }
    key
}

/// Spreads the low 32 bits of `x` to the even bit positions.
#[inline]
fn spread2(mut x: u64) -> u64 {
    x &= 0xffff_ffff;
    x = (x | x << 16) & 0x0000_ffff_0000_ffff;
    x = (x | x << 8) & 0x00ff_00ff_00ff_00ff;
    x = (x | x << 4) & 0x0f0f_0f0f_0f0f_0f0f;
    x = (x | x << 2) & 0x3333_3333_3333_3333;
    (x | x << 1) & 0x5555_5555_5555_5555
}

/// Spreads the low 21 bits of `x` to every third bit position.
#[inline]
fn spread3(mut x: u64) -> u64 {
    x &= 0x1f_ffff;
    x = (x | x << 32) & 0x001f_0000_0000_ffff;
    x = (x | x << 16) & 0x001f_0000_ff00_00ff;
    x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
    x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
    (x | x << 2) & 0x1249_2492_4924_9249
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fast interleave agrees with the bit-by-bit definition.
    #[test]
    fn morton_matches_bitwise_definition() {
        fn slow<const D: usize>(cell: [i64; D]) -> u64 {
            let bits = bits_per_axis(D);
            let offset = 1i64 << (bits - 1);
            let mut key = 0u64;
            for b in 0..bits {
                for (a, &c) in cell.iter().enumerate() {
                    key |= ((((c + offset) as u64) >> b) & 1) << (b as usize * D + a);
                }
            }
            key
        }
        for c in [
            [0i64, 0],
            [1, 2],
            [-5, 7],
            [123456, -98765],
            [-(1 << 29), (1 << 29) - 1],
        ] {
            assert_eq!(morton_key(c), slow(c));
        }
        for c in [
            [0i64, 0, 0],
            [1, -2, 3],
            [-500, 7000, 12],
            [(1 << 19) - 1, -(1 << 19), 5],
        ] {
            assert_eq!(morton_key(c), slow(c));
        }
    }

    /// Both lookups, the dense table of a compact point set and the hash map of a scattered
    /// one, find exactly the non-empty cells.
    #[test]
    fn cell_lookup_finds_exactly_the_occupied_cells() {
        use crate::Vector;
        let compact: Vec<Vector<f64, 2>> = (0..200)
            .map(|k| {
                Vector::<f64, 2>::new((k % 20) as f64 * 0.37 - 1.1, (k / 20) as f64 * 0.53 - 2.0)
            })
            .collect();
        let mut scattered = compact.clone();
        scattered.push(Vector::<f64, 2>::new(1.0e6, -3.0e5));
        for (points, dense) in [(&compact, true), (&scattered, false)] {
            let mut grid = CellGrid::<2>::default();
            grid.rebuild(points, 0.5);
            assert_eq!(matches!(grid.lookup, CellLookup::Dense { .. }), dense);
            let occupied: std::collections::HashSet<[i64; 2]> =
                points.iter().map(|x| cell_coord(x, 2.0)).collect();
            for_each_coord([-8, -10], [20, 12], |c| {
                let found = grid.find(&c);
                assert_eq!(found.is_some(), occupied.contains(&c), "{c:?}");
                if let Some(k) = found {
                    assert_eq!(grid.cells[k as usize].coord, c);
                }
            });
            assert!(grid.find(&[2_000_000, -600_000]).is_some() != dense);
        }
    }

    /// Cells 2^21 apart in 3D share a Morton key; they stay separate cells, each holding
    /// only its own points. Points near ±1e300 neither overflow nor join a near cell.
    #[test]
    fn far_apart_cells_stay_apart() {
        use crate::Vector;
        let far = (1u64 << 21) as f64;
        let points = vec![
            Vector::<f64, 3>::new(0.5, 0.5, 0.5),
            Vector::<f64, 3>::new(0.5 + far, 0.5, 0.5),
            Vector::<f64, 3>::new(0.6, 0.5, 0.5),
            Vector::<f64, 3>::new(-1e300, 1e300, 0.5),
        ];
        assert_eq!(
            morton_key(cell_coord(&points[0], 1.0)),
            morton_key(cell_coord(&points[1], 1.0))
        );
        let mut grid = CellGrid::<3>::default();
        grid.rebuild(&points, 1.0);
        assert_eq!(grid.cells.len(), 3);
        let home = grid.find(&[0, 0, 0]).unwrap();
        let mut near: Vec<u32> = grid.points_in(home).to_vec();
        near.sort();
        assert_eq!(near, vec![0, 2]);
        let away = grid.find(&cell_coord(&points[1], 1.0)).unwrap();
        assert_eq!(grid.points_in(away), &[1]);
        let mut seen = Vec::new();
        grid.for_each_neighbor_cell(&cell_coord(&points[3], 1.0), |c| seen.push(c));
        assert_eq!(seen.len(), 1);
    }

    /// The truncating floor agrees with `f64::floor` on both sides of zero and at integers.
    #[test]
    fn floor_to_int_matches_floor() {
        for v in [
            0.0, -0.0, 0.5, -0.5, 1.0, -1.0, 2.999, -2.999, 1e-300, -1e-300, 123456.0, -123456.0,
            -3.0000001,
        ] {
            assert_eq!(floor_to_int(v), v.floor() as i64, "{v}");
        }
    }
}

/// One non-empty cell: its integer coordinate and its range in [`CellGrid::order`].
#[derive(Clone, Copy, Debug)]
pub struct Cell<const D: usize> {
    /// Integer cell coordinate.
    pub coord: [i64; D],
    /// First index into `order`.
    pub start: u32,
    /// One past the last index into `order`.
    pub end: u32,
}

/// Sparse uniform grid over a point set.
#[derive(Clone, Debug, Default)]
pub struct CellGrid<const D: usize> {
    /// Point indices sorted by cell Morton key.
    pub order: Vec<u32>,
    /// Non-empty cells, in Morton order.
    pub cells: Vec<Cell<D>>,
    /// Cell index of each point (by point index).
    pub cell_of: Vec<u32>,
    lookup: CellLookup<D>,
    keys: Vec<(u64, u32)>,
    cell_size: f64,
}

/// Finds a non-empty cell by its coordinate: a dense table over the cells' bounding box
/// when that box is not much larger than the cells (a tank's fluid, its walls), a hash map
/// otherwise (a few particles far apart). A dense lookup is an index computation; the hash
/// map's was a third of the time the grid sweep spent outside the pairs.
#[derive(Clone, Debug)]
enum CellLookup<const D: usize> {
    /// Cell indices (or `u32::MAX`) over the box `origin .. origin + dims`, first axis fastest.
    Dense {
        origin: [i64; D],
        dims: [i64; D],
        slots: Vec<u32>,
    },
    Hashed(FxHashMap<[i64; D], u32>),
}

impl<const D: usize> Default for CellLookup<D> {
    fn default() -> Self {
        CellLookup::Hashed(FxHashMap::default())
    }
}

/// A dense table is used up to this many slots per non-empty cell, or up to
/// [`DENSE_SLOTS`] slots (1 MiB) whatever the cell count.
const DENSE_SLOTS_PER_CELL: usize = 16;
const DENSE_SLOTS: usize = 1 << 18;
const EMPTY: u32 = u32::MAX;

impl<const D: usize> CellLookup<D> {
    /// Indexes `cells` (their position in the slice is their index), reusing allocations.
    fn index(&mut self, cells: &[Cell<D>]) {
        let (mut lo, mut hi) = ([i64::MAX; D], [i64::MIN; D]);
        for c in cells {
            for a in 0..D {
                lo[a] = lo[a].min(c.coord[a]);
                hi[a] = hi[a].max(c.coord[a]);
            }
        }
        let dims: [i64; D] =
            std::array::from_fn(|a| hi[a].saturating_sub(lo[a]).saturating_add(1).max(0));
        let volume = dims
            .iter()
            .try_fold(1usize, |v, &n| v.checked_mul(usize::try_from(n).ok()?));
        let limit = (DENSE_SLOTS_PER_CELL * cells.len()).max(DENSE_SLOTS);
        match volume {
            Some(volume) if volume <= limit => {
                let mut slots = match std::mem::take(self) {
                    CellLookup::Dense { slots, .. } => slots,
                    CellLookup::Hashed(_) => Vec::new(),
                };
                slots.clear();
                slots.resize(volume, EMPTY);
                for (k, c) in cells.iter().enumerate() {
                    slots[dense_slot(&lo, &dims, &c.coord).expect("inside the box")] = k as u32;
                }
                *self = CellLookup::Dense {
                    origin: lo,
                    dims,
                    slots,
                };
            }
            _ => {
                let mut map = match std::mem::take(self) {
                    CellLookup::Hashed(map) => map,
                    CellLookup::Dense { .. } => FxHashMap::default(),
                };
                map.clear();
                map.extend(cells.iter().enumerate().map(|(k, c)| (c.coord, k as u32)));
                *self = CellLookup::Hashed(map);
            }
        }
    }

    #[inline]
    fn find(&self, coord: &[i64; D]) -> Option<u32> {
        match self {
            CellLookup::Dense {
                origin,
                dims,
                slots,
            } => {
                let k = dense_slot(origin, dims, coord)?;
                Some(slots[k]).filter(|&c| c != EMPTY)
            }
            CellLookup::Hashed(map) => map.get(coord).copied(),
        }
    }
}

/// Slot of `coord` in a dense table over `origin .. origin + dims`, if inside.
#[inline]
fn dense_slot<const D: usize>(
    origin: &[i64; D],
    dims: &[i64; D],
    coord: &[i64; D],
) -> Option<usize> {
    let mut k = 0usize;
    for a in (0..D).rev() {
        let u = coord[a].checked_sub(origin[a])?;
        if !(0..dims[a]).contains(&u) {
            return None;
        }
        k = k * dims[a] as usize + u as usize;
    }
    Some(k)
}

/// Calls `f` with every integer coordinate in the box `[first, last]` (inclusive), first
/// axis fastest.
pub fn for_each_coord<const D: usize>(
    first: [i64; D],
    last: [i64; D],
    mut f: impl FnMut([i64; D]),
) {
    if (0..D).any(|k| last[k] < first[k]) {
        return;
    }
    let mut c = first;
    loop {
        f(c);
        let mut k = 0;
        while k < D {
            c[k] += 1;
            if c[k] <= last[k] {
                break;
            }
            c[k] = first[k];
            k += 1;
        }
        if k == D {
            return;
        }
    }
}

/// Integer cell of a point for a given cell size.
#[inline]
pub fn cell_coord<T: Real, const D: usize>(x: &Vector<T, D>, inv_cell: f64) -> [i64; D] {
    std::array::from_fn(|a| floor_to_int(to_f64(x[a]) * inv_cell))
}

/// `⌊v⌋` as an integer, by truncation and a correction below zero: `f64::floor` is a
/// library call on baseline x86-64 (no SSE4.1 rounding instruction), made for every
/// particle at every grid rebuild.
///
/// Coordinates are clamped to `±COORD_LIMIT` first, so that a point at 1e300 (or a cell
/// index near `i64::MAX`) cannot overflow the neighbour-cell arithmetic: far points share
/// a clamped cell, and the pair distance tests keep them apart.
#[inline(always)]
fn floor_to_int(v: f64) -> i64 {
    let v = v.clamp(-COORD_LIMIT, COORD_LIMIT);
    let t = v as i64;
    t - ((t as f64) > v) as i64
}

/// Largest cell coordinate magnitude (2^60): far from `i64`'s range, so offsets of a few
/// cells never overflow.
const COORD_LIMIT: f64 = (1u64 << 60) as f64;

impl<const D: usize> CellGrid<D> {
    /// Cell size the grid was last built with.
    pub fn cell_size(&self) -> f64 {
        self.cell_size
    }

    /// Rebuilds the grid over `points` with cells of edge `cell_size`, reusing allocations.
    pub fn rebuild<T: Real>(&mut self, points: &[Vector<T, D>], cell_size: f64) {
        self.cell_size = cell_size;
        let inv = 1.0 / cell_size;
        // The Morton key holds `bits_per_axis` bits per axis: cells further apart than that
        // share keys. Such point sets (far apart beyond 2^21 cells in 3D, which no tank
        // reaches) are grouped by their exact coordinates instead, in lexicographic order.
        // Whether any coordinate leaves the key's range is noted in the key pass itself.
        let half = 1i64 << (bits_per_axis(D) - 1);
        let out_of_range = std::sync::atomic::AtomicBool::new(false);
        self.keys.clear();
        self.keys
            .par_extend(points.par_iter().enumerate().map(|(i, x)| {
                let c = cell_coord(x, inv);
                if c.iter().any(|c| !(-half..half).contains(c)) {
                    out_of_range.store(true, std::sync::atomic::Ordering::Relaxed);
                }
                (morton_key(c), i as u32)
            }));
        self.keys.par_sort_unstable();
        if out_of_range.into_inner() {
            let mut by_coord: Vec<([i64; D], u32)> = points
                .par_iter()
                .enumerate()
                .map(|(i, x)| (cell_coord(x, inv), i as u32))
                .collect();
            by_coord.par_sort_unstable();
            // Rank of each distinct coordinate as its key: keys are then injective.
            let mut rank = 0u64;
            self.keys.clear();
            for (k, (c, i)) in by_coord.iter().enumerate() {
                if k > 0 && by_coord[k - 1].0 != *c {
                    rank += 1;
                }
                self.keys.push((rank, *i));
            }
        }
        self.order.clear();
        self.order.extend(self.keys.iter().map(|k| k.1));
        self.cells.clear();
        self.cell_of.resize(points.len(), 0);
        let mut start = 0usize;
        while start < self.keys.len() {
            let key = self.keys[start].0;
            let mut end = start + 1;
            while end < self.keys.len() && self.keys[end].0 == key {
                end += 1;
            }
            let coord = cell_coord(&points[self.keys[start].1 as usize], inv);
            let c = self.cells.len() as u32;
            self.cells.push(Cell {
                coord,
                start: start as u32,
                end: end as u32,
            });
            for k in &self.keys[start..end] {
                self.cell_of[k.1 as usize] = c;
            }
            start = end;
        }
        self.lookup.index(&self.cells);
    }

    /// Index of the non-empty cell at `coord`, if any.
    #[inline]
    pub fn find(&self, coord: &[i64; D]) -> Option<u32> {
        self.lookup.find(coord)
    }

    /// Calls `f` with every non-empty cell of this grid in the 3^D block around `coord`.
    #[inline]
    pub fn for_each_neighbor_cell(&self, coord: &[i64; D], mut f: impl FnMut(u32)) {
        let n = 3usize.pow(D as u32);
        for k in 0..n {
            let mut c = *coord;
            let mut r = k;
            for a in c.iter_mut() {
                *a += (r % 3) as i64 - 1;
                r /= 3;
            }
            if let Some(ci) = self.find(&c) {
                f(ci);
            }
        }
    }

    /// Calls `f` with every point index in the cells overlapping the box `[lo, hi]`
    /// (a superset of the points inside it; callers test distances).
    pub fn for_each_point_near_box<T: Real>(
        &self,
        lo: &Vector<T, D>,
        hi: &Vector<T, D>,
        mut f: impl FnMut(u32),
    ) {
        if self.cells.is_empty() {
            return;
        }
        let inv = 1.0 / self.cell_size;
        let (a, b) = (cell_coord(lo, inv), cell_coord(hi, inv));
        let span: f64 = (0..D).map(|k| (b[k] - a[k] + 1).max(0) as f64).product();
        let in_range = |c: &[i64; D]| (0..D).all(|k| c[k] >= a[k] && c[k] <= b[k]);
        if span > self.cells.len() as f64 {
            // A box larger than the occupied grid: scan the non-empty cells instead.
            for (ci, cell) in self.cells.iter().enumerate() {
                if in_range(&cell.coord) {
                    self.points_in(ci as u32).iter().for_each(|&p| f(p));
                }
            }
            return;
        }
        for_each_coord(a, b, |c| {
            if let Some(ci) = self.find(&c) {
                self.points_in(ci).iter().for_each(|&p| f(p));
            }
        });
    }

    /// Point indices in cell `c`.
    #[inline]
    pub fn points_in(&self, c: u32) -> &[u32] {
        let cell = &self.cells[c as usize];
        &self.order[cell.start as usize..cell.end as usize]
    }
}
