"""The exact projection (sph.projection = "exact", Flume.project_exactly).

After the PPE's solve, GMRES on div(grad phi) = div u^{n+1} - s itself: its operator must
be the source stage's divergence of the correct stage's gradient (so that the residual it
reports is the divergence u^{n+1} keeps), it must remove more of that divergence than a
further pass of the approximate projection, leave still water still, and be off by default.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from test_placed_wave import SETS as PLACED_WAVE
from test_reproject import _step

from isphflume import reprojection
from isphflume.config import CaseError, load_case
from isphflume.model import Flume
from isphflume.ppe_source import divergence_source
from isphflume.simulation import build
from isphflume.sph import krylov, multigrid

pytestmark = pytest.mark.usefixtures("one_numba_thread")

WAVE = [*PLACED_WAVE, "wave.epsilon=0.5"]


def _rows(flume, reg):
    return flume.fluid & ~reg.dirichlet & (reg.depth <= 0.0)


def _rms_source(flume, nb, reg, dt, rows):
    s = divergence_source(flume, nb, reg, flume.particles.u, flume.particles.w, dt)
    return float(np.sqrt(np.mean(s[rows] ** 2)))


def _left(monkeypatch, sets, method: str, steps: int) -> np.ndarray:
    """The rms residual divergence source over the divergence rows whose fluid correction
    matrix is not degenerate (reg.lfluid[3]), after / before the further projection, over
    ``steps`` steps of the placed eps = 0.5 wave in the coarse CI flume (dx = h/8)."""
    case = load_case("solitary", [*WAVE, *sets])
    seen = []
    original = getattr(Flume, method)

    def recorded(self, nb, reg, dt):
        rows = _rows(self, reg) & reg.lfluid[3]
        before = _rms_source(self, nb, reg, dt, rows)
        grad_phi = original(self, nb, reg, dt)
        seen.append(_rms_source(self, nb, reg, dt, rows) / before)
        return grad_phi

    monkeypatch.setattr(Flume, method, recorded)
    _step(case, steps)
    return np.array(seen)


def test_the_exact_projection_removes_more_divergence_than_a_pass(monkeypatch):
    exact = _left(monkeypatch, ["sph.projection=exact"], "project_exactly", 30)
    passes = _left(
        monkeypatch, ["sph.projection=approximate", "sph.projection_passes=2"], "reproject", 30
    )
    assert exact.size == passes.size == 30
    # measured: a pass leaves 0.57-0.86 of the residual (median 0.84); the exact
    # projection's 4 iterations 0.15-0.62 (median 0.47; 1, 2 and 8 iterations: medians
    # 0.82, 0.70 and 0.23)
    assert np.median(exact) < 0.75 * np.median(passes), (np.median(exact), np.median(passes))
    assert exact.max() < 0.9, exact.max()


def test_the_operator_is_the_source_stages_divergence_of_the_gradient():
    """-div(grad phi) of the operator's rows is what the source stage reads off
    u - dt/rho grad phi: b - A phi is then the divergence u^{n+1} keeps."""
    flume = _step(load_case("solitary", [*WAVE, "sph.projection=exact"]), 5)
    # one more step by hand, up to the correct stage, as Flume.step takes it
    from isphflume.model import _Clock
    from isphflume.sph.neighbours import find_neighbours

    tm = load_case("solitary", WAVE).time
    dt = flume.stable_dt(tm.cfl, tm.viscous, tm.force, tm.dt_max)
    flume._drift(0.5 * dt, flume.time + 0.5 * dt)
    pa = flume.particles
    nb = find_neighbours(pa.x, pa.z, flume.active, flume.physics.h, flume._pairs)
    reg = flume.classify(nb)
    us, ws, _ = flume.predict(nb, reg, dt)
    source, accel, offset = flume.source(nb, reg, us, ws, dt)
    p, pd, _ = flume.solve(nb, reg, source, accel, offset, dt, _Clock())
    gx, gz = flume.pressure_gradient(nb, reg, p, pd)
    flume.correct(reg, us, ws, gx, gz, p, dt)
    rows = reprojection.exact_rows(flume, reg)
    op = reprojection._ExactOperator(flume, reg, reprojection.exact_pairs(flume, nb, reg), rows)
    rng = np.random.default_rng(7)
    phi = rng.normal(size=int(flume.active.sum())) * 100.0  # Pa
    a_phi = op.matvec(phi, np.empty_like(phi))
    b = divergence_source(flume, nb, reg, pa.u, pa.w, dt)
    full = op.phi(phi)
    hx, hz = flume.pressure_gradient(nb, reg, full, full)
    rho, f = flume.physics.density, flume.fluid
    u, w = pa.u.copy(), pa.w.copy()
    u[f] -= dt / rho * hx[f]
    w[f] -= dt / rho * hz[f]
    after = divergence_source(flume, nb, reg, u, w, dt)
    r = rows[flume.active]
    expected = (b - after)[flume.active][r]  # the source falls by -div(grad phi)
    assert np.allclose(a_phi[r], expected, rtol=1e-9, atol=1e-9 * np.abs(expected).max())
    # and on the other rows the step's matrix itself
    m = flume.solver._last_matrix
    assert np.array_equal(a_phi[~r], m.matvec(phi)[~r])


def test_the_contact_lines_rows_are_left_out():
    """The rows within a support of the surface and of a wall (where the divergence and
    the gradient read different supports) keep the step's matrix; every other row the
    PPE asks a divergence of is an exact row."""
    tank = ["resolution.dx=0.02", "tank.length=0.4", "tank.height=0.4", "tank.water_depth=0.3"]
    flume = _step(load_case("hydrostatic", [*tank, "sph.projection=exact"]), 2)
    from isphflume.sph.neighbours import find_neighbours

    pa = flume.particles
    nb = find_neighbours(pa.x, pa.z, flume.active, flume.physics.h, flume._pairs)
    reg = flume.classify(nb)
    flume.predict(nb, reg, 1e-3)  # sets reg.by_walls
    rows = reprojection.exact_rows(flume, reg)
    divergence_rows = _rows(flume, reg)
    corner = divergence_rows & ~rows
    assert rows.sum() > 0.8 * flume.fluid.sum()
    assert corner.any()
    # the contact lines: near the surface (the top rows) and by the side walls (x = 0, L)
    assert np.all(pa.z[corner] > 0.3 - 3 * 0.02)
    assert np.all(np.minimum(pa.x[corner], 0.4 - pa.x[corner]) < 2 * 1.3 * 0.02)


class _Recorded:
    """A matvec-only operator that keeps every vector it is applied to."""

    def __init__(self, csr):
        self.csr, self.seen = csr, []

    def matvec(self, x, out):
        self.seen.append(x.copy())
        return self.csr.matvec(x, out)


def _system(n=60):
    rng = np.random.default_rng(3)
    a = sp.random(n, n, density=0.1, random_state=4) + sp.identity(n) * 4.0
    return krylov.CSR.of(sp.csr_matrix(a)), a, rng.normal(size=n)


def test_gmres_takes_an_operator_with_matvec_alone():
    csr, a, b = _system()
    n = b.size
    jacobi = multigrid.Jacobi(csr.diagonal_inverse())
    x1, it1, _ = krylov.gmres(csr, b, np.zeros(n), jacobi, 0.0, 5, restart=5)
    op = _Recorded(csr)
    cycles = []
    x2, it2, _ = krylov.gmres(op, b, np.zeros(n), jacobi, 0.0, 5, restart=5, coefficients=cycles)
    assert it1 == it2 == 5
    assert np.array_equal(x1, x2)
    # and five iterations did reduce the residual (a GMRES that did nothing would not)
    assert np.linalg.norm(b - a @ x2) < 0.5 * np.linalg.norm(b)
    # the coefficients rebuild x from the vectors the operator saw, in order: what the
    # exact projection's grad phi = sum_i y_i grad z_i relies on
    (y,) = cycles
    assert len(op.seen) == len(y) == 5
    assert np.allclose(
        sum(yi * z for yi, z in zip(y, op.seen, strict=True)), x2, rtol=0, atol=1e-12
    )


def test_gmres_coefficients_when_the_space_is_invariant():
    # b an eigenvector of A (identity preconditioner): one product, one coefficient, exact
    n = 8
    a = krylov.CSR.of(sp.csr_matrix(sp.diags(np.arange(1.0, n + 1.0))))
    b = np.zeros(n)
    b[2] = 1.0
    op = _Recorded(a)
    cycles = []
    x, it, converged = krylov.gmres(
        op, b, np.zeros(n), multigrid.Jacobi(np.ones(n)), 0.0, 4, restart=4, coefficients=cycles
    )
    assert it == 1 and converged
    assert len(cycles[0]) == len(op.seen) == 1
    assert np.allclose(cycles[0][0] * op.seen[0], x) and x[2] == pytest.approx(1.0 / 3.0)


def test_gmres_refuses_what_a_matvec_alone_cannot_do():
    csr, _, b = _system()
    jacobi = multigrid.Jacobi(csr.diagonal_inverse())
    with pytest.raises(ValueError, match="restart"):
        krylov.gmres(_Recorded(csr), b, np.zeros(b.size), jacobi, 0.0, 10, restart=5)
    with pytest.raises(ValueError, match="x0 = 0"):
        krylov.gmres(_Recorded(csr), b, np.ones(b.size), jacobi, 0.0, 5, restart=5)


def test_the_next_solve_starts_from_its_own_last_answer():
    """PressureSolver.x0_offset comes off the next first guess, once: given the offset
    that makes the first guess the solution, the solve takes no iteration."""
    from isphflume.sph.pressure_solver import PressureSolver

    csr, a, b = _system()
    exact = np.linalg.solve(a.toarray(), b)
    solver = PressureSolver(preconditioner="jacobi")
    x0 = exact + 5.0
    solver.x0_offset = np.full(b.size, 5.0)
    x, info = solver.solve(sp.csr_matrix(a), b, x0)
    assert info.iterations == 0 and np.allclose(x, exact)
    assert solver.x0_offset is None  # used once
    _, info = solver.solve(sp.csr_matrix(a), b, x0)
    assert info.iterations > 0


def test_still_water_stays_still_with_the_exact_projection():
    tank = ["resolution.dx=0.02", "tank.length=0.4", "tank.height=0.4", "tank.water_depth=0.3"]
    speeds = []
    for sets in (["sph.projection=approximate"], [], ["sph.projection_stop=tolerance"]):
        flume = _step(load_case("hydrostatic", [*tank, *sets]), 50)
        speeds.append(float(np.hypot(flume.particles.u, flume.particles.w)[flume.fluid].max()))
    # measured after 50 steps: 3.4e-5 m/s with the approximate projection, 6.9e-6 with
    # the exact one's 4 iterations a step (the default); a projection that stirred still
    # water would show here
    assert speeds[1] != speeds[0]  # the projection ran
    assert speeds[1] < max(2.0 * speeds[0], 1e-5), speeds
    # stopped once what it is to remove is within the PPE solve's own tolerance, in still
    # water it stops at once (the divergence left measured 0.09-0.40 of solver.rtol |b|
    # over 100 steps of the built-in tank), so it does nothing
    assert speeds[2] == speeds[0]


def test_the_exact_projection_stops_at_the_solves_tolerance_not_before():
    # a moving wave of eps = 0.5: what the approximate projection leaves lies well above
    # the solve's tolerance (5.5 times it at the median over the paddle's coarse solitary
    # case's first 100 steps), so the stop at tolerance takes the projection's iterations
    # as the fixed count (the default) does: the two part by far less than the projection
    # moves (at eps = 0.1 it is otherwise: README, "When it stops")
    sets = (["sph.projection_stop=tolerance"], [], ["sph.projection=approximate"])
    runs = [_step(load_case("solitary", [*WAVE, *more]), 20) for more in sets]
    u = [np.hypot(f.particles.u, f.particles.w)[f.fluid] for f in runs]
    assert np.max(np.abs(u[2] - u[1])) > 1e-4  # the projection acted (m/s)
    assert np.max(np.abs(u[0] - u[1])) < 0.01 * np.max(np.abs(u[2] - u[1]))


def test_the_exact_projection_is_the_consistent_schemes_default():
    assert load_case("solitary").sph.projection == "exact"
    assert load_case("hydrostatic").sph.projection == "exact"
    # the paper's formulations keep the paper's projection
    for scheme in ("paper", "eq15"):
        assert load_case("solitary", [f"sph.scheme={scheme}"]).sph.projection == "approximate"


@pytest.mark.parametrize("iterations", [0, 9])
def test_the_number_of_iterations_is_checked(iterations):
    with pytest.raises(CaseError):
        load_case("solitary", ["sph.projection=exact", f"sph.projection_iterations={iterations}"])


@pytest.mark.parametrize(
    "sets",
    [
        ["sph.scheme=eq15"],
        ["sph.density_correction=0.5"],
        ["sph.projection_passes=2"],
        ["sph.divergence=difference"],
    ],
)
def test_the_exact_projection_refuses_what_it_cannot_do(sets):
    with pytest.raises(CaseError, match="sph.projection = 'exact'"):
        load_case("solitary", [*sets, "sph.projection=exact"])
    if sets != ["sph.scheme=eq15"]:  # the default refuses them too, naming the way out
        with pytest.raises(CaseError, match="set sph.projection = 'approximate'"):
            load_case("solitary", sets)
    load_case("solitary", [*sets, "sph.projection=approximate"])


def test_a_flume_built_by_hand_refuses_the_exact_projection_it_cannot_do():
    from isphflume.geometry import hydrostatic_tank
    from isphflume.physics import Physics

    pa = hydrostatic_tank(0.4, 0.4, 0.2, 0.02)
    with pytest.raises(ValueError, match="projection='approximate'"):
        Flume(pa, Physics(dx=0.02, h=0.026, gradient="symmetric"))
    Flume(pa, Physics(dx=0.02, h=0.026, gradient="symmetric", projection="approximate"))


def test_each_step_reports_the_projections_iterations():
    # stopped at tolerance, still water: none (what is left lies within the solve's
    # tolerance), the placed wave: 4 in every step; the default: 4 in still water too
    tank = ["resolution.dx=0.02", "tank.length=0.4", "tank.height=0.4", "tank.water_depth=0.3"]
    stop = ["sph.projection_stop=tolerance"]
    for case, expected in (
        (load_case("hydrostatic", [*tank, *stop]), {0}),
        (load_case("hydrostatic", tank), {4}),
        (load_case("solitary", [*WAVE, *stop]), {4}),
    ):
        flume = build(case)
        tm = case.time
        taken = {
            flume.step(
                flume.stable_dt(tm.cfl, tm.viscous, tm.force, tm.dt_max)
            ).projection_iterations
            for _ in range(10)
        }
        assert taken == expected, (case.kind, taken)
