"""Wall time of one collision through the toolkit against the same collision as a raw LAMMPS input.

Both run in this process on the same ``lammps`` module: the toolkit's ``run_collision`` (ASE LAMMPSlib set-up, two
LAMMPS instances, chunked NVE with stop checks) and a plain LAMMPS script that reads the same atoms from a data file
and does the same thermostat, velocity set-up, budget sampling and the same number of NVE steps in one ``run``.
Prints the medians and the fastest of the repeats (alternating, so a slow spell of the machine hits both), the ratio
toolkit / raw of the fastest runs (issue 29: at most 1.03; timing noise on a shared VM only ever adds time, so the
fastest run is the estimate of each side's own cost, as ``timeit`` takes it; the ratio of the medians is printed
beside it) and where the toolkit's time went: inside LAMMPS's ``run`` commands, in its other
commands, and on the Python side (build, set-up, stop checks, analyses), each the median over repeats.

    python workflows/benchmarks/collision_vs_raw_lammps.py [--radius 6.5] [--velocity 0.5] [--steps 10000]
        [--repeats 5]
"""
from __future__ import annotations

import argparse
import platform
import statistics
import tempfile
import time
from pathlib import Path

import ase.io
import lammps.core

from multiscale.atomistic import colliding_pair, run_collision
from multiscale.atomistic.budget import BUDGET_COLUMNS
from multiscale.atomistic.potential import pair_commands
from multiscale.lammps import lammps_errors, new_instance
from multiscale.units import lj_to_metal


def raw_script(data_file: Path, velocity: float, seed: int, steps: int, nve_steps: int, dt: float, T: float) -> str:
    t, tdamp, v = lj_to_metal(T, "temperature"), lj_to_metal(100 * dt, "time"), lj_to_metal(velocity / 2, "velocity")
    budget_vars = "\n".join(
        [f"variable v{d}{g} equal vcm(p{g},{d})" for g in (1, 2) for d in "xyz"]
        + [f"variable L{d}{g} equal angmom(p{g},{d})" for g in (1, 2) for d in "xyz"]
        + [f"variable I{c}{g} equal inertia(p{g},{c})" for g in (1, 2) for c in ("xx", "yy", "zz", "xy", "yz", "xz")]
        + [f"variable {c} equal c_{c}" for c in ("ke1", "ke2", "pe1", "pe2", "inter")])
    return f"""
units metal
atom_style atomic
atom_modify map array sort 0 0
boundary m m m
read_data {data_file}
mass * 1.0
{chr(10).join(pair_commands())}
neigh_modify delay 0 every 1 check yes
group p1 type 1
group p2 type 2
timestep {lj_to_metal(dt, 'time'):.17g}
velocity all create {t:.17g} {seed} dist gaussian mom yes rot yes loop geom
fix thermostat all nvt temp {t:.17g} {t:.17g} {tdamp:.17g}
run {steps}
unfix thermostat
velocity p1 zero linear
velocity p1 zero angular
velocity p2 zero linear
velocity p2 zero angular
velocity p1 set NULL NULL {v:.17g} sum yes units box
velocity p2 set NULL NULL {-v:.17g} sum yes units box
compute pe_peratom all pe/atom
compute ke1 p1 ke
compute ke2 p2 ke
compute pe1 p1 reduce sum c_pe_peratom
compute pe2 p2 reduce sum c_pe_peratom
compute inter p1 group/group p2 pair yes kspace no
variable step equal step
{budget_vars}
fix budget all vector 20 {' '.join('v_' + c for c in BUDGET_COLUMNS)}
fix integrate all nve
run {nve_steps}
"""


class CommandClock:
    """Seconds spent in LAMMPS commands, ``run`` apart from the rest, counted while :meth:`install` holds."""

    def __init__(self):
        self.run = self.other = 0.0
        self._command = lammps.core.lammps.command

    def install(self) -> None:
        clock, command = self, self._command

        def timed(lmp, cmd):
            t0 = time.perf_counter()
            try:
                return command(lmp, cmd)
            finally:
                dt = time.perf_counter() - t0
                if cmd.lstrip().startswith("run"):
                    clock.run += dt
                else:
                    clock.other += dt
        lammps.core.lammps.command = timed

    def remove(self) -> None:
        lammps.core.lammps.command = self._command


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--radius", type=float, default=6.5)
    ap.add_argument("--velocity", type=float, default=0.5)
    ap.add_argument("--steps", type=int, default=10_000, help="thermostat steps")
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    dt, T, seed = 0.005, 0.02, 1
    tmp = Path(tempfile.mkdtemp())
    data = tmp / "pair.data"
    ase.io.write(data, colliding_pair(args.radius), format="lammps-data", specorder=["Ar", "Kr"])

    toolkit, raw, in_run, in_other = [], [], [], []
    for _ in range(args.repeats):
        clock = CommandClock()
        clock.install()
        try:
            res = run_collision(args.radius, args.velocity, seed=seed, thermostat_steps=args.steps, dt=dt)
        finally:
            clock.remove()
        toolkit.append(res.wall_seconds)
        in_run.append(clock.run)
        in_other.append(clock.other)
        nve_steps = round(res.stop_time / dt)
        t0 = time.perf_counter()
        lmp = new_instance()
        with lammps_errors("raw benchmark"):
            lmp.commands_string(raw_script(data, args.velocity, seed, args.steps, nve_steps, dt, T))
        lmp.close()
        raw.append(time.perf_counter() - t0)
    tk, rw = statistics.median(toolkit), statistics.median(raw)
    python_side = statistics.median([t - r - o for t, r, o in zip(toolkit, in_run, in_other, strict=True)])
    print(f"machine: {platform.node()} {platform.processor() or platform.machine()}, 1 MPI rank")
    print(f"R = {args.radius} sigma ({res.n_atoms} atoms), v_coll = {args.velocity}, {args.steps} NVT + "
          f"{nve_steps} NVE steps, {args.repeats} repeats")
    print(f"toolkit median {tk:.3f} s, fastest {min(toolkit):.3f} s  (all: {', '.join(f'{x:.3f}' for x in toolkit)})")
    print(f"raw LAMMPS median {rw:.3f} s, fastest {min(raw):.3f} s  (all: {', '.join(f'{x:.3f}' for x in raw)})")
    print(f"toolkit's time: LAMMPS runs {statistics.median(in_run):.3f} s, other LAMMPS commands "
          f"{statistics.median(in_other):.3f} s, Python side {python_side:.3f} s ({python_side / tk:.1%})")
    print(f"ratio of the medians {tk / rw:.3f}")
    print(f"ratio toolkit / raw = {min(toolkit) / min(raw):.3f}  (fastest runs; limit 1.03)")


if __name__ == "__main__":
    main()
