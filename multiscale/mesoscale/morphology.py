"""Morphology of sphere aggregates: radius of gyration, fractal-law ratio, coordination, connectivity, and the
fractal dimension from an ensemble Rg-N fit or from the pair correlation. Lengths are in the caller's length unit
(d = 1 in DEM); counts, Df and kf are dimensionless.

Background: ``docs/aggregates.md``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree
from scipy.stats import linregress

from ..errors import ParameterError
from .aggregate import OVERLAP_TOL
from .fragments import find_fragments, sphere_centres

#: Logarithmic distance bins of the pair-correlation estimate of Df.
CORRELATION_BINS = 30


def radius_of_gyration(positions, radii=None, inertia: bool = False) -> float:
    """Radius of gyration of a sphere aggregate, point-mass or with the spheres' own moments of inertia.

    Parameters
    ----------
    positions : array_like, shape (N, 3)
        Sphere centres, in the caller's length unit (d = 1 in DEM).
    radii : float or array_like of shape (N,), optional
        Sphere radii, in the unit of ``positions``; needed only with ``inertia``.
    inertia : bool, default False
        Add each sphere's own moment (solid spheres of equal mass).

    Returns
    -------
    float
        Rg, in the unit of ``positions``.

    Raises
    ------
    ParameterError
        ``inertia`` is True and ``radii`` is None.

    Notes
    -----
    Point-mass Rg = sqrt(mean |x - x_cm|^2); with ``inertia`` each sphere's own moment adds 3/5 r^2 per sphere
    (solid spheres): Rg^2 + 3/5 <r^2> (equal masses).
    """
    x = sphere_centres(positions)
    rg2 = float(np.mean(np.sum((x - x.mean(axis=0)) ** 2, axis=1)))
    if inertia:
        if radii is None:
            raise ParameterError("radii", None, "given when inertia=True")
        rg2 += 0.6 * float(np.mean(np.broadcast_to(np.asarray(radii, dtype=float), (len(x),)) ** 2))
    return float(np.sqrt(rg2))


def fractal_law_ratio(n: int, rg: float, df: float, kf: float, a: float) -> float:
    """How well an aggregate obeys the fractal law: kf (Rg/a)^Df / N.

    Parameters
    ----------
    n : int
        Number of spheres N (dimensionless).
    rg : float
        Point-mass radius of gyration, in the caller's length unit (d = 1 in DEM).
    df : float
        Fractal dimension Df (dimensionless).
    kf : float
        Fractal prefactor kf (dimensionless).
    a : float
        Sphere radius, in the unit of ``rg``.

    Returns
    -------
    float
        kf (Rg/a)^Df / N (dimensionless): 1 when the aggregate obeys N = kf (Rg/a)^Df exactly (point-mass Rg).
    """
    return kf * (rg / a) ** df / n


@dataclass(frozen=True)
class Morphology:
    """Summary of one aggregate, as :func:`describe` returns it.

    Sizes, both radii of gyration, the fractal-law ratio for (Df, kf), connectivity, largest overlap and coordination
    numbers (neighbours within contact distance + tolerance). Lengths are in the caller's length unit (d = 1 in DEM).

    Attributes
    ----------
    n : int
        Number of spheres.
    radius_of_gyration : float
        Point-mass Rg, in the caller's length unit.
    radius_of_gyration_inertia : float
        Rg including each sphere's own moment, 3/5 r^2 for solid spheres, in the caller's length unit.
    fractal_law_ratio : float
        kf (Rg/a)^Df / N for the (Df, kf) asked for (dimensionless; 1 = the law is obeyed exactly).
    n_components : int
        Number of connected components of the bond graph (1 = one connected aggregate).
    max_overlap : float
        Largest r_i + r_j - |x_i - x_j| over bonded pairs, in the caller's length unit; 0 without bonds.
    mean_coordination : float
        Mean number of bonded neighbours per sphere.
    min_coordination : int
        Smallest number of bonded neighbours of a sphere.
    max_coordination : int
        Largest number of bonded neighbours of a sphere.
    """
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
             tolerance: float = OVERLAP_TOL) -> Morphology:
    """Morphology of one aggregate: radii of gyration, fractal-law ratio, connectivity, overlap and coordination.

    Parameters
    ----------
    positions : array_like, shape (N, 3)
        Sphere centres, in the caller's length unit (d = 1 in DEM).
    radii : float or array_like of shape (N,)
        Sphere radii, in the unit of ``positions``; their mean is the radius a of the fractal law.
    fractal_dimension : float
        Df of the fractal-law ratio (dimensionless).
    prefactor : float
        kf of the fractal-law ratio (dimensionless).
    contact_distance : float, optional
        Centre distance that defines a bond, in the unit of ``positions``; default 2 a.
    tolerance : float, default 1e-9
        Slack added to ``contact_distance``, as a fraction of the mean diameter 2 a (dimensionless).

    Returns
    -------
    Morphology
        The summary; lengths in the unit of ``positions``.

    Notes
    -----
    Centres within ``contact_distance`` + ``tolerance`` x 2 a are neighbours (bonds); the overlap of a bond is
    r_i + r_j - distance (2 a - distance for equal spheres), reported as the largest over all bonds. Components come
    from :func:`multiscale.mesoscale.fragments.find_fragments` on these bonds.
    """
    x = sphere_centres(positions)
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
    """Df and kf of N = kf (Rg/a)^Df from a least-squares line, as :func:`fit_fractal_dimension` returns them.

    Attributes
    ----------
    fractal_dimension : float
        Fitted Df (dimensionless).
    prefactor : float
        Fitted kf (dimensionless).
    stderr : float
        Standard error of Df (dimensionless).
    r_squared : float
        r^2 of the line (dimensionless).
    n_points : int
        Number of (N, Rg) points fitted.
    """
    fractal_dimension: float
    prefactor: float
    stderr: float
    r_squared: float
    n_points: int


def fit_fractal_dimension(ns, rgs, a: float) -> FractalFit:
    """Ensemble fit of the fractal law N = kf (Rg/a)^Df over aggregates (or subclusters).

    Parameters
    ----------
    ns : array_like of int
        Sizes N of the aggregates (sphere counts, dimensionless); at least three different sizes.
    rgs : array_like of float
        Their point-mass radii of gyration, in the caller's length unit (d = 1 in DEM).
    a : float
        Sphere radius, in the unit of ``rgs``.

    Returns
    -------
    FractalFit
        Df, kf, Df's standard error, r^2 and the number of points.

    Raises
    ------
    ParameterError
        ``ns`` holds fewer than three distinct sizes.

    Notes
    -----
    Fits ln(Rg/a) = (ln N - ln kf) / Df by scipy.stats.linregress; Df = 1/slope, kf = exp(-intercept Df) and the
    standard error of Df is that of the slope times Df^2. N is exact and Rg scatters at fixed N, so Rg is the
    dependent variable (regressing ln N on ln Rg instead would bias Df low by regression dilution: by 0.2 for
    ballistic aggregates).
    """
    n = np.asarray(ns, dtype=float)
    rg = np.asarray(rgs, dtype=float)
    if len(np.unique(n)) < 3:
        raise ParameterError("ns", f"{len(np.unique(n))} distinct sizes", "at least 3 distinct sizes to fit a line")
    fit = linregress(np.log(n), np.log(rg / a))
    df = 1.0 / fit.slope
    return FractalFit(float(df), float(np.exp(-fit.intercept * df)), float(fit.stderr * df * df),
                      float(fit.rvalue ** 2), len(n))


def pair_correlation_dimension(positions, a: float, r_min: float | None = None, r_max: float | None = None,
                               bins: int = CORRELATION_BINS) -> float:
    """Df of one aggregate from the pair-distance count C(r) ~ r^Df.

    Parameters
    ----------
    positions : array_like, shape (N, 3)
        Sphere centres, in the caller's length unit (d = 1 in DEM).
    a : float
        Sphere radius, in the unit of ``positions``.
    r_min : float, optional
        Smallest distance of the fit, in the unit of ``positions``; default 4 a.
    r_max : float, optional
        Largest distance of the fit, in the unit of ``positions``; default the point-mass Rg.
    bins : int, default 30
        Number of log-spaced distances between ``r_min`` and ``r_max`` (dimensionless).

    Returns
    -------
    float
        Df estimate: the slope of ln C against ln r (dimensionless).

    Raises
    ------
    ParameterError
        ``r_max`` <= ``r_min`` (the aggregate is too small for this estimate).

    Notes
    -----
    C(r) counts the ordered pairs of distinct spheres within r of each other. Known bias: the finite size of the
    aggregate cuts C(r) off from about Rg on and the contact shell inflates it below a few diameters, so this
    estimate runs 0.1-0.2 below the true Df at N ~ 10^3 (Sorensen & Roberts, J. Colloid Interface Sci. 186 (1997)
    447).
    """
    x = sphere_centres(positions)
    rg = radius_of_gyration(x)
    lo, hi = (4 * a if r_min is None else r_min), (rg if r_max is None else r_max)
    if hi <= lo:
        raise ParameterError("r_max", hi, f"> r_min = {lo:g} (the aggregate is too small for this estimate)")
    edges = np.geomspace(lo, hi, bins)
    counts = cKDTree(x).count_neighbors(cKDTree(x), edges) - len(x)
    fit = linregress(np.log(edges), np.log(counts))
    return float(fit.slope)


__all__ = ["CORRELATION_BINS", "radius_of_gyration", "fractal_law_ratio", "Morphology", "describe", "FractalFit",
           "fit_fractal_dimension", "pair_correlation_dimension"]
