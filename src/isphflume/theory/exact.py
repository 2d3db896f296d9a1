"""The exact (fully nonlinear, irrotational) solitary wave, and a paddle wave made of it.

Solves the Babenko equation for a solitary gravity wave on water of depth h by Petviashvili
iterations with a pseudo-spectral (FFT) discretisation (Clamond & Dutykh, Computers &
Fluids 84 (2013) 35-38; Wave Motion 51 (2014) 86-99). In units with g = h = 1 and the
conformal variable xi (the fluid maps onto a strip of unit depth), the surface elevation
eta(xi) of the wave of Froude number F = C/sqrt(gh) satisfies

    F^2 Ceta - eta = 1/2 C(eta^2) + eta Ceta,      C: the operator with symbol k coth(k).

On the surface the conformal map has dx/dxi = 1 + C eta (the real part of dz/dzeta there;
C has symbol 1 at k = 0, so a long wave stretches the strip by 1 + eta in both directions),
which gives eta as a function of the physical x.  ``validation/exact_solitary.py`` prints
the table of F against eps that ``theory.solitary.EXACT_FROUDE`` holds.

:class:`ExactSolitaryWave` is that wave as the target of Goring's paddle
(``wave.paddle = "exact"``): its celerity, its profile eta(x - C t) (a cubic spline through
the spectral solution), its slope and volume, and its velocity field u, w (the flow under
the wave from the same conformal map, :class:`ConformalMap`): the reference the flume's
velocity profiles are measured against beside Grimshaw's series.  Units: m, s.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike
from scipy.interpolate import CubicSpline
from scipy.optimize import brentq

from isphflume.theory.solitary import EPSILON_MAX, WaveScales, stokes_decay

__all__ = [
    "BabenkoSolver",
    "ConformalMap",
    "ExactSolitaryWave",
    "conformal_map",
    "exact_froude",
    "exact_profile",
]


def trend(froude: float) -> float:
    """kd on (0, pi/2) with sin(kd)/kd = F^2 cos(kd): the far-field decay rate, 1/h."""
    f2 = froude * froude
    return float(brentq(lambda b: np.sinc(b / np.pi) - f2 * np.cos(b), 1e-9, 1.5))


class BabenkoSolver:
    """Pseudo-spectral Petviashvili solver of the Babenko equation on one fixed grid.

    The half-length of the periodic domain is ``digits`` ln(10)/kd for the decay rate kd of
    ``froude_guess``, so the wave has decayed by ~10^-digits at the ends.
    """

    def __init__(self, froude_guess: float, modes: int = 8192, digits: float = 17.0) -> None:
        if modes % 2:
            raise ValueError(f"modes must be even, got {modes}")
        self.kd = trend(froude_guess)
        self.half_length = digits * np.log(10.0) / self.kd
        self.dxi = 2.0 * self.half_length / modes
        self.xi = np.arange(1 - modes // 2, modes // 2 + 1) * self.dxi  # xi = 0 at modes/2 - 1
        k = 2.0 * np.pi * np.fft.fftfreq(modes, d=self.dxi)
        c_op = np.ones(modes)
        nonzero = k != 0
        c_op[nonzero] = k[nonzero] / np.tanh(k[nonzero])
        self.c_op = c_op

    def kdv_guess(self, froude: float) -> np.ndarray:
        return (froude**2 - 1.0) / np.cosh(0.5 * trend(froude) * self.xi) ** 2

    def solve(
        self,
        froude: float,
        eta: np.ndarray | None = None,
        tol: float = 1e-14,
        max_iterations: int = 5000,
    ) -> tuple[np.ndarray, int]:
        """eta(xi)/h of the wave of Froude number F, and the number of iterations taken.

        Stops when max |eta_new - eta| < tol (l_inf, in units of h).
        """
        f2 = froude * froude
        lin = f2 * self.c_op - 1.0
        eta = self.kdv_guess(froude) if eta is None else eta.copy()
        fft, ifft = np.fft.fft, np.fft.ifft
        for iteration in range(1, max_iterations + 1):
            eta_hat = fft(eta)
            c_eta = ifft(self.c_op * eta_hat).real
            nonlin_hat = 0.5 * self.c_op * fft(eta * eta) + fft(eta * c_eta)
            s = (np.vdot(eta_hat, lin * eta_hat) / np.vdot(eta_hat, nonlin_hat)).real
            new = ifft(s * s * nonlin_hat / lin).real
            change = float(np.max(np.abs(new - eta)))
            eta = new
            if change < tol:
                return eta, iteration
        raise RuntimeError(
            f"Petviashvili iterations did not reach tol = {tol:g} in {max_iterations}"
            f" iterations for F = {froude} (last change {change:.3g})"
        )


def grimshaw_froude(eps: float) -> float:
    """Third-order estimate F^2 = 1 + eps - eps^2/20 - 3 eps^3/70 (Grimshaw 1971)."""
    return float(np.sqrt(1.0 + eps - eps**2 / 20.0 - 3.0 * eps**3 / 70.0))


def exact_froude(
    eps: float, modes: int = 8192, tol: float = 1e-14, ftol: float = 1e-13
) -> tuple[float, float, int]:
    """F of the exact wave with max eta/h = eps; also the achieved max eta/h and the total
    number of Petviashvili iterations (all secant steps)."""
    if not 0 < eps < 0.79:
        raise ValueError(f"eps = H/h must be in (0, 0.79), got {eps}")
    f0 = grimshaw_froude(eps)
    solver = BabenkoSolver(f0, modes=modes)
    eta0, n0 = solver.solve(f0, tol=tol)
    f1 = f0 - 0.25 * (f0 - 1.0) * eps * 0.05  # a second point a little below the estimate
    eta1, n1 = solver.solve(f1, eta0, tol=tol)
    g0, g1 = eta0.max() - eps, eta1.max() - eps
    total = n0 + n1
    for _ in range(50):
        if g1 == g0:
            break
        f2 = f1 - g1 * (f1 - f0) / (g1 - g0)
        eta2, n2 = solver.solve(f2, eta1, tol=tol)
        total += n2
        f0, g0, f1, g1, eta1 = f1, g1, f2, eta2.max() - eps, eta2
        if abs(f1 - f0) < ftol:
            break
    else:
        raise RuntimeError(f"secant iterations for F did not converge at eps = {eps}")
    return f1, float(eta1.max()), total


@lru_cache(maxsize=32)
def _exact_solution(epsilon: float, modes: int) -> tuple[float, BabenkoSolver, np.ndarray]:
    """(F, the solver on its grid, eta(xi)/h) of the exact wave of height ``epsilon``."""
    froude, _, _ = exact_froude(epsilon, modes=modes)
    solver = BabenkoSolver(froude, modes=modes)
    eta, _ = solver.solve(froude)
    return froude, solver, eta


@lru_cache(maxsize=32)
def exact_profile(epsilon: float, modes: int = 4096) -> tuple[float, np.ndarray, np.ndarray]:
    """(F, x/h, eta/h) of the exact wave of height ``epsilon`` = H/h, crest at x = 0: the
    spectral solution mapped to the physical x, over the periodic domain's half-length
    either side."""
    froude, solver, eta = _exact_solution(epsilon, modes)
    x = _surface_x(solver, eta)
    return froude, x - x[int(np.argmax(eta))], eta


def _surface_x(solver: BabenkoSolver, eta: np.ndarray) -> np.ndarray:
    """x/h of the surface points xi of the spectral grid: x = (1 + mean eta) xi + X(xi), X
    the harmonic conjugate of eta's varying part (symbol -i coth k), so that
    dx/dxi = 1 + C eta, spectrally exact (up to the constant of x)."""
    k = 2.0 * np.pi * np.fft.fftfreq(eta.size, d=solver.dxi)
    eta_hat = np.fft.fft(eta)
    conjugate = np.zeros_like(eta_hat)
    nonzero = k != 0
    conjugate[nonzero] = -1j * eta_hat[nonzero] / np.tanh(k[nonzero])
    mean = eta_hat[0].real / eta.size
    return (1.0 + mean) * solver.xi + np.fft.ifft(conjugate).real


class ConformalMap:
    """The exact wave's flow: the conformal map z(zeta) of the unit strip -1 <= Im zeta <= 0
    onto the fluid under the wave (units g = h = 1, crest at x = 0, still level y = 0, bed
    y = -1), and the velocity it carries.

    With eta(xi) = sum_k a_k exp(i k xi) on the spectral grid, the map whose bed
    Im zeta = -1 goes to y = -1 and whose top Im zeta = 0 goes to the surface y = eta(xi) is

        z(zeta) = zeta + a_0 (zeta + i) - i sum_{k != 0} a_k exp(i k zeta) exp(-k) / sinh(k),

    whose real part on the top is x = xi + (the conjugate of eta), i.e. dx/dxi = 1 + C eta
    as in :func:`exact_profile`.  In the frame of the wave the flow is the uniform stream of
    speed F in the strip, complex potential -F zeta (top and bed are streamlines), so the
    lab-frame velocity is u - i w = F - F / z'(zeta).  A point (x, y) of the fluid is
    mapped back by Newton's method on z(zeta) = x + i y.  Checks (tests/test_theory_exact):
    the surface speed at the crest is Bernoulli's F - sqrt(F^2 - 2 eps), the column carries
    the flux F eta, the far field is at rest.
    """

    def __init__(self, epsilon: float, modes: int = 4096) -> None:
        froude, solver, eta = _exact_solution(float(epsilon), modes)
        self.froude, self.epsilon = froude, float(epsilon)
        k = 2.0 * np.pi * np.fft.fftfreq(modes, d=solver.dxi)
        a = np.fft.fft(eta) / modes * np.exp(-1j * k * solver.xi[0])  # eta = sum a_k e^{ik xi}
        self.mean = float(a[0].real)
        # the modes above round-off (the rest are the FFT's noise: 928 of 4096 at eps = 0.3)
        keep = (k != 0) & (np.abs(a) > 1e-15 * np.abs(a).max())
        self.k, self.a = k[keep], a[keep]
        # the surface x(xi), to start Newton from
        x = _surface_x(solver, eta)
        crest = int(np.argmax(eta))
        self._xi, self._x_top, self._eta = solver.xi - solver.xi[crest], x - x[crest], eta

    def _weights(self, sigma: np.ndarray) -> np.ndarray:
        """exp(-k (sigma + 1)) / sinh(k) for every kept mode, without overflow (sigma <= 0)."""
        k, s = self.k, sigma[:, None]
        ak = np.abs(k)
        den = 1.0 - np.exp(-2.0 * ak)
        return np.where(k > 0, 2.0 * np.exp(-ak * (s + 2.0)), -2.0 * np.exp(ak * s)) / den

    def z(self, zeta: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """(z, dz/dzeta) at conformal points zeta (Im zeta in [-1, 0]); flat arrays."""
        zeta = np.asarray(zeta, dtype=complex).ravel()
        z, dz = np.empty_like(zeta), np.empty_like(zeta)
        for lo in range(0, zeta.size, 256):  # bounded memory: 256 points x modes at a time
            q = zeta[lo : lo + 256]
            r = self._weights(q.imag) * self.a * np.exp(1j * self.k * q.real[:, None])
            z[lo : lo + 256] = q + self.mean * (q + 1j) - 1j * r.sum(axis=1)
            dz[lo : lo + 256] = 1.0 + self.mean + (self.k * r).sum(axis=1)
        return z, dz

    def surface(self, x: ArrayLike) -> np.ndarray:
        """eta/h at x/h (crest at 0), from the spectral grid (linear between its points)."""
        return np.interp(np.asarray(x, dtype=float), self._x_top, self._eta)

    def preimage(self, x: ArrayLike, y: ArrayLike, tol: float = 1e-12) -> np.ndarray:
        """The conformal point zeta of each physical (x, y), y in [-1, eta(x)]: Newton's
        method on z(zeta) = x + i y from the point a vertically stretched strip would give.
        A point above the surface goes to the surface point of the same x."""
        x = np.asarray(x, dtype=float).ravel()
        y = np.asarray(y, dtype=float).ravel()
        stretch = 1.0 + self.surface(x)
        sigma = np.clip((y + 1.0) / stretch - 1.0, -1.0, 0.0)
        zeta = np.interp(x, self._x_top, self._xi) + 1j * sigma
        target = x + 1j * y
        for _ in range(50):
            z, dz = self.z(zeta)
            res = z - target
            # on the top with the point above the surface: only x is matched, on the top
            top = (zeta.imag >= 0.0) & (res.imag < 0.0)
            step = np.where(top, res.real / dz.real, res / dz)
            zeta = zeta - step
            zeta = zeta.real + 1j * np.clip(zeta.imag, -1.0, 0.0)
            if np.max(np.abs(step), initial=0.0) < tol:
                return zeta
        raise RuntimeError("the exact wave's conformal map did not invert in 50 Newton steps")

    def velocity(self, x: ArrayLike, y: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Lab-frame (u, w) / sqrt(g h) at (x, y) / h: crest at x = 0, still level y = 0,
        bed y = -1.  A point above the surface takes the surface's velocity at its x."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        shape = x.shape
        y = np.maximum(y, -1.0)
        _, dz = self.z(self.preimage(x, y))
        v = self.froude - self.froude / dz
        return v.real.reshape(shape), (-v.imag).reshape(shape)


@lru_cache(maxsize=32)
def conformal_map(epsilon: float) -> ConformalMap:
    """The exact wave's :class:`ConformalMap` for eps = H/h (cached)."""
    return ConformalMap(epsilon)


@dataclass(frozen=True)
class ExactSolitaryWave(WaveScales):
    """The exact solitary wave of height H = eps h on depth h, as the target of a paddle.

    The members :func:`isphflume.theory.wavemaker.paddle_motion` reads: ``depth`` h (m),
    ``epsilon``, ``g`` (m/s^2), ``height`` H (m), ``celerity`` C (m/s), ``alpha`` (the far
    field decays as exp(-2 alpha |X|/h): alpha = beta h / 2 from Stokes' relation),
    ``eta`` and ``eta_slope`` of the crest at x0 + C t, and ``volume``.
    """

    depth: float
    epsilon: float
    g: float = 9.81
    _spline: CubicSpline = field(init=False, repr=False, compare=False)
    _froude: float = field(init=False, repr=False, compare=False)
    _x_max: float = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not (np.isfinite(self.depth) and self.depth > 0):
            raise ValueError(f"depth must be > 0 m, got {self.depth}")
        if not (np.isfinite(self.epsilon) and 0 < self.epsilon <= min(EPSILON_MAX, 0.75)):
            raise ValueError(f"epsilon = H/h must be in (0, 0.75], got {self.epsilon}")
        froude, x, eta = exact_profile(float(self.epsilon))
        object.__setattr__(self, "_froude", froude)
        object.__setattr__(self, "_spline", CubicSpline(x * self.depth, eta * self.depth))
        object.__setattr__(self, "_x_max", float(min(-x[0], x[-1])) * self.depth)

    @property
    def celerity(self) -> float:
        """C = F sqrt(g h) (m/s), F from the Babenko solution."""
        return self._froude * self.shallow_water_speed

    @property
    def froude(self) -> float:
        """F = C / sqrt(g h)."""
        return self._froude

    @property
    def alpha(self) -> float:
        """beta h / 2 (dimensionless): the far field decays as exp(-2 alpha |X| / h)."""
        return 0.5 * stokes_decay(self._froude)

    def _local(self, x: ArrayLike, t: ArrayLike, x0: float) -> np.ndarray:
        return np.asarray(x, dtype=float) - x0 - self.celerity * np.asarray(t, dtype=float)

    def eta(self, x: ArrayLike, t: ArrayLike = 0.0, x0: float = 0.0) -> np.ndarray:
        """Surface elevation (m) at x (m), time t (s), crest at x0 + C t; 0 beyond the
        computed domain (where the exact wave is below 1e-15 h)."""
        X = self._local(x, t, x0)
        inside = np.abs(X) < self._x_max
        return np.where(inside, self._spline(np.where(inside, X, 0.0)), 0.0)

    def eta_slope(self, x: ArrayLike, t: ArrayLike = 0.0, x0: float = 0.0) -> np.ndarray:
        """d eta / dx (dimensionless)."""
        X = self._local(x, t, x0)
        inside = np.abs(X) < self._x_max
        return np.where(inside, self._spline(np.where(inside, X, 0.0), 1), 0.0)

    def u(self, x: ArrayLike, z: ArrayLike, t: ArrayLike = 0.0, x0: float = 0.0) -> np.ndarray:
        """Horizontal fluid velocity (m/s) at x (m), height z above the bed (m), time t (s),
        crest at x0 + C t: the exact flow (:class:`ConformalMap`); a point above the
        surface takes the surface's velocity."""
        return self.velocity(x, z, t, x0)[0]

    def w(self, x: ArrayLike, z: ArrayLike, t: ArrayLike = 0.0, x0: float = 0.0) -> np.ndarray:
        """Vertical fluid velocity (m/s), as :meth:`u`."""
        return self.velocity(x, z, t, x0)[1]

    def velocity(
        self, x: ArrayLike, z: ArrayLike, t: ArrayLike = 0.0, x0: float = 0.0
    ) -> tuple[np.ndarray, np.ndarray]:
        """(u, w) (m/s) together, as :meth:`u` and :meth:`w` (one inversion of the map)."""
        X = np.asarray(self._local(x, t, x0)) / self.depth
        Z = np.asarray(z, dtype=float) / self.depth - 1.0
        X, Z = np.broadcast_arrays(X, Z)
        u, w = np.zeros(X.shape), np.zeros(X.shape)
        # beyond the computed domain the wave is below 1e-15 h: at rest
        near = np.abs(X) < self._x_max / self.depth
        if near.any():
            un, wn = conformal_map(float(self.epsilon)).velocity(X[near], Z[near])
            u[near], w[near] = un * self.shallow_water_speed, wn * self.shallow_water_speed
        return u, w

    def volume(self, x_min: float = -np.inf, x_max: float = np.inf) -> float:
        """Excess volume per unit width int eta dx (m^2), crest at x = 0."""
        lo, hi = max(x_min, -self._x_max), min(x_max, self._x_max)
        return float(self._spline.integrate(lo, hi)) if hi > lo else 0.0
