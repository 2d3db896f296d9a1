"""The consistent operator pair (sph.consistent) on truncated supports: exact for linear
fields where eq. 15 and eq. 19 are not, and the still tank it makes an equilibrium.

The patch is a lattice block whose top row is a free surface and whose corners have
quarter supports; a disordered patch (5 % jitter) checks that exactness does not rest on
the lattice's symmetry.  The tolerances are round-off (1e-9 relative): the operators are
exact by construction, so anything larger is a defect.
"""

import numpy as np
import pytest

from isphflume.sph import consistent as cs
from isphflume.sph import operators as op
from isphflume.sph.neighbours import find_neighbours

DX = 0.01
H = 1.3 * DX
ETA2 = 0.01 * H * H
A_X, A_Z, A_0 = 3.0e3, -9.81e3, 2.0e3  # a linear pressure, Pa


def block(jitter: float, n=16, rows=10, seed=3):
    k = (np.arange(n) + 0.5) * DX
    xx, zz = np.meshgrid(k, (np.arange(rows) + 0.5) * DX)
    x, z = xx.ravel().copy(), zz.ravel().copy()
    rng = np.random.default_rng(seed)
    x += jitter * DX * rng.uniform(-1, 1, x.size)
    z += jitter * DX * rng.uniform(-1, 1, x.size)
    active = np.ones(x.size, bool)
    vol = np.full(x.size, DX * DX)
    return x, z, active, vol, find_neighbours(x, z, active, H)


def linear(x, z):
    return A_X * x + A_Z * z + A_0


def operators(nb, vol, include):
    """The pair's per-particle data over ``include``: L (with its ok flags) and q."""
    lmat = cs.correction_matrix(
        nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, vol, include, include, cs.DET_MIN
    )
    q = cs.laplacian_correction(
        nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, vol, ETA2, include, include, *lmat
    )
    return lmat, q


@pytest.fixture(params=[0.0, 0.05], ids=["lattice", "jittered"])
def patch(request):
    return block(request.param)


@pytest.mark.parametrize("gradient", [cs.corrected_gradient, cs.fitted_gradient])
def test_both_gradients_are_exact_for_a_linear_field_everywhere(patch, gradient):
    x, z, active, vol, nb = patch
    p = linear(x, z)
    lmat = cs.correction_matrix(
        nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, vol, active, active, cs.DET_MIN
    )
    args = (nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, vol, p, p, active, active, *lmat)
    gx, gz = gradient(*args, active) if gradient is cs.fitted_gradient else gradient(*args)
    # every particle, the surface row and the quarter-support corners included
    assert np.allclose(gx, A_X, rtol=1e-9)
    assert np.allclose(gz, A_Z, rtol=1e-9)


def test_a_surface_particles_own_peak_is_no_slope_of_the_fitted_gradient(patch):
    """A pressure peak on one particle of the surface row (p_i raised by 1 kPa over a
    linear field): the kernel-gradient-corrected gradient reads it as a slope of order
    1 kPa / dx rising to the air (it pushes the particle into its neighbours), the
    fitted one, whose value at r_i is the neighbours' fit, is still the field's gradient,
    there and deep inside."""
    x, z, active, vol, nb = patch
    p = linear(x, z)
    top = np.flatnonzero(z > z.max() - 0.6 * DX)
    i = top[top.size // 2]
    deep = int(np.argmin((x - x.mean()) ** 2 + (z - z.mean()) ** 2))
    lmat = cs.correction_matrix(
        nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, vol, active, active, cs.DET_MIN
    )
    for k in (i, deep):
        own = p.copy()
        own[k] += 1.0e3
        args = (nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, vol, own, own, active, active, *lmat)
        fx, fz = cs.fitted_gradient(*args, active)
        assert abs(fx[k] - A_X) < 1e-6 * abs(A_Z) and abs(fz[k] - A_Z) < 1e-6 * abs(A_Z)
    peak = p.copy()
    peak[i] += 1.0e3
    _, kz = cs.corrected_gradient(
        nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, vol, peak, peak, active, active, *lmat
    )
    # -(p_i - fit) L gC: upwards, of order 1 kPa / dx
    assert kz[i] - A_Z > 0.3e3 / DX


def test_eq15_is_not_exact_on_the_truncated_supports(patch):
    """The defect the consistent gradient removes: eq. 15 (symmetric form) on the same
    field is off by half the gradient and more on the surface row."""
    x, z, active, vol, nb = patch
    p = linear(x, z)
    gx, gz = op.pressure_gradient(nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, vol, p, p, True, active)
    top = z > z.max() - 0.6 * DX
    assert np.max(np.abs(gz[top] - A_Z)) > 0.3 * abs(A_Z)


def test_consistent_laplacian_of_a_linear_field_vanishes_everywhere(patch):
    x, z, active, vol, nb = patch
    p = linear(x, z)
    _, q = operators(nb, vol, active)
    lap = cs.consistent_laplacian(
        nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, vol, p, p, ETA2, active, active, q
    )
    scale = np.sqrt(A_X**2 + A_Z**2) / DX  # what one term of the sum is, Pa/m^2
    assert np.max(np.abs(lap)) < 1e-9 * scale
    # eq. 19 alone on the same field: far from zero where the support is truncated
    plain = op.laplacian(
        nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, vol, p, np.arange(x.size), ETA2, active
    )
    assert np.max(np.abs(plain)) > 0.1 * scale


def test_consistent_laplacian_keeps_the_curvature_of_a_quadratic_inside():
    """On a full lattice support (where q = 0) the row is eq. 19's: lap (x^2 + z^2) = 4
    within the kernel's lattice error (under 2 %)."""
    x, z, active, vol, nb = block(0.0, n=20, rows=20)
    p = x**2 + z**2
    _, q = operators(nb, vol, active)
    lap = cs.consistent_laplacian(
        nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, vol, p, p, ETA2, active, active, q
    )
    e = 2.0 * H
    inner = (x > e) & (x < 20 * DX - e) & (z > e) & (z < 20 * DX - e)
    assert np.allclose(lap[inner], 4.0, rtol=0.02)
    assert np.max(np.abs(q[0][inner])) < 1e-9 / DX


def test_excluded_neighbours_leave_the_operators_exact():
    """Leaving neighbours out (as a dry wall is left out) truncates the support; the pair
    stays exact for a linear field on what remains."""
    x, z, active, vol, nb = block(0.02)
    include = ~((x > 0.12) & (z > 0.07))  # a notch cut out of the block's top corner
    p = linear(x, z)
    lmat = cs.correction_matrix(
        nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, vol, include, include, cs.DET_MIN
    )
    gx, gz = cs.corrected_gradient(
        nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, vol, p, p, include, include, *lmat
    )
    assert np.allclose(gx[include], A_X, rtol=1e-9)
    assert np.allclose(gz[include], A_Z, rtol=1e-9)


def test_a_splash_keeps_the_identity():
    """Three particles in a row: their moment matrix is singular, L stays I."""
    x = np.array([0.0, DX, 2 * DX])
    z = np.zeros(3)
    active = np.ones(3, bool)
    vol = np.full(3, DX * DX)
    nb = find_neighbours(x, z, active, H)
    lxx, lxz, lzz, ok = cs.correction_matrix(
        nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, vol, active, active, cs.DET_MIN
    )
    assert np.all(lxx == 1.0) and np.all(lxz == 0.0) and np.all(lzz == 1.0)
    assert not ok.any()
    # and its Laplacian row is eq. 19's: no correction built on a false inverse
    q = cs.laplacian_correction(
        nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, vol, ETA2, active, active,
        lxx, lxz, lzz, ok,
    )  # fmt: skip
    assert np.all(q[0] == 0.0) and np.all(q[1] == 0.0)
