"""Lennard-Jones interactions of the two-particle system and the ASE ``LAMMPSlib`` calculator that carries them.

Intra-particle pairs (types 1-1 and 2-2) use LJ cut at 2.5 sigma, inter-particle pairs (1-2) LJ cut at 2^(1/6) sigma,
which with ``pair_modify shift yes`` is exactly the purely repulsive WCA potential (Weeks, Chandler & Andersen,
J. Chem. Phys. 54, 5237 (1971), eq. 7): V(r) = 4 (r^-12 - r^-6) + 1 for r < 2^(1/6), 0 beyond (epsilon, sigma).
LJ units are mapped onto LAMMPS ``metal`` as described in :mod:`multiscale.units`.
"""
from __future__ import annotations

from itertools import groupby

from ase import Atoms
from ase.calculators.lammpslib import LAMMPSlib

from ..errors import ParameterError, check_real
from ..lammps import new_instance
from .build import PARTICLE_SYMBOLS, WCA_CUTOFF
from .lattice import INTRA_CUTOFF

#: Cutoff of the LJ interaction within each particle (types 1-1 and 2-2), sigma.

#: Seed of ``create_atoms ... random``: the random positions are overwritten by the Atoms' own right after, so it
#: only has to be a valid LAMMPS seed.
CREATE_ATOMS_SEED = 12345

#: Neighbour skin in sigma. LAMMPS's metal default (2 A = 2 sigma) makes LJ runs 3-5x slower (DESIGN.md).
DEFAULT_SKIN = 0.3


def pair_commands(intra_cutoff: float = INTRA_CUTOFF, inter_cutoff: float = WCA_CUTOFF,
                  skin: float = DEFAULT_SKIN) -> list[str]:
    """LAMMPS commands for LJ within each particle and between them (epsilon = sigma = 1).

    Parameters
    ----------
    intra_cutoff : float, optional
        Cutoff of the 1-1 and 2-2 pairs, in [1, 10]; sigma.
    inter_cutoff : float, optional
        Cutoff of the 1-2 pairs, in [0.5, 10]; sigma. The default 2^(1/6) with the shift makes them WCA.
    skin : float, optional
        Neighbour-list skin, in [0.05, 2]; sigma.

    Returns
    -------
    list of str
        ``pair_style lj/cut``, three ``pair_coeff``, ``pair_modify shift yes`` and ``neighbor`` commands, with
        lengths written in sigma = Angstrom and energies in epsilon = eV (``units metal``, see :mod:`multiscale.units`).

    Raises
    ------
    multiscale.errors.ParameterError
        If a parameter is out of range.
    """
    intra = check_real("intra_cutoff", intra_cutoff, 1.0, 10.0)
    inter = check_real("inter_cutoff", inter_cutoff, 0.5, 10.0)
    skin = check_real("skin", skin, 0.05, 2.0)
    return [f"pair_style lj/cut {max(intra, inter):.17g}",
            f"pair_coeff 1 1 1.0 1.0 {intra:.17g}",
            f"pair_coeff 2 2 1.0 1.0 {intra:.17g}",
            f"pair_coeff 1 2 1.0 1.0 {inter:.17g}",
            "pair_modify shift yes",
            f"neighbor {skin:.17g} bin"]


def _create_atoms_commands(atoms: Atoms, types: dict[str, int]) -> list[str]:
    """``create_atoms`` commands making the atoms type block by type block (positions are scattered afterwards).

    ASE's LAMMPSlib would otherwise issue one ``set atom i type t`` command per atom, each a loop over all atoms:
    O(N^2), hours for the 2 x 114,000 atoms of R = 29.4 sigma. Atom IDs follow creation order, so the Atoms must be
    ordered in contiguous blocks of symbols (as :func:`colliding_pair` makes them).
    """
    blocks = [(sym, len(list(grp))) for sym, grp in groupby(atoms.get_chemical_symbols())]
    if len({sym for sym, _ in blocks}) != len(blocks) or any(sym not in types for sym, _ in blocks):
        raise ParameterError("atoms", atoms.get_chemical_formula(),
                             f"ordered in contiguous blocks of the symbols {sorted(types)}")
    return [f"create_atoms {types[sym]} random {n} {CREATE_ATOMS_SEED} NULL" for sym, n in blocks]


def lj_calculator(atoms: Atoms, log_file: str | None = None, **pair_kwargs) -> LAMMPSlib:
    """An ASE ``LAMMPSlib`` calculator for the atoms of the LJ particle pair (types Ar -> 1, Kr -> 2; masses 1).

    Parameters
    ----------
    atoms : ase.Atoms
        The particle pair (positions in sigma), ordered in contiguous blocks of the symbols Ar and Kr, as
        :func:`multiscale.atomistic.build.colliding_pair` makes them.
    log_file : str or None, optional
        LAMMPS log file; None for no log.
    **pair_kwargs
        ``intra_cutoff``, ``inter_cutoff`` and ``skin`` (sigma), passed to :func:`pair_commands`.

    Returns
    -------
    ase.calculators.lammpslib.LAMMPSlib
        The calculator, in LAMMPS ``units metal`` with the LJ mapping of :mod:`multiscale.units` (eV, Angstrom,
        amu are epsilon, sigma, m), kept alive between calls.

    Raises
    ------
    multiscale.errors.ParameterError
        If the atoms are not in contiguous symbol blocks, a pair parameter is out of range or ``log_file`` is not a
        safe LAMMPS word.
    multiscale.errors.LammpsError
        If LAMMPS cannot be imported or started.

    Notes
    -----
    The LAMMPS instance is created by :func:`multiscale.lammps.new_instance` (MPICH preload, error handling) and given
    to the calculator; the box is non-periodic, shrink-wrapped but never smaller than the Atoms cell
    (``boundary m m m``) unless the Atoms are periodic.
    """
    types = {PARTICLE_SYMBOLS[0]: 1, PARTICLE_SYMBOLS[1]: 2}
    boundary = "p p p" if all(atoms.pbc) else "m m m"
    calc = LAMMPSlib(
        lmpcmds=_create_atoms_commands(atoms, types) + pair_commands(**pair_kwargs),
        atom_types=types,
        atom_type_masses={PARTICLE_SYMBOLS[0]: 1.0, PARTICLE_SYMBOLS[1]: 1.0},
        lammps_header=["units metal", "atom_style atomic", "atom_modify map array sort 0 0", f"boundary {boundary}"],
        boundary=False, create_atoms=False, keep_alive=True)
    calc.lmp = new_instance(log_file)
    return calc


__all__ = ["INTRA_CUTOFF", "CREATE_ATOMS_SEED", "DEFAULT_SKIN", "pair_commands", "lj_calculator"]
