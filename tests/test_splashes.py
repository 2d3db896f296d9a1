"""isphflume.splashes: a splash on a bed feels the bed's hydrostatic pressure, exactly, and
is not shifted; away from walls, or under sph.splash = "free", it feels nothing."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from isphflume import splashes
from isphflume.particles import DUMMY, FLUID, WALL
from isphflume.sph.neighbours import find_neighbours

DX = 0.02
H = 1.3 * DX
RHO, G = 1000.0, 9.81

pytestmark = pytest.mark.usefixtures("one_numba_thread")


def _film_on_a_bed(height: float = DX, shift: float = 0.0):
    """A bed (one wall row at z = 0, three dummy rows below) under two lone fluid
    particles: a splash at ``height`` above the bed (shifted by ``shift`` along it) and
    a drop far above every wall."""
    xs = np.arange(-6, 7) * DX
    x, z, kind = [], [], []
    for layer in range(4):
        x += list(xs)
        z += [-layer * DX] * xs.size
        kind += [WALL if layer == 0 else DUMMY] * xs.size
    x += [shift, 0.0]
    z += [height, 0.5]
    kind += [FLUID, FLUID]
    x, z, kind = np.array(x), np.array(z), np.array(kind)
    n = x.size
    splash = kind == FLUID
    flume = SimpleNamespace(
        particles=SimpleNamespace(kind=kind, n=n),
        vol=np.full(n, DX * DX),
        physics=SimpleNamespace(splash="walls"),
    )
    reg = SimpleNamespace(splash=splash, dry=np.zeros(n, dtype=bool))
    nb = find_neighbours(x, z, np.ones(n, dtype=bool), H)
    # the pressure the walls' Neumann rows give under a film of height z_f: hydrostatic,
    # rho g (z_f - z) at every wall and dummy particle; the splash's own p = 0
    z_f = height
    pd = np.where(kind == FLUID, 0.0, RHO * G * (z_f - z))
    return flume, nb, reg, pd


# on the wall line (the first fluid row's place less dx/2) and at the first row's place;
# higher up the support holds fewer wall rows and the matrix may be no true inverse (at
# 1.5 dx here, consistent.DET_MIN): the splash then keeps no pressure, the free rule
@pytest.mark.parametrize("height", [0.5 * DX, DX])
@pytest.mark.parametrize("shift", [0.0, 0.3 * DX])
def test_a_splash_on_a_bed_is_held_in_hydrostatic_balance(height, shift):
    flume, nb, reg, pd = _film_on_a_bed(height, shift)
    p = np.zeros_like(pd)
    gx, gz, ok = splashes.wall_gradient(flume, nb, reg, p, pd)
    lone = np.flatnonzero(reg.splash)
    film, drop = lone[0], lone[1]
    assert ok[film]
    # the corrected gradient of a linear field is exact on the one-sided support:
    # -grad p / rho = (0, g), so the pressure holds the film against gravity
    assert gz[film] == pytest.approx(-RHO * G, rel=1e-9)
    assert abs(gx[film]) < 1e-9 * RHO * G
    # a drop with no wall within its support feels nothing (no true inverse over none)
    assert not ok[drop]
    assert gx[drop] == 0.0 and gz[drop] == 0.0


def test_a_splash_is_not_shifted_unless_the_rule_is_free():
    flume, _, reg, _ = _film_on_a_bed()
    sx = np.full(reg.splash.size, 1e-4)
    sz = np.full(reg.splash.size, -2e-4)
    ux, uz = splashes.unshifted(flume, reg, sx, sz)
    assert (ux[reg.splash] == 0.0).all() and (uz[reg.splash] == 0.0).all()
    assert (ux[~reg.splash] == 1e-4).all() and (uz[~reg.splash] == -2e-4).all()
    flume.physics.splash = "free"
    fx, fz = splashes.unshifted(flume, reg, sx, sz)
    assert (fx == sx).all() and (fz == sz).all()
