"""Sweeps through a real Dask cluster (a LocalCluster of two worker processes on loopback)
and through the default local pool: results in task order, equal to the same tasks run
serially, a failing task coming back as its error, and a repeated sweep rerunning nothing."""

import json
import subprocess
import sys

import pytest

import splashdown as sd
from splashdown.sweep import TIMING_KEYS, _payload, run_task

TANK = {
    "dimension": 2,
    "spacing": 0.02,
    "sound_speed": 20.0,
    "fluid": [{"min": [0.0, 0.0], "max": [0.2, 0.2]}],
    "container": [{"min": [0.0, 0.0], "max": [0.4, 0.4]}],
}


def tasks():
    return [
        {"scene": TANK, "steps": 20},
        {"scene": TANK, "steps": 20, "set": {"solver": "pcisph", "pcisph.eta": 0.005}},
        {"scene": TANK, "steps": 20, "set": {"spacing": -1.0}},  # fails: a bad spacing
        {"scene": TANK, "time": 0.01, "set": {"spacing": 0.01}},
    ]


def physics(summary):
    """A summary without the keys that time the machine."""
    return {k: v for k, v in summary.items() if k not in TIMING_KEYS}


def serial(ts):
    # One rayon thread, as the sweep's workers use (sums in the same order).
    code = (
        "import json, sys; from splashdown.sweep import _payload, run_task; "
        "print(json.dumps([run_task(_payload(t)) for t in json.loads(sys.stdin.read())]))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], input=json.dumps(ts), capture_output=True, text=True, check=True,
        env={**__import__("os").environ, "RAYON_NUM_THREADS": "1"},
    )
    return json.loads(out.stdout)


def check(results, expected):
    assert len(results) == len(expected)
    for k, (r, e) in enumerate(zip(results, expected)):
        if e["error"]:
            assert r["summary"] is None and "spacing" in r["error"], r
        else:
            assert r["error"] is None, r
            assert physics(r["summary"]) == physics(e["summary"]), k


def test_a_sweep_on_a_dask_cluster_equals_the_serial_run(tmp_path):
    distributed = pytest.importorskip("distributed")
    expected = serial(tasks())
    assert expected[2]["error"] and not expected[0]["error"]
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None,
        env={"RAYON_NUM_THREADS": "1"},
    ) as cluster, distributed.Client(cluster) as client:
        results = sd.sweep(tasks(), executor=client.get_executor(), out_dir=tmp_path, progress=False)
        check(results, expected)
        # One log per task that built (the bad spacing is refused before a log opens),
        # named by its content hash, with its result beside it.
        assert len(list(tmp_path.glob("*.mcap"))) == 3 and len(list(tmp_path.glob("*.json"))) == 4
        again = sd.sweep(tasks(), executor=client.get_executor(), out_dir=tmp_path, progress=False)
    assert all(r["cached"] for r in again) and not any(r["cached"] for r in results)
    check(again, expected)
    for log in tmp_path.glob("*.mcap"):
        assert sd.read_log(log).frames


def test_the_default_local_pool_and_bad_tasks():
    results = sd.sweep(tasks()[:3] + [{"steps": 3}], progress=False)
    expected = serial(tasks()[:3])
    check(results[:3], expected)
    assert results[3]["summary"] is None and "scene" in results[3]["error"]


def _grid_csv(tmp_path, launcher):
    scene = tmp_path / "tank.toml"
    scene.write_text(
        "dimension = 2\nspacing = 0.02\nsound_speed = 20.0\n[[fluid]]\nmin = [0.0, 0.0]\nmax = [0.2, 0.2]\n"
        "[[container]]\nmin = [0.0, 0.0]\nmax = [0.4, 0.4]\n"
    )
    spec = tmp_path / "spec.toml"
    spec.write_text('scene = "tank.toml"\nsteps = 5\n[grid]\nsolver = ["wcsph", "pcisph"]\nspacing = [0.02, 0.04]\n')
    csv_file = tmp_path / f"{len(launcher)}.csv"
    out = subprocess.run(
        launcher + ["sweep", str(spec), "--workers", "2", "--csv", str(csv_file)], capture_output=True, text=True
    )
    assert out.returncode == 0, out.stderr
    return csv_file.read_text().strip().splitlines()


def _without_timings(rows):
    header = rows[0].split(",")
    keep = [i for i, k in enumerate(header) if k not in TIMING_KEYS]
    return [[r.split(",")[i] for i in keep] for r in rows]


def test_the_command_line_grid(tmp_path):
    rows = _grid_csv(tmp_path, [sys.executable, "-m", "splashdown"])
    assert rows[0].startswith("solver,spacing,error,")
    assert len(rows) == 5
    assert all(r.split(",")[2] == "" for r in rows[1:]), rows  # no task failed


def test_the_rust_command_line_runs_the_same_grid(tmp_path):
    """`splashdown sweep` (the Rust binary, `SPLASHDOWN_CLI`, run with this interpreter as
    `SPLASHDOWN_PYTHON`) gives the rows of `python -m splashdown sweep`. python/test_wheel.sh
    sets both; elsewhere the binary is not known and the test says so."""
    import os

    cli = os.environ.get("SPLASHDOWN_CLI")
    if not cli:
        pytest.skip("SPLASHDOWN_CLI (the Rust `splashdown` binary) is not set")
    os.environ["SPLASHDOWN_PYTHON"] = sys.executable
    rust = _grid_csv(tmp_path, [cli])
    python = _grid_csv(tmp_path, [sys.executable, "-m", "splashdown"])
    assert _without_timings(rust) == _without_timings(python)
