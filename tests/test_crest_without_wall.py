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
    t = np.arange(0.0, 4.0, 0.1)
    x = np.where(t < 3.0, 3.0 * t, 9.0 - (t - 3.0))  # reflected: back below the position
    rows = np.c_[t, x, np.full_like(t, 0.06)]
    got = cww.crest_departure(rows, 0.5, 0.0, 8.0)
    assert got["x_end"] <= 8.0 and got["t_end"] < 2.7
    assert cww.crest_departure(rows[:2], 0.0, 0.0, 8.0) == {}
