"""Physics checks of the first- and third-order solitary wave and Stokes' relation."""

import numpy as np
import pytest

from isphflume.theory.solitary import EXACT_FROUDE, SolitaryWave, stokes_decay

G = 9.81


def _grid(wave, n=2001, width=6.0):
    """X from -width to +width wave half-lengths h/alpha (m)."""
    return np.linspace(-width, width, n) * wave.depth / wave.alpha


@pytest.mark.parametrize("order", [1, 3])
@pytest.mark.parametrize("eps", [0.1, 0.3, 0.5])
def test_profile_symmetric_and_peaks_at_height(order, eps):
    wave = SolitaryWave(depth=0.3, epsilon=eps, order=order)
    x = _grid(wave)
    eta = wave.eta(x)
    np.testing.assert_allclose(eta, eta[::-1], rtol=1e-12, atol=1e-15)
    assert wave.eta(0.0) == pytest.approx(eps * 0.3, rel=1e-14)
    assert eta.max() <= wave.height * (1 + 1e-14)
    # the crest travels at C: at time t it sits at x0 + C t
    t, x0 = 0.7, -1.0
    assert wave.eta(x0 + wave.celerity * t, t=t, x0=x0) == pytest.approx(wave.height, rel=1e-14)


def test_third_order_tends_to_first_order_like_eps():
    def difference(eps):
        w3 = SolitaryWave(1.0, eps, order=3)
        w1 = SolitaryWave(1.0, eps, order=1)
        x = _grid(w1)
        return np.max(np.abs(w3.eta(x) - w1.eta(x))) / w1.height

    d = {eps: difference(eps) for eps in (0.005, 0.01, 0.02)}
    assert d[0.005] < 0.01
    assert d[0.01] / d[0.005] == pytest.approx(2.0, rel=0.05)
    assert d[0.02] / d[0.01] == pytest.approx(2.0, rel=0.05)


@pytest.mark.parametrize("order", [1, 3])
def test_flux_method_is_the_depth_integral_of_u(order):
    wave = SolitaryWave(0.3, 0.4, order=order)
    x = _grid(wave, n=41)
    nodes, weights = np.polynomial.legendre.leggauss(8)  # exact for u polynomial in z
    depth = wave.depth + wave.eta(x)
    z = 0.5 * depth[:, None] * (nodes[None, :] + 1.0)
    integral = 0.5 * depth * np.sum(weights * wave.u(x[:, None], z), axis=1)
    np.testing.assert_allclose(wave.flux(x), integral, rtol=1e-10 if order == 3 else 1e-6)


def test_first_order_flux_is_exactly_c_eta():
    wave = SolitaryWave(0.2, 0.5, order=1)
    x = _grid(wave)
    np.testing.assert_allclose(wave.flux(x), wave.celerity * wave.eta(x), rtol=1e-13, atol=1e-16)


def test_third_order_flux_is_c_eta_to_order_eps4():
    # Lab-frame mass conservation of a permanent wave: int_0^{h+eta} u dz = C eta. The series
    # is exact to O(eps^3); the residual is O(eps^4) (sympy: eps^4 s^2 P(s^2)/1120), i.e.
    # O(eps^3) relative to C H. Check the size and the eps^3 scaling.
    def residual(eps):
        wave = SolitaryWave(1.0, eps)
        x = _grid(wave)
        return np.max(np.abs(wave.flux(x) - wave.celerity * wave.eta(x))) / (
            wave.celerity * wave.height
        )

    r = {eps: residual(eps) for eps in (0.025, 0.05, 0.1, 0.2)}
    for eps, value in r.items():
        assert value < 1.0 * eps**3
    assert r[0.05] / r[0.025] == pytest.approx(8.0, rel=0.05)
    assert r[0.1] / r[0.05] == pytest.approx(8.0, rel=0.1)


@pytest.mark.parametrize("order", [1, 3])
def test_bed_condition(order):
    wave = SolitaryWave(0.3, 0.4, order=order)
    x = _grid(wave, n=101)
    assert np.all(wave.w(x, 0.0) == 0.0)


def _divergence(wave, x, z, dx=1e-5, dz=1e-5):
    du_dx = (wave.u(x + dx, z) - wave.u(x - dx, z)) / (2 * dx)
    dw_dz = (wave.w(x, z + dz) - wave.w(x, z - dz)) / (2 * dz)
    return du_dx + dw_dz, du_dx


def test_first_order_velocity_divergence_free():
    wave = SolitaryWave(1.0, 0.4, order=1)
    x = _grid(wave, n=61)[:, None]
    z = np.linspace(0.05, 1.0, 12)[None, :]
    div, du_dx = _divergence(wave, x, z)
    assert np.max(np.abs(div)) < 1e-7 * np.max(np.abs(du_dx))


def test_third_order_velocity_divergence_free_to_series_order():
    # w is derived from u by continuity with alpha's series truncated: the residual is
    # O(eps^3) relative to du/dx. (The paper's printed eps^3 bracket of w fails at O(eps^2).)
    def relative_divergence(eps):
        wave = SolitaryWave(1.0, eps)
        x = _grid(wave, n=61)[:, None]
        z = np.linspace(0.05, 1.0, 12)[None, :] * (1.0 + eps)
        div, du_dx = _divergence(wave, x, z)
        return np.max(np.abs(div)) / np.max(np.abs(du_dx))

    # measured: 3.3 eps^3 at eps = 0.05, 4.0 eps^3 at eps = 0.2
    r = {eps: relative_divergence(eps) for eps in (0.025, 0.05, 0.1, 0.2)}
    for eps, value in r.items():
        assert value < 5.0 * eps**3
    assert r[0.05] / r[0.025] == pytest.approx(8.0, rel=0.15)
    assert r[0.1] / r[0.05] == pytest.approx(8.0, rel=0.15)


def test_kinematic_surface_condition_to_series_order():
    # w = (u - C) d eta/dx on z = h + eta for a permanent wave.
    def residual(eps):
        wave = SolitaryWave(1.0, eps)
        x = _grid(wave, n=201)
        zs = wave.depth + wave.eta(x)
        lhs = wave.w(x, zs)
        rhs = (wave.u(x, zs) - wave.celerity) * wave.eta_slope(x)
        return np.max(np.abs(lhs - rhs)) / np.max(np.abs(rhs))

    # measured: 2.6 eps^3 at eps = 0.05
    assert residual(0.05) < 4.0 * 0.05**3
    assert residual(0.1) / residual(0.05) == pytest.approx(8.0, rel=0.15)


def test_velocity_broadcasts_and_units():
    wave = SolitaryWave(0.3, 0.3)
    x = np.linspace(-2, 2, 5)[:, None]
    z = np.linspace(0, 0.3, 4)[None, :]
    assert wave.u(x, z).shape == (5, 4)
    assert wave.w(x, z, t=np.zeros((5, 1))).shape == (5, 4)
    # crest bed velocity: sqrt(gh) (eps - 3/4 eps^2 + 21/40 eps^3) from eq. 24 with s = 1, q = 0
    e = 0.3
    assert wave.u(0.0, 0.0) == pytest.approx(
        np.sqrt(G * 0.3) * (e - 0.75 * e**2 + 21 / 40 * e**3), rel=1e-14
    )


@pytest.mark.parametrize("order", [1, 3])
def test_volume_analytic_matches_quadrature(order):
    wave = SolitaryWave(0.3, 0.4, order=order)
    x = _grid(wave, n=400001, width=30.0)
    assert wave.volume() == pytest.approx(np.trapezoid(wave.eta(x), x), rel=1e-9)
    a, b = -0.4, 0.9
    xs = np.linspace(a, b, 200001)
    assert wave.volume(a, b) == pytest.approx(np.trapezoid(wave.eta(xs), xs), rel=1e-9)


def test_first_order_volume():
    wave = SolitaryWave(0.3, 0.4, order=1)
    assert wave.volume() == pytest.approx(4 * 0.3**2 * np.sqrt(0.4 / 3), rel=1e-14)


@pytest.mark.parametrize("froude", [1.0001, 1.05, 1.2, 1.29])
def test_stokes_relation_satisfied(froude):
    b = stokes_decay(froude)
    assert 0 < b < np.pi / 2
    assert abs(np.tan(b) / b - froude**2) < 1e-10


@pytest.mark.parametrize("froude", [1.0, 0.9, float("nan")])
def test_stokes_relation_rejects_subcritical(froude):
    with pytest.raises(ValueError, match="F > 1"):
        stokes_decay(froude)


def test_decay_coefficient_tends_to_stokes():
    # beta h from eq. 25 with eq. 23's F expands as sqrt(3 eps)(1 - 5/8 eps + 71/128 eps^2)
    # + O(eps^(7/2)) = 2 alpha: the relative difference is O(eps^3). With the paper's printed
    # eq. 22 (bracket inside the root) it would be O(eps).
    def rel(eps):
        wave = SolitaryWave(1.0, eps)
        return abs(wave.decay_coefficient / wave.decay_coefficient_stokes - 1.0)

    assert rel(0.01) < 1e-5
    assert rel(0.1) < 2e-3
    assert rel(0.05) / rel(0.025) == pytest.approx(8.0, rel=0.1)
    printed = np.sqrt(0.75 * 0.01 * (1 - 5 / 8 * 0.01 + 71 / 128 * 0.01**2))
    assert abs(2 * printed / SolitaryWave(1.0, 0.01).decay_coefficient_stokes - 1) > 1e-3


@pytest.mark.parametrize("row", [r for r in EXACT_FROUDE if r[0] <= 0.5 + 1e-12])
def test_froude_within_one_percent_of_exact(row):
    eps, froude_exact, _ = row
    wave = SolitaryWave(0.3, eps)
    assert wave.froude == pytest.approx(froude_exact, rel=0.01)
    # in fact within 0.14 % up to eps = 0.5
    assert wave.froude == pytest.approx(froude_exact, rel=1.5e-3)


def test_exact_table_consistent_with_stokes_relation():
    for _, froude, beta_h in EXACT_FROUDE:
        assert stokes_decay(froude) == pytest.approx(beta_h, abs=2e-10)
    assert np.all(np.diff(EXACT_FROUDE[:, 1]) > 0)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"depth": 0.3, "epsilon": 0.0},
        {"depth": 0.3, "epsilon": -0.1},
        {"depth": 0.3, "epsilon": 0.9},
        {"depth": 0.0, "epsilon": 0.3},
        {"depth": 0.3, "epsilon": 0.3, "order": 2},
    ],
)
def test_rejects_bad_parameters(kwargs):
    with pytest.raises(ValueError):
        SolitaryWave(**kwargs)
