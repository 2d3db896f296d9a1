"""Cell-linked neighbour search against the O(N^2) reference, on random point clouds.

The clouds mix free coordinates with coordinates on the cell boundaries (multiples of the
cell side 2h from the cloud's minimum, where a point's cell index is decided by a single
floor), points at exactly the support distance 2h from one another (excluded: the test is
r < 2h in both), and repeated positions (r = 0: a pair, since only j = i is excluded).
"""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from isphflume.sph.kernel import f_scalar, kernel
from isphflume.sph.neighbours import NeighbourBuffers, brute_force_pairs, find_neighbours

H = 0.37
CELL = 2.0 * H

free = st.floats(min_value=0.0, max_value=12 * H, allow_nan=False, allow_infinity=False)
on_boundary = st.integers(min_value=0, max_value=8).map(lambda k: k * CELL)
on_half_cell = st.integers(min_value=0, max_value=16).map(lambda k: k * H)
coord = st.one_of(free, on_boundary, on_half_cell)


@st.composite
def clouds(draw):
    pts = draw(st.lists(st.tuples(coord, coord), min_size=1, max_size=250))
    n = len(pts)
    dups = draw(st.lists(st.integers(min_value=0, max_value=n - 1), max_size=50))
    pts = pts + [pts[i] for i in dups]
    x = np.array([p[0] for p in pts], dtype=float)
    z = np.array([p[1] for p in pts], dtype=float)
    active = np.array(draw(st.lists(st.booleans(), min_size=x.size, max_size=x.size)))
    return x, z, active


def _pairs(nb):
    n = nb.ptr.size - 1
    out = []
    for i in range(n):
        for k in range(nb.ptr[i], nb.ptr[i + 1]):
            out.append((i, int(nb.idx[k])))
    return out


def _check(x, z, active, h):
    nb = find_neighbours(x, z, active, h)
    assert nb.ptr.shape == (x.size + 1,)
    assert nb.ptr[0] == 0 and np.all(nb.ptr[1:] >= nb.ptr[:-1])  # (np.diff of uint32 wraps)
    pairs = _pairs(nb)
    assert len(pairs) == len(set(pairs)), "a pair is listed twice"
    assert set(pairs) == brute_force_pairs(x, z, active, h)
    assert np.all(nb.count()[~active] == 0)
    # the stored pair geometry is r_i - r_j, |r_ij|^2, F and W of |r_ij|
    i = np.repeat(np.arange(x.size), nb.count())
    j = nb.idx
    np.testing.assert_array_equal(nb.xij, x[i] - x[j])
    np.testing.assert_array_equal(nb.zij, z[i] - z[j])
    np.testing.assert_allclose(nb.rij2, (x[i] - x[j]) ** 2 + (z[i] - z[j]) ** 2, rtol=1e-15)
    r = np.sqrt(nb.rij2)
    f = np.array([f_scalar(float(v), h) for v in r])
    scale = 10.0 / (7.0 * np.pi * h**2)
    np.testing.assert_allclose(nb.fij, f, rtol=1e-14, atol=1e-14 * scale / h**2)
    np.testing.assert_allclose(nb.wij, kernel(r, h), rtol=1e-13, atol=1e-14 * scale)
    return nb


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(clouds())
def test_matches_brute_force(cloud):
    x, z, active = cloud
    _check(x, z, active, H)


@settings(max_examples=30, deadline=None)
@given(
    seed=st.integers(min_value=0, max_value=2**32 - 1),
    n=st.integers(min_value=1, max_value=300),
    h=st.floats(min_value=0.005, max_value=2.0),
    shift=st.floats(min_value=-100.0, max_value=100.0),
)
def test_matches_brute_force_random_scale(seed, n, h, shift):
    # uniform clouds of a random size and density, away from the origin
    rng = np.random.default_rng(seed)
    span = h * rng.uniform(0.5, 20.0)
    x = shift + rng.uniform(0.0, span, n)
    z = -shift + rng.uniform(0.0, span, n)
    active = rng.random(n) < 0.8
    _check(x, z, active, h)


def test_exact_support_distance_is_excluded_and_duplicates_included():
    x = np.array([0.0, CELL, 0.0, 0.0])
    z = np.array([0.0, 0.0, 0.0, CELL * (1 - 1e-12)])
    nb = _check(x, z, np.ones(4, bool), H)
    got = set(_pairs(nb))
    assert (0, 1) not in got  # r = 2h exactly: outside the support
    assert (0, 2) in got and (2, 0) in got  # same position: neighbours, W = W(0)
    assert (0, 3) in got
    k = nb.ptr[0] + list(nb.idx[nb.ptr[0] : nb.ptr[1]]).index(2)
    assert nb.rij2[k] == 0.0
    assert nb.wij[k] == pytest.approx(10.0 / (7.0 * np.pi * H**2), rel=1e-14)


def test_lattice_neighbour_count():
    # at h = 1.3 dx a lattice node has every node with |r| < 2.6 dx: 20 of them
    dx = 0.01
    k = (np.arange(12) + 0.5) * dx
    xx, zz = np.meshgrid(k, k)
    x, z = xx.ravel(), zz.ravel()
    nb = _check(x, z, np.ones(x.size, bool), 1.3 * dx)
    inner = (x > 3 * dx) & (x < 9 * dx) & (z > 3 * dx) & (z < 9 * dx)
    assert np.all(nb.count()[inner] == 20)


def test_single_particle_and_no_active():
    _check(np.array([1.0]), np.array([2.0]), np.array([True]), H)
    nb = _check(np.linspace(0, 1, 10), np.zeros(10), np.zeros(10, bool), H)
    assert nb.nnz == 0


def test_pair_just_inside_support_across_a_rounded_cell_boundary():
    # x1 sits one ulp below the cell boundary xmin + 48 * 2h (its quotient rounds down
    # to cell 47) and x2 - x1 = 0.02079999999999993 < 2h = 0.0208, yet (x2 - xmin) / 2h
    # rounds to cell 49: found by searching for exactly this, it is rare but real
    h = 0.0104
    x = np.array([-0.030669437121006816, 0.9677305628789931, 0.988530562878993])
    z = np.zeros(3)
    active = np.ones(3, bool)
    assert (x[2] - x[1]) ** 2 < (2 * h) ** 2
    assert brute_force_pairs(x, z, active, h) == {(1, 2), (2, 1)}
    nb = find_neighbours(x, z, active, h)
    assert set(_pairs(nb)) == {(1, 2), (2, 1)}


def test_reused_buffers_give_the_fresh_search():
    # clouds that grow and shrink: the buffers are reallocated, then reused as views
    rng = np.random.default_rng(7)
    buffers = NeighbourBuffers()
    for n in (50, 400, 120, 400, 10, 900):
        x, z = rng.uniform(0, 5, n), rng.uniform(0, 3, n)
        active = rng.random(n) < 0.9
        fresh = find_neighbours(x, z, active, 0.3)
        reused = find_neighbours(x, z, active, 0.3, buffers)
        assert buffers.capacity >= fresh.nnz
        for name in ("ptr", "idx", "xij", "zij", "rij2", "fij", "wij"):
            np.testing.assert_array_equal(getattr(reused, name), getattr(fresh, name))


def test_a_pair_stores_28_bytes_and_the_recomputed_kernel_is_the_operators():
    # idx (int32), xij, zij, fij: r^2 and W are recomputed from r_ij where needed, the
    # same way by the operators (kernel.w_of_r2) and by the wij property
    from isphflume.sph import surface as sf

    rng = np.random.default_rng(3)
    x, z = rng.uniform(0, 2, 300), rng.uniform(0, 1, 300)
    active = np.ones(300, bool)
    h = 0.1
    buffers = NeighbourBuffers()
    nb = find_neighbours(x, z, active, h, buffers)
    assert nb.idx.dtype == np.uint32 and nb.ptr.dtype == np.uint32  # isphflume.indices
    assert sum(a.itemsize for a in buffers.arrays) == 28
    np.testing.assert_array_equal(nb.rij2, nb.xij**2 + nb.zij**2)
    ones = np.ones(300)
    # a Shepard mean of x over every neighbour, by the kernel and by hand from nb.wij
    mx, _, ok = sf.shepard_average(nb.ptr, nb.idx, nb.xij, nb.zij, nb.h, x, ones, active, active)
    i = np.repeat(np.arange(300), np.diff(nb.ptr))
    num = np.bincount(i, nb.wij * x[nb.idx], minlength=300)
    den = np.bincount(i, nb.wij, minlength=300)
    np.testing.assert_allclose(mx[ok], num[ok] / den[ok], rtol=1e-13)
