"""Piston wavemaker for a solitary wave: Goring's (1978) method.

Goring, D. G. (1978), "Tsunamis -- the propagation of long waves onto a shelf", Report
KH-R-38, W. M. Keck Laboratory, Caltech. The paddle (a vertical piston at x = xi(t)) moves
with the depth-averaged fluid velocity of the target wave,

    d xi/dt = C eta(xi, t) / (h + eta(xi, t)),

which for a permanent wave (flux C eta) makes the volume the paddle sweeps equal to what the
wave carries: with X = xi - x0 - C t one has dX/dt = -C h/(h + eta), so the stroke is
S = int eta dX / h, the wave's volume per unit width over h (exactly, over the X range
the motion covers).

Positioning (flume coordinates, paddle starting at x = 0 at t = 0): the target wave's crest is
at x = C (t - t_c), with t_c = X_delta / C and eta(X_delta) = start_fraction * H, so at t = 0
the paddle sees eta = start_fraction * H on the wave's leading flank. The motion ends when the
paddle sees eta fall back to start_fraction * H behind the crest, i.e. when X = -X_delta.
Because the paddle itself advances with the wave, this happens at 2 t_c + S/C (not at 2 t_c),
and the crest passes the paddle at t_c + S/(2C), where the paddle velocity peaks at
C H/(h + H) = C eps/(1 + eps). The start fraction truncates the motion: the velocity at both
ends is C eta/(h + eta) with eta = start_fraction * H (about start_fraction of the peak), and
the stroke misses the volume of the two cut-off tails.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from isphflume.theory.solitary import SolitaryWave

__all__ = ["PaddleMotion", "StillPaddle", "paddle_motion", "placed_wave", "start_distance"]


def start_distance(wave: SolitaryWave, start_fraction: float) -> float:
    """X_delta (m) > 0 ahead of the crest where eta = start_fraction * H."""
    if not 0.0 < start_fraction < 1.0:
        raise ValueError(f"start_fraction must be in (0, 1), got {start_fraction}")
    target = start_fraction * wave.height
    # eta ~ 4 a1 h exp(-2 alpha X/h) in the tail: go well past that estimate for the bracket
    x_far = wave.depth / wave.alpha * (0.5 * np.log(4.0 / start_fraction) + 10.0)
    return float(brentq(lambda x: float(wave.eta(x)) - target, 0.0, x_far, xtol=1e-14))


@dataclass(frozen=True)
class PaddleMotion:
    """Goring piston-paddle trajectory for one solitary wave (SI units).

    Arrays (``n_samples`` points, uniform in time from 0 to ``duration``): ``t`` (s),
    ``position`` xi (m, paddle at 0 at t = 0), ``velocity`` (m/s), ``acceleration`` (m/s^2).
    Scalars: ``stroke`` total displacement (m), ``duration`` (s), ``velocity_max`` (m/s, when
    the crest passes the paddle), ``crest_time`` t_c (s; the target wave's crest is at x = 0
    then), ``crest_passes_paddle`` (s).
    """

    wave: SolitaryWave
    start_fraction: float
    t: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    stroke: float
    duration: float
    velocity_max: float
    crest_time: float
    crest_passes_paddle: float
    _dense: object = field(repr=False, compare=False)

    @property
    def x0(self) -> float:
        """Crest position of the target wave at t = 0 (m): -C t_c."""
        return -self.wave.celerity * self.crest_time

    def position_at(self, t: ArrayLike) -> np.ndarray:
        """Paddle position xi(t) (m): 0 before the start, the stroke after the end."""
        t = np.asarray(t, dtype=float)
        inside = np.clip(t, 0.0, self.duration)
        xi = np.asarray(self._dense(inside.ravel()), dtype=float).reshape(inside.shape)
        return np.where(t < 0.0, 0.0, np.where(t > self.duration, self.stroke, xi))

    def velocity_at(self, t: ArrayLike) -> np.ndarray:
        """Paddle velocity (m/s) from Goring's law at xi(t); 0 outside [0, duration]."""
        t = np.asarray(t, dtype=float)
        inside = np.clip(t, 0.0, self.duration)
        v = _paddle_velocity(self.wave, inside, self.position_at(inside), self.x0)
        return np.where((t < 0.0) | (t > self.duration), 0.0, v)

    def crest_position(self, t: ArrayLike) -> np.ndarray:
        """Theoretical crest x (m) of the generated wave, C (t - t_c), flume coordinates."""
        return self.wave.celerity * (np.asarray(t, dtype=float) - self.crest_time)


def _paddle_velocity(wave: SolitaryWave, t, xi, x0: float) -> np.ndarray:
    eta = wave.eta(xi, t, x0)
    return wave.celerity * eta / (wave.depth + eta)


def paddle_motion(
    wave: SolitaryWave, start_fraction: float = 0.002, n_samples: int = 2001
) -> PaddleMotion:
    """Integrate Goring's paddle law d xi/dt = C eta/(h + eta) for ``wave``.

    ``start_fraction``: eta/H seen by the paddle at the start and at the end of the motion.
    ``n_samples``: points of the returned arrays. Integration: solve_ivp (DOP853, rtol 1e-10)
    from xi(0) = 0 until the paddle sees eta = start_fraction * H behind the crest.
    """
    if n_samples < 2:
        raise ValueError(f"n_samples must be >= 2, got {n_samples}")
    c, h = wave.celerity, wave.depth
    x_delta = start_distance(wave, start_fraction)
    crest_time = x_delta / c
    x0 = -x_delta  # crest at x0 + C t, reaching x = 0 at t = crest_time

    def rhs(t, y):
        return _paddle_velocity(wave, t, y, x0)

    def behind(t, y):  # X = xi - x0 - C t reaches -X_delta: end of the motion
        return y[0] - x0 - c * t + x_delta

    behind.terminal = True
    behind.direction = -1

    def at_crest(t, y):  # X = 0: the crest passes the paddle
        return y[0] - x0 - c * t

    at_crest.direction = -1

    # The paddle needs 2 t_c + S/C with S < V/h; leave room.
    t_max = 2.0 * crest_time + 2.0 * wave.volume() / (h * c) + 10.0 * h / c
    sol = solve_ivp(
        rhs,
        (0.0, t_max),
        [0.0],
        method="DOP853",
        rtol=1e-10,
        atol=1e-12 * h,
        dense_output=True,
        events=(behind, at_crest),
    )
    if sol.status != 1 or len(sol.t_events[0]) != 1:
        raise RuntimeError(f"paddle integration did not reach the end of the wave: {sol.message}")
    duration = float(sol.t_events[0][0])
    crest_passes = float(sol.t_events[1][0])

    t = np.linspace(0.0, duration, n_samples)
    position = sol.sol(t)[0]
    eta = wave.eta(position, t, x0)
    velocity = c * eta / (h + eta)
    # a = d/dt [C eta/(h+eta)] = C h/(h+eta)^2 * eta_x * (xi' - C), with xi' - C = -C h/(h+eta)
    acceleration = -(c**2) * h**2 * wave.eta_slope(position, t, x0) / (h + eta) ** 3
    stroke = float(sol.y_events[0][0][0])

    def dense(tt):
        return sol.sol(tt)[0]

    return PaddleMotion(
        wave=wave,
        start_fraction=start_fraction,
        t=t,
        position=position,
        velocity=velocity,
        acceleration=acceleration,
        stroke=stroke,
        duration=duration,
        velocity_max=float(_paddle_velocity(wave, crest_passes, sol.sol(crest_passes)[0], x0)),
        crest_time=crest_time,
        crest_passes_paddle=crest_passes,
        _dense=dense,
    )


class StillPaddle(PaddleMotion):
    """The paddle of a flume whose wave is placed in it at t = 0 (``wave.generation =
    "initial"``): it stays at x = 0; ``crest_position`` is the placed wave's, x0 + C t."""

    def velocity_at(self, t: ArrayLike) -> np.ndarray:
        return np.zeros_like(np.asarray(t, dtype=float))


def placed_wave(wave: SolitaryWave, x0: float) -> StillPaddle:
    """The :class:`StillPaddle` of ``wave`` placed with its crest at ``x0`` (m) at t = 0:
    no stroke, no duration, crest_time -x0/C."""
    zeros = np.zeros(2)
    return StillPaddle(
        wave=wave,
        start_fraction=float(wave.eta(0.0, 0.0, x0)) / wave.height,
        t=zeros,
        position=zeros,
        velocity=zeros,
        acceleration=zeros,
        stroke=0.0,
        duration=0.0,
        velocity_max=0.0,
        crest_time=-x0 / wave.celerity,
        crest_passes_paddle=float("nan"),
        _dense=lambda tt: np.zeros_like(np.asarray(tt, dtype=float)),
    )
