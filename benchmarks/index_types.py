"""What the index arrays' type costs numba's sparse loops (isphflume.indices): one V-cycle and
one matvec on the paper's PPE matrix with int64, int32 and uint32 indptr and indices.

Run on demand (not a test):

    python benchmarks/index_types.py [--dx 0.008] [--steps 60] [--rounds 6]

The paper's case (h = 0.2 m, eps = 0.3) is built at ``--dx`` and stepped ``--steps``
steps with its adaptive time step, so that the matrix and the AMG hierarchy are a
running wave's; then each index type's V-cycle (the step's own, its finest level
smoothing with that matrix) and matvec are timed in turn, ``--rounds`` times, and the
best of each printed (ms), with whether each gives the same bits as int64's.  Use one
numba thread (``NUMBA_NUM_THREADS=1``) for the steadier number.
"""

from __future__ import annotations

import argparse
import copy
import time

# isphflume first: it pins BLAS to one thread before numpy loads it
import isphflume  # noqa: F401

# isort: split
import numpy as np

from isphflume.builder import build
from isphflume.config import load_case
from isphflume.sph import krylov, multigrid

TYPES = {"int64": np.int64, "int32": np.int32, "uint32": np.uint32}


def _as(m: krylov.CSR, index) -> krylov.CSR:
    return krylov.CSR(m.indptr.astype(index), m.indices.astype(index), m.data, m.shape)


def _vcycle_with(ml: multigrid.VCycle, fine: krylov.CSR, index) -> multigrid.VCycle:
    """A copy of ``ml`` (its levels' matrices in ``index``) smoothing with ``fine``."""
    v = copy.copy(ml)  # its fields, the level lists replaced
    v.A = [_as(fine, index)] + [_as(a, index) for a in ml.A[1:]]
    v.P = [_as(p, index) for p in ml.P]
    v.R = [_as(r, index) for r in ml.R]
    v.dinv = list(ml.dinv)
    return v


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", type=float, default=0.008)
    ap.add_argument("--steps", type=int, default=60)
    ap.add_argument("--rounds", type=int, default=6)
    args = ap.parse_args(argv)
    case = load_case("solitary", [f"resolution.dx={args.dx}"])
    flume, tm = build(case), case.time
    for _ in range(args.steps):
        flume.step(flume.stable_dt(tm.cfl, tm.viscous, tm.force, tm.dt_max))
    fine, ml = flume.solver.last_matrix, flume.solver.last_preconditioner
    if fine is None:
        raise SystemExit("the last step had no PPE to solve")
    b = np.random.default_rng(1).standard_normal(fine.shape[0])
    rows = {}
    for name, index in TYPES.items():
        v, m = _vcycle_with(ml, fine, index), _as(fine, index)
        out = np.empty(m.shape[0])
        rows[name] = [v, m, out, v.apply(b), m.matvec(b, out).copy(), np.inf, np.inf]
    for _ in range(args.rounds):
        for row in rows.values():
            v, m, out = row[:3]
            t0 = time.perf_counter()
            for _ in range(20):
                v.apply(b)
            row[5] = min(row[5], (time.perf_counter() - t0) / 20)
            t0 = time.perf_counter()
            for _ in range(40):
                m.matvec(b, out)
            row[6] = min(row[6], (time.perf_counter() - t0) / 40)
    print(f"paper's case, dx = {args.dx}: {fine.shape[0]} rows, {fine.data.size} entries")
    print(f"{'indices':>8} {'V-cycle ms':>11} {'matvec ms':>10}  same bits as int64")
    ref = rows["int64"]
    for name, row in rows.items():
        same = np.array_equal(row[3], ref[3]) and np.array_equal(row[4], ref[4])
        print(f"{name:>8} {row[5] * 1e3:11.3f} {row[6] * 1e3:10.3f}  {same}")


if __name__ == "__main__":
    main()
