//! MCAP logs: read back by Python's `mcap` packages, resumed bitwise, readable after a
//! SIGKILL, and refused with a clear error when they are not splashdown logs.

use crate::common;
use common::scene;
use splashdown::core::{Real, Simulation};
use splashdown::mcap::{checkpoint, LogOptions, LogReader, LogWriter};
use std::path::PathBuf;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_splashdown"))
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("splashdown-logs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn write_scene(name: &str, text: String) -> PathBuf {
    let p = tmp(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// A log written by `splashdown run` decodes with Python's `mcap` + `mcap-protobuf-support`:
/// PointCloud fields equal the simulator's arrays (compared bitwise with the checkpoint the
/// run wrote at the same instant), stats decode, the checkpoint topic exists.
#[test]
fn python_reads_the_log() {
    for precision in ["f32", "f64"] {
        let text = std::fs::read_to_string(common::scene_path("hydrostatic_2d"))
            .unwrap()
            .replacen(
                "dimension = 2",
                &format!("dimension = 2\nprecision = \"{precision}\""),
                1,
            );
        let sc = write_scene(&format!("h_{precision}.toml"), text);
        let log = tmp(&format!("h_{precision}.mcap"));
        let st = bin()
            .args([
                "run",
                sc.to_str().unwrap(),
                "--steps",
                "120",
                "--frame-interval",
                "0.004",
                "--out",
                log.to_str().unwrap(),
            ])
            .status()
            .unwrap();
        assert!(st.success());
        let out = Command::new("python3")
            .arg(format!("{}/tests/read_log.py", env!("CARGO_MANIFEST_DIR")))
            .arg(&log)
            .output()
            .expect("python3 runs (.ci/run installs mcap and mcap-protobuf-support)");
        let (so, se) = (
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr),
        );
        println!("{precision}: {so}{se}");
        assert!(out.status.success(), "Python could not read the log: {se}");
        assert!(so.contains(precision));
    }
}

fn straight_and_resumed<T: Real, const D: usize>(
    build: impl Fn() -> Simulation<T, D>,
    n: usize,
) -> (Simulation<T, D>, Simulation<T, D>) {
    let mut a = build();
    for _ in 0..n {
        a.step().unwrap();
    }
    let bytes = checkpoint::encode(&a.checkpoint(), &[]);
    for _ in 0..n {
        a.step().unwrap();
    }
    let mut b = build();
    b.restore(&checkpoint::decode::<T, D>(&bytes).unwrap().state)
        .unwrap();
    for _ in 0..n {
        b.step().unwrap();
    }
    (a, b)
}

/// 2N steps straight (checkpoint taken at N) and N steps + resume from the encoded
/// checkpoint + N steps end in the same state, bit for bit, at the same thread count:
/// WCSPH (lists reused with a skin) in f64, PCISPH in f32, and a 3D scene.
#[test]
fn resume_is_bitwise() {
    let mut wcsph = scene("hydrostatic_2d");
    wcsph.gravity_ramp = 0.0;
    let (a, b) = straight_and_resumed(|| wcsph.build::<f64, 2>().unwrap(), 150);
    assert_eq!(a.fluid().positions, b.fluid().positions);
    assert_eq!(a.fluid().velocities, b.fluid().velocities);
    assert_eq!(a.time(), b.time());
    let mut pcisph = scene("hydrostatic_2d");
    pcisph.solver = splashdown::scene::Solver::Pcisph;
    let (a, b) = straight_and_resumed(|| pcisph.build::<f32, 2>().unwrap(), 40);
    assert_eq!(a.fluid().positions, b.fluid().positions);
    assert_eq!(a.fluid().pressures, b.fluid().pressures);
    // The continuity form carries its densities in the checkpoint: without them the
    // resumed run would restart from eq. (15)'s and drift apart within one step.
    let mut continuity = scene("hydrostatic_2d");
    continuity.density_form = splashdown::core::DensityForm::Continuity;
    continuity.boundary_pressure = splashdown::core::BoundaryPressure::Extrapolated;
    let (a, b) = straight_and_resumed(|| continuity.build::<f64, 2>().unwrap(), 150);
    assert_eq!(a.fluid().positions, b.fluid().positions);
    assert_eq!(a.fluid().densities, b.fluid().densities);
    let three = scene("hydrostatic_3d");
    let (a, b) = straight_and_resumed(|| three.build::<f64, 3>().unwrap(), 20);
    assert_eq!(a.fluid().positions, b.fluid().positions);
}

/// The command line does the same: `run --steps N --out A`, `resume A --steps N --out B`
/// ends where N steps + checkpoint + N steps end in process.
#[test]
fn cli_resume_continues_the_run() {
    let sc = common::scene_path("dam_break_2d");
    let (a, b) = (tmp("dam_a.mcap"), tmp("dam_b.mcap"));
    succeeds(&["run", &sc, "--steps", "100", "--out", a.to_str().unwrap()]);
    succeeds(&[
        "resume",
        a.to_str().unwrap(),
        "--steps",
        "100",
        "--out",
        b.to_str().unwrap(),
    ]);
    let resumed =
        checkpoint::decode::<f64, 2>(&LogReader::open(&b).unwrap().last_checkpoint().unwrap())
            .unwrap()
            .state;
    let s = scene("dam_break_2d");
    let (straight, _) = straight_and_resumed(|| s.build::<f64, 2>().unwrap(), 100);
    assert_eq!(resumed.steps, 200);
    assert_eq!(
        resumed.positions,
        straight.fluid().positions,
        "resumed run differs from the straight one"
    );
}

/// Runs the command line with `args` and asserts that it succeeds.
fn succeeds(args: &[&str]) {
    let out = bin().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// `splashdown resume LOG --steps 2` succeeds (from the log's last complete checkpoint).
fn resumes(log: &std::path::Path) {
    succeeds(&["resume", log.to_str().unwrap(), "--steps", "2", "--json"]);
}

/// A run killed with SIGKILL leaves a log whose frames all read back but for the chunk it
/// was writing.
#[test]
fn killed_run_keeps_its_frames() {
    let log = tmp("killed.mcap");
    let sc = common::scene_path("dam_break_2d_20k");
    let mut child = bin()
        .args([
            "run",
            &sc,
            "--steps",
            "1000000",
            "--frame-interval",
            "0.0003",
            "--checkpoint-interval",
            "0.0003",
            "--out",
            log.to_str().unwrap(),
        ])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // 20,000 particles x 48 bytes per frame: wait for about ten frames.
    let start = std::time::Instant::now();
    while std::fs::metadata(&log).map(|m| m.len()).unwrap_or(0) < 8_000_000 {
        assert!(start.elapsed().as_secs() < 120, "the run wrote too little");
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    child.kill().unwrap(); // SIGKILL on Unix
    child.wait().unwrap();
    let r = LogReader::open(&log).unwrap();
    let info = r.info().unwrap();
    let frames = r.frames().unwrap();
    println!(
        "killed log: {} bytes, {} frames, truncated {}",
        info.size,
        frames.len(),
        info.truncated
    );
    assert!(info.truncated, "a killed run's log has no footer");
    assert!(frames.len() >= 5);
    assert!(frames.iter().all(|f| f.len() == 20_000));
    assert!(frames.windows(2).all(|w| w[1].time > w[0].time));
    r.last_checkpoint().expect("the first checkpoint survives");
    // Checkpoints are as frequent as frames, so the kill most likely fell inside one: the
    // run resumes from the last complete checkpoint before it.
    resumes(&log);
}

/// A log write that fails mid-run (a file-size limit, as a full disk would) ends the run
/// with one clear error line; the log reads back up to its last complete chunk and resumes
/// from its last complete checkpoint.
#[test]
fn a_failed_log_write_ends_the_run_cleanly() {
    let log = tmp("limited.mcap");
    let sc = common::scene_path("hydrostatic_2d");
    // SIGXFSZ ignored (as it is inherited through exec): writes past the limit fail with
    // EFBIG instead of killing the process. `ulimit -f` counts 512-byte blocks: 1 MiB.
    let out = Command::new("sh")
        .args([
            "-c",
            &format!(
                "trap '' XFSZ; ulimit -f 2048; exec {} run {sc} --steps 100000 \
                 --frame-interval 0.002 --checkpoint-interval 0.004 --out {}",
                env!("CARGO_BIN_EXE_splashdown"),
                log.display()
            ),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    println!("{err}");
    assert!(!out.status.success());
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("writing the log failed"), "{err}");
    let size = std::fs::metadata(&log).unwrap().len();
    assert!(size <= 1 << 20, "{size}");
    let r = LogReader::open(&log).unwrap();
    let info = r.info().unwrap();
    println!(
        "{} bytes, {} frames, truncated {}",
        info.size, info.frames, info.truncated
    );
    assert!(info.truncated && info.frames >= 2);
    r.last_checkpoint()
        .expect("a checkpoint was completed before the limit");
    resumes(&log);
}

/// A log on a full device (`/dev/full`: every write fails) is refused as it starts; the
/// simulation is not harmed: it steps on unlogged, and its checkpoint restores a twin that
/// continues bitwise identically.
#[test]
fn a_full_device_leaves_the_simulation_intact() {
    let sc = scene("hydrostatic_2d");
    let mut sim = splashdown::SceneSimulation::new(&sc).unwrap();
    sim.step().unwrap();
    let err = sim.record("/dev/full", None).unwrap_err().to_string();
    println!("{err}");
    assert!(err.contains("/dev/full"), "{err}");
    assert!(!sim.is_recording());
    sim.step().unwrap();
    let bytes = sim.checkpoint();
    let mut twin = splashdown::SceneSimulation::new(&sc).unwrap();
    twin.restore(&bytes).unwrap();
    for _ in 0..3 {
        sim.step().unwrap();
        twin.step().unwrap();
    }
    let x = splashdown::Field::Positions;
    assert_eq!(sim.field(x), twin.field(x));
}

/// Not an MCAP file, a truncated one, and a log without the topics: one clear error line.
#[test]
fn bad_logs_are_refused() {
    let text = tmp("not.mcap");
    std::fs::write(&text, "dimension = 2\n").unwrap();
    let good = tmp("good.mcap");
    succeeds(&[
        "run",
        &common::scene_path("hydrostatic_2d"),
        "--steps",
        "5",
        "--out",
        good.to_str().unwrap(),
    ]);
    let bytes = std::fs::read(&good).unwrap();
    let cut = tmp("cut.mcap");
    std::fs::write(&cut, &bytes[..40]).unwrap();
    let empty = tmp("empty.mcap");
    let scene_json = serde_json::to_string(&scene("hydrostatic_2d")).unwrap();
    LogWriter::create(&empty, LogOptions::default(), &scene_json, "test")
        .unwrap()
        .finish()
        .unwrap();
    let missing = tmp("missing.mcap");
    for (file, cmd, needle) in [
        (&text, "info", "not a readable MCAP"),
        (&cut, "info", "ends early"),
        (&empty, "info", "no `/fluid/particles` frames"),
        (&empty, "resume", "no `/checkpoint`"),
        (&missing, "info", "No such file"),
    ] {
        let mut c = bin();
        c.args([cmd, file.to_str().unwrap()]);
        if cmd == "resume" {
            c.args(["--steps", "1"]);
        }
        let out = c.output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        println!("{cmd} {}: {err}", file.display());
        assert!(!out.status.success());
        assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
        assert!(err.contains(needle), "{err} should contain {needle}");
    }
}

/// `replay --render` writes one PNG per frame of the chosen width; particle pixels cover
/// the fluid's blocks and leave the gap between them empty; the container's floor is drawn,
/// and the colour bar with its range in the PNG's text. `--plot` writes a labelled SVG.
#[test]
fn replay_renders_frames() {
    let text = r#"
dimension = 2
spacing = 0.01
sound_speed = 20.0
gravity_ramp = 0.1
[run]
steps = 30
[[container]]
min = [0.0, 0.0]
max = [0.5, 0.3]
[[fluid]]
min = [0.0, 0.0]
max = [0.1, 0.1]
[[fluid]]
min = [0.4, 0.0]
max = [0.5, 0.1]
"#;
    let sc = write_scene("two_blocks.toml", text.into());
    let (log, dir, plot) = (
        tmp("two_blocks.mcap"),
        tmp("two_blocks_frames"),
        tmp("two_blocks_pairs.svg"),
    );
    succeeds(&[
        "run",
        sc.to_str().unwrap(),
        "--frame-interval",
        "0.001",
        "--out",
        log.to_str().unwrap(),
    ]);
    let st = bin()
        .args([
            "replay",
            log.to_str().unwrap(),
            "--render",
            dir.to_str().unwrap(),
            "--width",
            "400",
            "--plot",
            plot.to_str().unwrap(),
        ])
        .status()
        .unwrap();
    assert!(st.success());
    let frames = LogReader::open(&log).unwrap().frames().unwrap().len();
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert_eq!(files.len(), frames);
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(files.last().unwrap()).unwrap(),
    ));
    let mut reader = decoder.read_info().unwrap();
    let comment = reader
        .info()
        .uncompressed_latin1_text
        .iter()
        .find(|c| c.keyword == "Comment")
        .map(|c| c.text.clone())
        .unwrap_or_default();
    assert!(comment.contains("m/s"), "no colour scale in {comment:?}");
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let (w, h) = (info.width as usize, info.height as usize);
    assert_eq!(w, 400);
    // View: the container (0.5 x 0.3 m) plus a 2 d margin, so 0.54 m over the 352 px left
    // of the 48 px colour bar.
    let scale = 352.0 / 0.54;
    let px = |x: f64| ((x + 0.02) * scale) as usize;
    let py = |y: f64| (h as f64 - (y + 0.02) * scale) as usize;
    let pixel = |x: usize, y: usize| &buf[3 * (y * w + x)..3 * (y * w + x) + 3];
    assert_eq!(
        pixel(px(0.25), py(0.0)),
        [110, 110, 110],
        "the floor is not drawn"
    );
    assert_ne!(pixel(w - 22, h / 2), [255, 255, 255], "no colour bar");
    let coloured = |x0: f64, x1: f64| {
        let (mut n, mut c) = (0, 0);
        for y in py(0.08)..py(0.02) {
            for x in px(x0)..px(x1) {
                let k = 3 * (y * w + x);
                n += 1;
                c += (buf[k..k + 3] != [255, 255, 255]) as usize;
            }
        }
        c as f64 / n as f64
    };
    let (block, gap) = (coloured(0.02, 0.08), coloured(0.2, 0.3));
    println!("{w} x {h} px; coloured fraction in a block {block:.2}, in the gap {gap:.2}");
    // Discs of diameter d on a lattice of spacing d cover π/4 = 0.785 of the area.
    assert!(block > 0.7, "the fluid block is not drawn");
    assert!(gap < 0.01, "the empty gap is drawn");
    let svg = std::fs::read_to_string(&plot).unwrap();
    for label in [
        "simulated time (s)",
        "fluid-boundary pairs per step",
        "two_blocks.mcap",
    ] {
        assert!(svg.contains(label), "the plot has no {label:?}");
    }
    let bad = bin()
        .args([
            "replay",
            log.to_str().unwrap(),
            "--plot",
            plot.to_str().unwrap(),
        ])
        .args(["--field", "no_such_field"])
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("no_such_field"));
}

/// Bad `[output]` settings are named before anything is written.
#[test]
fn bad_output_settings_are_named() {
    let base = std::fs::read_to_string(common::scene_path("hydrostatic_2d")).unwrap();
    for (extra, needle) in [
        ("[output]\ncompression = \"gzip\"", "output.compression"),
        ("[output]\nframe_interval = 0.0", "output.frame_interval"),
        (
            "[output]\ncheckpoint_interval = -1.0",
            "output.checkpoint_interval",
        ),
        ("[output]\nfields = [\"vorticity\"]", "output.fields"),
    ] {
        let sc = write_scene("bad_output.toml", format!("{base}\n{extra}\n"));
        let log = tmp("bad_output.mcap");
        let _ = std::fs::remove_file(&log);
        let out = bin()
            .args([
                "run",
                sc.to_str().unwrap(),
                "--steps",
                "2",
                "--out",
                log.to_str().unwrap(),
            ])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && err.contains(needle),
            "{extra}: {err}"
        );
        assert!(!log.exists(), "no half-written log for a refused run");
    }
}

/// A hand-made log whose point cloud has only a `y` field (a log written by another tool, or
/// damaged): `info` reads it, `replay --render` refuses it naming the missing field.
#[test]
fn render_refuses_frames_without_positions() {
    use foxglove::messages::{PackedElementField, PointCloud};
    use foxglove::Encode;
    let path = tmp("no-x.mcap");
    let mut w = mcap::Writer::new(std::io::BufWriter::new(
        std::fs::File::create(&path).unwrap(),
    ))
    .unwrap();
    let scene_json = serde_json::to_string(&scene("hydrostatic_2d")).unwrap();
    w.write_metadata(&mcap::records::Metadata {
        name: "splashdown".into(),
        metadata: [
            ("version".to_string(), "test".to_string()),
            ("scene".to_string(), scene_json),
        ]
        .into(),
    })
    .unwrap();
    let schema = w
        .add_schema("foxglove.PointCloud", "protobuf", b"")
        .unwrap();
    let channel = w
        .add_channel(schema, "/fluid/particles", "protobuf", &Default::default())
        .unwrap();
    let cloud = PointCloud {
        point_stride: 8,
        fields: vec![PackedElementField {
            name: "y".into(),
            offset: 0,
            r#type: 8,
        }],
        data: [0.5f64, 0.25]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect::<Vec<u8>>()
            .into(),
        ..Default::default()
    };
    let mut data = Vec::new();
    cloud.encode(&mut data).unwrap();
    w.write_to_known_channel(
        &mcap::records::MessageHeader {
            channel_id: channel,
            sequence: 0,
            log_time: 0,
            publish_time: 0,
        },
        &data,
    )
    .unwrap();
    w.finish().unwrap();
    drop(w);
    let out = bin()
        .args(["info", path.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = bin()
        .args([
            "replay",
            path.to_str().unwrap(),
            "--render",
            tmp("no-x-frames").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    println!("{err}");
    assert!(!out.status.success());
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("no `x` field"), "{err}");
}

/// Inputs the fuzzers found crashing (tests/data/fuzz/; `fuzz/run.sh`), kept as regression
/// cases: each reads to an error or a result, through everything `info`, `replay` and
/// `resume` read, never a panic or an abort. `log_reader-huge-record.mcap`: a record inside
/// a compressed chunk claiming 1.1e15 bytes, which the MCAP reader allocated.
#[test]
fn inputs_the_fuzzers_found_are_refused() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fuzz");
    let mut seen = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let bytes = std::fs::read(&path).unwrap();
        seen += 1;
        if let Ok(r) = LogReader::from_bytes(path.display().to_string(), bytes.clone()) {
            let _ = r.info();
            let _ = r.frames();
            let _ = r.stats();
            let _ = r.last_checkpoint();
            if let Ok((mut scene, checkpoint)) = splashdown::SceneSimulation::resume_point_in(&r) {
                scene.memory_limit_mib = Some(64);
                if let Ok(mut sim) = splashdown::SceneSimulation::new(&scene) {
                    let _ = sim.restore(&checkpoint);
                }
            }
        }
        let _ = checkpoint::decode::<f64, 2>(&bytes);
        // And through the command line: one line on stderr whatever happens.
        let out = bin()
            .args(["info", path.to_str().unwrap()])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.trim().lines().count() <= 1, "{}: {err}", path.display());
        assert!(
            out.status.code().is_some(),
            "{}: killed by a signal",
            path.display()
        );
    }
    assert!(seen > 0);
}

/// `splashdown export RUN.mcap --vtk DIR` on short 2D (with a body) and 3D runs: every
/// frame's `.vtu` reads back with `vtkio` holding the log frame's particle count and field
/// values (positions with z = 0 in 2D, velocity as a vector, density, pressure, id), the
/// `.pvd` lists every frame with its simulation time, the bodies' series and the walls are
/// there.
#[test]
fn vtk_export_reads_back() {
    use vtkio::model::{Attribute, DataSet, IOBuffer, Piece, Vtk};
    let body = "\n[[body]]\nname = \"box\"\nshape = \"cuboid\"\nhalf_extents = [0.04, 0.04]\n\
                position = [0.3, 0.3]\ndensity = 500.0\n";
    let text = |name: &str| std::fs::read_to_string(common::scene_path(name)).unwrap();
    let two_d = text("hydrostatic_2d")
        .replace("[run]", &format!("{body}\n[run]"))
        .replace("max = [0.5, 0.5]", "max = [0.5, 0.2]");
    for (name, text) in [("vtk2", two_d), ("vtk3", text("hydrostatic_3d"))] {
        let scene = write_scene(&format!("{name}.toml"), text);
        let log = tmp(&format!("{name}.mcap"));
        let (scene, log_path) = (scene.to_str().unwrap(), log.to_str().unwrap());
        succeeds(
            &["run", scene, "--steps", "20", "--frame-interval", "1e-4"]
                .iter()
                .chain(&["--fields", "velocity,density", "--out", log_path])
                .copied()
                .collect::<Vec<_>>(),
        );
        let dir = tmp(&format!("{name}_vtk"));
        succeeds(&["export", log_path, "--vtk", dir.to_str().unwrap()]);
        let frames = LogReader::open(&log).unwrap().frames().unwrap();
        assert!(frames.len() >= 3);
        let pvd = std::fs::read_to_string(dir.join("fluid.pvd")).unwrap();
        assert_eq!(pvd.matches("<DataSet").count(), frames.len());
        for (k, f) in frames.iter().enumerate() {
            let line = pvd
                .lines()
                .find(|l| l.contains(&format!("fluid_{k:05}.vtu")))
                .unwrap();
            let t: f64 = line.split('"').nth(1).unwrap().parse().unwrap();
            assert_eq!(t, f.time);
            let vtk = Vtk::import(dir.join(format!("fluid_{k:05}.vtu"))).unwrap();
            let DataSet::UnstructuredGrid { pieces, .. } = vtk.data else {
                panic!("not an unstructured grid")
            };
            let Piece::Inline(piece) = &pieces[0] else {
                panic!("not inline")
            };
            let n = f.len();
            assert_eq!(piece.num_points(), n);
            assert_eq!(piece.cells.types.len(), n, "one vertex cell per particle");
            let IOBuffer::F64(points) = &piece.points else {
                panic!("points not f64")
            };
            for i in (0..n).step_by(37) {
                assert_eq!(points[3 * i], f.fields["x"][i]);
                assert_eq!(points[3 * i + 1], f.fields["y"][i]);
                assert_eq!(points[3 * i + 2], f.fields.get("z").map_or(0.0, |z| z[i]));
            }
            let array = |name: &str| {
                piece.data.point.iter().find_map(|a| match a {
                    Attribute::DataArray(d) if d.name == name => Some(d.data.clone()),
                    _ => None,
                })
            };
            let Some(IOBuffer::F64(density)) = array("density") else {
                panic!("no density")
            };
            assert_eq!(&density, &f.fields["density"]);
            let Some(IOBuffer::F64(v)) = array("velocity") else {
                panic!("no velocity")
            };
            assert_eq!(v.len(), 3 * n);
            assert_eq!(v[3 * (n - 1)], f.fields["vx"][n - 1]);
            let Some(IOBuffer::U32(ids)) = array("id") else {
                panic!("no id")
            };
            assert_eq!(ids[n / 2] as f64, f.fields["id"][n / 2]);
            assert!(array("pressure").is_some());
        }
        // Surfaces: one mesh per frame with its time in surfaces.csv (3D); a clear refusal
        // in 2D.
        let surfaces = tmp(&format!("{name}_surface"));
        let out = bin()
            .args(["export", log_path, "--surface", surfaces.to_str().unwrap()])
            .args(["--format", "obj"])
            .output()
            .unwrap();
        if name == "vtk2" {
            assert!(!out.status.success());
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(
                err.contains("3D runs") && err.contains("dimension 2"),
                "{err}"
            );
        } else {
            assert!(
                out.status.success(),
                "{}",
                String::from_utf8_lossy(&out.stderr)
            );
            let csv = std::fs::read_to_string(surfaces.join("surfaces.csv")).unwrap();
            let rows: Vec<&str> = csv.lines().skip(1).collect();
            assert_eq!(rows.len(), frames.len());
            for (k, (row, f)) in rows.iter().zip(&frames).enumerate() {
                let cols: Vec<&str> = row.split(',').collect();
                assert_eq!(cols[1].parse::<f64>().unwrap(), f.time);
                assert_eq!(cols[2], format!("surface_{k:05}.obj"));
                assert!(cols[4].parse::<usize>().unwrap() > 1000, "{row}");
                let obj = std::fs::read_to_string(surfaces.join(cols[2])).unwrap();
                assert_eq!(
                    obj.lines()
                        .filter(|l| l.starts_with("f "))
                        .count()
                        .to_string(),
                    cols[4]
                );
            }
        }
        assert!(dir.join("walls.vtu").exists());
        assert_eq!(dir.join("bodies.pvd").exists(), name == "vtk2");
        if name == "vtk2" {
            let vtk = Vtk::import(dir.join("bodies_00000.vtu")).unwrap();
            let DataSet::UnstructuredGrid { pieces, .. } = vtk.data else {
                panic!("not an unstructured grid")
            };
            let Piece::Inline(piece) = &pieces[0] else {
                panic!("not inline")
            };
            assert!(piece.num_points() > 20, "the box's samples");
        }
    }
}
