"""Still water in a closed tank: the pressure must be rho g (h - z) and nothing may move.

A coarse tank, 0.4 m x 0.4 m with 0.3 m of water at dx = 0.02 m (20 x 15 fluid particles),
run for 0.5 s (about 1.7 periods of the tank's first sloshing mode, so a spurious motion has
time to show).  Tolerances are set from what a still tank must do, with the measured values
of this solver noted beside each; tests the solver does not pass yet are strict xfails with
the measured failure as reason.
"""

from __future__ import annotations

import numpy as np
import pytest

from isphflume.config import load_case
from isphflume.kinds.hydrostatic import hydrostatic_error
from isphflume.simulation import build, run

DX = 0.02
LENGTH, HEIGHT, DEPTH = 0.4, 0.4, 0.3
END = 0.5
G = 9.81
OVERRIDES = [
    f"resolution.dx={DX}",
    f"tank.length={LENGTH}",
    f"tank.height={HEIGHT}",
    f"tank.water_depth={DEPTH}",
    f"time.end={END}",
    "output.vtk=false",
    "output.figures=false",
]
PAPER_SURFACE = "sph.free_surface_pressure=particle"


pytestmark = pytest.mark.usefixtures("one_numba_thread")


@pytest.fixture(scope="module")
def case():
    return load_case("hydrostatic", OVERRIDES)


@pytest.fixture(scope="module")
def summary(case, tmp_path_factory):
    return run(case, tmp_path_factory.mktemp("hydrostatic"))


def _level(flume) -> float:
    """Mean still-water level, m: the top fluid particle of each dx-wide column + dx/2."""
    pa, f = flume.particles, flume.fluid
    ncol = round(LENGTH / DX)
    col = np.clip((pa.x[f] / DX).astype(int), 0, ncol - 1)
    top = np.full(ncol, -np.inf)
    np.maximum.at(top, col, pa.z[f])
    return float(top.mean() + 0.5 * DX)


@pytest.fixture(scope="module")
def history(case):
    """Step the flume as run() does (eq. 20 time step) and record, after every step, the
    level and the fluid's bounding box."""

    def record(flume):
        pa, f = flume.particles, flume.fluid
        return flume.time, _level(flume), pa.x[f].min(), pa.x[f].max(), pa.z[f].min(), pa.z[f].max()

    return _step_to_end(case, record)


def _step_to_end(case, record):
    """Step a flume of ``case`` to END with the eq. 20 time step; rows of ``record(flume)``
    after every step, and the flume."""
    flume = build(case)
    tm = case.time
    rows = []
    while flume.time < END - 1e-12:
        dt = min(flume.stable_dt(tm.cfl, tm.viscous, tm.force, tm.dt_max), END - flume.time)
        flume.step(dt)
        rows.append(record(flume))
    return np.array(rows), flume


# ----------------------------------------------------------------------------- first step


def test_free_surface_is_exactly_the_top_row_at_the_first_step(case):
    flume = build(case)
    f = flume.fluid
    z0 = flume.particles.z[f].copy()
    top_row = np.isclose(z0, z0.max())
    assert top_row.sum() == round(LENGTH / DX)
    flume.step(flume.stable_dt(case.time.cfl, case.time.viscous, case.time.force, 0.01))
    flagged = flume.particles.free_surface[f]
    # measured: 20 flagged, all 20 of the top row, nothing below it
    assert not (flagged & ~top_row).any(), "an interior particle was taken for free surface"
    assert not (top_row & ~flagged).any(), "a top-row particle was not flagged"


def test_first_step_pressure_is_hydrostatic(case):
    # p = 0 on the surface, dx/2 above the top row's centres: the top row's pressure is
    # the PPE's unknown, extrapolated from the rows below, and should be rho g dx/2 = 98 Pa
    # (measured 105-106 Pa); the whole profile's relative L2 error measured 0.0117
    flume = build(case)
    flume.step(flume.stable_dt(case.time.cfl, case.time.viscous, case.time.force, 0.01))
    assert hydrostatic_error(flume, case) < 0.02
    f = flume.fluid
    top = f & np.isclose(flume.particles.z, flume.particles.z[f].max())
    rho_g_half_dx = 1000.0 * G * DX / 2
    assert flume.particles.p[top] == pytest.approx(rho_g_half_dx, rel=0.15)


def test_first_step_pressure_with_the_papers_surface_condition():
    # the paper's condition, p = 0 on the top row's centres (z = h - dx/2), shifts the
    # whole profile by rho g dx/2: a relative L2 error of about (dx/2) / rms(h - z),
    # 0.01 / 0.173 = 0.058 (measured 0.0507), and p on the top row exactly 0
    case = load_case("hydrostatic", [*OVERRIDES, PAPER_SURFACE])
    flume = build(case)
    flume.step(flume.stable_dt(case.time.cfl, case.time.viscous, case.time.force, 0.01))
    depth = (np.arange(round(DEPTH / DX)) + 0.5) * DX  # h - z of the particle rows
    predicted = (DX / 2) / np.sqrt(np.mean(depth**2))
    assert hydrostatic_error(flume, case) == pytest.approx(predicted, rel=0.2)
    f = flume.fluid
    top = f & np.isclose(flume.particles.z, flume.particles.z[f].max())
    assert np.all(flume.particles.p[top] == 0.0)


# ----------------------------------------------------------------------------- the run


def test_run_completes_without_losing_a_particle(case, summary, history):
    rows, flume = history
    assert summary["status"] == "completed"
    assert summary["time"] == pytest.approx(END)
    n0 = round(LENGTH / DX) * round(DEPTH / DX)
    assert summary["n_fluid"] == n0 == int(flume.fluid.sum())
    # every fluid particle stays inside the tank walls (x in [0, L], z in [0, H]) at every
    # step. Measured: x in [0.0000, 0.4000] (fluid reaches the wall line, not beyond it),
    # z >= 0.0082 m; a tolerance of 1e-3 dx only absorbs round-off at the wall line
    tol = 1e-3 * DX
    assert rows[:, 2].min() >= -tol
    assert rows[:, 3].max() <= LENGTH + tol
    assert rows[:, 4].min() >= 0.0
    assert rows[:, 5].max() <= HEIGHT
    assert np.isfinite(flume.particles.p).all()


def test_pressure_stays_hydrostatic(summary):
    # the first step's error (0.0117) may not grow: a still tank's pressure stays within
    # 2 % of rho g (h - z). Measured 0.0018 at t = 0.5 s (0.064 with the paper's surface
    # condition, and 0.0084 with p = 0 on the surface but eq. 15 on the whole of p: its
    # lattice factor, 1.0105 at h = 1.3 dx, let the slope settle 1 % short)
    assert summary["pressure_error_rel"] < 0.02


def test_pressure_stays_hydrostatic_with_gmres(tmp_path):
    # solver.ppe = "gmres" from the case file: the same bound as bicgstab's run above
    # (measured at 2993414 + gmres: 5.3e-5, 1.67 V-cycles a step, to bicgstab's 4.5e-5,
    # 1.12 iterations)
    case = load_case("hydrostatic", [*OVERRIDES, "solver.ppe=gmres"])
    assert case.solver.ppe == "gmres"
    summary = run(case, tmp_path)
    assert summary["status"] == "completed"
    assert summary["pressure_error_rel"] < 0.02


def test_fluid_stays_still(summary):
    # Bound: the free-fall speed over one particle spacing, sqrt(2 g dx) = 0.63 m/s. A
    # particle-scale error (a particle losing its support for one spacing) gives speeds of
    # that order; sqrt(g h) = 1.7 m/s would be too loose to catch it. Still water must stay
    # an order of magnitude below the particle-scale free-fall speed. Measured: 0.010 m/s
    # (0.070 m/s while the surface normal at the corners counted the dry wall above the
    # water, which pushed the corner particles off the walls)
    bound = 0.1 * np.sqrt(2.0 * G * DX)
    history = np.array(summary["max_speed_history"])
    assert history[:, 1].max() < bound
    # and the run does not warn (diagnostics.health): still water's E - W is round-off
    assert summary["warnings"] == []


def test_deep_tank_stays_still(tmp_path):
    # 30 rows of water (0.6 m at dx = 0.02) for 1.5 s: the depth at which a square
    # lattice, pushed apart by eq. 15's repulsion in proportion to the hydrostatic
    # pressure, shears along its diagonals out of the bottom corners. Same bound as
    # test_fluid_stays_still. Measured 0.021 m/s (0.15 m/s with the repulsion uncapped,
    # sph.repulsion_cap = 0; 0.19 m/s with the paper's settings)
    over = [*OVERRIDES, "tank.length=0.6", "tank.height=0.7", "tank.water_depth=0.6"]
    summary = run(load_case("hydrostatic", [*over, "time.end=1.5"]), tmp_path)
    assert np.array(summary["max_speed_history"])[:, 1].max() < 0.1 * np.sqrt(2.0 * G * DX)
    assert summary["pressure_error_rel"] < 0.02  # measured 0.0007


def test_still_water_level_holds(history):
    # measured: within 0.04 dx of 0.300 m over the 0.5 s (with eq. 15 on the surface
    # particles, sph.surface_pressure_gradient = "kernel", it fell by 1.2 dx: the top row
    # fell at g/2 and pressed into the row below)
    rows, _ = history
    # incompressible fluid in a closed tank: the level may wobble by a fraction of dx
    assert np.abs(rows[:, 1] - DEPTH).max() < 0.25 * DX


# ---------------------------------------------------- the consistent step's equilibrium


@pytest.mark.parametrize(
    ("scheme", "expect_still"), [("consistent", True), ("eq15", False), ("paper", False)]
)
def test_a_lattice_tank_is_a_discrete_equilibrium_of_the_consistent_step(
    tmp_path, scheme, expect_still
):
    # the consistent operator pair (sph.consistent) makes rho g (h - z) the discrete PPE's
    # solution and balances gravity exactly on every support, the surface rows and the
    # wall corners included. Measured over 0.5 s, largest speed: consistent 4.3e-5 m/s
    # (the shifting's response to round-off), eq15 0.0092 m/s, paper 0.46 m/s (their
    # supports under the surface and at the corners are not exact): the bound of 1 mm/s
    # separates them by ten times either way
    summary = run(load_case("hydrostatic", [*OVERRIDES, f"sph.scheme={scheme}"]), tmp_path)
    fastest = np.array(summary["max_speed_history"])[:, 1].max()
    assert (fastest < 1e-3) == expect_still, f"{scheme}: {fastest:.3g} m/s"


# ------------------------------------------------------------ the time integration


@pytest.mark.parametrize(
    ("position_update", "expect_bounded"),
    [("leapfrog", True), ("euler", True), ("trapezoid", False)],
)
def test_a_disturbed_still_surface_does_not_gain_energy(position_update, expect_bounded):
    # every fluid particle displaced by 1e-3 dx at random: the tank's shortest surface
    # waves are excited. For one mode x'' = -w^2 x, r^n+1 = r^n + dt (u^n + u^n+1)/2 with
    # the force taken at r^n amplifies each step by |lambda|^2 = 1 + (w dt)^2 / 2, a growth
    # rate w^2 dt / 4; the leapfrog (forces at the midpoint) and eq. 10 are symplectic,
    # |lambda| = 1. Measured, largest speed over 2.5-3 s against 0.5-1 s (after the
    # response to the displacement): leapfrog 1.026, euler 1.026, trapezoid 1.88; the
    # bound of 1.4 separates them by a third either way. Without the particle-scale
    # viscosity, which damps these waves too (the trapezoid's 1.88 became 1.25 with it):
    # this is the integrator's property
    sets = [f"sph.position_update={position_update}", "sph.particle_viscosity=0"]
    case = load_case("hydrostatic", [*OVERRIDES, *sets])
    flume = build(case)
    pa, f = flume.particles, flume.fluid
    rng = np.random.default_rng(12)
    pa.x[f] += 1e-3 * DX * rng.standard_normal(int(f.sum()))
    pa.z[f] += 1e-3 * DX * rng.standard_normal(int(f.sum()))
    tm, end, speeds = case.time, 3.0, []
    while flume.time < end - 1e-12:
        dt = min(flume.stable_dt(tm.cfl, tm.viscous, tm.force, tm.dt_max), end - flume.time)
        flume.step(dt)
        speeds.append((flume.time, float(np.hypot(pa.u[f], pa.w[f]).max())))
    t, v = np.array(speeds).T
    growth = v[t >= 2.5].max() / v[(t >= 0.5) & (t <= 1.0)].max()
    assert (growth < 1.4) == expect_bounded, f"{position_update}: x{growth:.3g}"


@pytest.mark.parametrize(
    ("divergence", "wall_flow"),
    [("difference", "neighbour"), ("difference", "wall"), ("corrected", "neighbour")],
)
def test_every_divergence_and_wall_flow_keeps_the_equilibrium(tmp_path, divergence, wall_flow):
    # still water's uniform u* = dt g: tr(L grad u*) (the default) and the difference form
    # both read it as divergence-free on any support, and at rest the fluid's velocity
    # gradient is zero, so the walls' rows stop the same (no) flow whether they take it at
    # the wall line (the default) or at each neighbour: the lattice tank stays a discrete
    # equilibrium whichever of the non-default options is on (measured over 0.5 s:
    # 3.9e-5 m/s with the corrected divergence, 4.4e-5 with the difference form, the
    # shifting's response to round-off; the bound is the equilibrium test's)
    overrides = [*OVERRIDES, f"sph.divergence={divergence}", f"sph.wall_flow={wall_flow}"]
    if divergence == "difference":  # the exact projection's divergence is the corrected one
        overrides.append("sph.projection=approximate")
    summary = run(load_case("hydrostatic", overrides), tmp_path)
    fastest = np.array(summary["max_speed_history"])[:, 1].max()
    assert fastest < 1e-3, f"{fastest:.3g} m/s"


def test_the_stretched_surface_offset_is_half_a_layer_at_rest(tmp_path):
    # on the rest lattice the top particle sits d0 - dx/2 above the bed, and
    # z dx / (2 d0 - dx) is dx/2 to round-off: the tank is the same equilibrium, with the
    # same hydrostatic pressure (measured: 4.4e-5 m/s over 0.5 s, as with dx/2)
    case = load_case("hydrostatic", [*OVERRIDES, "sph.surface_offset=stretched"])
    flume = build(case)
    pa, f = flume.particles, flume.fluid
    top = f & (pa.z > pa.z[f].max() - 1e-9)
    assert np.allclose(flume.surface_offset()[top], 0.5 * DX, rtol=0, atol=1e-15)
    summary = run(case, tmp_path)
    fastest = np.array(summary["max_speed_history"])[:, 1].max()
    assert fastest < 1e-3, f"{fastest:.3g} m/s"
    flume.step(flume.stable_dt(case.time.cfl, case.time.viscous, case.time.force, 0.01))
    assert hydrostatic_error(flume, case) < 0.02  # the first-step test's bound
