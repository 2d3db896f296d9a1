"""A solitary wave runs up a plane beach (issue 13): the paper's paddle wave, then a slope.

The flume, wave and paddle are the solitary kind's (:mod:`isphflume.kinds.solitary`: the
same ``[flume]``, ``[wave]``, ``[measure]`` and ``[bed]`` tables, Goring's paddle for
Grimshaw's wave, the crest and gauge probe, figures 5-8); the bed must be a beach that
emerges from the water (the built-in case: ``bed.slope`` = 1/19.85, Synolakis' 1987
laboratory beach, from ``bed.toe`` = 5 m = 25 h, far enough for the wave to form).  Its own
probe (:class:`~isphflume.diagnostics.shoreline.ShorelineProbe`) follows the shoreline,
the most landward particle of the body of water, and its run-up R (m above the still
level) against Synolakis' non-breaking law R/h = 2.831 sqrt(cot beta) eps^(5/4); figure
``runup.png``; sweep columns R/h measured and by the law.  Units: m, s.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..bathymetry import bed_profile
from . import register
from .base import Probes
from .solitary import SOLITARY_COLUMNS, Solitary, _channel

if TYPE_CHECKING:
    from ..config import Case
    from ..model import Flume as FlumeModel
    from ..results import ResultRow

__all__ = ["RUNUP_COLUMNS", "Runup", "beach_slope"]

#: sweep.csv's columns of a run-up sweep (the solitary wave's, then the run-up's)
RUNUP_COLUMNS = (
    *SOLITARY_COLUMNS[:2],
    "epsilon",
    "beach_slope",
    "flume_runup_over_h",
    "synolakis_runup_over_h",
    "t_runup_max_s",
    *SOLITARY_COLUMNS[2:],
)


def beach_slope(case: Case) -> float:
    """The beach's slope (rise over run) where the still water meets it: of the bed
    profile's segment that crosses flume.depth."""
    length, _ = _channel(case)
    p = bed_profile(case.bed, length)
    k = int(np.searchsorted(p[:, 1], case.flume.depth))  # the segment that crosses it
    k = min(max(k, 1), p.shape[0] - 1)
    return float((p[k, 1] - p[k - 1, 1]) / (p[k, 0] - p[k - 1, 0]))


class Runup(Solitary):
    name = "runup"
    description = "a piston-generated solitary wave running up a plane beach, against Synolakis"
    sweep_columns = RUNUP_COLUMNS
    print_columns = (
        "status", "epsilon", "flume_runup_over_h", "synolakis_runup_over_h", "wall_seconds",
    )  # fmt: skip

    def check(self, case: Case) -> None:
        super().check(case)
        length, _ = _channel(case)
        top = float(bed_profile(case.bed, length)[-1, 1])
        if case.bed.flat or top <= case.flume.depth + case.resolution.dx:
            raise ValueError(
                "a runup case needs a beach that emerges from the water: bed.slope > 0 (or a"
                f" bed.profile) rising above flume.depth = {case.flume.depth:g} m by the"
                f" channel's end (it reaches {top:g} m)"
            )

    def probe(self, case: Case, flume: FlumeModel):
        from ..diagnostics.shoreline import (
            ShorelineProbe,
            synolakis_breaking_limit,
            synolakis_runup,
        )

        probes = super().probe(case, flume).probes
        length, _ = _channel(case)
        slope = beach_slope(case)
        law = synolakis_runup(case.wave.epsilon, slope)
        shore = ShorelineProbe(
            case, flume, bed_profile(case.bed, length), case.flume.depth, law,
            breaking_limit=synolakis_breaking_limit(slope),
        )  # fmt: skip
        return Probes(case, flume, **probes, shoreline=shore)

    def figures(self, case, flume, summary: dict[str, Any], folder: Path) -> list[Path]:
        from ..plots.flume import runup_figure

        out = super().figures(case, flume, summary, folder)
        path = runup_figure(summary, case.flume.depth, case.fluid.gravity, folder / "runup.png")
        return [*out, path] if path is not None else out

    # ------------------------------------------------------------------ sweeps
    def sweep_row(self, summary: dict[str, Any], case: Case, completed: bool) -> dict[str, Any]:
        from ..diagnostics.shoreline import synolakis_runup

        row = super().sweep_row(summary, case, completed)
        shore = (summary or {}).get("shoreline") or {}
        slope = beach_slope(case)
        row.update(
            beach_slope=slope,
            flume_runup_over_h=shore.get("runup_max_over_h", math.nan) if completed else math.nan,
            synolakis_runup_over_h=synolakis_runup(case.wave.epsilon, slope),
            t_runup_max_s=shore.get("t_runup_max", math.nan) if completed else math.nan,
        )
        return row

    def sweep_figures(self, specs, rows, folder: Path) -> list[Path]:
        from ..plots.flume import runup_sweep_figure

        out = super().sweep_figures(specs, rows, folder)
        path = runup_sweep_figure(rows, folder / "runup_vs_epsilon.png")
        return [*out, path] if path is not None else out

    # ------------------------------------------------------------------ a finished run
    def results_rows(self, summary: dict[str, Any]) -> list[ResultRow]:
        """The maximum run-up R/h against Synolakis' law, then the solitary wave's rows."""
        from ..results import ResultRow

        shore = summary.get("shoreline") or {}
        law, name = shore.get("runup_max_over_h_law"), "Synolakis (1987), non-breaking"
        if shore.get("breaks") and law is not None:
            # no error against a law for waves that do not break: its value, and why not
            name = (
                f"Synolakis (1987), non-breaking, {law:.3g}: not for this wave (H/h above"
                f" his limit {shore['breaking_limit']:.3f}, it breaks)"
            )
            law = None
        rows = [ResultRow("maximum run-up R/h", shore.get("runup_max_over_h"), law, "-", name)]
        return [*rows, *super().results_rows(summary)]

    def report(self, folder: Path, summary: dict[str, Any], html) -> str:
        shore = summary.get("shoreline") or {}
        part = ""
        if shore.get("runup_max") is not None:
            part = (
                "<h3>Run-up on the beach</h3>"
                + html.table(
                    ["quantity", "unit", "flume", "Synolakis (1987)"],
                    [
                        (
                            "maximum run-up R",
                            "m",
                            shore.get("runup_max"),
                            shore.get("runup_max_law"),
                        ),
                        (
                            "R/h",
                            "-",
                            shore.get("runup_max_over_h"),
                            shore.get("runup_max_over_h_law"),
                        ),
                        ("time of the maximum", "s", shore.get("t_runup_max"), None),
                    ],
                    text_cols=2,
                )  # fmt: skip
                + "<p>The law is for waves that do not break"
                + (
                    f": this one does (H/h above Synolakis' limit {shore['breaking_limit']:.3f})."
                    if shore.get("breaks")
                    else "."
                )
                + "</p>"
            )
        return part + super().report(folder, summary, html)

    report_keys = ("shoreline",)


register(Runup())
