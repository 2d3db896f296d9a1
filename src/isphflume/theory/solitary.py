"""Solitary wave on water of constant depth: first order and Grimshaw's third order.

Coordinates (SI units throughout): x horizontal in the direction of travel (m), z upward
from the bed (m, 0 <= z <= h + eta), t time (s). The crest is at x = x0 + C t and
X = x - x0 - C t is the distance ahead of the crest.

Third order (Grimshaw 1971, J. Fluid Mech. 46, 611-622; the same series as the first three
orders of Fenton 1972, J. Fluid Mech. 53, 257-271), as in Farhadi et al. (2016), section 6:

* eta (eq. 21), C (eq. 23) and u (eq. 24) are used as the paper prints them.
* alpha (eq. 22): the paper prints sqrt(3/4 eps (1 - 5/8 eps + 71/128 eps^2)); the correct
  form has the bracket *outside* the root, alpha = sqrt(3 eps/4) (1 - 5/8 eps + 71/128 eps^2),
  as in Grimshaw/Fenton and in open-source implementations (OpenFOAM's
  ``GrimshawWaveModel.C``, IH-Cantabria; REEF3D's ``wave_lib_solitary_3rd``). Only this form
  agrees with Stokes' relation (eq. 25): expanding tan(beta h)/(beta h) = F^2 with eq. 23
  gives beta h = sqrt(3 eps) (1 - 5/8 eps + 71/128 eps^2) + O(eps^(7/2)) = 2 alpha.
* w (eq. 24): in the paper's eps^3 bracket only the constant -49/640 is right; every other
  term in that bracket has the wrong sign. The form used here,

      w/sqrt(gh) = sqrt(3 eps) (z/h) s^2 q [ eps + eps^2 (-3/8 - 2 s^2 + (z/h)^2 (-1/2 + 3/2 s^2))
                   + eps^3 (-49/640 + 17/20 s^2 + 18/5 s^4 + (z/h)^2 (13/16 + 25/16 s^2 - 15/2 s^4)
                   + (z/h)^4 (3/40 - 9/8 s^2 + 27/16 s^4)) ],

  was derived from u (eq. 24) and alpha via continuity, w = -int_0^z du/dx dz (which also
  gives w = 0 on the bed), expanded to O(eps^3) in the bracket (sympy). It agrees term by
  term with the Fenton (1972) third-order ``fent3`` routine in a public Fortran Boussinesq
  code (coefficients v0, v1, v2) found while checking.

First order (Boussinesq 1872 / Rayleigh 1876): eta = H sech^2(alpha X/h), alpha = sqrt(3 eps/4),
C = sqrt(g h (1 + eps)). The velocity used is the depth-uniform long-wave velocity
u = C eta/(h + eta) (leading term sqrt(gh) eps s^2), with w = -z du/dx from continuity. With
this pair the flux int_0^{h+eta} u dz = C eta and the kinematic surface condition hold exactly,
so Goring's paddle (d xi/dt = u) is exactly the fluid velocity of this theory.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import brentq

__all__ = [
    "EPSILON_MAX",
    "EPSILON_SERIES_RANGE",
    "EXACT_FROUDE",
    "exact_values",
    "SolitaryWave",
    "stokes_decay",
]

#: Largest eps = H/h accepted: the classical highest solitary wave H/h = 0.78 (McCowan 1894).
EPSILON_MAX = 0.78

#: Grimshaw's series is "well suited for eps < 0.5" (Farhadi et al. 2016, section 6).
EPSILON_SERIES_RANGE = 0.5

#: Exact (fully nonlinear, irrotational) solitary waves: columns eps = H/h, Froude number
#: F = C/sqrt(gh), and the outskirts decay coefficient beta h from Stokes' relation (eq. 25)
#: with that F. Produced by ``validation/exact_solitary.py`` (run it to regenerate or extend
#: the table; it also prints eps = 0.15, 0.25, ...): the Babenko equation solved by
#: Petviashvili iterations, pseudo-spectral with 8192 modes and iteration tolerance 1e-14,
#: F root-found so that max(eta)/h = eps -- the method of Clamond & Dutykh, "Fast accurate
#: computation of the fully nonlinear solitary surface gravity waves", Computers & Fluids 84
#: (2013) 35-38 (arXiv:1302.1812), and "Efficient computation of steady solitary gravity
#: waves", Wave Motion 51 (2014) 86-99. Not copied from a table. The script reproduces these
#: 10-digit values to < 5e-11 (rounding), and doubling the modes leaves them unchanged; the
#: method is ~15-digit accurate per its authors. These are the same exact waves that
#: Byatt-Smith & Longuet-Higgins (1976), Proc. R. Soc. A 350, 175-189, computed and that
#: Farhadi et al. (2016) plot as stars in fig. 13.
EXACT_FROUDE = np.array(
    [
        # eps, F, beta h
        [0.1, 1.0485482186, 0.5162485485],
        [0.2, 1.0943445017, 0.6920575879],
        [0.3, 1.1375230166, 0.8070753584],
        [0.4, 1.1780751582, 0.8905245125],
        [0.5, 1.2157794508, 0.9539040756],
        [0.6, 1.2499911484, 1.0027004531],
        [0.7, 1.2788751923, 1.0388171485],
    ]
)


def exact_values(epsilon: float) -> tuple[float, float]:
    """(F, beta h) of the exact solitary wave of height ``epsilon`` = H/h: a cubic spline
    through theory.solitary.EXACT_FROUDE (exact at the tabulated eps = 0.1, ..., 0.7);
    (NaN, NaN) outside that range."""
    from scipy.interpolate import CubicSpline

    eps = EXACT_FROUDE[:, 0]
    if not eps[0] - 1e-12 <= epsilon <= eps[-1] + 1e-12:
        return float("nan"), float("nan")
    hit = np.flatnonzero(np.abs(eps - epsilon) < 1e-9)
    if hit.size:
        return float(EXACT_FROUDE[hit[0], 1]), float(EXACT_FROUDE[hit[0], 2])
    f = CubicSpline(eps, EXACT_FROUDE[:, 1])(epsilon)
    b = CubicSpline(eps, EXACT_FROUDE[:, 2])(epsilon)
    return float(f), float(b)


def stokes_decay(froude: float) -> float:
    """Outskirts decay coefficient beta h (dimensionless) from Stokes' relation (eq. 25).

    Solves F^2 = tan(beta h)/(beta h) for beta h on (0, pi/2) with a bracketed root finder; the
    exact wave's elevation decays as exp(-beta |X|) far from the crest.

    Raises ValueError for F <= 1 (a solitary wave is supercritical).
    """
    f = float(froude)
    if not np.isfinite(f) or f <= 1.0:
        raise ValueError(
            f"Stokes' relation F^2 = tan(beta h)/(beta h) needs a Froude number F > 1 "
            f"(a solitary wave is supercritical), got F = {froude}"
        )
    f2 = f * f
    # tan(b)/b - F^2 rises monotonically from 1 - F^2 < 0 at b -> 0 to +inf at b -> pi/2.
    lo, hi = 1e-12, np.pi / 2 - 1e-12
    return float(brentq(lambda b: np.tan(b) / b - f2, lo, hi, xtol=1e-15, rtol=1e-15))


def _sech2(xi: np.ndarray) -> np.ndarray:
    """sech^2(xi), written so that large |xi| underflows to 0 instead of overflowing."""
    e = np.exp(-2.0 * np.abs(xi))
    return 4.0 * e / (1.0 + e) ** 2


class WaveScales:
    """What every solitary-wave class derives from its ``depth`` h (m), ``epsilon`` and
    ``g`` (m/s^2): the height and the shallow-water speed."""

    depth: float
    epsilon: float
    g: float

    @property
    def height(self) -> float:
        """Wave height H = eps h above the still water level (m)."""
        return self.epsilon * self.depth

    @property
    def shallow_water_speed(self) -> float:
        """sqrt(g h) (m/s)."""
        return float(np.sqrt(self.g * self.depth))


@dataclass(frozen=True)
class SolitaryWave(WaveScales):
    """A solitary wave of height H = eps h on still-water depth h.

    Parameters: ``depth`` h (m), ``epsilon`` eps = H/h (dimensionless, 0 < eps <= 0.78),
    ``order`` 1 (Boussinesq) or 3 (Grimshaw, default), ``g`` gravity (m/s^2).
    """

    depth: float
    epsilon: float
    order: int = 3
    g: float = 9.81

    def __post_init__(self) -> None:
        if not (np.isfinite(self.depth) and self.depth > 0):
            raise ValueError(f"depth must be > 0 m, got {self.depth}")
        if not (np.isfinite(self.epsilon) and 0 < self.epsilon <= EPSILON_MAX):
            raise ValueError(f"epsilon = H/h must be in (0, {EPSILON_MAX}], got {self.epsilon}")
        if self.order not in (1, 3):
            raise ValueError(f"order must be 1 or 3, got {self.order}")
        if not (np.isfinite(self.g) and self.g > 0):
            raise ValueError(f"g must be > 0 m/s^2, got {self.g}")

    # ----------------------------------------------------------------- wave parameters
    @property
    def celerity(self) -> float:
        """Wave speed C (m/s): eq. 23 at third order, sqrt(g h (1 + eps)) at first order."""
        e = self.epsilon
        if self.order == 1:
            return self.shallow_water_speed * float(np.sqrt(1.0 + e))
        return self.shallow_water_speed * float(
            np.sqrt(1.0 + e - e**2 / 20.0 - 3.0 * e**3 / 70.0)  # eq. 23
        )

    @property
    def froude(self) -> float:
        """Froude number F = C/sqrt(g h) (dimensionless)."""
        return self.celerity / self.shallow_water_speed

    @property
    def alpha(self) -> float:
        """Dimensionless wave number alpha: the profile varies with alpha X/h.

        Third order: sqrt(3 eps/4) (1 - 5/8 eps + 71/128 eps^2) -- eq. 22 with the bracket
        outside the square root (the paper's print has it inside; see the module docstring).
        """
        e = self.epsilon
        alpha1 = float(np.sqrt(0.75 * e))
        if self.order == 1:
            return alpha1
        return alpha1 * (1.0 - 5.0 * e / 8.0 + 71.0 * e**2 / 128.0)  # eq. 22 (corrected)

    @property
    def decay_coefficient(self) -> float:
        """Outskirts decay coefficient 2 alpha (dimensionless, = beta h of fig. 13b).

        Far from the crest eta ~ exp(-2 alpha |X|/h).
        """
        return 2.0 * self.alpha

    @property
    def decay_coefficient_stokes(self) -> float:
        """beta h from Stokes' relation (eq. 25) with this theory's Froude number."""
        return stokes_decay(self.froude)

    # ----------------------------------------------------------------- profile
    def _series(self) -> tuple[float, float, float]:
        """eta/h = a1 s^2 + a2 s^4 + a3 s^6 (eq. 21 rewritten with q^2 = 1 - s^2)."""
        e = self.epsilon
        if self.order == 1:
            return e, 0.0, 0.0
        a1 = e - 0.75 * e**2 + 5.0 / 8.0 * e**3
        a2 = 0.75 * e**2 - (5.0 / 8.0 + 101.0 / 80.0) * e**3
        a3 = 101.0 / 80.0 * e**3
        return a1, a2, a3

    def phase(self, x: ArrayLike, t: ArrayLike = 0.0, x0: float = 0.0) -> np.ndarray:
        """X = x - x0 - C t (m), the distance ahead of the crest."""
        return np.asarray(x, dtype=float) - x0 - self.celerity * np.asarray(t, dtype=float)

    def _s2q(self, x: ArrayLike, t: ArrayLike, x0: float) -> tuple[np.ndarray, np.ndarray]:
        xi = self.alpha * self.phase(x, t, x0) / self.depth
        return _sech2(xi), np.tanh(xi)

    def eta(self, x: ArrayLike, t: ArrayLike = 0.0, x0: float = 0.0) -> np.ndarray:
        """Free-surface elevation above still water (m) at x (m), t (s); crest at x0 + C t.

        Third order: eq. 21. First order: H sech^2(alpha X/h).
        """
        s2, q = self._s2q(x, t, x0)
        e = self.epsilon
        if self.order == 1:
            return self.height * s2
        q2 = q * q
        return self.depth * (  # eq. 21
            e * s2
            - 0.75 * e**2 * s2 * q2
            + e**3 * (5.0 / 8.0 * s2 * q2 - 101.0 / 80.0 * s2**2 * q2)
        )

    def eta_slope(self, x: ArrayLike, t: ArrayLike = 0.0, x0: float = 0.0) -> np.ndarray:
        """Surface slope d eta/dx (dimensionless), analytic derivative of eta."""
        s2, q = self._s2q(x, t, x0)
        a1, a2, a3 = self._series()
        # d(s^2n)/d xi = -2n s^2n q, and d xi/dx = alpha/h
        return -self.alpha * q * (2 * a1 * s2 + 4 * a2 * s2**2 + 6 * a3 * s2**3)

    def volume(
        self,
        x_min: float = -np.inf,
        x_max: float = np.inf,
        t: float = 0.0,
        x0: float = 0.0,
    ) -> float:
        """Excess volume per unit width int_{x_min}^{x_max} eta dx (m^2), analytic.

        With the defaults, the whole wave: h^2/alpha (2 a1 + 4/3 a2 + 16/15 a3), which is
        2 H h/alpha = 4 h^2 sqrt(eps/3) at first order.
        """
        a1, a2, a3 = self._series()
        scale = self.depth**2 / self.alpha

        def primitive(x: float) -> float:
            # int_0^xi sech^2n: q, q - q^3/3, q - 2q^3/3 + q^5/5 (q = tanh xi)
            q = float(np.tanh(self.alpha * float(self.phase(x, t, x0)) / self.depth))
            return scale * (a1 * q + a2 * (q - q**3 / 3) + a3 * (q - 2 * q**3 / 3 + q**5 / 5))

        return primitive(x_max) - primitive(x_min)

    # ----------------------------------------------------------------- velocity field
    def u(self, x: ArrayLike, z: ArrayLike, t: ArrayLike = 0.0, x0: float = 0.0) -> np.ndarray:
        """Horizontal fluid velocity (m/s) at x (m), height z above the bed (m), time t (s).

        Third order: eq. 24. First order: C eta/(h + eta) (depth uniform).
        """
        if self.order == 1:
            eta = self.eta(x, t, x0)
            return self.celerity * eta / (self.depth + eta) + 0.0 * np.asarray(z, dtype=float)
        s2, q = self._s2q(x, t, x0)
        q2 = q * q
        zz = (np.asarray(z, dtype=float) / self.depth) ** 2
        e = self.epsilon
        u_nd = (  # eq. 24, u
            e * s2
            + e**2 * (-0.75 * s2 + s2 * q2 + zz * (0.75 * s2 - 2.25 * s2 * q2))
            + e**3
            * (
                21.0 / 40.0 * s2
                - s2 * q2
                - 1.2 * s2**2 * q2
                + zz * (-2.25 * s2 + 3.75 * s2 * q2 + 7.5 * s2**2 * q2)
                + zz**2 * (3.0 / 8.0 * s2 - 45.0 / 16.0 * s2**2 * q2)
            )
        )
        return self.shallow_water_speed * u_nd

    def velocity(
        self, x: ArrayLike, z: ArrayLike, t: ArrayLike = 0.0, x0: float = 0.0
    ) -> tuple[np.ndarray, np.ndarray]:
        """(u, w) (m/s): :meth:`u` and :meth:`w` together, as the exact wave gives them."""
        return self.u(x, z, t, x0), self.w(x, z, t, x0)

    def w(self, x: ArrayLike, z: ArrayLike, t: ArrayLike = 0.0, x0: float = 0.0) -> np.ndarray:
        """Vertical fluid velocity (m/s) at x (m), height z above the bed (m), time t (s).

        Third order: eq. 24 with the eps^3 bracket corrected (module docstring).
        First order: -z du/dx of u = C eta/(h + eta).
        """
        zeta = np.asarray(z, dtype=float) / self.depth
        if self.order == 1:
            eta = self.eta(x, t, x0)
            du_dx = self.celerity * self.depth * self.eta_slope(x, t, x0) / (self.depth + eta) ** 2
            return -zeta * self.depth * du_dx
        s2, q = self._s2q(x, t, x0)
        zz = zeta**2
        e = self.epsilon
        bracket = (
            e
            + e**2 * (-3.0 / 8.0 - 2.0 * s2 + zz * (-0.5 + 1.5 * s2))
            + e**3
            * (
                -49.0 / 640.0
                + 17.0 / 20.0 * s2
                + 18.0 / 5.0 * s2**2
                + zz * (13.0 / 16.0 + 25.0 / 16.0 * s2 - 7.5 * s2**2)
                + zz**2 * (3.0 / 40.0 - 9.0 / 8.0 * s2 + 27.0 / 16.0 * s2**2)
            )
        )
        return self.shallow_water_speed * np.sqrt(3.0 * e) * zeta * s2 * q * bracket  # eq. 24, w

    def flux(self, x: ArrayLike, t: ArrayLike = 0.0, x0: float = 0.0) -> np.ndarray:
        """Depth-integrated horizontal flux int_0^{h+eta} u dz (m^2/s), analytic in z."""
        eta = self.eta(x, t, x0)
        depth = self.depth + eta
        if self.order == 1:
            return self.celerity * eta
        s2, q = self._s2q(x, t, x0)
        q2 = q * q
        e = self.epsilon
        d = depth / self.depth  # total depth / h; int zeta^2 = d^3/3, int zeta^4 = d^5/5
        flux_nd = (
            e * s2 * d
            + e**2 * ((-0.75 * s2 + s2 * q2) * d + (0.75 * s2 - 2.25 * s2 * q2) * d**3 / 3)
            + e**3
            * (
                (21.0 / 40.0 * s2 - s2 * q2 - 1.2 * s2**2 * q2) * d
                + (-2.25 * s2 + 3.75 * s2 * q2 + 7.5 * s2**2 * q2) * d**3 / 3
                + (3.0 / 8.0 * s2 - 45.0 / 16.0 * s2**2 * q2) * d**5 / 5
            )
        )
        return self.shallow_water_speed * self.depth * flux_nd
