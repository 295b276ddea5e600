"""Put a finished paper-resolution reproduction into docs/ and say how its
numbers differ from the one it replaces.

    python benchmarks/publish_reproduction.py OUT            # compare only
    python benchmarks/publish_reproduction.py OUT --write    # and copy into docs/

OUT is a ``gearsun reproduce --out OUT`` directory. Its numbers.json is
compared leaf by leaf with docs/reproduction/numbers.json: for each top-level
section, how many leaves are equal, how many differ and by how much at most
(relative), timings apart (a run's seconds are never equal). With --write,
OUT/figures/*.png go to docs/figures/full/, OUT/report.md to
docs/reproduction/report.md with its figure links pointing there, and
numbers.json beside it.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import shutil
import sys
from pathlib import Path
from typing import Any

DOCS = Path(__file__).resolve().parent.parent / "docs"
#: Keys whose values are a run's own timings: set apart, never counted as differences.
TIMING = re.compile(r"seconds|per_point|map_500x500|wall|cpu|^table$|ratio_over|_over_log")


def leaves(value: Any, path: str = "") -> dict[str, Any]:
    """Every leaf of a JSON value by its path (``a/b[2]/c``); a list of
    another length than its counterpart stays one leaf."""
    if isinstance(value, dict):
        out: dict[str, Any] = {}
        for k, v in value.items():
            out.update(leaves(v, f"{path}/{k}"))
        return out
    if isinstance(value, list) and value and any(isinstance(v, dict | list) for v in value):
        out = {}
        for i, v in enumerate(value):
            out.update(leaves(v, f"{path}[{i}]"))
        return out
    return {path: value}


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def _relative(a: Any, b: Any) -> float | None:
    """|a - b| / max(|a|, |b|) for two numbers (or equal-length lists of numbers)."""
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        rs = [_relative(x, y) for x, y in zip(a, b, strict=True)]
        return None if any(r is None for r in rs) else max(rs, default=0.0)  # type: ignore[type-var]
    if isinstance(a, bool) or isinstance(b, bool) or a is None or b is None:
        return None if a != b else 0.0
    if isinstance(a, int | float) and isinstance(b, int | float):
        if _same(a, b):
            return 0.0
        if not (math.isfinite(a) and math.isfinite(b)):
            return math.inf
        scale = max(abs(a), abs(b))
        return abs(a - b) / scale if scale else 0.0
    return None


def compare(old: dict[str, Any], new: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """Per top-level section: leaves equal, differing (with the largest
    relative difference and the path where it is), only in one of the two,
    and timings (set apart)."""
    lo, ln = leaves(old), leaves(new)
    out: dict[str, dict[str, Any]] = {}
    for path in sorted(set(lo) | set(ln)):
        section = path.split("/")[1].split("[")[0]
        row = out.setdefault(
            section, {"equal": 0, "differ": 0, "timings": 0, "only_one": [], "largest": 0.0, "at": None}
        )
        if TIMING.search(path.rsplit("/", 1)[-1].split("[")[0]):
            row["timings"] += 1
        elif path not in lo or path not in ln:
            row["only_one"].append(path)
        elif _same(lo[path], ln[path]):
            row["equal"] += 1
        else:
            row["differ"] += 1
            r = _relative(lo[path], ln[path])
            r = math.inf if r is None else r
            if r >= row["largest"]:
                row["largest"], row["at"] = r, path
    return out


def publish(out: Path, docs: Path = DOCS) -> None:
    """Copy a reproduction's figures, report and numbers into ``docs``."""
    figures = docs / "figures" / "full"
    figures.mkdir(parents=True, exist_ok=True)
    for png in sorted((out / "figures").glob("*.png")):
        shutil.copy2(png, figures / png.name)
    report = (out / "report.md").read_text()
    (docs / "reproduction").mkdir(parents=True, exist_ok=True)
    (docs / "reproduction" / "report.md").write_text(report.replace("](figures/", "](../figures/full/"))
    shutil.copy2(out / "numbers.json", docs / "reproduction" / "numbers.json")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out", type=Path, help="a gearsun reproduce output directory")
    ap.add_argument("--docs", type=Path, default=DOCS)
    ap.add_argument("--write", action="store_true", help="copy the run into docs/")
    args = ap.parse_args(argv)
    new_path, old_path = args.out / "numbers.json", args.docs / "reproduction" / "numbers.json"
    for p in (new_path, args.out / "report.md"):
        if not p.is_file():
            print(f"publish_reproduction: {p} is missing: is the run finished?", file=sys.stderr)
            return 2
    new = json.loads(new_path.read_text())
    if old_path.is_file():
        table = compare(json.loads(old_path.read_text()), new)
        print("| section | equal | differ | largest relative difference (where) | timings | in one only |")
        print("|---|---|---|---|---|---|")
        for name, r in table.items():
            where = f"{r['largest']:.2g} ({r['at']})" if r["differ"] else "-"
            print(
                f"| {name} | {r['equal']} | {r['differ']} | {where} | {r['timings']} | {len(r['only_one'])} |"
            )
    if args.write:
        publish(args.out, args.docs)
        print(f"written into {args.docs}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
