"""SPH operators (section 3) on a uniform lattice patch, against fields with known answers;
with them the Shepard mean, the surface depth and the classification's one pass
(sph.surface).

"Interior" means particles at least 2h from every edge of the patch (full supports).
Lattice tolerances come from the kernel's lattice moment (tests/test_kernel.py): at
h = 1.3 dx, sum_j V_j r_ij (x) grad_i W_ij = -1.01054 I, so every first-order sum (the
plain SPH gradient, the divergence, div r) is 1.054 % high; at h = 2 dx it is 0.090 %
low.  Where that matters the test asserts the measured lattice factor itself (to
round-off) as well as a tolerance against the exact derivative.
"""

import numpy as np
import pytest

from isphflume.sph import operators as op
from isphflume.sph import surface as sf
from isphflume.sph.neighbours import find_neighbours

DX = 0.01
A_X, A_Z, A_0 = 3.0, -2.0, 5.0  # a linear field a = A_X x + A_Z z + A_0


class Patch:
    def __init__(self, n, ratio, rows=None):
        rows = n if rows is None else rows
        k = (np.arange(n) + 0.5) * DX
        xx, zz = np.meshgrid(k, (np.arange(rows) + 0.5) * DX)
        self.x, self.z = xx.ravel().copy(), zz.ravel().copy()
        self.n = self.x.size
        self.h = ratio * DX
        self.eta2 = 0.01 * self.h**2
        self.active = np.ones(self.n, bool)
        self.vol = np.full(self.n, DX * DX)
        self.link = np.arange(self.n, dtype=np.uint32)  # as Particles.link
        self.nb = find_neighbours(self.x, self.z, self.active, self.h)
        e = 2.0 * self.h
        self.interior = (
            (self.x > e) & (self.x < n * DX - e) & (self.z > e) & (self.z < rows * DX - e)
        )
        self.top = np.isclose(self.z, self.z.max()) & (self.x > e) & (self.x < n * DX - e)
        assert self.interior.sum() >= 16

    def moment(self):
        """The lattice factor m: sum_j V_j r_ij (x) grad_i W_ij = -m I in the interior."""
        nb = self.nb
        i = np.repeat(np.arange(self.n), nb.count())
        mxx = np.bincount(i, self.vol[nb.idx] * nb.xij**2 * nb.fij, minlength=self.n)
        return -mxx[self.interior].mean()


@pytest.fixture(scope="module", params=[1.3, 2.0], ids=["h1.3dx", "h2dx"])
def patch(request):
    return Patch(18, request.param)


@pytest.fixture(scope="module")
def half():
    """A 18 x 9 block at h = 1.3 dx: the top row is a free surface (half support)."""
    return Patch(18, 1.3, rows=9)


def _grad(p, a):
    nb = p.nb
    return op.gradient_difference(nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, p.vol, a, p.active)


def test_lattice_factor(patch):
    m = patch.moment()
    expected = {1.3: 1.0105430, 2.0: 0.9991002}[round(patch.h / DX, 1)]
    assert m == pytest.approx(expected, abs=1e-6)


def test_gradient_difference_of_linear_field(patch):
    a = A_X * patch.x + A_Z * patch.z + A_0
    gx, gz = _grad(patch, a)
    m = patch.moment()
    i = patch.interior
    # exactly the lattice factor times the true gradient, to round-off ...
    np.testing.assert_allclose(gx[i], m * A_X, rtol=1e-10)
    np.testing.assert_allclose(gz[i], m * A_Z, rtol=1e-10)
    # ... which is the true gradient to the lattice tolerance (1.1 % at 1.3 dx)
    np.testing.assert_allclose(gx[i], A_X, rtol=1.2e-2)
    np.testing.assert_allclose(gz[i], A_Z, rtol=1.2e-2)


def test_velocity_gradient_is_two_gradients_in_one_pass(patch):
    rng = np.random.default_rng(5)
    u, w = rng.standard_normal(patch.x.size), rng.standard_normal(patch.x.size)
    nb = patch.nb
    got = op.velocity_gradient(
        nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, patch.vol, u, w, patch.active
    )
    # the difference form summed pair by pair with numpy, particle i = pair owner
    i = np.repeat(np.arange(u.size), np.diff(nb.ptr))
    j = nb.idx
    want = []
    for a in (u, w):
        c = patch.vol[j] * (a[j] - a[i]) * nb.fij
        for r in (nb.xij, nb.zij):
            g = np.zeros(u.size)
            np.add.at(g, i, c * r)
            want.append(np.where(patch.active, g, 0.0))
    for g, e in zip(got, want, strict=True):
        np.testing.assert_allclose(g, e, rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize("symmetric", [True, False])
def test_pressure_gradient_of_linear_field(patch, symmetric):
    # a large offset: the symmetric form (eq. 15) carries 2 p_i sum V grad W, zero by symmetry
    p = 1000.0 * (A_X * patch.x + A_Z * patch.z) + 2.0e4
    nb = patch.nb
    gx, gz = op.pressure_gradient(
        nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, patch.vol, p, p, symmetric, patch.active
    )
    m = patch.moment()
    i = patch.interior
    np.testing.assert_allclose(gx[i], m * 1000.0 * A_X, rtol=1e-9)
    np.testing.assert_allclose(gz[i], m * 1000.0 * A_Z, rtol=1e-9)
    np.testing.assert_allclose(gx[i], 1000.0 * A_X, rtol=1.2e-2)


def test_pressure_gradient_forms_differ_at_a_free_surface(half):
    # symmetric: sum V (p_i + p_j) grad W has a zeroth-order error where the support is
    # cut; the difference form does not (a constant field has zero gradient)
    p = np.full(half.n, 1.0e4)
    nb = half.nb
    args = (nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, half.vol, p, p)
    gxs, gzs = op.pressure_gradient(*args, True, half.active)
    gxd, gzd = op.pressure_gradient(*args, False, half.active)
    assert np.all(gzd == 0.0) and np.all(gxd == 0.0)
    assert np.all(np.abs(gzs[half.top]) > 1.0e5)  # 2 p |sum V grad W| ~ p / dx


def test_laplacian_of_quadratic(patch):
    a, b = 1.5, 0.5
    p = a * patch.x**2 + b * patch.z**2
    nb = patch.nb

    def lap(eta2):
        return op.laplacian(
            nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, patch.vol, p, patch.link, eta2,
            patch.active,
        )  # fmt: skip

    i = patch.interior
    exact = 2.0 * (a + b)
    plain, reg = lap(0.0)[i], lap(patch.eta2)[i]
    # without eta the lattice gives the lattice factor m exactly (quadratic: no
    # truncation error in the second-moment sum)
    np.testing.assert_allclose(plain, patch.moment() * exact, rtol=1e-9)
    # eta^2 = 0.01 h^2 in r^2 / (r^2 + eta^2) lowers it: measured -1.06 % (1.3 dx),
    # -1.24 % (2 dx); nearest neighbours (r = dx) alone would give -1.7 % and -3.8 %
    bias = reg / plain - 1.0
    assert np.all((bias > -0.02) & (bias < -0.005))
    # so against 2 (a + b): -0.02 % at 1.3 dx (the two errors cancel), -1.3 % at 2 dx
    np.testing.assert_allclose(reg, exact, rtol=0.02)


def test_divergence(patch):
    nb = patch.nb
    args = (nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, patch.vol)
    i = patch.interior
    d = op.divergence(*args, patch.x, patch.z, patch.link, patch.active)
    np.testing.assert_allclose(d[i], 2.0 * patch.moment(), rtol=1e-10)
    np.testing.assert_allclose(d[i], 2.0, rtol=1.2e-2)
    # solenoidal u = (z, x): zero, to round-off (scale: |grad u| = 1/s)
    d = op.divergence(*args, patch.z.copy(), patch.x.copy(), patch.link, patch.active)
    assert np.max(np.abs(d[i])) < 1e-12


def test_divergence_of_position(patch, half):
    nb = patch.nb
    dr = op.divergence_of_position(nb.ptr, nb.xij, nb.zij, nb.fij, patch.vol, patch.active, nb.idx)
    np.testing.assert_allclose(dr[patch.interior], 2.0 * patch.moment(), rtol=1e-10)
    nb = half.nb
    dr = op.divergence_of_position(nb.ptr, nb.xij, nb.zij, nb.fij, half.vol, half.active, nb.idx)
    # measured at 1.3 dx: 1.279 on the top row, 1.901 on the row below it, 2.021 inside
    assert np.all(dr[half.top] < 1.5)
    assert np.all(dr[half.top] > 1.0)
    below = (
        np.isclose(half.z, half.z.max() - DX) & (half.x > 2 * half.h) & (half.x < 0.18 - 2 * half.h)
    )
    assert np.all(dr[below] > 1.5)


def _visc(p, u, w, eta2):
    nb = p.nb
    return op.viscous_acceleration(
        nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, p.vol, u, w, p.link, 1.0e-6, eta2,
        p.active, np.zeros(p.n, bool),
    )  # fmt: skip


def test_viscous_term_of_linear_velocity_is_zero(patch):
    ax, az = _visc(patch, 3.0 * patch.x + 2.0 * patch.z, -patch.x + 4.0 * patch.z, patch.eta2)
    i = patch.interior
    # nu lap u = 0; scale nu |grad u| / dx = 4e-4 m/s^2, round-off far below
    assert np.max(np.abs(ax[i])) < 1e-15 and np.max(np.abs(az[i])) < 1e-15


# Eq. 18 (Monaghan/Cleary form) expands, on an isotropic particle set, to
# 8 nu V sum (u_ij . r_ij) r_ij F / r^2 -> nu (lap u + 2 grad div u), i.e. nu lap u for
# an incompressible field.  On a square lattice the fourth moment sum V x^2 z^2 F / r^2
# is not isotropic, and with the paper's h = 1.3 dx the term is well short of nu lap u:
# measured factor for u = (z^2, 0) (exact 2 nu in x): 0.8633 at 1.3 dx, 0.9639 at 2 dx
# (with eta = 0: 0.8699, 0.9744, 0.9951 at 3 dx, 0.9982 at 4 dx: it converges to 1).
@pytest.mark.parametrize("ratio, factor", [(1.3, 0.8633), (2.0, 0.9639)])
def test_viscous_term_of_shear_flow(ratio, factor):
    p = Patch(18 if ratio < 2 else 20, ratio)
    nu = 1.0e-6
    ax, az = _visc(p, p.z**2, np.zeros(p.n), p.eta2)
    i = p.interior
    np.testing.assert_allclose(ax[i] / (2.0 * nu), factor, atol=2e-4)
    assert np.max(np.abs(az[i])) < 1e-12 * nu / DX
    np.testing.assert_allclose(ax[i], 2.0 * nu, rtol=0.15)  # "roughly 2 nu"


def test_viscous_term_converges_to_nu_lap_u_and_carries_grad_div():
    nu = 1.0e-6
    errs = []
    for ratio in (1.3, 2.0, 3.0):
        p = Patch(int(4 * ratio) + 10, ratio)
        i = p.interior
        ax, _ = _visc(p, p.z**2, np.zeros(p.n), 0.0)
        errs.append(abs(ax[i].mean() / (2.0 * nu) - 1.0))
        # u = (x^2, 0): lap u + 2 grad div u = (2 + 4, 0) = 6 in x, not lap u = 2
        bx, _ = _visc(p, p.x**2, np.zeros(p.n), 0.0)
        assert bx[i].mean() / nu == pytest.approx(6.0, rel=0.06)
    assert errs[0] > errs[1] > errs[2] and errs[2] < 0.01


def test_shepard_average_of_the_rows_below_the_surface(half):
    # the top row averages a field over its neighbours below it: a constant exactly, a
    # field linear in x exactly at the row's own x (the weights are symmetric in x), and
    # a field linear in z to the weighted mean depth of those neighbours
    nb = half.nb
    below = ~np.isclose(half.z, half.z.max())
    const = np.full(half.n, 7.0)
    lin_x = A_X * half.x
    ox, oz, ok = sf.shepard_average(
        nb.ptr, nb.idx, nb.xij, nb.zij, nb.h, const, lin_x, below, half.top
    )
    assert ok[half.top].all() and not ok[~half.top].any()
    assert np.allclose(ox[half.top], 7.0, rtol=1e-12)
    assert np.allclose(oz[half.top], lin_x[half.top], rtol=1e-12)
    _, oz, _ = sf.shepard_average(
        nb.ptr, nb.idx, nb.xij, nb.zij, nb.h, const, half.z, below, half.top
    )
    depth = half.z[half.top] - oz[half.top]
    assert np.all(depth > DX) and np.all(depth < 2 * DX)  # rows 1 and 2 below, row 1 weighted
    # no source neighbour: not ok, zeros
    ox, _, ok = sf.shepard_average(
        nb.ptr, nb.idx, nb.xij, nb.zij, nb.h, const, const, np.zeros(half.n, bool), half.top
    )
    assert not ok.any() and not ox.any()


def test_surface_depth_is_the_shepard_mean_depth_of_the_rows_below(half):
    # along the outward normal (0, 1), the top row's interior neighbours lie, Shepard
    # weighted, as deep as shepard_average of z says; nowhere else is there a depth
    nb = half.nb
    below = ~np.isclose(half.z, half.z.max())
    up = np.ones(half.n)
    ell = sf.surface_depth(
        nb.ptr, nb.idx, nb.xij, nb.zij, nb.h, half.x, half.z, 0 * up, up, below, half.top
    )
    _, mean_z, _ = sf.shepard_average(
        nb.ptr, nb.idx, nb.xij, nb.zij, nb.h, up, half.z, below, half.top
    )
    assert np.allclose(ell[half.top], half.z[half.top] - mean_z[half.top], rtol=1e-12)
    assert not ell[~half.top].any()
    # a normal pointing sideways sees the rows below neither above nor below: depth 0
    ell = sf.surface_depth(
        nb.ptr, nb.idx, nb.xij, nb.zij, nb.h, half.x, half.z, up, 0 * up, below, half.top
    )
    assert np.allclose(ell[half.top], 0.0, atol=1e-12 * DX)


def test_support_sums_are_the_three_operators_bit_for_bit():
    rng = np.random.default_rng(11)
    n = 400
    x, z = rng.uniform(0, 1, n), rng.uniform(0, 0.6, n)
    active = rng.random(n) < 0.8
    fluid = active & (rng.random(n) < 0.7)
    vol = np.full(n, 0.05**2)
    nb = find_neighbours(x, z, active, 0.05)
    args = (nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, vol)
    div_r, gcx, gcz, count = sf.support_sums(*args, active, fluid, np.ones(fluid.size, bool))
    assert np.array_equal(div_r, op.divergence_of_position(nb.ptr, nb.xij, nb.zij, nb.fij, vol, active, nb.idx))  # fmt: skip
    gx, gz = sf.concentration_gradient(*args, fluid)
    assert np.array_equal(gcx, gx) and np.array_equal(gcz, gz)
    assert np.array_equal(count, sf.fluid_neighbour_count(nb.ptr, nb.idx, fluid))
