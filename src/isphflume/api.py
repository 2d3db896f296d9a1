"""The Python API: run a case, open a run folder, read what the flume measured.

Everything here is re-exported by the package, so a notebook needs one import::

    import isphflume as isf

    run = isf.run("solitary", out="runs/sol", set={"time.end": 3.0})
    run.summary["measured"]["celerity"]          # m/s
    run.gauges.eta.sel(gauge=4.0).plot()          # eta(t) at the gauge x = 4 m (xarray)
    run.gauges.eta_theory.sel(gauge=4.0).plot()   # the target wave there
    run.surface(3.0)                              # eta(x) at the snapshot nearest t = 3 s
    run.particles(3.0)                            # x, z, u, w, p, ... of every particle
    again = isf.load("runs/sol")                  # the same run, from its folder
    wave = isf.theory.solitary(depth=0.2, epsilon=0.3)   # C, stroke, eta(x, t), ...

A :class:`Run` reads its folder's files (``case.toml``, ``summary.json``, ``gauges.csv``,
``particles.pvd`` and its ``.vtu`` snapshots, ``figures/``); it holds no solver state, so
:func:`load` gives the same object for a run made by the command line, a sweep or
:func:`run`.  Units are SI throughout: m, s, m/s, Pa, kg/m^3; energies per unit width
(J/m); eta is the free-surface elevation above still water (m).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from datetime import datetime
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from isphflume.config import Case, CaseError, _toml_value, load_case, to_toml, validate

if TYPE_CHECKING:
    import pandas as pd
    import xarray as xr

    from isphflume.results import ResultRow
    from isphflume.theory.solitary import SolitaryWave
    from isphflume.theory.wavemaker import PaddleMotion

__all__ = [
    "Run",
    "RunFailed",
    "RunFolderMissing",
    "SolitaryTheory",
    "Sweep",
    "load",
    "make_case",
    "run",
    "solitary_theory",
    "sweep",
]

Overrides = Mapping[str, Any] | Sequence[str] | None


class RunFailed(RuntimeError):
    """A run that stopped before its end time (a blow-up, a failed PPE solve, a failed
    write).  ``folder`` holds what it wrote (``load(err.folder)`` opens it) and its
    ``summary.json`` the reason."""

    def __init__(self, message: str, folder: Path) -> None:
        super().__init__(f"{message} (run folder: {folder})")
        self.folder = folder


class RunFolderMissing(FileNotFoundError):
    """The folder is not a run folder (no ``case.toml`` or ``summary.json``)."""


# ----------------------------------------------------------------------------- cases


def _override_strings(overrides: Overrides) -> list[str]:
    """``{"time.end": 5}`` or ``["time.end=5"]`` -> ``["time.end=5"]`` (TOML values)."""
    if overrides is None:
        return []
    if isinstance(overrides, str):
        raise CaseError(f"set={overrides!r}: give a mapping {{'key.path': value}} or a list")
    if isinstance(overrides, Mapping):
        out = []
        for key, value in overrides.items():
            if isinstance(value, tuple):
                value = list(value)
            if isinstance(value, np.generic):
                value = value.item()
            try:
                out.append(f"{key}={_toml_value(value)}")
            except TypeError:
                raise CaseError(f"set: {key} = {value!r} is not a TOML value") from None
        return out
    return [str(item) for item in overrides]


def make_case(case: str | Path | Case, set: Overrides = None) -> Case:  # noqa: A002
    """A validated :class:`~isphflume.config.Case` from a built-in name (``"solitary"``,
    ``"dambreak"``, ``"hydrostatic"``), a ``.toml`` path or a ``Case``, with overrides.

    ``set``: ``{"wave.epsilon": 0.4, "time.end": 5.0}`` or ``["wave.epsilon=0.4"]`` (the
    command line's ``--set``).  Raises :class:`~isphflume.config.CaseError` (one line:
    the key, the value and what is allowed).
    """
    sets = _override_strings(set)
    if isinstance(case, Case):
        if not sets:
            return case
        import tomllib

        from isphflume.config import apply_overrides

        return validate(apply_overrides(tomllib.loads(to_toml(case)), sets))
    return load_case(case, sets)


# ----------------------------------------------------------------------------- theory


@dataclass(frozen=True)
class SolitaryTheory:
    """A target solitary wave and the piston paddle that makes it (SI units).

    ``celerity`` C (m/s), ``froude`` C / sqrt(g h), ``alpha`` (eq. 22), ``height`` H (m),
    ``decay_coefficient`` 2 alpha and ``decay_coefficient_stokes`` beta h (eq. 25);
    ``froude_exact`` and ``celerity_exact``: the exact (fully nonlinear) wave's, NaN
    outside eps = 0.1-0.7; ``stroke`` (m), ``duration`` (s) and ``paddle_velocity_max``
    (m/s) of Goring's paddle.  ``wave`` (:class:`~isphflume.theory.solitary.SolitaryWave`:
    eta, u, w at any x, z, t) and ``paddle`` (:class:`~isphflume.theory.wavemaker.PaddleMotion`)
    carry the fields.
    """

    depth: float
    epsilon: float
    order: int
    gravity: float
    start_fraction: float
    height: float
    celerity: float
    froude: float
    alpha: float
    decay_coefficient: float
    decay_coefficient_stokes: float
    froude_exact: float
    celerity_exact: float
    stroke: float
    duration: float
    paddle_velocity_max: float
    wave: SolitaryWave = field(repr=False, compare=False)
    paddle: PaddleMotion = field(repr=False, compare=False)

    def eta(self, x: Any, t: Any = 0.0) -> np.ndarray:
        """Free-surface elevation (m) of the generated wave at ``x`` (m from the paddle's
        rest position) and time ``t`` (s from the paddle's start), as in a flume run."""
        return self.wave.eta(x, t, x0=self.paddle.x0)

    def crest_position(self, t: Any) -> np.ndarray:
        """Crest x (m, from the paddle's rest position) of the generated wave at ``t`` (s)."""
        return self.paddle.crest_position(t)

    def as_dict(self) -> dict[str, float]:
        """The numbers (not ``wave`` and ``paddle``) as a plain dict."""
        return {
            k: getattr(self, k) for k in self.__dataclass_fields__ if k not in ("wave", "paddle")
        }


def solitary_theory(
    depth: float,
    epsilon: float,
    order: int = 3,
    gravity: float = 9.81,
    start_fraction: float = 0.002,
) -> SolitaryTheory:
    """The solitary wave of height ``epsilon`` * ``depth`` (m) and its paddle motion.

    ``order``: 3 (Grimshaw) or 1 (Boussinesq); ``gravity`` (m/s^2); ``start_fraction``:
    the paddle starts and stops where eta = this fraction of H.  Also reachable as
    ``isphflume.theory.solitary(depth=..., epsilon=...)``.  Raises ``ValueError`` for a
    depth <= 0 or an epsilon outside (0, 0.78].
    """
    from isphflume.theory.solitary import SolitaryWave, exact_values
    from isphflume.theory.wavemaker import paddle_motion

    if not (depth > 0 and math.isfinite(depth)):
        raise ValueError(f"depth = {depth!r} m: must be a finite number > 0")
    if not (0 < epsilon <= 0.78):
        raise ValueError(f"epsilon = {epsilon!r}: must lie in (0, 0.78]")
    if order not in (1, 3):
        raise ValueError(f"order = {order!r}: 1 or 3")
    wave = SolitaryWave(depth=depth, epsilon=epsilon, order=order, g=gravity)
    paddle = paddle_motion(wave, start_fraction=start_fraction)
    froude_exact, _ = exact_values(epsilon)
    return SolitaryTheory(
        depth=float(depth),
        epsilon=float(epsilon),
        order=int(order),
        gravity=float(gravity),
        start_fraction=float(start_fraction),
        height=wave.height,
        celerity=wave.celerity,
        froude=wave.froude,
        alpha=wave.alpha,
        decay_coefficient=wave.decay_coefficient,
        decay_coefficient_stokes=wave.decay_coefficient_stokes,
        froude_exact=froude_exact,
        celerity_exact=froude_exact * math.sqrt(gravity * depth),
        stroke=paddle.stroke,
        duration=paddle.duration,
        paddle_velocity_max=paddle.velocity_max,
        wave=wave,
        paddle=paddle,
    )


# ----------------------------------------------------------------------------- runs


class Run:
    """One run folder, read from its files (see the module docstring).

    Attributes (read on first use and kept): :attr:`case`, :attr:`summary`,
    :attr:`gauges`, :attr:`crest`, :attr:`budget`, :attr:`front`, :attr:`times`,
    :attr:`figures`, :attr:`results`; methods :meth:`record` (any record by name),
    :meth:`surface`, :meth:`particles`, :meth:`report`.
    """

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)
        for name in ("case.toml", "summary.json"):
            if not (self.folder / name).is_file():
                raise RunFolderMissing(
                    f"'{self.folder}' is not a run folder: it has no {name}"
                    + (" (the run has not finished writing it)" if name == "summary.json" else "")
                )

    def __repr__(self) -> str:
        s = self.summary
        return (
            f"Run('{self.folder}': {self.case.kind} case '{self.case.name}', {s.get('status')},"
            f" t = {s.get('time')} s, {s.get('n_particles')} particles)"
        )

    # ------------------------------------------------------------------ what it is
    @cached_property
    def case(self) -> Case:
        """The resolved case the run ran (its ``case.toml``)."""
        return load_case(str(self.folder / "case.toml"))

    @cached_property
    def summary(self) -> dict[str, Any]:
        """``summary.json``: status, time (s), steps, particles, wall seconds, theory,
        measured values and their errors, the budget, the corrections' counts."""
        from isphflume.output.files import read_json

        return read_json(self.folder / "summary.json")

    @property
    def status(self) -> str:
        """``"completed"``, ``"failed"`` or ``"interrupted"``."""
        return str(self.summary.get("status"))

    @property
    def warnings(self) -> list[str]:
        """What to know before trusting the run's numbers (:mod:`isphflume.diagnostics.health`:
        energy the scheme created, safeguards that fired); [] when none.  A run written
        before the warnings existed has them computed from its summary."""
        from isphflume.diagnostics.health import warnings_of

        return warnings_of(self.summary)

    @cached_property
    def results(self) -> list[ResultRow]:
        """Measured against reference (:mod:`isphflume.results`): the end-of-run table."""
        from isphflume.results import result_rows

        return result_rows(self.summary)

    def table(self) -> str:
        """:attr:`results` as an aligned plain-text table."""
        from isphflume.results import format_table

        return format_table(self.results)

    # ------------------------------------------------------------------ time series
    @cached_property
    def _records(self) -> dict[str, xr.Dataset]:
        from isphflume.output.netcdf import datasets

        return datasets(self.folder, self.summary)

    def record(self, name: str) -> xr.Dataset:
        """The run's record ``name`` (``"budget"``, or one of its kind's:
        :attr:`~isphflume.kinds.base.Kind.records`) as a dataset; ``LookupError`` naming
        the kinds that record it when this run has none."""
        if name not in self._records:
            from isphflume import kinds
            from isphflume.output.netcdf import COMMON_RECORDS

            if name in COMMON_RECORDS:
                who = "all"
            else:
                who = ", ".join(k for k in kinds.names() if name in kinds.get(k).records)
            raise LookupError(
                f"a {self.case.kind} run has no {name} record"
                + (f" ({name} is recorded by {who} runs)" if who else "")
            )
        return self._records[name]

    @property
    def gauges(self) -> xr.Dataset:
        """eta(gauge, time) at the wave gauges (m) beside ``eta_theory`` (the target wave
        generated by the paddle) and ``paddle_displacement(time)`` (m); coordinates
        ``gauge`` (x of the gauge, m from the paddle's rest position) and ``time`` (s).
        Solitary runs only (``LookupError`` otherwise)."""
        return self.record("gauges")

    @property
    def crest(self) -> xr.Dataset:
        """The crest track over time: ``x_crest``, ``x_crest_theory``, ``eta_crest`` (m)."""
        return self.record("crest")

    @property
    def budget(self) -> xr.Dataset:
        """Energy (J/m), paddle work (J/m), volume (m^2) and largest speed (m/s) over time."""
        return self.record("budget")

    @property
    def front(self) -> xr.Dataset:
        """The dam-break surge front x (m) beside Ritter's or Stoker's, and the column
        height at the back wall (m), over time."""
        return self.record("front")

    # ------------------------------------------------------------------ snapshots
    @cached_property
    def times(self) -> list[float]:
        """Simulated times (s) of the particle snapshots (``particles.pvd``)."""
        return [t for t, _ in self._snapshots]

    @cached_property
    def _snapshots(self) -> list[tuple[float, Path]]:
        from isphflume.output.vtk import read_pvd

        pvd = self.folder / "particles.pvd"
        return read_pvd(pvd) if pvd.is_file() else []

    def _nearest(self, t: float | None) -> tuple[float, Path]:
        if not self._snapshots:
            raise LookupError(
                f"run '{self.folder}' has no particle snapshots (output.vtk = false?)"
            )
        if t is None:
            return self._snapshots[-1]
        k = int(np.argmin([abs(s - t) for s, _ in self._snapshots]))
        return self._snapshots[k]

    def particles(self, t: float | None = None) -> xr.Dataset:
        """Every particle at the snapshot nearest ``t`` (s; None: the last one).

        Variables over dimension ``particle``: ``x``, ``z`` (m), ``u``, ``w`` (m/s),
        ``p`` (Pa), ``kind`` (0 fluid, 1 wall, 2 dummy), ``free_surface`` (0/1), ``div_r``
        (divergence of position, 2 inside the fluid in 2-D); attribute ``time`` (s) is the
        snapshot's.  ``ds.where(ds.kind == 0, drop=True)`` keeps the fluid.
        """
        import xarray as xr

        from isphflume.output.vtk import read_vtu

        time, path = self._nearest(t)
        data = read_vtu(path)
        v = np.asarray(data["velocity"])
        units = {
            "x": ("m", "horizontal position from the paddle's (tank wall's) rest position"),
            "z": ("m", "height above the bed"),
            "u": ("m s-1", "horizontal velocity"),
            "w": ("m s-1", "vertical velocity"),
            "p": ("Pa", "pressure"),
            "kind": ("1", "particle kind: 0 fluid, 1 wall, 2 dummy"),
            "free_surface": ("1", "1 on free-surface particles"),
            "div_r": ("1", "divergence of position"),
        }
        arrays = {
            "x": data["x"], "z": data["z"], "u": v[:, 0], "w": v[:, 1],
            "p": data["pressure"], "kind": data["kind"],
            "free_surface": data["free_surface"], "div_r": data["div_r"],
        }  # fmt: skip
        ds = xr.Dataset(
            {
                k: ("particle", np.asarray(a), {"units": units[k][0], "long_name": units[k][1]})
                for k, a in arrays.items()
            },  # fmt: skip
            attrs={"time": time, "time_units": "s", "file": path.name},
        )
        return ds

    def surface(self, t: float | None = None) -> xr.Dataset:
        """eta(x) (m) at the snapshot nearest ``t`` (s; None: the last one).

        eta is the highest fluid particle within dx of each x, plus dx/2, less the still
        water depth (the kind's :meth:`~isphflume.kinds.base.Kind.surface_depth`: solitary
        flume.depth, hydrostatic tank.water_depth, dambreak 0, so eta is the water's height
        above the bed).  The kind's theory comes beside it
        (:meth:`~isphflume.kinds.base.Kind.surface_theory`: a solitary run's
        ``eta_theory``, the target wave at that time).  Coordinate ``x`` (m) on the kind's
        grid of spacing dx (:meth:`~isphflume.kinds.base.Kind.surface_grid`); attribute
        ``time`` (s).
        """
        import xarray as xr

        from isphflume.diagnostics.solitary import surface_elevation

        case = self.case
        kind = case.spec
        dx = case.resolution.dx
        p = self.particles(t)
        time = float(p.attrs["time"])
        depth = kind.surface_depth(case)
        grid = kind.surface_grid(case)
        fluid = p.kind.values == 0
        bed = getattr(case, "bed", None)
        flat = bed is None or bed.flat
        stretched = bool(depth) and flat and case.sph.surface_offset == "stretched"
        eta = surface_elevation(p.x.values, p.z.values, None, fluid, depth, dx, grid, stretched)
        data = {
            "eta": ("x", eta, {"units": "m", "long_name": "free-surface elevation above still"
                               " water" if depth else "water surface height above the bed"}),
        }  # fmt: skip
        for name, (values, attrs) in kind.surface_theory(case, grid, time).items():
            data[name] = ("x", values, attrs)
        return xr.Dataset(
            data,
            coords={
                "x": ("x", grid, {"units": "m", "long_name": "x from the paddle's rest position"})
            },
            attrs={"time": time, "time_units": "s"},
        )

    # ------------------------------------------------------------------ files
    @property
    def figures(self) -> dict[str, Path]:
        """The run's PNG figures by name (``"fig5_free_surface"`` -> its path)."""
        root = self.folder / "figures"
        return {p.stem: p for p in sorted(root.glob("*.png"))} if root.is_dir() else {}

    @property
    def netcdf(self) -> dict[str, Path]:
        """The run's netCDF files by record name (``"gauges"`` -> ``gauges.nc``)."""
        from isphflume.output.netcdf import record_files

        return record_files(self.folder, self.case.kind)

    def report(self) -> Path:
        """Write the run's self-contained HTML page (``report.html``); return its path."""
        from isphflume.report import write_report

        return write_report(self.folder)


def load(folder: str | Path) -> Run:
    """The run in ``folder`` (made by :func:`run`, ``isphflume run`` or a sweep).

    Raises :class:`RunFolderMissing` when it has no ``case.toml`` or ``summary.json``.
    """
    return Run(folder)


def run(
    case: str | Path | Case,
    out: str | Path | None = None,
    set: Overrides = None,  # noqa: A002 (the command line's --set)
    progress: bool = True,
    force: bool = False,
) -> Run:
    """Run a case to its end time; return the :class:`Run` of its folder.

    ``case``: a built-in name, a ``.toml`` path or a :class:`~isphflume.config.Case`;
    ``set``: overrides, ``{"time.end": 2.0, "resolution.dx": 0.02}``; ``out``: the run
    folder (default: a new ``runs/<name>-<date>-<time>``), which must be empty unless
    ``force`` (then a previous run's outputs there are replaced); ``progress``: show a
    progress bar (simulated time, step, dt, PPE iterations).

    Raises :class:`~isphflume.config.CaseError` for a bad case (before anything is
    written), :class:`~isphflume.output.runfolder.RunFolderError` for a folder in the way
    or in use, and :class:`RunFailed` when the run stops early (its folder keeps what was
    written, and ``summary.json`` says why).
    """
    from isphflume import __version__
    from isphflume.output.files import write_text_atomic
    from isphflume.output.runfolder import open_run_folder, setup_log
    from isphflume.progress import RunProgress
    from isphflume.simulation import SimulationError
    from isphflume.simulation import run as run_simulation

    resolved = make_case(case, set)
    folder, lock = open_run_folder(out, resolved.name, force=force)
    with lock:
        write_text_atomic(folder / "case.toml", to_toml(resolved))
        logger = setup_log(folder)
        logger.info(
            "isphflume %s: case '%s' in %s (Python API)", __version__, resolved.name, folder
        )
        if lock.took_over is not None:
            logger.warning("took over the stale run.lock of pid %s", lock.took_over.get("pid"))
        try:
            with RunProgress(resolved.time.end, enabled=progress) as bar:
                run_simulation(resolved, folder, bar.update, logger)
        except SimulationError as err:
            raise RunFailed(f"run failed: {err}", folder) from None
    return Run(folder)


# ----------------------------------------------------------------------------- sweeps


class Sweep:
    """A sweep folder: ``table`` (``sweep.csv`` as a pandas DataFrame, one row a run),
    ``runs`` (name -> :class:`Run`, the runs that wrote a summary), ``figures``."""

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)
        if not (self.folder / "sweep.csv").is_file():
            raise RunFolderMissing(f"'{self.folder}' is not a sweep folder: it has no sweep.csv")

    def __repr__(self) -> str:
        return f"Sweep('{self.folder}': {len(self.runs)} runs)"

    @property
    def table(self) -> pd.DataFrame:
        """``sweep.csv``: the varied values, theory, flume and errors of every run."""
        import pandas as pd

        return pd.read_csv(self.folder / "sweep.csv")

    @property
    def runs(self) -> dict[str, Run]:
        """The runs under ``runs/`` with a case and a summary, by name."""
        root = self.folder / "runs"
        out = {}
        for sub in sorted(root.iterdir()) if root.is_dir() else []:
            if (sub / "case.toml").is_file() and (sub / "summary.json").is_file():
                out[sub.name] = Run(sub)
        return out

    @property
    def figures(self) -> dict[str, Path]:
        """The sweep's figures (fig12, fig13 for solitary sweeps) by name."""
        root = self.folder / "figures"
        return {p.stem: p for p in sorted(root.glob("*.png"))} if root.is_dir() else {}


def sweep(
    case: str | Path,
    vary: Mapping[str, Sequence[Any] | str],
    out: str | Path | None = None,
    set: Overrides = None,  # noqa: A002
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = True,
) -> Sweep:
    """Run every combination of ``vary`` on Dask; return the :class:`Sweep`.

    ``vary``: ``{"wave.epsilon": [0.1, 0.2, 0.3], "flume.depth": "0.2,0.3"}`` (a list, or
    the command line's ``start:stop:step`` / ``v1,v2`` text); ``set``: overrides common to
    every run; ``out``: the sweep folder (default ``runs/sweep-<name>-<date>-<time>``;
    an existing one continues: finished runs are skipped); ``workers``: local processes
    (default: one per core) or ``scheduler``: the address of a running Dask scheduler.
    Raises :class:`~isphflume.sweep.SweepError` / :class:`~isphflume.config.CaseError`
    for bad input, before anything runs.
    """
    from isphflume.sweep import SweepError, Vary, parse_vary, run_sweep

    axes = []
    for key, values in vary.items():
        if isinstance(values, str):
            axes.append(parse_vary(f"{key}={values}"))
        else:
            values = tuple(v.item() if isinstance(v, np.generic) else v for v in values)
            if not values:
                raise SweepError(f"vary {key}: no values")
            axes.append(Vary(str(key), values))
    sets = _override_strings(set)
    if out is None:
        name = make_case(case, sets).name
        out = Path("runs") / f"sweep-{name}-{datetime.now():%Y%m%d-%H%M%S}"
    result = run_sweep(str(case), sets, axes, out, workers=workers, scheduler=scheduler,
                       progress=progress)  # fmt: skip
    return Sweep(result.folder)
