"""Further passes of the projection (sph.projection_passes, Flume.reproject).

The projection is approximate: the divergence of the discrete pressure gradient is not
the PPE's Laplacian, so u^{n+1} keeps part of the divergence the solve was to remove.
A further pass projects that residual once more (the step's matrix, one V-cycle): it
must shrink the residual, leave still water still, and be off by default.
"""

from __future__ import annotations

import numpy as np
import pytest
from test_placed_wave import SETS as PLACED_WAVE

from isphflume.config import CaseError, load_case
from isphflume.model import Flume
from isphflume.ppe_source import divergence_source
from isphflume.simulation import build

pytestmark = pytest.mark.usefixtures("one_numba_thread")


def _step(case, steps: int) -> Flume:
    flume = build(case)
    tm = case.time
    for _ in range(steps):
        flume.step(flume.stable_dt(tm.cfl, tm.viscous, tm.force, tm.dt_max))
    return flume


def _residuals(monkeypatch, passes: int, steps: int) -> np.ndarray:
    """rms of -(rho/dt)(div u - s) over the interior rows a pass solves, before and
    after each pass, over the first ``steps`` steps of the placed eps = 0.5 wave in the
    coarse CI flume (dx = h/8)."""
    case = load_case(
        "solitary",
        [
            *PLACED_WAVE,
            "wave.epsilon=0.5",
            "sph.projection=approximate",
            f"sph.projection_passes={passes}",
        ],
    )
    seen = []
    original = Flume.reproject

    def recorded(self, nb, reg, dt):
        rows = self.fluid & ~reg.dirichlet & (reg.depth <= 0.0) & reg.lfluid[3]

        def rms():
            s = divergence_source(self, nb, reg, self.particles.u, self.particles.w, dt)
            return float(np.sqrt(np.mean(s[rows] ** 2)))

        before = rms()
        grad_phi = original(self, nb, reg, dt)
        seen.append((before, rms()))
        return grad_phi

    monkeypatch.setattr(Flume, "reproject", recorded)
    _step(case, steps)
    return np.array(seen)


def test_a_further_pass_shrinks_the_residual_divergence(monkeypatch):
    seen = _residuals(monkeypatch, passes=2, steps=30)
    assert seen.shape == (30, 2)
    ratio = seen[:, 1] / seen[:, 0]
    # measured: the pass leaves 0.57-0.86 of the residual, median 0.84 (rms; what stays
    # is mostly particle-scale, which the kernel gradient hardly sees); a pass that did
    # nothing would leave 1
    assert ratio.max() < 0.95, f"{ratio.min():.3f}-{ratio.max():.3f}"
    assert np.median(ratio) < 0.9, f"median {np.median(ratio):.3f}"


def test_one_pass_is_the_default_and_never_reprojects(monkeypatch):
    assert load_case("solitary").sph.projection_passes == 1
    assert _residuals(monkeypatch, passes=1, steps=3).size == 0


def test_still_water_stays_still_with_a_second_pass():
    tank = ["resolution.dx=0.02", "tank.length=0.4", "tank.height=0.4", "tank.water_depth=0.3"]
    speeds = []
    for passes in (1, 2):
        sets = ["sph.projection=approximate", f"sph.projection_passes={passes}"]
        flume = _step(load_case("hydrostatic", [*tank, *sets]), 50)
        speeds.append(float(np.hypot(flume.particles.u, flume.particles.w)[flume.fluid].max()))
    # measured after 50 steps: 3.4e-5 m/s with one pass, 1.2e-5 with two; a pass that
    # stirred still water would show here
    assert speeds[1] != speeds[0]  # the pass ran
    assert speeds[1] < max(2.0 * speeds[0], 1e-5), speeds


@pytest.mark.parametrize("passes", [0, 5])
def test_the_number_of_passes_is_checked(passes):
    with pytest.raises(CaseError):
        load_case("solitary", [f"sph.projection_passes={passes}"])


@pytest.mark.parametrize(
    "sets", [["sph.scheme=eq15"], ["sph.scheme=paper"], ["sph.density_correction=0.5"]]
)
def test_further_passes_need_a_gradient_linear_in_p(sets):
    # eq. 15's gradient (its hydrostatic correction, repulsion cap, wall floor) is not
    # linear in p, and the pass leaves the density-invariant term out of its right-hand
    # side: the combination is refused, not run wrong
    approximate = [*sets, "sph.projection=approximate"]
    with pytest.raises(CaseError, match="projection_passes"):
        load_case("solitary", [*approximate, "sph.projection_passes=2"])
    load_case("solitary", approximate)  # one pass: fine
