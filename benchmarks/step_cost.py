"""Cost of one projection step (model.Flume.step) by stage, for still-water tanks and
for any case (a wave: the free surface costs the PPE more iterations than still water).

Run on demand (not a test):

    python benchmarks/step_cost.py [--sizes 10000,40000,160000] [--steps 20] [--json FILE]
    python benchmarks/step_cost.py --physics projection=approximate   # a Physics field
    python benchmarks/step_cost.py --case solitary [--set resolution.dx=0.02] [--end 1.0]

With ``--case`` (a built-in case's name or a TOML file, and ``--set`` overrides) the
case's flume is built and stepped with the run's adaptive time step (eq. 20, as
``isphflume run`` does, without its outputs) from t = 0 to ``--end`` (s; default the
case's end time); the table is the same per-stage one, over all those steps (the
first AMG build included, as in a run).

``--kernels`` adds, for each row, where the time went below the stages: the wall time
per step (ms, inclusive: a stage method includes the kernels it calls) and the calls a
step of every Flume stage method, every public function of sph.operators, sph.surface,
sph.walls, sph.consistent and sph.fused, the neighbour search's and the PPE assembly's
numba passes, the Krylov solver's pieces and the exact projection's
(reprojection.exact_projection, ppe_source.divergence_source, ExactPairs.build,
.operator_rows and .divergence), slowest first.  The wrappers cost about a
microsecond a call: the row's own times are then a little higher.

Besides the wall time a row gives the CPU time per particle-step (``cpu``: all threads
together; with one thread the steadier number on a shared machine) and the memory per
particle: ``B/p``, the growth of the process's peak resident set over its size before
the row's flume was built (after the warm-up), divided by the particle count (sizes run from small to
large, so each row's peak is its own).  ``faults`` is the minor page faults a step
(memory the step touches for the first time: ``isphflume.memory`` keeps freed memory in
the process because each cost tens of microseconds here; run with
``ISPHFLUME_KEEP_FREED_MEMORY=0`` to see the step without it).

Each size is a hydrostatic tank (geometry.hydrostatic_tank) two depths long, with walls
two cells above the water and three dummy layers, its depth chosen so that the total
particle count (fluid + wall + dummy) is closest to the size asked for; dx = 0.01 m,
h = 1.3 dx, all other Physics and PressureSolver settings their defaults (``--physics
FIELD=VALUE`` sets a Physics field: ``projection=approximate`` times the paper's
projection, the default being the exact one since session 18).  A small tank
is stepped first so that numba's compilation is not timed.  Every step uses the fixed
dt = 0.1 sqrt(h / g) (the force coefficient of eq. 20 until 3a2ca13, kept so that the
rows compare with earlier stops').  ``--warm N`` takes N
untimed steps of each tank first (its first AMG build among them): the rows are then
the steady step's cost, which a run pays between its rare rebuilds; with the default 0
a 10-step row is mostly the build.  This script times; it does not judge the physics: a step that
raises is reported in the table and the size is abandoned, and so is a size whose
steps have taken longer than --max-seconds (default 60 s; an unstable solve can take
500 iterations a step).
"""

from __future__ import annotations

import argparse
import collections
import contextlib
import functools
import json
import math
import resource
import time

# isphflume first: it pins BLAS to one thread before numpy loads it (pyamg's set-up on
# OpenBLAS's threads beside another job took 0.5-2.4 s a build instead of 0.07-0.1 s)
import isphflume  # noqa: F401

# isort: split
import numpy as np

from isphflume.geometry import hydrostatic_tank
from isphflume.model import Flume, Physics
from isphflume.sph.pressure_solver import PressureSolver

DX = 0.01
LAYERS = 3
STAGES = ("neighbours", "operators", "ppe_assembly", "ppe_solve", "update")


@contextlib.contextmanager
def kernel_clock():
    """Time every call of the step's stage methods and kernels (see --kernels) while
    inside; yields the {name: [seconds, calls]} it fills.  Module attributes are
    patched and restored (callers look them up at call time)."""
    import isphflume.model as model
    import isphflume.ppe_source as ppe_source
    import isphflume.pressure_stage as pressure_stage
    import isphflume.regions as regions
    import isphflume.reprojection as reprojection
    from isphflume.sph import (
        consistent,
        exact_pairs,
        fused,
        krylov,
        multigrid,
        neighbours,
        operators,
        ppe,
        pressure_solver,
        surface,
        walls,
    )

    table = collections.defaultdict(lambda: [0.0, 0])
    patched = []

    def wrap(owner, name, label):
        f = getattr(owner, name)

        @functools.wraps(f)
        def timed(*args, **kwargs):
            t0 = time.perf_counter()
            try:
                return f(*args, **kwargs)
            finally:
                entry = table[label]
                entry[0] += time.perf_counter() - t0
                entry[1] += 1

        patched.append((owner, name, f))
        setattr(owner, name, timed)

    for mod in (operators, surface, walls, consistent, fused):
        for name in getattr(mod, "__all__", ()) or dir(mod):
            obj = getattr(mod, name, None)
            mine = getattr(obj, "__module__", None) == mod.__name__
            if mine and callable(obj) and not isinstance(obj, type) and not name.startswith("_"):
                wrap(mod, name, f"{mod.__name__.rsplit('.', 1)[-1]}.{name}")
    for name in ("find_neighbours", "eq15_gradient"):
        wrap(model, name, name)
    wrap(pressure_stage, "assemble", "assemble")  # the solve stage's module
    wrap(regions, "free_surface", "free_surface")  # the classify stage's module
    for name in ("_bin", "_count", "_fill"):
        wrap(neighbours, name, f"neighbours.{name}")
    for name in ("_row_counts", "_fill"):
        wrap(ppe, name, f"ppe.{name}")
    wrap(pressure_solver.PressureSolver, "_amg", "PressureSolver._amg (AMG build)")
    for name in ("bicgstab", "gmres", "cg", "residual", "dot", "matvec"):
        wrap(krylov, name, f"krylov.{name}")
    wrap(multigrid.VCycle, "apply", "multigrid.VCycle.apply")
    # the row above counts (and times, nested) every level's call of the recursion; this
    # one only the whole V-cycles, the preconditioner's applications
    vcycle_apply = multigrid.VCycle.apply

    def whole_vcycle(self, b, level=0):
        if level:
            return vcycle_apply(self, b, level)
        t0 = time.perf_counter()
        try:
            return vcycle_apply(self, b, level)
        finally:
            entry = table["multigrid.VCycle.apply (whole cycles)"]
            entry[0] += time.perf_counter() - t0
            entry[1] += 1

    patched.append((multigrid.VCycle, "apply", vcycle_apply))
    multigrid.VCycle.apply = whole_vcycle
    wrap(krylov.CSR, "diagonal_inverse", "krylov.CSR.diagonal_inverse")
    # the exact projection's pair coefficients and their operator (sph.exact_pairs)
    for name in ("build", "operator_rows", "divergence"):
        wrap(exact_pairs.ExactPairs, name, f"ExactPairs.{name}")
    wrap(reprojection, "exact_projection", "reprojection.exact_projection")
    wrap(ppe_source, "divergence_source", "ppe_source.divergence_source")
    for name, obj in list(vars(model.Flume).items()):
        if callable(obj) and not name.startswith("__") and name not in ("step",):
            wrap(model.Flume, name, f"Flume.{name}")
    try:
        yield table
    finally:
        for owner, name, f in reversed(patched):
            setattr(owner, name, f)


def print_kernels(table, steps: int) -> None:
    """The table of :func:`kernel_clock`, per step, slowest first."""
    n = max(steps, 1)
    print(f"{'':>10} {'ms/step':>10} {'calls/step':>10}  (inclusive wall time)")
    for name, (sec, calls) in sorted(table.items(), key=lambda kv: -kv[1][0]):
        if calls:
            print(f"{'':>10} {1e3 * sec / n:>10.3f} {calls / n:>10.1f}  {name}")


def _total(nd: int) -> int:
    nl, nh = 2 * nd, nd + 2
    return nl * nd + (nl + 2 * LAYERS + 2) * (nh + LAYERS + 1) - nl * nh


def tank_for(size: int):
    nd = min(range(2, 2000), key=lambda n: abs(_total(n) - size))
    return hydrostatic_tank(2 * nd * DX, (nd + 2) * DX, nd * DX, DX, LAYERS)


def _faults() -> int:
    """The process's minor page faults so far (memory touched for the first time;
    isphflume.memory says why they are counted)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_minflt


def _peak_rss() -> int:
    """The process's peak resident set so far, bytes (Linux reports kB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def run(
    size: int,
    steps: int,
    max_seconds: float = math.inf,
    warm: int = 0,
    kernels=None,
    physics_overrides: dict | None = None,
) -> dict:
    """``steps`` steps of the still tank of about ``size`` particles at a fixed dt, after
    ``warm`` untimed ones; ``physics_overrides`` (Physics field -> value) change the
    defaults (e.g. ``projection="exact"``)."""
    rss0 = _peak_rss()
    particles = tank_for(size)
    h = 1.3 * DX
    physics = Physics(dx=DX, h=h, **(physics_overrides or {}))
    flume = Flume(particles=particles, physics=physics, solver=PressureSolver())
    dt = 0.1 * math.sqrt(h / physics.gravity)
    for _ in range(warm):
        flume.step(dt)
    return _timed(flume, lambda: dt, lambda done: done < steps, max_seconds, rss0, kernels)


def run_case(
    source: str, overrides: list[str], end: float | None, max_seconds: float, kernels=None
) -> dict:
    """The case's flume from t = 0 to ``end`` (s) with the run's adaptive time step."""
    from isphflume.config import load_case
    from isphflume.simulation import build

    rss0 = _peak_rss()
    case = load_case(source, overrides)
    flume = build(case)
    tm = case.time
    end = tm.end if end is None else end
    eps = 1e-12 * max(1.0, end)

    def dt() -> float:
        return min(flume.stable_dt(tm.cfl, tm.viscous, tm.force, tm.dt_max), end - flume.time)

    return _timed(flume, dt, lambda done: flume.time < end - eps, max_seconds, rss0, kernels)


def _timed(flume, dt, more, max_seconds: float, rss0: int | None = None, kernels=None) -> dict:
    """Step ``flume`` by ``dt()`` while ``more(steps done)``; the row of the table (its
    memory counted from the peak resident set ``rss0``, bytes, or from now).  With
    ``kernels`` (a list) the steps run under :func:`kernel_clock`, whose table is
    appended to it."""
    if kernels is not None:
        with kernel_clock() as table:
            row = _timed(flume, dt, more, max_seconds, rss0)
        kernels.append(dict(table))
        return row
    particles = flume.particles
    rss0 = _peak_rss() if rss0 is None else rss0
    row = {"particles": int(particles.n), "fluid": int(np.sum(flume.fluid)), "steps": 0}
    sums = dict.fromkeys(STAGES, 0.0)
    iters = []
    wall = cpu = 0.0
    faults = 0
    try:
        while more(row["steps"]):
            t0, c0, f0 = time.perf_counter(), time.process_time(), _faults()
            info = flume.step(dt())
            wall += time.perf_counter() - t0
            cpu += time.process_time() - c0
            faults += _faults() - f0
            for k in STAGES:
                sums[k] += info.timings.get(k, 0.0)
            iters.append(info.ppe_iterations)
            row["steps"] += 1
            if wall > max_seconds:
                row["error"] = f"stopped after {row['steps']} steps: over --max-seconds"
                break
    except Exception as exc:  # noqa: BLE001 -- report and go on to the next size
        row["error"] = f"FAILED at step {row['steps'] + 1}: {type(exc).__name__}: {exc}"
    n = max(row["steps"], 1)
    row.update({f"{k}_ms": 1e3 * sums[k] / n for k in STAGES})
    row["total_ms"] = 1e3 * wall / n
    row["us_per_particle_step"] = 1e6 * wall / n / particles.n
    row["cpu_us_per_particle_step"] = 1e6 * cpu / n / particles.n
    row["bytes_per_particle"] = max(_peak_rss() - rss0, 0) / particles.n
    row["page_faults_per_step"] = faults / n
    row["ppe_iterations_mean"] = float(np.mean(iters)) if iters else float("nan")
    row["amg_builds"] = flume.solver.builds
    return row


def _physics_value(kv: str) -> tuple[str, object]:
    """``FIELD=VALUE`` -> (field, value), the value typed as Physics's default is."""
    import dataclasses

    key, _, text = kv.partition("=")
    fields = {f.name: f for f in dataclasses.fields(Physics)}
    if key not in fields:
        raise SystemExit(f"--physics {kv}: Physics has no field {key!r}")
    default = fields[key].default
    kind = type(default) if isinstance(default, int | float | bool) else str
    if kind is bool:
        return key, text.lower() in ("1", "true", "yes")
    return key, kind(text)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="10000,40000,160000")
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--max-seconds", type=float, default=60.0, help="per size; then stop")
    ap.add_argument("--warm", type=int, default=0, help="untimed steps of each tank first")
    ap.add_argument("--json", default=None, help="write the rows to this file")
    ap.add_argument("--case", default=None, help="a built-in case or TOML file instead")
    ap.add_argument("--set", action="append", default=[], help="KEY=VALUE, with --case")
    ap.add_argument(
        "--physics",
        action="append",
        default=[],
        help="FIELD=VALUE of model.Physics for the still tanks (e.g. projection=exact)",
    )
    ap.add_argument("--end", type=float, default=None, help="with --case: end time, s")
    ap.add_argument(
        "--kernels", action="store_true", help="also each stage method's and kernel's time"
    )
    args = ap.parse_args(argv)
    sizes = [int(s) for s in args.sizes.split(",") if s]
    overrides = dict(_physics_value(kv) for kv in args.physics)

    t0 = time.perf_counter()
    run(600, 3)  # numba compiles (or loads its cache) here
    print(f"warm-up: {time.perf_counter() - t0:.1f} s")

    head = ("particles", "neighb", "operat", "ppe_asm", "ppe_sol", "update", "total",
            "us/p-step", "cpu", "B/p", "ppe_it", "amg_builds", "steps", "faults")  # fmt: skip
    rows = []
    kernels = [] if args.kernels else None
    if args.case is None:
        print(f"ms per step by stage; dt = 0.1 sqrt(h/g) fixed {' '.join(args.physics)}")
        runs = (
            lambda size=size: run(size, args.steps, args.max_seconds, args.warm, kernels, overrides)
            for size in sizes
        )
    else:
        print(f"ms per step by stage; {args.case} {' '.join(args.set)}, adaptive dt")
        runs = [lambda: run_case(args.case, args.set, args.end, args.max_seconds, kernels)]
    print(" ".join(f"{c:>10}" for c in head))
    for go in runs:
        r = go()
        rows.append(r)
        vals = [f"{r['particles']:>10d}"]
        vals += [f"{r[f'{k}_ms']:>10.2f}" for k in STAGES]
        vals += [f"{r['total_ms']:>10.2f}", f"{r['us_per_particle_step']:>10.2f}"]
        vals += [f"{r['cpu_us_per_particle_step']:>10.2f}", f"{r['bytes_per_particle']:>10.0f}"]
        vals += [f"{r['ppe_iterations_mean']:>10.2f}", f"{r['amg_builds']:>10d}"]
        vals += [f"{r['steps']:>10d}", f"{r['page_faults_per_step']:>10.0f}"]
        print(" ".join(vals))
        if "error" in r:
            print(f"{'':>10} {r['error']}")
        if kernels:
            print_kernels(kernels[-1], r["steps"])
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=2)


if __name__ == "__main__":
    main()
