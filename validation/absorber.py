"""The absorbing end's reflection coefficient: the paper's wave against the end wall,
without and with a damping zone before it (isphflume.absorber).

Runs the built-in solitary case (h = 0.2 m, eps = 0.3 unless --set says otherwise) long
enough for the wave reflected at the end wall to come back past a gauge, once with no
zone and once for each length asked for, and prints, at that gauge (outside every zone):
the incident crest's height and time, the largest elevation of the returning wave (in a
window of +-2.5 s around the time the incident crest would need to reach the wall and
come back at the exact celerity) and the reflection coefficient K_r = reflected /
incident height.  A wall reflects a solitary wave whole (K_r = 1, less what the run
dissipates); a zone that absorbs leaves K_r small.

Usage::

    python validation/absorber.py                              # dx = 0.02, 0 and 1 wavelength
    python validation/absorber.py --lengths 0,0.5,1 --set resolution.dx=0.01 --out runs/abs
"""

from __future__ import annotations

import argparse
import tomllib
from pathlib import Path

import isphflume
from isphflume.absorber import reflection
from isphflume.theory.solitary import SolitaryWave

GAUGE = 4.0  # m from the paddle: the zone of one wavelength starts at 6.9 m


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--lengths", default="0,1", help="zone lengths, wavelengths (comma list)")
    ap.add_argument("--set", action="append", default=[], help="case override key=value")
    ap.add_argument("--out", default="runs/absorber", help="folder for the runs")
    ap.add_argument("--end", type=float, default=14.0, help="end time, s")
    args = ap.parse_args(argv)
    sets = {"resolution.dx": 0.02, "output.vtk": False, "output.figures": False}
    for item in args.set:
        key, _, value = item.partition("=")
        try:  # a TOML value, as isphflume run --set takes it
            sets[key] = tomllib.loads(f"v = {value}")["v"]
        except tomllib.TOMLDecodeError:
            sets[key] = value
    sets["time.end"] = args.end
    sets["measure.gauges"] = [2.0, GAUGE]
    rows = []
    for length in (float(v) for v in args.lengths.split(",")):
        folder = Path(args.out) / f"absorber_{length:g}"
        run = isphflume.run(
            "solitary", folder, {**sets, "flume.absorber_wavelengths": length}, force=True
        )
        case = run.case
        wave = SolitaryWave(case.flume.depth, case.wave.epsilon, case.wave.order)
        x_wall = case.flume.length_factor * case.flume.depth
        g = run.gauges
        eta = g["eta"].sel(gauge=GAUGE).values
        inc, t_inc, ref, kr = reflection(g["time"].values, eta, GAUGE, x_wall, wave.celerity)
        damped = run.summary["corrections"].get("absorber", 0)
        rows.append((length, run.summary["status"], inc, t_inc, ref, kr, damped))
    print(f"gauge at x = {GAUGE} m; reflected: the largest eta within 2.5 s of the return time")
    print("| zone (wavelengths) | status | incident H (m) | at (s) | reflected (m) | K_r |"
          " particle-steps damped |")  # fmt: skip
    print("|---|---|---|---|---|---|---|")
    for length, status, inc, t_inc, ref, kr, damped in rows:
        print(f"| {length:g} | {status} | {inc:.4f} | {t_inc:.2f} | {ref:.4f} | {kr:.3f} |"
              f" {damped} |")  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
