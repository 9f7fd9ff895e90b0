"""Lennard-Jones interactions of the two-particle system and the ASE ``LAMMPSlib`` calculator that carries them.

Intra-particle pairs (types 1-1 and 2-2) use LJ cut at 2.5 sigma, inter-particle pairs (1-2) LJ cut at 2^(1/6) sigma,
which with ``pair_modify shift yes`` is exactly the purely repulsive WCA potential (Weeks, Chandler & Andersen,
J. Chem. Phys. 54, 5237 (1971), eq. 7): V(r) = 4 (r^-12 - r^-6) + 1 for r < 2^(1/6), 0 beyond (epsilon, sigma).
LJ units are mapped onto LAMMPS ``metal`` as described in :mod:`multiscale.units`.
"""
from __future__ import annotations


import numpy as np
from ase import Atoms
from ase.calculators.lammpslib import LAMMPSlib

from ..errors import ParameterError, check_real
from ..lammps import Engine, new_instance
from .build import PARTICLE_SYMBOLS, WCA_CUTOFF
from .lattice import INTRA_CUTOFF

#: Cutoff of the LJ interaction within each particle (types 1-1 and 2-2), sigma.

#: Seed of ``create_atoms ... random``: the random positions are overwritten by the Atoms' own right after, so it
#: only has to be a valid LAMMPS seed.
CREATE_ATOMS_SEED = 12345

#: Neighbour skin in sigma. LAMMPS's metal default (2 A = 2 sigma) makes LJ runs 3-5x slower (DESIGN.md).
DEFAULT_SKIN = 0.3

#: Space around atoms without a cell in the bounding box given to ASE's coordinate transform, sigma.
NO_CELL_MARGIN = 1.0


#: Cutoff of an attractive cross interaction when only its depth is given, sigma (the particles' own 2.5 sigma).
DEFAULT_CUTOFF_CROSS = INTRA_CUTOFF


def cross_interaction(epsilon_cross: float, cutoff_cross: float) -> dict:
    """The ``Atoms.info`` entries that give the two particles an LJ cross interaction of their own.

    Parameters
    ----------
    epsilon_cross : float
        Its depth, in (0, 100]; epsilon.
    cutoff_cross : float
        Its cutoff (shifted there), in [0.5, 10]; sigma. 2^(1/6) with epsilon 1 is the report's WCA.

    Returns
    -------
    dict
        ``{"epsilon_cross": ..., "cutoff_cross": ...}``: :func:`lj_calculator` reads them from ``atoms.info``.
    """
    return {"epsilon_cross": check_real("epsilon_cross", epsilon_cross, 0.0, 100.0, lo_open=True),
            "cutoff_cross": check_real("cutoff_cross", cutoff_cross, 0.5, 10.0)}


def adhesive_cross(epsilon_cross: float, cutoff_cross: float) -> dict:
    """:func:`cross_interaction`, refused where it cannot adhere: epsilon_cross <= 0 (epsilon) or a cutoff at or
    below 2^(1/6) sigma (the shifted LJ is then purely repulsive); the cutoff up to 10 sigma."""
    cross = cross_interaction(epsilon_cross, cutoff_cross)
    if cross["cutoff_cross"] <= WCA_CUTOFF:
        raise ParameterError("cutoff_cross", cross["cutoff_cross"],
                             f"above 2^(1/6) = {WCA_CUTOFF:.6f} sigma (at or below it the shifted LJ is purely "
                             "repulsive: no adhesion), up to 10 sigma")
    return cross


def pair_commands(intra_cutoff: float = INTRA_CUTOFF, inter_cutoff: float = WCA_CUTOFF,
                  skin: float = DEFAULT_SKIN, inter_epsilon: float = 1.0) -> list[str]:
    """LAMMPS commands for LJ within each particle (epsilon = sigma = 1) and between them (sigma = 1).

    Parameters
    ----------
    intra_cutoff : float, optional
        Cutoff of the 1-1 and 2-2 pairs, in [1, 10]; sigma.
    inter_cutoff : float, optional
        Cutoff of the 1-2 pairs, in [0.5, 10]; sigma. The default 2^(1/6) with the shift makes them WCA.
    skin : float, optional
        Neighbour-list skin, in [0.05, 2]; sigma.
    inter_epsilon : float, optional
        Depth of the 1-2 pairs' LJ, in (0, 100]; epsilon. With a cutoff beyond 2^(1/6) they attract.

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
    eps = check_real("inter_epsilon", inter_epsilon, 0.0, 100.0, lo_open=True)
    return [f"pair_style lj/cut {max(intra, inter):.17g}",
            f"pair_coeff 1 1 1.0 1.0 {intra:.17g}",
            f"pair_coeff 2 2 1.0 1.0 {intra:.17g}",
            f"pair_coeff 1 2 {eps:.17g} 1.0 {inter:.17g}",
            "pair_modify shift yes",
            f"neighbor {skin:.17g} bin"]


def particle_labels(atoms: Atoms) -> np.ndarray:
    """Each atom's particle, 0 or 1 (LAMMPS types 1 and 2): the cut of the LJ interaction between two atoms depends
    on whether they share a particle.

    Parameters
    ----------
    atoms : ase.Atoms
        Any atoms. The label is ``atoms.arrays['particle']`` where present (integers 0 or 1, as
        :func:`~multiscale.atomistic.build.colliding_pair` sets it); otherwise, where every symbol is Ar or Kr
        (:data:`~multiscale.atomistic.build.PARTICLE_SYMBOLS`), Ar atoms are particle 0 and Kr atoms particle 1;
        otherwise all atoms form one particle (0), e.g. an ``ase.cluster.Octahedron``.

    Returns
    -------
    numpy.ndarray of int
        The labels (dimensionless), one per atom.

    Raises
    ------
    multiscale.errors.ParameterError
        A ``particle`` array whose values are not 0 or 1.
    """
    if not isinstance(atoms, Atoms) or len(atoms) == 0:
        raise ParameterError("atoms", type(atoms).__name__ if not isinstance(atoms, Atoms) else "empty Atoms",
                             "an ase.Atoms with at least one atom")
    if "particle" in atoms.arrays:
        labels = np.asarray(atoms.arrays["particle"])
        if labels.ndim != 1 or not np.isin(labels, (0, 1)).all():
            bad = sorted({str(v) for v in np.unique(labels)} - {"0", "1"})[:5]
            raise ParameterError("atoms.arrays['particle']", ", ".join(bad), "0 or 1 for every atom (particle 0 "
                                                                             "or 1)")
        return labels.astype(int)
    symbols = np.array(atoms.get_chemical_symbols())
    if set(symbols) <= set(PARTICLE_SYMBOLS):
        return (symbols == PARTICLE_SYMBOLS[1]).astype(int)
    return np.zeros(len(atoms), dtype=int)


def _bounding_cell(atoms: Atoms) -> Atoms:
    """``atoms`` where its cell spans three dimensions or it is periodic; otherwise an empty, non-periodic Atoms
    whose orthorhombic cell is the atoms' extent plus :data:`NO_CELL_MARGIN` (sigma) on each side: all ASE's
    coordinate transform and box commands read (no copy of the atoms). LAMMPS shrink-wraps the non-periodic box
    around the atoms (``boundary m m m``), wherever they are."""
    if atoms.cell.rank == 3 or atoms.pbc.any():
        return atoms
    return Atoms(cell=np.ptp(atoms.positions, axis=0) + 2.0 * NO_CELL_MARGIN, pbc=False)


class LJCalculator(LAMMPSlib):
    """ASE's ``LAMMPSlib`` with the two-cutoff LJ of the particle pair, typed by particle label, not by symbol.

    Made by :func:`lj_calculator`. Two changes to ``LAMMPSlib``: LAMMPS types are the atoms'
    :func:`particle_labels` + 1, scattered to LAMMPS in one call (``scatter_atoms('type')``) whenever LAMMPSlib
    would (re)type the atoms; and Atoms without a cell (``ase.cluster`` clusters, :func:`lj_sphere`) get a
    bounding box for ASE's coordinate transform. Units: ASE's (eV, Angstrom, amu), i.e. epsilon, sigma, m.
    """

    def initialise_lammps(self, atoms: Atoms) -> None:
        """LAMMPSlib's set-up (box, atoms, pair style, masses), then the atoms' types from their labels."""
        super().initialise_lammps(atoms)
        self.redo_atom_types(atoms)

    def redo_atom_types(self, atoms: Atoms) -> None:
        """Set every LAMMPS atom's type to its particle label + 1 (one scatter call, any order of labels)."""
        Engine(self.lmp, "atom types").scatter("type", particle_labels(atoms) + 1, integer=True)
        self.previous_atoms_numbers = atoms.numbers.copy()

    def set_cell(self, atoms: Atoms, change: bool = False) -> None:
        """LAMMPSlib's box commands, for a bounding box where ``atoms`` have no cell (lengths sigma)."""
        super().set_cell(_bounding_cell(atoms), change)


def lj_calculator(atoms: Atoms, log_file: str | None = None, **pair_kwargs) -> LJCalculator:
    """The report's two-cutoff LJ (LAMMPS through ASE's ``LAMMPSlib``) for any Atoms, with or without a cell.

    Atoms of the same particle interact by LJ cut at ``intra_cutoff``, atoms of different particles by WCA
    (:func:`pair_commands`), or by the LJ cross interaction ``atoms.info`` names (:func:`cross_interaction`); the
    particle of each atom is :func:`particle_labels` (``atoms.arrays['particle']``).
    Attach it and use ASE as usual: ``atoms.calc = lj_calculator(atoms)``, then ``get_potential_energy()``,
    ``get_forces()``, ASE's ``VelocityVerlet`` / ``Langevin`` dynamics or its optimisers.

    Parameters
    ----------
    atoms : ase.Atoms
        Positions in sigma (= Angstrom); masses should be 1 (m = 1 amu) for LJ dynamics in ASE, as
        :func:`~multiscale.atomistic.build.lj_sphere` sets them. A cell is optional (non-periodic atoms are
        shrink-wrapped); each periodic axis is periodic in LAMMPS (``p``), the others shrink-wrapped (``m``), so a
        slab (``pbc = (T, T, F)``, e.g. ``ase.build.fcc100``) stays a slab.
    log_file : str or None, optional
        LAMMPS log file; None for no log.
    **pair_kwargs
        ``intra_cutoff``, ``inter_cutoff``, ``skin`` (sigma) and ``inter_epsilon`` (epsilon), passed to
        :func:`pair_commands`; where not given, ``inter_epsilon`` and ``inter_cutoff`` are ``atoms.info``'s
        ``epsilon_cross`` and ``cutoff_cross`` if it has them.

    Returns
    -------
    LJCalculator
        The calculator, in LAMMPS ``units metal`` with the LJ mapping of :mod:`multiscale.units` (eV, Angstrom,
        amu are epsilon, sigma, m; ASE's time unit is then exactly tau), kept alive between calls.

    Raises
    ------
    multiscale.errors.ParameterError
        Empty atoms, a particle label other than 0/1, a pair parameter out of range, or a ``log_file`` that is not
        a safe LAMMPS word.
    multiscale.errors.LammpsError
        If LAMMPS cannot be imported or started.
    """
    particle_labels(atoms)  # refuse bad labels before LAMMPS starts
    cross = {k: atoms.info[i] for k, i in (("inter_epsilon", "epsilon_cross"), ("inter_cutoff", "cutoff_cross"))
             if i in atoms.info}
    commands = pair_commands(**{**cross, **pair_kwargs})
    types = {PARTICLE_SYMBOLS[0]: 1, PARTICLE_SYMBOLS[1]: 2}  # LAMMPSlib's symbol table: only its 2 types matter
    boundary = " ".join("p" if p else "m" for p in atoms.pbc)
    calc = LJCalculator(
        lmpcmds=[f"create_atoms 1 random {len(atoms)} {CREATE_ATOMS_SEED} NULL"] + commands,
        atom_types=types, atom_type_masses=dict.fromkeys(types, 1.0),
        lammps_header=["units metal", "atom_style atomic", "atom_modify map array sort 0 0", f"boundary {boundary}"],
        boundary=False, create_atoms=False, keep_alive=True)
    calc.lmp = new_instance(log_file)
    return calc


__all__ = ["INTRA_CUTOFF", "CREATE_ATOMS_SEED", "DEFAULT_SKIN", "NO_CELL_MARGIN", "DEFAULT_CUTOFF_CROSS",
           "cross_interaction", "adhesive_cross", "pair_commands", "particle_labels", "LJCalculator", "lj_calculator"]
