"""Fragments of a sphere packing: two spheres are linked when their surface gap is at most a link distance, and the
fragments are the connected components of the link graph (scipy.sparse.csgraph). Lengths are in the caller's length
unit (d = 1 in DEM). The link distance is the JKR pull-off separation for LAMMPS ``jkr`` contacts and touching
(:data:`TOUCH_TOLERANCE`) for non-adhesive ones.

Background: ``docs/aggregates.md``.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from ase import Atoms
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from ..errors import ParameterError, check_items, check_real
from ..laws import lookup


#: Default link distance: touching, within the precision of an extxyz file (ASE writes positions with 8 decimals,
#: so a contact read back can open by ~2e-8 d); reduced lengths, d = 1.
TOUCH_TOLERANCE = 1e-6


def contact_link_distance(material, normal: str = "jkr") -> float:
    """Link distance implied by a LAMMPS contact law between two spheres of ``material``.

    Parameters
    ----------
    material : multiscale.mesoscale.material.Material
        The spheres' material, in DEM reduced units (lengths in d, Young's modulus in m g/d^2, surface energy in
        m g/d).
    normal : str, default "jkr"
        LAMMPS normal contact model, a name of ``multiscale.laws.REGISTRY['normal']``.

    Returns
    -------
    float
        Link distance, in d: the model's :meth:`~multiscale.laws.NormalModel.link_distance` (the JKR pull-off
        separation |delta_c|), or touching (:data:`TOUCH_TOLERANCE`) for a model whose contacts end at zero overlap
        (``dmt``, ``hertz``, or ``jkr`` without surface energy).

    Raises
    ------
    ParameterError
        ``normal`` is not a registered normal model.

    Notes
    -----
    The link distance is the largest surface gap (centre distance minus the sum of radii) at which two spheres
    still count as bonded. For LAMMPS JKR that is the pull-off separation
    |delta_c| = (3 pi^2 gamma^2 R*/(16 E*^2))^(1/3) (:func:`multiscale.contact.lammps_detach`): a pair further apart
    has no contact force and cannot regain one without a new collision.
    """
    gap = lookup("normal", normal).link_distance(material.pair_contact())
    return gap if gap > 0 else TOUCH_TOLERANCE


def sphere_centres(positions) -> np.ndarray:
    """``positions`` as a float (N, 3) array; ParameterError naming them otherwise (None, text, another shape)."""
    try:
        x = np.asarray(positions, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError("positions", type(positions).__name__, "an (N, 3) array of numbers") from None
    if x.ndim != 2 or x.shape[1] != 3:
        raise ParameterError("positions", x.shape, "an (N, 3) array")
    return x


def link_pairs(positions: np.ndarray, radii, link_distance: float = TOUCH_TOLERANCE) -> np.ndarray:
    """Index pairs of spheres whose surface gap |x_i - x_j| - r_i - r_j is at most ``link_distance``.

    Parameters
    ----------
    positions : array_like, shape (N, 3)
        Sphere centres, finite, in the caller's length unit (d = 1 in DEM).
    radii : float or array_like of shape (N,)
        Sphere radii > 0, in the unit of ``positions``.
    link_distance : float, default :data:`TOUCH_TOLERANCE`
        Largest surface gap of a link, >= 0, in the unit of ``positions``.

    Returns
    -------
    ndarray of int64, shape (M, 2)
        The linked pairs (i, j), found by a cKDTree search; empty for fewer than two spheres.

    Raises
    ------
    ParameterError
        ``positions`` is not an (N, 3) array, a position is not finite, a radius is <= 0, or ``link_distance`` < 0.
    """
    x = sphere_centres(positions)
    try:
        r = np.broadcast_to(np.asarray(radii, dtype=float), (len(x),))
    except (TypeError, ValueError):
        raise ParameterError("radii", np.shape(radii), f"a float or one radius per sphere ({len(x)},)") from None
    if np.any(r <= 0) or not np.all(np.isfinite(x)):
        raise ParameterError("radii", "non-positive radius or non-finite position", "finite positions, radii > 0")
    gap = check_real("link_distance", link_distance, 0.0, None)
    if len(x) < 2:
        return np.empty((0, 2), dtype=np.int64)
    tree = cKDTree(x)
    pairs = tree.query_pairs(2.0 * r.max() + gap, output_type="ndarray")
    if len(pairs) and not np.all(r == r[0]):
        pairs = pairs[-pair_overlaps(x, r, pairs) <= gap * (1 + 1e-12)]
    return pairs


def pair_overlaps(positions: np.ndarray, radii, pairs: np.ndarray) -> np.ndarray:
    """Overlaps r_i + r_j - |x_i - x_j| of the given pairs (minus their surface gaps), in the unit of ``positions``.

    Parameters
    ----------
    positions : array_like, shape (N, 3)
        Sphere centres (d = 1 in DEM).
    radii : float or array_like of shape (N,)
        Sphere radii, in the unit of ``positions``.
    pairs : array_like of int, shape (M, 2)
        Index pairs (e.g. from :func:`link_pairs`).

    Returns
    -------
    numpy.ndarray
        Shape (M,), positive where the spheres overlap.
    """
    x = np.asarray(positions, dtype=float)
    r = np.broadcast_to(np.asarray(radii, dtype=float), (len(x),))
    i, j = np.asarray(pairs, dtype=np.int64).reshape(-1, 2).T
    return r[i] + r[j] - np.linalg.norm(x[i] - x[j], axis=1)


@dataclass
class Fragments:
    """Fragment analysis of one configuration, as :func:`find_fragments` returns it.

    Attributes
    ----------
    labels : ndarray of int, shape (N,)
        Fragment index of each sphere; fragments are numbered largest first (0 = the largest).
    sizes : ndarray of int, shape (n_fragments,)
        Number of spheres in each fragment, in descending order (index = fragment label).
    n_links : int
        Number of links (bonded pairs) of the graph.
    link_distance : float
        Link distance used, in the caller's length unit (d = 1 in DEM).
    extra : dict
        Free-form additional information; empty by default.
    n_fragments : int
        Number of fragments (property).
    largest : int
        Size of the largest fragment, 0 without spheres (property).
    monomers : int
        Number of single-sphere fragments (property).
    shattering_degree : float
        Fraction of the spheres not in the largest fragment (property).
    """
    labels: np.ndarray
    sizes: np.ndarray
    n_links: int
    link_distance: float
    extra: dict = field(default_factory=dict)

    @property
    def n_fragments(self) -> int:
        """Number of fragments (dimensionless count)."""
        return len(self.sizes)

    @property
    def largest(self) -> int:
        """Number of spheres in the largest fragment; 0 for an empty configuration."""
        return int(self.sizes[0]) if len(self.sizes) else 0

    @property
    def monomers(self) -> int:
        """Number of fragments made of one sphere."""
        return int(np.sum(self.sizes == 1))

    @property
    def shattering_degree(self) -> float:
        """Fraction of the spheres not in the largest fragment (dimensionless, 0 for an empty configuration)."""
        n = int(self.sizes.sum())
        return (n - self.largest) / n if n else 0.0

    def to_dict(self) -> dict:
        """The analysis as a JSON-ready dict.

        Returns
        -------
        dict
            ``n_spheres``, ``n_fragments``, ``sizes`` (list, descending), ``largest``, ``monomers``,
            ``shattering_degree``, ``n_links`` and ``link_distance`` (caller's length unit, d = 1 in DEM).
        """
        return {"n_spheres": int(self.sizes.sum()), "n_fragments": self.n_fragments, "sizes": self.sizes.tolist(),
                "largest": self.largest, "monomers": self.monomers, "shattering_degree": self.shattering_degree,
                "n_links": self.n_links, "link_distance": self.link_distance}


def find_fragments(positions, radii=None, link_distance: float = TOUCH_TOLERANCE,
                   pairs: np.ndarray | None = None) -> Fragments:
    """Fragments of a sphere packing: the connected components of its link graph.

    Parameters
    ----------
    positions : ase.Atoms or array_like, shape (N, 3)
        Sphere centres, in the caller's length unit (d = 1 in DEM); or Atoms (an aggregate, an impact's final
        ``atoms``), whose positions are the centres and whose ``arrays['radius']`` the radii unless ``radii`` is
        given.
    radii : float or array_like of shape (N,), optional
        Sphere radii > 0, in the unit of ``positions`` (not used when ``pairs`` is given); required with plain
        positions unless ``pairs`` is given.
    link_distance : float, default :data:`TOUCH_TOLERANCE`
        Largest surface gap of a link, in the unit of ``positions`` (see :func:`link_pairs`); recorded in the result
        even when ``pairs`` is given.
    pairs : array_like of int, shape (M, 2), optional
        Links to use instead of the distance search (e.g. LAMMPS's contact list).

    Returns
    -------
    Fragments
        Labels renumbered so that 0 is the largest fragment (ties broken by the lowest sphere index), sizes in
        descending order.

    Raises
    ------
    ParameterError
        From :func:`link_pairs` when ``pairs`` is None and the positions, radii or link distance are invalid.
    """
    if isinstance(positions, Atoms):
        if radii is None and pairs is None and "radius" not in positions.arrays:
            raise ParameterError("radii", None, "given, or the Atoms' arrays['radius'] (d)")
        radii = positions.arrays.get("radius") if radii is None else radii
        positions = positions.positions
    elif radii is None and pairs is None:
        raise ParameterError("radii", None, "sphere radii > 0 (a float or one per sphere), or Atoms with "
                                           "arrays['radius'] as positions")
    x = sphere_centres(positions)
    n = len(x)
    if pairs is None:
        pairs = link_pairs(x, radii, link_distance)
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    if n == 0:
        return Fragments(np.empty(0, dtype=np.int64), np.empty(0, dtype=np.int64), 0, link_distance)
    graph = coo_matrix((np.ones(len(pairs), dtype=np.int8), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    _, labels = connected_components(graph, directed=False)
    sizes = np.bincount(labels)
    first = np.full(len(sizes), n)
    np.minimum.at(first, labels, np.arange(n))
    order = np.lexsort((first, -sizes))
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return Fragments(rank[labels], sizes[order], len(pairs), float(link_distance))


def size_fractions(size_sets, max_size: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Per configuration, the fraction of its fragments that have each size 1..max_size (dimensionless).

    Parameters
    ----------
    size_sets : sequence of Fragments or of integer sequences
        One item per configuration: a :class:`Fragments` (its ``sizes``) or the fragment sizes themselves (sphere
        counts).
    max_size : int, optional
        Largest size tabulated, in spheres (default: the largest present, at least 1).

    Returns
    -------
    sizes : ndarray of int, shape (K,)
        1..max_size.
    table : ndarray, shape (n_configurations, K)
        f_k = (fragments of size k) / (fragments); a configuration without fragments is a row of zeros.
    """
    sets = [np.asarray(f.sizes if isinstance(f, Fragments) else f, dtype=np.int64) for f in size_sets]
    top = max_size or max([int(s.max()) for s in sets if s.size] + [1])
    table = np.zeros((len(sets), top))
    for i, s in enumerate(sets):
        if s.size:
            c = np.bincount(s, minlength=top + 1)[1: top + 1]
            table[i] = c / s.size
    return np.arange(1, top + 1), table


def size_distribution(fragment_sets: list[Fragments], exclude_largest: bool = False, max_size: int | None = None):
    """Ensemble fraction of fragments of each size (the report's Figure 8).

    Parameters
    ----------
    fragment_sets : list of Fragments
        One analysis per configuration.
    exclude_largest : bool, default False
        Drop each configuration's largest fragment (the residue on the wall) to count only the ejected ones.
    max_size : int, optional
        Largest size tabulated, in spheres (default: the largest present, at least 1).

    Returns
    -------
    sizes : ndarray of int
        Fragment sizes k (sphere counts); sizes that no configuration has are left out.
    mean : ndarray
        Mean over the configurations of f_k (dimensionless).
    std : ndarray
        Standard deviation (ddof=1) of f_k over the configurations; NaN for a single configuration.
    n_configurations : int
        Number of configurations.

    Notes
    -----
    For every configuration, f_k = (number of fragments of size k) / (number of fragments)
    (:func:`size_fractions`); then mean and standard deviation over the configurations.
    """
    fragment_sets = check_items("fragment_sets", fragment_sets, Fragments, "a list of Fragments (find_fragments)")
    sets = [f.sizes[1:] if exclude_largest else f.sizes for f in fragment_sets]
    k, frac = size_fractions(sets, max_size)
    std = frac.std(axis=0, ddof=1) if len(frac) > 1 else np.full(len(k), np.nan)
    keep = frac.sum(axis=0) > 0
    return k[keep], frac.mean(axis=0)[keep], std[keep], len(frac)


__all__ = ["TOUCH_TOLERANCE", "Fragments", "contact_link_distance", "find_fragments", "link_pairs", "pair_overlaps",
           "size_distribution", "size_fractions", "sphere_centres"]
