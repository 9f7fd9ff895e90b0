"""The spread of repeated measurements (thermal seeds, clusters): mean and standard error of the mean
(scipy.stats.sem, ddof = 1), the error None for a single value. Dimensionless: in the values' own unit."""
from __future__ import annotations

import numpy as np
from scipy.stats import sem


def mean_sem(values) -> tuple[float, float | None]:
    """(mean, standard error of the mean with ddof = 1, None for one value) of ``values`` (their unit)."""
    x = np.asarray(values, dtype=float).ravel()
    return float(x.mean()), (float(sem(x, ddof=1)) if x.size > 1 else None)


__all__ = ["mean_sem"]
