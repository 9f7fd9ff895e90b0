"""Campaign throughput on 1 and on 2 local worker processes (one fresh process per LAMMPS run).

The same campaign (``--n`` spheres, ``--clusters`` random aggregates x the speeds, report-regime contacts) runs
twice into fresh temporary folders, first with 1 worker, then with 2. Prints the wall seconds of each, the speed-up
(the issue asks for >= 1.8 on 2 workers), and the in-worker seconds (aggregate + LAMMPS + fragment checks, summed
over runs) against the campaign's wall time on 1 worker: the difference is the per-run cost of a fresh process.

    python workflows/benchmarks/campaign_workers.py [--n 400] [--clusters 4] [--velocities 1,10]
"""
from __future__ import annotations

import argparse
import os
import platform
import tempfile
import time

from multiscale.mesoscale.campaign import run_campaign


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=400)
    ap.add_argument("--clusters", type=int, default=4)
    ap.add_argument("--velocities", default="1,10")
    args = ap.parse_args()
    speeds = [float(v) for v in args.velocities.split(",")]
    print(f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores; campaign of {args.clusters} "
          f"aggregates x {len(speeds)} speeds, N = {args.n}")
    wall = {}
    for workers in (1, 2):
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            res = run_campaign(args.n, args.clusters, speeds, tmp, workers=workers, progress=False, plots=False)
            wall[workers] = time.perf_counter() - t0
            assert res.ran == args.clusters * len(speeds) and not res.failed
            inside = sum(r["wall_seconds"] for r in res.runs)
            print(f"  {workers} worker(s): {wall[workers]:7.1f} s wall; in-worker simulation {inside:7.1f} s "
                  f"({inside / wall[workers] / workers:.0%} of worker time)")
    print(f"speed-up on 2 workers: {wall[1] / wall[2]:.2f}x")


if __name__ == "__main__":
    main()
