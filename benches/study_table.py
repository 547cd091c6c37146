#!/usr/bin/env python3
"""Rewrites the cells of docs/results.md's runtime-vs-error table from benches/results/study.csv.

usage: python3 benches/study_table.py [--check]

Each table row names a scene (first column, on the first row of its block), a solver setting,
a boundary model and optionally a precision (f64 when absent); its three cells become the
coarse, middle and fine runs of that configuration: primary metric / secondary metric (where
the scene has one), the wall time of the stepping, and `P` on the scene's Pareto front. With
`--check` nothing is written and the exit status says whether the table is current.
"""
import csv
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
STUDY = os.path.join(ROOT, "benches", "results", "study.csv")
RESULTS = os.path.join(ROOT, "docs", "results.md")
SCENES = {"Hydrostatic": "hydrostatic_2d", "Poiseuille": "poiseuille_2d", "Couette": "couette_2d",
          "Taylor-Green": "taylor_green_2d", "Dam break": "dam_break_2d", "Floating box": "floating_box_2d",
          "Paper's tank": "paper_tank"}


def cells(rows, scene, solver, boundary, precision):
    runs = sorted((r for r in rows if (r["scene"], r["solver"], r["boundary"], r["precision"])
                   == (scene, solver, boundary, precision)), key=lambda r: int(r["resolution"]))
    if len(runs) != 3:
        return None
    out = []
    for k, r in enumerate(runs):
        if r["error"] == "" or r["failure"]:
            c = "stops"
        else:
            c = f"{100 * float(r['error']):.2f}%"
            if r["secondary_error"]:
                c += f" / {100 * float(r['secondary_error']):.2f}%"
            c += f" ({float(r['wall_time_s']):.2f} s)"
            if r["pareto"] == "1":
                c += " P"
        out.append(f"n={r['resolution']}: {c}" if k == 0 else c)
    return out


def main():
    rows = list(csv.DictReader(open(STUDY)))
    lines = open(RESULTS).read().split("\n")
    scene, changed = None, 0
    for i, line in enumerate(lines):
        parts = [p.strip() for p in line.strip().strip("|").split("|")] if line.startswith("| ") else []
        if len(parts) != 5:
            continue
        if parts[0]:
            scene = next((v for k, v in SCENES.items() if parts[0].startswith(k)), None)
        config = [c.strip() for c in parts[1].split(",")]
        if scene is None or len(config) < 2:
            continue
        new = cells(rows, scene, config[0], config[1], config[2] if len(config) > 2 else "f64")
        if new is None:
            sys.exit(f"{RESULTS}:{i + 1}: study.csv has no three runs of {scene} {parts[1]}")
        first = f"| {parts[0]} |" if parts[0] else "|  |"
        text = first + " " + " | ".join([parts[1]] + new) + " |"
        if text != line:
            lines[i], changed = text, changed + 1
    if "--check" in sys.argv:
        print(f"{changed} rows differ from study.csv")
        sys.exit(1 if changed else 0)
    open(RESULTS, "w").write("\n".join(lines))
    print(f"{changed} rows rewritten")


if __name__ == "__main__":
    main()
