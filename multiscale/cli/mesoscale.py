"""Mesoscale verbs: ``impact`` and ``campaign`` (DEM reduced units: d, d/sqrt(d/g), sqrt(d/g))."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import ase.io

from ..errors import ParameterError, check_reals
from ..lammps import lammps_path
from ..mesoscale.aggregate import DEFAULT_FRACTAL_DIMENSION, DEFAULT_METHOD, DEFAULT_PREFACTOR, METHODS
from ..bridge.rederive import check_tables
from ..mesoscale.campaign import load_params, run_campaign
from ..mesoscale.contact_law import contact_from
from ..mesoscale.dem import read_spheres
from ..mesoscale.equilibrium import check_equilibrium, check_overlaps
from ..mesoscale.impact import throw
from ..mesoscale.impact_settings import DOWN
from ..mesoscale.timestep import CONTACT_FRACTION, DEFAULT_MAX_STEPS
from ..plots import plot_impact
from ..progress import on_terminal, terminal_bar
from ..runner import DASK_TIMEOUT
from .options import Verb, floats, fresh_folder


def impact_options(sp) -> None:
    """The options ``impact`` and ``campaign`` share: hand-off, direction, wall, step budget and levers."""
    sp.add_argument("--params", help="hand-off file (None: the report regime, damping 50, friction 0.5)")
    sp.add_argument("--direction", type=floats, default=list(DOWN),
                    help="X,Y,Z of the impact velocity, towards the wall (z < 0); oblique allowed")
    sp.add_argument("--wall-adhesion", action=argparse.BooleanOptionalAction, default=True,
                    help="JKR adhesion of the wall")
    sp.add_argument("--max-steps", type=int, default=None,
                    help=f"most steps a run may take (None: {DEFAULT_MAX_STEPS:.0e}); longer runs are refused up front")
    sp.add_argument("--contact-fraction", type=float, default=CONTACT_FRACTION,
                    help="time step as a fraction of the impact's Hertz contact time (e.g. 0.05 = t_c/20 or "
                         "0.0667 = t_c/15, the settings of workflows/benchmarks/time_to_answer.py)")
    sp.add_argument("--follow-contacts", action="store_true",
                    help="re-choose the step at each check for the fastest closing contact")
    sp.add_argument("--drop-departed", action="store_true",
                    help="remove fragments that have left for good from LAMMPS and carry them on ballistically")


def integration(args) -> dict:
    """The integration levers of ``impact`` and ``campaign`` as keyword arguments of ``throw``."""
    return dict(contact_fraction=args.contact_fraction, follow_contacts=args.follow_contacts,
                drop_departed=args.drop_departed)


def add_impact(sp) -> None:
    """The options of ``impact``."""
    sp.add_argument("--aggregate", required=True, help="extxyz with radii (multiscale aggregate --out)")
    sp.add_argument("--velocity", type=float, required=True, help="impact speed, d/sqrt(d/g)")
    impact_options(sp)
    sp.add_argument("--out", help="folder for result.json and final.extxyz")
    sp.add_argument("--trajectory", action="store_true",
                    help="also write a LAMMPS dump into --out (trajectory.lammpstrj) and its ASE twin "
                         "trajectory.extxyz")
    sp.add_argument("--figures", action="store_true",
                    help="also draw impact.png into --out: side views of the trajectory coloured by final fragment "
                         "(the report's Figures 6-7; writes the trajectory too)")
    sp.add_argument("--figure-times", type=floats, default=None,
                    help="times of the snapshots, comma-separated, sqrt(d/g) (implies --figures; default: 4 spread "
                         "over the run)")
    sp.add_argument("--any-overlap", action="store_true",
                    help="throw an aggregate whose bonds are not at the law's equilibrium overlap as it is")


def do_impact(args) -> dict:
    """One aggregate thrown at the wall until it settles; result.json, final.extxyz, figures."""
    for flag, given in (("--trajectory", args.trajectory), ("--figures", args.figures),
                        ("--figure-times", args.figure_times is not None)):
        if given and args.out is None:
            raise ParameterError(flag, True, "used together with --out DIR (the files go there)")
    if args.figure_times is not None:
        check_reals("--figure-times", args.figure_times, 0.0, None)
    args.trajectory = args.trajectory or args.figures or args.figure_times is not None  # figures draw its frames
    atoms = read_spheres(args.aggregate, "--aggregate")
    check_overlaps(atoms, "--aggregate")
    doc = check_tables(load_params(args.params))
    material, law = contact_from(doc, parents=False)  # load_params checked the parents
    if not args.any_overlap:
        check_equilibrium(atoms, material, law, "--aggregate")
    out = None if args.out is None else Path(args.out)
    traj = None
    if out is not None:
        lammps_path("--out", fresh_folder("--out", out))  # the trajectory path goes to LAMMPS: checked before
        out.mkdir(parents=True, exist_ok=True)
        traj = out / "trajectory.lammpstrj" if args.trajectory else None
    with terminal_bar("impact", not args.json) as observer:  # a bar on a terminal only
        res = throw(atoms, material, law, args.velocity, direction=args.direction,
                    wall_adhesion=args.wall_adhesion, trajectory=traj, max_steps=args.max_steps, observer=observer,
                    **integration(args))
    summary = res.to_dict()
    if out is not None:
        res.save(out, summary)
        if traj is not None and (args.figures or args.figure_times is not None):
            plot_impact(ase.io.read(res.trajectory_extxyz, ":"), labels=res.atoms.arrays["fragment"],
                        times=args.figure_times, path=out / "impact.png")
            summary["figure"] = str(out / "impact.png")
    if not args.json:
        print(f"{res.outcome}: {len(res.fragment_sizes)} fragment(s), largest {res.largest_fragment}, "
              f"{res.monomers} monomers; dissipated {res.energy_dissipated:.4g} m g d of kinetic "
              f"{res.kinetic_before:.4g} + contact {res.potential_before:.4g} (kinetic alone fell by "
              f"{res.kinetic_loss:.4g}); "
              f"{res.contacts_broken}/{res.contacts_before} bonds broken; stopped at t = {res.stop_time:.4g} "
              f"({res.stop_reason}); {res.wall_seconds:.1f} s")
        for warning in res.warnings:
            print(f"WARNING: {warning}", file=sys.stderr)
    return summary


def add_campaign(sp) -> None:
    """The options of ``campaign``."""
    sp.add_argument("--n", type=int, required=True, help="spheres per aggregate")
    sp.add_argument("--clusters", type=int, required=True, help="random aggregates per speed")
    sp.add_argument("--velocities", type=floats, required=True, help="comma-separated speeds, d/sqrt(d/g)")
    impact_options(sp)
    sp.add_argument("--workers", type=int, default=None, help="worker processes (None: one per core)")
    sp.add_argument("--dask-scheduler", default=None, help="address of a Dask scheduler (needs dask.distributed)")
    sp.add_argument("--dask-timeout", type=float, default=DASK_TIMEOUT, help="seconds to wait for the scheduler")
    sp.add_argument("--fractal-dimension", type=float, default=DEFAULT_FRACTAL_DIMENSION, help="Df")
    sp.add_argument("--prefactor", type=float, default=DEFAULT_PREFACTOR, help="kf of N = kf (Rg/a)^Df")
    sp.add_argument("--method", choices=list(METHODS), default=DEFAULT_METHOD, help="aggregation algorithm")
    sp.add_argument("--out", required=True, help="campaign folder")


def do_campaign(args) -> dict:
    """Aggregates x speeds at the wall; statistics and a report."""
    if args.workers is not None and args.dask_scheduler:
        raise ParameterError("--workers", args.workers, "left out when --dask-scheduler is given")
    check_tables(load_params(args.params))  # the hand-off's tables re-derive from its records (the campaign reads
    # and checks the file again itself)
    res = run_campaign(args.n, args.clusters, args.velocities, args.out, params=args.params, workers=args.workers,
                       dask_scheduler=args.dask_scheduler, fractal_dimension=args.fractal_dimension,
                       prefactor=args.prefactor, method=args.method, wall_adhesion=args.wall_adhesion,
                       direction=args.direction, progress=on_terminal(not args.json), dask_timeout=args.dask_timeout,
                       max_steps=args.max_steps, **integration(args))
    summary = {"out": str(res.out), "runs": len(res.runs), "ran": res.ran, "reused": res.reused,
               "units": "dem_reduced", "retried": res.retried, "failed": res.failed, "alpha_fit": res.alpha_fit,
               "files": res.files,
               "stats": [{k: r[k] for k in ("velocity", "runs", "outcome_probability", "shattering_mean",
                                            "ejected_fragments", "alpha") if k in r} for r in res.stats]}
    if not args.json:
        print(Path(res.files["report"]).read_text())
    return summary


#: The verbs of this group: options, handler, whether a result reports a failure (exit 1).
COMMANDS = {
    "impact": Verb(add_impact, do_impact),
    "campaign": Verb(add_campaign, do_campaign, lambda r: bool(r.get("failed"))),
}

__all__ = ["COMMANDS"]
