//! Building a simulation from a [`Scene`]: the checks the solver does not make (once per
//! build), the solver settings, the particles of every fluid block and container, and the
//! rigid bodies inserted into a rapier world for the coupling.

mod bodies;

use crate::scene::{Lattice, Scene, SceneError};
use sph_core::budget::available_memory;
use sph_core::{Real, SimulationBuilder, SphError, Vector};

impl Scene {
    /// Checks the scene without building it: its shape (dimension, vector lengths, lattices,
    /// periods) and the solver's range checks of its numbers (spacing, densities, sound
    /// speed, CFL factors, ...). No particle is generated.
    pub fn check(&self) -> Result<(), SceneError> {
        self.check_structure()?;
        let params = match self.dimension {
            2 => self.configured::<f64, 2>().params_mut().validate(),
            _ => self.configured::<f64, 3>().params_mut().validate(),
        };
        params.map_err(|source| self.solver_error(source))
    }

    /// The checks the solver does not make: dimension, vector lengths, lattices, periods,
    /// durations. Building runs these once.
    fn check_structure(&self) -> Result<(), SceneError> {
        if self.dimension != 2 && self.dimension != 3 {
            return Err(self.invalid("dimension", format!("{} is not 2 or 3", self.dimension)));
        }
        if self.fluid.is_empty() {
            return Err(self.invalid("fluid", "no fluid block: add at least one [[fluid]] table"));
        }
        let d = self.dimension;
        let check_vec = |key: String, v: &[f64]| {
            if v.len() != d {
                Err(self.invalid(key, format!("expected {d} components, got {}", v.len())))
            } else if v.iter().any(|x| !x.is_finite()) {
                Err(self.invalid(key, format!("{v:?} is not finite")))
            } else {
                Ok(())
            }
        };
        if let Some(g) = &self.gravity {
            check_vec("gravity".into(), g)?;
        }
        for (k, b) in self.fluid.iter().enumerate() {
            check_vec(format!("fluid[{k}].min"), &b.min)?;
            check_vec(format!("fluid[{k}].max"), &b.max)?;
            if let Some(v) = &b.velocity {
                check_vec(format!("fluid[{k}].velocity"), v)?;
            }
            if let Some(u) = b.taylor_green_speed {
                if d != 2 || !u.is_finite() {
                    return Err(self.invalid(
                        format!("fluid[{k}].taylor_green_speed"),
                        format!("{u}: the vortex is 2D and its speed must be finite"),
                    ));
                }
            }
            match b.lattice {
                Lattice::Square => {}
                Lattice::Turned if d == 2 => {
                    // Across a periodic seam the turned lattice continues only over sides
                    // that are multiples of 5 d.
                    for (axis, name, _) in self.periodic.axes() {
                        let fives = (b.max[axis] - b.min[axis]) / (5.0 * self.spacing);
                        if (fives - fives.round()).abs() > 1e-6 || fives.round() < 1.0 {
                            return Err(self.invalid(
                                format!("fluid[{k}].lattice"),
                                format!("\"turned\": the block's side along {name} ({} m) must be a multiple of 5 x spacing ({} m)", b.max[axis] - b.min[axis], 5.0 * self.spacing),
                            ));
                        }
                    }
                }
                Lattice::Turned => {
                    return Err(
                        self.invalid(format!("fluid[{k}].lattice"), "\"turned\" is a 2D lattice")
                    )
                }
            }
        }
        for (k, c) in self.container.iter().enumerate() {
            check_vec(format!("container[{k}].min"), &c.min)?;
            check_vec(format!("container[{k}].max"), &c.max)?;
            if let Some(v) = &c.lid_velocity {
                check_vec(format!("container[{k}].lid_velocity"), v)?;
                if c.open_top {
                    return Err(self.invalid(
                        format!("container[{k}].lid_velocity"),
                        "an open-topped container has no lid",
                    ));
                }
            }
        }
        for (axis, key, range) in self.periodic.axes() {
            if axis >= d {
                return Err(self.invalid(key, format!("the scene is {d}D")));
            }
            if range.len() != 2 || range[0].partial_cmp(&range[1]) != Some(std::cmp::Ordering::Less)
            {
                return Err(
                    self.invalid(key, format!("{range:?} is not [min, max] with min < max"))
                );
            }
        }
        if let Some(t) = self.run.end_time {
            if !(t.is_finite() && t > 0.0) {
                return Err(self.invalid("run.end_time", format!("{t} must be finite and > 0")));
            }
        }
        if let Some(cfl) = self.dfsph.cfl {
            // Checked here: the solver would name `time_step.cfl` for it.
            if !(cfl > 0.0 && cfl < 1.0) {
                return Err(self.invalid("dfsph.cfl", format!("{cfl} must lie in (0, 1)")));
            }
        }
        if let Some(head) = self.pcisph.head {
            // Checked here: the solver would name `time_step.head` for it.
            if !(head.is_finite() && head >= 0.0) {
                return Err(self.invalid("pcisph.head", format!("{head} must be finite and >= 0")));
            }
        }
        if !(self.reorder_interval >= 1.0 && self.reorder_interval.fract() == 0.0) {
            return Err(self.invalid(
                "reorder_interval",
                format!("{} must be a whole number >= 1", self.reorder_interval),
            ));
        }
        Ok(())
    }

    fn solver_error(&self, source: SphError) -> SceneError {
        SceneError::Solver {
            path: self.origin(),
            source,
        }
    }

    /// Builds the simulation in precision `T` and dimension `D` (which must match
    /// `dimension`), without bodies (see [`Self::build_coupled_2d`] for scenes with bodies).
    pub fn build<T: Real, const D: usize>(&self) -> Result<sph_core::Simulation<T, D>, SceneError> {
        if !self.body.is_empty() {
            return Err(self.invalid(
                "body",
                "this scene has bodies: build it with build_coupled_2d / build_coupled_3d",
            ));
        }
        self.fluid::<T, D>()?
            .build()
            .map_err(|source| self.solver_error(source))
    }

    /// Builds a 2D scene with its bodies coupled through rapier2d.
    pub fn build_coupled_2d<T: Real>(&self) -> Result<sph_coupling::Coupled2<T>, SceneError> {
        let fluid = self.fluid::<T, 2>()?;
        let (world, specs) = bodies::dim2::insert(self)?;
        let mut coupled =
            sph_coupling::Coupled::new(fluid, world, specs).map_err(|e| self.coupling_error(e))?;
        coupled.set_mode(self.coupling.mode);
        Ok(coupled)
    }

    /// Builds a 3D scene with its bodies coupled through rapier3d.
    pub fn build_coupled_3d<T: Real>(&self) -> Result<sph_coupling::Coupled3<T>, SceneError> {
        let fluid = self.fluid::<T, 3>()?;
        let (world, specs) = bodies::dim3::insert(self)?;
        let mut coupled =
            sph_coupling::Coupled::new(fluid, world, specs).map_err(|e| self.coupling_error(e))?;
        coupled.set_mode(self.coupling.mode);
        Ok(coupled)
    }

    fn coupling_error(&self, e: sph_coupling::CouplingError) -> SceneError {
        match e {
            sph_coupling::CouplingError::Fluid(source) => self.solver_error(source),
            source => SceneError::Coupling {
                path: self.origin(),
                source,
            },
        }
    }

    /// The fluid part of the scene as a builder, its structure and numbers checked.
    fn fluid<T: Real, const D: usize>(&self) -> Result<SimulationBuilder<T, D>, SceneError> {
        self.check_structure()?;
        if D != self.dimension {
            return Err(self.invalid(
                "dimension",
                format!("scene is {}D, built as {D}D", self.dimension),
            ));
        }
        let mut b = self.configured::<T, D>();
        // The numbers first (in the build's precision): the particles below are generated
        // from the spacing. The solver's build repeats this cheap check on its own.
        b.params_mut()
            .validate()
            .map_err(|source| self.solver_error(source))?;
        let v = |x: &[f64]| Vector::<T, D>::from_fn(|a, _| sph_core::real(x[a]));
        let r = sph_core::real::<T>;
        // Lattice blocks other than the square one are generated here, point by point:
        // their count is checked first, so a tiny spacing is an error, not a hang.
        if self
            .fluid
            .iter()
            .any(|f| f.lattice != Lattice::Square || f.taylor_green_speed.is_some())
        {
            let count: f64 = self
                .fluid
                .iter()
                .map(|f| {
                    (0..D)
                        .map(|a| ((f.max[a] - f.min[a]) / self.spacing).abs().floor() + 1.0)
                        .product::<f64>()
                })
                .sum();
            sph_core::budget::check_particle_budget(b.params_mut(), count, 0.0)
                .map_err(|source| self.solver_error(source))?;
        }
        for f in &self.fluid {
            let vel = f
                .velocity
                .as_deref()
                .map(v)
                .unwrap_or_else(Vector::<T, D>::zeros);
            let (lo, hi) = (v(&f.min), v(&f.max));
            match (f.taylor_green_speed, f.lattice) {
                (None, Lattice::Square) => b = b.fluid_block_with_velocity(lo, hi, vel),
                (u, lattice) => {
                    let points = if lattice == Lattice::Turned {
                        turned_lattice(&lo, &hi, self.spacing)
                    } else {
                        sph_core::sampling::lattice_block(&lo, &hi, r(self.spacing))
                    };
                    let swirl = |x: &Vector<T, D>| {
                        u.map_or_else(Vector::<T, D>::zeros, |u| taylor_green(x, &lo, &hi, u))
                    };
                    b = b.fluid_particles(points.into_iter().map(|x| (x, vel + swirl(&x))));
                }
            }
        }
        for c in &self.container {
            b = match &c.lid_velocity {
                Some(lid) => b.container_with_lid(v(&c.min), v(&c.max), v(lid)),
                None => b.container(v(&c.min), v(&c.max), c.open_top),
            };
        }
        for (axis, _, range) in self.periodic.axes() {
            b = b.periodic(axis, r(range[0]), r(range[1]));
        }
        Ok(b)
    }

    /// A builder with the scene's solver settings and no particles.
    fn configured<T: Real, const D: usize>(&self) -> SimulationBuilder<T, D> {
        let v = |x: &[f64]| Vector::<T, D>::from_fn(|a, _| sph_core::real(x[a]));
        let r = sph_core::real::<T>;
        let mut b = SimulationBuilder::<T, D>::new(r(self.spacing), r(self.rest_density))
            .solver(self.solver_kind())
            .boundary_model(self.boundary)
            .sound_speed(r(self.sound_speed))
            .viscosity(r(self.viscosity))
            .gravity_ramp(r(self.gravity_ramp))
            .wall_spacing_ratio(r(self.wall_spacing));
        if let Some(g) = &self.gravity {
            b = b.gravity(v(g));
        }
        {
            let p = b.params_mut();
            p.smoothing_ratio = r(self.smoothing_ratio);
            p.cfl = r(self.step_cfl());
            p.viscous_cfl = r(self.time_step.viscous);
            p.force_cfl = r(self.time_step.force);
            p.head_cfl = r(self.step_head());
            p.max_dt = r(self.time_step.max_dt);
            p.reorder_interval = self.reorder_interval as u32;
            p.neighbor_skin = self.neighbor_skin.map(r);
            p.memory_limit_bytes = self
                .memory_limit_mib
                .map(|m| m << 20)
                .or_else(available_memory);
            p.density_error_limit = r(self.density_error_limit);
        }
        {
            let p = b.params_mut();
            p.kinematic_viscosity = r(self.kinematic_viscosity);
            p.boundary_viscosity = r(self.boundary_viscosity);
            p.background_pressure = r(self.background_pressure);
            p.free_surface = self.free_surface;
            p.particle_shifting = r(self.particle_shifting);
            p.boundary_pressure = self.boundary_pressure;
            p.pressure_gradient = self.pressure_gradient;
            p.density_form = self.density_form;
            p.density_diffusion = r(self.density_diffusion);
        }
        b
    }
}

/// `sampling::turned_lattice_block` over `[lo, hi]` (2D; the caller has checked the
/// dimension).
fn turned_lattice<T: Real, const D: usize>(
    lo: &Vector<T, D>,
    hi: &Vector<T, D>,
    d: f64,
) -> Vec<Vector<T, D>> {
    let flat =
        |x: &Vector<T, D>| Vector::<f64, 2>::new(sph_core::to_f64(x[0]), sph_core::to_f64(x[1]));
    sph_core::sampling::turned_lattice_block(&flat(lo), &flat(hi), d)
        .into_iter()
        .map(|p| Vector::<T, D>::from_fn(|a, _| sph_core::real(p[a])))
        .collect()
}

/// Velocity of the Taylor-Green vortex of speed `u` with period `[lo, hi]` at `x` (2D; the
/// caller has checked the dimension): `(−U cos kx sin ky, U sin kx cos ky)`.
fn taylor_green<T: Real, const D: usize>(
    x: &Vector<T, D>,
    lo: &Vector<T, D>,
    hi: &Vector<T, D>,
    u: f64,
) -> Vector<T, D> {
    let phase =
        |a: usize| 2.0 * std::f64::consts::PI * sph_core::to_f64((x[a] - lo[a]) / (hi[a] - lo[a]));
    let (kx, ky) = (phase(0), phase(1));
    let mut out = Vector::<T, D>::zeros();
    out[0] = sph_core::real(-u * kx.cos() * ky.sin());
    out[1] = sph_core::real(u * kx.sin() * ky.cos());
    out
}
