"""Discrete power-law fit P(N) ~ N^-alpha of fragment sizes (dimensionless sphere counts), after Clauset, Shalizi &
Newman, SIAM Rev. 51 (2009) 661: the maximum-likelihood exponent (:func:`fit_power_law`, their section 3 and
appendix B) and the whole procedure (:func:`fit_power_law_clauset`): the range [x_min, x_max] by the least
Kolmogorov-Smirnov distance (section 3.3), a bootstrap goodness-of-fit p-value (section 4.1), likelihood-ratio tests
against a lognormal and an exponential (section 5, :mod:`.alternatives`) and a bootstrap interval of alpha
(background: ``docs/aggregates.md``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar
from scipy.special import zeta

from ..errors import ParameterError, check_int
from .alternatives import LikelihoodRatio, likelihood_ratios

#: Upper end of the alpha search (both laws); a maximum there is a bound, not an estimate.
ALPHA_MAX = 10.0
#: Lower end of the alpha search of the truncated law (the untruncated one needs alpha > 1).
ALPHA_MIN_TRUNCATED = -5.0
#: An optimum this close to a search bound (in alpha) counts as sitting at the bound.
BOUND_TOLERANCE = 1e-6
#: Fewest fragments in range for which :func:`fit_power_law` estimates alpha (two fix it and test nothing).
MIN_FIT_FRAGMENTS = 10
#: Fewest fragments larger than a monomer for which :func:`fit_power_law_clauset` fits an exponent.
MIN_NON_MONOMER = 10
#: Default fewest fragments a candidate range [x_min, x_max] must hold.
MIN_FRAGMENTS_IN_RANGE = 20
#: Fewest distinct observed sizes in a candidate range, where the data hold that many: on two sizes a one-parameter
#: law reproduces any frequencies, so the two largest sizes (KS = 0) would always win the scan.
MIN_SIZES_IN_RANGE = 3
#: Default number of bootstrap samples, for the goodness of fit and again for the interval of alpha.
N_BOOTSTRAP = 200
#: Spacing of the alpha grid on which the range scan locates each candidate's likelihood maximum.
GRID_STEP = 0.02


@dataclass(frozen=True)
class PowerLawFit:
    """A discrete power-law fit, as :func:`fit_power_law` returns it (all fields dimensionless).

    Attributes
    ----------
    alpha, stderr : float
        Maximum-likelihood exponent of P(N) ~ N^-alpha; its standard error, 1/sqrt(observed Fisher information)
        (inf when the curvature is not positive).
    ci95 : tuple of float
        95 % interval alpha -+ 1.96 stderr.
    x_min, x_max : int, int or None
        Smallest and largest size used (sphere counts); x_max None for the untruncated law.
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


@dataclass(frozen=True)
class ClausetFit:
    """The result of :func:`fit_power_law_clauset`: a fitted exponent, or "no fit" with the reason.

    Attributes
    ----------
    value : float or None
        Maximum-likelihood alpha of P(N) ~ N^-alpha on [x_min, x_max] (dimensionless); None: no fit.
    ci : tuple of float or None
        95 % bootstrap interval of alpha (2.5 and 97.5 percentiles of the refitted bootstrap alphas).
    stderr : float or None
        Standard deviation of the bootstrap alphas (dimensionless).
    x_min, x_max : int or None
        The range fitted (sphere counts), both chosen by the least KS distance.
    p_value : float or None
        Goodness of fit: fraction of semi-parametric bootstrap samples whose KS distance is at least the data's
        (small, say < 0.1: the power law is ruled out); None where the range holds only two sizes.
    ks : float or None
        KS distance between the fitted law and the sizes from x_min up (those above x_max count against the law).
    n_fragments_fitted : int
        Fragments in [x_min, x_max].
    n_fragments, n_non_monomer : int
        All fragments, and those of more than one sphere.
    vs_lognormal, vs_exponential : LikelihoodRatio or None
        Likelihood-ratio tests on [x_min, x_max]; None where the range holds only two sizes.
    reason : str or None
        Why there is no fit (with the counts); None when fitted.
    note : str or None
        Caveats of a fit (bootstrap samples without a fit, a range of two sizes).
    n_bootstrap : tuple of int
        Bootstrap samples requested, and those fitted for the p-value and for the interval.
    """
    value: float | None
    ci: tuple[float, float] | None
    stderr: float | None
    x_min: int | None
    x_max: int | None
    p_value: float | None
    ks: float | None
    n_fragments_fitted: int
    n_fragments: int
    n_non_monomer: int
    vs_lognormal: LikelihoodRatio | None
    vs_exponential: LikelihoodRatio | None
    reason: str | None
    note: str | None = None
    n_bootstrap: tuple[int, int, int] = (0, 0, 0)

    def to_dict(self) -> dict:
        """The fit as plain (JSON-ready) data.

        Returns
        -------
        dict
            The attributes by name (``ci`` a list), the tests as dicts, plus ``ci95`` (= ``ci``) and ``n``
            (= ``n_fragments_fitted``) under the keys of :class:`PowerLawFit`, and ``bootstrap`` with the counts
            ``requested``, ``goodness_of_fit`` and ``interval``. Sizes in spheres; the rest dimensionless.
        """
        ci = None if self.ci is None else list(self.ci)
        return dict(value=self.value, ci=ci, ci95=None if ci is None else list(ci), stderr=self.stderr,
                    x_min=self.x_min, x_max=self.x_max,
                    p_value=self.p_value, ks=self.ks, n_fragments_fitted=self.n_fragments_fitted,
                    n=self.n_fragments_fitted, n_fragments=self.n_fragments, n_non_monomer=self.n_non_monomer,
                    vs_lognormal=None if self.vs_lognormal is None else self.vs_lognormal.to_dict(),
                    vs_exponential=None if self.vs_exponential is None else self.vs_exponential.to_dict(),
                    reason=self.reason, note=self.note,
                    bootstrap=dict(zip(("requested", "goodness_of_fit", "interval"), self.n_bootstrap,
                                       strict=True)))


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
        ``sizes`` is empty or holds a non-positive or non-integer value, ``x_min`` or ``x_max`` is out of range,
        fewer than :data:`MIN_FIT_FRAGMENTS` fragments or two different sizes lie in [x_min, x_max], or the
        likelihood is largest at (within :data:`BOUND_TOLERANCE` of) a bound of the search (e.g. one dimer among
        3,000 monomers, whose alpha is log2(3000) = 11.6 > 10): the message names the bound.

    Notes
    -----
    Maximises L(alpha) = -n ln Z(alpha) - alpha sum ln x, Z = zeta(alpha, x_min) (Hurwitz zeta,
    scipy.special.zeta) or the finite sum of x^-alpha over [x_min, x_max], with scipy's bounded Brent method (alpha
    in (1, 10] untruncated, [-5, 10] truncated); the standard error is 1/sqrt(-L''(alpha)) by a central difference.
    Clauset et al. eq. 3.5 is the untruncated case.
    """
    x = as_sizes(sizes)
    if x.size == 0:
        raise ParameterError("sizes", "no sizes", "positive integers")
    x_min = check_int("x_min", x_min, 1, None)
    if x_max is not None:
        x_max = check_int("x_max", x_max, x_min, None)
    sel = x[(x >= x_min) & (x <= (x_max if x_max is not None else np.inf))].astype(float)
    n = sel.size
    if n < MIN_FIT_FRAGMENTS or np.all(sel == sel[0]):
        raise ParameterError("sizes", f"{n} sizes in [{x_min}, {x_max}]",
                             f"at least {MIN_FIT_FRAGMENTS} fragments of at least two different sizes in range")
    logs_sum = float(np.log(sel).sum())
    lo = 1.0 + 1e-6 if x_max is None else ALPHA_MIN_TRUNCATED
    res = minimize_scalar(_neg_loglike, bounds=(lo, ALPHA_MAX), method="bounded",
                          args=(logs_sum, n, x_min, x_max), options={"xatol": 1e-10})
    a = float(res.x)
    for bound in (lo, ALPHA_MAX):
        if abs(a - bound) <= BOUND_TOLERANCE:
            raise ParameterError("sizes", f"{n} sizes in [{x_min}, {x_max}] (largest {int(sel.max())}), whose "
                                 f"likelihood is largest at the bound alpha = {bound:g} of the search",
                                 f"sizes whose maximum-likelihood alpha lies inside ({lo:g}, {ALPHA_MAX:g})")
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


def as_sizes(sizes, name: str = "sizes") -> np.ndarray:
    """Sizes (sphere counts) as an int64 array, possibly empty; ParameterError naming ``name`` for anything but
    finite positive integers (text, None, 1.5, 0)."""
    try:
        x = np.asarray(sizes, dtype=float).ravel()
    except (TypeError, ValueError):
        raise ParameterError(name, type(sizes).__name__, "a sequence of positive integers") from None
    if not np.all(np.isfinite(x)) or np.any(x < 1) or np.any(x != np.round(x)):
        raise ParameterError(name, "non-positive/non-integer sizes", "positive integers (sphere counts)")
    return x.astype(np.int64)


def _choices(name: str, value, words: tuple):
    """A candidate rule: one of ``words``, or the sizes allowed as an int64 array."""
    if isinstance(value, str):
        if value not in words:
            raise ParameterError(name, value, f"one of {words} or a sequence of sizes (sphere counts)")
        return value
    sizes = np.atleast_1d(np.asarray(value, dtype=float))
    if sizes.size == 0 or np.any(sizes < 1) or np.any(sizes != np.round(sizes)):
        raise ParameterError(name, value, f"one of {words} or a non-empty sequence of positive integers")
    return sizes.astype(np.int64)


def _too_few(x: np.ndarray) -> str | None:
    """The reason there is no fit for lack of data (a sentence with the counts), or None."""
    big = x[x > 1]
    among = f"among {x.size:,} fragment{'s' if x.size != 1 else ''}"
    if big.size < MIN_NON_MONOMER:
        words = {2: "dimer", 3: "trimer"}
        parts = [f"{c} {words[s]}{'s' if c != 1 else ''}" if s in words else f"{c} of size {s}"
                 for s, c in zip(*np.unique(big, return_counts=True), strict=True)]
        what = ", ".join(parts) if parts else "no non-monomer fragment"
        return (f"{what} {among}: too few non-monomer fragments ({big.size} < {MIN_NON_MONOMER}) to fit")
    if np.unique(x).size < 2:
        return f"all {x.size:,} fragments have size {x[0]}: a power law needs at least 2 distinct sizes"
    return None


def _no_fit(reason: str, x: np.ndarray) -> ClausetFit:
    return ClausetFit(None, None, None, None, None, None, None, 0, int(x.size), int(np.sum(x > 1)), None, None,
                      reason)


def _grid(x_top: int) -> tuple[np.ndarray, np.ndarray]:
    """The alpha grid [ALPHA_MIN_TRUNCATED, ALPHA_MAX] and a table c[k, x], x = 0 .. x_top, with
    sum_{y=a}^{b} y^-alpha_k = c[k, b] - c[k, a-1]: prefix sums for alpha <= 0, minus suffix sums for alpha > 0
    (each summed from its small terms, so that differences keep their precision)."""
    alphas = np.linspace(ALPHA_MIN_TRUNCATED, ALPHA_MAX, round((ALPHA_MAX - ALPHA_MIN_TRUNCATED) / GRID_STEP) + 1)
    terms = np.exp(-alphas[:, None] * np.log(np.arange(1, x_top + 1, dtype=float))[None, :])
    table = np.zeros((alphas.size, x_top + 1))
    table[:, 1:] = np.cumsum(terms, axis=1)
    up = alphas > 0
    table[up, :-1] = -np.cumsum(terms[up, ::-1], axis=1)[:, ::-1]
    table[up, -1] = 0.0
    return alphas, table


def _grid_mle(grid, a, b, n, slog):
    """Per candidate range [a, b] (n sizes, slog the sum of their logs): the grid row k of the likelihood's maximum
    (binary search on the concave grid values), the vertex t (in grid steps from row k) of the parabola through
    rows k-1, k, k+1, and whether the maximum lies inside the grid (not at a bound)."""
    alphas, table = grid
    top = alphas.size - 1

    def loglike(k):
        return -n * np.log(table[k, b] - table[k, a - 1]) - alphas[k] * slog

    lo, hi = np.zeros(a.size, dtype=int), np.full(a.size, top)
    while np.any(lo < hi):
        mid = (lo + hi) // 2
        falls = loglike(np.minimum(mid + 1, top)) < loglike(mid)
        open_ = lo < hi
        hi, lo = np.where(open_ & falls, mid, hi), np.where(open_ & ~falls, mid + 1, lo)
    inside = (lo > 0) & (lo < top)
    k = np.clip(lo, 1, top - 1)
    lm, l0, lp = loglike(k - 1), loglike(k), loglike(k + 1)
    curve = lm - 2 * l0 + lp
    t = np.where(curve < 0, 0.5 * (lm - lp) / np.where(curve < 0, curve, -1.0), 0.0)
    return k, np.clip(t, -1.0, 1.0), inside


def _partial_sums(table, k, t, lower, x):
    """sum_{y=lower+1}^{x} y^-alpha per candidate (k, t, lower of shape (P, 1)) at x (broadcast against (P, 1)),
    alpha t grid steps from row k, by quadratic interpolation of the logarithm over rows k-1, k, k+1; 0 where
    x <= lower."""
    positive = x > lower
    log_sum = 0.0
    for d, w in ((-1, t * (t - 1) / 2), (0, 1 - t * t), (1, t * (t + 1) / 2)):
        diff = table[k + d, x] - table[k + d, lower]
        log_sum = log_sum + w * np.log(np.where(positive, np.maximum(diff, 1e-300), 1.0))
    return np.where(positive, np.exp(log_sum), 0.0)


def _ks_of_candidates(u, cum, table, k, t, i, j) -> np.ndarray:
    """KS distance of each candidate range [u_i, u_j] (u the distinct sizes, cum their cumulative counts): the
    fitted law, truncated at u_j, against all the sizes from u_i up (those above u_j count against it). The
    largest gap between two discrete CDFs lies at an observed size or just below one."""
    ks = np.empty(i.size)
    pts_all = np.arange(u.size)
    for start in np.unique(i):
        rows = np.flatnonzero(i == start)
        pts, top = pts_all[start:], u[j[rows], None]
        kk, tt, lower = k[rows, None], t[rows, None], np.full((rows.size, 1), u[start] - 1)
        total = _partial_sums(table, kk, tt, lower, top)
        f_at = _partial_sums(table, kk, tt, lower, np.minimum(u[None, pts], top)) / total
        f_below = _partial_sums(table, kk, tt, lower, np.minimum(u[None, pts] - 1, top)) / total
        n = cum[-1] - cum[start]
        ks[rows] = np.max(np.maximum(np.abs(f_at - (cum[None, pts + 1] - cum[start]) / n),
                                     np.abs(f_below - (cum[None, pts] - cum[start]) / n)), axis=1)
    return ks


def _ks_distance(x, alpha: float, x_min: int, x_max: int) -> float:
    """KS distance between the law ~ N^-alpha on [x_min, x_max] and the sizes of ``x`` from x_min up (those above
    x_max count against the law), as the range scan measures it, at the exact alpha."""
    above = np.sort(x[x >= x_min])
    support = np.arange(x_min, above[-1] + 1)
    pmf = np.where(support <= x_max, support.astype(float) ** -alpha, 0.0)
    cdf = np.cumsum(pmf) / pmf.sum()
    return float(np.max(np.abs(cdf - np.searchsorted(above, support, side="right") / above.size)))


def _choose_range(x, grid, x_min_choices, x_max_choices, min_fragments):
    """(x_min, x_max) of the candidate range with the least KS distance (Clauset et al. section 3.3, x_max scanned
    like x_min), or a sentence saying why no range qualifies."""
    u, counts = np.unique(x, return_counts=True)
    cum = np.concatenate([[0], np.cumsum(counts)])
    i, j = np.triu_indices(u.size)
    n = cum[j + 1] - cum[i]
    need = min(MIN_SIZES_IN_RANGE, max(u.size, 2))
    keep = (n >= min_fragments) & (j - i + 1 >= need)
    if not isinstance(x_min_choices, str):
        keep &= np.isin(u[i], x_min_choices)
    if isinstance(x_max_choices, str) and x_max_choices == "max":
        keep &= j == u.size - 1
    elif not isinstance(x_max_choices, str):
        keep &= np.isin(u[j], x_max_choices)
    i, j, n = i[keep], j[keep], n[keep]
    if i.size == 0:
        return (f"no allowed range [x_min, x_max] holds {min_fragments} or more fragments of {need} or more "
                f"distinct sizes ({x.size:,} fragments of {u.size} sizes)")
    slog = np.concatenate([[0.0], np.cumsum(counts * np.log(u))])
    k, t, inside = _grid_mle(grid, u[i], u[j], n, slog[j + 1] - slog[i])
    if not inside.any():
        return (f"the maximum-likelihood alpha lies at a bound of [{ALPHA_MIN_TRUNCATED:g}, {ALPHA_MAX:g}] in "
                f"every one of the {i.size} candidate ranges ({x.size:,} fragments, {int(np.sum(x > 1)):,} "
                "non-monomer)")
    i, j, k, t = i[inside], j[inside], k[inside], t[inside]
    best = int(np.argmin(_ks_of_candidates(u, cum, grid[1], k, t, i, j)))
    return int(u[i[best]]), int(u[j[best]])


def _refit(x, grid, choices) -> tuple[PowerLawFit, float] | None:
    """The whole fit (range scan, then :func:`fit_power_law`) of a bootstrap sample and its KS distance
    (:func:`_ks_distance`); None where it gives no fit."""
    chosen = _choose_range(x, grid, *choices)
    if isinstance(chosen, str):
        return None
    try:
        fit = fit_power_law(x, *chosen)
    except ParameterError:
        return None
    return fit, _ks_distance(x, fit.alpha, fit.x_min, fit.x_max)


def _goodness_of_fit(x, fit: PowerLawFit, ks_data: float, grid, choices, n_bootstrap: int,
                     rng) -> tuple[float | None, int]:
    """Clauset et al. section 4.1: samples of the data's size whose sizes in [x_min, x_max] come from the fitted
    law (as many as a binomial draw gives) and the rest from the data outside; each refitted with its own range.
    Returns the fraction whose KS distance is at least the data's (None without samples) and the samples fitted."""
    inside = (x >= fit.x_min) & (x <= fit.x_max)
    outside = x[~inside]
    support = np.arange(fit.x_min, fit.x_max + 1)
    cdf = np.cumsum(support.astype(float) ** -fit.alpha)
    cdf /= cdf[-1]
    ks = []
    for _ in range(n_bootstrap):
        n_in = int(rng.binomial(x.size, inside.mean()))
        law = support[np.minimum(np.searchsorted(cdf, rng.random(n_in), side="right"), support.size - 1)]
        rest = rng.choice(outside, x.size - n_in) if n_in < x.size else outside[:0]
        refit = _refit(np.concatenate([law, rest]), grid, choices)
        if refit is not None:
            ks.append(refit[1])
    return (float(np.mean(np.asarray(ks) >= ks_data)) if ks else None), len(ks)


def _bootstrap_alphas(x, grid, choices, n_bootstrap: int, rng, groups=None) -> np.ndarray:
    """alpha of each nonparametric bootstrap sample, range refitted: the fragments resampled with replacement, or,
    with ``groups`` (the sizes of each run), the runs resampled (their fragments pooled); samples too small to fit
    are left out."""
    def sample():
        return rng.choice(x, x.size) if groups is None else \
            np.concatenate([groups[i] for i in rng.integers(0, len(groups), len(groups))])
    fits = [None if _too_few(y := sample()) else _refit(y, grid, choices) for _ in range(n_bootstrap)]
    return np.array([f[0].alpha for f in fits if f is not None])


def _checked_groups(groups, x: np.ndarray) -> list[np.ndarray] | None:
    """``groups`` as int64 arrays, refused unless their concatenation is ``x`` in some order; None stays None."""
    if groups is None:
        return None
    groups = [as_sizes(g) for g in groups]
    if sorted(np.concatenate(groups + [x[:0]]).tolist()) != sorted(x.tolist()):
        raise ParameterError("groups", f"{len(groups)} groups", "the sizes split by run (their concatenation)")
    return groups


def fit_power_law_clauset(sizes, *, x_min_choices="auto", x_max_choices="auto", n_bootstrap: int = N_BOOTSTRAP,
                          rng=None, min_fragments: int = MIN_FRAGMENTS_IN_RANGE, groups=None) -> ClausetFit:
    """Fit and test a discrete, truncated power law P(N) ~ N^-alpha, N in [x_min, x_max], by the procedure of
    Clauset, Shalizi & Newman, SIAM Rev. 51 (2009) 661.

    Parameters
    ----------
    sizes : array_like of int
        Fragment sizes (sphere counts, positive integers); may be empty.
    x_min_choices, x_max_choices : "auto" (every distinct observed size), "max" (x_max only: the largest) or int list
        Sizes (sphere counts) that may be x_min (section 3.3) and x_max (truncated by the cluster size).
    n_bootstrap : int
        Bootstrap samples for the p-value, and as many again for the interval; 0: neither.
    rng : None, int or numpy.random.Generator
        Source of the bootstrap samples (an int seeds :func:`numpy.random.default_rng`).
    min_fragments : int
        Fewest fragments a candidate range must hold.
    groups : sequence of int sequences, optional
        ``sizes`` split by run (cluster), the independent units: the interval then resamples runs, not fragments.

    Returns
    -------
    ClausetFit
        alpha (``value``), its bootstrap interval ``ci``, the range, the goodness-of-fit ``p_value``, the tests
        against a lognormal and an exponential, and the counts; or ``value`` None with the ``reason``: fewer than
        :data:`MIN_NON_MONOMER` fragments of more than one sphere, one size only, no range that qualifies, or the
        likelihood largest at a bound of the search.

    Raises
    ------
    ParameterError
        A size is not a positive integer, or an option is out of range.

    Notes
    -----
    Range: among the ranges [u_i, u_j] of distinct observed sizes holding ``min_fragments`` fragments or more and
    :data:`MIN_SIZES_IN_RANGE` distinct sizes (two where the data hold only two), the one whose fitted law is
    closest in KS distance to the sizes from u_i up (each candidate's maximum located on a grid of step
    :data:`GRID_STEP`); alpha on it by :func:`fit_power_law`. Sizes above x_max count against the law, sizes below
    x_min do not: against the sizes in range alone, a window of three sizes anywhere in the data would always win.
    With x_min free, the scan may keep only a tail (a short tail of an exponential passes for a power law); fix
    ``x_min_choices=[1]`` to test the law over all sizes. p-value: semi-parametric bootstrap (section 4.1), each
    sample refitted with its own range; small (< 0.1) rules the power law out. Interval: 2.5 and 97.5 percentiles
    of the alphas of nonparametric bootstrap samples (section 3.4; of runs with ``groups``), ranges refitted.
    Likelihood ratios (section 5, Vuong's test) on [x_min, x_max] against a lognormal and an exponential, fitted
    there by maximum likelihood. Samples that give no fit are left out (counted in ``n_bootstrap``).
    """
    x = as_sizes(sizes)
    groups = _checked_groups(groups, x)
    n_bootstrap = check_int("n_bootstrap", n_bootstrap, 0, None)
    choices = (_choices("x_min_choices", x_min_choices, ("auto",)),
               _choices("x_max_choices", x_max_choices, ("auto", "max")),
               check_int("min_fragments", min_fragments, 2, None))
    reason = _too_few(x)
    grid = None if reason else _grid(int(x.max()))
    chosen = reason or _choose_range(x, grid, *choices)
    if isinstance(chosen, str):
        return _no_fit(chosen, x)
    try:
        fit = fit_power_law(x, *chosen)
    except ParameterError as err:
        return _no_fit(f"{err} ({x.size:,} fragments, {int(np.sum(x > 1)):,} non-monomer)", x)
    rng = np.random.default_rng(rng)
    two = fit.x_max - fit.x_min < 2
    ks = _ks_distance(x, fit.alpha, fit.x_min, fit.x_max)
    p_value, n_gof = (None, 0) if two else _goodness_of_fit(x, fit, ks, grid, choices, n_bootstrap, rng)
    alphas = _bootstrap_alphas(x, grid, choices, n_bootstrap, rng, groups)
    notes = [f"the range holds two sizes only ({fit.x_min} and {fit.x_max}): their ratio fixes alpha and no test "
             "of the law is possible"] if two else []
    lost = 2 * n_bootstrap - n_gof - alphas.size - (n_bootstrap if two else 0)
    if lost:
        notes.append(f"{lost} of {n_bootstrap if two else 2 * n_bootstrap} bootstrap samples gave no fit and are "
                     "left out")
    tests = (None, None) if two else likelihood_ratios(x, fit.alpha, fit.x_min, fit.x_max)
    ci = (float(np.percentile(alphas, 2.5)), float(np.percentile(alphas, 97.5))) if alphas.size >= 2 else None
    return ClausetFit(fit.alpha, ci, float(np.std(alphas, ddof=1)) if alphas.size >= 2 else None, fit.x_min,
                      fit.x_max, p_value, ks, fit.n, int(x.size), int(np.sum(x > 1)), tests[0], tests[1], None,
                      "; ".join(notes) or None, (n_bootstrap, n_gof, int(alphas.size)))


__all__ = ["ALPHA_MAX", "ALPHA_MIN_TRUNCATED", "BOUND_TOLERANCE", "MIN_FIT_FRAGMENTS", "MIN_NON_MONOMER",
           "MIN_FRAGMENTS_IN_RANGE", "MIN_SIZES_IN_RANGE", "N_BOOTSTRAP", "GRID_STEP", "PowerLawFit", "ClausetFit",
           "as_sizes", "fit_power_law", "fit_power_law_clauset"]
