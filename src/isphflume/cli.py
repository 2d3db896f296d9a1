"""The ``isphflume`` command line.

    isphflume run CASE [--out DIR] [--set key=value]... [--force] [--check] [--quiet]
    isphflume run --resume DIR
    isphflume cases
    isphflume new KIND          (a commented case file; isphflume.user_cli)
    isphflume schema            (the JSON Schema of a case file)
    isphflume validate [--quick | --full] [--out DIR]
    isphflume theory ...        (the analytic tools, from isphflume.theory.cli)

A run ends by printing what it found: the measured numbers against theory
(:mod:`isphflume.results`) and where its figures, netCDF records and report are.

Errors a person can fix (a bad case, a bad --set, a run folder in the way) are one line
``error: ...`` on stderr with exit code 2, like click's own usage errors, and are found
before anything is written.  A run interrupted with Ctrl-C exits 130 and says where its
folder is; SIGINT or SIGTERM first writes a checkpoint that ``--resume`` continues from.
A run that fails logs the traceback to its ``run.log`` and exits 1; so does one stopped
by a failed write (a full disk, a permission: ``error: run failed: ...`` names the file),
which ``--resume`` continues from its last good checkpoint once the cause is fixed.

One process writes to a run folder at a time: ``run`` and ``--resume`` take its
``run.lock`` (:mod:`isphflume.output.lock`) and refuse, with one ``error:`` line and exit
code 2, a folder another live process holds, or one they cannot write to.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path
from typing import Annotated, Any

import typer

from isphflume import __version__
from isphflume.config import CaseError, builtin_cases, load_case, to_toml
from isphflume.output.files import write_text_atomic
from isphflume.output.runfolder import RunFolderError, open_run_folder, setup_log
from isphflume.progress import RunProgress

__all__ = ["app", "main"]

app = typer.Typer(
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    help="ISPH numerical wave flume: run cases, list them, compute wave theory.",
)

THEORY_HELP = "Analytic solitary-wave, wavemaker and dam-break theory."


def _mount_theory(target: typer.Typer) -> None:
    """Add ``isphflume theory`` from :mod:`isphflume.theory.cli`, if it can be loaded.

    Absent module: no ``theory`` command.  A module that fails to import: a ``theory``
    command that reports why (the other commands keep working).
    """
    try:
        from isphflume.theory.cli import app as theory_app
    except ModuleNotFoundError as err:
        if err.name == "isphflume.theory.cli":
            return
        reason = f"{type(err).__name__}: {err}"
    except Exception as err:  # a broken theory module must not break `isphflume run`
        reason = f"{type(err).__name__}: {err}"
    else:
        target.add_typer(theory_app, name="theory", help=THEORY_HELP)
        return

    @target.command(
        "theory",
        help=THEORY_HELP + " (unavailable: it failed to load)",
        context_settings={"allow_extra_args": True, "ignore_unknown_options": True},
    )
    def theory_unavailable() -> None:
        raise _fail(f"the theory commands cannot be loaded: {reason}", code=1)


# Summary keys shown after a run, in this order, when present.
RESULT_KEYS = ("steps", "n_particles", "wall_seconds", "pressure_error_rel", "max_speed")


def _fail(message: str, code: int = 2) -> typer.Exit:
    """Print ``error: message`` as one line on stderr; return the Exit to raise."""
    typer.echo("error: " + " ".join(str(message).split()), err=True)
    return typer.Exit(code)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"isphflume {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[
        bool,
        typer.Option("--version", callback=_version, is_eager=True, help="Show the version."),
    ] = False,
) -> None:
    """ISPH numerical wave flume: run cases, list them, compute wave theory."""


@app.command()
def run(
    case: Annotated[
        str | None, typer.Argument(help="A built-in case name or a .toml case file.")
    ] = None,
    out: Annotated[
        Path | None,
        typer.Option("--out", "-o", help="Run folder (default: a new folder under ./runs)."),
    ] = None,
    sets: Annotated[
        list[str] | None,
        typer.Option("--set", "-s", help="Override a case value: --set time.end=5 (repeatable)."),
    ] = None,
    force: Annotated[
        bool, typer.Option("--force", help="Reuse a non-empty --out, replacing its run outputs.")
    ] = False,
    resume: Annotated[
        Path | None,
        typer.Option("--resume", help="Continue the run in this folder from its last checkpoint."),
    ] = None,
    check: Annotated[
        bool,
        typer.Option("--check", help="Only validate the case and print it resolved; run nothing."),
    ] = False,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar.")] = False,
) -> None:
    """Run a case into its run folder, or continue a stopped run with --resume FOLDER."""
    if resume is not None:
        if case is not None or sets or out is not None or force or check:
            raise _fail("--resume FOLDER takes no CASE, --set, --out, --force or --check")
        return _resume(resume, quiet)
    if case is None:
        raise _fail("give a CASE (a built-in name or a .toml file), or --resume FOLDER")
    if check and (out is not None or force):
        raise _fail("--check writes nothing: it takes no --out or --force")
    # Everything that can be wrong with the input is checked before the folder is touched.
    try:
        resolved = load_case(case, sets or [])
    except CaseError as err:
        raise _fail(str(err)) from None
    except (OSError, UnicodeDecodeError) as err:
        raise _fail(f"cannot read case '{case}': {err}") from None
    if check:
        typer.echo(to_toml(resolved), nl=False)
        return
    try:
        from isphflume.simulation import run as run_simulation
    except ImportError as err:
        raise _fail(f"the solver cannot be loaded ({err})", code=1) from None
    try:
        folder, lock = open_run_folder(out, resolved.name, force=force)
    except RunFolderError as err:
        raise _fail(str(err)) from None
    except OSError as err:
        raise _fail(f"cannot create the run folder: {err}") from None

    with lock:
        try:
            write_text_atomic(folder / "case.toml", to_toml(resolved))
            logger = setup_log(folder)
        except OSError as err:
            raise _fail(f"cannot write to the run folder '{folder}': {err}", code=1) from None
        logger.info("isphflume %s: case '%s' (%s) in %s", __version__, resolved.name, case, folder)
        _log_take_over(logger, lock)
        if sets:
            logger.info("overrides: %s", " ".join(sets))
        _execute(lambda progress: run_simulation(resolved, folder, progress, logger),
                 folder, resolved.time.end, quiet, logger)  # fmt: skip


def _resume(folder: Path, quiet: bool) -> None:
    from isphflume.output.lock import RunFolderNotWritable, RunLock, RunLockedError

    if not folder.is_dir():
        raise _fail(f"--resume '{folder}' is not a folder")
    lock = RunLock(folder)
    try:
        lock.acquire()
    except (RunLockedError, RunFolderNotWritable) as err:
        raise _fail(f"cannot resume '{folder}': {err}") from None
    with lock:
        _resume_locked(folder, quiet, lock)


def _log_take_over(logger, lock) -> None:
    if lock.took_over is not None:
        owner = lock.took_over
        logger.warning(
            "took over the stale run.lock of pid %s on host %s (started %s): that process"
            " is gone", owner.get("pid"), owner.get("host"), owner.get("started"),
        )  # fmt: skip


def _resume_locked(folder: Path, quiet: bool, lock) -> None:
    from isphflume.output.checkpoint import CheckpointError
    from isphflume.output.files import read_json
    from isphflume.simulation import resumable
    from isphflume.simulation import resume as resume_simulation

    try:
        previous = read_json(folder / "summary.json")
    except (OSError, ValueError):
        previous = {}
    status = previous.get("status") if isinstance(previous, dict) else None
    if status == "completed":
        typer.echo(f"run in '{folder}' already completed; nothing to resume")
        return
    if status == "failed" and not previous.get("resumable"):
        raise _fail(
            f"the run in '{folder}' failed ({previous.get('reason')}); resuming from its last"
            f" checkpoint (t = {previous.get('last_checkpoint_time')} s) would repeat the"
            " same steps: change the case and run it again"
        )
    try:
        checked = resumable(folder)
    except (CaseError, CheckpointError, OSError) as err:
        raise _fail(f"cannot resume '{folder}': {err}") from None
    except (KeyError, TypeError, AttributeError, ValueError) as err:  # data, not a run's state
        raise _fail(
            f"cannot resume '{folder}': its checkpoint does not hold a run's state"
            f" ({type(err).__name__}: {err})"
        ) from None
    logger = setup_log(folder)
    logger.info("isphflume %s: resuming the run in %s", __version__, folder)
    _log_take_over(logger, lock)
    _execute(lambda progress: resume_simulation(folder, progress, logger, checked),
             folder, checked[0].time.end, quiet, logger)  # fmt: skip


def _execute(job, folder: Path, end: float, quiet: bool, logger) -> None:
    """Run ``job(progress)`` under a progress bar; report how it ended."""
    try:
        with RunProgress(end, enabled=not quiet) as bar:
            summary = job(bar.update)
    except KeyboardInterrupt as err:
        if getattr(err, "folder", None) is not None:  # simulation.RunInterrupted
            typer.echo(
                f"interrupted: {err}; checkpoint written."
                f" Resume with: isphflume run --resume {folder}",
                err=True,
            )
            raise typer.Exit(143 if err.signal == "SIGTERM" else 130) from None
        logger.warning("interrupted by the user")
        typer.echo(
            f"interrupted: the run stopped early; its folder is {folder}"
            f" (resume from its last checkpoint with: isphflume run --resume {folder})",
            err=True,
        )
        raise typer.Exit(130) from None
    except Exception as err:
        logger.exception("run failed")
        raise _fail(
            f"run failed: {type(err).__name__}: {err} (traceback in {folder / 'run.log'})",
            code=1,
        ) from None
    typer.echo(_format_result(folder, summary))


def _format_result(folder: Path, summary: dict[str, Any] | None) -> str:
    summary = summary or {}
    lines = [f"run folder: {folder}", f"status: {summary.get('status', 'done')}"]
    for key in RESULT_KEYS:
        if summary.get(key) is not None:
            value = summary[key]
            text = f"{value:.4g}" if isinstance(value, float) else str(value)
            lines.append(f"{key}: {text}")
    return "\n".join(lines + _findings(folder, summary))


def _findings(folder: Path, summary: dict[str, Any]) -> list[str]:
    """What the run found (measured against theory, isphflume.results) and where its
    figures, netCDF records and report are."""
    from isphflume.output.netcdf import record_files
    from isphflume.results import format_table, result_rows

    lines: list[str] = []
    rows = result_rows(summary)
    if rows:
        lines += ["", format_table(rows), ""]
    for warning in summary.get("warnings") or []:  # diagnostics.health
        lines.append(f"warning: {warning}")
    if summary.get("warnings"):
        lines.append("")
    figures = sorted((folder / "figures").glob("*.png"))
    if figures:
        lines.append(f"figures: {folder / 'figures'} ({len(figures)} PNG)")
    records = [p.name for p in record_files(folder, str(summary.get("kind"))).values()]
    if records:
        lines.append(f"netCDF: {', '.join(records)} (in the run folder; xarray.open_dataset)")
    lines.append(f"report: isphflume report {folder}  ->  {folder / 'report.html'}")
    return lines


def _description(text: str) -> str:
    """The first sentence of the comment block at the top of a case file."""
    words: list[str] = []
    for line in text.splitlines():
        line = line.strip()
        if not line.startswith("#"):
            break
        words += line.lstrip("#").split()
    sentence = " ".join(words)
    end = sentence.find(". ")
    return sentence if end < 0 else sentence[: end + 1]


@app.command()
def cases() -> None:
    """List the built-in cases with their one-line description."""
    names = builtin_cases()
    width = max((len(n) for n in names), default=0)
    for name in names:
        text = (resources.files("isphflume") / "cases" / f"{name}.toml").read_text()
        typer.echo(f"{name:<{width}}  {_description(text)}".rstrip())


_mount_theory(app)

from isphflume.study_cli import register as _register_studies  # noqa: E402

_register_studies(app, _fail)  # isphflume sweep, isphflume report

from isphflume.user_cli import register as _register_user_commands  # noqa: E402

_register_user_commands(app, _fail)  # isphflume new, isphflume schema, isphflume validate


def main() -> None:
    """Console-script entry point (``isphflume``)."""
    app()


if __name__ == "__main__":
    main()
