"""One runner for fresh-process work: every task in a new worker process, rebuilt after a dead worker, retried by
one policy, on local processes or Dask, with a progress bar.

LAMMPS instances are never reused inside a pooled process (DESIGN.md: ``finalize()`` there kills the next task),
so each task gets a fresh process (``max_tasks_per_child=1``, hence the ``spawn`` start method: scripts need the
``if __name__ == "__main__":`` guard). A local task writes a marker file holding its pid while it runs. A worker
that dies (killed, out of memory, a crash) breaks the pool, which also ends the other workers (SIGTERM: they unwind
and remove their markers): the pool is rebuilt, the task whose marker was left behind counts one attempt, and every
other task is resubmitted as it was. A task that raises is retried up to ``retries`` times, then reported as failed.
"""
from __future__ import annotations

import ast
import multiprocessing
import os
import signal
import sys
import tempfile
import threading
import time
from collections import deque
from collections.abc import Callable, Hashable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from pathlib import Path

from tqdm import tqdm

from .errors import MultiscaleError, ParameterError, SimulationError, check_int, check_real
from .io import write_atomic
from .progress import PROGRESS_LINES


@dataclass
class Outcome:
    """What became of one task: its ``key``, the returned ``value`` or the ``error`` text, and ``attempts``."""
    key: Hashable
    value: object = None
    error: str | None = None
    attempts: int = 1

    @property
    def ok(self) -> bool:
        """True when the task returned a value."""
        return self.error is None


@dataclass
class _Task:
    key: Hashable
    fn: Callable
    args: tuple
    marker: Path
    tries: int = 0


def _terminated(signum, frame):
    """SIGTERM in a worker (the pool ends the others when one dies): unwind, so the marker is removed."""
    raise SystemExit(128 + signum)


#: How often a worker looks whether the process that started it is still there, s.
ORPHAN_CHECK_SECONDS = 1.0


def _exit_when_orphaned(parent: int) -> None:
    """Worker side, a daemon thread: end this process once ``parent`` is gone (killed with SIGKILL, it could not
    stop its workers; an orphan would run its simulation to the end for nobody). LAMMPS holds no lock it needs."""
    while os.getppid() == parent:
        time.sleep(ORPHAN_CHECK_SECONDS)
    os._exit(1)


def _worker_start() -> None:
    """Worker initializer: Ctrl-C is the parent's to handle (it kills the running workers, :meth:`Runner.abort`);
    a worker that saw it too would print a traceback from wherever it waits. A worker whose parent dies ends
    itself within :data:`ORPHAN_CHECK_SECONDS`."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threading.Thread(target=_exit_when_orphaned, args=(os.getppid(),), daemon=True).start()


def _marked_call(marker: str, fn: Callable, args: tuple):
    """Worker side: hold ``marker`` (this process's pid) while ``fn(*args)`` runs. It stays behind only if the
    process dies without unwinding (SIGKILL, out of memory, a crash): a worker that the broken pool terminates
    (SIGTERM) removes it, so only the run that was in the dead worker counts an attempt."""
    write_atomic(marker, str(os.getpid()))
    signal.signal(signal.SIGTERM, _terminated)
    try:
        return fn(*args)
    finally:
        Path(marker).unlink(missing_ok=True)


def _is_main_test(test: ast.expr) -> bool:
    """Whether ``test`` holds ``__name__ == "__main__"`` (either way round, also inside ``and``/``or``: a false
    refusal would stop a guarded script, a missed one only leaves the workers' own check)."""
    for node in ast.walk(test):
        if isinstance(node, ast.Compare) and len(node.ops) == 1 and isinstance(node.ops[0], ast.Eq):
            sides = {type(x).__name__: x for x in (node.left, node.comparators[0])}
            name, const = sides.get("Name"), sides.get("Constant")
            if name is not None and const is not None and name.id == "__name__" and const.value == "__main__":
                return True
    return False


def unguarded_main_line() -> int | None:
    """The line of the main script's top level that led here outside an ``if __name__ == "__main__":`` block, or
    None (guarded, called from a function of an imported module only, an interactive session, an unreadable
    script). Spawned workers import the main script again: unguarded, each would start the study anew."""
    main = sys.modules.get("__main__")
    path = getattr(main, "__file__", None)
    spec_name = getattr(getattr(main, "__spec__", None), "name", None) or ""
    if spec_name == "__main__" or spec_name.endswith(".__main__"):  # python -m pkg: spawn does not import it again
        return None
    frame = sys._getframe(1)
    while frame is not None and not (frame.f_globals is getattr(main, "__dict__", None)
                                     and frame.f_code.co_name == "<module>"):
        frame = frame.f_back
    if frame is None or not path:
        return None
    try:
        tree = ast.parse(Path(path).read_text(encoding="utf-8"))
    except (OSError, SyntaxError, ValueError):
        return None
    line = frame.f_lineno
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and _is_main_test(node.test) and node.body[0].lineno <= line <= (
                node.body[-1].end_lineno or line):
            return None
    return line


#: Most worker processes accepted.
MAX_WORKERS = 1024
#: Seconds to wait for each killed worker to be reaped when a run is interrupted.
ABORT_JOIN_SECONDS = 5.0


#: Seconds to wait for a Dask scheduler to answer.
DASK_TIMEOUT = 30.0


def dask_client(address: str, timeout: float):
    """A Dask client of the scheduler at ``address``; ParameterError if dask is missing or nobody answers."""
    try:
        from dask.distributed import Client  # optional heavy dependency, imported only when asked for
    except ImportError as err:
        raise ParameterError("--dask-scheduler", address, "usable only with dask.distributed installed (pip "
                             "install 'dask[distributed]')") from err
    try:
        return Client(address, timeout=timeout)
    except (OSError, TimeoutError, ValueError) as err:
        raise ParameterError("--dask-scheduler", address, f"the address of a Dask scheduler that answers within "
                             f"{timeout:g} s (--dask-timeout); {type(err).__name__}: {err}") from None


def default_workers(n_tasks: int) -> int:
    """Worker processes for ``n_tasks`` tasks when none are asked for: one per core, no more than tasks.

    Parameters
    ----------
    n_tasks : int
        Number of tasks, count.

    Returns
    -------
    int
        min(cores, ``n_tasks``), at least 1 (also for no tasks).
    """
    return max(1, min(os.cpu_count() or 1, n_tasks))


class Runner:
    """Runs tasks, each in a fresh process, and yields their :class:`Outcome` as they finish.

    Parameters
    ----------
    workers : int, optional
        Local worker processes (default: one per core; :func:`default_workers` gives no more than the tasks).
        Ignored with ``dask_scheduler``.
    retries : int
        How many times a failed task is tried again (a dead worker counts as a failure of the tasks it held).
    dask_scheduler : str, optional
        Address of a Dask scheduler: tasks go to its workers (start them with ``--nthreads 1``, one LAMMPS per
        process); no markers there, and a task's function must not rely on this machine's files.
    progress : bool
        Show a tqdm progress bar (``desc`` its label).
    dask_timeout : float
        Seconds (> 0) to wait for the Dask scheduler to answer, and for a worker to appear while runs wait: a
        scheduler without workers for that long fails the iteration with a SimulationError.

    Notes
    -----
    ``submit`` may be called while iterating (a task's result can create new tasks). Use as a context manager, or
    call :meth:`close`.
    """

    def __init__(self, workers: int | None = None, *, retries: int = 0, dask_scheduler: str | None = None,
                 progress: bool = True, desc: str = "runs", dask_timeout: float = DASK_TIMEOUT):
        self.workers = None if workers is None else check_int("workers", workers, 1, MAX_WORKERS)
        self.retries = check_int("retries", retries, 0, 100)
        self.retried = 0
        self._pending: dict = {}
        self._ready: deque[Outcome] = deque()
        self._backlog: deque[_Task] = deque()  # tasks held back while the pool runs one at a time
        self._isolate = False
        self._count = 0
        self._client = self._pool = None
        self._dask_timeout = check_real("dask_timeout", dask_timeout, 0.0, None, lo_open=True)
        if dask_scheduler:
            self._client = dask_client(dask_scheduler, self._dask_timeout)
        if not dask_scheduler and (line := unguarded_main_line()) is not None:
            main = sys.modules["__main__"].__file__
            raise MultiscaleError(f"{main}, line {line}: runs start worker processes, which import the main script "
                                  "again; put the call under 'if __name__ == \"__main__\":' (nothing has run)")
        self._marker_dir = Path(tempfile.mkdtemp(prefix="multiscale-runner-"))
        self._bar = tqdm(total=0, desc=desc, unit="run", disable=not progress)
        self._desc, self._last_line, self._done = desc, time.monotonic(), 0

    # ------------------------------------------------------------------------------------------------ submission
    def submit(self, key: Hashable, fn: Callable, *args, marker: str | Path | None = None) -> None:
        """Queue ``fn(*args)`` under ``key``; ``marker`` names its running-marker file (default: a private one).

        The task starts at once if a worker is free (the local pool is created on the first submission). A failure
        of ``fn`` is not raised here: it comes back, after the retries, as a failed :class:`Outcome` when iterating.

        Parameters
        ----------
        key : hashable
            Names the task in its :class:`Outcome`.
        fn : callable
            The task; with local workers (``spawn``) it and ``args`` must be picklable (a module-level function).
        *args
            Its arguments.
        marker : path, optional
            File that holds the worker's pid while the task runs (local workers only); default
            ``task<n>.running`` in the runner's private folder.
        """
        self._count += 1
        marker = Path(marker) if marker is not None else self._marker_dir / f"task{self._count}.running"
        self._bar.total += 1
        self._bar.refresh()
        self._start(_Task(key, fn, args, marker))

    def _start(self, task: _Task) -> None:
        if self._isolate and self._pending:  # one task in the pool at a time: a death then names its task
            self._backlog.append(task)
            return
        if self._client is not None:
            # pure=False: a retried task must run again, not come back as the cached failed future
            fut = self._client.submit(task.fn, *task.args, pure=False)
        else:
            if self._pool is None:
                self.workers = self.workers or (os.cpu_count() or 1)
                self._pool = ProcessPoolExecutor(max_workers=self.workers, max_tasks_per_child=1,
                                                 initializer=_worker_start)
            fut = self._pool.submit(_marked_call, str(task.marker), task.fn, task.args)
        self._pending[fut] = task

    # ------------------------------------------------------------------------------------------------ completion
    def __iter__(self) -> Iterator[Outcome]:
        while self._pending or self._ready or self._backlog:
            if not self._pending and self._backlog:
                self._start(self._backlog.popleft())
            if not self._ready:
                self._collect(self._next_done())
            while self._ready:
                outcome = self._ready.popleft()
                self._bar.update()
                self._line()
                yield outcome

    def _line(self) -> None:
        """One line on stderr (piped output, :data:`~multiscale.progress.PROGRESS_LINES`): at most every ``every``
        seconds, and when the last task is done."""
        self._done += 1
        done, total, now = self._done, self._count, time.monotonic()
        if PROGRESS_LINES["on"] and (done >= total or now - self._last_line >= PROGRESS_LINES["every"]):
            self._last_line = now
            print(f"{self._desc}: {done}/{total} done", file=sys.stderr, flush=True)

    def _next_done(self):
        if self._client is not None:
            return self._next_dask_done()
        return next(iter(wait(list(self._pending), return_when=FIRST_COMPLETED).done))

    def _next_dask_done(self):
        """The next finished Dask future; waits as long as the scheduler has workers, and fails with a message
        once it has had none for ``dask_timeout`` seconds (a cluster whose only worker died never finishes)."""
        from dask.distributed import wait as dask_wait  # only reached when dask was imported above
        while True:
            try:
                done = dask_wait(list(self._pending), timeout=self._dask_timeout, return_when="FIRST_COMPLETED").done
            except TimeoutError:
                done = set()
            if done:
                return next(iter(done))
            if not self._client.scheduler_info().get("workers"):
                raise SimulationError(f"the Dask scheduler {self._client.scheduler.address} has had no worker for "
                                      f"{self._dask_timeout:g} s (--dask-timeout) with {len(self._pending)} runs "
                                      f"waiting: start workers (dask worker <address> --nthreads 1) and run again "
                                      f"(finished runs are kept)")

    def _collect(self, fut) -> None:
        task = self._pending.pop(fut)
        try:
            self._ready.append(Outcome(task.key, fut.result(), attempts=task.tries + 1))
        except BrokenProcessPool as err:
            self._rebuild(task, err)
        except Exception as err:  # noqa: BLE001 - any failure of one task is its outcome, not fatal to the others
            self._failed(task, f"{type(err).__name__}: {err}")

    def _failed(self, task: _Task, error: str) -> None:
        if task.tries < self.retries:
            task.tries += 1
            self.retried += 1
            self._start(task)
        else:
            self._ready.append(Outcome(task.key, error=error, attempts=task.tries + 1))

    def _rebuild(self, first: _Task, err: BaseException) -> None:
        """A worker died and the pool failed every future: keep what had finished, count an attempt for each task
        that was in a worker (its marker is left), resubmit the rest as they were. A worker that died before it
        wrote its marker (while starting: a module that no longer imports) leaves none: the pool then runs one
        task at a time from here on, so that the next such death names its task (which pays an attempt) and a pool
        that keeps dying ends when every such task has run out of retries."""
        lost = [first]
        for fut, task in list(self._pending.items()):
            if fut.done() and not fut.cancelled() and fut.exception() is None:
                self._ready.append(Outcome(task.key, fut.result(), attempts=task.tries + 1))
            else:
                lost.append(task)
        self._pending.clear()
        self._pool.shutdown(wait=True, cancel_futures=True)  # the terminated workers have removed their markers
        self._pool = None
        dead = {id(task) for task in lost if task.marker.is_file()}
        if not dead and self._isolate:  # one task in flight: it is the one whose worker died
            dead = {id(task) for task in lost}
        self._isolate = self._isolate or not dead
        for task in lost:
            if id(task) in dead:
                task.marker.unlink(missing_ok=True)
                self._failed(task, f"its worker process died ({err})")
            else:
                self._start(task)

    # ------------------------------------------------------------------------------------------------ clean-up
    def abort(self) -> None:
        """Stop at once (Ctrl-C): kill the local workers (LAMMPS inside them would only see a signal when its
        current command returns) and drop the queued tasks. Finished tasks stay committed; the markers left behind
        are a dead process's, which a resumed study removes."""
        if self._pool is None:
            return
        # every worker of this process's pool (idle ones too: the pool would feed them the queued tasks), never a
        # stale marker's unrelated pid
        for proc in multiprocessing.active_children():
            proc.kill()
        for proc in multiprocessing.active_children():
            proc.join(ABORT_JOIN_SECONDS)
        self._pool.shutdown(wait=False, cancel_futures=True)
        self._pool, self._pending = None, {}
        self._backlog.clear()

    def close(self) -> None:
        """Shut the pool (or the Dask client) down and remove the private marker folder."""
        if self._pool is not None:
            self._pool.shutdown()
        if self._client is not None:
            self._client.close()
        self._bar.close()
        for p in self._marker_dir.glob("*"):
            p.unlink(missing_ok=True)
        self._marker_dir.rmdir()

    def __enter__(self) -> Runner:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is not None and issubclass(exc_type, KeyboardInterrupt):
            self.abort()
        self.close()


__all__ = ["DASK_TIMEOUT", "dask_client", "MAX_WORKERS", "ORPHAN_CHECK_SECONDS", "Outcome", "Runner", "default_workers"]
