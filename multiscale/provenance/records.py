"""Immutable, content-addressed records of every run and derived result, in a store folder (``<store>/<id>/
record.json``, id = sha256 of the canonical JSON), with a cache index that reuses identical work. Record layout,
hashing policy and caching: ``docs/provenance.md``.
"""
from __future__ import annotations

import functools
import hashlib
import json
import subprocess
from pathlib import Path

import numpy as np

import ase

from .. import __version__
from ..errors import MultiscaleError
from ..io import write_atomic
from ..lammps import engine_info

SCHEMA = "multiscale.record/1"
#: Bump to invalidate every cached result (e.g. after a physics fix that changes outputs for the same inputs).
CACHE_VERSION = 1


class RecordError(MultiscaleError, ValueError):
    """A record is missing, corrupted (its content no longer hashes to its id) or malformed."""


def canonical_json(obj) -> str:
    """The canonical JSON text of ``obj``: sorted keys, no whitespace, shortest round-trip floats, ASCII.

    Parameters
    ----------
    obj : JSON-compatible object
        Any units; values are written as they are.

    Returns
    -------
    str

    Raises
    ------
    ValueError
        NaN or an infinity anywhere in ``obj``.
    """
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False, ensure_ascii=True)


def content_id(obj) -> str:
    """The sha256 hex digest (64 characters) of :func:`canonical_json` of ``obj``: independent of key order, changed
    by any bit of any value."""
    return hashlib.sha256(canonical_json(obj).encode()).hexdigest()


@functools.cache
def code_info() -> dict:
    """Package version, and the git commit and dirty flag of the checkout the package runs from (None outside git).

    Computed once per process (cached). ``git_dirty`` ignores untracked files; each git call times out after 10 s.

    Returns
    -------
    dict
        ``package``, ``version``, ``git_commit`` (str or None) and ``git_dirty`` (bool or None).
    """
    root = Path(__file__).resolve().parents[2]
    info = {"package": "multiscale", "version": __version__, "git_commit": None, "git_dirty": None}
    try:
        commit = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True,
                                timeout=10)
        if commit.returncode == 0:
            status = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
                                    capture_output=True, text=True, timeout=10)
            info.update(git_commit=commit.stdout.strip(), git_dirty=bool(status.stdout.strip()))
    except (OSError, subprocess.SubprocessError):
        pass
    return info


@functools.cache
def engine_versions() -> dict:
    """LAMMPS version, wheel and packages, and the ASE version, as recorded in every record."""
    info = engine_info()
    return {"lammps_version": info["lammps_version"], "lammps_wheel": info.get("lammps_wheel"),
            "lammps_packages": info["packages"], "ase_version": ase.__version__}


def quantity(value, unit: str, uncertainty=None) -> dict:
    """An output value as ``{"value", "unit", "uncertainty"}``.

    Parameters
    ----------
    value : JSON-compatible
        The value, in ``unit``.
    unit : str
        Its unit, e.g. ``"sigma/tau"`` or ``"1"`` for a dimensionless number.
    uncertainty : float, optional
        One standard deviation, in ``unit`` (None: not known).
    """
    return {"value": value, "unit": unit, "uncertainty": uncertainty}


class Store:
    """A folder of records by id, with a cache index.

    Parameters
    ----------
    path : path
        The store folder (created with its ``cache/`` index if needed).
    """

    def __init__(self, path: str | Path):
        self.path = Path(path)
        (self.path / "cache").mkdir(parents=True, exist_ok=True)

    def _file(self, record_id: str) -> Path:
        if not (len(record_id) == 64 and all(c in "0123456789abcdef" for c in record_id)):
            raise RecordError(f"{record_id!r} is not a record id (64 hex digits)")
        return self.path / record_id / "record.json"

    def cache_key(self, kind: str, inputs: dict) -> str:
        """The cache key of (``kind``, ``inputs``, package version, :data:`CACHE_VERSION`).

        The git commit is not part of the key: a change of physics under the same package version reuses old
        results unless :data:`CACHE_VERSION` is bumped.

        Parameters
        ----------
        kind : str
            What makes the record, e.g. ``"atomistic.collision"``.
        inputs : dict
            JSON-compatible inputs, in their own units (hashed as they are).

        Returns
        -------
        str
            :func:`content_id` of the four, 64 hex digits.

        Raises
        ------
        ValueError
            A NaN or infinity in ``inputs``.
        TypeError
            A value in ``inputs`` that JSON cannot hold.
        """
        return content_id({"kind": kind, "inputs": inputs, "code_version": __version__,
                           "cache_version": CACHE_VERSION})

    def lookup(self, kind: str, inputs: dict) -> dict | None:
        """The record made earlier from exactly these inputs by this code version, if any (and intact).

        Parameters
        ----------
        kind : str
            What makes the record, e.g. ``"atomistic.collision"``.
        inputs : dict
            JSON-compatible inputs, exactly as they were given to :meth:`write`.

        Returns
        -------
        dict or None
            The record (checked against its hash by :meth:`load`); None when the cache has no entry or the record
            it names is missing or corrupted.

        Raises
        ------
        ValueError
            A NaN or infinity in ``inputs``.
        TypeError
            A value in ``inputs`` that JSON cannot hold.
        """
        index = self.path / "cache" / self.cache_key(kind, inputs)
        if not index.is_file():
            return None
        try:
            return self.load(index.read_text().strip())
        except RecordError:
            return None

    def write(self, kind: str, inputs: dict, outputs: dict, parents: list[str] = (), extra: dict | None = None,
              engines: bool = True) -> dict:
        """Create a record, store it atomically (never overwriting) and index it in the cache.

        Parameters
        ----------
        kind : str
            What made it, e.g. ``"atomistic.collision"``.
        inputs, outputs : dict
            JSON-compatible; outputs preferably as :func:`quantity` values with units.
        parents : list of str
            Ids of the records it derives from.
        extra : dict, optional
            More JSON-compatible content.
        engines : bool
            Record the LAMMPS and ASE versions (starts a LAMMPS instance once per process).

        Returns
        -------
        dict
            The record, with its ``id``.
        """
        body = {"schema": SCHEMA, "kind": kind, "inputs": inputs, "outputs": outputs, "parents": sorted(parents),
                "code": code_info(), "engines": engine_versions() if engines else None}
        if extra:
            body["extra"] = extra
        rid = content_id(body)
        record = dict(body, id=rid)
        path = self._file(rid)
        if not path.is_file():
            write_atomic(path, canonical_json(record) + "\n")
        write_atomic(self.path / "cache" / self.cache_key(kind, inputs), rid + "\n")
        return record

    def load(self, record_id: str) -> dict:
        """Read record ``record_id`` and check that its content still hashes to its id.

        Raises
        ------
        RecordError
            Not a record id, not in the store, not valid JSON, or changed after it was written.
        """
        path = self._file(record_id)
        if not path.is_file():
            raise RecordError(f"record {record_id} is not in the store {self.path}")
        try:
            record = json.loads(path.read_text())
        except json.JSONDecodeError as err:
            raise RecordError(f"record {record_id} is not valid JSON: {err}") from err
        body = {k: v for k, v in record.items() if k != "id"}
        if record.get("id") != record_id or content_id(body) != record_id:
            raise RecordError(f"record {record_id} ({record.get('kind', '?')}) does not match its hash: it was "
                              f"changed after it was written ({path})")
        return record


def atoms_hash(atoms) -> str:
    """sha256 of an Atoms' symbols, positions, masses, cell, pbc and arrays (bitwise: float64 bytes).

    Parameters
    ----------
    atoms : ase.Atoms
        Any units (hashed as stored: LJ sigma for the atomistic stage, d for DEM). Every array other than
        ``positions`` and ``numbers`` is hashed with its name (so velocities, stored as ``momenta``, count); ``info``
        and the calculator do not.

    Returns
    -------
    str
        The hex digest, 64 characters.
    """
    h = hashlib.sha256()
    h.update(",".join(atoms.get_chemical_symbols()).encode())
    for arr in (atoms.positions, atoms.get_masses(), atoms.cell.array, atoms.pbc.astype(np.int8)):
        h.update(np.ascontiguousarray(arr).tobytes())
    for name in sorted(atoms.arrays):
        if name not in ("positions", "numbers"):
            h.update(name.encode())
            h.update(np.ascontiguousarray(atoms.arrays[name]).tobytes())
    return h.hexdigest()


__all__ = ["SCHEMA", "CACHE_VERSION", "RecordError", "Store", "atoms_hash", "canonical_json", "code_info",
           "content_id", "engine_versions", "quantity"]
