"""Case files: built-in cases, --set overrides, TOML round trip, one-line errors."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pydantic import ValidationError

from isphflume import config
from isphflume.config import Case, CaseError, apply_overrides, load_case, to_toml, validate

SOLITARY = {"name": "solitary", "kind": "solitary", "flume": {"depth": 0.2}, "wave": {}}


def all_floats(case: Case) -> list[tuple[str, float]]:
    """Every float of the case, list entries included, as (key, value)."""
    out = []
    for section, table in case.model_dump().items():
        if isinstance(table, dict):
            for k, v in table.items():
                values = v if isinstance(v, list) else [v]
                out += [(f"{section}.{k}", x) for x in values if isinstance(x, float)]
    return out


# ----------------------------------------------------------------------------- loading


def test_builtin_cases_include_the_basics():
    assert {"hydrostatic", "dambreak"} <= set(config.builtin_cases())


@pytest.mark.parametrize("name", config.builtin_cases())
def test_builtin_case_loads(name):
    case = load_case(name)
    assert isinstance(case, Case)
    assert case.name == name
    assert case.h == pytest.approx(case.resolution.h_over_dx * case.resolution.dx)


def test_solitary_raw_dict_validates():
    case = validate(SOLITARY)
    assert case.kind == "solitary" and case.flume.depth == 0.2


def test_case_is_frozen():
    case = load_case("hydrostatic")
    with pytest.raises(ValidationError, match="frozen"):
        case.time.end = 3.0


# ----------------------------------------------------------------------------- overrides


@pytest.mark.parametrize(
    "item,key,expected",
    [
        ("time.end=5", ("time", "end"), 5),
        ("time.end=2.5", ("time", "end"), 2.5),
        ("time.end = 1e-1", ("time", "end"), 0.1),
        ("output.vtk=false", ("output", "vtk"), False),
        ("output.figures=true", ("output", "figures"), True),
        ("solver.ppe=cg", ("solver", "ppe"), "cg"),
        ('solver.ppe="cg"', ("solver", "ppe"), "cg"),
        ("name=my-run", ("name",), "my-run"),
        ("resolution.dummy_layers=4", ("resolution", "dummy_layers"), 4),
    ],
)
def test_override_value_types(item, key, expected):
    raw = apply_overrides({"time": {"end": 1.0}}, [item])
    node = raw
    for part in key:
        node = node[part]
    assert node == expected and type(node) is type(expected)


def test_overrides_reach_the_case_with_schema_types():
    case = load_case(
        "hydrostatic",
        ["time.end=5", "resolution.dummy_layers=4", "output.vtk=false", "solver.ppe=cg"],
    )
    assert case.time.end == 5.0 and isinstance(case.time.end, float)
    assert case.resolution.dummy_layers == 4 and isinstance(case.resolution.dummy_layers, int)
    assert case.output.vtk is False
    assert case.solver.ppe == "cg"


def test_overrides_do_not_mutate_input_and_apply_in_order():
    raw = {"time": {"end": 1.0}}
    out = apply_overrides(raw, ["time.end=2", "time.end=3", "sph.shifting=0.5"])
    assert raw == {"time": {"end": 1.0}}
    assert out == {"time": {"end": 3}, "sph": {"shifting": 0.5}}


# ----------------------------------------------------------------------------- round trip


@pytest.mark.parametrize("name", config.builtin_cases())
def test_to_toml_round_trips(name, tmp_path: Path):
    case = load_case(name, ["time.end=0.3", "solver.ppe=cg", "sph.shifting=0.25"])
    path = tmp_path / "case.toml"
    path.write_text(to_toml(case))
    assert load_case(path) == case
    assert to_toml(load_case(path)) == to_toml(case)


def test_to_toml_round_trips_solitary(tmp_path: Path):
    case = validate(apply_overrides(SOLITARY, ["wave.epsilon=0.4", 'name="a \\"quoted\\" name"']))
    path = tmp_path / "case.toml"
    path.write_text(to_toml(case))
    back = load_case(path)
    assert back == case and back.name == 'a "quoted" name'


# ----------------------------------------------------------------------------- errors


BAD_OVERRIDES = {
    "unknown key": ("hydrostatic", ["tank.bogus=1"], "tank.bogus"),
    "unknown section": ("hydrostatic", ["nonsense.x=1"], "nonsense"),
    "wrong type": ("hydrostatic", ["time.end=soon"], "time.end"),
    "wrong literal": ("hydrostatic", ["solver.ppe=minres"], "solver.ppe"),
    "int with fraction": ("hydrostatic", ["resolution.dummy_layers=2.5"], "dummy_layers"),
    "negative depth": ("hydrostatic", ["tank.water_depth=-1"], "tank.water_depth"),
    "dx not below depth": ("hydrostatic", ["resolution.dx=0.4"], "resolution.dx"),
    "dx above depth": ("dambreak", ["resolution.dx=2"], "resolution.dx"),
    "zero end time": ("hydrostatic", ["time.end=0"], "time.end"),
    "infinite end time": ("hydrostatic", ["time.end=inf"], "time.end"),
    "value as table": ("hydrostatic", ["time.end.x=1"], "end"),
    "no equals": ("hydrostatic", ["time.end"], "key=value"),
    "empty key part": ("hydrostatic", ["time..end=1"], "time..end"),
    "unused section": ("hydrostatic", ["wave.epsilon=0.3"], "[wave]"),
    "depth off the lattice": ("hydrostatic", ["tank.water_depth=0.405"], "tank.water_depth"),
    "column off the lattice": (
        "dambreak",
        ["resolution.dx=0.04"],
        "dambreak.column_width = 0.5 m is not a whole number of resolution.dx = 0.04 m",
    ),
    "flume depth off the lattice": (
        "solitary",
        ["flume.depth=0.3", "resolution.dx=0.008"],
        "e.g. dx = 0.00789474",
    ),
}


@pytest.mark.parametrize("source,overrides,needle", BAD_OVERRIDES.values(), ids=BAD_OVERRIDES)
def test_bad_override_is_one_line_case_error(source, overrides, needle):
    with pytest.raises(CaseError) as info:
        load_case(source, overrides)
    message = str(info.value)
    assert needle in message
    assert "\n" not in message


@pytest.mark.parametrize(
    "overrides,needle",
    [
        (["flume.depth=-0.2"], "flume.depth"),
        (["resolution.dx=0.2"], "resolution.dx"),  # dx = depth
        (["resolution.dx=0.1"], "resolution.dx"),  # 2 particles over the depth
        (["wave.epsilon=0.9"], "wave.epsilon"),
        (["tank.length=1"], "[tank]"),
    ],
)
def test_bad_solitary_raw_dict(overrides, needle):
    with pytest.raises(CaseError) as info:
        validate(apply_overrides(SOLITARY, overrides))
    assert needle in str(info.value) and "\n" not in str(info.value)


def test_missing_kind():
    with pytest.raises(CaseError, match="missing key 'kind'"):
        validate({"name": "x"})


def test_missing_file(tmp_path: Path):
    with pytest.raises(CaseError, match="not found"):
        load_case(tmp_path / "nope.toml")


def test_unknown_name_lists_builtins():
    with pytest.raises(CaseError, match="hydrostatic"):
        load_case("no-such-case")


def test_malformed_toml(tmp_path: Path):
    path = tmp_path / "bad.toml"
    path.write_text('kind = "hydrostatic"\n[tank\n')
    with pytest.raises(CaseError, match="not valid TOML") as info:
        load_case(path)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize(
    "source,override,key",
    [
        ("hydrostatic", "tank.length=inf", "tank.length"),
        ("hydrostatic", "tank.height=1e400", "tank.height"),  # TOML reads 1e400 as inf
        ("dambreak", "dambreak.column_width=nan", "dambreak.column_width"),
        ("hydrostatic", "solver.rtol=-inf", "solver.rtol"),
        ("hydrostatic", "sph.shifting=nan", "sph.shifting"),
    ],
)
def test_infinite_geometry_rejected(source, override, key):
    with pytest.raises(CaseError) as info:
        load_case(source, [override])
    message = str(info.value)
    assert message.startswith(f"{key} = ") and "finite" in message and "\n" not in message


@pytest.mark.parametrize(
    "override", ["flume.depth=inf", "wave.epsilon=nan", "flume.length_factor=1e400"]
)
def test_infinite_solitary_values_rejected(override):
    key = override.partition("=")[0]
    with pytest.raises(CaseError, match=f"^{key} = .*finite"):
        validate(apply_overrides(SOLITARY, [override]))


# ----------------------------------------------------------------------------- --set parsing


@pytest.mark.parametrize(
    "value", ['1\nname="x"', "1\n[tank]\nlength = 3", '"a"\nkind = "dambreak"']
)
def test_override_with_a_second_toml_value_is_an_error(value):
    with pytest.raises(CaseError, match="more than one TOML value") as info:
        apply_overrides({}, [f"time.end={value}"])
    assert "\n" not in str(info.value)  # the value is quoted with repr


@pytest.mark.parametrize(
    "text,expected",
    [
        ("[1,\n 2]", [1, 2]),  # one value over two lines is fine
        ("5 # a comment", 5),
        ("cg", "cg"),  # a bare word is a string
    ],
)
def test_parse_value_single_value(text, expected):
    assert config._parse_value(text) == expected


# ----------------------------------------------------------------------------- fuzzing

KEY_PATHS = [
    "name",
    "kind",
    "time",
    "time.end",
    "time.dt_min",
    "time.dt_max",
    "time.cfl",
    "fluid.density",
    "fluid.viscosity",
    "resolution.dx",
    "resolution.h_over_dx",
    "resolution.dummy_layers",
    "solver.ppe",
    "solver.rtol",
    "solver.maxiter",
    "sph.free_surface_threshold",
    "sph.wall_slip",
    "output.vtk",
    "output.snapshot_interval",
    "tank",
    "tank.length",
    "tank.water_depth",
    "dambreak.column_width",
    "dambreak.downstream_depth",
    "flume.depth",
    "wave.epsilon",
    "wave.order",
    "measure.gauges",
    "measure.snapshot_times",
    "measure.profile_time",
]
VALUES = st.one_of(
    st.sampled_from(
        [
            "0",
            "-1",
            "1e400",
            "-1e400",
            "nan",
            "inf",
            "true",
            "[]",
            "{}",
            '""',
            "1979-05-27",
            "0.0001",
            "1e-12",
            "3",
            "cg",
            "amg",
            "solitary",
            "[1, 2]",
            "{ a = 1 }",
            '"',
            "=",
            "",
        ]
    ),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-(10**20), 10**20).map(str),
    st.text(max_size=12),
)
KEYS = st.one_of(
    st.sampled_from(KEY_PATHS),
    st.lists(
        st.sampled_from(["time", "end", "tank", "x", "", "flume", "0"]), min_size=1, max_size=4
    ).map(".".join),
    st.text(max_size=12),
)
ITEMS = st.one_of(
    st.tuples(KEYS, VALUES).map(lambda kv: f"{kv[0]}={kv[1]}"),
    st.text(max_size=20),  # anything at all, with or without '='
)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    source=st.sampled_from(["hydrostatic", "dambreak", "solitary"]),
    overrides=st.lists(ITEMS, max_size=4),
)
def test_fuzzed_overrides_give_case_or_case_error(source, overrides):
    raw = SOLITARY if source == "solitary" else config._read_source(source)
    try:
        case = validate(apply_overrides(raw, overrides))
    except CaseError as err:
        message = str(err)
        assert message
        if not any("\n" in item for item in overrides):
            assert "\n" not in message  # one line (a --set error may quote a multi-line item)
        return
    assert isinstance(case, Case)
    for name, value in all_floats(case):  # every section, list entries included
        assert math.isfinite(value), name
    assert all(type(v) is not bool for _, v in all_floats(case))


@settings(max_examples=200, deadline=None)
@given(
    raw=st.recursive(
        st.one_of(st.none(), st.booleans(), st.integers(), st.floats(), st.text(max_size=8)),
        lambda children: st.one_of(
            st.lists(children, max_size=3),
            st.dictionaries(
                st.sampled_from(["kind", "time", "end", "tank", "name", "x"]), children, max_size=4
            ),
        ),
        max_leaves=12,
    )
)
def test_fuzzed_raw_tables_give_case_or_case_error(raw):
    if not isinstance(raw, dict):
        raw = {"kind": "hydrostatic", "time": raw}
    try:
        validate(raw)
    except CaseError:
        pass


@pytest.mark.parametrize(
    "override",
    ["time.end=true", "fluid.density=false", "resolution.dummy_layers=true", "solver.maxiter=true"],
)
def test_bool_is_not_a_number(override):
    key = override.partition("=")[0]
    with pytest.raises(CaseError, match=f"^{key} = (True|False): input should be a valid"):
        load_case("hydrostatic", [override])


def test_number_is_not_a_bool():
    with pytest.raises(CaseError, match="^output.vtk = 1: input should be a valid boolean"):
        load_case("hydrostatic", ["output.vtk=1"])


def test_int_is_accepted_for_a_float():
    case = load_case("hydrostatic", ["time.end=5", "fluid.density=998"])
    assert case.time.end == 5.0 and type(case.time.end) is float
    assert case.fluid.density == 998.0 and type(case.fluid.density) is float


@pytest.mark.parametrize("value", ["2.0", "4.0"])
def test_float_is_not_accepted_for_an_int(value, tmp_path: Path):
    with pytest.raises(CaseError) as info:
        load_case("hydrostatic", [f"resolution.dummy_layers={value}"])
    assert str(info.value) == f"resolution.dummy_layers = {value}: input should be a valid integer"
    path = tmp_path / "case.toml"  # the same from a case file
    path.write_text(f'kind = "hydrostatic"\n[resolution]\ndummy_layers = {value}\n')
    with pytest.raises(CaseError, match="resolution.dummy_layers = .*valid integer"):
        load_case(path)


def test_numeric_string_is_not_a_number():
    with pytest.raises(CaseError, match="^time.end = '5': input should be a valid number"):
        load_case("hydrostatic", ['time.end="5"'])


# ----------------------------------------------------------------------------- [measure]


def test_measure_defaults():
    m = validate(SOLITARY).measure
    assert m.gauges == [2.0, 4.0, 6.0, 8.0]
    assert m.snapshot_times == [1.0, 3.0, 5.0]
    assert m.profile_stations == [2.0, 3.0]
    assert m.profile_time == 1.5 and m.reflection_cutoff is True


def test_measure_ints_become_floats():
    m = validate(apply_overrides(SOLITARY, ["measure.gauges=[1, 2.5, 3]"])).measure
    assert m.gauges == [1.0, 2.5, 3.0] and all(type(g) is float for g in m.gauges)


BAD_MEASURE = {
    "not sorted": (["measure.gauges=[4, 2]"], "measure.gauges = [4, 2]: entries must be strictly"),
    "repeated": (["measure.profile_stations=[2, 2]"], "measure.profile_stations = [2, 2]: entries"),
    "negative gauge": (
        ["measure.gauges=[-1, 2]"],
        "measure.gauges = [-1, 2]: every entry must be >= 0",
    ),
    "zero time": (
        ["measure.snapshot_times=[0, 1]"],
        "measure.snapshot_times = [0, 1]: every entry must be > 0",
    ),
    "infinite entry": (
        ["measure.gauges=[1, inf]"],
        "measure.gauges.1 = inf: input should be a finite",
    ),
    "nan entry": (
        ["measure.snapshot_times=[nan]"],
        "measure.snapshot_times.0 = nan: input should be a finite",
    ),
    "bool entry": (
        ["measure.gauges=[true]"],
        "measure.gauges.0 = True: input should be a valid number",
    ),
    "scalar": (["measure.gauges=2"], "measure.gauges = 2: input should be a valid list"),
    "profile time": (
        ["measure.profile_time=0"],
        "measure.profile_time = 0: input should be greater",
    ),
    "cutoff": (
        ["measure.reflection_cutoff=1"],
        "measure.reflection_cutoff = 1: input should be a valid boolean",
    ),
    "unknown": (["measure.probes=[1]"], "unknown key 'measure.probes'"),
    # the channel is flume.length_factor * flume.depth = 50 * 0.2 = 10 m long
    "gauge past the far wall": (
        ["measure.gauges=[2, 10]"],
        "measure.gauges = [2.0, 10.0]: every entry must lie inside the channel,"
        " < flume.length_factor * flume.depth = 10 m",
    ),
    "station past the far wall": (
        ["flume.length_factor=10", "measure.gauges=[1]", "measure.profile_stations=[1, 2.5]"],
        "measure.profile_stations = [1.0, 2.5]: every entry must lie inside the channel,"
        " < flume.length_factor * flume.depth = 2 m",
    ),
    "default gauges past a short channel": (
        ["flume.length_factor=30"],
        "measure.gauges = [2.0, 4.0, 6.0, 8.0]",
    ),
}


@pytest.mark.parametrize("overrides,needle", BAD_MEASURE.values(), ids=BAD_MEASURE)
def test_bad_measure(overrides, needle):
    with pytest.raises(CaseError) as info:
        validate(apply_overrides(SOLITARY, overrides))
    assert str(info.value).startswith(needle) and "\n" not in str(info.value)


def test_measure_inside_the_channel_is_fine():
    case = validate(apply_overrides(SOLITARY, ["measure.gauges=[0, 9.99]", "measure.gauges=[]"]))
    assert case.measure.gauges == []
    case = validate(apply_overrides(SOLITARY, ["measure.profile_stations=[0, 9.99]"]))
    assert case.measure.profile_stations == [0.0, 9.99]


@pytest.mark.parametrize("source", ["hydrostatic", "dambreak"])
def test_measure_is_only_for_solitary(source):
    with pytest.raises(CaseError, match=r"^\[measure\] is not used by a case of kind"):
        load_case(source, ["measure.profile_time=2"])


def test_to_toml_round_trips_solitary_measure(tmp_path: Path):
    raw = {
        "name": "solitary-measure",
        "kind": "solitary",
        "flume": {"depth": 0.5, "length_factor": 40.0},
        "wave": {"epsilon": 0.2, "order": 1},
        "measure": {
            "gauges": [0, 1.5, 7.25, 19.5],
            "snapshot_times": [0.5, 2],
            "profile_stations": [],
            "profile_time": 3,
            "reflection_cutoff": False,
        },
    }
    case = validate(raw)
    text = to_toml(case)
    assert "[measure]" in text and "gauges = [0.0, 1.5, 7.25, 19.5]" in text
    assert "profile_stations = []" in text and "reflection_cutoff = false" in text
    path = tmp_path / "case.toml"
    path.write_text(text)
    back = load_case(path)
    assert back == case and back.measure.snapshot_times == [0.5, 2.0]
    assert to_toml(back) == text


@pytest.mark.parametrize("name", config.builtin_cases())
def test_to_toml_writes_measure_only_for_kinds_with_it(name):
    case = load_case(name)  # solitary and runup (the solitary's flume on a beach)
    assert ("[measure]" in to_toml(case)) == ("measure" in case.spec.sections)
    assert ("[measure]" in to_toml(case)) == (case.kind in ("solitary", "runup"))
    assert "[measure]" in to_toml(validate(SOLITARY))
