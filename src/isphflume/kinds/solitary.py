"""A piston paddle generates a solitary wave in a flume of constant depth (the paper, sec. 6).

Settings: ``[flume]`` (depth h, length and wall height in h), ``[wave]`` (eps = H/h, the
order of Grimshaw's wave, where the paddle starts), ``[measure]`` (gauges, snapshot
times, velocity-profile stations) and ``[bed]`` (flat, a bed profile or a plane beach:
:mod:`isphflume.bathymetry`).  The paddle follows Goring's law for the target wave
(:mod:`isphflume.kinds.solitary_wave`); the probe
(:class:`~isphflume.diagnostics.solitary_probe.SolitaryProbe`) tracks the crest, the
gauges and the paddle, and takes snapshots and profiles against theory.  Figures 5-11 of
the paper per run, 12 and 13 per sweep over eps; netCDF: ``gauges.nc`` and
``crest.nc``; a snapshot's surface beside the target wave's.  Units: m, s, m/s.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..bathymetry import Bed, bed_profile, check_profile
from ..diagnostics.solitary_probe import DECAY_WINDOW
from ..geometry import level_up_to
from ..particles import FLUID
from . import register
from .base import Kind, Probe, Probes
from .solitary_settings import (
    Flume,
    Measure,
    Wave,
    wall_height_factor,
    warn_if_exact_on_a_slope,
    warn_if_overtopped,
)
from .solitary_wave import (
    EXACT_EPSILON_MAX,
    initial_crest,
    paddle_of,
    target_of,
    theory_numbers,
    wave_of,
)

if TYPE_CHECKING:
    import xarray as xr

    from ..config import Case
    from ..model import Flume as FlumeModel
    from ..results import ResultRow

__all__ = ["Flume", "Measure", "SOLITARY_COLUMNS", "Solitary", "Wave"]


def _wave_reach(case: Case) -> float:
    """Where a placed wave's columns end, m: its front 4 h/alpha ahead of the crest (where
    eta ~ 1e-3 H), up to the next whole dx."""
    dx = case.resolution.dx
    front = initial_crest(case) + 4.0 * case.flume.depth / wave_of(case).alpha
    return math.ceil(front / dx - 1e-9) * dx


def _carry(pa, target, x0: float) -> None:
    """Give every fluid particle the placed wave's velocity (m/s), crest at x0 (m)."""
    fluid = pa.kind == FLUID
    pa.u[fluid], pa.w[fluid] = target.velocity(pa.x[fluid], pa.z[fluid], 0.0, x0)


#: Columns of ``sweep.csv`` for a solitary-wave sweep, after ``name`` and the varied keys.
#: theory_*: Grimshaw (third order, or the case's wave.order) and Goring's paddle;
#: exact_*: the exact solitary wave (theory.solitary.EXACT_FROUDE, cubic spline in eps,
#: exact at the tabulated eps = 0.1, 0.2, ..., 0.7, empty outside that range);
#: flume_*: measured in the run.
SOLITARY_COLUMNS = (
    "status",
    "reason",
    "theory_stroke_m",
    "flume_stroke_m",
    "theory_paddle_velocity_max_m_s",
    "flume_paddle_velocity_max_m_s",
    "theory_celerity_m_s",
    "flume_celerity_m_s",
    "theory_froude",
    "exact_froude",
    "flume_froude",
    "theory_decay_2alpha",
    "exact_decay_stokes",
    "theory_decay_ln_fit",
    "flume_decay_ahead",
    "flume_decay_behind",
    "decay_snapshot_t_s",
    "flume_crest_height_m",
    "theory_height_m",
    "n_particles",
    "steps",
    "wall_seconds",
)


def _channel(case: Case) -> tuple[float, float]:
    """The channel's length and wall height on the lattice (whole numbers of dx), m."""
    f, dx = case.flume, case.resolution.dx
    return (
        round(f.length_factor * f.depth / dx) * dx,
        round(wall_height_factor(case) * f.depth / dx) * dx,
    )


class Solitary(Kind):
    name = "solitary"
    description = "a piston-generated solitary wave in a flume, against Grimshaw's wave"
    sections = {"flume": Flume, "wave": Wave, "measure": Measure, "bed": Bed}
    sweep_columns = SOLITARY_COLUMNS
    print_columns = (
        "status", "flume_stroke_m", "flume_paddle_velocity_max_m_s", "flume_froude",
        "exact_froude", "flume_decay_ahead", "flume_decay_behind", "wall_seconds",
    )  # fmt: skip

    def check(self, case: Case) -> None:
        f, dx = case.flume, case.resolution.dx
        if dx >= f.depth:
            raise ValueError(f"resolution.dx = {dx} must be smaller than flume.depth = {f.depth}")
        if f.depth / dx < 4:
            raise ValueError(
                f"resolution.dx = {dx} leaves fewer than 4 particles over flume.depth"
                f" = {f.depth}; use dx <= {f.depth / 4:.4g}"
            )
        channel = f.length_factor * f.depth
        for key in ("gauges", "profile_stations"):
            values = getattr(case.measure, key)
            if values and values[-1] >= channel:
                raise ValueError(
                    f"measure.{key} = {values}: every entry must lie inside the channel,"
                    f" < flume.length_factor * flume.depth = {channel:g} m"
                )

        check_profile(case.bed, *_channel(case), dx)
        if case.bed.flat:
            warn_if_overtopped(case)
        warn_if_exact_on_a_slope(case)
        if case.wave.paddle == "exact" and case.wave.epsilon > EXACT_EPSILON_MAX:
            raise ValueError(
                f'wave.paddle = "exact" needs wave.epsilon <= {EXACT_EPSILON_MAX}'
                f" (got {case.wave.epsilon}): nearer the highest wave the exact solver's"
                " iterations are not converged here"
            )
        if case.wave.generation == "initial":
            x0, reach = initial_crest(case), 4.0 * f.depth / wave_of(case).alpha
            if x0 + reach >= channel:
                raise ValueError(
                    f"wave.initial_crest = {x0:.4g} m puts the wave's front (4 h/alpha ="
                    f" {reach:.3g} m ahead of the crest) past the end wall at {channel:g} m"
                )
            if not case.bed.flat:
                profile = bed_profile(case.bed, _channel(case)[0])
                join = _wave_reach(case)
                if not level_up_to(profile, join):
                    raise ValueError(
                        f'wave.generation = "initial" needs the bed level at z = 0 under the'
                        f" wave, up to its front at {join:.4g} m (4 h/alpha ahead of"
                        f" wave.initial_crest = {x0:.4g} m): move the crest or the bed's toe"
                    )
        if f.absorber_wavelengths > 0:
            zone = self._absorber_length(case)
            if zone >= 0.5 * channel:
                raise ValueError(
                    f"flume.absorber_wavelengths = {f.absorber_wavelengths:g} makes a"
                    f" damping zone {zone:.3g} m long, at least half the {channel:g} m"
                    " channel: the wave would have no room to form"
                )

    @staticmethod
    def _absorber_length(case: Case) -> float:
        from ..absorber import solitary_wavelength

        wave = wave_of(case)
        return case.flume.absorber_wavelengths * solitary_wavelength(wave.depth, wave.alpha)

    def absorber(self, case: Case):
        if case.flume.absorber_wavelengths <= 0:
            return None
        from ..absorber import Absorber, damping_rate

        length, _ = _channel(case)
        zone = self._absorber_length(case)
        return Absorber(length - zone, length, damping_rate(wave_of(case).celerity, zone))

    def lattice_lengths(self, case: Case) -> dict[str, float]:
        return {"flume.depth": case.flume.depth}

    def particles(self, case: Case):
        from ..geometry import bed_flume, solitary_flume

        f, r = case.flume, case.resolution
        if case.bed.flat and case.wave.generation == "initial":
            # the wave placed at t = 0: its surface, and its velocity on every fluid particle
            target, x0 = target_of(case), initial_crest(case)
            pa = solitary_flume(
                f.depth,
                f.length_factor * f.depth,
                wall_height_factor(case) * f.depth,
                r.dx,
                r.dummy_layers,
                eta=lambda x: target.eta(x, 0.0, x0),
            )
            _carry(pa, target, x0)
            return pa
        if case.bed.flat:
            return solitary_flume(
                f.depth,
                f.length_factor * f.depth,
                wall_height_factor(case) * f.depth,
                r.dx,
                r.dummy_layers,
            )
        length, height = _channel(case)
        profile = bed_profile(case.bed, length)
        if case.wave.generation == "initial":
            target, x0 = target_of(case), initial_crest(case)
            pa = bed_flume(
                profile,
                height,
                f.depth,
                r.dx,
                r.dummy_layers,
                eta=lambda x: target.eta(x, 0.0, x0),
                join=_wave_reach(case),
            )
            _carry(pa, target, x0)
            return pa
        return bed_flume(profile, height, f.depth, r.dx, r.dummy_layers)

    def paddle(self, case: Case):
        return paddle_of(case)

    def domain(self, case: Case) -> tuple[float, float, float, float]:
        f = case.flume
        return -np.inf, f.length_factor * f.depth, 0.0, 10.0 * wall_height_factor(case) * f.depth

    def probe(self, case: Case, flume: FlumeModel) -> Probe:
        from ..diagnostics.solitary_probe import SolitaryProbe
        from ..diagnostics.wall import EndWallProbe

        length, _ = _channel(case)
        z_bed = float(bed_profile(case.bed, length)[-1, 1])
        from ..theory.wall import SU_MIRIE, su_mirie_runup

        theory = {}
        if case.bed.flat:  # the wave meets the wall over the flat bed: it reflects whole
            theory = {
                "runup_max_theory": su_mirie_runup(case.wave.epsilon) * case.flume.depth,
                "theory": SU_MIRIE,
            }
        wall = EndWallProbe(case, flume, length, z_bed, case.flume.depth, theory)
        return Probes(case, flume, wave=SolitaryProbe(case, flume), end_wall=wall)

    def figures(self, case, flume, summary: dict[str, Any], folder: Path) -> list[Path]:
        from ..plots.flume import solitary_figures

        return solitary_figures(case, flume, summary, folder)

    # ------------------------------------------------------------------ sweeps
    def sweep_row(self, summary: dict[str, Any], case: Case, completed: bool) -> dict[str, Any]:
        from ..diagnostics.solitary_probe import flume_measurements
        from ..theory.solitary import exact_values

        th = theory_numbers(case)
        # a run that did not complete measured a wave that never finished: no flume numbers
        fl = flume_measurements(summary, case) if completed and summary else {}
        ex_f, ex_b = exact_values(case.wave.epsilon)
        nan = float("nan")
        return {
            "theory_stroke_m": th["stroke"],
            "flume_stroke_m": fl.get("stroke", nan),
            "theory_paddle_velocity_max_m_s": th["paddle_velocity_max"],
            "flume_paddle_velocity_max_m_s": fl.get("paddle_velocity_max", nan),
            "theory_celerity_m_s": th["celerity"],
            "flume_celerity_m_s": fl.get("celerity", nan),
            "theory_froude": th["froude"],
            "exact_froude": ex_f,
            "flume_froude": fl.get("froude", nan),
            "theory_decay_2alpha": th["decay_coefficient"],
            "exact_decay_stokes": ex_b,
            "theory_decay_ln_fit": fl.get("decay_theory_fit", nan),
            "flume_decay_ahead": fl.get("decay_ahead", nan),
            "flume_decay_behind": fl.get("decay_behind", nan),
            "decay_snapshot_t_s": fl.get("decay_snapshot_t", nan),
            "flume_crest_height_m": fl.get("crest_height", nan),
            "theory_height_m": case.wave.epsilon * case.flume.depth,
            "theory_decay_stokes": th["decay_coefficient_stokes"],
            "epsilon": case.wave.epsilon,
            "depth": case.flume.depth,
        }

    def sweep_meta(self) -> dict[str, Any]:
        return {
            "decay_window": {
                **DECAY_WINDOW,
                "fit": "ln eta = -beta X + c on each side of the crest",
            }
        }

    def sweep_figures(self, specs, rows, folder: Path) -> list[Path]:
        from ..plots.theory import sweep_figures

        window = f"ln eta fit, {DECAY_WINDOW['lo']:g} H < eta < {DECAY_WINDOW['hi']:g} H"
        return sweep_figures(specs, rows, folder, theory_numbers, window)

    def sweep_report(self, rows, html) -> str:
        from .solitary_outputs import sweep_errors

        return sweep_errors(rows, html)

    def report(self, folder: Path, summary: dict[str, Any], html) -> str:
        from .solitary_outputs import report

        return report(folder, summary, html)

    # ------------------------------------------------------------------ a finished run
    records = ("gauges", "crest")

    def results_rows(self, summary: dict[str, Any]) -> list[ResultRow]:
        """The celerity against Grimshaw's and the exact wave's (m/s), the crest height at
        formation and at each snapshot against the target H (m), the profile RMS error
        (in H) and the paddle stroke against Goring's (m)."""
        from ..results import ResultRow, by_time

        theory = summary.get("theory") or {}
        measured = summary.get("measured") or {}
        prop = measured.get("propagation") or {}
        height = theory.get("height")
        rows = [
            ResultRow("celerity", measured.get("celerity"), theory.get("celerity"), "m/s",
                      "Grimshaw (3rd order)"),
            ResultRow("celerity", measured.get("celerity"), prop.get("celerity_exact"), "m/s",
                      "exact wave (Clamond & Dutykh)"),
        ]  # fmt: skip
        if prop.get("height_at_formation") is not None:
            rows.append(
                ResultRow(
                    f"crest height at formation (t = {prop.get('t_start', math.nan):.3g} s)",
                    prop["height_at_formation"],
                    height,
                    "m",
                    "target H",
                )  # fmt: skip
            )
        for t, snap in by_time(summary.get("snapshots") or {}):
            rows.append(ResultRow(f"crest height at t = {t} s", snap.get("height"), height, "m",
                                  "target H"))  # fmt: skip
            rows.append(ResultRow(f"profile RMS error at t = {t} s",
                                  snap.get("profile_rms_error"), None, "H",
                                  "Grimshaw profile at the crest"))  # fmt: skip
        rows.append(ResultRow("paddle stroke", measured.get("stroke"), theory.get("stroke"), "m",
                              "Goring's paddle"))  # fmt: skip
        return rows

    def netcdf_datasets(
        self, case: Case, folder: Path, summary: dict[str, Any], attrs: dict[str, Any]
    ) -> dict[str, xr.Dataset | None]:
        """``gauges``: eta at the gauges beside the target wave's, and the paddle's
        displacement (m); ``crest``: the crest track beside the target wave's (m)."""
        from .solitary_outputs import crest_dataset, gauges_dataset

        return {
            "gauges": gauges_dataset(folder, case, attrs),
            "crest": crest_dataset(case, summary, attrs),
        }

    def surface_depth(self, case: Case) -> float:
        """The still water's depth at the paddle, flume.depth, m."""
        return case.flume.depth

    def surface_grid(self, case: Case) -> np.ndarray:
        """dx, 2 dx, ... up to the channel's end (m from the paddle's rest position)."""
        f, dx = case.flume, case.resolution.dx
        return np.arange(dx, f.length_factor * f.depth, dx)

    def surface_theory(
        self, case: Case, x: np.ndarray, t: float
    ) -> dict[str, tuple[np.ndarray, dict[str, str]]]:
        """``eta_theory``: the target wave that Goring's paddle generates, at ``t`` (s)."""
        wave = wave_of(case)
        paddle = paddle_of(case)
        eta = wave.eta(x, t, x0=paddle.x0)
        return {"eta_theory": (eta, {"units": "m", "long_name": "target solitary wave"})}


register(Solitary())
