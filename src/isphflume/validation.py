"""The validation matrix as a command: ``isphflume validate [--quick | --full] [--out DIR]``.

Each :class:`Study` is one run of a built-in case (with overrides); each of its
:class:`Check` rows reads one number from the run's ``summary.json``, sets it beside a
reference (exact, theory or experiment, cited), and passes when the error lies inside the
row's band.  :func:`run_suite` runs the studies one after the other with the Python API
and returns a :class:`SuiteResult`; :func:`markdown` lays it out (the measured value, the
reference and its source, the tolerance, pass or fail, the wall time of the run).

The bands are not hopes: each is the value this code measured at the commit that set it
(stated in the row as ``measured ...``), widened by a stated margin, so a row fails when
the flume's behaviour changes, for better or worse; a change for the better then moves
the band, with its evidence.

- :data:`QUICK` (CI, about a minute on 2 cores): the built-in cases at their coarse
  resolution: still tank (dx = 0.01 m, 1 s), dam break on a dry and a wet bed (dx = 0.02 m,
  0.6 s), the solitary wave (h = 0.2 m, eps = 0.3, dx = 0.02 m, 5 s).
- :data:`FULL` (the paper's resolution, tens of minutes): the solitary wave at dx = 0.008 m
  for 10 s and at h = 0.3 m, eps = 0.4; the dam breaks at dx = 0.01 m.  Its bands are the
  README's measurements (single runs at dx = 0.008 and 0.01 m) with the margins stated.
"""

from __future__ import annotations

import math
import platform
import subprocess
import time as _time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path
from typing import Any

import numpy as np

from .output.files import write_json_atomic

__all__ = [
    "FULL",
    "QUICK",
    "Check",
    "CheckResult",
    "Study",
    "SuiteResult",
    "markdown",
    "run_suite",
]

RITTER = "Ritter (1892): front speed 2 sqrt(g H)"
STOKER = "Stoker (1957): bore speed on a wet bed"
MARTIN_MOYCE = "Martin & Moyce (1952), fig. 3, n^2 = 2 (as digitised in PySPH)"
EXACT = "exact solitary wave (Clamond & Dutykh 2013 method; theory.solitary.EXACT_FROUDE)"
GRIMSHAW = "Grimshaw (1971) third order"
HYDROSTATIC = "hydrostatic p = rho g (h - z)"


@dataclass(frozen=True)
class Check:
    """One row: ``value(summary)`` -> (measured, reference) in ``unit``.

    ``compare``: ``"percent"`` (the error is 100 (measured - reference) / reference, %)
    or ``"difference"`` (measured - reference, in ``unit``); the row passes when
    ``lo <= error <= hi``.  ``basis``: where the band comes from (the measured value it
    was set from and the margin)."""

    quantity: str
    value: Callable[[dict[str, Any]], tuple[float, float]]
    unit: str
    citation: str
    compare: str
    lo: float
    hi: float
    basis: str = ""

    def error(self, measured: float, reference: float) -> float:
        """The error the band applies to (see the class docstring)."""
        if self.compare == "percent":
            return 100.0 * (measured - reference) / reference
        return measured - reference

    def tolerance(self) -> str:
        """The band as text, e.g. ``-4 .. -2 %``."""
        unit = "%" if self.compare == "percent" else ("" if self.unit == "-" else self.unit)
        lo = "-inf" if math.isinf(self.lo) else f"{self.lo:+.3g}"
        hi = "+inf" if math.isinf(self.hi) else f"{self.hi:+.3g}"
        return f"{lo} .. {hi} {unit}".strip()


@dataclass(frozen=True)
class Study:
    """One run of the suite: a built-in case with overrides, and its rows."""

    name: str
    case: str
    sets: tuple[str, ...]
    checks: tuple[Check, ...]
    description: str = ""


@dataclass(frozen=True)
class CheckResult:
    """A row's outcome: measured and reference (``unit``), error, pass, the run's wall s."""

    study: str
    check: Check
    measured: float | None
    reference: float | None
    error: float | None
    passed: bool
    wall_seconds: float | None
    note: str = ""


@dataclass
class SuiteResult:
    """What :func:`run_suite` did: its rows, level, folder, start time and wall seconds."""

    level: str
    folder: Path
    rows: list[CheckResult] = field(default_factory=list)
    started: str = ""
    wall_seconds: float = 0.0
    # the code's commit when the suite started (the tree may move on while it runs)
    commit: str = ""

    @property
    def passed(self) -> bool:
        """True when every row passed."""
        return bool(self.rows) and all(r.passed for r in self.rows)


# ----------------------------------------------------------------------------- readers


def _m(summary: dict[str, Any], *keys: str) -> float:
    node: Any = summary
    for key in keys:
        node = (node or {}).get(key) if isinstance(node, dict) else None
    return float(node) if isinstance(node, int | float) else math.nan


def _pressure(s):
    return 100.0 * _m(s, "pressure_error_rel"), 0.0


def _speed(s):
    return _m(s, "max_speed"), 0.0


def _speed_over_run(s):
    history = s.get("max_speed_history") or []
    speeds = [row[1] for row in history if isinstance(row, list | tuple) and len(row) > 1]
    return (max(speeds) if speeds else math.nan), 0.0


def _front_speed_ritter(s):
    return _m(s, "front_speed_over_ritter"), 1.0


def _front_martin_moyce(a: float, g: float = 9.81):
    """The front x/a at the end time against Martin & Moyce's at the same T."""

    def value(s):
        from isphflume.theory.dambreak import MARTIN_MOYCE_FRONT

        front = s.get("front") or []
        if not front:
            return math.nan, math.nan
        t, x = front[-1]
        big_t = t * math.sqrt(2.0 * g / a)
        data = MARTIN_MOYCE_FRONT
        if not data[0, 0] <= big_t <= data[-1, 0]:
            return x / a, math.nan
        return x / a, float(np.interp(big_t, data[:, 0], data[:, 1]))

    return value


def _front_stoker(s):
    """The late front speed against the theory's (Stoker on a wet bed), from the
    theoretical front track the run wrote beside its own."""
    theory = np.asarray(s.get("front_theory") or [], dtype=float)
    if theory.ndim != 2 or theory.shape[0] < 3:
        return math.nan, math.nan
    t = theory[:, 0]
    late = t > 0.5 * t[-1]
    speed = float(np.polyfit(t[late], theory[late, 1], 1)[0])
    return _m(s, "front_speed"), speed


def _celerity_exact(s):
    return _m(s, "measured", "celerity"), _m(s, "measured", "propagation", "celerity_exact")


def _celerity_grimshaw(s):
    return _m(s, "measured", "celerity"), _m(s, "theory", "celerity")


def _height_at(t: str):
    def value(s):
        return _m(s, "snapshots", t, "height"), _m(s, "theory", "height")

    return value


def _height_formed(s):
    return _m(s, "measured", "propagation", "height_at_formation"), _m(s, "theory", "height")


def _profile_at(t: str):
    def value(s):
        return _m(s, "snapshots", t, "profile_rms_error"), 0.0

    return value


def _u_error_exact_at(x: str):
    def value(s):
        return _m(s, "measured", "velocity_profile_error", x, "u_exact"), 0.0

    return value


def _volume(s):
    return _m(s, "budget", "volume_change_percent"), 0.0


# ----------------------------------------------------------------------------- suites

_COARSE = "measured at dx = 0.02 m, commit ae95325"

QUICK: tuple[Study, ...] = (
    Study(
        "still tank",
        "hydrostatic",
        ("output.vtk=false", "output.figures=false"),
        (
            Check(
                "pressure error, relative L2",
                _pressure,
                "%",
                HYDROSTATIC,
                "difference",
                0.0,
                0.05,
                "measured 0.0094 % (dx = 0.01 m, 1 s); band 5x",
            ),
            Check(
                "largest fluid speed",
                _speed,
                "m/s",
                "still water: 0",
                "difference",
                0.0,
                1e-4,
                "measured 2.6e-6 m/s; band 1e-4 m/s (0.05 % of sqrt(g h))",
            ),
        ),  # fmt: skip
        "0.6 x 0.5 m tank, 0.4 m of water, dx = 0.01 m, 1 s",
    ),
    Study(
        "dam break, dry bed",
        "dambreak",
        ("output.vtk=false", "output.figures=false"),
        (
            Check(
                "late front speed / Ritter",
                _front_speed_ritter,
                "-",
                RITTER,
                "difference",
                -0.35,
                -0.20,
                "measured 0.725 (dx = 0.02 m, eq15); band +-0.075",
            ),
            Check(
                "front x/a at t = 0.6 s against the experiment",
                _front_martin_moyce(0.5),
                "a",
                MARTIN_MOYCE,
                "difference",
                0.2,
                0.8,
                "measured +0.50 a ahead (T = 3.76); band +-0.3 a",
            ),
        ),  # fmt: skip
        "a = 0.5 m, H = 1 m column, 3 m tank, dx = 0.02 m, 0.6 s, sph.scheme = eq15",
    ),
    Study(
        "dam break, wet bed",
        "dambreak",
        ("dambreak.downstream_depth=0.1", "output.vtk=false", "output.figures=false"),
        (
            Check(
                "late bore speed",
                _front_stoker,
                "m/s",
                STOKER,
                "percent",
                2.5,
                12.5,
                "measured +7.7 % (dx = 0.02 m, eq15); band +-5 %",
            ),
        ),  # fmt: skip
        "as the dry bed, with 0.1 m of water downstream",
    ),
    Study(
        "solitary wave, coarse",
        "solitary",
        ("output.vtk=false", "output.figures=false"),
        (
            Check(
                "celerity",
                _celerity_exact,
                "m/s",
                EXACT,
                "percent",
                -1.46,
                0.54,
                "measured -0.46 % with the exact projection (-0.50 % with the approximate"
                " one; -0.73 % before the step-end divergence and the wet-wall surface"
                " test); band +-1 %",
            ),
            Check(
                "celerity",
                _celerity_grimshaw,
                "m/s",
                GRIMSHAW,
                "percent",
                -1.47,
                0.53,
                "measured -0.47 % with the exact projection (-0.51 % with the approximate"
                " one, -0.75 % before); band +-1 %",
            ),
            Check(
                "crest height at formation",
                _height_formed,
                "m",
                "target H",
                "percent",
                -2.86,
                0.14,
                "measured -1.36 % at 2.45 s with the exact projection (-1.11 % with the"
                " approximate one, -1.79 % before the step-end divergence); band +-1.5 %",
            ),
            Check(
                "crest height at t = 3 s",
                _height_at("3"),
                "m",
                "target H",
                "percent",
                -3.40,
                -0.40,
                "measured -1.90 % with the exact projection (-1.34 % with the approximate"
                " one, -2.33 % before the step-end divergence); band +-1.5 %",
            ),
            Check(
                "crest height at t = 5 s",
                _height_at("5"),
                "m",
                "target H",
                "percent",
                -4.24,
                -1.24,
                "measured -2.74 % with the exact projection, -1.4 % of H since formation"
                " (the approximate one: -1.62 %, -0.5 % of H since formation, its temporal"
                " error offsetting the spatial decay; -3.29 % before the step-end"
                " divergence, and before that the crest grew to +1.25 %); band +-1.5 %",
            ),
            Check(
                "profile RMS error at t = 3 s",
                _profile_at("3"),
                "H",
                GRIMSHAW + " profile",
                "difference",
                0.0,
                0.035,
                "measured 0.021 H with either projection (0.019 H before the step-end"
                " divergence, 0.026 H before the walls' rows and the corrected divergence);"
                " band 0.035 H",
            ),
            Check(
                "fluid volume change at 5 s",
                _volume,
                "%",
                "incompressible: 0",
                "difference",
                -0.5,
                0.5,
                "measured -0.036 % with the exact projection (-0.016 % with the approximate"
                " one, -0.002 % before the step-end divergence); band +-0.5 %",
            ),
        ),  # fmt: skip
        "h = 0.2 m, eps = 0.3, 10 m channel, dx = 0.02 m (10 particles over h), 5 s",
    ),
)

FULL: tuple[Study, ...] = (
    QUICK[0],
    Study(
        "still flume, 2 m x 0.2 m, dx = 0.008, 20 s",
        "hydrostatic",
        (
            "tank.length=2.0",
            "tank.water_depth=0.2",
            "tank.height=0.304",
            "resolution.dx=0.008",
            "time.end=20.0",
            "output.vtk=false",
            "output.figures=false",
        ),
        (
            Check(
                "largest fluid speed over the run",
                _speed_over_run,
                "m/s",
                "still water: 0",
                "difference",
                0.0,
                5e-3,
                "measured 0.02 mm/s over 20 s (validate --full at 637e9a7); band: issue 12's 5 mm/s",
            ),
        ),  # fmt: skip
        "the long still tank of validation/still_flume.py (6250 fluid particles)",
    ),
    Study(
        "dam break, dry bed, dx = 0.01",
        "dambreak",
        ("resolution.dx=0.01", "output.vtk=false"),
        (
            Check(
                "late front speed / Ritter",
                _front_speed_ritter,
                "-",
                RITTER,
                "difference",
                -0.32,
                -0.18,
                "README: 0.75 of Ritter (eq15, dx = 0.01 m); band +-0.07",
            ),
            Check(
                "front x/a at t = 0.6 s against the experiment",
                _front_martin_moyce(0.5),
                "a",
                MARTIN_MOYCE,
                "difference",
                0.0,
                0.7,
                "README: leads by 0.17-0.44 a",
            ),
        ),  # fmt: skip
        "the built-in dam break at dx = 0.01 m",
    ),
    Study(
        "dam break, wet bed, dx = 0.01",
        "dambreak",
        ("resolution.dx=0.01", "dambreak.downstream_depth=0.1", "output.vtk=false"),
        (
            Check(
                "late bore speed",
                _front_stoker,
                "m/s",
                STOKER,
                "percent",
                -6.0,
                14.0,
                "README: 1.04 of Stoker (eq15); band +-10 %",
            ),
        ),  # fmt: skip
        "0.1 m of water downstream, dx = 0.01 m",
    ),
    Study(
        "solitary wave, the paper's resolution",
        "solitary",
        ("resolution.dx=0.008", "time.end=10.0", "output.vtk=false"),
        (
            Check(
                "celerity",
                _celerity_exact,
                "m/s",
                EXACT,
                "percent",
                -0.75,
                0.25,
                "README: -0.25 % (dx = 0.008 m, 10 s; -0.37 % before the step-end"
                " divergence; -0.23 % with either projection at 524302e); band +-0.5 %",
            ),
            Check(
                "crest height at formation",
                _height_formed,
                "m",
                "target H",
                "percent",
                -2.07,
                -0.07,
                "README: -1.07 % (-1.27 % before the step-end divergence; -1.10 % with the"
                " exact projection, -0.92 % with the approximate one at 524302e); band +-1 %",
            ),
            Check(
                "crest height at t = 5 s",
                _height_at("5"),
                "m",
                "target H",
                "percent",
                -3.03,
                -0.03,
                "README: -1.53 % (-2.02 % before the step-end divergence; -1.60 % with the"
                " exact projection at 524302e, -1.07 % with the approximate one at d2662d7);"
                " band +-1.5 %",
            ),
            Check(
                "profile RMS error at t = 3 s",
                _profile_at("3"),
                "H",
                GRIMSHAW + " profile",
                "difference",
                0.0,
                0.015,
                "README: 0.0086 H (0.0080 H before the step-end divergence); band 0.015 H",
            ),
            Check(
                "profile RMS error at t = 5 s",
                _profile_at("5"),
                "H",
                GRIMSHAW + " profile",
                "difference",
                0.0,
                0.02,
                "README: 0.0100 H (0.0098 H before); band 0.02 H (the issue's target)",
            ),
            Check(
                "u error at x = 2 m against the exact wave",
                _u_error_exact_at("2"),
                "u_max",
                EXACT + " velocity",
                "difference",
                0.0,
                0.03,
                "measured 0.0046 (c826bde's profile read back; 0.031 against Grimshaw,"
                " whose own u is 0.033 off the exact wave's; 0.0061 with the exact"
                " projection at 524302e); band: issue 12's 0.03",
            ),
        ),  # fmt: skip
        "h = 0.2 m, eps = 0.3, dx = 0.008 m (25 particles over h), 10 s, 36 682 particles",
    ),
)

SUITES = {"quick": QUICK, "full": FULL}


# ----------------------------------------------------------------------------- running


def _evaluate(study: Study, summary: dict[str, Any], wall: float | None) -> list[CheckResult]:
    rows = []
    status = summary.get("status")
    for check in study.checks:
        note = ""
        try:
            measured, reference = check.value(summary)
        except Exception as err:  # a summary without the number: the row fails, says why
            measured, reference, note = math.nan, math.nan, f"{type(err).__name__}: {err}"
        ok_numbers = math.isfinite(measured) and math.isfinite(reference)
        error = check.error(measured, reference) if ok_numbers else None
        if status != "completed":
            note = f"run {status}: {summary.get('reason')}"
        elif not ok_numbers:
            note = note or "no value in summary.json"
        passed = status == "completed" and error is not None and check.lo <= error <= check.hi
        rows.append(
            CheckResult(
                study.name,
                check,
                measured if math.isfinite(measured) else None,
                reference if math.isfinite(reference) else None,
                error,
                passed,
                wall,
                note,
            )  # fmt: skip
        )
    return rows


def _folder_name(study: str) -> str:
    """The run folder of a study, under the suite's folder."""
    return study.replace(" ", "_").replace(",", "").replace("=", "")


def run_suite(
    studies: Sequence[Study],
    out: str | Path,
    level: str = "custom",
    echo: Callable[[str], None] | None = None,
) -> SuiteResult:
    """Run ``studies`` into ``out/<study name>/`` (replacing an earlier suite's runs
    there) and check every row; write ``out/validation.md``; return the result.

    A run that fails (or raises) fails its rows, with the reason in the row's note; the
    suite goes on.  ``echo`` gets one line as each study starts and ends.
    """
    from isphflume import api

    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    result = SuiteResult(
        level, folder, started=datetime.now().isoformat(timespec="seconds"), commit=_commit()
    )
    wall0 = _time.perf_counter()
    for study in studies:
        sub = folder / _folder_name(study.name)
        if echo:
            echo(f"{study.name}: {study.case} {' '.join(study.sets)}")
        t0 = _time.perf_counter()
        try:
            summary = api.run(study.case, out=sub, set=list(study.sets), progress=False,
                              force=True).summary  # fmt: skip
        except api.RunFailed as err:
            summary = api.load(err.folder).summary
        except Exception as err:
            summary = {"status": "failed", "reason": f"{type(err).__name__}: {err}"}
        wall = summary.get("wall_seconds") or (_time.perf_counter() - t0)
        rows = _evaluate(study, summary, wall)
        result.rows.extend(rows)
        if echo:
            passed = sum(r.passed for r in rows)
            echo(f"  {passed}/{len(rows)} rows pass ({wall:.1f} s)")
    result.wall_seconds = _time.perf_counter() - wall0
    (folder / "validation.md").write_text(markdown(result), encoding="utf-8")
    write_json_atomic(folder / "validation.json", as_dict(result))
    from isphflume.report import write_report

    write_report(folder)  # report.html: the table, then each study's run
    return result


def as_dict(result: SuiteResult) -> dict[str, Any]:
    """The suite's rows as JSON-ready data (``validation.json``): what ran, where, and
    each row's measured value, reference, error, band, verdict, wall time and citation."""
    import os

    from isphflume import __version__

    rows = []
    for r in result.rows:
        rows.append({
            "study": r.study,
            "folder": _folder_name(r.study),
            "quantity": r.check.quantity,
            "unit": r.check.unit,
            "measured": r.measured,
            "reference": r.reference,
            "error": r.error,
            "error_unit": "%" if r.check.compare == "percent" else r.check.unit,
            "tolerance": r.check.tolerance(),
            "passed": r.passed,
            "wall_seconds": r.wall_seconds,
            "citation": r.check.citation,
            "basis": r.check.basis,
            "note": r.note,
        })  # fmt: skip
    return {
        "level": result.level,
        "isphflume": __version__,
        "commit": result.commit or _commit(),
        "started": result.started,
        "machine": f"{platform.node()} ({platform.machine()}, {os.cpu_count()} cores)",
        "python": platform.python_version(),
        "wall_seconds": result.wall_seconds,
        "passed": result.passed,
        "rows": rows,
    }


def _commit() -> str:
    try:
        root = Path(__file__).resolve().parents[2]
        out = subprocess.run(["git", "-C", str(root), "rev-parse", "--short", "HEAD"],
                             capture_output=True, text=True, timeout=5, check=False)  # fmt: skip
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--", "src"],
                               capture_output=True, text=True, timeout=5, check=False)  # fmt: skip
        if out.returncode == 0:
            return out.stdout.strip() + (" (modified)" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        pass
    return "unknown"


def _num(value: float | None) -> str:
    if value is None or not math.isfinite(value):
        return "-"
    return f"{value:.4g}"


def _wall(seconds: float) -> str:
    """Wall seconds to 0.1 s, or to two significant digits below 0.1 s (a tiny run)."""
    return f"{seconds:.1f}" if seconds >= 0.1 else f"{seconds:.2g}"


def markdown(result: SuiteResult) -> str:
    """The suite's rows as a Markdown page: one table, then how each band was set."""
    import os

    from isphflume import __version__

    n_pass = sum(r.passed for r in result.rows)
    lines = [
        f"# isphflume validation ({result.level})",
        "",
        f"isphflume {__version__}, commit {result.commit or _commit()}, {result.started};"
        f" {platform.node()} ({platform.machine()}, {os.cpu_count()} cores), Python"
        f" {platform.python_version()}; {result.wall_seconds:.0f} s in all.",
        "",
        f"**{n_pass} of {len(result.rows)} rows pass.**",
        "",
        "| run | quantity | measured | reference | error | tolerance | pass | wall (s) | reference from |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in result.rows:
        unit = r.check.unit if r.check.unit not in ("-", "%") else ""
        err_unit = "%" if r.check.compare == "percent" else r.check.unit
        error = "-" if r.error is None else f"{r.error:+.3g} {err_unit}".rstrip(" -")
        verdict = "pass" if r.passed else "**FAIL**"
        if r.note:
            verdict += f" ({r.note})"
        measured = _num(r.measured) + (f" {unit}" if unit and r.measured is not None else "")
        reference = _num(r.reference) + (f" {unit}" if unit and r.reference is not None else "")
        if r.check.unit == "%":
            measured += " %" if r.measured is not None else ""
            reference += " %" if r.reference is not None else ""
        wall = "-" if r.wall_seconds is None else _wall(r.wall_seconds)
        lines.append(
            f"| {r.study} | {r.check.quantity} | {measured} | {reference} | {error} |"
            f" {r.check.tolerance()} | {verdict} | {wall} | {r.check.citation} |"
        )
    lines += ["", "How each band was set:", ""]
    for r in result.rows:
        if r.check.basis:
            lines.append(f"- {r.study}, {r.check.quantity} ({r.check.citation}): {r.check.basis}")
    return "\n".join(lines) + "\n"
