"""Small file helpers: atomic writes (no half-written file survives a crash) and JSON of numpy values."""
from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import numpy as np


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


def write_atomic(path: str | Path, text: str) -> Path:
    """Write text to a file through a temporary file in the same folder and an atomic rename.

    No half-written file survives a crash; missing parent folders are created, and the file gets the usual
    permissions (0666 less the umask).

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
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600 files; give the usual permissions
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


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


__all__ = ["to_json", "write_atomic", "write_json", "read_json"]
