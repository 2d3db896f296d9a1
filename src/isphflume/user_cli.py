"""The commands for writing cases and checking the flume: ``new``, ``schema``, ``validate``.

    isphflume new solitary > my_case.toml    # a complete, commented case file
    isphflume schema > case.schema.json      # the JSON Schema of a case file, any kind
    isphflume schema solitary                # ... of a solitary case
    isphflume validate --quick --out DIR     # the validation matrix; exit 1 if a row fails

Registered on the main app by :mod:`isphflume.cli`.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from datetime import datetime
from pathlib import Path
from typing import Annotated

import typer

__all__ = ["register"]


def register(app: typer.Typer, fail: Callable[..., typer.Exit]) -> None:
    """Add ``new``, ``schema`` and ``validate`` to ``app``; ``fail(message, code)`` makes
    the one-line ``error:`` exit."""

    @app.command("new")
    def new(
        kind: Annotated[
            str, typer.Argument(help="A case kind, e.g. solitary (an unknown one lists them).")
        ],
    ) -> None:
        """Print a complete, commented case file of KIND (every key, its default, unit,
        range and meaning): isphflume new solitary > my_case.toml"""
        from isphflume.casefile import commented_case

        try:
            text = commented_case(kind)
        except ValueError as err:
            raise fail(str(err)) from None
        typer.echo(text, nl=False)

    @app.command("schema")
    def schema(
        kind: Annotated[
            str | None,
            typer.Argument(help="Only this kind's case (default: any kind, one branch each)."),
        ] = None,
    ) -> None:
        """Print the JSON Schema of a case file (for editors: completion and checking)."""
        from isphflume.casefile import case_schema

        try:
            text = json.dumps(case_schema(kind), indent=2)
        except ValueError as err:
            raise fail(str(err)) from None
        typer.echo(text)

    @app.command("validate")
    def validate(
        quick: Annotated[
            bool, typer.Option("--quick", help="Coarse runs, about a minute (the default).")
        ] = False,
        full: Annotated[
            bool, typer.Option("--full", help="The paper's resolution: tens of minutes.")
        ] = False,
        out: Annotated[
            Path | None,
            typer.Option(
                "--out", "-o", help="Folder for the runs, validation.md, .json and report.html."
            ),
        ] = None,
    ) -> None:
        """Run the validation matrix, print it as Markdown (also DIR/validation.md, the rows
        as data in DIR/validation.json and a page with each run in DIR/report.html); exit 1
        when a row fails."""
        from isphflume import validation

        if quick and full:
            raise fail("give --quick or --full, not both")
        level = "full" if full else "quick"
        if out is None:
            out = Path("runs") / f"validate-{level}-{datetime.now():%Y%m%d-%H%M%S}"
        if out.exists() and not out.is_dir():
            raise fail(f"--out '{out}' is a file, not a folder")
        result = validation.run_suite(
            validation.SUITES[level], out, level, echo=lambda s: typer.echo(s, err=True)
        )
        typer.echo(validation.markdown(result), nl=False)
        typer.echo(f"written: {out / 'validation.md'}, validation.json, report.html", err=True)
        if not result.passed:
            failed = sum(not r.passed for r in result.rows)
            typer.echo(f"error: {failed} validation row(s) failed", err=True)
            raise typer.Exit(1)
