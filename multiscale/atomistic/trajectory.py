"""Per-frame analysis of a collision trajectory through MDAnalysis (an ``AnalysisBase`` subclass).

The trajectory is the LAMMPS dump that :func:`~multiscale.atomistic.collision.collide` writes with ``trajectory=``
(``id type x y z vx vy vz``, sorted by id, in LAMMPS ``metal`` units: sigma = Angstrom, velocities in Angstrom/ps,
see :mod:`multiscale.units`). :func:`collision_universe` opens it with MDAnalysis's own LAMMPSDUMP reader, its
per-step time in ps and masses 1 (LJ m = 1 amu), so MDAnalysis's times and velocities are right in its own units
(ps, Angstrom/ps); :func:`to_universe` does the same for a ``multiscale collide --out DIR --trajectory`` folder,
with the time step read from its ``result.json``; :class:`CollisionFrames` turns every frame into LJ quantities
(sigma, sigma/tau, tau, epsilon, epsilon/kB). For ASE, read the extended-XYZ twin beside the dump instead
(``trajectory.extxyz``: LJ units, which are ASE's own; ``docs/units.md``).
"""
from __future__ import annotations

import csv
import warnings
from pathlib import Path

import MDAnalysis as mda
import numpy as np
from MDAnalysis.analysis.base import AnalysisBase

from ..dump import run_trajectory
from ..errors import ParameterError, check_real
from ..io import atomic_target
from ..units import lj_to_metal, metal_to_lj
from .protocol import DEFAULT_DT, MAX_DT
from .structure import neck_radius

#: Per-frame results of :class:`CollisionFrames` and their units.
FRAME_UNITS = {"time": "tau", "separation": "sigma", "approach_speed": "sigma/tau", "kinetic_cm": "epsilon",
               "rotational": "epsilon", "thermal": "epsilon", "temperature": "epsilon/kB", "neck_radius": "sigma"}


def collision_universe(trajectory: str | Path, dt: float = DEFAULT_DT) -> mda.Universe:
    """An MDAnalysis Universe of a collision dump, with the right time step and masses.

    Parameters
    ----------
    trajectory : str or pathlib.Path
        The dump :func:`~multiscale.atomistic.collision.collide` wrote (``trajectory=``).
    dt : float, optional
        The collision's time step, in (0, MAX_DT], tau; MDAnalysis gets it in ps (``units metal``), so a frame's
        ``time`` is its LAMMPS step x dt in ps.

    Returns
    -------
    MDAnalysis.Universe
        Types ``"1"`` / ``"2"`` for the two particles, masses 1 (amu = m), positions Angstrom = sigma, velocities
        Angstrom/ps, times ps.

    Raises
    ------
    ParameterError
        A missing file or a bad ``dt``.
    """
    path = Path(trajectory)
    if not path.is_file():
        raise ParameterError("trajectory", str(path), "an existing LAMMPS dump written by collide(trajectory=...)")
    dt = check_real("dt", dt, 0.0, MAX_DT, lo_open=True)
    with warnings.catch_warnings():  # "Guessed all Masses to 1.0": they are set right below
        warnings.simplefilter("ignore", UserWarning)
        u = mda.Universe(str(path), format="LAMMPSDUMP", topology_format="LAMMPSDUMP",
                         dt=float(lj_to_metal(dt, "time")))
    u.atoms.masses = np.ones(u.atoms.n_atoms)
    return u


def to_universe(run_dir: str | Path) -> mda.Universe:
    """An MDAnalysis Universe of a ``multiscale collide --out run_dir --trajectory`` folder, with the run's own
    time step and masses 1.

    MDAnalysis takes its units to be Angstrom, ps, amu and Angstrom/ps, and here they are exactly that
    (:func:`collision_universe`; LAMMPS ``metal`` with epsilon = 1 eV, sigma = 1 Angstrom, m = 1 amu): positions
    in Angstrom = sigma, velocities in Angstrom/ps (x :data:`multiscale.units.TAU_PS` = sigma/tau), each frame's
    ``ts.time`` = step x dt in real ps (/ ``TAU_PS`` = tau), masses 1 amu = m. ``u.trajectory.dt`` is the time
    step in ps (the LAMMPS-dump reader's convention: time = step x dt), not the time between frames.

    Parameters
    ----------
    run_dir : str or pathlib.Path
        The folder: ``result.json`` (its ``dt`` in tau) and ``trajectory.lammpstrj``.

    Returns
    -------
    MDAnalysis.Universe
        As :func:`collision_universe` gives it (types "1" and "2" for the two particles).

    Raises
    ------
    ParameterError
        Not such a folder, a result without a valid ``dt``, or no trajectory in it.
    """
    result, dump = run_trajectory(run_dir, "lj")
    return collision_universe(dump, result.get("dt"))


def _rigid_rotation(r: np.ndarray, v: np.ndarray) -> float:
    """Kinetic energy 1/2 L . I^-1 . L of the rigid rotation of unit-mass atoms about their centre (LJ units)."""
    rel, vel = r - r.mean(axis=0), v - v.mean(axis=0)
    ang = np.cross(rel, vel).sum(axis=0)
    inertia = np.eye(3) * (rel * rel).sum() - rel.T @ rel
    return 0.5 * float(ang @ np.linalg.solve(inertia, ang))


class CollisionFrames(AnalysisBase):
    """Per-frame quantities of a two-particle collision: MDAnalysis ``AnalysisBase`` over a
    :func:`collision_universe`.

    After ``run()``, ``results`` holds one array per key of :data:`FRAME_UNITS`: ``time`` (tau, from the frame's
    MDAnalysis time), ``separation`` of the centres of mass (sigma), ``approach_speed`` (the rate at which that
    separation closes, sigma/tau, > 0 approaching), ``kinetic_cm`` (both particles' centre-of-mass kinetic energy,
    epsilon), ``rotational`` (their rigid-rotation energy, epsilon), ``thermal`` (kinetic energy less both,
    epsilon), ``temperature`` (the hotter particle's 2 K_thermal / (3 N - 6), epsilon/kB, as the energy budget
    defines it) and ``neck_radius`` (:func:`~multiscale.atomistic.structure.neck_radius`, sigma).

    Parameters
    ----------
    universe : MDAnalysis.Universe
        From :func:`collision_universe` (types "1" and "2", unit masses).
    **kwargs
        Passed to ``AnalysisBase`` (e.g. ``verbose``).
    """

    def __init__(self, universe: mda.Universe, **kwargs):
        super().__init__(universe.trajectory, **kwargs)
        self._atoms = universe.atoms
        self._lower = np.asarray(self._atoms.types) == "1"
        if not self._lower.any() or self._lower.all():
            raise ParameterError("universe", sorted(set(self._atoms.types)), "two particles, types 1 and 2")

    def _prepare(self):
        for key in FRAME_UNITS:
            self.results[key] = np.zeros(self.n_frames)

    def _single_frame(self):
        i, res = self._frame_index, self.results
        x = np.asarray(self._atoms.positions, dtype=float)
        v = metal_to_lj(np.asarray(self._atoms.velocities, dtype=float), "velocity")
        parts = (self._lower, ~self._lower)
        centres = [x[p].mean(axis=0) for p in parts]
        vcm = [v[p].mean(axis=0) for p in parts]
        axis = (centres[1] - centres[0]) / np.linalg.norm(centres[1] - centres[0])
        kcm = [0.5 * p.sum() * float(c @ c) for p, c in zip(parts, vcm, strict=True)]
        rot = [_rigid_rotation(x[p], v[p]) for p in parts]
        kin = [0.5 * float((v[p] ** 2).sum()) for p in parts]
        thermal = [k - c - r for k, c, r in zip(kin, kcm, rot, strict=True)]
        res.time[i] = metal_to_lj(self._ts.time, "time")
        res.separation[i] = float(np.linalg.norm(centres[1] - centres[0]))
        res.approach_speed[i] = -float((vcm[1] - vcm[0]) @ axis)
        res.kinetic_cm[i], res.rotational[i], res.thermal[i] = sum(kcm), sum(rot), sum(thermal)
        res.temperature[i] = max(2.0 * t / (3 * p.sum() - 6) for t, p in zip(thermal, parts, strict=True))
        res.neck_radius[i] = neck_radius(x, self._lower)


def write_frames(trajectory: str | Path, path: str | Path, dt: float = DEFAULT_DT) -> Path:
    """Analyse a collision dump with :class:`CollisionFrames` and write one CSV row per frame.

    Parameters
    ----------
    trajectory : str or pathlib.Path
        The dump (see :func:`collision_universe`).
    path : str or pathlib.Path
        The CSV to write; its header names each column's unit (:data:`FRAME_UNITS`, LJ units).
    dt : float, optional
        The collision's time step, tau.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    res = CollisionFrames(collision_universe(trajectory, dt)).run().results
    path = Path(path)
    with atomic_target(path) as tmp, tmp.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow([f"{k} [{unit}]" for k, unit in FRAME_UNITS.items()])
        w.writerows(np.column_stack([res[k] for k in FRAME_UNITS]).tolist())
    return path


__all__ = ["FRAME_UNITS", "collision_universe", "to_universe", "CollisionFrames", "write_frames"]
