//! Scenes built in code: fluid blocks, box containers, raw boundary sets and periodic axes,
//! checked (finite, in range, within the particle budget) before anything is sampled.

use crate::boundary::{BoundaryModel, BoundaryParticles};
use crate::budget::check_particle_budget;
use crate::error::SphError;
use crate::fluid::FluidParticles;
use crate::kernel::CubicSpline;
use crate::params::{SolverKind, SolverParams};
use crate::periodic::Periodic;
use crate::sampling;
use crate::simulation::Simulation;
use crate::{to_f64, Real, Vector};

/// Builds a [`Simulation`] in code: parameters, fluid blocks, containers, raw boundary sets.
#[derive(Clone, Debug)]
pub struct SimulationBuilder<T: Real, const D: usize> {
    params: SolverParams<T, D>,
    wall_spacing_ratio: T,
    blocks: Vec<(Vector<T, D>, Vector<T, D>, Vector<T, D>)>,
    particles: Vec<(Vector<T, D>, Vector<T, D>)>,
    containers: Vec<sampling::BoxContainer<T, D>>,
    sets: Vec<(String, Vec<Vector<T, D>>, bool)>,
    periodic_axes: Vec<(usize, T, T)>,
}

impl<T: Real, const D: usize> SimulationBuilder<T, D> {
    /// A builder with fluid spacing `d` and rest density `ρ0`, other parameters at their
    /// defaults ([`SolverParams::new`]).
    pub fn new(spacing: T, rest_density: T) -> Self {
        SimulationBuilder {
            params: SolverParams::new(spacing, rest_density),
            wall_spacing_ratio: T::one(),
            blocks: Vec::new(),
            particles: Vec::new(),
            containers: Vec::new(),
            sets: Vec::new(),
            periodic_axes: Vec::new(),
        }
    }

    /// Replaces all parameters.
    pub fn params(mut self, params: SolverParams<T, D>) -> Self {
        self.params = params;
        self
    }

    /// The parameters, for fine tuning.
    pub fn params_mut(&mut self) -> &mut SolverParams<T, D> {
        &mut self.params
    }

    /// Chooses the pressure solver.
    pub fn solver(mut self, solver: SolverKind) -> Self {
        self.params.solver = solver;
        self
    }

    /// Chooses the boundary model.
    pub fn boundary_model(mut self, model: BoundaryModel) -> Self {
        self.params.boundary_model = model;
        self
    }

    /// Sets the speed of sound `c`.
    pub fn sound_speed(mut self, c: T) -> Self {
        self.params.sound_speed = c;
        self
    }

    /// Sets the artificial viscosity `α`.
    pub fn viscosity(mut self, alpha: T) -> Self {
        self.params.viscosity_alpha = alpha;
        self
    }

    /// Sets gravity.
    pub fn gravity(mut self, g: Vector<T, D>) -> Self {
        self.params.gravity = g;
        self
    }

    /// Ramps gravity up over `t` seconds (see [`SolverParams::gravity_ramp`]).
    pub fn gravity_ramp(mut self, t: T) -> Self {
        self.params.gravity_ramp = t;
        self
    }

    /// Spacing of the samples on container walls, as a multiple of `d` (default 1).
    pub fn wall_spacing_ratio(mut self, ratio: T) -> Self {
        self.wall_spacing_ratio = ratio;
        self
    }

    /// A block of fluid at rest filling `[min, max]` on the lattice of spacing `d`.
    pub fn fluid_block(self, min: Vector<T, D>, max: Vector<T, D>) -> Self {
        self.fluid_block_with_velocity(min, max, Vector::<T, D>::zeros())
    }

    /// A block of fluid moving with `velocity`.
    pub fn fluid_block_with_velocity(
        mut self,
        min: Vector<T, D>,
        max: Vector<T, D>,
        velocity: Vector<T, D>,
    ) -> Self {
        self.blocks.push((min, max, velocity));
        self
    }

    /// Individual fluid particles (position, velocity).
    pub fn fluid_particles(
        mut self,
        particles: impl IntoIterator<Item = (Vector<T, D>, Vector<T, D>)>,
    ) -> Self {
        self.particles.extend(particles);
        self
    }

    /// A static box container whose fluid region is `[min, max]` (walls all around, or no
    /// lid with `open_top`); see [`sampling::BoxContainer`] for where the walls sit.
    pub fn container(mut self, min: Vector<T, D>, max: Vector<T, D>, open_top: bool) -> Self {
        self.containers
            .push(sampling::BoxContainer::new(min, max, open_top));
        self
    }

    /// A closed box container whose lid (the face at the top of the last axis) slides with
    /// `lid_velocity` in its own plane: a lid-driven cavity, or Couette flow between plates.
    pub fn container_with_lid(
        mut self,
        min: Vector<T, D>,
        max: Vector<T, D>,
        lid_velocity: Vector<T, D>,
    ) -> Self {
        self.containers.push(sampling::BoxContainer {
            lid_velocity,
            ..sampling::BoxContainer::new(min, max, false)
        });
        self
    }

    /// Makes `axis` periodic over `[min, max)`: particles leaving at one end re-enter at the
    /// other and interact across the seam (see [`crate::periodic`]). The period must hold a
    /// whole number of spacings and span at least twice the neighbour search radius;
    /// containers must span it exactly along `axis` (they lose their faces normal to it), and
    /// moving boundary sets are refused.
    pub fn periodic(mut self, axis: usize, min: T, max: T) -> Self {
        self.periodic_axes.push((axis, min, max));
        self
    }

    /// A static boundary set from sampled points (weighted by the boundary model).
    pub fn static_boundary(mut self, name: impl Into<String>, points: Vec<Vector<T, D>>) -> Self {
        self.sets.push((name.into(), points, true));
        self
    }

    /// A boundary set that moves (the samples of a rigid body, at their initial world
    /// positions); move it each step with [`Simulation::move_boundary_set`]. Sets are
    /// numbered in the order added, after one set per container.
    pub fn moving_boundary(mut self, name: impl Into<String>, points: Vec<Vector<T, D>>) -> Self {
        self.sets.push((name.into(), points, false));
        self
    }

    /// Number of containers added so far (each becomes one boundary set, numbered first).
    pub fn container_count(&self) -> usize {
        self.containers.len()
    }

    /// Number of boundary sets added so far with [`Self::static_boundary`] and
    /// [`Self::moving_boundary`] (numbered after the containers, in order).
    pub fn boundary_set_count(&self) -> usize {
        self.sets.len()
    }

    /// Checks everything and builds the simulation.
    pub fn build(self) -> Result<Simulation<T, D>, SphError> {
        let p = self.params.clone();
        p.validate()?;
        let ratio = to_f64(self.wall_spacing_ratio);
        if !(ratio.is_finite() && ratio > 0.0) {
            return Err(SphError::param(
                "wall_spacing",
                ratio,
                "must be finite and > 0 (a multiple of the spacing)",
            ));
        }
        let d = p.spacing;
        let kernel = CubicSpline::new(p.h());
        let wall_spacing = d * self.wall_spacing_ratio;
        let finite = |v: &Vector<T, D>| v.iter().all(|c| to_f64(*c).is_finite());
        for (k, (lo, hi, v)) in self.blocks.iter().enumerate() {
            if !finite(lo) || !finite(hi) || !finite(v) || (0..D).any(|a| hi[a] <= lo[a]) {
                return Err(SphError::param(
                    "fluid.min/max",
                    format!("block {k}: {:?}..{:?}", lo.as_slice(), hi.as_slice()),
                    "must be finite with min < max on every axis",
                ));
            }
            if !self.containers.is_empty()
                && !self
                    .containers
                    .iter()
                    .any(|c| (0..D).all(|a| lo[a] >= c.min[a] && hi[a] <= c.max[a]))
            {
                return Err(SphError::param(
                    "fluid",
                    format!("block {k}: {:?}..{:?}", lo.as_slice(), hi.as_slice()),
                    "lies outside every container",
                ));
            }
        }
        for (k, c) in self.containers.iter().enumerate() {
            let (lo, hi) = (&c.min, &c.max);
            if !finite(lo) || !finite(hi) || (0..D).any(|a| hi[a] - lo[a] < d) {
                return Err(SphError::param(
                    "container.min/max",
                    format!("container {k}: {:?}..{:?}", lo.as_slice(), hi.as_slice()),
                    "must be finite and at least one spacing wide on every axis",
                ));
            }
            if !finite(&c.lid_velocity) || (c.open_top && c.lid_velocity != Vector::<T, D>::zeros())
            {
                return Err(SphError::param(
                    "container.lid_velocity",
                    format!("container {k}: {:?}", c.lid_velocity.as_slice()),
                    "must be finite, on a closed container",
                ));
            }
        }
        // Cell coordinates are integers of the positions over the support: a domain
        // reaching more than 2^40 spacings from the origin would lose them to rounding (and
        // a far point's neighbour cells to clamping), so it is refused.
        let reach = (1u64 << 40) as f64 * to_f64(d);
        let corners = self
            .blocks
            .iter()
            .flat_map(|(lo, hi, _)| [lo, hi])
            .chain(self.containers.iter().flat_map(|c| [&c.min, &c.max]));
        for x in corners {
            if x.iter().any(|c| to_f64(*c).abs() > reach) {
                return Err(SphError::param(
                    "fluid/container",
                    format!("{:?}", x.as_slice()),
                    format!(
                        "lies more than 2^40 spacings ({reach:.3e} m) from the origin: \
                         move the scene nearer the origin or coarsen the spacing"
                    ),
                ));
            }
        }
        let periodic = self.checked_periodic(&p, &kernel)?;
        // Estimate before sampling anything, so a huge scene fails fast without allocating.
        let lattice_count = |lo: &Vector<T, D>, hi: &Vector<T, D>| -> f64 {
            (0..D)
                .map(|a| (to_f64((hi[a] - lo[a]) / d) + 1e-6).floor().max(0.0))
                .product()
        };
        let n_fluid: f64 = self
            .blocks
            .iter()
            .map(|(lo, hi, _)| lattice_count(lo, hi))
            .sum::<f64>()
            + self.particles.len() as f64;
        let layers = p.boundary_model.layers(&kernel, d) as f64;
        let n_boundary: f64 = self
            .containers
            .iter()
            .map(|c| {
                let (lo, hi) = (&c.min, &c.max);
                let area: f64 = (0..D)
                    .map(|a| {
                        (0..D)
                            .filter(|&b| b != a)
                            .map(|b| to_f64((hi[b] - lo[b]) / wall_spacing) + 3.0)
                            .product::<f64>()
                    })
                    .sum();
                2.0 * area * layers
            })
            .sum::<f64>()
            + self.sets.iter().map(|s| s.1.len() as f64).sum::<f64>();
        check_particle_budget(&p, n_fluid, n_boundary)?;
        if n_fluid == 0.0 {
            return Err(SphError::EmptyFluid);
        }
        let mut x = Vec::new();
        let mut v = Vec::new();
        for (lo, hi, vel) in &self.blocks {
            let pts = sampling::lattice_block(lo, hi, d);
            v.extend(std::iter::repeat_n(*vel, pts.len()));
            x.extend(pts);
        }
        for (k, (xi, vi)) in self.particles.iter().enumerate() {
            if !finite(xi) || !finite(vi) {
                return Err(SphError::param(
                    "fluid particle",
                    k,
                    "position and velocity must be finite",
                ));
            }
            x.push(*xi);
            v.push(*vi);
        }
        for xi in x.iter_mut() {
            periodic.wrap(xi);
        }
        if x.is_empty() {
            return Err(SphError::EmptyFluid);
        }
        let model = p.boundary_model;
        let mut boundary = BoundaryParticles::default();
        let mut walls = Vec::new();
        let mut containers = Vec::new();
        for (k, c) in self.containers.iter().enumerate() {
            let container = sampling::BoxContainer { periodic, ..*c };
            let (points, velocities): (Vec<_>, Vec<_>) = container
                .samples(model, &kernel, d, wall_spacing)
                .into_iter()
                .unzip();
            let set = boundary.add_set(format!("container {k}"), points, true);
            let range = boundary.sets[set].range.clone();
            boundary.velocities[range].copy_from_slice(&velocities);
            walls.push(container.wall_box(model, &kernel, d, wall_spacing));
            containers.push(container);
        }
        if periodic.is_periodic() && self.sets.iter().any(|s| !s.2) {
            return Err(SphError::param(
                "periodic",
                "moving boundary set",
                "rigid bodies and other moving boundaries are not supported in periodic domains",
            ));
        }
        for (name, pts, is_static) in self.sets {
            if let Some(k) = pts.iter().position(|x| !finite(x)) {
                return Err(SphError::param(
                    "boundary point",
                    format!("{name}[{k}]"),
                    "must be finite",
                ));
            }
            if pts.is_empty() {
                return Err(SphError::param("boundary set", name, "has no points"));
            }
            boundary.add_set(name, pts, is_static);
        }
        let mut sim = Simulation::from_parts(
            p,
            FluidParticles::new(x, v, T::zero()),
            boundary,
            walls,
            periodic,
        )?;
        sim.containers = containers;
        Ok(sim)
    }

    /// The periodic axes, checked: each axis once, a period of whole spacings at least twice
    /// the search radius, fluid blocks inside it and containers spanning it.
    fn checked_periodic(
        &self,
        p: &SolverParams<T, D>,
        kernel: &CubicSpline<T, D>,
    ) -> Result<Periodic<T, D>, SphError> {
        let mut periodic = Periodic::default();
        let reach = to_f64(kernel.support() + p.skin());
        let d = to_f64(p.spacing);
        for &(axis, lo, hi) in &self.periodic_axes {
            let (lo64, hi64) = (to_f64(lo), to_f64(hi));
            let key = format!("axis {axis}: [{lo64}, {hi64})");
            if axis >= D || periodic.wraps(axis) {
                return Err(SphError::param(
                    "periodic",
                    key,
                    format!("axis must be one of 0..{D}, each at most once"),
                ));
            }
            let length = hi64 - lo64;
            if !(lo64.is_finite() && hi64.is_finite() && length >= 2.0 * reach) {
                return Err(SphError::param(
                    "periodic",
                    key,
                    format!(
                        "the period must be finite and at least twice the search radius ({:.4} m)",
                        2.0 * reach
                    ),
                ));
            }
            let cells = length / d;
            if (cells - cells.round()).abs() > 1e-6 * cells.max(1.0) {
                return Err(SphError::param(
                    "periodic",
                    key,
                    format!("the period must hold a whole number of spacings (holds {cells:.4})"),
                ));
            }
            let outside =
                |a: T, b: T| to_f64(a) < lo64 - 1e-9 * length || to_f64(b) > hi64 + 1e-9 * length;
            if let Some(k) = self
                .blocks
                .iter()
                .position(|(a, b, _)| outside(a[axis], b[axis]))
            {
                return Err(SphError::param(
                    "fluid",
                    format!("block {k}"),
                    format!("reaches outside the period of {key}"),
                ));
            }
            let spans = |c: &sampling::BoxContainer<T, D>| {
                (to_f64(c.min[axis]) - lo64).abs() < 1e-9 * length
                    && (to_f64(c.max[axis]) - hi64).abs() < 1e-9 * length
            };
            if let Some(k) = self.containers.iter().position(|c| !spans(c)) {
                return Err(SphError::param(
                    "container",
                    format!("container {k}"),
                    format!("must span the period of {key} exactly"),
                ));
            }
            periodic = periodic.with_axis(axis, lo, hi);
        }
        Ok(periodic)
    }
}
