"""The numba Krylov solvers and V-cycle (sph.krylov) against scipy on model problems."""

from __future__ import annotations

import numba
import numpy as np
import pyamg
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from isphflume.sph import krylov, multigrid


def poisson(n: int, convection: float = 0.0) -> sp.csr_matrix:
    """-lap on an n x n grid with Dirichlet sides (5-point), plus an upwind
    convection term (nonsymmetric when convection > 0)."""
    t = sp.diags([-1.0, 2.0, -1.0], [-1, 0, 1], shape=(n, n))
    c = sp.diags([-convection, convection], [-1, 0], shape=(n, n))
    eye = sp.identity(n)
    return (sp.kron(eye, t + c) + sp.kron(t, eye)).tocsr()


def vcycle(a):
    np.random.seed(0)
    return multigrid.VCycle(pyamg.smoothed_aggregation_solver(a, max_coarse=50).levels)


@pytest.mark.parametrize("method", ["cg", "bicgstab"])
@pytest.mark.parametrize("pre", ["amg", "jacobi"])
def test_symmetric_poisson_is_solved(method, pre):
    a = poisson(40)
    rng = np.random.default_rng(1)
    b = rng.standard_normal(a.shape[0])
    m = krylov.CSR.of(a)
    precond = vcycle(a) if pre == "amg" else multigrid.Jacobi(m.diagonal_inverse())
    solve = krylov.cg if method == "cg" else krylov.bicgstab
    x, iterations, ok = solve(m, b, np.zeros_like(b), precond, 1e-10, 2000)
    assert ok
    assert np.linalg.norm(b - a @ x) <= 1e-10 * np.linalg.norm(b) * (1 + 1e-9)
    exact = spla.spsolve(a.tocsc(), b)
    assert np.abs(x - exact).max() <= 1e-7 * np.abs(exact).max()
    if pre == "amg":  # a V-cycle preconditioner: iterations nearly independent of size
        assert iterations <= 25


def test_bicgstab_solves_a_nonsymmetric_system_with_amg():
    a = poisson(30, convection=0.5)
    b = np.ones(a.shape[0])
    x, _, ok = krylov.bicgstab(krylov.CSR.of(a), b, np.zeros_like(b), vcycle(a), 1e-9, 500)
    assert ok
    assert np.linalg.norm(b - a @ x) <= 1e-9 * np.linalg.norm(b) * (1 + 1e-9)


def test_a_warm_start_at_the_solution_takes_no_iteration():
    a = poisson(20)
    b = np.ones(a.shape[0])
    exact = spla.spsolve(a.tocsc(), b)
    _, iterations, ok = krylov.bicgstab(krylov.CSR.of(a), b, exact, vcycle(a), 1e-8, 50)
    assert ok and iterations == 0


def test_duplicate_and_unsorted_entries_are_summed():
    rng = np.random.default_rng(2)
    rows = rng.integers(0, 50, 600)
    cols = rng.integers(0, 50, 600)
    vals = rng.standard_normal(600)
    dense = np.zeros((50, 50))
    np.add.at(dense, (rows, cols), vals)
    order = np.argsort(rows, kind="stable")
    rows, cols, vals = rows[order], cols[order], vals[order]  # rows grouped, columns not
    indptr = np.searchsorted(rows, np.arange(51))
    m = krylov.CSR(indptr, cols, vals, (50, 50))
    x = rng.standard_normal(50)
    assert np.allclose(m.matvec(x), dense @ x, rtol=1e-12, atol=1e-12)
    d = np.diag(dense)
    assert np.allclose(m.diagonal_inverse(), np.where(d != 0, 1 / np.where(d != 0, d, 1), 0))


def test_dot_is_the_dot_product():
    rng = np.random.default_rng(3)
    for n in (0, 1, 7, 1000, 12345):
        a, b = rng.standard_normal(n), rng.standard_normal(n)
        assert krylov.dot(a, b) == pytest.approx(float(np.dot(a, b)), rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("method", ["bicgstab", "gmres"])
def test_the_same_bits_on_one_thread_and_on_all(method):
    solve = getattr(krylov, method)
    a = poisson(60, convection=0.2)
    b = np.random.default_rng(4).standard_normal(a.shape[0])
    pre = vcycle(a)
    m = krylov.CSR.of(a)
    threads = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        x1, it1, _ = solve(m, b, np.zeros_like(b), pre, 1e-8, 500)
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
        xn, itn, _ = solve(m, b, np.zeros_like(b), pre, 1e-8, 500)
    finally:
        numba.set_num_threads(threads)
    assert it1 == itn
    assert np.array_equal(x1, xn)


def test_the_zero_start_sweep_is_the_forward_sweep_from_zero():
    a = poisson(25, convection=0.3)
    m = krylov.CSR.of(a)
    b = np.random.default_rng(6).standard_normal(a.shape[0])
    dinv = m.diagonal_inverse()
    x = np.zeros_like(b)
    multigrid.gauss_seidel(m.indptr, m.indices, m.data, dinv, x, b, True)
    y = np.full_like(b, np.nan)  # whatever it holds is overwritten
    multigrid.gauss_seidel_from_zero(m.indptr, m.indices, m.data, dinv, y, b)
    np.testing.assert_array_equal(x, y)
    # and a sweep reduces the error of a diagonally dominant system
    exact = spla.spsolve(a.tocsc(), b)
    assert np.linalg.norm(x - exact) < np.linalg.norm(exact)


def test_a_breakdown_is_reported_not_raised():
    # r_hat . v = 0 on the first step: a rotation with a zero diagonal (Jacobi gives 0)
    a = sp.csr_matrix(np.array([[0.0, 1.0], [-1.0, 0.0]]))
    m = krylov.CSR.of(a)
    b = np.array([1.0, 0.0])
    _, _, ok = krylov.bicgstab(m, b, np.zeros(2), multigrid.Jacobi(m.diagonal_inverse()), 1e-8, 10)
    assert not ok


def test_a_zero_right_hand_side_gives_zero():
    a = poisson(10)
    m = krylov.CSR.of(a)
    for solve in (krylov.bicgstab, krylov.cg):
        x, iterations, ok = solve(m, np.zeros(100), np.ones(100), vcycle(a), 1e-8, 10)
        assert ok and iterations == 0 and not x.any()


def test_the_one_thread_kernels_are_the_threaded_ones_bit_for_bit():
    # small levels and short vectors run on one thread (MATRIX_PARALLEL, VECTOR_PARALLEL):
    # the same rows, blocks and chunks in the same order as across threads
    a = poisson(30, convection=0.4)  # 900 rows: both twins run it
    m = krylov.CSR.of(a)
    rng = np.random.default_rng(8)
    b, x = rng.standard_normal(a.shape[0]), rng.standard_normal(a.shape[0])
    dinv = m.diagonal_inverse()
    args = (m.indptr, m.indices, m.data)
    pairs = [
        (krylov._matvec_threads, krylov._matvec_serial, (x,)),
        (krylov._residual_threads, krylov._residual_serial, (x, b)),
    ]
    for threads, serial, extra in pairs:
        out1, out2 = np.empty_like(b), np.empty_like(b)
        threads(*args, *extra, out1)
        serial(*args, *extra, out2)
        assert np.array_equal(out1, out2)
    xy = np.meshgrid(np.arange(30.0), np.arange(30.0))[0].ravel()  # the lattice's x
    zy = np.meshgrid(np.arange(30.0), np.arange(30.0))[1].ravel()
    tiles = tuple(multigrid.tile_blocks(xy, zy))  # 4 x 4 tiles
    sweeps = [
        (multigrid._sweep_threads, multigrid._sweep_serial, ()),
        (multigrid._tile_sweep_threads, multigrid._tile_sweep_serial, tiles),
    ]
    for threads, serial, blocks in sweeps:
        for forward in (True, False):
            y1, y2 = x.copy(), x.copy()
            threads(*args, dinv, y1, b, *blocks, forward)
            serial(*args, dinv, y2, b, *blocks, forward)
            assert np.array_equal(y1, y2)
    zero = [
        (multigrid._sweep_from_zero_threads, multigrid._sweep_from_zero_serial, ()),
        (multigrid._tile_from_zero_threads, multigrid._tile_from_zero_serial, tiles),
    ]
    for threads, serial, blocks in zero:
        z1, z2 = np.empty_like(b), np.empty_like(b)
        threads(*args, dinv, z1, b, *blocks)
        serial(*args, dinv, z2, b, *blocks)
        assert np.array_equal(z1, z2)
    assert krylov._dot_threads(x, b) == krylov._dot_serial(x, b)


# ------------------------------------------------------------------------------ GMRES


class Counted:
    """A preconditioner that counts its applications."""

    def __init__(self, m) -> None:
        self.m, self.calls = m, 0

    def apply(self, b):
        self.calls += 1
        return self.m.apply(b)


@pytest.mark.parametrize("pre", ["amg", "jacobi"])
@pytest.mark.parametrize("rtol", [1e-4, 1e-8])
def test_gmres_solves_a_convection_diffusion_system(pre, rtol):
    a = poisson(30, convection=0.5)  # nonsymmetric
    m = krylov.CSR.of(a)
    b = np.random.default_rng(11).standard_normal(a.shape[0])
    precond = Counted(vcycle(a) if pre == "amg" else multigrid.Jacobi(m.diagonal_inverse()))
    x, iterations, ok = krylov.gmres(m, b, np.zeros_like(b), precond, rtol, 2000)
    assert ok
    assert iterations == precond.calls  # an iteration is one application
    assert np.linalg.norm(b - a @ x) <= rtol * np.linalg.norm(b) * (1 + 1e-6)
    # |x - x*| <= |A^-1| |b - A x| <= |A^-1| rtol |b|
    exact = spla.spsolve(a.tocsc(), b)
    inv_norm = 1.0 / spla.svds(a.tocsc(), k=1, which="SM", return_singular_vectors=False)[0]
    assert np.linalg.norm(x - exact) <= inv_norm * rtol * np.linalg.norm(b)
    if pre == "amg":  # measured 6 (1e-4) and 10 (1e-8) V-cycles
        assert iterations <= 12


@pytest.mark.parametrize("convection", [0.5, 2.0])
def test_gmres_takes_no_more_v_cycles_than_bicgstab(convection):
    # measured at n = 60: convection 0.5, gmres 7 V-cycles to bicgstab's 10 (5
    # iterations); convection 2, 13 to 16 (8 iterations)
    a = poisson(60, convection=convection)
    m = krylov.CSR.of(a)
    b = np.random.default_rng(1).standard_normal(a.shape[0])
    pre = vcycle(a)
    bi, gm = Counted(pre), Counted(pre)
    _, _, ok_bi = krylov.bicgstab(m, b, np.zeros_like(b), bi, 1e-4, 500)
    _, _, ok_gm = krylov.gmres(m, b, np.zeros_like(b), gm, 1e-4, 500)
    assert ok_bi and ok_gm
    assert gm.calls < bi.calls


def test_gmres_converges_across_restarts():
    a = poisson(30, convection=0.5)
    m = krylov.CSR.of(a)
    b = np.random.default_rng(12).standard_normal(a.shape[0])
    pre = multigrid.Jacobi(m.diagonal_inverse())
    _, full, ok = krylov.gmres(m, b, np.zeros_like(b), pre, 1e-8, 2000)
    assert ok and full > 10  # measured 115: a cycle of 10 cannot do it
    x, iterations, ok = krylov.gmres(m, b, np.zeros_like(b), pre, 1e-8, 2000, restart=10)
    assert ok and iterations > full  # restarting costs iterations (measured 164 at 5)
    assert np.linalg.norm(b - a @ x) <= 1e-8 * np.linalg.norm(b) * (1 + 1e-6)


def test_gmres_reports_an_exhausted_maxiter():
    a = poisson(30, convection=0.5)
    m = krylov.CSR.of(a)
    b = np.ones(a.shape[0])
    pre = Counted(multigrid.Jacobi(m.diagonal_inverse()))
    for restart in (30, 4):  # inside a cycle and across restarts
        pre.calls = 0
        x, iterations, ok = krylov.gmres(m, b, np.zeros_like(b), pre, 1e-10, 7, restart=restart)
        assert not ok and iterations == 7 == pre.calls
        # what it returns is the best iterate so far, better than the start
        assert np.linalg.norm(b - a @ x) < np.linalg.norm(b)


def test_gmres_zero_rhs_warm_start_and_breakdown():
    a = poisson(10)
    m = krylov.CSR.of(a)
    x, iterations, ok = krylov.gmres(m, np.zeros(100), np.ones(100), vcycle(a), 1e-8, 10)
    assert ok and iterations == 0 and not x.any()
    b = np.ones(100)
    exact = spla.spsolve(a.tocsc(), b)
    _, iterations, ok = krylov.gmres(m, b, exact, vcycle(a), 1e-8, 10)
    assert ok and iterations == 0
    # a zero preconditioner (Jacobi of a zero diagonal): a singular least-squares problem
    r = krylov.CSR.of(sp.csr_matrix(np.array([[0.0, 1.0], [-1.0, 0.0]])))
    _, _, ok = krylov.gmres(
        r, np.array([1.0, 0.0]), np.zeros(2), multigrid.Jacobi(np.zeros(2)), 1e-8, 10
    )
    assert not ok


def test_gmres_stops_on_an_invariant_space():
    # a diagonal matrix with 3 distinct eigenvalues: the exact solution after 3 steps
    a = sp.diags(np.repeat([1.0, 2.0, 5.0], 20)).tocsr()
    m = krylov.CSR.of(a)
    b = np.random.default_rng(13).standard_normal(60)
    x, iterations, ok = krylov.gmres(m, b, np.zeros(60), multigrid.Jacobi(np.ones(60)), 1e-14, 50)
    assert ok and iterations == 3
    np.testing.assert_allclose(x, b / a.diagonal(), rtol=1e-12)


def test_unsigned_indices_are_a_view_or_a_checked_copy():
    from isphflume.indices import UINT32_MAX, unsigned

    small = np.arange(5, dtype=np.int32)
    view = unsigned(small)
    assert view.dtype == np.uint32 and np.shares_memory(view, small)
    wide = np.array([0, 7, UINT32_MAX], dtype=np.int64)
    assert unsigned(wide).dtype == np.uint32 and unsigned(wide).tolist() == wide.tolist()
    past = np.array([0, UINT32_MAX + 1], dtype=np.int64)
    assert unsigned(past).dtype == np.int64  # signed, never wrapped
    assert unsigned(past).tolist() == past.tolist()
    with pytest.raises(ValueError, match="negative"):
        unsigned(np.array([3, -1], dtype=np.int64))  # would wrap to 2^32 - 1


def test_the_solve_gives_the_same_bits_over_signed_and_unsigned_indices():
    # the index type changes numba's indexing, not the arithmetic (isphflume.indices)
    a = poisson(30, convection=0.4)
    rng = np.random.default_rng(4)
    b = rng.standard_normal(a.shape[0])
    m = krylov.CSR.of(a)
    assert m.indices.dtype == np.uint32 and m.indptr.dtype == np.uint32
    signed = krylov.CSR(a.indptr.astype(np.int64), a.indices.astype(np.int64), a.data, a.shape)
    out = []
    for mat in (m, signed):
        v = vcycle(a)
        v.A[0] = mat
        x, _, ok = krylov.bicgstab(mat, b, np.zeros_like(b), v, 1e-8, 200)
        assert ok
        out.append(x)
    assert np.array_equal(out[0], out[1])
