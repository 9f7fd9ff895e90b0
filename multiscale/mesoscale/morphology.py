"""Morphology of sphere aggregates: radius of gyration, fractal-law ratio, coordination, connectivity, and the
fractal dimension from an ensemble Rg-N fit or from the pair correlation (lengths in the caller's units)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree
from scipy.stats import linregress

from ..errors import ParameterError
from .fragments import find_fragments


def radius_of_gyration(positions, radii=None, inertia: bool = False) -> float:
    """Point-mass Rg = sqrt(mean |x - x_cm|^2); with ``inertia`` each sphere's own moment adds 3/5 r^2 per sphere
    (solid spheres): Rg^2 + 3/5 <r^2> (equal masses)."""
    x = np.asarray(positions, dtype=float)
    rg2 = float(np.mean(np.sum((x - x.mean(axis=0)) ** 2, axis=1)))
    if inertia:
        if radii is None:
            raise ParameterError("radii", None, "given when inertia=True")
        rg2 += 0.6 * float(np.mean(np.broadcast_to(np.asarray(radii, dtype=float), (len(x),)) ** 2))
    return float(np.sqrt(rg2))


def fractal_law_ratio(n: int, rg: float, df: float, kf: float, a: float) -> float:
    """kf (Rg/a)^Df / N: 1 when the aggregate obeys N = kf (Rg/a)^Df exactly (point-mass Rg)."""
    return kf * (rg / a) ** df / n


@dataclass(frozen=True)
class Morphology:
    """Summary of one aggregate: sizes, both radii of gyration, the fractal-law ratio for (Df, kf), connectivity,
    largest overlap and coordination numbers (neighbours within contact distance + tolerance)."""
    n: int
    radius_of_gyration: float
    radius_of_gyration_inertia: float
    fractal_law_ratio: float
    n_components: int
    max_overlap: float
    mean_coordination: float
    min_coordination: int
    max_coordination: int


def describe(positions, radii, fractal_dimension: float, prefactor: float, contact_distance: float | None = None,
             tolerance: float = 1e-9) -> Morphology:
    """Morphology of one aggregate. ``contact_distance`` (default 2 a) defines bonds: centres within it plus
    ``tolerance`` (x d) are neighbours; overlap is 2a - distance, reported as the largest over all pairs."""
    x = np.asarray(positions, dtype=float)
    r = np.broadcast_to(np.asarray(radii, dtype=float), (len(x),))
    a = float(r.mean())
    contact = 2 * a if contact_distance is None else float(contact_distance)
    tree = cKDTree(x)
    pairs = tree.query_pairs(contact + tolerance * 2 * a, output_type="ndarray")
    dist = np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1) if len(pairs) else np.empty(0)
    overlap = float(np.max(r[pairs[:, 0]] + r[pairs[:, 1]] - dist)) if len(pairs) else 0.0
    coordination = np.bincount(pairs.ravel(), minlength=len(x)) if len(pairs) else np.zeros(len(x), dtype=int)
    frag = find_fragments(x, r, pairs=pairs)
    rg = radius_of_gyration(x)
    return Morphology(n=len(x), radius_of_gyration=rg, radius_of_gyration_inertia=radius_of_gyration(x, r, True),
                      fractal_law_ratio=fractal_law_ratio(len(x), rg, fractal_dimension, prefactor, a),
                      n_components=frag.n_fragments, max_overlap=overlap,
                      mean_coordination=float(coordination.mean()), min_coordination=int(coordination.min()),
                      max_coordination=int(coordination.max()))


@dataclass(frozen=True)
class FractalFit:
    """Df and kf of N = kf (Rg/a)^Df from a least-squares line, with Df's standard error, r^2 and the number of
    points."""
    fractal_dimension: float
    prefactor: float
    stderr: float
    r_squared: float
    n_points: int


def fit_fractal_dimension(ns, rgs, a: float) -> FractalFit:
    """Ensemble fit of the fractal law over aggregates (or subclusters) of sizes ``ns`` and point-mass radii of
    gyration ``rgs``: ln(Rg/a) = (ln N - ln kf) / Df by scipy.stats.linregress. N is exact and Rg scatters at
    fixed N, so Rg is the dependent variable (regressing ln N on ln Rg instead would bias Df low by regression
    dilution: by 0.2 for ballistic aggregates). Needs at least three different sizes."""
    n = np.asarray(ns, dtype=float)
    rg = np.asarray(rgs, dtype=float)
    if len(np.unique(n)) < 3:
        raise ParameterError("ns", f"{len(np.unique(n))} distinct sizes", "at least 3 distinct sizes to fit a line")
    fit = linregress(np.log(n), np.log(rg / a))
    df = 1.0 / fit.slope
    return FractalFit(float(df), float(np.exp(-fit.intercept * df)), float(fit.stderr * df * df),
                      float(fit.rvalue ** 2), len(n))


def pair_correlation_dimension(positions, a: float, r_min: float | None = None, r_max: float | None = None,
                               bins: int = 30) -> float:
    """Df from the pair-distance count C(r) ~ r^Df (slope of ln C against ln r) between ``r_min`` (default 4 a) and
    ``r_max`` (default Rg). Known bias: the finite size of the aggregate cuts C(r) off from about Rg on and the
    contact shell inflates it below a few diameters, so this estimate runs 0.1-0.2 below the true Df at N ~ 10^3
    (Sorensen & Roberts, J. Colloid Interface Sci. 186 (1997) 447)."""
    x = np.asarray(positions, dtype=float)
    rg = radius_of_gyration(x)
    lo, hi = (4 * a if r_min is None else r_min), (rg if r_max is None else r_max)
    if hi <= lo:
        raise ParameterError("r_max", hi, f"> r_min = {lo:g} (the aggregate is too small for this estimate)")
    edges = np.geomspace(lo, hi, bins)
    counts = cKDTree(x).count_neighbors(cKDTree(x), edges) - len(x)
    fit = linregress(np.log(edges), np.log(counts))
    return float(fit.slope)
