"""The study's analysis: errors against the most accurate setting of each knob, and costs (tables as lists of
dicts; atomistic LJ units, mesoscale DEM reduced units)."""
from __future__ import annotations

import math

import numpy as np
from scipy.stats import ks_2samp

from ..errors import ParameterError
from ..mesoscale.ensemble import OUTCOMES
from ..statistics import fit_power_law
from .plan import DEFAULT_DT_FRACTION, StudyPlan

KS_CRITICAL_95 = 1.358  #: c(0.05) of the asymptotic two-sample KS distribution (Smirnov 1948)


def _ks(a: list, b: list) -> dict:
    if not a or not b:
        return dict(ks=None, p=None, n=(len(a), len(b)), critical=None)
    res = ks_2samp(a, b)
    return dict(ks=float(res.statistic), p=float(res.pvalue), n=(len(a), len(b)),
                critical=KS_CRITICAL_95 * math.sqrt((len(a) + len(b)) / (len(a) * len(b))))


def _ensemble(runs: list) -> dict:
    """Pooled ejected sizes, outcome probabilities, mean shattering, power-law alpha of a set of runs."""
    pooled = [s for r in runs for s in r["ejected_sizes"]]
    k = len(runs)
    p = {o: sum(r["outcome"] == o for r in runs) / k for o in OUTCOMES}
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


def _mean(rows: list, key: str) -> float:
    return float(np.mean([r[key] for r in rows]))


def _atomistic_dt_table(rows: list, plan: StudyPlan) -> list:
    """Atomistic time step, paired by seed against the smallest dt."""
    dt_rows, dt_ref, table = [r for r in rows if r["knob"] == "atomistic_dt"], min(plan.dt_values), []
    for v in plan.dt_speeds:
        ref = {r["seed"]: r["restitution"] for r in dt_rows if r["velocity"] == v and r["dt"] == dt_ref}
        for dt in sorted(plan.dt_values):
            g = [r for r in dt_rows if r["velocity"] == v and r["dt"] == dt]
            d = [abs(r["restitution"] - ref[r["seed"]]) for r in g]
            table.append(dict(velocity=v, dt=dt, seeds=len(g), restitution=_mean(g, "restitution"),
                              d_restitution_mean=float(np.mean(d)), d_restitution_max=float(np.max(d)),
                              seed_std=float(np.std(list(ref.values()), ddof=1)) if len(ref) > 1 else None,
                              max_drift=float(max(r["energy_drift"] for r in g)),
                              reliable=sum(r["reliable"] for r in g),
                              particle_steps=float(np.mean([r["n_atoms"] * r["steps"] for r in g])),
                              wall_seconds=_mean(g, "wall_seconds")))
    return table


def _atomistic_radius_table(rows: list, plan: StudyPlan) -> list:
    """Particle radius against the largest radius (means over seeds with their standard errors)."""
    rad = [r for r in rows if r["knob"] == "atomistic_radius"]

    def stats(radius):
        e = [r["restitution"] for r in rad if r["radius"] == radius]
        return float(np.mean(e)), (float(np.std(e, ddof=1) / math.sqrt(len(e))) if len(e) > 1 else None)
    e_ref, sem_ref = stats(max(plan.radii))
    table = []
    for radius in sorted(plan.radii):
        g = [r for r in rad if r["radius"] == radius]
        e, sem = stats(radius)
        table.append(dict(radius=radius, seeds=len(g), n_atoms=g[0]["n_atoms"], restitution=e, sem=sem,
                          d_restitution=abs(e - e_ref),
                          d_sigma=None if sem is None or sem_ref is None else math.hypot(sem, sem_ref),
                          max_drift=float(max(r["energy_drift"] for r in g)), reliable=sum(r["reliable"] for r in g),
                          particle_steps=float(np.mean([r["n_atoms"] * r["steps"] for r in g])),
                          wall_seconds=_mean(g, "wall_seconds")))
    return table


def _binary_dt_table(rows: list, plan: StudyPlan) -> list:
    """Binary impacts against the smallest dt fraction (mean over the onset phases)."""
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
    return table


class _Picker:
    """The mesoscale rows of one speed, selected by knob, setting and seeds."""

    def __init__(self, rows: list, v: float, clusters: int):
        self.rows = [r for r in rows if r["knob"] in ("baseline", "dt_fraction", "softening", "fixed_stop")
                     and r["velocity"] == v]
        self.clusters = clusters

    def __call__(self, knob: str, setting=None, seeds=None) -> list:
        seeds = range(1, self.clusters + 1) if seeds is None else seeds
        return [r for r in self.rows if r["knob"] == knob and (setting is None or r["setting"] == setting)
                and r["seed"] in seeds]


def _knob_row(v: float, knob: str, setting, runs: list, ref: list) -> dict:
    row = dict(velocity=v, knob=knob, setting=setting)
    refused = [r for r in runs if "refused" in r]
    if refused:
        return row | dict(refused=refused[0]["refused"], runs=len(runs))
    row |= _cost(runs) | _compare(runs, ref)
    if knob == "stop":
        by_seed = {r["seed"]: sorted(r["ejected_sizes"]) for r in ref}
        row["identical_runs"] = sum(by_seed.get(r["seed"]) == sorted(r["ejected_sizes"]) for r in runs)
    return row


def _mesoscale_rows(pick: _Picker, v: float, plan: StudyPlan) -> list:
    """Each mesoscale knob's setting against its reference, with the noise level of the ensemble first."""
    k, base = plan.clusters, pick("baseline")
    noise = _compare(base, pick("baseline", seeds=range(k + 1, 2 * k + 1)))
    table = [dict(velocity=v, knob="noise level", setting=f"seeds 1-{k} vs {k + 1}-{2 * k}") | noise | _cost(base)]
    f_ref = min(plan.dt_fractions)
    ref_dt = pick("dt_fraction", f_ref) if f_ref != DEFAULT_DT_FRACTION else base
    settings = [("dt_fraction", f, base if f == DEFAULT_DT_FRACTION else pick("dt_fraction", f), ref_dt)
                for f in sorted(plan.dt_fractions)]
    settings += [("softening", s, base if s == 1.0 else pick("softening", s), base) for s in sorted(plan.softening)]
    fixed = pick("fixed_stop")
    settings += [("stop", "adaptive", base, fixed), ("stop", f"fixed {plan.fixed_factor:g}x", fixed, fixed)]
    return table + [_knob_row(v, *setting) for setting in settings]


def _ensemble_rows(pick: _Picker, v: float, plan: StudyPlan) -> list:
    """Disjoint groups of g clusters from seeds 1..M against the reference seeds M+1..2M, averaged over groups."""
    m = max(plan.ensemble_sizes)
    ref = pick("baseline", seeds=range(m + 1, 2 * m + 1))
    mean_wall = _mean(pick("baseline", seeds=range(1, 2 * m + 1)), "wall_seconds")
    rows = []
    for g in sorted(plan.ensemble_sizes):
        comps = [_compare(pick("baseline", seeds=range(1 + i * g, 1 + (i + 1) * g)), ref) for i in range(m // g)]
        avg = {}
        for key in ("ks", "ks_critical", "d_probability", "d_shattering", "d_alpha"):
            vals = [c[key] for c in comps if c[key] is not None]
            avg[key] = float(np.mean(vals)) if vals else None
        rows.append(dict(velocity=v, clusters=g, groups=len(comps), reference_clusters=len(ref),
                         wall_seconds=g * mean_wall) | avg)
    return rows


def analyze(rows: list, plan: StudyPlan) -> dict:
    """Tables (lists of dicts) per knob from the raw rows of :func:`~multiscale.tradeoff.run_tradeoff`.

    Parameters
    ----------
    rows : list of dict
        Rows of the workers (:mod:`.workers`).
    plan : StudyPlan
        The plan they ran.

    Returns
    -------
    dict
        ``atomistic_dt``, ``atomistic_radius``, ``binary_dt``, ``mesoscale`` and ``ensemble_size`` tables.
    """
    mesoscale, ensemble = [], []
    for v in plan.speeds:
        pick = _Picker(rows, v, plan.clusters)
        mesoscale += _mesoscale_rows(pick, v, plan)
        ensemble += _ensemble_rows(pick, v, plan)
    return {"atomistic_dt": _atomistic_dt_table(rows, plan), "atomistic_radius": _atomistic_radius_table(rows, plan),
            "binary_dt": _binary_dt_table(rows, plan), "mesoscale": mesoscale, "ensemble_size": ensemble}


__all__ = ["KS_CRITICAL_95", "analyze"]
