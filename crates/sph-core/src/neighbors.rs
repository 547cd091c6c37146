//! Neighbour search: fluid-fluid and fluid-boundary pairs in one sweep over a uniform grid
//! (cell size = kernel support), with the kernel value `W_ij` and gradient `∇W_ij` of every
//! pair computed once per step and reused by every pass (density, pressure iterations,
//! viscosity, boundary reactions).
//!
//! In 3D the sweep skips, particle by particle, the neighbour cells whose box lies beyond
//! the support (a quarter of the 27 cells on average), and tests the candidates of the
//! kept cells that lie one after another in the gathered list as one span. The sweep
//! gathers a cell's candidates by axis, so that their distance tests run several per
//! instruction ([`crate::lanes`]).
//!
//! Pairs are stored per chunk of [`CHUNK`] consecutive fluid particles, so each rayon task
//! fills and later reads its own block without synchronisation or per-pair allocation.
//! The boundary grid is rebuilt only when a boundary set moved: static walls are indexed once.

mod pairs;
mod select;
#[cfg(test)]
pub(crate) mod tests;

pub use pairs::{Neighbors, PairBlock, PairSlice};
use select::{axis_distances, culls_cells, make_room, select_gathered, select_within, Near};

use crate::grid::CellGrid;
use crate::kernel::CubicSpline;
use crate::lanes;
use crate::periodic::Periodic;
use crate::{Real, Vector};
use rayon::prelude::*;

/// Fluid particles per pair block (one rayon task). Blocks of 2048 left a 10k scene five
/// tasks for two threads and measured 10-25% slower per step than 512 from 10k to 100k
/// particles (criterion, 2 threads), the same at 1M; 256 was slower again in 3D.
pub const CHUNK: usize = 512;
const NONE: u32 = u32::MAX;

/// Candidate lists (Verlet lists) of a block: indices within `support + skin`.
#[derive(Clone, Debug, Default)]
struct CandidateBlock {
    offsets: Vec<u32>,
    index: Vec<u32>,
}

impl CandidateBlock {
    fn clear(&mut self) {
        self.offsets.clear();
        self.offsets.push(0);
        self.index.clear();
    }

    fn close_row(&mut self) {
        self.offsets.push(self.index.len() as u32);
    }

    fn row(&self, li: usize) -> &[u32] {
        &self.index[self.offsets[li] as usize..self.offsets[li + 1] as usize]
    }
}

#[derive(Clone, Debug, Default)]
struct Chunk<T: Real, const D: usize> {
    fluid: PairBlock<T, D>,
    boundary: PairBlock<T, D>,
    fluid_candidates: CandidateBlock,
    boundary_candidates: CandidateBlock,
}

/// Grids over fluid and boundary particles and the pair lists of the current step.
#[derive(Clone, Debug, Default)]
pub struct NeighborSearch<T: Real, const D: usize> {
    /// Grid over fluid particles, rebuilt every step.
    pub fluid_grid: CellGrid<D>,
    /// Grid over boundary particles, rebuilt only when boundaries moved.
    boundary_grid: CellGrid<D>,
    fluid_cell_nbrs: Vec<u32>,
    boundary_cell_nbrs: Vec<u32>,
    chunks: Vec<Chunk<T, D>>,
    n_fluid: usize,
    /// Fluid positions when the candidate lists were built.
    built_at: Vec<Vector<T, D>>,
    /// Boundary positions when the boundary grid was built.
    boundary_built_at: Vec<Vector<T, D>>,
    /// Lists must be rebuilt whatever the displacements (new boundary index).
    lists_stale: bool,
    /// Some boundary set moved since the boundary grid was built.
    boundary_moving: bool,
    periodic: Periodic<T, D>,
}

impl<T: Real, const D: usize> NeighborSearch<T, D> {
    const STENCIL: usize = if D == 2 { 9 } else { 27 };

    /// Indexes the boundary particles at positions `boundary` (once for static walls; moving
    /// sets are re-indexed by [`Self::update`] when they moved far enough).
    pub fn index_boundary(
        &mut self,
        boundary: &[Vector<T, D>],
        kernel: &CubicSpline<T, D>,
        skin: T,
    ) {
        self.boundary_grid
            .rebuild(boundary, crate::to_f64(kernel.support() + skin));
        self.boundary_built_at.clear();
        self.boundary_built_at.extend_from_slice(boundary);
        self.lists_stale = true;
        self.boundary_moving = false;
    }

    /// Makes the search wrap around the periodic axes of `periodic` (the default wraps
    /// none); the next [`Self::update`] rebuilds its lists.
    pub fn set_periodic(&mut self, periodic: Periodic<T, D>) {
        self.periodic = periodic;
        self.lists_stale = true;
    }

    /// The periodic axes the search wraps around.
    pub fn periodic(&self) -> &Periodic<T, D> {
        &self.periodic
    }

    /// Forces the next [`Self::update`] to rebuild the candidate lists.
    pub fn invalidate(&mut self) {
        self.lists_stale = true;
    }

    /// Notes that boundary particles moved (a rigid body's set was repositioned). The grid
    /// and lists are rebuilt once some boundary particle moved more than `skin/2`.
    pub fn boundary_moved(&mut self) {
        self.boundary_moving = true;
    }

    /// True when the candidate lists must be rebuilt before the next [`Self::update`]: no
    /// lists yet, or some fluid or boundary particle moved more than `skin/2` since they
    /// were built (two particles closing in then still cannot have crossed the skin).
    pub fn rebuild_due(&self, x: &[Vector<T, D>], xb: &[Vector<T, D>], skin: T) -> bool {
        if self.lists_stale || self.built_at.len() != x.len() || skin <= T::zero() {
            return true;
        }
        let limit = skin * skin * crate::real::<T>(0.25);
        let p = &self.periodic;
        let moved = |now: &[Vector<T, D>], then: &[Vector<T, D>]| {
            now.par_iter()
                .zip(then.par_iter())
                .any(|(a, b)| p.image(a - b).norm_squared() > limit)
        };
        moved(x, &self.built_at) || (self.boundary_moving && moved(xb, &self.boundary_built_at))
    }

    /// The grid over boundary particles. After [`Self::update`] it indexes positions within
    /// `skin/2` of the current ones and its cells are `support + skin` wide, so a 3^D cell
    /// query around a current position finds every boundary particle within the support.
    pub fn boundary_grid(&self) -> &CellGrid<D> {
        &self.boundary_grid
    }

    /// Finds the pairs of this step for fluid positions `x` and boundary positions `xb`
    /// (those last passed to [`Self::index_boundary`]). Candidate lists within
    /// `support + skin` are rebuilt when [`Self::rebuild_due`]; between rebuilds only the
    /// listed candidates are tested, so a step costs about the neighbours found, not the
    /// 3^D cells around each particle.
    ///
    /// Without a skin the lists would serve one step only, so the grid sweep evaluates the
    /// pairs itself and keeps no candidate lists.
    pub fn update(
        &mut self,
        x: &[Vector<T, D>],
        xb: &[Vector<T, D>],
        kernel: &CubicSpline<T, D>,
        skin: T,
    ) {
        if self.rebuild_due(x, xb, skin) {
            if self.boundary_moving {
                self.index_boundary(xb, kernel, skin);
            }
            if skin <= T::zero() {
                self.sweep(x, xb, kernel.support(), Some(kernel));
                self.lists_stale = true;
                return;
            }
            self.sweep(x, xb, kernel.support() + skin, None);
            self.built_at.clear();
            self.built_at.extend_from_slice(x);
            self.lists_stale = false;
        }
        let r2max = kernel.support_sq();
        let spline = kernel.lane_constants();
        let periodic = &self.periodic;
        // Tests the listed candidates `js` (positions `xs`) of a particle at `xi` and
        // appends its pairs with their kernel values as one row of `out`: in lanes, or
        // across periodic seams one by one (each separation its nearest image).
        let row = |xi: &Vector<T, D>,
                   js: &[u32],
                   xs: &[Vector<T, D>],
                   near: &mut Vec<Near<T, D>>,
                   scratch: &mut lanes::KernelLanes<T, D>,
                   out: &mut PairBlock<T, D>| {
            if !periodic.is_periodic() {
                out.push_listed_row(&spline, r2max, xi, (js, xs), scratch);
                return;
            }
            make_room(near, js.len());
            let separation = |k: usize| periodic.image(xi - xs[js[k] as usize]);
            let m = select_within(near, js.len(), r2max, separation, |k| js[k]);
            out.push_row(kernel, &near[..m]);
        };
        self.chunks.par_iter_mut().enumerate().for_each(|(ci, ch)| {
            ch.fluid.clear();
            ch.boundary.clear();
            let mut near = Vec::new();
            let mut scratch = lanes::KernelLanes::default();
            let end = ((ci + 1) * CHUNK).min(x.len());
            for (li, i) in (ci * CHUNK..end).enumerate() {
                let (fluid, boundary) = (&ch.fluid_candidates, &ch.boundary_candidates);
                let (near, scratch) = (&mut near, &mut scratch);
                row(&x[i], fluid.row(li), x, near, scratch, &mut ch.fluid);
                row(&x[i], boundary.row(li), xb, near, scratch, &mut ch.boundary);
            }
        });
    }

    /// Rebuilds the fluid grid (cells `radius` wide) and finds every particle's neighbours
    /// within `radius`, fluid (self excluded) and boundary: as candidate lists, or, given
    /// the `kernel` (`radius` its support), as this step's pairs.
    fn sweep(
        &mut self,
        x: &[Vector<T, D>],
        xb: &[Vector<T, D>],
        radius: T,
        kernel: Option<&CubicSpline<T, D>>,
    ) {
        let cell = crate::to_f64(radius);
        self.fluid_grid.rebuild(x, cell);
        self.n_fluid = x.len();
        let s = Self::STENCIL;
        let (fg, bg) = (&self.fluid_grid, &self.boundary_grid);
        self.fluid_cell_nbrs.resize(fg.cells.len() * s, NONE);
        self.boundary_cell_nbrs.resize(fg.cells.len() * s, NONE);
        self.fluid_cell_nbrs
            .par_chunks_mut(s)
            .zip(self.boundary_cell_nbrs.par_chunks_mut(s))
            .zip(fg.cells.par_iter())
            .for_each(|((fnb, bnb), c)| {
                fnb.fill(NONE);
                bnb.fill(NONE);
                let mut k = 0;
                fg.for_each_neighbor_cell(&c.coord, |n| {
                    fnb[k] = n;
                    k += 1;
                });
                let mut k = 0;
                bg.for_each_neighbor_cell(&c.coord, |n| {
                    bnb[k] = n;
                    k += 1;
                });
            });

        let n_chunks = x.len().div_ceil(CHUNK);
        self.chunks.resize_with(n_chunks, Default::default);
        let (fcn, bcn) = (&self.fluid_cell_nbrs, &self.boundary_cell_nbrs);
        let r2max = radius * radius;
        let periodic = &self.periodic;
        // Points of `grid` at `xs` that may lie within `radius` of the box `[lo, hi]` across
        // a periodic seam, at their image positions `x_j + s`.
        let images = |grid: &CellGrid<D>,
                      xs: &[Vector<T, D>],
                      lo: &Vector<T, D>,
                      hi: &Vector<T, D>,
                      f: &mut dyn FnMut(Vector<T, D>, u32)| {
            periodic.for_each_shift(lo, hi, radius, |s| {
                let (qlo, qhi) = (
                    lo - s - Vector::repeat(radius),
                    hi - s + Vector::repeat(radius),
                );
                grid.for_each_point_near_box(&qlo, &qhi, |j| f(xs[j as usize] + s, j));
            });
        };
        // Keeps a neighbour `j` at separation `r` (`r2 = |r|²` within `radius`).
        let keep = |candidates: &mut CandidateBlock,
                    pairs: &mut PairBlock<T, D>,
                    j: u32,
                    r: Vector<T, D>,
                    r2: T| match kernel {
            Some(k) => {
                let (w, g) = k.w_and_grad(&r, r2);
                pairs.push(j, w, g);
            }
            None => candidates.index.push(j),
        };
        let close_rows = |candidates: &mut CandidateBlock, pairs: &mut PairBlock<T, D>| match kernel
        {
            Some(_) => pairs.close_row(),
            None => candidates.close_row(),
        };
        self.chunks.par_iter_mut().enumerate().for_each(|(ci, ch)| {
            ch.fluid_candidates.clear();
            ch.boundary_candidates.clear();
            ch.fluid.clear();
            ch.boundary.clear();
            // Candidates of the current cell, gathered once and shared by the particles of
            // that cell (consecutive after Z-order reordering).
            // Their positions are kept by axis (`cand_x[a]`), for the tests in lanes.
            let mut cand_x: [Vec<T>; D] = std::array::from_fn(|_| Vec::new());
            let (mut cand_j, mut cand_cell) = (Vec::new(), u32::MAX);
            // Per neighbour cell, where cells are culled: its candidates' range in `cand_x`
            // and its offsets from the current cell, `0..3` per axis for `−1..=1` (`None`
            // for the own cell and the periodic images, which are always tested).
            let mut ranges: Vec<(usize, usize, Option<[usize; D]>)> = Vec::new();
            let edge = crate::real::<T>(cell);
            // The coordinate of the cells' faces at integer cell coordinate `k`.
            let face = |k: i64| crate::real::<T>(k as f64 * cell);
            let corner = |coord: &[i64; D]| Vector::<T, D>::from_fn(|a, _| face(coord[a]));
            // The lowest corners of the current cell's rows of three cells, per axis.
            let mut row_corners = [[T::zero(); 3]; D];
            let mut near = Vec::new();
            let end = ((ci + 1) * CHUNK).min(x.len());
            for i in ci * CHUNK..end {
                let xi = x[i];
                let c = fg.cell_of[i];
                if c != cand_cell {
                    cand_cell = c;
                    cand_x.iter_mut().for_each(Vec::clear);
                    cand_j.clear();
                    ranges.clear();
                    let c = c as usize;
                    let own = fg.cells[c].coord;
                    if culls_cells(D) {
                        for (a, row) in row_corners.iter_mut().enumerate() {
                            for (o, lo) in row.iter_mut().enumerate() {
                                *lo = face(own[a] + o as i64 - 1);
                            }
                        }
                    }
                    for &nc in fcn[c * s..(c + 1) * s].iter().take_while(|&&n| n != NONE) {
                        let start = cand_j.len();
                        cand_j.extend_from_slice(fg.points_in(nc));
                        if culls_cells(D) {
                            // The particle's own cell is never culled (a point clamped to
                            // the grid's range lies outside its cell's box).
                            let theirs = fg.cells[nc as usize].coord;
                            let offsets = (nc as usize != c).then(|| {
                                std::array::from_fn(|a| (theirs[a] - own[a] + 1) as usize)
                            });
                            ranges.push((start, cand_j.len(), offsets));
                        }
                    }
                    // One pass over the candidates, writing every axis.
                    for axis in cand_x.iter_mut() {
                        axis.resize(cand_j.len(), T::zero());
                    }
                    for (k, &j) in cand_j.iter().enumerate() {
                        let p = &x[j as usize];
                        for (a, axis) in cand_x.iter_mut().enumerate() {
                            axis[k] = p[a];
                        }
                    }
                    if periodic.is_periodic() {
                        let lo = corner(&fg.cells[c].coord);
                        let hi = lo.add_scalar(radius);
                        let start = cand_j.len();
                        images(fg, x, &lo, &hi, &mut |xj, j| {
                            for (axis, v) in cand_x.iter_mut().zip(xj.iter()) {
                                axis.push(*v);
                            }
                            cand_j.push(j);
                        });
                        if culls_cells(D) {
                            ranges.push((start, cand_j.len(), None));
                        }
                    }
                    for axis in cand_x.iter_mut() {
                        axis.extend([T::zero(); lanes::PAD]);
                    }
                }
                // About a third of the candidates lie within `radius` (2D).
                let m = if culls_cells(D) {
                    make_room(&mut near, cand_j.len());
                    let mut m = 0;
                    let reach = axis_distances(&xi, &row_corners, edge);
                    let out_of_reach = |o: &[usize; D]| {
                        let mut d2 = reach[0][o[0]];
                        for k in 1..D {
                            d2 += reach[k][o[k]];
                        }
                        d2 >= r2max
                    };
                    // Tests the candidates `a..b` of `cand_x`.
                    let mut test = |m: usize, a: usize, b: usize| {
                        select_gathered(
                            &mut near,
                            m,
                            &xi,
                            &cand_x,
                            &cand_j,
                            (a, b),
                            r2max,
                            i as u32,
                        )
                    };
                    // Kept cells that follow each other in `cand_x` are tested as one span
                    // (the same candidates in the same order, in fewer, fuller blocks).
                    let mut span = (0, 0);
                    for (a, b, offsets) in &ranges {
                        if offsets.as_ref().is_some_and(out_of_reach) {
                            continue;
                        }
                        if *a != span.1 {
                            m = test(m, span.0, span.1);
                            span.0 = *a;
                        }
                        span.1 = *b;
                    }
                    test(m, span.0, span.1)
                } else {
                    make_room(&mut near, cand_j.len());
                    let all = (0, cand_j.len());
                    select_gathered(&mut near, 0, &xi, &cand_x, &cand_j, all, r2max, i as u32)
                };
                match kernel {
                    Some(k) => ch.fluid.push_row(k, &near[..m]),
                    None => {
                        ch.fluid_candidates
                            .index
                            .extend(near[..m].iter().map(|p| p.2));
                        ch.fluid_candidates.close_row();
                    }
                }
                let c = c as usize;
                for &nc in bcn[c * s..(c + 1) * s].iter().take_while(|&&n| n != NONE) {
                    for &b in bg.points_in(nc) {
                        let r = xi - xb[b as usize];
                        let r2 = r.norm_squared();
                        if r2 < r2max {
                            keep(&mut ch.boundary_candidates, &mut ch.boundary, b, r, r2);
                        }
                    }
                }
                if periodic.is_periodic() {
                    images(bg, xb, &xi, &xi, &mut |xj, b| {
                        let r = xi - xj;
                        let r2 = r.norm_squared();
                        if r2 < r2max {
                            keep(&mut ch.boundary_candidates, &mut ch.boundary, b, r, r2);
                        }
                    });
                }
                close_rows(&mut ch.boundary_candidates, &mut ch.boundary);
            }
        });
    }

    /// Neighbours of fluid particle `i`.
    #[inline]
    pub fn of(&self, i: usize) -> Neighbors<'_, T, D> {
        let ch = &self.chunks[i / CHUNK];
        let li = i % CHUNK;
        Neighbors {
            fluid: ch.fluid.row(li),
            boundary: ch.boundary.row(li),
            periodic: &self.periodic,
        }
    }

    /// Fills `out[i] = f(i, neighbours of i)` for every fluid particle, in parallel.
    pub fn par_map<R: Send>(
        &self,
        out: &mut [R],
        f: impl Fn(usize, Neighbors<'_, T, D>) -> R + Sync,
    ) {
        out.par_chunks_mut(CHUNK)
            .zip(self.chunks.par_iter())
            .enumerate()
            .for_each(|(ci, (o, ch))| {
                for (li, oi) in o.iter_mut().enumerate() {
                    *oi = f(
                        ci * CHUNK + li,
                        Neighbors {
                            fluid: ch.fluid.row(li),
                            boundary: ch.boundary.row(li),
                            periodic: &self.periodic,
                        },
                    );
                }
            });
    }

    /// Number of fluid-fluid pairs (ordered: each unordered pair counts twice, as each
    /// particle evaluates it), excluding self-pairs.
    pub fn fluid_fluid_pairs(&self) -> usize {
        self.chunks.iter().map(|c| c.fluid.len()).sum()
    }

    /// Number of fluid-boundary pairs.
    pub fn fluid_boundary_pairs(&self) -> usize {
        self.chunks.iter().map(|c| c.boundary.len()).sum()
    }

    /// Calls `f(i, b, W_ib, ∇W_ib)` for every fluid-boundary pair, sequentially.
    pub fn for_each_boundary_pair(&self, mut f: impl FnMut(usize, usize, T, &Vector<T, D>)) {
        for (ci, ch) in self.chunks.iter().enumerate() {
            for li in 0..ch.boundary.offsets.len() - 1 {
                for (b, w, g) in ch.boundary.row(li).iter() {
                    f(ci * CHUNK + li, b, w, g);
                }
            }
        }
    }

    /// Number of fluid particles the pairs were built for.
    pub fn n_fluid(&self) -> usize {
        self.n_fluid
    }
}
