//! The Martin & Moyce (1952) dam break, n² = 2: the surge front against the experiment
//! (shared/data/dam_break_martin_moyce_1952_n2_2.csv), and no particle leaves the tank.

mod common;
use splashdown::core::Simulation;

/// Front positions Z = x_front / a at the experiment's T = t √(2g/a), for `solver`.
fn front_history(solver: &str) -> (Vec<(f64, f64, f64)>, usize, usize) {
    front_history_in::<f64>(solver)
}

fn front_history_in<T: splashdown::core::Real>(solver: &str) -> (Vec<(f64, f64, f64)>, usize, usize) {
    let mut scene = common::scene("dam_break_2d");
    scene.solver = solver.into();
    let a = scene.fluid[0].max[0] - scene.fluid[0].min[0];
    let d = scene.spacing;
    let data = common::read_csv2("dam_break_martin_moyce_1952_n2_2.csv");
    let mut sim: Simulation<T, 2> = scene.build().unwrap();
    let scale = (2.0 * 9.81 / a).sqrt();
    let mut out = Vec::new();
    let (mut escaped, mut penetrating) = (0, 0);
    for &(t_exp, z_exp) in &data {
        common::run_until(&mut sim, t_exp / scale, |s| {
            escaped = escaped.max(s.stats().escaped_particles);
            penetrating = penetrating.max(s.stats().penetrating_particles);
        });
        // The front is the leading particle's outer edge (half a spacing past its centre).
        let front = sim.fluid().positions.iter().map(|x| splashdown::core::to_f64(x[0])).fold(f64::MIN, f64::max) + 0.5 * d;
        out.push((t_exp, z_exp, front / a));
    }
    (out, escaped, penetrating)
}

fn check(solver: &str) {
    let (hist, escaped, penetrating) = front_history(solver);
    for (t, ze, zs) in &hist {
        println!("{solver}: T = {t:.2}  Z exp {ze:.2}  sim {zs:.3}  ({:+.1}%)", 100.0 * (zs / ze - 1.0));
    }
    // The experiment's early lag: its gate took a finite time to lift, so the measured front
    // trails any instantaneous release at first (the tabulated Z stays near 1.1-1.2 up to
    // T ≈ 0.8). Compare from T ≥ 1.4, once the front has run one column width, and as
    // relative RMS. SPH fronts with artificial viscosity run a few percent ahead of this
    // experiment (no wall friction, no surface tension); 10% RMS bounds that.
    let late: Vec<_> = hist.iter().filter(|h| h.0 >= 1.4).collect();
    let rms = (late.iter().map(|(_, ze, zs)| (zs / ze - 1.0).powi(2)).sum::<f64>() / late.len() as f64).sqrt();
    println!("{solver}: relative RMS front error for T >= 1.4: {:.2}%", 100.0 * rms);
    assert!(rms < 0.10, "{solver}: front RMS error {rms}");
    // The front moves forward monotonically.
    assert!(hist.windows(2).all(|w| w[1].2 >= w[0].2 - 0.02));
    assert_eq!(escaped, 0, "{solver}: particles left the tank");
    assert_eq!(penetrating, 0, "{solver}: particles crossed a wall");
}

#[test]
fn dam_break_front_wcsph() {
    check("wcsph");
}

#[test]
fn dam_break_front_pcisph() {
    check("pcisph");
}

/// Single precision follows double precision: the same scene in f32 gives the same front
/// within 2% of the travelled distance at every tabulated time (f32 round-off over 5,000
/// steps perturbs individual particles, not the bulk flow).
#[test]
fn dam_break_f32_matches_f64() {
    let (h64, ..) = front_history_in::<f64>("wcsph");
    let (h32, escaped, _) = front_history_in::<f32>("wcsph");
    for ((t, _, z64), (_, _, z32)) in h64.iter().zip(&h32) {
        println!("T = {t:.2}: Z f64 {z64:.3}  f32 {z32:.3}");
        assert!((z32 - z64).abs() < 0.02 * z64, "T = {t}: f32 {z32} vs f64 {z64}");
    }
    assert_eq!(escaped, 0);
}
