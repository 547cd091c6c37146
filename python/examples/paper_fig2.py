"""The paper's Fig. 2: fluid-boundary pairs per step over time in the paper's tank, single
layer (volume-corrected) against the multi-layer sampling.

    python python/examples/paper_fig2.py [--time 1.5] [--out fig2.png]

Needs matplotlib for the plot (``pip install matplotlib``); without it the series are
written as CSV next to ``--out``.
"""

import argparse
import csv
from pathlib import Path

import splashdown as sd

SCENE = Path(__file__).resolve().parents[2] / "scenes" / "paper_tank.toml"


def pairs_over_time(boundary: str, end: float):
    sim = sd.Simulation(sd.Scene.load(SCENE).set(boundary=boundary))
    times, pairs = [], []
    while sim.time < end:
        s = sim.step()
        times.append(s["time"])
        pairs.append(s["fluid_boundary_pairs"])
    summary = sim.summary()
    print(
        f"{boundary:>6}: {summary['boundary_particles']} boundary particles, "
        f"{summary['mean_fluid_boundary_pairs']:.0f} fluid-boundary pairs per step on average, "
        f"{summary['steps']} steps in {summary['wall_time_s']:.1f} s"
    )
    return times, pairs


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--time", type=float, default=1.5, help="simulated seconds (the scene's end time by default)")
    parser.add_argument("--out", type=Path, default=Path("paper_fig2.png"))
    args = parser.parse_args()
    series = {b: pairs_over_time(b, args.time) for b in ("single", "multi")}
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        path = args.out.with_suffix(".csv")
        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["boundary", "time_s", "fluid_boundary_pairs"])
            for b, (t, p) in series.items():
                w.writerows((b, ti, pi) for ti, pi in zip(t, p))
        print(f"matplotlib is not installed: series written to {path}")
        return
    fig, ax = plt.subplots(figsize=(8, 4))
    for b, (t, p) in series.items():
        ax.plot(t, p, label={"single": "single layer, volume-corrected", "multi": "multi-layer"}[b])
    ax.set_xlabel("time (s)")
    ax.set_ylabel("fluid-boundary pairs per step")
    ax.set_title("Paper tank (Fig. 2)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"plot written to {args.out}")


if __name__ == "__main__":
    main()
