"""One scaffold for every resumable study (sweeps, campaigns, the trade-off study, the pipeline): the folder held by
one process (:class:`~multiscale.lock.FolderLock`), leftovers of killed writes and of dead workers removed when it
is taken, a folder made with other settings refused, jobs run in fresh processes with retries
(:class:`~multiscale.runner.Runner`) whose failures leave an error file beside their runs, and results that cannot
be written kept elsewhere (:func:`~multiscale.io.rescued`). What a study computes, and how it names its runs and
records, stays with the study; how it runs them is here.
"""
from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Hashable, Iterable
from dataclasses import dataclass, field
from pathlib import Path

from .errors import MultiscaleError, ParameterError, check_path
from .io import remove_temporaries, rescued, write_json
from .lock import FolderLock, process_start
from .provenance.records import source_hash
from .runner import DASK_TIMEOUT, Outcome, Runner, default_workers


def _coded(fn: Callable, *args):
    """Worker side: ``fn(*args)`` with the sha256 of the package sources this very process runs."""
    return source_hash(), fn(*args)


@dataclass(frozen=True)
class Job:
    """One task of a study: ``fn(*args)`` in a fresh process, under ``key``.

    Attributes
    ----------
    key : hashable
        Names the job among the study's.
    fn : callable
        A module-level function (it is pickled to a spawned worker).
    args : tuple
        Its arguments.
    marker : path or None
        The file that holds the worker's pid while the job runs (None: a private one).
    fails : tuple of (path or None, dict)
        What a failure of the job leaves, run by run: an error file (or None) and what it says besides ``error``
        and ``attempts`` (a thermalisation that fails fails every collision that waits for it).
    clears : tuple of path
        Error files of earlier failures that a success removes.
    data : object
        What the study keeps with the job for ``then`` (this process only; never sent to the worker).
    """
    key: Hashable
    fn: Callable
    args: tuple = ()
    marker: Path | None = None
    fails: tuple = ()
    clears: tuple = ()
    data: object = None


class More(list):
    """Jobs that a job's success makes (returned by ``then`` in :meth:`Study.execute`: run them, keep no value)."""


@dataclass
class Execution:
    """What :meth:`Study.execute` did: ``done`` (job, value) in the order they finished, ``failed`` (one dict per
    failed run, as written to its error file) and ``retried`` (attempts after a failure or a dead worker)."""
    done: list = field(default_factory=list)
    failed: list = field(default_factory=list)
    retried: int = 0


def _importing_main_in_worker() -> bool:
    """Whether this is a spawned worker process running the user's script as ``__mp_main__`` (a script without
    the ``__main__`` guard starts its study again in every worker, which then waits on the parent's lock)."""
    # the flag multiprocessing's own spawn check reads while a child re-imports the main module (_inheriting)
    return bool(getattr(multiprocessing.current_process(), "_inheriting", False))


class Study:
    """A study's folder, held while the ``with`` block runs.

    Parameters
    ----------
    out : path
        The folder (created if needed).
    command : str
        What holds it (``"multiscale sweep"``), named to a second process that tries.
    flag : str, optional
        The user's name for the folder, named in refusals.

    Raises
    ------
    multiscale.errors.ParameterError
        Another live process holds the folder, or it cannot be created or written.
    """

    def __init__(self, out: str | Path, command: str, flag: str = "--out"):
        self.out, self.command, self.flag = Path(check_path(flag.lstrip("-") or "out", out)), command, flag
        self._lock = FolderLock(self.out, command, flag)

    def __enter__(self) -> Study:
        if _importing_main_in_worker():
            raise MultiscaleError(f"{self.command} was started by a worker process importing your script: put the "
                                  "call under 'if __name__ == \"__main__\":' (worker processes are spawned and "
                                  "import the main module again)")
        self.code = source_hash()  # the sources this process runs: its workers must run the same
        self._lock.acquire()
        remove_temporaries(self.out)
        return self

    def __exit__(self, *exc) -> None:
        self._lock.release()

    def remove_dead_markers(self, pattern: str) -> list[Path]:
        """Remove the running markers (files holding a pid) matching ``pattern`` under the folder whose process is
        gone (a killed study's workers); those of live processes stay. Returns what was removed."""
        gone = []
        for marker in self.out.glob(pattern):
            pid = marker.read_text().strip() if marker.is_file() else ""
            if not pid.isdigit() or process_start(int(pid)) is None:
                marker.unlink(missing_ok=True)
                gone.append(marker)
        return gone

    def refuse_changed(self, old: dict, new: dict, what: str, keys=None) -> None:
        """Refuse the folder if ``old`` (settings found there) differs from ``new`` in any of ``keys`` (default: the
        keys both have; a missing key counts as None), naming them: ``what`` says what was made with them
        (``"sweep"``, ``"finished runs (s1_v1.json)"``)."""
        keys = [k for k in old if k in new] if keys is None else keys
        changed = sorted(k for k in keys if old.get(k) != new.get(k))
        if changed:
            raise ParameterError(self.flag, str(self.out), f"a folder whose {what} were made with the same settings "
                                 f"(they differ in {', '.join(changed)}); use another {self.flag}")

    def rescue(self, what: str, results):
        """The block's writes, with ``results`` kept in the system's temporary folder if one fails
        (:func:`multiscale.io.rescued`)."""
        return rescued(what, results)

    def execute(self, jobs: Iterable[Job], *, then: Callable | None = None, workers: int | None = None,
                retries: int = 0, progress: bool = True, desc: str = "runs", dask_scheduler: str | None = None,
                dask_timeout: float = DASK_TIMEOUT) -> Execution:
        """Run ``jobs`` in fresh processes (:class:`~multiscale.runner.Runner`), each retried ``retries`` times.

        ``then(job, value)``, if given, is called in this process as each job succeeds: it returns the value kept in
        ``done`` (a summary after committing the run's record), or :class:`More` jobs to run (a thermalised pair's
        collisions). A job that fails every attempt writes each of its ``fails`` as ``{... , error, attempts}`` to its
        error file; one that succeeds removes its ``clears``. A job whose worker ran other package sources than this
        process (they were edited while the study ran) fails: its result is not taken. Local markers only (none with
        Dask).
        """
        jobs = list(jobs)
        run = Execution()
        if not jobs:
            return run
        with Runner(workers or default_workers(len(jobs)), retries=retries, progress=progress, desc=desc,
                    dask_scheduler=dask_scheduler, dask_timeout=dask_timeout) as runner:
            waiting = {}
            for job in jobs:
                waiting[job.key] = job
                runner.submit(job.key, _coded, job.fn, *job.args, marker=None if dask_scheduler else job.marker)
            for outcome in runner:
                job = waiting.pop(outcome.key)
                if outcome.ok and outcome.value[0] != getattr(self, "code", outcome.value[0]):
                    outcome = Outcome(outcome.key, error="its worker ran other package sources than this study "
                                                         "(they were edited while it ran): not taken; run again",
                                      attempts=outcome.attempts)
                if not outcome.ok:
                    self._fail(job, outcome, run)
                    continue
                outcome.value = outcome.value[1]
                for path in job.clears:
                    Path(path).unlink(missing_ok=True)
                value = then(job, outcome.value) if then is not None else outcome.value
                if isinstance(value, More):
                    for new in value:
                        waiting[new.key] = new
                        runner.submit(new.key, _coded, new.fn, *new.args,
                                      marker=None if dask_scheduler else new.marker)
                    continue
                run.done.append((job, value))
            run.retried = runner.retried
        return run

    @staticmethod
    def _fail(job: Job, outcome, run: Execution) -> None:
        for path, what in job.fails or ((None, {}),):
            failure = dict(what, error=outcome.error, attempts=outcome.attempts)
            if path is not None:
                write_json(path, failure)
            run.failed.append(failure)


__all__ = ["Job", "More", "Execution", "Study"]
