"""Whether an aggregate's contacts sit at its contact law's equilibrium overlap (DEM reduced units, d = 1).

An aggregate built at zero overlap and thrown with a JKR law snaps every bond in to the zero-load overlap delta0
first, releasing stored energy before the impact; one built at delta0 starts at rest. The two give different
outcomes (a 300-sphere aggregate at v = 0.05: 14 fragments from the zero-overlap file, one bouncing piece from the
equilibrium one), so ``multiscale impact`` refuses a file whose bonded pairs are not at the law's delta0
(:func:`~multiscale.mesoscale.contact_law.bond_overlap`) unless told to throw it as it is.
"""
from __future__ import annotations

import numpy as np
from ase import Atoms

from ..errors import ParameterError
from ..laws import ContactModel
from .contact_law import bond_overlap
from .fragments import TOUCH_TOLERANCE, link_pairs, pair_overlaps
from .material import Material
from .timestep import MAX_OVERLAP_FRACTION

#: Allowed difference between the median overlap of the bonded pairs and the law's delta0: this fraction of delta0
#: plus :data:`ABSOLUTE_TOLERANCE` d (extxyz keeps positions to ~1e-8 d).
RELATIVE_TOLERANCE, ABSOLUTE_TOLERANCE = 0.05, 1e-6


def bonded_overlaps(atoms: Atoms) -> np.ndarray:
    """Overlaps r_i + r_j - |x_i - x_j| (d) of the touching or overlapping pairs (surface gap <= TOUCH_TOLERANCE).

    Parameters
    ----------
    atoms : ase.Atoms
        Spheres with ``arrays['radius']``, positions in d.

    Returns
    -------
    numpy.ndarray
        One overlap per bonded pair, d (empty for a single sphere or no contact).
    """
    x, r = atoms.positions, atoms.arrays["radius"]
    return pair_overlaps(x, r, link_pairs(x, r, TOUCH_TOLERANCE))


def check_overlaps(atoms: Atoms, name: str = "atoms") -> None:
    """Refuse spheres that overlap a neighbour by more than :data:`~.timestep.MAX_OVERLAP_FRACTION` of the smaller
    radius: no contact law of the toolkit holds there (the step rule refuses impacts that would get so far), so a
    throw of them would report the explosion of the overlap as an outcome. Positions and radii in d.

    Raises
    ------
    ParameterError
        Naming ``name``, the worst pair and its overlap.
    """
    x, r = atoms.positions, atoms.arrays["radius"]
    pairs = link_pairs(x, r, TOUCH_TOLERANCE)
    if len(pairs) == 0:
        return
    ratio = pair_overlaps(x, r, pairs) / np.minimum(r[pairs[:, 0]], r[pairs[:, 1]])
    k = int(np.argmax(ratio))
    if ratio[k] > MAX_OVERLAP_FRACTION:
        i, j = (int(v) for v in pairs[k])
        raise ParameterError(name, f"spheres {i} and {j} overlapping by {ratio[k]:.3g} of the smaller radius",
                             f"spheres overlapping by at most {MAX_OVERLAP_FRACTION:g} radius (no contact law holds "
                             f"past it)")


def check_equilibrium(atoms: Atoms, material: Material, law: ContactModel, name: str = "aggregate") -> float:
    """Refuse an aggregate whose bonded pairs are not at the law's equilibrium overlap; return that overlap (d).

    Parameters
    ----------
    atoms : ase.Atoms
        The aggregate (positions d, ``arrays['radius']``).
    material, law : Material, ContactModel
        The spheres and their contact law (DEM reduced units).
    name : str
        The parameter named in the error (e.g. ``--aggregate``).

    Returns
    -------
    float
        delta0 of the law, d.

    Raises
    ------
    ParameterError
        If the median overlap of the bonded pairs differs from delta0 by more than RELATIVE_TOLERANCE x delta0 +
        ABSOLUTE_TOLERANCE, naming both overlaps.
    """
    delta0 = bond_overlap(material, law)
    overlaps = bonded_overlaps(atoms)
    if overlaps.size == 0:
        return delta0
    median = float(np.median(overlaps))
    if abs(median - delta0) > RELATIVE_TOLERANCE * delta0 + ABSOLUTE_TOLERANCE:
        raise ParameterError(name, f"bonded pairs at a median overlap of {median:.4g} d",
                             f"an aggregate at the contact law's equilibrium overlap {delta0:.4g} d (JKR zero-load "
                             f"overlap; 0 for hertz/dmt): build it with `multiscale aggregate --equilibrium` and the "
                             f"same --params, or pass --any-overlap to throw it as it is (its bonds then snap to "
                             f"{delta0:.4g} d before the impact)")
    return delta0


__all__ = ["RELATIVE_TOLERANCE", "ABSOLUTE_TOLERANCE", "bonded_overlaps", "check_overlaps", "check_equilibrium"]
