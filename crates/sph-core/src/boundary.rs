//! Boundary particles: sets of surface samples (static walls, or attached to rigid bodies),
//! their represented volumes and effective masses, activation, and the reactions they carry.

use crate::grid::CellGrid;
use crate::kernel::CubicSpline;
use crate::periodic::Periodic;
use crate::{Real, Vector};
use rayon::prelude::*;
use std::ops::Range;

/// How boundary particles are sampled and weighted.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum BoundaryModel {
    /// One layer on the surface, mass `m̂_b = ρ0 V_b`, `V_b = 1/δ_b` (eqs. 4, 13, 14): the paper's model.
    Single,
    /// One layer with the fluid particle mass `ρ0 d^D`: the particle-deficiency baseline.
    SingleUncorrected,
    /// Layers at spacing `d` filling the kernel support, each with the fluid particle mass:
    /// the multi-layer baseline the paper compares against.
    Multi,
}

impl BoundaryModel {
    /// Name used in scenes and on the command line (the `serde` feature's spelling).
    pub fn name(self) -> &'static str {
        match self {
            BoundaryModel::Single => "single",
            BoundaryModel::SingleUncorrected => "single-uncorrected",
            BoundaryModel::Multi => "multi",
        }
    }

    /// Number of particle layers the model samples on a surface: 1, or enough layers at
    /// spacing `d` to fill the kernel support for `Multi`.
    pub fn layers<T: Real, const D: usize>(self, kernel: &CubicSpline<T, D>, spacing: T) -> usize {
        match self {
            BoundaryModel::Multi => {
                let n = crate::to_f64(kernel.support() / spacing);
                (n - 1e-9).ceil().max(1.0) as usize
            }
            _ => 1,
        }
    }
}

/// One boundary set: a static wall or the samples of one rigid body.
#[derive(Clone, Debug, PartialEq)]
pub struct BoundarySetInfo {
    /// Name for diagnostics (e.g. `container 0`).
    pub name: String,
    /// Range of its particles in [`BoundaryParticles`].
    pub range: Range<usize>,
    /// Static sets never move: indexed and weighted once.
    pub is_static: bool,
}

/// All boundary particles of a scene, as a structure of arrays.
#[derive(Clone, Debug, Default)]
pub struct BoundaryParticles<T: Real, const D: usize> {
    /// World positions `x_b`.
    pub positions: Vec<Vector<T, D>>,
    /// World velocities `v_b` (zero for static walls).
    pub velocities: Vec<Vector<T, D>>,
    /// Represented volumes `V_b` (eq. 14 for `Single`, `d^D` otherwise).
    pub volumes: Vec<T>,
    /// Effective masses `m̂_b` (eq. 4 for `Single`, `ρ0 d^D` otherwise).
    pub masses: Vec<T>,
    /// Total fluid force on each particle in the last step, eq. (24) (zero when inactive).
    pub forces: Vec<Vector<T, D>>,
    /// The sets, in order; their ranges tile the arrays.
    pub sets: Vec<BoundarySetInfo>,
    active: Vec<bool>,
    active_list: Vec<u32>,
    /// Bounding box of each set's particles.
    bounds: Vec<(Vector<T, D>, Vector<T, D>)>,
    /// Particles whose support reached another set at the last volume update.
    contacts: Vec<u32>,
}

fn bounding_box<T: Real, const D: usize>(points: &[Vector<T, D>]) -> (Vector<T, D>, Vector<T, D>) {
    let first = points
        .first()
        .copied()
        .unwrap_or_else(Vector::<T, D>::zeros);
    points
        .iter()
        .fold((first, first), |(lo, hi), p| (lo.inf(p), hi.sup(p)))
}

fn inflate<T: Real, const D: usize>(
    (lo, hi): (Vector<T, D>, Vector<T, D>),
    r: T,
) -> (Vector<T, D>, Vector<T, D>) {
    (lo.map(|v| v - r), hi.map(|v| v + r))
}

fn inside<T: Real, const D: usize>(
    x: &Vector<T, D>,
    (lo, hi): &(Vector<T, D>, Vector<T, D>),
) -> bool {
    (0..D).all(|a| x[a] >= lo[a] && x[a] <= hi[a])
}

impl<T: Real, const D: usize> BoundaryParticles<T, D> {
    /// Appends a set of particles at world positions `points`; returns its index.
    pub fn add_set(
        &mut self,
        name: impl Into<String>,
        points: Vec<Vector<T, D>>,
        is_static: bool,
    ) -> usize {
        let start = self.positions.len();
        let n = points.len();
        self.positions.extend(points);
        self.velocities
            .extend(std::iter::repeat_n(Vector::<T, D>::zeros(), n));
        self.volumes.extend(std::iter::repeat_n(T::zero(), n));
        self.masses.extend(std::iter::repeat_n(T::zero(), n));
        self.forces
            .extend(std::iter::repeat_n(Vector::<T, D>::zeros(), n));
        self.active.extend(std::iter::repeat_n(false, n));
        self.bounds.push(bounding_box(&self.positions[start..]));
        self.sets.push(BoundarySetInfo {
            name: name.into(),
            range: start..start + n,
            is_static,
        });
        self.sets.len() - 1
    }

    /// Number of boundary particles.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// True without boundary particles.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Sets `V_b` and `m̂_b` of the particles `which` for `model`.
    ///
    /// For [`BoundaryModel::Single`]: `δ_b = Σ_k W(x_b − x_k)` over all boundary particles `k`
    /// within the support, `b` itself included (eq. 13), `V_b = 1/δ_b` (eq. 14) and
    /// `m̂_b = ρ0 V_b` (eq. 4). Neighbours are taken across all sets, so two bodies in contact
    /// share the wall volume. For the other models `V_b = d^D` and `m̂_b = ρ0 d^D`.
    /// `grid` must index the boundary positions as [`crate::neighbors::NeighborSearch::boundary_grid`]
    /// does: current to within the slack of its cells beyond the support. Across the seams of
    /// `periodic` the nearest images count, so a wall wrapping around a period is uniform.
    #[allow(clippy::too_many_arguments)]
    pub fn compute_volumes(
        &mut self,
        which: &[u32],
        model: BoundaryModel,
        grid: &CellGrid<D>,
        periodic: &Periodic<T, D>,
        kernel: &CubicSpline<T, D>,
        rest_density: T,
        spacing: T,
    ) {
        let x = &self.positions;
        let r2max = kernel.support_sq();
        let inv_cell = 1.0 / grid.cell_size();
        let reach = crate::real::<T>(grid.cell_size());
        let vols: Vec<T> = which
            .par_iter()
            .map(|&b| match model {
                BoundaryModel::Single => {
                    let xb = x[b as usize];
                    let mut delta = T::zero();
                    grid.for_each_neighbor_cell(&crate::grid::cell_coord(&xb, inv_cell), |c| {
                        for &k in grid.points_in(c) {
                            let r = xb - x[k as usize];
                            let r2 = r.norm_squared();
                            if r2 < r2max {
                                delta += kernel.w_of_distance(r2.sqrt());
                            }
                        }
                    });
                    periodic.for_each_shift(&xb, &xb, reach, |s| {
                        let q = xb - s;
                        let wide = Vector::<T, D>::repeat(reach);
                        grid.for_each_point_near_box(&(q - wide), &(q + wide), |k| {
                            let r2 = (q - x[k as usize]).norm_squared();
                            if r2 < r2max {
                                delta += kernel.w_of_distance(r2.sqrt());
                            }
                        });
                    });
                    T::one() / delta
                }
                _ => spacing.powi(D as i32),
            })
            .collect();
        for (&b, v) in which.iter().zip(vols) {
            self.volumes[b as usize] = v;
            self.masses[b as usize] = rest_density * v;
        }
    }

    /// Places the particles of set `set` at `positions` with `velocities` (same length as the
    /// set, checked by the caller) and updates its bounding box.
    pub(crate) fn move_set(
        &mut self,
        set: usize,
        positions: &[Vector<T, D>],
        velocities: &[Vector<T, D>],
    ) {
        let r = self.sets[set].range.clone();
        self.positions[r.clone()].copy_from_slice(positions);
        self.velocities[r].copy_from_slice(velocities);
        self.bounds[set] = bounding_box(positions);
    }

    /// Recomputes `V_b` (eq. 14) only where a boundary neighbourhood across sets can have
    /// changed after the sets `moved` moved rigidly: a rigid motion leaves a set's own
    /// neighbourhoods intact, so only particles within the support of another set's
    /// bounding box need it, plus those that were in such contact last time (to restore
    /// their own-set value). Cost is proportional to those particles, and nothing happens
    /// for models whose volumes are constant.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn update_contact_volumes(
        &mut self,
        moved: &[usize],
        model: BoundaryModel,
        grid: &CellGrid<D>,
        periodic: &Periodic<T, D>,
        kernel: &CubicSpline<T, D>,
        rest_density: T,
        spacing: T,
    ) {
        if model != BoundaryModel::Single || moved.is_empty() {
            return;
        }
        let r = kernel.support();
        // The grid may index positions up to skin/2 old: widen grid queries by its slack.
        let slack = crate::real::<T>(grid.cell_size()) - r;
        let mut candidates = std::mem::take(&mut self.contacts);
        let previous = candidates.len();
        for &a in moved {
            let near_a = inflate(self.bounds[a], r);
            for (b, info) in self.sets.iter().enumerate() {
                let near_b = inflate(self.bounds[b], r);
                if b == a
                    || !(0..D).all(|k| {
                        near_b.0[k] <= self.bounds[a].1[k] && near_b.1[k] >= self.bounds[a].0[k]
                    })
                {
                    continue;
                }
                let ra = self.sets[a].range.clone();
                candidates.extend(
                    ra.filter(|&p| inside(&self.positions[p], &near_b))
                        .map(|p| p as u32),
                );
                let query = inflate(near_a, slack);
                grid.for_each_point_near_box(&query.0, &query.1, |p| {
                    if info.range.contains(&(p as usize))
                        && inside(&self.positions[p as usize], &near_a)
                    {
                        candidates.push(p);
                    }
                });
            }
        }
        let mut fresh = candidates.split_off(previous);
        fresh.sort_unstable();
        fresh.dedup();
        candidates.extend_from_slice(&fresh);
        candidates.sort_unstable();
        candidates.dedup();
        self.compute_volumes(
            &candidates,
            model,
            grid,
            periodic,
            kernel,
            rest_density,
            spacing,
        );
        self.contacts = fresh;
    }

    /// Bounding box of the particles of set `set` where they were last placed.
    pub fn bounds(&self, set: usize) -> (Vector<T, D>, Vector<T, D>) {
        self.bounds[set]
    }

    /// Particles whose volume depended on another set at the last update.
    pub fn contacts(&self) -> &[u32] {
        &self.contacts
    }

    /// Active particles of set `set` (eq. 26), a sub-slice of [`Self::active`].
    pub fn active_in(&self, set: usize) -> &[u32] {
        let r = &self.sets[set].range;
        let lo = self
            .active_list
            .partition_point(|&b| (b as usize) < r.start);
        let hi = self.active_list.partition_point(|&b| (b as usize) < r.end);
        &self.active_list[lo..hi]
    }

    /// Marks active exactly the particles in `list` (those with a fluid neighbour, eq. 26),
    /// clearing the previous active set and its reaction forces. Cost is proportional to the
    /// active particles, not to all boundary particles.
    pub(crate) fn set_active(&mut self, list: Vec<u32>) {
        for &b in &self.active_list {
            self.active[b as usize] = false;
            self.forces[b as usize] = Vector::<T, D>::zeros();
        }
        for &b in &list {
            self.active[b as usize] = true;
        }
        self.active_list = list;
    }

    /// Activation `χ_b` (eq. 26) from the last step.
    pub fn is_active(&self, b: usize) -> bool {
        self.active[b]
    }

    /// Indices of the active boundary particles (eq. 26).
    pub fn active(&self) -> &[u32] {
        &self.active_list
    }
}
