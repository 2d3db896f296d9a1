"""The rows of the validation matrix and what running them yields.

A :class:`Check` reads one number from a run's ``summary.json``, sets it beside a
reference and passes when the error lies inside its band; a :class:`Study` is one run of
a built-in case with its rows; :class:`CheckResult` and :class:`SuiteResult` are a row's
and a suite's outcome.  Beside them, the two names a suite's runs and its record share: a
study's run folder (:func:`folder_name`) and the code's commit (:func:`commit_of_code`).
"""

from __future__ import annotations

import math
import subprocess
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any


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
    """What :func:`.runner.run_suite` did: its rows, level, folder, start time and wall seconds."""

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


def folder_name(study: str) -> str:
    """The run folder of a study, under the suite's folder."""
    return study.replace(" ", "_").replace(",", "").replace("=", "")


def commit_of_code() -> str:
    try:
        root = Path(__file__).resolve().parents[3]
        out = subprocess.run(["git", "-C", str(root), "rev-parse", "--short", "HEAD"],
                             capture_output=True, text=True, timeout=5, check=False)  # fmt: skip
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--", "src"],
                               capture_output=True, text=True, timeout=5, check=False)  # fmt: skip
        if out.returncode == 0:
            return out.stdout.strip() + (" (modified)" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        pass
    return "unknown"
