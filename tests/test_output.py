"""Output plumbing: atomic JSON/text files, VTK series, run folders, run log."""

from __future__ import annotations

import json
import logging
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import meshio
import numpy as np
import pytest

from isphflume.output.files import read_json, write_json_atomic, write_text_atomic
from isphflume.output.runfolder import RunFolderError, prepare_run_folder, setup_log
from isphflume.output.vtk import VtkSeries, read_pvd, read_vtu
from isphflume.particles import DUMMY, FLUID, WALL, Particles


def make_particles(n: int = 50, seed: int = 0) -> Particles:
    rng = np.random.default_rng(seed)
    kind = np.full(n, FLUID)
    kind[: n // 5] = WALL
    kind[n // 5 : n // 4] = DUMMY
    fs = np.zeros(n, dtype=bool)
    fs[-3:] = True
    return Particles(
        x=rng.random(n),
        z=rng.random(n),
        u=rng.normal(size=n),
        w=rng.normal(size=n),
        p=rng.random(n) * 1e4,
        kind=kind,
        link=np.arange(n),
        moving=np.zeros(n, dtype=bool),
        free_surface=fs,
        div_r=rng.random(n) + 1.0,
    )


# ----------------------------------------------------------------------------- files


def test_write_json_atomic_numpy_nan_path(tmp_path: Path) -> None:
    data = {
        "int": np.int64(3),
        "float": np.float32(0.5),
        "nan": float("nan"),
        "np_nan": np.float64("nan"),
        "inf": math.inf,
        "array": np.array([1.0, np.nan, 3.0]),
        "matrix": np.arange(4).reshape(2, 2),
        "bool": np.bool_(True),
        "path": tmp_path / "x",
        "nested": [{"t": (np.float64(1.5),)}],
    }
    path = write_json_atomic(tmp_path / "s.json", data)
    text = path.read_text()
    assert "NaN" not in text and "Infinity" not in text
    json.loads(text)  # strict JSON
    back = read_json(path)
    assert back == {
        "int": 3,
        "float": 0.5,
        "nan": None,
        "np_nan": None,
        "inf": None,
        "array": [1.0, None, 3.0],
        "matrix": [[0, 1], [2, 3]],
        "bool": True,
        "path": str(tmp_path / "x"),
        "nested": [{"t": [1.5]}],
    }
    assert list(tmp_path.iterdir()) == [path]  # no temporary file left


def test_write_text_atomic_replaces_and_leaves_no_temp(tmp_path: Path) -> None:
    path = tmp_path / "a.txt"
    write_text_atomic(path, "one")
    write_text_atomic(path, "two")
    assert path.read_text() == "two"
    assert [p.name for p in tmp_path.iterdir()] == ["a.txt"]


def test_write_json_failure_keeps_old_file(tmp_path: Path) -> None:
    path = write_json_atomic(tmp_path / "s.json", {"a": 1})
    with pytest.raises(TypeError):
        write_json_atomic(path, {"a": object()})
    assert read_json(path) == {"a": 1}
    assert [p.name for p in tmp_path.iterdir()] == ["s.json"]


# ----------------------------------------------------------------------------- vtk


def test_vtk_series_round_trip(tmp_path: Path) -> None:
    series = VtkSeries(tmp_path)
    snaps = [make_particles(seed=s) for s in range(3)]
    times = [0.0, 0.1, 0.30000000000000004]
    extra = {"speed": np.hypot(snaps[0].u, snaps[0].w)}
    paths = [
        series.write(t, p, extra=extra if i == 0 else None)
        for i, (t, p) in enumerate(zip(times, snaps, strict=True))
    ]
    assert [p.name for p in paths] == [f"particles_{i:05d}.vtu" for i in range(3)]

    for path, parts in zip(paths, snaps, strict=True):
        data = read_vtu(path)
        np.testing.assert_array_equal(data["x"], parts.x)
        np.testing.assert_array_equal(data["z"], parts.z)
        np.testing.assert_array_equal(data["points"][:, 2], 0.0)
        np.testing.assert_array_equal(data["pressure"], parts.p)
        np.testing.assert_array_equal(data["velocity"][:, 0], parts.u)
        np.testing.assert_array_equal(data["velocity"][:, 1], parts.w)
        np.testing.assert_array_equal(data["kind"], parts.kind)
        np.testing.assert_array_equal(data["free_surface"], parts.free_surface.astype(int))
        np.testing.assert_array_equal(data["div_r"], parts.div_r)
    np.testing.assert_array_equal(read_vtu(paths[0])["speed"], extra["speed"])

    # meshio itself reads it: one vertex cell per particle
    mesh = meshio.read(paths[1])
    assert mesh.cells[0].type == "vertex" and len(mesh.cells[0].data) == snaps[1].n


def test_pvd_is_valid_after_every_write(tmp_path: Path) -> None:
    series = VtkSeries(tmp_path, name="flume")
    times = [0.0, 0.25, 0.5]
    for k, t in enumerate(times):
        series.write(t, make_particles(seed=k))
        root = ET.parse(tmp_path / "flume.pvd").getroot()  # valid XML every time
        assert root.tag == "VTKFile" and root.attrib["type"] == "Collection"
        entries = read_pvd(tmp_path / "flume.pvd")
        assert [e[0] for e in entries] == times[: k + 1]
        assert [e[1].name for e in entries] == [f"flume_{i:05d}.vtu" for i in range(k + 1)]
        assert all(e[1].is_file() for e in entries)
    assert not list(tmp_path.glob(".*"))  # no temporary files left


def test_vtk_extra_shape_checked(tmp_path: Path) -> None:
    series = VtkSeries(tmp_path)
    parts = make_particles()
    with pytest.raises(ValueError, match="rows"):
        series.write(0.0, parts, extra={"bad": np.zeros(3)})
    with pytest.raises(ValueError, match="standard"):
        series.write(0.0, parts, extra={"pressure": np.zeros(parts.n)})


# ----------------------------------------------------------------------------- run folder


def test_default_run_folder_is_new_and_unique(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    a = prepare_run_folder(None, "hydrostatic")
    b = prepare_run_folder(None, "hydrostatic")
    assert a.parent == Path("runs") and a.is_dir() and b.is_dir()
    assert a != b
    assert a.name.startswith("hydrostatic-")


def test_existing_folder_refused_without_force(tmp_path: Path) -> None:
    out = tmp_path / "run"
    out.mkdir()
    (out / "summary.json").write_text("{}")
    with pytest.raises(RunFolderError, match="--force") as info:
        prepare_run_folder(out, "c")
    assert str(out) in str(info.value)
    assert (out / "summary.json").read_text() == "{}"


def test_empty_or_missing_folder_is_fine(tmp_path: Path) -> None:
    assert prepare_run_folder(tmp_path / "new" / "deep", "c").is_dir()
    (tmp_path / "empty").mkdir()
    assert prepare_run_folder(tmp_path / "empty", "c") == tmp_path / "empty"


def test_force_removes_only_run_outputs(tmp_path: Path) -> None:
    out = tmp_path / "run"
    (out / "figures").mkdir(parents=True)
    (out / "figures" / "f.png").write_bytes(b"png")
    for name in (
        "case.toml",
        "summary.json",
        "run.log",
        "particles_00000.vtu",
        "particles.pvd",
        "checkpoint.npz",
        "notes.txt",
        "my_case.toml",
    ):
        (out / name).write_text("x")
    prepare_run_folder(out, "c", force=True)
    assert sorted(p.name for p in out.iterdir()) == ["my_case.toml", "notes.txt"]


def test_file_as_out_is_an_error(tmp_path: Path) -> None:
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(RunFolderError, match="not a folder"):
        prepare_run_folder(f, "c", force=True)


def test_setup_log_no_duplicate_handlers(tmp_path: Path) -> None:
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir()
    b.mkdir()
    log = setup_log(a)
    assert log.name == "isphflume"
    log.info("first")
    log = setup_log(a)
    log.info("second")
    log = setup_log(b)
    log.info("third")
    for h in log.handlers:
        h.flush()
    text_a = (a / "run.log").read_text()
    assert text_a.count("first") == 1 and text_a.count("second") == 1
    assert "third" not in text_a
    assert (b / "run.log").read_text().count("third") == 1
    ours = [
        h for h in logging.getLogger("isphflume").handlers if isinstance(h, logging.FileHandler)
    ]
    assert len(ours) == 1
    for h in ours:
        logging.getLogger("isphflume").removeHandler(h)
        h.close()
