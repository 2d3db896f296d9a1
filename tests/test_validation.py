"""isphflume validate: rows against cited references, and a failing row fails the build."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from isphflume import validation
from isphflume.cli import app

# a still tank so small it runs in about a second
TANK = ("tank.length=0.2", "tank.height=0.2", "tank.water_depth=0.1", "resolution.dx=0.02",
        "time.end=0.05", "output.vtk=false", "output.figures=false")  # fmt: skip


def _study(reference: float) -> validation.Study:
    """The tank's largest speed against ``reference`` m/s, within 1e-3 m/s."""
    check = validation.Check(
        "largest fluid speed",
        lambda s: (s["max_speed"], reference),
        "m/s",
        "still water: 0",
        "difference",
        -1e-3,
        1e-3,
        "test",
    )
    return validation.Study("tiny tank", "hydrostatic", TANK, (check,))


@pytest.mark.parametrize("reference, code", [(0.0, 0), (0.5, 1)])
def test_validate_fails_the_build_when_a_row_fails(reference, code, tmp_path, monkeypatch,
                                                   one_numba_thread):  # fmt: skip
    monkeypatch.setitem(validation.SUITES, "quick", (_study(reference),))
    result = CliRunner().invoke(app, ["validate", "--quick", "--out", str(tmp_path)])
    assert result.exit_code == code, result.output
    page = (tmp_path / "validation.md").read_text()
    assert page == result.stdout
    row = next(line for line in page.splitlines() if line.startswith("| tiny tank"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[1] == "largest fluid speed" and cells[-1] == "still water: 0"
    assert cells[5] == "-0.001 .. +0.001 m/s"
    assert cells[6] == ("pass" if code == 0 else "**FAIL**")
    assert float(cells[7]) > 0  # the run's wall time, s
    if code:
        assert "error: 1 validation row(s) failed" in result.stderr
        assert "0 of 1 rows pass" in page
    # the same rows as data, and as a page with the run's section
    data = json.loads((tmp_path / "validation.json").read_text())
    assert data["passed"] == (code == 0) and data["rows"][0]["tolerance"] == cells[5]
    assert data["rows"][0]["citation"] == "still water: 0"
    html = (tmp_path / "report.html").read_text()
    assert ("0 of 1 rows pass" if code else "1 of 1 rows pass") in html
    assert "<summary>tiny_tank</summary>" in html and "largest fluid speed" in html


def test_a_run_that_fails_fails_its_rows(tmp_path, monkeypatch):
    bad = validation.Study("broken", "hydrostatic", ("tank.bogus=1",), _study(0.0).checks)
    result = validation.run_suite([bad], tmp_path, "test")
    assert not result.passed
    assert "unknown key 'tank.bogus'" in result.rows[0].note


def test_the_suites_cite_every_reference_and_state_every_band():
    for study in validation.QUICK + validation.FULL:
        for check in study.checks:
            assert check.citation and check.basis.startswith(("measured", "README"))
            assert check.lo < check.hi


def test_the_end_of_a_run_says_what_it_found(tmp_path, one_numba_thread):
    out = tmp_path / "tank"
    sets = [a for s in TANK for a in ("--set", s)]
    result = CliRunner().invoke(app, ["run", "hydrostatic", "--out", str(out), "-q", *sets])
    assert result.exit_code == 0, result.output
    assert "pressure error, relative L2" in result.stdout
    assert "largest speed" in result.stdout and "still water: 0" in result.stdout
    assert "netCDF: budget.nc" in result.stdout
    assert f"report: isphflume report {out}" in result.stdout
