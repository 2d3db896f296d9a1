"""Bounded memory and file handles over a long run: a small still tank for many steps.

Runs the built-in hydrostatic case, shrunk to a 0.3 m x 0.2 m tank at dx = 0.04 m with
dt capped at 1 ms (``time.dt_max``), through the real run loop (``simulation.run``:
samples, checkpoints, the run lock and log), and prints the resident set size (VmRSS,
MiB) and the number of open file descriptors after the first 1 % of the steps and at
the end, and the growth between them.  The diagnostics' own records (a few floats a
step and a sample) are the only growth expected.

Usage::

    python validation/memory_soak.py                 # 100 000 steps
    python validation/memory_soak.py --steps 20000 --out /tmp/soak
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
from pathlib import Path

from isphflume.config import load_case
from isphflume.simulation import run

DT = 1.0e-3


def rss_mib() -> float:
    """This process's resident set size, MiB (Linux /proc)."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    return float("nan")


def open_files() -> int:
    return len(os.listdir("/proc/self/fd"))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=100_000)
    ap.add_argument("--out", default=None, help="run folder (default: a temporary one)")
    args = ap.parse_args(argv)
    folder = Path(args.out or tempfile.mkdtemp(prefix="isphflume-soak-"))
    over = [
        "resolution.dx=0.04",
        "tank.length=0.32",
        "tank.height=0.32",
        "tank.water_depth=0.2",
        f"time.dt_max={DT}",
        f"time.end={args.steps * DT}",
        "output.vtk=false",
        "output.figures=false",
        "output.diagnostics_interval=0.05",
    ]
    marks: dict[str, tuple[int, float, int]] = {}
    first = max(1, args.steps // 100)

    def progress(info: dict) -> None:
        if info["step"] == first and "start" not in marks:
            marks["start"] = (info["step"], rss_mib(), open_files())

    summary = run(load_case("hydrostatic", over), folder, progress=progress)
    marks["end"] = (summary["steps"], rss_mib(), open_files())
    (s0, r0, f0), (s1, r1, f1) = marks["start"], marks["end"]
    print(f"steps {s0}: RSS {r0:.1f} MiB, {f0} open files")
    print(f"steps {s1}: RSS {r1:.1f} MiB, {f1} open files")
    print(f"growth: {100.0 * (r1 / r0 - 1.0):+.1f} % RSS, {f1 - f0:+d} files; {summary['status']}")
    if args.out is None:
        shutil.rmtree(folder, ignore_errors=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
