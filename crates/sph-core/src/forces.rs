//! The SPH sums shared by both solvers: density (15), pressure accelerations (28) + (16),
//! artificial viscosity (9)-(10) + (17)-(18), and the boundary reactions (19)-(22), (24).
//!
//! Pressure enters every pressure sum as `P_i = p_i/ρ_i²` (WCSPH) or `p_i/ρ0²` (PCISPH), so
//! the fluid's acceleration and the boundary's reaction use the very same value and
//! action equals reaction to round-off (eq. 23).

use crate::boundary::BoundaryParticles;
use crate::fluid::FluidParticles;
use crate::kernel::CubicSpline;
use crate::neighbors::{NeighborSearch, Neighbors};
use crate::{real, Real, Vector};

/// Density of every fluid particle, eq. (15):
/// `ρ_i = m W(0) + Σ_{j∈F(i)} m W_ij + Σ_{b∈B(i)} m̂_b W_ib`.
pub fn densities<T: Real, const D: usize>(
    nb: &NeighborSearch<T, D>,
    kernel: &CubicSpline<T, D>,
    mass: T,
    boundary_mass: &[T],
    out: &mut [T],
) {
    let self_w = kernel.w_of_distance(T::zero());
    nb.par_map(out, |_, n| density_of(&n, mass, self_w, boundary_mass));
}

/// Eq. (15) for one particle given its neighbours.
#[inline]
pub fn density_of<T: Real, const D: usize>(
    n: &Neighbors<'_, T, D>,
    mass: T,
    self_w: T,
    boundary_mass: &[T],
) -> T {
    let fluid: T = n.fluid.w.iter().fold(self_w, |s, &w| s + w);
    let wall = n
        .boundary
        .iter()
        .fold(T::zero(), |s, (b, w, _)| s + boundary_mass[b] * w);
    mass * fluid + wall
}

/// How the pressure sums turn pressures into forces.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum PressureGradient {
    /// Eq. (28) as it stands: `−Σ_j m (P_i + P_j) ∇W_ij`. Its gradient of a linear field is
    /// the field's times the packing's moment `M_i` ([`gradient_corrections`]), 0.98 in a
    /// settled column at `h = d`, so the pressure that carries gravity is 2% steeper than
    /// `ρ0 g`.
    #[default]
    Symmetric,
    /// Eq. (28) with every `P_i` weighted by `c_i = 1/M_i` (a scalar renormalisation,
    /// after Randles & Libersky 1996 and Bonet & Lok 1999): `−Σ_j m (c_i P_i + c_j P_j) ∇W_ij`,
    /// exact for a linear pressure where the support is full, and still antisymmetric
    /// pair by pair, so momentum is conserved and walls and bodies get the exact reaction.
    Renormalised,
}

impl PressureGradient {
    /// Name used in scenes: `"symmetric"` or `"renormalised"`.
    pub fn name(self) -> &'static str {
        match self {
            PressureGradient::Symmetric => "symmetric",
            PressureGradient::Renormalised => "renormalised",
        }
    }
}

/// The bounds of the moment `M_i` that [`gradient_corrections`] inverts. A particle with
/// part of its support empty (at the free surface) has a small `M_i` and no full
/// neighbourhood to renormalise; its pressure is near zero there (eq. 6's clamp), and the
/// bound keeps `c_i` within 5% of 1, the range of packings in the bulk (a square lattice
/// at `h = d` gives 1.013, a hexagonal one 0.978).
const MOMENT_BOUNDS: (f64, f64) = (0.95, 1.05);

/// The corrections `c_i = 1/M_i` of [`PressureGradient::Renormalised`], with the moment
/// `M_i = −(1/D) (Σ_j (m/ρ_j) x_ij·∇W_ij + Σ_b (m̂_b/ρ0) x_ib·∇W_ib)`, the trace of the
/// gradient of `x` the sums give (1 for an exact gradient), `M_i` bounded by
/// `MOMENT_BOUNDS` (0.95-1.05).
pub fn gradient_corrections<T: Real, const D: usize>(
    nb: &NeighborSearch<T, D>,
    fluid: &FluidParticles<T, D>,
    boundary: &BoundaryParticles<T, D>,
    rest_density: T,
    out: &mut [T],
) {
    let (m, x, rho, xb) = (
        fluid.mass,
        &fluid.positions,
        &fluid.densities,
        &boundary.positions,
    );
    let (lo, hi) = (real::<T>(MOMENT_BOUNDS.0), real::<T>(MOMENT_BOUNDS.1));
    let per_axis = T::one() / real::<T>(D as f64);
    nb.par_map(out, |i, n| {
        let xi = x[i];
        let fluid_sum = n.fluid.iter().fold(T::zero(), |s, (j, _, g)| {
            s + n.separation(&xi, &x[j]).dot(g) * (m / rho[j])
        });
        let wall_sum = n.boundary.iter().fold(T::zero(), |s, (b, _, g)| {
            s + n.separation(&xi, &xb[b]).dot(g) * (boundary.masses[b] / rest_density)
        });
        let moment = -(fluid_sum + wall_sum) * per_axis;
        T::one() / moment.max(lo).min(hi)
    });
}

/// `c_i P_i`: particle `i`'s `P` as the pressure sums weigh it, with `correction` the `c_i`
/// of [`gradient_corrections`] (empty: `P_i` itself, eq. 28 as it stands).
#[inline]
pub fn weighted_pressure<T: Real>(p_over_rho2: &[T], correction: &[T], i: usize) -> T {
    correction
        .get(i)
        .map_or(p_over_rho2[i], |&c| c * p_over_rho2[i])
}

/// Pressure acceleration of particle `i`, eqs. (28) + (16):
/// `a_i = −Σ_j m (P_i + P_j) ∇W_ij − Σ_b m̂_b (P_i + P_b) ∇W_ib`, with `P_b = 0` (eq. 16
/// itself) when `boundary_p_over_rho2` is empty, or the boundary pressures of
/// [`crate::wall_pressure`] otherwise. With `correction` (the `c_i` of
/// [`gradient_corrections`], empty for eq. 28 as it stands) each fluid particle's `P`
/// enters as `c P`.
#[inline]
pub fn pressure_acceleration<T: Real, const D: usize>(
    i: usize,
    n: &Neighbors<'_, T, D>,
    mass: T,
    p_over_rho2: &[T],
    correction: &[T],
    boundary_mass: &[T],
    boundary_p_over_rho2: &[T],
) -> Vector<T, D> {
    let mut a = [T::zero(); D];
    let pi = weighted_pressure(p_over_rho2, correction, i);
    // Two loops rather than `weighted_pressure` per pair: the uncorrected sum, the default,
    // keeps its one gather per pair.
    if correction.is_empty() {
        for (j, _, g) in n.fluid.iter() {
            add_scaled(&mut a, g, -(mass * (pi + p_over_rho2[j])));
        }
    } else {
        for (j, _, g) in n.fluid.iter() {
            add_scaled(&mut a, g, -(mass * (pi + correction[j] * p_over_rho2[j])));
        }
    }
    if boundary_p_over_rho2.is_empty() {
        for (b, _, g) in n.boundary.iter() {
            add_scaled(&mut a, g, -(boundary_mass[b] * pi));
        }
    } else {
        for (b, _, g) in n.boundary.iter() {
            add_scaled(
                &mut a,
                g,
                -(boundary_mass[b] * (pi + boundary_p_over_rho2[b])),
            );
        }
    }
    Vector::from(a)
}

/// `a += s g`, component by component. Written on an array rather than with the vector's
/// operators: in single precision a 2D vector is eight bytes, which the compiler otherwise
/// loads through an integer register per pair. (`a − s g` is `a + (−s) g` bit for bit.)
#[inline(always)]
pub(crate) fn add_scaled<T: Real, const D: usize>(a: &mut [T; D], g: &Vector<T, D>, s: T) {
    for (ak, gk) in a.iter_mut().zip(g.iter()) {
        *ak += *gk * s;
    }
}

/// Viscosity: the artificial viscosity of eqs. (9) and (17), acting between approaching
/// particles, `Π_ij = −ν_ij v_ij·x_ij/(|x_ij|² + εh²)` with `ν_ij = 2αhc/(ρ_i + ρ_j)`, plus an
/// optional laminar (physical) viscosity `ν` in the form of Morris, Fox & Zhu (1997),
/// `a_i = Σ_j m_j ν (ρ_i + ρ_j)/(ρ_i ρ_j) (x_ij·∇W_ij)/(|x_ij|² + εh²) v_ij`, a Laplacian
/// that stays accurate with the few neighbours of `h = d`; `ε = 10⁻²`. Both are
/// antisymmetric in `i, j`, so fluid-fluid forces cancel and walls get the exact reaction.
#[derive(Clone, Copy, Debug)]
pub struct Viscosity<T: Real> {
    two_alpha_h_c: T,
    laminar: T,
    /// `2(D+2)ν`: the laminar viscosity as the artificial one's `αhc` (step bound only).
    laminar_as_alpha_h_c: T,
    eps_h2: T,
    rest_density: T,
    /// Factor on the fluid-boundary terms ([`crate::SolverParams::boundary_viscosity`]).
    boundary_factor: T,
}

impl<T: Real> Viscosity<T> {
    /// The viscosity of `params`: `α`, the laminar `ν`, `h`, `c` and `ρ0`.
    pub fn new<const D: usize>(params: &crate::SolverParams<T, D>) -> Self {
        let h = params.h();
        let nu = params.kinematic_viscosity;
        Viscosity {
            two_alpha_h_c: real::<T>(2.0) * params.viscosity_alpha * h * params.sound_speed,
            laminar: nu,
            laminar_as_alpha_h_c: real::<T>(2.0 * (D as f64 + 2.0)) * nu,
            eps_h2: real::<T>(0.01) * h * h,
            rest_density: params.rest_density,
            boundary_factor: params.boundary_viscosity,
        }
    }

    /// True when `α = 0` and `ν = 0` (no viscous pass at all).
    pub fn is_off(&self) -> bool {
        self.two_alpha_h_c == T::zero() && self.laminar == T::zero()
    }

    /// Acceleration of `i` per unit mass of partner `j`, eqs. (10) and (18) plus the
    /// laminar term: `−Π_ij ∇W_ij + ν (ρ_i + ρ_j)/(ρ_i ρ_j) (x_ij·∇W_ij)/(|x_ij|² + εh²) v_ij`,
    /// with `rho_j = ρ0` for a boundary partner (eq. 17).
    ///
    /// `Π_ij` is evaluated for every pair and zeroed for receding ones by `min(v_ij·x_ij, 0)`,
    /// not a branch: about half the pairs approach, in no order a branch predictor could learn.
    /// Each term takes one division (their latency, not the multiplications, sets the cost
    /// of the pass).
    #[inline(always)]
    pub fn pair<const D: usize>(
        &self,
        v_ij: &Vector<T, D>,
        x_ij: &Vector<T, D>,
        grad: &Vector<T, D>,
        rho_i: T,
        rho_j: T,
    ) -> Vector<T, D> {
        match (self.two_alpha_h_c > T::zero(), self.laminar > T::zero()) {
            (true, true) => self.terms::<true, true, D>(v_ij, x_ij, grad, rho_i, rho_j),
            (true, false) => self.terms::<true, false, D>(v_ij, x_ij, grad, rho_i, rho_j),
            (false, true) => self.terms::<false, true, D>(v_ij, x_ij, grad, rho_i, rho_j),
            (false, false) => Vector::zeros(),
        }
    }

    /// [`Self::pair`] with its artificial and laminar terms chosen at compile time, so that
    /// a loop over pairs tests neither per pair.
    #[inline(always)]
    fn terms<const ARTIFICIAL: bool, const LAMINAR: bool, const D: usize>(
        &self,
        v_ij: &Vector<T, D>,
        x_ij: &Vector<T, D>,
        grad: &Vector<T, D>,
        rho_i: T,
        rho_j: T,
    ) -> Vector<T, D> {
        let vx = v_ij.dot(x_ij);
        let r2 = x_ij.norm_squared() + self.eps_h2;
        let mut a = Vector::<T, D>::zeros();
        if ARTIFICIAL {
            // `min(v·x, 0)` zeroes the receding pairs arithmetically: written as a
            // conditional, the compiler skips the division with a branch, mispredicted on
            // about every other pair.
            let pi = -self.two_alpha_h_c * vx.min(T::zero()) / ((rho_i + rho_j) * r2);
            a -= grad * pi;
        }
        if LAMINAR {
            a += v_ij * (self.laminar * (rho_i + rho_j) * x_ij.dot(grad) / (rho_i * rho_j * r2));
        }
        a
    }

    /// [`Self::pair`] for a boundary partner `b` (eq. 18, `ρ_b = ρ0` by eq. 17), times the
    /// boundary viscosity factor; the same value is the fluid's acceleration and, with the
    /// opposite sign, the boundary's reaction.
    #[inline(always)]
    pub fn boundary_pair<const D: usize>(
        &self,
        v_ib: &Vector<T, D>,
        x_ib: &Vector<T, D>,
        grad: &Vector<T, D>,
        rho_i: T,
    ) -> Vector<T, D> {
        self.pair(v_ib, x_ib, grad, rho_i, self.rest_density) * self.boundary_factor
    }

    /// Viscous acceleration of particle `i`, eqs. (10) + (18) and the laminar term.
    #[inline]
    pub fn acceleration<const D: usize>(
        &self,
        i: usize,
        n: &Neighbors<'_, T, D>,
        fluid: &FluidParticles<T, D>,
        boundary: &BoundaryParticles<T, D>,
    ) -> Vector<T, D> {
        let periodic = n.periodic.is_periodic();
        let mut a = match (self.two_alpha_h_c > T::zero(), self.laminar > T::zero()) {
            (true, false) if !periodic => self.fluid_sum::<true, false, false, D>(i, n, fluid),
            (true, false) => self.fluid_sum::<true, false, true, D>(i, n, fluid),
            (true, true) => self.fluid_sum::<true, true, true, D>(i, n, fluid),
            (false, true) => self.fluid_sum::<false, true, true, D>(i, n, fluid),
            (false, false) => [T::zero(); D],
        };
        let (xi, vi, ri) = (fluid.positions[i], fluid.velocities[i], fluid.densities[i]);
        for (b, _, g) in n.boundary.iter() {
            let x_ib = n.separation(&xi, &boundary.positions[b]);
            let pair = self.boundary_pair(&(vi - boundary.velocities[b]), &x_ib, g, ri);
            add_scaled(&mut a, &pair, boundary.masses[b]);
        }
        Vector::from(a)
    }

    /// The fluid partners' part of [`Self::acceleration`], `Σ_j m_j a_ij` in the order of
    /// the row, with the terms and the periodic images chosen at compile time (the
    /// artificial viscosity alone without periodic axes, the default, then tests nothing
    /// per pair; `PERIODIC` also covers domains without periodic axes).
    #[inline(always)]
    fn fluid_sum<
        const ARTIFICIAL: bool,
        const LAMINAR: bool,
        const PERIODIC: bool,
        const D: usize,
    >(
        &self,
        i: usize,
        n: &Neighbors<'_, T, D>,
        fluid: &FluidParticles<T, D>,
    ) -> [T; D] {
        let (xi, vi, ri) = (fluid.positions[i], fluid.velocities[i], fluid.densities[i]);
        // One length for the three arrays, so that one bounds check covers a partner.
        let len = fluid.positions.len();
        let (x, v, rho) = (
            &fluid.positions[..len],
            &fluid.velocities[..len],
            &fluid.densities[..len],
        );
        // Summed on an array, as in `pressure_acceleration`.
        let mut a = [T::zero(); D];
        for (j, _, g) in n.fluid.iter() {
            let x_ij = if PERIODIC {
                n.separation(&xi, &x[j])
            } else {
                xi - x[j]
            };
            let pair = self.terms::<ARTIFICIAL, LAMINAR, D>(&(vi - v[j]), &x_ij, g, ri, rho[j]);
            add_scaled(&mut a, &pair, fluid.mass);
        }
        a
    }

    /// Kinematic viscosity for the viscous step bound (31): the coefficient `αhc` of
    /// eq. (9) for `ρ_i = ρ_j`, plus the laminar `ν` expressed the same way, `2(D+2)ν` (the
    /// `αhc` whose artificial viscosity dissipates like `ν`, Monaghan 2005). `C_ν = 0.4`
    /// then bounds `Δt` by `0.05 h²/ν` in 2D, within Morris et al.'s `0.125 h²/ν`.
    pub fn max_kinematic(&self) -> T {
        self.two_alpha_h_c * real::<T>(0.5) + self.laminar_as_alpha_h_c
    }
}

/// Reactions on boundary particles, eqs. (19)-(22) summed by (24):
/// `f_b = Σ_i m_i m̂_b ((P_i + P_b) ∇W_ib − a^visc_ib)` (`P_b` as in
/// [`pressure_acceleration`]) (`a^visc` of [`Viscosity::pair`]: `−Π_ib ∇W_ib`
/// plus the laminar term), the exact negative of what each fluid particle
/// received from `b`. Forces are written only for active boundary particles.
pub fn boundary_reactions<T: Real, const D: usize>(
    nb: &NeighborSearch<T, D>,
    fluid: &FluidParticles<T, D>,
    p_over_rho2: &[T],
    correction: &[T],
    boundary_p_over_rho2: &[T],
    visc: &Viscosity<T>,
    boundary: &mut BoundaryParticles<T, D>,
) {
    let wall = |b: usize| boundary_p_over_rho2.get(b).copied().unwrap_or(T::zero());
    let m = fluid.mass;
    let periodic = nb.periodic();
    nb.for_each_boundary_pair(|i, b, _, g| {
        let x_ib = periodic.image(fluid.positions[i] - boundary.positions[b]);
        let v_ib = fluid.velocities[i] - boundary.velocities[b];
        let viscous = visc.boundary_pair(&v_ib, &x_ib, g, fluid.densities[i]);
        let pressure = weighted_pressure(p_over_rho2, correction, i) + wall(b);
        boundary.forces[b] += (g * pressure - viscous) * (m * boundary.masses[b]);
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::SimulationBuilder;
    type Vector2 = Vector<f64, 2>;

    /// The viscous pass's loops chosen per scene (artificial, laminar, both; periodic or
    /// not) give, bit for bit, the sum in row order of [`Viscosity::pair`] over the fluid
    /// partners and [`Viscosity::boundary_pair`] over the walls.
    #[test]
    fn viscous_loops_match_the_pair_sum() {
        for periodic in [false, true] {
            let mut b = SimulationBuilder::<f64, 2>::new(0.01, 1000.0)
                .fluid_block(Vector2::new(0.0, 0.0), Vector2::new(0.3, 0.2))
                .container(Vector2::new(0.0, 0.0), Vector2::new(0.6, 0.4), true);
            if periodic {
                b = b.periodic(0, 0.0, 0.6);
            }
            let mut sim = b.build().unwrap();
            // Some steps of the collapse, for velocities in every direction.
            for _ in 0..40 {
                sim.step().unwrap();
            }
            let (nb, fluid, boundary) = (sim.neighbors(), sim.fluid(), sim.boundary());
            for (alpha, nu) in [(0.05, 0.0), (0.05, 1e-3), (0.0, 1e-3)] {
                let mut params = sim.params().clone();
                (params.viscosity_alpha, params.kinematic_viscosity) = (alpha, nu);
                let visc = Viscosity::new(&params);
                for i in (0..fluid.len()).step_by(7) {
                    let n = nb.of(i);
                    let (xi, vi, ri) =
                        (fluid.positions[i], fluid.velocities[i], fluid.densities[i]);
                    let mut a = [0.0; 2];
                    for (j, _, g) in n.fluid.iter() {
                        let x_ij = n.separation(&xi, &fluid.positions[j]);
                        let v_ij = vi - fluid.velocities[j];
                        let pair = visc.pair(&v_ij, &x_ij, g, ri, fluid.densities[j]);
                        add_scaled(&mut a, &pair, fluid.mass);
                    }
                    for (k, _, g) in n.boundary.iter() {
                        let x_ib = n.separation(&xi, &boundary.positions[k]);
                        let pair = visc.boundary_pair(&(vi - boundary.velocities[k]), &x_ib, g, ri);
                        add_scaled(&mut a, &pair, boundary.masses[k]);
                    }
                    let got = visc.acceleration(i, &n, fluid, boundary);
                    assert_eq!(got, Vector2::from(a), "{periodic} {alpha} {nu} {i}");
                }
            }
        }
    }
}
