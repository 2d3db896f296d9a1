"""A run: its folder read from its files (:class:`Run`, :func:`load`) and a case run into
a new folder (:func:`run`).

A :class:`Run` holds no solver state, so :func:`load` gives the same object for a run made
by the command line, a sweep or :func:`run`.
"""

from __future__ import annotations

from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from isphflume.config import Case, load_case, to_toml

from .cases import Overrides, make_case

if TYPE_CHECKING:
    import xarray as xr

    from isphflume.results import ResultRow


class RunFailed(RuntimeError):
    """A run that stopped before its end time (a blow-up, a failed PPE solve, a failed
    write).  ``folder`` holds what it wrote (``load(err.folder)`` opens it) and its
    ``summary.json`` the reason."""

    def __init__(self, message: str, folder: Path) -> None:
        super().__init__(f"{message} (run folder: {folder})")
        self.folder = folder


class RunFolderMissing(FileNotFoundError):
    """The folder is not a run folder (no ``case.toml`` or ``summary.json``)."""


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
