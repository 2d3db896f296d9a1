"""The step keeps the fluid's area: u^{n+1} divergence-free at the step's end.

A drift r += d u over a velocity field with gradient A changes an area by
det(I + d A) = 1 + d tr A + d^2 det A. A field projected divergence-free where the PPE
is solved (the leapfrog's midpoint) and then drifted over the step's two half drifts
loses dt^2 |det A| of area a step wherever the flow strains (det A = -(u_x^2 + u_z^2)
for an irrotational flow): a wave is compressed as it passes. sph.divergence_free_at =
"end" gives u^{n+1} the divergence s = -dt det A where it is solved, which cancels that
term (Flume.step_end_divergence).
"""

from __future__ import annotations

import numpy as np
import pytest

#: the coarse CI flume (dx = h/8, 3 s), the one tests/test_solitary.py runs
from test_solitary import SETS as COARSE_FLUME

from isphflume.geometry import hydrostatic_tank
from isphflume.model import Flume, Physics
from isphflume.sph import consistent as cs
from isphflume.sph.neighbours import find_neighbours


def _area(p):
    (x0, z0), (x1, z1), (x2, z2) = p
    return 0.5 * ((x1 - x0) * (z2 - z0) - (x2 - x0) * (z1 - z0))


def _affine_gradient(p, v):
    # the gradient of the linear field through three points: v_k - v_0 = A (p_k - p_0)
    dp = (p[1:] - p[0]).T
    dv = (v[1:] - v[0]).T
    return dv @ np.linalg.inv(dp)


def _leapfrog_area_change(a_rate, dt, steps, end):
    """A triangle of particles in the linear strain u = (a x, -a z), stepped as the flume
    steps it: drift dt/2 with u^n, project at the midpoint (remove the divergence the
    drift gave the field, leaving s), drift dt/2 with u^{n+1}. Returns the relative
    change of the triangle's area."""
    p = np.array([[0.1, 0.05], [0.13, 0.06], [0.11, 0.09]])
    gradient = np.array([[a_rate, 0.0], [0.0, -a_rate]])
    v = p @ gradient.T
    area0 = _area(p)
    for _ in range(steps):
        mid = p + 0.5 * dt * v
        a_mid = _affine_gradient(mid, v)
        s = -dt * np.linalg.det(a_mid) if end else 0.0
        # the projection of a linear field: an isotropic correction (a quadratic p)
        # leaving the divergence s
        centre = mid.mean(axis=0)
        v = v - 0.5 * (np.trace(a_mid) - s) * (mid - centre)
        p = mid + 0.5 * dt * v
    return _area(p) / area0 - 1.0


def test_the_midpoint_projection_compresses_a_strain_by_dt_det_a_a_second():
    # a = 1/s over 1 s: det A = -1/s^2, so dt det A = -1 % at dt = 0.01 s, -0.5 % at 0.005
    for dt in (0.01, 0.005):
        change = _leapfrog_area_change(1.0, dt, round(1.0 / dt), end=False)
        assert change == pytest.approx(-dt * 1.0, rel=0.05)


def test_the_step_end_divergence_keeps_the_area():
    # with s = -dt det A the drifts' dt^2 det A is cancelled: for this linear strain the
    # area then holds to round-off over the second (measured 2e-15 at dt = 0.01 s and
    # 6e-16 at 0.005 s, against -1.0 % and -0.5 % without)
    for dt in (0.01, 0.005):
        assert abs(_leapfrog_area_change(1.0, dt, round(1.0 / dt), end=True)) < 1e-12


def _tank():
    dx = 0.02
    pa = hydrostatic_tank(0.6, 0.4, 0.2, dx)
    flume = Flume(pa, Physics(dx=dx, h=1.3 * dx))
    nb = find_neighbours(pa.x, pa.z, flume.active, flume.physics.h)
    f = flume.fluid
    lfluid = cs.correction_matrix(nb.ptr, nb.idx, nb.xij, nb.zij, nb.fij, flume.vol, f, f, 0.2)
    return flume, nb, lfluid


@pytest.mark.parametrize("flow", ["strain", "rotation"])
def test_step_end_divergence_is_minus_dt_det_grad_u(flow):
    # on the tank's lattice, for a linear u (the corrected gradient is exact for it):
    # a strain u = (a x, -a z) has det A = -a^2 and asks for s = +dt a^2 (an expansion
    # that the drifts' compression takes back); a rotation has det A = +a^2, s = -dt a^2
    from types import SimpleNamespace

    flume, nb, lfluid = _tank()
    pa, f = flume.particles, flume.fluid
    a_rate, dt = 0.8, 2e-3
    if flow == "strain":
        u, w, det = a_rate * (pa.x - 0.3), -a_rate * pa.z, -(a_rate**2)
    else:
        u, w, det = -a_rate * (pa.z - 0.1), a_rate * (pa.x - 0.3), a_rate**2
    u, w = np.where(f, u, 0.0), np.where(f, w, 0.0)
    reg = SimpleNamespace(grad_u=flume.fluid_velocity_gradient(nb, lfluid, u, w), lfluid=lfluid)
    s = flume.step_end_divergence(reg, dt)
    ok = f & lfluid[3]
    assert ok.sum() > 0.9 * f.sum()
    np.testing.assert_allclose(s[ok], -dt * det, rtol=1e-9)


@pytest.mark.parametrize("where", ["end", "solve"])
def test_a_steep_wave_keeps_its_volume_after_the_stroke(tmp_path, where):
    # eps = 0.5 in the coarse CI flume (dx = h/8, 3 s): the volume from the density sum
    # (the budget) from 2 s, after the stroke, to 3 s. This measure moves by a few
    # hundredths of a percent with anything that changes the PPE's answer within rtol
    # (the smoother's blocks, the first guess, the method, rtol itself, when the AMG
    # hierarchy is rebuilt, which the exact projection's fixed iterations read). Measured
    # (session 23) at the step's end over ten such variants: -0.044 to +0.025 % (the
    # default's row blocks -0.0007 %, tiles -0.025 %); at the midpoint ("solve", the last stops' step) over six:
    # -0.072 to -0.099 %. The bounds sit in the gap between the two spreads: within
    # 0.05 % at the step's end, below -0.06 % at the midpoint
    import numba

    from isphflume.config import load_case
    from isphflume.simulation import run

    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        sets = [*COARSE_FLUME, "wave.epsilon=0.5", f"sph.divergence_free_at={where}"]
        budget = run(load_case("solitary", sets), tmp_path)["budget"]
    finally:
        numba.set_num_threads(threads)
    t, volume = np.array(budget["t"]), np.array(budget["volume"])
    change = 100.0 * (volume[np.argmin(abs(t - 3.0))] / volume[np.argmin(abs(t - 2.0))] - 1.0)
    if where == "end":
        assert abs(change) < 0.05, f"{change:.4f} %"
    else:
        assert change < -0.06, f"{change:.4f} %"
