"""validation/crest_without_wall.py's measure: the crest from formation to a position,
cut where the crest first passes it (synthetic crest rows, not a run)."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

_path = Path(__file__).parents[1] / "validation" / "crest_without_wall.py"
_spec = importlib.util.spec_from_file_location("crest_without_wall", _path)
cww = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(cww)


def test_departure_and_slope_stop_at_the_position():
    t = np.arange(0.0, 8.0, 0.05)
    x = 1.6 * t  # m: the crest at 1.6 m/s
    h = 0.06 * (1.0 - 0.002 * (t - 2.0))  # -0.2 % of H a second from formation
    h[x > 9.5] *= 1.05  # a wall's rise beyond the position: not read
    h[t < 2.0] = 0.03  # still forming: not read
    got = cww.crest_departure(np.c_[t, x, h], 2.0, 1.0, 9.5)
    assert got["t_start"] == pytest.approx(2.0)
    assert got["x_end"] <= 9.5 < got["x_end"] + 1.6 * 0.05 + 1e-9
    assert 100.0 * got["slope"] / 0.06 == pytest.approx(-0.2, rel=1e-6)
    assert got["departure_max_percent"] == pytest.approx(0.2 * (got["t_end"] - 2.0), rel=1e-6)


def test_a_crest_that_turns_back_is_cut_where_it_first_passed():
    t = np.arange(0.0, 5.0, 0.1)
    x = np.where(t < 3.0, 3.0 * t, 9.0 - 2.0 * (t - 3.0))  # reflected: back below 8 m
    h = np.where(t < 3.0, 0.06, 0.03)  # the reflected crest is lower: not to be read
    rows = np.c_[t, x, h]
    assert (x[t > 3.0] < 8.0).any()
    got = cww.crest_departure(rows, 0.5, 0.0, 8.0)
    assert got["x_end"] <= 8.0 and got["t_end"] < 2.7
    assert got["departure_max_percent"] == 0.0
    # before x_min, or unread (nan), a row does not count
    h = np.full_like(t, 0.06)
    h[t < 1.0] = 0.01
    h[15] = np.nan
    got = cww.crest_departure(np.c_[t, x, h], 0.0, 2.9, 8.0)
    assert got["t_start"] == pytest.approx(1.0) and got["departure_max_percent"] == 0.0
    assert cww.crest_departure(rows[:2], 0.0, 0.0, 8.0) == {}


def test_the_plan_lengthens_by_four_half_widths_and_ends_past_the_wall():
    from isphflume import api

    case = api.make_case("solitary", [])  # h = 0.2 m, eps = 0.3, 10 m
    length, extend, end = cww.plan(case)
    assert length == pytest.approx(10.0)
    assert extend == pytest.approx(2.0)  # 4 h/alpha = 1.96 m: the 2 m floor
    assert end == pytest.approx((10.0 + 2 * 0.4891) / 1.5933 + 1.5, rel=1e-3)
    long = api.make_case("solitary", ["wave.epsilon=0.1"])
    assert cww.plan(long)[1] == pytest.approx(4 * 0.2 / cww.wave_of(long).alpha)
    assert cww.plan(long, 3.0)[1] == 3.0
    # outside the exact table (eps > 0.7) Grimshaw's celerity, not nan
    assert np.isfinite(cww.plan(api.make_case("solitary", ["wave.epsilon=0.75"]))[2])
    with pytest.raises(ValueError, match="positive"):
        cww.plan(case, 0.0)
