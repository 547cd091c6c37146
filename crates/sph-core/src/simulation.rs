//! The simulation loop (Section 7): synchronise boundaries, find neighbours and activate
//! boundary particles (26), evaluate densities (27), solve for pressures (WCSPH, PCISPH or DFSPH),
//! assemble accelerations (29) and boundary reactions (24), choose `Δt` (32), integrate (33).

use crate::boundary::BoundaryParticles;
use crate::continuity::{Continuity, DensityForm};
use crate::dfsph::DfsphState;
use crate::error::SphError;
use crate::fluid::FluidParticles;
use crate::forces::{
    boundary_reactions, densities, gradient_corrections, pressure_acceleration, PressureGradient,
    Viscosity,
};
use crate::kernel::CubicSpline;
use crate::neighbors::NeighborSearch;
use crate::params::{SolverKind, SolverParams};
use crate::pcisph::{self, PcisphState, Problem};
use crate::periodic::Periodic;
use crate::pressure_solve::{Solve, Unknowns};
use crate::rigid::RigidCoupling;
use crate::sampling;
use crate::stats::StepStats;
use crate::timestep::step_bounds;
use crate::wall_pressure::{BoundaryPressure, WallPressure};
use crate::{real, to_f64, wcsph, Real, Vector};
use rayon::prelude::*;

mod edit;
mod guards;
mod views;
use guards::{compression, EndOfStep};

/// A running SPH simulation.
#[derive(Clone, Debug)]
pub struct Simulation<T: Real, const D: usize> {
    params: SolverParams<T, D>,
    kernel: CubicSpline<T, D>,
    viscosity: Viscosity<T>,
    fluid: FluidParticles<T, D>,
    boundary: BoundaryParticles<T, D>,
    nb: NeighborSearch<T, D>,
    walls: Vec<(Vector<T, D>, Vector<T, D>)>,
    pub(crate) containers: Vec<sampling::BoxContainer<T, D>>,
    domain: Option<(Vector<T, D>, Vector<T, D>)>,
    p_over_rho2: Vec<T>,
    /// The pressure sums' corrections `c_i` ([`crate::forces::gradient_corrections`]);
    /// empty unless the pressure gradient is renormalised.
    gradient_correction: Vec<T>,
    non_pressure: Vec<Vector<T, D>>,
    /// `dρ/dt` of the continuity form ([`crate::continuity`]); empty for eq. (15).
    density_rates: Vec<T>,
    pcisph: PcisphState<T, D>,
    dfsph: DfsphState<T, D>,
    /// Extrapolated boundary pressures ([`crate::wall_pressure`]); empty for eq. (16).
    wall_pressure: WallPressure<T>,
    /// Bodies moving inside the pressure solve ([`crate::rigid`]); empty: weak coupling.
    rigid: RigidCoupling<T, D>,
    pcisph_prototype: T,
    /// PCISPH's target density, the full lattice's ([`pcisph::lattice_density_ratio`]).
    pcisph_target: T,
    /// Neighbours of a particle inside a full lattice of spacing `d`.
    full_support: usize,
    /// Boundary sets moved since the last refresh.
    moved_sets: Vec<usize>,
    time: f64,
    steps: u64,
    reordered_at: u64,
    stats: StepStats,
}

impl<T: Real, const D: usize> Simulation<T, D> {
    /// Assembles a simulation from fluid particles (their mass is set to `ρ0 d^D`), boundary
    /// particles (volumes and masses are computed here, once, for static sets) and the wall
    /// boxes used to count penetrating and escaped particles, in a domain with the periodic
    /// axes of `periodic` (fluid positions already inside the period).
    pub fn from_parts(
        params: SolverParams<T, D>,
        mut fluid: FluidParticles<T, D>,
        mut boundary: BoundaryParticles<T, D>,
        walls: Vec<(Vector<T, D>, Vector<T, D>)>,
        periodic: Periodic<T, D>,
    ) -> Result<Self, SphError> {
        params.validate()?;
        if fluid.is_empty() {
            return Err(SphError::EmptyFluid);
        }
        fluid.mass = params.particle_mass();
        let kernel = CubicSpline::new(params.h());
        let viscosity = Viscosity::new(&params);
        let mut nb = NeighborSearch::default();
        nb.set_periodic(periodic);
        let skin = params.skin();
        nb.index_boundary(&boundary.positions, &kernel, skin);
        let all: Vec<u32> = (0..boundary.len() as u32).collect();
        boundary.compute_volumes(
            &all,
            params.boundary_model,
            nb.boundary_grid(),
            &periodic,
            &kernel,
            params.rest_density,
            params.spacing,
        );
        let margin = kernel.support() + kernel.support();
        let domain = walls
            .iter()
            .copied()
            .reduce(|(a, b), (c, d)| (a.inf(&c), b.sup(&d)))
            .map(|(lo, hi)| (lo.map(|v| v - margin), hi.map(|v| v + margin)));
        let n = fluid.len();
        let boundary_sets = boundary.sets.len();
        let boundary_static: Vec<bool> = boundary.sets.iter().map(|s| s.is_static).collect();
        let pcisph_prototype = pcisph::prototype_sum(&kernel, params.spacing);
        let pcisph_target =
            params.rest_density * pcisph::lattice_density_ratio(&kernel, params.spacing);
        // At rest the fluid sits at the lattice density, which reads above ρ0 by this much
        // (h = d in 2D: 8.6e-4), and the stop test measures compressions against ρ0: in the
        // max norm an η at or below it can never be met, and every step would run to the
        // iteration cap; nor can a bound on the largest compression. (The mean norm
        // averages in the surface's unloaded particles, so its bound depends on the scene:
        // see `mean_norm_floor`.)
        let offset = to_f64(pcisph_target / params.rest_density) - 1.0;
        let it = params.solver.pressure_iteration();
        let max_norm_eta = (it.norm == crate::DensityNorm::Max).then_some(it.eta);
        for (key, bound) in [("eta", max_norm_eta), ("peak_eta", Some(it.peak_eta))] {
            if let Some(bound) = bound.filter(|b| *b <= offset) {
                return Err(unreachable_eta(
                    &params.solver,
                    key,
                    bound,
                    "max",
                    offset,
                    format!(
                        "a filled lattice at this spacing and smoothing ratio reads \
                         {offset:.3e} above the rest density"
                    ),
                ));
            }
        }
        let full_support = lattice_neighbours(&kernel, params.spacing);
        let mut sim = Simulation {
            params,
            kernel,
            viscosity,
            fluid,
            boundary,
            nb,
            walls,
            containers: Vec::new(),
            domain,
            p_over_rho2: vec![T::zero(); n],
            gradient_correction: Vec::new(),
            non_pressure: vec![Vector::<T, D>::zeros(); n],
            density_rates: Vec::new(),
            pcisph: PcisphState::default(),
            dfsph: DfsphState::default(),
            wall_pressure: WallPressure::default(),
            rigid: RigidCoupling::default(),
            pcisph_prototype,
            pcisph_target,
            full_support,
            // Moving sets start "moved" so the first refresh records their contacts.
            moved_sets: (0..boundary_sets)
                .filter(|&k| !boundary_static[k])
                .collect(),
            time: 0.0,
            steps: 0,
            reordered_at: 0,
            stats: StepStats::default(),
        };
        sim.refresh();
        let it = sim.params.solver.pressure_iteration();
        if let (eta, crate::DensityNorm::Mean) = (it.eta, it.norm) {
            let floor = sim.mean_norm_floor();
            if eta <= floor {
                return Err(unreachable_eta(
                    &sim.params.solver,
                    "eta",
                    eta,
                    "mean",
                    floor,
                    format!(
                        "the fluid starts at a mean compression of {floor:.3e} above the rest \
                         density (its filled particles at the lattice density, which the solve \
                         does not go below)"
                    ),
                ));
            }
        }
        if sim.params.density_form == DensityForm::Continuity {
            // The continuity form starts from the rest density: a free surface then reads
            // ρ0, not the summation's deficiency, and a lattice carries no offset.
            sim.fluid.densities.fill(sim.params.rest_density);
        }
        Ok(sim)
    }

    /// The least mean compression the incompressible solvers' stop test can read at the
    /// start, `(1/N) Σ_i max(min(ρ_i, ρ_t) − ρ0, 0)/ρ0` over the current densities (15): the
    /// solve drives a density down to the lattice's `ρ_t`, not below (it relieves
    /// compression; its pressures do not pull a particle apart from its neighbours), and
    /// a particle below `ρ_t` keeps its own deficit. A tank at rest reads the lattice
    /// offset (8.6e-4 at `h = d` in 2D) times the fraction of its particles with a filled
    /// support; a mean-norm `η` at or below this runs every step to the iteration cap.
    fn mean_norm_floor(&self) -> f64 {
        let (rho0, target) = (self.params.rest_density, self.pcisph_target);
        let n = self.fluid.densities.len();
        if n == 0 {
            return 0.0;
        }
        let sum: f64 = self
            .fluid
            .densities
            .iter()
            .map(|&rho| to_f64((rho.min(target) - rho0).max(T::zero()) / rho0))
            .sum();
        sum / n as f64
    }

    /// Reorders (when due), finds neighbours, activates boundary particles (eq. 26) and
    /// evaluates densities (eq. 15) for the current positions (the continuity form keeps
    /// its own). [`Self::step`] calls it.
    pub fn refresh(&mut self) {
        let skin = self.params.skin();
        // Reorder only when the candidate lists are rebuilt anyway (indices change).
        if self.steps >= self.reordered_at + self.params.reorder_interval as u64
            && self
                .nb
                .rebuild_due(&self.fluid.positions, &self.boundary.positions, skin)
        {
            self.nb
                .fluid_grid
                .rebuild(&self.fluid.positions, to_f64(self.kernel.support() + skin));
            let order = std::mem::take(&mut self.nb.fluid_grid.order);
            self.fluid.reorder(&order);
            self.dfsph.reorder(&order);
            self.nb.fluid_grid.order = order;
            self.reordered_at = self.steps;
            // The lists hold the old indices: rebuild them whatever the displacements.
            self.nb.invalidate();
        }
        if !self.moved_sets.is_empty() {
            self.nb.boundary_moved();
        }
        self.nb.update(
            &self.fluid.positions,
            &self.boundary.positions,
            &self.kernel,
            skin,
        );
        let p = &self.params;
        let moved = std::mem::take(&mut self.moved_sets);
        self.boundary.update_contact_volumes(
            &moved,
            p.boundary_model,
            self.nb.boundary_grid(),
            self.nb.periodic(),
            &self.kernel,
            p.rest_density,
            p.spacing,
        );
        let mut active = Vec::new();
        self.nb
            .for_each_boundary_pair(|_, b, _, _| active.push(b as u32));
        active.sort_unstable();
        active.dedup();
        self.boundary.set_active(active);
        if self.params.density_form == DensityForm::Summation {
            densities(
                &self.nb,
                &self.kernel,
                self.fluid.mass,
                &self.boundary.masses,
                &mut self.fluid.densities,
            );
        }
    }

    /// Advances one step. Stops with [`SphError::NonFinite`], [`SphError::DensityLimit`],
    /// [`SphError::Escaped`] or [`SphError::TimeStep`] if the state blows up.
    ///
    /// The step runs as one job on a thread of the current rayon pool: called from outside
    /// the pool, each of its dozen parallel passes would otherwise be handed to the pool and
    /// waited for separately (a sleep and a wake-up of the calling thread per pass).
    pub fn step(&mut self) -> Result<&StepStats, SphError> {
        rayon::scope(|_| self.advance())?;
        Ok(&self.stats)
    }

    /// One step: neighbours and densities ([`Self::refresh`], eqs. 15, 26), the density
    /// guards and statistics, `Δt` (32), the accelerations (29) with the pressures of the
    /// chosen solver, the boundary reactions (24), particle shifting and the continuity
    /// form's density rates where chosen, then symplectic Euler (33) with the end-of-step
    /// guards. A step that fails leaves the clock and the step count where they were.
    fn advance(&mut self) -> Result<(), SphError> {
        self.refresh();
        if self.params.pressure_gradient == PressureGradient::Renormalised {
            self.gradient_correction.resize(self.fluid.len(), T::one());
            gradient_corrections(
                &self.nb,
                &self.fluid,
                &self.boundary,
                self.params.rest_density,
                &mut self.gradient_correction,
            );
        } else {
            self.gradient_correction.clear();
        }
        let rho0 = self.params.rest_density;
        let n = self.fluid.len();
        let errors = self.density_errors()?;
        let dt = self.time_step()?;
        // Accelerations (29): pressure (28) + (16), viscosity (10) + (18) and gravity.
        let g = self.params.gravity_at(self.time);
        let (divergence, pressure) = self.accelerations(dt, g);
        boundary_reactions(
            &self.nb,
            &self.fluid,
            &self.p_over_rho2,
            &self.gradient_correction,
            &self.wall_pressure.p_over_rho2,
            &self.viscosity,
            &mut self.boundary,
        );

        let shifting = self.params.particle_shifting > T::zero();
        if shifting {
            // The scratch buffer is free once the accelerations are assembled.
            let vmax = self
                .fluid
                .velocities
                .par_iter()
                .map(|v| v.norm())
                .reduce(T::zero, T::max);
            let scale = self.params.particle_shifting * self.params.h() * dt * vmax;
            let (f, b) = (&self.fluid, &self.boundary);
            self.nb
                .par_map(&mut self.non_pressure, |_, n| shift(&n, f, b, rho0) * scale);
        }
        let continuity = self.params.density_form == DensityForm::Continuity;
        if continuity {
            // Symplectic Euler for the pair (v, ρ): the velocities advance first, and the
            // density rates read the new ones (with the step's positions), as the summation
            // reads positions moved with them; rates from the old velocities would make the
            // acoustic mode a forward-Euler oscillator that grows every step.
            let a = &self.fluid.accelerations;
            self.fluid
                .velocities
                .par_iter_mut()
                .zip(a.par_iter())
                .for_each(|(v, a)| *v += a * dt);
            let p = &self.params;
            let c = Continuity::new(p.density_diffusion, p.h(), p.sound_speed, rho0, g);
            self.density_rates.resize(n, T::zero());
            c.rates(
                &self.nb,
                &self.fluid,
                &self.boundary.masses,
                &self.boundary.velocities,
                &mut self.density_rates,
            );
        }
        // Symplectic Euler, eq. (33), then the shift, positions kept inside periodic domains;
        // the blow-up guards and the momenta read the new state in the same pass.
        let periodic = *self.nb.periodic();
        let shifts = &self.non_pressure;
        let (domain, walls, m) = (self.domain, &self.walls, to_f64(self.fluid.mass));
        let tally = self
            .fluid
            .velocities
            .par_iter_mut()
            .zip(self.fluid.positions.par_iter_mut())
            .zip(self.fluid.accelerations.par_iter().zip(shifts.par_iter()))
            .map(|((v, x), (a, s))| {
                if !continuity {
                    *v += a * dt;
                }
                *x += *v * dt;
                if shifting {
                    *x += s;
                }
                periodic.wrap(x);
                EndOfStep::of(x, v, m, domain.as_ref(), walls)
            })
            .reduce(EndOfStep::default, EndOfStep::add);
        // A failed step is not counted: the clock and the step count stay where it began.
        if tally.non_finite > 0 {
            return Err(self.non_finite_error());
        }
        if tally.escaped > 0 {
            return Err(self.escape_error());
        }
        if continuity {
            // ρ^{n+1} = ρ^n + Δt dρ/dt, the rates from the step's start as the accelerations.
            self.fluid
                .densities
                .par_iter_mut()
                .zip(self.density_rates.par_iter())
                .for_each(|(rho, rate)| *rho += *rate * dt);
        }
        self.time += to_f64(dt);
        let (escaped, penetrating) = (tally.escaped, tally.penetrating);
        let (ke, p, l) = (
            tally.kinetic_energy,
            tally.linear_momentum.into(),
            tally.angular_momentum.into(),
        );
        self.stats = StepStats {
            step: self.steps,
            time: self.time,
            dt: to_f64(dt),
            iterations: pressure.iterations,
            solver_density_error: to_f64(pressure.density_error),
            capped: pressure.capped || divergence.capped,
            divergence_iterations: divergence.iterations,
            divergence_error: to_f64(divergence.density_error),
            fluid_fluid_pairs: self.nb.fluid_fluid_pairs(),
            fluid_boundary_pairs: self.nb.fluid_boundary_pairs(),
            active_boundary: self.boundary.active().len(),
            body_pair_evaluations: self.rigid.take_pair_evaluations(),
            max_density_error: errors.max,
            mean_density_error: errors.sum / n as f64,
            near_wall_particles: errors.near_wall,
            near_wall_density_error: if errors.near_wall > 0 {
                errors.near_wall_sum / errors.near_wall as f64
            } else {
                0.0
            },
            kinetic_energy: ke,
            linear_momentum: p,
            angular_momentum: l,
            escaped_particles: escaped,
            penetrating_particles: penetrating,
        };
        self.steps += 1;
        Ok(())
    }

    /// The density errors `ρ_i/ρ0 − 1` of the step's start for its statistics (largest and
    /// summed compression, and the signed errors of the particles beside a wall), after the
    /// blow-up guards on them: a non-finite density, or a compression beyond
    /// `density_error_limit`.
    fn density_errors(&self) -> Result<DensityErrors, SphError> {
        let rho0 = self.params.rest_density;
        let nb = &self.nb;
        let full = self.full_support;
        let (max, sum, near_wall, near_wall_sum) = self
            .fluid
            .densities
            .par_iter()
            .enumerate()
            .map(|(i, &r)| {
                let signed = to_f64(r / rho0 - T::one());
                let e = compression(signed);
                let nbr = nb.of(i);
                let wall = !nbr.boundary.is_empty() && 2 * nbr.fluid.len() > full;
                (e, e, wall as usize, if wall { signed } else { 0.0 })
            })
            .reduce(
                || (0.0, 0.0, 0, 0.0),
                |a, b| (a.0.max(b.0), a.1 + b.1, a.2 + b.2, a.3 + b.3),
            );
        if max == f64::INFINITY {
            return Err(self.non_finite_error());
        }
        if max > to_f64(self.params.density_error_limit) {
            return Err(self.density_limit_error());
        }
        Ok(DensityErrors {
            max,
            sum,
            near_wall,
            near_wall_sum,
        })
    }

    /// `Δt` of eq. (32) ([`step_bounds`]), refused when it is not a positive finite number.
    fn time_step(&self) -> Result<T, SphError> {
        let bounds = step_bounds(
            &self.params,
            &self.viscosity,
            &self.fluid.velocities,
            self.boundary_speed(),
            &self.fluid.accelerations,
            &self.fluid.positions,
        );
        let dt = bounds.dt;
        if !(to_f64(dt).is_finite() && dt > T::zero()) {
            let (cfl, viscous, force) = (
                to_f64(bounds.cfl),
                to_f64(bounds.viscous),
                to_f64(bounds.force),
            );
            return Err(SphError::TimeStep {
                step: self.steps,
                dt: to_f64(dt),
                cfl,
                viscous,
                force,
            });
        }
        Ok(dt)
    }

    /// The step's accelerations (29) into `fluid.accelerations`, with the pressures of
    /// WCSPH's equation of state or of the incompressible solvers' iteration (after DFSPH's
    /// divergence-free solve): the outcomes of the divergence-free solve and of the
    /// pressure solve (WCSPH's explicit pressure: one iteration, never capped).
    fn accelerations(&mut self, dt: T, g: Vector<T, D>) -> (Solve<T>, Solve<T>) {
        let rho0 = self.params.rest_density;
        let extrapolated = self.params.boundary_pressure == BoundaryPressure::Extrapolated;
        if extrapolated {
            self.wall_pressure.prepare(
                &self.nb,
                &self.fluid.positions,
                &self.fluid.densities,
                &self.boundary.positions,
                self.boundary.active(),
                &g,
            );
        } else {
            self.wall_pressure.clear();
        }
        if self.params.solver == SolverKind::Wcsph {
            let eos = wcsph::EquationOfState::new(&self.params);
            eos.pressures(
                &self.fluid.densities,
                &mut self.fluid.pressures,
                &mut self.p_over_rho2,
            );
            if extrapolated {
                let floor = self.params.pressure_floor();
                self.wall_pressure.extrapolate(
                    &self.nb,
                    self.boundary.active(),
                    &self.fluid.pressures,
                    T::one(),
                    |p| {
                        let p = p.max(floor);
                        (p, eos.p_over_rho2(p, eos.density(p)))
                    },
                );
            }
        }
        let divergence = self.divergence_free(dt);
        let (fluid, boundary, visc) = (&self.fluid, &self.boundary, &self.viscosity);
        let viscous = |i: usize, nbr: &crate::neighbors::Neighbors<'_, T, D>| {
            if visc.is_off() {
                g
            } else {
                visc.acceleration(i, nbr, fluid, boundary) + g
            }
        };
        let pressure = match self.params.solver {
            SolverKind::Wcsph => {
                let (q, mb, m) = (&self.p_over_rho2, &boundary.masses, fluid.mass);
                let (qb, c) = (&self.wall_pressure.p_over_rho2, &self.gradient_correction);
                self.nb.par_map(&mut self.non_pressure, |i, nbr| {
                    viscous(i, &nbr) + pressure_acceleration(i, &nbr, m, q, c, mb, qb)
                });
                std::mem::swap(&mut self.non_pressure, &mut self.fluid.accelerations);
                Solve {
                    iterations: 1,
                    ..Solve::default()
                }
            }
            solver => {
                let it = solver.pressure_iteration();
                self.nb
                    .par_map(&mut self.non_pressure, |i, nbr| viscous(i, &nbr));
                let problem = Problem {
                    nb: &self.nb,
                    velocities: &self.fluid.velocities,
                    non_pressure: &self.non_pressure,
                    densities: &self.fluid.densities,
                    boundary_velocities: &self.boundary.velocities,
                    boundary_masses: &self.boundary.masses,
                    correction: &self.gradient_correction,
                    active_boundary: self.boundary.active(),
                    boundary_positions: &self.boundary.positions,
                    gravity: g,
                    mass: self.fluid.mass,
                    rest_density: rho0,
                    target_density: self.pcisph_target,
                    dt,
                    eta: real(it.eta),
                    norm: it.norm,
                    peak_eta: real(it.peak_eta),
                    background_pressure: self.params.background_pressure,
                    pressure_floor: self.params.pressure_floor(),
                    warm_start: real(it.warm_start),
                    min_iterations: it.min_iterations,
                    max_iterations: it.max_iterations,
                };
                let out = Unknowns {
                    pressures: &mut self.fluid.pressures,
                    p_over_rho2: &mut self.p_over_rho2,
                    accelerations: &mut self.fluid.accelerations,
                    wall: extrapolated.then_some(&mut self.wall_pressure),
                    rigid: (!self.rigid.is_empty()).then_some(&mut self.rigid),
                };
                if let SolverKind::Dfsph { .. } = solver {
                    self.dfsph.density_solve(&problem, out)
                } else {
                    self.pcisph.solve(&problem, self.pcisph_prototype, out)
                }
            }
        };
        (divergence, pressure)
    }

    /// DFSPH's first two steps ([`crate::dfsph`]): the factors for `dt` and the
    /// divergence-free solve on the fluid velocities. Nothing for the other solvers.
    fn divergence_free(&mut self, dt: T) -> Solve<T> {
        let SolverKind::Dfsph {
            divergence_eta,
            norm,
            divergence_min_iterations,
            divergence_max_iterations,
            warm_start,
            ..
        } = self.params.solver
        else {
            return Solve::default();
        };
        self.dfsph.factors(
            &self.nb,
            self.fluid.mass,
            &self.boundary.masses,
            self.pcisph_prototype,
            self.full_support,
            dt,
        );
        let problem = Problem {
            nb: &self.nb,
            velocities: &[],
            non_pressure: &[],
            densities: &[],
            boundary_velocities: &self.boundary.velocities,
            boundary_masses: &self.boundary.masses,
            correction: &self.gradient_correction,
            active_boundary: self.boundary.active(),
            boundary_positions: &self.boundary.positions,
            gravity: Vector::<T, D>::zeros(),
            mass: self.fluid.mass,
            rest_density: self.params.rest_density,
            target_density: self.pcisph_target,
            dt,
            eta: real(divergence_eta),
            norm,
            // The peak bound is the constant-density solve's.
            peak_eta: real(f64::INFINITY),
            background_pressure: T::zero(),
            // At a free surface only compressing velocity fields are corrected (`P^v`
            // carries no background pressure); elsewhere the floor is the solver's.
            pressure_floor: if self.params.free_surface {
                T::zero()
            } else {
                self.params.pressure_floor()
            },
            warm_start: real(warm_start),
            min_iterations: divergence_min_iterations,
            max_iterations: divergence_max_iterations,
        };
        let rigid = (!self.rigid.is_empty()).then_some(&mut self.rigid);
        self.dfsph
            .divergence_solve(&problem, &mut self.fluid.velocities, rigid)
    }

    /// The largest boundary particle speed: moving sets' samples (only those sets are
    /// visited) and sliding lids.
    fn boundary_speed(&self) -> T {
        let b = &self.boundary;
        let lids = self
            .containers
            .iter()
            .map(|c| c.lid_velocity.norm())
            .fold(T::zero(), T::max);
        b.sets.iter().filter(|s| !s.is_static).fold(lids, |m, s| {
            m.max(
                b.velocities[s.range.clone()]
                    .par_iter()
                    .map(|v| v.norm())
                    .reduce(T::zero, T::max),
            )
        })
    }
}

/// The density errors of a step's start ([`Simulation::density_errors`]).
struct DensityErrors {
    /// The largest compression `max(ρ_i/ρ0 − 1, 0)`.
    max: f64,
    /// The compressions summed over the fluid.
    sum: f64,
    /// Particles beside a wall (boundary neighbours and more than half a full support of
    /// fluid ones), and their signed errors summed.
    near_wall: usize,
    near_wall_sum: f64,
}

/// The direction of particle shifting, `−Σ_j (m/ρ_j) ∇W_ij − Σ_b V_b ∇W_ib`: down the gradient
/// of the particle concentration (see [`SolverParams::particle_shifting`]).
fn shift<T: Real, const D: usize>(
    n: &crate::neighbors::Neighbors<'_, T, D>,
    f: &FluidParticles<T, D>,
    b: &BoundaryParticles<T, D>,
    rho0: T,
) -> Vector<T, D> {
    let mut s = Vector::<T, D>::zeros();
    for (j, _, g) in n.fluid.iter() {
        s -= g * (f.mass / f.densities[j]);
    }
    for (k, _, g) in n.boundary.iter() {
        s -= g * (b.masses[k] / rho0);
    }
    s
}

/// Points of the lattice of spacing `d` within the support of the origin, the origin excluded.
/// The error for an incompressible solver's bound `key` (`eta`, `peak_eta`) at or below
/// `floor`, the least its stop test can read in `norm` (`why` says what sets it).
fn unreachable_eta(
    solver: &SolverKind,
    key: &str,
    eta: f64,
    norm: &str,
    floor: f64,
    why: String,
) -> SphError {
    let name = match (matches!(solver, SolverKind::Dfsph { .. }), key) {
        (true, "eta") => "dfsph.eta",
        (true, _) => "dfsph.peak_eta",
        (false, "eta") => "pcisph.eta",
        (false, _) => "pcisph.peak_eta",
    };
    SphError::param(
        name,
        eta,
        format!("cannot be met in the {norm} norm: {why}; use an eta above {floor:.3e}"),
    )
}

fn lattice_neighbours<T: Real, const D: usize>(kernel: &CubicSpline<T, D>, d: T) -> usize {
    let n = to_f64(kernel.support() / d).ceil() as i64;
    let r2 = to_f64(kernel.support_sq() / (d * d));
    let mut count = 0;
    crate::grid::for_each_coord([-n; D], [n; D], |c| {
        let dist2: i64 = c.iter().map(|k| k * k).sum();
        count += (dist2 > 0 && (dist2 as f64) < r2) as usize;
    });
    count
}
