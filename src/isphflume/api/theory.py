"""The target solitary wave and the paddle that makes it, as one object of numbers and
fields (:class:`SolitaryTheory`; :func:`solitary_theory`, also reachable as
``isphflume.theory.solitary(...)``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from isphflume.theory.solitary import SolitaryWave
    from isphflume.theory.wavemaker import PaddleMotion


@dataclass(frozen=True)
class SolitaryTheory:
    """A target solitary wave and the piston paddle that makes it (SI units).

    ``celerity`` C (m/s), ``froude`` C / sqrt(g h), ``alpha`` (eq. 22), ``height`` H (m),
    ``decay_coefficient`` 2 alpha and ``decay_coefficient_stokes`` beta h (eq. 25);
    ``froude_exact`` and ``celerity_exact``: the exact (fully nonlinear) wave's, NaN
    outside eps = 0.1-0.7; ``stroke`` (m), ``duration`` (s) and ``paddle_velocity_max``
    (m/s) of Goring's paddle.  ``wave`` (:class:`~isphflume.theory.solitary.SolitaryWave`:
    eta, u, w at any x, z, t) and ``paddle`` (:class:`~isphflume.theory.wavemaker.PaddleMotion`)
    carry the fields.
    """

    depth: float
    epsilon: float
    order: int
    gravity: float
    start_fraction: float
    height: float
    celerity: float
    froude: float
    alpha: float
    decay_coefficient: float
    decay_coefficient_stokes: float
    froude_exact: float
    celerity_exact: float
    stroke: float
    duration: float
    paddle_velocity_max: float
    wave: SolitaryWave = field(repr=False, compare=False)
    paddle: PaddleMotion = field(repr=False, compare=False)

    def eta(self, x: Any, t: Any = 0.0) -> np.ndarray:
        """Free-surface elevation (m) of the generated wave at ``x`` (m from the paddle's
        rest position) and time ``t`` (s from the paddle's start), as in a flume run."""
        return self.wave.eta(x, t, x0=self.paddle.x0)

    def crest_position(self, t: Any) -> np.ndarray:
        """Crest x (m, from the paddle's rest position) of the generated wave at ``t`` (s)."""
        return self.paddle.crest_position(t)

    def as_dict(self) -> dict[str, float]:
        """The numbers (not ``wave`` and ``paddle``) as a plain dict."""
        return {
            k: getattr(self, k) for k in self.__dataclass_fields__ if k not in ("wave", "paddle")
        }


def solitary_theory(
    depth: float,
    epsilon: float,
    order: int = 3,
    gravity: float = 9.81,
    start_fraction: float = 0.002,
) -> SolitaryTheory:
    """The solitary wave of height ``epsilon`` * ``depth`` (m) and its paddle motion.

    ``order``: 3 (Grimshaw) or 1 (Boussinesq); ``gravity`` (m/s^2); ``start_fraction``:
    the paddle starts and stops where eta = this fraction of H.  Also reachable as
    ``isphflume.theory.solitary(depth=..., epsilon=...)``.  Raises ``ValueError`` for a
    depth <= 0 or an epsilon outside (0, 0.78].
    """
    from isphflume.theory.solitary import SolitaryWave, exact_values
    from isphflume.theory.wavemaker import paddle_motion

    if not (depth > 0 and math.isfinite(depth)):
        raise ValueError(f"depth = {depth!r} m: must be a finite number > 0")
    if not (0 < epsilon <= 0.78):
        raise ValueError(f"epsilon = {epsilon!r}: must lie in (0, 0.78]")
    if order not in (1, 3):
        raise ValueError(f"order = {order!r}: 1 or 3")
    wave = SolitaryWave(depth=depth, epsilon=epsilon, order=order, g=gravity)
    paddle = paddle_motion(wave, start_fraction=start_fraction)
    froude_exact, _ = exact_values(epsilon)
    return SolitaryTheory(
        depth=float(depth),
        epsilon=float(epsilon),
        order=int(order),
        gravity=float(gravity),
        start_fraction=float(start_fraction),
        height=wave.height,
        celerity=wave.celerity,
        froude=wave.froude,
        alpha=wave.alpha,
        decay_coefficient=wave.decay_coefficient,
        decay_coefficient_stokes=wave.decay_coefficient_stokes,
        froude_exact=froude_exact,
        celerity_exact=froude_exact * math.sqrt(gravity * depth),
        stroke=paddle.stroke,
        duration=paddle.duration,
        paddle_velocity_max=paddle.velocity_max,
        wave=wave,
        paddle=paddle,
    )
