"""A walkthrough of multiscale from Python, notebook-style: an ASE cluster, e(v), a hand-off, a thrown aggregate.

    python workflows/walkthrough.py [--out walkthrough] [--radius 3] [--velocities 0.1,0.4,0.8,1.2,1.8,2.5]
                                    [--seeds 2] [--spheres 60] [--speed 5]

Each section below is what a user types in a notebook cell; run as a script it does all of them in order, prints
what each gives and writes its files into ``--out``. The defaults are small (R = 3 sigma particles, 60 spheres:
about a minute on 2 cores); the report's scale is R = 6.5-29.4 sigma and 1,000-10,000 spheres.

Units: the atomistic stage is in LJ units, which are ASE's own units here (epsilon = 1 eV, sigma = 1 Angstrom,
m = 1 amu, so ASE's time unit is tau); the mesoscale stage is in DEM reduced units (d, m, sqrt(d/g), the same
mapping: d = 1 Angstrom, m = 1 amu, m g d = 1 eV). ``docs/units.md`` has the details.
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import ase.io
import numpy as np
from ase.cluster import Octahedron
from ase.md.verlet import VelocityVerlet
from ase.optimize import BFGS

from multiscale.atomistic import colliding_pair, collide, lj_calculator, run_sweep, thermalize, to_universe
from multiscale.atomistic.lattice import fcc_lattice_constant
from multiscale.bridge import fit_dissipation, load_handoff
from multiscale.io import write_json
from multiscale.mesoscale import bond_overlap, contact_from, find_fragments, generate, throw
from multiscale.plots import plot_impact, plot_restitution

DEFAULT_VELOCITIES = "0.1,0.4,0.8,1.2,1.8,2.5"


def ase_cluster(out: Path) -> dict:
    """Section 1: an ASE cluster with the report's LJ: energy, forces, a relaxation and a few MD steps, in ASE."""
    cluster = Octahedron("Ar", 5, latticeconstant=fcc_lattice_constant(2.5))  # no cell, one particle
    cluster.set_masses(np.ones(len(cluster)))  # m = 1 amu: LJ units are ASE units
    cluster.calc = lj_calculator(cluster)
    e_start = cluster.get_potential_energy()  # epsilon
    BFGS(cluster, logfile=None).run(fmax=1e-3, steps=500)
    cluster.set_velocities(np.random.default_rng(1).normal(0.0, 0.1, (len(cluster), 3)))  # sigma/tau
    e0 = cluster.get_total_energy()
    VelocityVerlet(cluster, timestep=0.005).run(200)  # dt = 0.005 tau
    drift = abs(cluster.get_total_energy() - e0) / abs(e0)
    ase.io.write(out / "octahedron.extxyz", cluster)
    cluster.calc.clean()
    print(f"1. Octahedron of {len(cluster)} atoms: E = {e_start:.3f} -> {cluster.get_potential_energy():.3f} epsilon "
          f"relaxed; NVE drift {drift:.1e} over 200 ASE steps")
    return dict(atoms=len(cluster), energy_relaxed=cluster.get_potential_energy(), nve_drift=drift)


def one_collision(radius: float, out: Path) -> dict:
    """Section 2: two particles thermalised and collided once, with a progress observer; the trajectory read back
    by ASE and MDAnalysis."""
    pair = colliding_pair(radius)
    ticks = []
    hot = thermalize(pair, temperature=0.02, steps=1000, seed=1, observer=ticks.append, observe_every=250)
    res = collide(hot, 1.0, trajectory=out / "collision" / "trajectory.lammpstrj")
    write_json(out / "collision" / "result.json", res.to_dict())  # what `multiscale collide --out` writes too
    frames = ase.io.read(res.trajectory_extxyz, ":")  # Ar/Kr, masses 1, velocities sigma/tau, info['time'] tau
    universe = to_universe(out / "collision")  # MDAnalysis: Angstrom = sigma, ps = real ps of the metal mapping
    energy = res.atoms.get_potential_energy()  # epsilon, from the final state's SinglePointCalculator
    print(f"2. R = {radius:g} sigma pair ({len(pair)} atoms), {len(ticks)} observer calls while thermalising; at "
          f"1 sigma/tau: {res.outcome}, e = {res.restitution_cm:.3f}; E_pot after {energy:.1f} epsilon; "
          f"{len(frames)} frames in ASE, {len(universe.trajectory)} in MDAnalysis (dt {universe.trajectory.dt:.4g} ps)")
    return dict(restitution_cm=res.restitution_cm, frames=len(frames), universe_frames=len(universe.trajectory),
                kinetic_last_frame=frames[-1].get_kinetic_energy(), kinetic_final=res.atoms.get_kinetic_energy())


def restitution_curve(radius: float, velocities: list[float], seeds: int, out: Path):
    """Section 3: e(v) over speeds and thermal seeds (a sweep: records in a store, resumable)."""
    sweep = run_sweep(radius, velocities, seeds, out / "sweep", thermostat_steps=300, progress=False)
    plot_restitution(sweep.table, out / "restitution.png", title=f"R = {radius:g} sigma")
    print("3. e(v): " + ", ".join(f"{r['velocity']:g}: {r['restitution_cm_mean']:.3f}" for r in sweep.table))
    return sweep


def handoff(sweep, out: Path) -> dict:
    """Section 4: the bridge: fit, scale, calibrate the DEM contact; write and re-read the hand-off file."""
    (out / "handoff.json").unlink(missing_ok=True)  # this walkthrough's own; fit_dissipation refuses to overwrite
    fit_dissipation(sweep.out, out / "handoff.json")
    doc = load_handoff(out / "handoff.json")  # verified: schema, content id, units
    speed = doc["scale"]["speed"]
    print(f"4. hand-off {doc['id'][:12]}: 1 sigma/tau = {speed['value']:.3g} {speed['unit']}, damping table over "
          f"{len(doc['parameters']['damping_coefficients']['value'])} speeds")
    return doc


def thrown_aggregate(doc: dict, n: int, speed: float, out: Path) -> dict:
    """Section 5: an aggregate built at the law's equilibrium overlap, thrown at the wall, drawn."""
    material, law = contact_from(doc)
    aggregate = generate(n, 2.0, 1.3, "pca", seed=1, overlap=bond_overlap(material, law))
    res = throw(aggregate, material, law, speed, wall_adhesion=False, trajectory=out / "impact" /
                "trajectory.lammpstrj")
    frames = ase.io.read(res.trajectory_extxyz, ":")
    plot_impact(frames, labels=res.atoms.arrays["fragment"], path=out / "impact.png")
    sizes = find_fragments(res.atoms).sizes
    print(f"5. {n} spheres at {speed:g} d/sqrt(d/g): {res.outcome}, fragments {sizes.tolist()[:8]}..., "
          f"{len(frames)} frames drawn in {out / 'impact.png'}")
    return dict(outcome=res.outcome, fragments=len(sizes), sizes=sizes.tolist(), fragment_sizes=res.fragment_sizes,
                frames=len(frames))


def main(argv=None) -> dict:
    """Run every section; returns what each gave (LJ and DEM reduced units)."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="walkthrough")
    ap.add_argument("--radius", type=float, default=3.0, help="particle radius, sigma")
    ap.add_argument("--velocities", default=DEFAULT_VELOCITIES, help="relative speeds, sigma/tau")
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--spheres", type=int, default=60)
    ap.add_argument("--speed", type=float, default=5.0, help="impact speed, d/sqrt(d/g)")
    args = ap.parse_args(argv)
    t0, out = time.perf_counter(), Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    result = {"cluster": ase_cluster(out), "collision": one_collision(args.radius, out)}
    sweep = restitution_curve(args.radius, [float(v) for v in args.velocities.split(",")], args.seeds, out)
    doc = handoff(sweep, out)
    result["impact"] = thrown_aggregate(doc, args.spheres, args.speed, out)
    print(f"done in {time.perf_counter() - t0:.0f} s; files in {out}")
    return result


if __name__ == "__main__":
    main()
