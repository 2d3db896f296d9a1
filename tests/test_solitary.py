"""The solitary-wave flume at a coarse resolution (8 particles over the depth, 3 s).

What the flume must do whatever the resolution: a wave forms whose crest is where the
theory puts it, travels at the celerity and height measured for this resolution, and
neither energy nor volume is created on the way, the wall guard (almost) never firing.
The bands are for this coarse resolution (dx = h/8), measured first and stated beside
each assertion; the paper's resolution is a validation run, not a test.
"""

from __future__ import annotations

import numpy as np
import pytest

from isphflume.config import load_case
from isphflume.simulation import build, run

SETS = [
    "resolution.dx=0.025",
    "flume.length_factor=30",
    "time.end=3.0",
    "output.vtk=false",
    "output.figures=false",
    "measure.gauges=[2.0, 4.0]",
    "measure.snapshot_times=[3.0]",
    "measure.profile_stations=[2.0]",
]


@pytest.fixture(scope="module")
def summary(tmp_path_factory, one_numba_thread):
    # one thread: small arrays (conftest.one_numba_thread)
    return run(load_case("solitary", SETS), tmp_path_factory.mktemp("solitary"))


def test_wave_forms_where_theory_puts_it(summary):
    snap = summary["snapshots"]["3"]
    travelled_theory = snap["x_crest_theory"]
    # measured at this resolution: within a few percent; 10 % allows for the crest noise
    assert snap["x_crest"] == pytest.approx(travelled_theory, rel=0.10)


def test_celerity_in_its_measured_band(summary):
    # measured -0.76 % against Grimshaw (-0.75 % against the exact wave) at dx = h/8 with
    # the force coefficient 0.25 of eq. 20 and the extrapolated first guess of the PPE
    # (-0.82 / -0.80 % from the last pressure; -0.80 / -0.79 % with 0.1) and the step-end
    # divergence (sph.divergence_free_at; -0.86 % without it); before it,
    # -0.96 % with p = 0 half a stretched layer above
    # the surface particles (sph.surface_offset = "stretched") and the walls' rows
    # stopping the flow through the wall line (sph.wall_flow = "wall", with the corrected
    # divergence; -0.95 % with the last stop's rows and the difference form, whose bed
    # sat 0.4 dx too high: validation/kinematic_bed.py); with dx/2 it was -4.16 %, the
    # dx/(4h) = 3.1 % of a depth short by dx/2 plus the rest. The band, -2.5 .. +0.5 %,
    # fails either change back, or any that speeds or slows the wave by ~1.5 % of c
    err = summary["measured"]["celerity_error_percent"]
    assert -2.5 < err < 0.5
    exact = summary["measured"]["propagation"]["celerity_error_exact_percent"]
    assert -2.5 < exact < 0.5


def test_crest_height_near_target(summary):
    # measured -1.34 % at t = 3 s and -1.11 % at formation, dx = h/8, force coefficient
    # 0.25 (0.1: -1.64 % and -1.38 %; -2.28 % and -1.75 %
    # with sph.divergence_free_at = "solve", the midpoint projection that compresses the
    # wave; the stops before: -2.45 / -1.87 %, and +0.51 / -0.19 % with the older wall
    # rows and difference-form divergence, on a bed the wave felt 0.4 dx high)
    measured = summary["measured"]
    assert abs(measured["height_error_percent"]["3"]) < 3.0
    assert abs(measured["propagation"]["height_at_formation_error_percent"]) < 3.0


def test_the_crest_reading_of_the_exact_wave(summary):
    # the crest fit (a sech^2 over the half-width) reads the exact eps = 0.3 wave, noise-
    # free on the same bins, at 0.9950 H here (0.9949 on bins of 0.01 and 0.02 m; Grimshaw's
    # profile 0.9956); against that reading the wave forms at -0.61 % (-1.11 % against H).
    # A fit that read the exact wave within 0.2 % of H, or a flume whose wave forms more
    # than 1.5 % below the instrument's reading, fails
    p = summary["measured"]["propagation"]
    assert 0.990 < p["height_reading_exact"] < 0.998
    assert -1.5 < p["height_at_formation_error_reading_percent"] < 0.5


def test_the_velocity_under_the_crest_is_the_exact_waves(summary):
    # u over the depth at x = 2 m against the exact wave (theory.exact.ConformalMap) at the
    # measured crest: measured 0.0145 of u_max here with the exact projection (0.0061 at
    # dx = 0.008; the approximate projection 0.0096 and 0.0047), against Grimshaw's
    # series 0.023, which is itself 0.03 off the exact wave at eps = 0.3.  A flume whose
    # column did not carry the exact wave's u within 2 % of u_max fails, as does an exact
    # flow not clearly nearer the flume than Grimshaw's
    v = summary["measured"]["velocity_profile_error"]["2"]
    assert v["u_exact"] < 0.02
    assert v["u_exact"] < 0.75 * v["u"]
    assert v["w_exact"] < 0.03


def test_the_scheme_creates_no_energy(summary):
    # E - W, the fluid's energy less the paddle's work: measured +1.87 % of W at 3 s with
    # the force coefficient 0.25 (+1.71 % with 0.1; +0.48 % with the midpoint projection,
    # whose compression lowers the potential energy; older steps +0.51 % and -0.89 %; the
    # eq15 scheme created +5.8 % on the same case); a scheme that feeds the wave like eq15
    # fails
    budget = summary["budget"]
    assert budget["paddle_work"][-1] > 0.0
    assert -0.05 < budget["final_balance_over_work"] < 0.03


def test_the_volume_holds(summary):
    # the fluid volume from the density sum: measured -0.034 % over 3 s (-0.047 % with the
    # force coefficient 0.1), all of it during
    # the stroke (-0.079 % with the midpoint projection; -0.22 % with older wall rows);
    # tests/test_step_volume.py separates the two after the stroke at eps = 0.5
    assert abs(summary["budget"]["volume_change_percent"]) < 0.2


def test_the_wall_guard_hardly_fires(summary):
    # measured: no wall put-back and no box clamp in 353 steps (540 with the force
    # coefficient 0.1) since no shift moves a
    # particle nearer than dx to a wall (model.SHIFT_WALL_GAP); before that rule, 249
    # clamps, all of them the particle where the surface meets the paddle, which the
    # surface shift pushed into it. A scheme that lets fluid into the walls fails here
    corr = summary["corrections"]
    assert corr["wall_putback"] == 0
    assert corr["box_clamp"] <= 0.05 * summary["steps"]
    # the shift's wall hold (sph.shift_wall_hold), within a support of the surface:
    # measured 87 particle-steps in 353 steps (of some 2 400 fluid particles); the same
    # hold along the whole bed counted 414
    assert 0 < corr["shift_wall_hold"] <= 0.5 * summary["steps"]
    assert summary["warnings"] == []  # nor did the scheme create energy (diagnostics.health)


def test_celerity_stops_where_the_end_wall_starts():
    # a crest track that runs into the end wall at c = 1.5 m/s and comes back as the
    # reflected wave: only the free part, before the crest is 2 h/alpha from the wall,
    # may enter the celerity
    from isphflume.diagnostics.solitary_probe import SolitaryProbe

    case = load_case("solitary", ["resolution.dx=0.04"])
    probe = SolitaryProbe(case, build(case))
    length, depth = probe.length, case.flume.depth
    t = np.arange(0.0, 12.0, 0.05)
    x = 0.5 + 1.5 * t
    hit = length - 0.05
    back = x > hit
    x[back] = hit - 1.4 * (t[back] - t[~back][-1])  # the reflected crest, moving back
    probe.rows = [[ti, 0.1, xi, 0.06] for ti, xi in zip(t, x, strict=True)]
    measured = probe.summary()["measured"]
    assert measured["celerity"] == pytest.approx(1.5, rel=1e-9)
    limit = length - 2.0 * depth / probe.wave.alpha
    assert measured["end_wall_reached"] == pytest.approx(t[x > limit][0])

    # and without the cutoff the whole track, the reflected crest too, enters the fit
    off = load_case("solitary", ["resolution.dx=0.04", "measure.reflection_cutoff=false"])
    probe_off = SolitaryProbe(off, build(off))
    probe_off.rows = probe.rows
    measured_off = probe_off.summary()["measured"]
    assert "end_wall_reached" not in measured_off
    assert measured_off["celerity"] < 1.4


def test_the_column_carries_the_flux_of_a_permanent_wave(summary):
    # a wave of permanent form carries c eta through every section (c: the exact wave's
    # celerity), so the column's mean u is c eta / (h + eta): measured +0.28 % at x = 2 m
    # (diagnostics.flux_error, eta from the gauge reading there). Grimshaw's own u falls
    # short of it by -2.16 % there (its series is exact to O(eps^3) only), which is why
    # the u errors against it stay near 0.03 of u_max at every dx. A flume that loses
    # or makes 1 % of the wave's flux fails
    profile = summary["measured"]["velocity_profile_error"]["2"]
    assert abs(profile["flux"]) < 0.01
    assert profile["flux_theory"] < -0.015


def test_the_crest_near_the_end_wall_is_judged_against_a_lossless_reflection():
    # a crest track that rises as the exact wave plus its mirror image reads (the crest fit
    # on eta(x) + eta(2 L - x)) keeps its height against a lossless reflection, although it
    # rises 2 % against a wave without a wall; a crest that keeps its height regardless
    # departs from the lossless reading by the reflection's rise
    from isphflume.diagnostics.solitary_probe import WALL_MARGIN, SolitaryProbe

    case = load_case("solitary", ["resolution.dx=0.02"])
    probe = SolitaryProbe(case, build(case))
    free = probe._exact_reading()
    near_wall = probe._exact_reading(probe.length - 0.57, image=True)
    far = probe._exact_reading(probe.length - 6.0, image=True)
    assert far == pytest.approx(free, abs=2e-4)
    assert 1.015 < near_wall / free < 1.03  # the paper's case: +2.2 % at 0.57 m
    t = np.arange(probe.flume.paddle.duration, 8.0, 0.05)
    x = 2.0 + 1.59 * (t - t[0])
    keep = x < probe.length - WALL_MARGIN + 0.2
    t, x = t[keep], x[keep]
    rising = [0.059 * (probe._exact_reading(xi, image=True) / free) for xi in x]
    probe.rows = [[ti, 0.1, xi, hi] for ti, xi, hi in zip(t, x, rising, strict=True)]
    p = probe.summary()["measured"]["propagation"]
    assert p["height_departure_max_percent"] > 1.5
    assert p["height_departure_max_lossless_percent"] < 0.05  # the bins' lattice: 0.02 %
    probe.rows = [[ti, 0.1, xi, 0.059] for ti, xi in zip(t, x, strict=True)]
    p = probe.summary()["measured"]["propagation"]
    assert p["height_departure_max_percent"] < 1e-9
    assert p["height_departure_max_lossless_percent"] > 1.0
