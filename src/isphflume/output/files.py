"""Small, safe file writers: a run folder never holds a half-written file.

Every writer here writes to a temporary file in the destination folder, flushes and
fsyncs it, then renames it over the destination (``os.replace`` is atomic on POSIX and
Windows when both paths are on the same file system).  A run killed mid-write leaves
either the old file or the new one, never a truncated one.  A write that fails (a full
disk, a permission, a read-only file system) raises :class:`OutputWriteError`, an
``OSError`` whose message is one line naming the destination file.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import IO, Any

import numpy as np

__all__ = [
    "OutputWriteError",
    "read_json",
    "to_jsonable",
    "write_atomic",
    "write_error",
    "write_json_atomic",
    "write_text_atomic",
]


class OutputWriteError(OSError):
    """A run output could not be written: ``path`` is the file, ``errno`` and
    ``strerror`` are the cause's; ``str()`` is one line, "cannot write 'PATH': why"."""

    def __init__(self, path: str | Path, cause: OSError) -> None:
        super().__init__(cause.errno, cause.strerror or str(cause))
        self.path = Path(path)
        self.filename = str(path)

    def __str__(self) -> str:
        return f"cannot write '{self.path}': {self.strerror}"

    def __reduce__(self):  # picklable (a Dask task's error travels pickled)
        return (_rebuild, (str(self.path), self.errno, self.strerror))


def _rebuild(path: str, errno: int | None, strerror: str | None) -> OutputWriteError:
    return OutputWriteError(path, OSError(errno, strerror))


def write_error(path: str | Path, err: OSError) -> OutputWriteError:
    """``err`` as an :class:`OutputWriteError` naming ``path`` (unchanged if it is one)."""
    return err if isinstance(err, OutputWriteError) else OutputWriteError(path, err)


def write_atomic(path: str | Path, write: Callable[[IO], None], binary: bool = False) -> Path:
    """Call ``write(f)`` on a temporary file beside ``path``, fsync it, then rename it over
    ``path`` (a 0644 file); return the path.  Killed at any moment, it leaves the old file
    or the new one, and no temporary file if it can help it."""
    path = Path(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as err:
        raise write_error(path, err) from err
    try:
        mode = "wb" if binary else "w"
        kwargs = {} if binary else {"encoding": "utf-8", "newline": "\n"}
        with os.fdopen(fd, mode, **kwargs) as f:
            os.chmod(tmp, 0o644)  # mkstemp makes 0600 files
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException as err:
        # Includes KeyboardInterrupt: leave no temporary file behind.
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(err, OSError):
            raise write_error(path, err) from err
        raise
    return path


def write_text_atomic(path: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically; return the path."""
    return write_atomic(path, lambda f: f.write(text))


def to_jsonable(value: Any) -> Any:
    """``value`` with numpy scalars/arrays, Paths and non-finite floats made JSON-safe.

    NaN and +-inf become ``None`` (JSON ``null``): strict JSON has no NaN.
    """
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple | set | frozenset):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, np.generic):
        return to_jsonable(value.item())
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, Path):
        return str(value)
    return value


def write_json_atomic(path: str | Path, data: Any, indent: int = 2) -> Path:
    """Write ``data`` as JSON to ``path`` atomically (see :func:`to_jsonable`)."""
    text = json.dumps(to_jsonable(data), indent=indent, allow_nan=False) + "\n"
    return write_text_atomic(path, text)


def read_json(path: str | Path) -> Any:
    """Read a JSON file."""
    with open(path, encoding="utf-8") as f:
        return json.load(f)
