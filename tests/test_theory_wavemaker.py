"""Goring piston paddle: stroke, peak velocity, timing, ends."""

import numpy as np
import pytest

from isphflume.theory.solitary import SolitaryWave
from isphflume.theory.wavemaker import paddle_motion, start_distance


@pytest.fixture(scope="module", params=[(0.3, 0.4, 3), (0.2, 0.2, 3), (0.3, 0.4, 1)])
def case(request):
    depth, eps, order = request.param
    wave = SolitaryWave(depth, eps, order=order)
    return wave, paddle_motion(wave)


def test_stroke_is_volume_over_depth(case):
    wave, motion = case
    x_delta = start_distance(wave, motion.start_fraction)
    # exact over the X range the motion covers ...
    assert motion.stroke == pytest.approx(wave.volume(-x_delta, x_delta) / wave.depth, rel=1e-8)
    # ... and short of the whole wave's V/h only by the two cut-off tails (~ start_fraction/2)
    shortfall = 1.0 - motion.stroke * wave.depth / wave.volume()
    assert 0.0 < shortfall < motion.start_fraction


def test_first_order_stroke_formula():
    wave = SolitaryWave(0.3, 0.4, order=1)
    motion = paddle_motion(wave, start_fraction=1e-6)
    assert motion.stroke == pytest.approx(np.sqrt(16 * wave.height * wave.depth / 3), rel=1e-6)


def test_peak_velocity_when_the_crest_passes(case):
    wave, motion = case
    eps = wave.epsilon
    assert motion.velocity_max == pytest.approx(wave.celerity * eps / (1 + eps), rel=1e-10)
    # the paddle advances S/2 before the crest reaches it: t_c + S/(2C)
    assert motion.crest_passes_paddle == pytest.approx(
        motion.crest_time + motion.stroke / (2 * wave.celerity), rel=1e-8
    )
    i = np.argmax(motion.velocity)
    assert motion.t[i] == pytest.approx(motion.crest_passes_paddle, abs=motion.t[1])
    assert motion.velocity.max() <= motion.velocity_max * (1 + 1e-12)
    assert motion.velocity_at(motion.crest_passes_paddle) == pytest.approx(
        motion.velocity_max, rel=1e-12
    )


def test_velocity_vanishes_at_the_ends(case):
    wave, motion = case
    eta_end = motion.start_fraction * wave.height
    v_end = wave.celerity * eta_end / (wave.depth + eta_end)
    np.testing.assert_allclose(motion.velocity[[0, -1]], v_end, rtol=1e-6)
    assert v_end < motion.start_fraction * (1 + wave.epsilon) * motion.velocity_max
    assert np.all(motion.velocity_at([-1.0, motion.duration + 1.0]) == 0.0)
    np.testing.assert_allclose(
        motion.position_at([-1.0, 0.0, motion.duration, motion.duration + 1.0]),
        [0.0, 0.0, motion.stroke, motion.stroke],
        atol=1e-12,
    )


def test_duration_and_symmetry(case):
    wave, motion = case
    c = wave.celerity
    assert motion.crest_time == pytest.approx(start_distance(wave, 0.002) / c, rel=1e-12)
    assert motion.duration == pytest.approx(2 * motion.crest_time + motion.stroke / c, rel=1e-8)
    # velocity symmetric in time about the crest passage
    tc = motion.crest_passes_paddle
    dt = np.linspace(0.0, tc * 0.9, 7)
    np.testing.assert_allclose(motion.velocity_at(tc - dt), motion.velocity_at(tc + dt), rtol=1e-7)
    assert motion.crest_position(motion.crest_time) == 0.0


def test_interpolants_and_acceleration_consistent(case):
    _, motion = case
    np.testing.assert_allclose(motion.position_at(motion.t), motion.position, rtol=1e-12)
    np.testing.assert_allclose(motion.velocity_at(motion.t), motion.velocity, rtol=1e-12)
    # position is the integral of velocity, acceleration its derivative
    integral = np.concatenate(
        [[0.0], np.cumsum(0.5 * (motion.velocity[1:] + motion.velocity[:-1]) * np.diff(motion.t))]
    )
    np.testing.assert_allclose(integral, motion.position, atol=1e-5 * motion.stroke)
    derivative = np.gradient(motion.velocity, motion.t)
    scale = np.max(np.abs(motion.acceleration))
    assert np.max(np.abs(derivative - motion.acceleration)) < 1e-3 * scale
