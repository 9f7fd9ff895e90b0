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
from pathlib import Path

from .errors import LammpsError, ParameterError

_MPI_LIBRARY = "libmpi.so.12"
_SAFE_WORD = re.compile(r"^[A-Za-z0-9_./+\-=:,@]+$")


def _mpi_library_candidates() -> list[Path]:
    roots = [sys.prefix, sys.base_prefix, site.getuserbase()]
    found = [Path(r) / "lib" / _MPI_LIBRARY for r in roots]
    try:  # wherever pip put the ``mpich`` distribution's files
        from importlib.metadata import PackageNotFoundError, distribution
        dist = distribution("mpich")
        found += [Path(dist.locate_file(f)) for f in (dist.files or []) if f.name == _MPI_LIBRARY]
    except (ImportError, PackageNotFoundError):
        pass
    return found


@functools.cache
def load():
    """Import and return the ``lammps`` Python module, preloading MPICH first. Raises LammpsError if impossible."""
    for path in _mpi_library_candidates():
        if path.is_file():
            ctypes.CDLL(str(path), mode=ctypes.RTLD_GLOBAL)
            break
    try:
        import lammps as lammps_module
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
    """Translate exceptions raised by LAMMPS inside the block into :class:`LammpsError` (chained ``from`` them)."""
    try:
        yield
    except Exception as err:  # noqa: BLE001 - only the engine's own plain Exception is translated, below
        if _is_lammps_exception(err):
            raise LammpsError(str(err), context=context,
                              output_dir=None if output_dir is None else str(output_dir)) from err
        raise


def new_instance(log_file: str | os.PathLike | None = None):
    """A fresh serial LAMMPS instance with screen output off and the given log file (or none)."""
    mod = load()
    log = "none" if log_file is None else lammps_word("log_file", str(log_file))
    with lammps_errors("start-up"):
        return mod.lammps(cmdargs=["-log", log, "-screen", "none", "-nocite"])


@functools.cache
def engine_info() -> dict:
    """LAMMPS version (YYYYMMDD int and the wheel's version string), installed packages, MPI flavour."""
    mod = load()
    lmp = new_instance()
    try:
        info = {"lammps_version": lmp.version(),
                "lammps_python_version": getattr(mod, "__version__", None),
                "packages": sorted(lmp.installed_packages),
                "has_mpi_support": bool(lmp.has_mpi_support)}
    finally:
        lmp.close()
    try:
        from importlib.metadata import version
        info["lammps_wheel"] = version("lammps")
    except ImportError:  # pragma: no cover
        pass
    return info


def number(x) -> str:
    """A float as LAMMPS input text: the shortest decimal that reads back to the same double (numpy scalars too)."""
    return repr(float(x))


def lammps_word(name: str, text: str) -> str:
    """Return ``text`` if it is safe as one LAMMPS word (no spaces, quotes, ``$``, ``#``, ``&``...), else raise."""
    if not isinstance(text, str) or not _SAFE_WORD.match(text):
        raise ParameterError(name, text, "one word of letters, digits and _ . / + - = : , @ (no spaces, quotes, "
                                         "$, # or &), because it is passed to LAMMPS")
    return text


class Engine:
    """A LAMMPS instance with every call translated into package errors.

    ``lmp`` may be an instance created elsewhere in this package (e.g. the one an ASE ``LAMMPSlib`` calculator holds).
    """

    def __init__(self, lmp, context: str = ""):
        self.lmp, self.context = lmp, context

    def command(self, *cmds: str) -> None:
        with lammps_errors(self.context):
            for cmd in cmds:
                self.lmp.command(cmd)

    def equal(self, name: str) -> float:
        """Value of an equal-style variable ``name``."""
        with lammps_errors(self.context):
            return float(self.lmp.extract_variable(name, None, 0))

    def gather(self, name: str, width: int = 3):
        """Per-atom double quantity ``name`` (x, v, omega, radius...) ordered by atom id, shape (N, width)."""
        import numpy as np
        with lammps_errors(self.context):
            return np.array(self.lmp.gather_atoms(name, 1, width), dtype=float).reshape(-1, width)

    def fix_rows(self, fix_id: str, first: int, stop: int, n_cols: int):
        """Rows ``first`` to ``stop - 1`` of the global array of fix ``fix_id`` (e.g. ``fix vector``)."""
        import numpy as np
        with lammps_errors(self.context):
            return np.array([[self.lmp.extract_fix(fix_id, 0, 2, i, j) for j in range(n_cols)]
                             for i in range(first, stop)], dtype=float).reshape(-1, n_cols)

    def run(self, n_steps: int, first: bool = True) -> None:
        """``run n_steps`` (subsequent chunks skip the set-up with ``pre no``)."""
        self.command(f"run {int(n_steps)}" + ("" if first else " pre no post no"))
