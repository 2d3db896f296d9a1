"""sph.fused: the predict and source stages' sums in one pass each give the same bits as
the functions they stand for (sph.consistent, sph.operators, sph.surface), on a
disordered patch with a free surface, walls-like neighbours left out of a support, and
degenerate corners."""

import numpy as np
import pytest

from isphflume.sph import consistent as cs
from isphflume.sph import fused
from isphflume.sph import operators as op
from isphflume.sph import surface as sf
from isphflume.sph.neighbours import find_neighbours

DX = 0.01
H = 1.3 * DX
ETA2 = 0.01 * H * H
NU = 1.0e-6


@pytest.fixture(scope="module")
def patch(one_numba_thread):
    rng = np.random.default_rng(7)
    k = (np.arange(24) + 0.5) * DX
    xx, zz = np.meshgrid(k, (np.arange(14) + 0.5) * DX)
    x, z = xx.ravel().copy(), zz.ravel().copy()
    x += 0.2 * DX * rng.uniform(-1, 1, x.size)
    z += 0.2 * DX * rng.uniform(-1, 1, x.size)
    n = x.size
    fluid = z > 2.5 * DX  # the rows below stand in for walls and dummies
    active = np.ones(n, bool)
    link = np.arange(n)
    link[z < 1.0 * DX] += 24  # a "dummy" stands for the particle above it
    link = np.minimum(link, n - 1)
    include = rng.random(n) > 0.1  # some neighbours left out (dry walls)
    skip = ~fluid & (rng.random(n) > 0.5)
    vol = np.full(n, DX * DX) * (1.0 + 0.05 * rng.uniform(-1, 1, n))
    u, w = rng.normal(0, 0.1, n), rng.normal(0, 0.1, n)
    nb = find_neighbours(x, z, active, H)
    return nb, vol, u, w, link, fluid, skip, include


def _same(a, b):
    assert len(a) == len(b)
    for p, q in zip(a, b, strict=True):
        assert p.dtype == q.dtype
        np.testing.assert_array_equal(p, q)


@pytest.mark.parametrize("det_fluid", [0.2, 0.9])  # 0.9 leaves more rows with L = I
def test_predict_sums_are_the_separate_passes(patch, det_fluid):
    nb, vol, u, w, link, fluid, skip, include = patch
    pairs = (nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, vol)
    got = fused.predict_sums(nb, vol, u, w, link, fluid, skip, NU, ETA2, det_fluid,
                             include=include, det_lmat=cs.DET_MIN, grad=True, vlap=True,
                             marked=~fluid, q=True)  # fmt: skip
    lf = cs.correction_matrix(*pairs, fluid, fluid, det_fluid)
    _same(got.lfluid, lf)
    assert 0 < lf[3].sum() < fluid.sum()
    gux, guz = cs.corrected_gradient(*pairs, u, u, fluid, fluid, *lf)
    gwx, gwz = cs.corrected_gradient(*pairs, w, w, fluid, fluid, *lf)
    _same(got.grad_u, (gux, guz, gwx, gwz))
    _same(got.lmat, cs.correction_matrix(*pairs, fluid, include, cs.DET_MIN))
    # the PPE's q over include with lmat: nu_p's c_ij shared on the fluid pairs, its own
    # on the others (include has non-fluid neighbours here)
    _same(got.q, cs.laplacian_correction(*pairs, ETA2, fluid, include, *got.lmat))
    assert np.count_nonzero(got.q[0]) > 0.5 * fluid.sum()
    # the same without nu_p's Laplacian, whose c_ij it shares
    no_vlap = fused.predict_sums(nb, vol, u, w, link, fluid, skip, NU, ETA2, det_fluid,
                                 include=include, det_lmat=cs.DET_MIN, q=True)  # fmt: skip
    _same(no_vlap.q, got.q)
    _same(got.visc, op.viscous_acceleration(*pairs, u, w, link, NU, ETA2, fluid, skip))
    q = cs.laplacian_correction(*pairs, ETA2, fluid, fluid, *lf)
    _same(got.lap, cs.viscous_laplacian(*pairs, u, w, ETA2, fluid, *q))
    near = fluid & (sf.fluid_neighbour_count(nb.ptr, nb.idx, ~fluid) > 0)
    np.testing.assert_array_equal(got.near, near)
    assert 0 < near.sum() < fluid.sum()


def test_predict_sums_without_the_optional_parts(patch):
    nb, vol, u, w, link, fluid, skip, _ = patch
    got = fused.predict_sums(nb, vol, u, w, link, fluid, skip, NU, ETA2, 0.2)
    assert got.lfluid is got.grad_u is got.lmat is got.lap is got.near is got.q is None
    with pytest.raises(ValueError, match="include"):
        fused.predict_sums(nb, vol, u, w, link, fluid, skip, NU, ETA2, 0.2, q=True)
    pairs = (nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, vol)
    _same(got.visc, op.viscous_acceleration(*pairs, u, w, link, NU, ETA2, fluid, skip))
    only_l = fused.predict_sums(nb, vol, u, w, link, fluid, skip, NU, ETA2, 0.2, lfluid=True)
    _same(only_l.lfluid, cs.correction_matrix(*pairs, fluid, fluid, 0.2))
    assert only_l.grad_u is None


def test_corrected_divergence_is_the_two_gradients(patch):
    nb, vol, u, w, _, fluid, _, include = patch
    pairs = (nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, vol)
    lf = cs.correction_matrix(*pairs, fluid, include, 0.2)
    gux, _ = cs.corrected_gradient(*pairs, u, u, fluid, include, *lf)
    _, gwz = cs.corrected_gradient(*pairs, w, w, fluid, include, *lf)
    got = fused.corrected_divergence(*pairs, u, w, fluid, include, *lf[:3])
    np.testing.assert_array_equal(got, gux + gwz)
