"""The surface energy handed over from the atoms: the work of adhesion an adhesive sweep measured (two (100)
half-crystals, :func:`multiscale.atomistic.adhesion.work_of_adhesion`), gamma = w/2, mapped to the DEM by the same
elastic similarity as the speed (:mod:`.scale`): gamma / (E* R) equal on both scales, so that the JKR contact's
dimensionless groups (Johnson, Kendall & Roberts, Proc. R. Soc. A 324 (1971) 301) and hence its sticking velocity
(Thornton & Ning, Powder Technol. 99 (1998) 154) map by the speed factor. LJ units in
(epsilon/sigma^2), DEM reduced units out (m g/d).
"""
from __future__ import annotations

from dataclasses import replace

from ..atomistic.sweep import summary_from_record
from ..laws import ContactModel, DampingTable
from ..mesoscale.material import Material
from ..provenance import RecordError, Store, quantity
from .calibration import law_restitutions
from .dissipation import MIN_SPEEDS, FitError
from .scale import ScaleMap

#: The rule of the mapping, as recorded.
SURFACE_ENERGY_RULE = "gamma_dem = (w/2) x (E*_dem R_dem) / (E*_atom R_atom), E*_atom the loading-curve modulus"


def surface_energy_dem(gamma_atom: float, scale: ScaleMap, radius_dem: float) -> float:
    """The DEM surface energy of an atomistic one.

    Parameters
    ----------
    gamma_atom : float
        Surface energy per surface of the atoms, w/2, epsilon/sigma^2.
    scale : ScaleMap
        The measured scale (E*_atom in epsilon/sigma^3 and R in sigma; E*_dem in m g/d^2).
    radius_dem : float
        The DEM sphere radius, d.

    Returns
    -------
    float
        gamma_dem = gamma_atom (E*_dem R_dem) / (E*_atom R_atom), m g/d.
    """
    return gamma_atom * scale.modulus_dem * radius_dem / (scale.modulus_atomistic * scale.radius)


def sweep_parents(store: Store, sweep: dict) -> tuple[dict | None, list[dict]]:
    """(the ``atomistic.adhesion`` record of an adhesive sweep, None for WCA; its collision records) among a sweep
    record's parents; RecordError for an adhesive sweep without the adhesion record of its own cross interaction."""
    records = [store.load(i) for i in sweep["parents"]]
    cross = sweep["inputs"].get("cross")
    found = [r for r in records if r["kind"] == "atomistic.adhesion" and cross is not None
             and all(r["inputs"].get(k) == cross.get(k) for k in ("epsilon_cross", "cutoff_cross"))]
    if cross is not None and not found:
        raise RecordError(f"sweep record {sweep['id'][:16]} is adhesive (epsilon_cross {cross.get('epsilon_cross')}) "
                          f"but names no work-of-adhesion record of that interaction among its parents")
    return (found[0] if found else None, [r for r in records if r["kind"] == "atomistic.collision"])


def fitted_runs(store: Store, sweep: dict) -> tuple[dict | None, list[dict]]:
    """(adhesion record or None, the run summaries the bridge fits): an adhesive sweep's stuck runs left out (they
    have no rebound: their e_cm is the contact's vibration, not a restitution)."""
    adhesion, collisions = sweep_parents(store, sweep)
    runs = [summary_from_record(r) for r in collisions]
    if adhesion is None:
        return None, runs
    kept = [r for r in runs if r["outcome"] != "stick"]
    bouncing = sorted({r["velocity"] for r in kept})
    if len(bouncing) < MIN_SPEEDS:  # said in the words of the adhesive sweep, not the fit's
        stuck = sorted({r["velocity"] for r in runs} - set(bouncing))
        raise FitError(f"the adhesive particles stuck in every seed at {len(stuck)} of the sweep's "
                       f"{len(stuck) + len(bouncing)} speeds ({', '.join(f'{v:g}' for v in stuck)} sigma/tau); a "
                       f"dissipation fit needs runs that bounce at >= {MIN_SPEEDS} speeds, here {len(bouncing)}: "
                       f"add faster speeds or weaken epsilon_cross (the runs made are reused)")
    return adhesion, kept


def surface_energy_record(store: Store, adhesion: dict, scale_rec: dict, scale: ScaleMap,
                          material: Material) -> dict:
    """The ``bridge.adhesion`` record: the atoms' gamma = w/2 (epsilon/sigma^2) and its DEM value (m g/d), its
    parents the adhesion and scale records; reused from the store when the same."""
    inputs = {"adhesion": adhesion["id"], "scale": scale_rec["id"], "radius_dem": material.radius,
              "rule": SURFACE_ENERGY_RULE, "units": "epsilon/sigma^2 -> m g/d"}
    old = store.lookup("bridge.adhesion", inputs)
    if old is not None:
        return old
    gamma_atom = 0.5 * adhesion["outputs"]["work_of_adhesion"]["value"]
    outputs = {"surface_energy": quantity(surface_energy_dem(gamma_atom, scale, material.radius), "m g/d"),
               "surface_energy_atomistic": quantity(gamma_atom, "epsilon/sigma^2"),
               "cross_interaction": {k: adhesion["inputs"][k] for k in ("epsilon_cross", "cutoff_cross")}}
    return store.write("bridge.adhesion", inputs, outputs, [adhesion["id"], scale_rec["id"]])


def with_surface_energy(material: Material, gamma_dem: float | None) -> Material:
    """``material`` with the DEM surface energy ``gamma_dem`` (m g/d; ``material`` itself for None); an SI
    origin's surface energy no longer applies and is dropped from ``si``."""
    if gamma_dem is None:
        return material
    si = {k: v for k, v in material.si.items() if k != "surface_energy_J_m2"}
    return replace(material, surface_energy=gamma_dem, si=si)


def capture_note(sweep: dict, speed: float, material: Material, normal: str, table: DampingTable,
                 friction: float | None) -> dict:
    """The atoms' capture bracket (sigma/tau, and x ``speed`` in d/sqrt(d/g)) beside the elastic JKR sticking
    velocity of the handed-over sphere-sphere contact (d/sqrt(d/g); its damping not counted) and what the
    handed-over law itself (damping table included) does at the bracket's two ends: one real LAMMPS run of two
    sphere pairs (:func:`~.calibration.law_restitutions`); it reproduces the capture where the lower end sticks
    and the upper bounces. The law: ``normal`` with the damping ``table`` and ``friction`` (DEM reduced units)."""
    law = ContactModel.from_material(material, normal, damping=table, friction=friction)
    cap = sweep["outputs"]["capture"]
    ends = [k for k in ("all_stick_below", "first_escape") if cap[k] is not None]
    dem = {k: speed * cap[k] for k in ends}
    outcomes = dict(zip(ends, (o for _, o in law_restitutions(material, law, [dem[k] for k in ends])), strict=True))
    return {"atomistic_sigma_tau": {k: cap[k] for k in ("all_stick_below", "first_escape")}, "dem": dem,
            "dem_outcomes": outcomes, "stick_fraction": cap["stick_fraction"],
            "jkr_sticking_velocity_dem": law.normal.sticking_velocity(material.pair_contact()),
            "note": "the capture speed lies between the two ends (a bracket from the swept speeds, not a fit); the "
                    "JKR value is the elastic contact's, without its damping; dem_outcomes are the handed-over law's"}


__all__ = ["SURFACE_ENERGY_RULE", "surface_energy_dem", "sweep_parents", "fitted_runs", "surface_energy_record",
           "with_surface_energy", "capture_note"]
