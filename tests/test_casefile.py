"""isphflume new KIND and isphflume schema: case files a user can write, for every
registered kind (a kind registered here included)."""

from __future__ import annotations

import json
import math
import tomllib

import pytest
from pydantic import Field
from typer.testing import CliRunner

from isphflume import config, kinds
from isphflume.casefile import (
    case_schema,
    commented_case,
    kind_sections,
    kinds_markdown,
    reference_markdown,
    section_models,
)
from isphflume.cli import app
from isphflume.kinds.base import Kind

KINDS = tuple(kinds.names())


@pytest.mark.parametrize("kind", KINDS)
def test_new_loads_back_to_the_same_case(kind, tmp_path):
    result = CliRunner().invoke(app, ["new", kind])
    assert result.exit_code == 0, result.output
    path = tmp_path / "my_case.toml"
    path.write_text(result.stdout)
    assert config.load_case(str(path)) == config.load_case(kind)
    # and it runs the --check path (relations between keys hold)
    check = CliRunner().invoke(app, ["run", str(path), "--check"])
    assert check.exit_code == 0, check.output


@pytest.mark.parametrize("kind", KINDS)
def test_new_explains_every_key(kind):
    text = commented_case(kind)
    lines = text.splitlines()
    for name, model in section_models(kind).items():
        start = lines.index(f"[{name}]")
        body = lines[start + 1 :]
        for key in model.model_fields:
            at = next(i for i, line in enumerate(body) if line.lstrip("# ").startswith(f"{key} = "))
            assert body[at - 1].startswith("#"), f"{name}.{key} has no comment"
    assert "(number, > 0; default 0.02)" in text  # resolution.dx: type, range, default
    assert 'one of "cg", "bicgstab"' in text
    # sections the kind does not use are not written (they would be an error)
    for other in {s for k in KINDS for s in kind_sections(k)} - set(kind_sections(kind)):
        assert f"[{other}]" not in text


def test_keys_the_scheme_fills_in_follow_a_changed_scheme(tmp_path):
    text = commented_case("dambreak")  # sph.scheme = "consistent"
    assert "# repulsion_cap = 0.0   (from sph.scheme" in text
    assert "# force = 0.25   (from sph.scheme" in text
    path = tmp_path / "paper.toml"
    path.write_text(text.replace('scheme = "consistent"', 'scheme = "paper"'))
    case = config.load_case(str(path))
    assert case.sph.repulsion_cap == 0.0 and case.sph.dummy_pressure == "copy"
    # the other sections' keys a scheme fills in follow it too (config.SCHEME_SECTIONS)
    assert case.time.force == 0.1 and case.solver.first_guess == "last"
    eq15 = tmp_path / "eq15.toml"
    eq15.write_text(text.replace('scheme = "consistent"', 'scheme = "eq15"'))
    case = config.load_case(str(eq15))
    assert case.sph.repulsion_cap == 2.0 and case.sph.splash == "free"
    assert case.time.force == 0.1 and case.solver.first_guess == "last"
    assert case.solver.amg_rebuild_iterations == 12
    assert config.load_case(str(path)).solver.amg_rebuild_iterations == 12  # paper's too
    assert case.solver.smoother_blocks == "rows"  # their smoother as at their stops
    assert config.load_case(str(path)).solver.smoother_blocks == "rows"  # paper's too
    own = tmp_path / "consistent.toml"
    own.write_text(text)
    case = config.load_case(str(own))
    assert case.time.force == 0.25 and case.solver.first_guess == "extrapolated"
    assert case.solver.amg_rebuild_iterations == 4 and case.sph.splash == "walls"
    assert case.solver.smoother_blocks == "rows"  # tiles are an option (settings.Solver)


def test_new_refuses_an_unknown_kind_in_one_line():
    result = CliRunner().invoke(app, ["new", "tsunami"])
    assert result.exit_code == 2
    assert result.stderr.strip().count("\n") == 0
    assert result.stderr.startswith("error: unknown kind 'tsunami'")


# ----------------------------------------------------------------------------- the schema
# jsonschema is not a dependency: a checker for the part of JSON Schema the schema uses
# (type, enum, const, bounds, properties, additionalProperties, required, items, $ref, and
# oneOf with its discriminator: the branch that the value's kind names)

_TYPES = {
    "number": lambda v: isinstance(v, int | float) and not isinstance(v, bool),
    "integer": lambda v: isinstance(v, int) and not isinstance(v, bool),
    "boolean": lambda v: isinstance(v, bool),
    "string": lambda v: isinstance(v, str),
    "array": lambda v: isinstance(v, list),
    "object": lambda v: isinstance(v, dict),
}


def _errors(value, node, root, path="") -> list[str]:
    if "$ref" in node:
        node = root["$defs"][node["$ref"].rsplit("/", 1)[-1]]
    out = []
    if "oneOf" in node:
        mapping = node.get("discriminator", {}).get("mapping", {})
        tag = (
            value.get(node.get("discriminator", {}).get("propertyName"))
            if isinstance(value, dict)
            else None
        )
        if tag in mapping:
            out += _errors(value, {"$ref": mapping[tag]}, root, path)
        else:
            matching = [b for b in node["oneOf"] if not _errors(value, b, root, path)]
            if len(matching) != 1:
                out.append(f"{path}: {len(matching)} branches of oneOf match, not 1")
    if "const" in node and value != node["const"]:
        out.append(f"{path}: {value!r} is not {node['const']!r}")
    kind = node.get("type")
    if kind and not _TYPES[kind](value):
        return [f"{path}: {value!r} is not {kind}"]
    if "enum" in node and value not in node["enum"]:
        out.append(f"{path}: {value!r} not in {node['enum']}")
    bounds = {
        "minimum": lambda v, b: v >= b,
        "exclusiveMinimum": lambda v, b: v > b,
        "maximum": lambda v, b: v <= b,
        "exclusiveMaximum": lambda v, b: v < b,
    }
    for key, ok in bounds.items():
        if key in node and not ok(value, node[key]):
            out.append(f"{path}: {value!r} breaks {key} {node[key]}")
    if kind == "object":
        props = node.get("properties", {})
        for key in node.get("required", []):
            if key not in value:
                out.append(f"{path}.{key}: missing")
        for key, item in value.items():
            if key in props:
                out += _errors(item, props[key], root, f"{path}.{key}")
            elif node.get("additionalProperties") is False:
                out.append(f"{path}.{key}: not allowed")
    if kind == "array" and "items" in node:
        for i, item in enumerate(value):
            out += _errors(item, node["items"], root, f"{path}[{i}]")
    return out


@pytest.fixture(scope="module")
def schema() -> dict:
    result = CliRunner().invoke(app, ["schema"])
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


@pytest.mark.parametrize("name", config.builtin_cases())
def test_schema_validates_the_built_in_cases(schema, name):
    from importlib import resources

    raw = tomllib.loads((resources.files("isphflume") / "cases" / f"{name}.toml").read_text())
    assert _errors(raw, schema, schema) == []
    resolved = tomllib.loads(config.to_toml(config.load_case(name)))  # every key explicit
    assert _errors(resolved, schema, schema) == []


@pytest.mark.parametrize(
    "change, message",
    [
        ({"time": {"end": -1.0}}, "exclusiveMinimum"),
        ({"resolution": {"dummy_layers": 2.5}}, "is not integer"),
        ({"flume": {"bogus": 1}}, "not allowed"),
        ({"kind": "tsunami"}, "not in"),
        ({"tank": {"length": 1.0}}, "not allowed"),  # a table of another kind
        ({"sph": {"scheme": "magic"}}, "not in"),
    ],
)
def test_schema_refuses_what_the_case_loader_refuses(schema, change, message):
    raw = tomllib.loads(config.to_toml(config.load_case("solitary")))
    for key, value in change.items():
        if isinstance(value, dict):
            raw[key] = {**raw.get(key, {}), **value}
        else:
            raw[key] = value
    errors = _errors(raw, schema, schema)
    assert any(message in e for e in errors), errors
    with pytest.raises(config.CaseError):
        config.validate(raw)


def test_schema_defaults_are_the_loaders_defaults(schema):
    for model in section_models().values():
        sub = schema["$defs"][model.__name__]
        built = model()
        for key, prop in sub["properties"].items():
            default = getattr(built, key)
            if isinstance(default, float) and math.isfinite(default):
                assert prop["default"] == pytest.approx(default)
            else:
                assert prop["default"] == default
            assert prop.get("description"), f"{model.__name__}.{key} has no description"
    assert case_schema()["$schema"].endswith("2020-12/schema")


@pytest.mark.parametrize("kind", KINDS)
def test_a_kinds_own_schema_is_its_branch_of_the_whole(schema, kind):
    result = CliRunner().invoke(app, ["schema", kind])
    assert result.exit_code == 0, result.output
    own = json.loads(result.stdout)
    assert own["$schema"].endswith("2020-12/schema") and own["properties"]["kind"]["const"] == kind
    branch = schema["$defs"][own["title"].split()[1].capitalize() + "Case"]
    assert own["properties"] == branch["properties"]
    resolved = tomllib.loads(config.to_toml(commented_case_loaded(kind)))
    assert _errors(resolved, own, own) == [] and _errors(resolved, schema, schema) == []
    # the same case under the name of a kind without one of its tables is refused
    others = [k for k in KINDS if not set(kind_sections(kind)) <= set(kind_sections(k))]
    if others:
        wrong = {**resolved, "kind": others[0]}
        assert _errors(wrong, own, own) and _errors(wrong, schema, schema)


def commented_case_loaded(kind: str) -> config.Case:
    return config.validate(tomllib.loads(commented_case(kind)))


def test_schema_of_an_unknown_kind_is_one_line():
    result = CliRunner().invoke(app, ["schema", "tsunami"])
    assert result.exit_code == 2 and result.stderr.startswith("error: unknown kind 'tsunami'")


# ----------------------------------------------------------------------------- a new kind


class Basin(config.Section):
    """A still basin of the test's kind."""

    width: float = Field(0.4, gt=0, description="basin width, m")
    depth: float = Field(0.2, gt=0, description="water depth, m")


class BasinKind(Kind):
    name = "basin_test"
    description = "a kind registered by the case-file test"
    sections = {"basin": Basin}

    def particles(self, case):
        from isphflume.geometry import hydrostatic_tank

        b, r = case.basin, case.resolution
        return hydrostatic_tank(b.width, 2 * b.depth, b.depth, r.dx, r.dummy_layers)

    def domain(self, case):
        return 0.0, case.basin.width, 0.0, 1.0


@pytest.fixture
def basin():
    kinds.register(BasinKind())
    yield
    kinds.unregister("basin_test")


def test_a_registered_kind_gets_its_template_schema_and_reference(basin, tmp_path):
    result = CliRunner().invoke(app, ["new", "basin_test"])
    assert result.exit_code == 0, result.output
    assert "# A still basin of the test's kind.\n[basin]" in result.stdout
    assert "# basin width, m (number, > 0; default 0.4)\nwidth = 0.4" in result.stdout
    path = tmp_path / "basin.toml"
    path.write_text(result.stdout)
    assert config.load_case(str(path)).basin.depth == 0.2
    whole = case_schema()
    assert whole["discriminator"]["mapping"]["basin_test"] == "#/$defs/BasinTestCase"
    raw = tomllib.loads(result.stdout)
    assert _errors(raw, whole, whole) == []
    assert "## `[basin]`" in reference_markdown() and "Used by: basin_test." in reference_markdown()
    assert "| `basin_test` | a kind registered by the case-file test | `[basin]` |" in (
        kinds_markdown()
    )
