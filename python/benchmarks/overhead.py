"""The cost of stepping from Python: the paper tank stepped by ``Simulation.step`` in a
Python loop against the command line (``splashdown run --json``), same steps, same threads.

    python python/benchmarks/overhead.py [--steps 300] [--repeats 3] [--cli target/release/splashdown]

Prints the per-step wall time of both and the overhead of the Python loop as a ratio
(median of the repeats, alternating the two so machine noise hits both alike).
"""

import argparse
import json
import os
import shutil
import statistics
import subprocess
import time
from pathlib import Path

import splashdown as sd

ROOT = Path(__file__).resolve().parents[2]
SCENE = ROOT / "scenes" / "paper_tank.toml"


def cli_step_time(cli: str, steps: int) -> float:
    out = subprocess.run([cli, "run", str(SCENE), "--steps", str(steps), "--json"], check=True, capture_output=True, text=True)
    summary = json.loads(out.stdout.strip().splitlines()[-1])
    return summary["wall_time_s"] / summary["steps"]


def python_step_time(steps: int) -> float:
    sim = sd.Simulation(SCENE)
    start = time.perf_counter()
    for _ in range(steps):
        sim.step()
    return (time.perf_counter() - start) / steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=300)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--cli", default=shutil.which("splashdown") or str(ROOT / "target" / "release" / "splashdown"))
    args = parser.parse_args()
    cli, py = [], []
    for _ in range(args.repeats):
        cli.append(cli_step_time(args.cli, args.steps))
        py.append(python_step_time(args.steps))
    c, p = statistics.median(cli), statistics.median(py)
    threads = os.environ.get("RAYON_NUM_THREADS", str(os.cpu_count()))
    print(f"paper_tank, {args.steps} steps, {threads} threads, median of {args.repeats}")
    print(f"command line : {c * 1e3:.3f} ms per step  (runs {', '.join(f'{x * 1e3:.3f}' for x in cli)})")
    print(f"Python loop  : {p * 1e3:.3f} ms per step  (runs {', '.join(f'{x * 1e3:.3f}' for x in py)})")
    print(f"overhead     : {100.0 * (p / c - 1.0):+.2f} %")


if __name__ == "__main__":
    main()
