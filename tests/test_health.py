"""A finished run's warnings (isphflume.diagnostics.health): energy the scheme created,
measured against the energy put in (not against a blow-up's own kinetic energy), and the
safeguards that fired; a still tank's round-off and a dissipating run raise none."""

from __future__ import annotations

import math

import pytest

from isphflume.diagnostics.health import (
    ENERGY_CREATED,
    NOISE_FLOOR,
    energy_created,
    run_warnings,
)
from isphflume.results import result_rows


def _budget(t, kinetic, potential, work, potential_start=100.0):
    total = [k + p for k, p in zip(kinetic, potential, strict=True)]
    return {
        "t": t,
        "kinetic": kinetic,
        "potential": potential,
        "paddle_work": work,
        "balance": [e - w for e, w in zip(total, work, strict=True)],
        "potential_start": potential_start,
    }


def test_a_run_that_keeps_its_energy_has_no_warning():
    # the paddle puts 10 J/m in; the fluid ends with 10.2 (+2 %, the paper case's size)
    b = _budget([0, 1, 2], [0, 4.0, 4.1], [0, 5.0, 6.1], [0, 9.5, 10.0])
    worst, scale, threshold, first = energy_created(b)
    assert scale == 10.0 and threshold == ENERGY_CREATED * 10.0 and worst == pytest.approx(0.2)
    assert math.isnan(first)
    assert run_warnings({"budget": b, "corrections": {"shifting": 5}}) == []


def test_created_energy_is_flagged_from_when_it_passed_the_threshold():
    # a blow-up at 3 s: 100 J/m of kinetic energy from 10 J/m of work.  The scale is the
    # work put in, not the blow-up's kinetic energy (which would hide it)
    b = _budget([0, 1, 2, 3], [0, 4.0, 5.0, 100.0], [0, 5.0, 6.2, 6.0], [0, 9.5, 10.0, 10.0])
    worst, scale, _, first = energy_created(b)
    assert scale == 10.0
    assert first == 2  # E - W = 1.2 > 10 % of 10 J/m from t = 2 s
    assert worst == pytest.approx(96.0)
    (line,) = run_warnings({"budget": b, "max_speed": 15.4})
    assert "created energy" in line and "from t = 2 s" in line and "+960.0 %" in line
    assert "15.4 m/s" in line


def test_dissipation_and_a_dam_break_release_are_no_warning():
    # a dam break: no paddle, potential energy released into kinetic energy and lost
    b = _budget([0, 1, 2], [0, 30.0, 20.0], [0, -40.0, -45.0], [0, 0, 0])
    worst, scale, _, first = energy_created(b)
    assert scale == 45.0 and worst == 0.0 and math.isnan(first)  # its largest: at t = 0
    # the same run creating energy: kinetic energy above the potential energy released
    b = _budget([0, 1, 2], [0, 30.0, 60.0], [0, -40.0, -45.0], [0, 0, 0])
    assert energy_created(b)[3] == 2


def test_a_still_tanks_round_off_is_no_scale():
    # still water: its E - W wanders by up to 2e-5 of its potential energy (the test
    # suite's still tanks); no paddle, nothing released, nothing placed
    ep0 = 400.0
    b = _budget([0, 1, 2], [0, 1e-6, 2e-6], [0, 8e-3, -3e-3], [0, 0, 0], potential_start=ep0)
    worst, scale, threshold, first = energy_created(b)
    assert threshold == pytest.approx(NOISE_FLOOR * ep0) and math.isnan(first)
    assert run_warnings({"budget": b}) == []
    # ten times the noise floor is flagged
    b = _budget([0, 1], [0, 0.4], [0, 0.0], [0, 0], potential_start=ep0)
    assert energy_created(b)[3] == 1


def test_a_placed_wave_counts_from_its_own_energy():
    # E - W starts at the placed wave's kinetic energy, 10 J/m: the wave holds about 20
    # (half kinetic, half potential). No warning for keeping it, one for adding 3 J/m
    b = _budget([0, 1, 2], [10.0, 5.0, 4.9], [0, 5.0, 5.2], [0, 0, 0])
    worst, scale, _, first = energy_created(b)
    assert scale == 20.0 and math.isnan(first)
    b = _budget([0, 1, 2], [10.0, 5.0, 6.5], [0, 5.0, 6.5], [0, 0, 0])
    assert energy_created(b)[3] == 2


def test_a_non_finite_budget_is_flagged():
    b = _budget([0, 1, 2], [0, 4.0, math.nan], [0, 5.0, 6.0], [0, 9.5, 10.0])
    assert energy_created(b)[3] == 2
    (line,) = run_warnings({"budget": b, "max_speed": None})
    assert "from t = 2 s" in line and "nan m/s" in line


def test_safeguards_that_fired_are_counted_and_the_method_is_not():
    summary = {"corrections": {"wall_putback": 12, "box_clamp": 0, "shifting": 10**6}}
    (line,) = run_warnings(summary)
    assert "wall_putback 12" in line and "box_clamp" not in line and "shifting" not in line
    assert run_warnings({"corrections": {"shifting": 3, "shift_wall_hold": 2}}) == []
    assert run_warnings({}) == []


def test_a_breaking_wave_is_not_measured_against_the_non_breaking_law():
    from isphflume.diagnostics.shoreline import synolakis_breaking_limit

    # Synolakis (1987): the law holds for H/h < 0.818 (cot beta)^(-10/9), 0.030 on 1:19.85
    assert synolakis_breaking_limit(1 / 19.85) == pytest.approx(0.0296, abs=1e-4)
    shore = {"runup_max_over_h": 0.1, "runup_max_over_h_law": 2.8, "breaking_limit": 0.0296}
    (row,) = result_rows({"kind": "runup", "shoreline": {**shore, "breaks": True}})[:1]
    assert row.reference is None and row.error_percent is None and "breaks" in row.reference_name
    (row,) = result_rows({"kind": "runup", "shoreline": {**shore, "breaks": False}})[:1]
    assert row.reference == 2.8 and row.error_percent == pytest.approx(100 * (0.1 / 2.8 - 1))
