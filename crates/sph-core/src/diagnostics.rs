//! Diagnostics of a state: the SPH interpolant's normalisation deficit (11) and first-moment
//! residual (12), whose large values mark particle deficiency (missing neighbours), and the
//! mechanical energy that a scene nothing drives cannot gain.

use crate::simulation::Simulation;
use crate::{Real, Vector};
use rayon::prelude::*;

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

/// The fluid's mechanical energy `Σ_i m (|v_i|²/2 − g·(x_i − x_floor))` (J, or J per metre of
/// depth in 2D), its potential measured from the domain's lowest point along gravity
/// ([`Simulation::domain`]), so that it is never negative; `None` where that energy is not
/// bounded by its start: without containers, with gravity along an unbounded or periodic
/// axis, or with a sliding lid (which does work on the fluid). In a scene that nothing
/// drives, it can only fall from its start (viscosity and the pressure solves dissipate).
pub fn mechanical_energy<T: Real, const D: usize>(sim: &Simulation<T, D>) -> Option<f64> {
    let floor = potential_floor(sim)?;
    if sim
        .containers()
        .iter()
        .any(|c| c.lid_velocity.norm() > T::zero())
    {
        return None;
    }
    let f = sim.fluid();
    let g = sim.params().gravity.map(crate::to_f64);
    let m = crate::to_f64(f.mass);
    let energy: f64 = f
        .positions
        .par_iter()
        .zip(f.velocities.par_iter())
        .map(|(x, v)| {
            let (x, v) = (x.map(crate::to_f64), v.map(crate::to_f64));
            m * (0.5 * v.norm_squared() - g.dot(&x) - floor)
        })
        .sum();
    Some(energy)
}

/// The least potential per unit mass, `min −g·x`, over the domain ([`mechanical_energy`]):
/// `None` where gravity points along an unbounded axis, or without containers.
pub fn potential_floor<T: Real, const D: usize>(sim: &Simulation<T, D>) -> Option<f64> {
    let (lo, hi) = sim.domain()?;
    let g = sim.params().gravity.map(crate::to_f64);
    let mut floor = 0.0;
    for k in 0..D {
        let (lo, hi) = (crate::to_f64(lo[k]), crate::to_f64(hi[k]));
        // `−g_k x_k` is least at the low face where gravity points down the axis.
        let x = match g[k] {
            gk if gk < 0.0 => lo,
            gk if gk > 0.0 => hi,
            _ => continue,
        };
        if !x.is_finite() {
            return None;
        }
        floor -= g[k] * x;
    }
    Some(floor)
}
