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
