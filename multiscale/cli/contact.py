"""Contact and sphere verbs: ``validate-contact`` (SI in, DEM reduced out), ``aggregate`` and ``fragments`` (d = 1)."""
from __future__ import annotations

import time
from pathlib import Path

from ..contact import recommended_model, sphere_sphere, tabor_parameter
from ..contact.tabor import DEFAULT_EQUILIBRIUM_SEPARATION
from ..errors import ParameterError
from ..laws import models
from ..mesoscale.aggregate import (DEFAULT_FRACTAL_DIMENSION, DEFAULT_METHOD, DEFAULT_PREFACTOR, METHODS, generate,
                                  write_aggregate)
from ..mesoscale.contact_law import bond_overlap, contact_from, from_handoff
from ..mesoscale.dem import read_spheres
from ..mesoscale.fragments import TOUCH_TOLERANCE, find_fragments
from ..mesoscale.material import from_si
from ..mesoscale.morphology import describe
from ..mesoscale.validation import validate_contact
from ..units import DEMUnits
from .options import Verb


def add_validate_contact(sp) -> None:
    """The options of ``validate-contact``."""
    sp.add_argument("--model", choices=list(models("normal")), default="jkr", help="normal contact model")
    sp.add_argument("--youngs-modulus", type=float, help="Young's modulus, Pa")
    sp.add_argument("--poisson", type=float, help="Poisson's ratio")
    sp.add_argument("--surface-energy", type=float, default=0.0, help="J/m^2, per surface (work of adhesion / 2)")
    sp.add_argument("--diameter", type=float, help="sphere diameter, m")
    sp.add_argument("--density", type=float, help="kg/m^3")
    sp.add_argument("--params", help="a hand-off file instead of the SI material")
    sp.add_argument("--friction", type=float, default=None, help="Mindlin friction coefficient added to the law")
    sp.add_argument("--z0", type=float, default=DEFAULT_EQUILIBRIUM_SEPARATION,
                    help="equilibrium separation for the Tabor parameter, m")


def do_validate_contact(args) -> list[dict]:
    """Two-body LAMMPS runs of the contact law against theory; one dict per check."""
    friction, units = args.friction, None
    if args.params:
        given = [f for f in ("youngs_modulus", "poisson", "diameter", "density") if getattr(args, f) is not None]
        given += ["surface_energy"] * (args.surface_energy != 0.0)
        if given:  # the hand-off is the material: an SI value beside it would be ignored
            raise ParameterError("--" + given[0].replace("_", "-"), getattr(args, given[0]),
                                 "left out with --params (the hand-off file gives the material)")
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


def add_aggregate(sp) -> None:
    """The options of ``aggregate``."""
    sp.add_argument("--n", type=int, required=True, help="number of spheres")
    sp.add_argument("--fractal-dimension", type=float, default=DEFAULT_FRACTAL_DIMENSION, help="Df")
    sp.add_argument("--prefactor", type=float, default=DEFAULT_PREFACTOR, help="kf of N = kf (Rg/a)^Df")
    sp.add_argument("--method", choices=list(METHODS), default=DEFAULT_METHOD, help="aggregation algorithm")
    sp.add_argument("--seed", type=int, default=None, help="random seed (None: fresh entropy)")
    sp.add_argument("--overlap", type=float, default=0.0, help="contact overlap, d (e.g. the JKR equilibrium one)")
    sp.add_argument("--equilibrium", action="store_true",
                    help="build at the equilibrium overlap of the contact law of --params (None: the report regime)")
    sp.add_argument("--params", default=None, help="hand-off file whose contact law --equilibrium uses")
    sp.add_argument("--out", help="FILE.extxyz")


def do_aggregate(args) -> dict:
    """One fractal aggregate, its morphology, written as extxyz."""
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


def add_fragments(sp) -> None:
    """The options of ``fragments``."""
    sp.add_argument("file", help="extxyz with per-sphere radii")
    sp.add_argument("--link-distance", type=float, default=TOUCH_TOLERANCE,
                    help="largest surface gap still bonded, d (touching, to extxyz precision; LAMMPS JKR: |delta_c|)")


def do_fragments(args) -> dict:
    """The connected fragments of a sphere file."""
    atoms = read_spheres(args.file)
    frag = find_fragments(atoms.positions, atoms.arrays["radius"], args.link_distance)
    result = frag.to_dict() | {"file": str(args.file), "units": "the file's length unit (d for DEM files)"}
    if not args.json:
        print(f"{frag.n_fragments} fragment(s) of {int(frag.sizes.sum())} spheres: largest {frag.largest}, "
              f"{frag.monomers} monomers, shattering degree {frag.shattering_degree:.4f}; sizes "
              f"{frag.sizes[:20].tolist()}{' ...' if frag.n_fragments > 20 else ''}")
    return result


#: The verbs of this group: options, handler, whether a result reports a failure (exit 1).
COMMANDS = {
    "validate-contact": Verb(add_validate_contact, do_validate_contact, lambda r: not all(c["passed"] for c in r)),
    "aggregate": Verb(add_aggregate, do_aggregate),
    "fragments": Verb(add_fragments, do_fragments),
}

__all__ = ["COMMANDS"]
