"""What durability costs: one atomic, fsynced write (``multiscale.io.write_atomic``) against the same write with
temp file + rename but no fsync, on the folder given (default a temporary folder on this machine's disk).

A campaign run makes four such writes (its record, its cache entry, its run file, its running marker) and a sweep
collision three; the script prints the cost per write and per run, next to the run times docs/benchmarks.md measures.

    python workflows/benchmarks/fsync_cost.py [--folder DIR] [--writes 300]
"""
from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

from multiscale.io import write_atomic

WRITES_PER_RUN = 4


def _plain(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.plain.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def _time(fn, folder: Path, writes: int, text: str) -> float:
    t0 = time.perf_counter()
    for i in range(writes):
        fn(folder / f"r{i % 50}.json", text)
    return (time.perf_counter() - t0) / writes


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--folder", default=None)
    ap.add_argument("--writes", type=int, default=300)
    args = ap.parse_args()
    text = "x" * 2500  # a typical impact record
    with tempfile.TemporaryDirectory(dir=args.folder) as d:
        folder = Path(d)
        durable = statistics.median(_time(write_atomic, folder, args.writes, text) for _ in range(3))
        plain = statistics.median(_time(_plain, folder, args.writes, text) for _ in range(3))
    print(f"atomic + fsync: {durable * 1e3:.2f} ms per write; temp + rename only: {plain * 1e3:.2f} ms; "
          f"fsync adds {(durable - plain) * 1e3:.2f} ms per write, {(durable - plain) * WRITES_PER_RUN * 1e3:.1f} ms "
          f"per campaign run ({WRITES_PER_RUN} writes)")


if __name__ == "__main__":
    main()
