"""Two run folders give the same numbers, bit for bit: ``summary.json`` (every value but
wall times), ``gauges.csv``, ``case.toml``, every ``.vtu`` array, the figure names.

    python validation/same_numbers.py BEFORE AFTER [--new KEY]...

``--new KEY``: a summary field, case table (or ``table.key``, one setting), or figure that
only AFTER has (a new measurement, a new setting at its default): it is left out of the comparison, and must not
be in BEFORE.

Exit 0 when equal; otherwise each difference on one line and exit 1.  Used to prove that
a change that does not touch the physics (the case kinds as plugins) leaves every number
where it was.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

#: keys whose values are expected to differ between two runs of one case (wall clock)
IGNORED = {"wall_seconds"}


def _walk(a, b, path: str, out: list[str]) -> None:
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k in IGNORED:
                continue
            if k not in a or k not in b:
                out.append(f"{path}.{k}: only in {'after' if k in b else 'before'}")
            else:
                _walk(a[k], b[k], f"{path}.{k}", out)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{path}: length {len(a)} != {len(b)}")
        for i, (x, y) in enumerate(zip(a, b, strict=False)):
            _walk(x, y, f"{path}[{i}]", out)
    elif a != b and not (a != a and b != b):  # NaN == NaN here
        out.append(f"{path}: {a!r} != {b!r}")


def _without_tables(text: str, tables: set[str]) -> str:
    """TOML text less the tables named (each from its [name] line to the next table) and
    the keys named ``table.key`` (that line of that table)."""
    keys = {tuple(t.split(".", 1)) for t in tables if "." in t}
    out, skip, table = [], False, ""
    for line in text.splitlines():
        if line.startswith("["):
            table = line.strip("[] ")
            skip = table in tables
        key = line.split("=", 1)[0].strip()
        if not skip and (table, key) not in keys:
            out.append(line)
    return "\n".join(out).rstrip()


def compare(before: Path, after: Path, new: set[str] = frozenset()) -> list[str]:
    out: list[str] = []
    sa = json.loads((before / "summary.json").read_text())
    sb = json.loads((after / "summary.json").read_text())
    out += [f"summary.{k}: said to be new, but BEFORE has it" for k in sorted(new & set(sa))]
    _walk(sa, {k: v for k, v in sb.items() if k not in new}, "summary", out)
    for name in ("gauges.csv", "case.toml"):
        pa, pb = before / name, after / name
        if pa.exists() != pb.exists():
            out.append(f"{name}: exists in one folder only")
        elif name == "case.toml" and pa.exists():
            a, b = pa.read_text(), _without_tables(pb.read_text(), set(new))
            out += [
                f"case.toml: {k} said to be new, but BEFORE has it"
                for k in sorted(new)
                if _without_tables(a, {k}) != a.rstrip()
            ]
            if a.rstrip() != b:
                out.append(f"{name}: differs")
        elif pa.exists() and pa.read_bytes() != pb.read_bytes():
            out.append(f"{name}: differs")
    import meshio

    vtus = sorted(p.name for p in before.glob("*.vtu"))
    if vtus != sorted(p.name for p in after.glob("*.vtu")):
        out.append("vtu files differ in name")
    for name in (n for n in vtus if (after / n).exists()):
        ma, mb = meshio.read(before / name), meshio.read(after / name)
        if not np.array_equal(ma.points, mb.points):
            out.append(f"{name}: points differ")
        for key in ma.point_data:
            other = mb.point_data.get(key)
            if other is None or not np.array_equal(ma.point_data[key], other, equal_nan=True):
                out.append(f"{name}: {key} differs")
    figs = {p.name for p in (before / "figures").glob("*.png")}
    figs_after = {p.name for p in (after / "figures").glob("*.png")}
    if figs - figs_after or (figs_after - figs) - set(new):
        out.append(f"figures differ: {sorted(figs ^ figs_after)}")
    return out


def main(argv: list[str]) -> int:
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("before", type=Path)
    parser.add_argument("after", type=Path)
    parser.add_argument("--new", action="append", default=[], metavar="KEY")
    args = parser.parse_args(argv[1:])
    before, after = args.before, args.after
    diffs = compare(before, after, set(args.new))
    for line in diffs:
        print(line)
    n = len(list(before.glob("*.vtu")))
    same = "the same numbers" if not diffs else f"{len(diffs)} differences"
    extra = f"; new: {', '.join(args.new)}" if args.new else ""
    print(f"{before} vs {after}: {same} ({n} vtu snapshots compared{extra})")
    return 1 if diffs else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
