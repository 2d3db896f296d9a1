"""A solitary wave placed in the flume at t = 0 (wave.generation = "initial"): the rest
lattice's columns carried by the wave (geometry.wave_columns), its velocity on them, the
paddle still; the wave keeps its height and relaxes towards the exact wave's flow."""

from __future__ import annotations

import numpy as np
import pytest
from test_solitary import SETS as COARSE_FLUME

from isphflume.config import load_case
from isphflume.geometry import fluid_block, wave_columns
from isphflume.simulation import run
from isphflume.theory.solitary import SolitaryWave

H_DEPTH, DX, LENGTH = 0.2, 0.01, 6.0


def test_no_wave_gives_the_rest_lattice():
    fx, fz = wave_columns(H_DEPTH, LENGTH, DX, lambda x: 0.0 * x)
    lx, lz = fluid_block(0.0, LENGTH, 0.0, H_DEPTH, DX)
    key = lambda x, z: np.lexsort((np.round(z / DX, 6), np.round(x / DX, 6)))  # noqa: E731
    a, b = key(fx, fz), key(lx, lz)
    np.testing.assert_allclose(fx[a], lx[b], atol=1e-12)
    np.testing.assert_allclose(fz[a], lz[b], atol=1e-12)


def test_the_columns_carry_the_wave_and_keep_each_particles_area():
    wave = SolitaryWave(H_DEPTH, 0.3)
    x0 = 3.0
    fx, fz = wave_columns(H_DEPTH, LENGTH, DX, lambda x: wave.eta(x, 0.0, x0))
    n_layers = round(H_DEPTH / DX)
    columns = fx.size // n_layers
    assert fx.size == columns * n_layers
    # the wave adds its volume: one column of h dx for every h dx of it
    assert columns == round((LENGTH + wave.volume() / H_DEPTH) / DX)
    x = fx.reshape(columns, n_layers)[:, 0]
    top = fz.reshape(columns, n_layers)[:, -1]
    eta = wave.eta(x, 0.0, x0)
    # the top particle is half its stretched layer below the surface
    np.testing.assert_allclose(
        top + 0.5 * DX * (H_DEPTH + eta) / H_DEPTH, H_DEPTH + eta, atol=1e-12
    )
    # columns closer together under the crest by h / (h + eta): area dx^2 each
    gap = np.diff(x)
    mid = 0.5 * (x[1:] + x[:-1])
    expected = DX * H_DEPTH / (H_DEPTH + wave.eta(mid, 0.0, x0))
    np.testing.assert_allclose(gap, expected, rtol=2e-3)
    assert gap.min() < 0.8 * DX  # under the crest: h / (h + H) = 0.77


# the coarse CI flume of tests/test_solitary.py (later overrides win), the wave placed
SETS = [
    *COARSE_FLUME,
    "time.end=2.5",
    "measure.snapshot_times=[2.5]",
    "measure.profile_stations=[3.0]",
    "wave.generation=initial",
]


@pytest.fixture(scope="module")
def summary(tmp_path_factory, one_numba_thread):
    # one thread: small arrays (conftest.one_numba_thread)
    return run(load_case("solitary", SETS), tmp_path_factory.mktemp("placed"))


def test_the_placed_wave_keeps_its_height(summary):
    # measured at dx = h/8 with the exact projection (the default): formed (after two
    # half-widths, 0.65 s) at -0.61 % of H, and within 0.56 % of that until the wall is
    # two half-widths ahead, slope -0.57 % H/s (the approximate projection: -0.20 %,
    # 0.28 % and -0.03 % H/s, its temporal error offsetting the spatial decay: -0.22 %
    # H/s with a quarter of the time step); a wave that decays or grows by 1 % of H over
    # 1.3 s fails
    p = summary["measured"]["propagation"]
    theory = summary["theory"]
    formed_after = 2.0 * 0.2 / (theory["alpha"] * theory["celerity"])  # two half-widths
    assert formed_after <= p["t_start"] < formed_after + 0.05 + 1e-9
    assert abs(p["height_at_formation_error_percent"]) < 1.0
    assert p["height_departure_max_free_percent"] < 1.0
    assert abs(p["height_slope_free_percent_per_s"]) < 1.0 / 1.3


def test_the_placed_wave_travels_near_the_exact_celerity(summary):
    # measured -1.31 % of the exact 1.5933 m/s here over 0.65-1.95 s (dx = h/8)
    err = summary["measured"]["propagation"]["celerity_error_exact_percent"]
    assert -2.5 < err < 0.5


def test_grimshaws_initial_flow_relaxes_to_the_exact_waves(summary):
    # placed with Grimshaw's u, w, the flow at 3 m (0.7 s later) is 0.0070 of u_max from
    # the exact wave's and 0.033 from Grimshaw's: the flume carries the exact wave
    v = summary["measured"]["velocity_profile_error"]["3"]
    assert v["u_exact"] < 0.015
    assert v["u"] > 2.0 * v["u_exact"]


def test_the_paddle_stays_still_and_nothing_is_corrected(summary):
    assert max(abs(d) for _, d in summary["paddle"]) == 0.0
    assert summary["theory"]["stroke"] == 0.0
    assert summary["corrections"]["wall_putback"] == 0
    assert summary["corrections"]["box_clamp"] == 0


def test_a_placed_wave_needs_room_before_the_end_wall():
    from isphflume.config import CaseError

    with pytest.raises(CaseError, match="past the end wall"):
        load_case("solitary", ["wave.generation=initial", "wave.initial_crest=9.5"])


def test_a_wave_placed_before_a_beach_joins_the_beachs_lattice():
    from isphflume.config import CaseError
    from isphflume.particles import FLUID
    from isphflume.simulation import build

    sets = ["wave.generation=initial", "resolution.dx=0.04"]
    beach = build(load_case("runup", sets))
    still = build(load_case("runup", ["resolution.dx=0.04"]))
    pb, ps = beach.particles, still.particles
    fb, fs = pb.kind == FLUID, ps.kind == FLUID
    # beyond the wave's reach the water is the beach's own lattice, particle for particle
    from isphflume.kinds.solitary_wave import initial_crest, wave_of

    case = load_case("runup", sets)
    reach = initial_crest(case) + 4.0 * 0.2 / wave_of(case).alpha  # where its columns end
    far_b = np.sort(np.round(pb.x[fb & (pb.x > 4.0)] * 1e6) + 1e-3 * pb.z[fb & (pb.x > 4.0)])
    far_s = np.sort(np.round(ps.x[fs & (ps.x > 4.0)] * 1e6) + 1e-3 * ps.z[fs & (ps.x > 4.0)])
    assert reach < 4.0 and np.array_equal(far_b, far_s)
    # the wave adds its volume (one column of h dx per h dx of it) and moves; the still doesn't
    assert fb.sum() > fs.sum()
    assert np.abs(pb.u[fb]).max() > 0.3 and np.abs(ps.u[fs]).max() == 0.0
    with pytest.raises(CaseError, match="level at z = 0 under the wave"):
        load_case("runup", [*sets, "wave.initial_crest=4.5"])


def test_a_station_behind_the_placed_crest_is_not_read():
    # its first reading would be the prescribed initial flow, not the flume's
    from isphflume.diagnostics.solitary_probe import SolitaryProbe
    from isphflume.simulation import build

    case = load_case("solitary", [*SETS, "measure.profile_stations=[1.0, 3.0]"])
    probe = SolitaryProbe(case, build(case))
    assert probe._behind == {"1"}
    probe._profiles(0.0, 3.5)  # the crest beyond both stations at t = 0
    assert set(probe.velocity) == {"3"}
