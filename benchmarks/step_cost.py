"""Cost of one projection step (model.Flume.step) by stage, for still-water tanks.

Run on demand (not a test):

    python benchmarks/step_cost.py [--sizes 10000,40000,160000] [--steps 20] [--json FILE]

Each size is a hydrostatic tank (geometry.hydrostatic_tank) two depths long, with walls
two cells above the water and three dummy layers, its depth chosen so that the total
particle count (fluid + wall + dummy) is closest to the size asked for; dx = 0.01 m,
h = 1.3 dx, all other Physics and PressureSolver settings their defaults.  A small tank
is stepped first so that numba's compilation is not timed.  Every step uses the fixed
dt = 0.1 sqrt(h / g) (the default force coefficient of eq. 20).  This script times; it does not judge the physics: a step that
raises is reported in the table and the size is abandoned, and so is a size whose
steps have taken longer than --max-seconds (default 60 s; an unstable solve can take
500 iterations a step).
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np

from isphflume.geometry import hydrostatic_tank
from isphflume.model import Flume, Physics
from isphflume.sph.ppe import PressureSolver

DX = 0.01
LAYERS = 3
STAGES = ("neighbours", "operators", "ppe_assembly", "ppe_solve", "update")


def _total(nd: int) -> int:
    nl, nh = 2 * nd, nd + 2
    return nl * nd + (nl + 2 * LAYERS + 2) * (nh + LAYERS + 1) - nl * nh


def tank_for(size: int):
    nd = min(range(2, 2000), key=lambda n: abs(_total(n) - size))
    return hydrostatic_tank(2 * nd * DX, (nd + 2) * DX, nd * DX, DX, LAYERS)


def run(size: int, steps: int, max_seconds: float = math.inf) -> dict:
    particles = tank_for(size)
    h = 1.3 * DX
    physics = Physics(dx=DX, h=h)
    flume = Flume(particles=particles, physics=physics, solver=PressureSolver())
    dt = 0.1 * math.sqrt(h / physics.gravity)
    row = {"particles": int(particles.n), "fluid": int(np.sum(flume.fluid)), "steps": 0}
    sums = dict.fromkeys(STAGES, 0.0)
    iters = []
    wall = 0.0
    try:
        for _ in range(steps):
            t0 = time.perf_counter()
            info = flume.step(dt)
            wall += time.perf_counter() - t0
            for k in STAGES:
                sums[k] += info.timings.get(k, 0.0)
            iters.append(info.ppe_iterations)
            row["steps"] += 1
            if wall > max_seconds and row["steps"] < steps:
                row["error"] = f"stopped after {row['steps']} steps: over --max-seconds"
                break
    except Exception as exc:  # noqa: BLE001 -- report and go on to the next size
        row["error"] = f"FAILED at step {row['steps'] + 1}: {type(exc).__name__}: {exc}"
    n = max(row["steps"], 1)
    row.update({f"{k}_ms": 1e3 * sums[k] / n for k in STAGES})
    row["total_ms"] = 1e3 * wall / n
    row["us_per_particle_step"] = 1e6 * wall / n / particles.n
    row["ppe_iterations_mean"] = float(np.mean(iters)) if iters else float("nan")
    row["amg_builds"] = flume.solver.builds
    return row


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="10000,40000,160000")
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--max-seconds", type=float, default=60.0, help="per size; then stop")
    ap.add_argument("--json", default=None, help="write the rows to this file")
    args = ap.parse_args(argv)
    sizes = [int(s) for s in args.sizes.split(",") if s]

    t0 = time.perf_counter()
    run(600, 3)  # numba compiles (or loads its cache) here
    print(f"warm-up: {time.perf_counter() - t0:.1f} s")

    head = ("particles", "neighb", "operat", "ppe_asm", "ppe_sol", "update", "total",
            "us/p-step", "ppe_it", "amg_builds", "steps")  # fmt: skip
    print("ms per step by stage; dt = 0.1 sqrt(h/g) fixed")
    print(" ".join(f"{c:>10}" for c in head))
    rows = []
    for size in sizes:
        r = run(size, args.steps, args.max_seconds)
        rows.append(r)
        vals = [f"{r['particles']:>10d}"]
        vals += [f"{r[f'{k}_ms']:>10.2f}" for k in STAGES]
        vals += [f"{r['total_ms']:>10.2f}", f"{r['us_per_particle_step']:>10.2f}"]
        vals += [f"{r['ppe_iterations_mean']:>10.1f}", f"{r['amg_builds']:>10d}"]
        vals += [f"{r['steps']:>10d}"]
        print(" ".join(vals))
        if "error" in r:
            print(f"{'':>10} {r['error']}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=2)


if __name__ == "__main__":
    main()
