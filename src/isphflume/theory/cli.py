"""``isphflume theory``: solitary-wave and paddle numbers from the command line.

Bad input prints one line ``error: ...`` on stderr and exits with code 2. Numbers are parsed
here (not by click) so that a malformed number gets the same one-line error.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import typer

from isphflume.theory.solitary import EPSILON_MAX, EPSILON_SERIES_RANGE, SolitaryWave
from isphflume.theory.wavemaker import paddle_motion

__all__ = ["KEYS", "app", "parse_range", "summarise"]

app = typer.Typer(
    help="Solitary-wave theory and Goring paddle motion (SI units).",
    no_args_is_help=True,
    add_completion=False,
)

#: Keys of ``solitary --json`` and columns (after ``epsilon``) of ``theory_sweep.csv``.
KEYS = (
    "celerity",
    "froude",
    "alpha",
    "stroke",
    "duration",
    "paddle_velocity_max",
    "decay_coefficient",
    "decay_coefficient_stokes",
)


class InputError(ValueError):
    """A bad command-line value; the message is the whole error line."""


def _fail(message: str) -> None:
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(code=2)


def _number(option: str, text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise InputError(f"{option} {text!r} is not a number") from None
    if not math.isfinite(value):
        raise InputError(f"{option} {text!r} is not a finite number")
    return value


def _check_epsilon(value: float, option: str = "--epsilon") -> float:
    if not 0.0 < value <= EPSILON_MAX:
        raise InputError(
            f"{option} {value:g} is outside the allowed range 0 < epsilon <= {EPSILON_MAX} "
            f"(H/h of the highest solitary wave)"
        )
    return value


def _check_depth(value: float) -> float:
    if not value > 0.0:
        raise InputError(f"--depth {value:g} is outside the allowed range depth > 0 m")
    return value


def _check_order(order: int) -> int:
    if order not in (1, 3):
        raise InputError(f"--order {order} is not allowed; use 1 or 3")
    return order


def _check_start_fraction(text: str) -> float:
    value = _number("--start-fraction", text)
    if not 0.0 < value < 0.5:
        raise InputError(
            f"--start-fraction {value:g} is outside the allowed range 0 < start-fraction < 0.5"
        )
    return value


def parse_range(text: str, option: str = "--epsilon") -> list[float]:
    """``start:stop:step`` (stop included within round-off) or a comma list ``a,b,c``."""
    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise InputError(f"{option} {text!r} is not start:stop:step or a comma list")
        start, stop, step = (_number(option, p) for p in parts)
        if not step > 0 or stop < start:
            raise InputError(f"{option} {text!r} needs step > 0 and stop >= start")
        n = int(math.floor((stop - start) / step + 1e-9)) + 1
        values = [round(start + i * step, 12) for i in range(n)]
    else:
        values = [_number(option, p) for p in text.split(",") if p.strip()]
        if not values:
            raise InputError(f"{option} {text!r} gives no values")
    for v in values:
        _check_epsilon(v, option)
    return values


def _warn_series_range(epsilons: list[float]) -> None:
    beyond = [e for e in epsilons if e > EPSILON_SERIES_RANGE]
    if beyond:
        typer.echo(
            f"warning: epsilon {max(beyond):g} > {EPSILON_SERIES_RANGE}: the Grimshaw series is "
            f"past its range (Farhadi et al. 2016: 'well suited for eps < 0.5')",
            err=True,
        )


def summarise(
    depth: float,
    epsilon: float,
    order: int = 3,
    start_fraction: float = 0.002,
    gravity: float = 9.81,
) -> dict[str, float]:
    """Wave and paddle numbers (SI) under :data:`KEYS` for one solitary wave."""
    wave = SolitaryWave(depth=depth, epsilon=epsilon, order=order, g=gravity)
    motion = paddle_motion(wave, start_fraction=start_fraction)
    return {
        "celerity": wave.celerity,
        "froude": wave.froude,
        "alpha": wave.alpha,
        "stroke": motion.stroke,
        "duration": motion.duration,
        "paddle_velocity_max": motion.velocity_max,
        "decay_coefficient": wave.decay_coefficient,
        "decay_coefficient_stokes": wave.decay_coefficient_stokes,
    }


_UNITS = {
    "celerity": "m/s",
    "froude": "-",
    "alpha": "-",
    "stroke": "m",
    "duration": "s",
    "paddle_velocity_max": "m/s",
    "decay_coefficient": "- (2 alpha)",
    "decay_coefficient_stokes": "- (beta h, eq. 25)",
}


@app.command()
def solitary(
    depth: str = typer.Option(..., "--depth", metavar="FLOAT", help="Still-water depth h (m)."),
    epsilon: str = typer.Option(..., "--epsilon", metavar="FLOAT", help="Wave height H/h."),
    order: int = typer.Option(3, "--order", help="Theory order: 1 or 3 (Grimshaw)."),
    start_fraction: str = typer.Option(
        "0.002", "--start-fraction", metavar="FLOAT", help="eta/H at the paddle start and end."
    ),
    as_json: bool = typer.Option(False, "--json", help="One JSON object on stdout."),
) -> None:
    """Celerity, Froude number, alpha, paddle stroke/duration/peak velocity, decay."""
    try:
        h = _check_depth(_number("--depth", depth))
        eps = _check_epsilon(_number("--epsilon", epsilon))
        order = _check_order(order)
        fraction = _check_start_fraction(start_fraction)
    except InputError as err:
        _fail(str(err))
    _warn_series_range([eps])
    numbers = summarise(h, eps, order, fraction)
    if as_json:
        typer.echo(json.dumps(numbers))
        return
    from rich.console import Console
    from rich.table import Table

    table = Table(title=f"Solitary wave, h = {h:g} m, eps = {eps:g}, order {order}")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    table.add_column("unit")
    for key in KEYS:
        table.add_row(key, f"{numbers[key]:.6g}", _UNITS[key])
    Console().print(table)


@app.command()
def sweep(
    depth: str = typer.Option(..., "--depth", metavar="FLOAT", help="Still-water depth h (m)."),
    epsilon: str = typer.Option(
        "0.1:0.6:0.05", "--epsilon", metavar="RANGE", help="start:stop:step or a,b,c"
    ),
    order: int = typer.Option(3, "--order", help="Theory order: 1 or 3 (Grimshaw)."),
    start_fraction: str = typer.Option("0.002", "--start-fraction", metavar="FLOAT"),
    paddle_epsilon: str = typer.Option(
        "0.4", "--paddle-epsilon", metavar="FLOAT", help="eps of the fig. 6 paddle motion."
    ),
    out: str = typer.Option("theory-sweep", "--out", help="Output folder."),
) -> None:
    """theory_sweep.csv and figs. 6, 12, 13 (PNG) over a range of eps."""
    try:
        h = _check_depth(_number("--depth", depth))
        epsilons = parse_range(epsilon)
        order = _check_order(order)
        fraction = _check_start_fraction(start_fraction)
        eps6 = _check_epsilon(_number("--paddle-epsilon", paddle_epsilon), "--paddle-epsilon")
    except InputError as err:
        _fail(str(err))
    _warn_series_range(epsilons + [eps6])
    rows = [{"epsilon": e, **summarise(h, e, order, fraction)} for e in epsilons]

    from isphflume.plots.theory import (
        fig6_paddle_motion,
        fig12_stroke_velocity,
        fig13_froude_decay,
    )

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    csv_path = out / "theory_sweep.csv"
    with csv_path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=["epsilon", *KEYS])
        writer.writeheader()
        for row in rows:
            writer.writerow({k: f"{v:.10g}" for k, v in row.items()})
    motion = paddle_motion(SolitaryWave(h, eps6, order), start_fraction=fraction)
    figures = [
        fig6_paddle_motion(motion, out / "fig6_paddle_motion.png"),
        fig12_stroke_velocity(rows, h, out / "fig12_stroke_velocity.png"),
        fig13_froude_decay(rows, h, out / "fig13_froude_decay.png"),
    ]
    typer.echo(f"wrote {csv_path} ({len(rows)} rows)")
    for path in figures:
        typer.echo(f"wrote {path}")
