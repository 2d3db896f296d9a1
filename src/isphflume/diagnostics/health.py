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
  run is flagged once E - W has grown from its first value by more than ENERGY_CREATED
  of the energy put in (J/m: the paddle's work, the potential energy released (a dam
  break) or twice the kinetic energy at the start (a wave placed in the flume: half
  kinetic, half potential), whichever is largest) and by more than NOISE_FLOOR of the
  fluid's potential energy (still water's round-off).  The paper's case at dx = 0.008
  ends at +1.8 % of the paddle's work and the eps sweep's runs at +1.1 to +3.0 %
  (README, Status): 10 % is past them all.  It is a flag, not physics: nothing in the
  run reads it.
- **Safeguards fired.** ``corrections.wall_putback`` and ``corrections.box_clamp`` move
  particles outside the equations (README, "No hidden hands"); a run that needed them
  says how often.
"""

from __future__ import annotations

import math
from typing import Any

__all__ = [
    "ENERGY_CREATED",
    "NOISE_FLOOR",
    "SAFEGUARDS",
    "energy_created",
    "run_warnings",
    "warnings_of",
]

#: a run is flagged when the scheme has created this fraction of the energy put in
ENERGY_CREATED = 0.10
#: and more than this fraction of the fluid's potential energy (from z = 0): still water's
#: E - W wanders by its round-off, up to 2e-5 of it in the test suite's still tanks
NOISE_FLOOR = 1e-4
#: the corrections that are safeguards (the shift and its wall hold are the method's)
SAFEGUARDS = ("wall_putback", "box_clamp")


def _series(budget: dict[str, Any], key: str) -> list[float]:
    values = budget.get(key) or []
    return [float(v) for v in values]


def energy_created(budget: dict[str, Any]) -> tuple[float, float, float, float] | None:
    """From a summary's ``budget``: (the largest energy created since the start, E - W
    less its first value, J/m; the energy put in, J/m; the threshold, J/m; the first time
    the created energy exceeded it, s, or nan).  None without a budget.  A non-finite
    balance counts as created energy from its first sample."""
    t = _series(budget, "t")
    balance = _series(budget, "balance")
    if not t or len(balance) != len(t):
        return None
    work = _series(budget, "paddle_work") or [0.0]
    kinetic = _series(budget, "kinetic") or [0.0]
    potential = _series(budget, "potential") or [0.0]
    # the energy put in: the paddle's work, the potential energy released (a dam break)
    # or a wave placed in the flume, twice its kinetic energy at the start (a long
    # wave's energy is half kinetic, half potential; E - W starts at the kinetic half,
    # so created energy is counted from the first sample); not the largest kinetic
    # energy, which a blow-up inflates
    scale = max(max(abs(w) for w in work), -min(potential), 2.0 * kinetic[0])
    floor = NOISE_FLOOR * abs(float(budget.get("potential_start") or 0.0))
    threshold = max(ENERGY_CREATED * scale, floor)
    created = [b - balance[0] if math.isfinite(b) else math.inf for b in balance]
    worst = max(created)
    first = next(
        (ti for ti, c in zip(t, created, strict=True) if threshold > 0 and c > threshold),
        math.nan,
    )
    return worst, scale, threshold, first


def run_warnings(summary: dict[str, Any]) -> list[str]:
    """What a user should know before trusting a finished run's numbers (see the module
    docstring); [] for a run with nothing to say.  A summary written before the budget
    carried ``potential_start`` has no noise floor: its still water is not checked."""
    out: list[str] = []
    created = energy_created(summary.get("budget") or {})
    if created is not None and not math.isnan(created[3]):
        worst, scale, _, first = created
        balance = _series(summary["budget"], "balance")
        final = balance[-1] - balance[0]
        speed = summary.get("max_speed")
        speed = float(speed) if isinstance(speed, int | float) else math.nan

        def share(e: float) -> str:
            return f"{100 * e / scale:+.1f} %" if scale > 0 else f"{e:+.3g} J/m"

        out.append(
            f"the scheme created energy: E - W rose by more than {100 * ENERGY_CREATED:.0f} %"
            f" of the energy put in ({scale:.4g} J/m) from t = {first:.4g} s, by"
            f" {share(worst)} at its largest ({share(final)} at the end; largest fluid"
            f" speed {speed:.3g} m/s): numbers measured after that time are not physics"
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


def warnings_of(summary: dict[str, Any]) -> list[str]:
    """A summary's stored ``warnings``, or, for a run written before they existed,
    :func:`run_warnings` of it."""
    stored = summary.get("warnings")
    return list(stored) if stored is not None else run_warnings(summary)
