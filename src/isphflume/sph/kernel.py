"""The 2-D cubic-spline kernel of the paper (eq. 14) and its radial derivative.

    W(q, h) = alpha_D * { 1 - 3/2 q^2 + 3/4 q^3    0 <= q <= 1
                        { 1/4 (2 - q)^3             1 <= q <= 2
                        { 0                          q >= 2
    alpha_D = 10 / (7 pi h^2),  q = r / h.

The support radius is 2h.  Besides W we need F(r) = (dW/dr) / r, because every
kernel gradient in the solver is grad_a W_ab = r_ab F(r_ab) (eq. 17) with
r_ab = r_a - r_b.  Units: h and r in m, W in 1/m^2, F in 1/m^4.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

SUPPORT = 2.0  # support radius in units of h


@njit(cache=True, inline="always")
def alpha_d(h: float) -> float:
    """Normalisation of the 2-D cubic spline, 10 / (7 pi h^2) (eq. 14), 1/m^2."""
    return 10.0 / (7.0 * math.pi * h * h)


@njit(cache=True, inline="always")
def w_scalar(r: float, h: float) -> float:
    """W(r, h) of eq. 14, 1/m^2."""
    q = r / h
    if q < 1.0:
        return alpha_d(h) * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
    if q < 2.0:
        t = 2.0 - q
        return alpha_d(h) * 0.25 * t * t * t
    return 0.0


@njit(cache=True, inline="always")
def f_scalar(r: float, h: float) -> float:
    """F(r) = (dW/dr) / r, 1/m^4; grad_a W_ab = r_ab F(|r_ab|) (eq. 17).

    dW/dr = alpha_D / h * (-3 q + 9/4 q^2) for q < 1 and -3/4 alpha_D / h (2 - q)^2 for
    1 <= q < 2; divided by r = q h this stays finite at r = 0 (limit -3 alpha_D / h^2).
    """
    q = r / h
    a = alpha_d(h) / (h * h)
    if q < 1.0:
        return a * (-3.0 + 2.25 * q)
    if q < 2.0:
        t = 2.0 - q
        return -0.75 * a * t * t / q
    return 0.0


@njit(cache=True, inline="always")
def w_of_r2(r2: float, inv_h: float, alpha: float) -> float:
    """W of eq. 14 from |r|^2 (m^2), 1/h (1/m) and alpha_D (1/m^2), for r < 2h: the
    pair kernel of :mod:`.neighbours`, written once so that every operator that
    recomputes it from r_ij gets the same bits as the search did."""
    q = np.sqrt(r2) * inv_h
    if q < 1.0:
        return alpha * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
    t = 2.0 - q
    return alpha * 0.25 * t * t * t


def kernel(r: np.ndarray, h: float) -> np.ndarray:
    """Vectorised W(r, h) (eq. 14) for numpy arrays of distances r (m)."""
    q = np.asarray(r, dtype=float) / h
    out = np.where(q < 1.0, 1.0 - 1.5 * q**2 + 0.75 * q**3, 0.25 * np.clip(2.0 - q, 0, None) ** 3)
    return 10.0 / (7.0 * np.pi * h * h) * out


def kernel_derivative(r: np.ndarray, h: float) -> np.ndarray:
    """Vectorised dW/dr (1/m^3)."""
    q = np.asarray(r, dtype=float) / h
    a = 10.0 / (7.0 * np.pi * h**3)
    return a * np.where(q < 1.0, -3.0 * q + 2.25 * q**2, -0.75 * np.clip(2.0 - q, 0, None) ** 2)


def lattice_sum(h_over_dx: float) -> float:
    """sum_j V_j W_ij (the particle itself included) on a full square lattice of spacing
    dx with h = h_over_dx dx: what the kernel sum of a particle with a full support reads
    at rest (0.99995 at h = 1.3 dx, not 1), the reference of the density-invariant term."""
    x, z = _lattice(h_over_dx)
    return float(kernel(np.hypot(x, z), h_over_dx).sum())


def _lattice(h_over_dx: float) -> tuple[np.ndarray, np.ndarray]:
    """The sites (x, z), in dx, of a square lattice around the origin wide enough for a
    support of h = h_over_dx dx (the origin included)."""
    reach = int(np.ceil(SUPPORT * h_over_dx)) + 1
    i = np.arange(-reach, reach + 1, dtype=float)
    x, z = np.meshgrid(i, i)
    return x.ravel(), z.ravel()


def lattice_stiffness(h_over_dx: float) -> float:
    """How the concentration gradient grad C = sum_j V_j grad W_ij of a particle grows as
    it is moved off its site of a full square lattice (spacing dx, V_j = dx^2, h =
    h_over_dx dx, the particle not its own neighbour): grad C = k delta / dx^2 for a
    small move delta (m) along a lattice axis; returns the dimensionless k (0.429 at
    h = 1.3 dx).  The Fickian shift -D grad C moves such a particle back by D k / dx^2
    of delta (0.36 a step with Lind et al.'s D = 0.5 h^2)."""
    gx, gz = _lattice(h_over_dx)
    keep = (gx != 0.0) | (gz != 0.0)
    gx, gz = gx[keep], gz[keep]

    def grad_c(delta):
        rx = delta - gx
        r = np.hypot(rx, gz)
        return float(np.sum(kernel_derivative(r, h_over_dx) * rx / r))

    eps = 1e-4  # in dx; grad C is smooth (the kernel is C^2) and odd in delta
    return (grad_c(eps) - grad_c(-eps)) / (2.0 * eps)
