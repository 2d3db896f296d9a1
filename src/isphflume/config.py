"""Case files: TOML -> validated, typed, frozen settings.

A case is a TOML file (or one of the built-in cases in ``isphflume/cases``) whose
tables map one to one onto :class:`Case`'s sections: the common ones of
:mod:`.settings` and each kind's own (``kinds.<kind>.sections``).  Unknown keys, wrong types and
non-physical values are errors that name the key, the value and what is allowed
(:class:`CaseError`).  Any value can be overridden with ``key.path=value`` strings
(the CLI's ``--set``); the value is parsed as TOML, so ``--set time.end=5`` gives a
float and ``--set solver.ppe="cg"`` or ``--set solver.ppe=cg`` a string.

Every number must be finite (``inf``, ``nan`` and ``1e400`` are errors).  The sections are
validated in pydantic's strict mode: a boolean is never a number (``--set time.end=true``
is an error, not 1.0), an integer is accepted where a float is expected (``time.end = 5``),
but a float is not accepted where an integer is expected (``dummy_layers = 2.0`` is an
error: write ``2``).

Units are SI throughout: metres, seconds, kilograms.
"""

from __future__ import annotations

import copy
import tomllib
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pydantic import (
    BaseModel,
    ConfigDict,
    ValidationError,
    model_validator,
)

# the common sections, importable from here as before
from .settings import (  # noqa: F401
    SCHEME_SECTIONS,
    Fluid,
    Output,
    Resolution,
    Section,
    Solver,
    Time,
)
from .settings_sph import (  # noqa: F401
    DENSITY_CORRECTION,
    PARTICLE_VISCOSITY,
    SCHEMES,
    SHIFTING_A,
    SPH,
)

if TYPE_CHECKING:
    from .kinds.base import Kind

__all__ = [
    "Case",
    "Section",
    "case_model",
    "CaseError",
    "builtin_cases",
    "load_case",
    "apply_overrides",
    "to_toml",
]


class CaseError(ValueError):
    """A case that cannot run: the message names the key, the value and what is allowed."""


class Case(BaseModel):
    """A validated case: what to run, at what resolution, for how long.

    This holds the settings every kind shares; the case of a kind is the subclass
    :func:`case_model` builds with the kind's own sections (``kinds.<kind>.sections``),
    so ``case.flume`` exists on a solitary case and ``case.tank`` on a tank case.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: str = "case"
    kind: str
    fluid: Fluid = Fluid()
    resolution: Resolution = Resolution()
    time: Time = Time()
    solver: Solver = Solver()
    sph: SPH = SPH()
    output: Output = Output()

    @property
    def h(self) -> float:
        """Smoothing length, m."""
        return self.resolution.h_over_dx * self.resolution.dx

    @property
    def spec(self) -> Kind:
        """The case's kind (isphflume.kinds): its geometry, probes, figures."""
        from . import kinds

        return kinds.get(self.kind)

    @model_validator(mode="before")
    @classmethod
    def _scheme_sections(cls, data: Any) -> Any:
        if not isinstance(data, dict):
            return data
        sph = data.get("sph", {})
        scheme = sph.get("scheme", "consistent") if isinstance(sph, dict) else sph.scheme
        fills = SCHEME_SECTIONS.get(scheme, {}) if isinstance(scheme, str) else {}
        for section, fill in fills.items():
            given = data.get(section, {})
            if isinstance(given, dict):
                data = {**data, section: {**fill, **given}}
        return data

    @model_validator(mode="after")
    def _relations(self) -> Case:
        if self.time.dt_min >= self.time.dt_max:
            raise ValueError("time.dt_min must be smaller than time.dt_max")
        kind = self.spec
        kind.check(self)
        # the particle lattice: these lengths are whole numbers of dx (geometry.py)
        lengths = kind.lattice_lengths(self)
        dx = self.resolution.dx

        def whole(value: float, step: float) -> bool:
            n = round(value / step)
            return n >= 1 and abs(n * step - value) <= 1e-6 * max(value, step)

        for key, value in lengths.items():
            if not whole(value, dx):
                # suggest the dx nearest the given one that divides every length
                first = min(lengths.values())
                n0 = max(round(first / dx), 1)
                near = next(
                    (
                        first / n
                        for k in range(200)
                        for n in (n0 + k, n0 - k)
                        if n >= 1 and all(whole(v, first / n) for v in lengths.values())
                    ),
                    None,
                )
                hint = f"; e.g. dx = {near:.6g}" if near else ""
                raise ValueError(
                    f"{key} = {value} m is not a whole number of resolution.dx = {dx} m"
                    f" (the particles sit on a lattice of side dx{hint})"
                )
        return self


_CASE_MODELS: dict[str, type[Case]] = {}


def case_model(kind: str) -> type[Case]:
    """The settings model of a case of ``kind``: :class:`Case` and the kind's sections
    (each defaulted), in the kind's order.  KeyError for an unknown kind."""
    if kind not in _CASE_MODELS:
        from pydantic import create_model

        from . import kinds

        spec = kinds.get(kind)
        fields: dict[str, Any] = {name: (model, model()) for name, model in spec.sections.items()}
        title = "".join(p.capitalize() for p in kind.split("_")) + "Case"
        _CASE_MODELS[kind] = create_model(title, __base__=Case, **fields)
    return _CASE_MODELS[kind]


def forget_case_models() -> None:
    """Drop the built models (the registry of kinds changed)."""
    _CASE_MODELS.clear()


# ----------------------------------------------------------------------------- loading


def builtin_cases() -> list[str]:
    """Names of the cases shipped in ``isphflume/cases``."""
    root = resources.files("isphflume") / "cases"
    return sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith(".toml"))


def _read_source(source: str | Path) -> dict[str, Any]:
    """The raw TOML table of a built-in case name or a case file path."""
    path = Path(source)
    text: str
    if str(source) in builtin_cases():
        text = (resources.files("isphflume") / "cases" / f"{source}.toml").read_text()
        label = f"built-in case '{source}'"
    elif path.suffix == ".toml" or path.exists():
        if not path.is_file():
            raise CaseError(
                f"case file '{source}' not found (built-in cases: {', '.join(builtin_cases())})"
            )
        text = path.read_text()
        label = f"case file '{source}'"
    else:
        raise CaseError(
            f"'{source}' is neither a built-in case ({', '.join(builtin_cases())})"
            " nor a .toml case file"
        )
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise CaseError(f"{label} is not valid TOML: {err}") from None


def _parse_value(text: str) -> Any:
    """One TOML value, or ``text`` itself if it is not TOML (a bare word: a string).

    Raises :class:`CaseError` if ``text`` holds more than one value (e.g. ``1\nname="x"``,
    which TOML would read as a second key that would silently be dropped).
    """
    try:
        table = tomllib.loads(f"v = {text}")
    except tomllib.TOMLDecodeError:
        return text
    if set(table) != {"v"}:
        raise CaseError(
            f"--set value {text!r} is more than one TOML value; give one value per --set"
        )
    return table["v"]


def apply_overrides(raw: dict[str, Any], overrides: list[str] | tuple[str, ...]) -> dict[str, Any]:
    """Return a copy of ``raw`` with each ``a.b.c=value`` override set."""
    out = copy.deepcopy(raw)
    for item in overrides:
        if "=" not in item:
            raise CaseError(f"--set '{item}': expected key=value, e.g. --set time.end=5")
        key, _, value = item.partition("=")
        key = key.strip()
        parts = key.split(".")
        if not all(parts):
            raise CaseError(f"--set '{item}': '{key}' is not a key path like time.end")
        node = out
        for part in parts[:-1]:
            child = node.setdefault(part, {})
            if not isinstance(child, dict):
                raise CaseError(f"--set '{item}': '{part}' is a value, not a table")
            node = child
        node[parts[-1]] = _parse_value(value.strip())
    return out


def _format_validation_error(err: ValidationError, raw: dict[str, Any]) -> str:
    first = err.errors()[0]
    loc = ".".join(str(p) for p in first["loc"])
    msg = first["msg"]
    error = first["type"]
    if error == "extra_forbidden":
        return f"unknown key '{loc}'"
    if error == "missing":
        return f"missing key '{loc}'"
    if not loc:  # a relation between keys (model validator)
        return msg.removeprefix("Value error, ")
    value = first.get("input")
    return f"{loc} = {value!r}: {msg.removeprefix('Value error, ').lower()}"


def _model_of(raw: dict[str, Any]) -> type[Case]:
    """The case model of ``raw``'s kind; CaseError for a missing or unknown kind, or a
    section of another kind."""
    from . import kinds

    if "kind" not in raw:
        raise CaseError("missing key 'kind'")
    known = kinds.names()
    name = raw["kind"]
    if not isinstance(name, str) or name not in known:
        choices = ", ".join(repr(k) for k in known)
        raise CaseError(f"kind = {name!r}: input should be one of {choices}")
    spec = kinds.get(name)
    others = {s for k in known for s in kinds.get(k).sections} - set(spec.sections)
    for section in raw:
        if section in others and section not in Case.model_fields:
            raise CaseError(
                f"[{section}] is not used by a case of kind '{name}'"
                f" (it uses: {', '.join(sorted(spec.sections)) or 'no sections of its own'})"
            )
    return case_model(name)


def validate(raw: dict[str, Any]) -> Case:
    """Validate a raw case table; raise :class:`CaseError` with one readable line."""
    model = _model_of(raw)
    try:
        case = model.model_validate(raw)
    except ValidationError as err:
        raise CaseError(_format_validation_error(err, raw)) from None
    return case  # every float is finite: allow_inf_nan=False on the sections


def load_case(source: str | Path, overrides: list[str] | tuple[str, ...] = ()) -> Case:
    """Load a built-in case name or a TOML file, apply ``--set`` overrides, validate."""
    raw = _read_source(source)
    if not isinstance(raw, dict):
        raise CaseError(f"case '{source}' must be a TOML table")
    raw = apply_overrides(raw, overrides)
    return validate(raw)


def to_toml(case: Case) -> str:
    """The resolved case as TOML text (every value explicit), loadable by :func:`load_case`."""
    data = case.model_dump(mode="json")  # the common tables, then the kind's
    lines: list[str] = []
    tables: list[tuple[str, dict]] = []
    for key, value in data.items():
        if isinstance(value, dict):
            tables.append((key, value))
        else:
            lines.append(f"{key} = {_toml_value(value)}")
    for name, table in tables:
        lines.append("")
        lines.append(f"[{name}]")
        for key, value in table.items():
            lines.append(f"{key} = {_toml_value(value)}")
    return "\n".join(lines) + "\n"


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        return repr(value)
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise TypeError(f"cannot write {value!r} as TOML")
