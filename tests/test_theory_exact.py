"""The exact solitary wave (theory.exact) and Goring's paddle driven by it."""

from __future__ import annotations

import numpy as np
import pytest

from isphflume.config import load_case
from isphflume.kinds.solitary_wave import paddle_of
from isphflume.theory.exact import ExactSolitaryWave
from isphflume.theory.solitary import EXACT_FROUDE, SolitaryWave
from isphflume.theory.wavemaker import paddle_motion


@pytest.fixture(scope="module")
def wave():
    return ExactSolitaryWave(0.2, 0.3)


def test_the_profile_peaks_at_h_and_is_symmetric(wave):
    assert float(wave.eta(0.0)) == pytest.approx(wave.height, rel=1e-9)
    x = np.linspace(0.05, 2.0, 40)
    np.testing.assert_allclose(wave.eta(x), wave.eta(-x), rtol=1e-7, atol=1e-12)
    assert np.all(np.diff(wave.eta(x)) < 0)  # falls monotonically from the crest
    assert float(wave.eta(50.0)) == 0.0  # beyond the computed domain


def test_the_celerity_is_the_tabulated_exact_one(wave):
    row = EXACT_FROUDE[np.isclose(EXACT_FROUDE[:, 0], 0.3)][0]
    assert wave.froude == pytest.approx(row[1], rel=1e-9)
    assert wave.celerity == pytest.approx(row[1] * np.sqrt(9.81 * 0.2), rel=1e-9)


def test_the_far_field_decays_at_stokes_rate(wave):
    # eta ~ exp(-beta |X|), beta h from Stokes' relation F^2 = tan(beta h)/(beta h)
    x = np.linspace(3.0, 5.0, 21)  # 15-25 h from the crest
    slope = np.polyfit(x, np.log(wave.eta(x)), 1)[0]
    assert slope * wave.depth == pytest.approx(-2.0 * wave.alpha, rel=2e-3)


def test_the_slope_is_the_derivative_of_the_profile(wave):
    x = np.linspace(-1.0, 1.0, 11) + 0.013
    d = 1e-6
    np.testing.assert_allclose(
        wave.eta_slope(x), (wave.eta(x + d) - wave.eta(x - d)) / (2 * d), rtol=1e-5, atol=1e-9
    )


@pytest.mark.parametrize(("eps", "low"), [(0.1, 0.0), (0.3, 0.004), (0.6, 0.025)])
def test_grimshaw_sweeps_less_volume_by_order_eps3(eps, low):
    # measured: Grimshaw's volume / the exact wave's = 0.9997, 0.9936, 0.9671 at eps = 0.1,
    # 0.3, 0.6 (the series is exact to O(eps^3) relative)
    exact = ExactSolitaryWave(1.0, eps).volume()
    grimshaw = SolitaryWave(1.0, eps).volume()
    deficit = 1.0 - grimshaw / exact
    assert low <= deficit < 0.3 * eps**3 + 1e-4


def test_goring_paddle_on_the_exact_wave(wave):
    motion = paddle_motion(wave, 0.002)
    # the stroke is the volume over h, less the two tails cut at 0.002 H
    assert motion.stroke == pytest.approx(wave.volume() / wave.depth, rel=0.01)
    assert motion.stroke < wave.volume() / wave.depth
    # the paddle peaks at the depth-mean velocity under the crest, C eps / (1 + eps)
    assert motion.velocity_max == pytest.approx(wave.celerity * 0.3 / 1.3, rel=1e-6)


def test_a_case_can_drive_its_paddle_with_the_exact_wave():
    theory = paddle_of(load_case("solitary"))
    exact = paddle_of(load_case("solitary", ["wave.paddle=exact"]))
    assert isinstance(exact.wave, ExactSolitaryWave)
    assert isinstance(theory.wave, SolitaryWave)
    # measured: 0.27385 m against Grimshaw's 0.27210 m at h = 0.2 m, eps = 0.3
    assert exact.stroke / theory.stroke == pytest.approx(1.0064, abs=0.001)


def test_the_exact_paddle_refuses_waves_it_cannot_compute():
    with pytest.raises(ValueError, match="wave.paddle"):
        load_case("solitary", ["wave.paddle=exact", "wave.epsilon=0.77"])


# --- the exact wave's flow (theory.exact.ConformalMap)


def test_the_surface_speed_under_the_crest_is_bernoullis(wave):
    # in the wave's frame the surface is a streamline at the atmosphere's pressure and the
    # crest a stagnation-free point of speed c - u: (c - u)^2 = c^2 - 2 g H
    u_top = float(wave.u(0.0, wave.depth + wave.height))
    c = wave.celerity
    assert u_top == pytest.approx(c - np.sqrt(c * c - 2.0 * 9.81 * wave.height), rel=1e-9)
    assert abs(float(wave.w(0.0, 0.5 * wave.depth))) < 1e-12  # symmetric: w = 0 under it


@pytest.mark.parametrize("x", [0.0, 0.15, -0.4])
def test_the_column_carries_the_flux_c_eta(wave, x):
    # mass conservation in the frame of a wave of permanent form: int_0^{h+eta} u dz = c eta
    eta = float(wave.eta(x))
    z = np.linspace(0.0, wave.depth + eta, 2001)
    flux = np.trapezoid(wave.u(x, z), z)
    assert flux == pytest.approx(wave.celerity * eta, rel=1e-5)


def test_the_flow_is_at_rest_far_from_the_crest_and_moves_with_it(wave):
    z = np.linspace(0.01, 0.19, 7)
    assert np.max(np.abs(wave.u(6.0, z))) < 1e-6  # 30 depths out: eta/H ~ 1e-12
    np.testing.assert_allclose(
        wave.u(1.3, z, t=0.5, x0=0.5), wave.u(1.3 - 0.5 - wave.celerity * 0.5, z)
    )


def test_a_point_above_the_surface_takes_the_surface_velocity(wave):
    x = 0.1
    top = wave.depth + float(wave.eta(x))
    u_hi, w_hi = float(wave.u(x, top + 0.004)), float(wave.w(x, top + 0.004))
    assert float(wave.u(x, top + 0.001)) == pytest.approx(u_hi, rel=1e-12)
    assert float(wave.w(x, top + 0.001)) == pytest.approx(w_hi, rel=1e-12)
    assert float(wave.u(x, top)) == pytest.approx(u_hi, rel=1e-5)  # the spline's top
    # and w on the surface is its kinematic value, w = (u - c) d eta/dx
    w_kinematic = (u_hi - wave.celerity) * float(wave.eta_slope(x))
    assert w_hi == pytest.approx(w_kinematic, rel=1e-6)


def test_grimshaws_velocity_approaches_the_exact_one_as_eps_falls():
    # the third-order series errs by O(eps^4) relative to u ~ eps: its RMS error over the
    # column under the crest, / max u, falls by about (0.3/0.1)^3 = 27 from eps 0.3 to 0.1
    errors = []
    for eps in (0.1, 0.3):
        exact, grimshaw = ExactSolitaryWave(0.2, eps), SolitaryWave(depth=0.2, epsilon=eps)
        z = np.linspace(0.005, 0.2 + exact.height, 40)
        ue, ug = exact.u(0.0, z), grimshaw.u(0.0, z)
        errors.append(np.sqrt(np.mean((ug - ue) ** 2)) / np.max(np.abs(ue)))
    assert errors[0] < 0.002
    assert 0.02 < errors[1] < 0.05  # 0.032: the floor the 0.03 target sat on
    assert errors[1] / errors[0] > 15.0


def test_the_flow_takes_inputs_of_any_shape(wave):
    from isphflume.theory.exact import conformal_map

    z = np.linspace(0.01, 0.2, 5)
    u_col, w_col = wave.velocity(0.1, z)
    assert u_col.shape == z.shape
    np.testing.assert_allclose(u_col, wave.u(np.full(5, 0.1), z), rtol=1e-12)
    np.testing.assert_allclose(w_col, wave.w(0.1, z), rtol=1e-12)
    u2, _ = wave.velocity(np.array([[0.1], [0.2]]), z[None, :])
    assert u2.shape == (2, 5)
    u_nd, _ = conformal_map(0.3).velocity(0.5, np.linspace(-0.9, 0.0, 4))  # scalar x
    assert u_nd.shape == (4,)
