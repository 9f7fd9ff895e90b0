"""The speed-accuracy study: what each shortcut costs in error, measured against the most accurate setting of the
same study (``multiscale tradeoff``; ``workflows/tradeoff.py`` writes the committed table in ``data/tradeoff/``).

Knobs (each varied alone, the others at the defaults):

- atomistic time step (LJ units, tau): each thermal seed is thermalised once at dt = 0.005, then the same hot pair
  collides at every dt, so the difference in e is the integrator's, not the thermal noise; error: |e - e(dt_min)|
  paired by seed, and the NVE energy drift. Budget sampling is kept at one sample per 0.1 tau.
- atomistic particle radius (sigma): the standard protocol (:func:`run_collision`) per seed; error: |<e> - <e>(R_max)|
  against the combined standard error of the two means.
- mesoscale (DEM reduced units: d, sqrt(d/g)), the same random aggregates (seeds 1..K) at each speed:
  the stiffness softening at fixed impact speed (:func:`soften_at_fixed_speed`: E/s, gamma s^-2/5, damping
  s^-3/5, so that binary impacts are unchanged), the time step as a
  fraction of the Hertz contact time, and the adaptive stop against a fixed run three times as long; error: the
  two-sample Kolmogorov-Smirnov distance of the pooled ejected-fragment sizes (scipy ``ks_2samp``) against the
  reference setting, its 95 % critical value for those sample sizes, the largest change of an outcome probability
  and of the mean shattering degree. The noise level of a K-cluster ensemble is the same distance between two
  disjoint sets of K default-setting clusters (seeds 1..K against K+1..2K).
- ensemble size: disjoint groups of k clusters from seeds 1..M against the reference ensemble of seeds M+1..2M
  (M = the largest k), averaged over the groups; error also in the power-law exponent alpha.

Cost is wall seconds in the worker (build + LAMMPS + analysis) and particle-steps (atoms x steps). Every run is a
fresh worker process.
"""
from __future__ import annotations

import datetime
import math
import os
import platform
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from scipy.stats import ks_2samp

from .errors import MultiscaleError, ParameterError, check_int
from .io import write_atomic, write_json

KS_CRITICAL_95 = 1.358  #: c(0.05) of the asymptotic two-sample KS distribution (Smirnov 1948)


@dataclass(frozen=True)
class StudyPlan:
    """What the study runs. Atomistic values in LJ units, mesoscale ones in DEM reduced units."""
    dt_radius: float = 6.5
    dt_values: tuple = (0.002, 0.005, 0.01, 0.02)
    dt_speeds: tuple = (0.5, 2.0)
    radii: tuple = (3.0, 4.5, 6.5, 9.0, 11.4)
    radius_speed: float = 1.0
    seeds: int = 3
    thermostat_steps: int = 10_000
    n: int = 200
    speeds: tuple = (0.4, 3.0)
    clusters: int = 8
    ensemble_sizes: tuple = (1, 2, 4, 8, 16)
    dt_fractions: tuple = (0.01, 0.02, 0.05, 0.1)
    softening: tuple = (1.0, 10.0, 100.0, 1000.0)
    fixed_factor: float = 3.0


#: A small plan for tests and a first look (about a minute on 2 cores).
QUICK = StudyPlan(dt_radius=3.0, dt_values=(0.002, 0.005, 0.02), dt_speeds=(1.0,), radii=(3.0, 4.0),
                  radius_speed=1.0, seeds=2, thermostat_steps=1000, n=40, speeds=(3.0,), clusters=2,
                  ensemble_sizes=(1, 2), dt_fractions=(0.01, 0.02, 0.1), softening=(1.0, 100.0))

DEFAULT_DT_FRACTION = 0.02  # t_c / 50, what choose_timestep picks when the contact time governs


def _validate(plan: StudyPlan) -> StudyPlan:
    from .atomistic.collision import MAX_DT
    for name in ("dt_values", "dt_speeds", "radii", "speeds", "ensemble_sizes", "dt_fractions", "softening"):
        if not getattr(plan, name):
            raise ParameterError(name, getattr(plan, name), "a non-empty list")
    if not all(0 < d <= MAX_DT for d in plan.dt_values):
        raise ParameterError("dt_values", plan.dt_values, f"time steps in (0, {MAX_DT}] tau")
    if not all(0 < f <= 0.1 for f in plan.dt_fractions) or DEFAULT_DT_FRACTION not in plan.dt_fractions:
        raise ParameterError("dt_fractions", plan.dt_fractions, f"fractions of t_c in (0, 0.1] (the stability limit), "
                                                                f"including the default {DEFAULT_DT_FRACTION}")
    if 1.0 not in plan.softening or min(plan.softening) < 1.0:
        raise ParameterError("softening", plan.softening, "factors >= 1 including 1 (the reference)")
    check_int("clusters", plan.clusters, 2, 10_000)
    check_int("seeds", plan.seeds, 1, 1000)
    if not all(isinstance(k, int) and k >= 1 for k in plan.ensemble_sizes):
        raise ParameterError("ensemble_sizes", plan.ensemble_sizes, "positive integers")
    return plan


# ---------------------------------------------------------------- workers (one fresh process per task)

def _atom_dt(spec: dict) -> list:
    from .atomistic.build import colliding_pair
    from .atomistic.collision import DEFAULT_TEMPERATURE, collide, thermalize
    hot = thermalize(colliding_pair(spec["radius"]), DEFAULT_TEMPERATURE, spec["thermostat_steps"], spec["seed"],
                     0.005)
    rows = []
    for v in spec["speeds"]:
        for dt in spec["dts"]:
            every = max(1, int(round(0.1 / dt)))
            res = collide(hot, v, dt, sample_every=every, check_every=10 * every)
            rows.append(dict(knob="atomistic_dt", radius=spec["radius"], seed=spec["seed"], velocity=v, dt=dt,
                             restitution=res.restitution, energy_drift=res.energy_drift, reliable=res.reliable,
                             outcome=res.outcome, steps=int(round(res.stop_time / dt)), n_atoms=res.n_atoms,
                             wall_seconds=res.wall_seconds))
    return rows


def _atom_radius(spec: dict) -> list:
    from .atomistic.collision import run_collision
    res = run_collision(spec["radius"], spec["velocity"], seed=spec["seed"],
                        thermostat_steps=spec["thermostat_steps"])
    steps = spec["thermostat_steps"] + int(round(res.stop_time / res.dt))
    return [dict(knob="atomistic_radius", radius=spec["radius"], seed=spec["seed"], velocity=spec["velocity"],
                 dt=res.dt, restitution=res.restitution, energy_drift=res.energy_drift, reliable=res.reliable,
                 outcome=res.outcome, steps=steps, n_atoms=res.n_atoms, wall_seconds=res.wall_seconds)]


def _meso(spec: dict) -> list:
    from .contact import jkr_equilibrium
    from .mesoscale.aggregate import generate
    from .mesoscale.contact_model import REPORT_DAMPING, REPORT_FRICTION, ContactModel
    from .mesoscale.impact import throw
    from .mesoscale.material import REPORT_REGIME, soften_at_fixed_speed
    from .mesoscale.timestep import choose_timestep
    t0 = time.perf_counter()
    row = {k: spec[k] for k in ("knob", "setting", "seed", "velocity", "softening", "dt_fraction", "adaptive")}
    material = REPORT_REGIME if spec["softening"] == 1.0 else soften_at_fixed_speed(REPORT_REGIME,
                                                                                      spec["softening"])
    law = ContactModel.from_material(material, damping=REPORT_DAMPING * material.softening.get("damping", 1.0),
                                     friction=REPORT_FRICTION)
    try:
        t_c = min(choose_timestep(c, spec["velocity"]).contact_time
                  for c in (material.pair_contact(), material.wall_contact()))
        dt = None if spec["dt_fraction"] is None else spec["dt_fraction"] * t_c
        atoms = generate(spec["n"], 2.05, 1.3, "pca", spec["seed"],
                         overlap=jkr_equilibrium(material.pair_contact()).overlap)
        res = throw(atoms, material, law, spec["velocity"], adaptive=spec["adaptive"], dt=dt,
                    max_time=spec.get("max_time"))
    except ParameterError as err:  # refused up front: part of the study's answer
        return [row | {"refused": str(err), "wall_seconds": time.perf_counter() - t0}]
    return [row | dict(outcome=res.outcome, ejected_sizes=res.ejected_sizes, fragment_sizes=res.fragment_sizes,
                       n_spheres=res.n_spheres, largest_fragment=res.largest_fragment, steps=res.steps, dt=res.dt,
                       contact_time=t_c, stop_time=res.stop_time, settled=res.settled, atoms_lost=res.atoms_lost,
                       energy_dissipated=res.energy_dissipated, kinetic_before=res.kinetic_before,
                       wall_seconds=res.wall_seconds)]


def _binary_dt(spec: dict) -> list:
    """Sphere-wall and sphere-sphere impacts at each dt fraction, the contact starting at 5 phases of the step grid
    (gap = (20 + k/5) v dt): e depends on where the JKR jump-in to -8/9 F_c falls."""
    from .mesoscale.contact_model import REPORT_DAMPING, REPORT_FRICTION, ContactModel
    from .mesoscale.material import REPORT_REGIME
    from .mesoscale.timestep import choose_timestep
    from .mesoscale.two_body import impact
    m, v = REPORT_REGIME, spec["velocity"]
    law = ContactModel.from_material(m, damping=REPORT_DAMPING, friction=REPORT_FRICTION)
    rows = []
    for wall, contact in ((True, m.wall_contact()), (False, m.pair_contact())):
        t_c = choose_timestep(contact, v).contact_time
        for f in spec["fractions"]:
            t0 = time.perf_counter()
            e = [impact(m, law, v, f * t_c, 100 * t_c, wall=wall, gap=(20 + k / 5) * v * f * t_c).restitution
                 for k in range(5)]
            rows.append(dict(knob="binary_dt", velocity=v, wall=wall, dt_fraction=f, restitution=e,
                             steps=int(round(100 / f)), wall_seconds=(time.perf_counter() - t0) / 5))
    return rows


_WORKERS = {"atom_dt": _atom_dt, "atom_radius": _atom_radius, "meso": _meso, "binary_dt": _binary_dt}


def _task(spec: dict) -> list:
    return _WORKERS[spec["kind"]](spec)


def _run_all(specs: list, workers: int | None, progress: bool, desc: str, done: list) -> None:
    """Run ``specs`` in fresh worker processes, appending their rows to ``done`` as they finish (so a failure keeps
    the finished ones) in the order of ``specs``."""
    from tqdm import tqdm
    if not specs:
        return
    out = [None] * len(specs)
    try:
        with ProcessPoolExecutor(max_workers=workers or min(os.cpu_count() or 1, len(specs)),
                                 max_tasks_per_child=1) as pool:
            futures = {pool.submit(_task, s): i for i, s in enumerate(specs)}
            for fut in tqdm(as_completed(futures), total=len(futures), desc=desc, unit="run", disable=not progress):
                out[futures[fut]] = fut.result()
    finally:
        done.extend(row for rows in out if rows is not None for row in rows)


# ---------------------------------------------------------------- plan -> runs

def _meso_spec(plan, knob, setting, seed, v, softening=1.0, dt_fraction=None, adaptive=True, max_time=None):
    return dict(kind="meso", knob=knob, setting=setting, n=plan.n, seed=seed, velocity=v, softening=softening,
                dt_fraction=dt_fraction, adaptive=adaptive, max_time=max_time)


def _specs(plan: StudyPlan) -> list:
    specs = [dict(kind="atom_dt", radius=plan.dt_radius, seed=s, speeds=list(plan.dt_speeds),
                  dts=sorted(plan.dt_values), thermostat_steps=plan.thermostat_steps)
             for s in range(1, plan.seeds + 1)]
    specs += [dict(kind="atom_radius", radius=r, seed=s, velocity=plan.radius_speed,
                   thermostat_steps=plan.thermostat_steps)
              for r in sorted(plan.radii, reverse=True) for s in range(1, plan.seeds + 1)]
    specs += [dict(kind="binary_dt", velocity=v, fractions=sorted(plan.dt_fractions)) for v in plan.speeds]
    m = max(plan.ensemble_sizes)
    baseline_seeds = range(1, max(2 * m, 2 * plan.clusters) + 1)
    for v in plan.speeds:
        specs += [_meso_spec(plan, "baseline", "default", s, v) for s in baseline_seeds]
        for f in plan.dt_fractions:
            if f != DEFAULT_DT_FRACTION:
                specs += [_meso_spec(plan, "dt_fraction", f, s, v, dt_fraction=f)
                          for s in range(1, plan.clusters + 1)]
        for s_factor in plan.softening:
            if s_factor != 1.0:
                specs += [_meso_spec(plan, "softening", s_factor, s, v, softening=s_factor)
                          for s in range(1, plan.clusters + 1)]
    return specs


# ---------------------------------------------------------------- analysis

def _ks(a: list, b: list) -> dict:
    if not a or not b:
        return dict(ks=None, p=None, n=(len(a), len(b)), critical=None)
    res = ks_2samp(a, b)
    return dict(ks=float(res.statistic), p=float(res.pvalue), n=(len(a), len(b)),
                critical=KS_CRITICAL_95 * math.sqrt((len(a) + len(b)) / (len(a) * len(b))))


def _ensemble(runs: list) -> dict:
    """Pooled ejected sizes, outcome probabilities, mean shattering, power-law alpha of a set of runs."""
    from .mesoscale.powerlaw import fit_power_law
    pooled = [s for r in runs for s in r["ejected_sizes"]]
    k = len(runs)
    p = {o: sum(r["outcome"] == o for r in runs) / k for o in ("stick", "bounce", "break-up")}
    shatter = float(np.mean([(r["n_spheres"] - r["largest_fragment"]) / r["n_spheres"] for r in runs]))
    try:
        alpha = fit_power_law(pooled).alpha
    except (ParameterError, ValueError):
        alpha = None
    return dict(pooled=pooled, probability=p, shattering=shatter, alpha=alpha)


def _compare(runs: list, ref: list) -> dict:
    a, b = _ensemble(runs), _ensemble(ref)
    ks = _ks(a["pooled"], b["pooled"])
    return dict(ks=ks["ks"], ks_p=ks["p"], ks_critical=ks["critical"], ejected=ks["n"],
                d_probability=max(abs(a["probability"][o] - b["probability"][o]) for o in a["probability"]),
                d_shattering=abs(a["shattering"] - b["shattering"]),
                d_alpha=None if a["alpha"] is None or b["alpha"] is None else abs(a["alpha"] - b["alpha"]))


def _cost(runs: list) -> dict:
    return dict(runs=len(runs), wall_seconds=float(sum(r["wall_seconds"] for r in runs)),
                particle_steps=float(sum(r.get("n_spheres", 0) * r.get("steps", 0) for r in runs)),
                mean_steps=float(np.mean([r["steps"] for r in runs])) if runs else None,
                settled=sum(bool(r.get("settled")) for r in runs))


def analyse(rows: list, plan: StudyPlan) -> dict:
    """Tables (lists of dicts) per knob from the raw rows of :func:`run_tradeoff`."""
    tables = {}
    # atomistic dt: paired by seed against the smallest dt
    dt_rows, dt_ref = [r for r in rows if r["knob"] == "atomistic_dt"], min(plan.dt_values)
    table = []
    for v in plan.dt_speeds:
        ref = {r["seed"]: r["restitution"] for r in dt_rows if r["velocity"] == v and r["dt"] == dt_ref}
        for dt in sorted(plan.dt_values):
            g = [r for r in dt_rows if r["velocity"] == v and r["dt"] == dt]
            d = [abs(r["restitution"] - ref[r["seed"]]) for r in g]
            table.append(dict(velocity=v, dt=dt, seeds=len(g),
                              restitution=float(np.mean([r["restitution"] for r in g])),
                              d_restitution_mean=float(np.mean(d)), d_restitution_max=float(np.max(d)),
                              seed_std=float(np.std(list(ref.values()), ddof=1)) if len(ref) > 1 else None,
                              max_drift=float(max(r["energy_drift"] for r in g)),
                              reliable=sum(r["reliable"] for r in g),
                              particle_steps=float(np.mean([r["n_atoms"] * r["steps"] for r in g])),
                              wall_seconds=float(np.mean([r["wall_seconds"] for r in g]))))
    tables["atomistic_dt"] = table
    # atomistic radius against the largest radius
    rad = [r for r in rows if r["knob"] == "atomistic_radius"]
    r_ref = max(plan.radii)

    def stats(radius):
        e = [r["restitution"] for r in rad if r["radius"] == radius]
        return float(np.mean(e)), (float(np.std(e, ddof=1) / math.sqrt(len(e))) if len(e) > 1 else None)
    e_ref, sem_ref = stats(r_ref)
    table = []
    for radius in sorted(plan.radii):
        g = [r for r in rad if r["radius"] == radius]
        e, sem = stats(radius)
        table.append(dict(radius=radius, seeds=len(g), n_atoms=g[0]["n_atoms"], restitution=e, sem=sem,
                          d_restitution=abs(e - e_ref),
                          d_sigma=None if sem is None or sem_ref is None else math.hypot(sem, sem_ref),
                          max_drift=float(max(r["energy_drift"] for r in g)), reliable=sum(r["reliable"] for r in g),
                          particle_steps=float(np.mean([r["n_atoms"] * r["steps"] for r in g])),
                          wall_seconds=float(np.mean([r["wall_seconds"] for r in g]))))
    tables["atomistic_radius"] = table
    # binary impacts against the smallest dt fraction (mean over the 5 onset phases)
    binary, table = [r for r in rows if r["knob"] == "binary_dt"], []
    for v in plan.speeds:
        for wall in (True, False):
            g = {r["dt_fraction"]: r for r in binary if r["velocity"] == v and r["wall"] == wall}
            e_ref = float(np.mean(g[min(g)]["restitution"]))
            for f in sorted(g):
                e = g[f]["restitution"]
                table.append(dict(velocity=v, wall=wall, dt_fraction=f, restitution=float(np.mean(e)),
                                  spread=float(np.ptp(e)), d_restitution=abs(float(np.mean(e)) - e_ref),
                                  steps_per_contact=1.0 / f, wall_seconds=g[f]["wall_seconds"]))
    tables["binary_dt"] = table
    # mesoscale
    meso = [r for r in rows if r["knob"] in ("baseline", "dt_fraction", "softening", "fixed_stop")]
    k = plan.clusters
    table, ensemble = [], []
    for v in plan.speeds:
        def pick(knob, setting=None, seeds=range(1, k + 1)):
            return [r for r in meso if r["velocity"] == v and r["knob"] == knob
                    and (setting is None or r["setting"] == setting) and r["seed"] in seeds]
        base = pick("baseline")
        noise = _compare(base, pick("baseline", seeds=range(k + 1, 2 * k + 1)))
        settings = [("noise level", f"seeds 1-{k} vs {k + 1}-{2 * k}", None, None)]
        ref_dt = pick("dt_fraction", min(plan.dt_fractions)) if min(plan.dt_fractions) != DEFAULT_DT_FRACTION else base
        for f in sorted(plan.dt_fractions):
            settings.append(("dt_fraction", f, base if f == DEFAULT_DT_FRACTION else pick("dt_fraction", f), ref_dt))
        for s in sorted(plan.softening):
            settings.append(("softening", s, base if s == 1.0 else pick("softening", s), base))
        fixed = pick("fixed_stop")
        settings += [("stop", "adaptive", base, fixed), ("stop", f"fixed {plan.fixed_factor:g}x", fixed, fixed)]
        for knob, setting, runs, ref in settings:
            row = dict(velocity=v, knob=knob, setting=setting)
            if knob == "noise level":
                table.append(row | noise | _cost(base))
                continue
            refused = [r for r in runs if "refused" in r]
            if refused:
                table.append(row | dict(refused=refused[0]["refused"], runs=len(runs)))
                continue
            row |= _cost(runs) | _compare(runs, ref)
            if knob == "stop":
                by_seed = {r["seed"]: sorted(r["ejected_sizes"]) for r in ref}
                row["identical_runs"] = sum(by_seed.get(r["seed"]) == sorted(r["ejected_sizes"]) for r in runs)
            table.append(row)
        # ensemble size: disjoint groups of size g from seeds 1..M against seeds M+1..2M
        m = max(plan.ensemble_sizes)
        ref = pick("baseline", seeds=range(m + 1, 2 * m + 1))
        mean_wall = float(np.mean([r["wall_seconds"] for r in pick("baseline", seeds=range(1, 2 * m + 1))]))
        for g in sorted(plan.ensemble_sizes):
            groups = [pick("baseline", seeds=range(1 + i * g, 1 + (i + 1) * g)) for i in range(m // g)]
            comps = [_compare(grp, ref) for grp in groups]

            def avg(key):
                vals = [c[key] for c in comps if c[key] is not None]
                return float(np.mean(vals)) if vals else None
            ensemble.append(dict(velocity=v, clusters=g, groups=len(groups), reference_clusters=len(ref),
                                 wall_seconds=g * mean_wall, ks=avg("ks"), ks_critical=avg("ks_critical"),
                                 d_probability=avg("d_probability"), d_shattering=avg("d_shattering"),
                                 d_alpha=avg("d_alpha")))
    tables["mesoscale"] = table
    tables["ensemble_size"] = ensemble
    return tables


# ---------------------------------------------------------------- report

def _f(x, fmt=".3g"):
    return "-" if x is None else format(x, fmt)


def write_tables(result: dict, out: Path, plots: bool = True) -> dict:
    """tradeoff.md (and tradeoff.png) from a study result; returns the files."""
    t, plan, m = result["tables"], result["plan"], result["machine"]
    lines = ["# Speed-accuracy trade-off", "",
             f"Produced by `{result['command']}` on {m['date']} ({m['machine']}, {m['cores']} cores, {m['system']}; "
             f"Python {m['python']}, LAMMPS {m['lammps']}, multiscale {m['multiscale']}); study wall time "
             f"{result['wall_seconds']:.0f} s. Errors are against the most accurate setting of the same study "
             f"(marked ref). Raw runs: tradeoff.json.", "",
             f"## Atomistic time step (R = {plan['dt_radius']:g} sigma, {plan['seeds']} seeds; each seed thermalised "
             f"once at dt = 0.005, then the same pair collided at every dt)", "",
             "| v_coll | dt (tau) | particle-steps | wall s | max drift | reliable | e | abs(e - e_ref) mean / max | "
             "seed std of e |", "|---|---|---|---|---|---|---|---|---|"]
    dt_ref = min(plan["dt_values"])
    for r in t["atomistic_dt"]:
        lines.append(f"| {r['velocity']:g} | {r['dt']:g}{' (ref)' if r['dt'] == dt_ref else ''} | "
                     f"{r['particle_steps']:.3g} | {r['wall_seconds']:.2f} | {r['max_drift']:.2g} | "
                     f"{r['reliable']}/{r['seeds']} | {r['restitution']:.3f} | {r['d_restitution_mean']:.3f} / "
                     f"{r['d_restitution_max']:.3f} | {_f(r['seed_std'], '.3f')} |")
    lines += ["", f"## Atomistic particle radius (v_coll = {plan['radius_speed']:g}, dt = 0.005, "
                  f"{plan['thermostat_steps']} NVT steps, {plan['seeds']} seeds)", "",
              "| R (sigma) | atoms (both particles) | particle-steps | wall s | max drift | e (mean +- sem) | "
              "abs(e - e_ref) | its sigma |", "|---|---|---|---|---|---|---|---|"]
    r_ref = max(plan["radii"])
    for r in t["atomistic_radius"]:
        lines.append(f"| {r['radius']:g}{' (ref)' if r['radius'] == r_ref else ''} | {r['n_atoms']} | "
                     f"{r['particle_steps']:.3g} | {r['wall_seconds']:.1f} | {r['max_drift']:.2g} | "
                     f"{r['restitution']:.3f} +- {_f(r['sem'], '.3f')} | {r['d_restitution']:.3f} | "
                     f"{_f(r['d_sigma'], '.3f')} |")
    lines += ["", "## Mesoscale time step on one contact (report regime, damping 50; a sphere on the wall and two "
                  "spheres head-on, the contact starting at 5 phases of the step grid)", "",
              "| v | contact | dt / t_c | steps per t_c | e (mean of 5) | spread of e | abs(e - e_ref) |",
              "|---|---|---|---|---|---|---|"]
    for r in t.get("binary_dt", []):
        ref = " (ref)" if r["dt_fraction"] == min(plan["dt_fractions"]) else ""
        lines.append(f"| {r['velocity']:g} | {'wall' if r['wall'] else 'pair'} | {r['dt_fraction']:g}{ref} | "
                     f"{r['steps_per_contact']:.0f} | {r['restitution']:.4f} | {r['spread']:.4f} | "
                     f"{r['d_restitution']:.4f} |")
    lines += ["", f"## Mesoscale knobs ({plan['n']} spheres, Df 2.05, report regime, damping 50, friction 0.5; "
                  f"the same {plan['clusters']} aggregates per setting)", "",
              "KS: two-sample Kolmogorov-Smirnov distance of the pooled ejected sizes against the reference (p its "
              "p-value; crit the 95 % critical value for those sample sizes). dP: largest change of P(stick), "
              "P(bounce), P(break-up); dS: change of the mean shattering degree. Cost summed over the runs.", "",
              "| v | knob | setting | particle-steps | wall s | mean steps | settled | ejected | KS (p) | crit | dP | "
              "dS | same ejected |", "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    ref_of = {"dt_fraction": min(plan["dt_fractions"]), "softening": 1.0}
    for r in t["mesoscale"]:
        setting = f"{r['setting']:g}" if isinstance(r["setting"], float) else str(r["setting"])
        if r["knob"] in ref_of and r["setting"] == ref_of[r["knob"]] or str(r["setting"]).startswith("fixed"):
            setting += " (ref)"
        if "refused" in r:
            lines.append(f"| {r['velocity']:g} | {r['knob']} | {setting} | refused: {r['refused']} |"
                         + " |" * 9)
            continue
        ks = "-" if r["ks"] is None else f"{r['ks']:.3f} ({r['ks_p']:.2f})"
        lines.append(f"| {r['velocity']:g} | {r['knob']} | {setting} | {r['particle_steps']:.3g} | "
                     f"{r['wall_seconds']:.1f} | {_f(r['mean_steps'], '.3g')} | {r['settled']}/{r['runs']} | "
                     f"{r['ejected'][0]} | {ks} | {_f(r['ks_critical'], '.3f')} | {r['d_probability']:.2f} | "
                     f"{r['d_shattering']:.3f} | {r.get('identical_runs', '-')} |")
    m_ens = max(plan["ensemble_sizes"])
    lines += ["", f"## Ensemble size (disjoint groups of k clusters, seeds 1-{m_ens}, against the {m_ens} clusters "
                  f"of seeds {m_ens + 1}-{2 * m_ens}; means over the groups)", "",
              "| v | k | groups | wall s | KS | crit | dP | dS | d alpha |", "|---|---|---|---|---|---|---|---|---|"]
    for r in t["ensemble_size"]:
        lines.append(f"| {r['velocity']:g} | {r['clusters']} | {r['groups']} | {r['wall_seconds']:.1f} | "
                     f"{_f(r['ks'], '.3f')} | {_f(r['ks_critical'], '.3f')} | {_f(r['d_probability'], '.2f')} | "
                     f"{_f(r['d_shattering'], '.3f')} | {_f(r['d_alpha'], '.2f')} |")
    files = {}
    if plots:
        files["plot"] = str(_plot(t, out / "tradeoff.png"))
        lines += ["", "![cost against error](tradeoff.png)"]
    write_atomic(out / "tradeoff.md", "\n".join(lines) + "\n")
    files["table"] = str(out / "tradeoff.md")
    return files


def _plot(t: dict, path: Path) -> Path:
    from .plots import plt
    fig, axes = plt.subplots(1, 4, figsize=(16, 3.8), constrained_layout=True)
    ax = axes[0]
    for v in sorted({r["velocity"] for r in t["atomistic_dt"]}):
        g = [r for r in t["atomistic_dt"] if r["velocity"] == v]
        e = [r for r in g if r["d_restitution_mean"] > 0]  # the reference (error 0) has no place on a log axis
        ax.plot([r["particle_steps"] for r in e], [r["d_restitution_mean"] for r in e], "o-", label=f"|de|, v = {v:g}")
        ax.plot([r["particle_steps"] for r in g], [r["max_drift"] for r in g], "s--", label=f"drift, v = {v:g}")
        for r in g:
            ax.annotate(f"{r['dt']:g}", (r["particle_steps"], r["max_drift"]), fontsize=7)
    ax.set(xscale="log", yscale="log", xlabel="particle-steps per collision", ylabel="|e - e_ref| and drift",
           title="atomistic dt (labels: tau)")
    ax.legend(fontsize=7)
    ax = axes[1]
    g = t["atomistic_radius"]
    ax.errorbar([r["particle_steps"] for r in g], [r["d_restitution"] for r in g],
                yerr=[r["d_sigma"] or 0 for r in g], fmt="o-")
    for r in g:
        ax.annotate(f"R={r['radius']:g}", (r["particle_steps"], r["d_restitution"]), fontsize=7)
    ax.set(xscale="log", xlabel="particle-steps per collision", ylabel="|<e> - <e>_ref| (bars: 1 sigma)",
           title="atomistic radius")
    ax = axes[2]
    for (v, knob), marker in zip([(v, k) for v in sorted({r["velocity"] for r in t["mesoscale"]})
                                  for k in ("dt_fraction", "softening", "stop")], "osD^v<>ph*"):
        g = [r for r in t["mesoscale"] if r["velocity"] == v and r["knob"] == knob and r.get("d_shattering")]
        if g:
            line, = ax.plot([r["particle_steps"] for r in g], [r["d_shattering"] for r in g], marker + "-",
                            label=f"{knob}, v = {v:g}")
            for r in g:
                ax.annotate(str(r["setting"]), (r["particle_steps"], r["d_shattering"]), fontsize=6)
            noise = [r for r in t["mesoscale"] if r["velocity"] == v and r["knob"] == "noise level"]
            if noise and noise[0]["d_shattering"]:
                ax.axhline(noise[0]["d_shattering"], color=line.get_color(), lw=0.8, ls=":")
    ax.set(xscale="log", yscale="log", xlabel="particle-steps (ensemble)", ylabel="change of mean shattering",
           title="mesoscale knobs (dotted: noise level)")
    ax.legend(fontsize=6)
    ax = axes[3]
    for v in sorted({r["velocity"] for r in t["ensemble_size"]}):
        g = [r for r in t["ensemble_size"] if r["velocity"] == v and r["ks"] is not None]
        if g:
            ax.plot([r["wall_seconds"] for r in g], [r["ks"] for r in g], "o-", label=f"KS, v = {v:g}")
            ax.plot([r["wall_seconds"] for r in g], [r["ks_critical"] for r in g], ":", color="grey")
    ax.set(xscale="log", yscale="log", xlabel="wall s (ensemble)", ylabel="KS against reference",
           title="ensemble size (dotted: 95 % critical)")
    ax.legend(fontsize=7)
    from matplotlib.ticker import NullFormatter
    for ax in axes:
        ax.xaxis.set_minor_formatter(NullFormatter())
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def machine_info() -> dict:
    from . import __version__
    from .lammps import engine_info
    return dict(date=datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
                machine=platform.processor() or platform.machine(), cores=os.cpu_count(),
                system=f"{platform.system()} {platform.release()}", python=platform.python_version(),
                lammps=engine_info().get("lammps_wheel", engine_info()["lammps_version"]), multiscale=__version__)


def run_tradeoff(out: str | Path, plan: StudyPlan | None = None, *, workers: int | None = None,
                 progress: bool = True, plots: bool = True, command: str = "multiscale tradeoff") -> dict:
    """Run the study of ``plan`` (default: the full one, ~10-15 min on 2 cores) and write ``tradeoff.json``,
    ``tradeoff.md`` and ``tradeoff.png`` into ``out``. Returns the result (plan, machine, rows, tables, files)."""
    plan = _validate(plan or StudyPlan())
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    rows = []
    try:
        _run_all(_specs(plan), workers, progress, "trade-off", rows)
        # phase 2: fixed runs three times as long as each default run's adaptive stop, same aggregates
        base = [r for r in rows if r["knob"] == "baseline" and r["seed"] <= plan.clusters and "refused" not in r]
        fixed = [_meso_spec(plan, "fixed_stop", f"fixed {plan.fixed_factor:g}x", r["seed"], r["velocity"],
                            adaptive=False, max_time=plan.fixed_factor * r["stop_time"]) for r in base]
        _run_all(fixed, workers, progress, "fixed runs", rows)
    except (MultiscaleError, RuntimeError, OSError) as err:
        partial = write_json(out / "tradeoff_partial.json", {"plan": asdict(plan), "rows": rows})
        raise MultiscaleError(f"trade-off study failed after {len(rows)} runs: {err}; the finished runs are in "
                              f"{partial}") from err
    result = dict(command=command, plan=asdict(plan), machine=machine_info(), wall_seconds=time.perf_counter() - t0,
                  units={"atomistic": "LJ reduced (sigma, tau, epsilon)", "mesoscale": "DEM reduced (d, sqrt(d/g))"},
                  tables=analyse(rows, plan), rows=rows)
    result["files"] = {"json": str(out / "tradeoff.json")} | write_tables(result, out, plots)
    write_json(out / "tradeoff.json", {k: v for k, v in result.items() if k != "files"})
    return result


__all__ = ["StudyPlan", "QUICK", "run_tradeoff", "analyse", "write_tables"]
