"""Dam break: Ritter's dry-bed and Stoker's wet-bed shallow-water solutions, and the
Martin & Moyce (1952) collapsing-column experiment.

Shallow-water (long-wave) theory; SI units. The dam is at x = 0 with the reservoir of depth H
at x < 0; it is removed at t = 0. c0 = sqrt(g H).

* Ritter (1892), dry bed: still water H for x <= -c0 t; the rarefaction fan
  h = (2 c0 - x/t)^2 / (9 g) for -c0 t < x < 2 c0 t; dry beyond the front x = 2 c0 t.
* Stoker (1957), "Water Waves", ch. 10, wet bed of depth h0 downstream: the fan, then a
  constant state (h_m, u_m) from x = (u_m - c_m) t to the bore at x = S t, then h0. The
  intermediate state joins the fan's Riemann invariant u_m + 2 c_m = 2 c0 (c_m = sqrt(g h_m))
  to the bore's jump conditions (mass S (h_m - h0) = h_m u_m, momentum
  S h_m u_m = h_m u_m^2 + g (h_m^2 - h0^2)/2), which eliminate S to
  u_m = (h_m - h0) sqrt(g (h_m + h0) / (2 h_m h0)); h_m is found with brentq on (h0, H).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import brentq

__all__ = [
    "MARTIN_MOYCE_FRONT",
    "MARTIN_MOYCE_FRONT_SMALL",
    "martin_moyce_front",
    "ritter_depth",
    "ritter_front",
    "stoker_depth",
    "stoker_front",
    "stoker_state",
]


def _check(H: float, g: float) -> None:
    if not H > 0:
        raise ValueError(f"reservoir depth H must be > 0 m, got {H}")
    if not g > 0:
        raise ValueError(f"g must be > 0 m/s^2, got {g}")


def ritter_front(t: ArrayLike, H: float, g: float = 9.81) -> np.ndarray:
    """Dry-bed front position x = 2 sqrt(g H) t (m) at time t (s) (Ritter 1892)."""
    _check(H, g)
    return 2.0 * np.sqrt(g * H) * np.asarray(t, dtype=float)


def _fan_depth(x: np.ndarray, t: float, H: float, g: float) -> np.ndarray:
    return (2.0 * np.sqrt(g * H) - x / t) ** 2 / (9.0 * g)


def ritter_depth(x: ArrayLike, t: float, H: float, g: float = 9.81) -> np.ndarray:
    """Water depth (m) at x (m) and time t (s) >= 0 after a dam break onto a dry bed.

    Reservoir of depth H (m) at x < 0; at t = 0 the initial step is returned.
    """
    _check(H, g)
    x = np.asarray(x, dtype=float)
    if t <= 0:
        return np.where(x < 0.0, H, 0.0)
    c0 = np.sqrt(g * H)
    fan = _fan_depth(np.clip(x, -c0 * t, 2.0 * c0 * t), t, H, g)
    return np.where(x <= -c0 * t, H, np.where(x < 2.0 * c0 * t, fan, 0.0))


def stoker_state(H: float, h0: float, g: float = 9.81) -> tuple[float, float, float]:
    """Stoker's intermediate state behind the bore: (h_m (m), u_m (m/s), bore speed S (m/s)).

    Reservoir depth H (m), downstream depth 0 < h0 < H (m).
    """
    _check(H, g)
    if not 0.0 < h0 < H:
        raise ValueError(f"downstream depth h0 must be in (0, H) = (0, {H}) m, got {h0}")
    c0 = np.sqrt(g * H)

    def mismatch(hm: float) -> float:
        u_fan = 2.0 * (c0 - np.sqrt(g * hm))  # Riemann invariant through the fan
        u_bore = (hm - h0) * np.sqrt(g * (hm + h0) / (2.0 * hm * h0))  # bore jump conditions
        return u_fan - u_bore

    hm = float(brentq(mismatch, h0, H, xtol=1e-15 * H, rtol=1e-15))
    um = 2.0 * (c0 - np.sqrt(g * hm))
    speed = hm * um / (hm - h0)
    return hm, float(um), float(speed)


def stoker_front(t: ArrayLike, H: float, h0: float, g: float = 9.81) -> np.ndarray:
    """Bore position x = S t (m) at time t (s) for a dam break onto water of depth h0 (m)."""
    _, _, speed = stoker_state(H, h0, g)
    return speed * np.asarray(t, dtype=float)


def stoker_depth(x: ArrayLike, t: float, H: float, h0: float, g: float = 9.81) -> np.ndarray:
    """Water depth (m) at x (m), time t (s) >= 0 after a dam break onto a wet bed (Stoker 1957).

    Reservoir depth H (m) at x < 0, downstream depth 0 < h0 < H (m) at x > 0.
    """
    hm, um, speed = stoker_state(H, h0, g)
    x = np.asarray(x, dtype=float)
    if t <= 0:
        return np.where(x < 0.0, H, h0)
    c0, cm = np.sqrt(g * H), np.sqrt(g * hm)
    x_fan_end = (um - cm) * t
    fan = _fan_depth(np.clip(x, -c0 * t, x_fan_end), t, H, g)
    return np.where(
        x <= -c0 * t,
        H,
        np.where(x <= x_fan_end, fan, np.where(x <= speed * t, hm, h0)),
    )


# Martin, J. C. & Moyce, W. J. (1952), "Part IV. An experimental study of the collapse of
# liquid columns on a rigid horizontal plane", Phil. Trans. R. Soc. Lond. A 244, 312-324,
# fig. 3, n^2 = 2 (column of width a and height n^2 a = 2a). Values as digitised in PySPH,
# github.com/pypr/pysph, pysph/examples/db_exp_data.py (mm_data_2 for a = 2.25 in,
# mm_data_1 for a = 1.125 in). Columns: T = t sqrt(2 g / a) (= n t sqrt(g/a)) and
# Z = x_front / a, x measured from the wall behind the column (the column occupies 0 <= x <= a
# at T = 0, so Z starts at 1).
MARTIN_MOYCE_FRONT = np.array(
    [
        [0.832, 1.217],
        [1.219, 1.474],
        [1.997, 2.292],
        [2.547, 2.995],
        [3.345, 4.134],
        [4.034, 4.944],
        [4.418, 5.881],
        [5.091, 6.980],
        [5.685, 7.945],
        [6.306, 8.966],
        [6.822, 9.986],
        [7.439, 10.963],
        [8.031, 11.977],
        [8.633, 13.005],
        [9.237, 13.970],
    ]
)
"""Martin & Moyce (1952) surge front, n^2 = 2, a = 2.25 in: columns (T, Z), see above."""

MARTIN_MOYCE_FRONT_SMALL = np.array(
    [
        [0.849, 1.245],
        [1.212, 1.443],
        [1.602, 1.884],
        [2.283, 2.689],
        [2.950, 3.728],
        [3.598, 4.528],
        [3.905, 4.999],
        [4.592, 5.841],
        [4.961, 6.271],
        [5.316, 6.717],
    ]
)
"""Martin & Moyce (1952) surge front, n^2 = 2, a = 1.125 in: columns (T, Z)."""


def martin_moyce_front(
    a: float, g: float = 9.81, data: np.ndarray = MARTIN_MOYCE_FRONT
) -> tuple[np.ndarray, np.ndarray]:
    """Martin & Moyce's front in dimensional form for a column of width a (m), height 2a.

    Returns (t (s), x (m)) with t = T / sqrt(2 g / a) and x = Z a, x measured from the wall
    behind the column (subtract a for the distance from the initial column face).
    """
    if not a > 0:
        raise ValueError(f"column width a must be > 0 m, got {a}")
    data = np.asarray(data, dtype=float)
    return data[:, 0] / np.sqrt(2.0 * g / a), data[:, 1] * a
