"""Zero-temperature fcc lattice constant and cohesive energy of a truncated (and shifted) Lennard-Jones solid.

LJ units throughout: lengths in sigma, energies in epsilon.
"""
from __future__ import annotations

import functools

import numpy as np
from scipy.optimize import minimize_scalar

from ..errors import check_real

#: The report's cutoff of the LJ interaction within a particle, sigma (section 2.4).
INTRA_CUTOFF = 2.5

#: Conventional fcc cell: four basis sites in units of the lattice constant.
_FCC_BASIS = np.array([[0.0, 0.0, 0.0], [0.5, 0.5, 0.0], [0.5, 0.0, 0.5], [0.0, 0.5, 0.5]])


def lj_pair_energy(r, cutoff: float, shifted: bool = True):
    """Lennard-Jones pair energy, zero beyond the cutoff and shifted to 0 there if asked.

    Parameters
    ----------
    r : float or array_like
        Pair distance(s), > 0; sigma.
    cutoff : float
        Truncation distance; sigma.
    shifted : bool, optional
        Subtract the energy at the cutoff, so that the energy is continuous there (LAMMPS ``pair_modify shift yes``).

    Returns
    -------
    float or numpy.ndarray
        Pair energy, same shape as ``r``; epsilon.

    Notes
    -----
    V(r) = 4 (r^-12 - r^-6) for r < cutoff, 0 beyond (LJ units, epsilon = sigma = 1).
    """
    r = np.asarray(r, dtype=float)
    shift = 4.0 * (cutoff ** -12 - cutoff ** -6) if shifted else 0.0
    return np.where(r < cutoff, 4.0 * (r ** -12 - r ** -6) - shift, 0.0)


def fcc_cohesive_energy(lattice_constant: float, cutoff: float = INTRA_CUTOFF, shifted: bool = True) -> float:
    """Energy per atom of a perfect fcc LJ crystal: half the lattice sum of :func:`lj_pair_energy`.

    Parameters
    ----------
    lattice_constant : float
        Cubic fcc lattice constant a, > 0; sigma.
    cutoff : float, optional
        Truncation distance of the pair potential; sigma.
    shifted : bool, optional
        Use the shifted potential (see :func:`lj_pair_energy`).

    Returns
    -------
    float
        Cohesive energy per atom (negative); epsilon.
    """
    a = lattice_constant
    n = int(np.ceil(cutoff / a)) + 1
    cells = np.arange(-n, n + 1)
    grid = np.stack(np.meshgrid(cells, cells, cells, indexing="ij"), -1).reshape(-1, 1, 3)
    sites = ((grid + _FCC_BASIS[None]) * a).reshape(-1, 3)
    r = np.linalg.norm(sites, axis=1)
    r = r[(r > 1e-12) & (r < cutoff)]
    return 0.5 * float(lj_pair_energy(r, cutoff, shifted).sum())


@functools.cache
def fcc_lattice_constant(cutoff: float = INTRA_CUTOFF) -> float:
    """Zero-temperature, zero-pressure fcc lattice constant of LJ truncated at a cutoff (cached).

    Parameters
    ----------
    cutoff : float, optional
        Truncation distance of the pair potential, in [1.5, 20]; sigma.

    Returns
    -------
    float
        Lattice constant a of the conventional cubic cell; sigma.

    Raises
    ------
    multiscale.errors.ParameterError
        If ``cutoff`` is out of range.

    Notes
    -----
    Minimises the unshifted :func:`fcc_cohesive_energy` with scipy's bounded Brent method (the shift adds a
    constant per pair inside the cutoff, which would step whenever a neighbour shell crosses the cutoff as the
    lattice constant changes; the forces, and so the zero-pressure point, do not see it). Values: 1.549603 sigma for
    cutoff 2.5 (cohesive energy -7.4633 epsilon/atom shifted); 1.54182 sigma at cutoff 12, approaching the
    untruncated 1.5417 sigma (nearest-neighbour distance 1.0902 sigma; Kittel, *Introduction to Solid State
    Physics*, ch. 3, rounds it to 1.09 sigma).
    """
    cutoff = check_real("cutoff", cutoff, 1.5, 20.0)
    res = minimize_scalar(lambda a: fcc_cohesive_energy(a, cutoff, False), bounds=(1.45, 1.65), method="bounded",
                          options={"xatol": 1e-10})
    return float(res.x)


__all__ = ["INTRA_CUTOFF", "lj_pair_energy", "fcc_cohesive_energy", "fcc_lattice_constant"]
