"""One process owns an output folder: a lock file with its pid, process start time, host and command, held with an
exclusive ``flock`` (released by the kernel when its process dies); a second process is refused at once, naming the
holder; a stale lock left by a dead process is taken over, and says so (Snakemake-style directory locks)."""
from __future__ import annotations

import datetime
import fcntl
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

    The lock file holds its owner (pid, process start, host, command, since) and an exclusive ``flock`` on it while
    it is held: the kernel gives that to one open file at a time and takes it back when its process dies, so two
    owners at once are impossible (a second process is refused at once, naming the holder), a lock file being
    written is never mistaken for a stale one, and a lock left by a dead process is taken over, and says so.
    Content naming a live process on this host that holds no ``flock`` (a writer of an older version) is refused too.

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
        Another live process holds the folder (its pid, command and start are named), or the folder cannot be
        created or written.
    """

    def __init__(self, folder: str | Path, command: str, flag: str = "--out"):
        self.folder, self.command, self.flag = Path(folder), command, flag
        self.path = self.folder / LOCK_NAME
        self.took_over: dict | None = None
        self._fd: int | None = None

    def _mine(self) -> dict:
        return {"pid": os.getpid(), "start": process_start(os.getpid()), "host": socket.gethostname(),
                "command": self.command,
                "since": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")}

    @staticmethod
    def _read(fd: int) -> dict:
        os.lseek(fd, 0, os.SEEK_SET)
        try:
            holder = json.loads(os.read(fd, 1 << 16).decode("utf-8", "replace") or "{}")
        except ValueError:
            return {}
        return holder if isinstance(holder, dict) else {}

    def _refuse(self, holder: dict) -> ParameterError:
        return ParameterError(self.flag, str(self.folder), f"a folder no other process is writing (held by pid "
                              f"{holder.get('pid')} on {holder.get('host')}, '{holder.get('command')}' since "
                              f"{holder.get('since')}; lock file {self.path})")

    def _open(self) -> int:
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            return os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as err:  # a file there or above it, no permission, a read-only folder, a full disk
            raise ParameterError(self.flag, str(self.folder), f"a folder this process can create and write in "
                                 f"({err.strerror})") from None

    def acquire(self) -> FolderLock:
        """Take the lock (see the class docstring); returns self."""
        for _ in range(3):
            fd = self._open()
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = self._read(fd)
                os.close(fd)
                raise self._refuse(holder) from None
            try:
                same = os.fstat(fd).st_ino == os.stat(self.path).st_ino
            except FileNotFoundError:
                same = False
            if not same:  # the previous owner removed the file between our open and our lock: open it anew
                os.close(fd)
                continue
            holder = self._read(fd)
            if holder and alive(holder) and holder.get("pid") != os.getpid():
                os.close(fd)
                raise self._refuse(holder)
            return self._write(fd, holder)
        raise ParameterError(self.flag, str(self.folder), "a folder whose lock can be taken (it was re-created "
                                                          "three times while this process tried)")

    def _write(self, fd: int, holder: dict) -> FolderLock:
        """Write this process as the owner into the locked file ``fd``; say so if a dead owner's lock was there."""
        if holder:
            self.took_over = holder
            print(f"multiscale: taking over the stale lock of {self.folder} (pid {holder.get('pid')}, "
                  f"'{holder.get('command')}' since {holder.get('since')}, no longer running)", file=sys.stderr)
        try:
            os.ftruncate(fd, 0)
            os.lseek(fd, 0, os.SEEK_SET)
            os.write(fd, json.dumps(self._mine()).encode())
            os.fsync(fd)
        except OSError as err:
            os.close(fd)
            raise ParameterError(self.flag, str(self.folder), f"a folder this process can write in "
                                 f"({err.strerror})") from None
        self._fd = fd
        return self

    def release(self) -> None:
        """Give the folder up (only a lock this process holds is removed)."""
        if self._fd is None:
            return
        self.path.unlink(missing_ok=True)  # while still locked: a waiter that opened it sees another inode
        os.close(self._fd)
        self._fd = None

    def __enter__(self) -> FolderLock:
        return self.acquire()

    def __exit__(self, *exc) -> None:
        self.release()


def check_creatable(flag: str, folder: str | os.PathLike) -> None:
    """Refuse, reading only, a ``folder`` that :class:`FolderLock` could not create or write in: a file there or
    above it, or a nearest existing folder without write permission (for a ``--check`` that runs nothing)."""
    path = Path(folder)
    parent = path
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir():
        why = "a file is there" if parent == path else f"{parent} is a file"
    elif not os.access(parent, os.W_OK | os.X_OK):
        why = f"{parent} is not writable"
    else:
        return
    raise ParameterError(flag, str(folder), f"a folder this process can create and write in ({why})")


__all__ = ["LOCK_NAME", "FolderLock", "alive", "process_start", "check_creatable"]
