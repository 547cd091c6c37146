//! The two-way coupling loop (Section 6): body poses → boundary particles, fluid step,
//! boundary reactions → body force and torque (eq. 25) → rigid step.

use crate::sampling::Point;
use crate::world::{lift, BodyKind, BodyState, RigidWorld};
use crate::CouplingError;
use nalgebra::Vector3;
use rayon::prelude::*;
use sph_core::{real, to_f64, Real, Simulation, SimulationBuilder, StepStats, Vector};

/// Prescribed motion of a kinematic body: a constant angular velocity, and either a
/// constant linear velocity or a path of keyframes `(t, position of the body origin)`
/// followed piecewise linearly (the body holds still outside the keyframes' span).
#[derive(Clone, Debug, PartialEq)]
pub struct Motion<const D: usize> {
    /// Linear velocity (m/s), used when `path` is empty.
    pub linear_velocity: Point<D>,
    /// Angular velocity (rad/s; 2D: z only).
    pub angular_velocity: Vector3<f64>,
    /// Keyframes `(time, origin position)`, increasing in time.
    pub path: Vec<(f64, Point<D>)>,
}

impl<const D: usize> Default for Motion<D> {
    fn default() -> Self {
        Motion {
            linear_velocity: Point::<D>::zeros(),
            angular_velocity: Vector3::zeros(),
            path: Vec::new(),
        }
    }
}

impl<const D: usize> Motion<D> {
    /// Linear velocity at time `t`.
    pub fn linear_velocity_at(&self, t: f64) -> Point<D> {
        if self.path.is_empty() {
            return self.linear_velocity;
        }
        for w in self.path.windows(2) {
            let ((t0, x0), (t1, x1)) = (w[0], w[1]);
            if t >= t0 && t < t1 {
                return (x1 - x0) / (t1 - t0);
            }
        }
        Point::<D>::zeros()
    }
}

/// A rigid body as the fluid sees it.
#[derive(Clone, Debug)]
pub struct CoupledBody<B, const D: usize> {
    /// Name (scene key or user's).
    pub name: String,
    /// Handle in the rigid world.
    pub handle: B,
    /// Kind, read from the rigid world when added.
    pub kind: BodyKind,
    /// Boundary set index in the fluid simulation.
    pub set: usize,
    /// Samples in the body frame.
    pub local_samples: Vec<Point<D>>,
    /// Prescribed motion (kinematic bodies).
    pub motion: Option<Motion<D>>,
    /// Whether fluid overlapping the body is removed when the simulation is built.
    pub carve: bool,
    /// Fluid force `F` of the last step (eq. 25).
    pub force: Point<D>,
    /// Fluid torque `τ` about the centre of mass of the last step (eq. 25; 2D: z).
    pub torque: Vector3<f64>,
    /// Fluid particles deeper than half a spacing inside the body in the last step.
    pub penetrating: usize,
    /// True when the body was out of the fluid's reach in the last step, so its samples
    /// were left where they were last placed (it cost nothing but its rigid step).
    pub parked: bool,
}

/// A body to couple: its handle in the world, a name, what to do with fluid it overlaps,
/// and the prescribed motion of a kinematic body.
#[derive(Clone, Debug)]
pub struct BodySpec<B, const D: usize> {
    /// Handle of a body already inserted (with its colliders) into the rigid world.
    pub handle: B,
    /// Name for diagnostics.
    pub name: String,
    /// Remove fluid particles inside the body or within the fluid-wall rest gap of its
    /// boundary particles; without it, fluid inside the body is an error.
    pub carve: bool,
    /// Prescribed motion; required for kinematic bodies, refused for others.
    pub motion: Option<Motion<D>>,
}

/// Per-step statistics of a coupled step: the fluid's, with the bodies' momentum included
/// and the particles inside bodies counted as penetrating.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CoupledStats {
    /// Fluid statistics; `linear_momentum`, `angular_momentum` and `penetrating_particles`
    /// include the bodies.
    pub fluid: StepStats,
    /// Whether the rigid world was stepped (some body dynamic or kinematic).
    pub rigid_stepped: bool,
}

/// How bodies meet the fluid's pressure solve.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum CouplingMode {
    /// Under PCISPH and DFSPH, dynamic bodies move inside the pressure iteration
    /// ([`sph_core::rigid`]); under WCSPH, as [`CouplingMode::Weak`]. The default.
    #[default]
    Strong,
    /// Explicit and staggered: the fluid steps with the bodies at their velocities of the
    /// step's start, and the summed reactions move them afterwards.
    Weak,
}

impl CouplingMode {
    /// Name used in scenes: `"strong"` or `"weak"`.
    pub fn name(self) -> &'static str {
        match self {
            CouplingMode::Strong => "strong",
            CouplingMode::Weak => "weak",
        }
    }
}

/// A fluid simulation two-way coupled with a rigid world.
#[derive(Clone)]
pub struct Coupled<T: Real, W: RigidWorld<D>, const D: usize> {
    mode: CouplingMode,
    sim: Simulation<T, D>,
    world: W,
    bodies: Vec<CoupledBody<W::Body, D>>,
    owner: Vec<u32>,
    steps_rigid: bool,
    rigid_steps: u64,
    stats: CoupledStats,
}

const NO_BODY: u32 = u32::MAX;

impl<T: Real, W: RigidWorld<D>, const D: usize> Coupled<T, W, D> {
    /// Samples every body into boundary particles (model and spacing from `builder`'s
    /// parameters, in the body frame, placed by the body's pose), adds fixed colliders for
    /// the containers so bodies rest on tank walls, and builds the fluid simulation.
    pub fn new(
        mut builder: SimulationBuilder<T, D>,
        mut world: W,
        specs: Vec<BodySpec<W::Body, D>>,
    ) -> Result<Self, CouplingError> {
        let p = builder.params_mut().clone();
        let d = to_f64(p.spacing);
        let kernel = sph_core::CubicSpline::<T, D>::new(p.h());
        let layers = p.boundary_model.layers(&kernel, p.spacing);
        let gap = to_f64(sph_core::sampling::rest_gap(
            p.boundary_model,
            &kernel,
            p.spacing,
            p.spacing,
        ));
        let mut bodies = Vec::new();
        let first_set = builder.container_count() + builder.boundary_set_count();
        for (set, spec) in (first_set..).zip(specs) {
            let kind = world.kind(spec.handle);
            let body_err = |reason: String| CouplingError::Body {
                body: spec.name.clone(),
                reason,
            };
            match (kind, &spec.motion) {
                (BodyKind::Kinematic, None) => {
                    return Err(body_err("is kinematic but has no prescribed motion".into()))
                }
                (BodyKind::Fixed | BodyKind::Dynamic, Some(_)) => {
                    return Err(body_err(
                        "only kinematic bodies take a prescribed motion".into(),
                    ))
                }
                _ => {}
            }
            // Size the sampling before it runs: a huge body (or a tiny spacing) is refused
            // with its estimated sample count, not left to exhaust memory.
            let surface = world.surface_bound(spec.handle);
            let estimate = layers as f64 * surface / d.powi(D as i32 - 1);
            sph_core::budget::check_particle_budget(&p, 0.0, estimate).map_err(|e| {
                let measure = if D == 2 { "perimeter" } else { "surface" };
                body_err(format!(
                    "is too large to sample at spacing {d} m ({measure} up to {surface:.3e} \
                     m{}): {e}",
                    if D == 2 { "" } else { "²" }
                ))
            })?;
            let local = world
                .samples(spec.handle, d, layers, SURFACE_INSET * d)
                .map_err(body_err)?;
            let state = world.state(spec.handle);
            let points: Vec<Vector<T, D>> = local
                .iter()
                .map(|q| state.to_world(q).map(real::<T>))
                .collect();
            builder = if kind == BodyKind::Fixed {
                builder.static_boundary(spec.name.clone(), points)
            } else {
                builder.moving_boundary(spec.name.clone(), points)
            };
            bodies.push(CoupledBody {
                name: spec.name,
                handle: spec.handle,
                kind,
                set,
                local_samples: local,
                motion: spec.motion,
                carve: spec.carve,
                force: Point::<D>::zeros(),
                torque: Vector3::zeros(),
                penetrating: 0,
                parked: false,
            });
        }
        let sim = builder.build()?;
        for c in sim.containers() {
            add_wall_slabs(
                &mut world,
                c.min.map(to_f64),
                c.max.map(to_f64),
                d,
                c.open_top,
            );
        }
        for b in &bodies {
            world.set_contact_skin(b.handle, body_contact_skin(gap, d));
        }
        let mut owner = vec![NO_BODY; sim.boundary().len()];
        for (k, b) in bodies.iter().enumerate() {
            owner[sim.boundary().sets[b.set].range.clone()].fill(k as u32);
        }
        let mut sim = sim;
        if let Some((lo, hi)) = sim.domain() {
            for b in &bodies {
                let range = sim.boundary().sets[b.set].range.clone();
                let outside = |x: &&Vector<T, D>| (0..D).any(|a| x[a] < lo[a] || x[a] > hi[a]);
                if let Some(x) = sim.boundary().positions[range].iter().find(outside) {
                    let fmt = |v: &Vector<T, D>| {
                        format!(
                            "[{}]",
                            v.iter()
                                .map(|c| format!("{:.4}", to_f64(*c)))
                                .collect::<Vec<_>>()
                                .join(", ")
                        )
                    };
                    return Err(CouplingError::Body {
                        body: b.name.clone(),
                        reason: format!(
                            "reaches outside the domain {}..{} (the containers' walls plus two support radii) at {}",
                            fmt(lo),
                            fmt(hi),
                            fmt(x)
                        ),
                    });
                }
            }
        }
        for b in &bodies {
            let sd = |x: &Vector<T, D>| world.signed_distance(b.handle, &x.map(to_f64));
            if b.carve {
                // Keep the fluid outside the body and a rest gap from its boundary particles
                // (0.61 d off the surface of solids, whose particles sit d/2 inside it; a
                // rest gap off plates): the block starts at rest density beside them.
                let samples =
                    sim.boundary().positions[sim.boundary().sets[b.set].range.clone()].to_vec();
                let mut grid = sph_core::grid::CellGrid::<D>::default();
                grid.rebuild(&samples, gap);
                let reach = Vector::<T, D>::repeat(real(gap));
                let clear = |x: &Vector<T, D>| {
                    let mut near = false;
                    grid.for_each_point_near_box(&(x - reach), &(x + reach), |k| {
                        near |= (x - samples[k as usize]).norm_squared() < real::<T>(gap * gap);
                    });
                    !near
                };
                sim.retain_fluid(|x| sd(x) >= 0.0 && clear(x))?;
                continue;
            }
            let inside = sim.fluid().positions.iter().filter(|x| sd(x) < 0.0).count();
            if inside > 0 {
                return Err(CouplingError::Body {
                    body: b.name.clone(),
                    reason: format!("overlaps the fluid ({inside} fluid particles inside it): move the fluid block or the body, or set carve = true"),
                });
            }
        }
        let steps_rigid = bodies.iter().any(|b| b.kind != BodyKind::Fixed);
        Ok(Coupled {
            mode: CouplingMode::default(),
            sim,
            world,
            bodies,
            owner,
            steps_rigid,
            rigid_steps: 0,
            stats: CoupledStats::default(),
        })
    }
}

/// Contact skin of the wall slabs, in spacings. Rapier keeps two colliders the sum of
/// their skins apart. A container's first layer sits `gap − d/2` behind its face (the slab
/// sits on the face), a solid's particles [`SURFACE_INSET`]` d` inside its surface; with
/// the bodies' skin of [`body_contact_skin`], a solid resting on a wall leaves
/// `(gap − d/2) + d/2 + (gap − d/2) + d/2 = 2 gap` between the layers, and two resting
/// solids the same: one row of fluid at the rest gap from both, at rest density. With the
/// layers closer (no skin: `2 gap − d`, 1.22 d), a row caught there is compressed beyond
/// what any pressure can relieve, and PCISPH ran at its iteration cap under a resting 5x
/// box, throwing a particle at 16 times the drop's free-fall speed.
pub const CONTACT_SKIN: f64 = 0.5;

/// How far inside a solid's surface its boundary particles sit, in spacings (limited for
/// thin solids by [`crate::sampling::solid_inset`]): half a spacing, the distance at which
/// a fluid particle's own volume ends, so that the surface is where the fluid's volume
/// would end if the boundary particles were fluid (the convention of dummy-particle walls,
/// Adami, Hu & Adams 2012). The fluid under load then meets the surface where the body's
/// geometry says: a box held still 8 spacings deep feels Archimedes' buoyancy to 0.01 d of
/// depth under eq. (16) (tests/suite/bodies.rs). The rest gap less d/2 (0.61 d at h = d),
/// which places a fluid block at rest density against an unloaded wall, left the held box
/// a quarter spacing of depth short and light floating boxes 8-63% too deep.
pub const SURFACE_INSET: f64 = 0.5;

/// The bodies' contact skin (m) for the model's rest gap `gap` at spacing `d`:
/// `gap − SURFACE_INSET d`. A body's contact surface then lies `gap` outside its particles,
/// as a wall slab's (its face plus [`CONTACT_SKIN`]` d`) lies `gap` outside the wall's
/// layer, so resting solids keep their layers `2 gap` apart.
pub fn body_contact_skin(gap: f64, d: f64) -> f64 {
    gap - SURFACE_INSET * d
}

/// Fixed slabs just outside each face of a container's fluid region `[lo, hi]` (where the
/// walls push the fluid, `gap − d/2` inside their first layer), so rapier sees the tank
/// walls, with the contact skin of [`CONTACT_SKIN`]. Slabs are `10 d` thick; an open top
/// has no lid slab, as it has no lid layer, and its side walls end at the top of the fluid
/// region, as the SPH walls do.
fn add_wall_slabs<W: RigidWorld<D>, const D: usize>(
    world: &mut W,
    lo: Point<D>,
    hi: Point<D>,
    d: f64,
    open_top: bool,
) {
    let t = 10.0 * d;
    for a in 0..D {
        for side in [0, 1] {
            if open_top && a == D - 1 && side == 1 {
                continue;
            }
            let (mut slo, mut shi) = (lo.map(|v| v - t), hi.map(|v| v + t));
            if side == 0 {
                shi[a] = lo[a];
            } else {
                slo[a] = hi[a];
            }
            world.add_fixed_box(slo, shi, CONTACT_SKIN * d);
        }
    }
}

impl<T: Real, W: RigidWorld<D>, const D: usize> Coupled<T, W, D> {
    /// One coupled step of the fluid's `Δt` (32), with one rigid step of the same `Δt`:
    ///
    /// 1. kinematic bodies take their prescribed velocities at `t`;
    /// 2. every moving body's samples are placed by its pose, `x_b = R x_b⁰ + t`, with
    ///    `v_b = v + ω × (x_b − x_cm)` (sleeping and fixed bodies cost nothing);
    /// 3. the fluid steps, leaving the reactions `f_b` (eq. 24) on active boundary particles;
    /// 4. `F = Σ f_b`, `τ = Σ (x_b − x_cm) × f_b` over the body's active particles (eq. 25)
    ///    replace the bodies' external loads, and rapier steps the bodies by the same `Δt`
    ///    with gravity and contacts, unless no body is dynamic or kinematic.
    ///
    /// The rigid step uses the fluid's `Δt`, which the CFL and force bounds keep far below
    /// anything rapier needs, so there is no substepping either way.
    pub fn step(&mut self) -> Result<&CoupledStats, CouplingError> {
        let t = self.sim.time();
        for b in &self.bodies {
            if let (BodyKind::Kinematic, Some(m)) = (b.kind, &b.motion) {
                self.world
                    .set_velocity(b.handle, m.linear_velocity_at(t), m.angular_velocity);
            }
        }
        if self.steps_rigid {
            self.place_bodies()?;
        }
        self.hand_over_bodies()?;
        let fluid_stats = self.sim.step()?.clone();
        let dt = fluid_stats.dt;
        for b in self.bodies.iter_mut() {
            let state = self.world.state(b.handle);
            let boundary = self.sim.boundary();
            let (f, tau) = boundary.active_in(b.set).iter().fold(
                (Point::<D>::zeros(), Vector3::zeros()),
                |(f, tau), &k| {
                    let fb = boundary.forces[k as usize].map(to_f64);
                    let r = boundary.positions[k as usize].map(to_f64) - state.center_of_mass;
                    (f + fb, tau + lift(&r).cross(&lift(&fb)))
                },
            );
            b.force = f;
            b.torque = tau;
            if b.kind == BodyKind::Dynamic {
                self.world.set_fluid_load(b.handle, f, tau);
            }
        }
        if self.steps_rigid {
            let g = self.sim.params().gravity_at(t).map(to_f64);
            self.world.step(dt, g);
            self.rigid_steps += 1;
        }
        self.stats = CoupledStats {
            fluid: fluid_stats,
            rigid_stepped: self.steps_rigid,
        };
        self.count_penetrating();
        self.add_body_momenta();
        Ok(&self.stats)
    }

    /// Places every awake, movable body's samples by its pose (step 2 of [`Self::step`]).
    /// Bodies whose new and last placed boxes are both out of reach of the fluid (two
    /// supports plus the skin: their samples could affect neither a fluid particle nor the
    /// volume of a sample near one) stay parked: no placement, no volume update.
    fn place_bodies(&mut self) -> Result<(), CouplingError> {
        let reach = to_f64(self.sim.kernel().support() * real::<T>(2.0) + self.sim.params().skin());
        let fluid_box = self
            .sim
            .fluid()
            .positions
            .par_iter()
            .fold(
                || {
                    (
                        Point::<D>::repeat(f64::INFINITY),
                        Point::<D>::repeat(f64::NEG_INFINITY),
                    )
                },
                |(lo, hi), x| {
                    let x = x.map(to_f64);
                    (lo.inf(&x), hi.sup(&x))
                },
            )
            .reduce(
                || {
                    (
                        Point::<D>::repeat(f64::INFINITY),
                        Point::<D>::repeat(f64::NEG_INFINITY),
                    )
                },
                |a, b| (a.0.inf(&b.0), a.1.sup(&b.1)),
            );
        let near_fluid = |(lo, hi): (Point<D>, Point<D>)| {
            (0..D).all(|a| lo[a] <= fluid_box.1[a] + reach && hi[a] >= fluid_box.0[a] - reach)
        };
        for b in self.bodies.iter_mut() {
            if b.kind == BodyKind::Fixed || !self.world.is_moving(b.handle) {
                continue;
            }
            let placed = self.sim.boundary().bounds(b.set);
            b.parked = !near_fluid(self.world.aabb(b.handle))
                && !near_fluid((placed.0.map(to_f64), placed.1.map(to_f64)));
            if b.parked {
                continue;
            }
            let state = self.world.state(b.handle);
            let (x, v): (Vec<Vector<T, D>>, Vec<Vector<T, D>>) = b
                .local_samples
                .par_iter()
                .map(|q| {
                    let x = state.to_world(q);
                    (x.map(real::<T>), state.velocity_at(&x).map(real::<T>))
                })
                .unzip();
            self.sim.move_boundary_set(b.set, &x, &v)?;
        }
        Ok(())
    }

    /// Under strong coupling, gives the fluid's pressure solve every dynamic body near the
    /// fluid as plain data (mass, inverse inertia, centre of mass, velocities, volume, and
    /// the contacts rapier's last step found).
    fn hand_over_bodies(&mut self) -> Result<(), CouplingError> {
        let strong =
            self.mode == CouplingMode::Strong && self.sim.params().solver.is_incompressible();
        let bodies: Vec<sph_core::RigidBody> = if strong {
            self.bodies
                .iter()
                .filter(|b| b.kind == BodyKind::Dynamic && !b.parked)
                .map(|b| {
                    let state = self.world.state(b.handle);
                    let (mass, _) = self.world.mass_and_spin(b.handle);
                    sph_core::RigidBody {
                        set: b.set,
                        mass,
                        inverse_inertia: self.world.inverse_inertia(b.handle),
                        center_of_mass: lift(&state.center_of_mass),
                        linear_velocity: lift(&state.linear_velocity),
                        angular_velocity: state.angular_velocity,
                        volume: self.world.volume(b.handle),
                        contacts: self
                            .world
                            .contacts(b.handle)
                            .iter()
                            .map(|c| sph_core::RigidContact {
                                point: lift(&c.point),
                                normal: lift(&c.normal),
                                gap: c.gap,
                                obstacle_velocity: lift(&c.obstacle_velocity),
                                friction: c.friction,
                            })
                            .collect(),
                    }
                })
                .collect()
        } else {
            Vec::new()
        };
        if !(bodies.is_empty() && self.sim.rigid_bodies().is_empty()) {
            self.sim.set_rigid_bodies(bodies)?;
        }
        Ok(())
    }

    /// The coupling mode.
    pub fn mode(&self) -> CouplingMode {
        self.mode
    }

    /// Chooses the coupling mode from the next step on.
    pub fn set_mode(&mut self, mode: CouplingMode) {
        self.mode = mode;
    }

    /// Counts fluid particles more than half a spacing inside a body, testing only fluid
    /// particles that have a neighbour on some body (cost ∝ fluid near bodies).
    fn count_penetrating(&mut self) {
        let half = 0.5 * to_f64(self.sim.params().spacing);
        let (sim, world, owner, bodies) = (&self.sim, &self.world, &self.owner, &self.bodies);
        let x = &sim.fluid().positions;
        let mut per_body = vec![0usize; bodies.len()];
        for (i, xi) in x.iter().enumerate() {
            let nbr = sim.neighbors().of(i);
            let mut seen = NO_BODY;
            for &b in nbr.boundary.index {
                let k = owner[b as usize];
                if k != NO_BODY && k != seen {
                    seen = k;
                    if world.signed_distance(bodies[k as usize].handle, &xi.map(to_f64)) < -half {
                        per_body[k as usize] += 1;
                    }
                }
            }
        }
        for (b, n) in self.bodies.iter_mut().zip(&per_body) {
            b.penetrating = *n;
        }
        self.stats.fluid.penetrating_particles += per_body.iter().sum::<usize>();
    }

    /// Adds the bodies' linear momentum `m v` and angular momentum `x_cm × m v + I ω` to the
    /// fluid's (dynamic and kinematic bodies; fixed ones hold no momentum).
    fn add_body_momenta(&mut self) {
        let s = &mut self.stats.fluid;
        for b in self.bodies.iter().filter(|b| b.kind != BodyKind::Fixed) {
            let state: BodyState<D> = self.world.state(b.handle);
            let (m, spin) = self.world.mass_and_spin(b.handle);
            let p = lift(&state.linear_velocity) * m;
            let l = lift(&state.center_of_mass).cross(&p) + spin;
            for a in 0..3 {
                s.linear_momentum[a] += p[a];
                s.angular_momentum[a] += l[a];
            }
        }
    }

    /// The fluid simulation, e.g. to take or restore a checkpoint of the fluid.
    pub fn fluid_mut(&mut self) -> &mut Simulation<T, D> {
        &mut self.sim
    }

    /// The fluid simulation.
    pub fn fluid(&self) -> &Simulation<T, D> {
        &self.sim
    }

    /// The rigid world.
    pub fn world(&self) -> &W {
        &self.world
    }

    /// The rigid world, e.g. to push a body or change a joint between steps.
    pub fn world_mut(&mut self) -> &mut W {
        &mut self.world
    }

    /// The coupled bodies, with their last fluid loads.
    pub fn bodies(&self) -> &[CoupledBody<W::Body, D>] {
        &self.bodies
    }

    /// Prescribes a new motion for kinematic body `body` (index into [`Self::bodies`]),
    /// taking effect at the next step. Refused for dynamic and fixed bodies, and for
    /// non-finite velocities or a path whose times do not increase.
    pub fn set_motion(&mut self, body: usize, motion: Motion<D>) -> Result<(), CouplingError> {
        let n = self.bodies.len();
        let Some(b) = self.bodies.get_mut(body) else {
            return Err(CouplingError::Body {
                body: body.to_string(),
                reason: format!("no such body (there are {n})"),
            });
        };
        let refuse = |reason: &str| {
            Err(CouplingError::Body {
                body: b.name.clone(),
                reason: reason.into(),
            })
        };
        if b.kind != BodyKind::Kinematic {
            return refuse("only a kinematic body takes a prescribed motion");
        }
        let finite = motion
            .linear_velocity
            .iter()
            .chain(motion.angular_velocity.iter())
            .all(|c| c.is_finite())
            && motion
                .path
                .iter()
                .all(|(t, x)| t.is_finite() && x.iter().all(|c| c.is_finite()));
        if !finite {
            return refuse("prescribed motion must be finite");
        }
        if motion.path.windows(2).any(|w| w[1].0 <= w[0].0) {
            return refuse("path times must increase");
        }
        b.motion = Some(motion);
        Ok(())
    }

    /// Statistics of the last step.
    pub fn stats(&self) -> &CoupledStats {
        &self.stats
    }

    /// Number of rigid steps taken (zero when every body is fixed).
    pub fn rigid_steps(&self) -> u64 {
        self.rigid_steps
    }
}

impl<T: Real, W: RigidWorld<D>, const D: usize> std::fmt::Debug for Coupled<T, W, D> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Coupled {{ bodies: {}, fluid: {}, steps: {} }}",
            self.bodies.len(),
            self.sim.fluid().len(),
            self.sim.steps()
        )
    }
}
