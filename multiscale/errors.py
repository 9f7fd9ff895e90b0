"""Package exceptions: one base, set-up errors apart from run errors.

``ParameterError`` is raised before any engine starts (it is a ``ValueError``, so callers may catch either);
``LammpsError`` wraps a failure inside LAMMPS and carries LAMMPS's own message.
"""
from __future__ import annotations

import math
import os
from collections.abc import Iterable
from numbers import Integral, Real


class MultiscaleError(Exception):
    """Base of every error raised by :mod:`multiscale`."""


class ParameterError(MultiscaleError, ValueError):
    """A parameter is out of its allowed range or of the wrong kind (raised before any simulation starts).

    It is also a ``ValueError``, so callers may catch either.

    Parameters
    ----------
    name : str
        Name of the parameter, as the caller knows it.
    value : object
        The refused value, in the caller's units.
    allowed : str
        What would have been allowed, in words (e.g. ``"a finite number in (0.0, inf]"``).

    Attributes
    ----------
    name : str
        As given.
    value : object
        As given.
    allowed : str
        As given.
    """

    def __init__(self, name: str, value, allowed: str):
        self.name, self.value, self.allowed = name, value, allowed
        super().__init__(f"{name}={value!r} is not allowed: {name} must be {allowed}")

    def __reduce__(self):
        """Pickle by the constructor's arguments (an error raised in another process comes back whole)."""
        return type(self), (self.name, self.value, self.allowed)


class LammpsError(MultiscaleError, RuntimeError):
    """LAMMPS failed; carries LAMMPS's own message.

    Parameters
    ----------
    lammps_message : str
        What LAMMPS said (surrounding whitespace is stripped).
    context : str, optional
        What the package was doing (e.g. ``"start-up"``), named in the message.
    output_dir : str or None, optional
        Folder where partial output was kept, named in the message.

    Attributes
    ----------
    lammps_message : str
        What LAMMPS said, stripped.
    context : str
        As given.
    output_dir : str or None
        As given.
    """

    def __init__(self, lammps_message: str, context: str = "", output_dir: str | None = None):
        self.lammps_message, self.context, self.output_dir = lammps_message.strip(), context, output_dir
        text = f"LAMMPS failed{' during ' + context if context else ''}: {self.lammps_message}"
        if output_dir:
            text += f" (partial output kept in {output_dir})"
        super().__init__(text)

    def __reduce__(self):
        """Pickle by the constructor's arguments (an error raised in another process comes back whole)."""
        return type(self), (self.lammps_message, self.context, self.output_dir)


class SimulationError(MultiscaleError, RuntimeError):
    """A simulation ran but did not produce what it must (e.g. two bodies that never touched)."""


class WriteError(MultiscaleError, OSError):
    """Results were computed but a file could not be written (a full disk, a folder made read-only); ``rescue``
    names where the results were kept instead (None if even that failed)."""

    def __init__(self, failed: str, reason: str, rescue: str | None):
        self.failed, self.rescue = failed, rescue
        kept = f"the results are kept in {rescue}" if rescue else "the results could not be kept anywhere else"
        super().__init__(f"could not write {failed} ({reason}); {kept}")


def check_real(name: str, value, lo: float | None = None, hi: float | None = None, *,
               lo_open: bool = False, hi_open: bool = False) -> float:
    """Return a value as a finite float inside [lo, hi] (open ends as flagged) or raise ParameterError.

    Parameters
    ----------
    name : str
        Parameter name for the error message.
    value : object
        The value to check, in the caller's units; a real number (not a bool).
    lo : float or None, optional
        Lower bound, in the units of ``value``; None for none.
    hi : float or None, optional
        Upper bound, in the units of ``value``; None for none.
    lo_open : bool, optional
        Exclude ``lo`` itself.
    hi_open : bool, optional
        Exclude ``hi`` itself.

    Returns
    -------
    float
        ``value`` as a float, in the caller's units.

    Raises
    ------
    ParameterError
        If ``value`` is not a finite real number inside the bounds.
    """
    lo_b = "(" if lo_open else "["
    hi_b = ")" if hi_open else "]"
    allowed = f"a finite number in {lo_b}{'-inf' if lo is None else lo}, {'inf' if hi is None else hi}{hi_b}"
    if isinstance(value, bool) or not isinstance(value, Real) or not math.isfinite(float(value)):
        raise ParameterError(name, value, allowed)
    x = float(value)
    if lo is not None and (x < lo or (lo_open and x == lo)):
        raise ParameterError(name, value, allowed)
    if hi is not None and (x > hi or (hi_open and x == hi)):
        raise ParameterError(name, value, allowed)
    return x


def check_int(name: str, value, lo: int | None = None, hi: int | None = None) -> int:
    """Return a value as an int inside [lo, hi] or raise ParameterError.

    Parameters
    ----------
    name : str
        Parameter name for the error message.
    value : object
        The value to check; an integral number (not a bool).
    lo : int or None, optional
        Lower bound (inclusive); None for none.
    hi : int or None, optional
        Upper bound (inclusive); None for none.

    Returns
    -------
    int
        ``value`` as an int.

    Raises
    ------
    ParameterError
        If ``value`` is not an integer inside the bounds.
    """
    allowed = f"an integer in [{'-inf' if lo is None else lo}, {'inf' if hi is None else hi}]"
    if isinstance(value, bool) or not isinstance(value, Integral):
        raise ParameterError(name, value, allowed)
    x = int(value)
    if (lo is not None and x < lo) or (hi is not None and x > hi):
        raise ParameterError(name, value, allowed)
    return x


#: Significant digits with which run folders and files are named by a speed (``v{speed:.6g}``).
NAME_DIGITS = 6


def check_reals(name: str, values, lo: float | None = None, hi: float | None = None, *,
                lo_open: bool = False, hi_open: bool = False) -> list[float]:
    """Check a number or a sequence of distinct numbers with :func:`check_real`; return them sorted.

    Parameters
    ----------
    name : str
        Parameter name for the error message.
    values : float or iterable of float
        One number or several, in the caller's units.
    lo : float or None, optional
        Lower bound, in the units of ``values``; None for none.
    hi : float or None, optional
        Upper bound, in the units of ``values``; None for none.
    lo_open : bool, optional
        Exclude ``lo`` itself.
    hi_open : bool, optional
        Exclude ``hi`` itself.

    Returns
    -------
    list of float
        The checked values, sorted.

    Raises
    ------
    ParameterError
        If a value fails :func:`check_real`, if there is none (an empty list is refused), if a value repeats, or if
        two values print alike at :data:`NAME_DIGITS` significant digits (``1`` and ``1.0000001``): runs are named
        by their values, so such two would share a run folder.
    """
    if isinstance(values, Real):
        values = [values]
    elif isinstance(values, (str, bytes)) or not isinstance(values, Iterable):
        raise ParameterError(name, values, f"a number or a list of numbers in [{lo}, {hi}]")
    values = list(values)
    out = sorted(check_real(name, v, lo, hi, lo_open=lo_open, hi_open=hi_open) for v in values)
    for a, b in zip(out, out[1:], strict=False):
        if f"{a:.{NAME_DIGITS}g}" == f"{b:.{NAME_DIGITS}g}":
            what = "appears twice" if a == b else f"and {b!r} print alike ({a:.{NAME_DIGITS}g}) and would share a run"
            raise ParameterError(name, values, f"distinct values ({a!r} {what})")
    if not out:
        raise ParameterError(name, values, f"a non-empty list of numbers in [{lo}, {hi}]")
    return out


def check_path(name: str, value) -> str | os.PathLike:
    """Return ``value`` if it is a file-system path (str or os.PathLike, not empty); ParameterError naming
    ``name`` otherwise (a number or None where a folder was meant)."""
    if not isinstance(value, (str, os.PathLike)) or not os.fspath(value):
        raise ParameterError(name, value if value is None else type(value).__name__, "a path (str or os.PathLike)")
    return value


def check_items(name: str, values, kind: type, what: str) -> list:
    """``values`` as a list if it is a sequence (not text) of ``kind``; ParameterError naming ``name`` and ``what``
    (e.g. "the run dicts of a campaign") otherwise."""
    if isinstance(values, (str, bytes)) or not isinstance(values, Iterable):
        raise ParameterError(name, type(values).__name__, what)
    values = list(values)
    bad = next((v for v in values if not isinstance(v, kind)), None)
    if bad is not None:
        raise ParameterError(name, f"an item of type {type(bad).__name__}", what)
    return values


__all__ = ["NAME_DIGITS", "MultiscaleError", "ParameterError", "LammpsError", "SimulationError", "WriteError",
           "check_real", "check_int", "check_reals", "check_path", "check_items"]

