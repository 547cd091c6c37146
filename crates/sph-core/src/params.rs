//! Solver parameters and their validation.

use crate::boundary::BoundaryModel;
use crate::continuity::DensityForm;
use crate::error::SphError;
use crate::wall_pressure::BoundaryPressure;
use crate::{to_f64, Real, Vector};

/// Which pressure solver advances the fluid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SolverKind {
    /// Weakly compressible SPH (Becker & Teschner 2007): equation of state (3).
    Wcsph,
    /// Predictive-corrective incompressible SPH (Solenthaler & Pajarola 2009).
    Pcisph {
        /// Target density error `η`, e.g. 0.01 for 1%, in the norm `norm`.
        eta: f64,
        /// Which norm of the predicted compressions `max(ρ*_i/ρ0 − 1, 0)` must fall below `η`.
        norm: DensityNorm,
        /// Bound on the largest predicted compression, beside `η` in `norm` (∞: none).
        peak_eta: f64,
        /// Iterations always performed.
        min_iterations: u32,
        /// Iterations never exceeded (the step reports when η was not reached).
        max_iterations: u32,
        /// Fraction `γ ∈ [0, 1)` of the previous step's pressures to start from (see
        /// [`crate::pcisph`]; 0, the cold start of Solenthaler & Pajarola, by default).
        warm_start: f64,
    },
    /// Divergence-free SPH (Bender & Koschier 2015, 2017): a divergence-free solve on the
    /// velocities and a constant-density solve per step ([`crate::dfsph`]).
    Dfsph {
        /// Target density error `η` of the constant-density solve, in the norm `norm`.
        eta: f64,
        /// Bound `η_v` on the density change per step, `Δt Dρ/Dt / ρ0`, of the
        /// divergence-free solve, in the norm `norm`.
        divergence_eta: f64,
        /// Norm of both stop tests (the mean in Bender & Koschier).
        norm: DensityNorm,
        /// Bound on the largest predicted compression of the constant-density solve, beside
        /// `η` in `norm` (∞: none; see [`DensityNorm`]).
        peak_eta: f64,
        /// Iterations always performed by the constant-density solve.
        min_iterations: u32,
        /// Iterations never exceeded by the constant-density solve.
        max_iterations: u32,
        /// Iterations always performed by the divergence-free solve (when it runs).
        divergence_min_iterations: u32,
        /// Iterations never exceeded by the divergence-free solve (0 turns it off).
        divergence_max_iterations: u32,
        /// Fraction `γ ∈ [0, 1]` of the previous step's pressures both solves start from.
        warm_start: f64,
    },
}

/// The norm of the predicted compressions `e_i = max(ρ*_i/ρ0 − 1, 0)` that PCISPH's stop
/// criterion bounds by `η`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "lowercase")
)]
pub enum DensityNorm {
    /// `max_i e_i < η`: no particle compressed by more than `η` (the default).
    Max,
    /// `(1/N) Σ_i e_i < η`: the mean compression, the criterion of SPlisHSPlasH's PCISPH
    /// and DFSPH and of IISPH. Cheaper, but single particles may stay compressed by
    /// several `η` (impacts, corners, a fluid row pinched between two solids). A bound on
    /// the largest compression beside it (`peak_eta`, off by default) holds those.
    Mean,
}

/// The settings of a constant-density pressure iteration ([`SolverKind::pressure_iteration`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PressureIteration {
    /// Target `η` in `norm`.
    pub eta: f64,
    /// The norm `η` bounds.
    pub norm: DensityNorm,
    /// Bound on the largest predicted compression (∞: none).
    pub peak_eta: f64,
    /// Iterations always performed.
    pub min_iterations: u32,
    /// Iterations never exceeded.
    pub max_iterations: u32,
    /// Fraction of the previous step's pressures to start from.
    pub warm_start: f64,
}

impl SolverKind {
    /// PCISPH with target `eta` on the max norm, the default iteration bounds (2..=100)
    /// and a cold start.
    pub fn pcisph(eta: f64) -> Self {
        SolverKind::Pcisph {
            eta,
            norm: DensityNorm::Max,
            peak_eta: f64::INFINITY,
            min_iterations: 2,
            max_iterations: 100,
            warm_start: 0.0,
        }
    }

    /// DFSPH with target `eta` on the mean norm, `η_v` = `eta`, iteration bounds 2..=100
    /// for the constant-density solve and 1..=100 for the divergence-free solve (the
    /// minima of Bender & Koschier's implementation in SPlisHSPlasH), and a warm start of ¼
    /// ([`crate::dfsph`]: ½, SPlisHSPlasH's, does not let a tank settle).
    ///
    /// One divergence-free iteration suffices where its first stop test passes: that test
    /// reads the warm-started velocities before the iteration's correction, so the step
    /// leaves with a divergence error at most the one measured. A second forced iteration
    /// costs two passes over the pairs (8% of a 2D dam-break step's instructions,
    /// docs/results.md) and removes error the bound already allows.
    pub fn dfsph(eta: f64) -> Self {
        SolverKind::Dfsph {
            eta,
            divergence_eta: eta,
            norm: DensityNorm::Mean,
            peak_eta: f64::INFINITY,
            min_iterations: 2,
            max_iterations: 100,
            divergence_min_iterations: 1,
            divergence_max_iterations: 100,
            warm_start: 0.25,
        }
    }

    /// True for the solvers that iterate on pressures (PCISPH, DFSPH): their step is bounded
    /// by the flow's speed, not the sound speed.
    pub fn is_incompressible(&self) -> bool {
        !matches!(self, SolverKind::Wcsph)
    }

    /// The constant-density iteration's settings; WCSPH iterates nothing (`η = ∞`, no
    /// iterations).
    pub fn pressure_iteration(&self) -> PressureIteration {
        match *self {
            SolverKind::Wcsph => PressureIteration {
                eta: f64::INFINITY,
                norm: DensityNorm::Max,
                peak_eta: f64::INFINITY,
                min_iterations: 0,
                max_iterations: 0,
                warm_start: 0.0,
            },
            SolverKind::Pcisph {
                eta,
                norm,
                peak_eta,
                min_iterations,
                max_iterations,
                warm_start,
            }
            | SolverKind::Dfsph {
                eta,
                norm,
                peak_eta,
                min_iterations,
                max_iterations,
                warm_start,
                ..
            } => PressureIteration {
                eta,
                norm,
                peak_eta,
                min_iterations,
                max_iterations,
                warm_start,
            },
        }
    }

    /// Name used in scenes and on the command line.
    pub fn name(&self) -> &'static str {
        match self {
            SolverKind::Wcsph => "wcsph",
            SolverKind::Pcisph { .. } => "pcisph",
            SolverKind::Dfsph { .. } => "dfsph",
        }
    }
}

/// Everything that sets up the solver, in SI units.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverParams<T: Real, const D: usize> {
    /// Fluid particle spacing `d` (m); particle mass is `ρ0 d^D`.
    pub spacing: T,
    /// Rest density `ρ0` (kg/m^D).
    pub rest_density: T,
    /// Smoothing length over spacing, `h/d` (support radius `2h`).
    pub smoothing_ratio: T,
    /// Numerical speed of sound `c` (m/s): in eq. (3) for WCSPH, and in the artificial
    /// viscosity (9), (17) and the CFL bound (30) for both solvers (PCISPH: viscosity only).
    pub sound_speed: T,
    /// Artificial viscosity `α` of eqs. (9) and (17).
    pub viscosity_alpha: T,
    /// Laminar kinematic viscosity `ν` (m²/s), acting between all pairs (see
    /// [`crate::forces::Viscosity`]); 0 by default, leaving only the artificial viscosity.
    pub kinematic_viscosity: T,
    /// Factor on both viscosities between fluid and boundary particles (eq. 18 and the
    /// laminar term), 1 by default: 0 makes walls and bodies free-slip (they push only
    /// through pressure), above 1 rougher. DualSPHysics's `ViscoBoundFactor`.
    pub boundary_viscosity: T,
    /// Background pressure `p_b` (Pa): the pressure may fall to `−p_b` instead of being
    /// clamped at zero (see [`crate::wcsph::EquationOfState`]); 0 by default, for free
    /// surfaces. Flows without a free surface use a few percent of `ρ0 c²`.
    pub background_pressure: T,
    /// True (the default) where the fluid may have a free surface: pressures are clamped at
    /// `−p_b` there, so that surface particles, whose supports are only partly filled and
    /// read `ρ < ρ0`, do not pull the surface together. False for a fluid that fills its
    /// domain (periodic or closed): the pressure is not clamped, and may fall as far below
    /// its mean as the flow needs, as the exact `p = −ρ0 U²/4 (cos 2kx + cos 2ky)` of the
    /// Taylor-Green vortex does in its cores.
    pub free_surface: bool,
    /// Particle shifting coefficient `A` (0: off, the default): after each step particles
    /// move by `δx_i = −A h U Δt Σ_j V_j ∇W_ij` down their concentration gradient, `U` the
    /// largest speed (after Xu et al. 2009 and Skillen et al. 2013, who scale by the local
    /// speed; the global one also reaches stagnation points, where lattices tear first).
    /// It keeps the distribution uniform where plain SPH lets particles cluster along
    /// streamlines (the Taylor-Green vortex: `A = 10` there). Meant for flows without a free
    /// surface, where the gradient of an incomplete support would push surface particles
    /// outwards.
    pub particle_shifting: T,
    /// Gravity (m/s²).
    pub gravity: Vector<T, D>,
    /// Time (s) over which gravity ramps up from zero as `½(1 − cos(π t/T))`; 0 applies it
    /// at once. A ramp several acoustic periods long loads a WCSPH column quasi-statically
    /// instead of ringing its barely damped acoustic mode (Monaghan's gravity ramp).
    pub gravity_ramp: T,
    /// Pressure solver.
    pub solver: SolverKind,
    /// Boundary model.
    pub boundary_model: BoundaryModel,
    /// How walls take part in the pressure force: eq. (16) (the default) or extrapolated
    /// wall pressures (see [`crate::wall_pressure`]).
    pub boundary_pressure: BoundaryPressure,
    /// How the pressure sums turn pressures into forces ([`crate::PressureGradient`]).
    pub pressure_gradient: crate::PressureGradient,
    /// WCSPH's densities: eq. (15) every step (the default) or the continuity equation with
    /// δ-SPH diffusion ([`crate::continuity`]). The incompressible solvers need eq. (15).
    pub density_form: DensityForm,
    /// `δ` of the continuity form's density diffusion (0 turns it off). 0.5 by default: the
    /// settled `hydrostatic_2d` tank's single-frame interior pressure error is 1.9%, 2.0%,
    /// 1.4% and 0.9% of `ρ0 g H` at δ = 0, 0.1 (the literature's value), 0.2 and 0.5
    /// (docs/modelling.md). The summation form has no use for it.
    pub density_diffusion: T,
    /// CFL factor `C_cfl` of eq. (30).
    pub cfl: T,
    /// Viscous factor `C_ν` of eq. (31).
    pub viscous_cfl: T,
    /// Force factor for the PCISPH bound `Δt ≤ C_f √(h/|a|max)` (Ihmsen et al. 2010).
    pub force_cfl: T,
    /// Head factor `C_H` of the incompressible solvers' bound `Δt ≤ C_H h/√(|g| H)`, `H` the
    /// fluid's extent along gravity ([`crate::timestep::step_bounds`]); 0 (the default)
    /// leaves it out.
    pub head_cfl: T,
    /// Upper bound on `Δt` (s).
    pub max_dt: T,
    /// Steps between Z-order reorderings of the fluid arrays (at the next list rebuild).
    pub reorder_interval: u32,
    /// Verlet skin of the neighbour candidate lists, in spacings: lists hold candidates
    /// within `2h + skin·d` and are rebuilt once a particle has moved `skin·d/2`. 0 searches
    /// the grid every step. `None` picks per solver ([`Self::skin`]).
    pub neighbor_skin: Option<T>,
    /// Refuse to build scenes estimated to need more than this many bytes.
    pub memory_limit_bytes: Option<u64>,
    /// Blow-up guard: a step in which some particle is compressed beyond `(1 + limit) ρ0`
    /// (the density error `ρ/ρ0 − 1` of the statistics) stops with
    /// [`crate::SphError::DensityLimit`]. The default 1.0, twice the rest density, is far
    /// beyond any weakly compressible flow (a few percent) and is reached only when the
    /// state has broken down.
    pub density_error_limit: T,
}

impl<T: Real, const D: usize> SolverParams<T, D> {
    /// Defaults for spacing `d` and rest density `ρ0`: WCSPH, `c` = 20 m/s, `α` = 0.02,
    /// `h = d`, `C_cfl = C_ν = 0.4`, gravity −9.81 m/s² along the last axis.
    pub fn new(spacing: T, rest_density: T) -> Self {
        let mut gravity = Vector::<T, D>::zeros();
        gravity[D - 1] = crate::real(-9.81);
        SolverParams {
            spacing,
            rest_density,
            smoothing_ratio: T::one(),
            sound_speed: crate::real(20.0),
            viscosity_alpha: crate::real(0.02),
            kinematic_viscosity: T::zero(),
            boundary_viscosity: T::one(),
            background_pressure: T::zero(),
            free_surface: true,
            particle_shifting: T::zero(),
            gravity,
            gravity_ramp: T::zero(),
            solver: SolverKind::Wcsph,
            boundary_model: BoundaryModel::Single,
            boundary_pressure: BoundaryPressure::OneSided,
            pressure_gradient: crate::PressureGradient::Symmetric,
            density_form: DensityForm::Summation,
            density_diffusion: crate::real(0.5),
            cfl: crate::real(0.4),
            viscous_cfl: crate::real(0.4),
            force_cfl: crate::real(0.25),
            head_cfl: T::zero(),
            max_dt: crate::real(0.005),
            reorder_interval: 10,
            neighbor_skin: None,
            memory_limit_bytes: None,
            density_error_limit: T::one(),
        }
    }

    /// Smoothing length `h`.
    pub fn h(&self) -> T {
        self.spacing * self.smoothing_ratio
    }

    /// Gravity at time `t`, with the ramp applied.
    pub fn gravity_at(&self, t: f64) -> Vector<T, D> {
        let ramp = to_f64(self.gravity_ramp);
        if t >= ramp {
            return self.gravity;
        }
        self.gravity * crate::real::<T>(0.5 * (1.0 - (std::f64::consts::PI * t / ramp).cos()))
    }

    /// The Verlet skin in metres. By default 0.3 d for WCSPH, whose small steps move
    /// particles a few hundredths of a spacing, so one list serves several steps (1.5x fewer
    /// instructions per step on the 20k dam break); 0 for PCISPH, whose steps are long
    /// enough that lists would be rebuilt every step anyway.
    pub fn skin(&self) -> T {
        let ratio = self.neighbor_skin.unwrap_or_else(|| match self.solver {
            SolverKind::Wcsph => crate::real(0.3),
            SolverKind::Pcisph { .. } | SolverKind::Dfsph { .. } => T::zero(),
        });
        ratio * self.spacing
    }

    /// The least pressure `p` (Pa, relative to `p_b`): `−p_b` with a free surface, unbounded
    /// (`−T::MAX`) without (see [`Self::free_surface`]).
    pub fn pressure_floor(&self) -> T {
        if self.free_surface {
            -self.background_pressure
        } else {
            -T::max_value().unwrap_or_else(|| crate::real(f64::MAX))
        }
    }

    /// Fluid particle mass `ρ0 d^D`.
    pub fn particle_mass(&self) -> T {
        self.rest_density * self.spacing.powi(D as i32)
    }

    /// Checks every value is finite and in range.
    pub fn validate(&self) -> Result<(), SphError> {
        if D != 2 && D != 3 {
            return Err(SphError::param("dimension", D, "must be 2 or 3"));
        }
        positive("spacing", self.spacing)?;
        positive("rest_density", self.rest_density)?;
        positive("smoothing_ratio", self.smoothing_ratio)?;
        // The kernel's normalisation 1/h^D and the particle mass ρ0 d^D must be finite and
        // non-zero in the run's precision (a spacing of 1e-20 underflows h³ in f32).
        let hd = self.h().powi(D as i32);
        let mass = self.particle_mass();
        let representable = |v: f64| v > 0.0 && v.is_finite();
        if !(representable(to_f64(hd))
            && representable(to_f64(T::one() / hd))
            && representable(to_f64(mass)))
        {
            return Err(SphError::param(
                "spacing",
                format!("{:e}", to_f64(self.spacing)),
                "is out of this precision's range: the kernel normalisation 1/h^D or the \
                 particle mass ρ0 d^D is not a finite non-zero number",
            ));
        }
        positive("sound_speed", self.sound_speed)?;
        positive("max_dt", self.max_dt)?;
        positive("density_error_limit", self.density_error_limit)?;
        for (name, v) in [
            ("viscosity", self.viscosity_alpha),
            ("kinematic_viscosity", self.kinematic_viscosity),
            ("boundary_viscosity", self.boundary_viscosity),
            ("background_pressure", self.background_pressure),
            ("particle_shifting", self.particle_shifting),
            ("density_diffusion", self.density_diffusion),
            ("time_step.head", self.head_cfl),
        ] {
            let v = to_f64(v);
            if !v.is_finite() || v < 0.0 {
                return Err(SphError::param(name, v, "must be finite and >= 0"));
            }
        }
        for (name, v) in [
            ("time_step.cfl", self.cfl),
            ("time_step.viscous", self.viscous_cfl),
            ("time_step.force", self.force_cfl),
        ] {
            let v = to_f64(v);
            if !(v > 0.0 && v < 1.0) {
                return Err(SphError::param(name, v, "must lie in (0, 1)"));
            }
        }
        let ramp = to_f64(self.gravity_ramp);
        if !(ramp.is_finite() && ramp >= 0.0) {
            return Err(SphError::param(
                "gravity_ramp",
                ramp,
                "must be finite and >= 0",
            ));
        }
        if self.gravity.iter().any(|g| !to_f64(*g).is_finite()) {
            return Err(SphError::param(
                "gravity",
                format!("{:?}", self.gravity.as_slice()),
                "must be finite",
            ));
        }
        if let SolverKind::Pcisph {
            eta,
            peak_eta,
            min_iterations,
            max_iterations,
            warm_start,
            ..
        } = self.solver
        {
            if !(0.0..1.0).contains(&warm_start) {
                return Err(SphError::param(
                    "pcisph.warm_start",
                    warm_start,
                    "must lie in [0, 1)",
                ));
            }
            if !(eta > 0.0 && eta < 1.0) {
                return Err(SphError::param("pcisph.eta", eta, "must lie in (0, 1)"));
            }
            check_peak_eta("pcisph.peak_eta", peak_eta)?;
            if max_iterations == 0 || min_iterations > max_iterations {
                return Err(SphError::param(
                    "pcisph.max_iterations",
                    max_iterations,
                    "must be >= 1 and >= pcisph.min_iterations",
                ));
            }
        }
        if let SolverKind::Dfsph {
            eta,
            divergence_eta,
            peak_eta,
            min_iterations,
            max_iterations,
            divergence_min_iterations,
            divergence_max_iterations,
            warm_start,
            ..
        } = self.solver
        {
            if !(0.0..=1.0).contains(&warm_start) {
                return Err(SphError::param(
                    "dfsph.warm_start",
                    warm_start,
                    "must lie in [0, 1]",
                ));
            }
            for (key, v) in [("dfsph.eta", eta), ("dfsph.divergence_eta", divergence_eta)] {
                if !(v > 0.0 && v < 1.0) {
                    return Err(SphError::param(key, v, "must lie in (0, 1)"));
                }
            }
            check_peak_eta("dfsph.peak_eta", peak_eta)?;
            if max_iterations == 0 || min_iterations > max_iterations {
                return Err(SphError::param(
                    "dfsph.max_iterations",
                    max_iterations,
                    "must be >= 1 and >= dfsph.min_iterations",
                ));
            }
            if divergence_min_iterations == 0 {
                return Err(SphError::param(
                    "dfsph.divergence_min_iterations",
                    divergence_min_iterations,
                    "must be >= 1 (divergence_max_iterations = 0 turns the solve off)",
                ));
            }
            if divergence_max_iterations != 0
                && divergence_min_iterations > divergence_max_iterations
            {
                return Err(SphError::param(
                    "dfsph.divergence_max_iterations",
                    divergence_max_iterations,
                    "must be 0 (no divergence-free solve) or >= dfsph.divergence_min_iterations",
                ));
            }
        }
        if self.density_form == DensityForm::Continuity && self.solver != SolverKind::Wcsph {
            return Err(SphError::param(
                "density_form",
                self.density_form.name(),
                format!(
                    "is WCSPH's: solver {} finds its pressures from eq. (15)'s densities; use \
                     \"summation\" or solver \"wcsph\"",
                    self.solver.name()
                ),
            ));
        }
        if self.density_form == DensityForm::Continuity
            && self.boundary_pressure != BoundaryPressure::Extrapolated
        {
            return Err(SphError::param(
                "density_form",
                self.density_form.name(),
                format!(
                    "needs boundary_pressure \"extrapolated\" (it is \"{}\"): under eq. (16) \
                     the wall pushes with the fluid particle's own pressure, which the continuity \
                     form does not raise as a particle nears the wall, and the tank's corners leak",
                    self.boundary_pressure.name()
                ),
            ));
        }
        if self.pressure_gradient == crate::PressureGradient::Renormalised
            && self.boundary_pressure == BoundaryPressure::Extrapolated
        {
            return Err(SphError::param(
                "pressure_gradient",
                self.pressure_gradient.name(),
                "is not combined with boundary_pressure \"extrapolated\": the walls' pressures \
                 are extrapolated from the uncorrected fluid pressures, and the pair sums would \
                 weigh the two sides of a wall pair differently; use \"symmetric\" or \
                 boundary_pressure \"one-sided\"",
            ));
        }
        let skin = to_f64(self.skin());
        if !(skin.is_finite() && skin >= 0.0) {
            return Err(SphError::param(
                "neighbor_skin",
                skin,
                "must be finite and >= 0",
            ));
        }
        if self.reorder_interval == 0 {
            return Err(SphError::param("reorder_interval", 0, "must be >= 1"));
        }
        Ok(())
    }
}

fn positive<T: Real>(name: &'static str, v: T) -> Result<(), SphError> {
    let v = to_f64(v);
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(SphError::param(name, v, "must be finite and > 0"))
    }
}

/// A bound on the largest compression must be positive (`+∞`: none).
fn check_peak_eta(key: &'static str, peak_eta: f64) -> Result<(), SphError> {
    if peak_eta > 0.0 {
        Ok(())
    } else {
        Err(SphError::param(key, peak_eta, "must be > 0"))
    }
}
