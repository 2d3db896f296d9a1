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

The package, one idea a module: :mod:`.checks` (the rows, studies and results),
:mod:`.measures` (what a row reads from a summary, and the citations), :mod:`.quick` and
:mod:`.full` (the suites), :mod:`.runner` (:func:`run_suite`), :mod:`.render`
(:func:`markdown`, :func:`as_dict`).
"""

from __future__ import annotations

from .checks import Check, CheckResult, Study, SuiteResult
from .full import FULL
from .quick import QUICK
from .render import as_dict as as_dict
from .render import markdown
from .runner import run_suite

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

SUITES = {"quick": QUICK, "full": FULL}
