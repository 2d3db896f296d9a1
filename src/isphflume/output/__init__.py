"""What a run writes: run folders and their log, atomic JSON/text files, VTK snapshots.

- :mod:`isphflume.output.runfolder`: ``prepare_run_folder``, ``setup_log``, ``RunFolderError``
- :mod:`isphflume.output.files`: ``write_json_atomic``, ``write_text_atomic``, ``read_json``
- :mod:`isphflume.output.vtk`: ``VtkSeries`` (``.vtu`` + ``.pvd``), ``read_vtu``, ``read_pvd``

``VtkSeries`` and the readers are loaded on first use (meshio takes a while to import).
"""

from __future__ import annotations

from typing import Any

from isphflume.output.files import read_json, write_json_atomic, write_text_atomic
from isphflume.output.runfolder import RunFolderError, prepare_run_folder, setup_log

__all__ = [
    "RunFolderError",
    "VtkSeries",
    "prepare_run_folder",
    "read_json",
    "read_pvd",
    "read_vtu",
    "setup_log",
    "write_json_atomic",
    "write_text_atomic",
]

_VTK_NAMES = ("VtkSeries", "read_pvd", "read_vtu")


def __getattr__(name: str) -> Any:
    if name in _VTK_NAMES:
        from isphflume.output import vtk

        return getattr(vtk, name)
    raise AttributeError(f"module 'isphflume.output' has no attribute '{name}'")
