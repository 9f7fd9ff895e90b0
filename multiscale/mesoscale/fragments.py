"""Fragments of a sphere packing: spheres linked when their surfaces are within a link distance, fragments are the
connected components (scipy.sparse.csgraph). Lengths in the caller's units (DEM reduced: d = 1).

The link distance is the largest surface gap (centre distance minus the sum of radii) at which two spheres still
count as bonded. For LAMMPS JKR that is the pull-off separation |delta_c| = (3 pi^2 gamma^2 R*/(16 E*^2))^(1/3)
(:func:`multiscale.contact.lammps_detach`): a pair further apart has no contact force and cannot regain one without a
new collision. For non-adhesive contacts it is 0 (touching or overlapping).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from ..errors import ParameterError, check_real


#: Default link distance: touching, within the precision of an extxyz file (ASE writes positions with 8 decimals,
#: so a contact read back can open by ~2e-8 d); reduced lengths, d = 1.
TOUCH_TOLERANCE = 1e-6


def contact_link_distance(material, normal: str = "jkr") -> float:
    """Link distance (reduced length) implied by a LAMMPS contact law between two spheres of ``material``
    (:class:`multiscale.mesoscale.material.Material`): the JKR pull-off separation |delta_c| for ``jkr``, touching
    (:data:`TOUCH_TOLERANCE`) for ``dmt`` and ``hertz``, whose contacts end at zero overlap."""
    from ..contact import lammps_detach
    if normal not in ("jkr", "dmt", "hertz"):
        raise ParameterError("normal", normal, "one of jkr, dmt, hertz")
    if normal == "jkr" and material.surface_energy > 0:
        return -lammps_detach(material.pair_contact()).overlap
    return TOUCH_TOLERANCE


def link_pairs(positions: np.ndarray, radii, link_distance: float = TOUCH_TOLERANCE) -> np.ndarray:
    """(M, 2) index pairs whose surface gap |x_i - x_j| - r_i - r_j is <= ``link_distance`` (cKDTree search)."""
    x = np.asarray(positions, dtype=float)
    if x.ndim != 2 or x.shape[1] != 3:
        raise ParameterError("positions", x.shape, "an (N, 3) array")
    r = np.broadcast_to(np.asarray(radii, dtype=float), (len(x),))
    if np.any(r <= 0) or not np.all(np.isfinite(x)):
        raise ParameterError("radii", "non-positive radius or non-finite position", "finite positions, radii > 0")
    gap = check_real("link_distance", link_distance, 0.0, None)
    if len(x) < 2:
        return np.empty((0, 2), dtype=np.int64)
    tree = cKDTree(x)
    pairs = tree.query_pairs(2.0 * r.max() + gap, output_type="ndarray")
    if len(pairs) and not np.all(r == r[0]):
        d = np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1)
        pairs = pairs[d - r[pairs[:, 0]] - r[pairs[:, 1]] <= gap * (1 + 1e-12)]
    return pairs


@dataclass
class Fragments:
    """Fragment analysis of one configuration: per-sphere ``labels`` (fragment index, largest first), ``sizes``
    (descending), and the derived counts."""
    labels: np.ndarray
    sizes: np.ndarray
    n_links: int
    link_distance: float
    extra: dict = field(default_factory=dict)

    @property
    def n_fragments(self) -> int:
        return len(self.sizes)

    @property
    def largest(self) -> int:
        return int(self.sizes[0]) if len(self.sizes) else 0

    @property
    def monomers(self) -> int:
        return int(np.sum(self.sizes == 1))

    @property
    def shattering_degree(self) -> float:
        """Fraction of the spheres not in the largest fragment."""
        n = int(self.sizes.sum())
        return (n - self.largest) / n if n else 0.0

    def summary(self) -> dict:
        return {"n_spheres": int(self.sizes.sum()), "n_fragments": self.n_fragments, "sizes": self.sizes.tolist(),
                "largest": self.largest, "monomers": self.monomers, "shattering_degree": self.shattering_degree,
                "n_links": self.n_links, "link_distance": self.link_distance}


def find_fragments(positions, radii, link_distance: float = TOUCH_TOLERANCE,
                   pairs: np.ndarray | None = None) -> Fragments:
    """Connected components of the link graph. ``pairs`` (e.g. LAMMPS's contact list) replaces the distance
    search when given. Fragment labels are renumbered so that 0 is the largest (ties by lowest sphere index)."""
    x = np.asarray(positions, dtype=float)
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


def size_distribution(fragment_sets: list[Fragments], exclude_largest: bool = False, max_size: int | None = None):
    """Ensemble fraction of fragments of each size (the report's Figure 8): for every configuration the fraction
    f_k = (number of fragments of size k) / (number of fragments), then mean and standard deviation (ddof=1) over the
    configurations. ``exclude_largest`` drops each configuration's largest fragment (the residue on the wall) to
    count only the ejected ones. Returns (sizes, mean, std, n_configurations)."""
    counts = []
    for f in fragment_sets:
        s = f.sizes[1:] if exclude_largest else f.sizes
        counts.append(np.bincount(s) if len(s) else np.zeros(2, dtype=int))
    top = max_size or max(len(c) for c in counts) - 1
    table = np.zeros((len(counts), top + 1))
    for i, c in enumerate(counts):
        c = c[: top + 1]
        total = c.sum()
        table[i, : len(c)] = c / total if total else 0.0
    k = np.arange(1, top + 1)
    frac = table[:, 1:]
    std = frac.std(axis=0, ddof=1) if len(frac) > 1 else np.full(len(k), np.nan)
    keep = frac.sum(axis=0) > 0
    return k[keep], frac.mean(axis=0)[keep], std[keep], len(frac)
