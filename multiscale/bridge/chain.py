"""sweep -> dissipation fit -> calibration -> hand-off file, every step a record in the sweep's store."""
from __future__ import annotations

from dataclasses import asdict
from pathlib import Path


from ..errors import ParameterError, check_path, check_real
from ..io import read_json, relative_to_folder, resolve_in_folder
from ..contact import hertz_max_overlap
from ..laws import ContactModel, DampingTable, SubModel, lookup
from ..mesoscale.material import REPORT_REGIME, Material
from ..mesoscale.timestep import check_speed, choose_timestep
from ..progress import StepBar
from ..provenance import RecordError, Store, handoff, quantity
from .adhesion import fitted_runs, surface_energy_record, with_surface_energy
from .calibration import calibrate, law_restitution
from .friction import friction_record
from .measured import measured_notes, measured_parameters, measured_value, moments_id, with_moments
from .moments import moments_record
from .dissipation import MAX_BUDGET_ERROR, DissipationFit, fit_restitution, plot_fit
from .scale import ELASTIC_FRACTION, SCALE_METHODS, SCALE_UNITS, ScaleMap, measure_scale

#: The atomistic restitution a calibration targets, by its option name.
TARGETS = {"normal": "restitution_cm", "budget": "restitution"}
DEFAULT_TARGET = "normal"

#: The normal model the bridge hands over unless told otherwise (the report's).
DEFAULT_NORMAL = "jkr"


def contact_law(normal: str = DEFAULT_NORMAL) -> str:
    """The contact law handed over with the normal model ``normal``, in words."""
    return (f"{normal.upper()} (LAMMPS pair granular's {lookup('normal', normal).model} law, run in the project's "
            f"pair style msgran) with viscoelastic damping per contact: each contact takes eta from the table eta(v), "
            f"calibrated at each swept speed, by its own normal closing speed at first touch and keeps it while it "
            f"lasts (one law for every run, whatever the impact speed)")


#: The contact law handed over by default, in words.
CONTACT_LAW = contact_law()
#: Default top impact speed (for the recommended dt), d/sqrt(d/g), and the speeds the notes report the law at.
DEFAULT_MAX_IMPACT_SPEED = 100.0
DEFAULT_REPORT_SPEEDS = (0.1, 1.0, 3.0, 10.0, 100.0)
#: Relative step of the central difference of the fit gradient.
_GRADIENT_STEP = 1e-6


def sweep_store_and_record(sweep_dir: Path) -> tuple[Store, dict]:
    """The store and the sweep record of a folder written by ``multiscale sweep`` (its ``sweep.json`` names the
    store from the folder, or absolutely in folders of older versions); refused if the record's lineage is broken."""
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
    store = Store(resolve_in_folder(meta["store"], sweep_dir))  # relative to the folder (absolute: older)
    sweep = store.load(meta["record"])
    if broken := store.broken_ancestors(sweep):
        raise RecordError(f"sweep record {sweep['id'][:16]} of {sweep_dir}: {len(broken)} of its ancestor records "
                          f"are missing or damaged (first {broken[0][:16]}); run the same 'multiscale sweep' again "
                          f"to rebuild them")
    return store, sweep


def _fit_record(store: Store, sweep: dict, chosen: DissipationFit, fits: list[DissipationFit], target: str,
                adhesive: bool = False) -> dict:
    def params(f):
        return {n: quantity(v, "sigma/tau" if n == "v_y" else "1", u)
                for n, v, u in zip(f.names, f.values, f.uncertainties, strict=True)}
    return store.write("bridge.dissipation_fit",
                       {"sweep": sweep["id"], "forms": sorted(f.form for f in fits), "criterion": "AIC",
                        "max_budget_error": MAX_BUDGET_ERROR, "units": "lj"}
                       | ({} if target == "budget" else {"target": TARGETS[target]})
                       | ({"excluded_outcomes": ["stick"]} if adhesive else {}),
                       {"chosen": chosen.form,
                        "fits": {f.form: {"parameters": params(f), "covariance": f.covariance, "aic": f.aic,
                                          "chi2": f.chi2, "residuals": f.residuals,
                                          "uncertainty_scale": f.uncertainty_scale} for f in fits},
                        "speed_range": quantity(list(chosen.speed_range), "sigma/tau"),
                        "data": {"speeds": chosen.speeds, "means": chosen.means,
                                 "stderrs": [None if s != s else s for s in chosen.stderrs],
                                 "counts": chosen.counts}},
                       [sweep["id"]])


def _scale_record(store: Store, sweep: dict, scale: ScaleMap, material: Material) -> dict:
    """The measured scale mapping as a record, its parents the collisions whose loading curves gave E*_atom."""
    inputs = {"sweep": sweep["id"], "collisions": scale.records, "material": asdict(material),
              "elastic_fraction": ELASTIC_FRACTION, "method": SCALE_METHODS, "units": SCALE_UNITS}
    old = store.lookup("bridge.scale", inputs)
    if old is not None:
        return old
    unc = {"speed": scale.speed_uncertainty, "modulus_atomistic": scale.modulus_atomistic_sem,
           "time": None if scale.speed_uncertainty is None else scale.time * scale.speed_uncertainty / scale.speed}
    outputs = {k: quantity(getattr(scale, k), u, unc.get(k)) for k, u in SCALE_UNITS.items()}
    outputs["details"] = scale.to_dict()
    return store.write("bridge.scale", inputs, outputs, scale.records)


def _calibration_record(store: Store, fit_rec: dict, scale_rec: dict, chosen: DissipationFit, material: Material,
                        friction: float | None, normal: str, adhesive: bool = False) -> dict:
    """The damping-table record for these inputs: reused from the store, or calibrated in LAMMPS now (``adhesive``:
    a measured surface energy, eta = 0 where its undamped contact sticks)."""
    speed = scale_rec["outputs"]["speed"]["value"]
    inputs = {"fit": fit_rec["id"], "scale": scale_rec["id"], "material": asdict(material), "friction": friction,
              "speeds_atomistic": chosen.speeds, "targets": chosen.means,
              "target_sems": [None if s != s else s for s in chosen.stderrs],
              "units": "atomistic lj (sigma/tau) -> DEM reduced (d/sqrt(d/g)) by the measured speed factor"}
    if normal != DEFAULT_NORMAL:  # named only when not the default, so that earlier records keep their ids
        inputs["normal_model"] = normal
    if adhesive:
        inputs["allow_stuck"] = True
    old = store.lookup("bridge.calibration", inputs)
    if old is not None:
        return old
    cal = calibrate(chosen.speeds, chosen.means, inputs["target_sems"], speed, material, friction=friction,
                    normal=normal, allow_stuck=adhesive)
    return store.write("bridge.calibration", inputs,
                       {"damping": quantity(cal.damping[0], handoff.FIELD_UNITS["damping"],
                                            cal.damping_uncertainty[0]),
                        "damping_speeds": quantity(cal.speeds, handoff.FIELD_UNITS["damping_speeds"]),
                        "damping_coefficients": quantity(cal.damping, handoff.FIELD_UNITS["damping_coefficients"]),
                        "calibration": cal.to_dict(), "lammps_runs": cal.lammps_runs},
                       [fit_rec["id"], scale_rec["id"]])


def handoff_dem_velocity(doc: dict, v_atom: float) -> float:
    """The DEM speed (d/sqrt(d/g)) that a hand-off's measured scale gives an atomistic speed (sigma/tau):
    ``scale.speed`` x v_atom. HandoffError for a document without a ``scale`` section (it maps no atomistic
    speed)."""
    if "speed" not in doc.get("scale", {}):
        raise handoff.HandoffError(f"hand-off {doc.get('id')} has no scale section: it maps no atomistic speed "
                                   f"(use --units dem, or a hand-off written by fit-dissipation)")
    return doc["scale"]["speed"]["value"] * v_atom


def restitution_check(fit: DissipationFit, material: Material, table: DampingTable, friction: float | None,
                      speed_factor: float, normal: str = DEFAULT_NORMAL) -> list[dict]:
    """The DEM contact against the atomistic data, speed by speed: a real two-sphere LAMMPS impact with the
    handed-off per-contact law (one law; the head-on contact closes at the impact speed and takes the table's eta
    there, :meth:`DampingTable.at`) at each fitted atomistic speed, mapped by the measured ``speed_factor``
    ((d/sqrt(d/g)) per (sigma/tau)).

    Returns
    -------
    list of dict
        ``velocity_atomistic`` (sigma/tau), ``velocity_dem`` (d/sqrt(d/g)), ``e_atomistic`` and ``e_atomistic_sem``
        (the mean and standard error over seeds; None for one seed), ``e_dem`` (dimensionless) and
        ``hertz_overlap``, the undamped Hertz overlap at that speed as a fraction of the radius (above 0.5 the contact
        is past small-strain theory: the e there is a calibration, not a prediction).
    """
    rows = []
    law = ContactModel.from_material(material, normal, damping=table, friction=friction)
    for v, e, sem in zip(fit.speeds, fit.means, fit.stderrs, strict=True):
        v_dem = speed_factor * v
        e_dem, _ = law_restitution(material, law, v_dem, past_radius=True)  # calibrated there; overlap stated
        contact = material.pair_contact()
        rows.append({"velocity_atomistic": v, "velocity_dem": v_dem, "e_atomistic": e,
                     "e_atomistic_sem": None if sem != sem else sem, "e_dem": e_dem,
                     "hertz_overlap": hertz_max_overlap(contact, v_dem) / contact.sphere_radius})
    return rows


def beyond_range(material: Material, table: DampingTable, friction: float | None, speed_factor: float,
                 speeds, normal: str = DEFAULT_NORMAL) -> list[dict]:
    """What the handed-off per-contact law gives at DEM speeds outside the calibrated ones (eta held at the end
    value there): a real two-sphere and a real sphere-wall LAMMPS impact at each of ``speeds`` (d/sqrt(d/g)).

    Returns
    -------
    list of dict
        ``velocity_dem`` (d/sqrt(d/g)), ``velocity_atomistic`` (sigma/tau), ``in_fitted_range``, ``damping`` (the
        eta a contact closing at that speed takes, 1/(d sqrt(d/g))), ``e_pair``, ``outcome_pair``, ``e_wall``,
        ``outcome_wall`` (e dimensionless, 0 stuck).
    """
    rows = []
    law = ContactModel.from_material(material, normal, damping=table, friction=friction)
    for v in sorted(speeds):
        e_pair, out_pair = law_restitution(material, law, v)
        e_wall, out_wall = law_restitution(material, law, v, wall=True)
        rows.append({"velocity_dem": v, "velocity_atomistic": v / speed_factor, "in_fitted_range": table.covers(v),
                     "damping": table.at(v), "e_pair": e_pair, "outcome_pair": out_pair, "e_wall": e_wall,
                     "outcome_wall": out_wall})
    return rows


def _inputs_record(store: Store, cal_rec: dict, normal: str, friction: float | None, rolling: SubModel | None,
                   twisting: SubModel | None) -> dict:
    """The record of what the hand-off takes as given (normal model, damping rule, friction, rolling, twisting: the
    sub-models' parameter tables): the source that those parameters re-derive from."""
    return store.write("bridge.handoff_inputs",
                       {"calibration": cal_rec["id"], "normal_model": normal, "damping_rule": DampingTable.rule,
                        "friction": friction,
                        "rolling": None if rolling is None else rolling.to_dict(),
                        "twisting": None if twisting is None else twisting.to_dict()}, {}, [cal_rec["id"]])


def _handoff_parameters(material: Material, cal_rec: dict, inputs_rec: dict,
                        sub_models: dict[str, SubModel | None], measured: dict | None = None) -> dict:
    """Every hand-off parameter with the record field it comes from (``source``, re-derived on every load); the
    surface energy, the friction and the rolling and twisting fields from ``measured``'s records
    (:func:`~.measured.measured_parameters`) where the atoms gave them."""
    measured = measured or {}
    friction_rec = measured.get("friction")
    cal, given = cal_rec["id"], inputs_rec["id"]
    source = "from SI via DEMUnits" if material.si.get("units") else "input material (DEM reduced units)"

    def from_material(name, unit, method=source):
        return handoff.parameter(getattr(material, name), unit, method, [cal], source=f"{cal}:inputs.material.{name}")

    def from_table(name, method):
        q = cal_rec["outputs"][name]
        return handoff.parameter(q["value"], q["unit"], method, [cal], q["uncertainty"], source=f"{cal}:outputs.{name}")
    taken = inputs_rec["inputs"]
    normal = taken["normal_model"]
    why = "the report's model" if normal == DEFAULT_NORMAL else "the scene's"
    params = {
        "normal_model": handoff.parameter(normal, "-", f"chosen: {lookup('normal', normal).title} ({why})", [given],
                                          source=f"{given}:inputs.normal_model"),
        "youngs_modulus": from_material("youngs_modulus", "m g/d^2", f"{source}: the DEM material's modulus, chosen "
                                        "by the scene; the atoms' are the scale's modulus_atomistic (loading-curve "
                                        "E*, the one the speed factor uses) and modulus_crystal (the crystal's Hill "
                                        "E*)"),
        "poisson": from_material("poisson", "1"),
        "surface_energy": from_material("surface_energy", "m g/d", f"{source}: chosen by the scene (the atomistic "
                                        "pair meets through WCA, which has no adhesion to measure)"),
        "diameter": from_material("diameter", "d", "unit of length"),
        "mass": from_material("mass", "m", "unit of mass"),
        "damping_rule": handoff.parameter(taken["damping_rule"], "-", "chosen: each contact takes eta from the "
                                          "table by its own closing speed at first touch (issue 24)", [given],
                                          source=f"{given}:inputs.damping_rule"),
        "damping": from_table("damping", "the damping table's entry at its lowest speed (the elastic plateau), for "
                                         "readers of one coefficient; uncertainty sigma_e / |de/deta|"),
        "damping_speeds": from_table("damping_speeds", "the fitted atomistic speeds x the measured speed factor"),
        "damping_coefficients": from_table(
            "damping_coefficients", "brentq at each speed on two-sphere LAMMPS JKR impacts to the atomistic mean "
                                    "normal e; eta(v) log-linear between speeds, held at the end values outside"),
    }
    if friction_rec is None and taken["friction"] is not None:
        params["friction"] = handoff.parameter(taken["friction"], "1", "input", [given],
                                               source=f"{given}:inputs.friction")
    for slot, sub in sub_models.items():
        for p in () if sub is None else sub.parameters:
            if p.field:
                params[p.field] = handoff.parameter(taken[slot][p.name], p.unit, "input (scene)", [given],
                                                    source=f"{given}:inputs.{slot}.{p.name}")
    return params | measured_parameters(measured)


def _scale_section(scale_rec: dict) -> dict:
    """The hand-off's ``scale`` section: each factor of the scale record with its method and source."""
    out = {}
    for name, unit in SCALE_UNITS.items():
        q = scale_rec["outputs"][name]
        parents = [scale_rec["id"]] + (scale_rec["parents"] if name == "modulus_atomistic" else [])
        out[name] = handoff.parameter(q["value"], unit, SCALE_METHODS[name], parents, q["uncertainty"],
                                      source=f"{scale_rec['id']}:outputs.{name}")
    return out


def _check_inputs(max_impact_speed, normal, friction, rolling, twisting, target, report_speeds,
                 friction_sweeps=None, moments=None, out=None) -> list:
    """Every input of :func:`fit_dissipation` that is not the sweep, checked before anything is read or run; returns
    the report speeds (default :data:`DEFAULT_REPORT_SPEEDS` up to ``max_impact_speed``, and that)."""
    if out is not None and Path(out).is_dir():  # refused before the fit plot is written beside it
        raise ParameterError("out", str(out), "a hand-off file name (HANDOFF.json), not a folder")
    check_speed("max_impact_speed", max_impact_speed)
    if report_speeds is None:
        report_speeds = sorted({v for v in DEFAULT_REPORT_SPEEDS if v <= max_impact_speed} | {max_impact_speed})
    if friction is not None and friction_sweeps:
        raise ParameterError("friction", friction, "None when the friction is measured from friction_sweeps")
    for v in report_speeds:
        check_real("report_speeds", v, 0.0, max_impact_speed, lo_open=True)
    lookup("normal", normal, "normal")
    if friction is not None:
        check_real("friction", friction, 0.0, None)
    for slot, sub in (("rolling", rolling), ("twisting", twisting)):
        if sub is not None and (not isinstance(sub, SubModel) or sub.slot != slot):
            raise ParameterError(slot, sub, f"a {slot} sub-model of multiscale.laws (e.g. laws.Rolling(k, g, mu))")
        if sub is not None and friction is None and not friction_sweeps:
            raise ParameterError("friction", None, f"a friction coefficient when {slot} is handed over (rolling and "
                                                   f"twisting ride on the tangential model)")
    if moments is not None and friction is None and not friction_sweeps:
        raise ParameterError("friction", None, "a friction coefficient (or friction_sweeps) when moments hand over "
                                               "rolling and twisting (they ride on the tangential model)")
    if moments is not None and not lookup("normal", normal, "normal").cohesive:
        raise ParameterError("moments", moments, f"a cohesive normal model, not {normal} (rolling and twisting "
                                                 f"resistance at zero load scale with the pull-off force)")
    if target not in TARGETS:
        raise ParameterError("target", target, f"one of {', '.join(TARGETS)}")
    return list(report_speeds)


def _timestep_note(material: Material, max_impact_speed: float) -> dict:
    """The DEM step at the top impact speed, for information (refuses a top speed the contact cannot take)."""
    ts = choose_timestep(material.wall_contact(), max_impact_speed)
    return {"note": "the DEM stage chooses its step per impact speed (choose_timestep); for information, at the top "
                    "speed", "max_impact_speed": max_impact_speed, "dt": ts.dt, "unit": "sqrt(d/g)",
            "governed_by": ts.governed_by}


def _notes(chosen, fit_rec, cal_rec, scale_rec, target, plot_path, timestep, material, beyond, normal) -> dict:
    cal = cal_rec["outputs"]["calibration"]
    return {"fit": {"form": chosen.form, "target": TARGETS[target],
                    "parameters": dict(zip(chosen.names, chosen.values, strict=True)),
                    "speed_range_sigma_tau": list(chosen.speed_range), "record": fit_rec["id"],
                    "plot": None if plot_path is None else plot_path.name},  # beside the hand-off: relocatable
            "calibration": {"record": cal_rec["id"], "scale_record": scale_rec["id"], "law": contact_law(normal),
                            "residuals": cal["residuals"], "speeds": cal["speeds"],
                            "lammps_runs": cal_rec["outputs"]["lammps_runs"]},
            "beyond_fitted_range": beyond, "timestep": timestep, "softening": material.softening}


def fit_dissipation(sweep_dir: str | Path, out: str | Path, material: Material = REPORT_REGIME,
                    max_impact_speed: float = DEFAULT_MAX_IMPACT_SPEED, friction: float | None = None,
                    rolling: SubModel | None = None, twisting: SubModel | None = None, plots: bool = True,
                    target: str = DEFAULT_TARGET, report_speeds=None, normal: str = DEFAULT_NORMAL,
                    friction_sweeps=None, moments=None, progress: bool = False) -> dict:
    """Fit a sweep's e(v), measure the scale mapping, calibrate the damping table and write the hand-off file.

    Parameters
    ----------
    sweep_dir : path
        A folder written by :func:`multiscale.atomistic.sweep.run_sweep` (its ``sweep.json`` names the store).
    out : path
        The hand-off file to write (refused if a different one exists there); the fit plot goes beside it.
    material : Material
        Mesoscale spheres, DEM reduced units (default the report regime).
    max_impact_speed : float
        Top impact speed, d/sqrt(d/g): refused if the contact cannot take it (the Hertz overlap rule); the time step
        there goes into the notes, for information (the DEM stage chooses its step per impact speed).
    friction : float, optional
        Mindlin friction coefficient, handed over as given (origin "scene").
    rolling, twisting : SubModel, optional
        Rolling / twisting sub-models (:mod:`multiscale.laws`, DEM reduced units), handed over as given.
    friction_sweeps : sequence of path, optional
        Oblique sweeps of the same particles into the same store (``multiscale sweep --angle DEG --store``): the
        friction is then measured from them (:mod:`.friction`, origin "measured"); not with ``friction``.
    moments : path or str, optional
        An ``atomistic.moments`` record of the sweep's particles in its store (id, or ``moments --out`` folder):
        each mode's stiffness and friction are handed over from it (:mod:`.moments`; damping stays the scene's).
    plots : bool
        Write ``<out>.fit.png``.
    target : {"normal", "budget"}
        The atomistic e the DEM contact is calibrated to: ``normal``, the centre-of-mass normal restitution (what
        a faceted particle puts into spin or sliding is lost to the normal motion), or ``budget``, the report's.
    report_speeds : sequence of float, optional
        DEM speeds, d/sqrt(d/g), in (0, max_impact_speed], at which the notes report the law's pair and wall e
        (:func:`beyond_range`). Default: :data:`DEFAULT_REPORT_SPEEDS` up to ``max_impact_speed``, and that.
    normal : str
        The normal model handed over and calibrated, a name of ``multiscale.laws.REGISTRY['normal']`` (default
        :data:`DEFAULT_NORMAL`, the report's JKR).
    progress : bool
        A bar of its steps on a terminal (:class:`multiscale.progress.StepBar`; nothing when piped).

    Returns
    -------
    dict
        The verified hand-off document: parameters, ``scale``, ``restitution_check``, and ``fit``, ``calibration``
        and ``beyond_fitted_range`` under ``notes``. An adhesive sweep's (``run_sweep(epsilon_cross=...)``) hands
        over its measured surface energy (:mod:`.adhesion`), fits its runs that did not stick and adds
        ``notes.capture`` (:func:`~.adhesion.capture_note`).

    Raises
    ------
    multiscale.errors.ParameterError
        Not a finished sweep folder, a sweep without loading curves, or bad values (before any LAMMPS run).
    multiscale.bridge.calibration.CalibrationError
        No damping reproduces the target at some speed.
    """
    check_path("sweep_dir", sweep_dir), check_path("out", out)
    if not isinstance(material, Material):
        raise ParameterError("material", type(material).__name__, "a Material (multiscale.mesoscale.material)")
    report_speeds = _check_inputs(max_impact_speed, normal, friction, rolling, twisting, target, report_speeds,
                                  friction_sweeps, moments, out)
    timestep = _timestep_note(material, max_impact_speed)  # a top speed the contact cannot take: refused now
    bar = StepBar("bridge", 4, progress)
    try:
        return _bridged(Path(sweep_dir), out, material, timestep, (friction, rolling, twisting, friction_sweeps,
                                                                    moments), target, report_speeds, normal,
                        plots, bar)
    finally:
        bar.close()


def _bridged(sweep_dir: Path, out, material: Material, timestep: dict, given: tuple, target: str, report_speeds,
             normal: str, plots: bool, bar: StepBar) -> dict:
    """:func:`fit_dissipation` after its checks (``given``: friction, rolling, twisting, friction sweeps,
    moments), announcing its steps on ``bar``."""
    friction, rolling, twisting, friction_sweeps, moments = given
    bar.step("fit e(v) and scale")
    store, sweep = sweep_store_and_record(sweep_dir)
    adhesion, runs = fitted_runs(store, sweep)  # adhesion None for WCA; an adhesive sweep's stuck runs left out
    chosen, fits = fit_restitution(runs, key=TARGETS[target])
    scale = measure_scale(runs, chosen.values[chosen.names.index("v_y")], material)
    plot_path = Path(out).with_suffix(".fit.png") if plots else None
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    fit_rec, scale_rec = _fit_record(store, sweep, chosen, fits, target, adhesion is not None), \
        _scale_record(store, sweep, scale, material)
    measured, material, friction, subs = _measured(store, sweep, adhesion, (scale_rec, scale), material, normal,
                                                   (friction, friction_sweeps), (rolling, twisting, moments))
    bar.step("damping table (LAMMPS)")
    cal_rec = _calibration_record(store, fit_rec, scale_rec, chosen, material, friction, normal, adhesion is not None)
    inputs_rec = _inputs_record(store, cal_rec, normal, friction, subs["rolling"], subs["twisting"])
    params = _handoff_parameters(material, cal_rec, inputs_rec, subs, measured)
    table = DampingTable.from_handoff({k: v["value"] for k, v in params.items()})
    bar.step("restitution checks (LAMMPS)")
    check = restitution_check(chosen, material, table, friction, scale.speed, normal)
    beyond = beyond_range(material, table, friction, scale.speed, report_speeds, normal)
    if plots:  # the atomistic points, the fit and what the DEM contact does at the same speeds
        plot_fit(chosen, fits, plot_path, dem=check)
    bar.step("hand-off")
    notes = _notes(chosen, fit_rec, cal_rec, scale_rec, target, plot_path, timestep, material, beyond, normal)
    notes.update(measured_notes(measured, sweep, scale.speed, material, normal, table, friction))
    doc = handoff.build(params, store.path, restitution_check=check, notes=notes, scale=_scale_section(scale_rec))
    return _written(doc, out, store, params, [cal_rec["id"], inputs_rec["id"]])


def _measured(store: Store, sweep: dict, adhesion: dict | None, scale: tuple, material: Material, normal: str,
              friction: tuple, subs: tuple) -> tuple[dict, Material, float | None, dict]:
    """What the atoms measured beyond the damping and what it makes of the law: (the records of the surface energy
    (``bridge.adhesion``, an adhesive sweep's; ``scale`` = (scale record, ScaleMap)), the friction
    (``bridge.friction``; ``friction`` = (the scene's, the friction sweeps)) and the moments (``bridge.moments``;
    ``subs`` = (the scene's rolling, twisting, the moments record or folder)), None where not measured; the
    material with its surface energy; the friction; the rolling and twisting sub-models)."""
    (given, friction_sweeps), (rolling, twisting, moments) = friction, subs
    measured = {"surface_energy": None if adhesion is None else surface_energy_record(store, adhesion, *scale,
                                                                                       material),
                "friction": None if not friction_sweeps else friction_record(
                    store, friction_sweeps, lambda d: sweep_store_and_record(Path(d)), sweep)}
    material = with_surface_energy(material, measured_value(measured["surface_energy"]))
    if moments is not None:  # mapped onto the pair contact as handed over (its surface energy measured or not)
        measured["moments"] = moments_record(store, moments_id(moments, store.path), sweep, material, normal)
    friction = given if measured["friction"] is None else measured_value(measured["friction"])
    return measured, material, friction, with_moments({"rolling": rolling, "twisting": twisting},
                                                      measured.get("moments"))


def _written(doc: dict, out, store: Store, params: dict, parents: list) -> dict:
    """Write the hand-off file and its ``bridge.handoff`` record (the file's path relative to the store, so that
    the pair moves as one); return ``doc``."""
    handoff.write(doc, out)
    store.write("bridge.handoff", {"handoff_id": doc["id"]},
                {"path": relative_to_folder(out, store.path), "parameters": sorted(params)}, parents)
    return doc


__all__ = ["TARGETS", "DEFAULT_TARGET", "DEFAULT_NORMAL", "CONTACT_LAW", "contact_law", "DEFAULT_MAX_IMPACT_SPEED",
           "DEFAULT_REPORT_SPEEDS",
           "restitution_check", "beyond_range", "handoff_dem_velocity", "fit_dissipation", "sweep_store_and_record"]
