//! Floating bodies (2D): the body's cross-section, Archimedes' draft of it, three readings
//! of the free surface beside it, and the draft read from them.

use crate::metrics::{field, mean, tail_times};
use crate::Probe;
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

/// The cross-section of an upright floating body in the plane of a 2D scene: what
/// Archimedes' balance and the readings of the surface beside it need of it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Section {
    /// An upright rectangle (a `cuboid`) of half extents `half_width` x `half_height`.
    Rectangle {
        /// Half its width (m).
        half_width: f64,
        /// Half its height (m).
        half_height: f64,
    },
    /// A disc (a `ball`) of `radius` (m).
    Disc {
        /// Radius (m).
        radius: f64,
    },
}

impl Section {
    /// The section of a scene's body: a cuboid (read upright, its rotation ignored) or a
    /// ball; `None` for other shapes.
    pub fn of(body: &Body) -> Option<Self> {
        match body.shape {
            Shape::Cuboid => body.half_extents.as_ref().map(|h| Self::Rectangle {
                half_width: h[0],
                half_height: h[1],
            }),
            Shape::Ball => body.radius.map(|radius| Self::Disc { radius }),
            _ => None,
        }
    }

    /// Half the width (m).
    pub fn half_width(&self) -> f64 {
        match *self {
            Self::Rectangle { half_width, .. } => half_width,
            Self::Disc { radius } => radius,
        }
    }

    /// From the centre down to the lowest point (m).
    pub fn half_height(&self) -> f64 {
        match *self {
            Self::Rectangle { half_height, .. } => half_height,
            Self::Disc { radius } => radius,
        }
    }

    /// The area (m²).
    pub fn area(&self) -> f64 {
        self.area_below(2.0 * self.half_height())
    }

    /// The area of the section below the level `depth` above its lowest point (m²): for a
    /// disc the circular segment `R² acos(1 − t/R) − (R − t) √(2 R t − t²)`.
    pub fn area_below(&self, depth: f64) -> f64 {
        let t = depth.clamp(0.0, 2.0 * self.half_height());
        match *self {
            Self::Rectangle { half_width, .. } => 2.0 * half_width * t,
            Self::Disc { radius: r } => {
                r * r * (1.0 - t / r).clamp(-1.0, 1.0).acos()
                    - (r - t) * (2.0 * r * t - t * t).max(0.0).sqrt()
            }
        }
    }

    /// The upper surface at horizontal offset `dx` from the centre, above the centre (m);
    /// `None` beyond the section's width.
    fn top_at(&self, dx: f64) -> Option<f64> {
        match *self {
            Self::Rectangle {
                half_width,
                half_height,
            } => (dx.abs() < half_width).then_some(half_height),
            Self::Disc { radius } => {
                (dx.abs() < radius).then(|| (radius * radius - dx * dx).sqrt())
            }
        }
    }

    /// The draft whose submerged area is `area` (m), for `area` in `[0, area()]`: the
    /// inverse of [`Self::area_below`] (by bisection for the disc, to round-off).
    pub fn draft_holding(&self, area: f64) -> f64 {
        match *self {
            Self::Rectangle { half_width, .. } => area / (2.0 * half_width),
            Self::Disc { .. } => {
                bisect(0.0, 2.0 * self.half_height(), |t| self.area_below(t) - area)
            }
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

/// Three readings of the free surface of a tank with a floating body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FreeSurface {
    /// The level the fluid's volume fills beside the body: with the volume `V = Σ m/ρ_i`
    /// in a tank of width `W` with its floor at `y0`, the level `L` with
    /// `W (L − y0) − A(L − y_b) = V`, `A(t)` the body's section below `t` above its bottom
    /// `y_b` ([`Section::area_below`]; for a rectangle of width `w`,
    /// `L = y0 + (V − w (y_b − y0))/(W − w)`). It is where a tank holding that
    /// volume shows its surface. Each particle counts its mass over its density (eq. 15),
    /// not below `ρ0`: a weakly compressible column is compressed by its own weight (by
    /// `g H/(2 c²)` on average, 0.24% in `floating_box_2d`), which lowers its surface by
    /// `g H²/(2 c²)` whatever the resolution, while a deficit at the free surface is
    /// missing neighbours, not expansion (the pressure is clamped there too).
    pub filled: f64,
    /// Where the fluid's hydrostatic pressure extrapolates to zero: the mean of
    /// `y + p/(ρ0 g)` over the particles deeper than two supports below the top row and
    /// farther than two supports from the walls and the body (the continuum's `p = 0`).
    /// It lies 0.13-0.17 d above `filled` (time-averaged, `floating_box_2d`). The reading
    /// takes the pressure's gradient as `ρ0 g`; the settled pressure is about 2% steeper at
    /// `h = d` (`hydrostatic::settled_pool_carries_gravity_with_its_discrete_gradient`), which
    /// puts this level above the `p = 0` isobar by 2% of the samples' mean depth. Fitting
    /// the slope instead ([`zero_pressure_fit`]) does not pin the isobar better: the
    /// extrapolation over the column's depth moves it by 1-2% of a shallow draft with the
    /// window (docs/results.md).
    pub zero_pressure: f64,
    /// The undisturbed level far from the body: the top particle plus `d/2`, averaged over
    /// columns one spacing wide farther than four spacings from the body. The top rows,
    /// their pressure clamped at zero with half a support empty, pack closer than `d`:
    /// this lies 0.23-0.30 d below `filled`.
    pub top: f64,
}

/// The free surface of the scene's first container beside its first body, a cuboid or a
/// ball (2D); `None` without them.
pub fn free_surface(sim: &SceneSimulation, scene: &Scene) -> Option<FreeSurface> {
    let (body, spec, c) = (
        sim.bodies().into_iter().next()?,
        scene.body.first()?,
        scene.container.first()?,
    );
    let section = Section::of(spec)?;
    let half_width = section.half_width();
    let d = scene.spacing;
    let reach = 2.0 * scene.smoothing_ratio * d;
    let positions = field(sim, Field::Positions);
    let width = c.max[0] - c.min[0];
    let bottom = body.position[1] - section.half_height();
    let volume: f64 = sim
        .field(Field::Densities)
        .iter()
        .map(|rho| d * d * scene.rest_density / rho.max(scene.rest_density))
        .sum();
    let filled = match section {
        Section::Rectangle { .. } => {
            c.min[1]
                + (volume - 2.0 * half_width * (bottom - c.min[1])) / (width - 2.0 * half_width)
        }
        // `W (L − y0) − A(L − y_b)` grows with `L` (the tank is wider than the body);
        // below `y0` it is negative, at `y0 + (V + A)/W` at least `V`.
        Section::Disc { .. } => bisect(
            c.min[1],
            c.min[1] + (volume + section.area()) / width,
            |level| width * (level - c.min[1]) - section.area_below(level - bottom) - volume,
        ),
    };
    let columns = (width / d).round().max(1.0) as usize;
    let column = |x: f64| (((x - c.min[0]) / d) as usize).min(columns - 1);
    let clear = |x: f64, margin: f64| (x - body.position[0]).abs() > half_width + margin;
    let mut top = vec![f64::MIN; columns];
    for p in &positions {
        top[column(p[0])] = top[column(p[0])].max(p[1]);
    }
    let tops: Vec<f64> = top
        .iter()
        .enumerate()
        .filter(|&(k, &y)| clear(c.min[0] + (k as f64 + 0.5) * d, 4.0 * d) && y > f64::MIN)
        .map(|(_, y)| y + 0.5 * d)
        .collect();
    let g = scene.gravity.as_ref().map_or(9.81, |g| -g[1]);
    let deep = |p: &[f64; 2]| {
        clear(p[0], reach)
            && p[0] > c.min[0] + reach
            && p[0] < c.max[0] - reach
            && p[1] > c.min[1] + reach
            && p[1] < top[column(p[0])] - reach
    };
    let heads: Vec<f64> = positions
        .iter()
        .zip(sim.field(Field::Pressures).iter())
        .filter(|(p, _)| deep(p))
        .map(|(p, pressure)| p[1] + pressure / (scene.rest_density * g))
        .collect();
    (!heads.is_empty() && !tops.is_empty()).then(|| FreeSurface {
        filled,
        zero_pressure: mean(&heads),
        top: mean(&tops),
    })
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
        scene.body.first().and_then(Section::of),
    ) else {
        return vec![f64::NAN; 3];
    };
    let bottom = body.position[1] - section.half_height();
    vec![
        surface.filled - bottom,
        surface.zero_pressure - bottom,
        surface.top - bottom,
    ]
}

/// The fluid resting on the scene's first body (kg per metre of depth): particles within
/// its width, above its upper surface and above the filled level of `surface`
/// ([`FreeSurface::filled`]). A surfaced flat-topped box carries the particles that rose
/// with it, whose weight Archimedes' balance must include; a disc sheds them.
pub fn water_on_body(sim: &SceneSimulation, scene: &Scene, surface: &FreeSurface) -> f64 {
    let (Some(body), Some(section)) = (
        sim.bodies().into_iter().next(),
        scene.body.first().and_then(Section::of),
    ) else {
        return 0.0;
    };
    let (xc, yc) = (body.position[0], body.position[1]);
    let resting = field(sim, Field::Positions)
        .iter()
        .filter(|p| {
            p[1] > surface.filled && section.top_at(p[0] - xc).is_some_and(|top| p[1] > yc + top)
        })
        .count();
    resting as f64 * scene.rest_density * scene.spacing * scene.spacing
}

/// Archimedes' draft of the scene's first body, a cuboid or a ball: the draft whose
/// submerged section holds the body's mass of fluid, `A(T) = (ρ_b/ρ0) A`
/// ([`Section::draft_holding`]; a rectangle's height × `ρ_b/ρ0`).
pub fn archimedes_draft(scene: &Scene) -> Result<f64, String> {
    let spec = scene.body.first().ok_or("the scene has no body")?;
    let section = Section::of(spec).ok_or("the body is neither a cuboid nor a ball")?;
    let ratio = spec.density.ok_or("the body has no density")? / scene.rest_density;
    if !(0.0..1.0).contains(&ratio) {
        return Err(format!(
            "the body's density is {ratio} of the fluid's: it does not float"
        ));
    }
    Ok(section.draft_holding(ratio * section.area()))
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
        assert!((disc.area() - std::f64::consts::PI * r * r).abs() < 1e-15);
        assert!((disc.area_below(r) - 0.5 * disc.area()).abs() < 1e-15);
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
        assert!((disc.area_below(t) - quad).abs() < 1e-6 * quad);
        for area in [1e-4, 0.05, 0.2] {
            assert!((disc.area_below(disc.draft_holding(area)) - area).abs() < 1e-12);
        }
        let rect = Section::Rectangle {
            half_width: 0.08,
            half_height: 0.04,
        };
        assert_eq!(rect.area_below(0.01), 0.16 * 0.01);
        assert_eq!(rect.area_below(1.0), rect.area());
        assert!((rect.draft_holding(0.0016) - 0.01).abs() < 1e-15);
    }
}
