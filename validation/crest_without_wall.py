"""Does the wave keep its height up to 0.5 m before the end wall, the wall aside?

Issue 12 asks the crest to stay within 1.5 % of its height at formation until it is 0.5
m from the end wall. Within about two half-widths (h/alpha) of the wall the crest is
raised by its own reflection, which has begun while the crest is still that far out (the
paper's wave at h = 0.2 m, eps = 0.3 has a half-width h/alpha of 0.49 m, with alpha
Grimshaw's; at h = 0.3 m, eps = 0.4, 0.65 m). That rise is physics, not the scheme's
error, and the wall flume's reading mixes the two. This script separates them: it runs
the same case in a flume ``--extend`` metres longer (the same paddle, the same
resolution, the same everything; by default four half-widths, at least 2 m, so that the
crest is more than four half-widths from the new wall when it passes where the old one
was), so that no reflection reaches the crest before it is where the wall was, and
measures the crest from formation (summary.json's time_of_formation) to 0.5 m before the
original wall's position: the largest departure from the height at formation and the
slope of a straight line through the crest heights, in percent of H and percent of H a
second, as ``isphflume run`` measures them in the wall flume
(diagnostics.solitary_probe).

Usage::

    python validation/crest_without_wall.py OUT [--extend M] [--set KEY=VALUE ...]
    python validation/crest_without_wall.py runs/ext --set resolution.dx=0.008
    python validation/crest_without_wall.py runs/ext03 --set flume.depth=0.3 \
        --set wave.epsilon=0.4 --set resolution.dx=0.007894736842105263

The run ends at (L + 2 h/alpha) / c + 1.5 s, L the original wall's distance from the
paddle and c the exact celerity: the paddle's wave forms about a second behind a wave
that left x = 0 at t = 0 (1.1-1.2 s for eps = 0.3-0.4), so its crest is then past
L - 0.5 m. Everything else is the case's (``--set`` as in ``isphflume run``; the figures
and VTK files are off).
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from isphflume import api
from isphflume.kinds.solitary_wave import wave_of
from isphflume.theory.solitary import exact_values

WALL_MARGIN = 0.5  # m: issue 12's "until the crest is 0.5 m from the end wall"


def crest_departure(crest: np.ndarray, formed: float, x_min: float, x_max: float) -> dict:
    """From rows (t s, x_crest m, height m): the crest from ``formed`` (s) while
    x_min < x_crest <= x_max (m), until it first passes x_max. Returns t_start, t_end,
    the height at formation (m), the largest |height / that - 1| (percent) and the fitted
    slope (m/s), or {} if fewer than three rows qualify."""
    t, xc, hc = crest[:, 0], crest[:, 1], crest[:, 2]
    run = (t >= formed) & (xc > x_min) & np.isfinite(hc)
    run &= np.cumsum(run & (xc > x_max)) == 0
    if run.sum() < 3:
        return {}
    h0 = float(hc[run][0])
    return {
        "t_start": float(t[run][0]),
        "t_end": float(t[run][-1]),
        "x_end": float(xc[run][-1]),
        "height_at_formation": h0,
        "departure_max_percent": float(100.0 * np.max(np.abs(hc[run] / h0 - 1.0))),
        "slope": float(np.polyfit(t[run], hc[run], 1)[0]),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out", help="the run folder to write (must not exist or be empty)")
    ap.add_argument("--extend", type=float, default=None, help="metres added to the flume")
    ap.add_argument("--set", action="append", default=[], help="case override key=value")
    args = ap.parse_args(argv)
    case = api.make_case("solitary", args.set)
    depth, eps = case.flume.depth, case.wave.epsilon
    length = case.flume.length_factor * depth  # the original wall's x, m
    froude, _ = exact_values(eps)
    celerity = froude * np.sqrt(case.fluid.gravity * depth)
    half_width = depth / wave_of(case).alpha  # h / alpha, m
    extend = args.extend if args.extend is not None else max(2.0, 4.0 * half_width)
    end = (length + 2.0 * half_width) / celerity + 1.5
    over = [
        *args.set,
        f"flume.length_factor={(length + extend) / depth}",
        f"time.end={end}",
        "output.vtk=false",
        "output.figures=false",
    ]
    run = api.run("solitary", out=args.out, set=over)
    summary = run.summary
    measured = summary["measured"]
    formed = measured.get("time_of_formation")
    if formed is None:
        print("the wave did not form: no measurement", file=sys.stderr)
        return 1
    got = crest_departure(np.asarray(summary["crest"], float), formed, 5.0 * depth,
                          length - WALL_MARGIN)  # fmt: skip
    if not got:
        print("fewer than three crest readings before the wall's position", file=sys.stderr)
        return 1
    height = eps * depth
    result = {
        "depth": depth,
        "epsilon": eps,
        "dx": case.resolution.dx,
        "wall_at": length,
        "flume_length": length + extend,
        "celerity_error_exact_percent": measured["propagation"].get("celerity_error_exact_percent"),
        "height_at_formation_error_percent": 100.0 * (got["height_at_formation"] / height - 1),
        "departure_max_percent": got["departure_max_percent"],
        "slope_percent_per_s": 100.0 * got["slope"] / height,
        "from_t": got["t_start"],
        "to_t": got["t_end"],
        "to_x": got["x_end"],
        "corrections": summary.get("corrections"),
        "steps": summary.get("steps"),
    }
    print(json.dumps(result, indent=2))
    (run.folder / "crest_without_wall.json").write_text(json.dumps(result, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
