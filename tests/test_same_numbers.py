"""validation/same_numbers.py: two run folders compared, a new setting (``--new
table.key``) left out of case.toml's comparison only where BEFORE lacks it."""

import importlib.util
import json
from pathlib import Path

_path = Path(__file__).resolve().parents[1] / "validation" / "same_numbers.py"
_spec = importlib.util.spec_from_file_location("same_numbers", _path)
sn = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(sn)

CASE = '[sph]\nscheme = "consistent"\nshifting = 0.5\n\n[time]\nend = 1.0\n'


def _folder(root: Path, name: str, case: str, summary: dict) -> Path:
    folder = root / name
    folder.mkdir()
    (folder / "case.toml").write_text(case)
    (folder / "summary.json").write_text(json.dumps(summary))
    return folder


def test_a_new_setting_is_left_out_only_where_it_is_new(tmp_path):
    summary = {"steps": 10, "measured": {"celerity": 1.59}, "wall_seconds": 3.0}
    before = _folder(tmp_path, "before", CASE, summary)
    with_key = CASE.replace("shifting = 0.5\n", 'shifting = 0.5\nsplash = "walls"\n')
    after = _folder(tmp_path, "after", with_key, {**summary, "wall_seconds": 9.0})
    assert sn.compare(before, after, {"sph.splash"}) == []
    assert sn.compare(before, after) == ["case.toml: differs"]
    # said to be new, but BEFORE has it
    got = sn.compare(after, after, {"sph.splash"})
    assert "case.toml: sph.splash said to be new, but BEFORE has it" in got
    # a key of the same name in another table is not left out
    other = CASE.replace("end = 1.0\n", 'end = 1.0\nsplash = "walls"\n')
    assert sn.compare(before, _folder(tmp_path, "other", other, summary), {"sph.splash"})


def test_a_changed_number_is_a_difference(tmp_path):
    before = _folder(tmp_path, "before", CASE, {"measured": {"celerity": 1.59}})
    after = _folder(tmp_path, "after", CASE, {"measured": {"celerity": 1.5900001}})
    assert sn.compare(before, after) == ["summary.measured.celerity: 1.59 != 1.5900001"]
