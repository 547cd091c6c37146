"""Logs recorded from Python read back with the `mcap` package and with `read_log`, and a
resumed simulation continues the logged run bit for bit."""

import json

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

import splashdown as sd


def record_dam_break(scenes, path, steps):
    sim = sd.Simulation(scenes / "dam_break_2d.toml")
    sim.record(path, every=0.002, checkpoint_every=0.004)
    sim.step(steps)
    sim.stop_recording()
    return sim


def test_a_log_from_python_reads_back_with_mcap_and_read_log(scenes, tmp_path):
    path = tmp_path / "dam.mcap"
    sim = record_dam_break(scenes, path, 60)
    assert not sim.recording

    clouds, stats = [], []
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, message, proto in reader.iter_decoded_messages(topics=["/fluid/particles"]):
            assert schema.name == "foxglove.PointCloud"
            clouds.append((message.log_time, proto))
        for _, _, message in reader.iter_messages(topics=["/stats"]):
            stats.append(json.loads(message.data))
        meta = {m.name: m.metadata for m in reader.iter_metadata()}
    assert json.loads(meta["splashdown"]["scene"])["name"] == "dam_break_2d"
    assert len(stats) == 60 and stats[-1]["step"] == 59

    log = sd.read_log(path)
    assert log.scene["name"] == "dam_break_2d"
    assert len(log.frames) == len(clouds) >= 3
    last_time, last_cloud = clouds[-1]
    frame = log.frames[-1]
    assert frame.time == pytest.approx(sim.time) and last_time == round(sim.time * 1e9)
    n = sim.fluid_count
    assert frame.positions.shape == (n, 2) and frame.velocities.shape == (n, 2)
    assert frame.densities.shape == (n,) and frame.pressures.shape == (n,)
    # The point cloud decoded by the mcap package holds the same numbers: f64 columns and
    # a u32 particle id (foxglove NumericType 8 and 5), rows in storage order.
    kinds = {8: "<f8", 5: "<u4"}
    dtype = np.dtype({"names": [f.name for f in last_cloud.fields], "formats": [kinds[f.type] for f in last_cloud.fields],
                      "offsets": [f.offset for f in last_cloud.fields], "itemsize": last_cloud.point_stride})
    raw = np.frombuffer(last_cloud.data, dtype=dtype)
    order = np.argsort(raw["id"])
    np.testing.assert_array_equal(raw["id"][order], frame.ids)
    np.testing.assert_array_equal(np.column_stack([raw["x"], raw["y"]])[order], frame.positions)
    # read_log's rows follow particle ids, as the live arrays do.
    np.testing.assert_array_equal(frame.ids, sim.ids)
    np.testing.assert_array_equal(frame.positions, sim.positions)
    np.testing.assert_array_equal(frame.pressures, sim.pressures)
    assert [s["step"] for s in log.stats] == list(range(60))


def test_resume_continues_a_logged_run_bit_for_bit(scenes, tmp_path):
    path = tmp_path / "first.mcap"
    # The recorded run goes on after its log closes. A checkpoint makes the next step
    # rebuild its neighbour lists, as a resumed run does, so the two agree bit for bit
    # (a run never checkpointed differs from them at round-off, 1e-14 relative).
    straight = record_dam_break(scenes, path, 40)  # last checkpoint at the final step, 40
    straight.step(30)
    resumed = sd.Simulation.resume(path)
    assert resumed.steps == 40
    resumed.step(30)
    assert resumed.time == straight.time
    np.testing.assert_array_equal(resumed.positions, straight.positions)
    np.testing.assert_array_equal(resumed.velocities, straight.velocities)


def test_bad_log_input_raises(scenes, tmp_path):
    with pytest.raises(OSError, match="missing.mcap"):
        sd.read_log(tmp_path / "missing.mcap")
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"not an mcap file at all")
    with pytest.raises(ValueError, match="not a readable MCAP file"):
        sd.read_log(junk)
    with pytest.raises(ValueError, match="not a readable MCAP file"):
        sd.Simulation.resume(junk)
    sim = sd.Simulation(scenes / "hydrostatic_2d.toml")
    with pytest.raises(ValueError, match=r"output.frame_interval.*-1"):
        sim.record(tmp_path / "x.mcap", every=-1.0)
    with pytest.raises(ValueError, match=r"output.compression.*`gzip`"):
        sim.record(tmp_path / "x.mcap", compression="gzip")
    with pytest.raises(OSError, match="no_such_dir"):
        sim.record(tmp_path / "no_such_dir" / "x.mcap")
    assert not sim.recording


def test_a_blow_up_raises_and_keeps_the_log(scenes, tmp_path):
    # The guard set at 0.5% compression stops the hydrostatic tank as gravity loads it (the
    # Rust stability test pins the step); the log holds every frame before it.
    scene = sd.Scene.load(scenes / "hydrostatic_2d.toml").set(density_error_limit=0.005)
    sim = sd.Simulation(scene)
    path = tmp_path / "stopped.mcap"
    sim.record(path, every=0.01)
    with pytest.raises(RuntimeError, match=r"density error 0\.005\d+ of fluid particle \d+ at step \d+ exceeds the limit 0\.005"):
        sim.run(time=1.0)
    assert not sim.recording
    log = sd.read_log(path)
    assert len(log.frames) >= 2 and log.frames[-1].time <= sim.time
    assert len(log.stats) == sim.steps


def test_energy_from_nowhere_raises(scenes):
    # paper_tank under DFSPH's mean norm alone (its [dfsph] table replaced, the bound on the
    # largest compression gone) blows up from 0.054 s, the fluid rows under its resting
    # boxes pinched unseen by the mean, with every particle below the density guard's
    # limit; the energy guard stops it (tests/suite/energy.rs pins the step).
    scene = sd.Scene.load(scenes / "paper_tank.toml").set(solver="dfsph", dfsph={"eta": 0.01})
    sim = sd.Simulation(scene)
    with pytest.raises(RuntimeError, match=r"mechanical energy reached .* more than twice"):
        sim.run(time=0.1)
    assert 0.05 < sim.time < 0.1


def test_vtk_export_reads_back_with_meshio(scenes, tmp_path):
    """`export_vtk` on a short 2D run with a body: every frame's `.vtu` read by meshio holds
    the log frame's particles (positions with z = 0, velocity, density, pressure, matched by
    id) as vertex cells; `fluid.pvd` lists every frame with its time; the walls are the
    container's four edges as line cells."""
    import xml.etree.ElementTree as ET

    import meshio

    scene = sd.Scene.load(scenes / "hydrostatic_2d.toml").add_body(
        "cuboid", [0.25, 0.65], half_extents=[0.04, 0.04], density=500.0
    )
    sim = sd.Simulation(scene)
    log_path = tmp_path / "run.mcap"
    sim.record(log_path, every=1e-3)
    sim.step(12)
    sim.stop_recording()
    out = sd.export_vtk(log_path, tmp_path / "vtk")
    log = sd.read_log(log_path)
    assert out["frames"] == len(log.frames) >= 3
    assert out["bodies"] is not None and out["walls"] is not None
    entries = ET.parse(out["fluid"]).getroot().findall("./Collection/DataSet")
    assert [float(e.get("timestep")) for e in entries] == [f.time for f in log.frames]
    for entry, frame in zip(entries, log.frames):
        mesh = meshio.read(tmp_path / "vtk" / entry.get("file"))
        n = len(frame.ids)
        assert [(c.type, len(c.data)) for c in mesh.cells] == [("vertex", n)]
        def scalar(name):  # one-component arrays come back as (n, 1)
            return mesh.point_data[name].reshape(-1)

        order = np.argsort(scalar("id"), kind="stable")
        assert np.array_equal(scalar("id")[order], frame.ids)
        assert np.array_equal(mesh.points[order, :2], frame.positions)
        assert np.all(mesh.points[:, 2] == 0.0)
        assert np.array_equal(mesh.point_data["velocity"][order, :2], frame.velocities)
        assert np.array_equal(scalar("density")[order], frame.densities)
        assert np.array_equal(scalar("pressure")[order], frame.pressures)
    walls = meshio.read(out["walls"])
    assert [(c.type, len(c.data)) for c in walls.cells] == [("line", 4)]
    bodies = meshio.read(tmp_path / "vtk" / "bodies_00000.vtu")
    assert len(bodies.points) > 20  # the box's boundary samples


def test_reconstruct_surface_of_a_live_simulation(scenes, tmp_path):
    """`reconstruct_surface` on the 3D tank's particles (at rest, a 17-spacing cube): a
    closed mesh (every edge in two triangles, counted here) whose enclosed volume is within
    3% of N d^3 (the face offset argued in tests/suite/surface.rs), written as PLY and read
    back by meshio with the same vertices and triangles; bad shapes and settings raise
    ValueError naming them."""
    import meshio

    sim = sd.Simulation(sd.Scene.load(scenes / "hydrostatic_3d.toml"))
    d = 0.015
    vertices, triangles = sd.reconstruct_surface(sim.positions, d, path=tmp_path / "tank.ply")
    assert vertices.shape[1] == 3 and triangles.shape[1] == 3 and len(triangles) > 1000
    edges = np.sort(np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    assert np.all(counts == 2)
    a, b, c = (vertices[triangles[:, k]] for k in range(3))
    volume = np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0
    assert abs(volume / (len(sim.positions) * d**3) - 1.0) < 0.03
    mesh = meshio.read(tmp_path / "tank.ply")
    assert np.allclose(mesh.points, vertices, atol=1e-6)  # PLY stores float32
    assert np.array_equal(mesh.cells_dict["triangle"], triangles)
    with pytest.raises(ValueError, match="3D positions"):
        sd.reconstruct_surface(np.zeros((4, 2)), d)
    with pytest.raises(ValueError, match="iso_level"):
        sd.reconstruct_surface(sim.positions, d, iso_level=1.2)
    with pytest.raises(ValueError, match="mesh format"):
        sd.reconstruct_surface(sim.positions, d, path=tmp_path / "x.stl", format="stl")
