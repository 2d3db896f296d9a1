"""Simulation: a case -> a flume -> steps to the end time, with outputs on schedules.

``run(case, folder)`` builds the flume of the case (:func:`build`: its kind's particles
and paddle, :mod:`isphflume.kinds`), steps it with the adaptive time step of eq. 20
(shortened to land exactly on output times and the probe's own instants), writes
``.vtu`` snapshots, the common samples (speed, energy budget) and the kind's probe
(:class:`~isphflume.kinds.base.Probe`: sampled on the diagnostics schedule, asked every
step for its own instants) on their schedules, checks every step for a blow-up, and ends
by writing ``summary.json`` (the probe's fields with the common ones), the probe's files
and the figures.  A run that fails writes
``summary.json`` with ``status: "failed"`` and the reason, keeps every file written
before (and the last good checkpoint), and raises :class:`SimulationError`.  A write
that fails (a full disk, a permission: an ``OSError``) fails the run the same way, with a
reason naming the file and ``resumable: true`` in the summary: :func:`resume` continues it
from the last good checkpoint once the cause is fixed.

Checkpoints (:mod:`isphflume.output.checkpoint`; their content :mod:`isphflume.restart`)
are written at t = 0, every
``output.checkpoint_interval`` simulated seconds, whenever ``output.checkpoint_wall``
wall seconds have passed since the last one, at the end, and when SIGINT or SIGTERM
arrives (the run then stops between two steps with :class:`RunInterrupted`).
:func:`resume` continues from the last one; writing a checkpoint changes nothing in the
run, so a resumed run ends bit for bit where an uninterrupted one does (same machine,
same numba thread count).
"""

from __future__ import annotations

import logging
import time as _time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from .builder import build
from .config import Case
from .diagnostics.budget import budget, budget_summary
from .diagnostics.health import run_warnings
from .interrupt import RunInterrupted, StopSignals
from .model import Flume
from .output import netcdf as _netcdf
from .output.files import write_json_atomic
from .restart import code_id, restore_run, resumable, run_state
from .sph.pressure_solver import PPESolveError


class SimulationError(RuntimeError):
    """The run stopped: a blow-up, a failed PPE solve or a collapsing time step."""


def check_state(flume: Flume, case: Case, dt: float) -> str | None:
    """A blow-up message, or None: non-finite values, fluid outside the walls, dt < dt_min."""
    pa = flume.particles
    f = flume.fluid
    for name in ("x", "z", "u", "w", "p"):
        arr = getattr(pa, name)
        bad = ~np.isfinite(arr)
        if bad.any():
            which = np.flatnonzero(bad)[:5].tolist()
            return f"non-finite {name} on particles {which}"
    x0, x1, z0, z1 = case.spec.domain(case)
    slack = 0.5 * case.resolution.dx
    out = f & ((pa.x < x0 - slack) | (pa.x > x1 + slack) | (pa.z < z0 - slack) | (pa.z > z1))
    if out.any():
        i = int(np.flatnonzero(out)[0])
        return (
            f"{int(out.sum())} fluid particles left the tank (first: #{i} at"
            f" x = {pa.x[i]:.4g} m, z = {pa.z[i]:.4g} m)"
        )
    if dt < case.time.dt_min:
        return f"time step {dt:.3g} s fell below time.dt_min = {case.time.dt_min:g} s"
    return None


def run(
    case: Case,
    folder: str | Path,
    progress: Callable[[dict[str, Any]], None] | None = None,
    log: logging.Logger | None = None,
) -> dict[str, Any]:
    """Run ``case`` into ``folder``; return (and write) the summary.

    A checkpoint (output.checkpoint) is written every ``output.checkpoint_interval``
    simulated seconds, every ``output.checkpoint_wall`` wall seconds, at the end, and on
    SIGINT/SIGTERM, which then stop the run with :class:`RunInterrupted`.
    """
    from .config import to_toml
    from .output.files import write_text_atomic

    r = _Run(case, Path(folder), log)
    write_text_atomic(r.folder / "case.toml", to_toml(case))  # what --resume reads
    return r.go(progress)


def resume(
    folder: str | Path,
    progress: Callable[[dict[str, Any]], None] | None = None,
    log: logging.Logger | None = None,
    checked: tuple[Case, dict[str, Any]] | None = None,
) -> dict[str, Any]:
    """Continue the run in ``folder`` from its checkpoint to the end; return the summary.

    The case is the folder's ``case.toml``.  The resumed run ends with the same
    particles and summary numbers (``wall_seconds`` aside) as one never stopped: bit for
    bit on the same machine with the same number of numba threads.
    Raises :class:`~isphflume.output.checkpoint.CheckpointError` without a usable one
    (see :func:`resumable`; ``checked`` is what it returned, if the caller has it).
    """
    folder = Path(folder)
    case, state = checked if checked is not None else resumable(folder)
    r = _Run(case, folder, log)
    restore_run(r, state)
    return r.go(progress)


class _Run:
    """One run: the flume, its outputs and schedules, and what it has gathered so far.
    Everything here but the open files is in the checkpoint."""

    def __init__(self, case: Case, folder: Path, log: logging.Logger | None) -> None:
        folder.mkdir(parents=True, exist_ok=True)
        self.case, self.folder = case, folder
        self.log = log or logging.getLogger("isphflume")
        self.flume = build(case)
        self.series = None
        if case.output.vtk:
            from .output.vtk import VtkSeries

            self.series = VtkSeries(folder)
        self.probe = case.spec.probe(case, self.flume)
        self.next_snapshot = 0.0
        self.next_sample = 0.0
        self.next_checkpoint = 0.0
        self.samples: dict[str, list] = {
            "t": [], "max_speed": [],
            "kinetic": [], "potential": [], "volume": [], "paddle_work": [],
        }  # fmt: skip
        self.ppe_iterations: list[int] = []
        self.projection_iterations: list[int] = []  # the exact projection's, a step
        self.dts: list[float] = []
        self.wall_before = 0.0  # wall seconds spent before the checkpoint resumed from
        self.resumed_from: float | None = None

    def checkpoint(self, wall: float) -> None:
        from .output.checkpoint import save_checkpoint

        save_checkpoint(self.folder, run_state(self, wall))

    # ------------------------------------------------------------------ outputs
    def sample(self) -> None:
        """The common samples (speed, energy budget, paddle work) and the probe's."""
        fl = self.flume
        pa, f = fl.particles, fl.fluid
        self.probe.sample()
        self.samples["t"].append(fl.time)
        self.samples["max_speed"].append(float(np.hypot(pa.u[f], pa.w[f]).max()))
        for name, value in budget(fl).items():
            self.samples[name].append(value)
        self.samples["paddle_work"].append(fl.paddle_work)

    # ------------------------------------------------------------------ the loop
    def go(self, progress: Callable[[dict[str, Any]], None] | None) -> dict[str, Any]:
        case, fl, log = self.case, self.flume, self.log
        pa, tm, out = fl.particles, case.time, case.output
        wall0 = _time.perf_counter()
        last_checkpoint = wall0

        def wall() -> float:
            return self.wall_before + _time.perf_counter() - wall0

        if self.resumed_from is None:
            log.info("%d particles (%d fluid), h = %.4g m", pa.n, int(fl.fluid.sum()), case.h)
        else:
            log.info("resumed from the checkpoint at t = %.6g s, step %d", fl.time, fl.steps)
        status, reason = "completed", None
        # times within eps count as reached: round-off in a sum of many steps grows with
        # the time (100 000 steps of 1 ms left a 3.5e-12 s sliver before t = 100 s)
        eps = 1e-12 * max(1.0, tm.end)
        with StopSignals() as stop:
            try:
                while True:
                    if fl.time >= self.next_sample - eps:
                        self.sample()
                        self.next_sample += out.diagnostics_interval
                    self.probe.at_times()
                    if self.series is not None and fl.time >= self.next_snapshot - eps:
                        self.series.write(fl.time, pa)
                        self.next_snapshot += out.snapshot_interval
                    done = fl.time >= tm.end - eps
                    now = _time.perf_counter()
                    if (
                        done
                        or stop.requested
                        or fl.time >= self.next_checkpoint - eps
                        or now - last_checkpoint >= out.checkpoint_wall
                    ):
                        while self.next_checkpoint <= fl.time + eps:
                            self.next_checkpoint += out.checkpoint_interval
                        self.checkpoint(wall())
                        last_checkpoint = _time.perf_counter()
                    if stop.requested:
                        raise RunInterrupted(self.folder, fl.time, fl.steps, stop.requested)
                    if done:
                        break
                    dt = fl.stable_dt(tm.cfl, tm.viscous, tm.force, tm.dt_max)
                    # land on the next output time (and the end) rather than step past it
                    targets = [tm.end, self.next_sample, *self.probe.pending_times()]
                    if self.series is not None:
                        targets.append(self.next_snapshot)
                    dt = _land(dt, min(targets) - fl.time, eps)
                    info = fl.step(dt)
                    self.ppe_iterations.append(info.ppe_iterations)
                    self.projection_iterations.append(info.projection_iterations)
                    self.dts.append(dt)
                    problem = check_state(fl, case, dt)
                    if problem:
                        raise SimulationError(f"step {fl.steps}, t = {fl.time:.5g} s: {problem}")
                    if progress is not None:
                        progress(
                            {
                                "time": fl.time,
                                "end": tm.end,
                                "step": fl.steps,
                                "dt": dt,
                                "ppe_iterations": info.ppe_iterations,
                                "wall_seconds": wall(),
                            }
                        )
            except PPESolveError as err:
                status, reason = "failed", f"step {fl.steps + 1}, t = {fl.time:.5g} s: {err}"
            except SimulationError as err:
                status, reason = "failed", str(err)
            except OSError as err:  # a write failed (full disk, permission): see _fault
                status, reason = "failed", _fault(err, fl, self.folder)
            except RunInterrupted as err:
                log.warning(
                    "stopped by %s at t = %.6g s (step %d) with a checkpoint; resume with:"
                    " isphflume run --resume %s",
                    stop.requested, fl.time, fl.steps, self.folder,
                )  # fmt: skip
                write_json_atomic(
                    self.folder / "summary.json",
                    {
                        "case": case.name,
                        "kind": case.kind,
                        "status": "interrupted",
                        "reason": f"stopped by {stop.requested} at t = {fl.time:.6g} s"
                        f" (step {fl.steps}); resume with: isphflume run --resume {self.folder}",
                        "time": fl.time,
                        "steps": fl.steps,
                        "wall_seconds": wall(),
                    },
                )
                raise err from None
        try:
            summary = self.summary(status, reason, wall())
            if status == "failed":
                summary["last_checkpoint_time"] = self._checkpoint_time()
                summary["resumable"] = reason.startswith(_FAULT)
            write_json_atomic(self.folder / "summary.json", summary)
            _netcdf.write_run_records(self.folder, summary, log)  # gauges.nc, crest.nc, ...
            if out.figures:
                try:
                    from .plots.flume import budget_figure, end_wall_figure

                    figures = self.folder / "figures"
                    case.spec.figures(case, fl, summary, figures)
                    budget_figure(summary, figures / "budget.png")
                    end_wall_figure(summary, figures / "end_wall.png")
                except OSError as err:
                    raise _write_error(err, self.folder / "figures") from err
                except Exception as err:  # a figure's own bug must never lose a run
                    log.warning("figures failed: %s", err)
        except OSError as err:  # gauges.csv, summary.json or a figure could not be written
            if status == "failed":  # the first failure is the reason (the disk may be full)
                log.error("%s", _write_error(err, self.folder))
            else:
                status, reason = "failed", _fault(err, fl, self.folder)
            summary = {
                "case": case.name,
                "kind": case.kind,
                "status": status,
                "reason": reason,
                "time": fl.time,
                "steps": fl.steps,
                "wall_seconds": wall(),
                "resumed": self.resumed_from is not None,
                "last_checkpoint_time": self._checkpoint_time(),
                "resumable": reason.startswith(_FAULT),
            }
            try:
                write_json_atomic(self.folder / "summary.json", summary)
            except OSError as again:
                log.error("summary.json not written: %s", _write_error(again, "summary.json"))
        log.info("%s after %d steps, %.1f s", status, fl.steps, summary["wall_seconds"])
        if status == "failed":
            log.error("run failed: %s", reason)
            raise SimulationError(reason)
        return summary

    def _checkpoint_time(self) -> float | None:
        from .output.checkpoint import CheckpointError, load_checkpoint

        try:
            return float(load_checkpoint(self.folder)["flume"]["time"])
        except CheckpointError:
            return None

    def summary(self, status: str, reason: str | None, wall_seconds: float) -> dict[str, Any]:
        case, fl = self.case, self.flume
        pa, f = fl.particles, fl.fluid
        samples, dts, its = self.samples, self.dts, self.ppe_iterations
        summary: dict[str, Any] = {
            "case": case.name,
            "kind": case.kind,
            "status": status,
            "reason": reason,
            "time": fl.time,
            "n_particles": pa.n,
            "n_fluid": int(f.sum()),
            "steps": fl.steps,
            "dt_mean": float(np.mean(dts)) if dts else None,
            "ppe_iterations_mean": float(np.mean(its)) if its else None,
            "projection_iterations_mean": (  # None without the exact projection
                float(np.mean(self.projection_iterations))
                if self.projection_iterations and fl.physics.projection == "exact"
                else None
            ),
            "amg_builds": fl.solver.builds,
            # what moved particles other than the equations, particle-steps by mechanism
            "corrections": dict(fl.corrections),
            "wall_seconds": wall_seconds,
            "resumed": self.resumed_from is not None,
        }
        summary["max_speed"] = float(np.hypot(pa.u[f], pa.w[f]).max())
        summary["max_speed_history"] = [
            list(r) for r in zip(samples["t"], samples["max_speed"], strict=True)
        ]
        summary["budget"] = budget_summary(samples)
        summary.update(self.probe.summary())
        self.probe.write(self.folder)
        # what a user should know before trusting the numbers (created energy, safeguards)
        summary["warnings"] = run_warnings(summary)
        for line in summary["warnings"]:
            self.log.warning("%s", line)
        return summary


# A run's reason when a write failed starts with this; such a run can be resumed (its
# last good checkpoint is intact) once the cause (a full disk, a permission) is fixed.
_FAULT = "output not written"


def _write_error(err: OSError, default: str | Path) -> OSError:
    from .output.files import write_error

    return write_error(getattr(err, "filename", None) or default, err)


def _fault(err: OSError, fl: Flume, folder: Path) -> str:
    """The one-line reason of a run stopped by a failed write (it names the file)."""
    err = _write_error(err, folder)
    return (
        f"{_FAULT} at step {fl.steps}, t = {fl.time:.5g} s: {err}; the last good checkpoint"
        " is kept: free the space or fix the permission, then resume"
    )


def _land(dt: float, gap: float, eps: float = 1e-12) -> float:
    """A step that lands on an output time ``gap`` seconds ahead without a sliver:
    the gap itself when it is within one step, half of it when within two; a gap of at
    most ``eps`` (s) is a time already reached."""
    if gap <= eps:
        return dt
    if gap <= dt:
        return gap
    if gap < 2.0 * dt:
        return 0.5 * gap
    return dt


__all__ = [
    "run",
    "resume",
    "resumable",
    "code_id",
    "build",
    "RunInterrupted",
    "SimulationError",
    "check_state",
]
