"""Checkpoints: the complete state of a run, written so that a kill never loses it.

A checkpoint is one pickle, ``checkpoint.pkl`` in the run folder, holding a dict with

- ``format`` (this module's :data:`FORMAT`), ``version`` (isphflume's), ``code`` (a
  fingerprint of the build that wrote it: a resume by another build is refused, since
  its steps would differ), ``case_toml`` (the resolved case it belongs to: a resume
  refuses another case);
- ``flume``: every particle array, time (s), step count, the last step's largest
  acceleration (m/s^2, it sets the next dt through eq. 20), the pressure solver's state
  (the matrix its AMG hierarchy was built from, so the resumed run rebuilds the same
  hierarchy and takes the same iterations);
- ``run``: what the run has gathered (diagnostic samples, PPE iterations, time steps,
  the solitary probe's records, the ``.vtu`` entries written), the next output times
  and the wall seconds spent so far;
- ``random_state``: numpy's global generator (nothing in a step draws from it; kept so
  that nothing a future change adds can make a resumed run differ).

It is written to a temporary file in the same folder, fsynced, and renamed over the old
one (``os.replace`` is atomic), so at every moment the folder holds one complete
checkpoint: the last good one.  A run killed during the write leaves the previous
checkpoint and at most a ``.checkpoint.pkl.*.tmp`` file, which loading ignores.

Checkpoints are pickles: load only the ones your own runs wrote.
"""

from __future__ import annotations

import pickle
from pathlib import Path
from typing import Any

__all__ = ["CHECKPOINT_NAME", "FORMAT", "CheckpointError", "load_checkpoint", "save_checkpoint"]

CHECKPOINT_NAME = "checkpoint.pkl"
FORMAT = 1


class CheckpointError(RuntimeError):
    """No usable checkpoint: missing, unreadable, another format or another case."""


def save_checkpoint(folder: str | Path, state: dict[str, Any]) -> Path:
    """Write ``state`` as ``folder/checkpoint.pkl`` atomically; return the path."""
    from .files import write_atomic

    data = {"format": FORMAT, **state}
    return write_atomic(
        Path(folder) / CHECKPOINT_NAME,
        lambda f: pickle.dump(data, f, protocol=pickle.HIGHEST_PROTOCOL),
        binary=True,
    )


def load_checkpoint(folder: str | Path) -> dict[str, Any]:
    """The checkpoint in ``folder``; :class:`CheckpointError` saying why when there is none."""
    path = Path(folder) / CHECKPOINT_NAME
    if not path.is_file():
        raise CheckpointError(f"no checkpoint in '{folder}' (looked for {CHECKPOINT_NAME})")
    try:
        with open(path, "rb") as f:
            state = pickle.load(f)
    except Exception as err:  # truncated or foreign file
        raise CheckpointError(f"checkpoint '{path}' cannot be read: {err}") from None
    if not isinstance(state, dict) or state.get("format") != FORMAT:
        found = state.get("format") if isinstance(state, dict) else type(state).__name__
        raise CheckpointError(
            f"checkpoint '{path}' has format {found!r}; this isphflume reads format {FORMAT}"
        )
    return state
