"""What a validation row reads from a run's ``summary.json``, and the references it cites.

Each reader takes a summary and returns (measured, reference), NaN where the summary
lacks the number (:func:`_m` walks the keys); the readers made by a function
(:func:`_height_at`, :func:`_front_martin_moyce`, ...) take the time, the place or the
column width the row reads at.  The citations fill the rows' ``reference from`` column.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

RITTER = "Ritter (1892): front speed 2 sqrt(g H)"
STOKER = "Stoker (1957): bore speed on a wet bed"
MARTIN_MOYCE = "Martin & Moyce (1952), fig. 3, n^2 = 2 (as digitised in PySPH)"
EXACT = "exact solitary wave (Clamond & Dutykh 2013 method; theory.solitary.EXACT_FROUDE)"
GRIMSHAW = "Grimshaw (1971) third order"
HYDROSTATIC = "hydrostatic p = rho g (h - z)"


def _m(summary: dict[str, Any], *keys: str) -> float:
    node: Any = summary
    for key in keys:
        node = (node or {}).get(key) if isinstance(node, dict) else None
    return float(node) if isinstance(node, int | float) else math.nan


def _pressure(s):
    return 100.0 * _m(s, "pressure_error_rel"), 0.0


def _speed(s):
    return _m(s, "max_speed"), 0.0


def _speed_over_run(s):
    history = s.get("max_speed_history") or []
    speeds = [row[1] for row in history if isinstance(row, list | tuple) and len(row) > 1]
    return (max(speeds) if speeds else math.nan), 0.0


def _front_speed_ritter(s):
    return _m(s, "front_speed_over_ritter"), 1.0


def _front_martin_moyce(a: float, g: float = 9.81):
    """The front x/a at the end time against Martin & Moyce's at the same T."""

    def value(s):
        from isphflume.theory.dambreak import MARTIN_MOYCE_FRONT

        front = s.get("front") or []
        if not front:
            return math.nan, math.nan
        t, x = front[-1]
        big_t = t * math.sqrt(2.0 * g / a)
        data = MARTIN_MOYCE_FRONT
        if not data[0, 0] <= big_t <= data[-1, 0]:
            return x / a, math.nan
        return x / a, float(np.interp(big_t, data[:, 0], data[:, 1]))

    return value


def _front_stoker(s):
    """The late front speed against the theory's (Stoker on a wet bed), from the
    theoretical front track the run wrote beside its own."""
    theory = np.asarray(s.get("front_theory") or [], dtype=float)
    if theory.ndim != 2 or theory.shape[0] < 3:
        return math.nan, math.nan
    t = theory[:, 0]
    late = t > 0.5 * t[-1]
    speed = float(np.polyfit(t[late], theory[late, 1], 1)[0])
    return _m(s, "front_speed"), speed


def _celerity_exact(s):
    return _m(s, "measured", "celerity"), _m(s, "measured", "propagation", "celerity_exact")


def _celerity_grimshaw(s):
    return _m(s, "measured", "celerity"), _m(s, "theory", "celerity")


def _height_at(t: str):
    def value(s):
        return _m(s, "snapshots", t, "height"), _m(s, "theory", "height")

    return value


def _height_formed(s):
    return _m(s, "measured", "propagation", "height_at_formation"), _m(s, "theory", "height")


def _profile_at(t: str):
    def value(s):
        return _m(s, "snapshots", t, "profile_rms_error"), 0.0

    return value


def _u_error_exact_at(x: str):
    def value(s):
        return _m(s, "measured", "velocity_profile_error", x, "u_exact"), 0.0

    return value


def _volume(s):
    return _m(s, "budget", "volume_change_percent"), 0.0
