//! Rigid bodies inside the pressure solve: strong fluid-rigid coupling for PCISPH and DFSPH.
//!
//! With the explicit (weak) coupling the fluid steps with the bodies' samples moving at
//! their velocities of the step's start, and the body learns the fluid's pressure only
//! afterwards. A body lighter than the fluid around it then over-reacts (the added-mass
//! instability of partitioned fluid-structure coupling): the pressure that stops the fluid
//! from compressing against the body would, in the same step, have moved the body out of
//! the way.
//!
//! Here the bodies move inside the iteration. After every pressure-acceleration pass the
//! pressure forces on each body's active samples are summed into `F` and `τ` (eqs. 24-25,
//! with the same `P_i + P_b` as the fluid's side, so action equals reaction), the body's
//! velocities at the end of the step are predicted,
//!
//! `v* = v + Δt (F/M + g)`, `ω* = ω + Δt I⁻¹ τ`,
//!
//! and the samples' predicted velocities `v*_b = v* + ω* × (x_b − x_cm)` enter the next
//! iteration's predicted densities. This is the interlinking of Gissler, Peer, Band, Bender
//! & Teschner, *Interlinked SPH pressure solvers for strong fluid-rigid coupling*, ACM TOG
//! 38(1), 2019, reduced to what the volume-corrected single layer needs; where it departs:
//!
//! - No separate rigid pressure solve: the body's samples carry no pressure unknowns of
//!   their own (with [`crate::wall_pressure`] they carry the extrapolated one), and rigid
//!   contacts through the fluid act through the fluid particles' pressures between the
//!   bodies. Body-body and body-wall contacts stay rapier's, after the fluid step.
//! - The body update is under-relaxed, `v* ← v* + r (v*_new − v*)`, with
//!   `r = M / (M + ρ0 V)` (`V` the body's volume): the fixed-point iteration between fluid
//!   pressure and body motion contracts only if the step the body takes per iteration is
//!   damped by its added mass, of the order of the displaced fluid's (the relaxation of
//!   partitioned FSI solvers; Gissler et al. get the same effect from their rigid solve's
//!   diagonal). The iteration's stop test also asks the bodies' prediction to have
//!   settled: `|v*_new − v*| Δt` at every active sample below `η d`.
//! - The viscous reaction on the body is not in the prediction (it is in the force handed
//!   to the rigid solver after the step).
//! - Rigid contacts enter the prediction as constraints, not as a rigid pressure solve:
//!   the contacts the rigid solver found at the step's start ([`RigidContact`]) hold the
//!   predicted velocities, `(v* + ω* × r_c − u_c) · n_c ≥ −max(gap_c, 0)/Δt` at each
//!   contact point, with Coulomb friction against sliding, enforced by sequential
//!   impulses (`hold_by_contacts`). Without them a body resting on the floor is predicted to
//!   fall through the fluid film below it under gravity, and the solve compresses the film
//!   to stop it (Gissler et al. get the same from the contact forces inside their rigid
//!   solve).
//!
//! The core knows no rigid-body engine: the bodies arrive as plain data ([`RigidBody`]),
//! filled by the coupling crate each step.

use crate::neighbors::NeighborSearch;
use crate::{lift, real, Real, Vector};
use nalgebra::{Matrix3, Vector3};

/// What the pressure solve needs of a rigid body whose samples are one boundary set.
#[derive(Clone, Debug, PartialEq)]
pub struct RigidBody {
    /// The body's boundary set (a moving one).
    pub set: usize,
    /// Mass `M` (kg; kg/m in 2D).
    pub mass: f64,
    /// Inverse inertia about the centre of mass, in the world frame (2D: only `zz`).
    pub inverse_inertia: Matrix3<f64>,
    /// Centre of mass (2D: `z = 0`).
    pub center_of_mass: Vector3<f64>,
    /// Linear velocity at the step's start.
    pub linear_velocity: Vector3<f64>,
    /// Angular velocity at the step's start (2D: along z).
    pub angular_velocity: Vector3<f64>,
    /// The body's volume (m^D), for the relaxation's added mass `ρ0 V`; 0 for none.
    pub volume: f64,
    /// The contacts holding the body at the step's start (the rigid solver's).
    pub contacts: Vec<RigidContact>,
}

/// A contact point between a body and an obstacle (a wall or another body), as the rigid
/// solver found it at the step's start.
#[derive(Clone, Debug, PartialEq)]
pub struct RigidContact {
    /// The contact point on the body, world frame (2D: `z = 0`).
    pub point: Vector3<f64>,
    /// Unit normal from the obstacle into the body: the direction the body may move.
    pub normal: Vector3<f64>,
    /// Distance the point may still close before the contact's rest distance (m; at most
    /// 0 when touching).
    pub gap: f64,
    /// The obstacle's velocity at the point (zero for walls).
    pub obstacle_velocity: Vector3<f64>,
    /// Coulomb friction coefficient `μ ≥ 0` of the contact (the rigid solver's).
    pub friction: f64,
}

impl RigidContact {
    /// True if every field is finite, the friction coefficient not negative and the
    /// normal of unit length (to 1e-3).
    pub fn is_valid(&self) -> bool {
        let finite = |v: &Vector3<f64>| v.iter().all(|c| c.is_finite());
        finite(&self.point)
            && finite(&self.obstacle_velocity)
            && self.gap.is_finite()
            && self.friction.is_finite()
            && self.friction >= 0.0
            && (self.normal.norm() - 1.0).abs() < 1e-3
    }
}

/// Sweeps of [`hold_by_contacts`]. A flat box on a floor (two points in 2D) contracts its
/// error by `(k_12/k_11)² = 1/4` per sweep, so 16 sweeps leave `4^-16 ≈ 2e-10` of the
/// approach; the sweeps visit only a body's few contact points.
const CONTACT_SWEEPS: usize = 16;

/// Holds a predicted `(v, ω)` by the body's contacts: no contact point approaches its
/// obstacle faster than `max(gap, 0)/Δt`, and friction opposes its sliding. Projected
/// Gauss-Seidel over the contacts with accumulated impulses: `λ_c ≥ 0` along `n_c`
/// (pushing only), each step of it `Δλ = (target − u_n)/k` with
/// `k = 1/M + n · ((I⁻¹ (r × n)) × r)`; then a tangential impulse `J_c` against the
/// sliding velocity `u_t`, by `|u_t|/k_t` along `−u_t/|u_t|` (`k_t` as `k` along that
/// direction), its accumulated sum clamped to Coulomb's cone `|J_c| ≤ μ_c λ_c`.
pub(crate) fn hold_by_contacts(
    body: &RigidBody,
    v: &mut Vector3<f64>,
    w: &mut Vector3<f64>,
    dt: f64,
) {
    if body.contacts.is_empty() {
        return;
    }
    // The effective mass `1/k` of an impulse along unit `e` at arm `r`, and the turn it
    // gives per unit impulse.
    let response = |r: &Vector3<f64>, e: &Vector3<f64>| {
        let re = body.inverse_inertia * r.cross(e);
        (1.0 / body.mass + e.dot(&re.cross(r)), re)
    };
    let mut impulses = vec![(0.0f64, Vector3::zeros()); body.contacts.len()];
    for _ in 0..CONTACT_SWEEPS {
        for (c, (lambda, friction)) in body.contacts.iter().zip(impulses.iter_mut()) {
            let r = c.point - body.center_of_mass;
            let n = c.normal;
            let (k, rn) = response(&r, &n);
            if k <= 0.0 || !k.is_finite() {
                continue;
            }
            let un = n.dot(&(*v + w.cross(&r) - c.obstacle_velocity));
            let target = -c.gap.max(0.0) / dt;
            let next = (*lambda + (target - un) / k).max(0.0);
            let dl = next - *lambda;
            *lambda = next;
            *v += n * (dl / body.mass);
            *w += rn * dl;
            let u = *v + w.cross(&r) - c.obstacle_velocity;
            let slide = u - n * n.dot(&u);
            let speed = slide.norm();
            if c.friction == 0.0 || speed == 0.0 {
                continue;
            }
            let t = slide / speed;
            let (kt, _) = response(&r, &t);
            if kt <= 0.0 || !kt.is_finite() {
                continue;
            }
            let mut next = *friction - t * (speed / kt);
            let cone = c.friction * *lambda;
            if next.norm() > cone {
                next *= cone / next.norm();
            }
            let dj = next - *friction;
            *friction = next;
            *v += dj / body.mass;
            *w += body.inverse_inertia * r.cross(&dj);
        }
    }
}

const NO_BODY: u32 = u32::MAX;

/// The bodies of one simulation and their predictions during a pressure solve.
#[derive(Clone, Debug, Default)]
pub struct RigidCoupling<T: Real, const D: usize> {
    bodies: Vec<RigidBody>,
    /// Body of each boundary particle, or `NO_BODY`.
    owner: Vec<u32>,
    /// Predicted `(v*, ω*)` per body.
    predicted: Vec<(Vector3<f64>, Vector3<f64>)>,
    /// `(F, τ)` per body from the current pressures.
    loads: Vec<(Vector3<f64>, Vector3<f64>)>,
    /// Active samples per body, and their largest distance from the centre of mass.
    samples: Vec<(Vec<u32>, f64)>,
    /// The fluid-body pairs of the step `(i, b, ∇W_ib)`, gathered once per solve from the
    /// neighbour search so that every update visits the bodies' pairs only.
    pairs: Vec<(u32, u32, Vector<T, D>)>,
    /// Fluid-body pair evaluations of the updates since [`Self::take_pair_evaluations`].
    pair_evaluations: usize,
    /// Boundary velocities the iteration predicts densities with: the boundary's own,
    /// with the bodies' active samples at their predicted velocities.
    pub velocities: Vec<Vector<T, D>>,
}

impl<T: Real, const D: usize> RigidCoupling<T, D> {
    /// True when no body takes part (the weak coupling).
    pub fn is_empty(&self) -> bool {
        self.bodies.is_empty()
    }

    /// The bodies of the next steps.
    pub fn bodies(&self) -> &[RigidBody] {
        &self.bodies
    }

    /// Replaces the bodies; `set_ranges` gives each boundary set's particle range and
    /// `n_boundary` the boundary particle count. Checked by the caller.
    pub(crate) fn set_bodies(
        &mut self,
        bodies: Vec<RigidBody>,
        set_ranges: &[std::ops::Range<usize>],
        n_boundary: usize,
    ) {
        self.owner.clear();
        self.owner.resize(n_boundary, NO_BODY);
        for (k, b) in bodies.iter().enumerate() {
            self.owner[set_ranges[b.set].clone()].fill(k as u32);
        }
        self.bodies = bodies;
    }

    /// The fluid-body pair evaluations spent moving the bodies since the last call (the
    /// strong coupling's share of the iteration's work), and restarts the count.
    pub(crate) fn take_pair_evaluations(&mut self) -> usize {
        std::mem::take(&mut self.pair_evaluations)
    }

    /// Starts a solve: every body at its velocities of the step's start, the samples'
    /// velocities copied from the boundary's, the bodies' pairs gathered from `nb`.
    pub(crate) fn begin(
        &mut self,
        nb: &NeighborSearch<T, D>,
        boundary_velocities: &[Vector<T, D>],
        boundary_positions: &[Vector<T, D>],
        active: &[u32],
    ) {
        let (owner, pairs) = (&self.owner, &mut self.pairs);
        pairs.clear();
        nb.for_each_boundary_pair(|i, b, _, g| {
            if owner[b] != NO_BODY {
                pairs.push((i as u32, b as u32, *g));
            }
        });
        self.velocities.clear();
        self.velocities.extend_from_slice(boundary_velocities);
        self.predicted = self
            .bodies
            .iter()
            .map(|b| (b.linear_velocity, b.angular_velocity))
            .collect();
        self.samples = vec![(Vec::new(), 0.0); self.bodies.len()];
        for &b in active {
            let k = self.owner[b as usize];
            if k != NO_BODY {
                let body = &self.bodies[k as usize];
                let r = (lift(&boundary_positions[b as usize]) - body.center_of_mass).norm();
                let s = &mut self.samples[k as usize];
                s.0.push(b);
                s.1 = s.1.max(r);
            }
        }
    }

    /// Makes the bodies' current predictions their velocities at the start of the next
    /// solve of this step.
    pub(crate) fn carry_over(&mut self) {
        for (body, (v, w)) in self.bodies.iter_mut().zip(&self.predicted) {
            body.linear_velocity = *v;
            body.angular_velocity = *w;
        }
    }

    /// One update of the bodies' predictions from the pressures `P_i` (`p_over_rho2`, each
    /// weighted by `correction`, [`crate::forces::weighted_pressure`]) and
    /// `P_b` (`wall`, empty for eq. 16); returns the largest change of a sample's predicted
    /// velocity (m/s).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn update(
        &mut self,
        mass: T,
        p_over_rho2: &[T],
        correction: &[T],
        wall: &[T],
        boundary_masses: &[T],
        boundary_positions: &[Vector<T, D>],
        rest_density: f64,
        dt: f64,
        gravity: &Vector<T, D>,
    ) -> f64 {
        self.loads.clear();
        self.loads
            .resize(self.bodies.len(), (Vector3::zeros(), Vector3::zeros()));
        let (owner, bodies, loads) = (&self.owner, &self.bodies, &mut self.loads);
        for &(i, b, g) in &self.pairs {
            let (i, b) = (i as usize, b as usize);
            let k = owner[b] as usize;
            let pb = wall.get(b).copied().unwrap_or(T::zero());
            let pi = crate::forces::weighted_pressure(p_over_rho2, correction, i);
            let f = lift(&(g * ((pi + pb) * mass * boundary_masses[b])));
            let r = lift(&boundary_positions[b]) - bodies[k].center_of_mass;
            let load = &mut loads[k];
            load.0 += f;
            load.1 += r.cross(&f);
        }
        self.pair_evaluations += self.pairs.len();
        let g = lift(gravity);
        let mut residual = 0.0f64;
        for (k, body) in self.bodies.iter().enumerate() {
            let (force, torque) = self.loads[k];
            let v_new = body.linear_velocity + (force / body.mass + g) * dt;
            let mut w_new = body.angular_velocity + body.inverse_inertia * torque * dt;
            if D == 2 {
                w_new.x = 0.0;
                w_new.y = 0.0;
            }
            let mut v_new = v_new;
            hold_by_contacts(body, &mut v_new, &mut w_new, dt);
            let relax = body.mass / (body.mass + rest_density * body.volume);
            let (v, w) = &mut self.predicted[k];
            let (dv, dw) = ((v_new - *v) * relax, (w_new - *w) * relax);
            *v += dv;
            *w += dw;
            let (list, reach) = &self.samples[k];
            residual = residual.max(dv.norm() + dw.norm() * reach);
            for &b in list {
                let r = lift(&boundary_positions[b as usize]) - body.center_of_mass;
                let vb = *v + w.cross(&r);
                self.velocities[b as usize] = Vector::<T, D>::from_fn(|a, _| real(vb[a]));
            }
        }
        residual
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 2D box of mass 2 kg/m and inertia 1/6 kg m (`M (a² + b²)/12` for a 1 x 0.5 m box
    /// is 0.208; any positive value serves), resting on two floor contacts 0.5 m either
    /// side of its centre of mass, 0.25 m below it.
    fn box_on_floor(gap: f64) -> RigidBody {
        let contact = |x: f64| RigidContact {
            point: Vector3::new(x, -0.25, 0.0),
            normal: Vector3::new(0.0, 1.0, 0.0),
            gap,
            obstacle_velocity: Vector3::zeros(),
            friction: 0.0,
        };
        let mut inverse_inertia = Matrix3::zeros();
        inverse_inertia[(2, 2)] = 6.0;
        RigidBody {
            set: 0,
            mass: 2.0,
            inverse_inertia,
            center_of_mass: Vector3::zeros(),
            linear_velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
            volume: 0.5,
            contacts: vec![contact(-0.5), contact(0.5)],
        }
    }

    /// Falling onto the floor it touches, the box stops: both contact points' normal speed
    /// is 0 to the sweeps' convergence (`k_12/k_11 = −1/2` here, so 16 sweeps leave
    /// `4^-16` of the 0.1 m/s fall, 2e-11 m/s; 1e-9 bounds it). It keeps its sliding speed:
    /// the projection has no friction.
    #[test]
    fn a_touching_contact_stops_the_approach() {
        let body = box_on_floor(0.0);
        let (mut v, mut w) = (Vector3::new(0.3, -0.1, 0.0), Vector3::zeros());
        hold_by_contacts(&body, &mut v, &mut w, 1e-3);
        for c in &body.contacts {
            let u = v + w.cross(&(c.point - body.center_of_mass));
            assert!(u.y.abs() < 1e-9, "normal speed {} at {:?}", u.y, c.point);
        }
        assert!((v.x - 0.3).abs() < 1e-12, "sliding speed {}", v.x);
    }

    /// A contact pushes only: a box rising off the floor keeps its velocity; a box with a
    /// gap may close it within the step (gap/Δt = 0.05 m/s) and no faster.
    #[test]
    fn contacts_push_only_and_allow_their_gap() {
        let body = box_on_floor(0.0);
        let (mut v, mut w) = (Vector3::new(0.0, 0.2, 0.0), Vector3::new(0.0, 0.0, 0.1));
        hold_by_contacts(&body, &mut v, &mut w, 1e-3);
        assert_eq!(
            (v, w),
            (Vector3::new(0.0, 0.2, 0.0), Vector3::new(0.0, 0.0, 0.1))
        );
        let body = box_on_floor(5e-5);
        let (mut v, mut w) = (Vector3::new(0.0, -0.02, 0.0), Vector3::zeros());
        hold_by_contacts(&body, &mut v, &mut w, 1e-3);
        assert_eq!(v.y, -0.02, "an approach slower than the gap allows is kept");
        let (mut v, mut w) = (Vector3::new(0.0, -1.0, 0.0), Vector3::zeros());
        hold_by_contacts(&body, &mut v, &mut w, 1e-3);
        assert!(
            (v.y + 0.05).abs() < 1e-9,
            "closing speed {} against 0.05",
            -v.y
        );
        // The first contact's impulse turns the box, the second's turns it back, to the
        // same 4^-16 of convergence.
        assert!(w.norm() < 1e-9, "a symmetric stop turns the box by {w:?}");
    }

    /// Friction stops no more sliding than Coulomb's cone allows: stopping a 0.1 m/s fall
    /// takes a normal impulse of `M · 0.1` in all, so at `μ = 0.5` the friction impulse
    /// can take at most `0.5 · 0.1` m/s off the 0.3 m/s slide (to the sweeps' convergence,
    /// 1e-9). At `μ = 10` the box sticks and tips over its leading edge, as a sliding box
    /// caught by its bottom does: no contact point approaches the floor, and the one still
    /// touching does not slide (1e-6 m/s; the trailing one lifts, free of its contact).
    #[test]
    fn friction_stays_inside_the_cone() {
        for mu in [0.5, 10.0] {
            let mut body = box_on_floor(0.0);
            for c in &mut body.contacts {
                c.friction = mu;
            }
            let (mut v, mut w) = (Vector3::new(0.3, -0.1, 0.0), Vector3::zeros());
            hold_by_contacts(&body, &mut v, &mut w, 1e-3);
            let normal = body.mass * (v.y + 0.1);
            let tangential = body.mass * (0.3 - v.x);
            assert!(
                tangential <= mu * normal + 1e-9 && tangential >= 0.0,
                "μ = {mu}: friction impulse {tangential} against the cone {}",
                mu * normal
            );
            let points: Vec<Vector3<f64>> = body
                .contacts
                .iter()
                .map(|c| v + w.cross(&(c.point - body.center_of_mass)))
                .collect();
            // Friction's turn feeds back into the normal impulses, so the sweeps converge
            // more slowly than without it (3e-8 m/s left at μ = 10): 1e-7 m/s of the 0.1 m/s
            // fall, where a wrong sign or arm would leave a good part of it.
            assert!(points.iter().all(|u| u.y > -1e-7), "{points:?}");
            if mu > 1.0 {
                assert!(points.iter().any(|u| u.norm() < 1e-6), "{points:?}");
            }
        }
    }
}
