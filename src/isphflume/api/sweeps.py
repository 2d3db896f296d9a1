"""A sweep: its folder read back (:class:`Sweep`: the table, the runs, the figures) and
every combination of the varied keys run on Dask into one (:func:`sweep`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from datetime import datetime
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .cases import Overrides, make_case, override_strings
from .runs import Run, RunFolderMissing

if TYPE_CHECKING:
    import pandas as pd


class Sweep:
    """A sweep folder: ``table`` (``sweep.csv`` as a pandas DataFrame, one row a run),
    ``runs`` (name -> :class:`Run`, the runs that wrote a summary), ``figures``."""

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)
        if not (self.folder / "sweep.csv").is_file():
            raise RunFolderMissing(f"'{self.folder}' is not a sweep folder: it has no sweep.csv")

    def __repr__(self) -> str:
        return f"Sweep('{self.folder}': {len(self.runs)} runs)"

    @property
    def table(self) -> pd.DataFrame:
        """``sweep.csv``: the varied values, theory, flume and errors of every run."""
        import pandas as pd

        return pd.read_csv(self.folder / "sweep.csv")

    @property
    def runs(self) -> dict[str, Run]:
        """The runs under ``runs/`` with a case and a summary, by name."""
        root = self.folder / "runs"
        out = {}
        for sub in sorted(root.iterdir()) if root.is_dir() else []:
            if (sub / "case.toml").is_file() and (sub / "summary.json").is_file():
                out[sub.name] = Run(sub)
        return out

    @property
    def figures(self) -> dict[str, Path]:
        """The sweep's figures (fig12, fig13 for solitary sweeps) by name."""
        root = self.folder / "figures"
        return {p.stem: p for p in sorted(root.glob("*.png"))} if root.is_dir() else {}


def sweep(
    case: str | Path,
    vary: Mapping[str, Sequence[Any] | str],
    out: str | Path | None = None,
    set: Overrides = None,  # noqa: A002
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = True,
) -> Sweep:
    """Run every combination of ``vary`` on Dask; return the :class:`Sweep`.

    ``vary``: ``{"wave.epsilon": [0.1, 0.2, 0.3], "flume.depth": "0.2,0.3"}`` (a list, or
    the command line's ``start:stop:step`` / ``v1,v2`` text); ``set``: overrides common to
    every run; ``out``: the sweep folder (default ``runs/sweep-<name>-<date>-<time>``;
    an existing one continues: finished runs are skipped); ``workers``: local processes
    (default: one per core) or ``scheduler``: the address of a running Dask scheduler.
    Raises :class:`~isphflume.sweep.SweepError` / :class:`~isphflume.config.CaseError`
    for bad input, before anything runs.
    """
    from isphflume.sweep import SweepError, Vary, parse_vary, run_sweep

    axes = []
    for key, values in vary.items():
        if isinstance(values, str):
            axes.append(parse_vary(f"{key}={values}"))
        else:
            values = tuple(v.item() if isinstance(v, np.generic) else v for v in values)
            if not values:
                raise SweepError(f"vary {key}: no values")
            axes.append(Vary(str(key), values))
    sets = override_strings(set)
    if out is None:
        name = make_case(case, sets).name
        out = Path("runs") / f"sweep-{name}-{datetime.now():%Y%m%d-%H%M%S}"
    result = run_sweep(str(case), sets, axes, out, workers=workers, scheduler=scheduler,
                       progress=progress)  # fmt: skip
    return Sweep(result.folder)
