"""Figures of a flume run (hydrostatic tank, dam break), written into ``figures/``.

The only solver-side module that imports matplotlib (Agg backend, PNG files).
Each case kind (isphflume.kinds) draws its figures with these functions:

- hydrostatic: ``pressure_depth.png`` (p against depth beside rho g (h - z)) and
  ``particles.png`` (the final particles coloured by pressure);
- dambreak: ``front.png`` (the surge front x/a against t sqrt(2g/a) beside Ritter or
  Stoker and Martin & Moyce's experiment), ``column.png`` (the column height at the back
  wall) and ``particles.png``;
- solitary: figures 5-11 of the paper (see :func:`solitary_figures`);
- runup: the solitary's, and ``runup.png`` (the shoreline's run-up R/h against
  t sqrt(g/h), beside Synolakis' law), per sweep ``runup_vs_epsilon.png``;
- every kind: ``budget.png`` (energy, the paddle's work and the fluid volume over time) and,
  for a flume that ends in a vertical wall, ``end_wall.png`` (force and run-up on it).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

__all__ = [
    "budget_figure",
    "dambreak_figures",
    "end_wall_figure",
    "hydrostatic_figure",
    "particles_figure",
    "runup_figure",
    "runup_sweep_figure",
    "solitary_figures",
]


def _save(fig, path: Path) -> Path:
    """Write ``fig`` to ``path``; a failed write is an OutputWriteError naming the file."""
    from isphflume.output.files import write_error

    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fig.tight_layout()
        fig.savefig(path, dpi=120)
    except OSError as err:  # a full disk, a permission
        raise write_error(path, err) from err
    finally:
        plt.close(fig)
    return path


def particles_figure(flume, path: Path, title: str = "") -> Path:
    """Fluid particles coloured by pressure (Pa), walls in grey."""
    pa = flume.particles
    f = flume.fluid
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.scatter(pa.x[~f], pa.z[~f], s=1, c="0.6", lw=0)
    sc = ax.scatter(pa.x[f], pa.z[f], s=2, c=pa.p[f] / 1000.0, cmap="viridis", lw=0)
    fig.colorbar(sc, ax=ax, label="pressure (kPa)")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.set_title(title or f"t = {flume.time:.3f} s")
    return _save(fig, path)


def hydrostatic_figure(case, flume, summary: dict[str, Any], folder: Path) -> list[Path]:
    pa = flume.particles
    f = flume.fluid
    d = case.tank.water_depth
    rho, g = case.fluid.density, case.fluid.gravity
    depth = d - pa.z[f]
    fig, ax = plt.subplots(figsize=(5, 5))
    ax.plot(pa.p[f] / 1000.0, depth, ".", ms=2, alpha=0.5, label="ISPH particles")
    zz = np.linspace(0, d, 50)
    ax.plot(rho * g * zz / 1000.0, zz, "k-", lw=1.5, label=r"$\rho g (h - z)$")
    ax.invert_yaxis()
    ax.set_xlabel("pressure (kPa)")
    ax.set_ylabel("depth h - z (m)")
    err = summary.get("pressure_error_rel")
    ax.set_title(
        f"hydrostatic tank, t = {flume.time:.2f} s\n"
        f"L2 error {100 * err:.2f} %, max |u| = {summary['max_speed']:.3g} m/s"
        if err is not None
        else "hydrostatic tank"
    )
    ax.legend()
    out = [_save(fig, folder / "pressure_depth.png")]
    out.append(particles_figure(flume, folder / "particles.png"))
    return out


def dambreak_figures(case, flume, summary: dict[str, Any], folder: Path) -> list[Path]:
    from ..theory.dambreak import MARTIN_MOYCE_FRONT

    d, g = case.dambreak, case.fluid.gravity
    a = d.column_width
    front = np.asarray(summary.get("front", []))
    theory = np.asarray(summary.get("front_theory", []))
    scale_t = np.sqrt(2.0 * g / a)  # T = t sqrt(2 g / a), Martin & Moyce's time
    out = []
    fig, ax = plt.subplots(figsize=(6, 4.5))
    if front.size:
        ax.plot(front[:, 0] * scale_t, front[:, 1] / a, "C0-", lw=2, label="ISPH (this run)")
    if theory.size:
        ax.plot(theory[:, 0] * scale_t, theory[:, 1] / a, "k--", label=summary.get("theory"))
    if d.downstream_depth == 0 and abs(d.column_height / a - 2.0) < 1e-6:
        ax.plot(
            MARTIN_MOYCE_FRONT[:, 0],
            MARTIN_MOYCE_FRONT[:, 1],
            "ks",
            mfc="none",
            label="Martin & Moyce (1952), exp.",
        )
    ax.set_xlabel(r"$t\,\sqrt{2g/a}$")
    ax.set_ylabel(r"front $x/a$")
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=1)
    ax.legend()
    ax.set_title(f"dam break, surge front (dx = {case.resolution.dx:g} m)")
    out.append(_save(fig, folder / "front.png"))

    col = np.asarray(summary.get("column_height", []))
    if col.size:
        fig, ax = plt.subplots(figsize=(6, 4.5))
        ax.plot(col[:, 0] * np.sqrt(g / a), col[:, 1] / d.column_height, "C1-", lw=2)
        ax.set_xlabel(r"$t\,\sqrt{g/a}$")
        ax.set_ylabel(r"column height at the back wall / H")
        ax.set_title("dam break, residual column")
        out.append(_save(fig, folder / "column.png"))
    out.append(particles_figure(flume, folder / "particles.png"))
    return out


def field_figure(flume, values, label: str, path: Path, title: str) -> Path:
    pa, f = flume.particles, flume.fluid
    fig, ax = plt.subplots(figsize=(10, 3))
    sc = ax.scatter(pa.x[f], pa.z[f], s=1.5, c=values[f], cmap="coolwarm", lw=0)
    fig.colorbar(sc, ax=ax, label=label)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.set_title(title)
    return _save(fig, path)


def solitary_figures(case, flume, summary: dict[str, Any], folder: Path) -> list[Path]:
    """Figures 5-11 of the paper from a solitary run (see the module docstring)."""
    from ..kinds.solitary_wave import wave_of

    wave, paddle = wave_of(case), flume.paddle
    h, H = case.flume.depth, wave.height
    out = []
    # fig. 5: eta(x) at the snapshot times beside Grimshaw at the theoretical crest
    fig, ax = plt.subplots(figsize=(10, 3.5))
    for k, (t, snap) in enumerate(summary.get("snapshots", {}).items()):
        x = np.asarray(snap["x"])
        eta = np.array([np.nan if v is None else v for v in snap["eta"]])
        ax.plot(x, eta / h, f"C{k}-", lw=1.2, label=f"ISPH t = {t} s")
        ax.plot(x, wave.eta(x, 0.0, x0=snap["x_crest_theory"]) / h, f"C{k}--", lw=1)
    ax.set_xlabel("x (m)")
    ax.set_ylabel(r"$\eta / h$")
    ax.set_title(f"free surface (dashed: Grimshaw, eps = {wave.epsilon:g}, h = {h:g} m)")
    ax.legend(fontsize=8)
    out.append(_save(fig, folder / "fig5_free_surface.png"))
    rows = np.asarray([r for r in summary.get("crest", [])], dtype=float)
    if rows.size:
        t = rows[:, 0]
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.5))
        a1.plot(t, rows[:, 1], "C0.", ms=3, label="ISPH crest")
        a1.plot(t, paddle.crest_position(t), "k--", label="theory C (t - t_c)")
        a1.set_xlabel("t (s)")
        a1.set_ylabel("crest x (m)")
        a1.legend()
        a2.plot(t, rows[:, 2] / H, "C1.", ms=3)
        a2.axhline(1.0, color="k", ls="--")
        a2.set_xlabel("t (s)")
        a2.set_ylabel("crest height / H")
        m = summary.get("measured", {})
        a1.set_title(
            f"celerity {m.get('celerity', float('nan')):.3f} m/s (theory {wave.celerity:.3f})"
        )
        out.append(_save(fig, folder / "crest.png"))
        # fig. 6: paddle motion
        pr = np.asarray(summary.get("paddle", []), dtype=float)
        fig, ax = plt.subplots(figsize=(5, 3.5))
        tt = np.linspace(0, max(t.max(), paddle.duration), 400)
        ax.plot(tt, [paddle.position_at(v) for v in tt], "k-", label="Goring (theory)")
        ax.plot(pr[:, 0], pr[:, 1], "C0.", ms=3, label="flume paddle")
        ax.set_xlabel("t (s)")
        ax.set_ylabel("paddle displacement (m)")
        ax.legend()
        out.append(_save(fig, folder / "fig6_paddle.png"))
    # fig. 7: gauges
    gauges = case.measure.gauges
    if rows.size and gauges:
        data = np.loadtxt(folder.parent / "gauges.csv", delimiter=",", skiprows=1, ndmin=2)
        fig, ax = plt.subplots(figsize=(10, 3.5))
        for k, xg in enumerate(gauges):
            ax.plot(data[:, 0], data[:, 4 + k] / h, f"C{k}-", lw=1, label=f"x = {xg:g} m")
            ax.plot(
                data[:, 0],
                wave.eta(xg, data[:, 0], x0=-wave.celerity * paddle.crest_time) / h,
                f"C{k}--",
                lw=1,
            )
        ax.set_xlabel("t (s)")
        ax.set_ylabel(r"$\eta / h$")
        ax.set_title("gauges (dashed: theory)")
        ax.legend(fontsize=8)
        out.append(_save(fig, folder / "fig7_gauges.png"))
    # fig. 8: velocity profiles
    vp = summary.get("velocity_profiles", {})
    if vp:
        fig, axes = plt.subplots(1, 2, figsize=(9, 4))
        g = case.fluid.gravity
        c0 = np.sqrt(g * h)
        for k, (xs, v) in enumerate(vp.items()):
            z = np.asarray(v["z"])
            zz = np.linspace(0, z.max() if z.size else h, 50)
            xs_f = float(xs)
            axes[0].plot(np.asarray(v["u"]) / c0, z / h, f"C{k}.", ms=4, label=f"x = {xs} m")
            axes[0].plot(wave.u(xs_f, zz, 0.0, x0=v["x_crest"]) / c0, zz / h, f"C{k}-")
            axes[1].plot(np.asarray(v["w"]) / c0, z / h, f"C{k}.", ms=4)
            axes[1].plot(wave.w(xs_f, zz, 0.0, x0=v["x_crest"]) / c0, zz / h, f"C{k}-")
        axes[0].set_xlabel(r"$u/\sqrt{gh}$")
        axes[1].set_xlabel(r"$w/\sqrt{gh}$")
        axes[0].set_ylabel("z / h")
        axes[0].legend()
        fig.suptitle("velocity over depth (lines: Grimshaw at the measured crest)")
        out.append(_save(fig, folder / "fig8_velocity.png"))
    pa = flume.particles
    t = flume.time
    out.append(field_figure(flume, pa.p, "p (Pa)", folder / "fig9_pressure.png", f"t = {t:.2f} s"))
    out.append(field_figure(flume, pa.u, "u (m/s)", folder / "fig10_u.png", f"t = {t:.2f} s"))
    out.append(field_figure(flume, pa.w, "w (m/s)", folder / "fig11_w.png", f"t = {t:.2f} s"))
    return out


def budget_figure(summary: dict[str, Any], path: Path) -> Path | None:
    """``budget.png``: kinetic, potential and total energy and the paddle's work (J/m)
    over time, and the fluid volume's change (percent), from summary["budget"]."""
    b = summary.get("budget") or {}
    if not b.get("t"):
        return None
    t = np.asarray(b["t"])
    fig, (ax, av) = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
    ax.plot(t, b["kinetic"], label="kinetic")
    ax.plot(t, b["potential"], label="potential (from t = 0)")
    ax.plot(t, b["total"], "k", label="total E")
    ax.plot(t, b["paddle_work"], "k--", label="paddle work W")
    ax.plot(t, b["balance"], "r", label="E - W (created > 0, dissipated < 0)")
    ax.set_ylabel("energy per unit width (J/m)")
    ax.legend(fontsize=8)
    vol = np.asarray(b["volume"])
    av.plot(t, 100.0 * (vol / vol[0] - 1.0))
    av.set_ylabel("fluid volume change (%)")
    av.set_xlabel("t (s)")
    return _save(fig, path)


def end_wall_figure(summary: dict[str, Any], path: Path) -> Path | None:
    """``end_wall.png``: the force of the water on the end wall per unit width (N/m,
    beside still water's rho g d^2 / 2) and the run-up on it (m above the still level,
    beside theory where the summary gives it) over time; None without ``end_wall``."""
    wall = summary.get("end_wall") or {}
    force, runup = np.asarray(wall.get("force", [])), np.asarray(wall.get("runup", []))
    if force.size == 0:
        return None
    fig, (af, ar) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    af.plot(force[:, 0], force[:, 1], "C0-", label="ISPH: sum of wall pressure x dx")
    af.axhline(wall.get("force_still", 0.0), color="k", ls="--", lw=1, label=r"$\rho g d^2/2$")
    af.set_ylabel("force on the end wall (N/m)")
    af.legend(fontsize=8)
    ar.plot(runup[:, 0], runup[:, 1], "C1-", label="ISPH: top of the water on the wall")
    if wall.get("runup_max_theory") is not None:
        ar.axhline(wall["runup_max_theory"], color="k", ls=":", lw=1, label=wall.get("theory"))
    ar.set_ylabel("run-up above the still level (m)")
    ar.set_xlabel("t (s)")
    ar.legend(fontsize=8)
    af.set_title(f"end wall at x = {wall.get('x_wall', float('nan')):.4g} m")
    return _save(fig, path)


def runup_figure(summary: dict[str, Any], h: float, g: float, path: Path) -> Path | None:
    """``runup.png``: the shoreline's run-up R/h (its rise above the still shoreline, over
    the still depth h, m) and its position against t* = t sqrt(g/h), beside Synolakis'
    law for the maximum; None without a shoreline history."""
    shore = summary.get("shoreline") or {}
    rows = np.asarray(shore.get("history", []), dtype=float)
    if rows.size == 0:
        return None
    ts = rows[:, 0] * np.sqrt(g / h)
    fig, (ar, ax) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    ar.plot(ts, rows[:, 2] / h, "C0-", label="ISPH: shoreline's rise")
    if shore.get("runup_max_over_h_law") is not None:
        ar.axhline(shore["runup_max_over_h_law"], color="k", ls=":", lw=1,
                   label="Synolakis (1987), non-breaking")  # fmt: skip
    ar.set_ylabel("run-up R/h")
    ar.legend(fontsize=8)
    ax.plot(ts, rows[:, 1], "C1-")
    ax.set_ylabel("shoreline x (m)")
    ax.set_xlabel(r"$t\,\sqrt{g/h}$")
    ar.set_title(f"run-up: max R/h = {shore.get('runup_max_over_h', float('nan')):.3g}")
    return _save(fig, path)


def runup_sweep_figure(rows, path: Path) -> Path | None:
    """``runup_vs_epsilon.png``: the maximum run-up R/h of each run against eps, beside
    Synolakis' law on each run's beach; None without runs that measured it."""
    pts = []
    for r in rows:
        try:
            pts.append((float(r["epsilon"]), float(r["flume_runup_over_h"]),
                        float(r["beach_slope"])))  # fmt: skip
        except (KeyError, TypeError, ValueError):
            continue
    pts = [p for p in pts if np.isfinite(p[1])]
    if not pts:
        return None
    eps, rh, slope = (np.asarray(v) for v in zip(*pts, strict=True))
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(eps, rh, "o", label="ISPH")
    e = np.linspace(0.0, max(eps.max(), 0.05) * 1.1, 100)
    ax.plot(e, 2.831 * np.sqrt(1.0 / slope[0]) * e**1.25, "k:",
            label=f"Synolakis (1987), 1:{1.0 / slope[0]:.4g}")  # fmt: skip
    ax.set_xlabel(r"$\epsilon = H/h$")
    ax.set_ylabel("maximum run-up R/h")
    ax.legend(fontsize=8)
    return _save(fig, path)
