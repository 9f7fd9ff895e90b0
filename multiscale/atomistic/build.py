"""Builders of Lennard-Jones fcc nanoparticles as :class:`ase.Atoms` (lengths in sigma, masses in m = 1 amu).

A particle is a sphere cut from an fcc lattice centred on a lattice site, cube axes along x, y, z, so the atomic planes
normal to the collision axis z are (100) planes and the particle's extreme z layers are (100) facets.
"""
from __future__ import annotations

import functools

import numpy as np
from ase import Atoms

from ..errors import check_real
from .lattice import INTRA_CUTOFF, fcc_lattice_constant

#: Element symbols used for the two particles (LAMMPS types 1 and 2). Only the symbol is borrowed: masses are set to
#: 1 (LJ m = 1 amu) and the interaction is LJ; the symbols let ASE, OVITO and MDAnalysis tell the particles apart.
PARTICLE_SYMBOLS = ("Ar", "Kr")
#: Inter-particle cutoff of the purely repulsive (WCA) interaction, sigma.
WCA_CUTOFF = 2.0 ** (1.0 / 6.0)
#: Particle radii accepted, sigma (the report's range is 6.5-29.4; below 2 there is hardly a facet).
MIN_RADIUS, MAX_RADIUS = 2.0, 60.0
#: Default radius of sweeps and scenes, sigma: the report's smallest particle (1,253 atoms).
DEFAULT_RADIUS = 6.5
#: Vacuum around the pair in its (non-periodic) cell, sigma: LAMMPS shrink-wraps the box anyway.
DEFAULT_VACUUM = 5.0
#: Default facet-to-facet gap: just outside the inter-particle cutoff (sigma).
DEFAULT_GAP = WCA_CUTOFF + 0.25


@functools.lru_cache(maxsize=16)
def _sphere_sites(radius: float, a: float) -> np.ndarray:
    """Positions (sigma) of the fcc sites (lattice constant ``a``) within ``radius`` of a site at the origin, in
    ASE's order; kept per (radius, a) and process, read-only (a pair builds two spheres, a sweep many pairs)."""
    from ase.build import bulk  # here, not at the top: ase.build (scipy.sparse.csgraph) costs ~0.35 s of an MPI
    # rank's start-up, and ranks get their pair built (issue 29)
    n = int(np.ceil(radius / a)) + 1
    crystal = bulk("X", "fcc", a=a, cubic=True).repeat((2 * n, 2 * n, 2 * n))
    crystal.translate(-n * a * np.ones(3))
    sites = crystal.positions[np.linalg.norm(crystal.positions, axis=1) <= radius + 1e-9]
    sites.flags.writeable = False
    return sites


def lj_sphere(radius: float, lattice_constant: float | None = None, symbol: str = PARTICLE_SYMBOLS[0]) -> Atoms:
    """fcc sphere of all lattice sites within a radius of a lattice site at the origin.

    Parameters
    ----------
    radius : float
        Particle radius, in [:data:`MIN_RADIUS`, :data:`MAX_RADIUS`]; sigma. R = 6.5 gives 1,253 atoms.
    lattice_constant : float or None, optional
        fcc lattice constant, in [1, 3]; sigma. Defaults to :func:`fcc_lattice_constant` for the 2.5 sigma cutoff.
    symbol : str, optional
        Element symbol given to every atom (a label only, see :data:`PARTICLE_SYMBOLS`).

    Returns
    -------
    ase.Atoms
        The sphere, centred on the origin, cube axes along x, y, z, masses 1 (m), no cell, non-periodic; ``info``
        holds ``radius_sigma``, ``lattice_constant_sigma`` and ``facet``. Positions in sigma.

    Raises
    ------
    multiscale.errors.ParameterError
        If ``radius`` or ``lattice_constant`` is out of range.
    """
    radius = check_real("radius", radius, MIN_RADIUS, MAX_RADIUS)
    a = fcc_lattice_constant(INTRA_CUTOFF) if lattice_constant is None else check_real(
        "lattice_constant", lattice_constant, 1.0, 3.0)
    sphere = Atoms([symbol] * len(sites := _sphere_sites(radius, a)), positions=sites)
    sphere.set_masses(np.ones(len(sphere)))
    sphere.pbc = False
    sphere.info.update(radius_sigma=radius, lattice_constant_sigma=a, facet="(100) normal to z")
    return sphere


def colliding_pair(radius: float, gap: float = DEFAULT_GAP, lattice_constant: float | None = None,
                   vacuum: float = DEFAULT_VACUUM) -> Atoms:
    """Two identical :func:`lj_sphere` particles stacked along z with (100) facets facing, a gap apart.

    Parameters
    ----------
    radius : float
        Radius of each particle, in [:data:`MIN_RADIUS`, :data:`MAX_RADIUS`]; sigma.
    gap : float, optional
        Distance between the facing facet planes, in (2^(1/6), 50]; sigma. It must exceed the inter-particle cutoff
        :data:`WCA_CUTOFF` = 2^(1/6) sigma so the particles start without interacting.
    lattice_constant : float or None, optional
        fcc lattice constant; sigma. Defaults as in :func:`lj_sphere`.
    vacuum : float, optional
        Empty space around the atoms in the cell, in [0, 1000]; sigma.

    Returns
    -------
    ase.Atoms
        The pair, positions in sigma, masses 1 (m). Particle 0 (below, symbol Ar, LAMMPS type 1) and particle 1
        (above, Kr, type 2) are labelled in ``atoms.arrays['particle']``; ``info`` holds ``radius_sigma``,
        ``lattice_constant_sigma``, ``gap_sigma``, ``collision_axis`` and ``n_per_particle``. The cell is a box with
        ``vacuum`` sigma around the atoms (non-periodic); LAMMPS shrink-wraps it.

    Raises
    ------
    multiscale.errors.ParameterError
        If a parameter is out of range.

    Notes
    -----
    The upper particle is shifted by a/2 along x so its facet atoms face the hollows of the lower facet (the fcc
    stacking registry; an atop registry is laterally unstable).
    """
    gap = check_real("gap", gap, WCA_CUTOFF, 50.0, lo_open=True)
    vacuum = check_real("vacuum", vacuum, 0.0, 1000.0)
    lower = lj_sphere(radius, lattice_constant, PARTICLE_SYMBOLS[0])
    upper = lj_sphere(radius, lattice_constant, PARTICLE_SYMBOLS[1])
    z_top = lower.positions[:, 2].max()
    # Shift the upper particle by half a lattice constant along x: its bottom facet atoms then sit over the hollows
    # of the lower facet (the fcc stacking), a laterally stable registry. Atop registry (no shift) is unstable and
    # turns part of a head-on impact into sliding.
    a = lower.info["lattice_constant_sigma"]
    upper.translate([0.5 * a, 0.0, z_top - upper.positions[:, 2].min() + gap])
    pair = lower + upper
    pair.set_array("particle", np.repeat([0, 1], [len(lower), len(upper)]).astype(int))
    pair.center(vacuum=vacuum)
    pair.pbc = False
    pair.info.update(radius_sigma=lower.info["radius_sigma"],
                     lattice_constant_sigma=lower.info["lattice_constant_sigma"],
                     gap_sigma=gap, collision_axis="z", n_per_particle=len(lower))
    return pair


__all__ = ["DEFAULT_VACUUM", "PARTICLE_SYMBOLS", "WCA_CUTOFF", "MIN_RADIUS", "MAX_RADIUS", "DEFAULT_RADIUS",
           "DEFAULT_GAP", "lj_sphere", "colliding_pair"]
