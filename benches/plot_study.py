"""Plots of the runtime-vs-error study: one PNG per scene, wall time against error, the
Pareto front marked. Usage: python3 benches/plot_study.py benches/results"""
import csv
import sys
import textwrap
from collections import defaultdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

out = Path(sys.argv[1] if len(sys.argv) > 1 else "benches/results")
rows = [r for r in csv.DictReader(open(out / "study.csv")) if r["error"]]
by_scene = defaultdict(list)
for r in rows:
    by_scene[r["scene"]].append(r)
markers = {"wcsph-c1": "o", "wcsph-c2": "s", "pcisph-1%": "^", "pcisph-0.1%": "v", "dfsph-1%": "D",
           "dfsph-0.1%": "d", "wcsph-c1-ext": "P", "wcsph-delta": "*", "pcisph-1%-ext": ">",
           "dfsph-1%-ext": "X", "pcisph-1%-weak": "<", "dfsph-1%-weak": "h", "pcisph-1%-head": "p",
           "dfsph-1%-head": "8"}
colours = {"single": "tab:blue", "single-uncorrected": "tab:orange", "multi": "tab:green"}
for scene, rs in by_scene.items():
    fig, ax = plt.subplots(figsize=(7, 5))
    for r in rs:
        ax.scatter(float(r["wall_time_s"]), float(r["error"]), marker=markers.get(r["solver"], "x"),
                   facecolors=colours.get(r["boundary"], "k") if r["precision"] == "f64" else "none",
                   edgecolors=colours.get(r["boundary"], "k"), s=12 + 4 * int(r["resolution"]) ** 0.5)
    front = sorted((float(r["wall_time_s"]), float(r["error"])) for r in rs if r["pareto"] == "1")
    if front:
        ax.step([f[0] for f in front], [f[1] for f in front], where="post", color="k", lw=1, label="Pareto front")
    for s, m in markers.items():
        ax.scatter([], [], marker=m, color="grey", label=s)
    for b, c in colours.items():
        ax.scatter([], [], marker="o", color=c, label=b)
    ax.scatter([], [], marker="o", facecolors="none", edgecolors="grey", label="f32 (hollow)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wall time (s, 2 threads)")
    ax.set_ylabel("\n".join(textwrap.wrap(rs[0]["metric"], 48)), fontsize=8)
    ax.set_title(f"{scene}: run time against error (marker size: resolution)")
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    fig.savefig(out / f"{scene}.png", dpi=90)
    plt.close(fig)
