"""Registry of a colliding pair: how far the two particles have moved and turned from the pair as built (LJ units:
lengths in sigma, angles in degrees). The facets face each other along z only while the particles hold their
registry, so the collision records it at the start of NVE.
"""
from __future__ import annotations

import numpy as np
from ase import Atoms
from scipy.spatial.transform import Rotation


def registry(built: Atoms, state: Atoms) -> dict:
    """Lateral offset, gap change and tilt of a pair ``state`` against the pair ``built``.

    Parameters
    ----------
    built : ase.Atoms
        The pair as built (:func:`~multiscale.atomistic.build.colliding_pair`), positions in sigma, with
        ``arrays['particle']`` (0: lower, 1: upper).
    state : ase.Atoms
        The same atoms later (e.g. after the thermostat), positions in sigma, same order.

    Returns
    -------
    dict
        ``offset`` (sigma): the change of the lateral (x, y) separation of the two centres of mass, the facet
        misalignment seen along the collision axis; ``gap_change`` (sigma): the change of their z separation;
        ``com_shift`` (sigma): each particle's centre-of-mass displacement, [lower, upper]; ``tilt`` (degrees):
        each particle's rigid rotation, the angle of the least-squares (Kabsch) rotation of its centred positions
        (scipy ``Rotation.align_vectors``), [lower, upper].
    """
    part = built.arrays["particle"]
    coms, shifts, tilts = [], [], []
    for k in (0, 1):
        ref, cur = built.positions[part == k], state.positions[part == k]
        c_ref, c_cur = ref.mean(axis=0), cur.mean(axis=0)
        rot, _ = Rotation.align_vectors(cur - c_cur, ref - c_ref)
        coms.append((c_ref, c_cur))
        shifts.append(float(np.linalg.norm(c_cur - c_ref)))
        tilts.append(float(np.degrees(rot.magnitude())))
    sep_ref, sep_cur = coms[1][0] - coms[0][0], coms[1][1] - coms[0][1]
    return {"offset": float(np.hypot(*(sep_cur[:2] - sep_ref[:2]))), "gap_change": float(sep_cur[2] - sep_ref[2]),
            "com_shift": shifts, "tilt": tilts}


__all__ = ["registry"]
