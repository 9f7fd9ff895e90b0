"""sweep -> dissipation fit -> calibration -> hand-off file, every step a record in the sweep's store."""
from __future__ import annotations

from dataclasses import asdict, replace
from pathlib import Path

import numpy as np

from ..atomistic.sweep import summary_from_record
from ..errors import ParameterError, check_real
from ..io import read_json
from ..mesoscale.contact_model import ContactModel, Rolling, Twisting
from ..mesoscale.material import REPORT_REGIME, Material
from ..mesoscale.timestep import MAX_SPEED, choose_timestep
from ..provenance import RecordError, Store, handoff, quantity
from .calibration import calibrate, dem_velocity, law_restitution, simulated_restitution
from .dissipation import MAX_BUDGET_ERROR, DissipationFit, fit_restitution, plot_fit

#: The atomistic restitution a calibration targets, by its option name.
TARGETS = {"normal": "restitution_cm", "budget": "restitution"}
DEFAULT_TARGET = "normal"

BRIDGE_ASSUMPTION = ("a mesoscale impact at v (d/tau) corresponds to an atomistic collision at v * v_y,atom / "
                     "v_y,meso: both scales compared at the same ratio to their yield speed")
#: Default mesoscale yield speed v_y,meso (d/sqrt(d/g)) and top impact speed (for the recommended dt).
DEFAULT_YIELD_SPEED_MESO, DEFAULT_MAX_IMPACT_SPEED = 1.0, 100.0
#: Relative step of the central differences (fit gradient, damping slope).
_GRADIENT_STEP, _DAMPING_STEP = 1e-6, 0.01


def _with(fit: DissipationFit, values) -> DissipationFit:
    return replace(fit, values=list(values))


def _fit_std(fit: DissipationFit, v: float) -> float:
    """Standard deviation of the fitted e at v from the parameter covariance (delta method, numerical gradient)."""
    p = np.array(fit.values)
    grad = np.zeros(len(p))
    for i in range(len(p)):
        h = _GRADIENT_STEP * max(abs(p[i]), 1e-12)
        up, dn = p.copy(), p.copy()
        up[i] += h
        dn[i] -= h
        grad[i] = (float(_with(fit, up)(v)) - float(_with(fit, dn)(v))) / (2 * h)
    return float(np.sqrt(max(grad @ np.array(fit.covariance) @ grad, 0.0)))


def _sweep_runs(sweep_dir: Path) -> tuple[Store, dict, list[dict]]:
    """The store, the sweep record and its runs' summaries of a folder written by ``multiscale sweep``."""
    meta_path = sweep_dir / "sweep.json"
    if not meta_path.is_file():
        raise ParameterError("SWEEP_DIR", str(sweep_dir), "a folder written by 'multiscale sweep' (with sweep.json)")
    try:
        meta = read_json(meta_path)
    except (OSError, ValueError) as err:
        raise ParameterError("SWEEP_DIR", str(sweep_dir), f"a sweep folder with a readable sweep.json ({err})") \
            from None
    if not isinstance(meta, dict) or not meta.get("record"):
        raise ParameterError("SWEEP_DIR", str(sweep_dir), "a sweep that finished without failed runs")
    store = Store(meta["store"])
    sweep = store.load(meta["record"])
    return store, sweep, [summary_from_record(store.load(pid)) for pid in sweep["parents"]]


def _fit_record(store: Store, sweep: dict, chosen: DissipationFit, fits: list[DissipationFit], target: str) -> dict:
    def params(f):
        return {n: quantity(v, "sigma/tau" if n == "v_y" else "1", u)
                for n, v, u in zip(f.names, f.values, f.uncertainties, strict=True)}
    return store.write("bridge.dissipation_fit",
                       {"sweep": sweep["id"], "forms": sorted(f.form for f in fits), "criterion": "AIC",
                        "max_budget_error": MAX_BUDGET_ERROR, "units": "lj"}
                       | ({} if target == "budget" else {"target": TARGETS[target]}),
                       {"chosen": chosen.form,
                        "fits": {f.form: {"parameters": params(f), "covariance": f.covariance, "aic": f.aic,
                                          "chi2": f.chi2, "residuals": f.residuals} for f in fits},
                        "speed_range": quantity(list(chosen.speed_range), "sigma/tau"),
                        "data": {"speeds": chosen.speeds, "means": chosen.means,
                                 "stderrs": [None if s != s else s for s in chosen.stderrs],
                                 "counts": chosen.counts}},
                       [sweep["id"]])


def _calibration_record(store: Store, fit_rec: dict, chosen: DissipationFit, material: Material,
                        yield_speed_meso: float, friction: float | None) -> dict:
    """The calibration record for these inputs: reused from the store, or calibrated in LAMMPS now."""
    inputs = {"fit": fit_rec["id"], "material": asdict(material), "yield_speed_meso": yield_speed_meso,
              "friction": friction, "bridge": BRIDGE_ASSUMPTION,
              "units": "atomistic lj (sigma/tau) -> DEM reduced (d/sqrt(d/g)) through the yield-speed ratio"}
    old = store.lookup("bridge.calibration", inputs)
    if old is not None:
        return old
    cal = calibrate(chosen, material, yield_speed_meso, friction=friction)
    # uncertainty of eta from that of the target: sigma_eta = sigma_e / |de/deta| (finite difference in LAMMPS)
    v_ref = cal.reference_speed
    sigma_e = _fit_std(chosen, v_ref * cal.yield_speed_atom / yield_speed_meso)
    h = _DAMPING_STEP * cal.damping if cal.damping > 0 else 1.0
    slope = (simulated_restitution(material, cal.damping + h, v_ref, friction)
             - simulated_restitution(material, max(cal.damping - h, 0.0), v_ref, friction)) / (2 * h)
    sigma_eta = abs(sigma_e / slope) if slope else None
    return store.write("bridge.calibration", inputs,
                       {"damping": quantity(cal.damping, handoff.FIELD_UNITS["damping"], sigma_eta),
                        "calibration": cal.to_dict(), "target_uncertainty": sigma_e,
                        "lammps_runs": cal.lammps_runs + 2},
                       [fit_rec["id"]])


def handoff_dem_velocity(doc: dict, v_atom: float) -> float:
    """The DEM speed (d/sqrt(d/g)) that a hand-off's scale bridge gives an atomistic speed (sigma/tau)
    (:func:`~multiscale.bridge.calibration.dem_velocity` with the yield speeds in its notes)."""
    notes = doc["notes"]
    return dem_velocity(v_atom, notes["fit"]["parameters"]["v_y"], notes["calibration"]["yield_speed_meso"])


def restitution_check(fit: DissipationFit, material: Material, damping: float, friction: float | None,
                      v_y_atom: float, v_y_meso: float) -> list[dict]:
    """The DEM contact against the atomistic data, speed by speed: a real two-sphere LAMMPS impact with the
    calibrated ``damping`` at each fitted atomistic speed, mapped by the scale bridge (:func:`dem_velocity`).

    Returns
    -------
    list of dict
        ``velocity_atomistic`` (sigma/tau), ``velocity_dem`` (d/sqrt(d/g)), ``e_atomistic`` and ``e_atomistic_sem``
        (the mean and standard error over seeds; None for one seed), ``e_dem`` (dimensionless).
    """
    law = ContactModel.from_material(material, damping=damping, friction=friction)
    rows = []
    for v, e, sem in zip(fit.speeds, fit.means, fit.stderrs, strict=True):
        v_dem = dem_velocity(v, v_y_atom, v_y_meso)
        e_dem, _ = law_restitution(material, law, v_dem)
        rows.append({"velocity_atomistic": v, "velocity_dem": v_dem, "e_atomistic": e,
                     "e_atomistic_sem": None if sem != sem else sem, "e_dem": e_dem})
    return rows


def _inputs_record(store: Store, cal_rec: dict, friction: float | None, rolling: dict | None,
                   twisting: dict | None) -> dict:
    """The record of what the hand-off takes as given (normal model, friction, rolling, twisting): the source that
    those parameters re-derive from."""
    return store.write("bridge.handoff_inputs", {"calibration": cal_rec["id"], "normal_model": "jkr",
                                                 "friction": friction, "rolling": rolling, "twisting": twisting},
                       {}, [cal_rec["id"]])


def _handoff_parameters(material: Material, cal_rec: dict, inputs_rec: dict) -> dict:
    """Every hand-off parameter with the record field it comes from (``source``, re-derived on every load)."""
    cal, given = cal_rec["id"], inputs_rec["id"]
    source = "from SI via DEMUnits" if material.si.get("units") else "input material (DEM reduced units)"

    def from_material(name, unit, method=source):
        return handoff.parameter(getattr(material, name), unit, method, [cal], source=f"{cal}:inputs.material.{name}")
    damping = cal_rec["outputs"]["damping"]
    params = {
        "normal_model": handoff.parameter("jkr", "-", "chosen: JKR adhesion (the report's model)", [given],
                                          source=f"{given}:inputs.normal_model"),
        "youngs_modulus": from_material("youngs_modulus", "m g/d^2"), "poisson": from_material("poisson", "1"),
        "surface_energy": from_material("surface_energy", "m g/d"),
        "diameter": from_material("diameter", "d", "unit of length"),
        "mass": from_material("mass", "m", "unit of mass"),
        "damping": handoff.parameter(damping["value"], damping["unit"],
                                     "brentq on two-sphere LAMMPS JKR impacts to the fitted atomistic e at the "
                                     "reference speed; uncertainty from the fit covariance", [cal],
                                     damping["uncertainty"], source=f"{cal}:outputs.damping"),
    }
    taken = inputs_rec["inputs"]
    if taken["friction"] is not None:
        params["friction"] = handoff.parameter(taken["friction"], "1", "input", [given],
                                               source=f"{given}:inputs.friction")
    for name in ("rolling", "twisting"):
        for key, value in (taken[name] or {}).items():
            params[f"{name}_{key}"] = handoff.parameter(value, handoff.FIELD_UNITS[f"{name}_{key}"], "input (scene)",
                                                        [given], source=f"{given}:inputs.{name}.{key}")
    return params


def _check_inputs(yield_speed_meso, max_impact_speed, friction, rolling, twisting, target) -> None:
    """Every input of :func:`fit_dissipation` that is not the sweep, checked before anything is read or run."""
    check_real("yield_speed", yield_speed_meso, 0.0, None, lo_open=True)
    check_real("max_impact_speed", max_impact_speed, 0.0, MAX_SPEED, lo_open=True)
    if friction is not None:
        check_real("friction", friction, 0.0, None)
    if rolling is not None:
        Rolling(**rolling)
    if twisting is not None:
        Twisting("sds", **twisting)
    if target not in TARGETS:
        raise ParameterError("target", target, f"one of {', '.join(TARGETS)}")


def _timestep_note(material: Material, max_impact_speed: float) -> dict:
    """The DEM step at the top impact speed, for information (refuses a top speed the contact cannot take)."""
    ts = choose_timestep(material.wall_contact(), max_impact_speed)
    return {"note": "the DEM stage chooses its step per impact speed (choose_timestep); for information, at the top "
                    "speed", "max_impact_speed": max_impact_speed, "dt": ts.dt, "unit": "sqrt(d/g)",
            "governed_by": ts.governed_by}


def fit_dissipation(sweep_dir: str | Path, out: str | Path, material: Material = REPORT_REGIME,
                    yield_speed_meso: float = DEFAULT_YIELD_SPEED_MESO,
                    max_impact_speed: float = DEFAULT_MAX_IMPACT_SPEED, friction: float | None = None,
                    rolling: dict | None = None, twisting: dict | None = None, plots: bool = True,
                    target: str = DEFAULT_TARGET) -> dict:
    """Fit a sweep's e(v), calibrate the mesoscale viscoelastic damping and write the hand-off file.

    Parameters
    ----------
    sweep_dir : path
        A folder written by :func:`multiscale.atomistic.sweep.run_sweep` (its ``sweep.json`` names the store).
    out : path
        The hand-off file to write (refused if a different one exists there); the fit plot goes beside it.
    material : Material
        Mesoscale spheres, DEM reduced units (default the report regime).
    yield_speed_meso : float
        v_y,meso, d/sqrt(d/g), that the atomistic yield speed maps onto (the recorded bridge assumption).
    max_impact_speed : float
        Top impact speed, d/sqrt(d/g): refused if the contact cannot take it (the Hertz overlap rule); the time step
        there goes into the notes, for information (the DEM stage chooses its step per impact speed).
    friction : float, optional
        Mindlin friction coefficient, handed over as given.
    rolling, twisting : dict, optional
        ``stiffness``, ``damping``, ``friction`` of the sds rolling / twisting sub-models, handed over as given.
    plots : bool
        Write ``<out>.fit.png``.
    target : {"normal", "budget"}
        The atomistic e the DEM contact is calibrated to: ``normal``, the centre-of-mass normal restitution (a DEM
        sphere cannot spin from a head-on impact, so energy a faceted particle puts into spin or sliding is lost to
        the normal motion), or ``budget``, the report's energy-budget e.

    Returns
    -------
    dict
        The verified hand-off document, with ``fit`` and ``calibration`` summaries under ``notes``.

    Raises
    ------
    multiscale.errors.ParameterError
        Not a finished sweep folder, or bad rolling/twisting values (before any LAMMPS run).
    multiscale.bridge.calibration.CalibrationError
        No damping reproduces the target.
    """
    _check_inputs(yield_speed_meso, max_impact_speed, friction, rolling, twisting, target)
    timestep = _timestep_note(material, max_impact_speed)  # a top speed the contact cannot take: refused now
    store, sweep, runs = _sweep_runs(Path(sweep_dir))
    chosen, fits = fit_restitution(runs, key=TARGETS[target])
    plot_path = Path(out).with_suffix(".fit.png") if plots else None
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    fit_rec = _fit_record(store, sweep, chosen, fits, target)
    cal_rec = _calibration_record(store, fit_rec, chosen, material, yield_speed_meso, friction)
    inputs_rec = _inputs_record(store, cal_rec, friction, rolling, twisting)
    params = _handoff_parameters(material, cal_rec, inputs_rec)
    cal = cal_rec["outputs"]["calibration"]
    check = restitution_check(chosen, material, cal_rec["outputs"]["damping"]["value"], friction,
                              cal["yield_speed_atom"], yield_speed_meso)
    if plots:  # the atomistic points, the fit and what the DEM contact does at the same speeds
        plot_fit(chosen, fits, plot_path, dem=check)
    doc = handoff.build(params, store.path, restitution_check=check, notes={
        "fit": {"form": chosen.form, "target": TARGETS[target],
                "parameters": dict(zip(chosen.names, chosen.values, strict=True)),
                "speed_range_sigma_tau": list(chosen.speed_range), "record": fit_rec["id"],
                "plot": None if plot_path is None else str(plot_path)},
        "calibration": {"record": cal_rec["id"], "bridge": BRIDGE_ASSUMPTION, "yield_speed_meso": yield_speed_meso,
                        "residuals": cal["residuals"], "speeds": cal["speeds"]},
        "timestep": timestep, "softening": material.softening})
    handoff.write(doc, out)
    store.write("bridge.handoff", {"handoff_id": doc["id"]},
                {"path": str(Path(out).resolve()), "parameters": sorted(params)}, [cal_rec["id"], inputs_rec["id"]])
    return doc


def provenance(path: str | Path, verify: bool = False) -> dict:
    """Lineage of a hand-off file down to the raw runs, walked depth first from the parents of its parameters.

    The hand-off file's id and every record's hash are checked whether or not ``verify`` is set (the file by
    :func:`multiscale.provenance.handoff.load`, each record by :meth:`multiscale.provenance.Store.load`), and every
    parameter is re-derived from the record field it names (:func:`multiscale.provenance.handoff.parent_errors`); a
    record that is missing or changed is listed with ``ok`` False and its error, and the walk goes on. ``verify``
    decides what a hand-off file that does not verify gives: an error (False) or a result with ``ok`` False (True).

    Parameters
    ----------
    path : path
        The hand-off file; its ``store`` names the record store (opened, never created).
    verify : bool, optional
        Report a hand-off file that fails to load in the result instead of raising.

    Returns
    -------
    dict
        ``ok`` (no error at all), ``handoff`` (the file's id, None if it did not load), ``records`` and ``errors``
        (texts). Each record entry has ``id``, ``kind``, ``depth`` (0 for the hand-off's direct parents) and ``ok``;
        a loaded one also ``key_inputs`` (those of radius sigma, velocity sigma/tau, seed, temperature epsilon/kB,
        dt tau, steps, yield_speed_meso d/sqrt(d/g) that it has) and ``parents``; an unloadable one has kind ``?``.
        Each record appears once, at the depth where it was first reached.

    Raises
    ------
    multiscale.provenance.HandoffError
        Without ``verify``: the hand-off file is unreadable, of an unknown schema, or changed after it was written.
    """
    errors = []
    try:
        doc = handoff.load(path)
    except handoff.HandoffError as err:
        if not verify:
            raise
        return {"ok": False, "handoff": None, "records": [], "errors": [str(err)]}
    errors += handoff.parent_errors(doc)
    try:
        store = Store(doc["store"], create=False)
    except RecordError as err:
        return {"ok": False, "handoff": doc["id"], "records": [], "errors": errors or [str(err)]}
    roots = sorted({p for prm in doc["parameters"].values() for p in prm["parents"]})
    records, seen = [], set()

    def walk(rid, depth):
        if rid in seen:
            return
        seen.add(rid)
        try:
            rec = store.load(rid)
        except RecordError as err:
            errors.append(str(err))
            records.append({"id": rid, "kind": "?", "depth": depth, "ok": False})
            return
        key = {k: rec["inputs"][k] for k in ("radius", "velocity", "seed", "temperature", "dt", "steps",
                                              "yield_speed_meso") if k in rec["inputs"]}
        records.append({"id": rid, "kind": rec["kind"], "depth": depth, "ok": True, "key_inputs": key,
                        "parents": rec["parents"]})
        for p in rec["parents"]:
            walk(p, depth + 1)
    for r in roots:
        walk(r, 0)
    return {"ok": not errors, "handoff": doc["id"], "records": records, "errors": errors}


def prov_json(doc_id: str, lineage: dict) -> dict:
    """The lineage as W3C PROV-JSON.

    Each record is an entity (and the activity that generated it), wasDerivedFrom its parents.

    Parameters
    ----------
    doc_id : str
        Id of the hand-off document (an entity of type ``handoff``, derived from the depth-0 records).
    lineage : dict
        The result of :func:`provenance`.

    Returns
    -------
    dict
        ``prefix`` (``ms``), ``entity``, ``activity``, ``wasGeneratedBy`` and ``wasDerivedFrom``; entities are
        ``ms:<record id>``, activities ``ms:run-<first 16 hex digits of the id>``; the ``prov:type`` of both is the
        record's kind.
    """
    out = {"prefix": {"ms": "https://multiscale.invalid/record/"}, "entity": {}, "activity": {},
           "wasGeneratedBy": {}, "wasDerivedFrom": {}}
    out["entity"][f"ms:{doc_id}"] = {"prov:type": "handoff"}
    for r in lineage["records"]:
        out["entity"][f"ms:{r['id']}"] = {"prov:type": r["kind"]}
        out["activity"][f"ms:run-{r['id'][:16]}"] = {"prov:type": r["kind"]}
        out["wasGeneratedBy"][f"_:g{r['id'][:16]}"] = {"prov:entity": f"ms:{r['id']}",
                                                      "prov:activity": f"ms:run-{r['id'][:16]}"}
        for p in r.get("parents", []):
            out["wasDerivedFrom"][f"_:d{r['id']}{p}"] = {"prov:generatedEntity": f"ms:{r['id']}",
                                                                "prov:usedEntity": f"ms:{p}"}
    for r in lineage["records"]:
        if r["depth"] == 0:
            out["wasDerivedFrom"][f"_:h{r['id'][:16]}"] = {"prov:generatedEntity": f"ms:{doc_id}",
                                                          "prov:usedEntity": f"ms:{r['id']}"}
    return out


__all__ = ["TARGETS", "DEFAULT_TARGET", "restitution_check", "handoff_dem_velocity", "BRIDGE_ASSUMPTION",
           "DEFAULT_YIELD_SPEED_MESO", "DEFAULT_MAX_IMPACT_SPEED", "fit_dissipation", "provenance", "prov_json"]
