"""A 4,096-sphere JKR cluster hitting an adhesive flat wall: toolkit-built run against the same raw LAMMPS input.

The cluster is a simple-cubic 16 x 16 x 16 block of unit spheres at the JKR equilibrium overlap of the report regime
(reduced units; the same spacing for every law, so all 11,520 bonds are in contact), moving at -1 d/tau towards a
wall 0.01 d below it. The toolkit path builds it with
``multiscale.mesoscale`` (Atoms -> LAMMPS ``create_atoms``, contact law, wall, automatic dt); the raw path is a plain
LAMMPS script that makes the same lattice with ``lattice``/``create_atoms`` and the same commands. Both run in this
process on the same lammps module; each is timed from instance creation to the end of the run. Prints the medians,
the ratio (must stay within 1.05) and particle-steps per second for hertz, jkr and jkr + rolling + twisting.

    python workflows/benchmarks/dem_jkr_vs_raw_lammps.py [--steps 2000] [--repeats 3]
"""
from __future__ import annotations

import argparse
import dataclasses
import platform
import statistics
import time

import numpy as np
from ase import Atoms

from multiscale.contact import jkr_equilibrium
from multiscale.lammps import lammps_errors, new_instance
from multiscale.laws import ContactModel, FlatWall, Rolling, Twisting
from multiscale.mesoscale.dem import start_dem
from multiscale.mesoscale.material import REPORT_REGIME
from multiscale.mesoscale.timestep import choose_timestep

N_SIDE, SPEED = 16, 1.0


def laws():
    m = REPORT_REGIME
    base = dict(damping=20.0, friction=0.5)
    return {"hertz": (dataclasses.replace(m, surface_energy=0.0), ContactModel.from_material(
                dataclasses.replace(m, surface_energy=0.0), **base)),
            "jkr": (m, ContactModel.from_material(m, **base)),
            "jkr+rolling+twisting": (m, ContactModel.from_material(
                m, **base, rolling=Rolling(1e4, 10.0, 0.1), twisting=Twisting("sds", 1e4, 10.0, 0.1)))}


def cluster(spacing: float) -> Atoms:
    g = np.arange(N_SIDE) * spacing
    pos = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3) + [0, 0, 0.51]
    atoms = Atoms(f"X{len(pos)}", positions=pos)
    atoms.set_array("radius", np.full(len(pos), 0.5))
    atoms.set_velocities(np.tile([0.0, 0.0, -SPEED], (len(pos), 1)))
    return atoms


def toolkit_run(material, law, steps):
    t0 = time.perf_counter()
    spacing = 1.0 - jkr_equilibrium(REPORT_REGIME.pair_contact()).overlap
    ts = choose_timestep(material.wall_contact(), SPEED)
    eng = start_dem(cluster(spacing), material, law, ts, FlatWall(law, z=0.0))
    eng.run(steps)
    eng.close()
    return time.perf_counter() - t0, ts, spacing


def raw_run(material, law, steps, ts, spacing):
    words = " ".join(law.words())
    script = f"""
units lj
atom_style sphere
atom_modify map array
boundary m m m
lattice sc {spacing ** -3!r}
region block block -0.1 {N_SIDE - 0.5} -0.1 {N_SIDE - 0.5} -0.1 {N_SIDE - 0.5}
region box block -1 {N_SIDE} -1 {N_SIDE} -1 {N_SIDE + 1}
create_box 1 box
create_atoms 1 region block
displace_atoms all move 0 0 0.51 units box
set type 1 diameter 1.0
set type 1 density {6.0 / np.pi!r}
velocity all set 0 0 {-SPEED!r} units box
pair_style granular
pair_coeff * * {words}
comm_modify vel yes
neighbor {ts.skin!r} bin
neigh_modify delay 0 every 1 check yes
fix wall all wall/gran granular {words} zplane 0.0 NULL
fix integrate all nve/sphere
timestep {ts.dt!r}
run {steps}
"""
    t0 = time.perf_counter()
    lmp = new_instance()
    with lammps_errors("raw DEM benchmark"):
        lmp.commands_string(script)
        n = lmp.get_natoms()
    lmp.close()
    return time.perf_counter() - t0, n


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    print(f"machine: {platform.node()} {platform.machine()}, 1 MPI rank; {N_SIDE ** 3} spheres, {args.steps} steps")
    for name, (material, law) in laws().items():
        tk, rw = [], []
        for _ in range(args.repeats):
            t, ts, spacing = toolkit_run(material, law, args.steps)
            tk.append(t)
            t, n = raw_run(material, law, args.steps, ts, spacing)
            rw.append(t)
            assert n == N_SIDE ** 3
        a, b = statistics.median(tk), statistics.median(rw)
        print(f"{name:22s} toolkit {a:7.3f} s  raw {b:7.3f} s  ratio {a / b:.3f}  "
              f"{N_SIDE ** 3 * args.steps / a:,.0f} particle-steps/s (dt = {ts.dt:.3g})")


if __name__ == "__main__":
    main()
