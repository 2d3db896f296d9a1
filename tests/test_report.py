"""isphflume report: one self-contained HTML page for a run folder or a sweep folder, with
the case, the error tables and every figure the folder has, embedded and escaped."""

from __future__ import annotations

import base64
import json
import re

import pytest
from typer.testing import CliRunner

from isphflume.cli import app
from isphflume.report import write_report
from isphflume.sweep import parse_vary, run_sweep

runner = CliRunner()

TINY = [
    "resolution.dx=0.05",
    "time.end=0.3",
    "output.vtk=false",
    "flume.length_factor=10",
    "measure.gauges=[0.5]",
    "measure.profile_stations=[0.5]",
    "measure.snapshot_times=[0.3]",
]

PNG_1x1 = base64.b64decode(
    "iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mNk+M9QDwADhgGAWjR9awAAAABJRU5ErkJggg=="
)


pytestmark = pytest.mark.usefixtures("one_numba_thread")


def _images(page: str) -> list[bytes]:
    return [base64.b64decode(m) for m in re.findall(r'src="data:image/png;base64,([^"]+)"', page)]


def _self_contained(page: str) -> None:
    assert page.startswith("<!DOCTYPE html>")
    assert not re.search(r"""(src|href)=["'](?!data:)""", page), "a reference outside the page"


@pytest.fixture(scope="module")
def run_folder(tmp_path_factory):
    """A tiny solitary run with its figures, through `isphflume run`."""
    out = tmp_path_factory.mktemp("run") / "run"
    sets = [a for item in [*TINY, "output.figures=true"] for a in ("--set", item)]
    result = runner.invoke(app, ["run", "solitary", "--out", str(out), *sets, "--quiet"])
    assert result.exit_code == 0, result.output
    return out


def test_run_report_holds_every_figure_and_the_case(run_folder):
    result = runner.invoke(app, ["report", str(run_folder)])
    assert result.exit_code == 0, result.output
    path = run_folder / "report.html"
    assert result.stdout.strip() == f"report: {path}"
    page = path.read_text()
    _self_contained(page)
    pngs = sorted(run_folder.rglob("*.png"))
    assert len(pngs) >= 5  # figs 5, 6, 7, 9, 10, 11 and the crest track at this size
    assert sorted(_images(page)) == sorted(p.read_bytes() for p in pngs)
    for p in pngs:
        assert f"<figcaption>{p.relative_to(run_folder).as_posix()}</figcaption>" in page
    # the case, escaped (its strings are quoted in TOML)
    assert "name = &quot;solitary&quot;" in page
    assert "dx = 0.05" in page
    summary = json.loads((run_folder / "summary.json").read_text())
    assert "completed" in page
    assert f"<td>{summary['steps']}</td>" in page
    # the error tables: snapshots (height, profile), velocity profiles, flume against theory
    assert "height error (%)" in page and "profile RMS error" in page
    assert "peak paddle velocity" in page and "decay coefficient" in page


def test_report_escapes_what_it_shows(tmp_path):
    folder = tmp_path / "odd"
    (folder / "figures").mkdir(parents=True)
    (folder / "figures" / "a.png").write_bytes(PNG_1x1)
    (folder / "summary.json").write_text(
        json.dumps(
            {
                "status": "failed",
                "reason": "<script>alert(1)</script> & more",
                "kind": "hydrostatic",
                "steps": 3,
                "pressure_error_rel": 0.0123,
            }
        )
    )
    page = write_report(folder).read_text()
    _self_contained(page)
    assert "<script>" not in page
    assert "&lt;script&gt;alert(1)&lt;/script&gt; &amp; more" in page
    assert "hydrostatic pressure error" in page and "0.0123" in page
    assert _images(page) == [PNG_1x1]


def test_report_of_another_folder_is_one_error_line(tmp_path):
    result = runner.invoke(app, ["report", str(tmp_path)])
    assert result.exit_code == 2
    assert result.stderr.strip().startswith("error: ")
    assert "neither a run folder" in result.stderr
    assert not (tmp_path / "report.html").exists()


def test_sweep_report_holds_the_table_and_every_figure(tmp_path):
    out = tmp_path / "sweep"
    result = run_sweep(
        "solitary",
        [*TINY, "output.figures=true"],
        [parse_vary("wave.epsilon=0.2,0.3")],
        out,
        workers=1,
        progress=False,
    )
    assert [o["status"] for o in result.outcomes] == ["completed", "completed"]
    page = write_report(out).read_text()
    _self_contained(page)
    pngs = sorted(out.rglob("*.png"))
    assert {"fig12.png", "fig13.png"} <= {p.name for p in pngs}
    assert len(pngs) > 2 + 2 * 5  # the sweep's two and each run's own
    assert sorted(_images(page)) == sorted(p.read_bytes() for p in pngs)
    assert "sweep.csv, 2 runs" in page
    for name in ("epsilon=0.2", "epsilon=0.3"):
        assert f"<summary>{name} &mdash; completed</summary>" in page
    assert "Errors (%)" in page and "F vs exact" in page
