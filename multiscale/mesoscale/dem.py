"""Set up a LAMMPS GRANULAR run of many spheres from an :class:`ase.Atoms` (DEM reduced units, ``units lj``): the
spheres go to LAMMPS in one ``create_atoms`` library call, then the contact law, the optional flat wall,
``fix nve/sphere`` and the time step. Nothing else is added: no gravity, no thermo output, no dump.

Background: ``docs/dem.md``.
"""
from __future__ import annotations

import math
from pathlib import Path

import ase.io
import numpy as np
from ase import Atoms
from ase.io.formats import UnknownFileTypeError
from scipy.spatial import cKDTree

from ..errors import ParameterError, check_path
from ..lammps import Engine, new_instance, number
from ..laws import ContactModel, FlatWall
from .material import Material
from .timestep import TimeStep


#: Sphere centres closer than this (d) are one sphere read twice, not a configuration.
COINCIDENT = 1e-9


def sphere_radii(atoms: Atoms) -> np.ndarray:
    """Per-sphere radii ``atoms.arrays['radius']``, checked to exist and be positive.

    Parameters
    ----------
    atoms : ase.Atoms
        Spheres with radii in ``arrays['radius']``, in d.

    Returns
    -------
    ndarray of float, shape (N,)
        The radii, in d.

    Raises
    ------
    ParameterError
        ``atoms`` is not an :class:`ase.Atoms` with ``arrays['radius']``, or a radius is not finite and positive.
    """
    if not isinstance(atoms, Atoms) or "radius" not in atoms.arrays:
        raise ParameterError("atoms", type(atoms).__name__, "an ase.Atoms with per-sphere radii in arrays['radius']")
    r = np.asarray(atoms.arrays["radius"], dtype=float)
    if not np.all(np.isfinite(r)) or np.any(r <= 0):
        raise ParameterError("radius", "non-positive or non-finite values", "> 0 for every sphere")
    return r


def read_spheres(path, name: str = "FILE") -> Atoms:
    """Spheres from an extxyz (or other ASE-readable) file that has per-sphere radii.

    Parameters
    ----------
    path : str or os.PathLike
        The file; positions and the ``radius`` column in d.
    name : str, default "FILE"
        Parameter name that an error message names (e.g. the command-line argument).

    Returns
    -------
    ase.Atoms
        The spheres, radii in ``arrays['radius']`` (d).

    Raises
    ------
    ParameterError
        The file does not exist, holds no sphere, has no per-sphere radii, a non-finite position or radius, a
        radius <= 0 or two coincident centres.
    """
    path = Path(check_path(name, path))
    if not path.is_file():
        raise ParameterError(name, str(path), "an existing extxyz file with per-sphere radii")
    try:
        atoms = ase.io.read(path)
    except (OSError, ValueError, IndexError, KeyError, StopIteration, UnknownFileTypeError) as err:
        raise ParameterError(name, str(path), f"a readable extxyz file with per-sphere radii (ase.io says: "
                             f"{str(err).strip()[:200]})") from None
    if "radius" not in atoms.arrays:
        raise ParameterError(name, str(path), "a file with per-sphere radii (extxyz column 'radius')")
    if len(atoms) == 0:
        raise ParameterError(name, str(path), "a file with at least one sphere")
    r = np.asarray(atoms.arrays["radius"], dtype=float)
    if not np.all(np.isfinite(atoms.positions)) or not np.all(np.isfinite(r) & (r > 0)):
        raise ParameterError(name, str(path), "finite sphere positions and finite positive radii (d)")
    if len(atoms) > 1 and cKDTree(atoms.positions).query_pairs(COINCIDENT, output_type="ndarray").size:
        raise ParameterError(name, str(path), f"spheres with distinct centres (two lie within {COINCIDENT:g} d of each "
                                              f"other)")
    return atoms


def start_dem(atoms: Atoms, material: Material, law: ContactModel, timestep: TimeStep,
              wall: FlatWall | None = None, log_file: str | None = None) -> Engine:
    """A LAMMPS instance holding the spheres of ``atoms``, ready to run.

    Parameters
    ----------
    atoms : ase.Atoms
        Sphere centres (``positions``, d), velocities (``atoms.get_velocities()``, d/sqrt(d/g)) and radii
        (``arrays['radius']``, d).
    material : Material
        The spheres' material, in DEM reduced units; its mass and diameter fix the density (m = 1 for d = 1).
    law : ContactModel
        Particle-particle contact law (coefficients in DEM reduced units).
    timestep : TimeStep
        Supplies ``dt`` (sqrt(d/g)) and the neighbour ``skin`` (d).
    wall : FlatWall, optional
        Flat wall normal to z at ``wall.z`` (d); None: no wall.
    log_file : str, optional
        LAMMPS log file; None: no log.

    Returns
    -------
    multiscale.lammps.Engine
        The engine with the spheres, ``law`` between them, ``wall`` if given, NVE integration of translations and
        rotations (``fix nve/sphere``) and ``timestep.dt`` / ``timestep.skin``; the caller runs it and closes it
        (``with start_dem(...) as eng:`` or ``eng.close()``).

    Raises
    ------
    ParameterError
        ``atoms`` has no valid radii, or LAMMPS did not create every sphere inside the box.
    multiscale.errors.LammpsError
        LAMMPS failed during set-up.
    """
    radii = sphere_radii(atoms)
    density = material.density
    x = np.ascontiguousarray(atoms.positions, dtype=float)
    lo, hi = x.min(0) - 2 * radii.max(), x.max(0) + 2 * radii.max()
    if wall is not None:
        lo[2] = min(lo[2], wall.z - 2 * radii.max())
    eng = Engine(new_instance(log_file), "DEM run")
    eng.command("units lj", "atom_style sphere", "atom_modify map array", "boundary m m m",
                "region box block " + " ".join(f"{number(a)} {number(b)}" for a, b in zip(lo, hi, strict=True)),
                "create_box 1 box")
    n = len(atoms)
    created = eng.create_atoms(x, atoms.get_velocities())
    if created != n:
        raise ParameterError("atoms", f"{created} of {n} created", "all spheres inside the box")
    if np.allclose(radii, radii[0], rtol=0, atol=0):
        eng.command(f"set type 1 diameter {number(2 * radii[0])}", f"set type 1 density {number(density)}")
    else:
        eng.scatter("radius", radii)
        eng.scatter("rmass", density * 4.0 / 3.0 * math.pi * radii ** 3)
    law.install(eng)
    eng.command(f"neighbor {number(timestep.skin)} bin", "neigh_modify delay 0 every 1 check yes")
    if wall is not None:
        wall.install(eng)
    eng.command("fix integrate all nve/sphere", f"timestep {number(timestep.dt)}")
    return eng


__all__ = ["COINCIDENT", "sphere_radii", "read_spheres", "start_dem"]
