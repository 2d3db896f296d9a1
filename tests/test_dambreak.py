"""Dam break on a coarse lattice: the surge front against Ritter, Martin & Moyce and Stoker.

The built-in 'dambreak' case coarsened to dx = 0.04 m: a column a = 0.48 m wide and
H = 2a = 0.96 m high (12 x 24 particles) in a tank 2.0 m x 1.2 m.  The runs stop at
t = 0.44 s (T = t sqrt(2 g / a) = 2.8), before the front reaches the far wall (at about
t = 0.55 s).  Numbers measured with this solver are noted beside each tolerance.
"""

from __future__ import annotations

import numpy as np
import pytest

from isphflume.config import load_case
from isphflume.simulation import run
from isphflume.theory.dambreak import martin_moyce_front, stoker_state

DX = 0.04
A, H = 0.48, 0.96
G = 9.81
RITTER_SPEED = 2.0 * np.sqrt(G * H)  # 6.14 m/s
BASE = [
    f"resolution.dx={DX}",
    f"dambreak.column_width={A}",
    f"dambreak.column_height={H}",
    "tank.length=2.0",
    "tank.height=1.2",
    "output.vtk=false",
    "output.figures=false",
]


pytestmark = pytest.mark.usefixtures("one_numba_thread")


@pytest.fixture(scope="module")
def dry(tmp_path_factory):
    case = load_case("dambreak", [*BASE, "time.end=0.44"])
    return run(case, tmp_path_factory.mktemp("dry"))


# downstream depth: 4 rows of particles (0.17 H). Measured: beds of 2 and 3 rows (0.08 and
# 0.12 m) blow up at this dx (dt collapses at t = 0.30 and 0.35 s): too thin to resolve.
H0 = 0.16


@pytest.fixture(scope="module")
def wet(tmp_path_factory):
    # eq15: the consistent scheme's bore runs 29 % above Stoker's speed here (+23 % at
    # dx = 0.02, the validation's; see the dam break's toml)
    case = load_case(
        "dambreak", [*BASE, "time.end=0.4", f"dambreak.downstream_depth={H0}", "sph.scheme=eq15"]
    )
    return run(case, tmp_path_factory.mktemp("wet"))


# ----------------------------------------------------------------------------- dry bed


def test_dry_run_completes(dry):
    assert dry["status"] == "completed"
    assert dry["theory"] == "Ritter (1892)"
    assert dry["n_fluid"] == round(A / DX) * round(H / DX)


def test_dry_front_advances(dry):
    front = np.array(dry["front"])
    # starts at the column face (the last particle's centre, a - dx/2)
    assert front[0, 1] == pytest.approx(A - 0.5 * DX)
    # never moves back by more than a quarter spacing between samples (measured: it never
    # moves back at all, smallest step +0.003 m)
    assert np.diff(front[:, 1]).min() > -0.25 * DX
    assert front[-1, 1] > A + 1.0  # measured 1.76 m at t = 0.44 s (eq15 1.69 m)


def test_dry_front_speed_between_experiment_and_ritter(dry):
    # fitted over the second half of the run (t = 0.22-0.44 s, T = 1.4-2.8). Ritter's
    # 2 sqrt(g H) is an upper bound (no resistance, shallow water); Martin & Moyce's slope
    # dZ/dT at T = 2-3 is 1.28, i.e. 0.64 of Ritter. Measured 0.657 (4.03 m/s; eq15 0.633).
    ratio = dry["front_speed_over_ritter"]
    assert dry["front_speed"] == pytest.approx(ratio * RITTER_SPEED)
    assert 0.5 < ratio < 0.8


def test_dry_front_follows_martin_moyce(dry):
    front = np.array(dry["front"])
    t_mm, x_mm = martin_moyce_front(A, G)
    scale = np.sqrt(2.0 * G / A)
    for big_t in (1.5, 2.0, 2.5):
        t = big_t / scale
        x = np.interp(t, front[:, 0], front[:, 1])
        x_exp = np.interp(t, t_mm, x_mm)
        # measured x - x_MM = +0.081, +0.120, +0.130 m at T = 1.5, 2, 2.5 (0.17-0.27 a; the
        # eq15 preset +0.057, +0.050, +0.061 m): the front leads the experiment (whose gate
        # took time to lift). The experiment's own two column sizes differ by ~5 % at these
        # T. Leads, by less than 0.35 a.
        assert -0.5 * DX < x - x_exp < 0.35 * A, (
            f"T = {big_t}: x = {x:.3f} m, Martin & Moyce {x_exp:.3f} m"
        )


def test_dry_column_height_falls(dry):
    col = np.array(dry["column_height"])
    assert col[0, 1] == pytest.approx(H)
    # no rise by more than a quarter spacing between samples (measured: monotone)
    assert np.diff(col[:, 1]).max() < 0.25 * DX
    # the back wall feels the collapse after a / sqrt(g H) = 0.16 s (Ritter's rarefaction
    # reaching it); by t = 0.44 s the column is about half as high. Measured 0.480 m = 0.50 H.
    assert col[-1, 1] < 0.6 * H
    assert col[-1, 1] > 0.3 * H


def test_dry_front_survives_the_far_wall(tmp_path):
    case = load_case("dambreak", [*BASE, "time.end=0.7"])
    summary = run(case, tmp_path)
    assert summary["status"] == "completed"
    # the box clamp fires where the jet strikes and runs up the far wall: measured no
    # put-back and 7 box clamps (particle-steps) in 277 steps (9 in 444 with
    # sph.splash = "free"; 213 with the eq15 preset, 892 with the consistent scheme before
    # the splash rule)
    corr = summary["corrections"]
    assert corr["wall_putback"] == 0
    assert corr["box_clamp"] <= 3 * 7


def test_dry_bed_jet_rests_on_the_bed(dry, tmp_path):
    # sph.splash = "walls": the collapse's tip, a few particles thick, feels the bed's
    # pressure and is not shifted, so no safeguard acts on the dry bed until 0.44 s
    # (measured 0 in 126 steps); without it ("free", the last stops' rule) the tip falls
    # into the bed and the box clamp fires (measured 7 in 236 steps)
    assert dry["corrections"]["box_clamp"] == 0
    assert dry["corrections"]["wall_putback"] == 0
    free = run(load_case("dambreak", [*BASE, "time.end=0.44", "sph.splash=free"]), tmp_path)
    assert free["status"] == "completed"
    assert free["corrections"]["box_clamp"] > 0


# ----------------------------------------------------------------------------- wet bed


def test_wet_bore_is_slower_than_ritter_and_near_stoker(wet):
    assert wet["status"] == "completed"
    assert wet["theory"] == "Stoker (1957)"
    front = np.array(wet["front"])
    # the front is read off 2 dx bins: it may step back one bin, never more (measured: one
    # step back of 0.08 m at the last sample, non-decreasing before)
    assert np.diff(front[:, 1]).min() >= -2 * DX - 1e-9
    _, _, stoker_speed = stoker_state(H, H0, G)  # 2.94 m/s
    speed = wet["front_speed"]
    # measured 2.79 m/s = 0.45 Ritter = 0.95 Stoker over t = 0.2-0.4 s (the bore is read off
    # 2 dx bins, so the fit is quantised to 0.08 m steps)
    assert speed < 0.75 * RITTER_SPEED
    assert 0.85 * stoker_speed < speed < 1.3 * stoker_speed
    # and the bore is behind the dry-bed Ritter front at every sample
    ritter = A + RITTER_SPEED * front[:, 0]
    assert (front[1:, 1] < ritter[1:]).all()
