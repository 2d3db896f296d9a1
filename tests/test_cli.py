"""The command line: errors are one line and exit 2, nothing is written before the case is
valid, run folders are never silently overwritten; the progress bar is cheap and quiet."""

from __future__ import annotations

import io
import subprocess
import sys
import types
from pathlib import Path
from types import SimpleNamespace

import pytest
from rich.console import Console
from typer.testing import CliRunner

from isphflume import config
from isphflume.cli import app
from isphflume.output.files import read_json, write_json_atomic
from isphflume.progress import RunProgress

runner = CliRunner()


@pytest.fixture
def in_tmp(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.chdir(tmp_path)
    return tmp_path


@pytest.fixture
def fake_sim(monkeypatch: pytest.MonkeyPatch) -> SimpleNamespace:
    """A stand-in for ``isphflume.simulation`` whose ``run`` behaves as the contract says."""
    calls = SimpleNamespace(runs=[], behaviour="ok")

    def run(case, folder, progress=None, log=None):
        calls.runs.append((case, Path(folder)))
        log.info("fake run of %s", case.name)
        for step in range(1, 6):
            progress(
                {
                    "time": step * case.time.end / 5,
                    "end": case.time.end,
                    "step": step,
                    "dt": case.time.end / 5,
                    "ppe_iterations": 7,
                    "wall_seconds": 0.01 * step,
                }
            )
        if calls.behaviour == "interrupt":
            raise KeyboardInterrupt
        if calls.behaviour == "crash":
            raise RuntimeError("particles left the domain")
        summary = {
            "status": "ok",
            "steps": 5,
            "n_particles": 1234,
            "wall_seconds": 0.05,
            "pressure_error_rel": 0.0123,
            "max_speed": float("nan"),
        }
        write_json_atomic(Path(folder) / "summary.json", summary)
        return summary

    module = types.ModuleType("isphflume.simulation")
    module.run = run
    monkeypatch.setitem(sys.modules, "isphflume.simulation", module)
    return calls


def error_lines(result) -> list[str]:
    return [line for line in result.stderr.splitlines() if line.strip()]


def assert_one_line_error(result, code: int = 2) -> str:
    assert result.exit_code == code, result.output
    assert "Traceback" not in result.output
    lines = error_lines(result)
    assert len(lines) == 1, lines
    assert lines[0].startswith("error: ")
    return lines[0]


# ----------------------------------------------------------------------------- bad input


BAD_RUNS = {
    "unknown case": (["run", "nope"], "nope"),
    "missing file": (["run", "missing.toml"], "not found"),
    "negative depth": (["run", "hydrostatic", "--set", "tank.water_depth=-1"], "water_depth"),
    "unknown key": (["run", "hydrostatic", "--set", "tank.bogus=1"], "tank.bogus"),
    "wrong type": (["run", "dambreak", "--set", "time.end=soon"], "time.end"),
    "no equals": (["run", "hydrostatic", "--set", "time.end"], "key=value"),
    "zero end": (["run", "hydrostatic", "--set", "time.end=0"], "time.end"),
    "dx too big": (["run", "hydrostatic", "--set", "resolution.dx=0.5"], "resolution.dx"),
}


@pytest.mark.parametrize("args,needle", BAD_RUNS.values(), ids=BAD_RUNS.keys())
def test_bad_input_is_one_line_exit_2_and_writes_nothing(in_tmp, fake_sim, args, needle):
    result = runner.invoke(app, args)
    line = assert_one_line_error(result)
    assert needle in line
    assert fake_sim.runs == []
    assert list(in_tmp.iterdir()) == []  # no ./runs folder, nothing at all


def test_malformed_toml_file(in_tmp, fake_sim):
    (in_tmp / "bad.toml").write_text('kind = "hydrostatic"\n[tank\nlength = 1\n')
    line = assert_one_line_error(runner.invoke(app, ["run", "bad.toml"]))
    assert "not valid TOML" in line
    assert sorted(p.name for p in in_tmp.iterdir()) == ["bad.toml"]


def test_usage_errors_exit_2(in_tmp):
    for args in (["run"], ["nonsense-command"], ["run", "hydrostatic", "--bogus-option"]):
        result = runner.invoke(app, args)
        assert result.exit_code == 2, (args, result.output)
        assert "Traceback" not in result.output


def test_missing_solver_is_an_error_before_any_folder(in_tmp, monkeypatch):
    monkeypatch.setitem(sys.modules, "isphflume.simulation", None)  # import fails
    assert_one_line_error(runner.invoke(app, ["run", "hydrostatic"]), code=1)
    assert list(in_tmp.iterdir()) == []


def test_existing_folder_without_force_is_untouched(in_tmp, fake_sim):
    out = in_tmp / "old"
    out.mkdir()
    (out / "summary.json").write_text('{"old": true}')
    (out / "case.toml").write_text("# old case\n")
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    line = assert_one_line_error(runner.invoke(app, ["run", "hydrostatic", "--out", str(out)]))
    assert "--force" in line and str(out) in line
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert fake_sim.runs == []


# ----------------------------------------------------------------------------- a run


def test_run_writes_the_folder(in_tmp, fake_sim):
    out = in_tmp / "r1"
    result = runner.invoke(
        app, ["run", "hydrostatic", "--out", str(out), "--set", "time.end=0.5", "--quiet"]
    )
    assert result.exit_code == 0, result.output
    assert len(fake_sim.runs) == 1
    case, folder = fake_sim.runs[0]
    assert folder == out and case.time.end == 0.5
    # the resolved case is saved and loads back to the same Case
    assert config.load_case(out / "case.toml") == case
    assert read_json(out / "summary.json")["steps"] == 5
    assert "fake run of hydrostatic" in (out / "run.log").read_text()
    # a short result on stdout
    assert str(out) in result.stdout
    assert "status: ok" in result.stdout
    assert "n_particles: 1234" in result.stdout
    assert "pressure_error_rel: 0.0123" in result.stdout
    assert "max_speed: nan" in result.stdout  # shown, not hidden: NaN means trouble


def test_run_default_folder_under_runs(in_tmp, fake_sim):
    result = runner.invoke(app, ["run", "dambreak"])  # with the progress bar
    assert result.exit_code == 0, result.output
    (folder,) = (in_tmp / "runs").iterdir()
    assert folder.name.startswith("dambreak-")
    assert (folder / "case.toml").is_file()


def test_run_case_file(in_tmp, fake_sim):
    text = config.to_toml(config.load_case("hydrostatic", ["name=mine"]))
    (in_tmp / "mine.toml").write_text(text)
    result = runner.invoke(app, ["run", "mine.toml", "-q", "-o", "out"])
    assert result.exit_code == 0, result.output
    assert fake_sim.runs[0][0].name == "mine"


def test_force_replaces_run_outputs_only(in_tmp, fake_sim):
    out = in_tmp / "r"
    out.mkdir()
    (out / "summary.json").write_text('{"old": true}')
    (out / "notes.txt").write_text("mine")
    result = runner.invoke(app, ["run", "hydrostatic", "-o", str(out), "--force", "-q"])
    assert result.exit_code == 0, result.output
    assert read_json(out / "summary.json")["status"] == "ok"
    assert (out / "notes.txt").read_text() == "mine"


def test_interrupt_exits_130_and_names_the_folder(in_tmp, fake_sim):
    fake_sim.behaviour = "interrupt"
    out = in_tmp / "r"
    result = runner.invoke(app, ["run", "hydrostatic", "-o", str(out), "-q"])
    assert result.exit_code == 130
    assert "interrupted" in result.stderr and str(out) in result.stderr
    assert "Traceback" not in result.output
    assert (out / "case.toml").is_file()
    assert "interrupted" in (out / "run.log").read_text()


def test_crash_exits_1_with_traceback_in_run_log(in_tmp, fake_sim):
    fake_sim.behaviour = "crash"
    out = in_tmp / "r"
    line = assert_one_line_error(
        runner.invoke(app, ["run", "hydrostatic", "-o", str(out), "-q"]), 1
    )
    assert "particles left the domain" in line and "run.log" in line
    log = (out / "run.log").read_text()
    assert "Traceback" in log and "RuntimeError" in log


# ----------------------------------------------------------------------------- other commands


def test_cases_lists_builtins_with_description():
    result = runner.invoke(app, ["cases"])
    assert result.exit_code == 0
    lines = dict(line.split(None, 1) for line in result.stdout.splitlines())
    assert {"hydrostatic", "dambreak"} <= set(lines)
    assert lines["hydrostatic"].startswith("Still water")
    assert set(lines) == set(config.builtin_cases())


def test_version_and_help():
    assert runner.invoke(app, ["--version"]).stdout.startswith("isphflume ")
    result = runner.invoke(app, [])
    assert "run" in result.output and "cases" in result.output


def test_theory_is_mounted_when_present():
    pytest.importorskip("isphflume.theory.cli")
    result = runner.invoke(app, ["theory", "--help"])
    assert result.exit_code == 0, result.output


def fresh_app_with_theory(monkeypatch, module):
    import typer

    from isphflume import cli

    monkeypatch.setitem(sys.modules, "isphflume.theory.cli", module)
    target = typer.Typer(no_args_is_help=True, add_completion=False)
    target.command()(cli.cases)
    cli._mount_theory(target)
    return target


def test_theory_app_is_mounted(monkeypatch):
    import typer

    module = types.ModuleType("isphflume.theory.cli")
    module.app = typer.Typer()

    @module.app.command()
    def solitary(depth: float = 0.2) -> None:
        typer.echo(f"C for h={depth}")

    result = runner.invoke(
        fresh_app_with_theory(monkeypatch, module), ["theory", "solitary", "--depth", "0.3"]
    )
    assert result.exit_code == 0, result.output
    assert "C for h=0.3" in result.stdout


def test_broken_theory_module_does_not_break_the_cli(monkeypatch):
    broken = types.ModuleType("isphflume.theory.cli")  # no `app`: the import fails
    target = fresh_app_with_theory(monkeypatch, broken)
    assert runner.invoke(target, ["cases"]).exit_code == 0
    line = assert_one_line_error(runner.invoke(target, ["theory", "solitary", "--x", "1"]), 1)
    assert "theory commands cannot be loaded" in line


def test_real_process_error_is_one_line(tmp_path):
    """Outside CliRunner: the console script's stderr and exit code."""
    proc = subprocess.run(
        [sys.executable, "-m", "isphflume.cli", "run", "hydrostatic", "--set", "time.end=-1"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=60,
    )
    assert proc.returncode == 2
    assert proc.stderr.strip().count("\n") == 0 and proc.stderr.startswith("error: time.end")
    assert list(tmp_path.iterdir()) == []


# ----------------------------------------------------------------------------- progress bar


def test_progress_shows_latest_state():
    buf = io.StringIO()
    console = Console(file=buf, force_terminal=True, width=160)
    with RunProgress(2.0, console=console) as bar:
        bar.update({"time": 0.5, "step": 3, "dt": 1e-3, "ppe_iterations": 11})
        bar.update(
            SimpleNamespace(
                time=1.0, end=2.0, step=42, dt=2.5e-3, ppe_iterations=9, wall_seconds=1.0
            )
        )
    text = buf.getvalue()
    assert "step 42" in text and "PPE 9" in text and "t = 1 / 2 s" in text


def test_progress_disabled_and_cheap():
    import time

    with RunProgress(1.0, enabled=False) as bar:
        bar.update({"time": 0.5})
        assert bar.last == {}
    console = Console(file=io.StringIO(), force_terminal=True)
    with RunProgress(1.0, console=console) as bar:
        t0 = time.perf_counter()
        for i in range(20_000):
            bar.update({"time": i / 20_000, "step": i, "dt": 5e-5, "ppe_iterations": 10})
        per_call = (time.perf_counter() - t0) / 20_000
    assert per_call < 1e-4  # well under a step's cost
