"""Cases for the Python API: a validated case from a name, a file or a ``Case``, with
overrides given as a mapping or as the command line's ``--set`` strings (:func:`make_case`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from isphflume.config import Case, CaseError, _toml_value, load_case, to_toml, validate

Overrides = Mapping[str, Any] | Sequence[str] | None


def override_strings(overrides: Overrides) -> list[str]:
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
    sets = override_strings(set)
    if isinstance(case, Case):
        if not sets:
            return case
        import tomllib

        from isphflume.config import apply_overrides

        return validate(apply_overrides(tomllib.loads(to_toml(case)), sets))
    return load_case(case, sets)
