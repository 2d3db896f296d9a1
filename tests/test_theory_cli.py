"""isphflume theory CLI: JSON keys, sweep outputs, one-line errors with exit 2."""

import csv
import json

import pytest
from typer.testing import CliRunner

from isphflume.theory.cli import KEYS, app, parse_range
from isphflume.theory.solitary import SolitaryWave

runner = CliRunner()


def test_solitary_json_has_exactly_the_keys():
    result = runner.invoke(app, ["solitary", "--depth", "0.3", "--epsilon", "0.4", "--json"])
    assert result.exit_code == 0, result.output
    numbers = json.loads(result.stdout)
    assert set(numbers) == set(KEYS)
    wave = SolitaryWave(0.3, 0.4)
    assert numbers["celerity"] == pytest.approx(wave.celerity)
    assert numbers["decay_coefficient"] == pytest.approx(2 * wave.alpha)
    assert numbers["paddle_velocity_max"] == pytest.approx(wave.celerity * 0.4 / 1.4)
    assert result.stderr == ""


def test_solitary_table():
    result = runner.invoke(app, ["solitary", "--depth", "0.2", "--epsilon", "0.2", "--order", "1"])
    assert result.exit_code == 0, result.output
    for key in KEYS:
        assert key in result.stdout


def test_warning_past_series_range():
    result = runner.invoke(app, ["solitary", "--depth", "0.3", "--epsilon", "0.6", "--json"])
    assert result.exit_code == 0
    json.loads(result.stdout)  # stdout stays clean JSON
    assert result.stderr.startswith("warning:") and "0.5" in result.stderr


@pytest.mark.parametrize(
    "args, option",
    [
        (["--depth", "0.3", "--epsilon", "0"], "--epsilon"),
        (["--depth", "0.3", "--epsilon", "-0.2"], "--epsilon"),
        (["--depth", "0.3", "--epsilon", "0.9"], "--epsilon"),
        (["--depth", "0", "--epsilon", "0.3"], "--depth"),
        (["--depth", "-1", "--epsilon", "0.3"], "--depth"),
        (["--depth", "abc", "--epsilon", "0.3"], "--depth"),
        (["--depth", "0.3", "--epsilon", "nan"], "--epsilon"),
        (["--depth", "0.3", "--epsilon", "0.3", "--order", "2"], "--order"),
        (["--depth", "0.3", "--epsilon", "0.3", "--start-fraction", "0"], "--start-fraction"),
    ],
)
def test_bad_input_one_line_exit_2(args, option):
    result = runner.invoke(app, ["solitary", *args, "--json"])
    assert result.exit_code == 2
    assert isinstance(result.exception, SystemExit)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("error: ") and option in lines[0]
    assert "Traceback" not in result.output
    assert result.stdout == ""


def test_parse_range():
    values = parse_range("0.1:0.6:0.05")
    assert len(values) == 11 and values[0] == 0.1 and values[-1] == 0.6
    assert parse_range("0.1,0.25") == [0.1, 0.25]


@pytest.mark.parametrize("text", ["0.1:0.9:0.1", "0.5:0.1:0.1", "0.1:0.2", "0.1,x"])
def test_sweep_bad_range(text, tmp_path):
    result = runner.invoke(
        app, ["sweep", "--depth", "0.3", "--epsilon", text, "--out", str(tmp_path)]
    )
    assert result.exit_code == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: --epsilon")


def test_sweep_writes_csv_and_figures(tmp_path):
    out = tmp_path / "sweep"
    result = runner.invoke(
        app, ["sweep", "--depth", "0.3", "--epsilon", "0.1:0.3:0.1", "--out", str(out)]
    )
    assert result.exit_code == 0, result.output
    with (out / "theory_sweep.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert [float(r["epsilon"]) for r in rows] == [0.1, 0.2, 0.3]
    assert list(rows[0]) == ["epsilon", *KEYS]
    assert float(rows[2]["froude"]) == pytest.approx(SolitaryWave(0.3, 0.3).froude, rel=1e-9)
    for name in ("fig6_paddle_motion", "fig12_stroke_velocity", "fig13_froude_decay"):
        png = out / f"{name}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
