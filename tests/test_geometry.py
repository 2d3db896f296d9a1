"""Particles of the still-water tank: counts, kinds, dummy links, positions."""

import numpy as np
import pytest

from isphflume.geometry import hydrostatic_tank
from isphflume.particles import DUMMY, FLUID, WALL

DX = 0.01
LENGTH, HEIGHT, DEPTH, LAYERS = 0.4, 0.3, 0.2, 3
NL, NH, ND = 40, 30, 20


@pytest.fixture(scope="module")
def tank():
    return hydrostatic_tank(LENGTH, HEIGHT, DEPTH, DX, LAYERS)


def test_counts(tank):
    assert np.sum(tank.kind == FLUID) == NL * ND
    solid = (NL + 2 * LAYERS + 2) * (NH + LAYERS + 1) - NL * NH
    assert np.sum(tank.kind != FLUID) == solid
    assert tank.n == NL * ND + solid
    # fluid first, its link is itself
    nf = NL * ND
    assert np.all(tank.kind[:nf] == FLUID) and np.all(tank.link[:nf] == np.arange(nf))


def test_wall_particles_are_one_ring(tank):
    # the wall ring: x = -dx/2 or L + dx/2 for z >= -dx/2, and the bed row z = -dx/2
    w = tank.kind == WALL
    nw = 2 * (NH + 1) + NL
    x, z = tank.x[w], tank.z[w]
    on_side = np.isclose(x, -DX / 2) | np.isclose(x, LENGTH + DX / 2)
    on_bed = np.isclose(z, -DX / 2)
    assert np.all((on_side & (z > -DX)) | on_bed)
    assert w.sum() == nw
    # and a wall particle is its own link (the extra ones are linked to the corner, so
    # the PPE folds them into the corner's column while the corrector, which reads a
    # neighbour's own p, uses their separately solved Neumann pressure)
    assert np.all(tank.link[w] == np.flatnonzero(w))


def test_links(tank):
    d = np.flatnonzero(tank.kind == DUMMY)
    assert np.all(tank.kind[tank.link[d]] == WALL)
    # a dummy lies behind its wall particle, at most ``layers`` cells away along each
    # axis (along the wall normal; both axes at a corner), so within (layers + 1/2) dx
    # of it along the normal and within sqrt(2) layers dx of the corner
    dxl = tank.x[d] - tank.x[tank.link[d]]
    dzl = tank.z[d] - tank.z[tank.link[d]]
    tol = (LAYERS + 0.5) * DX
    assert np.all(np.abs(dxl) < tol) and np.all(np.abs(dzl) < tol)
    assert np.all(np.hypot(dxl, dzl) > 0.5 * DX)
    # behind: pointing away from the fluid (left wall: dx < 0, right: dx > 0, bed: dz < 0)
    xl = tank.x[tank.link[d]]
    zl = tank.z[tank.link[d]]
    assert np.all(dxl[np.isclose(xl, -DX / 2) & (zl > 0)] < 0)
    assert np.all(dxl[np.isclose(xl, LENGTH + DX / 2) & (zl > 0)] > 0)
    bed = (xl > 0) & (xl < LENGTH)
    assert np.all(dzl[bed] < 0) and np.all(np.abs(dxl[bed]) < 1e-12)
    # along the side walls the dummy is level with its wall particle (normal = x)
    side = zl > 0
    assert np.all(np.abs(dzl[side]) < 1e-12)


def test_positions_unique_and_on_the_lattice(tank):
    ij = np.round(np.column_stack([tank.x, tank.z]) / DX - 0.5).astype(np.int64)
    np.testing.assert_allclose((ij + 0.5) * DX, np.column_stack([tank.x, tank.z]), atol=1e-12)
    assert np.unique(ij, axis=0).shape[0] == tank.n


def test_fluid_inside_walls_outside(tank):
    f = tank.kind == FLUID
    assert np.all((tank.x[f] > 0) & (tank.x[f] < LENGTH))
    assert np.all((tank.z[f] > 0) & (tank.z[f] < DEPTH))
    assert tank.x[f].min() == pytest.approx(DX / 2) and tank.z[f].max() == pytest.approx(
        DEPTH - DX / 2
    )
    s = ~f
    outside = (tank.x[s] < 0) | (tank.x[s] > LENGTH) | (tank.z[s] < 0)
    assert np.all(outside)
    assert np.all(tank.z[s] < HEIGHT)
    assert tank.x[s].min() == pytest.approx(-(LAYERS + 0.5) * DX)
    assert tank.z[s].min() == pytest.approx(-(LAYERS + 0.5) * DX)


def test_state_is_at_rest(tank):
    assert np.all(tank.u == 0) and np.all(tank.w == 0) and np.all(tank.p == 0)
    assert not tank.moving.any()


@pytest.mark.parametrize(
    "args",
    [
        (0.405, HEIGHT, DEPTH, DX),  # length
        (LENGTH, 0.3033, DEPTH, DX),  # height
        (LENGTH, HEIGHT, 0.2049, DX),  # depth
    ],
)
def test_not_a_whole_number_of_dx_raises(args):
    with pytest.raises(ValueError, match="not a whole number of dx"):
        hydrostatic_tank(*args)


def test_other_layer_counts():
    for layers in (1, 2, 4):
        t = hydrostatic_tank(0.1, 0.08, 0.05, DX, layers)
        assert np.sum(t.kind == FLUID) == 10 * 5
        assert np.all(t.kind[t.link[t.kind == DUMMY]] == WALL)
        assert t.x.min() == pytest.approx(-(layers + 0.5) * DX)


def test_level_up_to_reads_every_vertex_and_the_end_point():
    from isphflume.geometry import level_up_to

    beach = np.array([[0.0, 0.0], [5.0, 0.0], [6.0, 0.1]])
    assert level_up_to(beach, 5.0)  # the toe itself is level
    assert not level_up_to(beach, 5.5)  # halfway up the slope: 0.05 m
    # a bump between two level vertices, before x
    assert not level_up_to(np.array([[0.0, 0.0], [1.0, 0.02], [2.0, 0.0], [6.0, 0.0]]), 3.0)


def test_a_link_outside_the_particles_is_refused(tank):
    # the pair loops read link unsigned (isphflume.indices): a -1 would wrap to 2^32 - 1
    from dataclasses import replace

    assert tank.link.dtype == np.uint32
    for bad in (-1, tank.n):
        link = tank.link.astype(np.int64)
        link[0] = bad
        with pytest.raises(ValueError, match="must be integers indexing"):
            replace(tank, link=link)
