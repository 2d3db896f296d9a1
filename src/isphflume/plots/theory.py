"""Figures of the solitary-wave theory (Farhadi et al. 2016, figs. 6, 12 and 13).

The only theory module that imports matplotlib (Agg backend, PNG files).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from isphflume.theory.solitary import EXACT_FROUDE  # noqa: E402
from isphflume.theory.wavemaker import PaddleMotion  # noqa: E402

__all__ = ["fig6_paddle_motion", "fig12_stroke_velocity", "fig13_froude_decay"]


def _save(fig, path: Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def fig6_paddle_motion(motion: PaddleMotion, path: Path) -> Path:
    """Fig. 6: paddle law of motion xi(t) (m) and dimensionless velocity u/sqrt(gh)."""
    wave = motion.wave
    fig, (ax_x, ax_u) = plt.subplots(1, 2, figsize=(10, 4))
    ax_x.plot(motion.t, motion.position, "b-")
    ax_x.set_xlabel("t (s)")
    ax_x.set_ylabel("paddle position xi (m)")
    ax_x.set_title(f"(a) law of motion, eps = {wave.epsilon:g}, h = {wave.depth:g} m")
    ax_u.plot(motion.t, motion.velocity / wave.shallow_water_speed, "b-")
    ax_u.axvline(motion.crest_passes_paddle, color="0.6", ls=":", lw=1)
    ax_u.set_xlabel("t (s)")
    ax_u.set_ylabel("u / sqrt(g h)")
    peak = motion.velocity_max / wave.shallow_water_speed
    ax_u.set_title(f"(b) paddle velocity, max {peak:.3f}")
    for ax in (ax_x, ax_u):
        ax.grid(alpha=0.3)
    return _save(fig, path)


def fig12_stroke_velocity(rows: Sequence[Mapping[str, float]], depth: float, path: Path) -> Path:
    """Fig. 12: paddle stroke (m) and peak paddle velocity (m/s) against eps."""
    eps = np.array([r["epsilon"] for r in rows])
    fig, (ax_s, ax_v) = plt.subplots(1, 2, figsize=(10, 4))
    ax_s.plot(eps, [r["stroke"] for r in rows], "bo-")
    ax_s.set_ylabel("stroke S (m)")
    ax_s.set_title(f"(a) paddle stroke, h = {depth:g} m")
    ax_v.plot(eps, [r["paddle_velocity_max"] for r in rows], "ro-")
    ax_v.set_ylabel("peak paddle velocity (m/s)")
    ax_v.set_title("(b) peak paddle velocity")
    for ax in (ax_s, ax_v):
        ax.set_xlabel("eps = H/h")
        ax.grid(alpha=0.3)
    return _save(fig, path)


def fig13_froude_decay(rows: Sequence[Mapping[str, float]], depth: float, path: Path) -> Path:
    """Fig. 13: Froude number and outskirts decay coefficient against eps, exact as stars."""
    eps = np.array([r["epsilon"] for r in rows])
    lo, hi = eps.min() - 1e-9, eps.max() + 1e-9
    exact = EXACT_FROUDE[(EXACT_FROUDE[:, 0] >= lo) & (EXACT_FROUDE[:, 0] <= hi)]
    fig, (ax_f, ax_b) = plt.subplots(1, 2, figsize=(10, 4))
    ax_f.plot(eps, [r["froude"] for r in rows], "b-", label="theory")
    ax_f.plot(exact[:, 0], exact[:, 1], "k*", ms=9, label="exact")
    ax_f.set_ylabel("F = C / sqrt(g h)")
    ax_f.set_title(f"(a) Froude number, h = {depth:g} m")
    ax_b.plot(eps, [r["decay_coefficient"] for r in rows], "b-", label="2 alpha")
    ax_b.plot(
        eps, [r["decay_coefficient_stokes"] for r in rows], "r--", label="beta h (eq. 25, theory F)"
    )
    ax_b.plot(exact[:, 0], exact[:, 2], "k*", ms=9, label="beta h (exact F)")
    ax_b.set_ylabel("decay coefficient")
    ax_b.set_title("(b) outskirts decay coefficient")
    for ax in (ax_f, ax_b):
        ax.set_xlabel("eps = H/h")
        ax.grid(alpha=0.3)
        ax.legend()
    return _save(fig, path)
