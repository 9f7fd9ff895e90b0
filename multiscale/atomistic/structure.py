"""What a collision did to the particles' structure (LJ units: lengths in sigma): the fraction of atoms that are no
longer fcc (LAMMPS ``compute cna/atom``, the common-neighbour analysis of Honeycutt & Andersen, J. Phys. Chem. 91
(1987) 4950, with the fcc cutoff of Faken & Jonsson, Comput. Mater. Sci. 2 (1994) 279: halfway between the first
and second neighbour shells, 0.854 a), and the radius of the contact neck at maximum compression.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from ..lammps import Engine
from .build import WCA_CUTOFF
from .lattice import INTRA_CUTOFF, fcc_lattice_constant

#: CNA cutoff for fcc as a fraction of the lattice constant: (1 + sqrt(2)) / (2 sqrt(2)), between the shells.
CNA_FRACTION = (1.0 + 2.0 ** 0.5) / (2.0 * 2.0 ** 0.5)
#: LAMMPS cna/atom label of an fcc atom.
FCC = 1


def define_cna(eng: Engine, compute_id: str = "cna") -> None:
    """Define the CNA compute on ``eng`` (metal units with sigma = 1 Angstrom: the cutoff in sigma)."""
    eng.command(f"compute {compute_id} all cna/atom {CNA_FRACTION * fcc_lattice_constant(INTRA_CUTOFF):.10g}")


def non_fcc_fraction(eng: Engine, compute_id: str = "cna") -> float:
    """Fraction of all atoms whose CNA label is not fcc now (dimensionless; surface atoms count as non-fcc, so
    compare with the value before the collision). :func:`define_cna` first."""
    labels = eng.gather_compute(compute_id)
    return float(np.mean(labels != FCC))


class NeckProbe:
    """Keeps the positions at the check of closest approach of the two centres of mass, and measures the contact
    neck there.

    Call it at every check with the engine and whether the particles touch; :meth:`radius` gives the neck radius:
    the largest distance from the line through both centres of mass of an atom of the lower particle that has an
    atom of the upper one within the inter-particle cutoff 2^(1/6) sigma (sigma), 0 if they never touched.
    The snapshot is the closest check, so the radius is that within ``check_every`` steps of maximum compression.
    """

    def __init__(self, particle: np.ndarray):
        self.lower = np.asarray(particle) == 0
        self.best: np.ndarray | None = None
        self.separation = np.inf

    def __call__(self, eng: Engine, touching: bool) -> None:
        if not touching:
            return
        x = eng.gather("x")
        sep = float(np.linalg.norm(x[~self.lower].mean(axis=0) - x[self.lower].mean(axis=0)))
        if sep < self.separation:
            self.separation, self.best = sep, x

    def radius(self) -> float:
        """The neck radius at the closest check, sigma (class docstring)."""
        return 0.0 if self.best is None else neck_radius(self.best, self.lower)


def neck_radius(positions: np.ndarray, lower: np.ndarray) -> float:
    """Contact neck radius of a particle pair, sigma: the largest distance from the line through both centres of
    mass of an atom of the lower particle that has an atom of the upper one within the inter-particle cutoff
    2^(1/6) sigma; 0 when no pair is that close.

    Parameters
    ----------
    positions : numpy.ndarray
        (N, 3) positions, sigma.
    lower : numpy.ndarray
        (N,) bool, True for the atoms of the lower particle (particle 0).

    Returns
    -------
    float
    """
    positions, lower = np.asarray(positions, dtype=float), np.asarray(lower, dtype=bool)
    low, up = positions[lower], positions[~lower]
    dist, _ = cKDTree(up).query(low, distance_upper_bound=WCA_CUTOFF)
    contact = low[np.isfinite(dist)]
    if contact.size == 0:
        return 0.0
    c0, c1 = low.mean(axis=0), up.mean(axis=0)
    axis = (c1 - c0) / np.linalg.norm(c1 - c0)
    rel = contact - c0
    lateral = rel - np.outer(rel @ axis, axis)
    return float(np.linalg.norm(lateral, axis=1).max())


__all__ = ["CNA_FRACTION", "FCC", "define_cna", "non_fcc_fraction", "NeckProbe", "neck_radius"]
