"""The only place that loads LAMMPS, creates LAMMPS instances and turns LAMMPS failures into :class:`LammpsError`.

The PyPI wheel ``lammps[mpi]`` links against MPICH's ``libmpi.so.12``, which pip puts in ``<prefix>/lib`` where the
dynamic loader does not look; :func:`load` preloads it with ``RTLD_GLOBAL`` before ``import lammps``.
"""
from __future__ import annotations

import contextlib
import ctypes
import functools
import os
import re
import site
import sys
from importlib.metadata import PackageNotFoundError, distribution, version
from pathlib import Path

import numpy as np

from .errors import LammpsError, ParameterError, check_path

_MPI_LIBRARY = "libmpi.so.12"
_SAFE_WORD = re.compile(r"^[A-Za-z0-9_./+\-=:,@]+$")
#: The LAMMPS library constants the engine uses (``lammps.LMP_*``; the module is imported only after the MPI preload).
_STYLE_GLOBAL, _SIZE_COLS, _VAR_VECTOR = 0, 5, 2


def _mpi_library_candidates() -> list[Path]:
    roots = [sys.prefix, sys.base_prefix, site.getuserbase()]
    found = [Path(r) / "lib" / _MPI_LIBRARY for r in roots]
    try:  # wherever pip put the ``mpich`` distribution's files
        dist = distribution("mpich")
        found += [Path(dist.locate_file(f)) for f in (dist.files or []) if f.name == _MPI_LIBRARY]
    except (ImportError, PackageNotFoundError):
        pass
    return found


@functools.cache
def load():
    """Import and return the ``lammps`` Python module, preloading MPICH first (cached).

    Returns
    -------
    module
        The ``lammps`` Python module.

    Raises
    ------
    LammpsError
        If the module cannot be imported (``pip install 'lammps[mpi]'``).
    """
    for path in _mpi_library_candidates():
        if path.is_file():
            ctypes.CDLL(str(path), mode=ctypes.RTLD_GLOBAL)
            break
    try:
        import lammps as lammps_module  # only here: after the MPICH preload above
    except ImportError as err:
        raise LammpsError(str(err), context="import of the lammps module (pip install 'lammps[mpi]')") from err
    return lammps_module


def _is_lammps_exception(err: BaseException) -> bool:
    # The LAMMPS Python module raises plain ``Exception`` (or MPIAbortException) with LAMMPS's error text.
    mod = load()
    abort = getattr(getattr(mod, "core", mod), "MPIAbortException", ())
    return type(err) is Exception or (bool(abort) and isinstance(err, abort))


@contextlib.contextmanager
def lammps_errors(context: str = "", output_dir: str | os.PathLike | None = None):
    """Context manager that translates exceptions raised by LAMMPS inside the block into :class:`LammpsError`.

    Only the engine's own exceptions (plain ``Exception`` or ``MPIAbortException``) are translated, chained ``from``
    them; any other exception passes through unchanged.

    Parameters
    ----------
    context : str, optional
        What the block does, named in the error message.
    output_dir : str or os.PathLike or None, optional
        Folder where partial output is kept, named in the error message.

    Raises
    ------
    LammpsError
        If LAMMPS raised inside the block.
    """
    try:
        yield
    except Exception as err:  # noqa: BLE001 - only the engine's own plain Exception is translated, below
        if _is_lammps_exception(err):
            raise LammpsError(str(err), context=context,
                              output_dir=None if output_dir is None else str(output_dir)) from err
        raise


def new_instance(log_file: str | os.PathLike | None = None):
    """A fresh serial LAMMPS instance with screen output off and the given log file (or none).

    Parameters
    ----------
    log_file : str or os.PathLike or None, optional
        LAMMPS log file; None for no log. It must be one safe LAMMPS word (:func:`lammps_word`).

    Returns
    -------
    lammps.lammps
        The instance (``-log``, ``-screen none``, ``-nocite``); its unit style is whatever the caller sets next.

    Raises
    ------
    ParameterError
        If ``log_file`` is not a safe LAMMPS word.
    LammpsError
        If LAMMPS cannot be imported or started.
    """
    mod = load()
    log = "none" if log_file is None else lammps_path("log_file", log_file, quoted=False)
    with lammps_errors("start-up"):
        return mod.lammps(cmdargs=["-log", log, "-screen", "none", "-nocite"])


@functools.cache
def engine_info() -> dict:
    """LAMMPS version, installed packages and MPI support, from a throw-away instance (cached).

    Returns
    -------
    dict
        ``lammps_version`` (YYYYMMDD int), ``lammps_python_version``, ``packages`` (sorted list of str),
        ``has_mpi_support`` (bool) and, when the wheel's metadata is found, ``lammps_wheel`` (its version string).

    Raises
    ------
    LammpsError
        If LAMMPS cannot be imported or started.
    """
    mod = load()
    lmp = new_instance()
    try:
        info = {"lammps_version": lmp.version(),
                "lammps_python_version": getattr(mod, "__version__", None),
                "packages": sorted(lmp.installed_packages),
                "has_mpi_support": bool(lmp.has_mpi_support)}
    finally:
        lmp.close()
    with contextlib.suppress(PackageNotFoundError):  # a LAMMPS built from source has no wheel metadata
        info["lammps_wheel"] = version("lammps")
    return info


def number(x) -> str:
    """A float as LAMMPS input text: the shortest decimal that reads back to the same double.

    Parameters
    ----------
    x : float
        The number (numpy scalars too), in the engine's units.

    Returns
    -------
    str
        ``repr(float(x))``.
    """
    return repr(float(x))


def lammps_word(name: str, text: str) -> str:
    """Return text unchanged if it is safe as one LAMMPS word (no spaces, quotes, ``$``, ``#``, ``&``...).

    Parameters
    ----------
    name : str
        Parameter name for the error message.
    text : str
        The word: letters, digits and ``_ . / + - = : , @`` only.

    Returns
    -------
    str
        ``text``.

    Raises
    ------
    ParameterError
        If ``text`` is not a string or holds any other character.
    """
    if not isinstance(text, str) or not _SAFE_WORD.match(text):
        raise ParameterError(name, text, "one word of letters, digits and _ . / + - = : , @ (no spaces, quotes, "
                                         "$, # or &), because it is passed to LAMMPS")
    return text


#: Most atom-steps (atoms x steps) of one LAMMPS ``run`` call made by :meth:`Engine.run`: about a second of one
#: core (the atomistic stage runs ~4.5e6 atom-steps/s, the DEM ~4e6 sphere-steps/s), so Ctrl-C, which Python acts
#: on only between LAMMPS calls, ends a long run within about a second (a 100,000-step thermostat took 49 s).
INTERRUPT_ATOM_STEPS = 4_000_000
#: Fewest steps of one such call (tiny systems: no point in cutting finer).
INTERRUPT_MIN_STEPS = 100
#: Characters a path may not hold where it goes into a LAMMPS command (quotes, variables, comments, continuation).
_PATH_REFUSED = set("\"'$#&\n\r\0")


def lammps_path(name: str, path, quoted: bool = True) -> str:
    """A file path as LAMMPS input: double-quoted (spaces allowed) for a command, or as it is for the command line.

    Parameters
    ----------
    name : str
        The user's name for the path, for the error message (e.g. ``--out``).
    path : str or os.PathLike
        The path.
    quoted : bool
        Quote it for a LAMMPS command (``dump ... "my dir/t.lammpstrj"``); False for the ``-log`` command-line
        argument, which is passed as it is.

    Returns
    -------
    str

    Raises
    ------
    ParameterError
        Not a path (str or os.PathLike), or a quote, ``$``, ``#``, ``&`` or a line break in it (LAMMPS would read
        them as syntax).
    """
    text = os.fspath(check_path(name, path))
    if not isinstance(text, str) or not text or set(text) & _PATH_REFUSED:
        raise ParameterError(name, text, "a path without quotes, $, #, & or line breaks (it is passed to LAMMPS; "
                                         "spaces are fine)")
    return f'"{text}"' if quoted and " " in text else text


class Engine:
    """A LAMMPS instance with every call translated into package errors.

    Values go in and come out in the instance's own unit style (``units metal`` or ``units lj`` in this package).

    Parameters
    ----------
    lmp : lammps.lammps
        The instance; it may be one created elsewhere in this package (e.g. the one an ASE ``LAMMPSlib`` calculator
        holds).
    context : str, optional
        What the instance is for, named in every :class:`LammpsError` it raises.

    Attributes
    ----------
    lmp : lammps.lammps
        As given.
    context : str
        As given.
    """

    def __init__(self, lmp, context: str = ""):
        self.lmp, self.context = lmp, context

    def close(self) -> None:
        """Close the LAMMPS instance (a second call does nothing)."""
        with lammps_errors(self.context):
            self.lmp.close()

    def __enter__(self) -> Engine:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def command(self, *cmds: str) -> None:
        """Run LAMMPS input commands, one after the other.

        Parameters
        ----------
        *cmds : str
            One LAMMPS command each (values in the engine's units).

        Raises
        ------
        LammpsError
            If LAMMPS refuses a command.
        """
        with lammps_errors(self.context):
            for cmd in cmds:
                self.lmp.command(cmd)

    def equal(self, name: str) -> float:
        """Value of an equal-style variable.

        Parameters
        ----------
        name : str
            Name of the LAMMPS equal-style variable.

        Returns
        -------
        float
            Its value, in the engine's units.

        Raises
        ------
        LammpsError
            If LAMMPS cannot evaluate it.
        """
        with lammps_errors(self.context):
            return float(self.lmp.extract_variable(name, None, 0))

    def gather(self, name: str, width: int = 3):
        """Per-atom double quantity of all atoms, ordered by atom id.

        Parameters
        ----------
        name : str
            LAMMPS per-atom property (``x``, ``v``, ``omega``, ``radius``...).
        width : int, optional
            Values per atom (3 for vectors, 1 for scalars).

        Returns
        -------
        numpy.ndarray
            Shape (N, width), in the engine's units.

        Raises
        ------
        LammpsError
            If LAMMPS cannot gather it.
        """
        with lammps_errors(self.context):
            return np.array(self.lmp.gather_atoms(name, 1, width), dtype=float).reshape(-1, width)

    def fix_rows(self, fix_id: str, first: int, stop: int, n_cols: int):
        """Rows of the global array of a fix (e.g. ``fix vector``).

        Parameters
        ----------
        fix_id : str
            ID of the LAMMPS fix.
        first : int
            First row, 0-based.
        stop : int
            One past the last row.
        n_cols : int
            Number of columns to read.

        Returns
        -------
        numpy.ndarray
            Rows ``first`` to ``stop - 1``, shape (stop - first, n_cols), in the engine's units.

        Raises
        ------
        LammpsError
            If LAMMPS cannot extract them.

        Notes
        -----
        Each column is read whole through a vector-style variable ``ms_rows_<fix>_<column>``, one library call
        per column: element by element (``extract_fix`` per value) cost ~5 us a value, 15 of the 22 s of a
        hand-off's ``--verify``.
        """
        with lammps_errors(self.context):
            columns = self.lmp.extract_fix(fix_id, _STYLE_GLOBAL, _SIZE_COLS)  # 0: the fix holds a global vector
            cols = []
            for j in range(1, n_cols + 1):  # a whole column per call, through a vector-style variable of its own
                name = f"ms_rows_{fix_id}_{j}"  # (LAMMPS keeps a vector variable's values for the step it was read)
                self.lmp.command(f"variable {name} vector f_{fix_id}" + (f"[{j}]" if columns else ""))
                cols.append(np.array(self.lmp.extract_variable(name, None, _VAR_VECTOR), dtype=float))
            if stop > len(cols[0]):
                raise LammpsError(f"fix {fix_id} holds {len(cols[0])} rows, not the {stop} asked for", self.context)
            return np.column_stack(cols)[first:stop].reshape(-1, n_cols)

    def gather_concat(self, name: str, width: int = 3, integer: bool = False):
        """Per-atom quantity of the atoms that exist now, in LAMMPS's own order (gather ``id`` alongside to map
        them: after atoms were deleted ids are no longer 1..N).

        Parameters
        ----------
        name : str
            LAMMPS per-atom property (``id``, ``x``, ``v``, ``f``, ``omega``...).
        width : int, optional
            Values per atom.
        integer : bool, optional
            An integer property (``id``, ``type``).

        Returns
        -------
        numpy.ndarray
            Shape (N, width) (or (N,) for width 1), int or float, in the engine's units.
        """
        with lammps_errors(self.context):
            raw = self.lmp.gather_atoms_concat(name, 0 if integer else 1, width)
        out = np.asarray(raw, dtype=int if integer else float)
        return out if width == 1 else out.reshape(-1, width)

    def gather_custom(self, name: str, width: int):
        """A per-atom array of a ``fix property/atom`` (``d2_<name>``, ``width`` columns) of the atoms that exist
        now, with their ids, in LAMMPS's own order: (ids shape (N,), values shape (N, width)), engine units."""
        name = lammps_word("name", name)
        with lammps_errors(self.context):
            ids = np.asarray(self.lmp.gather_atoms_concat("id", 0, 1), dtype=int)
            raw = self.lmp.gather_concat(f"d2_{name}", 1, width)
        return ids, np.asarray(raw, dtype=float).reshape(-1, width)

    def gather_compute(self, compute_id: str, width: int = 1):
        """Per-atom values of compute ``compute_id`` of all atoms, ordered by atom id (width 1: shape (N,))."""
        with lammps_errors(self.context):
            return np.asarray(self.lmp.gather(f"c_{compute_id}", 1, width), dtype=float)

    def scatter(self, name: str, values, width: int = 1, integer: bool = False) -> None:
        """Set a per-atom quantity of all atoms, ordered by atom id (``values`` of shape (N,) or (N, width), in the
        engine's units)."""
        v = np.ascontiguousarray(values, dtype=np.int32 if integer else float).ravel()
        kind = ctypes.c_int if integer else ctypes.c_double
        with lammps_errors(self.context):
            self.lmp.scatter_atoms(name, 0 if integer else 1, width, (kind * v.size)(*v.tolist()))

    def create_atoms(self, positions, velocities) -> int:
        """Create one type-1 atom per row of ``positions`` (ids 1..N) with ``velocities`` (engine units); returns
        how many LAMMPS created (those outside the box are not)."""
        x = np.ascontiguousarray(positions, dtype=float)
        n = len(x)
        with lammps_errors(self.context):
            return int(self.lmp.create_atoms(n, list(range(1, n + 1)), [1] * n, x.ravel().tolist(),
                                             np.ascontiguousarray(velocities, dtype=float).ravel().tolist()))

    def natoms(self) -> int:
        """How many atoms the instance holds now."""
        with lammps_errors(self.context):
            return int(self.lmp.get_natoms())

    def thermo(self, keyword: str) -> float:
        """The current value of a thermo keyword (e.g. ``pe``), engine units."""
        with lammps_errors(self.context):
            return float(self.lmp.get_thermo(keyword))

    def box(self) -> tuple:
        """(lower corner, upper corner) of the simulation box, engine units."""
        with lammps_errors(self.context):
            lo, hi = self.lmp.extract_box()[:2]
        return tuple(lo), tuple(hi)

    def has_style(self, kind: str, name: str) -> bool:
        """Whether the instance knows style ``name`` of ``kind`` (``pair``, ``fix``, ...): built in or loaded by a
        plugin (a failed ``plugin load`` raises nothing: ask this after it)."""
        with lammps_errors(self.context):
            return bool(self.lmp.has_style(kind, name))

    def run(self, n_steps: int, first: bool = True) -> None:
        """``run n_steps`` (subsequent chunks skip the set-up with ``pre no``), as LAMMPS runs of at most
        :data:`INTERRUPT_ATOM_STEPS` atom-steps each (about a second on one core): Python sees Ctrl-C only between
        LAMMPS calls, and a run continued with ``pre no post no`` is the same trajectory as one long run.

        Parameters
        ----------
        n_steps : int
            Number of time steps (each of the engine's ``timestep``, engine time units).
        first : bool, optional
            True for the first chunk of a run; False adds ``pre no post no`` to skip set-up and summary.

        Raises
        ------
        LammpsError
            If the run fails.
        """
        n_steps = int(n_steps)
        chunk = max(INTERRUPT_MIN_STEPS, INTERRUPT_ATOM_STEPS // max(self.natoms(), 1))
        done = 0
        while True:  # (run 0 too: one call)
            n = min(chunk, n_steps - done)
            self.command(f"run {n}" + ("" if first and done == 0 else " pre no post no"))
            done += n
            if done >= n_steps:
                return


__all__ = ["INTERRUPT_ATOM_STEPS", "INTERRUPT_MIN_STEPS",
           "lammps_path", "load", "lammps_errors", "new_instance", "engine_info", "number", "lammps_word", "Engine"]
