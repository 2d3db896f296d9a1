"""The Fickian shift's coefficient (sph.shifting_form, shifting.diffusion).

Skillen et al.'s (2013) D = A h |u| dt makes the shift a rate: over a unit of time it is
A h |u| grad C whatever the time step, and fluid at rest is not shifted.  Lind et al.'s
(2012) D = A h^2 shifts the same every step, so the shift over a unit of time grows as
1/dt.  These tests shift a disordered interior lattice over one step and over two steps
of half its length.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from isphflume import regions
from isphflume.geometry import hydrostatic_tank
from isphflume.model import Flume, Physics
from isphflume.settings_sph import SHIFTING_A
from isphflume.shifting import SHIFT_CAP, diffusion
from isphflume.sph.kernel import lattice_stiffness
from isphflume.sph.neighbours import find_neighbours

DX = 0.02


def _disordered_tank(form, speed):
    """A still tank whose fluid is displaced at random by up to 0.05 dx and moves at a
    uniform ``speed`` (m/s) along x."""
    pa = hydrostatic_tank(0.6, 0.4, 0.2, DX)
    a = SHIFTING_A[form]
    flume = Flume(pa, Physics(dx=DX, h=1.3 * DX, shifting_form=form, shifting=a))
    f = flume.fluid
    rng = np.random.default_rng(7)
    pa.x[f] += 0.05 * DX * rng.uniform(-1, 1, int(f.sum()))
    pa.z[f] += 0.05 * DX * rng.uniform(-1, 1, int(f.sum()))
    pa.u[f] = speed
    nb = find_neighbours(pa.x, pa.z, flume.active, flume.physics.h)
    return flume, nb, regions.classify(flume, nb)


def test_the_speed_form_is_a_rate():
    flume, nb, reg = _disordered_tank("speed", 0.3)
    f, ph = flume.fluid, flume.physics
    d = diffusion(flume, 0.004)
    assert d[f] == pytest.approx(2.0 * ph.h * 0.004 * 0.3, rel=1e-12)
    one_x, one_z = flume.shift(nb, reg, 0.004)
    half_x, half_z = flume.shift(nb, reg, 0.002)
    moved = np.hypot(one_x, one_z)
    # the interior is shifted, by less than the cap (so the shift is linear in D)
    assert moved[f].max() > 1e-4 * DX
    assert moved.max() < 0.9 * SHIFT_CAP * DX
    # two half steps shift as one whole: the same shift a unit of time
    np.testing.assert_allclose(2.0 * half_x, one_x, rtol=1e-12, atol=1e-18)
    np.testing.assert_allclose(2.0 * half_z, one_z, rtol=1e-12, atol=1e-18)


def test_fluid_at_rest_is_not_shifted_by_the_speed_form():
    flume, nb, reg = _disordered_tank("speed", 0.0)
    sx, sz = flume.shift(nb, reg, 0.004)
    assert not np.any(sx) and not np.any(sz)


def test_the_step_form_shifts_the_same_every_step():
    # Lind et al.'s D = A h^2: a half step shifts as much as a whole one, so the shift
    # over a unit of time doubles when dt halves; and fluid at rest is shifted
    flume, nb, reg = _disordered_tank("step", 0.0)
    f, ph = flume.fluid, flume.physics
    assert diffusion(flume, 0.004)[f] == pytest.approx(0.5 * ph.h**2, rel=1e-12)
    one_x, one_z = flume.shift(nb, reg, 0.004)
    half_x, half_z = flume.shift(nb, reg, 0.002)
    assert np.hypot(one_x, one_z)[f].max() > 1e-3 * DX
    np.testing.assert_array_equal(half_x, one_x)
    np.testing.assert_array_equal(half_z, one_z)


def test_a_case_gets_each_forms_published_coefficient():
    from isphflume.config import load_case

    default = load_case("solitary", []).sph
    assert (default.shifting_form, default.shifting) == ("step", 0.5)  # Lind et al. 2012
    speed = load_case("solitary", ["sph.shifting_form=speed"]).sph
    assert speed.shifting == 2.0  # Skillen et al. 2013
    assert (
        load_case("solitary", ["sph.shifting_form=speed", "sph.shifting=1.5"]).sph.shifting == 1.5
    )
    # the eq. 15 preset keeps the step form and its coefficient
    eq15 = load_case("dambreak", ["sph.scheme=eq15"]).sph
    assert (eq15.shifting_form, eq15.shifting) == ("step", 0.5)


def _still_tank():
    pa = hydrostatic_tank(0.6, 0.4, 0.2, DX)
    flume = Flume(pa, Physics(dx=DX, h=1.3 * DX))
    return flume, pa


def _shift(flume):
    pa = flume.particles
    nb = find_neighbours(pa.x, pa.z, flume.active, flume.physics.h)
    reg = regions.classify(flume, nb)
    flume.predict(nb, reg, 0.004)  # sets reg.by_walls, which the wall trim reads
    return flume.shift(nb, reg, 0.004)


def _middle_of_row(flume, z):
    """The fluid particle of the row at height z (m) nearest the middle of the tank."""
    pa, f = flume.particles, flume.fluid
    row = np.flatnonzero(f & (np.abs(pa.z - z) < 0.1 * DX))
    return row[np.argmin(np.abs(pa.x[row] - 0.5 * (pa.x[f].min() + pa.x[f].max())))]


def test_the_lattice_stiffness_is_the_shifts_own():
    # an interior particle moved 0.02 dx off its site is shifted back by D k / dx^2 of
    # that (k = kernel.lattice_stiffness): the Fickian shift's response, which the wall
    # hold gives a particle the flow carries nearer than dx/2 to a wall line
    flume, pa = _still_tank()
    ph = flume.physics
    i = _middle_of_row(flume, float(pa.z[flume.fluid].min()) + 4 * DX)
    pa.x[i] += 0.02 * DX
    sx, sz = _shift(flume)
    expected = 0.5 * ph.h**2 * lattice_stiffness(1.3) / DX**2 * 0.02 * DX  # 0.36 of it
    assert -sx[i] == pytest.approx(expected, rel=0.02)
    assert lattice_stiffness(1.3) == pytest.approx(0.4289, abs=1e-4)


def _corner(flume, row):
    """The fluid particle nearest the left wall in the row ``row`` rows below the top."""
    pa, f = flume.particles, flume.fluid
    r = np.flatnonzero(f & (np.abs(pa.z - (pa.z[f].max() - row * DX)) < 0.1 * DX))
    return r[np.argmin(pa.x[r])]


@pytest.mark.parametrize("sink", [0.1, 0.2, 0.35])
def test_the_wall_hold_moves_fluid_back_towards_dx_over_2(sink):
    # the contact line as the wave left it at the stopped paddle (eps = 0.6, dx = 0.01,
    # 1.75-1.80 s): the surface particle at the wall has moved 0.6 dx off it, and the
    # one below it is carried sink dx towards the wall line.  grad C reads the empty
    # corner above it, so the Fickian shift alone moves it back by less than the
    # shortfall's 0.36 (by nothing at 0.1 dx); with the hold, by 0.36 of it (at most
    # SHIFT_CAP dx), counted
    flume, pa = _still_tank()
    top, i = _corner(flume, 0), _corner(flume, 1)
    pa.x[top] += 0.6 * DX
    pa.x[i] -= sink * DX
    sx_held, _ = _shift(flume)
    back = min(0.5 * flume.physics.h**2 * lattice_stiffness(1.3) / DX**2 * sink, SHIFT_CAP)
    assert sx_held[i] == pytest.approx(back * DX, rel=1e-9)
    assert flume.corrections["shift_wall_hold"] == 1
    free = Flume(pa, replace(flume.physics, shift_wall_hold=False))
    sx_free, _ = _shift(free)
    assert sx_free[i] < sx_held[i] - 0.005 * DX
    assert "shift_wall_hold" not in free.corrections


def test_the_wall_hold_leaves_a_still_lattice_alone():
    # every first-row particle sits dx/2 off its wall line: nothing to hold, and the
    # shift is the same bits as without the hold
    flume, pa = _still_tank()
    held = _shift(flume)
    free = Flume(pa, replace(flume.physics, shift_wall_hold=False))
    np.testing.assert_array_equal(held[0], _shift(free)[0])
    np.testing.assert_array_equal(held[1], _shift(free)[1])
    assert flume.corrections["shift_wall_hold"] == 0
