"""The runtime-vs-error study through any :class:`concurrent.futures.Executor`: each
validation scene at several resolutions, across solvers, boundary models and precisions,
timed and scored against its exact solution or experiment (the Rust crate ``sph-study``
scores every run; this module only distributes them).

>>> from splashdown import study
>>> rows = study.run("quick", scenes_dir="scenes", csv="study.csv")      # doctest: +SKIP

On a Dask cluster: ``study.run("full", executor=distributed.Client(address).get_executor())``,
or ``python -m splashdown study --mode full --scheduler ADDRESS --csv study.csv``. The local
pool's workers step on one thread each, so a row's wall time is one core's; the Pareto
marks compare rows of one run only.
"""

from __future__ import annotations

import concurrent.futures as cf
import json
import os
from typing import Any, Dict, List, Optional

from . import _native
from .sweep import local_pool

__all__ = ["tasks", "run", "run_one", "TIMING_COLUMNS"]

#: Row keys that measure the machine (and the Pareto marks computed from them).
TIMING_COLUMNS = ("wall_time_s", "pareto")


def tasks(mode: str = "quick", scenes_dir: "os.PathLike[str] | str" = "scenes") -> List[str]:
    """The study's runs in `mode` (``"quick"``: seconds, ``"full"``: the study of
    ``benches/results/``), as JSON task texts in the CSV's order; the scene files are read
    here, so workers need no access to them."""
    return _native.study_tasks(mode, os.fspath(scenes_dir))


def run_one(task: str) -> str:
    """Runs one task (in whatever process calls it) and returns its scored row as JSON."""
    return _native.study_run(task)


def run(
    mode: str = "quick",
    scenes_dir: "os.PathLike[str] | str" = "scenes",
    executor: Optional[cf.Executor] = None,
    workers: Optional[int] = None,
    csv: "Optional[os.PathLike[str] | str]" = None,
    only: Optional[List[str]] = None,
) -> List[Dict[str, Any]]:
    """Runs the study's tasks (or the tasks `only`), each in a worker of `executor`
    (default: a local pool of `workers` processes, one per core), and returns the rows in
    the CSV's order with their Pareto marks, writing the CSV to `csv` if given. A run that
    fails is its row's ``failure``; a worker lost is that row's ``failure`` too."""
    todo = list(only) if only is not None else tasks(mode, scenes_dir)
    own = executor is None
    if own:
        executor = local_pool(workers or os.cpu_count() or 1)
    try:
        futures = [executor.submit(run_one, t) for t in todo]
        rows = []
        for task, future in zip(todo, futures):
            try:
                rows.append(future.result())
            except Exception as e:  # noqa: BLE001 - a worker lost fails that row only
                rows.append(_native.study_failed(task, f"{type(e).__name__}: {e}"))
    finally:
        if own:
            executor.shutdown()
    marked = _native.study_finish(rows, None if csv is None else os.fspath(csv))
    return [json.loads(r) for r in marked]


def main(argv: Optional[List[str]] = None) -> int:
    """``python -m splashdown study [--mode quick|full] [--scenes DIR] [--scheduler ADDRESS]
    [--workers N] [--csv FILE]``: the study, its CSV to FILE (default ``study.csv``)."""
    import argparse
    import sys
    import time

    parser = argparse.ArgumentParser(prog="python -m splashdown study")
    parser.add_argument("--mode", choices=["quick", "full"], default="quick")
    parser.add_argument("--scenes", default="scenes", help="the scene files (default: ./scenes)")
    parser.add_argument("--scheduler", help="a Dask scheduler's address (default: a local process pool)")
    parser.add_argument("--workers", type=int, help="local worker processes (default: one per core)")
    parser.add_argument("--csv", default="study.csv", help="CSV file (default: study.csv)")
    args = parser.parse_args(argv)
    client = None
    executor: Optional[cf.Executor] = None
    if args.scheduler:
        from distributed import Client

        client = Client(args.scheduler)
        executor = client.get_executor()
    started = time.perf_counter()
    try:
        rows = run(args.mode, args.scenes, executor=executor, workers=args.workers, csv=args.csv)
    except (OSError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    finally:
        if client is not None:
            client.close()
    failed = sum(1 for r in rows if r["failure"])
    print(f"{len(rows)} runs ({failed} failed) in {time.perf_counter() - started:.1f} s -> {args.csv}", file=sys.stderr)
    return 0
