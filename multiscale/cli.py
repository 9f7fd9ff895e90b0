"""Command line: ``multiscale <verb>``; ``--json`` prints the result as one JSON object on stdout.

Atomistic verbs take and print LJ reduced units (sigma, sigma/tau, tau, epsilon/kB, epsilon).
"""
from __future__ import annotations

import argparse
import re
import sys
import time
from pathlib import Path

import ase
import ase.io

from . import __version__
from .atomistic.build import DEFAULT_RADIUS
from .atomistic.collision import DEFAULT_DT, DEFAULT_TEMPERATURE, DEFAULT_THERMOSTAT_STEPS, run_collision
from .atomistic.cost import estimate_collision
from .atomistic.trajectory import write_frames
from .atomistic.sweep import (DEFAULT_SEEDS, DEFAULT_VELOCITIES, RESTITUTION_ONSET_FRACTION, STRUCTURE_ONSET_RISE,
                               run_sweep, yield_onsets)
from .bridge.calibration import law_restitution
from .bridge.chain import (DEFAULT_MAX_IMPACT_SPEED, DEFAULT_TARGET, TARGETS,
                           fit_dissipation, handoff_dem_velocity, prov_json, provenance)
from .contact import hertz_max_overlap, recommended_model, sphere_sphere, tabor_parameter
from .contact.tabor import DEFAULT_EQUILIBRIUM_SEPARATION
from .errors import MultiscaleError, ParameterError, check_reals
from .io import to_json, write_json
from .plots import plot_impact
from .progress import on_terminal, terminal_bar
from .provenance import HandoffError, RecordError, Store
from .runner import DASK_TIMEOUT
from .lammps import engine_info, lammps_path
from .mesoscale.aggregate import (DEFAULT_FRACTAL_DIMENSION, DEFAULT_METHOD, DEFAULT_PREFACTOR, METHODS, generate,
                                  write_aggregate)
from .mesoscale.campaign import MAX_IMPACT_SPEED, load_params, run_campaign
from .laws import runnable_models
from .mesoscale.contact_law import bond_overlap, contact_from, damping_table, from_handoff
from .mesoscale.equilibrium import check_equilibrium
from .mesoscale.dem import read_spheres
from .mesoscale.fragments import TOUCH_TOLERANCE, find_fragments
from .mesoscale.impact import DEFAULT_MAX_STEPS, DOWN, throw
from .mesoscale.material import from_si
from .mesoscale.morphology import describe
from .mesoscale.timestep import CONTACT_FRACTION, choose_timestep
from .mesoscale.validation import validate_contact
from .pipeline import format_plan, plan_pipeline, run_pipeline
from .scene import load_scene, shipped_scenes
from .tradeoff import QUICK, run_tradeoff
from .units import DEMUnits, describe_lj_mapping


def _floats(text: str) -> list[float]:
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a comma-separated list of numbers") from None


def _cmd_info(args) -> dict:
    return {"multiscale": __version__, "ase": ase.__version__, **engine_info(), "lj_units": describe_lj_mapping()}


def _cmd_collide(args) -> dict:
    if args.dry_run:
        est = estimate_collision(args.radius, args.velocity, args.thermostat_steps, args.dt, ranks=args.ranks)
        if not args.json:
            print(f"R = {args.radius:g} sigma: {est['n_atoms']} atoms ({est['n_per_particle']} per particle), "
                  f"{est['thermostat_steps']} NVT + ~{est['nve_steps']} NVE steps on {est['ranks']} "
                  f"rank{'s' if est['ranks'] > 1 else ''}: "
                  f"~{est['estimated_seconds']:.0f} s, ~{est['memory_mib']:.0f} MiB ({est['rule']})")
        return est
    out = None if args.out is None else Path(args.out)
    if args.trajectory and out is None:
        raise ParameterError("--trajectory", True, "used together with --out DIR (the trajectory goes there)")
    kwargs = {}
    if out is not None:
        lammps_path("--out", out)  # the log and trajectory paths go to LAMMPS: checked before anything is made
        out.mkdir(parents=True, exist_ok=True)
        kwargs["log_file"] = out / "log.lammps"
        if args.trajectory:
            kwargs["trajectory"] = out / "trajectory.lammpstrj"
    with terminal_bar("collide", not args.json and args.ranks == 1) as observer:  # a bar on a terminal only
        result = run_collision(args.radius, args.velocity, seed=args.seed, temperature=args.temperature,
                               thermostat_steps=args.thermostat_steps, dt=args.dt, ranks=args.ranks,
                               observer=observer, **kwargs)
    summary = result.to_dict()
    if out is not None:
        write_json(out / "result.json", summary)
        result.budget.to_csv(out / "budget.csv")
        if args.trajectory:  # per-frame quantities of the dump, through MDAnalysis
            write_frames(kwargs["trajectory"], out / "frames.csv", args.dt)
        summary["files"] = sorted(str(p) for p in out.iterdir())
    if not args.json:
        print(f"{result.outcome}: e = {result.restitution:.4f} (budget), {result.restitution_cm:.4f} (COM); "
              f"drift {result.energy_drift:.2e}; "
              f"{'reliable' if result.reliable else 'UNRELIABLE: ' + '; '.join(result.warnings)}"
              f"; {result.wall_seconds:.1f} s")
    return summary


def _cmd_sweep(args) -> dict:
    res = run_sweep(args.radius, args.velocities, args.seeds, args.out, workers=args.workers,
                    temperature=args.temperature, thermostat_steps=args.thermostat_steps, dt=args.dt,
                    progress=on_terminal(not args.json), force=args.force, independent_states=args.independent_states,
                    ranks=args.ranks)
    summary = {"out": str(res.out), "n_runs": len(res.runs), "ran": res.ran, "reused": res.reused,
               "failed": res.failed, "table": res.table, "files": res.files,
               "record": None if res.record is None else res.record["id"], "store": str(res.store),
               "onsets": yield_onsets(res.table), "units": "lj"}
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
        print(f"{len(res.runs)} runs ({res.ran} run now, {res.reused} reused from {res.store}), "
              f"{len(res.failed)} failed; files: "
              + ", ".join(res.files.values()))
        for f in res.failed:
            print(f"FAILED v={f['velocity']} seed={f['seed']}: {f['error']} (see {f['run_dir']})", file=sys.stderr)
    return summary


def _cmd_validate_contact(args) -> list[dict]:
    friction, units = args.friction, None
    if args.params:
        material, law = from_handoff(args.params)
        friction = friction if friction is not None else (law.tangential.friction if law.tangential else None)
        header = f"material from the hand-off file {args.params} (reduced units)"
    else:
        missing = [f for f in ("youngs_modulus", "poisson", "diameter", "density") if getattr(args, f) is None]
        if missing:
            raise ParameterError("--" + missing[0].replace("_", "-"), None, "given (or use --params HANDOFF.json)")
        material = from_si(args.youngs_modulus, args.poisson, args.surface_energy, args.diameter, args.density)
        units = DEMUnits(args.diameter, args.density)  # SI values beside the reduced ones
        si = sphere_sphere(args.youngs_modulus, args.poisson, args.diameter / 2, 1.0, args.surface_energy)
        mu = tabor_parameter(si, args.z0) if args.surface_energy > 0 else 0.0
        header = (f"Tabor parameter {mu:.3g} (z0 = {args.z0:g} m): recommends {recommended_model(mu)}; simulating "
                  f"{args.model} in reduced units d = {args.diameter:g} m, "
                  f"m = {material.si['units']['mass_kg']:.4g} kg")
    checks = [c.to_dict(units) for c in validate_contact(material, args.model, friction=friction)]
    if not args.json:
        print(header)
        for c in checks:
            si = "" if units is None or c["unit"] == "1" else \
                f" = {c['simulated_si']:.6g} vs {c['analytic_si']:.6g} {c['unit_si']}"
            print(f"{'PASS' if c['passed'] else 'FAIL'}  {c['name']}: {c['simulated']:.6g} vs {c['analytic']:.6g} "
                  f"{c['unit']}{si} (error {c['relative_error']:.2e}, tolerance {c['tolerance']:g})")
    return checks


def _cmd_aggregate(args) -> dict:
    out = Path(args.out) if args.out else None
    if args.equilibrium:  # the overlap of the law the aggregate will be thrown with (hand-off or report regime)
        if args.overlap != 0.0:
            raise ParameterError("--overlap", args.overlap, "left out with --equilibrium (which sets it)")
        args.overlap = bond_overlap(*contact_from(args.params))
    elif args.params is not None:
        raise ParameterError("--params", args.params, "used together with --equilibrium")
    t0 = time.perf_counter()
    atoms = generate(args.n, args.fractal_dimension, args.prefactor, args.method, args.seed, args.overlap)
    seconds = time.perf_counter() - t0
    m = describe(atoms.positions, atoms.arrays["radius"], args.fractal_dimension, args.prefactor,
                 atoms.info["contact_distance"])
    if out is not None:
        out.parent.mkdir(parents=True, exist_ok=True)
        write_aggregate(atoms, out)
    result = {"n": m.n, "method": args.method, "fractal_dimension": args.fractal_dimension,
              "prefactor": args.prefactor, "seed": args.seed, "overlap": args.overlap,
              "radius_of_gyration": m.radius_of_gyration, "radius_of_gyration_inertia": m.radius_of_gyration_inertia,
              "fractal_law_ratio": m.fractal_law_ratio, "n_components": m.n_components, "max_overlap": m.max_overlap,
              "mean_coordination": m.mean_coordination, "untuned_merges": atoms.info["untuned_merges"],
              "wall_seconds": seconds, "out": None if out is None else str(out), "units": "d = 1 (radius 0.5)"}
    if not args.json:
        print(f"{m.n} spheres ({args.method}): Rg = {m.radius_of_gyration:.4g} d, kf (Rg/a)^Df / N = "
              f"{m.fractal_law_ratio:.6f}, {m.n_components} component(s), max overlap {m.max_overlap:.3g} d, "
              f"mean coordination {m.mean_coordination:.3f}; {seconds:.2f} s" + (f"; written to {out}" if out else ""))
    return result


def _cmd_fragments(args) -> dict:
    atoms = read_spheres(args.file)
    frag = find_fragments(atoms.positions, atoms.arrays["radius"], args.link_distance)
    result = frag.to_dict() | {"file": str(args.file), "units": "the file's length unit (d for DEM files)"}
    if not args.json:
        print(f"{frag.n_fragments} fragment(s) of {int(frag.sizes.sum())} spheres: largest {frag.largest}, "
              f"{frag.monomers} monomers, shattering degree {frag.shattering_degree:.4f}; sizes "
              f"{frag.sizes[:20].tolist()}{' ...' if frag.n_fragments > 20 else ''}")
    return result


def _cmd_fit_dissipation(args) -> dict:
    doc = fit_dissipation(args.sweep_dir, args.out, max_impact_speed=args.max_impact_speed, friction=args.friction,
                          target=args.target)
    if not args.json:
        f, sc = doc["notes"]["fit"], doc["scale"]
        print(f"fit {f['form']}: " + ", ".join(f"{k} = {v:.4g}" for k, v in f["parameters"].items())
              + f" over v = {f['speed_range_sigma_tau'][0]:g}-{f['speed_range_sigma_tau'][1]:g} sigma/tau")
        print(f"scale: E*_atom = {sc['modulus_atomistic']['value']:.4g} epsilon/sigma^3, 1 sigma/tau = "
              f"{sc['speed']['value']:.4g} d/sqrt(d/g), 1 sigma = {sc['length']['value']:.4g} d")
        print("DEM contact vs atomistic e (normal): " + ", ".join(
            f"v {r['velocity_atomistic']:g}: {r['e_dem']:.3f}/{r['e_atomistic']:.3f}"
            for r in doc["restitution_check"]))
        print(f"hand-off {args.out} (id {doc['id']}); fit plot {f['plot']}")
    return doc


def _cmd_check_store(args) -> dict:
    if args.handoff is not None:
        raise ParameterError("HANDOFF", args.handoff, "left out with --check STORE (one or the other)")
    try:
        result = Store(args.check, create=False).check(repair=args.repair)
    except RecordError as err:
        raise ParameterError("--check", args.check, f"a record store folder ({err})") from None
    result["ok"] = args.repair or not (result["bad_records"] or result["bad_cache"])
    if not args.json:
        print(f"store {result['store']}: {result['records']} records, {len(result['bad_records'])} bad, "
              f"{len(result['bad_cache'])} bad cache entries" + (" (removed)" if args.repair else ""))
        for bad in result["bad_records"] + result["bad_cache"]:
            print(f"BAD: {bad['path']}: {bad['error']}", file=sys.stderr)
    return result


def _cmd_restitution(args) -> list[dict]:
    doc = load_params(args.params)
    material, _ = from_handoff(doc, parents=False)  # load_params checked the parents
    velocities = check_reals("--velocities", args.velocities, 0.0, MAX_IMPACT_SPEED, lo_open=True)
    dem = {v: handoff_dem_velocity(doc, v) if args.units == "atomistic" else v for v in velocities}
    contact = material.wall_contact() if args.wall else material.pair_contact()
    if args.wall:  # past the overlap rule a sphere is pushed through a LAMMPS flat wall: refused before any run
        for v in velocities:
            choose_timestep(contact, dem[v])
    table = damping_table(doc)
    rows = []
    for v in velocities:  # each impact with the law at its own speed (the hand-off's damping table)
        _, law = from_handoff(doc, parents=False, velocity=dem[v])
        e, outcome = law_restitution(material, law, dem[v], wall=args.wall)
        rows.append({"velocity": v, "units": "sigma/tau" if args.units == "atomistic" else "d/sqrt(d/g)",
                     "velocity_dem": dem[v], "restitution": e, "outcome": outcome,
                     "damping": law.damping.coefficient if law.damping is not None else 0.0,
                     "in_fitted_range": None if table is None else table.covers(dem[v]),
                     "hertz_overlap": hertz_max_overlap(contact, dem[v]) / contact.sphere_radius})
    if not args.json:
        for r in rows:
            past = "; Hertz overlap past 0.5 R: a calibration, not a prediction" if r["hertz_overlap"] > 0.5 else ""
            print(f"v = {r['velocity']:g} {r['units']} (DEM {r['velocity_dem']:.4g}): e = {r['restitution']:.4f} "
                  f"({r['outcome']}{'' if r['in_fitted_range'] in (None, True) else ', outside the fitted speeds'}"
                  f"{past})")
    return rows


def _cmd_provenance(args) -> dict:
    if args.check is not None:
        return _cmd_check_store(args)
    if args.repair:
        raise ParameterError("--repair", True, "used with --check STORE")
    if args.handoff is None:
        raise ParameterError("HANDOFF", None, "a hand-off file (or --check STORE)")
    lineage = provenance(args.handoff, verify=args.verify)
    if args.prov_json and lineage["handoff"]:
        write_json(args.prov_json, prov_json(lineage["handoff"], lineage))
    if not args.json:
        print(f"hand-off {lineage['handoff']}")
        for r in lineage["records"]:
            print(f"{'  ' * (r['depth'] + 1)}{r['id'][:16]} {r['kind']} {r.get('key_inputs', '')}"
                  + ("" if r["ok"] else "  HASH MISMATCH"))
        for e in lineage["errors"]:
            print(f"ERROR: {e}", file=sys.stderr)
    return lineage


def _cmd_impact(args) -> dict:
    for flag, given in (("--trajectory", args.trajectory), ("--figures", args.figures),
                        ("--figure-times", args.figure_times is not None)):
        if given and args.out is None:
            raise ParameterError(flag, True, "used together with --out DIR (the files go there)")
    if args.figure_times is not None:
        check_reals("--figure-times", args.figure_times, 0.0, None)
    args.trajectory = args.trajectory or args.figures or args.figure_times is not None  # figures draw its frames
    atoms = read_spheres(args.aggregate, "--aggregate")
    material, law = contact_from(args.params, velocity=args.velocity)
    if not args.any_overlap:
        check_equilibrium(atoms, material, law, "--aggregate")
    out = None if args.out is None else Path(args.out)
    traj = None
    if out is not None:
        lammps_path("--out", out)  # the trajectory path goes to LAMMPS: checked before anything is made
        out.mkdir(parents=True, exist_ok=True)
        traj = out / "trajectory.lammpstrj" if args.trajectory else None
    with terminal_bar("impact", not args.json) as observer:  # a bar on a terminal only
        res = throw(atoms, material, law, args.velocity, direction=args.direction,
                    wall_adhesion=args.wall_adhesion, trajectory=traj, max_steps=args.max_steps, observer=observer,
                    **_integration(args))
    summary = res.to_dict()
    if out is not None:
        write_json(out / "result.json", summary)
        ase.io.write(out / "final.extxyz", res.atoms, format="extxyz")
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


def _integration(args) -> dict:
    """The integration levers of ``impact`` and ``campaign`` as keyword arguments of ``throw``."""
    return dict(contact_fraction=args.contact_fraction, follow_contacts=args.follow_contacts,
                drop_departed=args.drop_departed)


def _cmd_campaign(args) -> dict:
    if args.workers is not None and args.dask_scheduler:
        raise ParameterError("--workers", args.workers, "left out when --dask-scheduler is given")
    res = run_campaign(args.n, args.clusters, args.velocities, args.out, params=args.params, workers=args.workers,
                       dask_scheduler=args.dask_scheduler, fractal_dimension=args.fractal_dimension,
                       prefactor=args.prefactor, method=args.method, wall_adhesion=args.wall_adhesion,
                       direction=args.direction, progress=on_terminal(not args.json), dask_timeout=args.dask_timeout,
                       max_steps=args.max_steps, **_integration(args))
    summary = {"out": str(res.out), "runs": len(res.runs), "ran": res.ran, "reused": res.reused,
               "units": "dem_reduced", "retried": res.retried, "failed": res.failed, "alpha_fit": res.alpha_fit,
               "files": res.files,
               "stats": [{k: r[k] for k in ("velocity", "runs", "outcome_probability", "shattering_mean",
                                            "ejected_fragments", "alpha") if k in r} for r in res.stats]}
    if not args.json:
        print(Path(res.files["report"]).read_text())
    return summary


def _cmd_pipeline(args) -> dict:
    scene = load_scene(args.scene)
    if args.check:
        plan = plan_pipeline(scene, args.workers)
        if not args.json:
            print(format_plan(plan))
        return plan | {"failed": 0}
    summary = run_pipeline(scene, args.out, workers=args.workers, progress=on_terminal(not args.json))
    if not args.json:
        print((Path(args.out) / "report.md").read_text())
    return summary


def _cmd_tradeoff(args) -> dict:
    res = run_tradeoff(args.out, QUICK if args.quick else None, workers=args.workers,
                       progress=on_terminal(not args.json),
                       command="multiscale tradeoff" + (" --quick" if args.quick else ""))
    if not args.json:
        print(Path(res["files"]["table"]).read_text())
    return {"out": str(args.out), "files": res["files"], "wall_seconds": res["wall_seconds"],
            "machine": res["machine"], "tables": res["tables"], "units": res.get("units")}


class _DefaultsHelp(argparse.ArgumentDefaultsHelpFormatter):
    """argparse's formatter that appends each option's default, except to a required option (it has none)."""

    def _get_help_string(self, action):
        return action.help if action.required else super()._get_help_string(action)


def _parser(sub, name: str, help_text: str) -> argparse.ArgumentParser:
    """A sub-command whose help shows every default (argparse's own formatter, never retyped text)."""
    sp = sub.add_parser(name, help=help_text, description=help_text, formatter_class=_DefaultsHelp)
    sp.add_argument("--json", action="store_true", help="print the result as one JSON object on stdout")
    return sp


def _protocol(sp) -> None:
    sp.add_argument("--temperature", type=float, default=DEFAULT_TEMPERATURE, help="thermostat target, epsilon/kB")
    sp.add_argument("--thermostat-steps", type=int, default=DEFAULT_THERMOSTAT_STEPS,
                    help="Nose-Hoover steps before the collision")
    sp.add_argument("--dt", type=float, default=DEFAULT_DT, help="time step, tau")


def _atomistic_verbs(sub) -> None:
    _parser(sub, "info", "versions of the package and engines, LAMMPS packages, unit mapping")
    c = _parser(sub, "collide", "one head-on collision of two LJ nanoparticles")
    c.add_argument("--radius", type=float, required=True, help="particle radius, sigma")
    c.add_argument("--velocity", type=float, required=True, help="relative collision speed, sigma/tau")
    c.add_argument("--seed", type=int, default=1, help="thermal seed")
    c.add_argument("--out", help="folder for result.json, budget.csv, log.lammps")
    c.add_argument("--trajectory", action="store_true",
                   help="also write a LAMMPS dump into --out (trajectory.lammpstrj, MDAnalysis), its ASE twin "
                        "trajectory.extxyz and frames.csv (its per-frame analysis)")
    c.add_argument("--dry-run", action="store_true",
                   help="print the atom count, memory and estimated wall time; run nothing")
    c.add_argument("--ranks", type=int, default=1, help="MPI ranks of the one LAMMPS run (1..cores)")
    _protocol(c)
    s = _parser(sub, "sweep", "e(v) over speeds x thermal seeds in parallel; table, plot, per-run files")
    s.add_argument("--radius", type=float, default=DEFAULT_RADIUS, help="particle radius, sigma")
    s.add_argument("--velocities", type=_floats, default=list(DEFAULT_VELOCITIES),
                   help="comma-separated speeds, sigma/tau")
    s.add_argument("--seeds", type=int, default=DEFAULT_SEEDS, help="number of thermal seeds (1..K)")
    s.add_argument("--workers", type=int, default=None, help="worker processes (None: one per core)")
    s.add_argument("--out", default="results/sweep", help="output folder")
    s.add_argument("--force", action="store_true", help="rerun collisions even if the record store has them")
    s.add_argument("--independent-states", action="store_true",
                   help="thermalise every (speed, seed) on its own instead of one state per seed")
    s.add_argument("--ranks", type=int, default=None,
                   help="MPI ranks per run (None: runs in parallel, one rank each, unless fewer runs than cores)")
    _protocol(s)


def _contact_verbs(sub) -> None:
    v = _parser(sub, "validate-contact", "two-body LAMMPS GRANULAR runs against Hertz/JKR/DMT theory (SI in)")
    v.add_argument("--model", choices=list(runnable_models("normal")), default="jkr", help="normal contact model")
    v.add_argument("--youngs-modulus", type=float, help="Young's modulus, Pa")
    v.add_argument("--poisson", type=float, help="Poisson's ratio")
    v.add_argument("--surface-energy", type=float, default=0.0, help="J/m^2, per surface (work of adhesion / 2)")
    v.add_argument("--diameter", type=float, help="sphere diameter, m")
    v.add_argument("--density", type=float, help="kg/m^3")
    v.add_argument("--params", help="a hand-off file instead of the SI material")
    v.add_argument("--friction", type=float, default=None, help="Mindlin friction coefficient added to the law")
    v.add_argument("--z0", type=float, default=DEFAULT_EQUILIBRIUM_SEPARATION,
                   help="equilibrium separation for the Tabor parameter, m")
    a = _parser(sub, "aggregate", "a fractal aggregate of identical spheres (d = 1), written as extxyz")
    a.add_argument("--n", type=int, required=True, help="number of spheres")
    a.add_argument("--fractal-dimension", type=float, default=DEFAULT_FRACTAL_DIMENSION, help="Df")
    a.add_argument("--prefactor", type=float, default=DEFAULT_PREFACTOR, help="kf of N = kf (Rg/a)^Df")
    a.add_argument("--method", choices=list(METHODS), default=DEFAULT_METHOD, help="aggregation algorithm")
    a.add_argument("--seed", type=int, default=None, help="random seed (None: fresh entropy)")
    a.add_argument("--overlap", type=float, default=0.0, help="contact overlap, d (e.g. the JKR equilibrium one)")
    a.add_argument("--equilibrium", action="store_true",
                   help="build at the equilibrium overlap of the contact law of --params (None: the report regime)")
    a.add_argument("--params", default=None, help="hand-off file whose contact law --equilibrium uses")
    a.add_argument("--out", help="FILE.extxyz")
    f = _parser(sub, "fragments", "connected fragments of a sphere configuration (extxyz with radii)")
    f.add_argument("file", help="extxyz with per-sphere radii")
    f.add_argument("--link-distance", type=float, default=TOUCH_TOLERANCE,
                   help="largest surface gap still bonded, d (touching, to extxyz precision; LAMMPS JKR: |delta_c|)")


def _bridge_verbs(sub) -> None:
    fd = _parser(sub, "fit-dissipation", "fit a sweep's e(v), calibrate DEM damping, write a hand-off file")
    fd.add_argument("sweep_dir", help="a folder written by 'multiscale sweep'")
    fd.add_argument("--out", required=True, help="HANDOFF.json")
    fd.add_argument("--max-impact-speed", type=float, default=DEFAULT_MAX_IMPACT_SPEED,
                    help="top impact speed, d/sqrt(d/g), for the recommended dt")
    fd.add_argument("--friction", type=float, default=None, help="Mindlin friction coefficient handed over")
    fd.add_argument("--target", choices=list(TARGETS), default=DEFAULT_TARGET,
                    help="atomistic e calibrated to: normal (centre-of-mass normal e) or budget (energy budget)")
    rs = _parser(sub, "restitution", "e(v) of the handed-off DEM contact from real two-sphere (or sphere-wall) impacts")
    rs.add_argument("--params", required=True, help="HANDOFF.json")
    rs.add_argument("--velocities", type=_floats, required=True, help="comma-separated speeds, in --units")
    rs.add_argument("--units", choices=["atomistic", "dem"], default="dem",
                    help="speeds in sigma/tau (mapped to the DEM by the hand-off's measured scale) or d/sqrt(d/g)")
    rs.add_argument("--wall", action="store_true", help="one sphere onto the flat wall instead of two spheres")
    pv = _parser(sub, "provenance", "lineage of a hand-off file down to the raw runs, or a check of a record store")
    pv.add_argument("handoff", nargs="?", default=None, help="HANDOFF.json")
    pv.add_argument("--verify", action="store_true",
                    help="check every hash and re-derive every parameter from its parents; exit 1 on any mismatch")
    pv.add_argument("--check", metavar="STORE", default=None,
                    help="check every record and cache entry of a store instead; exit 1 if any is bad")
    pv.add_argument("--repair", action="store_true", help="with --check: remove the bad ones (a rerun rebuilds them)")
    pv.add_argument("--prov-json", help="write W3C PROV-JSON here")


def _impact_options(sp) -> None:
    sp.add_argument("--params", help="hand-off file (None: the report regime, damping 50, friction 0.5)")
    sp.add_argument("--direction", type=_floats, default=list(DOWN),
                    help="X,Y,Z of the impact velocity, towards the wall (z < 0); oblique allowed")
    sp.add_argument("--wall-adhesion", action=argparse.BooleanOptionalAction, default=True,
                    help="JKR adhesion of the wall")
    sp.add_argument("--max-steps", type=int, default=None,
                    help=f"most steps a run may take (None: {DEFAULT_MAX_STEPS:.0e}); longer runs are refused up front")
    sp.add_argument("--contact-fraction", type=float, default=CONTACT_FRACTION,
                    help="time step as a fraction of the impact's Hertz contact time (1/20: the faster setting of "
                         "workflows/benchmarks/time_to_answer.py)")
    sp.add_argument("--follow-contacts", action="store_true",
                    help="re-choose the step at each check for the fastest closing contact")
    sp.add_argument("--drop-departed", action="store_true",
                    help="remove fragments that have left for good from LAMMPS and carry them on ballistically")


def _mesoscale_verbs(sub) -> None:
    im = _parser(sub, "impact", "throw an aggregate at a flat wall (LAMMPS GRANULAR) until it settles")
    im.add_argument("--aggregate", required=True, help="extxyz with radii (multiscale aggregate --out)")
    im.add_argument("--velocity", type=float, required=True, help="impact speed, d/sqrt(d/g)")
    _impact_options(im)
    im.add_argument("--out", help="folder for result.json and final.extxyz")
    im.add_argument("--trajectory", action="store_true",
                    help="also write a LAMMPS dump into --out (trajectory.lammpstrj) and its ASE twin "
                         "trajectory.extxyz")
    im.add_argument("--figures", action="store_true",
                    help="also draw impact.png into --out: side views of the trajectory coloured by final fragment "
                         "(the report's Figures 6-7; writes the trajectory too)")
    im.add_argument("--figure-times", type=_floats, default=None,
                    help="times of the snapshots, comma-separated, sqrt(d/g) (implies --figures; default: 4 spread "
                         "over the run)")
    im.add_argument("--any-overlap", action="store_true",
                    help="throw an aggregate whose bonds are not at the law's equilibrium overlap as it is")
    cp = _parser(sub, "campaign", "random aggregates x impact speeds at the wall; statistics and a report")
    cp.add_argument("--n", type=int, required=True, help="spheres per aggregate")
    cp.add_argument("--clusters", type=int, required=True, help="random aggregates per speed")
    cp.add_argument("--velocities", type=_floats, required=True, help="comma-separated speeds, d/sqrt(d/g)")
    _impact_options(cp)
    cp.add_argument("--workers", type=int, default=None, help="worker processes (None: one per core)")
    cp.add_argument("--dask-scheduler", default=None, help="address of a Dask scheduler (needs dask.distributed)")
    cp.add_argument("--dask-timeout", type=float, default=DASK_TIMEOUT, help="seconds to wait for the scheduler")
    cp.add_argument("--fractal-dimension", type=float, default=DEFAULT_FRACTAL_DIMENSION, help="Df")
    cp.add_argument("--prefactor", type=float, default=DEFAULT_PREFACTOR, help="kf of N = kf (Rg/a)^Df")
    cp.add_argument("--method", choices=list(METHODS), default=DEFAULT_METHOD, help="aggregation algorithm")
    cp.add_argument("--out", required=True, help="campaign folder")


def _study_verbs(sub) -> None:
    pl = _parser(sub, "pipeline", "the main job: sweep -> fit -> calibration -> hand-off -> campaign -> report")
    pl.add_argument("--scene", default=None,
                    help=f"TOML scene, or the name of a shipped one ({', '.join(shipped_scenes())}); None: default")
    pl.add_argument("--out", default="results/pipeline", help="output folder")
    pl.add_argument("--workers", type=int, default=None, help="worker processes (None: one per core)")
    pl.add_argument("--check", action="store_true",
                    help="validate the whole scene and print the plan (stages, runs, estimated cost); run nothing")
    to = _parser(sub, "tradeoff", "the speed-accuracy study: cost against error of each knob, table + plot")
    to.add_argument("--quick", action="store_true", help="a small plan (about a minute) instead of the full one")
    to.add_argument("--out", default="results/tradeoff", help="output folder")
    to.add_argument("--workers", type=int, default=None, help="worker processes (None: one per core)")


def build_parser() -> argparse.ArgumentParser:
    """The ``multiscale`` argument parser, one sub-command per verb."""
    p = argparse.ArgumentParser(prog="multiscale", description=__doc__)
    sub = p.add_subparsers(dest="verb", required=True)
    for add in (_atomistic_verbs, _contact_verbs, _bridge_verbs, _mesoscale_verbs, _study_verbs):
        add(sub)
    return p


def _failed(verb: str, result) -> bool:
    """Whether ``result`` of ``verb`` reports a failed run or check (exit 1)."""
    if verb in ("sweep", "campaign", "pipeline"):
        return bool(result.get("failed"))
    if verb == "validate-contact":
        return not all(c["passed"] for c in result)
    return verb == "provenance" and not result["ok"]


_HANDLERS = {"info": _cmd_info, "collide": _cmd_collide, "sweep": _cmd_sweep,
             "validate-contact": _cmd_validate_contact, "aggregate": _cmd_aggregate, "fragments": _cmd_fragments,
             "fit-dissipation": _cmd_fit_dissipation, "provenance": _cmd_provenance, "impact": _cmd_impact,
             "campaign": _cmd_campaign, "pipeline": _cmd_pipeline, "tradeoff": _cmd_tradeoff,
             "restitution": _cmd_restitution}


#: A negative number as an option's value (argparse takes ``-70e9`` for an option, not for a number).
_NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


def _joined_negatives(argv: list[str]) -> list[str]:
    """``--flag -70e9`` as ``--flag=-70e9``, so that negative numbers in any notation parse (and are then checked)."""
    out: list[str] = []
    for word in argv:
        if _NEGATIVE_NUMBER.match(word) and out and out[-1].startswith("--") and "=" not in out[-1]:
            out[-1] = f"{out[-1]}={word}"
        else:
            out.append(word)
    return out


#: Internal parameter names that reach the user under another flag (the first one the verb has is used).
_FLAG_OF = {"max_speed": ("--velocity", "--velocities", "--max-impact-speed"), "log_file": ("--out",),
            "trajectory": ("--out",), "velocities": ("--velocities",)}


def _user_words(err: ParameterError, parser: argparse.ArgumentParser, verb: str) -> str:
    """The error in the user's words: a parameter that is an option of ``verb`` is named by its flag."""
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices[verb]  # noqa: SLF001
    flags = {o for a in sub._actions for o in a.option_strings}  # noqa: SLF001 - argparse keeps no public list
    candidates = (*_FLAG_OF.get(err.name, ()), "--" + err.name.replace("_", "-"))
    flag = next((f for f in candidates if f in flags), None)
    if flag is None or err.name.startswith("-"):
        return str(err)
    return str(err).replace(f"{err.name}=", f"{flag}=", 1).replace(f": {err.name} must", f": {flag} must", 1)


def main(argv: list[str] | None = None) -> int:
    """Run ``multiscale <verb>``; exit code 0 (done), 1 (a run or check failed), 2 (bad input, nothing run)."""
    parser = build_parser()
    args = parser.parse_args(_joined_negatives(sys.argv[1:] if argv is None else list(argv)))
    try:
        result = _HANDLERS[args.verb](args)
    except ParameterError as err:
        print(f"multiscale {args.verb}: error: {_user_words(err, parser, args.verb)}", file=sys.stderr)
        return 2
    except HandoffError as err:  # a hand-off file given by the user that does not hold up
        print(f"multiscale {args.verb}: error: --params / HANDOFF: {err}", file=sys.stderr)
        return 2
    except MultiscaleError as err:
        print(f"multiscale {args.verb}: failed: {err}", file=sys.stderr)
        return 1
    except OSError as err:  # the disk, not the input: a late write failed (full disk, a folder made read-only)
        print(f"multiscale {args.verb}: failed: could not write {err.filename or ''}: {err.strerror or err}",
              file=sys.stderr)
        return 1
    if args.json:
        print(to_json(result, indent=None))
    elif args.verb == "info":
        print(to_json(result))
    return 1 if _failed(args.verb, result) else 0


__all__ = ["build_parser", "main"]


if __name__ == "__main__":
    sys.exit(main())
