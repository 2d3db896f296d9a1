"""Is a finished run's physics still to be trusted?  Warnings read from ``summary.json``.

A run that "completes" can still have gone wrong: a particle thrown off at 15 m/s in its
last second, energy the scheme made out of nothing, particles the safeguards had to put
back.  Its table of results then reads like any other.  :func:`run_warnings` reads the
summary (no solver) and returns one line per thing a user should know before using the
run's numbers; the run stores them as ``summary["warnings"]``, the CLI prints them under
the table and the report shows them.  Two checks:

- **Energy created.** An incompressible fluid with viscosity, or breaking, can only lose
  energy: the budget's E - W (the fluid's kinetic and potential energy less the paddle's
  work, :mod:`.budget`) is <= 0 in the flow and > 0 only through the scheme's error.  A
  run is flagged once E - W exceeds ENERGY_CREATED of the energy put in (J/m: the
  paddle's work, the potential energy released (a dam break) or the kinetic energy at
  the start (a wave placed in the flume), whichever is largest, and at least ROUND_OFF
  of the fluid's potential energy).  The paper's case at dx = 0.008 ends at +1.8 % of
  the paddle's work and the eps sweep's runs at +1.1 to +3.0 % (README, Status): 10 %
  is past them all.  It is a flag, not physics: nothing in the run reads it.
- **Safeguards fired.** ``corrections.wall_putback`` and ``corrections.box_clamp`` move
  particles outside the equations (README, "No hidden hands"); a run that needed them
  says how often.
"""

from __future__ import annotations

import math
from typing import Any

__all__ = ["ENERGY_CREATED", "ROUND_OFF", "SAFEGUARDS", "energy_created", "run_warnings"]

#: a run is flagged when the scheme has created this fraction of its energy scale
ENERGY_CREATED = 0.10
#: energy changes below this fraction of the fluid's potential energy (from z = 0) are
#: round-off, not a scale to measure created energy against (a still tank's)
ROUND_OFF = 1e-6
#: the corrections that are safeguards (the shift and its wall hold are the method's)
SAFEGUARDS = ("wall_putback", "box_clamp")


def _series(budget: dict[str, Any], key: str) -> list[float]:
    values = budget.get(key) or []
    return [float(v) for v in values]


def energy_created(budget: dict[str, Any]) -> tuple[float, float, float] | None:
    """(the largest E - W over the run, J/m; the energy put in it is measured against,
    J/m; the first time E - W exceeded ENERGY_CREATED of that scale, s, or nan) from a
    summary's ``budget``; None without a budget."""
    t = _series(budget, "t")
    balance = _series(budget, "balance")
    if not t or len(balance) != len(t):
        return None
    work = _series(budget, "paddle_work") or [0.0]
    kinetic = _series(budget, "kinetic") or [0.0]
    potential = _series(budget, "potential") or [0.0]
    # the energy put in: the paddle's work, the potential energy released (a dam break)
    # or the kinetic energy at the start (a wave placed in the flume); not the largest
    # kinetic energy, which a blow-up inflates
    scale = max(max(abs(w) for w in work), -min(potential), kinetic[0])
    # still water's energy is round-off: no scale below ROUND_OFF of its potential energy
    scale = max(scale, ROUND_OFF * abs(float(budget.get("potential_start") or 0.0)))
    worst = max(balance)
    first = next(
        (ti for ti, b in zip(t, balance, strict=True) if scale > 0 and b > ENERGY_CREATED * scale),
        math.nan,
    )
    return worst, scale, first


def run_warnings(summary: dict[str, Any]) -> list[str]:
    """What a user should know before trusting a finished run's numbers (see the module
    docstring); [] for a run with nothing to say."""
    out: list[str] = []
    created = energy_created(summary.get("budget") or {})
    if created is not None:
        worst, scale, first = created
        if not math.isnan(first):
            final = _series(summary["budget"], "balance")[-1]
            out.append(
                f"the scheme created energy: E - W rose above {100 * ENERGY_CREATED:.0f} % of"
                f" the energy put in ({scale:.4g} J/m) at t = {first:.4g} s, to"
                f" {100 * worst / scale:+.1f} % at its largest ({100 * final / scale:+.1f} %"
                f" at the end; largest fluid speed {summary.get('max_speed', math.nan):.3g}"
                " m/s): numbers measured after that time are not physics"
            )
    corrections = summary.get("corrections") or {}
    fired = {k: int(corrections.get(k, 0)) for k in SAFEGUARDS if corrections.get(k)}
    if fired:
        counts = ", ".join(f"{k} {v}" for k, v in fired.items())
        out.append(
            f"safeguards moved particles outside the equations ({counts} particle-steps;"
            " README, 'No hidden hands')"
        )
    return out
