"""Small file helpers: atomic writes (no half-written file survives a crash) and JSON of numpy values."""
from __future__ import annotations

import contextlib
import json
import os
import tempfile
from pathlib import Path

import numpy as np

from .errors import WriteError

#: Temporary files of atomic writes are ``.<name><TEMP_MARK><random><TEMP_SUFFIX>`` beside their target.
TEMP_MARK, TEMP_SUFFIX = ".multiscale-", ".tmp"


def _default(obj):
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"{type(obj).__name__} is not JSON serialisable")


def to_json(obj, indent: int | None = 2) -> str:
    """Strict JSON text with sorted keys.

    Parameters
    ----------
    obj : object
        JSON-serialisable data; numpy scalars and arrays become numbers and lists, ``pathlib.Path`` a string.
        Values keep whatever units the caller gave them.
    indent : int or None, optional
        Indentation of the text, None for one line.

    Returns
    -------
    str
        The JSON text.

    Raises
    ------
    ValueError
        If ``obj`` holds NaN or an infinity.
    TypeError
        If ``obj`` holds something else that is not JSON serialisable.
    """
    return json.dumps(obj, indent=indent, sort_keys=True, default=_default, allow_nan=False)


def _fsync_folder(folder: Path) -> None:
    fd = os.open(folder, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


@contextlib.contextmanager
def atomic_target(path: str | Path):
    """A temporary path beside ``path`` to write to; on leaving the block it is fsynced and renamed onto ``path``
    (then the folder is fsynced: the file is on disk when the block ends), on an error it is removed.

    Parameters
    ----------
    path : str or pathlib.Path
        Destination file (its folder is created if needed).

    Yields
    ------
    pathlib.Path
        The temporary file (``.<name>.multiscale-<random>.tmp`` in the same folder; :func:`remove_temporaries`
        cleans up the ones a killed process left).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}{TEMP_MARK}", suffix=TEMP_SUFFIX, dir=path.parent)
    os.close(fd)
    tmp = Path(tmp)
    try:
        yield tmp
        with open(tmp, "rb+") as fh:  # noqa: SIM115 - opened only to fsync what the caller wrote
            os.fsync(fh.fileno())
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600 files; give the usual permissions
        os.replace(tmp, path)
        _fsync_folder(path.parent)
    except OSError as err:
        tmp.unlink(missing_ok=True)
        if err.filename is None:  # a failed write or fsync names no file: name the one being written
            raise OSError(err.errno, err.strerror or str(err), str(path)) from err
        raise
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_atomic(path: str | Path, text: str) -> Path:
    """Write text to a file atomically and durably (:func:`atomic_target`): no half-written file survives a crash,
    and a file that this returned is on disk.

    Parameters
    ----------
    path : str or pathlib.Path
        Destination file.
    text : str
        Content to write.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    OSError
        If the folder or the file cannot be written (the temporary file is removed).
    """
    with atomic_target(path) as tmp:
        tmp.write_text(text)
    return Path(path)


@contextlib.contextmanager
def rescued(what: str, results):
    """Write results inside the block; if a write fails (OSError), keep ``results`` as JSON in the system's
    temporary folder and raise :class:`multiscale.errors.WriteError` naming both files.

    Parameters
    ----------
    what : str
        A word for the rescue file's name (``sweep``, ``campaign``, ``pipeline``).
    results : JSON-compatible object, or a callable returning one
        What to keep.
    """
    try:
        yield
    except OSError as err:
        if isinstance(err, WriteError):
            raise
        try:
            fd, rescue = tempfile.mkstemp(prefix=f"multiscale-rescue-{what}-", suffix=".json")
            with os.fdopen(fd, "w") as fh:
                fh.write(to_json(results() if callable(results) else results))
        except (OSError, TypeError, ValueError):
            rescue = None
        raise WriteError(str(err.filename or what), err.strerror or str(err), rescue) from err


def remove_temporaries(folder: str | Path) -> list[Path]:
    """Remove the temporary files of atomic writes (``.*.multiscale-*.tmp``) that killed writers left anywhere under
    ``folder``; call it only while holding the folder (:class:`multiscale.lock.FolderLock`). Returns what was
    removed."""
    gone = [p for p in Path(folder).rglob(f".*{TEMP_MARK}*{TEMP_SUFFIX}") if p.is_file()]
    for p in gone:
        p.unlink(missing_ok=True)
    return gone


def write_json(path: str | Path, obj) -> Path:
    """Atomically write data as JSON (see :func:`to_json`), with a final newline.

    Parameters
    ----------
    path : str or pathlib.Path
        Destination file.
    obj : object
        JSON-serialisable data (numpy values allowed; units as the caller gave them).

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    ValueError
        If ``obj`` holds NaN or an infinity.
    TypeError
        If ``obj`` holds something that is not JSON serialisable.
    """
    return write_atomic(path, to_json(obj) + "\n")


def read_json(path: str | Path):
    """Read a JSON file.

    Parameters
    ----------
    path : str or pathlib.Path
        File to read.

    Returns
    -------
    object
        The decoded data (dicts, lists, numbers, strings).

    Raises
    ------
    OSError
        If the file cannot be read.
    json.JSONDecodeError
        If the file is not valid JSON.
    """
    return json.loads(Path(path).read_text())


def relative_to_folder(path: str | Path, folder: str | Path) -> str:
    """``path`` as a folder file names it: relative to ``folder`` (POSIX separators), so that the folder and what
    it names can be copied or moved together; :func:`resolve_in_folder` reads it back."""
    return Path(os.path.relpath(Path(path).resolve(), Path(folder).resolve())).as_posix()


def resolve_in_folder(name: str | Path, folder: str | Path) -> Path:
    """The absolute path a folder file's ``name`` means: an absolute one as it is (files of older versions), a
    relative one from ``folder`` (:func:`relative_to_folder`)."""
    p = Path(name)
    return p if p.is_absolute() else (Path(folder).resolve() / p).resolve()


__all__ = ["rescued", "TEMP_MARK", "TEMP_SUFFIX", "atomic_target", "remove_temporaries", "to_json", "write_atomic",
           "write_json", "read_json", "relative_to_folder", "resolve_in_folder"]
