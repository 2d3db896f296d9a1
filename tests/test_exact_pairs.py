"""The exact projection's operator as pair coefficients (sph.exact_pairs.ExactPairs).

Its gradient must be the correct stage's (Flume.pressure_gradient: the fitted or the own
intercept, 0 on a splash; compared under sph.splash = "free", since under "walls" the step's
pressure acts on a splash through its walls and phi does not) and its divergence the source stage's
(ppe_source.velocity_divergence), to round-off, on a wave's particles where the surface,
the walls and the paddle truncate the supports.
"""

from __future__ import annotations

import numpy as np
import pytest
from test_placed_wave import SETS as PLACED_WAVE
from test_reproject import _step

from isphflume import reprojection
from isphflume.config import load_case
from isphflume.ppe_source import velocity_divergence
from isphflume.sph.neighbours import find_neighbours

pytestmark = pytest.mark.usefixtures("one_numba_thread")


def _state(sets):
    """A placed eps = 0.5 wave after 5 steps, classified and predicted for the next."""
    case = load_case("solitary", [*PLACED_WAVE, "wave.epsilon=0.5", *sets])
    flume = _step(case, 5)
    pa = flume.particles
    nb = find_neighbours(pa.x, pa.z, flume.active, flume.physics.h, flume._pairs)
    reg = flume.classify(nb)
    flume.predict(nb, reg, 1e-3)  # the fluid's correction matrices (reg.lfluid)
    flume.source(nb, reg, pa.u, pa.w, 1e-3)  # the gradient's (reg.lmat)
    return flume, nb, reg


@pytest.mark.parametrize("intercept", ["fitted", "own"])
def test_the_pairs_gradient_and_divergence_are_the_steps(intercept):
    flume, nb, reg = _state([f"sph.gradient_intercept={intercept}", "sph.splash=free"])
    assert reg.splash.any() or reg.surface.any()
    rng = np.random.default_rng(3)
    phi = flume.everywhere(reg, rng.normal(size=int(flume.active.sum())) * 50.0)  # Pa
    pairs = reprojection.exact_pairs(flume, nb, reg)
    div, px, pz = pairs.divergence_of_gradient(phi)
    gx, gz = flume.pressure_gradient(nb, reg, phi, phi)
    f = flume.fluid
    scale = np.abs(np.concatenate([gx, gz])).max()
    assert scale > 0
    # the same sums, reassociated: equal to round-off, not to the bit
    assert np.abs(px - gx).max() <= 1e-12 * scale
    assert np.abs(pz - gz).max() <= 1e-12 * scale
    assert np.all(px[~f] == 0) and np.all(pz[~f] == 0)
    expected = velocity_divergence(flume, nb, reg, gx, gz)
    assert np.abs(div - expected).max() <= 1e-11 * np.abs(expected).max()
    pa = flume.particles
    expected = velocity_divergence(flume, nb, reg, pa.u, pa.w)
    assert np.abs(expected).max() > 0
    got = pairs.divergence(pa.u, pa.w)
    assert np.abs(got - expected).max() <= 1e-11 * np.abs(expected).max()
    # on a field the gradient is exact for (linear, from the walls' and dummies' side
    # too) the fluid's interior rows read its slopes, and the divergence of that constant
    # gradient is 0
    linear = 2.0 * pa.x - 3.0 * pa.z
    div, px, pz = pairs.divergence_of_gradient(linear)
    interior = f & ~reg.surface & ~reg.near & reg.lfluid[3] & ~reg.splash
    assert interior.sum() > 100
    assert np.allclose(px[interior], 2.0, atol=1e-9) and np.allclose(pz[interior], -3.0, atol=1e-9)
    assert np.abs(div[interior]).max() < 1e-6


def test_the_pairs_follow_the_gradients_branches():
    """Splashes (no pressure), degenerate supports (L = I, the own intercept) and fits
    the Schur complement refuses (FIT_MIN): the branches a wave reaches only now and
    then, forced here on a few particles of one state."""
    import dataclasses

    flume, nb, reg = _state([])
    f = flume.fluid
    rng = np.random.default_rng(5)
    fluid = np.flatnonzero(f)
    splash = reg.splash.copy()
    splash[rng.choice(fluid, 20, replace=False)] = True
    lxx, lxz, lzz, ok = (a.copy() for a in reg.lmat)
    flat = rng.choice(fluid, 20, replace=False)  # L = I, ok False
    lxx[flat], lxz[flat], lzz[flat], ok[flat] = 1.0, 0.0, 1.0, False
    # a large L makes the Schur complement W0 - gC . L gC fall below FIT_MIN W0 where the
    # support is one-sided (gC != 0)
    big = rng.choice(fluid, 200, replace=False)
    lxx[big] *= 1e6
    lzz[big] *= 1e6
    reg = dataclasses.replace(reg, splash=splash, lmat=(lxx, lxz, lzz, ok))
    # a splash's row of the pairs is 0: phi does not act on it.  The step's pressure acts
    # on a splash through its walls (sph.splash = "walls", isphflume.splashes), which the
    # pairs leave out: compared here with the free rule, under which the step's gradient
    # is 0 on a splash too
    flume.physics = dataclasses.replace(flume.physics, splash="free")
    phi = flume.everywhere(reg, rng.normal(size=int(flume.active.sum())) * 50.0)
    _, px, pz = reprojection.exact_pairs(flume, nb, reg).divergence_of_gradient(phi)
    gx, gz = flume.pressure_gradient(nb, reg, phi, phi)
    assert np.all(gx[splash] == 0) and np.all(px[splash] == 0)
    for got, want in ((px, gx), (pz, gz)):
        scale = np.abs(want).max(axis=None)
        assert np.all(np.abs(got - want) <= 1e-12 * np.maximum(np.abs(want), scale * 1e-6))


def test_a_flume_with_the_exact_projection_refuses_further_passes():
    from isphflume.geometry import hydrostatic_tank
    from isphflume.model import Flume
    from isphflume.physics import Physics

    pa = hydrostatic_tank(0.4, 0.4, 0.2, 0.02)
    with pytest.raises(ValueError, match="one projection pass"):
        Flume(pa, Physics(dx=0.02, h=0.026, projection_passes=2))
