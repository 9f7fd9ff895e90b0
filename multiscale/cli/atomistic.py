"""Atomistic verbs: ``info``, ``collide``, ``adhesion``, ``moments``, ``sweep`` (LJ reduced units: sigma,
sigma/tau, tau, epsilon/kB, epsilon)."""
from __future__ import annotations

import sys
from pathlib import Path

import ase

from .. import __version__
from ..atomistic.adhesion import (DEFAULT_CONTACT_STEPS, DEFAULT_CUTOFF_CROSS, DEFAULT_EPSILON_CROSS,
                                  measure_adhesion, save_adhesion)
from ..atomistic.build import DEFAULT_RADIUS
from ..atomistic.collision import collision_pair, run_collision
from ..atomistic.protocol import (DEFAULT_DT, DEFAULT_REGISTRY, DEFAULT_TEMPERATURE, DEFAULT_THERMOSTAT_STEPS,
                                  REGISTRIES)
from ..atomistic.cost import estimate_collision
from ..atomistic.moments import measure_moments
from ..atomistic.sweep import (DEFAULT_SEEDS, DEFAULT_VELOCITIES, RESTITUTION_ONSET_FRACTION, STRUCTURE_ONSET_RISE,
                               capture_speed, run_sweep, yield_onsets)
from ..atomistic.trajectory import write_frames
from ..errors import ParameterError
from ..io import write_json
from ..lammps import engine_info, lammps_path
from ..provenance import Store
from ..progress import on_terminal, terminal_bar
from ..units import describe_lj_mapping
from .options import Verb, floats, fresh_folder, words


def protocol(sp) -> None:
    """The atomistic protocol options: thermostat target (epsilon/kB), Nose-Hoover steps, time step (tau), registry."""
    sp.add_argument("--temperature", type=float, default=DEFAULT_TEMPERATURE, help="thermostat target, epsilon/kB")
    sp.add_argument("--thermostat-steps", type=int, default=DEFAULT_THERMOSTAT_STEPS,
                    help="Nose-Hoover steps before the collision")
    sp.add_argument("--dt", type=float, default=DEFAULT_DT, help="time step, tau")
    sp.add_argument("--registry", choices=REGISTRIES, default=DEFAULT_REGISTRY,
                    help="thermal: each particle keeps its thermal translation and rotation; held: both held at "
                         "zero through the thermostat (facets aligned)")


def cross(sp) -> None:
    """An attractive LJ cross interaction between the particles (epsilon, sigma); without it WCA."""
    sp.add_argument("--epsilon-cross", type=float, default=None,
                    help="adhesive particles: depth of an LJ cross interaction, epsilon (default: WCA, none)")
    sp.add_argument("--cutoff-cross", type=float, default=None,
                    help=f"its cutoff, above 2^(1/6) sigma (default {DEFAULT_CUTOFF_CROSS:g} with --epsilon-cross)")


def add_info(sp) -> None:
    """The options of ``info``."""


def do_info(args) -> dict:
    """Versions of the package and engines, LAMMPS packages, the LJ unit mapping."""
    return {"multiscale": __version__, "ase": ase.__version__, **engine_info(), "lj_units": describe_lj_mapping()}


def add_collide(sp) -> None:
    """The options of ``collide``."""
    sp.add_argument("--radius", type=float, required=True, help="particle radius, sigma")
    sp.add_argument("--velocity", type=float, required=True, help="relative collision speed, sigma/tau")
    sp.add_argument("--seed", type=int, default=1, help="thermal seed")
    sp.add_argument("--out", help="folder for result.json, budget.csv, log.lammps")
    sp.add_argument("--trajectory", action="store_true",
                    help="also write a LAMMPS dump into --out (trajectory.lammpstrj, MDAnalysis), its ASE twin "
                         "trajectory.extxyz and frames.csv (its per-frame analysis)")
    sp.add_argument("--dry-run", action="store_true",
                    help="print the atom count, memory and estimated wall time; run nothing")
    sp.add_argument("--ranks", type=int, default=1, help="MPI ranks of the one LAMMPS run (1..cores)")
    sp.add_argument("--angle", type=float, default=0.0,
                    help="impact angle from the collision axis, degrees (0 head-on; the result then gains "
                         "restitution_tangential)")
    protocol(sp)
    cross(sp)


def do_collide(args) -> dict:
    """One collision (or its --dry-run estimate); result.json, budget.csv and a trajectory in --out."""
    out = None if args.out is None else Path(args.out)
    if args.trajectory and out is None:
        raise ParameterError("--trajectory", True, "used together with --out DIR (the trajectory goes there)")
    if out is not None:
        lammps_path("--out", fresh_folder("--out", out))  # the log and trajectory paths go to LAMMPS: checked
    if args.dry_run:  # refuses what the run would: every input checked, nothing made
        collision_pair(args.radius, args.velocity, args.seed, args.temperature, args.thermostat_steps, args.dt,
                       args.registry, args.angle, args.epsilon_cross, args.cutoff_cross)
        est = estimate_collision(args.radius, args.velocity, args.thermostat_steps, args.dt, ranks=args.ranks)
        if not args.json:
            print(f"R = {args.radius:g} sigma: {est['n_atoms']} atoms ({est['n_per_particle']} per particle), "
                  f"{est['thermostat_steps']} NVT + ~{est['nve_steps']} NVE steps on {est['ranks']} "
                  f"rank{'s' if est['ranks'] > 1 else ''}: "
                  f"~{est['estimated_seconds']:.0f} s, ~{est['memory_mib']:.0f} MiB ({est['rule']})")
        return est
    kwargs = {}
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        kwargs["log_file"] = out / "log.lammps"
        if args.trajectory:
            kwargs["trajectory"] = out / "trajectory.lammpstrj"
    with terminal_bar("collide", not args.json and args.ranks == 1) as observer:  # a bar on a terminal only
        result = run_collision(args.radius, args.velocity, seed=args.seed, temperature=args.temperature,
                               thermostat_steps=args.thermostat_steps, dt=args.dt, ranks=args.ranks,
                               registry=args.registry, angle=args.angle, epsilon_cross=args.epsilon_cross,
                               cutoff_cross=args.cutoff_cross, observer=observer, **kwargs)
    summary = result.to_dict()
    if out is not None:
        result.save(out, summary)
        if args.trajectory:  # per-frame quantities of the dump, through MDAnalysis
            write_frames(kwargs["trajectory"], out / "frames.csv", args.dt)
        summary["files"] = sorted(str(p) for p in out.iterdir())
    if not args.json:
        print(f"{result.outcome}: e = {result.restitution:.4f} (budget), {result.restitution_cm:.4f} (COM); "
              f"drift {result.energy_drift:.2e}; "
              f"{'reliable' if result.reliable else 'UNRELIABLE: ' + '; '.join(result.warnings)}"
              f"; {result.wall_seconds:.1f} s")
    return summary


def contact_state(sp, epsilon_cross: float | None) -> None:
    """The options of an adhesive pair held in contact (``adhesion``, ``moments``): radius (sigma), the cross
    interaction (epsilon, sigma; required where ``epsilon_cross`` is None), the contact state's thermostat target
    (epsilon/kB) and Nose-Hoover steps."""
    sp.add_argument("--radius", type=float, required=True, help="particle radius, sigma")
    sp.add_argument("--epsilon-cross", type=float, default=epsilon_cross, required=epsilon_cross is None,
                    help="depth of the LJ cross interaction between the particles, epsilon")
    sp.add_argument("--cutoff-cross", type=float, default=DEFAULT_CUTOFF_CROSS,
                    help="its cutoff (shifted there), above 2^(1/6) sigma")
    sp.add_argument("--temperature", type=float, default=DEFAULT_TEMPERATURE,
                    help="thermostat target of the contact state before the quench, epsilon/kB (0: none)")
    sp.add_argument("--contact-steps", type=int, default=DEFAULT_CONTACT_STEPS,
                    help="Nose-Hoover steps (0.005 tau) of the contact state")


def add_adhesion(sp) -> None:
    """The options of ``adhesion``."""
    contact_state(sp, DEFAULT_EPSILON_CROSS)
    sp.add_argument("--seed", type=int, default=1, help="thermal seed of the contact state")
    sp.add_argument("--out", help="folder for adhesion.json and the two quasi-static curves (CSV)")


def do_adhesion(args) -> dict:
    """Work of adhesion, pull-off force and the Tabor parameter from real LAMMPS runs (LJ units)."""
    out = None if args.out is None else Path(args.out)
    if out is not None:
        lammps_path("--out", fresh_folder("--out", out))
    res = measure_adhesion(args.radius, args.epsilon_cross, args.cutoff_cross, args.seed, args.temperature,
                           args.contact_steps)
    summary = {k: v for k, v in res.items() if k not in ("slabs", "particles")}
    summary["slabs"] = {k: v for k, v in res["slabs"].items() if k != "curve"}
    summary["particles"] = {k: v for k, v in res["particles"].items() if k != "curve"}
    if out is not None:
        summary["files"] = save_adhesion(res, out)
    if not args.json:
        print(f"w = {res['work_of_adhesion']:.4f} epsilon/sigma^2 (two (100) half-crystals), pull-off "
              f"{res['pull_off_force']:.3f} epsilon/sigma (R = {res['radius']:g} sigma) = "
              f"{res['pull_off_over_jkr']:.2f} x JKR, {res['pull_off_over_dmt']:.2f} x DMT; Tabor mu = "
              f"{res['tabor']:.3f} ({res['regime']}); E* = {res['effective_modulus']:.1f} epsilon/sigma^3; "
              f"{res['wall_seconds']:.1f} s")
    return summary


def add_moments(sp) -> None:
    """The options of ``moments``."""
    contact_state(sp, None)
    sp.add_argument("--seeds", type=floats, default=[1.0], metavar="S[,S...]",
                    help="thermal seeds of the contact state (1 to 100 different integers)")
    sp.add_argument("--modes", type=words, default=["rolling", "twisting"], metavar="MODE[,MODE]",
                    help="rolling, twisting or both")
    sp.add_argument("--store", help="record store to write the atomistic.moments record to (a sweep's store, for "
                                    "fit-dissipation --moments); one made from the same inputs is reused")
    sp.add_argument("--out", help="folder for moments.json (the result, its record id and store)")


def do_moments(args) -> dict:
    """Critical rolling and twisting moments and the pull-off force of an adhesive pair (LJ units), over seeds."""
    out = None if args.out is None else Path(args.out)
    if out is not None:
        lammps_path("--out", fresh_folder("--out", out))
    if out is not None and args.store is None:
        raise ParameterError("--out", str(out), "given with --store (moments.json names the record it wrote)")
    seeds = [int(s) if float(s).is_integer() else s for s in args.seeds]
    res = measure_moments(args.radius, args.epsilon_cross, args.cutoff_cross, seeds, args.modes,
                          temperature=args.temperature, contact_steps=args.contact_steps,
                          store=None if args.store is None else Store(args.store))
    summary = {"id": res.get("id"), "store": None if args.store is None else str(Path(args.store).resolve()),
               "inputs": res["inputs"], "outputs": res["outputs"], "units": "lj"}
    if out is not None:
        summary["files"] = [str(write_json(out / "moments.json", summary))]
    if not args.json:
        o = res["outputs"]
        print(f"pull-off {o['pull_off_force']['value']:.3f} epsilon/sigma; " + "; ".join(
            f"{m}: M_c = {o[m]['critical_moment']['value']:.3f} epsilon, dM/dtheta = {o[m]['stiffness']['value']:.1f} "
            f"epsilon/rad" + ("" if o[m]["peaked"] else " (not peaked: a lower bound)") for m in res["inputs"]["modes"])
            + (f"; record {res['id'][:16]}" if "id" in res else ""))
    return summary


def add_sweep(sp) -> None:
    """The options of ``sweep``."""
    sp.add_argument("--radius", type=float, default=DEFAULT_RADIUS, help="particle radius, sigma")
    sp.add_argument("--velocities", type=floats, default=list(DEFAULT_VELOCITIES),
                    help="comma-separated speeds, sigma/tau")
    sp.add_argument("--seeds", type=int, default=DEFAULT_SEEDS, help="number of thermal seeds K: seeds 1 to K")
    sp.add_argument("--workers", type=int, default=None, help="worker processes (None: one per core)")
    sp.add_argument("--out", default="results/sweep", help="output folder")
    sp.add_argument("--force", action="store_true", help="rerun collisions even if the record store has them")
    sp.add_argument("--store", default=None, help="record store (default OUT/store): e.g. another sweep's, so that "
                                                  "fit-dissipation --friction-sweeps can name its records")
    sp.add_argument("--independent-states", action="store_true",
                    help="thermalise every (speed, seed) on its own instead of one state per seed")
    sp.add_argument("--ranks", type=int, default=None,
                    help="MPI ranks per run (None: runs in parallel, one rank each, unless fewer runs than cores)")
    sp.add_argument("--angle", type=float, default=0.0,
                    help="oblique impacts at this angle from the collision axis, degrees (the table then gains the "
                         "tangential restitution; fit-dissipation --friction-sweeps measures mu from such sweeps)")
    protocol(sp)
    cross(sp)


def do_sweep(args) -> dict:
    """The e(v) sweep: table, plot, per-run files, onsets (LJ units)."""
    res = run_sweep(args.radius, args.velocities, args.seeds, args.out, workers=args.workers,
                    temperature=args.temperature, thermostat_steps=args.thermostat_steps, dt=args.dt,
                    progress=on_terminal(not args.json), force=args.force, independent_states=args.independent_states,
                    ranks=args.ranks, registry=args.registry, epsilon_cross=args.epsilon_cross,
                    cutoff_cross=args.cutoff_cross, angle=args.angle, store=args.store)
    summary = {"out": str(res.out), "n_runs": len(res.runs), "ran": res.ran, "reused": res.reused,
               "failed": res.failed, "table": res.table, "files": res.files,
               "record": None if res.record is None else res.record["id"], "store": str(res.store),
               "onsets": yield_onsets(res.table), "units": "lj"}
    if args.epsilon_cross is not None:
        summary["capture"] = capture_speed(res.runs)
    if not args.json:
        print(f"{'v_coll':>8} {'e':>7} {'+-std':>7} {'e_cm':>7} {'+-std':>7} {'non-fcc+':>9} {'reliable':>9}")
        for r in res.table:
            sd, sd_cm = (f"{r[k]:7.4f}" if r[k] is not None else f"{'-':>7}" for k in ("restitution_std",
                                                                                      "restitution_cm_std"))
            rise = "-" if r.get("non_fcc_rise_mean") is None else f"{r['non_fcc_rise_mean']:.4f}"
            rise += "*" if r.get("bimodal") else ""
            print(f"{r['velocity']:8.3g} {r['restitution_mean']:7.4f} {sd} {r['restitution_cm_mean']:7.4f} {sd_cm} "
                  f"{rise:>9} {r['n_reliable']:>4}/{r['n_runs']}")
        if any(r.get("bimodal") for r in res.table):
            print("* bimodal: some seeds of that speed went plastic (non-fcc rise above the onset) and others did not")
        on = summary["onsets"]
        print(f"onset of plasticity: from the structure (non-fcc rise > {STRUCTURE_ONSET_RISE:g}) at v = "
              f"{on['structure']}, from e_cm (< {RESTITUTION_ONSET_FRACTION:g} x its slowest value) at v = "
              f"{on['restitution']} sigma/tau")
        if "capture" in summary:
            cap = summary["capture"]
            print(f"capture: every run stuck up to v = {cap['all_stick_below']}, the first escape at v = "
                  f"{cap['first_escape']} sigma/tau")
        print(f"{len(res.runs)} runs ({res.ran} run now, {res.reused} reused from {res.store}), "
              f"{len(res.failed)} failed; files: "
              + ", ".join(res.files.values()))
        for f in res.failed:
            print(f"FAILED v={f['velocity']} seed={f['seed']}: {f['error']} (see {f['run_dir']})", file=sys.stderr)
    return summary


#: The verbs of this group: options, handler, whether a result reports a failure (exit 1).
COMMANDS = {
    "info": Verb(add_info, do_info),
    "collide": Verb(add_collide, do_collide),
    "adhesion": Verb(add_adhesion, do_adhesion),
    "moments": Verb(add_moments, do_moments),
    "sweep": Verb(add_sweep, do_sweep, lambda r: bool(r.get("failed"))),
}

__all__ = ["COMMANDS"]
