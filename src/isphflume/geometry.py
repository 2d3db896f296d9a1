"""Particles on a dx lattice: fluid blocks, walls with their dummy layers (section 4).

Every particle sits at a lattice cell centre, (i + 1/2) dx, so the walls of a tank of
inner length L lie exactly at x = 0 and x = L and the bed at z = 0: the first row of wall
particles is dx/2 outside the fluid region and each fluid particle represents the cell
dx x dx around it.  Behind the wall row come ``layers`` rows of dummy particles; each is
linked to the wall particle nearest to it along the wall normal (at a corner, to the
corner wall particle), whose pressure and velocity it takes.
"""

from __future__ import annotations

import numpy as np

from .particles import DUMMY, FLUID, WALL, Particles


def _cells(length: float, dx: float, what: str) -> int:
    n = int(round(length / dx))
    if n < 1 or abs(n * dx - length) > 1e-6 * max(length, dx):
        raise ValueError(f"{what} = {length} m is not a whole number of dx = {dx} m")
    return n


def fluid_block(x0: float, x1: float, z0: float, z1: float, dx: float) -> tuple[np.ndarray, ...]:
    """Cell centres of the rectangle [x0, x1] x [z0, z1] (m); it must hold whole cells."""
    nx = int(round((x1 - x0) / dx))
    nz = int(round((z1 - z0) / dx))
    xs = x0 + (np.arange(nx) + 0.5) * dx
    zs = z0 + (np.arange(nz) + 0.5) * dx
    xx, zz = np.meshgrid(xs, zs)
    return xx.ravel(), zz.ravel()


def tank_walls(
    length: float, height: float, dx: float, layers: int = 3
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Left, right and bottom walls of an open tank with inner box [0, length] x [0, height].

    Returns (x, z, kind, link_local, i, j): positions, WALL/DUMMY kinds, the index (into
    these arrays) of each particle's wall particle, and the lattice indices i, j of each
    particle (cell centre ((i + 1/2) dx, (j + 1/2) dx)).
    """
    nl = _cells(length, dx, "tank length")
    nh = _cells(height, dx, "wall height")
    ii, jj = np.meshgrid(np.arange(-layers - 1, nl + layers + 1), np.arange(-layers - 1, nh))
    ii, jj = ii.ravel(), jj.ravel()
    solid = (ii < 0) | (ii >= nl) | (jj < 0)
    ii, jj = ii[solid], jj[solid]
    wall = (((ii == -1) | (ii == nl)) & (jj >= -1)) | ((jj == -1) & (ii >= -1) & (ii <= nl))
    kind = np.where(wall, WALL, DUMMY).astype(np.int8)
    # each dummy is linked to the wall particle at its index clamped onto the wall ring
    ci = np.clip(ii, -1, nl)
    cj = np.clip(jj, -1, nh - 1)
    lookup = {(a, b): k for k, (a, b) in enumerate(zip(ii.tolist(), jj.tolist(), strict=True))}
    link = np.array(
        [lookup[(a, b)] for a, b in zip(ci.tolist(), cj.tolist(), strict=True)], dtype=np.int64
    )
    assert np.all(kind[link] == WALL)
    x = (ii + 0.5) * dx
    z = (jj + 0.5) * dx
    return x, z, kind, link, ii, jj


def assemble_particles(
    fluid_x: np.ndarray,
    fluid_z: np.ndarray,
    wall_x: np.ndarray,
    wall_z: np.ndarray,
    wall_kind: np.ndarray,
    wall_link: np.ndarray,
    moving: np.ndarray | None = None,
) -> Particles:
    """Fluid first, then walls and dummies (so fluid indices are 0..n_fluid-1)."""
    nf = fluid_x.size
    nw = wall_x.size
    kind = np.concatenate([np.full(nf, FLUID, dtype=np.int8), wall_kind])
    link = np.concatenate([np.arange(nf), wall_link + nf])
    if moving is None:
        moving = np.zeros(nw, dtype=bool)
    moving = np.concatenate([np.zeros(nf, dtype=bool), moving])
    n = nf + nw
    return Particles(
        x=np.concatenate([fluid_x, wall_x]),
        z=np.concatenate([fluid_z, wall_z]),
        u=np.zeros(n),
        w=np.zeros(n),
        p=np.zeros(n),
        kind=kind,
        link=link,
        moving=moving,
    )


def hydrostatic_tank(length: float, height: float, depth: float, dx: float, layers: int = 3):
    """Still water of ``depth`` in a tank ``length`` x ``height`` (m)."""
    _cells(depth, dx, "water depth")
    fx, fz = fluid_block(0.0, length, 0.0, depth, dx)
    wx, wz, wk, wl, _, _ = tank_walls(length, height, dx, layers)
    return assemble_particles(fx, fz, wx, wz, wk, wl)


def dambreak_tank(
    length: float,
    height: float,
    column_width: float,
    column_height: float,
    downstream_depth: float,
    dx: float,
    layers: int = 3,
):
    """A column column_width x column_height against the left wall, and optionally a wet
    bed of ``downstream_depth`` (m) over the rest of the tank."""
    _cells(column_width, dx, "dambreak.column_width")
    _cells(column_height, dx, "dambreak.column_height")
    fx, fz = fluid_block(0.0, column_width, 0.0, column_height, dx)
    if downstream_depth > 0:
        nd = int(round(downstream_depth / dx))
        bx, bz = fluid_block(column_width, length, 0.0, nd * dx, dx)
        fx, fz = np.concatenate([fx, bx]), np.concatenate([fz, bz])
    wx, wz, wk, wl, _, _ = tank_walls(length, height, dx, layers)
    return assemble_particles(fx, fz, wx, wz, wk, wl)


def wave_columns(depth: float, length: float, dx: float, eta) -> tuple[np.ndarray, np.ndarray]:
    """Still water of ``depth`` h with a wave eta(x) (m, a function of x in m) on it, from
    x = 0 to ``length`` (m): the rest lattice's columns as the wave carries them.  Each
    column keeps its N = h/dx particles, compressed horizontally and stretched vertically by
    (h + eta)/h, so each particle keeps its area: the column whose rest position is X
    stands where the water left of it has the volume h X, x + int_0^x eta / h = X (the
    wave adds its volume; away from it the columns stand at rest).  The rest positions are
    spaced s = (length + V/h)/M for the whole number M of columns nearest to that over dx,
    so s is dx to within dx/(2 M) and each particle's area dx s.  Its particles sit at
    z = (k + 1/2) dx (h + eta)/h, as a long wave's vertical stretch puts them."""
    n_layers = _cells(depth, dx, "flume.depth")
    x = np.linspace(0.0, length, int(np.ceil(20.0 * length / dx)) + 1)  # dx/20 apart
    e = np.asarray(eta(x), dtype=float)
    rest = x + np.concatenate(([0.0], np.cumsum(0.5 * (e[1:] + e[:-1]) * np.diff(x)))) / depth
    columns = int(round(rest[-1] / dx))
    centres = np.interp((np.arange(columns) + 0.5) * rest[-1] / columns, rest, x)
    stretch = (depth + np.asarray(eta(centres), dtype=float)) / depth
    layer = (np.arange(n_layers) + 0.5) * dx
    fx = np.repeat(centres, n_layers)
    fz = (stretch[:, None] * layer[None, :]).ravel()
    return fx, fz


def solitary_flume(
    depth: float, length: float, height: float, dx: float, layers: int = 3, eta=None
) -> Particles:
    """The paper's channel (section 6, fig. 4): still water of ``depth`` over a flat bed,
    ``length`` long, walls ``height`` tall (m); with ``eta`` (a function of x, m), a wave
    on it (:func:`wave_columns`).  The left wall above the bed (its wall column and the
    dummies behind it) is the piston paddle: those particles are flagged ``moving``; the
    bed, its dummies and the far wall are fixed."""
    _cells(depth, dx, "flume.depth")
    nl = int(round(length / dx))
    nh = int(round(height / dx))
    if eta is None:
        fx, fz = fluid_block(0.0, nl * dx, 0.0, depth, dx)
    else:
        fx, fz = wave_columns(depth, nl * dx, dx, eta)
    wx, wz, wk, wl, ii, jj = tank_walls(nl * dx, nh * dx, dx, layers)
    moving = (ii <= -1) & (jj >= 0)
    return assemble_particles(fx, fz, wx, wz, wk, wl, moving)


# ----------------------------------------------------------------------------- bed profiles


def boundary_walls(
    vertices: np.ndarray, dx: float, layers: int = 3
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Wall and dummy particles along a polyline boundary, the fluid on its left.

    ``vertices`` (m, shape (m + 1, 2)) run along the wetted boundary with the fluid on the
    left of the direction of travel (down the paddle, along the bed, up the end wall).
    Each segment of length l carries round(l / dx) wall particles, at the midpoints of
    equal parts of it (the first and last segments, whose far ends are open, carry them
    dx apart from the vertex they share with the next segment), dx/2 outside it along its outward normal (as the flat bed's row
    sits dx/2 below z = 0), and ``layers`` dummies behind each at dx spacing along the
    same normal, linked to it: the normal a wall particle's dummies give it is its
    segment's.  At a vertex where the boundary turns towards the fluid (a bed that steepens,
    the tank's corners) the gap between the two segments' layers is filled with the first
    segment's lattice carried on past the vertex (a right angle gets the flat tank's
    corner: one wall particle and a square of dummies), each filling dummy linked to its
    nearest wall particle; where it turns away (a bed that flattens), each segment keeps
    only its particles on its own side of the bisector, and of two dummies there nearer
    than 0.6 dx the later segment's goes.  On a polyline of whole numbers of
    dx with right angles (a rectangular tank) this is :func:`tank_walls`' set.

    Returns (x, z, kind, link, segment): positions, WALL/DUMMY kinds, the index of each
    particle's wall particle, and the segment each particle stands for (-1 for a vertex's
    fill).
    """
    from scipy.spatial import cKDTree

    p = np.asarray(vertices, dtype=float)
    t = np.diff(p, axis=0)
    lengths = np.hypot(t[:, 0], t[:, 1])
    t = t / lengths[:, None]
    inward = np.column_stack((-t[:, 1], t[:, 0]))  # the fluid's side of each segment
    pos, kinds, owner, seg = [], [], [], []
    offset = 0
    for k, (a, ln) in enumerate(zip(p[:-1], lengths, strict=True)):
        if k in (0, t.shape[0] - 1):  # an open end (a wall's top): dx apart from the bed
            n = max(1, int(np.floor(ln / dx + 1e-9)))
            s = (np.arange(n) + 0.5) * dx
            s = ln - s[::-1] if k == 0 else s
        else:
            n = max(1, int(round(ln / dx)))
            s = (np.arange(n) + 0.5) * ln / n
        base = a + np.outer(s, t[k])
        depth = (np.arange(layers + 1) + 0.5) * dx
        q = base[None, :, :] - depth[:, None, None] * inward[k]  # (layer, particle, 2)
        keep = np.ones(q.shape[:2], dtype=bool)
        # where the boundary turns away from the fluid, stay on this segment's side of the
        # bisector at either end
        if k > 0:
            keep &= (q - p[k]) @ (t[k - 1] + t[k]) >= 0.0
        if k < t.shape[0] - 1:
            keep &= (q - p[k + 1]) @ (t[k] + t[k + 1]) <= 0.0
        rows = np.broadcast_to(np.arange(n), keep.shape)[keep]
        wall_index = np.full(n, -1)
        wall_index[np.flatnonzero(keep[0])] = offset + np.arange(int(keep[0].sum()))
        layer = np.broadcast_to(np.arange(layers + 1)[:, None], keep.shape)[keep]
        pos.append(q[keep])
        kinds.append(np.where(layer == 0, WALL, DUMMY))
        owner.append(wall_index[rows])
        seg.append(np.full(rows.size, k))
        offset += rows.size
    # the corners at vertices that turn towards the fluid: segment k-1's frame carried on
    # past the vertex, up to segment k's start and as deep as its layers (a right-angled
    # corner gets the flat tank's square of dummies and its corner wall particle)
    fill_pos, fill_kind = [], []
    reach = (layers + 1) * dx
    for k in range(1, t.shape[0]):
        if t[k - 1, 0] * t[k, 1] - t[k - 1, 1] * t[k, 0] <= 0.0:  # turns away from the fluid
            continue
        a, b = np.meshgrid(np.arange(2 * layers + 2), np.arange(layers + 1), indexing="ij")
        q = (
            p[k]
            + np.outer((a.ravel() + 0.5) * dx, t[k - 1])
            - np.outer((b.ravel() + 0.5) * dx, inward[k - 1])
        )
        rel = q - p[k]
        inside = (rel @ t[k] < -1e-9 * dx) & (-(rel @ inward[k]) <= reach * (1 + 1e-9))
        wall = inside & (-(rel @ inward[k - 1]) < dx) & (-(rel @ inward[k]) < dx)
        fill_pos.append(q[inside])
        fill_kind.append(np.where(wall[inside], WALL, DUMMY))
    xz = np.concatenate(pos)
    kind = np.concatenate(kinds).astype(np.int8)
    link = np.concatenate(owner)
    segment = np.concatenate(seg)
    if fill_pos:
        fxz, fk = np.concatenate(fill_pos), np.concatenate(fill_kind).astype(np.int8)
        first = xz.shape[0]
        xz = np.concatenate([xz, fxz])
        kind = np.concatenate([kind, fk])
        segment = np.concatenate([segment, np.full(fk.size, -1)])
        walls = np.flatnonzero(kind == WALL)
        _, nearest = cKDTree(xz[walls]).query(fxz)
        fill_link = np.where(fk == WALL, first + np.arange(fk.size), walls[nearest])
        link = np.concatenate([link, fill_link])
    # where the layers of two segments converge (a flattening kink), a dummy nearer than
    # 0.6 dx to one of an earlier segment goes: walls and their own links stay as they are
    pairs = cKDTree(xz).query_pairs(0.6 * dx, output_type="ndarray")
    if pairs.size:
        late = np.where(pairs[:, 0] > pairs[:, 1], pairs[:, 0], pairs[:, 1])
        drop = np.unique(late[(kind[late] == DUMMY)])
        keep = np.ones(kind.size, dtype=bool)
        keep[drop] = False
        new_index = np.cumsum(keep) - 1
        xz, kind, segment = xz[keep], kind[keep], segment[keep]
        link = new_index[link[keep]]
    assert np.all(kind[link] == WALL)
    return xz[:, 0].copy(), xz[:, 1].copy(), kind, link.astype(np.int64), segment


def bed_elevation(profile: np.ndarray, x: np.ndarray) -> np.ndarray:
    """z of the piecewise-linear bed ``profile`` ([[x, z], ...], m) at ``x`` (m)."""
    profile = np.asarray(profile, dtype=float)
    return np.interp(x, profile[:, 0], profile[:, 1])


def level_up_to(profile: np.ndarray, x: float) -> bool:
    """Whether the piecewise-linear bed ``profile`` ([[x, z], ...], m) lies at z = 0 from
    its start to ``x`` (m): at every vertex up to x and at x itself."""
    profile = np.asarray(profile, dtype=float)
    under = np.concatenate(([x], profile[profile[:, 0] <= x + 1e-12, 0]))
    return bool(np.all(bed_elevation(profile, under) == 0.0))


def distance_to_polyline(vertices: np.ndarray, x: np.ndarray, z: np.ndarray) -> np.ndarray:
    """The shortest distance (m) from each point (x, z) to the polyline ``vertices``."""
    p = np.asarray(vertices, dtype=float)
    a, b = p[:-1], p[1:]
    ab = b - a
    px = np.column_stack((x, z))[:, None, :] - a[None, :, :]  # (point, segment, 2)
    s = np.clip((px * ab).sum(-1) / (ab * ab).sum(-1), 0.0, 1.0)
    d = px - s[..., None] * ab
    return np.sqrt((d * d).sum(-1)).min(axis=1)


def wall_normals(particles: Particles) -> tuple[np.ndarray, np.ndarray]:
    """Each wall particle's unit normal into the fluid, as the model takes it: the mean
    direction from its dummies to it (0 on particles with no dummy)."""
    pa = particles
    d = np.flatnonzero(pa.kind == DUMMY)
    nx = np.zeros(pa.n)
    nz = np.zeros(pa.n)
    np.add.at(nx, pa.link[d], pa.x[pa.link[d]] - pa.x[d])
    np.add.at(nz, pa.link[d], pa.z[pa.link[d]] - pa.z[d])
    norm = np.hypot(nx, nz)
    norm[norm == 0] = 1.0
    return nx / norm, nz / norm


def bed_flume(
    profile: np.ndarray,
    height: float,
    depth: float,
    dx: float,
    layers: int = 3,
    eta=None,
    join: float = 0.0,
) -> Particles:
    """A flume over the piecewise-linear bed ``profile`` ([[0, 0], ..., [L, z_L]], m), walls
    ``height`` tall at x = 0 (the piston paddle: its wall particles and their dummies are
    ``moving``) and x = L, still water up to z = ``depth`` (m).  The fluid is the dx
    lattice's cells whose centres lie above the bed line, so that its particles' volume is
    the wetted area to within a cell a column.  (Keeping only centres dx/2 or more above the
    line, as the flat bed's first row is, leaves voids up to dx deep over a slope: fluid
    there was taken for free surface, and still water over a 1:10 slope up to a level shelf
    ran at 0.32 m/s within 1.4 s at dx = 0.04, against 1.5e-4 m/s with every wet cell.)
    With ``eta`` (a function of x, m), the water left of ``join`` (m, a whole number of
    dx, over a level bed at z = 0) carries that wave (:func:`wave_columns`)."""
    profile = np.asarray(profile, dtype=float)
    length = float(profile[-1, 0])
    nl = _cells(length, dx, "flume length")
    vertices = np.vstack(([0.0, height], profile, [length, height]))
    wx, wz, wk, wl, segment = boundary_walls(vertices, dx, layers)
    fx, fz = fluid_block(0.0, nl * dx, 0.0, depth, dx)
    bed = bed_elevation(profile, fx)
    wet = fz > bed
    fx, fz, bed = fx[wet], fz[wet], bed[wet]
    # each column's lowest particle (below its top one) sits in the middle of what its cell and the dry part
    # of the cell below hold of water, from the bed to its cell's top: (h + dx/2)/2 above
    # the bed, h its centre's height above it (a lattice row over a level bed stays put;
    # left at h, up to dx over a gentle slope, the gap under a row's end let still water
    # over a 1:19.85 beach fall at 0.08 m/s in the first step at dx = 0.02)
    order = np.lexsort((fz, fx))
    starts = np.r_[True, np.diff(fx[order]) != 0]
    first = order[starts]
    last = order[np.r_[starts[1:], True]]
    first = first[first != last]  # a column of one particle keeps it at the surface's row
    fz[first] = bed[first] + 0.5 * (fz[first] - bed[first] + 0.5 * dx)
    if eta is not None:
        if not level_up_to(profile, join):
            raise ValueError(f"a wave placed on the bed needs it level at z = 0 up to {join:g} m")
        cx, cz = wave_columns(depth, _cells(join, dx, "the wave's reach") * dx, dx, eta)
        beyond = fx > join
        fx, fz = np.concatenate([cx, fx[beyond]]), np.concatenate([cz, fz[beyond]])
    return assemble_particles(fx, fz, wx, wz, wk, wl, segment == 0)


def stretched_half_layer(height, rest_depth, dx: float):
    """Half the layer of water above a free-surface particle whose column stretches, m.

    A column of particles dx^2 each, strained uniformly in the vertical from the rest
    lattice (a long wave's w is linear in z), holds a particle at ``height`` above the bed
    (m) with height dx / (2 d0 - dx) of water above it, d0 = ``rest_depth`` the
    still-water depth there (m): dx/2 at rest (height d0 - dx/2), 0.65 dx under the
    paper's crest, where the layers are 1.3 dx apart."""
    return height * dx / (2.0 * rest_depth - dx)
