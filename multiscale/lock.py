"""One process owns an output folder: a lock file with its pid, process start time, host and command, taken with
``O_EXCL``; a second process is refused at once, naming the holder; a stale lock left by a dead process is taken
over, and says so (Snakemake-style directory locks)."""
from __future__ import annotations

import datetime
import json
import os
import socket
import sys
from pathlib import Path

from .errors import ParameterError

#: Name of the lock file inside a locked folder.
LOCK_NAME = ".multiscale.lock"


def process_start(pid: int) -> str | None:
    """Start time of process ``pid`` (clock ticks since boot, from ``/proc``), or None when there is no such process;
    with the pid it names a process uniquely (pids are reused)."""
    try:
        stat = Path(f"/proc/{int(pid)}/stat").read_text()
    except (OSError, ValueError):
        return None
    return stat.rsplit(")", 1)[1].split()[19]


def alive(holder: dict) -> bool:
    """Whether the process that wrote lock content ``holder`` still runs (another host's holder counts as alive:
    its pid cannot be checked from here)."""
    if holder.get("host") != socket.gethostname():
        return True
    return holder.get("start") is not None and process_start(holder.get("pid", -1)) == holder["start"]


class FolderLock:
    """Hold ``folder`` for this process while the ``with`` block runs.

    Parameters
    ----------
    folder : path
        The output folder (created if needed).
    command : str
        What holds it, for the message a second process gets (e.g. ``"multiscale campaign"``).
    flag : str
        The user's name for the folder, named in the refusal (``--out``).

    Raises
    ------
    multiscale.errors.ParameterError
        Another live process holds the folder (its pid, command and start are named).
    """

    def __init__(self, folder: str | Path, command: str, flag: str = "--out"):
        self.folder, self.command, self.flag = Path(folder), command, flag
        self.path = self.folder / LOCK_NAME
        self.took_over: dict | None = None

    def _mine(self) -> dict:
        return {"pid": os.getpid(), "start": process_start(os.getpid()), "host": socket.gethostname(),
                "command": self.command,
                "since": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")}

    def _holder(self) -> dict:
        try:
            holder = json.loads(self.path.read_text())
        except (OSError, ValueError):
            return {}  # unreadable: a writer killed between create and write; nobody can hold it
        return holder if isinstance(holder, dict) else {}

    def acquire(self) -> FolderLock:
        """Take the lock (see the class docstring); returns self."""
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
        except OSError as err:  # a file there or above it, no permission, a full disk
            raise ParameterError(self.flag, str(self.folder), f"a folder this process can create ({err.strerror})") \
                from None
        for _ in range(3):
            try:
                fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                holder = self._holder()
                if holder and alive(holder):
                    raise ParameterError(self.flag, str(self.folder), f"a folder no other process is writing (held by "
                                         f"pid {holder.get('pid')} on {holder.get('host')}, '{holder.get('command')}' "
                                         f"since {holder.get('since')}; lock file {self.path})") from None
                self.took_over = holder
                print(f"multiscale: taking over the stale lock of {self.folder} (pid {holder.get('pid')}, "
                      f"'{holder.get('command')}' since {holder.get('since')}, no longer running)", file=sys.stderr)
                self.path.unlink(missing_ok=True)
                continue
            except OSError as err:  # read-only folder, full disk
                raise ParameterError(self.flag, str(self.folder), f"a folder this process can write in "
                                     f"({err.strerror})") from None
            try:
                with os.fdopen(fd, "w") as fh:
                    json.dump(self._mine(), fh)
                    fh.flush()
                    os.fsync(fh.fileno())
            except OSError as err:
                self.path.unlink(missing_ok=True)
                raise ParameterError(self.flag, str(self.folder), f"a folder this process can write in "
                                     f"({err.strerror})") from None
            return self
        raise ParameterError(self.flag, str(self.folder), "a folder whose lock can be taken (it was re-created "
                                                          "three times while this process tried)")

    def release(self) -> None:
        """Give the folder up (only a lock this process holds is removed)."""
        if self._holder().get("pid") == os.getpid():
            self.path.unlink(missing_ok=True)

    def __enter__(self) -> FolderLock:
        return self.acquire()

    def __exit__(self, *exc) -> None:
        self.release()


__all__ = ["LOCK_NAME", "FolderLock", "alive", "process_start"]
