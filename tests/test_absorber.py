"""The absorbing end (isphflume.absorber): the ramp, the damping, the rate's criterion,
the case's checks, and the wave it absorbs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from isphflume.absorber import (
    CROSSINGS_E_FOLDS,
    Absorber,
    damping_rate,
    solitary_wavelength,
)


def test_the_ramp_is_quadratic_inside_and_zero_outside():
    zone = Absorber(8.0, 10.0, 4.0)
    x = np.array([0.0, 7.99, 8.0, 9.0, 10.0])
    np.testing.assert_allclose(zone.rate(x), [0.0, 0.0, 0.0, 1.0, 4.0])


def test_damping_multiplies_the_velocity_in_the_zone_only_and_counts_it():
    zone = Absorber(8.0, 10.0, 4.0)
    x = np.array([1.0, 9.0, 10.0, 9.5])
    fluid = np.array([True, True, True, False])  # a wall particle is never damped
    u, w = np.ones(4), -np.ones(4)
    n = zone.damp(x, u, w, fluid, 0.01)
    assert n == 2
    np.testing.assert_allclose(u, [1.0, math.exp(-0.01), math.exp(-0.04), 1.0])
    np.testing.assert_allclose(w, -u)


def test_the_rate_gives_its_e_folds_on_one_crossing():
    # the module's linear estimate: d ln H / dt = -2 sigma / 3 along the crest's path
    # x = c t through the zone; integrated over the crossing it is CROSSINGS_E_FOLDS
    c, length = 1.53, 3.0
    zone = Absorber(0.0, length, damping_rate(c, length))
    t = np.linspace(0.0, length / c, 20001)
    sigma = zone.rate(c * t)
    e_folds = np.sum(0.5 * (sigma[1:] + sigma[:-1]) * np.diff(t)) * 2.0 / 3.0
    assert e_folds == pytest.approx(CROSSINGS_E_FOLDS, rel=1e-6)


def test_the_papers_wave_is_three_metres_long():
    from isphflume.theory.solitary import SolitaryWave

    wave = SolitaryWave(0.2, 0.3)
    assert solitary_wavelength(wave.depth, wave.alpha) == pytest.approx(3.07, abs=0.01)


def test_a_zone_that_leaves_no_room_for_the_wave_is_refused():
    from isphflume.config import load_case

    with pytest.raises(ValueError, match="absorber_wavelengths"):
        load_case("solitary", ["flume.absorber_wavelengths=2"])
    case = load_case("solitary", ["flume.absorber_wavelengths=1"])
    zone = case.spec.absorber(case)
    assert zone.x_end == pytest.approx(10.0)
    assert zone.x_end - zone.x_start == pytest.approx(3.07, abs=0.01)


def test_without_a_zone_nothing_is_damped_nor_counted():
    from isphflume.config import load_case
    from isphflume.simulation import build

    case = load_case("solitary", ["resolution.dx=0.04"])
    assert case.spec.absorber(case) is None
    assert "absorber" not in build(case).corrections


@pytest.mark.parametrize(("wavelengths", "low", "high"), [(0.0, 0.75, 1.1), (1.0, 0.0, 0.3)])
def test_the_zone_absorbs_the_wave_the_wall_reflects(tmp_path, wavelengths, low, high):
    # the paper's wave at dx = 0.04 (5 particles over h), 14 s: the reflection coefficient
    # at the gauge 4 m from the paddle (validation/absorber.py). A vertical wall reflects a
    # solitary wave whole: 0.975 at dx = 0.02. On this coarse lattice the wall's run-up
    # breaks into splashes, and the reading moves with perturbations of the solve's size:
    # measured 0.959 (the default), 0.994 (with solver.rtol = 0.9e-4), 0.827
    # (sph.projection_stop = "tolerance"), 1.003 (the approximate projection), 1.02
    # (before sph.splash = "walls"); hence the band's floor, well clear of the zone's
    # 0.154 (0.152 at dx = 0.02) for one wavelength
    import isphflume
    from isphflume.absorber import reflection
    from isphflume.theory.solitary import SolitaryWave

    gauge = 4.0  # m from the paddle: outside the zone (6.9 - 10 m)

    sets = {
        "resolution.dx": 0.04,
        "time.end": 14.0,
        "output.vtk": False,
        "output.figures": False,
        "measure.gauges": [2.0, gauge],
        "flume.absorber_wavelengths": wavelengths,
    }
    run = isphflume.run("solitary", tmp_path / "run", sets, progress=False)
    assert run.summary["status"] == "completed"
    g = run.gauges
    eta = g["eta"].sel(gauge=gauge).values
    _, _, _, kr = reflection(g["time"].values, eta, gauge, 10.0, SolitaryWave(0.2, 0.3).celerity)
    assert low < kr < high
