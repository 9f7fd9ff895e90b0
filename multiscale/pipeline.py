"""The main job: atomistic sweep -> dissipation fit -> calibration -> hand-off -> impact campaign -> report.

Everything a scene (:mod:`multiscale.scene`) lists, and nothing else, is simulated and written; each stage gets the
typed, verified result of the one before (the hand-off document is built, verified and passed on, not re-read);
every number in the report is linked to its record id. Units: atomistic LJ, mesoscale DEM reduced.
"""
from __future__ import annotations

import math
import sys
import time
from pathlib import Path

from .atomistic.cost import atom_steps_per_second, estimate_collision
from .atomistic.elastic import elastic_constants
from .atomistic.moments import measure_moments
from .atomistic.potential import DEFAULT_CUTOFF_CROSS
from .atomistic.protocol import DEFAULT_TEMPERATURE
from .atomistic.sweep import run_sweep
from .bridge.chain import fit_dissipation
from .io import read_json, write_atomic, write_json
from .lock import check_creatable
from .machine import machine_speed
from .study import Study
from .mesoscale.campaign import check_feasible, run_campaign
from .mesoscale.material import REPORT_REGIME
from .errors import ParameterError, check_int
from .runner import MAX_WORKERS, default_workers
from .provenance import Store
from .scene import MEASURED, Scene, load_scene

#: Measured cost rates (this 2-core x86_64 VM, one core each, docs/benchmarks.md and docs/pipeline.md): LJ
#: atom-steps per core-second from multiscale.atomistic.cost.atom_steps_per_second (by radius);
#: core-seconds of the bridge per swept speed (~15 two-sphere LAMMPS calibration runs each, plus the check; 10 s
#: measured for the default scene's 9 speeds);
BRIDGE_SECONDS = 1.1
#: core-seconds of one impact of MESO_REFERENCE_SPHERES spheres (default scene: 20 runs in 58 s on 2 workers),
#: scaled as (N / MESO_REFERENCE_SPHERES)^MESO_EXPONENT through the measured 683 s per 4,096-sphere run (mean of
#: v = 0.1, 1, 100): two points, a rough rule.
MESO_REFERENCE_SPHERES, MESO_REFERENCE_SECONDS, MESO_EXPONENT = 200, 5.8, 1.58
#: force evaluations per seed of a moments measurement (contact state, the turns, the pull-off; R = 3: 3.3 s a
#: seed for 270 atoms, both modes), counted as atom-steps.
MOMENT_STEPS_PER_SEED = 50_000


def check_scene(scene: Scene, workers: int | None = None) -> None:
    """What loading cannot check: the worker count, and that the campaign's speeds (time-step and step-count
    rules) and aggregates (a small probe) are feasible, so a bad scene is refused before the first stage.

    Raises
    ------
    multiscale.errors.ParameterError
        Naming the scene key (``mesoscale.prefactor``, ``mesoscale.velocities``) or ``workers``.
    """
    if not isinstance(scene, Scene):
        raise ParameterError("scene", type(scene).__name__, "a Scene (multiscale.scene.load_scene(path))")
    if workers is not None:
        check_int("workers", workers, 1, MAX_WORKERS)
    m = scene.mesoscale  # the campaign's speeds and aggregates are refused now, not after the sweep and the bridge
    try:
        check_feasible(m.spheres, list(m.velocities), None, m.fractal_dimension, m.prefactor, m.method, 1, None)
    except ParameterError as err:  # named as the scene names it
        if err.name == "max_steps":  # the speed whose run is too long, not the cap (a scene cannot raise it)
            need = err.allowed.split(": raise")[0].replace("at least the ", "").replace(" this run may need", "")
            raise ParameterError("mesoscale.velocities", min(m.velocities), f"speeds whose impact runs fit the "
                                 f"campaign's cap of {err.value:.3g} steps (the slowest needs {need}): raise "
                                 f"the slowest speed") from None
        key = "velocities" if err.name == "max_speed" else err.name
        raise ParameterError(f"mesoscale.{key}", err.value, err.allowed) from None


def plan_pipeline(scene: Scene, workers: int | None = None) -> dict:
    """What :func:`run_pipeline` would run for ``scene``, with estimated costs; runs nothing.

    Parameters
    ----------
    scene : Scene
        A validated scene.
    workers : int, optional
        Worker processes (default: one per core, no more than the runs of a stage).

    Returns
    -------
    dict
        ``stages``: per stage its runs, sizes, estimated core-seconds and wall seconds on the workers; ``total``;
        ``rule``: how the estimates are made. Estimates, not measurements.
    """
    check_scene(scene, workers)
    a, m = scene.atomistic, scene.mesoscale
    runs = [estimate_collision(a.radius, v, thermostat_steps=0) for v in a.velocities]  # the NVE stage of each
    atoms, speed = runs[0]["n_atoms"], machine_speed()  # every measured rate scaled by this machine's speed now
    thermal_s = a.seeds * atoms * a.thermostat_steps / atom_steps_per_second(a.radius)
    collide_s = a.seeds * sum(r["estimated_seconds"] for r in runs)
    n_collisions = a.seeds * len(a.velocities)
    n_impacts = m.clusters * len(m.velocities)
    per_impact = MESO_REFERENCE_SECONDS * (m.spheres / MESO_REFERENCE_SPHERES) ** MESO_EXPONENT / speed
    w_atom = workers or default_workers(n_collisions)
    w_meso = workers or default_workers(n_impacts)
    stages = [
        dict(stage="atomistic sweep", runs=a.seeds + n_collisions, atoms=atoms,
             detail=f"R = {a.radius:g} sigma, {len(a.velocities)} speeds x {a.seeds} seeds, "
                    f"{a.thermostat_steps} NVT steps", core_seconds=thermal_s + collide_s,
             wall_seconds=(thermal_s + collide_s) / min(w_atom, max(n_collisions, 1))),
        dict(stage="bridge (fit, calibration, hand-off)", runs=1, atoms=2,
             detail=f"target {scene.bridge.target}; scale measured, damping table at {len(a.velocities)} speeds",
             core_seconds=BRIDGE_SECONDS * len(a.velocities) / speed,
             wall_seconds=BRIDGE_SECONDS * len(a.velocities) / speed),
        dict(stage="impact campaign", runs=n_impacts, atoms=m.spheres,
             detail=f"{m.clusters} aggregates of {m.spheres} ({m.method}, Df {m.fractal_dimension:g}, kf "
                    f"{m.prefactor:g}) x {len(m.velocities)} speeds", core_seconds=n_impacts * per_impact,
             wall_seconds=math.ceil(n_impacts / w_meso) * per_impact),
    ]
    stages += _measured_stages(scene, atoms, workers)
    total = {k: sum(s[k] for s in stages) for k in ("runs", "core_seconds", "wall_seconds")}
    coverage = campaign_coverage(a.velocities, m.velocities, runs[0]["n_per_particle"], a.radius)
    rule = (f"atomistic: {atom_steps_per_second(a.radius):.3g} atom-steps per core-second at R = {a.radius:g}, NVE ~ "
            "approach + bounce window; "
            f"bridge: {BRIDGE_SECONDS:g} s per swept speed; impacts: {MESO_REFERENCE_SECONDS:g} s x "
            f"(N/{MESO_REFERENCE_SPHERES})^{MESO_EXPONENT:g} per run (two measured points); wall time assumes the runs "
            f"spread evenly; every rate x this machine's speed now {speed:.2f} (a LAMMPS probe)")
    return dict(scene=scene.source, workers=workers, stages=stages, total=total, rule=rule, coverage=coverage)


def _measured_stages(scene: Scene, atoms: int, workers: int | None) -> list[dict]:
    """The plan's stages of the contact terms the atoms measure (an angle series, the moments), if the scene asks."""
    a, b, p = scene.atomistic, scene.bridge, scene.physics
    stages = []
    if p.friction == MEASURED:
        one = estimate_collision(a.radius, b.friction_speed, thermostat_steps=0)["estimated_seconds"]
        thermal = a.seeds * atoms * a.thermostat_steps / atom_steps_per_second(a.radius)
        n = a.seeds * len(b.friction_angles)
        core = len(b.friction_angles) * thermal + n * one
        stages.append(dict(stage="friction (oblique sweeps)", runs=n, atoms=atoms,
                           detail=f"angles {', '.join(f'{x:g}' for x in b.friction_angles)} deg at "
                                  f"{b.friction_speed:g} sigma/tau x {a.seeds} seeds", core_seconds=core,
                           wall_seconds=core / min(workers or default_workers(n), n)))
    modes = p.measured_modes()
    if modes:
        core = a.seeds * atoms * MOMENT_STEPS_PER_SEED / atom_steps_per_second(a.radius)
        stages.append(dict(stage="rolling/twisting moments", runs=a.seeds, atoms=atoms,
                           detail=f"{' and '.join(modes)} of the adhesive pair in contact x {a.seeds} seeds",
                           core_seconds=core, wall_seconds=core))
    return stages


def campaign_coverage(swept, campaign, n_per_particle: int, radius: float) -> list[dict]:
    """Where each campaign speed (d/sqrt(d/g)) falls against the swept atomistic speeds (sigma/tau), before any run.

    The speed factor is estimated with the crystal's Hill E* (:func:`~.atomistic.elastic.elastic_constants`, one
    static LAMMPS stress evaluation of a small cell) in place of the faceted particles' loading-curve E*, which the
    sweep then measures (at R = 6.5, 51.7 against 26.2 from the thermal states and 76.6 with the facets held: the
    measured mapping puts the campaign's speeds at 0.71 x and 1.2 x the estimate; the estimate is a guide). Per
    speed: ``velocity_dem``, ``velocity_atomistic`` (sigma/tau), ``inside`` (bool), ``outside_by`` (factor below or
    above, None inside), ``below_thermal`` (below the pair's thermal centre-of-mass speed sqrt(kT/M), M = N m_atom)
    and ``speed_factor_estimate`` ((d/sqrt(d/g)) per (sigma/tau)).
    """
    contact = REPORT_REGIME.pair_contact()
    rho_atom = n_per_particle / (4.0 / 3.0 * math.pi * radius ** 3)
    factor = math.sqrt((contact.modulus / contact.density) / (elastic_constants()["effective_modulus"] / rho_atom))
    thermal, lo, hi = math.sqrt(DEFAULT_TEMPERATURE / n_per_particle), min(swept), max(swept)
    out = []
    for v in campaign:
        u = v / factor
        out.append({"velocity_dem": v, "velocity_atomistic": u, "inside": lo <= u <= hi,
                    "outside_by": None if lo <= u <= hi else (f"x{lo / u:.3g} below" if u < lo
                                                              else f"x{u / hi:.3g} above"),
                    "below_thermal": u < thermal, "speed_factor_estimate": factor, "units": "dem_reduced / lj"})
    return out


def format_plan(plan: dict) -> str:
    """The plan of :func:`plan_pipeline` as a short text table (times in seconds and hours)."""
    lines = [f"scene {plan['scene']}: valid", "", f"{'stage':38} {'runs':>6} {'core-s':>10} {'wall-s':>10}  what"]
    for s in plan["stages"]:
        lines.append(f"{s['stage']:38} {s['runs']:>6} {s['core_seconds']:>10.0f} {s['wall_seconds']:>10.0f}  "
                     f"{s['detail']}")
    t = plan["total"]
    lines += [f"{'total':38} {t['runs']:>6} {t['core_seconds']:>10.0f} {t['wall_seconds']:>10.0f}  "
              f"(~{t['wall_seconds'] / 3600:.2g} h wall)", "", f"estimates: {plan['rule']}"]
    outside = [c for c in plan.get("coverage", []) if not c["inside"]]
    if outside:
        lines += ["", "campaign speeds outside the swept range (scale estimated with the crystal's E*; the damping "
                      "there is held at the end value, unmeasured):"]
        lines += [f"  {c['velocity_dem']:g} d/tau -> {c['velocity_atomistic']:.3g} sigma/tau: {c['outside_by']}"
                  + (", below the thermal speed" if c["below_thermal"] else "") for c in outside]
    return "\n".join(lines)


def _stage_line(log: bool, text: str) -> None:
    """One line on stderr per stage (``log``): what a piped or logged run shows while it works (the bars are
    a terminal's only)."""
    if log:
        print(f"pipeline: {text}", file=sys.stderr, flush=True)


def run_pipeline(scene: Scene | str | Path | None = None, out: str | Path = "results/pipeline",
                 workers: int | None = None, progress: bool = True, stage_lines: bool = False) -> dict:
    """Run the whole chain for ``scene`` into ``out``.

    Parameters
    ----------
    scene : Scene, path or None
        A scene, a TOML file, a shipped scene's name, or None for the default scene.
    out : path
        Output folder: ``atomistic/``, ``handoff.json``, ``campaign/``, ``pipeline.json``, ``report.md``.
    workers : int, optional
        Worker processes of each stage (default: one per core).
    progress : bool
        Progress bars.
    stage_lines : bool
        One line on stderr as each stage starts and ends (stage, runs, wall seconds).

    Returns
    -------
    dict
        Record ids, stage times (s), outcome probabilities, shattering and the alpha(v) fit per speed, and the
        number of failed runs.
    """
    scene = scene if isinstance(scene, Scene) else load_scene(scene)
    check_scene(scene, workers)
    with Study(out, "multiscale pipeline") as study:
        return _run_in(scene, study, workers, progress, stage_lines)


#: The scene a pipeline folder was made with (written before its first stage, compared on every rerun).
SCENE_FILE = "scene.json"


def _pm(uncertainty) -> str:
    """' +- u', or what its absence means: one collision measured it (no spread, not a zero error)."""
    return f" +- {uncertainty:.2g}" if uncertainty is not None else " (one collision: no spread to give an error)"


def check_out(scene: Scene, out: str | Path) -> None:
    """Refuse an output folder made with another scene (its ``scene.json``), naming the keys that differ; a new
    folder or one of the same scene (a rerun resumes it) passes; a file or an unwritable place does not. Read
    only: ``pipeline --check`` asks it too."""
    check_creatable("--out", out)
    path = Path(out) / SCENE_FILE
    if path.is_file():
        old, new = read_json(path).get("settings", {}), scene.settings()
        Study(out, "multiscale pipeline").refuse_changed(old, new, "pipeline stages", keys=sorted(set(old) | set(new)))


def _same_scene(study: Study, scene: Scene) -> None:
    """Refuse, before any stage, a folder made with another scene (:func:`check_out`), and record this one."""
    check_out(scene, study.out)
    if not (study.out / SCENE_FILE).is_file():
        write_json(study.out / SCENE_FILE, {"settings": scene.settings(), "scene": scene.source,
                                            "units": "per section (see the scene file)"})


def _run_in(scene: Scene, study: Study, workers, progress, log: bool = False) -> dict:
    """The pipeline inside its held folder (arguments as :func:`run_pipeline`; ``log``: its ``stage_lines``)."""
    out = study.out
    _same_scene(study, scene)
    a, m, p, plots = scene.atomistic, scene.mesoscale, scene.physics, scene.outputs.plots
    t0 = time.perf_counter()
    _stage_line(log, f"atomistic sweep: R = {a.radius:g} sigma, {len(a.velocities)} speeds x {a.seeds} seeds ...")
    sweep = run_sweep(a.radius, a.velocities, a.seeds, out / "atomistic", workers=workers,
                      thermostat_steps=a.thermostat_steps, registry=a.registry, epsilon_cross=a.epsilon_cross,
                      cutoff_cross=a.cutoff_cross, progress=progress, plots=plots)
    measured, oblique = _measure_contact(scene, out, workers, progress, plots)
    t_sweep = time.perf_counter() - t0
    _stage_line(log, f"atomistic sweep done in {t_sweep:.0f} s ({sweep.ran} run, {sweep.reused} reused); bridge "
                     "(fit, scale, damping table, hand-off) ...")
    doc = fit_dissipation(out / "atomistic", out / "handoff.json", max_impact_speed=max(m.velocities),
                          friction=None if p.friction == MEASURED else p.friction, **p.sub_models(), plots=plots,
                          target=scene.bridge.target, report_speeds=m.velocities, progress=progress, **measured)
    t_bridge = time.perf_counter() - t0 - t_sweep
    _stage_line(log, f"bridge done in {t_bridge:.0f} s; impact campaign: {m.clusters} aggregates of {m.spheres} "
                     f"spheres x {len(m.velocities)} speeds ...")
    camp = run_campaign(m.spheres, m.clusters, m.velocities, out / "campaign", params=doc, workers=workers,
                        fractal_dimension=m.fractal_dimension, prefactor=m.prefactor, method=m.method,
                        wall_adhesion=p.wall_adhesion, progress=progress, plots=plots,
                        trajectories=scene.outputs.trajectories)
    t_total = time.perf_counter() - t0
    _stage_line(log, f"impact campaign done in {t_total - t_sweep - t_bridge:.0f} s; total {t_total:.0f} s")
    summary = {"scene": scene.source, "out": str(out), "sweep_record": sweep.record["id"] if sweep.record else None,
               "handoff": doc["id"], "campaign_record": camp.record["id"] if camp.record else None,
               "seconds": {"sweep": t_sweep, "bridge": t_bridge, "campaign": t_total - t_sweep - t_bridge,
                           "total": t_total},
               "outcomes": {r["velocity"]: r["outcome_probability"] for r in camp.stats},
               "shattering": {r["velocity"]: r["shattering_mean"] for r in camp.stats},
               "alpha_fit": camp.alpha_fit,
               "failed": len(sweep.failed) + sum(len(s.failed) for s in oblique) + len(camp.failed),
               "units": {"atomistic": "lj", "mesoscale": "dem_reduced", "seconds": "s (wall clock)"}}
    with study.rescue("pipeline", summary):
        write_json(out / "pipeline.json", summary)
        _report(out, scene, sweep, doc, camp, summary, plots)
    return summary


def _measure_contact(scene: Scene, out: Path, workers, progress, plots) -> tuple[dict, list]:
    """The atomistic runs of the contact terms the scene asks the atoms for, into the sweep's store: an angle
    series (``physics.friction = "measured"``: one oblique sweep per ``bridge.friction_angles``, at
    ``bridge.friction_speed``, the atomistic seeds and protocol) and the moments of the measured resistances
    (``physics.rolling``/``twisting = "measured"``). Returns (the ``fit_dissipation`` keywords, the oblique
    sweep results)."""
    a, b, p = scene.atomistic, scene.bridge, scene.physics
    store, kw, oblique = out / "atomistic" / "store", {}, []
    if p.friction == MEASURED:
        for angle in b.friction_angles:
            oblique.append(run_sweep(a.radius, [b.friction_speed], a.seeds, out / f"oblique_{angle:g}",
                                     workers=workers, thermostat_steps=a.thermostat_steps, registry=a.registry,
                                     epsilon_cross=a.epsilon_cross, cutoff_cross=a.cutoff_cross, angle=angle,
                                     store=store, progress=progress, plots=plots))
        kw["friction_sweeps"] = [s.out for s in oblique]
    if p.measured_modes():
        cut = DEFAULT_CUTOFF_CROSS if a.cutoff_cross is None else a.cutoff_cross
        kw["moments"] = measure_moments(a.radius, a.epsilon_cross, cut, seeds=range(1, a.seeds + 1),
                                        modes=p.measured_modes(), store=Store(store))["id"]
    return kw, oblique


def _overlap(row: dict) -> str:
    """A restitution_check row's undamped Hertz overlap / R, or '-' in a hand-off written before it was kept."""
    return "-" if row.get("hertz_overlap") is None else f"{row['hertz_overlap']:.2f}"


def _check_lines(doc: dict) -> list[str]:
    """Report lines: the DEM contact's e against the atomistic e at every fitted speed, and the worst residual."""
    check = doc.get("restitution_check") or []
    if not check:
        return []
    worst = max(check, key=lambda r: abs(r["e_dem"] - r["e_atomistic"]))
    lines = ["", f"DEM contact against the atomistic e ({doc['notes']['fit'].get('target', 'restitution')}) at every "
             f"fitted speed: worst residual {worst['e_dem'] - worst['e_atomistic']:+.2g} at v = "
             f"{worst['velocity_atomistic']:g} sigma/tau (DEM {worst['velocity_dem']:.3g} d/tau).", "",
             "| v (sigma/tau) | v (d/tau) | e atomistic | e DEM | Hertz overlap / R |", "|---|---|---|---|---|"]
    lines += [f"| {r['velocity_atomistic']:g} | {r['velocity_dem']:.3g} | {r['e_atomistic']:.3f} | "
              f"{r['e_dem']:.3f} | {_overlap(r)} |" for r in check]
    past = [r for r in check if (r.get("hertz_overlap") or 0.0) > 0.5]
    if past:
        lines += ["", f"At {len(past)} speed(s) the undamped Hertz overlap exceeds 0.5 R (past small-strain contact "
                      "theory; above 1 R a user's speed is refused): the e there is the calibration, not a "
                      "prediction."]
    return lines


def _origin_lines(doc: dict) -> list[str]:
    """Report lines: which contact parameters the atoms measured and which the scene chose (DEM reduced units)."""
    params = doc["parameters"]
    names = [n for n in ("surface_energy", "friction", "rolling_stiffness", "rolling_friction", "rolling_damping",
                         "twisting_stiffness", "twisting_friction", "twisting_damping") if n in params]

    def value(p):
        return f"{p['value']:.4g}" + ("" if p["uncertainty"] is None else f" +- {p['uncertainty']:.2g}")
    def term(n):
        return f"{n} = {value(params[n])}" + ("" if params[n]["unit"] == "1" else f" {params[n]['unit']}")
    measured = [term(n) for n in names if params[n]["origin"] == "measured"]
    chosen = [term(n) for n in names if params[n]["origin"] != "measured"]
    return ["", "Contact terms measured on the atoms: " + ("; ".join(measured) or "none beyond the damping and the "
                                                           "scale") + ".",
            "Chosen by the scene: " + ("; ".join(chosen) or "none") + "."]


def _beyond_lines(doc: dict) -> list[str]:
    """Report lines: the handed-off law's pair and wall e at the campaign speeds (eta held outside the table), and
    for each speed outside the swept range by how far, against the pair's thermal centre-of-mass speed."""
    rows = doc["notes"].get("beyond_fitted_range") or []
    if not rows:
        return []
    factor = doc["scale"]["speed"]["value"]
    swept = [v / factor for v in doc["parameters"]["damping_speeds"]["value"]]  # sigma/tau
    thermal = math.sqrt(DEFAULT_TEMPERATURE * doc["scale"]["mass"]["value"])  # sqrt(kT/M), M = N m_atom
    lines = ["", f"The law at the campaign speeds (real two-sphere and sphere-wall impacts; swept {min(swept):.3g}-"
                 f"{max(swept):.3g} sigma/tau; outside it eta is held at the end value, unmeasured; the pair's "
                 f"thermal centre-of-mass speed sqrt(kT/M) is {thermal:.2g} sigma/tau):", "",
             "| v (d/tau) | v (sigma/tau) | fitted range | outside by | below thermal speed | eta | e pair | e wall |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        v = r["velocity_atomistic"]
        by = ("-" if min(swept) <= v <= max(swept) else
              f"x{min(swept) / v:.3g} below" if v < min(swept) else f"x{v / max(swept):.3g} above")
        lines.append(f"| {r['velocity_dem']:g} | {v:.3g} | {'yes' if r['in_fitted_range'] else 'no'} | {by} | "
                     f"{'yes' if v < thermal else 'no'} | {r['damping']:.4g} | {r['e_pair']:.3f} | "
                     f"{r['e_wall']:.3f} |")
    return lines


def _report(out: Path, scene: Scene, sweep, doc, camp, summary: dict, plots: bool) -> None:
    fit, cal = doc["notes"]["fit"], doc["notes"]["calibration"]
    damping = doc["parameters"]["damping"]
    lines = ["# multiscale pipeline report", "", f"Scene `{scene.source}`; {summary['seconds']['total']:.0f} s "
             f"(sweep {summary['seconds']['sweep']:.0f} s, bridge {summary['seconds']['bridge']:.0f} s, campaign "
             f"{summary['seconds']['campaign']:.0f} s).", "",
             "## Atomistic e(v)", "", f"Sweep record `{summary['sweep_record']}`.", "",
             "| v_coll (sigma/tau) | e | std | e_cm | reliable |", "|---|---|---|---|---|"]
    for r in sweep.table:
        std = "-" if r["restitution_std"] is None else f"{r['restitution_std']:.3f}"
        lines.append(f"| {r['velocity']:g} | {r['restitution_mean']:.3f} | {std} | {r['restitution_cm_mean']:.3f} "
                     f"| {r['n_reliable']}/{r['n_runs']} |")
    if plots:
        lines += ["", "![e(v)](atomistic/restitution.png)"]
    sc = doc["scale"]
    lines += ["", "## Bridge", "", f"Fit `{fit['form']}` (record `{fit['record']}`): "
              + ", ".join(f"{k} = {v:.4g}" for k, v in fit["parameters"].items()) + ".",
              f"Scale measured from the atoms (record `{cal['scale_record']}`): E*_atom = "
              f"{sc['modulus_atomistic']['value']:.4g}{_pm(sc['modulus_atomistic']['uncertainty'])} "
              f"epsilon/sigma^3 (loading curves), 1 sigma/tau = {sc['speed']['value']:.4g}"
              f"{_pm(sc['speed']['uncertainty'])} d/tau (elastic similarity).",
              f"Contact: {cal['law']}; damping table at {len(cal['speeds'])} speeds, "
              f"{min(doc['parameters']['damping_coefficients']['value']):.4g}-"
              f"{max(doc['parameters']['damping_coefficients']['value']):.4g} {damping['unit']} (record "
              f"`{cal['record']}`, {cal['lammps_runs']} two-sphere LAMMPS impacts).",
              f"Hand-off file `handoff.json`, id `{doc['id']}`."]
    lines += _origin_lines(doc)
    lines += _check_lines(doc)
    lines += _beyond_lines(doc)
    if plots and fit.get("plot"):
        lines += ["", "![fit](handoff.fit.png)"]
    lines += ["", "## Impacts", "", f"Campaign record `{summary['campaign_record']}`; full table in "
              "`campaign/report.md`.", "", "| v (d/tau) | P(stick) | P(bounce) | P(break-up) | shattering | alpha |",
              "|---|---|---|---|---|---|"]
    for r in camp.stats:
        pr, al = r["outcome_probability"], r.get("alpha")
        alpha = "no fit" if not al or al.get("value") is None else format(al["value"], ".3f")
        lines.append(f"| {r['velocity']:g} | {pr['stick']:.2f} | {pr['bounce']:.2f} | {pr['break-up']:.2f} | "
                     f"{r['shattering_mean']:.3f} | {alpha} |")
    if camp.alpha_fit:
        lines += ["", f"alpha ~ v^{camp.alpha_fit['exponent']:.3f} (+- {camp.alpha_fit['stderr']:.3f}); the report: "
                  "v^0.3."]
    if plots:
        lines += ["", "![fragments](campaign/size_distribution.png)"]
    write_atomic(out / "report.md", "\n".join(lines) + "\n")


__all__ = ["check_scene", "check_out", "SCENE_FILE", "BRIDGE_SECONDS",
           "MESO_REFERENCE_SPHERES", "MESO_REFERENCE_SECONDS", "MESO_EXPONENT", "plan_pipeline", "format_plan",
           "run_pipeline"]
