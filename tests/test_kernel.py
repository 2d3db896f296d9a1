"""The 2-D cubic-spline kernel of eq. 14: normalisation, lattice moments, derivative.

Two kinds of tolerance appear below.  Identities of the continuous kernel (its integral,
dW/dr = r F(r), continuity, compact support) hold to round-off.  Sums over a uniform
lattice (the particles of a still tank) are quadratures of those integrals, and their
error is the kernel's aliasing error: by the Poisson summation formula the lattice sum
minus the integral is the sum of the kernel's Fourier transform over the nonzero
reciprocal lattice vectors 2 pi k / dx, which falls off steeply as h/dx grows.  The
tolerances are the values measured here (printed in each test's comment) with a margin
of about 1.5-2x, so a change to the kernel that is not round-off fails them.
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from isphflume.sph.kernel import alpha_d, f_scalar, kernel, kernel_derivative, w_scalar


def _lattice(dx: float, h: float, offset=(0.0, 0.0)):
    """r_i - r_j for a particle i at ``offset`` and every lattice node j (spacing dx)
    within and just beyond the support 2h."""
    m = int(math.ceil(2.0 * h / dx)) + 2
    k = np.arange(-m, m + 1) * dx
    xj, zj = np.meshgrid(k, k)
    return offset[0] - xj.ravel(), offset[1] - zj.ravel()


def _f(r: np.ndarray, h: float) -> np.ndarray:
    return np.array([f_scalar(float(v), h) for v in r])


@pytest.mark.parametrize("h", [1.0, 0.0104, 0.39])
def test_integrates_to_one(h):
    # int_0^2h 2 pi r W(r) dr = 1, to quadrature round-off
    val, err = quad(
        lambda r: 2.0 * math.pi * r * w_scalar(r, h), 0.0, 2.0 * h, points=[h],
        epsabs=1e-14, epsrel=1e-13,
    )  # fmt: skip
    assert abs(val - 1.0) < 1e-10
    assert alpha_d(h) == pytest.approx(10.0 / (7.0 * math.pi * h * h), rel=1e-15)


def test_scalar_and_vectorised_kernel_agree():
    h = 0.013
    r = np.linspace(0.0, 2.5 * h, 401)
    w = np.array([w_scalar(float(v), h) for v in r])
    np.testing.assert_allclose(kernel(r, h), w, rtol=1e-13, atol=1e-13 * alpha_d(h))


# (h/dx, tolerance at a lattice node, tolerance anywhere in a cell)
# measured |sum_j dx^2 W - 1|: h = 1.3 dx: 5.3e-5 at a node, 1.07e-3 at worst over a
# 6 x 6 grid of offsets in the cell; h = 2 dx: 4.2e-5 at a node, 8.8e-5 at worst.
@pytest.mark.parametrize("ratio, tol_node, tol_cell", [(1.3, 1e-4, 2e-3), (2.0, 1e-4, 2e-4)])
def test_lattice_sum_is_one(ratio, tol_node, tol_cell):
    dx = 0.01
    h = ratio * dx
    xij, zij = _lattice(dx, h)
    s = dx * dx * kernel(np.hypot(xij, zij), h).sum()
    assert abs(s - 1.0) < tol_node
    worst = 0.0
    for ox in np.linspace(0.0, 0.5 * dx, 6):
        for oz in np.linspace(0.0, 0.5 * dx, 6):
            xij, zij = _lattice(dx, h, (ox, oz))
            s = dx * dx * kernel(np.hypot(xij, zij), h).sum()
            worst = max(worst, abs(s - 1.0))
    assert worst < tol_cell


def test_lattice_sum_closer_for_wider_kernel():
    # the worst-case quadrature error over a cell drops by more than 10x from 1.3 dx to 2 dx
    dx = 0.01

    def worst(h):
        out = 0.0
        for ox in np.linspace(0.0, 0.5 * dx, 6):
            for oz in np.linspace(0.0, 0.5 * dx, 6):
                xij, zij = _lattice(dx, h, (ox, oz))
                out = max(out, abs(dx * dx * kernel(np.hypot(xij, zij), h).sum() - 1.0))
        return out

    assert worst(2.0 * dx) < 0.1 * worst(1.3 * dx)


@pytest.mark.parametrize("ratio", [1.3, 1.5, 2.0])
def test_lattice_gradient_sum_vanishes(ratio):
    # sum_j V_j grad_i W_ij = 0 by the lattice's point symmetry; in units of 1/h
    dx = 0.01
    h = ratio * dx
    xij, zij = _lattice(dx, h)
    r = np.hypot(xij, zij)
    keep = r > 0
    f = _f(r[keep], h)
    gx = (dx * dx * xij[keep] * f).sum()
    gz = (dx * dx * zij[keep] * f).sum()
    assert abs(gx) * h < 1e-12
    assert abs(gz) * h < 1e-12


# measured sum_j V_j r_ij (x) grad_i W_ij: h = 1.3 dx: -1.01054 I; h = 2 dx: -0.99910 I
# (off-diagonal 3e-17).  So on a lattice at h = 1.3 dx the plain SPH gradient of a
# linear field is ~1 % high; the kernel-gradient correction of sph.consistent
# removes this (tests/test_consistent.py).
@pytest.mark.parametrize("ratio, tol", [(1.3, 1.5e-2), (2.0, 2e-3)])
def test_lattice_first_moment_is_minus_identity(ratio, tol):
    dx = 0.01
    h = ratio * dx
    xij, zij = _lattice(dx, h)
    r = np.hypot(xij, zij)
    keep = r > 0
    xij, zij, f = xij[keep], zij[keep], _f(r[keep], h)
    v = dx * dx
    m = np.array(
        [[(v * xij * xij * f).sum(), (v * xij * zij * f).sum()],
         [(v * zij * xij * f).sum(), (v * zij * zij * f).sum()]]
    )  # fmt: skip
    np.testing.assert_allclose(m, -np.eye(2), atol=tol)
    assert abs(m[0, 1]) < 1e-12  # symmetric lattice: no off-diagonal moment


def test_f_times_r_is_dw_dr():
    h = 0.02
    r = np.linspace(1e-6 * h, 2.2 * h, 997)
    scale = alpha_d(h) / h  # magnitude of dW/dr, 1/m^3
    np.testing.assert_allclose(
        _f(r, h) * r, kernel_derivative(r, h), rtol=1e-12, atol=1e-13 * scale
    )
    # limit at r = 0: F(0) = -3 alpha_D / h^2, finite
    assert f_scalar(0.0, h) == pytest.approx(-3.0 * alpha_d(h) / h**2, rel=1e-14)


def test_derivative_matches_finite_difference():
    h = 0.02
    step = 1e-6 * h
    # avoid the knots q = 1 and q = 2 themselves, where W'' jumps
    q = np.concatenate([np.linspace(0.01, 0.99, 50), np.linspace(1.01, 1.99, 50)])
    r = q * h
    fd = (kernel(r + step, h) - kernel(r - step, h)) / (2 * step)
    scale = alpha_d(h) / h
    # central difference error ~ step^2 W''' / 6 ~ 1e-12 scale, round-off ~ 1e-10 scale
    np.testing.assert_allclose(fd, kernel_derivative(r, h), rtol=0, atol=1e-8 * scale)


@pytest.mark.parametrize("q", [2.0, 2.0 + 1e-12, 2.5, 10.0])
def test_compact_support(q):
    h = 0.013
    r = q * h
    assert w_scalar(r, h) == 0.0
    assert f_scalar(r, h) == 0.0
    assert kernel(np.array([r]), h)[0] == 0.0
    assert kernel_derivative(np.array([r]), h)[0] == 0.0


def test_vanishes_smoothly_at_the_support_edge():
    # W ~ (2 - q)^3 and dW/dr ~ (2 - q)^2 just inside 2h
    h = 1.0
    d = 1e-3
    assert w_scalar(2.0 - d, h) == pytest.approx(alpha_d(h) * 0.25 * d**3, rel=1e-9)
    assert kernel_derivative(np.array([2.0 - d]), h)[0] == pytest.approx(
        -0.75 * alpha_d(h) * d**2, rel=1e-9
    )


def test_continuous_at_q_equal_one():
    h = 0.7
    a = alpha_d(h)
    eps = 1e-9
    lo, hi = (1.0 - eps) * h, (1.0 + eps) * h
    # both branches give W(1) = alpha/4 and dW/dr(1) = -3/4 alpha/h; jumps are O(eps)
    assert abs(w_scalar(lo, h) - w_scalar(hi, h)) < 1e-7 * a
    assert w_scalar(h, h) == pytest.approx(0.25 * a, rel=1e-14)
    d = kernel_derivative(np.array([lo, h, hi]), h)
    assert abs(d[0] - d[2]) < 1e-7 * a / h
    assert d[1] == pytest.approx(-0.75 * a / h, rel=1e-14)
    assert abs(f_scalar(lo, h) - f_scalar(hi, h)) < 1e-7 * a / h**2
