"""The classification: where the surface meets a wall, the corner particle stays free surface.

In the paper's flume at dx = 0.008 the particle where the still water meets the stopped
paddle was squeezed against it by the sloshing there; its div r, with the dry paddle
above the water counted as filling its support, rose from 1.65 to 1.80 over 0.2 s and
crossed the threshold (1.75) at 3.96 s. Interior then, with air above it, it was pushed
down into the water by its own pressure (a one-sided gradient of a pressure peak),
faster each step: 0.11 m/s 10 steps later, 97 m/s and a collapsed time step at 8.25 s.
With sph.free_surface_walls = "wet" a dry wall is the air's side and fills no support.
"""

from __future__ import annotations

import numpy as np
import pytest

from isphflume.geometry import hydrostatic_tank
from isphflume.model import Flume, Physics
from isphflume.particles import FLUID
from isphflume.sph.freesurface import free_surface
from isphflume.sph.neighbours import find_neighbours

DX = 0.02


def _corner(walls, squeeze):
    """The top-left fluid particle of a still tank moved ``squeeze`` dx towards the left
    wall and down; returns its div r and whether it is free surface."""
    pa = hydrostatic_tank(0.6, 0.4, 0.2, DX)
    flume = Flume(pa, Physics(dx=DX, h=1.3 * DX, free_surface_walls=walls))
    f = flume.fluid
    top = f & (pa.z > pa.z[f].max() - 1e-9)
    i = int(np.flatnonzero(top)[np.argmin(pa.x[top])])
    pa.x[i] -= squeeze * DX
    pa.z[i] -= squeeze * DX
    reg = flume.classify(find_neighbours(pa.x, pa.z, flume.active, flume.physics.h))
    return float(pa.div_r[i]), bool(reg.surface[i])


@pytest.mark.parametrize("squeeze", [0.0, 0.2, 0.3, 0.4])
def test_the_corner_particle_is_free_surface_however_close_to_the_wall(squeeze):
    # measured, div r with the dry wall left out: 1.28, 1.38, 1.39, 1.40 (a surface's, below
    # free_surface_direct = 1.5, so no scan can keep it interior); with every wall
    # counted: 1.52, 1.61, 1.61, 1.61, and at 0.4 dx the scan finds fluid in its cone and
    # keeps it interior
    div_r, surface = _corner("wet", squeeze)
    assert div_r < 1.5
    assert surface


def test_counting_the_dry_wall_lifts_the_corner_particle_out_of_the_surface():
    # the last stops' rule (free_surface_walls = "all"): the same squeeze leaves the corner
    # particle interior
    div_r, surface = _corner("all", 0.4)
    assert div_r > 1.5
    assert not surface


def test_a_still_tank_is_classified_alike_either_way():
    # a lattice: exactly the top row is free surface with the dry walls left out, as with
    # them (the dry walls sit above the water; they only fill the corner particles' supports)
    flagged = {}
    for walls in ("wet", "all"):
        pa = hydrostatic_tank(0.6, 0.4, 0.2, DX)
        flume = Flume(pa, Physics(dx=DX, h=1.3 * DX, free_surface_walls=walls))
        reg = flume.classify(find_neighbours(pa.x, pa.z, flume.active, flume.physics.h))
        f = flume.fluid
        flagged[walls] = reg.surface & f
        assert np.array_equal(flagged[walls], f & (pa.z > pa.z[f].max() - 1e-9))


# the tip of the run-up case's tongue at 10.14 s (a trace at dx = 0.02, before the
# shoreline scan): pressed 0.15 dx into the bed, with these fluid neighbours (dx from it)
TONGUE = [(-1.19, 0.26), (-1.20, -0.35), (-1.21, -0.38), (-1.30, 0.29), (-1.37, 0.41)]


def _tongue_tip(shoreline: bool):
    """A still tank's fluid beyond x = 0.5 m replaced by that tongue on the bed; returns
    the tank, its flume, the tip's index and the step's classification."""
    pa = hydrostatic_tank(1.0, 0.4, 0.2, DX)
    f = pa.kind == FLUID
    spare = np.flatnonzero(f & (pa.x > 0.5))
    pa.x[spare] += 50.0  # out of every support
    tip, rest = spare[0], spare[1 : 1 + len(TONGUE)]
    pa.x[tip], pa.z[tip] = 0.7, pa.z[f].min() - 0.15 * DX
    for k, (ddx, ddz) in zip(rest, TONGUE, strict=True):
        pa.x[k], pa.z[k] = pa.x[tip] + ddx * DX, pa.z[tip] + ddz * DX
    flume = Flume(pa, Physics(dx=DX, h=1.3 * DX, shoreline=shoreline))
    nb = find_neighbours(pa.x, pa.z, flume.active, flume.physics.h)
    return pa, flume, nb, tip, flume.classify(nb)


def test_the_tip_of_a_tongue_on_the_bed_is_free_surface_with_the_shoreline_scan():
    pa, flume, nb, tip, reg = _tongue_tip(shoreline=True)
    # the bed fills half its support: div r of an interior particle, no candidate
    assert pa.div_r[tip] > flume.physics.free_surface_threshold
    plain = free_surface(pa.div_r, flume.fluid, 1.75, nb, flume.vol, True, None, 1.5)
    assert not plain[tip]
    # on the bed it is scanned whatever its div r: the cone up and ahead is empty
    assert reg.surface[tip]


def test_the_shoreline_scan_leaves_a_still_tanks_bed_interior():
    # every bottom-row particle is scanned; with the wet bed blocking the cone as the
    # fluid does, exactly the top row is free surface, as without the scan
    pa = hydrostatic_tank(0.6, 0.4, 0.2, DX)
    rng = np.random.default_rng(5)
    f = pa.kind == FLUID
    pa.x[f] += 0.05 * DX * rng.uniform(-1, 1, f.sum())  # normals that point anywhere
    flume = Flume(pa, Physics(dx=DX, h=1.3 * DX, shoreline=True))
    reg = flume.classify(find_neighbours(pa.x, pa.z, flume.active, flume.physics.h))
    assert np.array_equal(reg.surface & f, f & (pa.z > pa.z[f].max() - 1e-9))
