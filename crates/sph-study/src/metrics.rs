//! What the study measures: probes taken while a run steps and the error metrics scored
//! from them and the final state, each against an exact solution or an experiment
//! (reference data in `data/`).

use crate::hydrostatic::Hydrostatic;
use crate::Probe;
use splashdown::{Field, Scene, SceneSimulation};
use std::f64::consts::PI;

pub(crate) fn field(sim: &SceneSimulation, f: Field) -> Vec<[f64; 2]> {
    sim.field(f).chunks(2).map(|c| [c[0], c[1]]).collect()
}

/// 40 evenly spaced sample times over the run's end from the fraction `from` of it on.
pub(crate) fn tail_times(scene: &Scene, from: f64) -> Vec<f64> {
    let end = scene.run.end_time.unwrap_or(1.0);
    (1..=40)
        .map(|k| end * (from + (1.0 - from) * k as f64 / 40.0))
        .collect()
}

/// Mean of the probes (NaN without any).
pub(crate) fn mean(probes: &[f64]) -> f64 {
    probes.iter().sum::<f64>() / probes.len() as f64
}

/// Hydrostatic tank: the pressure of every wall point ([`Hydrostatic::wall_pressures`]),
/// sampled 40 times over the last 40% of the run.
pub(crate) fn wall_pressure_times(scene: &Scene) -> Vec<f64> {
    tail_times(scene, 0.6)
}

pub(crate) fn wall_pressures(sim: &SceneSimulation, scene: &Scene) -> Probe {
    Hydrostatic::new(scene, sim).map_or_else(|_| Vec::new(), |h| h.wall_pressures(sim))
}

/// The time-averaged wall profile against `ρ0 g (H − y)`, point by point
/// ([`crate::hydrostatic::WallError::mean`]). Time-averaging removes the column's acoustic
/// oscillation (period `4 H / c`, 64 ms at the scene's sound speed); what remains is the
/// boundary model's bias.
pub(crate) fn wall_pressure_error(
    sim: &SceneSimulation,
    scene: &Scene,
    samples: &[Probe],
) -> Result<f64, String> {
    let h = Hydrostatic::new(scene, sim)?;
    let n = samples.first().map_or(0, Vec::len);
    if n == 0 || samples.iter().any(|s| s.len() != n) {
        return Err("the wall pressures were not sampled".into());
    }
    let averaged: Vec<f64> = (0..n)
        .map(|k| samples.iter().map(|s| s[k]).sum::<f64>() / samples.len() as f64)
        .collect();
    Ok(h.wall_error(&averaged).mean)
}

/// One frame's interior pressure, the run's last, against hydrostatics over `ρ0 g h0`
/// ([`crate::hydrostatic::FluidError::interior_mean`]): what a user reading one frame sees,
/// noise included.
pub(crate) fn interior_pressure_error(
    sim: &SceneSimulation,
    scene: &Scene,
    _: &[Probe],
) -> Result<f64, String> {
    let h = Hydrostatic::new(scene, sim)?;
    Ok(h.fluid_error(sim, &sim.field(Field::Pressures))
        .interior_mean)
}

/// A channel flow of Morris et al. (1997) between walls `height` apart: Poiseuille under a
/// body force `force` (m/s²), or Couette under a lid sliding at `lid` (m/s).
///
/// The no-slip wall convention of the channel scenes: walls half a spacing beyond the faces
/// of the fluid region, one spacing from the first fluid rows (where the next row would
/// be); `spacing = 0` puts them on the faces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Channel {
    /// Couette (lid-driven) rather than Poiseuille (force-driven).
    pub couette: bool,
    /// Distance between the fluid region's faces (m).
    pub height: f64,
    /// Particle spacing (m).
    pub spacing: f64,
    /// Kinematic viscosity (m²/s).
    pub nu: f64,
    /// Body force along the channel (m/s²).
    pub force: f64,
    /// Lid speed (m/s).
    pub lid: f64,
}

impl Channel {
    /// The exact transient velocity at height `y` above the lower face at time `t`, and the
    /// velocity scale (steady peak speed, or the lid's).
    pub fn velocity(&self, y: f64, t: f64) -> (f64, f64) {
        let l = self.height + self.spacing;
        let y = y + 0.5 * self.spacing;
        let (nu, force, lid) = (self.nu, self.force, self.lid);
        let decay = |k: f64| (-k * k * PI * PI * nu * t / (l * l)).exp();
        if self.couette {
            let u = lid * y / l
                + (1..400)
                    .map(|n| {
                        2.0 * lid / (n as f64 * PI)
                            * (-1f64).powi(n)
                            * (n as f64 * PI * y / l).sin()
                            * decay(n as f64)
                    })
                    .sum::<f64>();
            (u, lid)
        } else {
            let series: f64 = (0..200)
                .map(|n| {
                    let k = (2 * n + 1) as f64;
                    4.0 * force * l * l / (nu * PI.powi(3) * k.powi(3))
                        * (k * PI * y / l).sin()
                        * decay(k)
                })
                .sum();
            (
                force / (2.0 * nu) * y * (l - y) - series,
                force * self.height * self.height / (8.0 * nu),
            )
        }
    }

    /// The channel of a scene: its first container's height, its body force and lid.
    pub fn of(scene: &Scene) -> Result<Channel, String> {
        let c = scene
            .container
            .first()
            .ok_or("the scene has no container")?;
        let lid = c.lid_velocity.as_ref().map_or(0.0, |v| v[0]);
        let force = scene.gravity.as_ref().map_or(0.0, |g| g[0]);
        Ok(Channel {
            couette: lid != 0.0,
            height: c.max[1] - c.min[1],
            spacing: scene.spacing,
            nu: scene.kinematic_viscosity,
            force,
            lid,
        })
    }
}

pub(crate) fn channel_error(
    sim: &SceneSimulation,
    scene: &Scene,
    _: &[Probe],
) -> Result<f64, String> {
    channel_profile_error(sim, scene)
}

/// Channel flows: RMS of `u − u_exact` over the particles at the current time, over the
/// velocity scale ([`Channel::velocity`], walls by the scene's convention).
pub fn channel_profile_error(sim: &SceneSimulation, scene: &Scene) -> Result<f64, String> {
    let channel = Channel::of(scene)?;
    let bottom = scene.container[0].min[1];
    let x = field(sim, Field::Positions);
    let v = field(sim, Field::Velocities);
    let mut sum = 0.0;
    let mut scale = 1.0;
    for (x, v) in x.iter().zip(&v) {
        let (u, s) = channel.velocity(x[1] - bottom, sim.time());
        sum += (v[0] - u).powi(2);
        scale = s;
    }
    Ok((sum / x.len() as f64).sqrt() / scale)
}

/// Taylor-Green vortex: `|E/E_exact − 1|` for the kinetic energy, `E_exact = E0 e^{−4νk²t}`.
pub(crate) fn taylor_green_error(
    sim: &SceneSimulation,
    scene: &Scene,
    _: &[Probe],
) -> Result<f64, String> {
    let k = 2.0 * PI / (scene.fluid[0].max[0] - scene.fluid[0].min[0]);
    let u = scene.fluid[0]
        .taylor_green_speed
        .ok_or("the scene has no Taylor-Green vortex")?;
    let area: f64 = (0..2)
        .map(|a| scene.fluid[0].max[a] - scene.fluid[0].min[a])
        .product();
    let e0 = 0.25 * scene.rest_density * u * u * area;
    let exact = e0 * (-4.0 * scene.kinematic_viscosity * k * k * sim.time()).exp();
    Ok((sim.stats().kinetic_energy / exact - 1.0).abs())
}

/// Taylor-Green vortex: the velocity field against the exact one at the particles,
/// `u = U(t) (−cos kx sin ky, sin kx cos ky)`, `U(t) = U e^{−2νk²t}`:
/// `√(mean_i |u_i − u(x_i)|²) / U(t)`. Unlike the energy, it fails a field that is
/// distorted (or shifted in phase) with the right energy.
pub(crate) fn taylor_green_velocity_error(
    sim: &SceneSimulation,
    scene: &Scene,
    _: &[Probe],
) -> Result<f64, String> {
    let block = &scene.fluid[0];
    let u0 = block
        .taylor_green_speed
        .ok_or("the scene has no Taylor-Green vortex")?;
    let (lo, hi) = (&block.min, &block.max);
    let k = 2.0 * PI / (hi[0] - lo[0]);
    let amplitude = u0 * (-2.0 * scene.kinematic_viscosity * k * k * sim.time()).exp();
    let x = field(sim, Field::Positions);
    let v = field(sim, Field::Velocities);
    let phase = |p: &[f64; 2], a: usize| 2.0 * PI * (p[a] - lo[a]) / (hi[a] - lo[a]);
    let sum: f64 = x
        .iter()
        .zip(&v)
        .map(|(p, v)| {
            let (kx, ky) = (phase(p, 0), phase(p, 1));
            let exact = [
                -amplitude * kx.cos() * ky.sin(),
                amplitude * kx.sin() * ky.cos(),
            ];
            (v[0] - exact[0]).powi(2) + (v[1] - exact[1]).powi(2)
        })
        .sum();
    Ok((sum / x.len() as f64).sqrt() / amplitude)
}

/// The rows of a two-column CSV with `#` comments and a header line.
pub(crate) fn two_columns(text: &str) -> Vec<(f64, f64)> {
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .skip(1)
        .filter_map(|l| {
            let mut it = l.split(',').map(|v| v.trim().parse::<f64>());
            Some((it.next()?.ok()?, it.next()?.ok()?))
        })
        .collect()
}

/// Martin & Moyce's (1952) surge front for n² = 2, `(T, Z)` with `T = t √(2g/a)` and
/// `Z = x_front/a` (data/dam_break_martin_moyce_1952_n2_2.csv).
pub fn martin_moyce() -> Vec<(f64, f64)> {
    two_columns(include_str!("../data/dam_break_martin_moyce_1952_n2_2.csv"))
}

/// Martin & Moyce's (1952) residual column height at the back wall for n² = 2,
/// `(τ, H)` with `τ = t √(g/a)` and `H = η/(n² a)`
/// (data/dam_break_martin_moyce_1952_n2_2_height.csv).
pub fn martin_moyce_height() -> Vec<(f64, f64)> {
    two_columns(include_str!(
        "../data/dam_break_martin_moyce_1952_n2_2_height.csv"
    ))
}

/// Column width `a` and the time scale `√(2g/a)` of the dam break.
pub(crate) fn dam_break_scale(scene: &Scene) -> (f64, f64) {
    let a = scene.fluid[0].max[0] - scene.fluid[0].min[0];
    let g = scene.gravity.as_ref().map_or(9.81, |g| -g[1]);
    (a, (2.0 * g / a).sqrt())
}

/// Spacing in `T` of the front samples that [`front_error`] interpolates.
pub const FRONT_SAMPLE_DT: f64 = 0.02;

pub(crate) fn dam_break_times(scene: &Scene) -> Vec<f64> {
    let (_, scale) = dam_break_scale(scene);
    let end = martin_moyce().last().map_or(0.0, |&(t, _)| t);
    (1..=(end / FRONT_SAMPLE_DT).ceil() as usize)
        .map(|k| k as f64 * FRONT_SAMPLE_DT / scale)
        .collect()
}

/// `Z`: the leading particle's outer edge (half a spacing past its centre) over `a`; and
/// `H`: the column's top at the back wall (the highest particle within two spacings of
/// it, plus half a spacing) over the initial height.
pub(crate) fn dam_break_front(sim: &SceneSimulation, scene: &Scene) -> Probe {
    let (a, _) = dam_break_scale(scene);
    let block = &scene.fluid[0];
    let d = scene.spacing;
    let x = field(sim, Field::Positions);
    let front = x.iter().map(|x| x[0]).fold(f64::MIN, f64::max) + 0.5 * d;
    let top = x
        .iter()
        .filter(|x| x[0] < block.min[0] + 2.0 * d)
        .map(|x| x[1])
        .fold(f64::MIN, f64::max)
        + 0.5 * d;
    vec![
        (front - block.min[0]) / a,
        (top - block.min[1]) / (block.max[1] - block.min[1]),
    ]
}

/// A simulated surge front against Martin & Moyce with the experiment's lag fitted.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrontFit {
    /// Relative RMS of `Z_sim(T − lag) / Z_exp(T) − 1` over the tabulated `T ≥ 1.4`.
    pub rms: f64,
    /// The experiment's delay behind an instantaneous release, in `T`, that minimises `rms`.
    pub lag: f64,
    /// The delay the experiment shows at its second sample (`T = 0.84`): how much later
    /// than the simulation it reaches that `Z`. Opening the gate only delays the start, so
    /// a physical `lag` stays at or below this.
    pub early_lag: f64,
    /// `rms` without a lag.
    pub rms_unshifted: f64,
    /// Relative RMS of `Z_sim(T) / Z_exp(T) − 1` over every tabulated `T` the history
    /// covers, without a lag: the front's error with no fitted parameter.
    pub rms_all: f64,
}

/// Scores a simulated front `history` (`(T, Z)`, increasing `T` from near 0 in steps of
/// about [`FRONT_SAMPLE_DT`]) against Martin & Moyce, at the tabulated times it covers.
///
/// The experiment's gate lifted in finite time, so its front starts late: its tabulated
/// `Z` stays at 1.1-1.2 up to `T = 0.84`, when an instantaneous release has run further.
/// Once open, the delay stays: the simulated and measured fronts then advance at the same
/// speed (1.28 a per unit `T` from `T = 1.4`, both). The comparison therefore shifts the
/// experiment by one delay `lag ∈ [0, 0.5]`, fitted by least squares over the points from
/// `T = 1.4` (once the front has run one column width), and reports it with
/// [`FrontFit::early_lag`] so the fitted delay can be checked against the one the early
/// data show.
pub fn front_error(history: &[(f64, f64)]) -> Result<FrontFit, String> {
    let at = |t: f64| interpolate(history, t);
    let data = martin_moyce();
    // The tabulated times the history covers (a shorter run scores fewer of them).
    let end = history.last().map_or(f64::MIN, |&(t, _)| t) + 1e-9;
    let rms = |lag: f64| -> Option<f64> {
        let late: Vec<f64> = data
            .iter()
            .filter(|&&(t, _)| t >= 1.4 && t <= end)
            .map(|&(t, z)| at(t - lag).map(|zs| zs / z - 1.0))
            .collect::<Option<_>>()?;
        (!late.is_empty())
            .then(|| (late.iter().map(|e| e * e).sum::<f64>() / late.len() as f64).sqrt())
    };
    let rms_unshifted = rms(0.0).ok_or("the front was not sampled to T = 1.4")?;
    let all: Vec<(f64, f64)> = data.iter().filter(|&&(t, _)| t <= end).copied().collect();
    let rms_all = relative_rms(&all, at).ok_or("the front was not sampled")?;
    let (lag, best) = (0..=500)
        .map(|k| k as f64 * 1e-3)
        .filter_map(|lag| rms(lag).map(|r| (lag, r)))
        .fold((0.0, rms_unshifted), |a, b| if b.1 < a.1 { b } else { a });
    let (t2, z2) = data[1];
    let reached = history
        .iter()
        .find(|&&(_, z)| z >= z2)
        .map(|&(t, _)| t)
        .ok_or("the front never reached the experiment's second sample")?;
    Ok(FrontFit {
        rms: best,
        lag,
        early_lag: t2 - reached,
        rms_unshifted,
        rms_all,
    })
}

/// `√(mean (f(t)/y − 1)²)` over the points `(t, y)`; `None` if `f` misses one or there are
/// none.
pub(crate) fn relative_rms(points: &[(f64, f64)], f: impl Fn(f64) -> Option<f64>) -> Option<f64> {
    let e: Vec<f64> = points
        .iter()
        .map(|&(t, y)| f(t).map(|v| v / y - 1.0))
        .collect::<Option<_>>()?;
    (!e.is_empty()).then(|| (e.iter().map(|e| e * e).sum::<f64>() / e.len() as f64).sqrt())
}

/// Linear interpolation in a history `(t, v)` of increasing `t`; `None` outside it. The
/// scores above read the simulated histories with it.
pub fn interpolate(history: &[(f64, f64)], t: f64) -> Option<f64> {
    let k = history.partition_point(|&(tk, _)| tk < t);
    if k == 0 || k == history.len() {
        return None;
    }
    let ((t0, v0), (t1, v1)) = (history[k - 1], history[k]);
    Some(v0 + (v1 - v0) * (t - t0) / (t1 - t0))
}

/// The column height at the back wall against Martin & Moyce: relative RMS over every
/// tabulated `τ = t √(g/a)` the run covers, no fitted parameter. The experiment's gate
/// delays the collapse at the start, as it delays the front.
pub fn height_error(history: &[(f64, f64)]) -> Result<f64, String> {
    let end = history.last().map_or(f64::MIN, |&(t, _)| t) + 1e-9;
    let data: Vec<(f64, f64)> = martin_moyce_height()
        .into_iter()
        .filter(|&(t, _)| t <= end)
        .collect();
    relative_rms(&data, |t| interpolate(history, t))
        .ok_or("the column height was not sampled".into())
}

/// The front against Martin & Moyce over every tabulated `T`, no fitted parameter
/// ([`FrontFit::rms_all`]).
pub(crate) fn dam_break_error(
    _: &SceneSimulation,
    scene: &Scene,
    probes: &[Probe],
) -> Result<f64, String> {
    let (_, scale) = dam_break_scale(scene);
    let history: Vec<(f64, f64)> = dam_break_times(scene)
        .iter()
        .map(|t| t * scale)
        .zip(probes.iter().map(|p| p[0]))
        .collect();
    Ok(front_error(&history)?.rms_all)
}

/// The column height against Martin & Moyce ([`height_error`]; `τ = T/√2`).
pub(crate) fn dam_break_height_error(
    _: &SceneSimulation,
    scene: &Scene,
    probes: &[Probe],
) -> Result<f64, String> {
    let (_, scale) = dam_break_scale(scene);
    let history: Vec<(f64, f64)> = dam_break_times(scene)
        .iter()
        .map(|t| t * scale / 2f64.sqrt())
        .zip(probes.iter().map(|p| p[1]))
        .collect();
    height_error(&history)
}
