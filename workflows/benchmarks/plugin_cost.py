"""What the msgran plugin costs against LAMMPS's own pair granular (issue 24).

    python workflows/benchmarks/plugin_cost.py [--side 10] [--steps 5000] [--repeats 2]

An adhesive cluster of side^3 spheres (d in [0.98, 1.02], density 6/pi: m = 1 at d = 1) on a jittered cubic lattice
of spacing 1, moving down at 1 d/sqrt(d/g) (plus random velocities, sd 0.1, and spins) onto a flat wall z = 0 that
its lowest layer touches from the first step, in a non-periodic box. The report regime's JKR law (E = 1e6, nu = 0.3,
gamma = 36.6, eta = 20) with Mindlin friction and SDS rolling and twisting is run ``steps`` steps of dt = 2e-4 with
``pair_style granular`` + ``fix wall/gran`` and with ``pair_style msgran`` + ``fix msgran/wall`` given a one-entry
(flat) eta table, in the same process on one rank, the two alternating ``repeats`` times (the best time of each is
kept). Prints each run's wall time, the overlapping neighbours per sphere at its end, and ``ratio msgran / granular =
X``. DEM reduced units; about 10 s at the defaults.
"""
from __future__ import annotations

import argparse
import math
import time

import numpy as np

from multiscale.lammps import Engine, new_instance, number
from multiscale.laws import ContactModel, DampingTable, FlatWall, RollingSDS, TwistingSDS
from multiscale.mesoscale.material import REPORT_REGIME

ETA = 20.0
#: The law of both runs: pair granular's, and the plugin's with a flat (one-entry) eta table.
GRANULAR = ContactModel.from_material(REPORT_REGIME, damping=ETA, friction=0.3, tangential_damping_ratio=0.5,
                                      rolling=RollingSDS(2000.0, 5.0, 0.05), twisting=TwistingSDS(1000.0, 2.0, 0.02))
PLUGIN = GRANULAR.with_damping(DampingTable((1.0,), (ETA,)))


def _cluster(eng: Engine, side: int, seed: int = 1) -> None:
    """side^3 spheres, jittered lattice of spacing 1 (atom IDs in lattice order), the lowest layer on z = 0."""
    rng = np.random.default_rng(seed)
    grid = np.stack(np.meshgrid(*[np.arange(side)] * 3, indexing="ij"), -1).reshape(-1, 3) + 0.5
    x = grid + rng.uniform(-0.005, 0.005, grid.shape)
    v = rng.normal(0.0, 0.1, x.shape) + np.array([0.0, 0.0, -1.0])
    eng.command("units lj", "atom_style sphere", "atom_modify map array", "boundary m m m",
                f"region box block -1 {side + 1} -1 {side + 1} 0 {side + 1}", "create_box 1 box")
    eng.create_atoms(x, v)
    eng.scatter("radius", 0.5 * rng.uniform(0.98, 1.02, len(x)))
    eng.command(f"set type 1 density {number(6.0 / math.pi)}")
    eng.scatter("omega", rng.normal(0.0, 1.0, x.shape), width=3)


def timed_run(style: str, side: int, steps: int) -> tuple[float, float]:
    """(wall seconds of ``run steps``, overlapping sphere neighbours per sphere at the end) with ``style`` ("granular":
    pair granular and fix wall/gran, or "msgran": pair msgran and fix msgran/wall)."""
    law = GRANULAR if style == "granular" else PLUGIN
    wall = FlatWall(law, z=0.0)
    with Engine(new_instance(), f"plugin cost {style}") as eng:
        _cluster(eng, side)
        law.install(eng)
        wall.install(eng)
        eng.command("neighbor 0.2 bin", "neigh_modify delay 0 every 1 check yes",
                    "fix integrate all nve/sphere", f"timestep {number(2e-4)}", "run 0")
        start = time.perf_counter()
        eng.command(f"run {steps}")
        seconds = time.perf_counter() - start
        eng.command("compute n all contact/atom", "run 0")
        return seconds, float(np.sum(eng.gather_compute("n"))) / eng.natoms()


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--side", type=int, default=10, help="spheres per box edge (side^3 spheres)")
    parser.add_argument("--steps", type=int, default=5000, help="time steps per run")
    parser.add_argument("--repeats", type=int, default=2, help="runs per style, alternating (best time kept)")
    args = parser.parse_args(argv)
    best = {"granular": math.inf, "msgran": math.inf}
    contacts = {}
    for _ in range(args.repeats):
        for style in best:
            seconds, contacts[style] = timed_run(style, args.side, args.steps)
            best[style] = min(best[style], seconds)
            print(f"{style:9s} {args.side ** 3} spheres, {args.steps} steps: {seconds:.3f} s "
                  f"({contacts[style]:.2f} overlapping neighbours per sphere at the end)", flush=True)
    print(f"best: granular {best['granular']:.3f} s, msgran {best['msgran']:.3f} s")
    print(f"ratio msgran / granular = {best['msgran'] / best['granular']:.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
