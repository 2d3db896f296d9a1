"""The solitary wave's probe: what the flume measures of the generated wave, over time.

:class:`SolitaryProbe` records, every diagnostics interval, the free surface, the crest
(position and height), the gauges and the paddle's displacement, and at its own times the
free-surface snapshots and velocity profiles; its summary is the wave's part of
``summary.json`` (theory, measured, crest and paddle tracks, snapshots, profiles).
:func:`flume_measurements` (from :mod:`.solitary_readback`, re-exported) reads the derived
numbers (peak paddle velocity, Froude number, tail decay) back from such a summary.
Units: m, s, m/s.
"""

from __future__ import annotations

import functools
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..kinds.base import Probe
from .solitary_readback import DECAY_WINDOW, flume_measurements

if TYPE_CHECKING:
    from ..config import Case
    from ..model import Flume

__all__ = ["DECAY_WINDOW", "WALL_MARGIN", "SolitaryProbe", "flume_measurements"]

#: the wave's propagation is judged until its crest is this far from the end wall, m
WALL_MARGIN = 0.5


def _finite(v: float) -> float | None:
    """v, or None (JSON null) where it is NaN or infinite."""
    return float(v) if math.isfinite(v) else None


class SolitaryProbe(Probe):
    """What the flume measures of the generated wave (figures 5-8 of the paper).

    Every diagnostics interval: the free surface eta(x) (diagnostics.surface_elevation on
    bins of 2 dx), the crest position and height, eta at the gauges and the paddle's
    displacement.  At each ``measure.snapshot_times`` the profile against the Grimshaw
    profile aligned at the measured crest; u and w over the depth at each profile station
    when the measured crest reaches it (not before ``measure.profile_time``), against
    theory (Grimshaw's, and the exact wave's) at the measured crest position.
    """

    def __init__(self, case: Case, flume: Flume) -> None:
        from .. import diagnostics as dg
        from ..kinds.solitary_wave import wave_of

        self.dg = dg
        self.case, self.flume = case, flume
        self.wave = wave_of(case)
        self.depth = case.flume.depth
        self.dx = case.resolution.dx
        # the surface the pressure's p = 0 is put on (sph.surface_offset); the reader's
        # stretched columns stand on a flat bed at z = 0
        self.stretched = case.sph.surface_offset == "stretched" and case.bed.flat
        length = case.flume.length_factor * self.depth
        self.length = length
        self.x_grid = np.arange(self.dx, length, self.dx)
        pa = flume.particles
        self.x0_paddle = float(pa.x[pa.moving & (pa.kind == 1)].max())
        self.rows: list[list[float]] = []  # t, paddle x, x_crest, eta_crest, gauges...
        self.snapshots: dict[str, dict[str, Any]] = {}
        self.velocity: dict[str, dict[str, Any]] = {}
        self._todo = sorted(case.measure.snapshot_times)
        # a wave placed in the flume at t = 0 has no paddle transient to wait out, but
        # the projection's first steps adjust it (its crest dips 1.7 % within 0.2 s and
        # comes back by 0.4 s at dx = 0.02): it counts as formed once its crest has
        # travelled two half-widths (h/alpha); a paddle's wave when the paddle stops
        placed = case.wave.generation == "initial"
        self.profile_time = 0.0 if placed else case.measure.profile_time
        # a placed wave's profile at a station its crest starts beyond would be the
        # prescribed initial flow: such stations are not read
        self._behind = set()
        if placed:
            from ..kinds.solitary_wave import initial_crest

            x0 = initial_crest(case)
            self._behind = {f"{xs:g}" for xs in case.measure.profile_stations if xs <= x0}
        self.formation_time = (
            2.0 * self.depth / (self.wave.alpha * self.wave.celerity)
            if placed
            else flume.paddle.duration
        )

    def _eta(self) -> np.ndarray:
        pa, f = self.flume.particles, self.flume.fluid
        return self.dg.surface_elevation(
            pa.x, pa.z, pa.free_surface, f, self.depth, self.dx, self.x_grid, self.stretched
        )

    def _crest(self, eta: np.ndarray) -> tuple[float, float]:
        """Crest position and height (m): a sech^2 fitted over the wave's half-width
        (diagnostics.crest_fit; the highest bin of a noisy particle surface reads high)."""
        # the wave, not the water piled against the paddle: look beyond 2 depths from it
        pa = self.flume.particles
        paddle = float(pa.x[pa.moving & (pa.kind == 1)].max())
        ok = self.x_grid > paddle + 2.0 * self.depth
        if not ok.any():
            return float("nan"), float("nan")
        width = self.depth / max(self.wave.alpha, 1e-6)
        return self.dg.crest_fit(self.x_grid[ok], eta[ok], width)

    def state(self) -> dict[str, Any]:
        """What the probe has recorded (for a checkpoint)."""
        return {
            "rows": self.rows,
            "snapshots": self.snapshots,
            "velocity": self.velocity,
            "todo": self._todo,
        }

    def restore(self, state: dict[str, Any]) -> None:
        self.rows, self.snapshots = state["rows"], state["snapshots"]
        self.velocity, self._todo = state["velocity"], state["todo"]

    def pending_times(self) -> list[float]:
        out = list(self._todo)
        if self.flume.time < self.profile_time:
            out.append(self.profile_time)
        return [t for t in out if t > self.flume.time + 1e-12]

    def sample(self) -> None:
        pa, f = self.flume.particles, self.flume.fluid
        eta = self._eta()
        xc, hc = self._crest(eta)
        paddle = float(pa.x[pa.moving & (pa.kind == 1)].max()) - self.x0_paddle
        gauges = [
            self.dg.gauge_elevation(pa.x, pa.z, f, self.depth, self.dx, xg, self.stretched)
            for xg in self.case.measure.gauges
        ]
        self.rows.append([self.flume.time, paddle, xc, hc, *gauges])
        self._profiles(self.flume.time, xc)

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

    def _profiles(self, t: float, xc: float) -> None:
        """u, w over the depth at each station once the measured crest ``xc`` (m) has
        reached it (and not before ``measure.profile_time``), against Grimshaw and the
        exact wave there."""
        if t < self.profile_time - 1e-9:
            return
        todo = [
            xs
            for xs in self.case.measure.profile_stations
            if f"{xs:g}" not in self.velocity and f"{xs:g}" not in self._behind
        ]
        if not todo:
            return
        pa, f = self.flume.particles, self.flume.fluid
        if not np.isfinite(xc):
            return
        for xs in todo:
            if xc < xs:
                continue
            z, u, w = self.dg.velocity_profile(pa.x, pa.z, pa.u, pa.w, f, xs, self.dx)
            err_u, err_w = self.dg.velocity_profile_error(z, u, w, self.wave, xs, 0.0, xc)
            # and against the exact wave (theory.exact.ConformalMap) at the same crest:
            # Grimshaw's series itself is 0.03 of u_max off it at eps = 0.3, 0.2 at 0.6
            exact = self._exact
            err_u_exact, err_w_exact = (
                self.dg.velocity_profile_error(z, u, w, exact, xs, 0.0, xc)
                if exact is not None
                else (math.nan, math.nan)
            )
            # the flux check, exact for a wave of permanent form (c: the exact wave's), of
            # the flume's column and of Grimshaw's u at the same eta
            eta = self.dg.gauge_elevation(pa.x, pa.z, f, self.depth, self.dx, xs, self.stretched)
            c = self._exact_celerity()
            eta_th = float(self.wave.eta(xs, 0.0, xc))
            self.velocity[f"{xs:g}"] = {
                "t": t,
                "x_crest": xc,
                "error_u": err_u,
                "error_w": err_w,
                "error_u_exact": _finite(err_u_exact),
                "error_w_exact": _finite(err_w_exact),
                "eta": eta,
                "flux_error": _finite(self.dg.flux_error(u, eta, self.depth, c)),
                "flux_error_theory": _finite(
                    float(self.wave.flux(xs, 0.0, xc)) / (c * eta_th) - 1.0
                ),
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
            # formed: the paddle has stopped and the crest is 5 depths out; free: and
            # the end wall is still two half-widths (h/alpha) ahead of the crest, before
            # the crest first got nearer (after that the wave runs up the wall, and the
            # crest found is the reflected wave's)
            formed = (t >= self.formation_time) & (xc > 5.0 * self.depth) & np.isfinite(xc)
            near_end = formed & (xc > self.length - 2.0 * self.depth / max(wave.alpha, 1e-6))
            if self.case.measure.reflection_cutoff and near_end.any():
                t_end_free = float(t[near_end][0])
                formed &= t < t_end_free
                measured["end_wall_reached"] = t_end_free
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
            measured["propagation"] = self._propagation(t, xc, hc, formed, measured)
        measured["height_error_percent"] = {
            k: v["height_error_percent"] for k, v in self.snapshots.items()
        }
        measured["profile_rms_error"] = {
            k: v["profile_rms_error"] for k, v in self.snapshots.items()
        }
        measured["velocity_profile_error"] = {
            k: {
                "u": v["error_u"],
                "w": v["error_w"],
                "u_exact": v.get("error_u_exact"),
                "w_exact": v.get("error_w_exact"),
                "t": v["t"],
                "flux": v.get("flux_error"),
                "flux_theory": v.get("flux_error_theory"),
            }
            for k, v in self.velocity.items()
        }
        return {
            "theory": theory,
            "measured": measured,
            "crest": [[r[0], r[2], r[3]] for r in self.rows],
            "paddle": [[r[0], r[1]] for r in self.rows],
            "snapshots": self.snapshots,
            "velocity_profiles": self.velocity,
        }

    def _exact_celerity(self) -> float:
        """The exact solitary wave's celerity (m/s; theory.solitary.exact_values)."""
        from ..theory.solitary import exact_values

        froude, _ = exact_values(self.case.wave.epsilon)
        return float(froude * np.sqrt(self.case.fluid.gravity * self.depth))

    def _propagation(self, t, xc, hc, formed, measured) -> dict[str, Any]:
        """The wave from its formation until its crest is ``WALL_MARGIN`` from the end wall:
        the crest height's largest departure from its height at formation (percent), the
        slope of a straight line fitted to it (percent of H per second), and the celerity
        against the exact solitary wave's (theory.solitary.exact_values, Clamond & Dutykh's
        method) as well as Grimshaw's."""
        wave = self.wave
        out: dict[str, Any] = {"wall_margin": WALL_MARGIN}
        exact_c = self._exact_celerity()
        out["celerity_exact"] = exact_c if np.isfinite(exact_c) else None
        if np.isfinite(exact_c) and np.isfinite(measured.get("celerity", np.nan)):
            out["celerity_error_exact_percent"] = 100.0 * (measured["celerity"] / exact_c - 1.0)
        # from formation (not cut at the wall's first reflection window: 0.5 m is nearer)
        run = (t >= self.formation_time) & (xc > 5.0 * self.depth) & np.isfinite(hc)
        run &= np.cumsum(run & (xc > self.length - WALL_MARGIN)) == 0
        if run.sum() < 3:
            return out
        t_run, h_run = t[run], hc[run]
        h0 = float(h_run[0])
        slope = float(np.polyfit(t_run, h_run, 1)[0])
        out.update(
            t_start=float(t_run[0]),
            t_end=float(t_run[-1]),
            height_at_formation=h0,
            height_at_formation_error_percent=100.0 * (h0 / wave.height - 1.0),
            height_departure_max_percent=float(100.0 * np.max(np.abs(h_run / h0 - 1.0))),
            height_slope_percent_per_s=100.0 * slope / wave.height,
        )
        # the same until the end wall is two half-widths (h/alpha) ahead of the crest: a
        # long wave (small eps) runs up the wall while its crest is still metres from it,
        # and the crest within 0.5 m of the wall is then raised by its own reflection
        free = run & (xc <= self.length - 2.0 * self.depth / max(wave.alpha, 1e-6))
        free &= np.cumsum(run & ~free) == 0
        if free.sum() >= 3:
            h_free = hc[free]
            out.update(
                t_end_free=float(t[free][-1]),
                height_departure_max_free_percent=float(100.0 * np.max(np.abs(h_free / h0 - 1.0))),
                height_slope_free_percent_per_s=100.0
                * float(np.polyfit(t[free], h_free, 1)[0])
                / wave.height,
            )
        # the instrument's reading of the exact wave: the crest fit on the exact profile,
        # noise-free on the same bins, over the same width (a sech^2 reads it low: 0.5 %
        # at eps = 0.3, 2.1 % at 0.6), and the height at formation against that reading
        reading = self._exact_reading()
        if reading is not None:
            out["height_reading_exact"] = reading
            out["height_at_formation_error_reading_percent"] = 100.0 * (
                h0 / (reading * wave.height) - 1.0
            )
            # to 0.5 m before the wall against what a lossless wave reads there: the
            # crest fit on the exact wave plus its mirror image at each crest position
            # (its rise near the wall is the reflection's: +0.95 % of H at 9.33 m and
            # +2.2 % at 9.43 m for the paper's case), not against a wave without a wall.
            # First order in the overlap: nearer the wall than about one half-width
            # (h/alpha) the collision's delay makes the real rise smaller than this
            near = self.length - 4.0 * self.depth / max(wave.alpha, 1e-6)
            lossless = np.array(
                [
                    (self._exact_reading(float(x), image=True) or np.nan) / reading
                    if x > near
                    else 1.0
                    for x in xc[run]
                ]
            )
            departure = h_run / h0 - lossless
            if np.isfinite(departure).all():
                out["height_departure_max_lossless_percent"] = float(
                    100.0 * np.max(np.abs(departure))
                )
        return out

    @functools.cached_property
    def _exact(self):
        """The exact solitary wave of the case's height (theory.exact.ExactSolitaryWave),
        built once; None outside eps = (0, 0.75]."""
        from ..theory.exact import ExactSolitaryWave

        try:
            return ExactSolitaryWave(self.depth, self.case.wave.epsilon, self.case.fluid.gravity)
        except (ValueError, RuntimeError):
            return None

    def _exact_reading(self, x_crest: float | None = None, image: bool = False) -> float | None:
        """What :meth:`_crest` reads, over H, on the exact solitary wave of the case's
        height (theory.exact), noise-free on the same bins: with its crest mid-channel, or
        at ``x_crest`` (m) and, with ``image``, plus its mirror image in the end wall at
        x = L, eta(x) + eta(2 L - x): the wave and its reflection superposed, as a lossless
        wall reflects a wave to first order in the overlap.  None outside eps = (0, 0.75]."""
        exact = self._exact
        if exact is None:
            return None
        if x_crest is None:
            x_crest = 0.5 * self.length + 0.37 * self.dx  # off the bins' lattice
        eta = exact.eta(self.x_grid, 0.0, x_crest)
        if image:
            eta = eta + exact.eta(2.0 * self.length - self.x_grid, 0.0, x_crest)
        width = self.depth / max(self.wave.alpha, 1e-6)
        ok = self.x_grid > x_crest - 3.0 * width  # the fit reads within a width of the crest
        _, height = self.dg.crest_fit(self.x_grid[ok], eta[ok], width)
        return _finite(height / exact.height)

    def write(self, folder: Path) -> None:
        """``gauges.csv``: t, the paddle's displacement, the crest and eta at each gauge."""
        self.write_gauges(folder / "gauges.csv")

    def write_gauges(self, path: Path) -> None:
        head = "t_s,paddle_m,x_crest_m,eta_crest_m," + ",".join(
            f"eta_at_{g:g}m" for g in self.case.measure.gauges
        )
        body = "\n".join(",".join(f"{v:.6g}" for v in r) for r in self.rows)
        from ..output.files import write_text_atomic

        write_text_atomic(path, head + "\n" + body + "\n")
