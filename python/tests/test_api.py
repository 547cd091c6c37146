"""The Python API: scenes from files, dicts and builders agree; arrays have the documented
shapes and dtypes; setters and bodies behave; stepping honours Ctrl-C."""

import sys
import signal
import threading
import _thread

import numpy as np
import pytest

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    tomllib = pytest.importorskip("tomli")

import splashdown as sd


def built_hydrostatic() -> sd.Scene:
    """scenes/hydrostatic_2d.toml, written with the builder methods."""
    return (
        sd.Scene(dimension=2, spacing=0.01, name="hydrostatic_2d")
        .set(rest_density=1000.0, sound_speed=31.3, viscosity=0.1, gravity=[0.0, -9.81], gravity_ramp=0.3)
        .set(solver="wcsph", boundary="single", run={"end_time": 2.0})
        .set(dfsph={"eta": 0.001, "divergence_eta": 0.001})
        .add_fluid([0.0, 0.0], [0.5, 0.5])
        .add_container([0.0, 0.0], [0.5, 0.8])
    )


def test_load_from_dict_and_builder_give_the_same_simulation(scenes):
    loaded = sd.Scene.load(scenes / "hydrostatic_2d.toml")
    with open(scenes / "hydrostatic_2d.toml", "rb") as f:
        from_dict = sd.Scene.from_dict(tomllib.load(f) | {"name": "hydrostatic_2d"})
    built = built_hydrostatic()
    assert loaded == from_dict == built
    assert sd.Scene.from_json(loaded.to_json()) == loaded
    sims = [sd.Simulation(s) for s in (loaded, from_dict, built, scenes / "hydrostatic_2d.toml")]
    for sim in sims:
        sim.step(5)
    for sim in sims[1:]:
        # The same scene steps to the same state, bit for bit (the solver is deterministic).
        assert sim.fluid_count == sims[0].fluid_count == 2500
        assert sim.boundary_count == sims[0].boundary_count
        np.testing.assert_array_equal(sim.positions, sims[0].positions)
        np.testing.assert_array_equal(sim.pressures, sims[0].pressures)


@pytest.mark.parametrize("name, dim, precision", [("hydrostatic_2d", 2, "f64"), ("hydrostatic_2d", 2, "f32"), ("hydrostatic_3d", 3, "f64")])
def test_arrays_have_the_documented_shapes_and_dtypes(scenes, name, dim, precision):
    sim = sd.Simulation(sd.Scene.load(scenes / f"{name}.toml").set(precision=precision))
    sim.step()
    n = sim.fluid_count
    assert sim.dimension == dim
    for field in ("positions", "velocities"):
        a = getattr(sim, field)
        assert a.shape == (n, dim) and a.dtype == np.float64, field
    for field in ("densities", "pressures"):
        a = getattr(sim, field)
        assert a.shape == (n,) and a.dtype == np.float64, field
    assert sim.ids.shape == (n,) and sim.ids.dtype == np.uint32
    assert np.all(np.diff(sim.ids.astype(np.int64)) > 0)
    # Copies: changing one changes neither the simulation nor the next read.
    p = sim.positions
    p[:] = 0.0
    assert not np.all(sim.positions == 0.0)
    assert set(sim.stats) >= {"dt", "iterations", "fluid_fluid_pairs", "fluid_boundary_pairs", "max_density_error"}
    assert sim.summary()["fluid_particles"] == n


def test_rows_follow_particle_ids_across_reorderings(scenes):
    sim = sd.Simulation(scenes / "dam_break_2d.toml")
    before = sim.positions
    # 30 steps cross three Z-order reorderings (reorder_interval 10). Following ids, every
    # particle moves by less than a spacing per step times the steps (v dt < 0.4 d by the
    # CFL bound of eq. 30); storage-order rows would jump across the column.
    sim.step(30)
    d = sim.scene["spacing"]
    moved = np.linalg.norm(sim.positions - before, axis=1)
    assert moved.max() < 30 * 0.4 * d


def test_setters_copy_in_and_validate(scenes):
    sim = sd.Simulation(scenes / "hydrostatic_2d.toml")
    n = sim.fluid_count
    v = np.zeros((n, 2))
    v[:, 0] = 0.25
    sim.velocities = v
    np.testing.assert_array_equal(sim.velocities, v)
    sim.velocities = v.astype(np.float32).tolist()  # any array-like of numbers
    # Moving every particle up by half a spacing keeps the densities of the interior (the
    # lattice is unchanged there) and re-evaluates them at once.
    x = sim.positions
    rho = sim.densities
    sim.positions = x + [0.0, 0.005]
    np.testing.assert_allclose(sim.positions, x + [0.0, 0.005])
    assert not np.array_equal(sim.densities, rho)
    bad = x.copy()
    bad[7, 1] = np.nan
    with pytest.raises(ValueError, match=r"positions.*row 7 is not finite"):
        sim.positions = bad
    with pytest.raises(ValueError, match=rf"velocities: expected shape \({n}, 2\), got \(3, 2\)"):
        sim.velocities = np.zeros((3, 2))
    with pytest.raises(ValueError, match=r"positions: expected shape"):
        sim.positions = x.ravel()
    with pytest.raises(ValueError, match=r"velocities"):
        sim.velocities = [["a", "b"]] * n
    with pytest.raises(AttributeError):
        sim.densities = rho
    np.testing.assert_allclose(sim.positions, x + [0.0, 0.005])  # refused values left no trace


def box_scene(kind: str) -> sd.Scene:
    """A small tank with one body (a 0.1 m square) sitting in the water."""
    scene = (
        sd.Scene(dimension=2, spacing=0.02, sound_speed=20.0, name=f"{kind}_box")
        .add_fluid([0.0, 0.0], [0.6, 0.3])
        .add_container([0.0, 0.0], [0.6, 0.6])
    )
    keys = {"kind": kind, "half_extents": [0.05, 0.05], "carve": True, "name": "box"}
    if kind == "kinematic":
        keys["linear_velocity"] = [0.0, 0.0]
    return scene.add_body("cuboid", [0.3, 0.2], **keys)


def test_bodies_report_pose_velocity_and_fluid_load():
    sim = sd.Simulation(box_scene("dynamic"))
    b = sim.bodies[0]
    assert b["kind"] == "dynamic" and b["name"] == "box"
    for key, length in [("position", 2), ("rotation", 1), ("linear_velocity", 2), ("angular_velocity", 1), ("force", 2), ("torque", 1)]:
        assert b[key].shape == (length,) and b[key].dtype == np.float64, key
    # Newton for the body, from what Python reads: with no contact (the box is far from
    # the walls) its velocity changes by the impulse of the reported fluid force plus
    # gravity, step by step: m dv = (F + m g) dt, I dw = tau dt (eq. 25 handed to rapier).
    m = 1000.0 * 0.1 * 0.1  # density x area (per unit depth)
    inertia = m * (0.1**2 + 0.1**2) / 12.0
    g = np.array([0.0, -9.81])
    v0, w0 = b["linear_velocity"], b["angular_velocity"]
    dv, dw = np.zeros(2), np.zeros(1)
    for _ in range(200):
        dt = sim.step()["dt"]
        b = sim.body("box")
        dv += (b["force"] / m + g) * dt
        dw += b["torque"] / inertia * dt
    # rapier integrates in f32: each of the 200 steps rounds v at about 1e-7 relative to
    # |v| (0.14 m/s here), so 1e-6 m/s bounds the sum; the fluid force itself is ~10 N.
    np.testing.assert_allclose(b["linear_velocity"] - v0, dv, rtol=0, atol=1e-6)
    np.testing.assert_allclose(b["angular_velocity"] - w0, dw, rtol=0, atol=1e-5)
    assert abs(dv[1]) > 1e-2  # the load did something measurable
    same = sim.body("box")
    assert same.keys() == b.keys() and all(np.array_equal(same[k], b[k]) for k in b)
    with pytest.raises(KeyError, match="no body named `lid`"):
        sim.body("lid")
    with pytest.raises(ValueError, match="only a kinematic body"):
        sim.set_body_motion("box", [0.1, 0.0])


def test_kinematic_motion_is_prescribed_from_python():
    sim = sd.Simulation(box_scene("kinematic"))
    sim.set_body_motion("box", [0.2, 0.0], 0.0)
    sim.run(time=0.05)
    b = sim.body("box")
    # x = x0 + v t, up to the last step's overshoot of the end time (dt <= max_dt 5 ms).
    assert abs(b["position"][0] - (0.3 + 0.2 * sim.time)) < 1e-5
    np.testing.assert_allclose(b["linear_velocity"], [0.2, 0.0], atol=1e-6)
    with pytest.raises(ValueError, match="linear_velocity: expected 2 values, got 3"):
        sim.set_body_motion("box", [0.2, 0.0, 0.0])
    with pytest.raises(ValueError, match="angular_velocity: NaN is not finite"):
        sim.set_body_motion("box", [0.2, 0.0], float("nan"))


def test_ctrl_c_stops_a_long_run_between_steps(scenes):
    sim = sd.Simulation(scenes / "hydrostatic_2d.toml")
    # A process started in the background by a shell without job control inherits SIGINT
    # ignored, and Python then installs no handler: interrupt_main would do nothing and the
    # run below would never end. Python's own handler is installed for the test.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.3, _thread.interrupt_main)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            sim.run(steps=10**9)
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    steps = sim.steps
    assert 0 < steps < 10**9
    sim.step()  # the state between steps is intact
    assert sim.steps == steps + 1
