"""Elastic constants of the particles' fcc crystal on the same potential, through ASE and LAMMPS, and the isotropic
(Hill) modulus a continuum contact of two such spheres would have. LJ units: stresses and moduli in epsilon/sigma^3.

The particles' loading-curve fit (:mod:`multiscale.atomistic.loading`) sees the faceted geometry as well as the
material; this is the material alone, the other of the two moduli the bridge states (issue 25).
"""
from __future__ import annotations

import functools

import numpy as np
from ase.build import bulk

from ..errors import check_real
from .build import PARTICLE_SYMBOLS
from .lattice import INTRA_CUTOFF, fcc_lattice_constant
from .potential import lj_calculator

#: Strain of the central differences, dimensionless: LJ is harmonic to ~1e-8 relative there, and no neighbour
#: shell of the 2.5 sigma cut (the nearest at 2.450 sigma) crosses the cutoff.
STRAIN = 1e-4
#: Conventional cubic cells along each axis of the periodic crystal (4 atoms each): 3 x 1.55 sigma spans the cutoff.
CELLS = 3


def _stress(atoms, strain: np.ndarray) -> np.ndarray:
    """ASE's Voigt stress (xx, yy, zz, yz, xz, xy; epsilon/sigma^3) of ``atoms`` deformed by the symmetric
    ``strain`` (positions moved with the cell)."""
    strained = atoms.copy()
    strained.set_cell(atoms.cell @ (np.eye(3) + strain), scale_atoms=True)
    strained.calc = lj_calculator(strained)
    try:
        return strained.get_stress()
    finally:
        strained.calc.clean()


def elastic_constants(cutoff: float = INTRA_CUTOFF, strain: float = STRAIN) -> dict:
    """Cubic elastic constants C11, C12, C44 of the zero-pressure fcc LJ crystal at T = 0, and its Hill moduli.

    Parameters
    ----------
    cutoff : float, optional
        Cutoff of the (shifted) LJ interaction, in [1.5, 3]; sigma. The default is the particles' own 2.5 sigma.
    strain : float, optional
        Central-difference strain, in [1e-6, 1e-2]; dimensionless.

    Returns
    -------
    dict
        ``C11``, ``C12``, ``C44``, ``bulk_modulus``, ``shear_modulus`` (Hill), ``youngs_modulus`` (epsilon/sigma^3),
        ``poisson`` (dimensionless), ``effective_modulus`` E* = E / (2 (1 - nu^2)) of two identical spheres
        (epsilon/sigma^3), ``lattice_constant`` (sigma), ``cutoff``, ``strain``, ``method``, ``units`` ("lj").

    Notes
    -----
    C_ij = d sigma_i / d epsilon_j by central differences of LAMMPS's stress (ASE ``LAMMPSlib.get_stress``) on a
    periodic 3 x 3 x 3 cubic crystal at :func:`~multiscale.atomistic.lattice.fcc_lattice_constant`; C44 from the
    engineering shear strain gamma_yz = 2 epsilon_yz. Hill averages (Hill, Proc. Phys. Soc. A 65 (1952) 349):
    K = (C11 + 2 C12)/3, G_V = (C11 - C12 + 3 C44)/5, G_R = 5 (C11 - C12) C44 / (4 C44 + 3 (C11 - C12)),
    G = (G_V + G_R)/2, E = 9 K G / (3 K + G), nu = (3 K - 2 G) / (2 (3 K + G)); E* of two identical spheres
    (Johnson, *Contact Mechanics*, 1985, eq. 4.22).
    """
    return dict(_elastic_constants(check_real("cutoff", cutoff, 1.5, 3.0), check_real("strain", strain, 1e-6, 1e-2)))


@functools.cache
def _elastic_constants(cutoff: float, strain: float) -> dict:
    """:func:`elastic_constants` for checked values, computed once per (cutoff, strain) in a process."""
    a = fcc_lattice_constant(cutoff)
    crystal = bulk(PARTICLE_SYMBOLS[0], "fcc", a=a, cubic=True).repeat((CELLS,) * 3)
    crystal.set_masses(np.ones(len(crystal)))

    def slope(i: int, j: int) -> np.ndarray:
        e = np.zeros((3, 3))
        e[i, j] = e[j, i] = strain / (1.0 if i == j else 2.0)  # gamma = 2 epsilon off the diagonal
        return (_stress(crystal, e) - _stress(crystal, -e)) / (2.0 * strain)

    uniaxial, shear = slope(0, 0), slope(1, 2)
    c11, c12, c44 = float(uniaxial[0]), float(0.5 * (uniaxial[1] + uniaxial[2])), float(shear[3])
    k = (c11 + 2.0 * c12) / 3.0
    g = 0.5 * ((c11 - c12 + 3.0 * c44) / 5.0 + 5.0 * (c11 - c12) * c44 / (4.0 * c44 + 3.0 * (c11 - c12)))
    e = 9.0 * k * g / (3.0 * k + g)
    nu = (3.0 * k - 2.0 * g) / (2.0 * (3.0 * k + g))
    return {"C11": c11, "C12": c12, "C44": c44, "bulk_modulus": k, "shear_modulus": g, "youngs_modulus": e,
            "poisson": nu, "effective_modulus": e / (2.0 * (1.0 - nu ** 2)), "lattice_constant": a,
            "cutoff": cutoff, "strain": strain, "units": "lj",
            "method": "cubic elastic constants of the fcc crystal (LAMMPS stress, central differences), Hill "
                      "average, E* = E / (2 (1 - nu^2))"}


__all__ = ["STRAIN", "CELLS", "elastic_constants"]
