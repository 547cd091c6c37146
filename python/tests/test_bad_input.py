"""Bad input raises a Python exception whose message names the key or the value."""

import numpy as np
import pytest

import splashdown as sd


def base(**keys):
    scene = {"dimension": 2, "spacing": 0.02, "fluid": [{"min": [0.0, 0.0], "max": [0.2, 0.2]}], "container": [{"min": [0.0, 0.0], "max": [0.4, 0.4]}]}
    scene.update(keys)
    return scene


@pytest.mark.parametrize(
    "keys, message",
    [
        ({"bogus": 1}, r"unknown field `bogus`"),
        ({"spacing": "fine"}, r"invalid type: string \"fine\""),
        ({"spacing": 0.0}, r"`spacing` = 0: must be finite and > 0"),
        ({"rest_density": -1000.0}, r"`rest_density` = -1000"),
        ({"sound_speed": float("nan")}, r"key `sound_speed`: nan is not finite"),
        ({"viscosity": -0.1}, r"`viscosity` = -0.1"),
        ({"time_step": {"cfl": 1.0}}, r"`time_step.cfl` = 1: must lie in \(0, 1\)"),
        ({"solver": "pcisph", "pcisph": {"eta": 0.0}}, r"`pcisph.eta` = 0"),
        ({"solver": "sph"}, r"key `solver`: unknown variant `sph`, expected one of `wcsph`"),
        ({"boundary": "double"}, r"key `boundary`: unknown variant `double`, expected one of `single`"),
        ({"dimension": 4}, r"key `dimension`: 4 is not 2 or 3"),
        ({"fluid": []}, r"key `fluid`: no fluid block"),
        ({"fluid": [{"min": [0.0, 0.0, 0.0], "max": [0.2, 0.2]}]}, r"key `fluid\[0\].min`: expected 2 components, got 3"),
        ({"body": [{"shape": "ball", "position": [0.1, 0.1]}]}, r"key `body\[0\].radius`"),
        ({"body": [{"shape": "blob", "radius": 0.05, "position": [0.1, 0.1]}]}, r"`blob`"),
    ],
)
def test_bad_scene_values_are_named(keys, message):
    with pytest.raises(ValueError, match=message):
        sd.Simulation(sd.Scene.from_dict(base(**keys)) if "body" not in keys else base(**keys))


def test_fluid_inside_a_body_without_carve_is_refused():
    scene = base(body=[{"name": "rock", "shape": "ball", "radius": 0.05, "position": [0.1, 0.1]}])
    with pytest.raises(ValueError, match="rock"):
        sd.Simulation(scene)


def test_files_and_types():
    with pytest.raises(OSError, match="nowhere.toml"):
        sd.Scene.load("nowhere.toml")
    with pytest.raises(OSError, match="nowhere.toml"):
        sd.Simulation("nowhere.toml")
    with pytest.raises(TypeError, match="dict of scene keys"):
        sd.Scene.from_dict([1, 2])
    with pytest.raises(TypeError, match="expected a Scene"):
        sd.Simulation(42)


def test_malformed_scene_file(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("dimension = 2\nspacing = [\n")
    with pytest.raises(ValueError, match="bad.toml"):
        sd.Scene.load(bad)


def test_numpy_values_are_scene_values():
    scene = sd.Scene.from_dict(base(spacing=np.float64(0.02), gravity=np.array([0.0, -9.81])))
    assert scene["gravity"] == [0.0, -9.81]


def test_a_scene_beyond_the_memory_limit_is_refused_with_an_estimate():
    scene = base(memory_limit_mib=1, fluid=[{"min": [0.0, 0.0], "max": [20.0, 20.0]}], container=[{"min": [0.0, 0.0], "max": [20.0, 20.0]}])
    with pytest.raises(ValueError, match=r"needs about \d+ MiB .* more than the 1 MiB"):
        sd.Simulation(scene)


def test_positions_near_1e300_step_without_harm():
    # A domain without containers: nothing bounds the positions a user may set.
    scene = {"dimension": 3, "spacing": 0.1, "gravity": [0.0, 0.0, 0.0], "fluid": [{"min": [0.0, 0.0, 0.0], "max": [0.5, 0.5, 0.5]}]}
    sim = sd.Simulation(scene)
    before = sim.densities
    x = sim.positions
    x[0] = [-1e300, 1e300, 0.0]
    sim.positions = x
    sim.step()
    assert np.isfinite(sim.positions).all()
    assert sim.densities[0] < before[0]  # alone out there
    np.testing.assert_allclose(sim.densities[1:].mean(), before[1:].mean(), rtol=0.05)


def test_damaged_checkpoints_raise(tmp_path):
    log = tmp_path / "run.mcap"
    sim = sd.Simulation(base())
    sim.record(log, compression="none")
    sim.step(3)
    sim.stop_recording()
    data = bytearray(log.read_bytes())
    # Overwrite the checkpoint's header counts: the log is no longer a consistent run.
    at = data.rfind(b'"fluid":')
    assert at > 0
    data[at + 8 : at + 9] = b"9"
    broken = tmp_path / "broken.mcap"
    broken.write_bytes(bytes(data))
    with pytest.raises(ValueError, match=r"cannot resume: checkpoint holds \d+ bytes of arrays"):
        sd.Simulation.resume(broken)
