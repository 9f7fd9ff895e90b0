"""The colliding pair inside LAMMPS: a fresh LJ calculator (ASE ``LAMMPSlib``, :mod:`.potential`) initialised from
the pair, velocities handed in, and the state read back as ASE ``Atoms``. LJ reduced units on the Python side,
LAMMPS ``metal`` inside (:mod:`multiscale.units`)."""
from __future__ import annotations

import numpy as np
from ase import Atoms
from ase.calculators.singlepoint import SinglePointCalculator

from ..errors import ParameterError
from ..lammps import Engine, lammps_errors
from ..units import lj_to_metal, metal_to_lj
from .potential import lj_calculator


def start_pair(atoms: Atoms, log_file, context: str) -> tuple[Atoms, Engine]:
    """Copy ``atoms``, attach a fresh LJ LAMMPSlib calculator, initialise LAMMPS from it; return (atoms, engine).

    LAMMPSlib's own set-up steps (box, atoms, types, masses, pair style, positions) then ``run 0``: what
    ``get_potential_energy`` does, without its per-atom energies, which ASE refuses on more than one MPI rank.
    """
    atoms = atoms.copy()
    calc = atoms.calc = lj_calculator(atoms, log_file=None if log_file is None else str(log_file))
    with lammps_errors(context):
        calc.start_lammps()
        calc.initialise_lammps(atoms)
        calc.set_lammps_pos(atoms)
    eng = Engine(calc.lmp, context)
    eng.command("run 0")
    eng.command("group p1 type 1", "group p2 type 2")
    return atoms, eng


def scatter_velocities(eng: Engine, velocities_lj: np.ndarray) -> None:
    """Set LAMMPS's velocities (by atom id) from ``velocities_lj`` (sigma/tau)."""
    eng.scatter("v", lj_to_metal(velocities_lj, "velocity"), 3)


def finish(atoms: Atoms, eng: Engine) -> Atoms:
    """A copy of ``atoms`` at LAMMPS's positions (sigma) and velocities (sigma/tau) that carries the state's
    potential energy (epsilon) and forces (epsilon/sigma) in an ASE ``SinglePointCalculator``; the energy is
    LAMMPS's ``pe`` of the last step run (every run ends on a thermo step)."""
    out = atoms.copy()
    out.positions = eng.gather("x")
    out.set_velocities(metal_to_lj(eng.gather("v"), "velocity"))
    out.calc = SinglePointCalculator(out, energy=eng.thermo("pe"), forces=eng.gather("f"))
    return out


def check_pair(atoms: Atoms) -> Atoms:
    """``atoms`` if it is a pair from ``colliding_pair`` (with ``arrays['particle']``), else ParameterError."""
    if not isinstance(atoms, Atoms) or "particle" not in atoms.arrays:
        raise ParameterError("atoms", type(atoms).__name__, "an ase.Atoms pair from colliding_pair() (with "
                                                            "atoms.arrays['particle'])")
    return atoms


__all__ = ["start_pair", "scatter_velocities", "finish", "check_pair"]
