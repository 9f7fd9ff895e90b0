"""The hand-off's derived tables re-derived, not believed (issue 27): ``restitution_check`` and the notes (fit,
calibration, ``beyond_fitted_range``) recomputed from the parent records and, unless ``quick``, from real LAMMPS
impacts with the handed-off law. A value that does not come out the same is named. DEM reduced units (speeds
d/sqrt(d/g)) and LJ units (sigma/tau) as each field says.
"""
from __future__ import annotations

import math

from ..contact import hertz_max_overlap
from ..mesoscale.contact_law import from_handoff
from ..provenance import RecordError, Store, handoff
from .calibration import law_restitution

#: Relative tolerance of a value re-derived by arithmetic (a speed mapped by the scale, a copied number).
ARITHMETIC_RTOL = 1e-12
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
        e_dem, _ = law_restitution(material, law, v_dem)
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


def rederive_errors(doc: dict, store: Store, quick: bool = False) -> list[str]:
    """Every derived table of a verified hand-off document recomputed: what does not come out the same.

    Parameters
    ----------
    doc : dict
        A hand-off document that passed :func:`multiscale.provenance.handoff.verify` and whose parameters
        re-derive from their parents (DEM reduced units).
    store : Store
        Its record store.
    quick : bool
        Skip the LAMMPS re-runs (``restitution_check``'s e_dem and ``notes.beyond_fitted_range``'s e): only the
        values that come from records and arithmetic are checked.

    Returns
    -------
    list of str
        One message per value that differs, naming its field (empty: all re-derive). A hand-off without a fit note
        (not written by ``fit-dissipation``) gives none.
    """
    if "fit" not in doc.get("notes", {}):
        return []
    errors = _fit_errors(doc, store) + _calibration_errors(doc, store)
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


__all__ = ["ARITHMETIC_RTOL", "LAMMPS_ATOL", "rederive_errors", "check_tables"]
