"""Case files a person can write: a commented template per kind, and the JSON Schema.

    isphflume new solitary > my_case.toml      # every key: value, default, unit, range, meaning
    isphflume schema > isphflume-case.schema.json
    isphflume schema solitary > solitary.schema.json

Everything here is read from the settings models, so a kind registered in
:mod:`isphflume.kinds` gets its template, its schema and its part of the reference with no
code here: the common tables are :class:`~isphflume.config.Case`'s, a kind's are its
:attr:`~isphflume.kinds.base.Kind.sections` (each explained by its model's docstring and
its fields' descriptions), and the case of a kind is :func:`~isphflume.config.case_model`.

:func:`commented_case` writes the built-in case of a kind (or the kind's defaults for a
kind without one) as TOML with a comment above every key: what it means and its unit, its
default, its allowed range or choices.  Loading that text gives the same
:class:`~isphflume.config.Case`.  In ``[sph]`` the keys that ``sph.scheme`` fills in are
written commented out (``# key = value``), so changing the scheme changes them too;
uncomment one to fix it.

:func:`case_schema` is the JSON Schema of a case file (draft 2020-12), with the same
descriptions: of one kind's case, or of any case, one branch per kind (``oneOf`` with a
``discriminator`` on ``kind``: each branch holds ``kind`` to its name).  Editors (VS Code
with Even Better TOML / taplo, or any JSON-Schema aware TOML plugin) complete and check
case files from it.  Relations between keys (dx divides the depth, ...) are checked by
``isphflume run CASE --check``.  :func:`reference_markdown` and :func:`kinds_markdown`
are the documentation site's case-file reference and its table of kinds.
"""

from __future__ import annotations

import inspect
import typing
from typing import Any

from pydantic import BaseModel, ValidationError

from isphflume import kinds
from isphflume.config import (
    Case,
    CaseError,
    _toml_value,
    builtin_cases,
    case_model,
    load_case,
)
from isphflume.settings import SCHEME_SECTIONS
from isphflume.settings_sph import SCHEMES

__all__ = [
    "COMMON_SECTIONS",
    "SECTION_HELP",
    "case_schema",
    "commented_case",
    "field_help",
    "kind_sections",
    "kinds_markdown",
    "reference_markdown",
    "section_help",
    "section_models",
]

#: the tables every case has (:class:`~isphflume.config.Case`'s), in order
COMMON_SECTIONS: tuple[str, ...] = tuple(
    name
    for name, info in Case.model_fields.items()
    if isinstance(info.annotation, type) and issubclass(info.annotation, BaseModel)
)

#: one line per common table of a case file (a kind's tables: their models' docstrings)
SECTION_HELP = {
    "fluid": "The fluid (SI units).",
    "resolution": "The particle lattice and the kernel.",
    "time": "End time and the adaptive time step (eq. 20): dt = min of the three limits.",
    "solver": "The pressure Poisson equation's linear solver (scipy / pyamg).",
    "sph": "The SPH scheme: a preset (scheme) and the options it fills in.",
    "output": "What the run writes, and how often (simulated seconds).",
}

#: meanings of the common keys whose model field has no description
_EXTRA_HELP = {
    ("", "name"): "a name for the run (its default folder is runs/<name>-<date>-<time>)",
    ("", "kind"): "what is simulated",
    ("solver", "ppe"): "Krylov method of the PPE: cg (refused unless the matrix is symmetric),"
    " bicgstab or gmres (restarted, one V-cycle an iteration to bicgstab's two)",
    ("solver", "preconditioner"): "preconditioner of the PPE: jacobi or amg (pyamg)",
    ("sph", "wall_slip"): "wall boundary condition of the viscous term",
    ("output", "vtk"): "write particles.pvd and its .vtu snapshots (ParaView)",
    ("output", "figures"): "draw figures/*.png at the end of the run",
}

_SCHEMA = "https://json-schema.org/draft/2020-12/schema"
_SCHEMA_ID = "https://isphflume.readthedocs.io/{name}.schema.json"


def _known(kind: str) -> kinds.Kind:
    """The registered kind ``kind``; ValueError naming the known ones otherwise."""
    try:
        return kinds.get(kind)
    except KeyError:
        raise ValueError(f"unknown kind '{kind}' (kinds: {', '.join(kinds.names())})") from None


def kind_sections(kind: str) -> tuple[str, ...]:
    """The tables a case of ``kind`` adds to the common ones, in the kind's order."""
    return tuple(_known(kind).sections)


def section_models(kind: str | None = None) -> dict[str, type[BaseModel]]:
    """The tables of a case of ``kind`` by name, each its settings model: the common ones,
    then the kind's; ``kind`` None: the common tables and every registered kind's."""
    out: dict[str, type[BaseModel]] = {
        name: Case.model_fields[name].annotation for name in COMMON_SECTIONS
    }
    for name in [kind] if kind is not None else kinds.names():
        for section, model in _known(name).sections.items():
            out.setdefault(section, model)
    return out


def section_help(name: str, model: type[BaseModel]) -> str:
    """One line on table ``name``: :data:`SECTION_HELP`'s for a common table, else the
    first paragraph of its model's docstring ('' for none)."""
    if name in SECTION_HELP:
        return SECTION_HELP[name]
    doc = model.__dict__.get("__doc__") or ""
    return " ".join(inspect.cleandoc(doc).split("\n\n")[0].split())


def _users(name: str) -> list[str]:
    """The kinds whose cases have table ``name``."""
    if name in COMMON_SECTIONS:
        return ["every kind"]
    return [k for k in kinds.names() if name in kinds.get(k).sections]


_BOUNDS = (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<="))


def field_help(section: str, key: str, model: type[BaseModel]) -> dict[str, Any]:
    """What a case key is: ``description``, ``default``, ``type`` (a word), ``range``
    (``"> 0, <= 1"``, or the choices) for key ``key`` of ``model`` (section ``section``,
    ``""`` for the top level)."""
    info = model.model_fields[key]
    description = info.description or _EXTRA_HELP.get((section, key), "")
    annotation = info.annotation
    choices = None
    if (section, key) == ("", "kind"):  # a registered kind's name
        choices = kinds.names()
        kind = "one of " + ", ".join(_toml_value(c) for c in choices)
    elif typing.get_origin(annotation) is typing.Literal:
        choices = list(typing.get_args(annotation))
        kind = "one of " + ", ".join(_toml_value(c) for c in choices)
    elif annotation is bool:
        kind = "true or false"
    elif annotation is int:
        kind = "integer"
    elif annotation is float:
        kind = "number"
    elif typing.get_origin(annotation) is list:
        inner = typing.get_args(annotation)
        nested = inner and typing.get_origin(inner[0]) is list
        kind = "list of lists of numbers" if nested else "list of numbers"
    else:
        kind = "text"
    bounds = []
    for meta in info.metadata:
        for attr, sign in _BOUNDS:
            value = getattr(meta, attr, None)
            if value is not None:
                bounds.append(f"{sign} {value:g}")
    default = None if info.is_required() else info.get_default(call_default_factory=True)
    if isinstance(default, BaseModel):
        default = None
    return {
        "description": description,
        "default": default,
        "type": kind,
        "range": ", ".join(bounds),
        "choices": choices,
    }


def _comment(text: str, width: int = 92) -> list[str]:
    words, lines, line = text.split(), [], "#"
    for word in words:
        if len(line) + 1 + len(word) > width and line != "#":
            lines.append(line)
            line = "#"
        line += " " + word
    if line != "#":
        lines.append(line)
    return lines


def _key_lines(section: str, key: str, model: type[BaseModel], value: Any, off: bool) -> list[str]:
    h = field_help(section, key, model)
    meaning = h["description"] or key
    facts = [h["type"] + (f", {h['range']}" if h["range"] else "")]
    if _by_scheme(section, key):
        per = {n: _preset_value(_preset_of(n, section), key, model) for n in SCHEMES}
        if len({repr(v) for v in per.values()}) > 1:
            facts.append(
                "default by scheme: " + ", ".join(f"{n} {_toml_value(v)}" for n, v in per.items())
            )
        else:
            facts.append(f"default {_toml_value(h['default'])}")
    elif h["default"] is not None:
        facts.append(f"default {_toml_value(h['default'])}")
    lines = _comment(f"{meaning} ({'; '.join(facts)})")
    text = f"{key} = {_toml_value(value)}"
    if off:
        lines.append(f"# {text}   (from sph.scheme; uncomment to fix it)")
    else:
        lines.append(text)
    return lines


def _base_case(kind: str) -> tuple[Case, str]:
    """The case a template of ``kind`` writes out: the built-in case named ``kind`` (or the
    first built-in case of that kind), else the kind's defaults; and a note ('' unless the
    defaults alone are not a case that runs, then why)."""
    names = builtin_cases()
    for name in ([kind] if kind in names else []) + [n for n in names if n != kind]:
        try:
            case = load_case(name)
        except CaseError:
            continue
        if case.kind == kind:
            return case, ""
    model = case_model(kind)
    try:
        return model(kind=kind, name=kind), ""
    except ValidationError as err:
        reason = err.errors()[0]["msg"].removeprefix("Value error, ")
        return model.model_construct(kind=kind, name=kind), reason


def commented_case(kind: str) -> str:
    """A complete, commented case file (TOML) of ``kind``: the built-in case of that kind
    (or the kind's defaults) with every key written out and explained.  ``ValueError`` for
    an unknown kind."""
    _known(kind)
    case, note = _base_case(kind)
    out = [
        f"# isphflume case: {kind}. Every key, with its meaning, unit, range and default;",
        "# SI units (m, s, kg). Run it: isphflume run THIS_FILE.toml (--check: validate only).",
        "# Any key can also be set on the command line: --set section.key=value.",
    ]
    if note:
        out += _comment(f"The defaults alone do not make a case that runs: {note}.")
    out.append("")
    for key in ("name", "kind"):
        out += _key_lines("", key, Case, getattr(case, key), off=False)
    for name, model in section_models(kind).items():
        section = getattr(case, name)
        preset = _preset_of(case.sph.scheme, name)
        out += ["", *_comment(section_help(name, model)), f"[{name}]"]
        for key in model.model_fields:
            value = getattr(section, key)
            filled = _by_scheme(name, key) and _preset_value(preset, key, model) == value
            out += _key_lines(name, key, model, value, off=filled)
    return "\n".join(out) + "\n"


def _by_scheme(section: str, key: str) -> bool:
    """Whether ``sph.scheme`` fills in ``section.key`` when a case leaves it out: every
    [sph] key but the scheme, and the other sections' keys of settings.SCHEME_SECTIONS."""
    if section == "sph":
        return key != "scheme"
    return any(key in fills.get(section, {}) for fills in SCHEME_SECTIONS.values())


def _preset_of(scheme: str, section: str) -> dict[str, Any]:
    """What ``scheme`` fills in of ``section``'s keys."""
    if section == "sph":
        return SCHEMES.get(scheme, {})
    return SCHEME_SECTIONS.get(scheme, {}).get(section, {})


def _preset_value(preset: dict[str, Any], key: str, model: type[BaseModel]) -> Any:
    """The value ``sph.scheme`` gives ``key`` when the case leaves it out."""
    if key in preset:
        return preset[key]
    return model.model_fields[key].get_default(call_default_factory=True)


def _kind_schema(kind: str) -> dict[str, Any]:
    """The JSON Schema of a case of ``kind`` (its ``$defs``: the tables' models), with a
    description on every table and key and ``kind`` held to ``kind``."""
    spec = _known(kind)
    schema = case_model(kind).model_json_schema()
    used = ", ".join(kind_sections(kind)) or "no tables of its own"
    schema["description"] = (
        f"A {kind} case of the isphflume ISPH numerical wave flume (TOML), SI units"
        + (f": {spec.description}" if spec.description else "")
        + f". Its own tables: {used}."
    )
    props = schema["properties"]
    props["name"].setdefault("description", _EXTRA_HELP[("", "name")])
    props["kind"] = {"const": kind, "type": "string", "description": _EXTRA_HELP[("", "kind")]}
    models = {model.__name__: (name, model) for name, model in section_models(kind).items()}
    for def_name, sub in schema.get("$defs", {}).items():
        if def_name not in models:
            continue
        name, model = models[def_name]
        sub["description"] = section_help(name, model)
        for key, prop in sub.get("properties", {}).items():
            if "description" not in prop and key in model.model_fields:
                text = field_help(name, key, model)["description"]
                if text:
                    prop["description"] = text
    return schema


def case_schema(kind: str | None = None) -> dict[str, Any]:
    """The JSON Schema (draft 2020-12) of a case file of ``kind``, or (``kind`` None) of any
    case: one branch per registered kind under ``oneOf``, chosen by ``kind``
    (``discriminator``), the tables' models shared in ``$defs``.  A description on every
    key; ``ValueError`` for an unknown kind (or two kinds whose different tables' models
    share a name)."""
    if kind is not None:
        schema = _kind_schema(kind)
        return {
            "$schema": _SCHEMA,
            "$id": _SCHEMA_ID.format(name=f"case-{kind}"),
            **schema,
            "title": f"isphflume {kind} case file",
        }
    defs: dict[str, Any] = {}
    mapping: dict[str, str] = {}
    for name in kinds.names():
        sub = _kind_schema(name)
        for def_name, model in sub.pop("$defs", {}).items():
            if defs.setdefault(def_name, model) != model:
                raise ValueError(f"two case kinds have different tables named {def_name}")
        title = sub["title"]
        if title in defs:
            raise ValueError(f"the case model {title} of kind '{name}' clashes with a table")
        defs[title] = sub
        mapping[name] = f"#/$defs/{title}"
    tables = "; ".join(f"{k}: {', '.join(kind_sections(k)) or '-'}" for k in kinds.names())
    return {
        "$schema": _SCHEMA,
        "$id": _SCHEMA_ID.format(name="case"),
        "title": "isphflume case file",
        "description": "A case of the isphflume ISPH numerical wave flume (TOML). SI units."
        " Its kind chooses the branch and the tables it adds to the common ones: " + tables,
        "type": "object",
        "required": ["kind"],
        "properties": {
            "kind": {
                "enum": list(mapping),
                "type": "string",
                "description": _EXTRA_HELP[("", "kind")],
            }
        },
        "oneOf": [{"$ref": ref} for ref in mapping.values()],
        "discriminator": {"propertyName": "kind", "mapping": mapping},
        "$defs": defs,
    }


# ----------------------------------------------------------------------------- documentation


def _cell(value: Any) -> str:
    return "-" if value is None else _toml_value(value)


def reference_markdown() -> str:
    """The case-file reference (Markdown): the top-level keys, then every table, common
    and of each registered kind, with which kinds use it, and every key's type and range,
    default and meaning."""
    out = ["## Top level", "", "| key | type | default | meaning |", "|---|---|---|---|"]
    for key in ("name", "kind"):
        h = field_help("", key, Case)
        default = "required" if h["default"] is None else f"`{h['default']!r}`"
        out.append(f"| `{key}` | {h['type']} | {default} | {h['description']} |")
    for name, model in section_models().items():
        users = ", ".join(_users(name))
        out += ["", f"## `[{name}]`", "", f"{section_help(name, model)} Used by: {users}.", ""]
        out += ["| key | type, range | default | meaning |", "|---|---|---|---|"]
        for key in model.model_fields:
            h = field_help(name, key, model)
            kind = h["type"] + (f", {h['range']}" if h["range"] else "")
            desc = h["description"].replace("|", "\\|")
            out.append(f"| `{name}.{key}` | {kind} | `{_cell(h['default'])}` | {desc} |")
    return "\n".join(out)


def kinds_markdown() -> str:
    """The registered kinds as a Markdown table: what each is and the tables it adds."""
    common = ", ".join(f"`[{s}]`" for s in COMMON_SECTIONS)
    out = ["| kind | what it is | tables |", "|---|---|---|", f"| every kind | | {common} |"]
    for name in kinds.names():
        spec = kinds.get(name)
        tables = ", ".join(f"`[{s}]`" for s in spec.sections) or "-"
        out.append(f"| `{name}` | {spec.description} | {tables} |")
    return "\n".join(out)
