//! Floating bodies (2D and 3D): the body's hull, Archimedes' draft of it, three readings
//! of the free surface beside it, and the draft read from them.

use crate::metrics::{mean, tail_times};
use crate::Probe;
use nalgebra::{Rotation3, Vector3};
use splashdown::scene::{Body, Shape};
use splashdown::{Field, Scene, SceneSimulation};

/// Floating box: the draft, sampled 40 times over the last half of the run. The box heaves
/// about its equilibrium (period about 0.75 s with the added mass; little damping in a
/// closed tank, and ±15% of the draft at 32 across) and the tank sloshes, so one sample at
/// the end says little. The study runs it for 6 s and averages over 3-6 s, four periods
/// after the start-up heave has died down: at 32 across (WCSPH, f64) the mean over 2-4 s
/// still read 0.03 d deeper than over 3-6 s, which in turn is within 0.005 d of 4-8 s.
pub(crate) fn draft_times(scene: &Scene) -> Vec<f64> {
    tail_times(scene, 0.5)
}

/// The hull of an upright floating body, as Archimedes' balance and the readings of the
/// surface beside it need it: its section in the plane of a 2D scene (measures per metre of
/// depth), or the body itself in 3D (the last axis up).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Section {
    /// 2D: an upright rectangle (a `cuboid`) of half extents `half_width` x `half_height`.
    Rectangle {
        /// Half its width (m).
        half_width: f64,
        /// Half its height (m).
        half_height: f64,
    },
    /// 2D: a disc (a `ball`) of `radius` (m).
    Disc {
        /// Radius (m).
        radius: f64,
    },
    /// 3D: an upright box (a `cuboid`) of half extents `x`, `y` and `z` (up).
    Cuboid {
        /// Half extents (m).
        half_extents: [f64; 3],
    },
    /// 3D: a sphere (a `ball`) of `radius` (m).
    Ball {
        /// Radius (m).
        radius: f64,
    },
}

impl Section {
    /// The hull of a scene's body in a scene of `dimension` 2 or 3: a cuboid (read upright,
    /// its rotation ignored) or a ball; `None` for other shapes or dimensions.
    pub fn of(body: &Body, dimension: usize) -> Option<Self> {
        match (body.shape, dimension) {
            (Shape::Cuboid, 2) => body.half_extents.as_ref().map(|h| Self::Rectangle {
                half_width: h[0],
                half_height: h[1],
            }),
            (Shape::Cuboid, 3) => body.half_extents.as_ref().map(|h| Self::Cuboid {
                half_extents: [h[0], h[1], h[2]],
            }),
            (Shape::Ball, 2) => body.radius.map(|radius| Self::Disc { radius }),
            (Shape::Ball, 3) => body.radius.map(|radius| Self::Ball { radius }),
            _ => None,
        }
    }

    /// From the centre down to the lowest point (m).
    pub fn half_height(&self) -> f64 {
        match *self {
            Self::Rectangle { half_height, .. } => half_height,
            Self::Cuboid { half_extents } => half_extents[2],
            Self::Disc { radius } | Self::Ball { radius } => radius,
        }
    }

    /// The volume (m³; in 2D the section's area, m² per metre of depth).
    pub fn volume(&self) -> f64 {
        self.volume_below(2.0 * self.half_height())
    }

    /// The volume below the level `depth` above the lowest point (m³; m² in 2D): for a disc
    /// the circular segment `R² acos(1 − t/R) − (R − t) √(2 R t − t²)`, for a sphere the cap
    /// `π t² (3R − t)/3`.
    pub fn volume_below(&self, depth: f64) -> f64 {
        let t = depth.clamp(0.0, 2.0 * self.half_height());
        match *self {
            Self::Rectangle { half_width, .. } => 2.0 * half_width * t,
            Self::Cuboid { half_extents: h } => 4.0 * h[0] * h[1] * t,
            Self::Disc { radius: r } => {
                r * r * (1.0 - t / r).clamp(-1.0, 1.0).acos()
                    - (r - t) * (2.0 * r * t - t * t).max(0.0).sqrt()
            }
            Self::Ball { radius: r } => std::f64::consts::PI * t * t * (3.0 * r - t) / 3.0,
        }
    }

    /// The upper surface above the centre at the horizontal offset `dx` from it (one
    /// component in 2D, two in 3D) (m); `None` outside the hull's footprint.
    fn top_at(&self, dx: &[f64]) -> Option<f64> {
        match *self {
            Self::Rectangle {
                half_width,
                half_height,
            } => (dx[0].abs() < half_width).then_some(half_height),
            Self::Cuboid { half_extents: h } => {
                (dx[0].abs() < h[0] && dx[1].abs() < h[1]).then_some(h[2])
            }
            Self::Disc { radius } | Self::Ball { radius } => {
                let r2 = dx.iter().map(|x| x * x).sum::<f64>();
                (r2 < radius * radius).then(|| (radius * radius - r2).sqrt())
            }
        }
    }

    /// True if the horizontal offset `dx` from the centre lies farther than `margin`
    /// outside the hull's footprint (beyond either half extent of a box, beyond the radius
    /// plus `margin` of a round hull).
    fn clear_of(&self, dx: &[f64], margin: f64) -> bool {
        match *self {
            Self::Rectangle { half_width, .. } => dx[0].abs() > half_width + margin,
            Self::Cuboid { half_extents: h } => {
                dx[0].abs() > h[0] + margin || dx[1].abs() > h[1] + margin
            }
            Self::Disc { radius } | Self::Ball { radius } => {
                dx.iter().map(|x| x * x).sum::<f64>().sqrt() > radius + margin
            }
        }
    }

    /// The height above the centre of the hull's highest point on the vertical line at the
    /// horizontal offset `dx` from its centre (one component in 2D, two in 3D), the hull
    /// turned by the rotation whose inverse is `to_body` ([`to_body_frame`]); `None` if the
    /// line misses it. For a box, the line's segment inside it is the slab
    /// intersection in the box's own frame.
    fn top_on_vertical(&self, dx: &[f64], to_body: &Rotation3<f64>) -> Option<f64> {
        let (half, up): (&[f64], usize) = match self {
            Self::Rectangle {
                half_width,
                half_height,
            } => (&[*half_width, *half_height][..], 1),
            Self::Cuboid { half_extents } => (&half_extents[..], 2),
            Self::Disc { .. } | Self::Ball { .. } => return self.top_at(dx),
        };
        // The line is `o + t e_up`; in the box's frame `Rᵀ o + t Rᵀ e_up`.
        let mut o = Vector3::zeros();
        o.as_mut_slice()[..up].copy_from_slice(&dx[..up]);
        let mut e = Vector3::zeros();
        e[up] = 1.0;
        let (o, e) = (to_body * o, to_body * e);
        let (mut lo, mut hi) = (f64::MIN, f64::MAX);
        for k in 0..=up {
            if e[k].abs() < 1e-12 {
                if o[k].abs() > half[k] {
                    return None;
                }
                continue;
            }
            let (a, b) = ((-half[k] - o[k]) / e[k], (half[k] - o[k]) / e[k]);
            lo = lo.max(a.min(b));
            hi = hi.min(a.max(b));
        }
        (lo <= hi).then_some(hi)
    }

    /// True if a fluid particle at `p` rests on the hull centred at `centre` and turned as
    /// `to_body` undoes ([`Self::top_on_vertical`]), with the fluid's level at `level`: above the
    /// hull's highest point on its vertical and above the level (the last coordinate is the
    /// height).
    fn carries(&self, centre: &[f64], to_body: &Rotation3<f64>, p: &[f64], level: f64) -> bool {
        let up = p.len() - 1;
        let mut dx = [0.0; 2];
        for a in 0..up {
            dx[a] = p[a] - centre[a];
        }
        p[up] > level
            && self
                .top_on_vertical(&dx[..up], to_body)
                .is_some_and(|top| p[up] > centre[up] + top)
    }

    /// The draft whose submerged volume is `volume` (m), for `volume` in `[0, volume()]`:
    /// the inverse of [`Self::volume_below`] (by bisection for round hulls, to round-off).
    pub fn draft_holding(&self, volume: f64) -> f64 {
        match *self {
            Self::Rectangle { .. } | Self::Cuboid { .. } => {
                volume / (self.volume() / (2.0 * self.half_height()))
            }
            Self::Disc { .. } | Self::Ball { .. } => bisect(0.0, 2.0 * self.half_height(), |t| {
                self.volume_below(t) - volume
            }),
        }
    }
}

/// The root of an increasing `f` between `lo` and `hi` (where it changes sign), to
/// round-off.
fn bisect(mut lo: f64, mut hi: f64, f: impl Fn(f64) -> f64) -> f64 {
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if f(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// `Rᵀ`, the inverse of the body's rotation `rotation` (`[angle]` about the third axis in
/// 2D; a scaled rotation axis in 3D), which takes world offsets into the body's frame.
fn to_body_frame(rotation: &[f64]) -> Rotation3<f64> {
    match *rotation {
        [angle] => Rotation3::from_axis_angle(&Vector3::z_axis(), -angle),
        [x, y, z] => Rotation3::from_scaled_axis(Vector3::new(x, y, z)).inverse(),
        _ => Rotation3::identity(),
    }
}

/// Three readings of the free surface of a tank with a floating body (heights along the
/// last axis: `y` in 2D, `z` in 3D).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FreeSurface {
    /// The level the fluid's volume fills beside the body: with the volume `V = Σ m/ρ_i`
    /// in a tank of base `B` (its width in 2D) with its floor at `y0`, the level `L` with
    /// `B (L − y0) − V_b(L − y_b) = V`, `V_b(t)` the body's volume below `t` above its
    /// bottom `y_b` ([`Section::volume_below`]; for a rectangle of width `w`,
    /// `L = y0 + (V − w (y_b − y0))/(B − w)`). It is where a tank holding that
    /// volume shows its surface. Each particle counts its mass over its density (eq. 15),
    /// not below `ρ0`: a weakly compressible column is compressed by its own weight (by
    /// `g H/(2 c²)` on average, 0.24% in `floating_box_2d`), which lowers its surface by
    /// `g H²/(2 c²)` whatever the resolution, while a deficit at the free surface is
    /// missing neighbours, not expansion (the pressure is clamped there too). Those kernel
    /// volumes are scaled by the bulk's packing factor, a particle's counted volume over
    /// its kernel volume in a band below the body and the surface: the kernel sum of a
    /// settled packing reads 0.25-0.33% below its counted number density times `m`, which
    /// left the level 0.1 d high in a 30-spacing column and 0.2 d in a 60-spacing one (a
    /// part of the drafts that grew with the resolution). The fluid resting on the body
    /// ([`water_on_body`]) is left out of `V`: it loads the body, and counted in the pool
    /// too it raised this level by its volume over `B − w` (0.15 d with the half spacing
    /// of water a surfaced 16 d box carries in a 60 d tank).
    pub filled: f64,
    /// Where the fluid's hydrostatic pressure extrapolates to zero: the mean of
    /// `y + p/(ρ0 g)` over the particles deeper than two supports below the top of their
    /// column and farther than two supports from the walls, the floor and the body (the
    /// continuum's `p = 0`). It lies 0.27-0.34 d above `filled` (time-averaged over
    /// 0.25-1 s, `floating_box_2d`; 0.21-0.23 d over the light boxes' settled window). The
    /// reading takes the pressure's gradient as `ρ0 g`; the settled pressure is about 2%
    /// steeper at `h = d`
    /// (`hydrostatic::settled_pool_carries_gravity_with_its_discrete_gradient`), which
    /// puts this level above the `p = 0` isobar by 2% of the samples' mean depth. Fitting
    /// the slope instead ([`zero_pressure_fit`]) does not pin the isobar better: the
    /// extrapolation over the column's depth moves it by 1-2% of a shallow draft with the
    /// window (docs/results.md).
    pub zero_pressure: f64,
    /// The undisturbed level far from the body: the top particle plus `d/2`, averaged over
    /// columns one spacing wide (square in 3D) farther than four spacings from the body. The
    /// top rows, their pressure clamped at zero with half a support empty, pack closer than
    /// `d`: this lies 0.12-0.17 d below `filled` (`floating_box_2d`, the light boxes).
    pub top: f64,
}

/// The free surface of the scene's first container beside its first body, a cuboid or a
/// ball, in 2D or 3D; `None` without them.
pub fn free_surface(sim: &SceneSimulation, scene: &Scene) -> Option<FreeSurface> {
    let dim = scene.dimension;
    let (body, spec, c) = (
        sim.bodies().into_iter().next()?,
        scene.body.first()?,
        scene.container.first()?,
    );
    let section = Section::of(spec, dim)?;
    let up = dim - 1;
    let d = scene.spacing;
    let reach = 2.0 * scene.smoothing_ratio * d;
    let positions = sim.field(Field::Positions);
    let base: f64 = (0..up).map(|a| c.max[a] - c.min[a]).product();
    let bottom = body.position[up] - section.half_height();
    let particle = d.powi(dim as i32) * scene.rest_density;
    let volumes: Vec<f64> = sim
        .field(Field::Densities)
        .iter()
        .map(|rho| particle / rho.max(scene.rest_density))
        .collect();
    // `B (L − y0) − V_b(L − y_b)` grows with `L` (the tank's base is larger than the body's
    // footprint); below `y0` it is negative, at `y0 + (V + V_b)/B` at least `V`.
    let fill = |volume: f64| {
        bisect(
            c.min[up],
            c.min[up] + (volume + section.volume()) / base,
            |level| base * (level - c.min[up]) - section.volume_below(level - bottom) - volume,
        )
    };
    let kernel_volume: f64 = volumes.iter().sum();
    // The band below both the body and the surface (which the kernel volumes place within
    // 0.3% of the depth).
    let band_top = bottom.min(fill(kernel_volume));
    let packing = packing_factor(&positions, &volumes, c.min[up], band_top, base, reach, up)?;
    // The fluid resting on the body is not in the pool: the level all of it would fill
    // first, then the level the rest fills.
    let everything = fill(packing * kernel_volume);
    let to_body = to_body_frame(&body.rotation);
    let in_pool: f64 = positions
        .chunks(dim)
        .zip(&volumes)
        .filter(|(p, _)| !section.carries(&body.position, &to_body, p, everything))
        .map(|(_, v)| v)
        .sum();
    let filled = fill(packing * in_pool);
    // Columns one spacing wide over the base, indexed row-major.
    let counts: Vec<usize> = (0..up)
        .map(|a| ((c.max[a] - c.min[a]) / d).round().max(1.0) as usize)
        .collect();
    let column = |p: &[f64]| {
        (0..up).fold(0, |k, a| {
            let i = (((p[a] - c.min[a]) / d).max(0.0) as usize).min(counts[a] - 1);
            k * counts[a] + i
        })
    };
    // The horizontal offset from the body's centre (`up` components used), without an
    // allocation per particle.
    let offset = |p: &[f64]| {
        let mut dx = [0.0; 2];
        for a in 0..up {
            dx[a] = p[a] - body.position[a];
        }
        dx
    };
    let mut top = vec![f64::MIN; counts.iter().product()];
    for p in positions.chunks(dim) {
        let k = column(p);
        top[k] = top[k].max(p[up]);
    }
    // The centre of column `k`, horizontal axes only.
    let centre = |mut k: usize| {
        let mut x = [0.0; 2];
        for a in (0..up).rev() {
            x[a] = c.min[a] + ((k % counts[a]) as f64 + 0.5) * d;
            k /= counts[a];
        }
        x
    };
    let tops: Vec<f64> = (0..top.len())
        .filter(|&k| top[k] > f64::MIN && section.clear_of(&offset(&centre(k))[..up], 4.0 * d))
        .map(|k| top[k] + 0.5 * d)
        .collect();
    let g = scene.gravity.as_ref().map_or(9.81, |g| -g[up]);
    let deep = |p: &[f64]| {
        section.clear_of(&offset(p)[..up], reach)
            && (0..up).all(|a| p[a] > c.min[a] + reach && p[a] < c.max[a] - reach)
            && p[up] > c.min[up] + reach
            && p[up] < top[column(p)] - reach
    };
    let heads: Vec<f64> = positions
        .chunks(dim)
        .zip(sim.field(Field::Pressures).iter())
        .filter(|(p, _)| deep(p))
        .map(|(p, pressure)| p[up] + pressure / (scene.rest_density * g))
        .collect();
    (!heads.is_empty() && !tops.is_empty()).then(|| FreeSurface {
        filled,
        zero_pressure: mean(&heads),
        top: mean(&tops),
    })
}

/// The volume a fluid particle takes in the bulk of the pool over its kernel volume
/// `m/max(ρ, ρ0)`: the band's mean kernel volume against the inverse of its number
/// density counted. On a settled disordered packing at `h = d` the kernel sum (eq. 15)
/// reads 0.25-0.33% below the particles' number density times `m` (2D, every solver, at
/// d = 1 cm and 5 mm alike; `hydrostatic::kernel_sum_of_a_settled_packing`), so the kernel
/// volumes alone under-fill the tank by that fraction of its depth: 0.1 d in a 30 d column,
/// 0.2 d in a 60 d one (in 3D, 0.09 d in the half-density ball's 15 d pool). The band
/// spans the tank's base, from one support above the floor (its layered rows) to one
/// support below `band_top` (the lower of the body's bottom and the surface), with the
/// weight `sin²(π s)` over its height fraction `s`, so that particles crossing its ends
/// (and the floor's rows next to it) enter smoothly and one frame's count is steady.
/// `None` if the band is thinner than a support or holds no particle.
fn packing_factor(
    positions: &[f64],
    volumes: &[f64],
    floor: f64,
    band_top: f64,
    base: f64,
    reach: f64,
    up: usize,
) -> Option<f64> {
    let (lo, hi) = (floor + reach, band_top - reach);
    if hi - lo < reach {
        return None;
    }
    // The weighted kernel volumes against the weighted space, `∫ sin²(π s) ds = 1/2` of
    // the band's `base (hi − lo)`: the counted volume per particle over the mean kernel one.
    let weighted_volume: f64 = positions
        .chunks(up + 1)
        .map(|p| (p[up] - lo) / (hi - lo))
        .zip(volumes)
        .filter(|(s, _)| (0.0..=1.0).contains(s))
        .map(|(s, v)| (std::f64::consts::PI * s).sin().powi(2) * v)
        .sum();
    (weighted_volume > 0.0).then(|| 0.5 * base * (hi - lo) / weighted_volume)
}

/// The level `y` where pressure samples `(y, p)` extrapolate to zero along their
/// least-squares line `p = a + b y`, and the line's gradient `−b` over `rho0_g` (`ρ0 g`).
/// `None` with fewer than two distinct heights or a line that does not fall upwards.
pub fn zero_pressure_fit(
    samples: impl Iterator<Item = (f64, f64)>,
    rho0_g: f64,
) -> Option<(f64, f64)> {
    let (mut n, mut sy, mut sp, mut syy, mut syp) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (y, p) in samples {
        n += 1.0;
        sy += y;
        sp += p;
        syy += y * y;
        syp += y * p;
    }
    let (my, mp) = (sy / n, sp / n);
    let (var, cov) = (syy / n - my * my, syp / n - my * mp);
    let slope = cov / var;
    (n >= 2.0 && var > 0.0 && slope < 0.0).then(|| (my - mp / slope, -slope / rho0_g))
}

/// The draft of the scene's first body, a cuboid or a ball: from the level its fluid's
/// volume fills ([`FreeSurface::filled`]) to the body's lowest point; NaN if the scene has
/// no such body in a container. Archimedes puts the bottom at [`archimedes_draft`] below
/// that level. The SPH surface's own readings are off it by a fraction of `d`
/// ([`FreeSurface`]), and it does not heave with the tank's sloshing.
pub fn draft(sim: &SceneSimulation, scene: &Scene) -> f64 {
    drafts(sim, scene)[0]
}

/// The draft read from the level the fluid's volume fills, from the level where its
/// hydrostatic pressure extrapolates to zero, and from the undisturbed level far from the
/// body ([`FreeSurface`]), in that order; NaN as [`draft`].
pub fn drafts(sim: &SceneSimulation, scene: &Scene) -> Vec<f64> {
    free_surface(sim, scene).map_or(vec![f64::NAN; 3], |s| drafts_from(sim, scene, &s))
}

/// [`drafts`] from a `surface` already read ([`free_surface`]).
pub fn drafts_from(sim: &SceneSimulation, scene: &Scene, surface: &FreeSurface) -> Vec<f64> {
    let (Some(body), Some(section)) = (
        sim.bodies().into_iter().next(),
        scene
            .body
            .first()
            .and_then(|b| Section::of(b, scene.dimension)),
    ) else {
        return vec![f64::NAN; 3];
    };
    let bottom = body.position[scene.dimension - 1] - section.half_height();
    vec![
        surface.filled - bottom,
        surface.zero_pressure - bottom,
        surface.top - bottom,
    ]
}

/// The fluid resting on the scene's first body (kg; per metre of depth in 2D): particles
/// above its upper surface (as it is turned) and above the filled level of `surface`
/// ([`FreeSurface::filled`]). A surfaced flat-topped box carries the particles that rose
/// with it, whose weight Archimedes' balance must include; a disc sheds them.
pub fn water_on_body(sim: &SceneSimulation, scene: &Scene, surface: &FreeSurface) -> f64 {
    let dim = scene.dimension;
    let (Some(body), Some(section)) = (
        sim.bodies().into_iter().next(),
        scene.body.first().and_then(|b| Section::of(b, dim)),
    ) else {
        return 0.0;
    };
    let to_body = to_body_frame(&body.rotation);
    let resting = sim
        .field(Field::Positions)
        .chunks(dim)
        .filter(|p| section.carries(&body.position, &to_body, p, surface.filled))
        .count();
    resting as f64 * scene.rest_density * scene.spacing.powi(dim as i32)
}

/// Archimedes' draft of the scene's first body, a cuboid or a ball: the draft whose
/// submerged volume holds the body's mass of fluid, `V(T) = (ρ_b/ρ0) V`
/// ([`Section::draft_holding`]; a box's height × `ρ_b/ρ0`).
pub fn archimedes_draft(scene: &Scene) -> Result<f64, String> {
    let spec = scene.body.first().ok_or("the scene has no body")?;
    let section =
        Section::of(spec, scene.dimension).ok_or("the body is neither a cuboid nor a ball")?;
    let ratio = spec.density.ok_or("the body has no density")? / scene.rest_density;
    if !(0.0..1.0).contains(&ratio) {
        return Err(format!(
            "the body's density is {ratio} of the fluid's: it does not float"
        ));
    }
    Ok(section.draft_holding(ratio * section.volume()))
}

/// `|mean draft / draft_Archimedes − 1|` ([`archimedes_draft`]), the draft read from the
/// level the fluid's volume fills.
pub(crate) fn draft_error(
    _: &SceneSimulation,
    scene: &Scene,
    probes: &[Probe],
) -> Result<f64, String> {
    mean_draft_error(scene, &probes.iter().map(|p| p[0]).collect::<Vec<_>>())
}

/// The same with the draft read from the zero-pressure level.
pub(crate) fn zero_pressure_draft_error(
    _: &SceneSimulation,
    scene: &Scene,
    probes: &[Probe],
) -> Result<f64, String> {
    mean_draft_error(scene, &probes.iter().map(|p| p[1]).collect::<Vec<_>>())
}

pub(crate) fn mean_draft_error(scene: &Scene, drafts: &[f64]) -> Result<f64, String> {
    let archimedes = archimedes_draft(scene)?;
    if drafts.is_empty() || drafts.iter().any(|p| !p.is_finite()) {
        return Err("the draft could not be sampled".into());
    }
    Ok((mean(drafts) / archimedes - 1.0).abs())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The disc's segment area against its limits and a quadrature, and the draft that
    /// inverts it; the rectangle's against its closed form.
    #[test]
    fn sections_hold_their_areas() {
        let disc = Section::Disc { radius: 0.3 };
        let r = 0.3f64;
        assert!((disc.volume() - std::f64::consts::PI * r * r).abs() < 1e-15);
        assert!((disc.volume_below(r) - 0.5 * disc.volume()).abs() < 1e-15);
        // Midpoint rule over 100,000 slices of the width 2 √(R² − (y − R)²); the width grows
        // as √y from the bottom, so the rule converges as n^(-3/2): about 3e-8 here.
        let t = 0.07;
        let n = 100_000;
        let quad: f64 = (0..n)
            .map(|k| {
                let y = (k as f64 + 0.5) * t / n as f64;
                2.0 * (r * r - (y - r) * (y - r)).sqrt() * t / n as f64
            })
            .sum();
        assert!((disc.volume_below(t) - quad).abs() < 1e-6 * quad);
        for area in [1e-4, 0.05, 0.2] {
            assert!((disc.volume_below(disc.draft_holding(area)) - area).abs() < 1e-12);
        }
        let rect = Section::Rectangle {
            half_width: 0.08,
            half_height: 0.04,
        };
        assert_eq!(rect.volume_below(0.01), 0.16 * 0.01);
        assert_eq!(rect.volume_below(1.0), rect.volume());
        assert!((rect.draft_holding(0.0016) - 0.01).abs() < 1e-15);
    }

    /// The sphere's cap against its limits and the integral of its slices' areas
    /// `π (2 R z − z²)`, `π (R t² − t³/3)`; the box's against its closed form; the drafts
    /// that invert them.
    #[test]
    fn hulls_in_3d_hold_their_volumes() {
        let r = 0.2f64;
        let ball = Section::Ball { radius: r };
        let pi = std::f64::consts::PI;
        assert!((ball.volume() - 4.0 / 3.0 * pi * r.powi(3)).abs() < 1e-15);
        assert!((ball.volume_below(r) - 0.5 * ball.volume()).abs() < 1e-15);
        let t = 0.07;
        assert!((ball.volume_below(t) - pi * (r * t * t - t.powi(3) / 3.0)).abs() < 1e-15);
        for v in [1e-5, 0.01, 0.03] {
            assert!((ball.volume_below(ball.draft_holding(v)) - v).abs() < 1e-12);
        }
        let cuboid = Section::Cuboid {
            half_extents: [0.1, 0.2, 0.05],
        };
        assert!((cuboid.volume() - 0.2 * 0.4 * 0.1).abs() < 1e-15);
        assert!((cuboid.volume_below(0.01) - 0.2 * 0.4 * 0.01).abs() < 1e-15);
        assert!((cuboid.draft_holding(0.0008) - 0.01).abs() < 1e-15);
        // Footprints: a box's corner region is outside, a round hull's by its radius.
        assert!(cuboid.clear_of(&[0.0, 0.25], 0.01) && !cuboid.clear_of(&[0.05, 0.15], 0.01));
        assert!(ball.clear_of(&[0.15, 0.15], 0.0) && !ball.clear_of(&[0.1, 0.1], 0.0));
        assert_eq!(cuboid.top_at(&[0.05, -0.1]), Some(0.05));
        assert!((ball.top_at(&[0.12, 0.0]).unwrap() - 0.16).abs() < 1e-15);
    }

    /// The highest point of a turned box on a vertical line, against the geometry of the
    /// turned corners: a rectangle turned by θ reads `(h/2)/cos θ` over its centre and its
    /// raised corner's height at that corner's offset; a cuboid turned by θ about `y`
    /// (`[0, θ, 0]`, which takes `x` towards `−z`) shows in its `x`-`z` section the
    /// rectangle turned by `−θ`, the mirror image of the first; a line past a hull misses it.
    #[test]
    fn turned_boxes_show_their_tops() {
        let (a, b, theta) = (0.08f64, 0.04f64, 0.1f64);
        let rect = Section::Rectangle {
            half_width: a,
            half_height: b,
        };
        let (s, c) = theta.sin_cos();
        let over_centre = rect
            .top_on_vertical(&[0.0], &to_body_frame(&[theta]))
            .unwrap();
        assert!((over_centre - b / c).abs() < 1e-15);
        // The corner (−a, +b) turned counter-clockwise is the highest point.
        let corner = [-a * c - b * s, -a * s + b * c];
        let top = rect
            .top_on_vertical(&[corner[0] + 1e-12], &to_body_frame(&[theta]))
            .unwrap();
        assert!(
            (top - corner[1]).abs() < 1e-9,
            "{top} against {}",
            corner[1]
        );
        assert!(rect
            .top_on_vertical(&[corner[0] - 1e-6], &to_body_frame(&[theta]))
            .is_none());
        assert_eq!(
            rect.top_on_vertical(&[0.02], &to_body_frame(&[0.0])),
            Some(b)
        );
        let cuboid = Section::Cuboid {
            half_extents: [a, 0.2, b],
        };
        let turned = cuboid
            .top_on_vertical(&[0.0, 0.1], &to_body_frame(&[0.0, theta, 0.0]))
            .unwrap();
        assert!((turned - b / c).abs() < 1e-12);
        let left = cuboid
            .top_on_vertical(&[-0.05, 0.0], &to_body_frame(&[0.0, theta, 0.0]))
            .unwrap();
        let mirrored = rect
            .top_on_vertical(&[0.05], &to_body_frame(&[theta]))
            .unwrap();
        assert!((left - mirrored).abs() < 1e-12, "{left} against {mirrored}");
        assert!(cuboid
            .top_on_vertical(&[0.0, 0.25], &to_body_frame(&[0.0, theta, 0.0]))
            .is_none());
    }

    /// The filled level leaves the water resting on a body out of the pool and counts it on
    /// the body instead: a 0.6 m x 0.3 m pool (d = 1 cm) under a box held clear of it, with
    /// two rows of twelve particles placed on the box's top, read before any step: the
    /// level is the one the pool's own particles fill (about 0.3 m), where counted in the
    /// pool the 24 particles would raise it by 24 d²/0.6 m = 0.4 d. Turned by 0.1 rad about
    /// its centre, the box still carries the rows placed over its turned top (the lower
    /// particles of the rows on its lowered side lie under its upright top face).
    #[test]
    fn water_on_a_body_is_not_in_the_pool() {
        for angle in [0.0f64, 0.1] {
            // The rows' heights over the turned top face at their columns.
            let (s, c) = angle.sin_cos();
            let rows: String = (0..12)
                .map(|k| {
                    let x = -0.055 + 0.01 * k as f64;
                    // The top face `y' = 0.04` at `x' = ...`, in the world frame over `x`.
                    let top = (0.04 + x * s) / c;
                    format!(
                        "[[fluid]]\nmin = [{}, {}]\nmax = [{}, {}]\n",
                        0.3 + x - 0.005,
                        0.36 + top,
                        0.3 + x + 0.005,
                        0.36 + top + 0.02
                    )
                })
                .collect();
            let text = format!(
                "dimension = 2\nspacing = 0.01\nsolver = \"pcisph\"\n\
                 [[container]]\nmin = [0.0, 0.0]\nmax = [0.6, 0.6]\n\
                 [[fluid]]\nmin = [0.0, 0.0]\nmax = [0.6, 0.3]\n{rows}\
                 [[body]]\nname = \"box\"\nkind = \"kinematic\"\nshape = \"cuboid\"\n\
                 half_extents = [0.08, 0.04]\nposition = [0.3, 0.36]\nrotation = [{angle}]\n"
            );
            let scene = Scene::from_toml_str(&text, "puddle.toml").unwrap();
            let sim = SceneSimulation::new(&scene).unwrap();
            assert_eq!(sim.fluid_len(), 60 * 30 + 24, "angle {angle}");
            // The level the pool's own particles fill (the square lattice's `d²` each, over
            // the base; the hull is clear of it), and the one all of them would fill. The
            // kernel volumes `m/ρ` of the lattice are 8.6e-4 smaller (its kernel sum at
            // `h = d`): read with them alone the level would be 0.026 d low.
            let x = sim.field(Field::Positions);
            let pool = x.chunks(2).filter(|p| p[1] < 0.3).count() as f64 * 1e-4 / 0.6;
            let all = x.len() as f64 / 2.0 * 1e-4 / 0.6;
            assert!(
                all - pool > 0.003,
                "angle {angle}: the rows add {}",
                all - pool
            );
            let surface = free_surface(&sim, &scene).unwrap();
            // To a thousandth of a spacing: the band's weighted count of whole lattice rows
            // gives the number density to the quadrature error of its `sin²` weight (about
            // 1e-4 d of level here), 25 times below what the kernel volumes miss.
            assert!(
                (surface.filled - pool).abs() < 1e-5,
                "angle {angle}: filled level {} against the pool's {pool}",
                surface.filled
            );
            let water = water_on_body(&sim, &scene, &surface);
            assert!(
                (water - 24.0 * 0.1).abs() < 1e-9,
                "angle {angle}: {water} kg"
            );
        }
    }
}
