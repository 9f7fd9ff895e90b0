"""Package exceptions: one base, set-up errors apart from run errors.

``ParameterError`` is raised before any engine starts (it is a ``ValueError``, so callers may catch either);
``LammpsError`` wraps a failure inside LAMMPS and carries LAMMPS's own message.
"""
from __future__ import annotations

import math
from numbers import Integral, Real


class MultiscaleError(Exception):
    """Base of every error raised by :mod:`multiscale`."""


class ParameterError(MultiscaleError, ValueError):
    """A parameter is out of its allowed range or of the wrong kind (raised before any simulation starts)."""

    def __init__(self, name: str, value, allowed: str):
        self.name, self.value, self.allowed = name, value, allowed
        super().__init__(f"{name}={value!r} is not allowed: {name} must be {allowed}")


class LammpsError(MultiscaleError, RuntimeError):
    """LAMMPS failed; ``lammps_message`` is what LAMMPS said, ``output_dir`` where partial output was kept."""

    def __init__(self, lammps_message: str, context: str = "", output_dir: str | None = None):
        self.lammps_message, self.context, self.output_dir = lammps_message.strip(), context, output_dir
        text = f"LAMMPS failed{' during ' + context if context else ''}: {self.lammps_message}"
        if output_dir:
            text += f" (partial output kept in {output_dir})"
        super().__init__(text)


class SimulationError(MultiscaleError, RuntimeError):
    """A simulation ran but did not produce what it must (e.g. two bodies that never touched)."""


def check_real(name: str, value, lo: float | None = None, hi: float | None = None, *,
               lo_open: bool = False, hi_open: bool = False) -> float:
    """Return ``value`` as a finite float inside [lo, hi] (open ends as flagged) or raise ParameterError."""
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
    """Return ``value`` as an int inside [lo, hi] or raise ParameterError."""
    allowed = f"an integer in [{'-inf' if lo is None else lo}, {'inf' if hi is None else hi}]"
    if isinstance(value, bool) or not isinstance(value, Integral):
        raise ParameterError(name, value, allowed)
    x = int(value)
    if (lo is not None and x < lo) or (hi is not None and x > hi):
        raise ParameterError(name, value, allowed)
    return x


def check_reals(name: str, values, lo: float | None = None, hi: float | None = None, *,
                lo_open: bool = False, hi_open: bool = False) -> list[float]:
    """A number or a list of numbers, each checked by :func:`check_real`, returned sorted without repeats;
    an empty list is refused."""
    values = [values] if isinstance(values, Real) else list(values)
    out = sorted({check_real(name, v, lo, hi, lo_open=lo_open, hi_open=hi_open) for v in values})
    if not out:
        raise ParameterError(name, values, f"a non-empty list of numbers in [{lo}, {hi}]")
    return out
