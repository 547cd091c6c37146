"""Many runs through any :class:`concurrent.futures.Executor`: parameter sweeps,
resolution studies, training data.

A task is a dict: ``scene`` (a path, a dict of scene keys or a :class:`splashdown.Scene`),
``steps`` or ``time``, and optionally ``set`` (scene-key overrides; dotted keys reach into
tables, e.g. ``{"spacing": 0.005, "pcisph.eta": 0.001}``). The local pool's workers step
on one thread each (``RAYON_NUM_THREADS=1``), so that parallel tasks do not oversubscribe
the cores; on a cluster, set ``RAYON_NUM_THREADS`` in the workers' environment.

>>> import splashdown as sd
>>> results = sd.sweep([{"scene": "scenes/dam_break_2d.toml", "time": 0.05,
...                      "set": {"spacing": s}} for s in (0.01, 0.005)])   # doctest: +SKIP
>>> [r["summary"]["steps"] for r in results]                                # doctest: +SKIP

On a Dask cluster: ``sweep(tasks, executor=distributed.Client(address).get_executor())``.
``python -m splashdown sweep SPEC.toml [--scheduler ADDRESS] [--workers N] [--out DIR]``
runs a grid over scene keys from the command line and writes one CSV row per task.
"""

from __future__ import annotations

import concurrent.futures as cf
import copy
import csv
import hashlib
import json
import multiprocessing
import os
from pathlib import Path
from typing import Any, Dict, Iterable, List, Optional

__all__ = ["sweep", "task_key", "run_task", "local_pool"]

#: Summary keys that measure the machine rather than the run (they differ between
#: otherwise identical runs).
TIMING_KEYS = ("wall_time_s", "ns_per_particle_step", "wall_time_per_sim_second")


def _scene_keys(scene: Any) -> Dict[str, Any]:
    """The scene of a task as a dict of scene keys (files are read here, in the caller's
    process, so that workers need no access to them)."""
    from . import Scene

    if isinstance(scene, Scene):
        return scene.to_dict()
    if isinstance(scene, dict):
        return Scene.from_dict(scene).to_dict()
    if isinstance(scene, (str, os.PathLike)):
        return Scene.load(scene).to_dict()
    raise TypeError(f"a task's scene is a path, a dict of scene keys or a Scene, not {type(scene).__name__}")


def _apply(keys: Dict[str, Any], overrides: Dict[str, Any]) -> Dict[str, Any]:
    """`keys` with `overrides` set; `a.b` sets key `b` of table `a`."""
    out = copy.deepcopy(keys)
    for name, value in overrides.items():
        parts = str(name).split(".")
        table = out
        for p in parts[:-1]:
            table = table.setdefault(p, {})
            if not isinstance(table, dict):
                raise ValueError(f"override `{name}`: `{p}` is not a table")
        table[parts[-1]] = value
    return out


def _payload(task: Dict[str, Any]) -> Dict[str, Any]:
    """A task resolved to plain data: the scene with its overrides applied, the span."""
    if not isinstance(task, dict) or "scene" not in task:
        raise TypeError("a task is a dict with a `scene` (and `steps` or `time`)")
    unknown = set(task) - {"scene", "steps", "time", "set"}
    if unknown:
        raise ValueError(f"unknown task keys {sorted(unknown)} (scene, steps, time, set)")
    keys = _apply(_scene_keys(task["scene"]), task.get("set") or {})
    return {"scene": keys, "steps": task.get("steps"), "time": task.get("time")}


def task_key(payload: Dict[str, Any]) -> str:
    """The content hash naming a task's log and result: its scene and span."""
    text = json.dumps(payload, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def run_task(payload: Dict[str, Any], out_dir: Optional[str] = None) -> Dict[str, Any]:
    """Runs one resolved task (in whatever process calls it) and returns
    ``{"summary": dict or None, "error": None or str}``; with `out_dir`, writes the run's
    MCAP log and this result there, named by :func:`task_key`."""
    from . import Scene, Simulation

    key = task_key(payload)
    result: Dict[str, Any] = {"summary": None, "error": None}
    try:
        sim = Simulation(Scene.from_dict(payload["scene"]))
        if out_dir is not None:
            sim.record(os.path.join(out_dir, f"{key}.mcap"))
        result["summary"] = sim.run(time=payload.get("time"), steps=payload.get("steps"))
        sim.stop_recording()
    except Exception as e:  # noqa: BLE001 - a failing task is that task's result
        result["error"] = f"{type(e).__name__}: {e}"
    if out_dir is not None:
        path = os.path.join(out_dir, f"{key}.json")
        with open(path + ".part", "w") as f:
            json.dump(result, f)
        os.replace(path + ".part", path)
    return result


def _single_threaded() -> None:
    os.environ["RAYON_NUM_THREADS"] = "1"


def local_pool(workers: int) -> cf.ProcessPoolExecutor:
    """A pool of `workers` fresh processes (spawned, not forked: a forked Rust thread pool
    does not survive), each stepping on one thread."""
    return cf.ProcessPoolExecutor(
        max_workers=workers,
        mp_context=multiprocessing.get_context("spawn"),
        initializer=_single_threaded,
    )


def _progress(total: int):
    try:
        from tqdm import tqdm  # optional dependency
    except ImportError:
        return None
    return tqdm(total=total, unit="task")


def sweep(
    tasks: Iterable[Dict[str, Any]],
    executor: Optional[cf.Executor] = None,
    out_dir: Optional[os.PathLike] = None,
    progress: bool = True,
) -> List[Dict[str, Any]]:
    """Runs every task, each in a worker of `executor` (default: a local process pool with
    one worker per core), and returns one result per task, in task order: ``{"summary":
    the CLI's JSON summary as a dict, or None, "error": None or the error's message,
    "cached": bool}``. A failing task (bad scene, blow-up, a worker lost) comes back as its
    error and never stops the sweep. With `out_dir` (shared by the workers), each task's
    MCAP log and result are written there under its content hash, and a repeated sweep
    reuses the results already there instead of running those tasks again."""
    tasks = list(tasks)
    results: List[Optional[Dict[str, Any]]] = [None] * len(tasks)
    payloads: List[Optional[Dict[str, Any]]] = []
    for k, task in enumerate(tasks):
        try:
            payloads.append(_payload(task))
        except Exception as e:  # noqa: BLE001 - a task that cannot be resolved is its error
            payloads.append(None)
            results[k] = {"summary": None, "error": f"{type(e).__name__}: {e}", "cached": False}
    out = None if out_dir is None else str(Path(out_dir).resolve())
    if out is not None:
        os.makedirs(out, exist_ok=True)
        for k, p in enumerate(payloads):
            done = p is not None and os.path.join(out, f"{task_key(p)}.json")
            if done and os.path.exists(done):
                with open(done) as f:
                    results[k] = dict(json.load(f), cached=True)
    pending = [k for k, r in enumerate(results) if r is None]
    bar = _progress(len(tasks)) if progress else None
    if bar is not None:
        bar.update(len(tasks) - len(pending))
    own = executor is None and pending
    if own:
        executor = local_pool(min(len(pending), os.cpu_count() or 1))
    try:
        futures = {executor.submit(run_task, payloads[k], out): k for k in pending} if pending else {}
        for future in cf.as_completed(futures):
            k = futures[future]
            try:
                results[k] = dict(future.result(), cached=False)
            except Exception as e:  # noqa: BLE001 - a worker lost is that task's error
                results[k] = {"summary": None, "error": f"{type(e).__name__}: {e}", "cached": False}
            if bar is not None:
                bar.update(1)
    finally:
        if own:
            executor.shutdown()
        if bar is not None:
            bar.close()
    return [r for r in results if r is not None]


def _grid(spec: Dict[str, Any]) -> List[Dict[str, Any]]:
    """The tasks of a sweep spec: every combination of the `[grid]` table's value lists."""
    import itertools

    grid = spec.get("grid", {})
    names = list(grid)
    for n in names:
        if not isinstance(grid[n], list) or not grid[n]:
            raise ValueError(f"grid.{n}: expected a non-empty list of values")
    base = {k: spec[k] for k in ("scene", "steps", "time") if k in spec}
    if "scene" not in base:
        raise ValueError("the spec needs `scene` (a scene file, relative to the spec)")
    return [dict(base, set=dict(zip(names, values))) for values in itertools.product(*(grid[n] for n in names))]


def main(argv: Optional[List[str]] = None) -> int:
    """``python -m splashdown sweep SPEC.toml [--scheduler ADDRESS] [--workers N] [--out DIR]
    [--csv FILE]``: the grid of SPEC's ``[grid]`` table over its ``scene``, one CSV row per
    task (grid values, error, then the summary's keys) to FILE (default: stdout)."""
    import argparse
    import sys

    try:
        import tomllib
    except ImportError:  # Python < 3.11
        import tomli as tomllib  # type: ignore[no-redef]

    parser = argparse.ArgumentParser(prog="python -m splashdown sweep")
    parser.add_argument("spec", type=Path)
    parser.add_argument("--scheduler", help="a Dask scheduler's address (default: a local process pool)")
    parser.add_argument("--workers", type=int, help="local worker processes (default: one per core)")
    parser.add_argument("--out", type=Path, help="directory for the logs and results")
    parser.add_argument("--csv", type=Path, help="CSV file (default: stdout)")
    args = parser.parse_args(argv)
    try:
        spec = tomllib.loads(args.spec.read_text())
        if "scene" in spec:
            spec["scene"] = str((args.spec.parent / spec["scene"]).resolve())
        tasks = _grid(spec)
    except (OSError, ValueError) as e:
        print(f"error: {args.spec}: {e}", file=sys.stderr)
        return 1
    client = None
    if args.scheduler:
        from distributed import Client

        client = Client(args.scheduler)
        executor: Optional[cf.Executor] = client.get_executor()
    elif args.workers:
        executor = local_pool(args.workers)
    else:
        executor = None
    try:
        results = sweep(tasks, executor=executor, out_dir=args.out)
    finally:
        if client is not None:
            client.close()
        elif executor is not None:
            executor.shutdown()
    names = list(spec.get("grid", {}))
    summary_keys = sorted({k for r in results if r["summary"] for k in r["summary"]})
    out = open(args.csv, "w", newline="") if args.csv else sys.stdout
    w = csv.writer(out)
    w.writerow(names + ["error"] + summary_keys)
    for task, r in zip(tasks, results):
        s = r["summary"] or {}
        w.writerow([task["set"][n] for n in names] + [r["error"] or ""] + [s.get(k, "") for k in summary_keys])
    if args.csv:
        out.close()
    return 0
