"""One collision on 1 and 2 MPI ranks, and two collisions run in parallel against one after the other on 2 ranks.

For each radius: seeds 1..K, each collided at ``--velocity`` on 1 rank and on 2 ranks (alternating, so a slow spell
of the machine hits both), wall times and e_cm side by side, the speed-up (median over seeds, 1 rank / 2 ranks) and
the largest |e_cm(2 ranks) - e_cm(1 rank)| next to the seed-to-seed std of e_cm: the two must agree within it.
For the large radius only the thermostat stage is timed (``--large-steps`` NVT steps with the registry hold, the
same per-step work as the NVE stage): a whole collision there takes ~20 min on one rank. Then the short case of
issue 29 (``--short-radius`` 10, v = 0.5, seed 3, ``--short-steps`` 2,000 NVT, ``--pairs`` alternating pairs of
1 and 2 ranks: ``wall_seconds`` and the speed-up of each pair) and what a launch costs before LAMMPS starts
(``mpiexec -n 2`` of an empty Python, and of one that imports what a rank imports: the launch and each rank's
start-up). Last, the rule of ``share_cores``: two collisions at once on one rank each against the same two one
after the other on 2 ranks.

    python workflows/benchmarks/ranks.py [--radii 6.5,8,11.4] [--seeds 3] [--large-radius 29.4] [--large-steps 2000]
        [--short-radius 10] [--short-steps 2000] [--pairs 3] [--split-radius 8]

Units: LJ (sigma, sigma/tau); times in wall seconds.
"""
from __future__ import annotations

import argparse
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import ase.io

from multiscale.atomistic import colliding_pair, run_collision
from multiscale.atomistic.thermalization import thermalize
from multiscale.atomistic.ranks import mpiexec, on_ranks

sys.path.insert(0, str(Path(__file__).resolve().parent))
from collision_vs_raw_lammps import raw_script  # noqa: E402 - the same raw input as the serial benchmark


def _timed(fn, *args, **kwargs):
    t0 = time.perf_counter()
    value = fn(*args, **kwargs)
    return value, time.perf_counter() - t0


def raw_speedup(radius: float, velocity: float, nve_steps: int) -> float:
    """The same thermostat + NVE steps as a plain LAMMPS input (``lmp -in``) on 1 and 2 ranks: LAMMPS's own
    speed-up on this pair and this machine, the ceiling for the toolkit's."""
    tmp = Path(tempfile.mkdtemp(prefix="ranks-raw-"))
    ase.io.write(tmp / "pair.data", colliding_pair(radius), format="lammps-data", specorder=["Ar", "Kr"])
    (tmp / "in.raw").write_text(raw_script(tmp / "pair.data", velocity, 1, 10_000, nve_steps, 0.005, 0.02))
    lmp = Path(sys.prefix) / "bin" / "lmp"
    times = []
    for n in (1, 2):
        t0 = time.perf_counter()
        subprocess.run([str(mpiexec()), "-n", str(n), str(lmp), "-in", "in.raw", "-log", "none", "-screen", "none"],
                       cwd=tmp, check=True)
        times.append(time.perf_counter() - t0)
    print(f"R = {radius:5.1f}  raw LAMMPS (lmp -in, same steps): 1 rank {times[0]:.1f} s, 2 ranks {times[1]:.1f} s, "
          f"speed-up {times[0] / times[1]:.2f}", flush=True)
    return times[0] / times[1]


def compare_radius(radius: float, velocity: float, seeds: int) -> dict:
    """Seeds 1..seeds on 1 and 2 ranks; prints a row per run and returns the summary of this radius."""
    rows = []
    for seed in range(1, seeds + 1):
        one, t1 = _timed(run_collision, radius, velocity, seed=seed, ranks=1)
        two, t2 = _timed(run_collision, radius, velocity, seed=seed, ranks=2)
        rows.append((seed, t1, t2, one.restitution_cm, two.restitution_cm))
        print(f"R = {radius:5.1f}  seed {seed}: 1 rank {t1:7.1f} s  e_cm {one.restitution_cm:.6f} | 2 ranks "
              f"{t2:7.1f} s  e_cm {two.restitution_cm:.6f}  speed-up {t1 / t2:.2f}", flush=True)
    e1 = [r[3] for r in rows]
    raw = raw_speedup(radius, velocity, round(one.stop_time / 0.005))
    return {"radius": radius, "n_per_particle": len(colliding_pair(radius)) // 2, "raw_speedup": raw,
            "speedup": statistics.median(r[1] / r[2] for r in rows),
            "max_rank_difference": max(abs(r[4] - r[3]) for r in rows),
            "seed_std": statistics.stdev(e1) if len(e1) > 1 else float("nan")}


def compare_thermostat(radius: float, steps: int) -> float:
    """Wall time of ``steps`` thermostat steps at ``radius`` on 1 and 2 ranks; returns the speed-up."""
    pair = colliding_pair(radius)
    _, t1 = _timed(thermalize, pair, steps=steps, seed=1)
    _, t2 = _timed(on_ranks, 2, thermalize, pair, steps=steps, seed=1)
    print(f"R = {radius:5.1f} ({len(pair)} atoms), {steps} thermostat steps: 1 rank {t1:.1f} s, 2 ranks {t2:.1f} s, "
          f"speed-up {t1 / t2:.2f}", flush=True)
    return t1 / t2


def compare_short(radius: float, velocity: float, steps: int, pairs: int) -> list[float]:
    """``pairs`` alternating runs on 1 and 2 ranks of one short collision (seed 3, ``steps`` NVT); the speed-ups."""
    speedups = []
    for _ in range(pairs):
        t1 = run_collision(radius, velocity, seed=3, thermostat_steps=steps, ranks=1).wall_seconds
        t2 = run_collision(radius, velocity, seed=3, thermostat_steps=steps, ranks=2).wall_seconds
        speedups.append(t1 / t2)
        print(f"R = {radius:5.1f}, v = {velocity:g}, seed 3, {steps} NVT: 1 rank {t1:.2f} s, 2 ranks {t2:.2f} s, "
              f"speed-up {t1 / t2:.2f}", flush=True)
    return speedups


def launch_cost(repeats: int = 3) -> tuple[float, float]:
    """Median wall seconds of ``mpiexec -n 2`` running an empty Python, and one importing what a collision rank
    imports (``multiscale.atomistic.collision``): the launch, and the launch with each rank's start-up."""
    def timed(code: str) -> float:
        t0 = time.perf_counter()
        subprocess.run([str(mpiexec()), "-n", "2", sys.executable, "-c", code], check=True)
        return time.perf_counter() - t0
    empty = statistics.median(timed("pass") for _ in range(repeats))
    rank = statistics.median(timed("import multiscale.atomistic.collision") for _ in range(repeats))
    print(f"mpiexec -n 2: empty Python {empty:.2f} s, with a rank's imports {rank:.2f} s (median of {repeats})",
          flush=True)
    return empty, rank


def _one_rank_run(radius: float, velocity: float, seed: int) -> float:
    return run_collision(radius, velocity, seed=seed).restitution_cm


def compare_split(radius: float, velocity: float) -> tuple[float, float]:
    """Two collisions (seeds 1, 2): at once on one rank each, and one after the other on 2 ranks; wall seconds."""
    t0 = time.perf_counter()
    with ProcessPoolExecutor(2, max_tasks_per_child=1) as pool:  # a fresh process per LAMMPS run, as the runner
        list(pool.map(_one_rank_run, [radius] * 2, [velocity] * 2, [1, 2]))
    parallel = time.perf_counter() - t0
    t0 = time.perf_counter()
    for seed in (1, 2):
        run_collision(radius, velocity, seed=seed, ranks=2)
    ranked = time.perf_counter() - t0
    print(f"R = {radius:5.1f}, two collisions: in parallel on 1 rank each {parallel:.1f} s, one after the other on "
          f"2 ranks {ranked:.1f} s (ratio {ranked / parallel:.2f})", flush=True)
    return parallel, ranked


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--radii", default="6.5,8,11.4", help="comma-separated radii, sigma")
    ap.add_argument("--velocity", type=float, default=1.0, help="relative speed, sigma/tau")
    ap.add_argument("--seeds", type=int, default=3, help="thermal seeds per radius")
    ap.add_argument("--large-radius", type=float, default=29.4, help="radius timed on the thermostat only (0: skip)")
    ap.add_argument("--large-steps", type=int, default=2000, help="thermostat steps timed at the large radius")
    ap.add_argument("--short-radius", type=float, default=10.0, help="radius of the short case (0: skip)")
    ap.add_argument("--short-steps", type=int, default=2000, help="thermostat steps of the short case")
    ap.add_argument("--pairs", type=int, default=3, help="alternating 1- and 2-rank pairs of the short case")
    ap.add_argument("--split-radius", type=float, default=8.0, help="radius of the parallel-vs-ranks check (0: skip)")
    args = ap.parse_args()
    print(f"# {platform.processor() or platform.machine()}, {platform.python_version()}")
    summaries = [compare_radius(float(r), args.velocity, args.seeds) for r in args.radii.split(",") if r.strip()]
    print("\n| R (sigma) | atoms per particle | speed-up, 2 ranks | raw LAMMPS speed-up | toolkit / raw | "
          "max abs(e_cm(2) - e_cm(1)) | seed std of e_cm |")
    print("|---|---|---|---|---|---|---|")
    for s in summaries:
        print(f"| {s['radius']:g} | {s['n_per_particle']} | {s['speedup']:.2f} | {s['raw_speedup']:.2f} | "
              f"{s['speedup'] / s['raw_speedup']:.2f} | {s['max_rank_difference']:.1e} | {s['seed_std']:.3f} |")
    if args.large_radius > 0:
        compare_thermostat(args.large_radius, args.large_steps)
    if args.short_radius > 0:
        compare_short(args.short_radius, 0.5, args.short_steps, args.pairs)
    launch_cost()
    if args.split_radius > 0:
        compare_split(args.split_radius, args.velocity)


if __name__ == "__main__":
    main()
