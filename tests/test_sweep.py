"""isphflume sweep: --vary parsing, validation before anything runs, runs on a 2-worker
LocalCluster and on an existing cluster (--scheduler), skipping completed runs on repeat,
failed runs reported while the others finish, and the table's measured columns."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from isphflume.cli import app
from isphflume.config import load_case, to_toml
from isphflume.sweep import (
    SweepError,
    Vary,
    exact_values,
    flume_measurements,
    parse_vary,
    plan_sweep,
    run_name,
    run_one,
    run_state,
)
from isphflume.theory.solitary import EXACT_FROUDE, SolitaryWave
from isphflume.theory.wavemaker import paddle_motion

# A solitary flume 2 m long, 4 particles over the depth, 0.3 s: 416 particles, 42 steps,
# about 0.2 s a run once numba's cache is warm. Every output time lies within 0.3 s.
TINY = [
    "resolution.dx=0.05",
    "time.end=0.3",
    "output.vtk=false",
    "output.figures=false",
    "flume.length_factor=10",
    "measure.gauges=[0.5]",
    "measure.profile_stations=[0.5]",
    "measure.snapshot_times=[0.3]",
]
# A dt_min above the eq. 20 step of this flume with the force coefficient 0.1 (0.0081 s)
# stops the run at step 1 (measured: 'step 1, t = 0.00814 s: time step 0.00814 s fell
# below time.dt_min = 0.009 s'); with the default 0.25 the first step is dt_max's 0.01 s.
FAILS = "0.009"

runner = CliRunner()


def _sets(items: list[str]) -> list[str]:
    return [a for item in items for a in ("--set", item)]


def _table(folder: Path) -> list[dict[str, str]]:
    with (folder / "sweep.csv").open(newline="") as f:
        return list(csv.DictReader(f))


def _summary(folder: Path) -> dict:
    return json.loads((folder / "summary.json").read_text())


pytestmark = pytest.mark.usefixtures("one_numba_thread")


# ----------------------------------------------------------------------------- parsing


def test_a_range_includes_its_end_despite_round_off():
    v = parse_vary("wave.epsilon=0.1:0.6:0.1")
    assert v.key == "wave.epsilon"
    # 0.1 + 5 * 0.1 is 0.6000000000000001 and 0.1 + 2 * 0.1 is 0.30000000000000004
    assert v.values == (0.1, 0.2, 0.3, 0.4, 0.5, 0.6)
    assert parse_vary("time.end=1:2:0.25").values == (1.0, 1.25, 1.5, 1.75, 2.0)
    assert parse_vary("time.end=1:1.9:0.5").values == (1.0, 1.5)  # 1.9 is not on the grid


def test_a_list_takes_toml_values():
    assert parse_vary("flume.depth=0.2,0.3").values == (0.2, 0.3)
    assert parse_vary("solver.ppe=cg, bicgstab").values == ("cg", "bicgstab")
    assert parse_vary("resolution.dummy_layers=2,3").values == (2, 3)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("wave.epsilon", "expected key=start:stop:step"),
        ("wave.epsilon=", "no values"),
        ("=0.1,0.2", "is not a key path"),
        ("wave..epsilon=0.1", "is not a key path"),
        ("wave.epsilon=0.1:0.6", "three numbers"),
        ("wave.epsilon=0.6:0.1:0.1", "below start"),
        ("wave.epsilon=0.1:0.6:0", "step must be > 0"),
        ("wave.epsilon=0.1:x:0.1", "'x' is not a number"),
        ("wave.epsilon=0.1:inf:0.1", "not a finite number"),
        ("wave.epsilon=0.2,0.2", "repeated"),
    ],
)
def test_bad_vary_is_one_message(text, message):
    with pytest.raises(SweepError, match=message):
        parse_vary(text)


def test_run_names_come_from_the_varied_values():
    varies = [Vary("wave.epsilon", (0.3,)), Vary("flume.depth", (0.2,))]
    assert run_name({"wave.epsilon": 0.3, "flume.depth": 0.2}, varies) == "epsilon=0.3_depth=0.2"
    # two keys ending alike are told apart by the full key
    varies = [Vary("time.dt_min", (1e-7,)), Vary("other.dt_min", (2,))]
    name = run_name({"time.dt_min": 1e-7, "other.dt_min": 2}, varies)
    assert name == "time.dt_min=1e-07_other.dt_min=2"


def test_plan_validates_every_combination():
    specs = plan_sweep(
        "solitary", TINY, [parse_vary("wave.epsilon=0.2,0.3"), parse_vary("flume.depth=0.2,0.3")]
    )
    assert [s.name for s in specs] == [
        "epsilon=0.2_depth=0.2",
        "epsilon=0.2_depth=0.3",
        "epsilon=0.3_depth=0.2",
        "epsilon=0.3_depth=0.3",
    ]
    assert [(s.case.wave.epsilon, s.case.flume.depth) for s in specs] == [
        (0.2, 0.2),
        (0.2, 0.3),
        (0.3, 0.2),
        (0.3, 0.3),
    ]
    assert specs[3].case_toml == to_toml(specs[3].case)
    with pytest.raises(SweepError, match=r"combination wave.epsilon=0.8: wave.epsilon = 0.8"):
        plan_sweep("solitary", TINY, [parse_vary("wave.epsilon=0.7:0.8:0.1")])
    with pytest.raises(SweepError, match="both --set and --vary"):
        plan_sweep("solitary", TINY, [parse_vary("time.end=0.3,0.4")])


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--vary", "wave.epsilon=0.1:0.6"], "three numbers"),
        (["--vary", "wave.epsilon=0.5:0.9:0.1"], "combination wave.epsilon=0.8"),
        (["--vary", "wave.nope=1,2"], "unknown key 'wave.nope'"),
        ([], "give at least one --vary"),
        (["--vary", "wave.epsilon=0.2", "--workers", "2", "--scheduler", "x:1"], "exclude"),
        (["--vary", "wave.epsilon=0.2", "--workers", "0"], "at least 1"),
    ],
)
def test_cli_bad_input_is_one_line_and_writes_nothing(tmp_path, args, message):
    out = tmp_path / "sweep"
    result = runner.invoke(app, ["sweep", "solitary", *_sets(TINY), *args, "--out", str(out)])
    assert result.exit_code == 2, result.output
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
    assert message in lines[0]
    assert not out.exists()


# ----------------------------------------------------------------------------- one run


def test_run_one_reports_an_exception_instead_of_raising(tmp_path, monkeypatch):
    import isphflume.simulation

    def crash(case, folder, progress=None, log=None):
        raise RuntimeError("particles\nleft the domain")  # not a SimulationError

    monkeypatch.setattr(isphflume.simulation, "run", crash)
    case = load_case("solitary", TINY)
    out = run_one("bad", to_toml(case), str(tmp_path / "bad"))
    assert out["status"] == "failed"
    assert out["reason"] == "RuntimeError: particles left the domain"  # one line
    assert out["wall_seconds"] >= 0
    s = _summary(tmp_path / "bad")  # the folder says what happened
    assert s["status"] == "failed" and s["reason"] == out["reason"]
    assert (tmp_path / "bad" / "case.toml").read_text() == to_toml(case)
    assert "Traceback" in (tmp_path / "bad" / "run.log").read_text()
    # not even a case
    out = run_one("junk", "this is [not toml", str(tmp_path / "junk"))
    assert out["status"] == "failed" and out["reason"].startswith("TOMLDecodeError")


def test_completed_run_with_another_case_is_run_again(tmp_path):
    (spec,) = plan_sweep("solitary", TINY, [parse_vary("wave.epsilon=0.3")])
    folder = tmp_path / spec.name
    assert run_state(spec, folder) == ("run", None)  # nothing there
    folder.mkdir()
    (folder / "case.toml").write_text(spec.case_toml)
    (folder / "summary.json").write_text(json.dumps({"status": "failed"}))
    assert run_state(spec, folder) == ("run", None)  # failed: run again
    (folder / "summary.json").write_text(json.dumps({"status": "completed"}))
    assert run_state(spec, folder) == ("skip", None)
    (folder / "case.toml").write_text(spec.case_toml.replace("end = 0.3", "end = 0.4"))
    state, note = run_state(spec, folder)
    assert state == "run" and "case.toml differs" in note


# ----------------------------------------------------------------------------- measurements


def _synthetic_summary(profile_wave: SolitaryWave, paddle_of: SolitaryWave) -> dict:
    x = np.arange(0.05, 10.0, 0.02)
    xc = 6.0
    motion = paddle_motion(paddle_of, 0.002)
    t = np.arange(0.0, motion.duration + 0.5, 0.05)
    return {
        "status": "completed",
        "measured": {"celerity": 1.6, "stroke": motion.stroke},
        "paddle": [[a, b] for a, b in zip(t, motion.position_at(t), strict=True)],
        "snapshots": {
            "1": {"x_crest": float("nan"), "height": 0.0, "x": [], "eta": []},
            "5": {
                "x_crest": xc,
                "height": profile_wave.height,
                "x": x.tolist(),
                "eta": profile_wave.eta(x, 0.0, x0=xc).tolist(),
            },
        },
    }


def test_flume_decay_is_measured_from_the_profile_not_copied():
    case = load_case("solitary", ["wave.epsilon=0.3"])
    target = SolitaryWave(0.2, 0.3, 3, 9.81)
    # the run's profile is the target wave: both tails give the same fit as the theory's
    m = flume_measurements(_synthetic_summary(target, target), case)
    assert m["decay_ahead"] == pytest.approx(m["decay_theory_fit"], rel=1e-9)
    assert m["decay_behind"] == pytest.approx(m["decay_theory_fit"], rel=1e-9)
    assert m["decay_snapshot_t"] == 5.0  # the last usable snapshot
    # the fit of ln eta on 0.05 H..0.5 H reads below 2 alpha (the docstring's ~10 %)
    assert 0.85 * target.decay_coefficient < m["decay_ahead"] < target.decay_coefficient
    # a steeper wave in the flume gives a larger measured decay; the theory fit stays put
    steeper = SolitaryWave(0.2, 0.5, 3, 9.81)
    m2 = flume_measurements(_synthetic_summary(steeper, target), case)
    assert m2["decay_theory_fit"] == pytest.approx(m["decay_theory_fit"], rel=1e-9)
    assert m2["decay_ahead"] > 1.15 * m["decay_ahead"]
    # Froude number from the celerity; peak paddle velocity from the sampled stroke
    assert m["froude"] == pytest.approx(1.6 / math.sqrt(9.81 * 0.2))
    motion = paddle_motion(target, 0.002)
    assert m["paddle_velocity_max"] == pytest.approx(motion.velocity_max, rel=0.01)
    assert m["paddle_velocity_max"] != motion.velocity_max
    assert m["stroke"] == motion.stroke


def test_exact_values_are_the_table_at_its_points_and_nan_outside():
    for eps, froude, beta in EXACT_FROUDE:
        assert exact_values(eps) == (froude, beta)
    f, b = exact_values(0.35)
    assert EXACT_FROUDE[2, 1] < f < EXACT_FROUDE[3, 1]
    assert EXACT_FROUDE[2, 2] < b < EXACT_FROUDE[3, 2]
    assert all(math.isnan(v) for v in exact_values(0.05))
    assert all(math.isnan(v) for v in exact_values(0.75))


# ----------------------------------------------------------------------------- on a cluster


@pytest.fixture(scope="module")
def local_sweep(tmp_path_factory):
    """Three tiny cases on a LocalCluster of 2 workers, through the CLI."""
    out = tmp_path_factory.mktemp("local") / "sweep"
    args = ["sweep", "solitary", *_sets(TINY), "--vary", "wave.epsilon=0.2:0.4:0.1"]
    args += ["--workers", "2", "--out", str(out)]
    result = runner.invoke(app, args)
    return out, args, result


def test_local_sweep_writes_three_runs_and_a_table(local_sweep):
    out, _, result = local_sweep
    assert result.exit_code == 0, result.output
    names = ["epsilon=0.2", "epsilon=0.3", "epsilon=0.4"]
    assert sorted(p.name for p in (out / "runs").iterdir()) == names
    for name, eps in zip(names, (0.2, 0.3, 0.4), strict=True):
        run = out / "runs" / name
        assert _summary(run)["status"] == "completed"
        assert load_case(run / "case.toml").wave.epsilon == eps
        assert "sweep run" in (run / "run.log").read_text()
    rows = _table(out)
    assert [r["name"] for r in rows] == names
    assert [float(r["wave.epsilon"]) for r in rows] == [0.2, 0.3, 0.4]
    assert all(r["status"] == "completed" and r["reason"] == "" for r in rows)
    for r in rows:
        eps = float(r["wave.epsilon"])
        wave = SolitaryWave(0.2, eps, 3, 9.81)
        assert float(r["theory_froude"]) == pytest.approx(wave.froude, rel=1e-5)
        assert float(r["exact_froude"]) == pytest.approx(exact_values(eps)[0], rel=1e-5)
        assert float(r["flume_stroke_m"]) > 0  # the paddle moved (0.3 s of its motion)
        # eps = 0.4's walls are taller (flume.height_factor "auto": 2.39 h, not 2 h): two
        # walls, each four particles across, two rows higher
        assert int(r["n_particles"]) == (416 if eps <= 0.3 else 432)
    meta = json.loads((out / "sweep.json").read_text())
    assert meta["last_invocation"]["workers"] == 2
    assert meta["vary"] == [{"key": "wave.epsilon", "values": [0.2, 0.3, 0.4]}]
    for fig in ("fig12.png", "fig13.png"):
        assert (out / "figures" / fig).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "completed epsilon=0.3" in result.stderr
    assert "runs: 3 completed, 0 failed, 0 skipped" in result.stdout
    assert "local cluster of 2 workers" in result.stdout


def test_repeating_a_sweep_runs_nothing_new(local_sweep):
    out, args, first = local_sweep
    assert first.exit_code == 0
    runs = sorted((out / "runs").iterdir())
    before = {p: (p / "summary.json").stat().st_mtime_ns for p in runs}
    logs = {p: (p / "run.log").read_text() for p in runs}
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    assert "runs: 0 completed, 0 failed, 3 skipped" in result.stdout
    assert "no cluster (nothing to run)" in result.stdout
    assert {p: (p / "summary.json").stat().st_mtime_ns for p in runs} == before
    assert {p: (p / "run.log").read_text() for p in runs} == logs
    assert [r["status"] for r in _table(out)] == ["completed"] * 3
    calls = json.loads((out / "sweep.json").read_text())["invocations"]
    assert [c["counts"] for c in calls] == [
        {"done": 3, "failed": 0, "skipped": 0},
        {"done": 0, "failed": 0, "skipped": 3},
    ]
    assert [c["workers"] for c in calls] == [2, 0]


@pytest.fixture(scope="module")
def scheduler():
    """An existing cluster for --scheduler (2 worker processes, one thread each)."""
    from distributed import LocalCluster

    cluster = LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    )
    yield cluster.scheduler_address
    cluster.close()


def test_a_failed_run_is_reported_and_the_others_finish(tmp_path, scheduler):
    out = tmp_path / "sweep"
    sets = _sets([*TINY, "time.force=0.1"])
    args = ["sweep", "solitary", *sets, "--vary", f"time.dt_min=1e-7,2e-7,{FAILS}"]
    args += ["--scheduler", scheduler, "--out", str(out)]
    result = runner.invoke(app, args)
    assert result.exit_code == 1, result.output
    rows = {r["name"]: r for r in _table(out)}
    assert list(rows) == ["dt_min=1e-07", "dt_min=2e-07", f"dt_min={FAILS}"]
    assert rows["dt_min=1e-07"]["status"] == rows["dt_min=2e-07"]["status"] == "completed"
    bad = rows[f"dt_min={FAILS}"]
    assert bad["status"] == "failed"
    assert "fell below time.dt_min = 0.009 s" in bad["reason"]
    assert bad["flume_stroke_m"] == ""  # no flume numbers from a run that did not finish
    assert _summary(out / "runs" / f"dt_min={FAILS}")["status"] == "failed"
    assert f"failed run dt_min={FAILS}: step 1" in result.stderr
    assert "runs: 2 completed, 1 failed, 0 skipped" in result.stdout
    assert scheduler in result.stdout

    # repeated: the two completed runs are skipped, the failed one is run (and fails) again
    done = out / "runs" / "dt_min=1e-07" / "summary.json"
    failed = out / "runs" / f"dt_min={FAILS}" / "summary.json"
    stamps = (done.stat().st_mtime_ns, failed.stat().st_mtime_ns)
    again = runner.invoke(app, args)
    assert again.exit_code == 1
    assert "runs: 0 completed, 1 failed, 2 skipped" in again.stdout
    assert done.stat().st_mtime_ns == stamps[0]
    assert failed.stat().st_mtime_ns != stamps[1]


def test_figures_draw_the_flume_points_over_the_theory(monkeypatch, tmp_path):
    import isphflume.plots.theory as plots

    figures = []
    monkeypatch.setattr(plots.plt, "close", figures.append)  # keep them to look at
    theory = [
        {
            "epsilon": e,
            "stroke": e,
            "paddle_velocity_max": 2 * e,
            "froude": 1 + e / 2,
            "decay_coefficient": 2 * e,
            "decay_coefficient_stokes": 1.9 * e,
        }
        for e in (0.1, 0.2, 0.3, 0.4)
    ]
    measured = [
        {"epsilon": 0.2, "stroke": 0.21, "paddle_velocity_max": None, "froude": 1.11},
        {"epsilon": 0.3, "stroke": 0.33, "paddle_velocity_max": 0.5, "froude": float("nan")},
        {"epsilon": 0.4, "decay_ahead": 0.8, "decay_behind": 0.7, "decay_theory_fit": 0.75},
    ]
    plots.fig12_stroke_velocity(theory, 0.2, tmp_path / "f12.png", measured=measured)
    plots.fig13_froude_decay(theory, 0.2, tmp_path / "f13.png", measured=measured, window="w")
    assert (tmp_path / "f12.png").is_file() and (tmp_path / "f13.png").is_file()

    def line(ax, label):
        (found,) = [ln for ln in ax.get_lines() if ln.get_label() == label]
        return list(found.get_xdata()), list(found.get_ydata())

    stroke_ax, velocity_ax = figures[0].axes
    assert line(stroke_ax, "flume") == ([0.2, 0.3], [0.21, 0.33])
    assert line(velocity_ax, "flume") == ([0.3], [0.5])  # None is not a point
    assert line(stroke_ax, "theory (Goring)")[1] == [0.1, 0.2, 0.3, 0.4]
    froude_ax, decay_ax = figures[1].axes
    assert line(froude_ax, "flume (crest track)") == ([0.2], [1.11])  # NaN is not a point
    assert line(froude_ax, "exact")[1] == pytest.approx(EXACT_FROUDE[:4, 1])
    assert line(decay_ax, "flume, ahead of crest") == ([0.4], [0.8])
    assert line(decay_ax, "flume, behind crest") == ([0.4], [0.7])
    assert line(decay_ax, "beta h (exact F)")[1] == pytest.approx(EXACT_FROUDE[:4, 2])
    assert any("Byatt-Smith" in t.get_text() for t in figures[1].texts)  # the stars' source


# ----------------------------------------------------------------------------- resuming

# Keys of summary.json that differ between a resumed run and an uninterrupted one.
RUN_ONLY = ("wall_seconds", "resumed")


def _same_numbers(a: Path, b: Path) -> None:
    from isphflume.output.checkpoint import load_checkpoint

    sa = {k: v for k, v in _summary(a).items() if k not in RUN_ONLY}
    sb = {k: v for k, v in _summary(b).items() if k not in RUN_ONLY}
    assert sa == sb
    pa, pb = (load_checkpoint(f)["flume"]["particles"] for f in (a, b))
    assert all(np.array_equal(pa[k], pb[k]) for k in pa)


def _interrupt_at(step: int):
    import signal

    def progress(info):
        if info["step"] == step:
            signal.raise_signal(signal.SIGINT)

    return progress


def test_run_one_continues_an_unfinished_run_and_leaves_a_locked_one_alone(tmp_path):
    from isphflume.output.lock import RunLock
    from isphflume.simulation import RunInterrupted, run

    (spec,) = plan_sweep("solitary", TINY, [parse_vary("wave.epsilon=0.3")])
    reference = tmp_path / "reference"
    assert run_one(spec.name, spec.case_toml, str(reference))["status"] == "completed"
    folder = tmp_path / spec.name
    with pytest.raises(RunInterrupted):
        run(spec.case, folder, progress=_interrupt_at(20))
    stopped_at = _summary(folder)["time"]
    with RunLock(folder):  # another live process writes there: nothing is touched
        before = {p.name: p.read_bytes() for p in folder.iterdir() if p.name != "run.lock"}
        out = run_one(spec.name, spec.case_toml, str(folder))
        assert out["status"] == "failed" and "is in use by pid" in out["reason"]
        assert {p.name: p.read_bytes() for p in folder.iterdir() if p.name != "run.lock"} == before
    out = run_one(spec.name, spec.case_toml, str(folder))
    assert out["status"] == "completed" and out["resumed"] == stopped_at > 0
    log = (folder / "run.log").read_text()
    assert "continuing the unfinished run from its checkpoint at t = " in log
    assert "resumed from the checkpoint at t = " in log
    _same_numbers(folder, reference)
    assert not (folder / "run.lock").exists()

    # an unfinished run whose checkpoint is damaged is run again from t = 0, and says why
    with pytest.raises(RunInterrupted):
        run(spec.case, folder, progress=_interrupt_at(20))
    (folder / "checkpoint.json").write_text("{}")
    out = run_one(spec.name, spec.case_toml, str(folder))
    assert out["status"] == "completed" and out["resumed"] is None
    assert "cannot be continued" in (folder / "run.log").read_text()
    _same_numbers(folder, reference)


def test_a_sweep_continues_an_unfinished_run_from_its_checkpoint(tmp_path, monkeypatch):
    from isphflume.simulation import RunInterrupted, run

    monkeypatch.setenv("NUMBA_NUM_THREADS", "1")  # the workers' numba: as this process's
    specs = plan_sweep("solitary", TINY, [parse_vary("wave.epsilon=0.2,0.3")])
    spec = specs[1]
    reference = tmp_path / "reference"
    assert run_one(spec.name, spec.case_toml, str(reference))["status"] == "completed"
    out = tmp_path / "sweep"
    folder = out / "runs" / spec.name
    with pytest.raises(RunInterrupted):  # left unfinished at step 20 with a checkpoint
        run(spec.case, folder, progress=_interrupt_at(20))
    stopped_at = _summary(folder)["time"]
    args = ["sweep", "solitary", *_sets(TINY), "--vary", "wave.epsilon=0.2,0.3"]
    result = runner.invoke(app, [*args, "--workers", "1", "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert f"(continued from its checkpoint at t = {stopped_at:.6g} s)" in result.stderr
    assert "runs: 2 completed, 0 failed, 0 skipped" in result.stdout
    log = (folder / "run.log").read_text()
    assert f"continuing the unfinished run from its checkpoint at t = {stopped_at:.6g} s" in log
    assert _summary(folder)["resumed"] is True
    _same_numbers(folder, reference)
    assert _summary(out / "runs" / specs[0].name)["resumed"] is False
    rows = {r["name"]: r for r in _table(out)}
    assert rows[spec.name]["status"] == "completed" and rows[spec.name]["flume_stroke_m"]


def test_a_run_whose_worker_is_killed_continues_from_its_checkpoint(tmp_path):
    """A real LocalCluster worker SIGKILLed in the middle of a run: Dask resubmits the
    task, which takes over the dead worker's lock and continues from its checkpoint."""
    import os
    import signal
    import subprocess
    import sys
    import time

    from isphflume.output.checkpoint import CheckpointError, load_checkpoint

    tank = ["resolution.dx=0.02", "time.end=1.5", "output.vtk=false", "output.figures=false"]
    vary = "output.checkpoint_interval=0.05"
    (spec,) = plan_sweep("hydrostatic", tank, [parse_vary(vary)])
    reference = tmp_path / "reference"
    assert run_one(spec.name, spec.case_toml, str(reference))["status"] == "completed"
    out = tmp_path / "sweep"
    folder = out / "runs" / spec.name
    cmd = [sys.executable, "-m", "isphflume.cli", "sweep", "hydrostatic", *_sets(tank)]
    cmd += ["--vary", vary, "--workers", "1", "--out", str(out)]
    env = {**os.environ, "NUMBA_NUM_THREADS": "1"}
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    t0, killed = time.monotonic(), None
    try:
        while killed is None:
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() - t0 < 120, "the run never got going"
            try:
                steps = load_checkpoint(folder)["flume"]["steps"]
                pid = json.loads((folder / "run.lock").read_text())["pid"]
            except (CheckpointError, OSError, ValueError, KeyError):
                steps = 0
            if steps >= 60:
                os.kill(pid, signal.SIGKILL)
                killed = steps
            time.sleep(0.01)
        stdout, stderr = proc.communicate(timeout=180)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, stderr
    assert "runs: 1 completed, 0 failed, 0 skipped" in stdout
    log = (folder / "run.log").read_text()
    assert "continuing the unfinished run from its checkpoint at t = " in log
    assert f"took over the stale run.lock of pid {pid} " in log
    assert log.count(" numba thread") == 2  # two starts: the killed and the resubmitted
    assert _summary(folder)["resumed"] is True
    _same_numbers(folder, reference)
