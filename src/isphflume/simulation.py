"""Simulation: a case -> a flume -> steps to the end time, with outputs on schedules.

``run(case, folder)`` builds the flume of the case (:func:`build`), steps it with the
adaptive time step of eq. 20 (shortened to land exactly on snapshot times), writes
``.vtu`` snapshots and diagnostic samples on their schedules, checks every step for a
blow-up, and ends by writing ``summary.json`` and the figures.  A run that fails writes
``summary.json`` with ``status: "failed"`` and the reason, keeps every file written
before, and raises :class:`SimulationError`.
"""

from __future__ import annotations

import logging
import time as _time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from . import geometry
from .config import Case
from .model import Flume, Physics
from .output.files import write_json_atomic
from .particles import FLUID
from .sph.ppe import PPESolveError, PressureSolver


class SimulationError(RuntimeError):
    """The run stopped: a blow-up, a failed PPE solve or a collapsing time step."""


def build(case: Case) -> Flume:
    """The flume of a case: particles on the lattice, physics and the pressure solver."""
    dx, layers = case.resolution.dx, case.resolution.dummy_layers
    if case.kind == "hydrostatic":
        t = case.tank
        particles = geometry.hydrostatic_tank(t.length, t.height, t.water_depth, dx, layers)
    elif case.kind == "dambreak":
        t, d = case.tank, case.dambreak
        particles = geometry.dambreak_tank(
            t.length, t.height, d.column_width, d.column_height, d.downstream_depth, dx, layers
        )
    else:
        raise NotImplementedError(f"case kind '{case.kind}' is not built yet")
    s = case.solver
    solver = PressureSolver(
        method=s.ppe,
        preconditioner=s.preconditioner,
        rtol=s.rtol,
        maxiter=s.maxiter,
        rebuild_iterations=s.amg_rebuild_iterations,
    )
    return Flume(particles, Physics.from_case(case), solver)


# ----------------------------------------------------------------------------- diagnostics


def _domain(case: Case) -> tuple[float, float, float, float]:
    """The box fluid particles must stay in: x in [0, L], z in [0, height + margin]."""
    if case.kind in ("hydrostatic", "dambreak"):
        return 0.0, case.tank.length, 0.0, 10.0 * case.tank.height
    f = case.flume
    return -np.inf, f.length_factor * f.depth, 0.0, 10.0 * f.height_factor * f.depth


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
    x0, x1, z0, z1 = _domain(case)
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


def surge_front(flume: Flume, case: Case) -> float:
    """x of the dam-break surge front, m: the farthest fluid particle that still has
    at least 3 fluid neighbours within 2 dx (a lone droplet is not the front)."""
    pa = flume.particles
    f = np.flatnonzero(flume.fluid)
    order = f[np.argsort(pa.x[f])[::-1]]
    dx = case.resolution.dx
    if case.dambreak.downstream_depth > 0:
        # wet bed: the bore is where the surface first rises clearly above the still bed
        h0 = case.dambreak.downstream_depth
        from .theory.dambreak import stoker_state

        hm, _, _ = stoker_state(case.dambreak.column_height, h0, case.fluid.gravity)
        level = h0 + 0.5 * (hm - h0)
        bins = np.arange(0.0, case.tank.length + dx, 2 * dx)
        idx = np.clip(np.digitize(pa.x[f], bins) - 1, 0, bins.size - 2)
        top = np.zeros(bins.size - 1)
        np.maximum.at(top, idx, pa.z[f] + 0.5 * dx)
        above = np.flatnonzero(top > level)
        return float(bins[above[-1] + 1]) if above.size else 0.0
    xs, zs = pa.x[f], pa.z[f]
    for i in order[:200]:
        near = np.hypot(xs - pa.x[i], zs - pa.z[i]) < 2.0 * dx
        if near.sum() >= 4:  # itself + 3
            return float(pa.x[i])
    return float(pa.x[order[0]])


def column_height(flume: Flume, case: Case) -> float:
    """Height of the water column at the back wall (x < 2 dx), m."""
    pa = flume.particles
    dx = case.resolution.dx
    m = flume.fluid & (pa.x < 2.0 * dx)
    return float(pa.z[m].max() + 0.5 * dx) if m.any() else 0.0


def hydrostatic_error(flume: Flume, case: Case) -> float:
    """L2 norm of p - rho g (h - z) over fluid particles / L2 norm of rho g (h - z)."""
    pa = flume.particles
    f = flume.fluid
    exact = case.fluid.density * case.fluid.gravity * (case.tank.water_depth - pa.z[f])
    return float(np.linalg.norm(pa.p[f] - exact) / np.linalg.norm(exact))


# ----------------------------------------------------------------------------- the run


def run(
    case: Case,
    folder: str | Path,
    progress: Callable[[dict[str, Any]], None] | None = None,
    log: logging.Logger | None = None,
) -> dict[str, Any]:
    """Run ``case`` into ``folder``; return (and write) the summary."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    log = log or logging.getLogger("isphflume")
    wall0 = _time.perf_counter()
    flume = build(case)
    pa = flume.particles
    n_fluid = int(flume.fluid.sum())
    log.info("%d particles (%d fluid), h = %.4g m", pa.n, n_fluid, case.h)

    series = None
    if case.output.vtk:
        from .output.vtk import VtkSeries

        series = VtkSeries(folder)
    tm = case.time
    next_snapshot = 0.0
    next_sample = 0.0
    samples: dict[str, list] = {"t": [], "max_speed": [], "front": [], "column": []}
    ppe_iterations: list[int] = []
    dts: list[float] = []
    status, reason = "completed", None

    def sample() -> None:
        f = flume.fluid
        samples["t"].append(flume.time)
        samples["max_speed"].append(float(np.hypot(pa.u[f], pa.w[f]).max()))
        if case.kind == "dambreak":
            samples["front"].append(surge_front(flume, case))
            samples["column"].append(column_height(flume, case))

    eps = 1e-12
    try:
        while True:
            if flume.time >= next_sample - eps:
                sample()
                next_sample += case.output.diagnostics_interval
            if series is not None and flume.time >= next_snapshot - eps:
                series.write(flume.time, pa)
                next_snapshot += case.output.snapshot_interval
            if flume.time >= tm.end - eps:
                break
            dt = flume.stable_dt(tm.cfl, tm.viscous, tm.force, tm.dt_max)
            # land on the next output time (and the end) rather than step past it
            targets = [tm.end, next_sample]
            if series is not None:
                targets.append(next_snapshot)
            dt = _land(dt, min(targets) - flume.time)
            info = flume.step(dt)
            ppe_iterations.append(info.ppe_iterations)
            dts.append(dt)
            problem = check_state(flume, case, dt)
            if problem:
                raise SimulationError(f"step {flume.steps}, t = {flume.time:.5g} s: {problem}")
            if progress is not None:
                progress(
                    {
                        "time": flume.time,
                        "end": tm.end,
                        "step": flume.steps,
                        "dt": dt,
                        "ppe_iterations": info.ppe_iterations,
                        "wall_seconds": _time.perf_counter() - wall0,
                    }
                )
    except PPESolveError as err:
        status, reason = "failed", f"step {flume.steps + 1}, t = {flume.time:.5g} s: {err}"
    except SimulationError as err:
        status, reason = "failed", str(err)

    summary: dict[str, Any] = {
        "case": case.name,
        "kind": case.kind,
        "status": status,
        "reason": reason,
        "time": flume.time,
        "n_particles": pa.n,
        "n_fluid": n_fluid,
        "steps": flume.steps,
        "dt_mean": float(np.mean(dts)) if dts else None,
        "ppe_iterations_mean": float(np.mean(ppe_iterations)) if ppe_iterations else None,
        "amg_builds": flume.solver.builds,
        "wall_seconds": _time.perf_counter() - wall0,
    }
    f = flume.fluid
    summary["max_speed"] = float(np.hypot(pa.u[f], pa.w[f]).max())
    summary["max_speed_history"] = [
        list(r) for r in zip(samples["t"], samples["max_speed"], strict=True)
    ]
    if case.kind == "hydrostatic":
        summary["pressure_error_rel"] = hydrostatic_error(flume, case)
    if case.kind == "dambreak":
        summary.update(_dambreak_summary(case, samples))
    write_json_atomic(folder / "summary.json", summary)
    if case.output.figures:
        try:
            from .plots import flume as flume_plots

            flume_plots.figures(case, flume, summary, folder / "figures")
        except Exception as err:  # a figure must never lose a run
            log.warning("figures failed: %s", err)
    log.info("%s after %d steps, %.1f s", status, flume.steps, summary["wall_seconds"])
    if status == "failed":
        log.error("run failed: %s", reason)
        raise SimulationError(reason)
    return summary


def _land(dt: float, gap: float) -> float:
    """A step that lands on an output time ``gap`` seconds ahead without a sliver:
    the gap itself when it is within one step, half of it when within two."""
    if gap <= 1e-12:
        return dt
    if gap <= dt:
        return gap
    if gap < 2.0 * dt:
        return 0.5 * gap
    return dt


def _dambreak_summary(case: Case, samples: dict[str, list]) -> dict[str, Any]:
    from .theory.dambreak import ritter_front, stoker_front

    d, g = case.dambreak, case.fluid.gravity
    t = np.asarray(samples["t"])
    front = np.asarray(samples["front"])
    out: dict[str, Any] = {
        "front": [[float(a), float(b)] for a, b in zip(t, front, strict=True)],
        "column_height": [[float(a), float(b)] for a, b in zip(t, samples["column"], strict=True)],
    }
    if d.downstream_depth > 0:
        theory = d.column_width + stoker_front(t, d.column_height, d.downstream_depth, g)
        out["theory"] = "Stoker (1957)"
    else:
        theory = d.column_width + ritter_front(t, d.column_height, g)
        out["theory"] = "Ritter (1892)"
    late = t > 0.5 * t[-1] if t.size > 2 else np.ones_like(t, dtype=bool)
    if late.sum() >= 2:
        speed = float(np.polyfit(t[late], front[late], 1)[0])
        out["front_speed"] = speed
        out["front_speed_over_ritter"] = speed / (2.0 * np.sqrt(g * d.column_height))
    out["front_theory"] = [[float(a), float(b)] for a, b in zip(t, theory, strict=True)]
    return out


__all__ = ["run", "build", "SimulationError", "check_state", "FLUID"]
