"""The benchmarks run (they time; this only checks that they run and print their rows)."""

import importlib.util
import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _step_cost():
    spec = importlib.util.spec_from_file_location("step_cost", ROOT / "benchmarks" / "step_cost.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize(
    "argv",
    [
        ["--sizes", "600", "--steps", "1", "--warm", "1"],
        ["--case", "solitary", "--set", "resolution.dx=0.05", "--end", "0.02"],
        ["--sizes", "600", "--steps", "1", "--kernels"],
    ],
)
def test_step_cost_prints_its_table(argv, capsys, tmp_path, one_numba_thread):
    rows = tmp_path / "rows.json"
    _step_cost().main([*argv, "--json", str(rows)])
    out = capsys.readouterr().out
    assert "B/p" in out and "cpu" in out
    (row,) = json.loads(rows.read_text())
    assert row["steps"] >= 1 and "error" not in row
    assert row["cpu_us_per_particle_step"] > 0 and row["bytes_per_particle"] >= 0
    if "--kernels" in argv:
        assert "fused.predict_sums" in out and "Flume.solve" in out
