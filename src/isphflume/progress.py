"""A progress bar for a run: simulated time against end time, steps, dt, PPE iterations.

``RunProgress`` is handed to the simulation as a callback (``progress=bar.update``)
that is called every step, so ``update`` is cheap: it stores the numbers and passes
them to rich at most ``max_updates_per_second`` times a second; rich formats and
redraws on its own (throttled) refresh thread.  The bar is drawn on stderr, so
stdout keeps only the run's result.

    with RunProgress(case.time.end) as bar:
        run_simulation(case, folder, progress=bar.update)
"""

from __future__ import annotations

import time as _time
from collections.abc import Mapping
from typing import Any

from rich.console import Console
from rich.progress import (
    BarColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

__all__ = ["RunProgress"]

_KEYS = ("time", "end", "step", "dt", "ppe_iterations", "wall_seconds")


class RunProgress:
    """Context manager showing a run's progress; does nothing when ``enabled`` is False.

    ``update(info)`` takes a mapping or an object with (any of) the attributes
    ``time``, ``end``, ``step``, ``dt``, ``ppe_iterations``, ``wall_seconds``.
    """

    def __init__(
        self,
        end: float,
        enabled: bool = True,
        console: Console | None = None,
        max_updates_per_second: float = 20.0,
    ) -> None:
        self.end = float(end)
        self.enabled = enabled
        self.last: dict[str, Any] = {}
        self._min_interval = 1.0 / max_updates_per_second
        self._next_push = 0.0
        self._progress: Progress | None = None
        self._task: Any = None
        if enabled:
            self._progress = Progress(
                TextColumn("t = {task.completed:.4g} / {task.total:.4g} s"),
                BarColumn(),
                TextColumn("step {task.fields[step]}"),
                TextColumn("dt {task.fields[dt]} s"),
                TextColumn("PPE {task.fields[ppe]} it"),
                TimeElapsedColumn(),
                TextColumn("left"),
                TimeRemainingColumn(),
                console=console or Console(stderr=True),
                refresh_per_second=4,
            )

    def __enter__(self) -> RunProgress:
        if self._progress is not None:
            self._progress.start()
            self._task = self._progress.add_task("run", total=self.end, step=0, dt="-", ppe="-")
        return self

    def __exit__(self, *exc: object) -> None:
        if self._progress is not None:
            self._push()  # show the last state, not the last throttled one
            self._progress.stop()

    def update(self, info: Mapping[str, Any] | Any) -> None:
        """Record the latest step's numbers (called every step; cheap)."""
        if self._progress is None:
            return
        if isinstance(info, Mapping):
            self.last.update((k, info[k]) for k in _KEYS if k in info)
        else:
            self.last.update((k, getattr(info, k)) for k in _KEYS if hasattr(info, k))
        now = _time.monotonic()
        if now >= self._next_push:
            self._next_push = now + self._min_interval
            self._push()

    def _push(self) -> None:
        if self._progress is None or self._task is None or not self.last:
            return
        last = self.last
        fields: dict[str, Any] = {}
        if "step" in last:
            fields["step"] = last["step"]
        if "dt" in last:
            fields["dt"] = f"{float(last['dt']):.3g}"
        if "ppe_iterations" in last:
            fields["ppe"] = last["ppe_iterations"]
        total = float(last["end"]) if "end" in last else None
        self._progress.update(
            self._task, completed=float(last.get("time", 0.0)), total=total, **fields
        )
