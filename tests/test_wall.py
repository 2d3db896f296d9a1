"""The end wall: the force of still water on it is rho g h^2 / 2 per unit width, the top
of the water on it is found past a lone splash, and a run records both over time."""

from __future__ import annotations

import numpy as np
import pytest

from isphflume.config import load_case
from isphflume.diagnostics.wall import end_wall_particles, wall_force, wall_top
from isphflume.geometry import hydrostatic_tank
from isphflume.particles import FLUID
from isphflume.simulation import run
from isphflume.theory.wall import su_mirie_runup

RHO, G = 1000.0, 9.81
DX, LENGTH, HEIGHT, DEPTH = 0.02, 0.4, 0.4, 0.3


def test_the_wall_force_is_exact_for_a_hydrostatic_wall_pressure():
    """sum p_i dx over the wall column is the midpoint rule: exact for p = rho g (h - z),
    with the dry wall above the water at p = 0."""
    pa = hydrostatic_tank(LENGTH, HEIGHT, DEPTH, DX)
    wall = end_wall_particles(pa.x, pa.z, pa.kind, LENGTH, 0.0, DX)
    assert np.allclose(pa.x[wall], LENGTH + DX / 2) and pa.z[wall].min() == pytest.approx(DX / 2)
    assert wall.size == round(HEIGHT / DX)  # the corner particle below the bed is not in
    p = np.zeros(pa.n)
    p[wall] = np.maximum(RHO * G * (DEPTH - pa.z[wall]), 0.0)
    assert wall_force(p, wall, DX) == pytest.approx(RHO * G * DEPTH**2 / 2, rel=1e-12)


def test_the_top_of_the_water_on_the_wall_ignores_a_lone_splash():
    x_wall, dx = 1.0, 0.01
    z = (np.arange(20) + 0.5) * dx  # a column 0.2 m deep against the wall
    x = np.full(z.size, x_wall - dx / 2)
    kind = np.full(z.size, FLUID, dtype=np.int8)
    assert wall_top(x, z, kind, x_wall, 0.0, dx) == pytest.approx(0.2)
    # a drop 5 dx above the column's top particle is a splash, not run-up; one 1.5 dx above
    # it is the water's
    for gap, top in ((5.0, 0.2), (1.5, 0.2 + 1.5 * dx)):
        zs = np.append(z, z[-1] + gap * dx)
        xs = np.append(x, x_wall - dx / 2)
        ks = np.append(kind, FLUID).astype(np.int8)
        assert wall_top(xs, zs, ks, x_wall, 0.0, dx) == pytest.approx(top)
    # water 3 dx away from the wall is not on it, and water that left the bed is no column
    assert wall_top(x - 3 * dx, z, kind, x_wall, 0.0, dx) == 0.0
    assert wall_top(x, z + 0.1, kind, x_wall, 0.0, dx) == 0.0


def test_still_water_pushes_on_the_end_wall_with_rho_g_h2_over_2(tmp_path, one_numba_thread):
    """A still tank through the run loop.  The quadrature is exact for the hydrostatic
    profile (above), so the force's error is the wall pressures' own: measured 0.027 %
    (dx = 0.02) and 0.016 % (dx = 0.01); 0.2 % is the still tank's pressure accuracy the
    README states for the extrapolated free-surface condition."""
    case = load_case(
        "hydrostatic",
        [f"resolution.dx={DX}", f"tank.length={LENGTH}", f"tank.height={HEIGHT}",
         f"tank.water_depth={DEPTH}", "time.end=0.1", "output.vtk=false",
         "output.figures=true"],
    )  # fmt: skip
    wall = run(case, tmp_path)["end_wall"]
    exact = RHO * G * DEPTH**2 / 2
    assert wall["force_still"] == pytest.approx(exact, rel=1e-12)
    force = np.array(wall["force"])
    assert force[0, 0] > 0  # from the first step on: t = 0 has no pressure yet
    assert force[-1, 0] == pytest.approx(0.1)
    assert np.all(np.abs(force[:, 1] / exact - 1) < 2e-3)
    # and the water's top on the wall is the still level, to a hundredth of a particle
    runup = np.array(wall["runup"])
    assert np.all(np.abs(runup[:, 1]) < 0.01 * DX)
    assert (tmp_path / "figures" / "end_wall.png").is_file()


def test_su_mirie_runup_doubles_a_small_wave():
    assert su_mirie_runup(1e-4) / 1e-4 == pytest.approx(2.0, rel=1e-4)  # linear reflection
    assert su_mirie_runup(0.3) == pytest.approx(0.6 + 0.045 + 0.02025)


def test_a_solitary_run_records_its_end_wall_with_the_theory(tmp_path, one_numba_thread):
    case = load_case(
        "solitary",
        ["resolution.dx=0.05", "time.end=0.3", "output.vtk=false", "output.figures=false",
         "flume.length_factor=10", "measure.gauges=[0.5]", "measure.snapshot_times=[0.2]",
         "measure.profile_stations=[]"],
    )  # fmt: skip
    wall = run(case, tmp_path)["end_wall"]
    assert wall["x_wall"] == pytest.approx(2.0)
    assert wall["runup_max_theory"] == pytest.approx(su_mirie_runup(0.3) * 0.2)
    # the wave is still at the paddle: the far wall holds still water (0.2 m at dx = 0.05)
    force = np.array(wall["force"])[:, 1]
    assert np.all(np.abs(force / (RHO * G * 0.2**2 / 2) - 1) < 0.01)


def test_the_peak_between_samples_is_the_parabolas():
    from isphflume.diagnostics.wall import peak

    t = np.arange(0.0, 1.0, 0.05)
    y = 0.12 - 3.0 * (t - 0.4731) ** 2  # a parabola peaking between two samples
    tp, yp = peak(t, y)
    assert tp == pytest.approx(0.4731, abs=1e-9)
    assert yp == pytest.approx(0.12, abs=1e-12)
    assert yp > y.max()
    # a smooth peak that is not a parabola: closer than the largest sample
    y = 0.12 / np.cosh((t - 0.4731) / 0.26) ** 2
    assert abs(peak(t, y)[1] - 0.12) < 0.2 * abs(y.max() - 0.12)
    # at an end of the record, or on a plateau, the largest sample
    assert peak(t, t) == (pytest.approx(t[-1]), pytest.approx(t[-1]))
    assert peak(t, np.ones_like(t)) == (0.0, 1.0)


@pytest.mark.parametrize("eps", [0.1, 0.3, 0.45, 0.6])
def test_the_walls_rise_above_the_waves_runup(eps):
    # flume.height_factor = "auto": the walls stand 1.5 times Su & Mirie's run-up above
    # the still level, at least 2 h (the paper's case keeps its 2 h walls); at eps = 0.6 a
    # 2 h wall was overtopped and the box clamp stood in for it (103 clamps, dx = 0.01)
    from isphflume.kinds.solitary import _channel

    case = load_case("solitary", [f"wave.epsilon={eps}", "flume.depth=0.3"])
    height = _channel(case)[1]
    runup = su_mirie_runup(eps) * 0.3
    assert height >= 0.3 + 1.5 * runup - case.resolution.dx / 2
    assert height == pytest.approx(max(0.6, 0.3 + 1.5 * runup), abs=case.resolution.dx / 2)
    if eps <= 0.3:
        assert height == pytest.approx(0.6, abs=1e-12)


def test_a_wall_below_the_runup_is_warned_of(caplog):
    with caplog.at_level("WARNING", logger="isphflume"):
        load_case("solitary", ["wave.epsilon=0.6", "flume.height_factor=2"])
    assert "overtop" in caplog.text
    caplog.clear()
    with caplog.at_level("WARNING", logger="isphflume"):
        load_case("solitary", ["wave.epsilon=0.3", "flume.height_factor=2"])
    assert "overtop" not in caplog.text


def test_the_exact_projection_over_a_slope_is_warned_of(caplog):
    # measured: on the run-up case's beach the exact projection made energy (README,
    # 'Run-up on a beach'); the built-in runup case sets the approximate one
    with caplog.at_level("WARNING", logger="isphflume"):
        load_case("runup", ["sph.projection=exact"])
    assert "not flat" in caplog.text
    for sets in (["sph.projection=exact"], []):  # a flat bed; the runup case as built
        caplog.clear()
        with caplog.at_level("WARNING", logger="isphflume"):
            load_case("solitary" if sets else "runup", sets)
        assert "not flat" not in caplog.text
    assert load_case("runup").sph.projection == "approximate"


@pytest.mark.parametrize("value", ["0.5", "1", "tall"])
def test_a_wall_height_is_auto_or_above_the_water(value):
    from isphflume.config import CaseError

    with pytest.raises(CaseError, match='flume.height_factor = .*"auto" or a number greater'):
        load_case("solitary", [f"flume.height_factor={value}"])
