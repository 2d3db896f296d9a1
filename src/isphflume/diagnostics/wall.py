"""A flume's vertical end wall: the horizontal force the water puts on it and the water's
run-up on it, from particle arrays (numpy only; SI units).

The end wall is the column of wall particles dx/2 behind the wall's face at x = x_wall,
each standing for a face dx tall; those below the bed at the wall (the corner) stand for
the bed.  Its force per unit width is the integral of the wall pressure over the face,
F = sum p_i dx (N/m, positive towards the wall): the midpoint rule, exact for a linear
pressure, so still water of depth d gives rho g d^2 / 2 when the wall particles carry
rho g (d - z).  The run-up is the top of the water against the wall: the highest fluid
particle within 2 dx of the face that is still joined to the water below (no gap over
2 dx on the way up, so a lone splash is not the run-up), plus dx/2 (the surface lies
dx/2 above the top particle's centre, as the PPE's free-surface condition puts it).  A
strip and a gap of 1.5 dx broke the climbing sheet of the paper's wave at dx = 0.02 (its
top read up to 0.17 m too low over 0.25 s around the peak); 2 dx held it, sample for sample the same
elsewhere.
"""

from __future__ import annotations

import numpy as np

from ..kinds.base import Probe
from ..particles import FLUID, WALL

__all__ = ["EndWallProbe", "end_wall_particles", "peak", "wall_force", "wall_top"]


def peak(t: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """(t, y) of the peak of a sampled history: the parabola through the largest sample
    and its two neighbours, for samples equally spaced in t (the largest sample itself at
    either end, on unequal spacing, or where the three do not make a peak).  A diagnostics interval of 0.05 s reads the paper's run-up on the wall 0.5 %
    below the parabola's peak."""
    j = int(np.argmax(y))
    if 0 < j < y.size - 1:
        y0, y1, y2 = y[j - 1], y[j], y[j + 1]
        curvature = y0 - 2.0 * y1 + y2
        h0, h1 = t[j] - t[j - 1], t[j + 1] - t[j]
        if curvature < 0.0 and abs(h0 - h1) <= 1e-9 * max(h0, h1):
            shift = 0.5 * (y0 - y2) / curvature  # in samples, within (-1/2, 1/2)
            return float(t[j] + shift * h0), float(y1 - 0.25 * (y0 - y2) * shift)
    return float(t[j]), float(y[j])


def end_wall_particles(
    x: np.ndarray, z: np.ndarray, kind: np.ndarray, x_wall: float, z_bed: float, dx: float
) -> np.ndarray:
    """Indices of the end wall's particles: WALL particles dx/2 behind the face at
    ``x_wall`` (m) and above the bed at the wall, ``z_bed`` (m)."""
    column = (kind == WALL) & (np.abs(x - (x_wall + 0.5 * dx)) < 0.25 * dx) & (z > z_bed)
    return np.flatnonzero(column)


def wall_force(p: np.ndarray, wall: np.ndarray, dx: float) -> float:
    """Horizontal force of the water on the wall per unit width, N/m: sum p_i dx over
    the wall's particles ``wall`` (indices), p in Pa."""
    return float(np.sum(p[wall]) * dx)


def wall_top(
    x: np.ndarray, z: np.ndarray, kind: np.ndarray, x_wall: float, z_bed: float, dx: float
) -> float:
    """Height (m, z upward) of the water's top against the wall at ``x_wall``: the top of
    the fluid column within 2 dx of the face that is joined to the bed at ``z_bed``;
    ``z_bed`` itself when no fluid touches the wall."""
    near = (kind == FLUID) & (x > x_wall - 2.0 * dx) & (x <= x_wall)
    zs = np.sort(z[near])
    if zs.size == 0 or zs[0] - z_bed > 2.0 * dx:
        return float(z_bed)
    gaps = np.flatnonzero(np.diff(zs) > 2.0 * dx)
    top = zs[gaps[0]] if gaps.size else zs[-1]
    return float(top + 0.5 * dx)


class EndWallProbe(Probe):
    """The force on a vertical end wall and the run-up on it, every diagnostics interval.

    ``x_wall``: the wall's face (m); ``z_bed``: the bed at the wall (m); ``still_level``:
    the still water's height there (m, z upward; the run-up is measured above it).  Its
    summary, ``end_wall``: the force history (N/m) and its peak with its time, the still
    water's force rho g d^2 / 2 (d = still_level - z_bed, N/m), the run-up history
    (top of the water on the wall less the still level, m) and its peak with its time
    (``*_max``: the largest sample; ``*_peak``: :func:`peak` between the samples),
    and ``theory`` (what theory says of them, e.g. the run-up of a solitary wave) as given.
    """

    def __init__(
        self,
        case,
        flume,
        x_wall: float,
        z_bed: float,
        still_level: float,
        theory: dict | None = None,
    ) -> None:
        super().__init__(case, flume)
        self.theory = dict(theory or {})
        self.x_wall, self.z_bed, self.still_level = x_wall, z_bed, still_level
        self.dx = case.resolution.dx
        pa = flume.particles
        self.wall = end_wall_particles(pa.x, pa.z, pa.kind, x_wall, z_bed, self.dx)
        self.rows: list[list[float]] = []  # t, force, top

    def sample(self) -> None:
        """One row: t, force, top; from the first step on (the step solves the pressure)."""
        if self.flume.steps == 0:
            return
        pa = self.flume.particles
        force = wall_force(pa.p, self.wall, self.dx)
        top = wall_top(pa.x, pa.z, pa.kind, self.x_wall, self.z_bed, self.dx)
        self.rows.append([self.flume.time, force, top])

    def state(self) -> dict:
        return {"rows": self.rows}

    def restore(self, state: dict) -> None:
        self.rows = state["rows"]

    def summary(self) -> dict:
        rho, g = self.case.fluid.density, self.case.fluid.gravity
        d = max(self.still_level - self.z_bed, 0.0)
        wall: dict = {
            "x_wall": self.x_wall,
            "still_level": self.still_level,
            "force_still": 0.5 * rho * g * d * d,
            "force": [[t, f] for t, f, _ in self.rows],
            "runup": [[t, top - self.still_level] for t, _, top in self.rows],
        }
        if self.rows:
            rows = np.asarray(self.rows, dtype=float)
            i, j = int(np.argmax(rows[:, 1])), int(np.argmax(rows[:, 2]))
            t_force, force = peak(rows[:, 0], rows[:, 1])
            t_runup, top = peak(rows[:, 0], rows[:, 2])
            wall.update(
                force_max=float(rows[i, 1]),
                t_force_max=float(rows[i, 0]),
                runup_max=float(rows[j, 2] - self.still_level),
                t_runup_max=float(rows[j, 0]),
                # between the samples: the parabola through the peak's three
                force_peak=force,
                t_force_peak=t_force,
                runup_peak=top - self.still_level,
                t_runup_peak=t_runup,
            )
        wall.update(self.theory)
        return {"end_wall": wall}
