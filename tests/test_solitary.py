"""The solitary-wave flume at a coarse resolution (8 particles over the depth, 3 s).

What the flume must do whatever the resolution: the paddle moves the full Goring stroke
and stops, no particle is lost or created, and a wave forms whose crest is where the
theory puts it and about as high as the target.  The tolerances are for this coarse
resolution (dx = h/8), measured first; the paper's resolution is a validation run, not
a test.
"""

from __future__ import annotations

import numba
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
def summary(tmp_path_factory):
    threads = numba.get_num_threads()
    numba.set_num_threads(1)  # small arrays: one thread is faster than two here
    try:
        return run(load_case("solitary", SETS), tmp_path_factory.mktemp("solitary"))
    finally:
        numba.set_num_threads(threads)


def test_paddle_moves_the_full_stroke_and_stops(summary):
    theory = summary["theory"]
    assert summary["measured"]["stroke"] == pytest.approx(theory["stroke"], rel=1e-9)
    paddle = np.asarray(summary["paddle"])
    after = paddle[paddle[:, 0] > theory["duration"] + 0.05, 1]
    assert after.size and np.allclose(after, theory["stroke"], rtol=1e-9)


def test_no_particle_lost(summary, tmp_path):
    assert summary["status"] == "completed"
    flume = build(load_case("solitary", SETS))
    assert summary["n_fluid"] == int(flume.fluid.sum())
    assert summary["n_particles"] == flume.particles.n


def test_wave_forms_where_theory_puts_it(summary):
    snap = summary["snapshots"]["3"]
    travelled_theory = snap["x_crest_theory"]
    # measured at this resolution: within a few percent; 10 % allows for the crest noise
    assert snap["x_crest"] == pytest.approx(travelled_theory, rel=0.10)


def test_wave_height_near_target(summary):
    # measured +2.4 % at t = 3 s (dx = h/8); the issue asks for 20 % at a coarse resolution
    assert abs(summary["measured"]["height_error_percent"]["3"]) < 20.0


def test_celerity_stops_where_the_end_wall_starts():
    # a crest track that runs into the end wall at c = 1.5 m/s and comes back as the
    # reflected wave: only the free part, before the crest is 2 h/alpha from the wall,
    # may enter the celerity
    from isphflume.simulation import SolitaryProbe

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
