"""One self-contained HTML page for a run folder or a sweep folder.

    isphflume report DIR        ->  DIR/report.html

A run folder (it has ``summary.json``) gives: the status and the reason of a failure, the
resolved case (``case.toml``), the run's numbers (particles, steps, simulated and wall time,
mean time step and PPE iterations), the theory and the errors against it (for a solitary
wave: celerity, crest height and profile errors at each snapshot, velocity-profile errors
at each station, height loss in propagation, and the flume's peak paddle velocity and tail
decay coefficients from :func:`isphflume.sweep.flume_measurements`; for the tank cases their
pressure error or surge-front speed), any other scalar in the summary, and every PNG under
the folder.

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
import html
import math
from collections.abc import Iterable, Sequence
from datetime import datetime
from pathlib import Path
from typing import Any

from isphflume import __version__
from isphflume.output.files import read_json, write_text_atomic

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


def _e(value: Any) -> str:
    return html.escape(str(value), quote=True)


def _num(value: Any, digits: int = 4) -> str:
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return f"{value:.{digits}g}" if math.isfinite(value) else "-"
    return _e(value)


def _table(header: Sequence[str], rows: Iterable[Sequence[Any]], text_cols: int = 1) -> str:
    """An HTML table; the first ``text_cols`` columns are left-aligned text."""
    head = "".join(
        f'<th class="text">{_e(h)}</th>' if i < text_cols else f"<th>{_e(h)}</th>"
        for i, h in enumerate(header)
    )
    body = []
    for row in rows:
        cells = []
        for i, v in enumerate(row):
            cls = ' class="text"' if i < text_cols else ""
            cells.append(f"<td{cls}>{_num(v) if i >= text_cols else _e(v)}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    return (
        '<div class="scroll"><table><thead><tr>'
        + head
        + "</tr></thead><tbody>"
        + "".join(body)
        + "</tbody></table></div>"
    )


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
    ("amg_builds", "AMG hierarchies built", ""),
    ("max_speed", "largest fluid speed at the end", "m/s"),
)

_THEORY_KEYS = (
    ("celerity", "celerity C", "m/s"),
    ("froude", "Froude number F = C/sqrt(gh)", "-"),
    ("alpha", "alpha", "-"),
    ("height", "wave height H", "m"),
    ("stroke", "paddle stroke", "m"),
    ("paddle_velocity_max", "peak paddle velocity", "m/s"),
    ("duration", "paddle motion duration", "s"),
    ("decay_coefficient", "decay coefficient 2 alpha", "-"),
)

# Summary keys that are series or nested tables, shown elsewhere or not at all.
_NOT_SCALARS = {"case", "status", "reason", "theory", "measured"}


def _sorted_by_number(mapping: dict[str, Any]) -> list[tuple[str, Any]]:
    def key(kv: tuple[str, Any]) -> tuple[float, str]:
        try:
            return float(kv[0]), kv[0]
        except ValueError:
            return math.inf, kv[0]

    return sorted(mapping.items(), key=key)


def _solitary_sections(folder: Path, summary: dict[str, Any]) -> str:
    theory = summary.get("theory") or {}
    measured = summary.get("measured") or {}
    parts = ["<h3>Theory (Grimshaw wave, Goring paddle)</h3>"]
    parts.append(
        _table(
            ["quantity", "unit", "value"],
            [(label, unit, theory.get(k)) for k, label, unit in _THEORY_KEYS if k in theory],
            text_cols=2,
        )
    )
    flume = _flume_numbers(folder, summary)
    parts.append("<h3>Flume against theory</h3>")
    rows = [
        ("celerity (crest track)", "m/s", theory.get("celerity"), measured.get("celerity")),
        ("stroke", "m", theory.get("stroke"), measured.get("stroke")),
        (
            "peak paddle velocity (finite differences of the recorded stroke)",
            "m/s",
            theory.get("paddle_velocity_max"),
            flume.get("paddle_velocity_max"),
        ),
        ("Froude number", "-", theory.get("froude"), flume.get("froude")),
        (
            "decay coefficient, ahead of the crest (ln eta fit)",
            "-",
            theory.get("decay_coefficient"),
            flume.get("decay_ahead"),
        ),
        (
            "decay coefficient, behind the crest (ln eta fit)",
            "-",
            theory.get("decay_coefficient"),
            flume.get("decay_behind"),
        ),
        (
            "decay coefficient: the same fit of the theory profile",
            "-",
            theory.get("decay_coefficient"),
            flume.get("decay_theory_fit"),
        ),
    ]
    parts.append(
        _table(
            ["quantity", "unit", "theory", "flume", "error (%)"],
            [(*r, _percent(r[3], r[2])) for r in rows],
            text_cols=2,
        )
    )
    if flume.get("decay_snapshot_t") is not None and math.isfinite(flume["decay_snapshot_t"]):
        from isphflume.sweep import DECAY_WINDOW

        parts.append(
            f"<p>Decay fits on the snapshot at t = {_num(flume['decay_snapshot_t'])} s:"
            f" ln eta = -beta X + c on each side of the crest, from the crest out to the"
            f" first point below {DECAY_WINDOW['lo']:g} H, keeping"
            f" {DECAY_WINDOW['lo']:g} H &lt; eta &lt; {DECAY_WINDOW['hi']:g} H"
            f" (H the measured crest height, {_num(flume.get('crest_height'))} m).</p>"
        )
    if "celerity_error_percent" in measured:
        parts.append(
            f"<p>Celerity error against theory: {_num(measured['celerity_error_percent'])} %."
            + (
                f" The wave is taken as formed at t = {_num(measured['time_of_formation'])} s,"
                f" crest height then {_num(measured.get('height_at_formation'))} m."
                if measured.get("time_of_formation") is not None
                else ""
            )
            + "</p>"
        )
    snaps = summary.get("snapshots") or {}
    herr = measured.get("height_error_percent") or {}
    perr = measured.get("profile_rms_error") or {}
    times = [t for t, _ in _sorted_by_number({**herr, **perr, **snaps})]
    if times:
        parts.append("<h3>Free-surface snapshots</h3>")
        parts.append(
            _table(
                [
                    "t (s)",
                    "crest x (m)",
                    "crest x, theory (m)",
                    "crest height (m)",
                    "height error (%)",
                    "profile RMS error (/H)",
                ],
                [
                    (
                        t,
                        (snaps.get(t) or {}).get("x_crest"),
                        (snaps.get(t) or {}).get("x_crest_theory"),
                        (snaps.get(t) or {}).get("height"),
                        herr.get(t),
                        perr.get(t),
                    )
                    for t in times
                ],
            )
        )
    verr = measured.get("velocity_profile_error") or {}
    if verr:
        parts.append("<h3>Velocity profiles (RMS error / max |u_theory|)</h3>")
        parts.append(
            _table(
                ["station x (m)", "taken at t (s)", "error u", "error w"],
                [(x, v.get("t"), v.get("u"), v.get("w")) for x, v in _sorted_by_number(verr)],
            )
        )
    loss = measured.get("height_loss_percent") or {}
    if loss:
        parts.append("<h3>Crest height after formation (change from formation, %)</h3>")
        parts.append(_table(["t (s)", "height change (%)"], _sorted_by_number(loss)))
    return "\n".join(parts)


def _percent(value: Any, reference: Any) -> float | None:
    try:
        v, r = float(value), float(reference)
    except (TypeError, ValueError):
        return None
    if not (math.isfinite(v) and math.isfinite(r)) or r == 0:
        return None
    return 100.0 * (v - r) / r


def _flume_numbers(folder: Path, summary: dict[str, Any]) -> dict[str, float]:
    """The flume's peak paddle velocity, Froude number and tail decay, or {} if the case
    cannot be read (see isphflume.sweep.flume_measurements)."""
    try:
        from isphflume.config import load_case
        from isphflume.sweep import flume_measurements

        case = load_case(folder / "case.toml")
        if case.kind != "solitary":
            return {}
        return flume_measurements(summary, case)
    except Exception:
        return {}


def _tank_sections(summary: dict[str, Any]) -> str:
    labels = {
        "pressure_error_rel": "hydrostatic pressure error (relative L2)",
        "front_speed": "surge-front speed (m/s)",
        "front_speed_over_ritter": "front speed / Ritter's 2 sqrt(g H)",
    }
    rows = [(labels[k], summary[k]) for k in labels if k in summary]
    if not rows:
        return ""
    out = "<h3>Errors against theory</h3>"
    if summary.get("theory"):
        out += f"<p>Theory: {_e(summary['theory'])}.</p>"
    return out + _table(["quantity", "value"], rows)


def _run_body(folder: Path, level: int = 2) -> str:
    h = f"h{level}"
    try:
        summary = read_json(folder / "summary.json")
    except (OSError, ValueError) as err:
        summary = {"status": "unreadable", "reason": f"summary.json: {err}"}
    if not isinstance(summary, dict):
        summary = {"status": "unreadable", "reason": "summary.json is not a JSON object"}
    parts = [_status(summary)]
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
    if summary.get("kind") == "solitary" or "measured" in summary:
        parts.append(_solitary_sections(folder, summary))
    else:
        parts.append(_tank_sections(summary) or "<p>None recorded.</p>")
    shown |= {"pressure_error_rel", "front_speed", "front_speed_over_ritter"}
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


def _f(text: str | None) -> float | None:
    try:
        v = float(text) if text not in (None, "") else None
    except ValueError:
        return None
    return v if v is not None and math.isfinite(v) else None


def _error_table(rows: list[dict[str, str]]) -> str:
    """Flume against theory and against the exact values, in percent, per run."""
    pairs = (
        ("stroke vs theory", "flume_stroke_m", "theory_stroke_m"),
        (
            "peak paddle velocity vs theory",
            "flume_paddle_velocity_max_m_s",
            "theory_paddle_velocity_max_m_s",
        ),
        ("celerity vs theory", "flume_celerity_m_s", "theory_celerity_m_s"),
        ("F vs exact", "flume_froude", "exact_froude"),
        ("theory F vs exact", "theory_froude", "exact_froude"),
        ("decay ahead vs exact", "flume_decay_ahead", "exact_decay_stokes"),
        ("decay behind vs exact", "flume_decay_behind", "exact_decay_stokes"),
        ("decay ahead vs same fit of theory", "flume_decay_ahead", "theory_decay_ln_fit"),
        ("decay behind vs same fit of theory", "flume_decay_behind", "theory_decay_ln_fit"),
    )
    if not rows or "flume_froude" not in rows[0]:
        return ""
    body = [
        (
            r.get("name", ""),
            r.get("status", ""),
            *(_percent(_f(r.get(a)), _f(r.get(b))) for _, a, b in pairs),
        )
        for r in rows
    ]
    return "<h2>Errors (%)</h2>" + _table(["run", "status", *(p[0] for p in pairs)], body, 2)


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
    parts.append(_error_table(rows))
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


def write_report(folder: str | Path) -> Path:
    """Write ``folder/report.html`` for a run folder (``summary.json``) or a sweep folder
    (``sweep.csv``); return its path.  Raises :class:`ReportError` for any other folder."""
    folder = Path(folder)
    if not folder.is_dir():
        raise ReportError(f"'{folder}' is not a folder")
    if (folder / "sweep.csv").is_file():
        text = render_sweep(folder)
    elif (folder / "summary.json").is_file():
        text = render_run(folder)
    else:
        raise ReportError(
            f"'{folder}' is neither a run folder (no summary.json) nor a sweep folder"
            " (no sweep.csv)"
        )
    return write_text_atomic(folder / "report.html", text)
