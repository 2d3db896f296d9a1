"""Runs that survive real faults, and checkpoints that cannot run code.

- a checkpoint is data only (JSON + .npz read with allow_pickle=False): a pickle
  checkpoint, a .npz holding a pickled object array and an altered or truncated file are
  refused in one line, and the code their payload would run never runs;
- its encoder round-trips every value a run's state holds, exactly (float bits, numpy
  scalar types, CSR matrices);
- a write that fails (ENOSPC, EACCES, EROFS, injected at the writer layer) ends the run
  'failed' with a reason naming the file, exit 1 and no traceback; once the space is
  freed, --resume ends bit for bit where an uninterrupted run does;
- one writer per run folder (run.lock): a second run or --resume into a live run's folder
  is refused, a dead process's lock is taken over; a folder that cannot be written to is
  refused before anything runs;
- case files and --set values mangled at random give exit 0 or one 'error:' line, exit 2.
"""

from __future__ import annotations

import errno
import io
import json
import math
import os
import pickle
import socket
import struct
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from isphflume.cli import app
from isphflume.config import load_case
from isphflume.output import checkpoint as ckpt
from isphflume.output import files
from isphflume.output import lock as lockmod
from isphflume.output.lock import RunLock, RunLockedError
from isphflume.simulation import run

pytestmark = pytest.mark.usefixtures("one_numba_thread")

runner = CliRunner()

# A solitary flume so coarse it runs in well under a second (about 70 steps): snapshots,
# probe records and checkpoints all happen within it.
TINY = [
    "resolution.dx=0.05",
    "time.end=0.5",
    "output.figures=false",
    "output.snapshot_interval=0.2",
    "output.checkpoint_interval=0.1",
    "flume.length_factor=10",
    "measure.gauges=[0.5]",
    "measure.profile_stations=[0.5]",
    "measure.snapshot_times=[0.4]",
]
RUN_ONLY = ("wall_seconds", "resumed")


def _sets(items: list[str]) -> list[str]:
    return [a for item in items for a in ("--set", item)]


def _summary(folder: Path) -> dict:
    return json.loads((folder / "summary.json").read_text())


def _same_run(a: Path, b: Path) -> None:
    """Two run folders agree bit for bit: summary numbers, particles, gauges, .pvd."""
    sa = {k: v for k, v in _summary(a).items() if k not in RUN_ONLY}
    sb = {k: v for k, v in _summary(b).items() if k not in RUN_ONLY}
    assert sa == sb
    pa = ckpt.load_checkpoint(a)["flume"]["particles"]
    pb = ckpt.load_checkpoint(b)["flume"]["particles"]
    assert pa.keys() == pb.keys()
    for name in pa:
        assert pa[name].dtype == pb[name].dtype and np.array_equal(pa[name], pb[name]), name
    for name in ("gauges.csv", "particles.pvd"):
        assert (a / name).read_text() == (b / name).read_text(), name


def _one_error_line(result, code: int = 2) -> str:
    assert result.exit_code == code, result.output
    assert "Traceback" not in result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
    return lines[0]


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The uninterrupted run every faulty one is compared with."""
    folder = tmp_path_factory.mktemp("reference")
    run(load_case("solitary", TINY), folder)
    return folder


def _copy_run(src: Path, dst: Path) -> Path:
    dst.mkdir(parents=True)
    for name in ("case.toml",):
        (dst / name).write_bytes((src / name).read_bytes())
    for path in ckpt.checkpoint_files(src):
        (dst / path.name).write_bytes(path.read_bytes())
    return dst


# ----------------------------------------------------------------------------- the format


def _bits(x: float) -> bytes:
    return struct.pack("<d", x)


def test_the_encoder_round_trips_every_kind_of_value_exactly(tmp_path):
    m = sp.random(30, 30, density=0.2, format="csr", random_state=1)
    m.indices = m.indices.astype(np.int32)
    m.indptr = m.indptr.astype(np.int32)
    state = {
        "floats": [0.1, -0.0, 5e-324, 1.7976931348623157e308, 1 / 3, math.pi],
        "specials": [math.nan, math.inf, -math.inf],
        "np": [np.float64(0.1), np.float32(1 / 3), np.int8(-7), np.uint64(2**64 - 1)],
        "bools": [True, np.bool_(False)],
        "ints": [0, -(2**70), 2**63],
        "text": ["", "é\n\"'{}"],
        "none": None,
        "tuple": ("MT19937", np.arange(5, dtype=np.uint32), 3, 0, 0.0),
        "odd keys": {1: "one", 2.5: "two and a half", ("a", 1): "tuple"},
        "$t": "a key the encoder itself uses",
        "nested": {"$t": {"deeper": [[], {}, ()]}},
        "arrays": [
            np.zeros((0,)),
            np.asfortranarray(np.arange(6.0).reshape(2, 3)),
            np.array([True]),
        ],
        "scalar0d": np.float16(1.5),
        "matrix": m,
        "matrix_array": sp.csr_array(m),
    }
    ckpt.save_checkpoint(tmp_path, state)
    back = ckpt.load_checkpoint(tmp_path)
    assert back.pop("format") == ckpt.FORMAT
    assert [_bits(v) for v in back["floats"]] == [_bits(v) for v in state["floats"]]
    assert math.isnan(back["specials"][0]) and back["specials"][1:] == [math.inf, -math.inf]
    for a, b in zip(back["np"], state["np"], strict=True):
        assert type(a) is type(b) and a == b
    assert back["bools"] == [True, False] and type(back["bools"][1]) is np.bool_
    assert back["ints"] == state["ints"] and back["text"] == state["text"]
    assert back["none"] is None
    assert type(back["tuple"]) is tuple and back["tuple"][0] == "MT19937"
    assert back["tuple"][1].dtype == np.uint32 and back["tuple"][1].tolist() == [0, 1, 2, 3, 4]
    assert back["odd keys"] == state["odd keys"]
    assert back["$t"] == state["$t"] and back["nested"] == {"$t": {"deeper": [[], {}, ()]}}
    for a, b in zip(back["arrays"], state["arrays"], strict=True):
        assert a.dtype == b.dtype and a.shape == b.shape and np.array_equal(a, b)
    assert type(back["scalar0d"]) is np.float16 and back["scalar0d"] == 1.5
    for key, kind in (("matrix", sp.csr_matrix), ("matrix_array", sp.csr_array)):
        got = back[key]
        assert type(got) is kind and got.shape == m.shape
        for part in ("data", "indices", "indptr"):
            assert getattr(got, part).dtype == getattr(m, part).dtype
            assert np.array_equal(getattr(got, part), getattr(m, part))


@settings(max_examples=60, deadline=None)
@given(values=st.lists(st.floats(allow_nan=False, width=64), max_size=20))
def test_any_float_comes_back_with_the_same_bits(tmp_path_factory, values):
    folder = tmp_path_factory.mktemp("floats")
    ckpt.save_checkpoint(folder, {"v": values, "a": np.array(values)})
    back = ckpt.load_checkpoint(folder)
    assert [_bits(v) for v in back["v"]] == [_bits(v) for v in values]
    assert back["a"].tobytes() == np.array(values).tobytes()


def test_what_the_format_cannot_hold_is_refused_when_saving(tmp_path):
    with pytest.raises(TypeError, match="objects"):
        ckpt.save_checkpoint(tmp_path, {"a": np.array([object()], dtype=object)})
    with pytest.raises(TypeError, match=r"state\.f: a builtin_function_or_method cannot be saved"):
        ckpt.save_checkpoint(tmp_path, {"f": print})
    assert not list(tmp_path.iterdir())


def test_no_module_unpickles_anything():
    root = Path(__file__).parents[1] / "src" / "isphflume"
    for path in root.rglob("*.py"):
        text = path.read_text(encoding="utf-8")
        for needle in ("import pickle", "pickle.load", "allow_pickle=True", "import dill"):
            assert needle not in text, f"{path.name}: {needle}"


# ----------------------------------------------------------------------------- refused unread


class _WritesAFile:
    """Unpickling this creates ``path``: what a malicious checkpoint could do."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def __reduce__(self):
        return (Path.write_text, (self.path, "pwned"))


def test_a_pickle_checkpoint_is_refused_and_its_code_never_runs(tmp_path, reference):
    folder = tmp_path / "old"
    folder.mkdir()
    (folder / "case.toml").write_bytes((reference / "case.toml").read_bytes())
    marker = tmp_path / "marker"
    (folder / ckpt.LEGACY_NAME).write_bytes(pickle.dumps({"format": 1, "x": _WritesAFile(marker)}))
    line = _one_error_line(runner.invoke(app, ["run", "--resume", str(folder)]))
    assert line.startswith("error: cannot resume") and "pickle checkpoint" in line
    assert "refused unread" in line
    assert not marker.exists()
    with pytest.raises(ckpt.CheckpointError, match="pickle"):
        ckpt.load_checkpoint(folder)
    assert not marker.exists()


def _rehash(folder: Path, npz_bytes: bytes) -> None:
    """Replace a checkpoint's .npz by ``npz_bytes`` and recompute both checksums, as someone
    forging a checkpoint would: the checksums then pass, the format must still hold."""
    import hashlib

    header = json.loads((folder / ckpt.CHECKPOINT_NAME).read_text())
    (folder / header["arrays"]["file"]).write_bytes(npz_bytes)
    header["arrays"]["sha256"] = hashlib.sha256(npz_bytes).hexdigest()
    payload = {k: v for k, v in header.items() if k != "sha256"}
    header["sha256"] = hashlib.sha256(ckpt._canonical(payload).encode()).hexdigest()
    (folder / ckpt.CHECKPOINT_NAME).write_text(json.dumps(header))


def test_a_forged_npz_with_an_object_array_is_refused_and_its_code_never_runs(tmp_path, reference):
    folder = _copy_run(reference, tmp_path / "forged")
    marker = tmp_path / "marker"
    with np.load(ckpt.checkpoint_files(folder)[1]) as data:
        arrays = {k: data[k] for k in data.files}
    arrays["a0"] = np.array([_WritesAFile(marker)], dtype=object)
    buf = io.BytesIO()
    np.savez(buf, **arrays)  # numpy pickles an object array
    _rehash(folder, buf.getvalue())
    line = _one_error_line(runner.invoke(app, ["run", "--resume", str(folder)]))
    assert "allow_pickle" in line or "Object arrays" in line, line
    assert not marker.exists()


def _alter_json(folder: Path) -> None:
    path = folder / ckpt.CHECKPOINT_NAME
    text = path.read_text()
    assert '"steps":' in text
    path.write_text(text.replace('"steps":', '"steps":1', 1))


def _alter_npz(folder: Path) -> None:
    path = ckpt.checkpoint_files(folder)[1]
    blob = bytearray(path.read_bytes())
    blob[len(blob) // 2] ^= 0x01
    path.write_bytes(bytes(blob))


def _truncate(which: int):
    def cut(folder: Path) -> None:
        path = ckpt.checkpoint_files(folder)[which]
        path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])

    return cut


def _drop_npz(folder: Path) -> None:
    ckpt.checkpoint_files(folder)[1].unlink()


@pytest.mark.parametrize(
    ("damage", "message"),
    [
        (_alter_json, "damaged or altered"),
        (_alter_npz, "damaged or altered"),
        (_truncate(0), "cannot be read"),
        (_truncate(1), "damaged or altered"),
        (_drop_npz, "cannot be read"),
    ],
)
def test_an_altered_or_truncated_checkpoint_is_refused_in_one_line(
    tmp_path, reference, damage, message
):
    folder = _copy_run(reference, tmp_path / "run")
    damage(folder)
    line = _one_error_line(runner.invoke(app, ["run", "--resume", str(folder)]))
    assert line.startswith("error: cannot resume") and message in line, line
    assert not (folder / "summary.json").exists()  # nothing ran


def test_a_well_formed_checkpoint_that_is_not_a_runs_state_is_refused_in_one_line(
    tmp_path, reference
):
    from isphflume.simulation import code_id

    folder = tmp_path / "run"
    folder.mkdir()
    text = (reference / "case.toml").read_text()
    (folder / "case.toml").write_text(text)
    ckpt.save_checkpoint(folder, {"code": code_id(), "case_toml": text, "flume": {"x": 1}})
    line = _one_error_line(runner.invoke(app, ["run", "--resume", str(folder)]))
    assert "its checkpoint does not hold a run's state (KeyError" in line
    # JSON nested deeper than Python's recursion limit
    (folder / ckpt.CHECKPOINT_NAME).write_text(
        '{"format":2,"state":' + "[" * 10**5 + "]" * 10**5 + "}"
    )
    line = _one_error_line(runner.invoke(app, ["run", "--resume", str(folder)]))
    assert "nested too deep" in line


# ----------------------------------------------------------------------------- disk faults


def _inject(monkeypatch, match: str, code: int, times: int | None, after: int = 0):
    """Make the writer layer (the write inside files.write_atomic, and meshio's .vtu
    writer) raise OSError(code) for destinations whose name contains ``match``, from its
    (after + 1)-th such write on, ``times`` times (None: for ever, a disk that stays
    full).  Returns the list of the paths refused."""
    import meshio

    refused: list[str] = []
    seen = [0]
    real_atomic, real_meshio = files.write_atomic, meshio.write

    def fault(path) -> None:
        if refused and times is None:  # the disk stays full: every write fails
            refused.append(str(path))
            raise OSError(code, os.strerror(code))
        if match in Path(path).name.lstrip("."):
            seen[0] += 1
            if seen[0] > after and (times is None or len(refused) < times):
                refused.append(str(path))
                raise OSError(code, os.strerror(code))

    def atomic(path, write, binary=False):
        def failing(f):  # the file's own write fails, as it does on a full disk
            fault(path)
            write(f)

        return real_atomic(path, failing, binary)

    def mesh_write(path, *args, **kwargs):
        fault(path)
        return real_meshio(path, *args, **kwargs)

    monkeypatch.setattr(files, "write_atomic", atomic)
    monkeypatch.setattr(meshio, "write", mesh_write)
    return refused


@pytest.mark.parametrize(
    ("match", "code", "times", "after", "summary_written"),
    [
        ("checkpoint-", errno.ENOSPC, None, 2, False),  # the disk fills and stays full
        (".vtu", errno.ENOSPC, 1, 1, True),  # one snapshot, then space is freed
        ("summary.json", errno.EACCES, 1, 0, True),  # the final summary
        ("gauges.csv", errno.EROFS, 1, 0, True),
    ],
)
def test_a_failed_write_fails_the_run_in_one_line_and_resume_matches(
    tmp_path, reference, monkeypatch, match, code, times, after, summary_written
):
    folder = tmp_path / "run"
    refused = _inject(monkeypatch, match, code, times, after)
    result = runner.invoke(app, ["run", "solitary", *_sets(TINY), "--out", str(folder), "-q"])
    line = _one_error_line(result, code=1)
    assert refused, "the fault was never injected"
    assert line.startswith("error: run failed: ") and os.strerror(code) in line
    name = Path(refused[0]).name.lstrip(".").removesuffix(".tmp")  # a .vtu is written aside
    assert f"cannot write '{folder / name}': {os.strerror(code)}" in line, line
    assert "the last good checkpoint is kept" in line
    state = ckpt.load_checkpoint(folder)  # the last good checkpoint
    assert (folder / "summary.json").exists() == summary_written
    if summary_written:
        summary = _summary(folder)
        assert summary["status"] == "failed" and summary["resumable"] is True
        assert summary["reason"] in line
        assert summary["last_checkpoint_time"] == state["flume"]["time"]
    assert not (folder / "run.lock").exists()
    monkeypatch.undo()  # the space is freed, the permission fixed

    result = runner.invoke(app, ["run", "--resume", str(folder), "-q"])
    assert result.exit_code == 0, result.output
    assert "status: completed" in result.stdout
    assert _summary(folder)["resumed"] is True
    assert "resumed from the checkpoint at t = " in (folder / "run.log").read_text()
    _same_run(folder, reference)


def test_a_figure_that_cannot_be_written_fails_the_run_and_resume_draws_it(
    tmp_path, reference, monkeypatch
):
    from matplotlib.figure import Figure

    folder = tmp_path / "run"
    sets = [s for s in TINY if not s.startswith("output.figures")] + ["output.figures=true"]
    refused: list[str] = []
    real = Figure.savefig

    def full(self, path, *args, **kwargs):
        if not refused:  # the first figure meets a full disk, mid-write: no file name
            refused.append(str(path))
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(self, path, *args, **kwargs)

    monkeypatch.setattr(Figure, "savefig", full)
    result = runner.invoke(app, ["run", "solitary", *_sets(sets), "--out", str(folder), "-q"])
    line = _one_error_line(result, code=1)
    assert f"cannot write '{refused[0]}': No space left on device" in line, line
    summary = _summary(folder)
    assert summary["status"] == "failed" and summary["resumable"] is True
    monkeypatch.undo()
    result = runner.invoke(app, ["run", "--resume", str(folder), "-q"])
    assert result.exit_code == 0, result.output
    assert Path(refused[0]).read_bytes()[:4] == b"\x89PNG"
    _same_run(folder, reference)  # the figures change no number


def test_a_read_only_out_is_refused_before_anything_runs(tmp_path, monkeypatch):
    # the tests may run as root, whom chmod does not stop: the file system's answer
    # (EROFS) is injected where the run first writes into the folder, its lock
    out = tmp_path / "ro"
    out.mkdir()
    real_open = os.open

    def read_only(path, flags, *args):
        if Path(path).parent == out and flags & os.O_CREAT:
            raise OSError(errno.EROFS, os.strerror(errno.EROFS), str(path))
        return real_open(path, flags, *args)

    monkeypatch.setattr(lockmod.os, "open", read_only)
    line = _one_error_line(runner.invoke(app, ["run", "solitary", *_sets(TINY), "--out", str(out)]))
    assert f"run folder '{out}' cannot be written to (Read-only file system)" in line
    assert list(out.iterdir()) == []
    line = _one_error_line(runner.invoke(app, ["run", "--resume", str(out)]))
    assert "cannot be written to" in line


# ----------------------------------------------------------------------------- the lock


def _dead_pid() -> int:
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def test_the_lock_admits_one_writer_and_takes_over_a_dead_ones(tmp_path):
    first = RunLock(tmp_path).acquire()
    owner = json.loads((tmp_path / "run.lock").read_text())
    assert owner["pid"] == os.getpid() and owner["host"] == socket.gethostname()
    with pytest.raises(RunLockedError, match=f"in use by pid {os.getpid()} on host"):
        RunLock(tmp_path).acquire()
    first.release()
    assert not (tmp_path / "run.lock").exists()
    with RunLock(tmp_path):  # free again
        pass

    stale = {"host": socket.gethostname(), "pid": _dead_pid(), "started": "earlier"}
    (tmp_path / "run.lock").write_text(json.dumps(stale))
    taker = RunLock(tmp_path).acquire()
    assert taker.took_over == stale
    assert json.loads((tmp_path / "run.lock").read_text())["pid"] == os.getpid()
    taker.release()

    elsewhere = {"host": "another-host.invalid", "pid": 1, "started": "earlier"}
    (tmp_path / "run.lock").write_text(json.dumps(elsewhere))
    with pytest.raises(RunLockedError, match="another-host.invalid.*if that run is dead, remove"):
        RunLock(tmp_path).acquire()
    assert json.loads((tmp_path / "run.lock").read_text()) == elsewhere  # left alone


def test_run_and_resume_into_a_locked_folder_are_refused(tmp_path, reference):
    folder = _copy_run(reference, tmp_path / "run")
    before = sorted(p.name for p in folder.iterdir())
    with RunLock(folder):  # a live run writes there
        line = _one_error_line(runner.invoke(app, ["run", "--resume", str(folder)]))
        assert f"in use by pid {os.getpid()}" in line
        args = ["run", "solitary", *_sets(TINY), "--out", str(folder), "--force"]
        line = _one_error_line(runner.invoke(app, args))
        assert f"run folder '{folder}' is in use by pid {os.getpid()}" in line
        # --force removed nothing of the live run's
        assert sorted(p.name for p in folder.iterdir()) == sorted([*before, "run.lock"])


def test_two_concurrent_runs_into_one_folder_one_runs(tmp_path):
    folder = tmp_path / "run"
    # about 7 s (1200 steps): the second command needs 1-2 s to start and be refused
    tank = ["resolution.dx=0.02", "time.end=6", "output.vtk=false", "output.figures=false"]
    cmd = [sys.executable, "-m", "isphflume.cli", "run", "hydrostatic", *_sets(tank)]
    cmd += ["--out", str(folder), "--quiet", "--force"]
    env = {**os.environ, "NUMBA_NUM_THREADS": "1"}
    first = subprocess.Popen(
        cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    t0 = time.monotonic()
    while not (folder / "run.log").exists():  # the first holds the lock and has started
        assert first.poll() is None, first.communicate()
        assert time.monotonic() - t0 < 120
        time.sleep(0.02)
    second = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=120)
    still_running = first.poll() is None
    out, err = first.communicate(timeout=300)
    assert still_running, "the first run ended before the second tried: the test proves nothing"
    assert second.returncode == 2, second.stderr
    lines = second.stderr.strip().splitlines()
    assert lines == [f"error: run folder '{folder}' is in use by pid {first.pid} on host"
                     f" {socket.gethostname()} (since {json_started(folder, lines)})"]  # fmt: skip
    assert first.returncode == 0, err
    assert _summary(folder)["status"] == "completed"
    assert not (folder / "run.lock").exists()


def json_started(folder: Path, lines: list[str]) -> str:
    """The 'since' of the refusal (the lock is gone by now, so read it from the line)."""
    return lines[0].rsplit("(since ", 1)[-1].rstrip(")") if lines else ""


# ----------------------------------------------------------------------------- mangled input

# The number of examples of the fuzz tests below: 200 in CI; for the thorough run use
#   ISPHFLUME_FUZZ_EXAMPLES=1000 pytest tests/test_faults.py -k mangled
FUZZ_EXAMPLES = int(os.environ.get("ISPHFLUME_FUZZ_EXAMPLES", "200"))

BASE_TEXT = (Path(__file__).parents[1] / "src/isphflume/cases/solitary.toml").read_text()
JUNK = st.one_of(
    st.sampled_from(
        ["-1", "0", "1e400", "nan", "inf", "-inf", "true", '"x"', "[]", "{}", "[1,", "=",
         "", "0x10", "1_0", "'''", '"""', "[[a]]", "{a=1}", "1979-05-27", "\\", "\x00"]
    ),
    st.text(max_size=10),
)  # fmt: skip
KEYS = st.one_of(
    st.sampled_from(
        ["time.end", "resolution.dx", "flume.depth", "wave.epsilon", "wave.order",
         "solver.ppe", "output.vtk", "measure.gauges", "measure.snapshot_times", "kind",
         "name", "fluid", "nope.nope", "time", "time.end.x", "", ".", "a..b"]
    ),
    st.text(max_size=8),
)  # fmt: skip
SETS = st.lists(
    st.one_of(st.builds(lambda k, v: f"{k}={v}", KEYS, JUNK), st.text(max_size=12)),
    max_size=4,
)


@st.composite
def mangled_texts(draw):
    lines = BASE_TEXT.splitlines()
    for _ in range(draw(st.integers(0, 4))):
        i = draw(st.integers(0, len(lines) - 1))
        action = draw(st.sampled_from(["drop", "value", "key", "cut", "insert", "dup"]))
        line = lines[i]
        if action == "drop":
            lines.pop(i)
        elif action == "value" and "=" in line:
            lines[i] = line.split("=")[0] + "= " + draw(JUNK)
        elif action == "key" and "=" in line:
            lines[i] = draw(st.text(max_size=6)) + " =" + line.split("=", 1)[1]
        elif action == "cut":
            lines[i] = line[: draw(st.integers(0, len(line)))]
        elif action == "dup":
            lines.insert(i, line)
        else:
            lines.insert(i, draw(JUNK))
        if not lines:
            lines = [""]
    return "\n".join(lines)


@settings(max_examples=FUZZ_EXAMPLES, deadline=None, suppress_health_check=list(HealthCheck))
@given(text=mangled_texts(), sets=SETS, builtin=st.booleans())
def test_mangled_case_text_and_sets_give_exit_0_or_one_error_line(
    tmp_path_factory, text, sets, builtin
):
    if builtin:
        source = "solitary"
    else:
        source = str(tmp_path_factory.mktemp("fuzz") / "case.toml")
        try:
            Path(source).write_text(text, encoding="utf-8", errors="surrogatepass")
        except (UnicodeEncodeError, ValueError):
            return
    args = ["run", source, "--check"]
    for item in sets:
        args += ["--set", item]
    result = runner.invoke(app, args)
    assert result.exception is None or isinstance(result.exception, SystemExit), result.exception
    assert "Traceback" not in result.output
    if result.exit_code == 0:
        assert result.stdout.startswith("name = "), result.stdout
    else:
        assert result.exit_code == 2, result.output
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
