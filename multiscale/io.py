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
    """Strict JSON text with sorted keys; numpy scalars/arrays become numbers/lists; NaN or inf raise ValueError."""
    return json.dumps(obj, indent=indent, sort_keys=True, default=_default, allow_nan=False)


def write_atomic(path: str | Path, text: str) -> Path:
    """Write ``text`` to ``path`` through a temporary file in the same folder and an atomic rename."""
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
    """Atomically write ``obj`` as JSON (see :func:`to_json`)."""
    return write_atomic(path, to_json(obj) + "\n")


def read_json(path: str | Path):
    return json.loads(Path(path).read_text())
