"""Still water in a long, shallow tank: does its free surface stay flat?

A wave flume's still water must stay still for as long as a wave takes to cross it. This
runs the built-in hydrostatic case as a 2 m x 0.2 m tank of water at the paper's
dx = 0.008 m (25 rows, 6250 fluid particles) and prints, at the times asked for, how
rough the free surface has become (the standard deviation and range of the highest
particle of each dx-wide column, mm), the largest fluid speed and the RMS speed of the
free-surface particles (m/s), where the fastest particle is, and what moved particles
other than the equations (summary.json's corrections).

Usage::

    python validation/still_flume.py                       # 1, 2, 5, 10, 20 s
    python validation/still_flume.py --length 10 --times 1,5,10   # the paper's flume at rest
    python validation/still_flume.py --times 1,2 --set sph.scheme=eq15

The consistent scheme (the default) holds a lattice tank as a discrete equilibrium; the
README's "Status" gives the measured numbers and the commit that produced them.
"""

from __future__ import annotations

import argparse

import numpy as np

from isphflume.config import load_case
from isphflume.simulation import build

LENGTH, DEPTH, DX = 2.0, 0.2, 0.008


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--times", default="1,2,5,10,20", help="report times, s (comma list)")
    ap.add_argument("--length", type=float, default=LENGTH, help="tank length, m")
    ap.add_argument("--set", action="append", default=[], help="case override key=value")
    args = ap.parse_args(argv)
    marks = sorted(float(t) for t in args.times.split(","))
    over = [
        "output.vtk=false",
        "output.figures=false",
        f"tank.length={args.length}",
        f"tank.water_depth={DEPTH}",
        f"tank.height={DEPTH + 13 * DX}",
        f"resolution.dx={DX}",
        f"time.end={marks[-1]}",
        *args.set,
    ]
    case = load_case("hydrostatic", over)
    flume = build(case)
    pa, fluid, tm = flume.particles, flume.fluid, case.time
    ncol = round(args.length / DX)
    print(
        f"still flume {args.length} m x {DEPTH} m, dx = {DX} m, {int(fluid.sum())} fluid particles"
    )
    while marks:
        flume.step(flume.stable_dt(tm.cfl, tm.viscous, tm.force, tm.dt_max))
        if flume.time < marks[0] - 1e-12:
            continue
        marks.pop(0)
        col = np.clip((pa.x[fluid] / DX).astype(int), 0, ncol - 1)
        top = np.full(ncol, -np.inf)
        np.maximum.at(top, col, pa.z[fluid])
        speed = np.where(fluid, np.hypot(pa.u, pa.w), 0.0)
        fast = int(speed.argmax())
        at_surface = fluid & pa.free_surface
        rms = float(np.sqrt(np.mean(pa.u[at_surface] ** 2 + pa.w[at_surface] ** 2)))
        print(
            f"t = {flume.time:.2f} s: surface std {1e3 * top.std():.2f} mm,"
            f" range {1e3 * (top.max() - top.min()):.2f} mm; max speed {speed[fast]:.4f} m/s"
            f" at ({pa.x[fast]:.3f}, {pa.z[fast]:.3f}) m; surface RMS speed {rms:.4f} m/s;"
            f" corrections {flume.corrections}",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
