#!/usr/bin/env python3
"""Side by side with SPlisHSPlasH: the dam breaks of scenes/dam_break_2d_20k.toml and
scenes/dam_break_3d.toml, ours and SPlisHSPlasH's DFSPH at 1% mean density error (its
Python wheel, through the harness in ../shared/peers/splishsplash), alternating on one
machine, printed as the markdown table of docs/results.md.

usage: python3 benches/peers.py [--threads 2] [--repeat 3] [--peers ../shared/peers/splishsplash]
(builds `cargo build --release` first; about 3 minutes per repetition on 2 cores)

Each case runs `--repeat` times, the two codes alternating within each repetition. The
machine's speed drifts by tens of percent over minutes, so one pair of runs can move the
ratio by a tenth or more: each row is the repetition with the median ratio, and the last
column lists every repetition's ratio.
"""
import statistics
import argparse
import json
import os
import platform
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OURS = os.path.join(ROOT, "target", "release", "splashdown")

# (case, our scene, simulated seconds, peer scene)
CASES = [
    ("2D dam break, 20k", "dam_break_2d_20k", 0.5, "2d_dfsph1pct"),
    ("2D dam break, 20k", "dam_break_2d_20k", 1.0, "2d_dfsph1pct"),
    ("3D dam break, 64k", "dam_break_3d", 0.5, "3d_dfsph1pct"),
]
# our solver settings per case: (label, extra CLI arguments)
SOLVERS = [("DFSPH (scene's [dfsph])", ["--solver", "dfsph"])]


def ours(scene, time, threads, extra):
    cmd = [OURS, "run", os.path.join(ROOT, "scenes", scene + ".toml"), "--time", str(time),
           "--threads", str(threads), "--json"] + extra
    out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
    s = json.loads(out.strip().splitlines()[-1])
    return {
        "precision": s["precision"],
        "particles": s["fluid_particles"], "steps": s["steps"],
        "wall": s["wall_time_s"], "per_sim_s": s["wall_time_per_sim_second"],
        "ns": s["ns_per_particle_step"],
        "its": f'{s["mean_divergence_iterations"]:.1f} + {s["mean_iterations"]:.1f}',
        "mean_err": f'{100 * s["mean_density_error"]:.2f}%',
        "max_err": f'{100 * s["max_density_error"]:.1f}%',
    }


def peer_home():
    """The harness's work folder (`SPS_HOME`, as in its run.sh), with `models/` linked to the
    wheel's models: the harness's 2D scenes name their tank `../models/UnitBox.obj`,
    relative to `SPS_HOME/scenes/`, and without that folder SPlisHSPlasH prints "File not
    found", builds no wall, and the column falls out of the domain (19,701 fluid particles,
    4,601 below the floor after 0.3 s)."""
    home = os.environ.get("SPS_HOME", os.path.join(os.path.expanduser("~"), ".cache", "sps-peer"))
    os.makedirs(home, exist_ok=True)
    link = os.path.join(home, "models")
    if not os.path.lexists(link):
        os.symlink(os.path.join("venv", "bin", "data", "models"), link)
    return home


def peer(peers, scene, time, threads):
    env = dict(os.environ, SPS_HOME=peer_home())
    out = subprocess.run(["bash", os.path.join(peers, "run.sh"), scene, "--stop", str(time),
                          "--threads", str(threads)], capture_output=True, text=True, check=True,
                         env=env).stdout
    line = next(l for l in out.splitlines() if l.startswith("RESULT"))
    if "failed" in line:
        sys.exit(f"SPlisHSPlasH failed on {scene}: {line}")
    kv = dict(re.findall(r"(\w+)=(\S+)", line))
    # A run that lost particles simulated another flow (no tank): its time compares nothing.
    if int(kv.get("escaped", "0")) > 0:
        sys.exit(f"SPlisHSPlasH's {scene} lost {kv['escaped']} particles out of its tank: {line}")
    wall = float(kv["run_wall_s"])
    return {
        "particles": int(kv["fluid_particles"]), "steps": int(kv["steps"]), "wall": wall,
        "per_sim_s": wall / float(kv["sim_time"]), "ns": float(kv["ns_per_particle_step"]),
        "its": "", "mean_err": "≤ 1% (its bound)", "max_err": "",
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--peers", default=os.path.join(ROOT, "..", "shared", "peers", "splishsplash"))
    args = ap.parse_args()
    if args.repeat < 1:
        sys.exit("--repeat must be at least 1")
    subprocess.run(["cargo", "build", "--release", "--quiet"], cwd=ROOT, check=True)
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, {args.threads} threads per run, "
          f"{args.repeat} repetitions\n")
    print("| case | code | fluid particles | steps | wall s per simulated s | ns per particle-step "
          "| iterations (div + density) | mean density error | max density error "
          "| SPlisHSPlasH / ours per particle (median; every repetition) |")
    print("| --- | --- | ---: | ---: | ---: | ---: | --- | --- | --- | ---: |")
    for case, scene, time, peer_scene in CASES:
        for label, extra in SOLVERS:
            reps = []
            for _ in range(args.repeat):
                ref = peer(args.peers, peer_scene, time, args.threads)
                r = ours(scene, time, args.threads, extra)
                ratio = (ref["per_sim_s"] / ref["particles"]) / (r["per_sim_s"] / r["particles"])
                reps.append((ratio, ref, r))
            median = statistics.median_low([x[0] for x in reps])
            ratio, ref, r = next(x for x in reps if x[0] == median)
            every = ", ".join(f"{x[0]:.2f}" for x in reps)
            for code, row, cell in [("SPlisHSPlasH 2.19 DFSPH 1%", ref, "1.00x"),
                                    (f"{label}, {r['precision']}", r, f"{ratio:.2f}x ({every})")]:
                print(f"| {case}, first {time} s | {code} | {row['particles']:,} | {row['steps']} | "
                      f"{row['per_sim_s']:.1f} | {row['ns']:.0f} | {row['its']} | {row['mean_err']} | "
                      f"{row['max_err']} | {cell} |", flush=True)


if __name__ == "__main__":
    main()
