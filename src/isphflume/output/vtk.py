"""ParaView output: one ``.vtu`` file per snapshot and a ``.pvd`` collection over time.

Points are written as ``(x, z, 0)``: ParaView's 2-D views look down the z axis, so
the flume's vertical (``z``, upward from the bed) is ParaView's ``y``.  Each particle is
one ``vertex`` cell.  Point data: ``velocity`` (3-vector ``(u, w, 0)``, in the same
axes as the points), ``pressure``, ``kind`` (0 fluid, 1 wall, 2 dummy),
``free_surface`` (0/1), ``div_r``, plus any extra arrays the caller passes.

Files are written under a temporary name and renamed into place, and the ``.pvd`` is
rewritten (atomically) after every snapshot, so a run killed at any moment leaves a
valid ``.pvd`` that lists every complete ``.vtu``.

Usage::

    series = VtkSeries(folder)
    series.write(t, particles)   # -> folder/particles_00000.vtu, folder/particles.pvd
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from pathlib import Path
from xml.sax.saxutils import quoteattr

import meshio
import numpy as np

from isphflume.output.files import write_error, write_text_atomic
from isphflume.particles import Particles

__all__ = ["VtkSeries", "read_pvd", "read_vtu"]


class VtkSeries:
    """Particle snapshots over time in ``folder``: ``{name}_{index:05d}.vtu``, ``{name}.pvd``.

    ``compression`` is passed to meshio's VTU writer: ``None`` (the default) writes
    raw binary (about ten times faster than ``"zlib"`` at 200k particles, files about
    1.5 times larger); ``"zlib"`` or ``"lzma"`` trade time for disk.
    """

    def __init__(
        self, folder: str | Path, name: str = "particles", compression: str | None = None
    ) -> None:
        self.folder = Path(folder)
        self.name = name
        self.compression = compression
        self.entries: list[tuple[float, str]] = []  # (time, file name relative to folder)
        self.folder.mkdir(parents=True, exist_ok=True)

    @property
    def pvd_path(self) -> Path:
        return self.folder / f"{self.name}.pvd"

    def write(
        self,
        time: float,
        particles: Particles,
        extra: dict[str, np.ndarray] | None = None,
    ) -> Path:
        """Write one snapshot at simulated ``time``; return the ``.vtu`` path."""
        n = particles.n
        points = np.zeros((n, 3))
        points[:, 0] = particles.x
        points[:, 1] = particles.z
        velocity = np.zeros((n, 3))
        velocity[:, 0] = particles.u
        velocity[:, 1] = particles.w
        point_data: dict[str, np.ndarray] = {
            "velocity": velocity,
            "pressure": particles.p,
            "kind": particles.kind.astype(np.int8),
            "free_surface": particles.free_surface.astype(np.int8),
            "div_r": particles.div_r,
        }
        for key, array in (extra or {}).items():
            array = np.asarray(array)
            if key in point_data:
                raise ValueError(f"extra array '{key}' would replace a standard field")
            if array.ndim == 0 or array.shape[0] != n:
                raise ValueError(f"extra array '{key}' has shape {array.shape}; needs {n} rows")
            if array.dtype == np.bool_:
                array = array.astype(np.int8)
            point_data[key] = array
        mesh = meshio.Mesh(
            points,
            [("vertex", np.arange(n, dtype=np.int64).reshape(-1, 1))],
            point_data=point_data,
        )

        filename = f"{self.name}_{len(self.entries):05d}.vtu"
        path = self.folder / filename
        tmp = self.folder / f".{filename}.tmp"
        try:
            meshio.write(tmp, mesh, file_format="vtu", binary=True, compression=self.compression)
            os.replace(tmp, path)
        except OSError as err:  # a full disk, a permission: one line naming the file
            raise write_error(path, err) from err
        finally:
            if tmp.exists():
                tmp.unlink()
        self.entries.append((float(time), filename))
        self._write_pvd()
        return path

    def _write_pvd(self) -> None:
        lines = [
            '<?xml version="1.0"?>',
            '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
            "  <Collection>",
        ]
        for time, filename in self.entries:
            lines.append(
                f'    <DataSet timestep="{time!r}" group="" part="0" file={quoteattr(filename)}/>'
            )
        lines += ["  </Collection>", "</VTKFile>", ""]
        write_text_atomic(self.pvd_path, "\n".join(lines))


def read_pvd(path: str | Path) -> list[tuple[float, Path]]:
    """The ``(time, .vtu path)`` entries of a ``.pvd`` collection, in file order."""
    path = Path(path)
    root = ET.parse(path).getroot()
    return [
        (float(ds.attrib["timestep"]), path.parent / ds.attrib["file"])
        for ds in root.iter("DataSet")
    ]


def read_vtu(path: str | Path) -> dict[str, np.ndarray]:
    """Read a snapshot written by :class:`VtkSeries`.

    Returns ``x``, ``z`` (from the points), ``points`` (n x 3) and every point-data
    array by name (``velocity``, ``pressure``, ``kind``, ...).
    """
    mesh = meshio.read(path, file_format="vtu")
    out: dict[str, np.ndarray] = {
        "points": mesh.points,
        "x": mesh.points[:, 0],
        "z": mesh.points[:, 1],
    }
    out.update(mesh.point_data)
    return out
