"""Bridge verbs: ``fit-dissipation``, ``restitution``, ``provenance`` (hand-off files in DEM reduced units)."""
from __future__ import annotations

import sys
from pathlib import Path

from ..bridge.calibration import check_impact_speeds, law_restitution, law_restitutions
from ..bridge.rederive import check_tables
from ..bridge.chain import DEFAULT_MAX_IMPACT_SPEED, DEFAULT_TARGET, TARGETS, fit_dissipation, handoff_dem_velocity
from ..bridge.lineage import bundle, prov_json, provenance
from ..contact import hertz_max_overlap
from ..errors import ParameterError, check_int, check_reals
from ..io import write_json
from ..laws import DampingTable
from ..mesoscale.campaign import MAX_IMPACT_SPEED, load_params
from ..mesoscale.campaign_verify import verify_campaign
from ..mesoscale.contact_law import damping_table, from_handoff
from ..mesoscale.timestep import choose_timestep
from ..provenance import RecordError, Store
from .options import Verb, floats, words


def _check_store(args) -> dict:
    """``provenance --check STORE``: every record and cache entry of a store (``--repair``: removed)."""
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


def _verify_campaign(args) -> dict:
    """``provenance CAMPAIGN_DIR --verify``: its statistics re-derived from its impact records."""
    if not args.verify or args.quick or args.prov_json:
        raise ParameterError("CAMPAIGN", args.handoff, "a campaign folder with --verify [--rerun K] (no --quick, "
                                                      "--prov-json)")
    result = verify_campaign(args.handoff, rerun=args.rerun)
    if not args.json:
        print(f"campaign {result['campaign']}: {result['rederived']}")
        for e in result["errors"]:
            print(f"ERROR: {e}", file=sys.stderr)
    return result


def add_fit_dissipation(sp) -> None:
    """The options of ``fit-dissipation``."""
    sp.add_argument("sweep_dir", help="a folder written by 'multiscale sweep'")
    sp.add_argument("--out", required=True, help="HANDOFF.json")
    sp.add_argument("--max-impact-speed", type=float, default=DEFAULT_MAX_IMPACT_SPEED,
                    help="top impact speed, d/sqrt(d/g), for the recommended dt")
    sp.add_argument("--friction", type=float, default=None, help="Mindlin friction coefficient handed over")
    sp.add_argument("--friction-sweeps", type=words, default=None,
                    metavar="DIR[,DIR...]", help="oblique sweeps (sweep --angle DEG --store SWEEP_DIR/store) of the "
                                                 "same particles: the friction is measured from them")
    sp.add_argument("--moments", default=None, metavar="DIR|ID",
                    help="an atomistic.moments record of the same particles in the sweep's store (moments --store "
                         "SWEEP_DIR/store --out DIR): rolling and twisting stiffness and friction measured from it")
    sp.add_argument("--target", choices=list(TARGETS), default=DEFAULT_TARGET,
                    help="atomistic e calibrated to: normal (centre-of-mass normal e) or budget (energy budget)")


def do_fit_dissipation(args) -> dict:
    """Sweep -> fit -> calibration -> hand-off file; the verified document."""
    doc = fit_dissipation(args.sweep_dir, args.out, max_impact_speed=args.max_impact_speed, friction=args.friction,
                          target=args.target, friction_sweeps=args.friction_sweeps, moments=args.moments,
                          progress=not args.json)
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


def add_restitution(sp) -> None:
    """The options of ``restitution``."""
    sp.add_argument("--params", required=True, help="HANDOFF.json")
    speeds = sp.add_mutually_exclusive_group(required=True)
    speeds.add_argument("--velocities", type=floats, help="comma-separated speeds, in --units: one LAMMPS run each")
    speeds.add_argument("--pairs", type=floats,
                        help="comma-separated speeds, in --units: one pair per speed, all in ONE LAMMPS run")
    sp.add_argument("--units", choices=["atomistic", "dem"], default="dem",
                    help="speeds in sigma/tau (mapped to the DEM by the hand-off's measured scale) or d/sqrt(d/g)")
    sp.add_argument("--wall", action="store_true", help="one sphere onto the flat wall instead of two spheres")


def _contact_damping(law, velocity: float) -> float:
    """The eta (1/(d sqrt(d/g))) a head-on contact closing at ``velocity`` (d/sqrt(d/g)) gets from ``law``."""
    if isinstance(law.damping, DampingTable):
        return law.damping.at(velocity)
    return law.damping_coefficient


def do_restitution(args) -> list[dict]:
    """e(v) of the handed-off contact from real two-body impacts, one row per speed: one law for every impact (a
    damping table acts per contact, by its closing speed); ``--pairs`` runs all of them in one LAMMPS run."""
    doc = check_tables(load_params(args.params))
    material, law = from_handoff(doc, parents=False)  # load_params checked the parents
    option = "--pairs" if args.pairs is not None else "--velocities"
    velocities = check_reals(option, args.pairs if args.pairs is not None else args.velocities, 0.0,
                             MAX_IMPACT_SPEED, lo_open=True)
    if not velocities:
        raise ParameterError(option, "", "at least one speed > 0")
    dem = {v: handoff_dem_velocity(doc, v) if args.units == "atomistic" else v for v in velocities}
    contact = material.wall_contact() if args.wall else material.pair_contact()
    for v in velocities:  # past the overlap rule a sphere is pushed through a LAMMPS flat wall: refused before any run
        if args.wall:
            try:
                choose_timestep(contact, dem[v])
            except ParameterError as err:  # named by the option the speed came in
                raise ParameterError(option, v if args.units == "dem" else f"{v} sigma/tau = {dem[v]:.6g} d/tau",
                                     err.allowed) from None
        try:
            check_impact_speeds(material, [dem[v]], args.wall)
        except ParameterError as err:
            raise ParameterError(option, v if args.units == "dem" else f"{v} sigma/tau = {dem[v]:.6g} d/tau",
                                 err.allowed) from None
        if not 0.0 < dem[v] <= MAX_IMPACT_SPEED:  # only in sigma/tau (a DEM speed was checked above)
            raise ParameterError(option, f"{v} sigma/tau = {dem[v]:.6g} d/tau",
                                 f"a speed in (0, {MAX_IMPACT_SPEED * v / dem[v]:.6g}] sigma/tau (the hand-off's "
                                 f"scale maps it into the DEM's (0, {MAX_IMPACT_SPEED:g}] d/tau)")
    if args.pairs is not None:
        results = law_restitutions(material, law, [dem[v] for v in velocities], wall=args.wall)
    else:
        results = [law_restitution(material, law, dem[v], wall=args.wall) for v in velocities]
    table = damping_table(doc)
    rows = []
    for v, (e, outcome) in zip(velocities, results, strict=True):
        rows.append({"velocity": v, "units": "sigma/tau" if args.units == "atomistic" else "d/sqrt(d/g)",
                     "velocity_dem": dem[v], "restitution": e, "outcome": outcome,
                     "damping": _contact_damping(law, dem[v]),
                     "in_fitted_range": None if table is None else table.covers(dem[v]),
                     "hertz_overlap": hertz_max_overlap(contact, dem[v]) / contact.sphere_radius})
    if not args.json:
        for r in rows:
            past = "; Hertz overlap past 0.5 R: a calibration, not a prediction" if r["hertz_overlap"] > 0.5 else ""
            print(f"v = {r['velocity']:g} {r['units']} (DEM {r['velocity_dem']:.4g}): e = {r['restitution']:.4f} "
                  f"({r['outcome']}{'' if r['in_fitted_range'] in (None, True) else ', outside the fitted speeds'}"
                  f"{past})")
    return rows


def add_provenance(sp) -> None:
    """The options of ``provenance``."""
    sp.add_argument("handoff", nargs="?", default=None,
                    help="HANDOFF.json, or a campaign folder (with --verify: its statistics from its impact records)")
    sp.add_argument("--verify", action="store_true",
                    help="check every hash and re-derive every parameter from its parents; exit 1 on any mismatch")
    sp.add_argument("--quick", action="store_true",
                    help="with --verify: re-derive the tables from the records only, without the LAMMPS re-runs")
    sp.add_argument("--rerun", type=int, default=0, metavar="K",
                    help="with --verify: also re-run K of the raw records and compare: collisions of a hand-off "
                         "(~10 s each), impacts of a campaign folder (minutes each at 4,096 spheres)")
    sp.add_argument("--check", metavar="STORE", default=None,
                    help="check every record and cache entry of a store instead; exit 1 if any is bad")
    sp.add_argument("--repair", action="store_true", help="with --check: remove the bad ones (a rerun rebuilds them)")
    sp.add_argument("--prov-json", help="write W3C PROV-JSON here")
    sp.add_argument("--bundle", metavar="DIR", default=None,
                    help="copy the hand-off and every record of its lineage into DIR (new or empty): "
                         "DIR/handoff.json verifies wherever DIR goes")


def do_provenance(args) -> dict:
    """The lineage of a hand-off file, or a check of a record store (--check)."""
    if args.check is not None:
        return _check_store(args)
    if args.repair:
        raise ParameterError("--repair", True, "used with --check STORE")
    if args.handoff is None:
        raise ParameterError("HANDOFF", None, "a hand-off file, a campaign folder with --verify (or --check STORE)")
    check_int("--rerun", args.rerun, 0, 10_000)
    if Path(args.handoff).is_dir():
        return _verify_campaign(args)
    if args.bundle is not None:
        if args.verify or args.prov_json:
            raise ParameterError("--bundle", args.bundle, "given alone (then run --verify on DIR/handoff.json)")
        result = bundle(args.handoff, args.bundle)
        if not args.json:
            print(f"bundled {result['records']} records with {result['handoff']}")
        return result | {"ok": True}
    if args.quick and not args.verify:
        raise ParameterError("--quick", True, "used with --verify")
    if args.rerun and not args.verify:
        raise ParameterError("--rerun", args.rerun, "used with --verify")
    lineage = provenance(args.handoff, verify=args.verify, quick=args.quick, rerun=args.rerun)
    if args.prov_json and lineage["handoff"]:
        write_json(args.prov_json, prov_json(lineage["handoff"], lineage))
    if not args.json:
        print(f"hand-off {lineage['handoff']}")
        for r in lineage["records"]:
            print(f"{'  ' * (r['depth'] + 1)}{r['id'][:16]} {r['kind']} {r.get('key_inputs', '')}"
                  + ("" if r["ok"] else "  HASH MISMATCH"))
        if lineage.get("rederived"):
            print(f"re-derived: {lineage['rederived']}")
        for e in lineage["errors"]:
            print(f"ERROR: {e}", file=sys.stderr)
    return lineage


#: The verbs of this group: options, handler, whether a result reports a failure (exit 1).
COMMANDS = {
    "fit-dissipation": Verb(add_fit_dissipation, do_fit_dissipation),
    "restitution": Verb(add_restitution, do_restitution),
    "provenance": Verb(add_provenance, do_provenance, lambda r: not r["ok"]),
}

__all__ = ["COMMANDS"]
