"""One self-contained HTML page for a run folder or a sweep folder.

    isphflume report DIR        ->  DIR/report.html

A run folder (it has ``summary.json``) gives: the status and the reason of a failure, the
resolved case (``case.toml``), the run's numbers (particles, steps, simulated and wall time,
mean time step and PPE iterations), the theory and the errors against it (for a solitary
wave: celerity, crest height and profile errors at each snapshot, velocity-profile errors
at each station, height loss in propagation, and the flume's peak paddle velocity and tail
decay coefficients; for the tank cases their pressure error or surge-front speed: each case
kind's own section, :meth:`isphflume.kinds.base.Kind.report`), any other scalar in the summary, and every PNG under
the folder.

A validation folder (``isphflume validate --out DIR``: it has ``validation.json``) gives
the rows against their cited references, the band of each and how it was set, and one
collapsible section per study with that run's page.

A sweep folder (it has ``sweep.csv``) gives: the sweep's definition (``sweep.json``), its
table with the errors of the flume against theory and against the exact values, every PNG of
its ``figures/``, and one collapsible section per run with that run's page.

Figures are embedded as base64 ``data:`` URIs and the page carries its own style sheet, so
the one file can be mailed to a colleague.  All text from the files is HTML-escaped.
No dependencies beyond the standard library (and numpy, through the measurements).
"""

from __future__ import annotations

import base64
import csv
from collections.abc import Sequence
from datetime import datetime
from pathlib import Path
from typing import TYPE_CHECKING, Any

from isphflume import __version__
from isphflume.output import html as html_parts
from isphflume.output.files import read_json, write_text_atomic
from isphflume.output.html import e as _e
from isphflume.output.html import num as _num
from isphflume.output.html import table as _table

if TYPE_CHECKING:
    from isphflume.kinds.base import Kind

__all__ = ["ReportError", "render_run", "render_sweep", "write_report"]


class ReportError(ValueError):
    """The folder is neither a run folder nor a sweep folder (one line, says which files)."""


_STYLE = """
body { font-family: system-ui, -apple-system, Segoe UI, Helvetica, Arial, sans-serif;
       max-width: 1150px; margin: 1.5em auto; padding: 0 1em; color: #222; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; border-bottom: 1px solid #ccc; }
h3 { font-size: 1.05em; }
table { border-collapse: collapse; margin: 0.5em 0 1em; font-size: 0.85em; }
th, td { border: 1px solid #ccc; padding: 2px 6px; text-align: right; }
th { background: #f0f0f0; } td.text, th.text { text-align: left; }
pre { background: #f7f7f7; border: 1px solid #ddd; padding: 0.6em; overflow-x: auto;
      font-size: 0.8em; }
figure { display: inline-block; margin: 0.5em; vertical-align: top; }
figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 0.8em; color: #555; text-align: center; }
.failed { color: #b00; font-weight: bold; } .completed { color: #070; font-weight: bold; }
details { margin: 0.4em 0; } summary { cursor: pointer; font-weight: bold; }
.scroll { overflow-x: auto; }
"""


def _figures(paths: Sequence[Path], root: Path) -> str:
    """Each PNG as an embedded image with its path (relative to ``root``) as caption."""
    out = []
    for path in paths:
        data = base64.b64encode(path.read_bytes()).decode("ascii")
        name = path.relative_to(root).as_posix()
        out.append(
            f'<figure><img alt="{_e(name)}" src="data:image/png;base64,{data}">'
            f"<figcaption>{_e(name)}</figcaption></figure>"
        )
    return "\n".join(out) if out else "<p>No figures.</p>"


def _page(title: str, body: str) -> str:
    stamp = datetime.now().isoformat(timespec="seconds")
    return (
        "<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'>"
        f"<title>{_e(title)}</title><style>{_STYLE}</style></head><body>\n"
        f"<h1>{_e(title)}</h1>\n<p>Written by isphflume {_e(__version__)} on {_e(stamp)}.</p>\n"
        f"{body}\n</body></html>\n"
    )


def _status(summary: dict[str, Any]) -> str:
    status = str(summary.get("status", "unknown"))
    cls = "completed" if status == "completed" else "failed"
    text = f'<p>Status: <span class="{cls}">{_e(status)}</span>'
    if summary.get("reason"):
        text += f" &mdash; {_e(summary['reason'])}"
    return text + "</p>"


_RUN_KEYS = (
    ("kind", "kind", ""),
    ("n_particles", "particles", ""),
    ("n_fluid", "fluid particles", ""),
    ("steps", "steps", ""),
    ("time", "simulated time", "s"),
    ("wall_seconds", "wall time", "s"),
    ("dt_mean", "mean time step", "s"),
    ("ppe_iterations_mean", "mean PPE iterations", ""),
    ("projection_iterations_mean", "mean exact-projection iterations", ""),
    ("amg_builds", "AMG hierarchies built", ""),
    ("max_speed", "largest fluid speed at the end", "m/s"),
)

# Summary keys that are series or nested tables, shown elsewhere or not at all.
_NOT_SCALARS = {"case", "status", "reason", "theory", "measured"}


def _end_wall_section(wall: Any, h: str) -> str:
    """The force on the end wall and the run-up on it (summary.json's ``end_wall``)."""
    if not isinstance(wall, dict) or not wall.get("force"):
        return ""
    rows = [
        ("peak force per unit width (largest sample)", "N/m", wall.get("force_max")),
        ("at t", "s", wall.get("t_force_max")),
        ("peak force, between the samples", "N/m", wall.get("force_peak")),
        ("at t", "s", wall.get("t_force_peak")),
        ("still water's force rho g d^2/2", "N/m", wall.get("force_still")),
        ("peak run-up above the still level (largest sample)", "m", wall.get("runup_max")),
        ("at t", "s", wall.get("t_runup_max")),
        ("peak run-up, between the samples", "m", wall.get("runup_peak")),
        ("at t", "s", wall.get("t_runup_peak")),
    ]
    if wall.get("runup_max_theory") is not None:
        rows.append((f"run-up, {wall.get('theory')}", "m", wall["runup_max_theory"]))
    return f"<{h}>End wall</{h}>" + _table(["quantity", "unit", "value"], rows, text_cols=2)


def _kind(name: Any) -> Kind | None:
    """The registered case kind ``name`` (isphflume.kinds), or None."""
    from isphflume import kinds

    try:
        return kinds.get(name) if isinstance(name, str) else None
    except KeyError:
        return None


def _sweep_kind(meta: dict[str, Any]) -> Kind | None:
    """The kind of a sweep's base case (sweep.json's base_case_toml), or None."""
    import tomllib

    try:
        return _kind(tomllib.loads(meta.get("base_case_toml") or "").get("kind"))
    except tomllib.TOMLDecodeError:
        return None


def _run_body(folder: Path, level: int = 2) -> str:
    h = f"h{level}"
    try:
        summary = read_json(folder / "summary.json")
    except (OSError, ValueError) as err:
        summary = {"status": "unreadable", "reason": f"summary.json: {err}"}
    if not isinstance(summary, dict):
        summary = {"status": "unreadable", "reason": "summary.json is not a JSON object"}
    parts = [_status(summary)]
    from .diagnostics.health import warnings_of

    warnings = warnings_of(summary)  # computed for a run written before they existed
    if warnings:
        items = "".join(f"<li>{_e(w)}</li>" for w in warnings)
        parts.append(f'<p class="failed">Warnings</p><ul>{items}</ul>')
    shown = {k for k, _, _ in _RUN_KEYS}
    parts.append(f"<{h}>Run</{h}>")
    parts.append(
        _table(
            ["quantity", "unit", "value"],
            [(label, unit, summary.get(k)) for k, label, unit in _RUN_KEYS if k in summary],
            text_cols=2,
        )
    )
    parts.append(f"<{h}>Errors against theory</{h}>")
    kind = _kind(summary.get("kind"))
    section = kind.report(folder, summary, html_parts) if kind is not None else ""
    parts.append(section or "<p>None recorded.</p>")
    shown |= set(kind.report_keys) if kind is not None else set()
    parts.append(_end_wall_section(summary.get("end_wall"), h))
    others = [
        (k, v)
        for k, v in summary.items()
        if k not in shown
        and k not in _NOT_SCALARS
        and (v is None or isinstance(v, int | float | str | bool))
    ]
    if others:
        parts.append(f"<{h}>Other numbers in summary.json</{h}>")
        parts.append(_table(["key", "value"], others))
    case_path = folder / "case.toml"
    parts.append(f"<{h}>Case (case.toml)</{h}>")
    if case_path.is_file():
        parts.append(f"<pre>{_e(case_path.read_text(encoding='utf-8'))}</pre>")
    else:
        parts.append("<p>No case.toml in this folder.</p>")
    pngs = sorted(folder.rglob("*.png"))
    parts.append(f"<{h}>Figures ({len(pngs)})</{h}>")
    parts.append(_figures(pngs, folder))
    return "\n".join(parts)


def render_run(folder: str | Path) -> str:
    """The HTML page of a run folder."""
    folder = Path(folder)
    name = folder.resolve().name
    try:
        kind = read_json(folder / "summary.json").get("kind", "")
    except (OSError, ValueError, AttributeError):
        kind = ""
    title = f"isphflume run {name}" + (f" ({kind})" if kind else "")
    return _page(title, _run_body(folder))


def _read_csv(path: Path) -> tuple[list[str], list[dict[str, str]]]:
    with path.open(newline="", encoding="utf-8") as f:
        reader = csv.DictReader(f)
        rows = list(reader)
        return list(reader.fieldnames or []), rows


def render_sweep(folder: str | Path) -> str:
    """The HTML page of a sweep folder: definition, table, errors, figures, one section
    per run."""
    folder = Path(folder)
    name = folder.resolve().name
    header, rows = _read_csv(folder / "sweep.csv")
    try:
        meta = read_json(folder / "sweep.json")
    except (OSError, ValueError):
        meta = {}
    parts = ["<h2>Sweep</h2>"]
    if meta:
        items = [("case", meta.get("case")), ("--set", " ".join(meta.get("sets") or []) or "-")]
        for v in meta.get("vary") or []:
            items.append(("--vary " + str(v.get("key")), ", ".join(map(str, v.get("values")))))
        window = meta.get("decay_window")
        if window:
            items.append(
                (
                    "decay fit window",
                    f"{window.get('fit')}; from the crest out to the first point below"
                    f" {window.get('lo')} H, keeping {window.get('lo')} H < eta <"
                    f" {window.get('hi')} H",
                )
            )
        parts.append(_table(["", "value"], items, text_cols=2))
        calls = meta.get("invocations") or (
            [meta["last_invocation"]] if meta.get("last_invocation") else []
        )
        if calls:
            parts.append("<h3>Invocations in this folder</h3>")
            parts.append(
                _table(
                    ["finished", "cluster", "workers", "wall time (s)", "runs"],
                    [
                        (
                            c.get("finished"),
                            c.get("scheduler") or "LocalCluster",
                            c.get("workers"),
                            c.get("wall_seconds"),
                            ", ".join(f"{k} {v}" for k, v in (c.get("counts") or {}).items()),
                        )
                        for c in calls
                    ],
                    text_cols=2,
                )
            )
        if meta.get("base_case_toml"):
            parts.append(
                "<details><summary>Base case (TOML, before --vary)</summary>"
                f"<pre>{_e(meta['base_case_toml'])}</pre></details>"
            )
    parts.append(f"<h2>Table (sweep.csv, {len(rows)} runs)</h2>")
    parts.append(_table(header, ([r.get(h, "") for h in header] for r in rows), text_cols=1))
    kind = _sweep_kind(meta) if isinstance(meta, dict) else None
    parts.append(kind.sweep_report(rows, html_parts) if kind is not None else "")
    pngs = sorted((folder / "figures").rglob("*.png")) if (folder / "figures").is_dir() else []
    parts.append(f"<h2>Figures ({len(pngs)})</h2>")
    parts.append(_figures(pngs, folder))
    parts.append("<h2>Runs</h2>")
    for row in rows:
        run = folder / "runs" / row.get("name", "")
        if not row.get("name") or not run.is_dir():
            parts.append(f"<p>{_e(row.get('name'))}: no run folder.</p>")
            continue
        status = row.get("status", "")
        parts.append(
            f"<details><summary>{_e(row['name'])} &mdash; {_e(status)}</summary>"
            f"{_run_body(run, level=3)}</details>"
        )
    return _page(f"isphflume sweep {name}", "\n".join(parts))


def render_validation(folder: str | Path) -> str:
    """The HTML page of a validation folder (``isphflume validate --out``): the rows
    against their references (``validation.json``), then each study's run."""
    folder = Path(folder)
    meta = read_json(folder / "validation.json")
    rows = meta.get("rows", [])
    n_pass = sum(bool(r.get("passed")) for r in rows)
    parts = [
        f"<p>isphflume {_e(meta.get('isphflume'))}, commit {_e(meta.get('commit'))},"
        f" {_e(meta.get('started'))}; {_e(meta.get('machine'))}, Python"
        f" {_e(meta.get('python'))}; {_num(meta.get('wall_seconds'), 3)} s in all.</p>",
        f'<p class="{"completed" if meta.get("passed") else "failed"}">'
        f"{n_pass} of {len(rows)} rows pass.</p>",
    ]
    body = []
    for r in rows:
        verdict = "pass" if r.get("passed") else "FAIL"
        if r.get("note"):
            verdict += f" ({r['note']})"
        unit = r.get("unit") if r.get("unit") not in ("-", None) else ""
        body.append((
            r.get("study"), r.get("quantity"), f"{_num(r.get('measured'))} {unit}".strip(),
            f"{_num(r.get('reference'))} {unit}".strip(),
            f"{_num(r.get('error'), 3)} {r.get('error_unit') or ''}".strip(),
            r.get("tolerance"), verdict, _num(r.get("wall_seconds"), 3), r.get("citation"),
        ))  # fmt: skip
    header = ["run", "quantity", "measured", "reference", "error", "tolerance", "verdict",
              "wall (s)", "reference from"]  # fmt: skip
    parts.append(_table(header, body, text_cols=2))
    parts.append("<h2>How each band was set</h2><ul>")
    parts += [f"<li>{_e(r.get('study'))}, {_e(r.get('quantity'))}: {_e(r.get('basis'))}</li>"
              for r in rows if r.get("basis")]  # fmt: skip
    parts.append("</ul><h2>The runs</h2>")
    for name in dict.fromkeys(r.get("folder") for r in rows):
        run = folder / str(name)
        if not (run / "summary.json").is_file():
            parts.append(f"<p>{_e(name)}: no run folder.</p>")
            continue
        parts.append(f"<details><summary>{_e(name)}</summary>{_run_body(run, level=3)}</details>")
    return _page(f"isphflume validation ({meta.get('level')})", "\n".join(parts))


def write_report(folder: str | Path) -> Path:
    """Write ``folder/report.html`` for a run folder (``summary.json``) or a sweep folder
    (``sweep.csv``); return its path.  Raises :class:`ReportError` for any other folder."""
    folder = Path(folder)
    if not folder.is_dir():
        raise ReportError(f"'{folder}' is not a folder")
    if (folder / "validation.json").is_file():
        text = render_validation(folder)
    elif (folder / "sweep.csv").is_file():
        text = render_sweep(folder)
    elif (folder / "summary.json").is_file():
        text = render_run(folder)
    else:
        raise ReportError(
            f"'{folder}' is neither a run folder (no summary.json) nor a sweep folder"
            " (no sweep.csv)"
        )
    return write_text_atomic(folder / "report.html", text)
