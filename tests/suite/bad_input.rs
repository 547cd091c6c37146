//! Bad input gives a clear error naming what was wrong, never a panic: in the library as a
//! `Result`, on the command line as a non-zero exit with one line on stderr.

use splashdown::core::{SimulationBuilder, SphError, Vector};
use splashdown::Scene;
use std::process::Command;

const GOOD: &str = r#"
dimension = 2
spacing = 0.02
sound_speed = 20.0
[run]
steps = 3
[[fluid]]
min = [0.0, 0.0]
max = [0.2, 0.2]
[[container]]
min = [0.0, 0.0]
max = [0.4, 0.4]
"#;

fn build_err(text: &str) -> String {
    let scene = Scene::from_toml_str(text, "test.toml").map_err(|e| e.to_string());
    match scene {
        Err(e) => e,
        Ok(s) => match s.build::<f64, 2>() {
            Err(e) => e.to_string(),
            Ok(_) => panic!("scene was accepted:\n{text}"),
        },
    }
}

#[test]
fn good_scene_builds() {
    Scene::from_toml_str(GOOD, "test.toml")
        .unwrap()
        .build::<f64, 2>()
        .unwrap();
}

#[test]
fn invalid_numbers_are_named() {
    for (key, bad, needle) in [
        ("spacing = 0.02", "spacing = -0.02", "spacing"),
        ("spacing = 0.02", "spacing = 0.0", "spacing"),
        ("spacing = 0.02", "spacing = nan", "spacing"),
        ("sound_speed = 20.0", "sound_speed = -1.0", "sound_speed"),
        (
            "sound_speed = 20.0",
            "sound_speed = 20.0\nrest_density = 0.0",
            "rest_density",
        ),
        (
            "sound_speed = 20.0",
            "sound_speed = 20.0\nviscosity = -0.1",
            "`viscosity`",
        ),
        (
            "sound_speed = 20.0",
            "sound_speed = 20.0\nboundary_viscosity = -1.0",
            "`boundary_viscosity`",
        ),
        (
            "sound_speed = 20.0",
            "sound_speed = 20.0\nsolver = \"sph\"",
            "solver",
        ),
        (
            "sound_speed = 20.0",
            "sound_speed = 20.0\nboundary = \"double\"",
            "boundary",
        ),
        (
            "sound_speed = 20.0",
            "sound_speed = 20.0\n[time_step]\ncfl = 1.5",
            "time_step.cfl",
        ),
        (
            "sound_speed = 20.0",
            "sound_speed = 20.0\nsolver = \"pcisph\"\n[pcisph]\neta = 0.0",
            "pcisph.eta",
        ),
        (
            "sound_speed = 20.0",
            "sound_speed = 20.0\nsolver = \"pcisph\"\n[pcisph]\nnorm = \"median\"",
            "pcisph.norm",
        ),
        // Below the lattice-density offset (8.6e-4 at h = d in 2D): never met in the max norm.
        (
            "sound_speed = 20.0",
            "sound_speed = 20.0\nsolver = \"pcisph\"\n[pcisph]\neta = 0.0005",
            "cannot be met",
        ),
        // In the mean norm, below the mean compression of the tank's lattice at the start
        // (the offset times its filled particles' share): refused as well.
        (
            "sound_speed = 20.0",
            "sound_speed = 20.0\nsolver = \"dfsph\"\n[dfsph]\neta = 0.0005",
            "cannot be met in the mean norm",
        ),
        (
            "sound_speed = 20.0",
            "sound_speed = 20.0\nsolver = \"pcisph\"\n[pcisph]\nnorm = \"mean\"\neta = 0.0005",
            "pcisph.eta",
        ),
        // A bound on the largest compression: positive, and above the lattice-density
        // offset, which no particle of a filled support gets below.
        (
            "sound_speed = 20.0",
            "sound_speed = 20.0\nsolver = \"dfsph\"\n[dfsph]\npeak_eta = -0.02",
            "dfsph.peak_eta",
        ),
        (
            "sound_speed = 20.0",
            "sound_speed = 20.0\nsolver = \"pcisph\"\n[pcisph]\nnorm = \"mean\"\npeak_eta = 0.0005",
            "pcisph.peak_eta",
        ),
        (
            "sound_speed = 20.0",
            "sound_speed = 20.0\nsolver = \"dfsph\"\n[dfsph]\nwarm_start = 1.5",
            "dfsph.warm_start",
        ),
        (
            "sound_speed = 20.0",
            "sound_speed = 20.0\nsolver = \"dfsph\"\n[dfsph]\ncfl = 1.0",
            "dfsph.cfl",
        ),
        (
            "sound_speed = 20.0",
            "sound_speed = 20.0\nsolver = \"pcisph\"\n[pcisph]\nhead = -0.25",
            "pcisph.head",
        ),
        (
            "sound_speed = 20.0",
            "sound_speed = 20.0\nsolver = \"dfsph\"\n[dfsph]\ndivergence_eta = 0.0",
            "dfsph.divergence_eta",
        ),
        (
            "sound_speed = 20.0",
            "sound_speed = 20.0\nsolver = \"dfsph\"\n[dfsph]\nnorm = \"l2\"",
            "dfsph.norm",
        ),
        (
            "sound_speed = 20.0",
            "sound_speed = 20.0\nsolver = \"dfsph\"\n[dfsph]\ndivergence_min_iterations = 0",
            "dfsph.divergence_min_iterations",
        ),
        (
            "sound_speed = 20.0",
            "sound_speed = 20.0\nsolver = \"dfsph\"\n[dfsph]\ndivergence_min_iterations = 4\ndivergence_max_iterations = 3",
            "dfsph.divergence_max_iterations",
        ),
        (
            "sound_speed = 20.0",
            "sound_speed = 20.0\nsolver = \"dfsph\"\n[dfsph]\nmin_iterations = 5\nmax_iterations = 3",
            "dfsph.max_iterations",
        ),
        (
            "sound_speed = 20.0",
            "sound_speed = 20.0\nsolver = \"dfsph\"\n[dfsph]\nnorm = \"max\"\neta = 0.0005",
            "`dfsph.eta`",
        ),
        (
            "sound_speed = 20.0",
            "sound_speed = 20.0\nboundary_pressure = \"two-sided\"",
            "boundary_pressure",
        ),
        (
            "sound_speed = 20.0",
            "sound_speed = 20.0\nsolver = \"pcisph\"\ndensity_form = \"continuity\"",
            "density_form",
        ),
        (
            "sound_speed = 20.0",
            "sound_speed = 20.0\ndensity_form = \"continuity\"",
            "needs boundary_pressure",
        ),
        (
            "sound_speed = 20.0",
            "sound_speed = 20.0\ndensity_form = \"integrated\"",
            "density_form",
        ),
        (
            "sound_speed = 20.0",
            "sound_speed = 20.0\npressure_gradient = \"corrected\"",
            "pressure_gradient",
        ),
        (
            "sound_speed = 20.0",
            "sound_speed = 20.0\npressure_gradient = \"renormalised\"\nboundary_pressure = \"extrapolated\"",
            "pressure_gradient",
        ),
        (
            "sound_speed = 20.0",
            "sound_speed = 20.0\nboundary_pressure = \"extrapolated\"\ndensity_form = \"continuity\"\ndensity_diffusion = -0.1",
            "density_diffusion",
        ),
        ("max = [0.2, 0.2]", "max = [0.2]", "fluid[0].max"),
        ("max = [0.2, 0.2]", "max = [0.0, 0.2]", "fluid"),
        (
            "max = [0.2, 0.2]",
            "max = [0.9, 0.2]",
            "outside every container",
        ),
        ("dimension = 2", "dimension = 4", "dimension"),
        // Periodic axes: a period shorter than twice the search radius, one that holds no
        // whole number of spacings, a container that does not span it, an axis the scene
        // does not have, and a lid on an open container.
        (
            "[run]",
            "[periodic]\nx = [0.0, 0.05]\n[run]",
            "twice the search radius",
        ),
        (
            "[run]",
            "[periodic]\nx = [0.0, 0.41]\n[run]",
            "whole number of spacings",
        ),
        (
            "[run]",
            "[periodic]\nx = [0.0, 0.2]\n[run]",
            "must span the period",
        ),
        ("[run]", "[periodic]\nz = [0.0, 0.2]\n[run]", "periodic.z"),
        (
            "max = [0.4, 0.4]",
            "max = [0.4, 0.4]\nopen_top = true\nlid_velocity = [1.0, 0.0]",
            "container[0].lid_velocity",
        ),
    ] {
        let text = GOOD.replacen(key, bad, 1);
        let err = build_err(&text);
        println!("{bad:?} -> {err}");
        assert!(
            err.contains(needle),
            "error for {bad:?} does not name {needle:?}: {err}"
        );
    }
}

#[test]
fn unknown_keys_and_wrong_types_are_rejected() {
    let err = build_err(&GOOD.replacen("spacing = 0.02", "spacing = 0.02\nspacng = 0.01", 1));
    assert!(err.contains("spacng") && err.contains("test.toml"), "{err}");
    let err = build_err(&GOOD.replacen("spacing = 0.02", "spacing = \"fine\"", 1));
    assert!(
        err.contains("spacing") || err.contains("invalid type"),
        "{err}"
    );
    let err = build_err(&GOOD.replacen("[run]", "[run]\nfps = 3", 1));
    assert!(err.contains("fps"), "{err}");
    let err = build_err("dimension = 2\nspacing = [");
    assert!(err.contains("test.toml"), "{err}");
    // JSON scenes: malformed (the position is named), an unknown key, a wrong type.
    let json = |text: &str| {
        Scene::from_json_str(text, "scene.json")
            .unwrap_err()
            .to_string()
    };
    let err = json("{\"dimension\": 2,\n \"spacing\": }");
    assert!(
        err.contains("scene.json") && err.contains("line 2"),
        "{err}"
    );
    let err = json(r#"{"dimension": 2, "spacing": 0.02, "sound_sped": 20}"#);
    assert!(err.contains("sound_sped"), "{err}");
    let err = json(r#"{"dimension": "two", "spacing": 0.02}"#);
    assert!(
        err.contains("dimension") || err.contains("invalid type"),
        "{err}"
    );
}

#[test]
fn empty_fluid_is_an_error() {
    let text = GOOD.split("[[fluid]]").next().unwrap().to_string()
        + "[[container]]\nmin = [0.0, 0.0]\nmax = [0.4, 0.4]\n";
    let err = build_err(&text);
    assert!(err.contains("fluid"), "{err}");
    let lib = SimulationBuilder::<f64, 2>::new(0.02, 1000.0)
        .build()
        .unwrap_err();
    assert_eq!(lib, SphError::EmptyFluid);
    // A block smaller than one spacing holds no particle.
    let lib = SimulationBuilder::<f64, 2>::new(0.02, 1000.0)
        .fluid_block(Vector::<f64, 2>::zeros(), Vector::<f64, 2>::new(0.01, 0.01))
        .build()
        .unwrap_err();
    assert_eq!(lib, SphError::EmptyFluid);
}

#[test]
fn a_scene_beyond_memory_is_refused_before_allocating() {
    // 4 m x 3 m at 10 µm spacing: 1.2e11 particles, terabytes.
    let text = GOOD
        .replacen("spacing = 0.02", "spacing = 0.00001", 1)
        .replace("[0.2, 0.2]", "[4.0, 3.0]")
        .replace("[0.4, 0.4]", "[4.0, 3.0]");
    let err = build_err(&text);
    println!("{err}");
    assert!(
        err.contains("particles exceed") || err.contains("MiB"),
        "{err}"
    );
    // Within the index range but over an explicit memory bound: the estimate is shown.
    let text = GOOD
        .replacen(
            "spacing = 0.02",
            "spacing = 0.0005\nmemory_limit_mib = 64",
            1,
        )
        .replace("[0.2, 0.2]", "[4.0, 3.0]")
        .replace("[0.4, 0.4]", "[4.0, 3.0]");
    let err = build_err(&text);
    println!("{err}");
    assert!(err.contains("MiB") && err.contains("64 MiB"), "{err}");
}

fn cli(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_splashdown"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

#[test]
fn cli_reports_errors_in_one_line() {
    let dir = std::env::temp_dir().join(format!("splashdown-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, GOOD.replacen("spacing = 0.02", "spacing = -1.0", 1)).unwrap();
    let (code, _, err) = cli(&["run", bad.to_str().unwrap()]);
    assert_ne!(code, 0);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.starts_with("error:") && err.contains("spacing") && err.contains("bad.toml"),
        "{err}"
    );
    // A refused scene leaves no log behind: the file is created only once the scene built.
    let log = dir.join("bad.mcap");
    let (code, _, _) = cli(&["run", bad.to_str().unwrap(), "--out", log.to_str().unwrap()]);
    assert!(
        code != 0 && !log.exists(),
        "a refused run wrote {}",
        log.display()
    );

    let (code, _, err) = cli(&["run", dir.join("missing.toml").to_str().unwrap()]);
    assert_ne!(code, 0);
    assert!(err.contains("missing.toml"), "{err}");

    let good = dir.join("good.toml");
    std::fs::write(&good, GOOD).unwrap();
    let (code, out, err) = cli(&[
        "run",
        good.to_str().unwrap(),
        "--json",
        "--steps",
        "3",
        "--threads",
        "1",
    ]);
    assert_eq!(code, 0, "{err}");
    let last = out.trim().lines().last().unwrap();
    let v: serde_json::Value = serde_json::from_str(last).unwrap();
    for key in [
        "dimension",
        "solver",
        "boundary",
        "fluid_particles",
        "boundary_particles",
        "steps",
        "sim_time",
        "wall_time_s",
        "ns_per_particle_step",
        "mean_dt",
        "mean_iterations",
        "capped_steps",
        "mean_fluid_fluid_pairs",
        "mean_fluid_boundary_pairs",
        "mean_active_boundary",
        "mean_body_pair_evaluations",
        "max_density_error",
        "mean_density_error",
        "escaped_particles",
        "penetrating_particles",
        "nan_detected",
    ] {
        assert!(v.get(key).is_some(), "JSON summary lacks {key}: {last}");
    }
    assert_eq!(v["steps"], 3);
    assert_eq!(v["fluid_particles"], 100);
    // Flags override the scene.
    let (code, out, err) = cli(&[
        "run",
        good.to_str().unwrap(),
        "--json",
        "--steps",
        "2",
        "--solver",
        "pcisph",
        "--boundary",
        "multi",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim().lines().last().unwrap()).unwrap();
    assert_eq!(v["solver"], "pcisph");
    assert_eq!(v["boundary"], "multi");
    assert_eq!(v["steps"], 2);
    let (code, _, err) = cli(&["run", good.to_str().unwrap(), "--boundary", "triple"]);
    assert_ne!(code, 0);
    assert!(err.contains("triple"), "{err}");
    let (code, _, err) = cli(&["run", good.to_str().unwrap(), "--time=-1"]);
    assert_ne!(code, 0);
    assert!(err.contains("--time"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// Bodies: every wrong shape key, kind or overlap is named, never a panic.
#[test]
fn bad_bodies_are_named() {
    let body =
        |extra: &str| format!("{GOOD}\n[[body]]\nname = \"b\"\nposition = [0.3, 0.3]\n{extra}\n");
    for (extra, needle) in [
        ("shape = \"ball\"", "body[0].radius"),
        ("shape = \"ball\"\nradius = -0.1", "body[0].radius"),
        ("shape = \"ball\"\nradius = 0.0", "body[0].radius"),
        ("shape = \"cylinder\"\nradius = 0.1\nhalf_height = 0.1", "not a 2D shape"),
        ("shape = \"cuboid\"\nhalf_extents = [0.1]", "body[0].half_extents"),
        ("shape = \"cuboid\"\nhalf_extents = [0.1, 0.0]", "body[0].half_extents"),
        ("shape = \"segment\"\npoints = [[0.0, 0.0], [0.0, 0.0]]", "two distinct points"),
        ("shape = \"convex\"\npoints = [[0.0, 0.0], [0.1, 0.0], [0.2, 0.0]]", "degenerate"),
        ("shape = \"ball\"\nradius = 0.05\nkind = \"floating\"", "body[0].kind"),
        ("shape = \"ball\"\nradius = 0.05\nkind = \"kinematic\"\npath = [[1.0, 0.3, 0.3], [0.5, 0.3, 0.3]]", "does not increase"),
        ("shape = \"ball\"\nradius = 0.05\npath = [[0.0, 0.3, 0.3]]", "only kinematic"),
        ("shape = \"ball\"\nradius = 0.05\ndensity = -5.0", "body[0].density"),
        ("shape = \"ball\"\nradius = 0.05\nposition_typo = 1", "unknown field"),
    ] {
        let text = body(extra);
        let err = match Scene::from_toml_str(&text, "test.toml") {
            Err(e) => e.to_string(),
            Ok(s) => match s.build_coupled_2d::<f64>() {
                Err(e) => e.to_string(),
                Ok(_) => panic!("accepted:\n{extra}"),
            },
        };
        println!("{extra:?} -> {err}");
        assert!(err.contains(needle), "error for {extra:?} does not name {needle:?}: {err}");
    }
    // A body inside the fluid block without `carve` names the body; with it, it builds.
    let overlap = GOOD.replace("position = [0.3, 0.3]", "")
        + "\n[[body]]\nname = \"rock\"\nshape = \"ball\"\nradius = 0.05\nposition = [0.1, 0.1]\n";
    let err = Scene::from_toml_str(&overlap, "t.toml")
        .unwrap()
        .build_coupled_2d::<f64>()
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("body `rock`") && err.contains("carve"),
        "{err}"
    );
    let carved = overlap + "carve = true\n";
    let c = Scene::from_toml_str(&carved, "t.toml")
        .unwrap()
        .build_coupled_2d::<f64>()
        .unwrap();
    assert!(c.fluid().fluid().len() < 100);
    // A body outside the domain (the tank's wall box plus two support radii, 0.08 m here):
    // beside the tank, above its lid, and a plate reaching through its floor.
    for body in [
        "shape = \"ball\"\nradius = 0.05\nposition = [1.0, 0.2]",
        "shape = \"ball\"\nradius = 0.05\nposition = [0.3, 0.7]",
        "shape = \"cuboid\"\nhalf_extents = [0.02, 0.3]\nposition = [0.3, 0.1]",
    ] {
        let text = format!("{GOOD}\n[[body]]\nname = \"stray\"\n{body}\n");
        let err = Scene::from_toml_str(&text, "t.toml")
            .unwrap()
            .build_coupled_2d::<f64>()
            .unwrap_err()
            .to_string();
        println!("{body:?} -> {err}");
        assert!(
            err.contains("body `stray`") && err.contains("outside the domain"),
            "{err}"
        );
    }
    // The plain builder refuses scenes with bodies instead of silently dropping them.
    let err = Scene::from_toml_str(&carved, "t.toml")
        .unwrap()
        .build::<f64, 2>()
        .unwrap_err()
        .to_string();
    assert!(err.contains("body"), "{err}");
}

/// A 2D tank with a floating box, stepped once: the checkpoint the damaged copies start from.
fn boxed_tank() -> (splashdown::SceneSimulation, Vec<u8>) {
    let text = format!(
        "{GOOD}\n[[body]]\nname = \"box\"\nshape = \"cuboid\"\nhalf_extents = [0.04, 0.04]\n\
         position = [0.3, 0.3]\ndensity = 500.0\n"
    );
    let scene = Scene::from_toml_str(&text, "t.toml").unwrap();
    let mut sim = splashdown::SceneSimulation::new(&scene).unwrap();
    sim.step().unwrap();
    let bytes = sim.checkpoint();
    (sim, bytes)
}

/// A checkpoint with its JSON header edited by `edit` and its arrays by `arrays`.
fn edited(
    bytes: &[u8],
    edit: impl Fn(&mut serde_json::Value),
    arrays: impl Fn(&mut [u8]),
) -> Vec<u8> {
    let split = bytes.iter().position(|&b| b == b'\n').unwrap();
    let mut header: serde_json::Value = serde_json::from_slice(&bytes[..split]).unwrap();
    edit(&mut header);
    let mut out = serde_json::to_vec(&header).unwrap();
    out.push(b'\n');
    let mut tail = bytes[split + 1..].to_vec();
    arrays(&mut tail);
    out.extend_from_slice(&tail);
    out
}

/// Damaged checkpoints (a malformed body, counts that overflow, duplicate or huge particle
/// ids) are refused with a message naming what is wrong, and leave the simulation as it
/// was; a unique but huge id is valid and costs no memory.
#[test]
fn damaged_checkpoints_are_refused() {
    let (mut sim, good) = boxed_tank();
    let n = sim.fluid_len();
    // The ids are the last 4 n bytes of the arrays.
    let id_at = |tail: &mut [u8], k: usize| {
        let at = tail.len() - 4 * (n - k);
        (at, u32::from_le_bytes(tail[at..at + 4].try_into().unwrap()))
    };
    let body = |key: &'static str, value: serde_json::Value| {
        move |h: &mut serde_json::Value| h["bodies"][0][key] = value.clone()
    };
    let keep = |_: &mut [u8]| {};
    let cases: Vec<(Vec<u8>, &str)> = vec![
        (
            edited(
                &good,
                body("linear_velocity", serde_json::json!([1.0])),
                keep,
            ),
            "linear_velocity has 1 values, expected 2",
        ),
        (
            edited(&good, body("angular_velocity", serde_json::json!([])), keep),
            "angular_velocity has 0 values, expected 3",
        ),
        (
            edited(
                &good,
                body("rotation", serde_json::json!([2.0, 0.0, 0.0, 1.0])),
                keep,
            ),
            "not a rotation matrix",
        ),
        (
            edited(&good, body("translation", serde_json::json!([0.3])), keep),
            "translation has 1 values",
        ),
        (
            edited(
                &good,
                |h| h["fluid"] = serde_json::json!(usize::MAX / 2),
                keep,
            ),
            "too large",
        ),
        (
            edited(
                &good,
                |h| h["boundary"] = serde_json::json!(usize::MAX / 16),
                keep,
            ),
            "too large",
        ),
        (
            edited(&good, |h| h["fluid"] = serde_json::json!(n + 1), keep),
            "bytes of arrays",
        ),
        (
            edited(
                &good,
                |_| {},
                |t| {
                    let (at, _) = id_at(t, 1);
                    let (_, first) = id_at(t, 0);
                    t[at..at + 4].copy_from_slice(&first.to_le_bytes());
                },
            ),
            "more than once",
        ),
        (
            edited(&good, |h| h["bodies"] = serde_json::json!([]), keep),
            "checkpoint has 0 bodies",
        ),
    ];
    let (time, steps) = (sim.time(), sim.steps());
    let positions = sim.field(splashdown::Field::Positions);
    for (bytes, needle) in cases {
        let err = sim.restore(&bytes).unwrap_err().to_string();
        println!("{needle:?} -> {err}");
        assert!(err.contains(needle), "{err} should contain {needle:?}");
        assert_eq!((sim.time(), sim.steps()), (time, steps));
        assert_eq!(sim.field(splashdown::Field::Positions), positions);
    }
    // A unique id near u32::MAX: restored whole, in id order, without a table of 2^32.
    let huge = edited(
        &good,
        |_| {},
        |t| {
            let (at, _) = id_at(t, 0);
            t[at..at + 4].copy_from_slice(&(u32::MAX - 1).to_le_bytes());
        },
    );
    sim.restore(&huge).unwrap();
    let ids = sim.ids();
    assert_eq!(ids.len(), n);
    assert_eq!(*ids.last().unwrap(), u32::MAX - 1);
    assert!(ids.windows(2).all(|w| w[0] < w[1]));
    assert_eq!(sim.field(splashdown::Field::Velocities).len(), 2 * n);
    sim.step().unwrap();
    // The untouched checkpoint still restores.
    sim.restore(&good).unwrap();
}

/// Huge bodies and tiny spacings are refused with the estimated count before anything is
/// sampled or generated (each would otherwise exhaust memory or run for hours).
#[test]
fn oversized_bodies_and_blocks_are_refused_before_generating() {
    let with_body =
        |shape: &str| format!("{GOOD}\n[[body]]\nname = \"big\"\nposition = [0.3, 0.3]\n{shape}\n");
    let body_cases = [
        ("shape = \"ball\"\nradius = 1e12", "too large to sample"),
        (
            "shape = \"cuboid\"\nhalf_extents = [1e9, 1e9]",
            "too large to sample",
        ),
        ("shape = \"ball\"\nradius = 1e39", "single precision"),
        (
            "shape = \"capsule\"\nradius = 1e11\nhalf_height = 1e11",
            "too large to sample",
        ),
    ];
    for (shape, needle) in body_cases {
        let t0 = std::time::Instant::now();
        let err = match Scene::from_toml_str(&with_body(shape), "t.toml")
            .unwrap()
            .build_coupled_2d::<f64>()
        {
            Err(e) => e.to_string(),
            Ok(_) => panic!("accepted: {shape}"),
        };
        println!("{shape:?} -> {err} ({:.2?})", t0.elapsed());
        assert!(
            err.contains(needle) && (err.contains("big") || err.contains("body[0]")),
            "{err}"
        );
    }
    // The same in 3D, where a cuboid's faces are sampled point by point.
    let cube = r#"
dimension = 3
spacing = 0.02
sound_speed = 20.0
[[fluid]]
min = [0.0, 0.0, 0.0]
max = [0.1, 0.1, 0.1]
[[container]]
min = [0.0, 0.0, 0.0]
max = [0.3, 0.3, 0.3]
[[body]]
name = "big"
shape = "cuboid"
half_extents = [1e9, 1e9, 1e9]
position = [0.2, 0.2, 0.2]
"#;
    let err = Scene::from_toml_str(cube, "t.toml")
        .unwrap()
        .build_coupled_3d::<f32>()
        .expect_err("a 1e9 m cube is refused")
        .to_string();
    assert!(err.contains("too large to sample"), "{err}");
    // Turned-lattice and Taylor-Green blocks at a spacing of 1e-7 m: 4e12 particles.
    for extra in ["lattice = \"turned\"", "taylor_green_speed = 1.0"] {
        let text = GOOD
            .replacen("spacing = 0.02", "spacing = 1e-7", 1)
            .replace("max = [0.2, 0.2]", &format!("max = [0.2, 0.2]\n{extra}"));
        let t0 = std::time::Instant::now();
        let err = build_err(&text);
        println!("{extra} -> {err} ({:.2?})", t0.elapsed());
        assert!(
            err.contains("particles exceed") || err.contains("MiB"),
            "{err}"
        );
    }
}

/// Spacings outside the precision's range (found by fuzzing: a spacing of 4e-323 made the
/// kernel's normalisation infinite and every particle share one clamped cell, a 20 s
/// single step) and domains too far from the origin for their spacing are refused by name.
#[test]
fn spacings_beyond_the_precision_are_refused() {
    let tiny = GOOD
        .replacen("spacing = 0.02", "spacing = 1e-200", 1)
        .replace("[0.2, 0.2]", "[1e-198, 1e-198]")
        .replace("[0.4, 0.4]", "[2e-198, 2e-198]");
    let err = build_err(&tiny);
    println!("{err}");
    assert!(
        err.contains("spacing") && err.contains("precision"),
        "{err}"
    );
    let far = GOOD
        .replace(
            "min = [0.0, 0.0]\nmax = [0.2, 0.2]",
            "min = [1e15, 0.0]\nmax = [1.0000000000002e15, 0.2]",
        )
        .replace(
            "min = [0.0, 0.0]\nmax = [0.4, 0.4]",
            "min = [1e15, 0.0]\nmax = [1.0000000000004e15, 0.4]",
        );
    assert!(far.contains("1e15"));
    let err = build_err(&far);
    println!("{err}");
    assert!(err.contains("2^40 spacings"), "{err}");
}

/// The blow-up guards leave a consistent state: a step that fails is not counted, neither
/// in the clock nor in the step count, and the error names the step it failed in.
#[test]
fn a_failed_step_is_not_counted() {
    let scene = Scene::from_toml_str(GOOD, "t.toml").unwrap();
    let mut sim = splashdown::SceneSimulation::new(&scene).unwrap();
    sim.step().unwrap();
    let (time, steps) = (sim.time(), sim.steps());
    let mut x = sim.field(splashdown::Field::Positions);
    x[0] = 50.0; // far outside the tank's domain
    sim.set_field(splashdown::Field::Positions, &x).unwrap();
    let err = sim.step().unwrap_err().to_string();
    println!("{err}");
    assert!(err.contains("step 1"), "{err}");
    assert_eq!((sim.time(), sim.steps()), (time, steps));
    assert_eq!(sim.summary().steps, 1);
}

/// Positions far apart or near 1e300 (set by a user, in a domain without containers)
/// neither overflow the cell arithmetic nor merge cells: two blocks exactly 2^21 cells
/// apart (where 3D Morton keys repeat) each get the densities the block has alone.
#[test]
fn far_apart_particles_keep_their_own_neighbours() {
    let d = 0.1;
    let block = |sim: SimulationBuilder<f64, 3>, x0: f64| {
        sim.fluid_block(
            Vector::<f64, 3>::new(x0, 0.0, 0.0),
            Vector::<f64, 3>::new(x0 + 0.5, 0.5, 0.5),
        )
    };
    let new = || SimulationBuilder::<f64, 3>::new(d, 1000.0).gravity(Vector::<f64, 3>::zeros());
    let mut alone = block(new(), 0.0).build().unwrap();
    alone.refresh();
    let cell = 2.0 * alone.params().h();
    let mut both = block(block(new(), 0.0), (1u64 << 21) as f64 * cell)
        .build()
        .unwrap();
    both.refresh();
    let density_of = |sim: &splashdown::core::Simulation<f64, 3>, id: u32| {
        let f = sim.fluid();
        f.densities[f.ids.iter().position(|&k| k == id).unwrap()]
    };
    let n = alone.fluid().len() as u32;
    for id in 0..n {
        let rho = density_of(&alone, id);
        assert!(
            (density_of(&both, id) - rho).abs() < 1e-9 * rho,
            "particle {id}"
        );
        assert!(
            (density_of(&both, id + n) - rho).abs() < 1e-9 * rho,
            "particle {}",
            id + n
        );
    }
    // One particle moved to near ±1e300: the step runs, the others keep their densities.
    let mut x: Vec<Vector<f64, 3>> = alone.fluid().positions.clone();
    x[0] = Vector::<f64, 3>::new(-1e300, 1e300, 0.0);
    alone.set_fluid_positions(&x).unwrap();
    alone.step().unwrap();
    assert!(alone
        .fluid()
        .positions
        .iter()
        .all(|p| p.iter().all(|c| c.is_finite())));
}
