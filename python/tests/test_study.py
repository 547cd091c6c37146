"""The runtime-vs-error study through an executor: the same rows from a real Dask cluster
(two worker processes on loopback) as from the local pool, in the CSV's order, with the
scores the Rust study gives."""

import csv
import json

import pytest

from splashdown import study


def physics(row):
    """A row without the columns that time the machine."""
    return {k: v for k, v in row.items() if k not in study.TIMING_COLUMNS}


def one_per_case(scenes):
    """The first quick-mode run of every case (the whole quick study is a Rust test)."""
    seen, out = set(), []
    for t in study.tasks("quick", scenes):
        case = json.loads(t)["case"]
        if case not in seen:
            seen.add(case)
            out.append(t)
    return out


def test_the_study_on_a_dask_cluster_equals_the_local_run(scenes, tmp_path):
    distributed = pytest.importorskip("distributed")
    todo = one_per_case(scenes)
    assert len(todo) == 7
    local = study.run(only=todo, workers=1, csv=tmp_path / "local.csv")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None,
        env={"RAYON_NUM_THREADS": "1"},
    ) as cluster, distributed.Client(cluster) as client:
        remote = study.run(only=todo, executor=client.get_executor(), csv=tmp_path / "remote.csv")
    assert [physics(r) for r in remote] == [physics(r) for r in local]
    # Every case scored: a finite error, no failure, in task order.
    assert [r["scene"] for r in local] == [json.loads(t)["case"] for t in todo]
    assert all(not r["failure"] and r["error"] is not None and r["error"] >= 0 for r in local), local
    # The CSVs agree but for the timing columns.
    def table(path):
        with open(path) as f:
            return [{k: v for k, v in r.items() if k not in ("wall_time_s", "pareto")} for r in csv.DictReader(f)]
    assert table(tmp_path / "remote.csv") == table(tmp_path / "local.csv")


def test_bad_study_input():
    with pytest.raises(ValueError, match="mode: `medium`"):
        study.tasks("medium")
    with pytest.raises(OSError, match="nowhere"):
        study.tasks("quick", "nowhere")
    with pytest.raises(ValueError, match="task"):
        study.run_one("{}")
