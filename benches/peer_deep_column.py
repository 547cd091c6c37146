#!/usr/bin/env python3
"""SPlisHSPlasH's DFSPH on the deep column at rest of `hydrostatic::deep_columns_at_rest`:
the harness's 2D scene (../shared/peers/splishsplash, DFSPH at 1% mean density error,
Akinci walls) with its tank scaled to 1.62 m x 0.95 m and its fluid block to 1.62 m x
0.65 m (65 spacings deep at d = 1 cm), run to 1 s and to 3 s; prints the harness's RESULT
lines (fastest particle `vmax`, particles out of the tank `escaped`, mean step `avg_dt`)
and the fastest particle over `√(2 g H)`. The figures are quoted in docs/known-gaps.md.

usage: python3 benches/peer_deep_column.py [--threads 2] [--peers ../shared/peers/splishsplash]
(needs the harness's work folder set up by a first `python3 benches/peers.py`; about 2 minutes)
"""
import argparse
import json
import math
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from peers import ROOT, peer_home  # noqa: E402

DEPTH, WIDTH, TANK = 0.65, 1.62, 0.95


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--peers", default=os.path.join(ROOT, "..", "shared", "peers", "splishsplash"))
    args = ap.parse_args()
    home = peer_home()
    python = os.path.join(home, "venv", "bin", "python")
    template = os.path.join(home, "scenes", "dambreak2d_20k_dfsph1pct_akinci.json")
    if not (os.path.exists(python) and os.path.exists(template)):
        sys.exit(f"no peer work folder at {home}: run `python3 benches/peers.py` once first")
    s = json.load(open(template))
    s["RigidBodies"][0].update({"translation": [0, TANK / 2, 0], "scale": [WIDTH, TANK, 1]})
    # The template shifts its block by one particle radius off the walls: the block ends one
    # spacing short of the right wall so that its last column sits a radius from it.
    s["FluidBlocks"][0].update({"start": [-WIDTH / 2, 0.0, -1], "end": [WIDTH / 2 - 0.01, DEPTH, 1]})
    scene = os.path.join(home, "scenes", "deep_column_65_dfsph1pct_akinci.json")
    json.dump(s, open(scene, "w"), indent=1)
    preload = subprocess.run("ldconfig -p | awk '/libGLdispatch.so.0 /{print $NF; exit}'", shell=True,
                             capture_output=True, text=True).stdout.strip()
    env = dict(os.environ, LD_PRELOAD=preload, OMP_NUM_THREADS=str(args.threads),
               OMP_WAIT_POLICY="passive", SPS_OUT=os.path.join(home, "out"))
    bench = os.path.join(args.peers, "bench.py")
    for stop in (1.0, 3.0):
        out = subprocess.run([python, "-u", bench, scene, str(stop)], capture_output=True, text=True,
                             env=env, cwd=home).stdout
        line = next((l for l in out.splitlines() if l.startswith("RESULT")), None)
        if line is None:
            sys.exit(f"SPlisHSPlasH printed no result for {stop} s:\n{out}")
        kv = dict(re.findall(r"(\w+)=(\S+)", line))
        fastest = float(kv["vmax"]) / math.sqrt(2 * 9.81 * DEPTH)
        print(f"t = {stop} s: fluid particles {kv['fluid_particles']}, steps {kv['steps']}, "
              f"mean dt {1e3 * float(kv['avg_dt']):.3f} ms, fastest particle {kv['vmax']} m/s "
              f"({fastest:.2f} √(2gH)), out of the tank {kv['escaped']}")


if __name__ == "__main__":
    main()
