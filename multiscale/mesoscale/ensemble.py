"""Statistics of an ensemble of wall impacts per speed: outcome probabilities, shattering degree, ejected-fragment
size fractions (the report's Figure 8), the power-law exponent alpha of the ejected sizes and alpha against speed
(the report's eqs. 22-23). Speeds in DEM reduced units; everything else dimensionless."""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import curve_fit
from scipy.stats import chi2 as chi2_distribution
from scipy.stats import linregress

from ..errors import ParameterError, check_items
from .fragments import size_fractions
from ..statistics.figure8 import report_estimator
from ..statistics.powerlaw import fit_power_law_clauset

#: Outcome labels of :func:`multiscale.mesoscale.impact.throw`, in report order.
OUTCOMES = ("stick", "bounce", "break-up")
#: The report's eq. 23: alpha ~ v^0.3.
REPORT_ALPHA_EXPONENT = 0.3
#: Fewest speeds with a fitted alpha for a fit of alpha against v.
MIN_ALPHA_POINTS = 3
#: Seed of the bootstrap of each speed's alpha: the same runs give the same statistics.
ALPHA_BOOTSTRAP_SEED = 2009
#: z of a two-sided 95 % interval: the uncertainty of a speed's alpha is its interval's half-width / Z_95.
Z_95 = 1.96


def speed_statistics(group: list[dict]) -> dict:
    """Statistics of the runs of one speed.

    Parameters
    ----------
    group : list of dict
        Run summaries of :func:`~multiscale.mesoscale.impact.throw` (``outcome``, ``n_spheres``,
        ``largest_fragment``, ``ejected_sizes``, ``velocity``), all at one speed.

    Returns
    -------
    dict
        ``velocity``, ``runs``, ``outcome_probability`` (per label of :data:`OUTCOMES`), ``shattering_mean`` and
        ``shattering_std`` (fraction of spheres outside the largest fragment; std None for one run),
        ``ejected_fragments``, ``sizes`` with ``fraction_mean`` and ``fraction_std``: the fraction of a run's
        ejected fragments that have each size, mean and std over the ``fraction_runs`` runs that ejected any (the
        report's Figure 8 curve; zeros without two such runs for the std, without any for the mean), and
        ``alpha``: always the dict of :meth:`~multiscale.statistics.powerlaw.ClausetFit.to_dict` of the pooled
        ejected sizes (:func:`~multiscale.statistics.powerlaw.fit_power_law_clauset`, its interval resampling runs,
        seeded by :data:`ALPHA_BOOTSTRAP_SEED`), whose ``value`` is None with a ``reason`` where there is no fit;
        then ``alpha_note`` repeats the reason; ``report_estimator``: the report's Figure 8 slope over the windows
        1-5 and 1-10 sizes, runs resampled (:func:`~multiscale.statistics.figure8.report_estimator`).
    """
    group = check_items("group", group, dict, "a non-empty list of one speed's run dicts (runs/*.json)")
    if not group:
        raise ParameterError("group", "[]", "a non-empty list of one speed's run dicts (runs/*.json)")
    k = len(group)
    shattering = [(r["n_spheres"] - r["largest_fragment"]) / r["n_spheres"] for r in group]
    sizes, table = size_fractions([r["ejected_sizes"] for r in group])
    table = table[[bool(r["ejected_sizes"]) for r in group]]  # the report's Figure 8: runs that ejected some
    pooled = [s for r in group for s in r["ejected_sizes"]]
    fit = fit_power_law_clauset(pooled, rng=ALPHA_BOOTSTRAP_SEED, groups=[r["ejected_sizes"] for r in group])
    row = dict(velocity=group[0]["velocity"], runs=k,
               outcome_probability={o: sum(r["outcome"] == o for r in group) / k for o in OUTCOMES},
               shattering_mean=float(np.mean(shattering)),
               shattering_std=float(np.std(shattering, ddof=1)) if k > 1 else None,
               ejected_fragments=len(pooled), sizes=sizes.tolist(), fraction_runs=len(table),
               fraction_mean=(table.mean(axis=0) if len(table) else np.zeros(len(sizes))).tolist(),
               fraction_std=(table.std(axis=0, ddof=1) if len(table) > 1 else np.zeros(len(sizes))).tolist(),
               alpha=fit.to_dict(),
               report_estimator=report_estimator([r["ejected_sizes"] for r in group], rng=ALPHA_BOOTSTRAP_SEED))
    if fit.value is None:
        row["alpha_note"] = fit.reason
    return row


def statistics(runs: list[dict]) -> list[dict]:
    """:func:`speed_statistics` of each speed present in ``runs``, in increasing speed."""
    runs = check_items("runs", runs, dict, "a list of run dicts (a campaign's runs/*.json)")
    return [speed_statistics([r for r in runs if r["velocity"] == v]) for v in sorted({r["velocity"] for r in runs})]


def _power(v, prefactor, exponent):
    return prefactor * v ** exponent


def _log_linear(v, intercept, slope):
    return intercept + slope * np.log(v)


#: The weighted models of alpha against speed v: (formula, parameter names, function).
_MODELS = {"power_law": ("alpha = A v^b", ("A", "b"), _power),
           "log_linear": ("alpha = c0 + c1 ln v", ("c0", "c1"), _log_linear)}


def _weighted_fit(name: str, v, a, sigma, p0) -> dict:
    """Weighted least squares of one model of :data:`_MODELS` (scipy ``curve_fit``, absolute sigma)."""
    formula, names, f = _MODELS[name]
    out = dict(formula=formula, points=int(v.size), few_points=bool(v.size <= len(names) + 1))
    try:
        popt, pcov = curve_fit(f, v, a, p0=p0, sigma=sigma, absolute_sigma=True, maxfev=20000)
    except RuntimeError as err:  # no convergence
        return out | dict(parameters=None, stderr=None, chi2=None, dof=None, chi2_p=None, note=str(err))
    resid = (a - f(v, *popt)) / sigma
    chi2, dof = float(resid @ resid), int(v.size - len(names))
    errors = np.sqrt(np.diag(pcov))
    return out | dict(parameters={n: float(p) for n, p in zip(names, popt, strict=True)},
                      stderr={n: float(e) if np.isfinite(e) else None for n, e in zip(names, errors, strict=True)},
                      chi2=chi2, dof=dof, chi2_p=float(chi2_distribution.sf(chi2, dof)) if dof > 0 else None,
                      note="hardly more points than parameters" if out["few_points"] else None)


def _with_uncertainty(rows: list[dict]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Speeds, alphas and their uncertainties (interval half-width / :data:`Z_95`) of the rows whose alpha has a
    value and a bootstrap interval of positive width."""
    pts = []
    for r in rows:
        ci = r["alpha"].get("ci") or r["alpha"].get("ci95")
        if ci is not None and ci[1] > ci[0]:
            pts.append((r["velocity"], r["alpha"]["value"], (ci[1] - ci[0]) / 2 / Z_95))
    v, a, s = (np.array(c, dtype=float) for c in zip(*pts, strict=True)) if pts else (np.empty(0),) * 3
    return v, a, s


def fit_alpha(stats: list[dict]) -> dict | None:
    """alpha against impact speed v: ln alpha against ln v by least squares, and two models weighted by the
    uncertainties of the points.

    Parameters
    ----------
    stats : list of dict
        Rows of :func:`statistics`; only speeds whose ``alpha["value"]`` is not None count.

    Returns
    -------
    dict or None
        ``exponent`` b of alpha ~ v^b by an unweighted line through ln alpha against ln v (scipy ``linregress``),
        its ``stderr``, ``prefactor``, ``points`` and the report's b (:data:`REPORT_ALPHA_EXPONENT`); and
        ``power_law`` (alpha = A v^b) and ``log_linear`` (alpha = c0 + c1 ln v: Sator et al., exponents growing
        with the logarithm of the deposited energy), each by weighted least squares (scipy ``curve_fit``,
        ``absolute_sigma``; sigma = half the 95 % bootstrap interval / 1.96) over the speeds with an interval:
        ``formula``, ``parameters`` and their ``stderr`` (dimensionless, v in DEM reduced units), ``chi2``,
        ``dof``, ``chi2_p`` (chance of a chi2 at least this large), ``points`` and ``few_points`` (points <=
        parameters + 1) with a ``note``; None where fewer than :data:`MIN_ALPHA_POINTS` speeds have an interval.
        None altogether with fewer than :data:`MIN_ALPHA_POINTS` speeds that have a positive alpha.
    """
    stats = check_items("stats", stats, dict, "the rows of statistics(runs)")
    rows = [r for r in stats if isinstance(r.get("alpha"), dict) and r["alpha"].get("value") is not None]
    pts = [(r["velocity"], r["alpha"]["value"]) for r in rows if r["alpha"]["value"] > 0]
    if len(pts) < MIN_ALPHA_POINTS:
        return None
    line = linregress(np.log([p[0] for p in pts]), np.log([p[1] for p in pts]))
    out = dict(exponent=float(line.slope), stderr=float(line.stderr), prefactor=float(math.exp(line.intercept)),
               points=len(pts), report_exponent=REPORT_ALPHA_EXPONENT, power_law=None, log_linear=None)
    v, a, s = _with_uncertainty(rows)
    if v.size >= MIN_ALPHA_POINTS:
        out["power_law"] = _weighted_fit("power_law", v, a, s, (math.exp(line.intercept), line.slope))
        slope, intercept = np.polyfit(np.log(v), a, 1)
        out["log_linear"] = _weighted_fit("log_linear", v, a, s, (intercept, slope))
    return out


__all__ = ["OUTCOMES", "REPORT_ALPHA_EXPONENT", "MIN_ALPHA_POINTS", "ALPHA_BOOTSTRAP_SEED", "Z_95",
           "speed_statistics", "statistics", "fit_alpha"]
