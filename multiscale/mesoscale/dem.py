"""Set up a LAMMPS GRANULAR run of many spheres from an :class:`ase.Atoms` (DEM reduced units, ``units lj``).

The Atoms hold sphere centres (``positions``), velocities (``atoms.get_velocities()``, reduced) and radii in
``atoms.arrays['radius']``; masses follow from the material's density (m = 1 for d = 1). Atoms go to LAMMPS through
the library's ``create_atoms`` in one call (no per-atom commands), then the contact law, the optional flat wall,
``fix nve/sphere`` and the time step. Nothing else is added: no gravity, no thermo output, no dump.
"""
from __future__ import annotations

import math

import numpy as np
from ase import Atoms

from ..errors import ParameterError
from ..lammps import Engine, lammps_errors, new_instance, number
from .contact_model import ContactModel, FlatWall
from .material import Material
from .timestep import TimeStep


def sphere_radii(atoms: Atoms) -> np.ndarray:
    """``atoms.arrays['radius']`` (reduced lengths), checked to exist and be positive."""
    if not isinstance(atoms, Atoms) or "radius" not in atoms.arrays:
        raise ParameterError("atoms", type(atoms).__name__, "an ase.Atoms with per-sphere radii in arrays['radius']")
    r = np.asarray(atoms.arrays["radius"], dtype=float)
    if not np.all(np.isfinite(r)) or np.any(r <= 0):
        raise ParameterError("radius", "non-positive or non-finite values", "> 0 for every sphere")
    return r


def read_spheres(path, name: str = "FILE") -> Atoms:
    """Spheres from an extxyz (or other ASE-readable) file that has per-sphere radii; ``name`` for the error."""
    from pathlib import Path

    import ase.io
    path = Path(path)
    if not path.is_file():
        raise ParameterError(name, str(path), "an existing extxyz file with per-sphere radii")
    atoms = ase.io.read(path)
    if "radius" not in atoms.arrays:
        raise ParameterError(name, str(path), "a file with per-sphere radii (extxyz column 'radius')")
    return atoms


def start_dem(atoms: Atoms, material: Material, law: ContactModel, timestep: TimeStep,
              wall: FlatWall | None = None, log_file: str | None = None) -> Engine:
    """A LAMMPS instance holding the spheres of ``atoms`` with ``law`` between them, ``wall`` if given, NVE
    integration of translations and rotations, and ``timestep.dt`` / ``timestep.skin``. Returns the engine; the
    caller runs it and closes ``engine.lmp``."""
    radii = sphere_radii(atoms)
    density = 6.0 * material.mass / (math.pi * material.diameter ** 3)
    x = np.ascontiguousarray(atoms.positions, dtype=float)
    lo, hi = x.min(0) - 2 * radii.max(), x.max(0) + 2 * radii.max()
    if wall is not None:
        lo[2] = min(lo[2], wall.z - 2 * radii.max())
    eng = Engine(new_instance(log_file), "DEM run")
    eng.command("units lj", "atom_style sphere", "atom_modify map array", "boundary m m m",
                "region box block " + " ".join(f"{number(a)} {number(b)}" for a, b in zip(lo, hi)), "create_box 1 box")
    n = len(atoms)
    with lammps_errors(eng.context):
        created = eng.lmp.create_atoms(n, list(range(1, n + 1)), [1] * n, x.ravel().tolist(),
                                       np.ascontiguousarray(atoms.get_velocities(), dtype=float).ravel().tolist())
    if created != n:
        raise ParameterError("atoms", f"{created} of {n} created", "all spheres inside the box")
    if np.allclose(radii, radii[0], rtol=0, atol=0):
        eng.command(f"set type 1 diameter {number(2 * radii[0])}", f"set type 1 density {number(density)}")
    else:
        _scatter(eng, "radius", radii)
        _scatter(eng, "rmass", density * 4.0 / 3.0 * math.pi * radii ** 3)
    eng.command(*law.pair_commands(), f"neighbor {number(timestep.skin)} bin",
                "neigh_modify delay 0 every 1 check yes")
    if wall is not None:
        eng.command(*wall.commands())
    eng.command("fix integrate all nve/sphere", f"timestep {number(timestep.dt)}")
    return eng


def _scatter(eng: Engine, name: str, values: np.ndarray) -> None:
    import ctypes
    v = np.ascontiguousarray(values, dtype=float)
    with lammps_errors(eng.context):
        eng.lmp.scatter_atoms(name, 1, 1, (ctypes.c_double * v.size)(*v))
