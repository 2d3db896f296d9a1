"""A/B of the step's cost in one process: the same flume stepped by an older commit's
code and by this tree's, in alternating blocks, CPU time per particle-step.

On a machine other jobs share, separate runs of ``step_cost.py`` vary by +-25 %; two
flumes stepped in turn in one process see the same load, so their ratio is steadier.
Run on demand (not a test):

    python benchmarks/ab_steps.py --base 455a319 tank 40000 [--blocks 10 --per 5]
    python benchmarks/ab_steps.py --base 455a319 solitary resolution.dx=0.02

``--base``: a git revision; its ``src/isphflume`` is extracted (``git archive``) into a
temporary folder as the package ``isph_base``.  ``tank N``: a still-water tank of about
N particles (as ``step_cost.py`` builds them, dt = 0.1 sqrt(h/g)); ``solitary SETS``:
the built-in case with comma-separated overrides, stepped with its adaptive dt.  Prints
both medians, the median of the block pairs' ratios (B/A, B this tree) and whether the
two end in the same state (they do when only the order of work changed).  Use one numba
thread (``NUMBA_NUM_THREADS=1``) for the steadier number; ``--wall`` times wall seconds
instead of CPU seconds (for two threads, whose CPU time counts their waits).
"""

from __future__ import annotations

import argparse
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

# isphflume first: it pins BLAS to one thread before numpy loads it (pyamg's set-up on
# OpenBLAS's threads beside another job took 0.5-2.4 s a build instead of 0.07-0.1 s)
import isphflume  # noqa: F401

# isort: split
import numpy as np

HERE = Path(__file__).resolve().parent


def extract(rev: str, into: Path) -> None:
    """``src/isphflume`` of ``rev`` as the package ``into/isph_base``."""
    tar = subprocess.run(
        ["git", "-C", str(HERE.parent), "archive", rev, "src/isphflume"],
        check=True,
        capture_output=True,
    ).stdout
    subprocess.run(["tar", "-x", "-C", str(into)], input=tar, check=True)
    (into / "src" / "isphflume").rename(into / "isph_base")


def make(pkg: str, mode: str, arg: str):
    """(flume, dt()) for the package ``pkg``."""
    import importlib

    if mode == "tank":
        sys.path.insert(0, str(HERE))
        import step_cost

        geo = importlib.import_module(pkg + ".geometry")
        mod = importlib.import_module(pkg + ".model")
        nd = min(range(2, 2000), key=lambda n: abs(step_cost._total(n) - int(arg)))
        dx = 0.01
        pa = geo.hydrostatic_tank(2 * nd * dx, (nd + 2) * dx, nd * dx, dx, 3)
        ph = mod.Physics(dx=dx, h=1.3 * dx)
        fl = mod.Flume(particles=pa, physics=ph)
        dt = 0.1 * math.sqrt(ph.h / ph.gravity)
        return fl, (lambda: dt)
    cfg = importlib.import_module(pkg + ".config")
    sim = importlib.import_module(pkg + ".simulation")
    case = cfg.load_case("solitary", [s for s in arg.split(",") if s])
    fl = sim.build(case)
    tm = case.time
    return fl, (lambda: fl.stable_dt(tm.cfl, tm.viscous, tm.force, tm.dt_max))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--base", required=True, help="git revision to compare with")
    ap.add_argument("mode", choices=["tank", "solitary"])
    ap.add_argument("arg", help="tank: particle count; solitary: overrides a=b,c=d")
    ap.add_argument("--blocks", type=int, default=10)
    ap.add_argument("--per", type=int, default=5, help="steps a block")
    ap.add_argument(
        "--wall",
        action="store_true",
        help="time wall seconds, not CPU (with two threads CPU time counts the threads'"
        " waits; a run's wall time is what a user waits)",
    )
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        extract(args.base, Path(tmp))
        sys.path.insert(0, tmp)
        a, dt_a = make("isph_base", args.mode, args.arg)
        b, dt_b = make("isphflume", args.mode, args.arg)
        for _ in range(3):  # compilation, caches, the first AMG build
            a.step(dt_a())
            b.step(dt_b())
        clock = time.perf_counter if args.wall else time.process_time
        cost: dict[str, list[float]] = {"A": [], "B": []}
        pair = (("A", a, dt_a), ("B", b, dt_b))
        for k in range(args.blocks):
            for name, fl, dt in pair if k % 2 == 0 else pair[::-1]:
                c0 = clock()
                for _ in range(args.per):
                    fl.step(dt())
                cost[name].append((clock() - c0) / args.per / fl.particles.n * 1e6)
    same = np.array_equal(a.particles.x, b.particles.x) and np.array_equal(
        a.particles.p, b.particles.p
    )
    ta, tb = np.array(cost["A"]), np.array(cost["B"])
    print(f"{args.mode} {args.arg}: {b.particles.n} particles, {args.blocks} x {args.per} steps")
    what = "wall" if args.wall else "CPU"
    print(f"  A ({args.base}) {what} us per particle-step: median {np.median(ta):.3f}")
    print(f"  B (this tree)  {what} us per particle-step: median {np.median(tb):.3f}")
    print(f"  B/A per block pair: median {np.median(tb / ta):.3f}"
          f" ({(tb / ta).min():.3f} - {(tb / ta).max():.3f}); same state: {same}")  # fmt: skip
    # the medians hardly see the rare blocks with an AMG build (tens of steps' worth);
    # the totals count them, as a run does
    print(f"  B/A in total: {tb.sum() / ta.sum():.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
