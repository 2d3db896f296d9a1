"""The protocol of a case kind, and of the probe that records what a run of it measures.

A kind (one module in :mod:`isphflume.kinds`) supplies, for the cases of its kind:

* its settings schema: ``sections``, the TOML tables it adds to the common case
  (:mod:`isphflume.config`), each a frozen pydantic model, and :meth:`Kind.check`, the
  relations between their values (a ``ValueError`` with one line);
* its geometry: :meth:`Kind.particles` (fluid, walls and dummies on the lattice),
  :meth:`Kind.paddle` (a wave maker's motion, or None) and :meth:`Kind.domain` (the box
  its fluid must stay in);
* its probe (:class:`Probe`): what is sampled on the diagnostics schedule, at the probe's
  own times, the probe's state for checkpoints, and its fields of ``summary.json``
  (end-of-run measurements included) and its own files (``gauges.csv``);
* its figures (:meth:`Kind.figures`), its columns and figures in a sweep, and its section
  of the HTML report;
* what a user reads of a finished run: its rows of the end-of-run table
  (:meth:`Kind.results_rows`, :mod:`isphflume.results`), its netCDF records
  (:attr:`Kind.records`, :meth:`Kind.netcdf_datasets`, :mod:`isphflume.output.netcdf`) and
  the free surface of a snapshot (:meth:`Kind.surface_depth`, :meth:`Kind.surface_grid`,
  :meth:`Kind.surface_theory`, :meth:`isphflume.api.Run.surface`).

Nothing outside the kind's module branches on the kind: the simulation, the sweep, the
report, the Python API, the end-of-run table, the netCDF records and the case files ask the registry (:func:`isphflume.kinds.get`) for the kind and call these hooks.
Units are SI (m, s, Pa) throughout.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

if TYPE_CHECKING:  # type names only: importing a kind must not import the solver
    import xarray as xr
    from pydantic import BaseModel

    from ..config import Case
    from ..model import Flume
    from ..particles import Particles
    from ..results import ResultRow
    from ..theory.wavemaker import PaddleMotion

__all__ = ["Kind", "Probe", "Probes", "ReportHtml"]

#: the sweep table's columns for a kind that does not name its own (after name and the
#: varied keys)
COMMON_COLUMNS = ("status", "reason", "n_particles", "steps", "wall_seconds")

#: the HTML helpers a kind's report section is written with (isphflume.output.html)
ReportHtml = Any


class Probe:
    """What a run of a kind records besides the common samples; this base records nothing.

    The run calls, in this order within a step: :meth:`sample` when the diagnostics
    schedule (``output.diagnostics_interval``) comes due, then :meth:`at_times` every step
    (for the probe's own instants, which :meth:`pending_times` names so that the time step
    lands on them).  A probe only reads the flume: it never moves a particle.
    """

    def __init__(self, case: Case, flume: Flume) -> None:
        self.case, self.flume = case, flume

    def sample(self) -> None:
        """Record one sample (the diagnostics schedule)."""

    def at_times(self) -> None:
        """Record what is due at the probe's own times (called every step)."""

    def pending_times(self) -> list[float]:
        """The probe's instants still ahead, s: the step is shortened to land on them."""
        return []

    def state(self) -> dict[str, Any]:
        """What the probe has recorded (plain data, for a checkpoint)."""
        return {}

    def restore(self, state: dict[str, Any]) -> None:
        """Take back what :meth:`state` returned."""

    def summary(self) -> dict[str, Any]:
        """The probe's fields of ``summary.json``, end-of-run measurements included."""
        return {}

    def write(self, folder: Path) -> None:
        """Write the probe's own files into the run folder (e.g. ``gauges.csv``)."""


class Probes(Probe):
    """Several probes as one: each call goes to every probe in order; their states are kept
    by name and their summaries merged in order (the first one's fields first)."""

    def __init__(self, case: Case, flume: Flume, **probes: Probe) -> None:
        super().__init__(case, flume)
        self.probes = probes

    def sample(self) -> None:
        for probe in self.probes.values():
            probe.sample()

    def at_times(self) -> None:
        for probe in self.probes.values():
            probe.at_times()

    def pending_times(self) -> list[float]:
        return [t for probe in self.probes.values() for t in probe.pending_times()]

    def state(self) -> dict[str, Any]:
        return {name: probe.state() for name, probe in self.probes.items()}

    def restore(self, state: dict[str, Any]) -> None:
        for name, probe in self.probes.items():
            probe.restore(state[name])

    def summary(self) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for probe in self.probes.values():
            out.update(probe.summary())
        return out

    def write(self, folder: Path) -> None:
        for probe in self.probes.values():
            probe.write(folder)


class Kind(ABC):
    """A kind of case: its settings, geometry, probe, figures, sweep columns and report."""

    #: the case file's ``kind = "..."``
    name: ClassVar[str]
    #: one line: what a case of this kind is
    description: ClassVar[str] = ""
    #: the TOML tables this kind adds to the common case, by table name
    sections: ClassVar[dict[str, type[BaseModel]]] = {}
    #: sweep.csv's columns after the name and the varied keys
    sweep_columns: ClassVar[Sequence[str]] = (*COMMON_COLUMNS[:4], "max_speed", "wall_seconds")
    #: the columns of the sweep's printed table after the varied keys
    print_columns: ClassVar[Sequence[str]] = ("status", "n_particles", "steps", "wall_seconds")

    # ------------------------------------------------------------------ settings
    def check(self, case: Case) -> None:
        """Raise ValueError (one line naming the keys) when the sections' values do not
        go together or with the common settings (resolution, tank size)."""
        return None

    def lattice_lengths(self, case: Case) -> dict[str, float]:
        """Lengths (m) by key that must be whole numbers of ``resolution.dx``."""
        return {}

    # ------------------------------------------------------------------ geometry
    @abstractmethod
    def particles(self, case: Case) -> Particles:
        """Fluid, wall and dummy particles of the case on its lattice."""

    def paddle(self, case: Case) -> PaddleMotion | None:
        """The wave maker's motion, or None (no moving wall)."""
        return None

    @abstractmethod
    def domain(self, case: Case) -> tuple[float, float, float, float]:
        """(x_min, x_max, z_min, z_max), m: fluid outside this box is a blow-up."""

    # ------------------------------------------------------------------ measurement
    def absorber(self, case: Case):
        """The kind's damping zone (:class:`isphflume.absorber.Absorber`), or None."""
        return None

    def probe(self, case: Case, flume: Flume) -> Probe:
        """The recorder of this kind's measurements for one run."""
        return Probe(case, flume)

    def figures(
        self, case: Case, flume: Flume, summary: dict[str, Any], folder: Path
    ) -> list[Path]:
        """This kind's figures of a finished run (the energy budget is drawn for all)."""
        return []

    # ------------------------------------------------------------------ studies
    def sweep_row(self, summary: dict[str, Any], case: Case, completed: bool) -> dict[str, Any]:
        """This kind's cells of one sweep row, from the run's ``summary.json`` (the common
        cells, :data:`COMMON_COLUMNS`, come from the sweep's outcomes and are not these)."""
        return {
            k: summary.get(k)
            for k in self.sweep_columns
            if k in summary and k not in COMMON_COLUMNS
        }

    def sweep_meta(self) -> dict[str, Any]:
        """What ``sweep.json`` records of this kind's measurements (fit windows)."""
        return {}

    def sweep_figures(
        self, specs: Sequence[Any], rows: Sequence[dict[str, Any]], folder: Path
    ) -> list[Path]:
        """Figures of a sweep over cases of this kind."""
        return []

    def sweep_report(self, rows: Sequence[dict[str, str]], html: ReportHtml) -> str:
        """HTML for the sweep page from the rows of ``sweep.csv`` ('' for none)."""
        return ""

    # ------------------------------------------------------------------ report
    def report(self, folder: Path, summary: dict[str, Any], html: ReportHtml) -> str:
        """The HTML of this kind's 'errors against theory' section of a run page."""
        return ""

    #: summary keys the report section shows (kept out of 'other numbers')
    report_keys: ClassVar[Sequence[str]] = ()

    # ------------------------------------------------------------------ a finished run
    #: the netCDF records this kind writes besides the common ``budget`` (each
    #: ``<name>.nc`` in the run folder, built by :meth:`netcdf_datasets`)
    records: ClassVar[Sequence[str]] = ()

    def results_rows(self, summary: dict[str, Any]) -> list[ResultRow]:
        """This kind's rows of the end-of-run table (measured beside a reference), from
        ``summary.json``; the common rows (volume, energy balance) come after them.  A row
        whose measured value is None is left out, so a failed run's summary gives none."""
        return []

    def netcdf_datasets(
        self, case: Case, folder: Path, summary: dict[str, Any], attrs: dict[str, Any]
    ) -> dict[str, xr.Dataset | None]:
        """This kind's records (:attr:`records`) as datasets by name, from the run folder's
        files and ``summary``; ``attrs`` are the global attributes every file carries (the
        case, the version).  None for a record the run did not make."""
        return {}

    def surface_depth(self, case: Case) -> float:
        """z of the still water's surface, m: the free-surface elevation eta of
        :meth:`isphflume.api.Run.surface` is measured from it (0: no still level, so eta
        is the water's height above the bed, z = 0)."""
        return 0.0

    def surface_grid(self, case: Case) -> np.ndarray:
        """x (m) where :meth:`isphflume.api.Run.surface` samples the surface: cell centres
        dx apart across :meth:`domain` (from x = 0 when the domain is open to the left)."""
        x0, x1, _, _ = self.domain(case)
        dx = case.resolution.dx
        start = x0 if np.isfinite(x0) else 0.0
        return np.arange(start + 0.5 * dx, x1, dx)

    def surface_theory(
        self, case: Case, x: np.ndarray, t: float
    ) -> dict[str, tuple[np.ndarray, dict[str, str]]]:
        """The theory's surface beside the flume's at ``x`` (m) and time ``t`` (s):
        variables by name, each (values, attributes with ``units`` and ``long_name``)."""
        return {}
