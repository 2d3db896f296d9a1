"""Checkpoints of a run and its resume: what a run's state is, and whether a folder can go on.

:func:`run_state` is everything a run has (the particles, the flume's counters and solver
state, the schedules, the common samples, the kind's probe state, numpy's random state)
as plain data for :mod:`isphflume.output.checkpoint`; :func:`restore_run` puts it back.
:func:`resumable` says whether a folder's checkpoint can be continued: it must have been
written for the folder's ``case.toml`` by this very build (:func:`code_id`), for the same
number of particles.  Writing a checkpoint changes nothing in the run, so a resumed run
ends bit for bit where an uninterrupted one does (same machine, same numba thread count).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .config import Case

if TYPE_CHECKING:
    from .simulation import _Run

__all__ = ["code_id", "restore_run", "resumable", "run_state"]


def resumable(folder: str | Path) -> tuple[Case, dict[str, Any]]:
    """The case and checkpoint a resume of ``folder`` would continue from.

    :class:`~isphflume.output.checkpoint.CheckpointError`, saying why, when there is no
    readable checkpoint, when it was written for another case than ``case.toml`` (or for
    the same file read with other defaults) or by another build of isphflume (whose
    steps would differ), or when it holds another number of particles than the case
    builds.
    """
    from .config import load_case, to_toml
    from .output.checkpoint import CheckpointError, load_checkpoint

    folder = Path(folder)
    case_file = folder / "case.toml"
    if not case_file.is_file():
        raise CheckpointError(f"'{folder}' is not a run folder (no case.toml)")
    state = load_checkpoint(folder)
    text = case_file.read_text(encoding="utf-8")
    case = load_case(str(case_file))
    saved = state.get("case_toml")
    if saved != text or saved != to_toml(case):
        raise CheckpointError(
            f"the checkpoint in '{folder}' was written for another case than its case.toml"
            " (or with other defaults)"
        )
    if state.get("code") != code_id():
        raise CheckpointError(
            f"the checkpoint in '{folder}' was written by another build of isphflume"
            f" (code {state.get('code')}, this one {code_id()}): its steps would differ;"
            " resume with that build or run the case again"
        )
    n = state["flume"]["particles"]["x"].size
    from .simulation import build

    built = build(case).particles.n
    if n != built:
        raise CheckpointError(f"the checkpoint holds {n} particles; the case builds {built}")
    return case, state


def code_id() -> str:
    """A fingerprint of this build: sha256 of the package's Python sources (12 hex digits).
    A checkpoint is resumed only by the build that wrote it."""
    import hashlib

    global _CODE_ID
    if _CODE_ID is None:
        digest = hashlib.sha256()
        root = Path(__file__).parent
        for path in sorted(root.rglob("*.py")):
            digest.update(path.relative_to(root).as_posix().encode())
            digest.update(path.read_bytes())
        _CODE_ID = digest.hexdigest()[:12]
    return _CODE_ID


_CODE_ID: str | None = None


def run_state(r: _Run, wall: float) -> dict[str, Any]:
    """The state of run ``r`` as plain data (a checkpoint's content); ``wall``: the wall
    seconds it has run, s."""
    from dataclasses import fields

    from .config import to_toml

    fl, pa = r.flume, r.flume.particles
    return {
        "version": _version(),
        "code": code_id(),
        "case_toml": to_toml(r.case),
        "flume": {
            "particles": {f.name: getattr(pa, f.name) for f in fields(pa)},
            "time": fl.time,
            "steps": fl.steps,
            "accel_max": fl.accel_max,
            "corrections": dict(fl.corrections),
            "paddle_work": fl.paddle_work,
            "solver": fl.solver.state(),
        },
        "run": {
            "next_snapshot": r.next_snapshot,
            "next_sample": r.next_sample,
            "next_checkpoint": r.next_checkpoint,
            "samples": r.samples,
            "ppe_iterations": r.ppe_iterations,
            "projection_iterations": r.projection_iterations,
            "dts": r.dts,
            "vtk_entries": list(r.series.entries) if r.series else [],
            "probe": r.probe.state(),
            "wall_seconds": wall,
        },
        "random_state": np.random.get_state(),
    }


def restore_run(r: _Run, state: dict[str, Any]) -> None:
    """Put a checkpoint's ``state`` back into run ``r`` (built for the same case)."""
    from .output.checkpoint import CheckpointError

    fl, pa = r.flume, r.flume.particles
    saved = state["flume"]["particles"]
    if saved["x"].shape != pa.x.shape:
        raise CheckpointError(
            f"the checkpoint holds {saved['x'].size} particles; the case builds {pa.n}"
        )
    for name, array in saved.items():
        setattr(pa, name, np.array(array, copy=True))
    f = state["flume"]
    fl.time, fl.steps, fl.accel_max = f["time"], f["steps"], f["accel_max"]
    fl.corrections = {k: int(v) for k, v in f["corrections"].items()}
    fl.paddle_work = float(f["paddle_work"])
    fl.solver.restore(f["solver"])
    saved_run = state["run"]
    r.next_snapshot, r.next_sample = saved_run["next_snapshot"], saved_run["next_sample"]
    r.next_checkpoint = saved_run["next_checkpoint"]
    r.samples, r.ppe_iterations = saved_run["samples"], saved_run["ppe_iterations"]
    r.dts = saved_run["dts"]
    r.projection_iterations = saved_run["projection_iterations"]
    if r.series is not None:
        r.series.entries = [tuple(e) for e in saved_run["vtk_entries"]]
    r.probe.restore(saved_run["probe"])
    r.wall_before = saved_run["wall_seconds"]
    np.random.set_state(state["random_state"])
    r.resumed_from = fl.time


def _version() -> str:
    from . import __version__

    return __version__
