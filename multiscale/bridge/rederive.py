"""The hand-off's derived records and tables re-derived, not believed (issue 27): the fit from the raw collision
records, the scale, the calibration (LAMMPS), ``restitution_check`` and the notes (fit, calibration,
``beyond_fitted_range``) recomputed and, unless ``quick``, re-run in LAMMPS with the handed-off law. A value that
does not come out the same is named. DEM reduced units (speeds d/sqrt(d/g)) and LJ units (sigma/tau) as each field
says.
"""
from __future__ import annotations

import math

from ..atomistic.collision import collide
from ..atomistic.protocol import NVESettings
from ..atomistic.sweep import thermal_seed
from ..atomistic.thermalization import thermal_pair, thermalize
from ..errors import check_int
from ..contact import hertz_max_overlap
from ..mesoscale.contact_law import from_handoff
from ..mesoscale.material import Material
from ..provenance import RecordError, Store, atoms_hash, handoff
from .adhesion import fitted_runs, surface_energy_dem, sweep_parents
from .calibration import calibrate, law_restitution
from .friction import friction_errors
from .moments import moments_errors
from .dissipation import fit_restitution
from .scale import SCALE_UNITS, measure_scale

#: Relative tolerance of a value re-derived by arithmetic (a speed mapped by the scale, a copied number).
ARITHMETIC_RTOL = 1e-12
#: Relative tolerance of a fit or a calibration redone (least squares and brentq on the same data: the same digits
#: on the same machine; room for another BLAS or compiler).
REFIT_RTOL = 1e-9
#: Absolute tolerance of a restitution re-run in LAMMPS (the same engine gives the same digits; this leaves room
#: for another compiler's round-off only).
LAMMPS_ATOL = 1e-9


def _differs(a, b, rtol: float = ARITHMETIC_RTOL, atol: float = 0.0) -> bool:
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        if a != a and b != b:
            return False
        return not math.isclose(a, b, rel_tol=rtol, abs_tol=atol)
    return a != b


def _record(store: Store, rid, what: str, errors: list) -> dict | None:
    try:
        return store.load(rid)
    except (RecordError, TypeError) as err:
        errors.append(f"{what}: its record {rid!r} cannot be read ({err})")
        return None


def _fit_errors(doc: dict, store: Store) -> list[str]:
    """notes.fit and restitution_check's atomistic columns against the fit record."""
    errors: list[str] = []
    fit_note = doc.get("notes", {}).get("fit", {})
    rec = _record(store, fit_note.get("record"), "notes.fit", errors)
    if rec is None:
        return errors
    out = rec["outputs"]
    chosen = out["fits"].get(out["chosen"], {})
    if fit_note.get("form") != out["chosen"]:
        errors.append(f"notes.fit.form {fit_note.get('form')!r} is not the fit record's {out['chosen']!r}")
    for name, p in chosen.get("parameters", {}).items():
        if _differs(fit_note.get("parameters", {}).get(name), p["value"]):
            errors.append(f"notes.fit.parameters.{name} = {fit_note.get('parameters', {}).get(name)!r} is not the "
                          f"fit record's {p['value']!r}")
    data = out["data"]
    rows = doc.get("restitution_check", [])
    if len(rows) != len(data["speeds"]):
        errors.append(f"restitution_check has {len(rows)} rows; the fit has {len(data['speeds'])} speeds")
        return errors
    for i, (row, v, e, sem) in enumerate(zip(rows, data["speeds"], data["means"], data["stderrs"], strict=True)):
        for key, value in (("velocity_atomistic", v), ("e_atomistic", e), ("e_atomistic_sem", sem)):
            if _differs(row.get(key), value):
                errors.append(f"restitution_check[{i}].{key} = {row.get(key)!r} is not the fit record's {value!r}")
    return errors


def _calibration_errors(doc: dict, store: Store) -> list[str]:
    """notes.calibration against the calibration record."""
    errors: list[str] = []
    note = doc.get("notes", {}).get("calibration", {})
    rec = _record(store, note.get("record"), "notes.calibration", errors)
    if rec is None:
        return errors
    cal = rec["outputs"]["calibration"]
    for key, value in (("residuals", cal["residuals"]), ("speeds", cal["speeds"]),
                       ("lammps_runs", rec["outputs"]["lammps_runs"])):
        got = note.get(key)
        if not isinstance(value, list):
            bad = _differs(got, value)
        else:
            bad = not isinstance(got, list) or len(got) != len(value) or any(map(_differs, got, value))
        if bad:
            errors.append(f"notes.calibration.{key} is not the calibration record's")
    return errors


def _lammps_errors(doc: dict) -> list[str]:
    """restitution_check's DEM columns and notes.beyond_fitted_range re-run: real two-body LAMMPS impacts with the
    hand-off's own law (the pair, and the wall for the notes)."""
    errors: list[str] = []
    material, law = from_handoff(doc, parents=False)
    speed = doc["scale"]["speed"]["value"]
    contact = material.pair_contact()
    for i, row in enumerate(doc.get("restitution_check", [])):
        v_dem = speed * row["velocity_atomistic"]
        if _differs(row.get("velocity_dem"), v_dem):
            errors.append(f"restitution_check[{i}].velocity_dem = {row.get('velocity_dem')!r} is not scale.speed x "
                          f"velocity_atomistic = {v_dem!r}")
        e_dem, _ = law_restitution(material, law, v_dem, past_radius=True)  # as restitution_check ran it
        if _differs(row.get("e_dem"), e_dem, 0.0, LAMMPS_ATOL):
            errors.append(f"restitution_check[{i}].e_dem = {row.get('e_dem')!r}; a LAMMPS impact with the hand-off's "
                          f"law at {v_dem:.6g} d/tau gives {e_dem!r}")
        overlap = hertz_max_overlap(contact, v_dem) / contact.sphere_radius
        if _differs(row.get("hertz_overlap"), overlap):
            errors.append(f"restitution_check[{i}].hertz_overlap is not the Hertz overlap {overlap!r}")
    for i, row in enumerate(doc.get("notes", {}).get("beyond_fitted_range", [])):
        v = row["velocity_dem"]
        if _differs(row.get("velocity_atomistic"), v / speed):
            errors.append(f"notes.beyond_fitted_range[{i}].velocity_atomistic is not velocity_dem / scale.speed")
        for wall, e_key, o_key in ((False, "e_pair", "outcome_pair"), (True, "e_wall", "outcome_wall")):
            e, outcome = law_restitution(material, law, v, wall=wall)
            if _differs(row.get(e_key), e, 0.0, LAMMPS_ATOL) or row.get(o_key) != outcome:
                errors.append(f"notes.beyond_fitted_range[{i}].{e_key} = {row.get(e_key)!r} ({row.get(o_key)}); a "
                              f"LAMMPS impact at {v:g} d/tau gives {e!r} ({outcome})")
        if law.damping is not None and hasattr(law.damping, "at"):
            if _differs(row.get("damping"), law.damping.at(v)):
                errors.append(f"notes.beyond_fitted_range[{i}].damping is not the table's eta at {v:g}")
            if row.get("in_fitted_range") != law.damping.covers(v):
                errors.append(f"notes.beyond_fitted_range[{i}].in_fitted_range is not the table's")
    return errors


def _same_list(a, b, rtol: float) -> bool:
    return isinstance(a, list) and isinstance(b, list) and len(a) == len(b) and not any(
        _differs(x, y, rtol) for x, y in zip(a, b, strict=True))


def _calibration_id(doc: dict) -> str:
    """The calibration record the damping parameters name as their source (the table's, else the coefficient's)."""
    p = doc["parameters"]
    return p.get("damping_coefficients", p.get("damping", {})).get("source", ":").split(":", 1)[0]


def _chain_errors(doc: dict, store: Store, quick: bool) -> list[str]:
    """The records between the raw collisions and the hand-off recomputed from their parents (issue 27 #3: a
    self-consistent record is not believed): the fit from the sweep's collision records, the scale from the fit
    and the loading curves, the calibration's inputs from both and, unless ``quick``, its damping table by real
    LAMMPS impacts. Only raw collision records are believed."""
    errors: list[str] = []
    cid = _calibration_id(doc)
    if doc.get("notes", {}).get("calibration", {}).get("record") != cid:
        errors.append(f"notes.calibration.record is not the damping table's source record {cid}")
    cal = _record(store, cid, "the calibration", errors)
    if cal is None:
        return errors
    fit = _record(store, cal["inputs"].get("fit"), "the calibration's fit", errors)
    scale = _record(store, cal["inputs"].get("scale"), "the calibration's scale", errors)
    sweep = None if fit is None else _record(store, fit["inputs"].get("sweep"), "the fit's sweep", errors)
    if fit is None or scale is None or sweep is None:
        return errors
    try:
        adhesion, runs = fitted_runs(store, sweep)
    except RecordError as err:  # an adhesive sweep without its own work-of-adhesion record
        return errors + [str(err)]
    chosen, _ = fit_restitution(runs, key=fit["inputs"].get("target", "restitution"))
    out = fit["outputs"]
    if chosen.form != out["chosen"]:
        errors.append(f"fit record {fit['id'][:16]}: its collisions give the form {chosen.form!r}, not "
                      f"{out['chosen']!r}")
        return errors
    for name, value in zip(chosen.names, chosen.values, strict=True):
        if _differs(out["fits"][chosen.form]["parameters"][name]["value"], value, REFIT_RTOL):
            errors.append(f"fit record {fit['id'][:16]}: {name} refitted from its collisions is {value!r}, not "
                          f"{out['fits'][chosen.form]['parameters'][name]['value']!r}")
    if not (_same_list(out["data"]["speeds"], list(chosen.speeds), REFIT_RTOL)
            and _same_list(out["data"]["means"], list(chosen.means), REFIT_RTOL)):
        errors.append(f"fit record {fit['id'][:16]}: its speeds and means are not its collisions'")
    material = Material(**scale["inputs"]["material"])
    redone = measure_scale(runs, chosen.values[chosen.names.index("v_y")], material)
    for key in SCALE_UNITS:
        if _differs(scale["outputs"][key]["value"], getattr(redone, key), REFIT_RTOL):
            errors.append(f"scale record {scale['id'][:16]}: {key} from its collisions is "
                          f"{getattr(redone, key)!r}, not {scale['outputs'][key]['value']!r}")
    inputs = cal["inputs"]
    if not (_same_list(inputs.get("speeds_atomistic"), list(chosen.speeds), REFIT_RTOL)
            and _same_list(inputs.get("targets"), list(chosen.means), REFIT_RTOL)):
        errors.append(f"calibration record {cid[:16]}: its speeds and targets are not the fit's")
    errors += _material_errors(doc, cid, inputs.get("material"), scale["inputs"]["material"], redone, adhesion)
    if adhesion is None and inputs.get("allow_stuck"):
        errors.append(f"calibration record {cid[:16]}: allow_stuck is for a measured surface energy; its sweep is WCA")
    if not quick and not errors:
        again = calibrate(inputs["speeds_atomistic"], inputs["targets"], inputs["target_sems"], redone.speed,
                          Material(**inputs["material"]), friction=inputs.get("friction"),
                          normal=inputs.get("normal_model", "jkr"), allow_stuck=inputs.get("allow_stuck", False))
        if not _same_list(cal["outputs"]["damping_coefficients"]["value"], list(again.damping), REFIT_RTOL):
            errors.append(f"calibration record {cid[:16]}: its damping table is not what a calibration on its "
                          f"inputs gives in LAMMPS ({again.damping!r})")
    return errors


def _material_errors(doc: dict, cid: str, given: dict | None, scale_material: dict, redone,
                     adhesion: dict | None) -> list[str]:
    """The calibration's material must be the scale's; when the sweep was adhesive, with the surface energy (also
    the hand-off's, measured) that the sweep's adhesion record gives through the re-derived scale; a WCA sweep's
    hand-off cannot say its surface energy was measured (DEM reduced units)."""
    handed = doc["parameters"].get("surface_energy", {})
    if adhesion is None:
        errors = [] if given == scale_material else [f"calibration record {cid[:16]}: its material is not the scale's"]
        return errors + ([] if handed.get("origin") != "measured" else [
            "surface_energy says origin 'measured', but its sweep is of WCA particles: no adhesion to measure"])
    radius = Material(**scale_material).radius
    gamma = surface_energy_dem(0.5 * adhesion["outputs"]["work_of_adhesion"]["value"], redone, radius)
    errors = []
    others = ("surface_energy", "si")
    if given is None or _differs(given.get("surface_energy"), gamma, REFIT_RTOL) or \
            {k: v for k, v in given.items() if k not in others} != \
            {k: v for k, v in scale_material.items() if k not in others}:
        errors.append(f"calibration record {cid[:16]}: its material is not the scale's with the surface energy "
                      f"{gamma!r} that the sweep's work of adhesion gives")
    if handed.get("origin") != "measured" or _differs(handed.get("value"), gamma, REFIT_RTOL):
        errors.append(f"surface_energy: the sweep measured its adhesion, which gives {gamma!r} (measured), not "
                      f"{handed.get('value')!r} ({handed.get('origin')})")
    return errors


#: The outputs of a collision record compared when it is re-run (LJ units), and their relative tolerance: LAMMPS on
#: the same build gives the same digits.
RERUN_KEYS = ("restitution", "restitution_cm", "stop_time", "kinetic_cm_final", "dissipated_thermal",
              "dissipated_potential")
RERUN_RTOL = 1e-9


def _collision_ids(doc: dict, store: Store) -> list[str]:
    """The raw collision records under the hand-off (the fit's sweep's parents), by (velocity, seed)."""
    cal = store.load(_calibration_id(doc))
    sweep = store.load(store.load(cal["inputs"]["fit"])["inputs"]["sweep"])
    records = sweep_parents(store, sweep)[1]
    return [r["id"] for r in sorted(records, key=lambda r: (r["inputs"]["velocity"], r["inputs"]["seed"]))]


def rerun_errors(doc: dict, store: Store, k: int) -> list[str]:
    """``k`` of the hand-off's raw collision records (evenly spread over its speeds and seeds) re-run in LAMMPS from
    their own inputs, thermalisation included: the thermalised state's hash and the outputs :data:`RERUN_KEYS` must
    come out the same. The only check of the believed inputs themselves; ~10 s a collision at R = 6.5 sigma.

    Parameters
    ----------
    doc : dict
        A verified hand-off document written by ``fit-dissipation``.
    store : Store
        Its record store.
    k : int
        How many collisions to re-run, >= 0 (more than there are: all).

    Returns
    -------
    list of str
        One message per collision record that does not reproduce, naming it and the first value that differs.
    """
    k = check_int("rerun", k, 0, None)
    ids = _collision_ids(doc, store)
    picked = sorted({ids[round(i * (len(ids) - 1) / max(k - 1, 1))] for i in range(min(k, len(ids)))})
    errors = []
    for rid in picked:
        rec = store.load(rid)
        inp = rec["inputs"]
        seed = thermal_seed(inp["seed"], inp["velocity"]) if inp.get("independent_states") else inp["seed"]
        reg = inp.get("registry", "held")  # records made before the choice are held ones
        pair = thermal_pair(inp["radius"], inp["temperature"], inp["thermostat_steps"], inp["dt"], reg,
                            inp.get("cross"))  # an adhesive sweep's cross interaction, None for WCA
        hot = thermalize(pair, inp["temperature"], inp["thermostat_steps"], seed, inp["dt"], registry=reg)
        state = store.load(rec["parents"][0])["outputs"].get("state_atoms_sha256")
        if atoms_hash(hot) != state:
            errors.append(f"collision record {rid[:16]} (v = {inp['velocity']:g}, seed {inp['seed']}): its "
                          f"thermalised state does not come out the same")
            continue
        again = collide(hot, inp["velocity"], inp["dt"], settings=NVESettings(**inp["nve"])).to_dict()
        for key in RERUN_KEYS:
            if _differs(rec["outputs"][key]["value"], again[key], RERUN_RTOL):
                errors.append(f"collision record {rid[:16]} (v = {inp['velocity']:g}, seed {inp['seed']}): {key} "
                              f"re-run is {again[key]!r}, the record says {rec['outputs'][key]['value']!r}")
                break
    return errors


def rederive_errors(doc: dict, store: Store, quick: bool = False) -> list[str]:
    """Every derived record and table of a verified hand-off document recomputed from the raw collision records
    (the fit, the scale, the calibration; then ``restitution_check`` and the notes): what does not come out the
    same.

    Parameters
    ----------
    doc : dict
        A hand-off document that passed :func:`multiscale.provenance.handoff.verify` and whose parameters
        re-derive from their parents (DEM reduced units).
    store : Store
        Its record store.
    quick : bool
        Skip the LAMMPS re-runs (the calibration, ``restitution_check``'s e_dem and ``notes.beyond_fitted_range``'s
        e): only the values that come from records, fits and arithmetic are checked.

    Returns
    -------
    list of str
        One message per value that differs, naming its field (empty: all re-derive). A hand-off without a fit note
        (not written by ``fit-dissipation``) gives none.
    """
    if "fit" not in doc.get("notes", {}) or not _calibration_id(doc):
        return []
    errors = _chain_errors(doc, store, quick)
    errors += _fit_errors(doc, store) + _calibration_errors(doc, store) + friction_errors(doc, store)
    errors += moments_errors(doc, store, from_handoff(doc, parents=False)[0])
    if not quick and "speed" in doc.get("scale", {}):
        errors += _lammps_errors(doc)
    return errors


def check_tables(doc: dict | None, quick: bool = True) -> dict | None:
    """``doc`` (a verified hand-off whose parameters re-derive; None stays None) if its derived tables re-derive
    too (:func:`rederive_errors`, records only by default: what every verb that takes ``--params`` checks before it
    runs), else HandoffError naming each table value that does not."""
    if doc is None:
        return None
    try:
        store = Store(doc["store"], create=False)
    except RecordError as err:
        raise handoff.HandoffError(f"the store of the hand-off: {err}") from None
    errors = rederive_errors(doc, store, quick)
    if errors:
        raise handoff.HandoffError(f"hand-off {doc.get('id')}: its tables do not re-derive from its records: "
                                   + "; ".join(errors))
    return doc


__all__ = ["ARITHMETIC_RTOL", "REFIT_RTOL", "LAMMPS_ATOL", "RERUN_KEYS", "RERUN_RTOL", "rerun_errors",
           "rederive_errors", "check_tables"]
