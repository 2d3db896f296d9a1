"""A water column collapses in a closed tank (Martin & Moyce 1952; Ritter or Stoker).

Settings: ``[tank]`` (length, height, m) and ``[dambreak]`` (column width a and height H,
the downstream wet-bed depth, m).  Sampled on the diagnostics schedule: the surge front
(:func:`surge_front`) and the column height at the back wall (:func:`column_height`).
Summary: both series, the theory's front (Ritter's dry bed, Stoker's wet bed) and the
front speed over the run's second half against Ritter's 2 sqrt(g H); the surge's force on
the far wall and its run-up there (``end_wall``).  Figures:
``front.png``, ``column.png``, ``particles.png``; netCDF: ``front.nc``; at the end of a
run, the front and its late speed against the theory's.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from pydantic import Field

from ..settings import Section
from . import register
from .base import Kind, Probe, Probes
from .hydrostatic import Tank, check_tank, tank_domain

if TYPE_CHECKING:
    import xarray as xr

    from ..config import Case
    from ..model import Flume
    from ..results import ResultRow

__all__ = ["DamBreak", "DamBreakSettings", "column_height", "surge_front"]


class DamBreakSettings(Section):
    """The water column at the left wall, released at t = 0 (Ritter / Stoker)."""

    column_width: float = Field(0.5, gt=0, description="width a of the water column, m")
    column_height: float = Field(1.0, gt=0, description="height H of the water column, m")
    downstream_depth: float = Field(0.0, ge=0, description="wet-bed depth downstream, m")


def surge_front(flume: Flume, case: Case) -> float:
    """x of the dam-break surge front, m: the farthest fluid particle that still has
    at least 3 fluid neighbours within 2 dx (a lone droplet is not the front)."""
    pa = flume.particles
    f = np.flatnonzero(flume.fluid)
    order = f[np.argsort(pa.x[f])[::-1]]
    dx = case.resolution.dx
    if case.dambreak.downstream_depth > 0:
        # wet bed: the bore is where the surface first rises clearly above the still bed
        h0 = case.dambreak.downstream_depth
        from ..theory.dambreak import stoker_state

        hm, _, _ = stoker_state(case.dambreak.column_height, h0, case.fluid.gravity)
        level = h0 + 0.5 * (hm - h0)
        bins = np.arange(0.0, case.tank.length + dx, 2 * dx)
        idx = np.clip(np.digitize(pa.x[f], bins) - 1, 0, bins.size - 2)
        top = np.zeros(bins.size - 1)
        np.maximum.at(top, idx, pa.z[f] + 0.5 * dx)
        above = np.flatnonzero(top > level)
        return float(bins[above[-1] + 1]) if above.size else 0.0
    from scipy.spatial import cKDTree

    # the 200 farthest particles, in order, and how many fluid particles lie within
    # 2 dx of each (itself included)
    lead = order[:200]
    tree = cKDTree(np.column_stack((pa.x[f], pa.z[f])))
    counts = tree.query_ball_point(  # strictly within 2 dx
        np.column_stack((pa.x[lead], pa.z[lead])), np.nextafter(2.0 * dx, 0.0), return_length=True
    )
    front = np.flatnonzero(np.asarray(counts) >= 4)  # itself + 3
    return float(pa.x[lead[front[0]]]) if front.size else float(pa.x[order[0]])


def column_height(flume: Flume, case: Case) -> float:
    """Height of the water column at the back wall (x < 2 dx), m."""
    pa = flume.particles
    dx = case.resolution.dx
    m = flume.fluid & (pa.x < 2.0 * dx)
    return float(pa.z[m].max() + 0.5 * dx) if m.any() else 0.0


class DamBreakProbe(Probe):
    """The surge front and the back-wall column height on the diagnostics schedule."""

    def __init__(self, case: Case, flume: Flume) -> None:
        super().__init__(case, flume)
        self.t: list[float] = []
        self.front: list[float] = []
        self.column: list[float] = []

    def sample(self) -> None:
        self.t.append(self.flume.time)
        self.front.append(surge_front(self.flume, self.case))
        self.column.append(column_height(self.flume, self.case))

    def state(self) -> dict[str, Any]:
        return {"t": self.t, "front": self.front, "column": self.column}

    def restore(self, state: dict[str, Any]) -> None:
        self.t, self.front, self.column = state["t"], state["front"], state["column"]

    def summary(self) -> dict[str, Any]:
        from ..theory.dambreak import ritter_front, stoker_front

        d, g = self.case.dambreak, self.case.fluid.gravity
        t = np.asarray(self.t)
        front = np.asarray(self.front)
        out: dict[str, Any] = {
            "front": [[float(a), float(b)] for a, b in zip(t, front, strict=True)],
            "column_height": [[float(a), float(b)] for a, b in zip(t, self.column, strict=True)],
        }
        if d.downstream_depth > 0:
            theory = d.column_width + stoker_front(t, d.column_height, d.downstream_depth, g)
            out["theory"] = "Stoker (1957)"
        else:
            theory = d.column_width + ritter_front(t, d.column_height, g)
            out["theory"] = "Ritter (1892)"
        late = t > 0.5 * t[-1] if t.size > 2 else np.ones_like(t, dtype=bool)
        if late.sum() >= 2:
            speed = float(np.polyfit(t[late], front[late], 1)[0])
            out["front_speed"] = speed
            out["front_speed_over_ritter"] = speed / (2.0 * np.sqrt(g * d.column_height))
        out["front_theory"] = [[float(a), float(b)] for a, b in zip(t, theory, strict=True)]
        return out


class DamBreak(Kind):
    name = "dambreak"
    description = "a water column collapsing in a closed tank, against Ritter or Stoker"
    sections = {"tank": Tank, "dambreak": DamBreakSettings}
    sweep_columns = (
        "status", "reason", "n_particles", "steps", "front_speed", "front_speed_over_ritter",
        "max_speed", "wall_seconds",
    )  # fmt: skip
    report_keys = ("front_speed", "front_speed_over_ritter")
    records = ("front",)

    def check(self, case: Case) -> None:
        t, d, dx = case.tank, case.dambreak, case.resolution.dx
        check_tank(case, d.column_height)
        if d.column_width >= t.length:
            raise ValueError(
                f"dambreak.column_width = {d.column_width} must be less than"
                f" tank.length = {t.length}"
            )
        if d.column_height > t.height:
            raise ValueError(
                f"dambreak.column_height = {d.column_height} is above tank.height = {t.height}"
            )
        if d.downstream_depth >= d.column_height:
            raise ValueError(
                f"dambreak.downstream_depth = {d.downstream_depth} must be below"
                f" dambreak.column_height = {d.column_height}"
            )
        if 0 < d.downstream_depth < dx:
            raise ValueError(
                f"dambreak.downstream_depth = {d.downstream_depth} is thinner than one"
                f" particle (resolution.dx = {dx}); use 0 (dry bed) or >= dx"
            )

    def lattice_lengths(self, case: Case) -> dict[str, float]:
        t, d = case.tank, case.dambreak
        return {
            "tank.length": t.length,
            "tank.height": t.height,
            "dambreak.column_width": d.column_width,
            "dambreak.column_height": d.column_height,
        }

    def particles(self, case: Case):
        from ..geometry import dambreak_tank

        t, d, r = case.tank, case.dambreak, case.resolution
        return dambreak_tank(
            t.length, t.height, d.column_width, d.column_height, d.downstream_depth, r.dx,
            r.dummy_layers,
        )  # fmt: skip

    def domain(self, case: Case) -> tuple[float, float, float, float]:
        return tank_domain(case)

    def probe(self, case: Case, flume: Flume) -> Probe:
        from ..diagnostics.wall import EndWallProbe

        d = case.dambreak
        wall = EndWallProbe(case, flume, case.tank.length, 0.0, d.downstream_depth)
        return Probes(case, flume, surge=DamBreakProbe(case, flume), end_wall=wall)

    def figures(self, case, flume, summary: dict[str, Any], folder: Path) -> list[Path]:
        from ..plots.flume import dambreak_figures

        return dambreak_figures(case, flume, summary, folder)

    def report(self, folder: Path, summary: dict[str, Any], html) -> str:
        return html.scalar_rows(
            summary,
            {
                "front_speed": "surge-front speed (m/s)",
                "front_speed_over_ritter": "front speed / Ritter's 2 sqrt(g H)",
            },
        )

    def results_rows(self, summary: dict[str, Any]) -> list[ResultRow]:
        """The surge front at the end time against the theory's (Ritter on a dry bed,
        Stoker on a wet one), m, and the late front speed against Ritter's 2 sqrt(g H),
        m/s."""
        from ..results import ResultRow

        front = summary.get("front") or []
        theory = summary.get("front_theory") or []
        name = summary.get("theory") or "theory"
        rows = []
        if front and theory:
            t, x = front[-1]
            rows.append(ResultRow(f"surge front at t = {t:.3g} s", x, theory[-1][1], "m", name))
        if summary.get("front_speed") is not None:
            ratio = summary.get("front_speed_over_ritter")
            ritter = summary["front_speed"] / ratio if ratio else None
            rows.append(ResultRow("late front speed", summary["front_speed"], ritter, "m/s",
                                  "Ritter (1892), 2 sqrt(g H)"))  # fmt: skip
        return rows

    def netcdf_datasets(
        self, case: Case, folder: Path, summary: dict[str, Any], attrs: dict[str, Any]
    ) -> dict[str, xr.Dataset | None]:
        """``front``: the surge front x (m) beside the theory's and the column height at
        the back wall (m) over time (s)."""
        return {"front": _front_dataset(summary, attrs)}


def _front_dataset(summary: dict[str, Any], attrs: dict[str, Any]) -> xr.Dataset | None:
    """front.nc: ``front``, ``front_theory`` and ``column_height`` (m) against time (s), from
    ``summary.json``'s series; None when the run sampled none."""
    import xarray as xr

    from ..output.netcdf import TIME_ATTRS, variable

    front = np.asarray(summary.get("front") or [], dtype=float)
    if front.ndim != 2 or front.shape[0] == 0:
        return None
    t = front[:, 0]
    data = {"front": variable(("time",), front[:, 1], "m", "surge front position x")}
    theory = np.asarray(summary.get("front_theory") or [], dtype=float)
    if theory.shape == front.shape:
        data["front_theory"] = variable(("time",), theory[:, 1], "m",
                                        f"surge front position, {summary.get('theory', 'theory')}")  # fmt: skip
    column = np.asarray(summary.get("column_height") or [], dtype=float)
    if column.shape == front.shape:
        data["column_height"] = variable(("time",), column[:, 1], "m",
                                         "water column height at the back wall")  # fmt: skip
    return xr.Dataset(data, coords={"time": ("time", t, TIME_ATTRS)}, attrs=attrs)


register(DamBreak())
