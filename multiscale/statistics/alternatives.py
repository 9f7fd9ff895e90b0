"""The power law of fragment sizes against the alternatives Clauset, Shalizi & Newman test it against (SIAM Rev. 51
(2009) 661, section 5): a lognormal and an exponential, each fitted by maximum likelihood on the same integers, and
Vuong's normalised log-likelihood ratio (their eqs. 5.3-5.6). Sizes are dimensionless sphere counts.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize, minimize_scalar
from scipy.special import erfc, logsumexp


@dataclass(frozen=True)
class LikelihoodRatio:
    """Vuong's test of the power law against another law fitted to the same sizes (Clauset et al. section 5).

    Attributes
    ----------
    alternative : str
        ``"lognormal"`` or ``"exponential"``.
    ratio : float
        Normalised log-likelihood ratio R / (sigma sqrt(n)) (dimensionless; R the summed log-likelihood ratio,
        sigma the standard deviation of its per-fragment terms, n the fragments); positive favours the power law.
    p_value : float
        Two-sided p-value erfc(|ratio| / sqrt(2)): when small, the sign of ``ratio`` is significant.
    parameters : tuple of (str, float or None)
        The alternative's maximum-likelihood parameters: ``mu`` and ``sigma`` of ln N (None where the best
        lognormal is its power-law limit, sigma -> inf), or ``lambda`` (per sphere) of exp(-lambda N).
    """
    alternative: str
    ratio: float
    p_value: float
    parameters: tuple

    def to_dict(self) -> dict:
        """The test as plain data.

        Returns
        -------
        dict
            ``ratio``, ``p_value``, ``alternative`` and ``parameters`` (a dict; dimensionless, lambda per sphere).
        """
        return dict(ratio=self.ratio, p_value=self.p_value, alternative=self.alternative,
                    parameters=dict(self.parameters))


def _lognormal(u, c, support, alpha: float):
    """Lognormal p(N) ~ exp(t1 ln N + t2 ln^2 N), t2 <= 0 (t1 = mu/sigma^2 - 1, t2 = -1/(2 sigma^2)), fitted by
    maximum likelihood on ``support`` (convex in t1, t2; scipy L-BFGS-B, started at the power law): log pmf at the
    sizes u (None at the power-law limit t2 = 0) and the parameters mu, sigma of ln N."""
    feats_u = np.stack([np.log(u), np.log(u) ** 2])
    feats_s = np.stack([np.log(support), np.log(support) ** 2])
    n, obs = c.sum(), feats_u @ c

    def nll(theta):
        logp = theta @ feats_s
        lz = logsumexp(logp)
        return n * lz - theta @ obs, n * (feats_s @ np.exp(logp - lz)) - obs

    res = minimize(nll, np.array([-alpha, -1e-3]), jac=True, method="L-BFGS-B", bounds=[(None, None), (None, 0.0)],
                   options={"ftol": 1e-15, "gtol": 1e-10, "maxiter": 2000})
    t1, t2 = (float(v) for v in res.x)
    if t2 > -1e-9:
        return None, (("mu", None), ("sigma", None))
    var = -0.5 / t2
    logp = t1 * feats_u[0] + t2 * feats_u[1] - logsumexp(t1 * feats_s[0] + t2 * feats_s[1])
    return logp, (("mu", (t1 + 1.0) * var), ("sigma", math.sqrt(var)))


def _exponential(u, c, support):
    """Exponential p(N) ~ exp(-lambda N) fitted by maximum likelihood on ``support`` (any sign of lambda on a
    finite support; scipy bounded Brent in [-50, 50] per sphere): log pmf at the sizes u and lambda."""
    n, total = c.sum(), float(u @ c)
    res = minimize_scalar(lambda lam: lam * total + n * logsumexp(-lam * support), bounds=(-50.0, 50.0),
                          method="bounded", options={"xatol": 1e-12})
    lam = float(res.x)
    return -lam * u - logsumexp(-lam * support), (("lambda", lam),)


def _vuong(name: str, log_pl, fitted, c) -> LikelihoodRatio:
    """Normalised log-likelihood ratio (Clauset et al. eqs. 5.3-5.6) of the power law against ``fitted`` (log
    pmf at the distinct sizes or None where it equals the power law, and its parameters); c the counts."""
    log_alt, params = fitted
    if log_alt is None:
        return LikelihoodRatio(name, 0.0, 1.0, params)
    n, diff = c.sum(), log_pl - log_alt
    mean = float(diff @ c) / n
    sd = math.sqrt(float(((diff - mean) ** 2) @ c) / n)
    ratio = mean * math.sqrt(n) / sd if sd > 1e-12 else 0.0
    return LikelihoodRatio(name, float(ratio), float(erfc(abs(ratio) / math.sqrt(2.0))), params)


def likelihood_ratios(x, alpha: float, x_min: int, x_max: int) -> tuple[LikelihoodRatio, LikelihoodRatio]:
    """The power law N^-alpha against a lognormal and an exponential, each fitted on [x_min, x_max].

    Parameters
    ----------
    x : ndarray of int
        Fragment sizes (sphere counts); those in [x_min, x_max] count.
    alpha : float
        The power law's exponent, dimensionless.
    x_min, x_max : int
        The range, sphere counts.

    Returns
    -------
    tuple of LikelihoodRatio
        Against the lognormal, against the exponential.
    """
    u, c = np.unique(x[(x >= x_min) & (x <= x_max)], return_counts=True)
    u = u.astype(float)
    support = np.arange(x_min, x_max + 1, dtype=float)
    log_pl = -alpha * np.log(u) - logsumexp(-alpha * np.log(support))
    return (_vuong("lognormal", log_pl, _lognormal(u, c, support, alpha), c),
            _vuong("exponential", log_pl, _exponential(u, c, support), c))


__all__ = ["LikelihoodRatio", "likelihood_ratios"]
