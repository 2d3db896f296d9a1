"""Runs that survive: a checkpoint is always there, a resumed run ends exactly where an
uninterrupted one does, SIGINT stops cleanly, SIGKILL loses nothing but the steps since
the last checkpoint, and a blow-up keeps the last good checkpoint.

Resumed and uninterrupted runs are compared bit for bit (np.array_equal, and summary
numbers with ==): the same machine and numba thread count make a run deterministic, and
a checkpoint holds everything a step depends on (particles, time, the last step's
acceleration, the matrix the AMG hierarchy was built from).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from isphflume.cli import app
from isphflume.config import load_case
from isphflume.output import checkpoint as ckpt
from isphflume.simulation import RunInterrupted, SimulationError, resume, run

# A solitary flume so coarse it runs in about a second: the paddle, the probe's records
# (crest, snapshots, velocity profiles) and .vtu entries all go through a checkpoint.
SOLITARY = [
    "resolution.dx=0.05",
    "time.end=2.0",  # the crest passes the 1 m station at 1.9 s (dx = h/4)
    "output.figures=false",
    "output.snapshot_interval=0.3",
    "output.checkpoint_interval=0.2",
    "measure.snapshot_times=[0.5, 1.0]",
    "measure.profile_time=0.3",
    "measure.profile_stations=[1.0]",
]
# A still tank that runs long enough (about 300 steps) to be killed in the middle.
TANK = [
    "resolution.dx=0.02",
    "time.end=1.5",
    "output.vtk=false",
    "output.figures=false",
    "output.checkpoint_interval=0.05",
]
# Keys of summary.json that differ between a resumed run and an uninterrupted one.
RUN_ONLY = ("wall_seconds", "resumed")


pytestmark = pytest.mark.usefixtures("one_numba_thread")


def _summary(folder: Path) -> dict:
    return json.loads((folder / "summary.json").read_text())


def _same_numbers(a: dict, b: dict) -> None:
    """Two summary.json contents agree exactly but for the run's own wall time."""
    a = {k: v for k, v in a.items() if k not in RUN_ONLY}
    b = {k: v for k, v in b.items() if k not in RUN_ONLY}
    assert a.keys() == b.keys()
    for key in a:
        assert a[key] == b[key], key


def _same_particles(a: Path, b: Path) -> None:
    pa = ckpt.load_checkpoint(a)["flume"]["particles"]
    pb = ckpt.load_checkpoint(b)["flume"]["particles"]
    assert pa.keys() == pb.keys()
    for name in pa:
        assert np.array_equal(pa[name], pb[name]), name


def _interrupt_at(step: int):
    def progress(info):
        if info["step"] == step:
            signal.raise_signal(signal.SIGINT)

    return progress


@pytest.fixture(scope="module")
def solitary_reference(tmp_path_factory):
    folder = tmp_path_factory.mktemp("reference")
    case = load_case("solitary", SOLITARY)
    return folder, run(case, folder)


def test_run_writes_checkpoints_and_a_final_one(solitary_reference):
    folder, summary = solitary_reference
    state = ckpt.load_checkpoint(folder)
    assert state["flume"]["time"] == pytest.approx(2.0, abs=1e-12)
    assert state["flume"]["steps"] == summary["steps"]
    assert state["case_toml"] == (folder / "case.toml").read_text()
    assert summary["status"] == "completed" and summary["resumed"] is False
    assert not list(folder.glob(".checkpoint*.tmp"))


@pytest.mark.parametrize(
    ("setting", "carried"),
    [
        # the PPE's first guess reads the pressure of the step before the last
        ("solver.first_guess=extrapolated", "x0_before"),
        # the exact projection starts from 0 each step on that step's matrix and
        # V-cycle, and the next solve starts from p less its phi
        ("sph.projection=exact", "x0_offset"),
    ],
)
def test_resume_with_what_the_next_solve_reads_matches(tmp_path, setting, carried):
    # the checkpoint carries it, so the resumed run takes the same solves
    case = load_case("solitary", [*SOLITARY, "time.end=0.6", setting])
    reference = tmp_path / "reference"
    run(case, reference)
    folder = tmp_path / "stopped"
    with pytest.raises(RunInterrupted):
        run(case, folder, progress=_interrupt_at(40))
    assert ckpt.load_checkpoint(folder)["flume"]["solver"][carried] is not None
    resume(folder)
    _same_numbers(_summary(folder), _summary(reference))
    _same_particles(folder, reference)


@pytest.mark.parametrize("step", [1, 40, 150])
def test_sigint_then_resume_matches_an_uninterrupted_run(tmp_path, solitary_reference, step):
    reference, _ = solitary_reference
    case = load_case("solitary", SOLITARY)
    with pytest.raises(RunInterrupted) as info:
        run(case, tmp_path, progress=_interrupt_at(step))
    assert info.value.steps == step
    stopped = _summary(tmp_path)
    assert stopped["status"] == "interrupted"
    assert "isphflume run --resume" in stopped["reason"]
    state = ckpt.load_checkpoint(tmp_path)
    assert state["flume"]["steps"] == step
    assert state["flume"]["time"] == pytest.approx(info.value.time)

    summary = resume(tmp_path)
    assert summary["resumed"] is True
    _same_numbers(_summary(tmp_path), _summary(reference))
    assert summary["snapshots"] and summary["velocity_profiles"]  # the probe's records
    _same_particles(tmp_path, reference)
    assert (tmp_path / "gauges.csv").read_text() == (reference / "gauges.csv").read_text()
    # every .vtu of the series is listed once, as in the uninterrupted run
    assert (tmp_path / "particles.pvd").read_text() == (reference / "particles.pvd").read_text()


def test_interrupted_twice_still_matches(tmp_path, solitary_reference):
    reference, _ = solitary_reference
    with pytest.raises(RunInterrupted):
        run(load_case("solitary", SOLITARY), tmp_path, progress=_interrupt_at(30))
    with pytest.raises(RunInterrupted):
        resume(tmp_path, progress=_interrupt_at(90))
    resume(tmp_path)
    _same_numbers(_summary(tmp_path), _summary(reference))
    _same_particles(tmp_path, reference)


@pytest.mark.parametrize("dies_at", [1, 2])  # in the .npz's write, in the .json's
def test_a_write_that_dies_leaves_the_last_good_checkpoint(tmp_path, monkeypatch, dies_at):
    from isphflume.output import files

    ckpt.save_checkpoint(tmp_path, {"flume": {"time": 1.0, "x": np.arange(3.0)}})
    calls = []

    def dies(fd):
        calls.append(fd)
        if len(calls) == dies_at:
            os.write(fd, b"half a file")
            raise KeyboardInterrupt  # killed in the middle of the write

    monkeypatch.setattr(files.os, "fsync", dies)
    with pytest.raises(KeyboardInterrupt):
        ckpt.save_checkpoint(tmp_path, {"flume": {"time": 2.0, "x": np.arange(4.0)}})
    monkeypatch.undo()
    state = ckpt.load_checkpoint(tmp_path)
    assert state["flume"]["time"] == 1.0 and state["flume"]["x"].tolist() == [0.0, 1.0, 2.0]
    assert not list(tmp_path.glob(".checkpoint*.tmp"))
    ckpt.save_checkpoint(tmp_path, {"flume": {"time": 3.0}})  # the next one tidies up
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        p.name for p in ckpt.checkpoint_files(tmp_path)
    )


def test_no_or_broken_checkpoint_is_a_clear_error(tmp_path):
    with pytest.raises(ckpt.CheckpointError, match="no checkpoint"):
        ckpt.load_checkpoint(tmp_path)
    (tmp_path / ckpt.CHECKPOINT_NAME).write_bytes(b"\x80\x05garbage")
    with pytest.raises(ckpt.CheckpointError, match="cannot be read"):
        ckpt.load_checkpoint(tmp_path)
    result = CliRunner().invoke(app, ["run", "--resume", str(tmp_path)])
    assert result.exit_code == 2
    assert result.stderr.startswith("error: cannot resume")
    assert len(result.stderr.strip().splitlines()) == 1


def test_resume_refuses_a_checkpoint_of_another_case(tmp_path, solitary_reference):
    reference, _ = solitary_reference
    folder = tmp_path / "run"
    folder.mkdir()
    for path in ckpt.checkpoint_files(reference):
        (folder / path.name).write_bytes(path.read_bytes())
    (folder / "case.toml").write_text(
        (reference / "case.toml").read_text().replace("end = 2.0", "end = 2.1")
    )
    with pytest.raises(ckpt.CheckpointError, match="another case"):
        resume(folder)


def test_resume_takes_no_case_and_a_completed_run_is_left_alone(solitary_reference):
    reference, _ = solitary_reference
    result = CliRunner().invoke(app, ["run", "solitary", "--resume", str(reference)])
    assert result.exit_code == 2 and "--resume FOLDER takes no CASE" in result.stderr
    before = (reference / "summary.json").read_text()
    result = CliRunner().invoke(app, ["run", "--resume", str(reference)])
    assert result.exit_code == 0 and "already completed" in result.stdout
    assert (reference / "summary.json").read_text() == before


def test_blow_up_keeps_the_last_good_checkpoint(tmp_path):
    # eq. 20 with coefficients of 1 (4 and 10 times the defaults), dt up to 0.05 s and no
    # particle shifting: the surge blows up (measured: 'step 269, t = 1.0216 s: 1 fluid
    # particles left the tank (first: #38 at x = 0.3662 m, z = 12.02 m)'; at other commits
    # 'time step ... fell below time.dt_min', the blow-up being chaotic).  The eq15 preset,
    # the dam break's scheme when this was measured: the consistent scheme with its splash
    # rule (session 20) runs this case to its end
    case = load_case(
        "dambreak",
        [
            "sph.scheme=eq15",
            "resolution.dx=0.05",
            "time.cfl=1.0",
            "time.force=1.0",
            "time.dt_max=0.05",
            "sph.shifting=0",
            "time.end=2.0",
            "output.vtk=false",
            "output.figures=false",
            "output.checkpoint_interval=0.01",
        ],
    )
    with pytest.raises(SimulationError) as info:
        run(case, tmp_path)
    summary = _summary(tmp_path)
    assert summary["status"] == "failed"
    assert summary["reason"] == str(info.value)
    assert summary["reason"].startswith("step ")
    # says what failed: the particle and where, or the time step
    assert "left the tank (first: #" in summary["reason"] or "time.dt_min" in summary["reason"]
    state = ckpt.load_checkpoint(tmp_path)  # readable, and from before the blow-up
    assert state["flume"]["time"] == summary["last_checkpoint_time"]
    assert state["flume"]["time"] < summary["time"]
    assert all(np.isfinite(state["flume"]["particles"][k]).all() for k in ("x", "z", "u", "w"))


# ----------------------------------------------------------------------------- real signals


def _cli(*args: str) -> list[str]:
    return [sys.executable, "-m", "isphflume.cli", *args]


def _env() -> dict[str, str]:
    return {**os.environ, "NUMBA_NUM_THREADS": "1"}


def _start(folder: Path) -> subprocess.Popen:
    sets = [a for item in TANK for a in ("--set", item)]
    return subprocess.Popen(
        _cli("run", "hydrostatic", "--out", str(folder), *sets, "--quiet"),
        env=_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _wait_for_step(proc: subprocess.Popen, folder: Path, step: int, timeout: float = 120.0):
    """Wait until the checkpoint in ``folder`` is at ``step`` or later."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        assert proc.poll() is None, proc.communicate()
        try:
            if ckpt.load_checkpoint(folder)["flume"]["steps"] >= step:
                return
        except ckpt.CheckpointError:
            pass
        time.sleep(0.01)
    raise AssertionError(f"no checkpoint at step {step} within {timeout} s")


@pytest.fixture(scope="module")
def tank_reference(tmp_path_factory):
    folder = tmp_path_factory.mktemp("tank") / "run"
    proc = _start(folder)
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err
    return folder


def test_sigkill_at_several_moments_then_resume(tmp_path, tank_reference):
    folder = tmp_path / "run"
    proc = _start(folder)
    # killed just after a checkpoint, then a random moment into later steps (a kill may
    # land in a step, in a checkpoint write or in a .vtu write); the tank's 1.5 s take
    # 219 steps (measured)
    for step, delay in [(20, 0.0), (100, 0.137), (180, 0.05)]:
        _wait_for_step(proc, folder, step)
        time.sleep(delay)
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        assert proc.returncode == -signal.SIGKILL
        state = ckpt.load_checkpoint(folder)  # the last good checkpoint survives
        assert state["flume"]["steps"] >= step
        assert not (folder / "summary.json").exists()  # the run did not reach its end
        proc = subprocess.Popen(
            _cli("run", "--resume", str(folder), "--quiet"),
            env=_env(),
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err
    assert "status: completed" in out
    _same_numbers(_summary(folder), _summary(tank_reference))
    _same_particles(folder, tank_reference)
    log = (folder / "run.log").read_text()
    assert "resumed from the checkpoint" in log
    assert log.count("took over the stale run.lock of pid") == 3  # one per SIGKILL
    assert not (folder / "run.lock").exists()


def test_sigint_writes_a_checkpoint_and_says_how_to_resume(tmp_path):
    folder = tmp_path / "run"
    proc = _start(folder)
    _wait_for_step(proc, folder, 10)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert f"Resume with: isphflume run --resume {folder}" in err
    assert "interrupted by SIGINT" in err
    assert "Traceback" not in err
    state = ckpt.load_checkpoint(folder)
    summary = _summary(folder)
    assert summary["status"] == "interrupted"
    assert summary["steps"] == state["flume"]["steps"] >= 10
    assert summary["time"] == state["flume"]["time"] < 1.5


# ----------------------------------------------------------------------------- bad input

# Case files made by mangling a real one: keys dropped, values swapped for junk, lines cut.
BASE_LINES = (Path(__file__).parents[1] / "src/isphflume/cases/dambreak.toml").read_text()
JUNK = st.one_of(
    st.sampled_from(["-1", "0", "1e400", "nan", "inf", "true", '"x"', "[]", "{}", "[1,", "=", ""]),
    st.text(max_size=8),
)


@st.composite
def mangled_case_files(draw):
    lines = BASE_LINES.splitlines()
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(lines) - 1))
        action = draw(st.sampled_from(["drop", "value", "key", "cut", "insert"]))
        line = lines[i]
        if action == "drop":
            lines.pop(i)
        elif action == "value" and "=" in line:
            lines[i] = line.split("=")[0] + "= " + draw(JUNK)
        elif action == "key" and "=" in line:
            lines[i] = draw(st.text(max_size=6)) + " =" + line.split("=", 1)[1]
        elif action == "cut":
            lines[i] = line[: draw(st.integers(0, len(line)))]
        else:
            lines.insert(i, draw(JUNK))
        if not lines:
            lines = [""]
    return "\n".join(lines)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(text=mangled_case_files())
def test_malformed_case_files_give_one_clean_line(tmp_path_factory, text):
    path = tmp_path_factory.mktemp("bad") / "case.toml"
    path.write_text(text, encoding="utf-8")
    result = CliRunner().invoke(app, ["run", str(path), "--check"])
    assert result.exit_code in (0, 2), result.output
    assert result.exception is None or isinstance(result.exception, SystemExit)
    assert "Traceback" not in result.output
    if result.exit_code == 2:
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
    else:
        assert load_case(path).kind == "dambreak"  # --check printed a valid case


def test_resume_refuses_a_checkpoint_of_another_build(tmp_path, solitary_reference, monkeypatch):
    reference, _ = solitary_reference
    folder = tmp_path / "run"
    folder.mkdir()
    for path in [*ckpt.checkpoint_files(reference), reference / "case.toml"]:
        (folder / path.name).write_bytes(path.read_bytes())
    import isphflume.restart as restart

    monkeypatch.setattr(restart, "_CODE_ID", "0123456789ab")
    with pytest.raises(ckpt.CheckpointError, match="another build of isphflume"):
        resume(folder)


def test_resume_of_a_failed_run_is_refused_in_one_line(tmp_path):
    case = load_case(
        "dambreak",
        [
            "resolution.dx=0.05",
            "time.dt_min=0.009",
            "output.vtk=false",
            "output.figures=false",
        ],
    )
    with pytest.raises(SimulationError):
        run(case, tmp_path)
    result = CliRunner().invoke(app, ["run", "--resume", str(tmp_path)])
    assert result.exit_code == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "would repeat the same steps" in lines[0]
