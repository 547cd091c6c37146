use sph_core::*;
#[test]
fn probe() {
    let d = 0.01f64;
    for solver in [SolverKind::Wcsph, SolverKind::Pcisph { eta: 0.01, min_iterations: 2, max_iterations: 100 }] {
    let h = 0.5; let w = 0.5;
    let mut sim = SimulationBuilder::<f64, 2>::new(d, 1000.0).solver(solver)
        .sound_speed(10.0 * (2.0 * 9.81 * h as f64).sqrt())
        .viscosity(0.1).gravity_ramp(0.3); sim.params_mut().smoothing_ratio = std::env::var("HR").unwrap().parse().unwrap(); let mut sim = sim
        .fluid_block([0.0, 0.0].into(), [w, h].into())
        .container([0.0, 0.0].into(), [w, 0.8].into(), false).build().unwrap();
    let t = std::time::Instant::now();
    let mut steps = 0; let mut its = 0;
    let mut acc = vec![0.0; sim.fluid().len()]; let mut nacc = 0;
    while sim.time() < 1.2 {
        let s = sim.step().unwrap();
        steps += 1; its += s.iterations;
        if steps % 100 == 0 { print!("{:.4} ", s.kinetic_energy); }
        if sim.time() > 0.9 { let f = sim.fluid(); for i in 0..f.len() { acc[f.ids[i] as usize] += f.pressures[i]; } nacc += 1; }
    }
    println!();
    let el = t.elapsed().as_secs_f64();
    println!("{} steps {} its/step {} ns/ps {}", steps, sim.fluid().len(), its as f64 / steps as f64, el * 1e9 / (steps as f64 * sim.fluid().len() as f64));
    let f = sim.fluid();
    let (mut err, mut erra) = (0.0, 0.0); let mut n = 0;
    for i in 0..f.len() { let y = f.positions[i][1]; if y < h - 3.0*d { let ex = 1000.0*9.81*(h - y); err += (f.pressures[i] - ex).abs(); erra += (acc[f.ids[i] as usize]/nacc as f64 - ex).abs(); n+=1; } }
    let mut bins = vec![(0.0, 0.0, 0); 10];
    for i in 0..f.len() { let x = f.positions[i]; if (x[0]-0.25).abs() < 0.15 { let b = ((x[1]/0.05) as usize).min(9); bins[b].0 += acc[f.ids[i] as usize]/nacc as f64; bins[b].1 += 1000.0*9.81*(h - x[1]); bins[b].2 += 1; } }
    for b in &bins { print!("{:.3} ", b.0 / b.1); } println!();
    let mut bins = vec![(0.0, 0.0, 0); 10];
    for i in 0..f.len() { let x = f.positions[i]; if (x[0]-0.25).abs() > 0.2 { let b = ((x[1]/0.05) as usize).min(9); bins[b].0 += acc[f.ids[i] as usize]/nacc as f64; bins[b].1 += 1000.0*9.81*(h - x[1]); bins[b].2 += 1; } }
    for b in &bins { print!("{:.3} ", b.0 / b.1); } println!();
    println!("mean abs p err / rho g H = {} averaged {}", err / n as f64 / (1000.0*9.81*h), erra / n as f64 / (1000.0*9.81*h));
    }
}
