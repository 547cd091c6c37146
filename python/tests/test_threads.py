"""One Simulation used from several Python threads: steps are serialised by the
simulation's lock (the GIL is released while stepping), nothing deadlocks, every array read
is one whole state, and the results equal a serial run's bit for bit."""

import threading

import numpy as np

import splashdown as sd

SCENE = {
    "dimension": 2,
    "spacing": 0.02,
    "sound_speed": 20.0,
    "fluid": [{"min": [0.0, 0.0], "max": [0.2, 0.3]}],
    "container": [{"min": [0.0, 0.0], "max": [0.4, 0.4]}],
}
STEPS = 60


def serial_states():
    sim = sd.Simulation(SCENE)
    states = [sim.positions]
    for _ in range(STEPS):
        sim.step()
        states.append(sim.positions)
    return states


def run_threads(*targets):
    threads = [threading.Thread(target=t) for t in targets]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=120)
    assert not any(t.is_alive() for t in threads), "a thread hangs"


def is_one_of(x, states):
    return any(np.array_equal(x, s) for s in states)


def test_two_threads_stepping_one_simulation_equal_a_serial_run():
    states = serial_states()
    sim = sd.Simulation(SCENE)
    errors = []

    def stepper():
        try:
            for _ in range(STEPS // 2):
                sim.step()
        except Exception as e:  # noqa: BLE001 - reported below
            errors.append(e)

    run_threads(stepper, stepper)
    assert not errors, errors
    assert sim.steps == STEPS
    np.testing.assert_array_equal(sim.positions, states[-1])


def test_reads_while_stepping_see_whole_states():
    states = serial_states()
    sim = sd.Simulation(SCENE)
    seen = []
    started, done = threading.Event(), threading.Event()

    def stepper():
        started.wait(30)
        for _ in range(STEPS):
            sim.step()
        done.set()

    def reader():
        while True:
            seen.append((sim.positions, sim.velocities.shape))
            started.set()
            if done.is_set():
                break

    run_threads(stepper, reader)
    assert len(seen) >= 2
    torn = [k for k, (x, _) in enumerate(seen) if not is_one_of(x, states)]
    assert not torn, f"{len(torn)} of {len(seen)} reads match no state of the serial run"
    np.testing.assert_array_equal(sim.positions, states[-1])


def test_recording_while_another_thread_steps(tmp_path):
    states = serial_states()
    sim = sd.Simulation(SCENE)
    path = tmp_path / "threads.mcap"
    started = threading.Event()

    def stepper():
        started.wait(30)
        for _ in range(STEPS):
            sim.step()

    def recorder():
        sim.record(path, every=1e-6, compression="none")
        started.set()
        while sim.steps < STEPS // 2:
            sim.dimension  # takes the lock between steps
        sim.stop_recording()

    run_threads(stepper, recorder)
    log = sd.read_log(path)
    assert len(log.frames) >= 2
    # A checkpoint makes the next step rebuild its neighbour lists (so that a resumed run
    # continues bitwise); that reorders sums, so a recorded run follows the serial one to
    # round-off, not bitwise: 1e-12 m after 60 steps at a spacing of 0.02 m.
    for frame in log.frames:
        assert any(np.allclose(frame.positions, s, rtol=0, atol=1e-12) for s in states)
    np.testing.assert_allclose(sim.positions, states[-1], rtol=0, atol=1e-12)
