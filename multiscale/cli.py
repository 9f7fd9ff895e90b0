"""Command line: ``multiscale <verb>``; ``--json`` prints the result as one JSON object on stdout.

Atomistic verbs take and print LJ reduced units (sigma, sigma/tau, tau, epsilon/kB, epsilon).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .errors import LammpsError, MultiscaleError, ParameterError
from .io import to_json, write_json


def _floats(text: str) -> list[float]:
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a comma-separated list of numbers") from None


def _cmd_info(args) -> dict:
    from .lammps import engine_info
    from .units import describe_lj_mapping
    import ase
    from . import __version__
    return {"multiscale": __version__, "ase": ase.__version__, **engine_info(), "lj_units": describe_lj_mapping()}


def _cmd_collide(args) -> dict:
    from .atomistic.collision import run_collision
    out = None if args.out is None else Path(args.out)
    if args.trajectory and out is None:
        raise ParameterError("--trajectory", True, "used together with --out DIR (the trajectory goes there)")
    kwargs = {}
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        kwargs["log_file"] = out / "log.lammps"
        if args.trajectory:
            kwargs["trajectory"] = out / "trajectory.lammpstrj"
    result = run_collision(args.radius, args.velocity, seed=args.seed, temperature=args.temperature,
                           thermostat_steps=args.thermostat_steps, dt=args.dt, **kwargs)
    summary = result.summary()
    if out is not None:
        write_json(out / "result.json", summary)
        result.budget.to_csv(out / "budget.csv")
        summary["files"] = sorted(str(p) for p in out.iterdir())
    if not args.json:
        print(f"{result.outcome}: e = {result.restitution:.4f} (budget), {result.restitution_cm:.4f} (COM); "
              f"drift {result.energy_drift:.2e}; {'reliable' if result.reliable else 'UNRELIABLE: ' + '; '.join(result.warnings)}"
              f"; {result.wall_seconds:.1f} s")
    return summary


def _cmd_sweep(args) -> dict:
    from .atomistic.sweep import run_sweep
    res = run_sweep(args.radius, args.velocities, args.seeds, args.out, workers=args.workers,
                    temperature=args.temperature, thermostat_steps=args.thermostat_steps, dt=args.dt,
                    progress=not args.json, force=args.force)
    summary = {"out": str(res.out), "n_runs": len(res.runs), "ran": res.ran, "reused": res.reused,
               "failed": res.failed, "table": res.table, "files": res.files,
               "record": None if res.record is None else res.record["id"], "store": str(res.store)}
    if not args.json:
        print(f"{'v_coll':>8} {'e':>7} {'+-std':>7} {'e_cm':>7} {'+-std':>7} {'reliable':>9}")
        for r in res.table:
            sd, sd_cm = (f"{r[k]:7.4f}" if r[k] is not None else f"{'-':>7}" for k in ("restitution_std",
                                                                                      "restitution_cm_std"))
            print(f"{r['velocity']:8.3g} {r['restitution_mean']:7.4f} {sd} {r['restitution_cm_mean']:7.4f} {sd_cm} "
                  f"{r['n_reliable']:>4}/{r['n_runs']}")
        print(f"{len(res.runs)} runs ({res.ran} run now, {res.reused} reused from {res.store}), "
              f"{len(res.failed)} failed; files: "
              + ", ".join(res.files.values()))
        for f in res.failed:
            print(f"FAILED v={f['velocity']} seed={f['seed']}: {f['error']} (see {f['run_dir']})", file=sys.stderr)
    return summary


def _cmd_validate_contact(args) -> list[dict]:
    from .contact import recommended_model, tabor_parameter, sphere_sphere
    from .mesoscale.material import from_si
    from .mesoscale.validation import validate_contact
    friction = args.friction
    if args.params:
        from .bridge.handoff import material_and_law
        material, law, _ = material_and_law(args.params)
        friction = friction if friction is not None else (law.tangential.friction if law.tangential else None)
        header = f"material from the hand-off file {args.params} (reduced units)"
    else:
        missing = [f for f in ("youngs_modulus", "poisson", "diameter", "density") if getattr(args, f) is None]
        if missing:
            raise ParameterError("--" + missing[0].replace("_", "-"), None, "given (or use --params HANDOFF.json)")
        material = from_si(args.youngs_modulus, args.poisson, args.surface_energy, args.diameter, args.density)
        si = sphere_sphere(args.youngs_modulus, args.poisson, args.diameter / 2, 1.0, args.surface_energy)
        mu = tabor_parameter(si, args.z0) if args.surface_energy > 0 else 0.0
        header = (f"Tabor parameter {mu:.3g} (z0 = {args.z0:g} m): recommends {recommended_model(mu)}; simulating "
                  f"{args.model} in reduced units d = {args.diameter:g} m, m = {material.si['units']['mass_kg']:.4g} kg")
    checks = [c.to_dict() for c in validate_contact(material, args.model, friction=friction)]
    if not args.json:
        print(header)
        for c in checks:
            print(f"{'PASS' if c['passed'] else 'FAIL'}  {c['name']}: {c['simulated']:.6g} vs {c['analytic']:.6g} "
                  f"(error {c['relative_error']:.2e}, tolerance {c['tolerance']:g})")
    return checks


def _cmd_aggregate(args) -> dict:
    import time
    from .mesoscale.aggregate import generate, write_aggregate
    from .mesoscale.morphology import describe
    from .lammps import lammps_word
    out = Path(lammps_word("--out", args.out)) if args.out else None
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
    from .mesoscale.dem import read_spheres
    from .mesoscale.fragments import find_fragments
    atoms = read_spheres(args.file)
    frag = find_fragments(atoms.positions, atoms.arrays["radius"], args.link_distance)
    result = frag.summary() | {"file": str(args.file)}
    if not args.json:
        print(f"{frag.n_fragments} fragment(s) of {int(frag.sizes.sum())} spheres: largest {frag.largest}, "
              f"{frag.monomers} monomers, shattering degree {frag.shattering_degree:.4f}; sizes "
              f"{frag.sizes[:20].tolist()}{' ...' if frag.n_fragments > 20 else ''}")
    return result


def _cmd_fit_dissipation(args) -> dict:
    from .bridge.chain import fit_dissipation
    doc = fit_dissipation(args.sweep_dir, args.out, yield_speed_meso=args.yield_speed,
                          max_impact_speed=args.max_impact_speed, friction=args.friction)
    if not args.json:
        f, c = doc["notes"]["fit"], doc["notes"]["calibration"]
        d = doc["parameters"]["damping"]
        print(f"fit {f['form']}: " + ", ".join(f"{k} = {v:.4g}" for k, v in f["parameters"].items())
              + f" over v = {f['speed_range_sigma_tau'][0]:g}-{f['speed_range_sigma_tau'][1]:g} sigma/tau")
        print(f"calibrated viscoelastic damping {d['value']:.6g} +- {d['uncertainty'] or float('nan'):.3g} "
              f"{d['unit']}; residuals at v = {', '.join(f'{v:.3g}' for v in c['speeds'])}: "
              + ", ".join(f"{r:+.3f}" for r in c["residuals"]))
        print(f"hand-off {args.out} (id {doc['id']}); fit plot {f['plot']}")
    return doc


def _cmd_provenance(args) -> dict:
    from .bridge.chain import prov_json, provenance
    from .io import write_json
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
    import ase.io
    from .mesoscale.contact_model import contact_from
    from .mesoscale.dem import read_spheres
    from .mesoscale.impact import throw
    atoms = read_spheres(args.aggregate, "--aggregate")
    material, law = contact_from(args.params)
    out = None if args.out is None else Path(args.out)
    traj = None
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        traj = out / "trajectory.lammpstrj" if args.trajectory else None
    res = throw(atoms, material, law, args.velocity, direction=args.direction, wall_adhesion=args.wall_adhesion,
                trajectory=traj)
    summary = res.summary()
    if out is not None:
        write_json(out / "result.json", summary)
        ase.io.write(out / "final.extxyz", res.atoms, format="extxyz")
    if not args.json:
        print(f"{res.outcome}: {len(res.fragment_sizes)} fragment(s), largest {res.largest_fragment}, "
              f"{res.monomers} monomers; dissipated {res.energy_dissipated:.4g} of {res.kinetic_before:.4g} m g d; "
              f"{res.contacts_broken}/{res.contacts_before} bonds broken; stopped at t = {res.stop_time:.4g} "
              f"({res.stop_reason}); {res.wall_seconds:.1f} s")
    return summary


def _cmd_campaign(args) -> dict:
    from .mesoscale.campaign import run_campaign
    if args.workers is not None and args.dask_scheduler:
        raise ParameterError("--workers", args.workers, "left out when --dask-scheduler is given")
    res = run_campaign(args.n, args.clusters, args.velocities, args.out, params=args.params, workers=args.workers,
                       dask_scheduler=args.dask_scheduler, fractal_dimension=args.fractal_dimension,
                       prefactor=args.prefactor, method=args.method, wall_adhesion=args.wall_adhesion,
                       direction=args.direction, progress=not args.json)
    summary = {"out": str(res.out), "runs": len(res.runs), "ran": res.ran, "reused": res.reused,
               "retried": res.retried, "failed": res.failed, "alpha_fit": res.alpha_fit, "files": res.files,
               "stats": [{k: r[k] for k in ("velocity", "runs", "outcome_probability", "shattering_mean",
                                            "ejected_fragments", "alpha") if k in r} for r in res.stats]}
    if not args.json:
        print(open(res.files["report"]).read())
    return summary


def _cmd_pipeline(args) -> dict:
    from .pipeline import run_pipeline
    summary = run_pipeline(args.scene, args.out, workers=args.workers, progress=not args.json)
    if not args.json:
        print(open(Path(args.out) / "report.md").read())
    return summary


def _cmd_tradeoff(args) -> dict:
    from .tradeoff import QUICK, run_tradeoff
    res = run_tradeoff(args.out, QUICK if args.quick else None, workers=args.workers, progress=not args.json,
                       command="multiscale tradeoff" + (" --quick" if args.quick else ""))
    if not args.json:
        print(open(res["files"]["table"]).read())
    return {"out": str(args.out), "files": res["files"], "wall_seconds": res["wall_seconds"],
            "machine": res["machine"], "tables": res["tables"]}


def build_parser() -> argparse.ArgumentParser:
    from .atomistic.collision import DEFAULT_DT, DEFAULT_TEMPERATURE, DEFAULT_THERMOSTAT_STEPS
    from .atomistic.sweep import DEFAULT_VELOCITIES

    p = argparse.ArgumentParser(prog="multiscale", description=__doc__)
    sub = p.add_subparsers(dest="verb", required=True)

    def protocol(sp):
        sp.add_argument("--temperature", type=float, default=DEFAULT_TEMPERATURE, help="epsilon/kB (default 0.02)")
        sp.add_argument("--thermostat-steps", type=int, default=DEFAULT_THERMOSTAT_STEPS,
                        help="Nose-Hoover steps before the collision (default 10000)")
        sp.add_argument("--dt", type=float, default=DEFAULT_DT, help="time step, tau (default 0.005)")
        sp.add_argument("--json", action="store_true", help="print the result as JSON on stdout")

    info = sub.add_parser("info", help="versions of the package and engines, LAMMPS packages, unit mapping")
    info.add_argument("--json", action="store_true")

    c = sub.add_parser("collide", help="one head-on collision of two LJ nanoparticles")
    c.add_argument("--radius", type=float, required=True, help="particle radius, sigma")
    c.add_argument("--velocity", type=float, required=True, help="relative collision speed, sigma/tau")
    c.add_argument("--seed", type=int, default=1, help="thermal seed (default 1)")
    c.add_argument("--out", help="folder for result.json, budget.csv, log.lammps")
    c.add_argument("--trajectory", action="store_true", help="also write a LAMMPS dump into --out")
    protocol(c)

    s = sub.add_parser("sweep", help="e(v) over speeds x thermal seeds in parallel; table, plot, per-run files")
    s.add_argument("--radius", type=float, default=6.5, help="particle radius, sigma (default 6.5)")
    s.add_argument("--velocities", type=_floats, default=list(DEFAULT_VELOCITIES),
                   help="comma-separated speeds, sigma/tau (default %(default)s)")
    s.add_argument("--seeds", type=int, default=3, help="number of thermal seeds (1..K, default 3)")
    s.add_argument("--workers", type=int, default=None, help="worker processes (default: number of cores)")
    s.add_argument("--out", default="results/sweep", help="output folder (default results/sweep)")
    s.add_argument("--force", action="store_true", help="rerun collisions even if the record store has them")
    protocol(s)

    v = sub.add_parser("validate-contact", help="two-body LAMMPS GRANULAR runs against Hertz/JKR/DMT theory (SI in)")
    v.add_argument("--model", choices=["jkr", "dmt", "hertz"], default="jkr")
    v.add_argument("--youngs-modulus", type=float, help="Pa")
    v.add_argument("--poisson", type=float)
    v.add_argument("--surface-energy", type=float, default=0.0, help="J/m^2, per surface (work of adhesion / 2)")
    v.add_argument("--diameter", type=float, help="m")
    v.add_argument("--density", type=float, help="kg/m^3")
    v.add_argument("--params", help="a hand-off file instead of the SI material")
    v.add_argument("--friction", type=float, default=None, help="Mindlin friction coefficient added to the law")
    v.add_argument("--z0", type=float, default=0.4e-9, help="equilibrium separation for the Tabor parameter, m")
    v.add_argument("--json", action="store_true")

    a = sub.add_parser("aggregate", help="a fractal aggregate of identical spheres (d = 1), written as extxyz")
    a.add_argument("--n", type=int, required=True, help="number of spheres")
    a.add_argument("--fractal-dimension", type=float, default=2.05)
    a.add_argument("--prefactor", type=float, default=1.3)
    a.add_argument("--method", choices=["pca", "cca", "bcca"], default="pca")
    a.add_argument("--seed", type=int, default=None)
    a.add_argument("--overlap", type=float, default=0.0, help="contact overlap, d (e.g. the JKR equilibrium one)")
    a.add_argument("--out", help="FILE.extxyz")
    a.add_argument("--json", action="store_true")

    f = sub.add_parser("fragments", help="connected fragments of a sphere configuration (extxyz with radii)")
    f.add_argument("file")
    f.add_argument("--link-distance", type=float, default=1e-6,
                   help="largest surface gap still bonded, d (default 1e-6: touching, to extxyz precision; "
                        "LAMMPS JKR: |delta_c|)")
    f.add_argument("--json", action="store_true")

    fd = sub.add_parser("fit-dissipation", help="fit a sweep's e(v), calibrate DEM damping, write a hand-off file")
    fd.add_argument("sweep_dir")
    fd.add_argument("--out", required=True, help="HANDOFF.json")
    fd.add_argument("--yield-speed", type=float, default=1.0,
                    help="mesoscale yield speed v_y,meso in d/sqrt(d/g) that the atomistic v_y maps onto (default 1)")
    fd.add_argument("--max-impact-speed", type=float, default=100.0, help="for the recommended dt (default 100)")
    fd.add_argument("--friction", type=float, default=None)
    fd.add_argument("--json", action="store_true")

    im = sub.add_parser("impact", help="throw an aggregate at a flat wall (LAMMPS GRANULAR) until it settles")
    im.add_argument("--aggregate", required=True, help="extxyz with radii (multiscale aggregate --out)")
    im.add_argument("--velocity", type=float, required=True, help="impact speed, d/sqrt(d/g)")
    im.add_argument("--params", help="hand-off file (default: the report regime, damping 50, friction 0.5)")
    im.add_argument("--direction", type=_floats, default=[0.0, 0.0, -1.0],
                    help="X,Y,Z of the impact velocity, towards the wall (z < 0); oblique allowed (default 0,0,-1)")
    im.add_argument("--wall-adhesion", action=argparse.BooleanOptionalAction, default=True)
    im.add_argument("--out", help="folder for result.json and final.extxyz")
    im.add_argument("--trajectory", action="store_true", help="also write a LAMMPS dump into --out")
    im.add_argument("--json", action="store_true")

    cp = sub.add_parser("campaign", help="random aggregates x impact speeds at the wall; statistics and a report")
    cp.add_argument("--n", type=int, required=True, help="spheres per aggregate")
    cp.add_argument("--clusters", type=int, required=True, help="random aggregates per speed")
    cp.add_argument("--velocities", type=_floats, required=True, help="comma-separated speeds, d/sqrt(d/g)")
    cp.add_argument("--params", help="hand-off file (default: the report regime, damping 50, friction 0.5)")
    cp.add_argument("--workers", type=int, default=None)
    cp.add_argument("--dask-scheduler", default=None, help="address of a Dask scheduler (needs dask.distributed)")
    cp.add_argument("--fractal-dimension", type=float, default=2.05)
    cp.add_argument("--prefactor", type=float, default=1.3)
    cp.add_argument("--method", choices=["pca", "cca", "bcca"], default="pca")
    cp.add_argument("--direction", type=_floats, default=[0.0, 0.0, -1.0],
                    help="X,Y,Z of the impact velocity, towards the wall (z < 0; default 0,0,-1)")
    cp.add_argument("--wall-adhesion", action=argparse.BooleanOptionalAction, default=True)
    cp.add_argument("--out", required=True)
    cp.add_argument("--json", action="store_true")

    pl = sub.add_parser("pipeline", help="the main job: sweep -> fit -> calibration -> hand-off -> campaign -> report")
    pl.add_argument("--scene", default=None, help="TOML scene (default data/scenes/default.toml)")
    pl.add_argument("--out", default="results/pipeline")
    pl.add_argument("--workers", type=int, default=None)
    pl.add_argument("--json", action="store_true")

    to = sub.add_parser("tradeoff", help="the speed-accuracy study: cost against error of each knob, table + plot")
    to.add_argument("--quick", action="store_true", help="a small plan (about a minute) instead of the full one")
    to.add_argument("--out", default="results/tradeoff")
    to.add_argument("--workers", type=int, default=None)
    to.add_argument("--json", action="store_true")

    pv = sub.add_parser("provenance", help="lineage of a hand-off file down to the raw runs")
    pv.add_argument("handoff")
    pv.add_argument("--verify", action="store_true", help="check every hash; exit 1 on any mismatch")
    pv.add_argument("--prov-json", help="write W3C PROV-JSON here")
    pv.add_argument("--json", action="store_true")
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    handler = {"info": _cmd_info, "collide": _cmd_collide, "sweep": _cmd_sweep,
               "validate-contact": _cmd_validate_contact, "aggregate": _cmd_aggregate,
               "fragments": _cmd_fragments, "fit-dissipation": _cmd_fit_dissipation,
               "provenance": _cmd_provenance, "impact": _cmd_impact, "campaign": _cmd_campaign,
               "pipeline": _cmd_pipeline, "tradeoff": _cmd_tradeoff}[args.verb]
    try:
        result = handler(args)
    except ParameterError as err:
        print(f"multiscale {args.verb}: error: {err}", file=sys.stderr)
        return 2
    except (LammpsError, MultiscaleError) as err:
        print(f"multiscale {args.verb}: failed: {err}", file=sys.stderr)
        return 1
    if args.json:
        print(to_json(result, indent=None))
    elif args.verb == "info":
        print(to_json(result))
    if args.verb == "sweep" and result["failed"]:
        return 1
    if args.verb == "validate-contact" and not all(c["passed"] for c in result):
        return 1
    if args.verb == "provenance" and not result["ok"]:
        return 1
    if args.verb in ("campaign", "pipeline") and result["failed"]:
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
