"""Compare two output folders of `multiscale pipeline` (or `multiscale tradeoff`) value by value.

Record ids hash the code version, so they differ between two commits by design; absolute paths differ between two
folders (and checkouts: the shipped scene's path); wall times differ between two runs. Everything else (every
number, word and table) must be equal:

    python workflows/same_outputs.py results/before results/after

prints each difference (JSON fields by path, Markdown lines) and exits 1 if there is one beyond ids, paths and
timings (``seconds``, ``wall_seconds``, ``*_s`` fields; "N s" and time stamps in Markdown, ``wall s`` columns).
"""
from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

ID = re.compile(r"\b[0-9a-f]{64}\b")
SCENES = re.compile(r"\S*/multiscale/scenes/")
TIME_KEYS = re.compile(r"(seconds|_s|wall|elapsed|time_to_answer|machine|hours)$")
SECONDS = re.compile(r"\b\d+(\.\d+)? (s|h|min)\b")
STAMP = re.compile(r"\d{4}-\d\d-\d\d \d\d:\d\d( UTC)?")


def _same_text(a: str, b: str, root_a: str, root_b: str) -> bool:
    def norm(text, root):
        return SCENES.sub("SCENES/", ID.sub("ID", text.replace(root, "ROOT")))
    return norm(a, root_a) == norm(b, root_b)


def _walk(x, y, path: str, roots, out: list) -> None:
    if isinstance(x, dict) and isinstance(y, dict):
        for k in sorted(set(x) | set(y)):
            if not TIME_KEYS.search(str(k)):
                _walk(x.get(k), y.get(k), f"{path}.{k}", roots, out)
    elif isinstance(x, list) and isinstance(y, list) and len(x) == len(y):
        for i, (p, q) in enumerate(zip(x, y, strict=True)):
            _walk(p, q, f"{path}[{i}]", roots, out)
    elif isinstance(x, str) and isinstance(y, str):
        if not _same_text(x, y, *roots):
            out.append(f"{path}: {x[:80]!r} != {y[:80]!r}")
    elif x != y:
        out.append(f"{path}: {str(x)[:80]} != {str(y)[:80]}")


def compare(a: Path, b: Path) -> list[str]:
    """Differences between folders ``a`` and ``b`` (JSON and Markdown files, record store excluded)."""
    out, roots = [], (str(a.resolve()), str(b.resolve()))
    files = sorted({p.relative_to(a) for p in a.rglob("*") if p.suffix in (".json", ".md") and "store" not in p.parts})
    for rel in files:
        fa, fb = a / rel, b / rel
        if not fb.exists():
            out.append(f"{rel}: missing in {b}")
        elif rel.suffix == ".json":
            _walk(json.loads(fa.read_text()), json.loads(fb.read_text()), str(rel), roots, out)
        else:
            la, lb = _untimed(fa.read_text()), _untimed(fb.read_text())
            out += [f"{rel}: {p!r} != {q!r}" for p, q in zip(la, lb, strict=False) if not _same_text(p, q, *roots)]
            if len(la) != len(lb):
                out.append(f"{rel}: {len(la)} lines != {len(lb)} lines")
    return out


def _untimed(text: str) -> list[str]:
    """Markdown lines with wall times blanked: "N s" in prose, a date-time stamp, and table columns headed
    ``wall s``."""
    lines, timed = [], []
    for line in text.splitlines():
        if line.startswith("|"):
            cells = line.split("|")
            if any("wall" in c for c in cells):
                timed = [i for i, c in enumerate(cells) if "wall" in c]
            elif not set(line) <= set("|-: "):
                line = "|".join("T" if i in timed else c for i, c in enumerate(cells))
        else:
            timed = []
        lines.append(STAMP.sub("T", SECONDS.sub("T", line)))
    return lines


def main(argv=None) -> int:
    """Entry point: print the differences, exit 1 if any."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("a", type=Path)
    ap.add_argument("b", type=Path)
    args = ap.parse_args(argv)
    diffs = compare(args.a, args.b)
    print("\n".join(diffs) if diffs else f"same outputs: {args.a} and {args.b} (ids, paths and timings aside)")
    return 1 if diffs else 0


if __name__ == "__main__":
    sys.exit(main())
