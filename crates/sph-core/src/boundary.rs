//! Boundary particles: sets of surface samples (static walls, or attached to rigid bodies),
//! their represented volumes and effective masses, activation, and the reactions they carry.

use crate::grid::CellGrid;
use crate::kernel::CubicSpline;
use crate::{Real, Vector};
use rayon::prelude::*;
use std::ops::Range;

/// How boundary particles are sampled and weighted.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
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
    /// Name used in scenes and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            BoundaryModel::Single => "single",
            BoundaryModel::SingleUncorrected => "single-uncorrected",
            BoundaryModel::Multi => "multi",
        }
    }

    /// Parses a scene / command-line name.
    pub fn from_name(s: &str) -> Option<Self> {
        match s {
            "single" => Some(BoundaryModel::Single),
            "single-uncorrected" => Some(BoundaryModel::SingleUncorrected),
            "multi" => Some(BoundaryModel::Multi),
            _ => None,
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
}

impl<T: Real, const D: usize> BoundaryParticles<T, D> {
    /// Appends a set of particles at world positions `points`; returns its index.
    pub fn add_set(&mut self, name: impl Into<String>, points: Vec<Vector<T, D>>, is_static: bool) -> usize {
        let start = self.positions.len();
        let n = points.len();
        self.positions.extend(points);
        self.velocities.extend(std::iter::repeat_n(Vector::<T, D>::zeros(), n));
        self.volumes.extend(std::iter::repeat_n(T::zero(), n));
        self.masses.extend(std::iter::repeat_n(T::zero(), n));
        self.forces.extend(std::iter::repeat_n(Vector::<T, D>::zeros(), n));
        self.active.extend(std::iter::repeat_n(false, n));
        self.sets.push(BoundarySetInfo { name: name.into(), range: start..start + n, is_static });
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
    /// `grid` must index the current boundary positions.
    pub fn compute_volumes(
        &mut self,
        which: &[u32],
        model: BoundaryModel,
        grid: &CellGrid<D>,
        kernel: &CubicSpline<T, D>,
        rest_density: T,
        spacing: T,
    ) {
        let x = &self.positions;
        let r2max = kernel.support_sq();
        let inv_cell = 1.0 / grid.cell_size();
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
