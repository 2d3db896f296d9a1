"""Does the wave keep its height up to 0.5 m before the end wall, the wall aside?

Issue 12 asks the crest to stay within 1.5 % of its height at formation until it is
0.5 m from the end wall. Within about two half-widths (h/alpha) of the wall the crest is
raised by its own reflection, which has begun while the crest is still that far out (the
paper's wave at h = 0.2 m, eps = 0.3 has a half-width h/alpha of 0.49 m, with alpha
Grimshaw's; at h = 0.3 m, eps = 0.4, 0.65 m). That rise is physics, not the scheme's
error, and the wall flume's reading mixes the two. This script separates them: it runs
the same case in a flume ``--extend`` metres longer (the same paddle, the same
resolution, the same everything; by default four half-widths, at least 2 m, so that the
crest is at least four half-widths from the new wall when it passes where the old one
was) and measures the crest from formation (summary.json's time_of_formation) to 0.5 m
before the original wall's position, beyond 5 h from the paddle, as the wall flume's
``isphflume run`` measures it (diagnostics.solitary_probe): the largest departure from
the height at formation and the slope of a straight line through the crest heights, in
percent of H and percent of H a second. Its celerity is the run's, fitted over the
longer flume's track.

Usage::

    python validation/crest_without_wall.py OUT [--extend M] [--set KEY=VALUE ...]
    python validation/crest_without_wall.py runs/ext --set resolution.dx=0.008
    python validation/crest_without_wall.py runs/ext03 --set flume.depth=0.3 \
        --set wave.epsilon=0.4 --set resolution.dx=0.007894736842105263

The run ends at (L + 2 h/alpha) / c + 1.5 s, L the original wall's distance from the
paddle and c the exact celerity (Grimshaw's outside the exact table's eps = 0.1-0.7): a
wave that left x = 0 at t = 0 would then be two half-widths past L, and the paddle's wave
forms 1.1-1.2 s behind it at eps = 0.3-0.4 and about 2 s behind it at eps = 0.1 (half
the paddle's stroke time), so its crest is past L - 0.5 m. Everything else is the case's
(``--set`` as in ``isphflume run``; the figures and VTK files are off).
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from isphflume import api
from isphflume.diagnostics.solitary_probe import WALL_MARGIN  # 0.5 m, issue 12's
from isphflume.kinds.solitary_wave import wave_of
from isphflume.theory.solitary import exact_values


def crest_departure(crest: np.ndarray, formed: float, x_min: float, x_max: float) -> dict:
    """From rows (t s, x_crest m, height m): the crest from ``formed`` (s) while
    x_min < x_crest <= x_max (m), until it first passes x_max. Returns t_start, t_end
    (s), x_end (m, the last crest read), the height at formation (m), the largest
    |height / that - 1| (percent) and the fitted slope (m/s), or {} if fewer than three
    rows qualify."""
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


def plan(case, extend: float | None = None) -> tuple[float, float, float]:
    """(the original wall's x L, the metres added, the end time) for a solitary ``case``:
    by default four half-widths h/alpha added, at least 2 m, and the run ending at
    (L + 2 h/alpha) / c + 1.5 s, c the exact celerity (Grimshaw's where the exact table
    has none). Raises ValueError for an extension that is not positive."""
    if extend is not None and not extend > 0.0:
        raise ValueError(f"--extend must be a positive length in metres, not {extend}")
    depth, wave = case.flume.depth, wave_of(case)
    length = case.flume.length_factor * depth
    froude, _ = exact_values(case.wave.epsilon)
    celerity = froude * np.sqrt(case.fluid.gravity * depth)
    if not np.isfinite(celerity):
        celerity = wave.celerity
    half_width = depth / wave.alpha  # h / alpha, m
    if extend is None:
        extend = max(2.0, 4.0 * half_width)
    return length, extend, (length + 2.0 * half_width) / celerity + 1.5


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out", help="the run folder to write (must not exist or be empty)")
    ap.add_argument("--extend", type=float, default=None, help="metres added to the flume")
    ap.add_argument("--set", action="append", default=[], help="case override key=value")
    args = ap.parse_args(argv)
    case = api.make_case("solitary", args.set)
    depth, eps = case.flume.depth, case.wave.epsilon
    try:
        length, extend, end = plan(case, args.extend)
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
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
