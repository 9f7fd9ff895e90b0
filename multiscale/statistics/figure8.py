"""The report's own estimator of the fragment-size exponent (its Figure 8): per run with at least one ejected
fragment, the fraction of its ejected fragments that have size N; the mean of those fractions over the runs (runs
without ejected fragments left out) is the curve, and alpha_report is minus the ordinary least-squares slope of
log10(mean fraction) on log10(N) over the sizes lo..hi that occur (mean > 0), "ignoring larger cluster sizes".
Its interval resamples runs, the independent units (a cluster's fragments are not independent of each other).
Sizes in spheres; fractions and alpha dimensionless.
"""
from __future__ import annotations

from collections.abc import Iterable
from numbers import Integral

import numpy as np

from ..errors import ParameterError, check_int
from .powerlaw import as_sizes

#: The windows of sizes [lo, hi] (spheres) the report's slope is read over, at least these two.
DEFAULT_WINDOWS = ((1, 5), (1, 10))
#: Resamples of the runs for the 95 % interval.
N_RESAMPLES = 1000


def _size_sets(size_sets) -> list[np.ndarray]:
    """Each run's ejected sizes as an int64 array, or ParameterError."""
    if isinstance(size_sets, (str, bytes)) or not isinstance(size_sets, Iterable):
        raise ParameterError("size_sets", type(size_sets).__name__, "one sequence of ejected sizes per run")
    return [as_sizes(s, f"size_sets[{k}]") for k, s in enumerate(size_sets)]


def mean_fractions(size_sets, max_size: int) -> tuple[np.ndarray, int]:
    """(the mean over runs with ejected fragments of the fraction of each size 1..max_size, those runs' count)."""
    used = [s for s in size_sets if s.size]
    if not used:
        return np.zeros(max_size), 0
    table = np.array([np.bincount(s, minlength=max_size + 1)[1:max_size + 1] / s.size for s in used])
    return table.mean(axis=0), len(used)


def slope_alpha(mean: np.ndarray, lo: int, hi: int) -> float | None:
    """Minus the OLS slope of log10(mean) on log10(N) over the sizes lo..hi with mean > 0 (None for fewer than
    two such sizes)."""
    n = np.arange(lo, hi + 1)
    m = mean[lo - 1:hi]
    keep = m > 0
    if keep.sum() < 2:
        return None
    return float(-np.polyfit(np.log10(n[keep]), np.log10(m[keep]), 1)[0])


def report_estimator(size_sets, windows=DEFAULT_WINDOWS, n_resamples: int = N_RESAMPLES, rng=None) -> list[dict]:
    """alpha_report of one speed's runs over each window of sizes (module docstring).

    Parameters
    ----------
    size_sets : sequence of int sequences
        One item per run: its ejected fragment sizes (spheres; empty for a run that ejected nothing).
    windows : sequence of (int, int)
        Size windows [lo, hi], 1 <= lo < hi (spheres).
    n_resamples : int
        Resamples of the runs (with replacement) for the interval; 0: none.
    rng : None, int or numpy.random.Generator
        Source of the resamples (an int seeds :func:`numpy.random.default_rng`: reproducible).

    Returns
    -------
    list of dict
        Per window: ``sizes`` [lo, hi], ``value`` (alpha_report, None where fewer than two sizes of the window
        occur), ``ci`` (2.5 and 97.5 percentiles of alpha_report over the resamples that give one; None without
        two), ``runs_used`` (runs with ejected fragments), ``sizes_used`` (the window's sizes that occur) and
        ``resamples_used``.
    """
    sets = _size_sets(size_sets)
    n_resamples = check_int("n_resamples", n_resamples, 0, None)
    wins = []
    if isinstance(windows, (str, bytes)) or not isinstance(windows, Iterable):
        raise ParameterError("windows", windows, "a sequence of [lo, hi] size windows")
    for w in windows:
        if isinstance(w, (str, bytes)) or not isinstance(w, Iterable) or len(w := list(w)) != 2:
            raise ParameterError("windows", w, "[lo, hi] with 1 <= lo < hi (spheres)")
        lo, hi = (check_int("windows", v, 1, None) for v in w)
        if hi <= lo:
            raise ParameterError("windows", list(w), "[lo, hi] with 1 <= lo < hi (spheres)")
        wins.append((lo, hi))
    top = max(hi for _, hi in wins)
    mean, used = mean_fractions(sets, top)
    if not (rng is None or isinstance(rng, (np.random.Generator, Integral))):
        raise ParameterError("rng", rng, "None, an int seed or a numpy.random.Generator")
    rng = np.random.default_rng(rng)
    picks = [rng.integers(0, len(sets), len(sets)) for _ in range(n_resamples)] if sets else []
    boot = [mean_fractions([sets[i] for i in p], top)[0] for p in picks]
    out = []
    for lo, hi in wins:
        alphas = np.array([a for a in (slope_alpha(m, lo, hi) for m in boot) if a is not None])
        out.append({"sizes": [lo, hi], "value": slope_alpha(mean, lo, hi),
                    "ci": [float(np.percentile(alphas, 2.5)), float(np.percentile(alphas, 97.5))]
                    if alphas.size >= 2 else None, "runs_used": used,
                    "sizes_used": [int(n) for n in range(lo, hi + 1) if mean[n - 1] > 0],
                    "resamples_used": int(alphas.size)})
    return out


__all__ = ["DEFAULT_WINDOWS", "N_RESAMPLES", "mean_fractions", "slope_alpha", "report_estimator"]
