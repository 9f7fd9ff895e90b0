"""The LAMMPS text dumps that ``collide`` and ``throw`` write, read back frame by frame, and their extended-XYZ
twins, written by ``ase.io.write`` (format ``extxyz``) so that ``ase.io.read(path, ":")`` gives each frame with
its right symbols, masses, velocities in ASE units and its time in ``atoms.info['time']``.

ASE's own units are eV, Angstrom, amu and Angstrom sqrt(amu/eV) for time. The atomistic stage's LJ units map onto
them exactly (epsilon = 1 eV, sigma = 1 Angstrom, m = 1 amu, so tau = the ASE time unit; LAMMPS ``metal`` only
changes time and velocity, to ps and Angstrom/ps); the DEM's reduced units map onto them the same way if d is read
as Angstrom, m as amu and m g d as eV (then sqrt(d/g) is the ASE time unit). ``docs/units.md`` tells the whole
mapping, MDAnalysis's included. Nothing here touches LAMMPS but :func:`close_dump`.
"""
from __future__ import annotations

import itertools
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from ase import Atoms

from .errors import ParameterError, check_path
from .io import atomic_target, read_json
from .lammps import lammps_path

#: Columns read as integers; every other dump column is read as a float.
INTEGER_COLUMNS = ("id", "type")
#: ``info['units_note']`` of an atomistic twin: the LJ units, which are ASE's own.
LJ_NOTE = ("LJ reduced units = ASE units: length sigma = Angstrom, energy epsilon = eV, mass m = amu, time tau = "
           "Angstrom*sqrt(amu/eV) (ASE time unit, 0.01018051 ps), velocity sigma/tau")
#: ``info['units_note']`` of a DEM twin: the reduced units, read by ASE as its own.
DEM_NOTE = ("DEM reduced units read as ASE units: length d = Angstrom, mass m = amu, energy m g d = eV, time "
            "sqrt(d/g) = ASE time unit, velocity d/sqrt(d/g), angular velocity omega 1/sqrt(d/g)")


@dataclass(frozen=True)
class DumpFrame:
    """One snapshot of a LAMMPS text dump.

    Attributes
    ----------
    step : int
        LAMMPS time step of the snapshot (``ITEM: TIMESTEP``), steps.
    bounds : numpy.ndarray, shape (3, 2)
        Box bounds lo, hi per axis, engine length units (the first two numbers of each ``BOX BOUNDS`` line).
    columns : dict of str to numpy.ndarray
        Each ``ITEM: ATOMS`` column, rows sorted by ``id`` when there is one; ``id`` and ``type`` as int, the rest
        float, in the engine's units (those of the dump's ``units`` style).
    """
    step: int
    bounds: np.ndarray
    columns: dict

    @property
    def n_atoms(self) -> int:
        """Atoms in the snapshot, count."""
        return len(next(iter(self.columns.values())))


def _rows(lines: list[str], names: list[str]) -> dict:
    """The columns ``names`` of the atom lines, sorted by id if there is one (ints for :data:`INTEGER_COLUMNS`)."""
    table = np.loadtxt(lines, dtype=float, ndmin=2) if lines else np.zeros((0, len(names)))
    cols = {n: table[:, i].astype(int) if n in INTEGER_COLUMNS else table[:, i] for i, n in enumerate(names)}
    if "id" in cols:
        order = np.argsort(cols["id"], kind="stable")
        cols = {n: c[order] for n, c in cols.items()}
    return cols


def read_dump(path: str | Path) -> Iterator[DumpFrame]:
    """The snapshots of a LAMMPS text dump (``dump custom`` / ``write_dump``), one at a time.

    Parameters
    ----------
    path : str or pathlib.Path
        The dump; frames may hold different atom counts (spheres removed from a DEM run).

    Yields
    ------
    DumpFrame
        Step (steps), box bounds and columns, in the engine's units.

    Raises
    ------
    ValueError
        A frame cut short or an item out of the order LAMMPS writes.
    """
    with open(path) as fh:
        for line in fh:
            if not line.startswith("ITEM: TIMESTEP"):
                continue
            step = int(fh.readline())
            if not fh.readline().startswith("ITEM: NUMBER OF ATOMS"):
                raise ValueError(f"{path}: no NUMBER OF ATOMS after TIMESTEP {step}")
            n = int(fh.readline())
            if not fh.readline().startswith("ITEM: BOX BOUNDS"):
                raise ValueError(f"{path}: no BOX BOUNDS in the frame of step {step}")
            bounds = np.array([[float(w) for w in fh.readline().split()[:2]] for _ in range(3)])
            header = fh.readline()
            if not header.startswith("ITEM: ATOMS"):
                raise ValueError(f"{path}: no ATOMS in the frame of step {step}")
            lines = list(itertools.islice(fh, n))
            if len(lines) != n:
                raise ValueError(f"{path}: the frame of step {step} has {len(lines)} of its {n} atoms")
            yield DumpFrame(step, bounds, _rows(lines, header.split()[2:]))


def dump_index(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """The step and the atom count of every frame of a LAMMPS text dump, without parsing the atom lines.

    Parameters
    ----------
    path : str or pathlib.Path
        The dump.

    Returns
    -------
    tuple of numpy.ndarray
        (steps, atom counts), both int, one entry per frame (steps in LAMMPS steps).
    """
    steps, counts = [], []
    with open(path) as fh:
        for line in fh:
            if line.startswith("ITEM: TIMESTEP"):
                steps.append(int(fh.readline()))
            elif line.startswith("ITEM: NUMBER OF ATOMS"):
                counts.append(int(fh.readline()))
            elif line.startswith("ITEM: ATOMS"):
                for _ in itertools.islice(fh, counts[-1]):
                    pass
    return np.array(steps, dtype=int), np.array(counts, dtype=int)


def frame_times(steps, history) -> np.ndarray:
    """The simulated time of each LAMMPS step of a run whose time step changed along the way.

    Parameters
    ----------
    steps : array_like of int
        LAMMPS steps (e.g. the frames' ``ITEM: TIMESTEP``), steps, >= 0.
    history : sequence of (int, float, float)
        (first step, time at that step, time step) of each stretch of constant step, in order, the first
        starting at step 0; times in the run's time unit.

    Returns
    -------
    numpy.ndarray
        t = t_k + (step - s_k) dt_k of the last stretch k that starts at or before each step; the run's time unit.
    """
    starts = np.array([h[0] for h in history], dtype=int)
    steps = np.asarray(steps, dtype=int)
    k = np.searchsorted(starts, steps, side="right") - 1
    base = np.array([h[1] for h in history], dtype=float)
    dt = np.array([h[2] for h in history], dtype=float)
    return base[k] + (steps - starts[k]) * dt[k]


def frame_atoms(frame: DumpFrame, template: Atoms, velocity_scale: float = 1.0, info: dict | None = None) -> Atoms:
    """One dump frame as ASE Atoms in ASE units, its atoms taken from ``template`` by LAMMPS id (id k is row k-1).

    Parameters
    ----------
    frame : DumpFrame
        With ``id`` and ``x y z`` columns; ``vx vy vz``, ``type``, ``mass``, ``radius`` and ``omegax omegay
        omegaz`` are used when present.
    template : ase.Atoms
        The run's atoms in id order: symbols, masses and per-atom arrays (e.g. ``particle``) come from it.
    velocity_scale : float, optional
        Factor from the dump's velocity unit to ASE's (1/(sigma/tau) per Angstrom/ps = tau in ps for ``metal``).
    info : dict, optional
        Put into ``atoms.info`` (e.g. ``time``, in ASE time units).

    Returns
    -------
    ase.Atoms
        Positions (Angstrom = the run's length unit), masses (``mass`` column if any, else the template's),
        velocities x ``velocity_scale``, arrays ``id`` and, when dumped, ``type``, ``radius`` and ``omega``
        (the dump's units); ``info['step']`` and ``info`` given; the template's cell and pbc, no calculator.
    """
    c = frame.columns
    out = template[c["id"] - 1]
    out.calc, out.info = None, {"step": int(frame.step), **(info or {})}
    out.positions = np.column_stack([c["x"], c["y"], c["z"]])
    if "mass" in c:
        out.set_masses(c["mass"])
    if "vx" in c:
        out.set_velocities(velocity_scale * np.column_stack([c["vx"], c["vy"], c["vz"]]))
    out.arrays["id"] = c["id"]
    for name in ("type", "radius"):
        if name in c:
            out.arrays[name] = c[name]
    if "omegax" in c:
        out.arrays["omega"] = np.column_stack([c["omegax"], c["omegay"], c["omegaz"]])
    return out


def write_extxyz(path: str | Path, images: Iterable[Atoms]) -> int:
    """Write frames into one extended-XYZ file with ``ase.io.write``, atomically (no half-written file).

    Parameters
    ----------
    path : str or pathlib.Path
        The file (``.extxyz``: ``ase.io.read`` then knows the format from the name).
    images : iterable of ase.Atoms
        The frames, in any units (they are written as they are).

    Returns
    -------
    int
        Frames written, count.
    """
    import ase.io  # here, not at the top: ase.io costs ~0.3 s of every MPI rank's start-up (issue 29)
    n = 0
    with atomic_target(path) as tmp, open(tmp, "w") as fh:
        for atoms in images:
            ase.io.write(fh, atoms, format="extxyz")
            n += 1
    return n


def check_trajectory(trajectory) -> str:
    """A dump path as LAMMPS input (:func:`multiscale.lammps.lammps_path`), refused if it would be its own twin.

    Raises
    ------
    ParameterError
        LAMMPS syntax in the path, or the suffix ``.extxyz`` (the twin would overwrite the dump).
    """
    word = lammps_path("trajectory", trajectory)
    if Path(trajectory).suffix.lower() == ".extxyz":
        raise ParameterError("trajectory", str(trajectory), "a LAMMPS dump path not ending in .extxyz (its "
                                                            "extended-XYZ twin takes that name)")
    return word


def twin_path(trajectory: str | Path) -> Path:
    """The extended-XYZ twin of a dump: the same path with the suffix ``.extxyz`` (``traj.lammpstrj`` ->
    ``traj.extxyz``)."""
    return Path(trajectory).with_suffix(".extxyz")


def write_twin(trajectory: str | Path, template: Atoms, times_of: Callable[[np.ndarray], np.ndarray],
               velocity_scale: float = 1.0, info: dict | None = None) -> tuple[Path, np.ndarray]:
    """Write the extended-XYZ twin (:func:`twin_path`) of a dump, one :func:`frame_atoms` frame per snapshot.

    Parameters
    ----------
    trajectory : str or pathlib.Path
        The LAMMPS text dump.
    template : ase.Atoms
        The run's atoms in LAMMPS id order (see :func:`frame_atoms`).
    times_of : callable
        Maps an int array of LAMMPS steps to their simulated times, in ASE time units (tau, or sqrt(d/g)).
    velocity_scale : float, optional
        Factor from the dump's velocity unit to ASE's (see :func:`frame_atoms`).
    info : dict, optional
        Put into every frame's ``atoms.info`` besides ``step`` and ``time`` (e.g. ``units``).

    Returns
    -------
    tuple of (pathlib.Path, numpy.ndarray)
        The twin and the time of each frame (ASE time units), in file order.
    """
    times: list[float] = []

    def frames():
        for frame in read_dump(trajectory):
            times.append(float(times_of(np.array([frame.step]))[0]))
            yield frame_atoms(frame, template, velocity_scale, {"time": times[-1], **(info or {})})

    path = twin_path(trajectory)
    write_extxyz(path, frames())
    return path, np.array(times)


def run_trajectory(run_dir: str | Path, units: str) -> tuple[dict, Path]:
    """The result and the trajectory dump of a run folder (``multiscale collide|impact --out DIR --trajectory``).

    Parameters
    ----------
    run_dir : str or pathlib.Path
        The folder: ``result.json`` and the dump it names (looked for in the folder by its file name, so a moved
        folder still opens).
    units : str
        The unit system the result must state (``"lj"`` for a collision, ``"dem_reduced"`` for an impact).

    Returns
    -------
    tuple of (dict, pathlib.Path)
        The result as written (its own units) and the dump's path.

    Raises
    ------
    ParameterError
        No such folder or ``result.json``, a result of another stage, or no trajectory written.
    """
    folder = Path(check_path("run_dir", run_dir))
    try:
        result = read_json(folder / "result.json")
    except (OSError, ValueError):
        raise ParameterError("run_dir", str(folder), "a folder with the result.json of a run (--out DIR)") from None
    if not isinstance(result, dict) or result.get("units") != units:
        found = result.get("units") if isinstance(result, dict) else None
        raise ParameterError("run_dir", str(folder), f"the folder of a run in {units!r} units (its result.json "
                                                     f"says {found!r})")
    dump = folder / Path(result.get("trajectory") or "trajectory.lammpstrj").name
    if not dump.is_file():
        raise ParameterError("run_dir", str(folder), f"a run written with --trajectory (no {dump.name} in it)")
    return result, dump


def close_dump(eng, dump_id: str, trajectory: str | Path, every: int, steps: int, columns: str,
               modify: str = "sort id") -> None:
    """Close the dump ``dump_id`` (a frame every ``every`` steps) so that its file ends on the state at the stop,
    step ``steps``: off that schedule, the present state is appended as one more frame in the same ``columns`` and
    ``dump_modify`` options ``modify`` (LAMMPS ``write_dump ... modify MODIFY append yes``); engine units."""
    eng.command(f"undump {dump_id}")  # closes the file: every scheduled frame is on disk
    if steps % every:
        eng.command(f"write_dump all custom {lammps_path('trajectory', trajectory)} {columns} modify {modify} "
                    "append yes")


__all__ = ["INTEGER_COLUMNS", "LJ_NOTE", "DEM_NOTE", "DumpFrame", "read_dump", "dump_index", "frame_times",
           "frame_atoms", "write_extxyz", "check_trajectory", "twin_path", "write_twin", "run_trajectory",
           "close_dump"]
