//! Consistency diagnostics of the SPH interpolant: the normalisation deficit (11) and the
//! first-moment residual (12). Large values mark particle deficiency (missing neighbours).

use crate::simulation::Simulation;
use crate::{Real, Vector};

/// `e0_i = |1 − Σ_j (m_j/ρ_j) W_ij|` (eq. 11) and `e1_i = ‖Σ_j (m_j/ρ_j)(x_j − x_i) W_ij‖`
/// (eq. 12), over fluid neighbours (`i` included) and boundary neighbours, whose volume
/// `m̂_b/ρ0 = V_b` stands for `m_j/ρ_j`. Uses the neighbours and densities of the last
/// [`Simulation::refresh`] or step.
pub fn consistency<T: Real, const D: usize>(sim: &Simulation<T, D>) -> (Vec<T>, Vec<T>) {
    let f = sim.fluid();
    let b = sim.boundary();
    let rho0 = sim.params().rest_density;
    let self_w = sim.kernel().w_of_distance(T::zero());
    let mut out = vec![(T::zero(), T::zero()); f.len()];
    sim.neighbors().par_map(&mut out, |i, n| {
        let xi = f.positions[i];
        let mut s0 = f.mass / f.densities[i] * self_w;
        let mut s1 = Vector::<T, D>::zeros();
        for (j, w, _) in n.fluid.iter() {
            let v = f.mass / f.densities[j];
            s0 += v * w;
            s1 -= n.separation(&xi, &f.positions[j]) * (v * w);
        }
        for (k, w, _) in n.boundary.iter() {
            let v = b.masses[k] / rho0;
            s0 += v * w;
            s1 -= n.separation(&xi, &b.positions[k]) * (v * w);
        }
        ((T::one() - s0).abs(), s1.norm())
    });
    out.into_iter().unzip()
}
