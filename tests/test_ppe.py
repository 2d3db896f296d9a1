"""The PPE (eq. 19) assembled by ``ppe.assemble`` and solved by ``pressure_solver.PressureSolver``.

Manufactured problem: a square lattice patch of fluid particles whose outer ring is
Dirichlet (p = 0).  Take p_exact = P sin(pi x/L) sin(pi z/L) with the ring values set to
zero, and the right-hand side -(discrete Laplacian of p_exact) from
``operators.laplacian`` (eq. 19, the operator the matrix is built from).  Then p_exact
is the exact solution of the *discrete* system, so the solve must reproduce it to the
solver's tolerance, not to a discretisation error: with rtol = 1e-8 and this small,
well-conditioned matrix (condition number 166) the measured error is 1e-10 to 3e-9
relative, so 1e-6 leaves a wide margin.
"""

import numpy as np
import pytest
import scipy.sparse as sp

from isphflume.particles import FLUID
from isphflume.sph import operators as op
from isphflume.sph import surface as sf
from isphflume.sph.neighbours import find_neighbours
from isphflume.sph.ppe import assemble
from isphflume.sph.pressure_solver import PPESolveError, PressureSolver

DX = 0.01
P = 1.0e3  # Pa


def _problem(n, ratio=1.3, all_dirichlet=False):
    h = ratio * DX
    length = n * DX
    k = (np.arange(n) + 0.5) * DX
    xx, zz = np.meshgrid(k, k)
    x, z = xx.ravel(), zz.ravel()
    m = x.size
    active = np.ones(m, bool)
    vol = np.full(m, DX * DX)
    link = np.arange(m, dtype=np.uint32)  # as Particles.link
    kind = np.full(m, FLUID, dtype=np.int8)
    eta2 = 0.01 * h * h
    nb = find_neighbours(x, z, active, h)
    ring = (x < DX) | (x > length - DX) | (z < DX) | (z > length - DX)
    dirichlet = np.ones(m, bool) if all_dirichlet else ring
    p_exact = P * np.sin(np.pi * x / length) * np.sin(np.pi * z / length)
    p_exact[dirichlet] = 0.0
    lap = op.laplacian(nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, vol, p_exact, link, eta2, active)
    if all_dirichlet:
        lap = np.random.default_rng(0).normal(size=m)  # ignored by Dirichlet rows
    zeros = np.zeros(m)
    a, b = assemble(
        nb=nb, vol=vol, link=link, kind=kind, unknown=np.arange(m), dirichlet=dirichlet,
        eta2=eta2, source=-lap, offset=zeros, accel=(zeros, zeros), rho=1000.0, h=h,
    )  # fmt: skip
    return a, b, p_exact, dirichlet


@pytest.fixture(scope="module")
def problem():
    return _problem(32)


COMBOS = [(m, pc) for m in ("cg", "bicgstab", "gmres") for pc in ("jacobi", "amg")]


def test_matrix_is_symmetric_m_matrix(problem):
    a, b, p_exact, dirichlet = problem
    a = a.copy()
    a.sum_duplicates()
    assert abs(a - a.T).max() < 1e-12 * abs(a).max()
    d = a.diagonal()
    assert np.all(d > 0)
    off = a - sp.diags(d)
    assert off.max() <= 0.0  # off-diagonal entries are -c_ij <= 0
    # a Dirichlet row is its diagonal alone, with a zero right-hand side
    rows = np.flatnonzero(dirichlet)
    assert np.all(np.diff(a.indptr)[rows] == 1) and np.all(b[rows] == 0.0)
    # A p_exact = b exactly (to round-off): the manufactured solution is the discrete one
    np.testing.assert_allclose(a @ p_exact, b, atol=1e-10 * np.abs(b).max())


@pytest.mark.parametrize("method, preconditioner", COMBOS)
def test_manufactured_solution(problem, method, preconditioner):
    a, b, p_exact, _ = problem
    solver = PressureSolver(method=method, preconditioner=preconditioner, rtol=1e-8)
    p, info = solver.solve(a, b, np.zeros_like(b))
    assert np.max(np.abs(p - p_exact)) < 1e-6 * np.max(np.abs(p_exact))
    assert info.iterations >= 1
    assert info.residual < solver.rtol
    assert info.residual == pytest.approx(np.linalg.norm(b - a @ p) / np.linalg.norm(b), rel=1e-6)
    assert solver.builds == (1 if preconditioner == "amg" else 0)


def test_cg_refuses_a_matrix_that_is_not_symmetric(problem):
    # CG's minimisation needs A = A^T; the flume's PPE (walls' Neumann rows, the
    # consistent Laplacian) is not, and there CG is refused rather than run
    a, b, _, _ = problem
    skew = a.tolil(copy=True)
    i = int(np.flatnonzero(np.diff(a.indptr) > 3)[0])
    j = int(a.indices[a.indptr[i] + 1])
    skew[i, j] = 2.0 * skew[i, j]
    for pc in ("jacobi", "amg"):
        with pytest.raises(PPESolveError, match="symmetric"):
            PressureSolver("cg", pc).solve(skew.tocsr(), b, np.zeros_like(b))
        # the other methods solve it
        p, info = PressureSolver("bicgstab", pc, rtol=1e-8).solve(skew.tocsr(), b, np.zeros_like(b))
        assert info.residual < 1e-8


@pytest.mark.parametrize("method", ["cg", "bicgstab", "gmres"])
def test_amg_needs_fewer_iterations_than_jacobi(problem, method):
    # measured on the 32 x 32 patch: cg 34 (jacobi) vs 10 (amg), bicgstab 25 vs 5
    a, b, _, _ = problem
    _, jac = PressureSolver(method, "jacobi").solve(a, b, np.zeros_like(b))
    _, amg = PressureSolver(method, "amg").solve(a, b, np.zeros_like(b))
    assert jac.iterations > amg.iterations


@pytest.mark.parametrize("method, preconditioner", COMBOS)
def test_warm_start_from_the_solution(problem, method, preconditioner):
    a, b, p_exact, _ = problem
    _, info = PressureSolver(method, preconditioner).solve(a, b, p_exact.copy())
    assert info.iterations <= 1
    assert info.residual < 1e-8


def test_amg_hierarchy_is_reused():
    a, b, p_exact, _ = _problem(24)
    solver = PressureSolver("bicgstab", "amg", rtol=1e-8)
    for _ in range(3):
        p, info = solver.solve(a, b, np.zeros_like(b))
    assert solver.builds == 1 and not info.rebuilt
    assert np.max(np.abs(p - p_exact)) < 1e-6 * P


def test_gmres_ages_the_hierarchy_by_v_cycles():
    # a gmres iteration is one V-cycle, a bicgstab iteration two: the limit of
    # rebuild_iterations (bicgstab iterations) is twice as many gmres iterations
    bi = PressureSolver("bicgstab", "amg", rebuild_iterations=4)
    gm = PressureSolver("gmres", "amg", rebuild_iterations=4)
    bi._fresh = gm._fresh = 1
    assert not bi._aged(4) and bi._aged(5)
    assert not gm._aged(8) and gm._aged(9)
    gm._fresh = 8  # and the 1.5 x the fresh solve's count, in its own iterations
    assert not gm._aged(12) and gm._aged(13)


def test_gmres_fresh_count_is_the_least_of_the_first_solves(problem):
    # a cold first solve is not what the hierarchy does warm: gmres takes the least of
    # the first GMRES_FRESH_SOLVES solves after a build; bicgstab keeps the first's
    a, b, p_exact, _ = problem
    for method in ("bicgstab", "gmres"):
        solver = PressureSolver(method, "amg", rtol=1e-8)
        _, cold = solver.solve(a, b, np.zeros_like(b))
        assert cold.iterations > 0 and solver._fresh == cold.iterations
        _, warm = solver.solve(a, b, p_exact.copy())
        assert warm.iterations == 0
        assert solver._fresh == (0 if method == "gmres" else cold.iterations)
        assert solver.builds == 1


def test_dirichlet_only_system_returns_zeros():
    a, b, _, _ = _problem(10, all_dirichlet=True)
    assert np.all(b == 0.0)
    for method, preconditioner in COMBOS:
        p, info = PressureSolver(method, preconditioner).solve(a, b, np.ones_like(b))
        assert np.all(p == 0.0)
        assert info.iterations == 0 and info.residual == 0.0


@pytest.mark.parametrize("method, preconditioner", COMBOS)
def test_iteration_limit_raises(problem, method, preconditioner):
    a, b, _, _ = problem
    solver = PressureSolver(method, preconditioner, maxiter=1)
    with pytest.raises(PPESolveError, match="did not converge"):
        solver.solve(a, b, np.zeros_like(b))


def test_extrapolated_surface_row_is_exact_for_a_hydrostatic_field():
    # a block of fluid whose top row is the free surface, with p = 0 a distance delta
    # (m) above it. Its rows are (ell + delta) p_s - delta p_bar = 0: p extrapolated
    # linearly from the Shepard mean of the interior below vanishes on the surface, so
    # the hydrostatic p = rho g (z_s + delta - z) satisfies them to round-off, and the
    # top row's own pressure is rho g delta, not the paper's 0
    n, rows, rho, g, delta = 12, 8, 1000.0, 9.81, 0.5 * DX
    h = 1.3 * DX
    xx, zz = np.meshgrid((np.arange(n) + 0.5) * DX, (np.arange(rows) + 0.5) * DX)
    x, z = xx.ravel(), zz.ravel()
    m = x.size
    top = np.isclose(z, z.max())
    nb = find_neighbours(x, z, np.ones(m, bool), h)
    vol = np.full(m, DX * DX)
    up = np.ones(m)
    ell = sf.surface_depth(nb.ptr, nb.idx, nb.xij, nb.zij, nb.h, x, z, 0 * up, up, ~top, top)
    assert np.all(ell[top] > 0)
    zeros = np.zeros(m)
    a, b = assemble(
        nb=nb, vol=vol, link=np.arange(m), kind=np.full(m, FLUID, dtype=np.int8),
        unknown=np.arange(m), dirichlet=np.zeros(m, bool), eta2=0.01 * h * h, source=zeros,
        offset=zeros, accel=(zeros, zeros), rho=rho, h=h, depth=ell, delta=delta,
    )  # fmt: skip
    # each top row: d_ref on the diagonal, -d_ref delta/(ell + delta) spread over its
    # interior neighbours (its Shepard weights), nothing on other surface particles
    d_ref = 40.0 / (7.0 * h * h)
    rows = a.tocsr()
    for i in np.flatnonzero(top):
        cols = rows.indices[rows.indptr[i] : rows.indptr[i + 1]]
        vals = rows.data[rows.indptr[i] : rows.indptr[i + 1]]
        assert vals[cols == i].sum() == pytest.approx(d_ref, rel=1e-12)
        off = cols != i
        assert vals[off].sum() == pytest.approx(-d_ref * delta / (ell[i] + delta), rel=1e-12)
        assert not top[cols[off]].any()
    p = rho * g * (z.max() + delta - z)
    r = a @ p
    d = a.diagonal()
    assert np.abs(r[top]).max() < 1e-12 * (d[top] * p[top]).max()
    assert np.all(b[top] == 0.0)
    # its solution, with the interior rows set to the hydrostatic field, gives it back
    b = np.where(top, 0.0, a @ p)
    x_sol, info = PressureSolver(method="bicgstab", preconditioner="jacobi", rtol=1e-10).solve(
        a, b, np.zeros(m)
    )
    assert np.allclose(x_sol[top], rho * g * delta, rtol=1e-6)


@pytest.mark.parametrize("wall_flow", ["wall", "neighbour"])
def test_wall_rows_stop_the_flow_through_the_wall_line_only(wall_flow):
    # u = a (x - x_mid), w = -a z: divergence-free, and its normal velocity is zero on the
    # bed line z = 0 but not at the fluid particles above it (w = -a z there). A wall row
    # with sph.wall_flow = "wall" extrapolates each neighbour's normal velocity to the
    # line along its (corrected, exact for linear) gradient, so the bed's rows read this
    # flow as no flow at all: their right-hand side is that of still water to round-off.
    # The neighbour's own normal velocity ("neighbour", the last stops') is not zero
    # there: it moves those rows by 59 % of their still-water value here (a = 0.5/s,
    # dt = 1 ms), and holds the first fluid rows still along the normal
    from types import SimpleNamespace

    from isphflume.geometry import hydrostatic_tank
    from isphflume.model import Flume, Physics
    from isphflume.particles import WALL
    from isphflume.sph import consistent as cs

    dx, length, a_rate, dt = 0.02, 0.6, 0.5, 1e-3
    pa = hydrostatic_tank(length, 0.4, 0.2, dx)
    flume = Flume(pa, Physics(dx=dx, h=1.3 * dx, wall_flow=wall_flow))
    f = flume.fluid
    nb = find_neighbours(pa.x, pa.z, flume.active, flume.physics.h)
    zeros = np.zeros(pa.n)
    accel = (zeros, np.full(pa.n, -9.81))

    def wall_rhs(u, w):
        flume._u_n, flume._w_n = u, w
        lfluid = cs.correction_matrix(
            nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, flume.vol, f, f, cs.DET_MIN
        )
        grad_u = flume.fluid_velocity_gradient(nb, lfluid, u, w)
        grad, gap = flume._wall_flow(nb, SimpleNamespace(grad_u=grad_u))
        _, b = assemble(
            nb, flume.vol, pa.link, pa.kind, flume.unknown, np.zeros(pa.n, bool),
            flume.physics.eta2, zeros, zeros, accel, 1000.0, flume.physics.h, (u, w),
            (flume.normal_x, flume.normal_z), dt, velocity_gradient=grad, wall_gap=gap,
        )  # fmt: skip
        return b

    u = np.where(f, a_rate * (pa.x - 0.5 * length), 0.0)
    w = np.where(f, -a_rate * pa.z, 0.0)
    bed = (pa.kind == WALL) & (flume.normal_z > 0.5) & (np.abs(pa.x - 0.5 * length) < 0.2)
    rows = flume.unknown[bed]
    still = wall_rhs(zeros, zeros)[rows]
    moving = wall_rhs(u, w)[rows]
    change = np.abs(moving - still).max() / np.abs(still).max()
    if wall_flow == "wall":
        assert change < 1e-9
    else:
        assert change > 0.1


def test_q_in_the_assembly_pass_is_the_separate_pass_bit_for_bit():
    # a half-filled box of fluid with a free surface: truncated supports, q_i != 0
    from isphflume.sph import consistent as cs

    rng = np.random.default_rng(5)
    n = 20
    k = (np.arange(n) + 0.5) * DX
    xx, zz = np.meshgrid(k, k[: n // 2])
    x = xx.ravel() + rng.normal(0, 0.05 * DX, xx.size)
    z = zz.ravel() + rng.normal(0, 0.05 * DX, xx.size)
    m, h = x.size, 1.3 * DX
    active, vol, link = np.ones(m, bool), np.full(m, DX * DX), np.arange(m)
    kind = np.full(m, FLUID, dtype=np.int8)
    fluid = kind == FLUID
    include = rng.random(m) < 0.95
    eta2 = 0.01 * h * h
    nb = find_neighbours(x, z, active, h)
    lmat = cs.correction_matrix(nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, vol, fluid, include, cs.DET_MIN)  # fmt: skip
    q = cs.laplacian_correction(nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, vol, eta2, fluid, include, *lmat)  # fmt: skip
    assert np.abs(q[0]).max() > 0
    zeros = np.zeros(m)
    common = dict(
        nb=nb, vol=vol, link=link, kind=kind, unknown=np.arange(m), dirichlet=z > k[n // 2 - 2],
        eta2=eta2, source=rng.normal(size=m), offset=zeros, accel=(zeros, zeros), rho=1000.0,
        h=h, include=include,
    )  # fmt: skip
    a1, b1 = assemble(**common, q=q)
    a2, b2 = assemble(**common, lmat=lmat)
    for name in ("data", "indices", "indptr"):
        assert np.array_equal(getattr(a1, name), getattr(a2, name)), name
    assert np.array_equal(b1, b2)


def test_the_assembled_diagonal_is_each_rows_first_slot(monkeypatch, one_numba_thread):
    # the solitary flume's matrices (walls, dummies, extrapolated surface rows, a
    # paddle): 1 / diagonal from the first slots is krylov's sum over the rows, bit for bit
    import isphflume.pressure_stage as pressure_stage
    from isphflume.config import load_case
    from isphflume.simulation import build
    from isphflume.sph import krylov
    from isphflume.sph.ppe import assembled_diagonal_inverse

    matrices = []

    def keep(*args, **kwargs):
        a, b = assemble(*args, **kwargs)
        matrices.append(a)
        return a, b

    monkeypatch.setattr(pressure_stage, "assemble", keep)  # the solve stage's module
    flume = build(load_case("solitary", ["resolution.dx=0.05"]))
    for _ in range(3):
        flume.step(2e-3)
    assert len(matrices) == 3
    for a in matrices:
        assert (a.data[a.indptr[:-1]] > 0).all()
        want = krylov.CSR.of(a).diagonal_inverse()
        assert np.array_equal(assembled_diagonal_inverse(a), want)
