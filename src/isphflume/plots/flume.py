"""Figures of a flume run (hydrostatic tank, dam break), written into ``figures/``.

The only solver-side module that imports matplotlib (Agg backend, PNG files).
``figures(case, flume, summary, folder)`` draws what the case kind calls for:

- hydrostatic: ``pressure_depth.png`` (p against depth beside rho g (h - z)) and
  ``particles.png`` (the final particles coloured by pressure);
- dambreak: ``front.png`` (the surge front x/a against t sqrt(2g/a) beside Ritter or
  Stoker and Martin & Moyce's experiment), ``column.png`` (the column height at the back
  wall) and ``particles.png``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

__all__ = ["figures", "particles_figure", "hydrostatic_figure", "dambreak_figures"]


def _save(fig, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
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


def figures(case, flume, summary: dict[str, Any], folder: str | Path) -> list[Path]:
    """Every figure for this case kind; returns the paths written."""
    folder = Path(folder)
    if case.kind == "hydrostatic":
        return hydrostatic_figure(case, flume, summary, folder)
    if case.kind == "dambreak":
        return dambreak_figures(case, flume, summary, folder)
    return [particles_figure(flume, folder / "particles.png")]
