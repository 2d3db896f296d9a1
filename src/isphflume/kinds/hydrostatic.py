"""Still water in a closed tank: the pressure must be rho g (h - z) and nothing may move.

Settings: ``[tank]`` (length, height, water_depth, m).  Measured at the end of the run:
``pressure_error_rel``, the L2 norm of p - rho g (h - z) over the fluid relative to that
of rho g (h - z); over the run, the force on the end wall (``end_wall``, which still
water holds at rho g h^2 / 2 per unit width) and the water's top on it.  Figures: ``pressure_depth.png`` and ``particles.png``.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from pydantic import Field

from ..settings import Section
from . import register
from .base import Kind, Probe, Probes

if TYPE_CHECKING:
    from ..config import Case
    from ..model import Flume
    from ..results import ResultRow

__all__ = ["Hydrostatic", "Tank", "check_tank", "hydrostatic_error"]


class Tank(Section):
    """A closed rectangular tank, its left wall at x = 0, the bed at z = 0 (hydrostatic and
    dam-break cases)."""

    length: float = Field(1.0, gt=0, description="inner length, m")
    height: float = Field(1.0, gt=0, description="wall height, m")
    water_depth: float = Field(0.5, gt=0, description="still water depth (hydrostatic), m")


def check_tank(case: Case, depth: float) -> None:
    """A tank holds water ``depth`` (m) deeper than one dx and is two supports each way."""
    t, dx = case.tank, case.resolution.dx
    support = 2.0 * case.h
    if dx >= depth:
        raise ValueError(f"resolution.dx = {dx} must be smaller than the water depth ({depth} m)")
    if t.length < 2 * support or t.height < 2 * support:
        raise ValueError(
            f"tank ({t.length} x {t.height} m) must be at least two kernel supports"
            f" (2 x {support:.4g} m) in each direction"
        )


def tank_domain(case: Case) -> tuple[float, float, float, float]:
    """The box a tank's fluid stays in: x in [0, L], z in [0, 10 x the wall height], m."""
    return 0.0, case.tank.length, 0.0, 10.0 * case.tank.height


def hydrostatic_error(flume: Flume, case: Case) -> float:
    """L2 norm of p - rho g (h - z) over fluid particles / L2 norm of rho g (h - z)."""
    pa = flume.particles
    f = flume.fluid
    exact = case.fluid.density * case.fluid.gravity * (case.tank.water_depth - pa.z[f])
    return float(np.linalg.norm(pa.p[f] - exact) / np.linalg.norm(exact))


class HydrostaticProbe(Probe):
    """Nothing over time; the pressure error at the end."""

    def summary(self) -> dict[str, Any]:
        return {"pressure_error_rel": hydrostatic_error(self.flume, self.case)}


class Hydrostatic(Kind):
    name = "hydrostatic"
    description = "still water in a closed tank against p = rho g (h - z)"
    sections = {"tank": Tank}
    sweep_columns = (
        "status", "reason", "n_particles", "steps", "pressure_error_rel", "max_speed",
        "wall_seconds",
    )  # fmt: skip
    report_keys = ("pressure_error_rel",)

    def check(self, case: Case) -> None:
        t = case.tank
        check_tank(case, t.water_depth)
        if t.water_depth > t.height:
            raise ValueError(
                f"tank.water_depth = {t.water_depth} is above tank.height = {t.height}"
            )

    def lattice_lengths(self, case: Case) -> dict[str, float]:
        t = case.tank
        return {"tank.length": t.length, "tank.height": t.height, "tank.water_depth": t.water_depth}

    def particles(self, case: Case):
        from ..geometry import hydrostatic_tank

        t, r = case.tank, case.resolution
        return hydrostatic_tank(t.length, t.height, t.water_depth, r.dx, r.dummy_layers)

    def domain(self, case: Case) -> tuple[float, float, float, float]:
        return tank_domain(case)

    def probe(self, case: Case, flume: Flume) -> Probe:
        from ..diagnostics.wall import EndWallProbe

        wall = EndWallProbe(case, flume, case.tank.length, 0.0, case.tank.water_depth)
        return Probes(case, flume, tank=HydrostaticProbe(case, flume), end_wall=wall)

    def figures(self, case, flume, summary: dict[str, Any], folder: Path) -> list[Path]:
        from ..plots.flume import hydrostatic_figure

        return hydrostatic_figure(case, flume, summary, folder)

    def report(self, folder: Path, summary: dict[str, Any], html) -> str:
        return html.scalar_rows(
            summary, {"pressure_error_rel": "hydrostatic pressure error (relative L2)"}
        )

    def results_rows(self, summary: dict[str, Any]) -> list[ResultRow]:
        """The pressure error against rho g (h - z) and the largest speed (m/s, 0 in
        still water)."""
        from ..results import ResultRow

        return [
            ResultRow("pressure error, relative L2", summary.get("pressure_error_rel"), None,
                      "-", "rho g (h - z)"),
            ResultRow("largest speed", summary.get("max_speed"), 0.0, "m/s", "still water: 0"),
        ]  # fmt: skip

    def surface_depth(self, case: Case) -> float:
        """The still water's depth, tank.water_depth, m."""
        return case.tank.water_depth


register(Hydrostatic())
