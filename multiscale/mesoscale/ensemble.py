"""Statistics of an ensemble of wall impacts per speed: outcome probabilities, shattering degree, ejected-fragment
size fractions (the report's Figure 8), the power-law exponent alpha of the ejected sizes and alpha against speed
(the report's eqs. 22-23). Speeds in DEM reduced units; everything else dimensionless."""
from __future__ import annotations

import math

import numpy as np
from scipy.stats import linregress

from ..errors import ParameterError
from .fragments import size_fractions
from .powerlaw import fit_power_law

#: Outcome labels of :func:`multiscale.mesoscale.impact.throw`, in report order.
OUTCOMES = ("stick", "bounce", "break-up")
#: The report's eq. 23: alpha ~ v^0.3.
REPORT_ALPHA_EXPONENT = 0.3
#: Fewest speeds with a fitted alpha for a line through ln alpha against ln v.
MIN_ALPHA_POINTS = 3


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
        ``ejected_fragments``, ``sizes`` with ``fraction_mean`` and ``fraction_std`` (zeros for one run), and
        ``alpha`` (the pooled power-law fit, or None with ``alpha_note`` saying why).
    """
    k = len(group)
    shattering = [(r["n_spheres"] - r["largest_fragment"]) / r["n_spheres"] for r in group]
    sizes, table = size_fractions([r["ejected_sizes"] for r in group])
    pooled = [s for r in group for s in r["ejected_sizes"]]
    row = dict(velocity=group[0]["velocity"], runs=k,
               outcome_probability={o: sum(r["outcome"] == o for r in group) / k for o in OUTCOMES},
               shattering_mean=float(np.mean(shattering)),
               shattering_std=float(np.std(shattering, ddof=1)) if k > 1 else None,
               ejected_fragments=len(pooled), sizes=sizes.tolist(), fraction_mean=table.mean(axis=0).tolist(),
               fraction_std=(table.std(axis=0, ddof=1) if k > 1 else np.zeros(len(sizes))).tolist(), alpha=None)
    try:
        fit = fit_power_law(pooled)
        row["alpha"] = dict(value=fit.alpha, stderr=fit.stderr, ci95=list(fit.ci95), x_min=fit.x_min,
                            x_max=fit.x_max, n=fit.n, ks=fit.ks)
    except ParameterError as err:
        row["alpha_note"] = str(err)
    return row


def statistics(runs: list[dict]) -> list[dict]:
    """:func:`speed_statistics` of each speed present in ``runs``, in increasing speed."""
    return [speed_statistics([r for r in runs if r["velocity"] == v]) for v in sorted({r["velocity"] for r in runs})]


def fit_alpha(stats: list[dict]) -> dict | None:
    """alpha ~ v^b by a least-squares line through ln alpha against ln v (scipy ``linregress``).

    Parameters
    ----------
    stats : list of dict
        Rows of :func:`statistics`.

    Returns
    -------
    dict or None
        ``exponent`` b, its ``stderr``, ``prefactor``, ``points`` and the report's b (:data:`REPORT_ALPHA_EXPONENT`);
        None with fewer than :data:`MIN_ALPHA_POINTS` speeds that have a positive alpha.
    """
    pts = [(r["velocity"], r["alpha"]["value"]) for r in stats if r.get("alpha") and r["alpha"]["value"] > 0]
    if len(pts) < MIN_ALPHA_POINTS:
        return None
    v, a = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
    fit = linregress(v, a)
    return dict(exponent=float(fit.slope), stderr=float(fit.stderr), prefactor=float(math.exp(fit.intercept)),
                points=len(pts), report_exponent=REPORT_ALPHA_EXPONENT)


__all__ = ["OUTCOMES", "REPORT_ALPHA_EXPONENT", "MIN_ALPHA_POINTS", "speed_statistics", "statistics", "fit_alpha"]
