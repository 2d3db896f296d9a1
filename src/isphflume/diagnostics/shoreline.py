"""The shoreline on a beach: where the water's edge is, and how high it runs up.

The shoreline is the most landward (largest x) fluid particle of the body of water: the
largest set of fluid particles joined by gaps of less than 2 dx (the end wall's run-up
takes the same 2 dx, :mod:`isphflume.diagnostics.wall`), so that a lone splash or a drop
ahead of the tongue is not the shoreline.  Its elevation is the bed's under it.  The
run-up R(t) is that elevation's rise from the still water's shoreline (the same reading at
t = 0), so that the lattice's offset of the first particle from the still shoreline
(up to dx along the beach) cancels; the maximum run-up R is its largest value (m,
vertical, above the still level).  Synolakis' (1987) law for a solitary wave that does
not break on a plane beach of angle beta: R/h = 2.831 sqrt(cot beta) eps^(5/4).
Units: m, s.
"""

from __future__ import annotations

import math

import numpy as np

from ..kinds.base import Probe
from ..particles import FLUID

__all__ = [
    "ShorelineProbe",
    "body_of_water",
    "shoreline_index",
    "synolakis_breaking_limit",
    "synolakis_runup",
]

#: fluid particles nearer than this many dx are joined (one body of water)
JOIN = 2.0
#: Synolakis (1987), the non-breaking run-up of a solitary wave on a plane beach
SYNOLAKIS = "Synolakis (1987): R/h = 2.831 sqrt(cot beta) eps^(5/4), non-breaking"


def synolakis_runup(epsilon: float, slope: float) -> float:
    """R/h of Synolakis' (1987) law for a wave H/h = ``epsilon`` on a beach of rise over
    run ``slope`` (cot beta = 1/slope); for waves that do not break."""
    return 2.831 * math.sqrt(1.0 / slope) * epsilon**1.25


def synolakis_breaking_limit(slope: float) -> float:
    """The largest H/h for which Synolakis' (1987) non-breaking run-up law is valid on
    a beach of rise over run ``slope``, by his asymptotic theory: 0.818 (cot
    beta)^(-10/9) (0.030 on his 1:19.85 beach; in his laboratory waves broke on the
    run-up from about 0.045).  The law is not meant for a larger wave."""
    return 0.818 * (1.0 / slope) ** (-10.0 / 9.0)


def body_of_water(x: np.ndarray, z: np.ndarray, dx: float) -> np.ndarray:
    """Boolean mask of the body of water among the points (x, z) (m): the largest set
    joined by gaps under JOIN dx."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    n = x.size
    if n == 0:
        return np.zeros(0, dtype=bool)
    pairs = cKDTree(np.column_stack((x, z))).query_pairs(JOIN * dx, output_type="ndarray")
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    _, labels = connected_components(graph, directed=False)
    return labels == np.argmax(np.bincount(labels))


def shoreline_index(x: np.ndarray, z: np.ndarray, kind: np.ndarray, dx: float) -> int:
    """The index of the shoreline particle: the most landward (largest x) fluid particle
    of the body of water (:func:`body_of_water`); -1 without fluid."""
    fluid = np.flatnonzero(kind == FLUID)
    if fluid.size == 0:
        return -1
    body = fluid[body_of_water(x[fluid], z[fluid], dx)]
    return int(body[np.argmax(x[body])])


class ShorelineProbe(Probe):
    """The shoreline's position and run-up every diagnostics interval (from t = 0).

    ``profile``: the bed's vertices [[x, z], ...] (m); ``still_level``: the still water's
    z (m); ``law``: R/h of the run-up law beside the measurement (or None).  Summary,
    ``shoreline``: the history [[t, x_shore, R], ...] (s, m, m), the still shoreline's
    particle x and bed elevation, the maximum run-up R and R/h with its time and the law;
    with ``breaking_limit`` (the largest H/h the law holds for), that limit and whether
    the case's wave exceeds it (``breaks``).
    """

    def __init__(
        self,
        case,
        flume,
        profile,
        still_level: float,
        law: float | None,
        breaking_limit: float | None = None,
    ) -> None:
        super().__init__(case, flume)
        self.profile = np.asarray(profile, dtype=float)
        self.level, self.law, self.breaking_limit = still_level, law, breaking_limit
        self.dx = case.resolution.dx
        self.rows: list[list[float]] = []  # t, x, bed elevation there

    def sample(self) -> None:
        pa = self.flume.particles
        i = shoreline_index(pa.x, pa.z, pa.kind, self.dx)
        if i < 0:
            return
        x = float(pa.x[i])
        z = float(np.interp(x, self.profile[:, 0], self.profile[:, 1]))
        self.rows.append([self.flume.time, x, z])

    def state(self) -> dict:
        return {"rows": self.rows}

    def restore(self, state: dict) -> None:
        self.rows = state["rows"]

    def summary(self) -> dict:
        h = self.case.flume.depth
        out: dict = {"still_level": self.level, "law": SYNOLAKIS, "runup_max_law": None}
        if self.law is not None:
            out["runup_max_over_h_law"] = self.law
            out["runup_max_law"] = self.law * h
        if self.breaking_limit is not None:
            # the law's own limit: beyond it the wave breaks and the law does not apply
            out["breaking_limit"] = self.breaking_limit
            out["breaks"] = bool(self.case.wave.epsilon > self.breaking_limit)
        if self.rows:
            rows = np.asarray(self.rows, dtype=float)
            rise = rows[:, 2] - rows[0, 2]
            j = int(np.argmax(rise))
            out.update(
                history=[[t, x, r] for (t, x, _), r in zip(self.rows, rise.tolist(), strict=True)],
                x_still=float(rows[0, 1]),
                elevation_still=float(rows[0, 2] - self.level),
                runup_max=float(rise[j]),
                runup_max_over_h=float(rise[j] / h),
                t_runup_max=float(rows[j, 0]),
                x_runup_max=float(rows[j, 1]),
            )
        return {"shoreline": out}
