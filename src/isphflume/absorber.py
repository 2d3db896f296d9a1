"""An absorbing end: a damping zone before the end wall (``flume.absorber_wavelengths``).

Over x_start <= x <= x_end the fluid's velocity is relaxed towards rest after each
step's projection, u <- u exp(-dt sigma(x)) (w likewise), with the smooth ramp
sigma(x) = sigma_max s^2, s = (x - x_start) / (x_end - x_start), so that the zone's
entrance does not itself reflect.  It is a force outside the equations of motion: off
by default, counted in ``summary.json`` (``corrections.absorber``, particle-steps
damped) and bounded by ``tests/test_absorber.py``; :func:`reflection` measures what it
leaves (``validation/absorber.py``).

The rate is fixed by a criterion, not fitted to the reflection it gives:
:data:`CROSSINGS_E_FOLDS` e-folds of the crest over one crossing of the zone by the
linear estimate.  With the velocity damped at the rate sigma and half the wave's energy
kinetic, E decays at sigma; a solitary wave's energy goes as H^(3/2), so its height
decays at 2 sigma / 3.  Crossing the zone at the celerity c takes L / c and
integrates sigma to sigma_max L / (3 c): the height falls by exp(-2 sigma_max L / (9 c)).
Three e-folds (a crest 5 % of its height on the far side, before the wall reflects it
back through the zone once more) give sigma_max = 13.5 c / L.

The zone's length is set in wavelengths of the target wave, the effective wavelength
2 pi h / alpha of a solitary wave (alpha the shape factor of its sech^2; for the
paper's wave, h = 0.2 m and eps = 0.3: 3.1 m).  Units: m, s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: e-folds of the crest's height on one crossing of the zone (the linear estimate above)
CROSSINGS_E_FOLDS = 3.0


def damping_rate(celerity: float, length: float) -> float:
    """sigma_max (1/s) for a zone ``length`` (m) long and a wave of ``celerity`` (m/s):
    CROSSINGS_E_FOLDS e-folds of its height on one crossing, sigma_max = 9 n c / (2 L)."""
    return 4.5 * CROSSINGS_E_FOLDS * celerity / length


def solitary_wavelength(depth: float, alpha: float) -> float:
    """A solitary wave's effective wavelength 2 pi h / alpha (m): h the depth (m), alpha
    the shape factor of eta = H sech^2(alpha x / h)."""
    return 2.0 * math.pi * depth / alpha


@dataclass(frozen=True)
class Absorber:
    """The damping zone x_start..x_end (m) and its largest rate sigma_max (1/s)."""

    x_start: float
    x_end: float
    sigma_max: float

    def __post_init__(self) -> None:
        if not (self.x_end > self.x_start and self.sigma_max > 0):
            raise ValueError(
                f"absorber: need x_end > x_start and sigma_max > 0, got {self.x_start:g}"
                f" .. {self.x_end:g} m and {self.sigma_max:g} 1/s"
            )

    def rate(self, x: np.ndarray) -> np.ndarray:
        """sigma(x) = sigma_max s^2 inside the zone, 0 outside (1/s)."""
        s = np.clip((x - self.x_start) / (self.x_end - self.x_start), 0.0, 1.0)
        return self.sigma_max * s**2

    def damp(self, x, u, w, fluid, dt: float) -> int:
        """u, w <- u, w exp(-dt sigma(x)) on the fluid in the zone (in place); returns how
        many particles it damped."""
        inside = fluid & (x >= self.x_start)
        factor = np.exp(-dt * self.rate(x[inside]))
        u[inside] *= factor
        w[inside] *= factor
        return int(inside.sum())


def reflection(t: np.ndarray, eta: np.ndarray, x_gauge: float, x_wall: float, c: float):
    """(incident height, its time, reflected height, K_r = reflected / incident) at a
    gauge ``x_gauge`` from its eta(t) (m, s), the wall at ``x_wall`` (m), the wave's
    celerity ``c`` (m/s).  The reflected height is the largest eta within 2.5 s of the
    time the incident crest needs to reach the wall and come back at c (nan where the
    record ends before that window).  The incident crest is the largest eta within 2 s
    of the first time eta passes 0.3 of its largest value (a wall's reflection can be
    the higher of the two at a gauge)."""
    first = float(t[np.argmax(eta > 0.3 * eta.max())])
    early = t < first + 2.0
    k = int(np.argmax(np.where(early, eta, -np.inf)))
    back = t[k] + 2.0 * (x_wall - x_gauge) / c
    window = (t > back - 2.5) & (t < back + 2.5)
    if not window.any():
        return float(eta[k]), float(t[k]), float("nan"), float("nan")
    reflected = float(eta[window].max())
    return float(eta[k]), float(t[k]), reflected, reflected / float(eta[k])


__all__ = [
    "Absorber",
    "CROSSINGS_E_FOLDS",
    "damping_rate",
    "reflection",
    "solitary_wavelength",
]
