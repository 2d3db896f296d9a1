"""Running the validation matrix: each study's run through the Python API, and its rows
checked against their bands.

:func:`run_suite` runs the studies one after the other into a folder; :func:`_evaluate`
checks a run's rows (a run that failed, or a summary without the number, fails its rows
and says why in the row's note); the suite's record goes beside the runs
(``validation.md``, ``validation.json``, ``report.html``).
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable, Sequence
from datetime import datetime
from pathlib import Path
from typing import Any

from ..output.files import write_json_atomic
from .checks import CheckResult, Study, SuiteResult, commit_of_code, folder_name
from .render import as_dict, markdown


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
        level, folder, started=datetime.now().isoformat(timespec="seconds"), commit=commit_of_code()
    )
    wall0 = _time.perf_counter()
    for study in studies:
        sub = folder / folder_name(study.name)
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
