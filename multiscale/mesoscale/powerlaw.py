"""Discrete power-law fit P(N) ~ N^-alpha by maximum likelihood (Clauset, Shalizi & Newman, SIAM Rev. 51 (2009)
661, section 3 and appendix B), for fragment sizes (dimensionless counts), untruncated or truncated at x_max.

Background: ``docs/aggregates.md``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar
from scipy.special import zeta

from ..errors import ParameterError, check_int


@dataclass(frozen=True)
class PowerLawFit:
    """A discrete power-law fit, as :func:`fit_power_law` returns it (all fields dimensionless).

    Attributes
    ----------
    alpha : float
        Maximum-likelihood exponent of P(N) ~ N^-alpha.
    stderr : float
        Standard error of alpha, 1/sqrt(observed Fisher information); inf when the curvature is not positive.
    ci95 : tuple of float
        95 % interval alpha -+ 1.96 stderr.
    x_min : int
        Smallest size used (sphere count).
    x_max : int or None
        Largest size used (sphere count); None for the untruncated law.
    n : int
        Number of sizes in [x_min, x_max].
    ks : float
        Kolmogorov-Smirnov distance between the empirical and the fitted CDF over [x_min, largest size observed].
    """
    alpha: float
    stderr: float
    ci95: tuple[float, float]
    x_min: int
    x_max: int | None
    n: int
    ks: float


def _log_norm(alpha: float, x_min: int, x_max: int | None) -> float:
    """ln Z: Hurwitz zeta(alpha, x_min) untruncated; the finite sum over [x_min, x_max] (any alpha) truncated."""
    if x_max is None:
        return math.log(zeta(alpha, x_min))
    return math.log(float(np.sum(np.arange(x_min, x_max + 1, dtype=float) ** -alpha)))


def _neg_loglike(alpha, logs_sum, n, x_min, x_max):
    return n * _log_norm(alpha, x_min, x_max) + alpha * logs_sum


def fit_power_law(sizes, x_min: int = 1, x_max: int | None = None) -> PowerLawFit:
    """Maximum-likelihood exponent alpha of a discrete power law P(N) ~ N^-alpha fitted to ``sizes``.

    Parameters
    ----------
    sizes : array_like of int
        Observed sizes (sphere counts, positive integers); those outside [x_min, x_max] are ignored.
    x_min : int, default 1
        Smallest size fitted (sphere count, >= 1).
    x_max : int, optional
        Largest size fitted (sphere count, >= x_min); None: the untruncated law, which needs alpha > 1.

    Returns
    -------
    PowerLawFit
        alpha, its standard error and 95 % interval, the range, the number of sizes used and the KS distance.

    Raises
    ------
    ParameterError
        ``sizes`` is empty or holds a non-positive or non-integer value, ``x_min`` or ``x_max`` is out of range, or
        fewer than two different sizes lie in [x_min, x_max].

    Notes
    -----
    Maximises L(alpha) = -n ln Z(alpha) - alpha sum ln x, Z = zeta(alpha, x_min) (Hurwitz zeta,
    scipy.special.zeta) or the finite sum of x^-alpha over [x_min, x_max], with scipy's bounded Brent method (alpha
    in (1, 10] untruncated, [-5, 10] truncated); the standard error is 1/sqrt(-L''(alpha)) by a central difference.
    Clauset et al. eq. 3.5 is the untruncated case.
    """
    x = np.asarray(sizes)
    if x.size == 0 or np.any(x < 1) or np.any(x != np.round(x)):
        raise ParameterError("sizes", "empty or non-positive/non-integer sizes", "positive integers")
    x_min = check_int("x_min", x_min, 1, None)
    if x_max is not None:
        x_max = check_int("x_max", x_max, x_min, None)
    sel = x[(x >= x_min) & (x <= (x_max if x_max is not None else np.inf))].astype(float)
    n = sel.size
    if n < 2 or np.all(sel == sel[0]):
        raise ParameterError("sizes", f"{n} sizes in [{x_min}, {x_max}]", "at least two different sizes in range")
    logs_sum = float(np.log(sel).sum())
    lo = 1.0 + 1e-6 if x_max is None else -5.0
    res = minimize_scalar(_neg_loglike, bounds=(lo, 10.0), method="bounded", args=(logs_sum, n, x_min, x_max),
                          options={"xatol": 1e-10})
    a = float(res.x)
    h = 1e-4
    f = [_neg_loglike(a + k * h, logs_sum, n, x_min, x_max) for k in (-1, 0, 1)]
    curvature = (f[0] - 2 * f[1] + f[2]) / h ** 2
    se = 1.0 / math.sqrt(curvature) if curvature > 0 else math.inf
    # KS distance of the fitted CDF against the empirical one over the range
    support = np.arange(x_min, int(sel.max()) + 1)
    pmf = support.astype(float) ** (-a) / math.exp(_log_norm(a, x_min, x_max))
    cdf_fit = np.cumsum(pmf)
    cdf_emp = np.searchsorted(np.sort(sel), support, side="right") / n
    return PowerLawFit(a, se, (a - 1.96 * se, a + 1.96 * se), x_min, x_max, n, float(np.max(np.abs(cdf_fit - cdf_emp))))


__all__ = ["PowerLawFit", "fit_power_law"]
