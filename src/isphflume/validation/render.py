"""A validation suite's result laid out: ``validation.md`` (:func:`markdown`: one table,
then how each band was set) and ``validation.json`` (:func:`as_dict`: the rows as data).
"""

from __future__ import annotations

import math
import platform
from typing import Any

from .checks import SuiteResult, commit_of_code, folder_name


def as_dict(result: SuiteResult) -> dict[str, Any]:
    """The suite's rows as JSON-ready data (``validation.json``): what ran, where, and
    each row's measured value, reference, error, band, verdict, wall time and citation."""
    import os

    from isphflume import __version__

    rows = []
    for r in result.rows:
        rows.append({
            "study": r.study,
            "folder": folder_name(r.study),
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
        "commit": result.commit or commit_of_code(),
        "started": result.started,
        "machine": f"{platform.node()} ({platform.machine()}, {os.cpu_count()} cores)",
        "python": platform.python_version(),
        "wall_seconds": result.wall_seconds,
        "passed": result.passed,
        "rows": rows,
    }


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
        f"isphflume {__version__}, commit {result.commit or commit_of_code()}, {result.started};"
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
