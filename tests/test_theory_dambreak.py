"""Ritter and Stoker dam breaks; Martin & Moyce data."""

import numpy as np
import pytest

from isphflume.theory.dambreak import (
    MARTIN_MOYCE_FRONT,
    MARTIN_MOYCE_FRONT_SMALL,
    martin_moyce_front,
    ritter_depth,
    ritter_front,
    stoker_depth,
    stoker_front,
    stoker_state,
)

G = 9.81


def test_ritter_front_speed_and_dam_section():
    H = 0.6
    c0 = np.sqrt(G * H)
    for t in (0.1, 0.5, 2.0):
        front = ritter_front(t, H)
        assert front == pytest.approx(2 * c0 * t, rel=1e-15)
        assert ritter_depth(front * (1 - 1e-6), t, H) > 0.0
        assert ritter_depth(front * (1 + 1e-6), t, H) == 0.0
        assert ritter_depth(-c0 * t * (1 + 1e-9), t, H) == H
        # classical: the depth at the dam is 4H/9 for all t > 0
        assert ritter_depth(0.0, t, H) == pytest.approx(4 * H / 9, rel=1e-14)


@pytest.mark.parametrize("h0", [None, 0.05, 0.3])
def test_mass_conservation(h0):
    H, t = 0.6, 0.8
    x = np.linspace(-4.0, 6.0, 1_000_001)
    if h0 is None:
        depth, initial = ritter_depth(x, t, H), np.where(x < 0, H, 0.0)
    else:
        depth, initial = stoker_depth(x, t, H, h0), np.where(x < 0, H, h0)
    excess = np.trapezoid(depth - initial, x)
    assert abs(excess) < 1e-5 * H * np.sqrt(G * H) * t


@pytest.mark.parametrize("h0", [0.01, 0.1, 0.3, 0.5])
def test_stoker_jump_conditions(h0):
    H = 0.6
    hm, um, S = stoker_state(H, h0)
    assert h0 < hm < H
    assert um + 2 * np.sqrt(G * hm) == pytest.approx(2 * np.sqrt(G * H), rel=1e-13)  # fan
    assert S * (hm - h0) == pytest.approx(hm * um, rel=1e-12)  # bore: mass
    momentum = hm * um**2 + 0.5 * G * (hm**2 - h0**2)
    assert S * hm * um == pytest.approx(momentum, rel=1e-10)  # bore: momentum
    t = 0.5
    assert stoker_front(t, H, h0) == pytest.approx(S * t)
    assert stoker_depth(S * t * (1 - 1e-9), t, H, h0) == pytest.approx(hm)
    assert stoker_depth(S * t * (1 + 1e-9), t, H, h0) == pytest.approx(h0)


def test_stoker_tends_to_ritter():
    H, t = 0.6, 1.0
    ratios = [stoker_front(t, H, h0) / ritter_front(t, H) for h0 in H * np.logspace(-2, -10, 5)]
    assert np.all(np.diff(ratios) > 0)
    assert 0.99 < ratios[-1] < 1.0
    # the rarefaction fan is Ritter's, up to where Stoker's constant state begins
    h0 = 1e-3 * H
    hm, um, _ = stoker_state(H, h0)
    x = np.linspace(-np.sqrt(G * H) * t, (um - np.sqrt(G * hm)) * t, 101)
    np.testing.assert_allclose(stoker_depth(x, t, H, h0), ritter_depth(x, t, H), rtol=1e-12)


def test_stoker_rejects_bad_downstream_depth():
    for h0 in (0.0, 0.6, 1.0):
        with pytest.raises(ValueError, match="h0"):
            stoker_state(0.6, h0)


@pytest.mark.parametrize("data", [MARTIN_MOYCE_FRONT, MARTIN_MOYCE_FRONT_SMALL])
def test_martin_moyce_data(data):
    T, Z = data[:, 0], data[:, 1]
    assert np.all(np.diff(T) > 0) and np.all(np.diff(Z) > 0)
    assert 1.0 < Z[0] < 1.3  # the front starts at the column face, Z = 1
    # column height 2a: Ritter with the dam at x = a gives Z = 1 + 2T; the experiment lags it
    assert np.all(Z < 1 + 2 * T)


def test_martin_moyce_dimensional():
    a = 2.25 * 0.0254
    t, x = martin_moyce_front(a)
    np.testing.assert_allclose(t * np.sqrt(2 * G / a), MARTIN_MOYCE_FRONT[:, 0])
    np.testing.assert_allclose(x / a, MARTIN_MOYCE_FRONT[:, 1])
    # behind the dry-bed (Ritter) front of a 2a-deep reservoir
    assert np.all(x - a < ritter_front(t, 2 * a))
