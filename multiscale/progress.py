"""Progress of long runs: observers in ASE's ``dyn.attach(fn, interval)`` convention, and a terminal bar.

:func:`~multiscale.atomistic.thermalization.thermalize`, :func:`~multiscale.atomistic.collision.collide` and
:func:`~multiscale.mesoscale.impact.throw` take ``observer=fn`` and ``observe_every=k``: ``fn`` is called with a
:class:`Progress` every ``k`` steps (at the end of the first LAMMPS chunk at or after each multiple of ``k``: the
runs stop only between chunks; thermalize cuts its run into chunks of ``k``, collide and throw call at their stop
checks) and once more at the end. LAMMPS integrates; the observer runs in Python between chunks.
"""
from __future__ import annotations

import contextlib
import sys
from collections.abc import Callable
from dataclasses import dataclass

from tqdm import tqdm

from .errors import ParameterError, check_int

#: Default steps between observer calls.
DEFAULT_OBSERVE_EVERY = 1000


@dataclass(frozen=True)
class Progress:
    """Where a run stands, as given to an observer.

    Attributes
    ----------
    stage : str
        ``"thermalize"``, ``"collide"`` or ``"throw"``.
    step : int
        Steps run so far in this stage.
    time : float
        Simulated time so far, in ``units`` (tau for the atomistic stage, sqrt(d/g) for DEM).
    max_time : float
        The stage's time limit (it may stop earlier), same unit.
    units : str
        ``"lj"`` or ``"dem_reduced"``.
    done : bool
        True for the last call, at the end of the stage.
    """
    stage: str
    step: int
    time: float
    max_time: float
    units: str
    done: bool = False


class Observer:
    """A callable ``fn(progress)`` called at most once per ``every`` steps (and at the end).

    Parameters
    ----------
    fn : callable or None
        Called with a :class:`Progress`; None observes nothing.
    every : int
        Steps between calls, >= 1.

    Raises
    ------
    multiscale.errors.ParameterError
        ``fn`` is not callable or ``every`` is not a positive integer (before any run).
    """

    def __init__(self, fn: Callable[[Progress], object] | None, every: int = DEFAULT_OBSERVE_EVERY):
        if fn is not None and not callable(fn):
            raise ParameterError("observer", type(fn).__name__, "a callable taking a Progress, or None")
        self.fn, self.every = fn, check_int("observe_every", every, 1, None)
        self._next = self.every

    def __bool__(self) -> bool:
        return self.fn is not None

    def __call__(self, progress: Progress) -> None:
        """Pass ``progress`` on if ``every`` steps have gone by since the last call, or if it is the last."""
        if self.fn is None or not (progress.done or progress.step >= self._next):
            return
        self._next = (progress.step // self.every + 1) * self.every
        self.fn(progress)


def on_terminal(enabled: bool = True) -> bool:
    """Whether to show a progress bar: ``enabled`` and both standard output and standard error are terminals.

    Parameters
    ----------
    enabled : bool
        The caller's wish (the CLI: not ``--json``).

    Returns
    -------
    bool
        True only on an interactive terminal, so a pipe, a file or a JSON reader gets nothing extra.
    """
    return bool(enabled) and sys.stdout.isatty() and sys.stderr.isatty()


#: Whether runs of fresh processes report one line on stderr now and then (set by the command line when its output
#: is piped or logged, where there are no bars), and at most how often, s.
PROGRESS_LINES = {"on": False, "every": 30.0}


def progress_lines(on: bool) -> None:
    """Turn the piped-output progress lines of :class:`multiscale.runner.Runner` on or off (the CLI does this)."""
    PROGRESS_LINES["on"] = bool(on)


class TerminalBar:
    """A tqdm bar of simulated time for the command line, as an observer; off unless both standard output and
    standard error are terminals and ``enabled`` (the CLI passes ``not --json``), so nothing extra is printed to
    a pipe, a file or a JSON reader.

    Parameters
    ----------
    desc : str
        Label at the left of the bar.
    enabled : bool
        False: no bar, and the observer is None.
    """

    def __init__(self, desc: str, enabled: bool = True):
        self.desc = desc
        self.on = on_terminal(enabled)
        self._bar = None

    @property
    def observer(self) -> Callable[[Progress], None] | None:
        """The callable to give a run as ``observer``; None when the bar is off."""
        return self.update if self.on else None

    def update(self, progress: Progress) -> None:
        """Move the bar to ``progress.time`` of ``progress.max_time`` (its unit on the bar)."""
        if self._bar is None:
            self._bar = tqdm(total=progress.max_time, desc=f"{self.desc} ({progress.stage})", leave=False,
                             unit=" " + {"lj": "tau", "dem_reduced": "sqrt(d/g)"}.get(progress.units, ""),
                             bar_format="{l_bar}{bar}| {n:.3g}/{total:.3g}{unit} [{elapsed}<{remaining}]")
        elif self._bar.desc != f"{self.desc} ({progress.stage})":
            self._bar.reset(total=progress.max_time)
            self._bar.set_description(f"{self.desc} ({progress.stage})")
        self._bar.n = min(progress.time, progress.max_time)
        self._bar.refresh()

    def close(self) -> None:
        """Remove the bar from the terminal."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None


@contextlib.contextmanager
def terminal_bar(desc: str, enabled: bool = True):
    """A :class:`TerminalBar` for the length of a ``with`` block; yields its ``observer`` (None when off).

    Parameters
    ----------
    desc : str
        Label of the bar.
    enabled : bool
        False for no bar (e.g. ``--json``).
    """
    bar = TerminalBar(desc, enabled)
    try:
        yield bar.observer
    finally:
        bar.close()


class StepBar:
    """A tqdm bar over named steps, for work without a simulated clock (the bridge stage: fit, scale, damping
    table, checks, hand-off); off unless on a terminal and ``enabled``, as :class:`TerminalBar`.

    Parameters
    ----------
    desc : str
        Label at the left of the bar.
    steps : int
        How many steps :meth:`step` will announce.
    enabled : bool
        False: no bar (every call does nothing).
    """

    def __init__(self, desc: str, steps: int, enabled: bool = True):
        self._bar = tqdm(total=steps, desc=desc, leave=False, unit=" step") if on_terminal(enabled) else None
        self._started = False

    def step(self, name: str) -> None:
        """The previous step is done and ``name`` begins (shown beside the bar)."""
        if self._bar is not None:
            if self._started:
                self._bar.update(1)
            self._started = True
            self._bar.set_postfix_str(name)

    def close(self) -> None:
        """Remove the bar from the terminal."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None


__all__ = ["DEFAULT_OBSERVE_EVERY", "Progress", "Observer", "on_terminal", "PROGRESS_LINES", "progress_lines",
           "TerminalBar", "terminal_bar", "StepBar"]
