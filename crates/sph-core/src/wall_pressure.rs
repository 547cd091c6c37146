//! The pressure a boundary particle carries into the pressure force on its fluid neighbours.
//!
//! Eq. (16) pushes a fluid particle away from the wall with its own pressure alone,
//! `a_i = −Σ_b m̂_b (p_i/ρ_i²) ∇W_ib`: half of what the symmetric form (28) would give a
//! fluid neighbour at the same pressure. Next to a wall the fluid then closes in until its
//! density (and so `p_i`) is high enough to carry the column: in a settled 2D tank the rows
//! next to a side wall read 1.3-1.8 times the hydrostatic pressure at their depth.
//!
//! [`BoundaryPressure::Extrapolated`] gives each active boundary particle a pressure of its
//! own, extrapolated from its fluid neighbours with the hydrostatic term of Adami, Hu &
//! Adams, *A generalized wall boundary condition for SPH*, JCP 231 (2012), eq. (27):
//!
//! `p_b = [Σ_i p_i W_ib + g·Σ_i ρ_i (x_b − x_i) W_ib] / Σ_i W_ib`,
//!
//! and the wall pushes with the symmetric form of (28), `a_i = −Σ_b m̂_b (P_i + P_b) ∇W_ib`,
//! `P_b = p_b/ρ_b²` (WCSPH: `ρ_b` from the equation of state (3) inverted at `p_b`;
//! PCISPH: `ρ0`, as its `P_i`). The reaction on the wall (24) uses the same `P_i + P_b`, so
//! action still equals reaction pair by pair (23). Departures from Adami et al.: the wall
//! is the paper's single volume-corrected layer with masses `m̂_b` (eq. 4), not several
//! layers of dummy particles; the body's own acceleration `a_b` of their `(g − a_b)` is
//! left out (exact for walls and bodies at rest, and a floating body's draft is read at
//! rest); and `p_b` is clamped at the pressure floor like `p_i` (zero with a free surface).
//! Band et al., *Pressure boundaries for implicit incompressible SPH*, ACM TOG 37(2), 2018,
//! extrapolate the same way inside IISPH's iteration; PCISPH here re-extrapolates from the
//! current iterate before every pressure-acceleration pass.

use crate::neighbors::NeighborSearch;
use crate::{Real, Vector};

/// How boundary particles take part in the pressure force (see the module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum BoundaryPressure {
    /// Eq. (16): the fluid particle's own `p_i` alone, the paper's model.
    #[default]
    OneSided,
    /// `p_b` extrapolated from the fluid with the hydrostatic term (Adami et al. 2012), in
    /// the symmetric form of (28).
    Extrapolated,
}

impl BoundaryPressure {
    /// Name used in scenes: `"one-sided"` or `"extrapolated"`.
    pub fn name(self) -> &'static str {
        match self {
            BoundaryPressure::OneSided => "one-sided",
            BoundaryPressure::Extrapolated => "extrapolated",
        }
    }
}

/// Per-boundary-particle sums of the extrapolation, rebuilt each step for the active
/// particles, and the resulting pressures.
#[derive(Clone, Debug, Default)]
pub struct WallPressure<T: Real> {
    /// `Σ_i W_ib` (Shepard's denominator).
    weight: Vec<T>,
    /// `g·Σ_i ρ_i (x_b − x_i) W_ib`.
    hydrostatic: Vec<T>,
    /// Scratch: `Σ_i v_i W_ib` for the values being extrapolated.
    sum: Vec<T>,
    /// `p_b` (Pa, relative to the background pressure) of every boundary particle; zero
    /// where inactive.
    pub pressures: Vec<T>,
    /// `P_b` entering the pressure sums; empty when the model is
    /// [`BoundaryPressure::OneSided`] (the pressure sums then skip it).
    pub p_over_rho2: Vec<T>,
}

impl<T: Real> WallPressure<T> {
    /// Recomputes the position-dependent sums for the `active` boundary particles from the
    /// pairs of `nb`: call once per step, after the neighbour search.
    pub fn prepare<const D: usize>(
        &mut self,
        nb: &NeighborSearch<T, D>,
        fluid_positions: &[Vector<T, D>],
        densities: &[T],
        boundary_positions: &[Vector<T, D>],
        active: &[u32],
        gravity: &Vector<T, D>,
    ) {
        let n = boundary_positions.len();
        for v in [
            &mut self.weight,
            &mut self.hydrostatic,
            &mut self.sum,
            &mut self.pressures,
            &mut self.p_over_rho2,
        ] {
            v.resize(n, T::zero());
        }
        for &b in active {
            self.weight[b as usize] = T::zero();
            self.hydrostatic[b as usize] = T::zero();
        }
        let periodic = nb.periodic();
        nb.for_each_boundary_pair(|i, b, w, _| {
            let x_bi = periodic.image(boundary_positions[b] - fluid_positions[i]);
            self.weight[b] += w;
            self.hydrostatic[b] += gravity.dot(&x_bi) * densities[i] * w;
        });
    }

    /// Extrapolates `values` (per fluid particle) to the active boundary particles:
    /// `(Σ_i values_i W_ib + hydrostatic_scale · g·Σ_i ρ_i (x_b − x_i) W_ib) / Σ_i W_ib`, and
    /// stores `finish` of it (`(p_b, P_b)`) in [`Self::pressures`] and [`Self::p_over_rho2`].
    pub fn extrapolate<const D: usize>(
        &mut self,
        nb: &NeighborSearch<T, D>,
        active: &[u32],
        values: &[T],
        hydrostatic_scale: T,
        finish: impl Fn(T) -> (T, T),
    ) {
        for &b in active {
            self.sum[b as usize] = T::zero();
        }
        nb.for_each_boundary_pair(|i, b, w, _| self.sum[b] += values[i] * w);
        for &b in active {
            let b = b as usize;
            let weight = self.weight[b];
            let v = if weight > T::zero() {
                (self.sum[b] + hydrostatic_scale * self.hydrostatic[b]) / weight
            } else {
                T::zero()
            };
            (self.pressures[b], self.p_over_rho2[b]) = finish(v);
        }
    }

    /// Forgets the extrapolated pressures: the pressure sums fall back to eq. (16).
    pub fn clear(&mut self) {
        self.p_over_rho2.clear();
        self.pressures.clear();
    }
}
