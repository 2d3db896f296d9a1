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
from .sph.ppe import PPESolveError, PressureSolver
from .theory.solitary import SolitaryWave
from .theory.wavemaker import paddle_motion


class SimulationError(RuntimeError):
    """The run stopped: a blow-up, a failed PPE solve or a collapsing time step."""


def build(case: Case) -> Flume:
    """The flume of a case: particles on the lattice, physics and the pressure solver."""
    dx, layers = case.resolution.dx, case.resolution.dummy_layers
    paddle = None
    if case.kind == "hydrostatic":
        t = case.tank
        particles = geometry.hydrostatic_tank(t.length, t.height, t.water_depth, dx, layers)
    elif case.kind == "dambreak":
        t, d = case.tank, case.dambreak
        particles = geometry.dambreak_tank(
            t.length, t.height, d.column_width, d.column_height, d.downstream_depth, dx, layers
        )
    else:
        f = case.flume
        particles = geometry.solitary_flume(
            f.depth, f.length_factor * f.depth, f.height_factor * f.depth, dx, layers
        )
        paddle = paddle_motion(wave_of(case), case.wave.start_fraction)
    s = case.solver
    solver = PressureSolver(
        method=s.ppe,
        preconditioner=s.preconditioner,
        rtol=s.rtol,
        maxiter=s.maxiter,
        rebuild_iterations=s.amg_rebuild_iterations,
    )
    return Flume(particles, Physics.from_case(case), solver, paddle=paddle)


def wave_of(case: Case) -> SolitaryWave:
    """The target solitary wave of a solitary case (theory.solitary)."""
    return SolitaryWave(case.flume.depth, case.wave.epsilon, case.wave.order, case.fluid.gravity)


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

    probe = SolitaryProbe(case, flume) if case.kind == "solitary" else None

    def sample() -> None:
        f = flume.fluid
        if probe is not None:
            probe.sample()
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
            if probe is not None:
                probe.at_times()
            if series is not None and flume.time >= next_snapshot - eps:
                series.write(flume.time, pa)
                next_snapshot += case.output.snapshot_interval
            if flume.time >= tm.end - eps:
                break
            dt = flume.stable_dt(tm.cfl, tm.viscous, tm.force, tm.dt_max)
            # land on the next output time (and the end) rather than step past it
            targets = [tm.end, next_sample]
            if probe is not None:
                targets.extend(probe.pending_times())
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
    if probe is not None:
        summary.update(probe.summary())
        probe.write_gauges(folder / "gauges.csv")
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


class SolitaryProbe:
    """What the flume measures of the generated wave (figures 5-8 of the paper).

    Every diagnostics interval: the free surface eta(x) (diagnostics.surface_elevation on
    bins of 2 dx), the crest position and height, eta at the gauges and the paddle's
    displacement.  At each ``measure.snapshot_times`` the profile against the Grimshaw
    profile aligned at the measured crest; u and w over the depth at each profile station
    when the measured crest reaches it (not before ``measure.profile_time``), against
    theory at the measured crest position.
    """

    def __init__(self, case: Case, flume: Flume) -> None:
        from . import diagnostics as dg

        self.dg = dg
        self.case, self.flume = case, flume
        self.wave = wave_of(case)
        self.depth = case.flume.depth
        self.dx = case.resolution.dx
        length = case.flume.length_factor * self.depth
        self.x_grid = np.arange(self.dx, length, self.dx)
        pa = flume.particles
        self.x0_paddle = float(pa.x[pa.moving & (pa.kind == 1)].max())
        self.rows: list[list[float]] = []  # t, paddle x, x_crest, eta_crest, gauges...
        self.snapshots: dict[str, dict[str, Any]] = {}
        self.velocity: dict[str, dict[str, Any]] = {}
        self._todo = sorted(case.measure.snapshot_times)

    def _eta(self) -> np.ndarray:
        pa, f = self.flume.particles, self.flume.fluid
        return self.dg.surface_elevation(
            pa.x, pa.z, pa.free_surface, f, self.depth, self.dx, self.x_grid
        )

    def _crest(self, eta: np.ndarray) -> tuple[float, float]:
        # the wave, not the water piled against the paddle: look beyond 2 depths from it
        pa = self.flume.particles
        paddle = float(pa.x[pa.moving & (pa.kind == 1)].max())
        ok = self.x_grid > paddle + 2.0 * self.depth
        if not ok.any():
            return float("nan"), float("nan")
        return self.dg.crest(self.x_grid[ok], eta[ok])

    def pending_times(self) -> list[float]:
        out = list(self._todo)
        if self.flume.time < self.case.measure.profile_time:
            out.append(self.case.measure.profile_time)
        return [t for t in out if t > self.flume.time + 1e-12]

    def sample(self) -> None:
        pa, f = self.flume.particles, self.flume.fluid
        eta = self._eta()
        xc, hc = self._crest(eta)
        paddle = float(pa.x[pa.moving & (pa.kind == 1)].max()) - self.x0_paddle
        gauges = [
            self.dg.gauge_elevation(pa.x, pa.z, f, self.depth, self.dx, xg)
            for xg in self.case.measure.gauges
        ]
        self.rows.append([self.flume.time, paddle, xc, hc, *gauges])
        self._profiles(self.flume.time)

    def at_times(self) -> None:
        t = self.flume.time
        while self._todo and t >= self._todo[0] - 1e-9:
            self._todo.pop(0)
            eta = self._eta()
            xc, hc = self._crest(eta)
            window = 2.0 * self.depth / max(self.wave.alpha, 1e-6)
            err = self.dg.profile_rms_error(self.x_grid, eta, self.wave, xc, window)
            theory_x = float(self.flume.paddle.crest_position(t))
            self.snapshots[f"{t:g}"] = {
                "x_crest": xc,
                "x_crest_theory": theory_x,
                "height": hc,
                "height_error_percent": 100.0 * (hc - self.wave.height) / self.wave.height,
                "profile_rms_error": err,
                "x": self.x_grid.tolist(),
                "eta": [None if not np.isfinite(v) else float(v) for v in eta],
            }

    def _profiles(self, t: float) -> None:
        """u, w over the depth at each station once the measured crest has reached it
        (and not before ``measure.profile_time``), against Grimshaw at that crest."""
        if t < self.case.measure.profile_time - 1e-9:
            return
        todo = [xs for xs in self.case.measure.profile_stations if f"{xs:g}" not in self.velocity]
        if not todo:
            return
        pa, f = self.flume.particles, self.flume.fluid
        xc, _ = self._crest(self._eta())
        if not np.isfinite(xc):
            return
        for xs in todo:
            if xc < xs:
                continue
            z, u, w = self.dg.velocity_profile(pa.x, pa.z, pa.u, pa.w, f, xs, self.dx)
            err_u, err_w = self.dg.velocity_profile_error(z, u, w, self.wave, xs, 0.0, xc)
            self.velocity[f"{xs:g}"] = {
                "t": t,
                "x_crest": xc,
                "error_u": err_u,
                "error_w": err_w,
                "z": z.tolist(),
                "u": u.tolist(),
                "w": w.tolist(),
            }

    def summary(self) -> dict[str, Any]:
        wave, paddle = self.wave, self.flume.paddle
        rows = np.asarray(self.rows, dtype=float)
        theory = {
            "celerity": wave.celerity,
            "froude": wave.froude,
            "alpha": wave.alpha,
            "height": wave.height,
            "stroke": paddle.stroke,
            "paddle_velocity_max": paddle.velocity_max,
            "duration": paddle.duration,
            "decay_coefficient": wave.decay_coefficient,
        }
        measured: dict[str, Any] = {}
        if rows.size:
            t, xc, hc = rows[:, 0], rows[:, 2], rows[:, 3]
            # formed: the paddle has stopped and the crest is 5 depths out
            formed = (t >= paddle.duration) & (xc > 5.0 * self.depth) & np.isfinite(xc)
            measured["celerity"] = self.dg.fit_celerity(t[formed], xc[formed])
            measured["celerity_error_percent"] = (
                100.0 * (measured["celerity"] - wave.celerity) / wave.celerity
            )
            measured["stroke"] = float(np.nanmax(rows[:, 1]))
            if formed.any():
                h0 = float(hc[formed][0])
                measured["height_at_formation"] = h0
                measured["time_of_formation"] = float(t[formed][0])
                measured["height_loss_percent"] = {
                    f"{a:.3g}": 100.0 * (b - h0) / h0
                    for a, b in zip(t[formed][::10], hc[formed][::10], strict=True)
                }
        measured["height_error_percent"] = {
            k: v["height_error_percent"] for k, v in self.snapshots.items()
        }
        measured["profile_rms_error"] = {
            k: v["profile_rms_error"] for k, v in self.snapshots.items()
        }
        measured["velocity_profile_error"] = {
            k: {"u": v["error_u"], "w": v["error_w"], "t": v["t"]} for k, v in self.velocity.items()
        }
        return {
            "theory": theory,
            "measured": measured,
            "crest": [[r[0], r[2], r[3]] for r in self.rows],
            "paddle": [[r[0], r[1]] for r in self.rows],
            "snapshots": self.snapshots,
            "velocity_profiles": self.velocity,
        }

    def write_gauges(self, path: Path) -> None:
        head = "t_s,paddle_m,x_crest_m,eta_crest_m," + ",".join(
            f"eta_at_{g:g}m" for g in self.case.measure.gauges
        )
        body = "\n".join(",".join(f"{v:.6g}" for v in r) for r in self.rows)
        from .output.files import write_text_atomic

        write_text_atomic(path, head + "\n" + body + "\n")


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


__all__ = ["run", "build", "wave_of", "SimulationError", "check_state", "SolitaryProbe"]
