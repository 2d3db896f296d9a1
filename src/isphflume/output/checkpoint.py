"""Checkpoints: the complete state of a run, in a data-only format, written so that a
kill never loses it.

A checkpoint is two files in the run folder:

- ``checkpoint.json``: ``format`` (this module's :data:`FORMAT`), ``isphflume`` (the
  version that wrote it), ``time`` and ``steps`` (for a person reading it), ``arrays``
  (the name and sha256 of the ``.npz`` beside it), ``state`` (everything but the arrays,
  see below) and ``sha256``: the sha256 of the canonical JSON text (:func:`_canonical`)
  of all the other entries, so a truncated or altered file is refused;
- ``checkpoint-<16 hex digits>.npz``: every numpy array of the state, one named entry
  each, the name being the first 16 hex digits of the file's own sha256.  It is read with
  ``numpy.load(..., allow_pickle=False)``: an array of Python objects is refused.

``state`` is the dict a run's ``_Run.state()`` returns (:mod:`isphflume.simulation`):
``version``, ``code`` (a fingerprint of the build: a resume by another build is
refused), ``case_toml``, ``flume`` (particle arrays, time, steps, the last step's
largest acceleration, the pressure solver's state with the CSR matrix its AMG hierarchy
was built from), ``run`` (what the run has gathered, the next output times, the wall
seconds so far) and ``random_state`` (numpy's global generator).  The encoder
(:func:`encode`) is generic and exact: dicts with string keys, lists, strings, ints,
bools, None and finite floats are themselves in JSON (a Python float is written as its
``repr``, which reads back to the same double); everything else is a small object tagged
``"$t"``: ``tuple``, ``dict`` (a dict whose keys are not all strings, or that has a
``"$t"`` key), ``float`` (NaN, +-inf), ``np`` (a numpy bool/int/float scalar: its dtype
and value, so ``np.float64`` comes back as ``np.float64``), ``array`` (a key of the
``.npz``), ``csr`` (a scipy CSR matrix or array: its shape and the ``.npz`` keys of its
``data``, ``indices`` and ``indptr``).  Anything else cannot be saved (``TypeError``), and
on reading anything else is refused: nothing in a checkpoint is ever executed.

The ``.npz`` is written first (to a temporary file, fsynced and renamed), then
``checkpoint.json`` the same way, then older ``checkpoint-*.npz`` files are removed.  The
JSON names its own ``.npz``, so at every moment the folder holds one complete checkpoint,
the last good one: a run killed during a write leaves the previous checkpoint, at most an
unreferenced ``checkpoint-*.npz`` and a ``.checkpoint*.tmp`` file, which loading ignores.

A ``checkpoint.pkl`` (format 1, the pickle earlier builds wrote) is refused unread:
unpickling runs whatever code the file names.
"""

from __future__ import annotations

import hashlib
import io
import json
import math
import re
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "CHECKPOINT_NAME",
    "FORMAT",
    "LEGACY_NAME",
    "CheckpointError",
    "checkpoint_files",
    "decode",
    "encode",
    "load_checkpoint",
    "save_checkpoint",
]

CHECKPOINT_NAME = "checkpoint.json"
LEGACY_NAME = "checkpoint.pkl"
FORMAT = 2
_NPZ = re.compile(r"checkpoint-[0-9a-f]{16}\.npz")
_TAG = "$t"
# numpy scalar kinds written inline in the JSON (bool, signed, unsigned, float up to 8 bytes)
_INLINE_KINDS = "biuf"


class CheckpointError(RuntimeError):
    """No usable checkpoint: missing, unreadable, altered, another format or another case."""


# ----------------------------------------------------------------------------- encoding


def encode(value: Any, arrays: dict[str, np.ndarray], where: str = "state") -> Any:
    """``value`` as JSON-ready data, its arrays moved into ``arrays`` (named ``a0``, ``a1``,
    ...); see the module docstring.  ``TypeError`` naming ``where`` for a value that
    cannot be saved without pickle."""
    import scipy.sparse as sp

    if value is None or isinstance(value, str | bool):
        return value
    if isinstance(value, np.generic):
        if value.dtype.kind in _INLINE_KINDS and value.dtype.itemsize <= 8:
            return {_TAG: "np", "dtype": value.dtype.str, "v": _number(value.item())}
        return {_TAG: "array", "key": _put(np.asarray(value), arrays, where), "scalar": True}
    if isinstance(value, int):
        return int(value)
    if isinstance(value, float):
        value = float(value)
        return value if math.isfinite(value) else {_TAG: "float", "v": repr(value)}
    if isinstance(value, np.ndarray):
        return {_TAG: "array", "key": _put(value, arrays, where)}
    if sp.issparse(value):
        if value.format != "csr":
            raise TypeError(f"{where}: a sparse {value.format} matrix; only CSR is saved")
        return {
            _TAG: "csr",
            "array": isinstance(value, sp.sparray),
            "shape": [int(n) for n in value.shape],
            "data": _put(value.data, arrays, where),
            "indices": _put(value.indices, arrays, where),
            "indptr": _put(value.indptr, arrays, where),
        }
    if isinstance(value, tuple):
        return {_TAG: "tuple", "items": _encode_items(value, arrays, where)}
    if isinstance(value, list):
        return _encode_items(value, arrays, where)
    if isinstance(value, dict):
        if all(isinstance(k, str) for k in value) and _TAG not in value:
            return {k: encode(v, arrays, f"{where}.{k}") for k, v in value.items()}
        return {
            _TAG: "dict",
            "items": [
                [encode(k, arrays, f"{where} key"), encode(v, arrays, f"{where}[{k!r}]")]
                for k, v in value.items()
            ],
        }
    raise TypeError(f"{where}: a {type(value).__name__} cannot be saved in a checkpoint")


def _encode_items(items: list | tuple, arrays: dict[str, np.ndarray], where: str) -> list:
    # the common case fast: a run's long lists of plain ints and finite floats (time steps,
    # iterations) are JSON as they are
    if all(type(v) is int or (type(v) is float and math.isfinite(v)) for v in items):
        return list(items)
    return [encode(v, arrays, f"{where}[{i}]") for i, v in enumerate(items)]


def _number(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return repr(v)
    return v


def _plain(v: Any) -> Any:
    """A number for the header a person reads (not read back): None unless finite."""
    try:
        v = v.item() if isinstance(v, np.generic) else v
        return v if isinstance(v, int) or math.isfinite(v) else None
    except TypeError:
        return None


def _put(array: np.ndarray, arrays: dict[str, np.ndarray], where: str) -> str:
    if array.dtype.hasobject:
        raise TypeError(f"{where}: an array of Python objects cannot be saved in a checkpoint")
    key = f"a{len(arrays)}"
    arrays[key] = array
    return key


def decode(value: Any, arrays: dict[str, np.ndarray], used: set[str] | None = None) -> Any:
    """Undo :func:`encode`; :class:`CheckpointError` for anything it never writes."""
    used = set() if used is None else used
    if value is None or isinstance(value, str | bool | int | float):
        return value
    if isinstance(value, list):
        return [decode(v, arrays, used) for v in value]
    if not isinstance(value, dict):
        raise CheckpointError(f"unexpected {type(value).__name__} in the checkpoint")
    tag = value.get(_TAG)
    if tag is None:
        return {k: decode(v, arrays, used) for k, v in value.items()}
    if tag == "tuple":
        return tuple(decode(v, arrays, used) for v in _items(value))
    if tag == "dict":
        pairs = _items(value)
        if not all(isinstance(p, list) and len(p) == 2 for p in pairs):
            raise CheckpointError("a malformed dict in the checkpoint")
        return {_hashable(decode(k, arrays, used)): decode(v, arrays, used) for k, v in pairs}
    if tag == "float":
        v = value.get("v")
        if v not in ("nan", "inf", "-inf"):
            raise CheckpointError(f"a malformed float {v!r} in the checkpoint")
        return float(v)
    if tag == "np":
        try:
            dtype = np.dtype(str(value["dtype"]))
            if dtype.kind not in _INLINE_KINDS or dtype.itemsize > 8:
                raise TypeError(dtype.str)
            v = value["v"]
            if not isinstance(v, bool | int | float | str) or (
                isinstance(v, str) and v not in ("nan", "inf", "-inf")
            ):
                raise TypeError(type(v).__name__)
            return np.array(float(v) if isinstance(v, str) else v, dtype=dtype)[()]
        except (KeyError, TypeError, ValueError, OverflowError) as err:
            raise CheckpointError(f"a malformed numpy scalar in the checkpoint ({err})") from None
    if tag == "array":
        array = _get(value.get("key"), arrays, used)
        if value.get("scalar"):
            if array.ndim != 0:
                raise CheckpointError("a scalar entry of the checkpoint's .npz is not 0-d")
            return array[()]
        return array
    if tag == "csr":
        import scipy.sparse as sp

        parts = ("data", "indices", "indptr")
        data, indices, indptr = (_get(value.get(k), arrays, used) for k in parts)
        try:
            shape = tuple(int(n) for n in value["shape"])
            kind = sp.csr_array if value.get("array") else sp.csr_matrix
            matrix = kind((data, indices, indptr), shape=shape)
            matrix.check_format(full_check=True)
        except Exception as err:  # a malformed matrix: scipy says why
            raise CheckpointError(f"a malformed CSR matrix in the checkpoint ({err})") from None
        return matrix
    raise CheckpointError(f"unknown entry {str(tag)[:40]!r} in the checkpoint")


def _items(value: dict) -> list:
    items = value.get("items")
    if not isinstance(items, list):
        raise CheckpointError("a malformed entry in the checkpoint")
    return items


def _hashable(key: Any) -> Any:
    try:
        hash(key)
    except TypeError:
        raise CheckpointError("a dict key in the checkpoint is not hashable") from None
    return key


def _get(key: Any, arrays: dict[str, np.ndarray], used: set[str]) -> np.ndarray:
    if not isinstance(key, str) or key not in arrays:
        raise CheckpointError(f"the checkpoint names an array {str(key)[:40]!r} its .npz lacks")
    used.add(key)
    return arrays[key]


def _canonical(payload: Any) -> str:
    """The text the checksum is taken of: sorted keys, no spaces, strict JSON."""
    return json.dumps(payload, sort_keys=True, separators=(",", ":"), allow_nan=False)


def _checksum(header: dict[str, Any]) -> str:
    """sha256 of the canonical text of every entry of ``checkpoint.json`` but ``sha256``."""
    payload = {k: v for k, v in header.items() if k != "sha256"}
    return hashlib.sha256(_canonical(payload).encode()).hexdigest()


def _no_constant(name: str) -> Any:
    raise ValueError(f"{name} is not strict JSON")


# ----------------------------------------------------------------------------- files


def checkpoint_files(folder: str | Path) -> list[Path]:
    """The files of the checkpoint in ``folder`` (its JSON, then its ``.npz``); empty
    when there is none.  Copy these to copy a checkpoint."""
    path = Path(folder) / CHECKPOINT_NAME
    try:
        name = json.loads(path.read_text(encoding="utf-8"))["arrays"]["file"]
    except (OSError, ValueError, KeyError, TypeError):
        return []
    if not isinstance(name, str) or not _NPZ.fullmatch(name):
        return [path]
    return [path, Path(folder) / name]


def save_checkpoint(folder: str | Path, state: dict[str, Any]) -> Path:
    """Write ``state`` as the checkpoint of ``folder`` (see the module docstring); return
    the path of ``checkpoint.json``.  ``TypeError`` for a value the format cannot hold;
    :class:`~isphflume.output.files.OutputWriteError` (an ``OSError``) naming the file
    when a write fails, the previous checkpoint then being intact."""
    from .. import __version__
    from .files import write_atomic

    folder = Path(folder)
    arrays: dict[str, np.ndarray] = {}
    tree = encode(state, arrays)
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    blob = buf.getvalue()
    digest = hashlib.sha256(blob).hexdigest()
    npz = f"checkpoint-{digest[:16]}.npz"
    meta = {"file": npz, "sha256": digest, "entries": len(arrays)}
    write_atomic(folder / npz, lambda f: f.write(blob), binary=True)
    flume = state.get("flume") if isinstance(state, dict) else None
    header = {
        "format": FORMAT,
        "isphflume": __version__,
        "time": _plain(flume.get("time")) if isinstance(flume, dict) else None,
        "steps": _plain(flume.get("steps")) if isinstance(flume, dict) else None,
        "sha256": None,
        "arrays": meta,
        "state": tree,
    }
    header["sha256"] = _checksum(header)
    text = json.dumps(header, separators=(",", ":"), allow_nan=False) + "\n"
    path = write_atomic(folder / CHECKPOINT_NAME, lambda f: f.write(text))
    for old in folder.glob("checkpoint-*.npz"):  # the checkpoints this one replaces
        if old.name != npz:
            try:
                old.unlink()
            except OSError:
                pass
    return path


def load_checkpoint(folder: str | Path) -> dict[str, Any]:
    """The checkpoint in ``folder`` (the state saved, with ``format``);
    :class:`CheckpointError`, one line saying why, when there is no usable one."""
    try:
        return _load(Path(folder))
    except RecursionError:  # JSON nested beyond what a state ever is
        raise CheckpointError(
            f"checkpoint '{Path(folder) / CHECKPOINT_NAME}' cannot be read: nested too deep"
        ) from None


def _load(folder: Path) -> dict[str, Any]:
    path = folder / CHECKPOINT_NAME
    if not path.is_file():
        if (folder / LEGACY_NAME).exists():
            raise CheckpointError(
                f"'{folder / LEGACY_NAME}' is a pickle checkpoint (format 1) and is refused"
                " unread: loading a pickle can run any code; run the case again"
            )
        raise CheckpointError(f"no checkpoint in '{folder}' (looked for {CHECKPOINT_NAME})")
    try:
        header = json.loads(path.read_bytes().decode("utf-8"), parse_constant=_no_constant)
    except (OSError, ValueError) as err:  # truncated, not JSON, not UTF-8
        raise CheckpointError(f"checkpoint '{path}' cannot be read: {err}") from None
    if not isinstance(header, dict) or header.get("format") != FORMAT:
        found = header.get("format") if isinstance(header, dict) else type(header).__name__
        raise CheckpointError(
            f"checkpoint '{path}' has format {str(found)[:20]!r}; this isphflume reads"
            f" format {FORMAT}"
        )
    meta, tree = header.get("arrays"), header.get("state")
    try:
        digest = _checksum(header)
    except ValueError as err:
        raise CheckpointError(f"checkpoint '{path}' cannot be read: {err}") from None
    if digest != header.get("sha256"):
        raise CheckpointError(f"checkpoint '{path}' is damaged or altered (its sha256 differs)")
    if not isinstance(meta, dict) or not _NPZ.fullmatch(str(meta.get("file"))):
        raise CheckpointError(f"checkpoint '{path}' names no valid .npz file")
    npz = folder / meta["file"]
    try:
        blob = npz.read_bytes()
    except OSError as err:
        raise CheckpointError(f"the arrays of checkpoint '{path}' cannot be read: {err}") from None
    if hashlib.sha256(blob).hexdigest() != meta.get("sha256"):
        raise CheckpointError(f"checkpoint arrays '{npz}' are damaged or altered (sha256 differs)")
    try:
        with np.load(io.BytesIO(blob), allow_pickle=False) as data:
            arrays = {key: data[key] for key in data.files}
    except Exception as err:  # a malformed archive, an object array
        raise CheckpointError(f"checkpoint arrays '{npz}' cannot be read: {err}") from None
    used: set[str] = set()
    state = decode(tree, arrays, used)
    if not isinstance(state, dict) or used != set(arrays):
        raise CheckpointError(f"checkpoint '{path}' and its arrays '{npz}' do not match")
    return {"format": FORMAT, **state}
