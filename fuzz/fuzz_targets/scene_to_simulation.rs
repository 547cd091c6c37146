//! Fuzzes building what parses, with the numbers chosen by the fuzzer rather than by text
//! mutation: spacing, block extents, lattice, Taylor-Green speed, a body's shape, size and
//! position, solver and boundary model. Every scene must build or be refused with a
//! message (under a 64 MiB memory limit: sizes are checked before anything is generated),
//! and one that builds steps once. A hang shows as a libFuzzer timeout.
//! Run: `fuzz/run.sh 600 scene_to_simulation`.
#![no_main]

use libfuzzer_sys::arbitrary::{self, Arbitrary};
use libfuzzer_sys::fuzz_target;
use splashdown::{Scene, SceneSimulation};

#[derive(Arbitrary, Debug)]
struct Input {
    three_d: bool,
    spacing: f64,
    extent: [f64; 3],
    container: f64,
    lattice: u8,
    taylor_green: Option<f64>,
    body: Option<(u8, f64, [f64; 3])>,
    solver: u8,
    boundary: u8,
}

/// A TOML float (TOML spells the non-finite ones `inf`, `-inf`, `nan`).
fn f(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x.is_infinite() {
        if x > 0.0 { "inf" } else { "-inf" }.into()
    } else {
        format!("{x:?}")
    }
}

fn v(x: &[f64]) -> String {
    format!(
        "[{}]",
        x.iter().map(|&c| f(c)).collect::<Vec<_>>().join(", ")
    )
}

fuzz_target!(|input: Input| {
    let d = if input.three_d { 3 } else { 2 };
    let zero = vec![0.0; d];
    let hi: Vec<f64> = input.extent[..d].to_vec();
    let tank: Vec<f64> = hi.iter().map(|x| x * input.container).collect();
    let mut text = format!(
        "dimension = {d}\nspacing = {}\nsound_speed = 10.0\nmemory_limit_mib = 64\n\
         solver = \"{}\"\nboundary = \"{}\"\n",
        f(input.spacing),
        ["wcsph", "pcisph", "dfsph"][input.solver as usize % 3],
        ["single", "multi", "akinci"][input.boundary as usize % 3],
    );
    text += &format!(
        "[[fluid]]\nmin = {}\nmax = {}\nlattice = \"{}\"\n",
        v(&zero),
        v(&hi),
        ["square", "turned"][input.lattice as usize % 2]
    );
    if let Some(u) = input.taylor_green {
        text += &format!("taylor_green_speed = {}\n", f(u));
    }
    text += &format!("[[container]]\nmin = {}\nmax = {}\n", v(&zero), v(&tank));
    if let Some((shape, size, position)) = input.body {
        text += &format!("[[body]]\nposition = {}\ncarve = true\n", v(&position[..d]));
        text += &match shape % 3 {
            0 => format!("shape = \"ball\"\nradius = {}\n", f(size)),
            1 => format!("shape = \"cuboid\"\nhalf_extents = {}\n", v(&vec![size; d])),
            _ => format!(
                "shape = \"capsule\"\nradius = {}\nhalf_height = {}\n",
                f(size),
                f(2.0 * size)
            ),
        };
    }
    let Ok(scene) = Scene::from_toml_str(&text, "fuzz.toml") else {
        return;
    };
    if let Ok(mut sim) = SceneSimulation::new(&scene) {
        let _ = sim.step();
    }
});
