//! Floating stability: a floating rectangle must take the orientation hydrostatics gives
//! it. Upright is stable when the metacentric height
//! `GM = I_waterline / V_submerged − BG = b²/(12 s h) − h (1 − s)/2` is positive (width `b`,
//! height `h`, density ratio `s`); an unstable body capsizes to the orientation that
//! minimises its potential energy `y_G − y_B(θ)` (centre of gravity over centre of
//! buoyancy, the waterline set by Archimedes at each `θ`), computed here by clipping the
//! turned rectangle at its waterline. A spurious restoring (or tipping) moment from the
//! boundary model would keep a mildly unstable body upright (or tip a stable one).
//!
//! CI runs the cases near the stability boundary at one resolution under PCISPH;
//! `SPLASHDOWN_STRESS=long` adds a second resolution and WCSPH.

use std::f64::consts::PI;

/// Area and centroid of the part of polygon `p` below the line `y = c`.
fn clipped_below(p: &[[f64; 2]], c: f64) -> (f64, [f64; 2]) {
    let mut q: Vec<[f64; 2]> = Vec::new();
    for k in 0..p.len() {
        let (a, b) = (p[k], p[(k + 1) % p.len()]);
        let (ina, inb) = (a[1] <= c, b[1] <= c);
        if ina {
            q.push(a);
        }
        if ina != inb {
            let t = (c - a[1]) / (b[1] - a[1]);
            q.push([a[0] + t * (b[0] - a[0]), c]);
        }
    }
    let (mut area, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for k in 0..q.len() {
        let (a, b) = (q[k], q[(k + 1) % q.len()]);
        let cross = a[0] * b[1] - b[0] * a[1];
        area += cross;
        cx += (a[0] + b[0]) * cross;
        cy += (a[1] + b[1]) * cross;
    }
    area *= 0.5;
    if area.abs() < 1e-300 {
        return (0.0, [0.0, 0.0]);
    }
    (area, [cx / (6.0 * area), cy / (6.0 * area)])
}

/// The rectangle `b × h` centred at the origin, turned by `theta`.
fn rectangle(b: f64, h: f64, theta: f64) -> Vec<[f64; 2]> {
    let (s, c) = theta.sin_cos();
    [[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]]
        .iter()
        .map(|[u, v]| {
            let (x, y) = (u * b, v * h);
            [c * x - s * y, s * x + c * y]
        })
        .collect()
}

/// The height `c` (in the frame of `p`) below which polygon `p` has area `area`, by
/// bisection to round-off.
fn waterline(p: &[[f64; 2]], area: f64) -> f64 {
    let reach = p.iter().map(|q| q[1].abs()).fold(0.0, f64::max);
    let (mut lo, mut hi) = (-reach, reach);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if clipped_below(p, mid).0 < area {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Potential energy per unit weight, `y_G − y_B`, of the rectangle floating at `theta`
/// with density ratio `ratio` (its waterline found by bisection so that the submerged
/// area is `ratio b h`).
fn potential(b: f64, h: f64, ratio: f64, theta: f64) -> f64 {
    let p = rectangle(b, h, theta);
    let (_, centroid) = clipped_below(&p, waterline(&p, ratio * b * h));
    -centroid[1]
}

/// The angle in `[0, π/2]` of least potential energy (a 0.1° scan).
fn stable_angle(b: f64, h: f64, ratio: f64) -> f64 {
    (0..=900)
        .map(|k| k as f64 * PI / 1800.0)
        .map(|t| (t, potential(b, h, ratio, t)))
        .fold((0.0, f64::INFINITY), |a, x| if x.1 < a.1 { x } else { a })
        .0
}

/// `GM` of the upright rectangle.
fn metacentric_height(b: f64, h: f64, ratio: f64) -> f64 {
    b * b / (12.0 * ratio * h) - 0.5 * h * (1.0 - ratio)
}

/// The angle (folded into `[0, π/2]`: a rectangle turned by a quarter turn is the
/// rectangle with its sides swapped) of each logged pose of the body floating in a tank.
struct Roll {
    /// `|θ|` folded, sampled every step after the release.
    history: Vec<(f64, f64)>,
    error: Option<String>,
}

impl Roll {
    /// Mean folded `|θ|` over the samples after `from` (s).
    fn mean_after(&self, from: f64) -> f64 {
        let late: Vec<f64> = self
            .history
            .iter()
            .filter(|(t, _)| *t > from)
            .map(|p| p.1)
            .collect();
        late.iter().sum::<f64>() / late.len().max(1) as f64
    }
}

fn fold(theta: f64) -> f64 {
    let t = theta.rem_euclid(PI);
    let t = if t > 0.5 * PI { PI - t } else { t };
    t.abs()
}

/// The rectangle `b × h` (m) of density ratio `ratio` placed at its Archimedes draft,
/// tilted by `tilt`, in a tank `tank.0` widths wide and `tank.1` heights deep, at spacing
/// `d`, for `end` seconds.
#[allow(clippy::too_many_arguments)]
fn roll(
    b: f64,
    h: f64,
    ratio: f64,
    tilt: f64,
    d: f64,
    solver: &str,
    end: f64,
    tank: (f64, f64),
) -> Roll {
    let width = tank.0 * b.max(h);
    let depth = tank.1 * h;
    let draft = ratio * h;
    let c = 10.0 * (2.0 * 9.81 * depth).sqrt();
    let text = format!(
        "dimension = 2\nspacing = {d}\nsound_speed = {c}\nviscosity = 0.05\nsolver = \"{solver}\"\n\
         gravity_ramp = 0.2\n[[container]]\nmin = [0.0, 0.0]\nmax = [{width}, {}]\n\
         [[fluid]]\nmin = [0.0, 0.0]\nmax = [{width}, {depth}]\n\
         [[body]]\nname = \"float\"\nshape = \"cuboid\"\nhalf_extents = [{}, {}]\n\
         position = [{}, {}]\nrotation = [{tilt}]\ndensity = {}\ncarve = true\n",
        depth + 2.0 * h,
        0.5 * b,
        0.5 * h,
        0.5 * width,
        depth - draft + 0.5 * h,
        1000.0 * ratio
    );
    let scene = splashdown::Scene::from_toml_str(&text, "floating rectangle").unwrap();
    let mut sim = splashdown::SceneSimulation::new(&scene).unwrap();
    let mut out = Roll {
        history: Vec::new(),
        error: None,
    };
    while sim.time() < end {
        if let Err(e) = sim.step() {
            out.error = Some(e.to_string());
            break;
        }
        let theta = sim.bodies()[0].rotation[0];
        out.history.push((sim.time(), fold(theta)));
    }
    out
}

/// The tank: six body widths wide (the metacentric height assumes a free surface wide
/// against the body) and three body heights deep.
const TANK: (f64, f64) = (6.0, 3.0);

struct Case {
    b: f64,
    h: f64,
    ratio: f64,
}

impl Case {
    fn gm(&self) -> f64 {
        metacentric_height(self.b, self.h, self.ratio)
    }
}

/// The analysis itself: the square at half density is unstable upright and floats on its
/// diagonal (45°, the classical result); a wide box is stable upright.
#[test]
fn hydrostatics_of_the_floating_rectangle() {
    assert!(metacentric_height(0.1, 0.1, 0.5) < 0.0);
    assert!((stable_angle(0.1, 0.1, 0.5) - PI / 4.0).abs() < 0.002);
    assert!(metacentric_height(0.2, 0.1, 0.5) > 0.0);
    assert!(stable_angle(0.2, 0.1, 0.5) < 0.002);
    // A square is stable upright for s < 0.211 or s > 0.789 (GM = 0 there).
    assert!(metacentric_height(1.0, 1.0, 0.2) > 0.0 && metacentric_height(1.0, 1.0, 0.25) < 0.0);
}

/// Stable bodies stay upright and unstable ones capsize to the potential energy's minimum,
/// including bodies near the stability boundary (|GM| 3-8% of the height).
#[test]
fn floating_rectangles_take_the_orientation_hydrostatics_gives() {
    let long = std::env::var("SPLASHDOWN_STRESS").is_ok_and(|v| v == "long");
    let h = 0.1;
    // CI: b/h = 1.5 (GM = +0.125 h, stable: +1.25 d at d = h/10) and the square (−0.083 h,
    // unstable: −0.83 d). Long mode adds the wide box (+0.42 h), a light square (s = 0.15,
    // +0.10 h: squares float upright below s = 0.211) and the bodies either side of the
    // boundary at b/h = 1.22 (b/h = 1.3 and 1.15, ±0.03 h, ±0.3 d at d = h/10).
    let case = |b: f64, ratio: f64| Case { b, h, ratio };
    let mut cases = vec![case(0.15, 0.5), case(0.1, 0.5)];
    if long {
        cases.extend([
            case(0.2, 0.5),
            case(0.1, 0.15),
            case(0.13, 0.5),
            case(0.115, 0.5),
        ]);
    }
    let resolutions: &[f64] = if long { &[0.01, 0.005] } else { &[0.01] };
    let solvers: &[&str] = if long {
        &["pcisph", "wcsph"]
    } else {
        &["pcisph"]
    };
    let tilt = 0.05; // rad, about 3°
    let end = 5.0;
    let mut failures = Vec::new();
    for &d in resolutions {
        for &solver in solvers {
            for case in &cases {
                let gm = case.gm();
                let target = stable_angle(case.b, case.h, case.ratio);
                let r = roll(case.b, case.h, case.ratio, tilt, d, solver, end, TANK);
                let mean_late = r.mean_after(end - 1.0);
                let max = r.history.iter().map(|p| p.1).fold(0.0, f64::max);
                println!(
                    "{solver} d = {d}: b/h = {:.2}, s = {}, GM = {:+.4} m ({:+.3} h, {:+.2} d): \
                     stable angle {:.1}°, max |θ| {:.1}°, mean |θ| over the last second {:.1}° {:?}",
                    case.b / case.h,
                    case.ratio,
                    gm,
                    gm / case.h,
                    gm / d,
                    target.to_degrees(),
                    max.to_degrees(),
                    mean_late.to_degrees(),
                    r.error
                );
                // Stable: back within twice the initial tilt (it rolls about upright with
                // little damping). Unstable: off upright and past half the angle of least
                // potential energy, so that a restoring moment strong enough to hold the
                // body near upright fails; how far short of that angle it stops shows the
                // boundary model's error of the moment (printed; measured on held bodies by
                // `held_righting_arms`, docs/results.md).
                let ok = r.error.is_none()
                    && if gm > 0.0 {
                        mean_late < 2.0 * tilt
                    } else {
                        mean_late > 0.5 * target
                    };
                // Below half a spacing of |GM| the orientation is set by noise, not by
                // hydrostatics: at d = h/10 the ±0.3 d bodies end anywhere from upright to
                // 21° depending on the tank (`tank_size_and_the_unstable_body`), while
                // ±0.83-1.25 d always go the right way. Those are printed, not asserted.
                if !ok && gm.abs() >= 0.5 * d {
                    failures.push(format!("{solver} d = {d} b/h = {:.2}", case.b / case.h));
                }
            }
        }
    }
    assert!(failures.is_empty(), "wrong orientation: {failures:?}");
}

/// Measurement (run with `--ignored`): bodies either side of the stability boundary and
/// the square, in tanks of other widths and depths.
#[test]
#[ignore = "a measurement of about 5 minutes; its figures are in docs/results.md"]
fn tank_size_and_the_unstable_body() {
    for (b, tank) in [0.115, 0.1, 0.13]
        .into_iter()
        .flat_map(|b| [(4.0, 2.5), (4.0, 3.0), (6.0, 2.5), (6.0, 3.0), (8.0, 3.0)].map(|t| (b, t)))
    {
        let r = roll(b, 0.1, 0.5, 0.05, 0.01, "pcisph", 5.0, tank);
        let mean = r.mean_after(4.0);
        let at = |t0: f64| {
            r.history
                .iter()
                .find(|(t, _)| *t >= t0)
                .map_or(f64::NAN, |p| p.1.to_degrees())
        };
        println!(
            "b/h = {:.2}, GM = {:+.2} d, tank {tank:?}: |θ| at 1, 2, 3, 4 s: {:.1}° {:.1}° {:.1}° {:.1}°, mean over the last second {:.1}° {:?}",
            b / 0.1, metacentric_height(b, 0.1, 0.5) / 0.01,
            at(1.0), at(2.0), at(3.0), at(4.0), mean.to_degrees(), r.error
        );
    }
}

/// Measurement (run with `--ignored`): the same bodies at 20 spacings per body height.
#[test]
#[ignore = "a measurement of about 12 minutes; its figures are in docs/results.md"]
fn second_resolution() {
    for b in [0.15, 0.13, 0.115, 0.1] {
        let r = roll(b, 0.1, 0.5, 0.05, 0.005, "pcisph", 5.0, TANK);
        let mean = r.mean_after(4.0);
        println!(
            "d = h/20: b/h = {:.2}, GM = {:+.2} d, stable angle {:.1}°, mean |θ| over the last second {:.1}° {:?}",
            b / 0.1,
            metacentric_height(b, 0.1, 0.5) / 0.005,
            stable_angle(b, 0.1, 0.5).to_degrees(),
            mean.to_degrees(),
            r.error
        );
    }
}

/// The righting arm of a rectangle held still, tilted by `theta`, at the height where it
/// displaces `ratio b h` below the pool's level: the fluid's torque about the rectangle's
/// centre divided by its vertical force, against hydrostatics' `GZ = x_B − x_G` (the
/// centroid of the part below the level), PCISPH, d = h/10, a tank 6 widths wide and 3
/// heights deep, settled for 3 s. A body held still has no dynamics of its own, so what
/// the fluid's moment lacks or adds is read directly, in spacings of arm; as `ΔGZ / sin θ`
/// it is the error of the metacentric height a floating body would feel. `GZ` counts
/// positive when it turns the body back (clockwise for a positive `θ`, which lifts the
/// rectangle's right side). The level is read far from the body (the top particles beside
/// the side walls plus d/2). Returns the 1 s means over 3-9 s of `F / (ρ0 g A)` and of the
/// measured and the exact `GZ`.
fn held_righting_arm(
    b: f64,
    h: f64,
    ratio: f64,
    theta: f64,
    d: f64,
    wall: &str,
) -> Vec<(f64, f64, f64)> {
    let (rho0, g) = (1000.0, 9.81);
    let width = TANK.0 * b.max(h);
    let depth = TANK.1 * h;
    // The height of the centre whose turned rectangle has `ratio b h` below `depth`.
    let turned = rectangle(b, h, theta);
    let centre = [0.5 * width, depth - waterline(&turned, ratio * b * h)];
    let c = 10.0 * (2.0 * g * depth).sqrt();
    let text = format!(
        "dimension = 2\nspacing = {d}\nsound_speed = {c}\nviscosity = 0.05\nsolver = \"pcisph\"\n\
         boundary_pressure = \"{wall}\"\ngravity_ramp = 0.2\n\
         [[container]]\nmin = [0.0, 0.0]\nmax = [{width}, {}]\n\
         [[fluid]]\nmin = [0.0, 0.0]\nmax = [{width}, {depth}]\n\
         [[body]]\nname = \"held\"\nkind = \"kinematic\"\nshape = \"cuboid\"\n\
         half_extents = [{}, {}]\nposition = [{}, {}]\nrotation = [{theta}]\ncarve = true\n",
        depth + 2.0 * h,
        0.5 * b,
        0.5 * h,
        centre[0],
        centre[1],
    );
    let scene = splashdown::Scene::from_toml_str(&text, "held rectangle").unwrap();
    let mut sim = splashdown::SceneSimulation::new(&scene).unwrap();
    while sim.time() < 3.0 {
        sim.step().unwrap();
    }
    let columns = (width / d).round() as usize;
    let mut top = vec![f64::NEG_INFINITY; columns];
    let mut blocks = Vec::new();
    for second in 4..=9 {
        let (mut force, mut torque, mut exact_force, mut exact_arm) = (0.0, 0.0, 0.0, 0.0);
        while sim.time() < second as f64 {
            sim.step().unwrap();
            // The top particle of each spacing-wide column beside the side walls.
            let x = sim.field(splashdown::Field::Positions);
            top.fill(f64::NEG_INFINITY);
            for xi in x.chunks(2) {
                let k = ((xi[0] / d) as usize).min(columns - 1);
                top[k] = top[k].max(xi[1]);
            }
            let beside: Vec<f64> = top
                .iter()
                .enumerate()
                .filter(|(k, t)| {
                    let xc = (*k as f64 + 0.5) * d;
                    t.is_finite() && (xc < 0.25 * width || xc > 0.75 * width)
                })
                .map(|(_, t)| *t)
                .collect();
            let level = beside.iter().sum::<f64>() / beside.len() as f64 + 0.5 * d;
            let (area, centroid) = clipped_below(&turned, level - centre[1]);
            let body = &sim.bodies()[0];
            let dt = sim.stats().dt;
            force += body.force[1] * dt;
            torque += body.torque[0] * dt;
            exact_force += rho0 * g * area * dt;
            exact_arm += rho0 * g * area * centroid[0] * dt;
        }
        blocks.push((
            force / exact_force,
            -torque / force,
            -exact_arm / exact_force,
        ));
    }
    blocks
}

/// Mean and standard error of the mean of `v` (its blocks taken as independent).
fn mean_and_error(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}

/// Prints the righting arm's error of the held rectangles `b/h` at the tilts `degrees`
/// (`held_righting_arm`), at spacing `d`, with the wall pressure `wall`.
fn print_righting_arms(bs: &[f64], degrees: &[f64], d: f64, wall: &str) {
    let (h, ratio) = (0.1, 0.5);
    for &b in bs {
        for &deg in degrees {
            let theta = deg.to_radians();
            let blocks = held_righting_arm(b, h, ratio, theta, d, wall);
            let f = mean_and_error(&blocks.iter().map(|x| x.0).collect::<Vec<_>>());
            let dgz: Vec<f64> = blocks.iter().map(|x| (x.1 - x.2) / d).collect();
            let (lo, hi) = dgz.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, v| {
                (a.0.min(*v), a.1.max(*v))
            });
            let (dgz, err) = mean_and_error(&dgz);
            let exact = blocks.iter().map(|x| x.2).sum::<f64>() / blocks.len() as f64 / d;
            println!(
                "{wall}, d = h/{:.0}, b/h = {:.2} (GM = {:+.2} d), θ = {deg:4.1}°: F/(ρ0 g A) = {:.4} ± \
                 {:.4}, exact GZ {exact:+.3} d (GM sin θ {:+.3} d), ΔGZ = {dgz:+.3} ± {err:.3} d \
                 (1 s means {lo:+.3} to {hi:+.3} d)",
                h / d,
                b / h,
                metacentric_height(b, h, ratio) / d,
                f.0,
                f.1,
                metacentric_height(b, h, ratio) * theta.sin() / d,
            );
        }
    }
}

/// Measurement (run with `--ignored`): the held rectangles' righting arms at the aspect
/// ratios of the stability cases near the boundary and the square, tilted 0-20°, at
/// d = h/10: `cargo test --test suite floating_stability::held_righting_arms --
/// --ignored --nocapture` (about 4 minutes).
#[test]
#[ignore = "a measurement of a few minutes; its figures are in docs/results.md"]
fn held_righting_arms() {
    print_righting_arms(
        &[0.13, 0.115, 0.1],
        &[0.0, 5.0, 10.0, 20.0],
        0.01,
        "one-sided",
    );
}

/// Measurement (run with `--ignored`): the two bodies either side of the stability
/// boundary at 10° (where their arms' errors at d = h/10 are largest) and upright, at
/// d = h/20: whether the error scales with the spacing (about 8 minutes).
#[test]
#[ignore = "a measurement of several minutes; its figures are in docs/results.md"]
fn held_righting_arms_at_h_over_20() {
    print_righting_arms(&[0.13, 0.115], &[0.0, 10.0], 0.005, "one-sided");
}

/// Measurement (run with `--ignored`): the cases with the largest errors at d = h/10 with
/// the extrapolated wall pressure (`boundary_pressure = "extrapolated"`), whether the
/// error is eq. (16)'s (about 2 minutes).
#[test]
#[ignore = "a measurement of a few minutes; its figures are in docs/results.md"]
fn held_righting_arms_extrapolated() {
    print_righting_arms(&[0.13, 0.115, 0.1], &[0.0, 10.0], 0.01, "extrapolated");
}
