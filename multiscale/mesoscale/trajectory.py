"""A wall impact's trajectory as an MDAnalysis Universe, with its spheres' radii and masses and each frame's time.

:func:`~multiscale.mesoscale.impact.throw` with ``trajectory=`` writes a LAMMPS text dump
(:data:`~multiscale.mesoscale.impact.DUMP_COLUMNS`: ``id type radius mass x y z vx vy vz omegax omegay omegaz``,
DEM reduced units d, m, sqrt(d/g)) and its extended-XYZ twin for ASE. :func:`to_universe` opens the dump of a
``multiscale impact --out DIR --trajectory`` folder with MDAnalysis's LAMMPS-dump reader, every frame's time taken
from the run's own ``frame_times`` (the step may change during a throw, so step x dt is not enough). MDAnalysis
names its units Angstrom, ps, amu and Angstrom/ps; the numbers are d, sqrt(d/g), m and d/sqrt(d/g)
(``docs/units.md``). This module imports MDAnalysis: the stage modules do not import it.
"""
from __future__ import annotations

import warnings
from pathlib import Path

import MDAnalysis as mda
import numpy as np
from MDAnalysis.coordinates.LAMMPS import DumpReader
from MDAnalysis.lib.util import store_init_arguments

from ..dump import dump_index, run_trajectory
from ..errors import ParameterError

#: Dump columns kept per frame in ``ts.data`` (DEM reduced units: d, 1/sqrt(d/g)).
EXTRA_COLUMNS = ("radius", "omegax", "omegay", "omegaz")


class _TimedDumpReader(DumpReader):
    """MDAnalysis's LAMMPS-dump reader with each frame's time from a table (``times``, one per frame) instead of
    step x dt."""

    @store_init_arguments
    def __init__(self, filename, times=(), **kwargs):
        self._times = np.asarray(times, dtype=float)
        super().__init__(filename, **kwargs)

    def _read_next_timestep(self):
        ts = super()._read_next_timestep()
        ts.data["time"] = float(self._times[ts.frame])
        return ts


def to_universe(run_dir: str | Path) -> mda.Universe:
    """An MDAnalysis Universe of a ``multiscale impact --out run_dir --trajectory`` folder.

    Topology from the dump: ``types`` ("1": every sphere), ``masses`` (the dump's ``mass`` column, the spheres'
    mass, m) and ``radii`` (TopologyAttr, d). Frames: positions (d), velocities (d/sqrt(d/g)), ``ts.data`` with
    the columns of :data:`EXTRA_COLUMNS`, and ``ts.time`` the frame's simulated time from the run's
    ``frame_times`` (sqrt(d/g); exact also where ``follow_contacts`` changed the step). MDAnalysis calls these
    units Angstrom, Angstrom/ps, amu and ps: read them as d, d/sqrt(d/g), m and sqrt(d/g). ``u.trajectory.dt``
    is the run's starting time step (sqrt(d/g); the LAMMPS-dump reader's step x dt convention), not the time
    between frames, which is about one contact time.

    Parameters
    ----------
    run_dir : str or pathlib.Path
        The folder: ``result.json`` (``dt`` and ``frame_times`` in sqrt(d/g)) and ``trajectory.lammpstrj``.

    Returns
    -------
    MDAnalysis.Universe
        DEM reduced units under MDAnalysis's unit names, as above.

    Raises
    ------
    ParameterError
        Not such a folder, a result without the dump's frame times, or frames of varying size (spheres removed by
        ``drop_departed``: MDAnalysis needs one atom count; read the ``.extxyz`` twin with ``ase.io`` instead).
    """
    result, dump = run_trajectory(run_dir, "dem_reduced")
    steps, counts = dump_index(dump)
    times = result.get("frame_times")
    if not isinstance(times, list) or len(times) != len(steps) or not len(steps):
        raise ParameterError("run_dir", str(run_dir), f"a result.json with the frame_times of its dump "
                                                      f"({len(steps)} frames)")
    if len(set(counts.tolist())) > 1:
        raise ParameterError("run_dir", str(run_dir), f"a trajectory of one atom count for MDAnalysis (this one "
                                                      f"holds {counts.min()} to {counts.max()} spheres: drop_departed "
                                                      f"removed some; ase.io reads its .extxyz twin)")
    with warnings.catch_warnings():  # MDAnalysis guesses elements from the type names: spheres have none
        warnings.simplefilter("ignore", UserWarning)
        u = mda.Universe(str(dump), format=_TimedDumpReader, topology_format="LAMMPSDUMP", times=times,
                         dt=float(result["dt"]), additional_columns=list(EXTRA_COLUMNS))
    u.trajectory[0]
    u.add_TopologyAttr("radii", np.asarray(u.trajectory.ts.data["radius"], dtype=float))
    return u


__all__ = ["EXTRA_COLUMNS", "to_universe"]
