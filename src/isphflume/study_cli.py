"""``isphflume sweep`` and ``isphflume report``: thin commands over :mod:`isphflume.sweep`
and :mod:`isphflume.report`, registered on the main app by :func:`register`.

Errors a person can fix (a bad ``--vary``, a combination that is not a valid case, a folder
that is not a run or sweep folder) are one line ``error: ...`` on stderr with exit code 2,
found before anything is written.  A sweep in which some runs failed still writes its
table and figures, names each failed run with its reason, and exits 1; Ctrl-C exits 130.
"""

from __future__ import annotations

from collections.abc import Callable
from datetime import datetime
from pathlib import Path
from typing import Annotated

import typer

__all__ = ["register"]


def register(app: typer.Typer, fail: Callable[..., typer.Exit]) -> None:
    """Add the ``sweep`` and ``report`` commands to ``app``; ``fail(message, code=2)``
    prints the one-line error and returns the Exit to raise."""

    @app.command()
    def sweep(
        case: Annotated[str, typer.Argument(help="A built-in case name or a .toml case file.")],
        vary: Annotated[
            list[str] | None,
            typer.Option(
                "--vary",
                "-v",
                help="A key and its values: key=start:stop:step (stop included) or"
                " key=v1,v2,... (repeatable; every combination is run).",
            ),
        ] = None,
        sets: Annotated[
            list[str] | None,
            typer.Option("--set", "-s", help="Override a case value for every run (repeatable)."),
        ] = None,
        workers: Annotated[
            int | None,
            typer.Option(
                "--workers",
                "-w",
                help="Workers of the local Dask cluster, one thread each (default: the cores).",
            ),
        ] = None,
        scheduler: Annotated[
            str | None,
            typer.Option(
                "--scheduler",
                help="Address of a running Dask scheduler (dask-scheduler), e.g."
                " tcp://10.0.0.5:8786, instead of a local cluster.",
            ),
        ] = None,
        out: Annotated[
            Path | None,
            typer.Option(
                "--out",
                "-o",
                help="Sweep folder (default: a new folder under ./sweeps). Repeating a sweep"
                " in the same folder skips the runs that completed.",
            ),
        ] = None,
        quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No progress lines.")] = False,
    ) -> None:
        """Run a case for every combination of --vary values, in parallel on Dask.

        One run folder per combination under OUT/runs, OUT/sweep.csv (one row a run) and,
        for solitary cases, figures 12 and 13 in OUT/figures.
        """
        from isphflume.config import CaseError
        from isphflume.sweep import SweepError, parse_vary, plan_sweep, print_table, run_sweep

        sets = sets or []
        try:
            if not vary:
                raise SweepError("give at least one --vary, e.g. --vary wave.epsilon=0.1:0.6:0.1")
            if workers is not None and scheduler is not None:
                raise SweepError("--workers and --scheduler exclude each other")
            if workers is not None and workers < 1:
                raise SweepError(f"--workers {workers}: need at least 1")
            varies = [parse_vary(v) for v in vary]
            specs = plan_sweep(case, sets, varies)
        except (SweepError, CaseError) as err:
            raise fail(str(err)) from None
        except (OSError, UnicodeDecodeError) as err:
            raise fail(f"cannot read case '{case}': {err}") from None
        if out is None:
            stamp = datetime.now().strftime("%Y%m%d-%H%M%S")
            out = Path("sweeps") / f"{specs[0].case.name}-{stamp}"
        try:
            result = run_sweep(
                case,
                sets,
                varies,
                out,
                workers=workers,
                scheduler=scheduler,
                progress=not quiet,
                specs=specs,
            )
        except SweepError as err:
            raise fail(str(err)) from None
        except OSError as err:
            raise fail(f"cannot write the sweep folder '{out}': {err}", code=1) from None
        except KeyboardInterrupt:
            typer.echo(f"interrupted: the sweep stopped; its folder is {out}", err=True)
            raise typer.Exit(130) from None
        import csv

        with result.table.open(newline="", encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
        typer.echo(f"sweep folder: {result.folder}")
        typer.echo(f"table: {result.table} ({len(rows)} rows)")
        for path in result.figures:
            typer.echo(f"figure: {path}")
        c = result.counts
        where = result.scheduler or f"a local cluster of {result.workers} workers"
        if not (c["done"] or c["failed"]):
            where = "no cluster (nothing to run)"
        typer.echo(
            f"runs: {c['done']} completed, {c['failed']} failed, {c['skipped']} skipped;"
            f" {result.wall_seconds:.1f} s on {where}"
        )
        print_table(rows, specs, typer.echo)
        failed = [o for o in result.outcomes if o["status"] != "completed"]
        for o in failed:
            typer.echo(f"failed run {o['name']}: {o.get('reason')}", err=True)
        if failed:
            raise typer.Exit(1)

    @app.command()
    def report(
        folder: Annotated[Path, typer.Argument(help="A run folder or a sweep folder.")],
    ) -> None:
        """Write one self-contained HTML page for a run folder or a sweep folder.

        FOLDER/report.html holds the case, the error tables and every figure, embedded.
        """
        from isphflume.report import ReportError, write_report

        try:
            path = write_report(folder)
        except ReportError as err:
            raise fail(str(err)) from None
        except OSError as err:
            raise fail(f"cannot write the report in '{folder}': {err}", code=1) from None
        typer.echo(f"report: {path}")
