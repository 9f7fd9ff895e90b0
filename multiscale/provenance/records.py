"""Immutable, content-addressed records of every run and derived result, in a store folder (``<store>/<id>/
record.json``, id = sha256 of the canonical JSON), with a cache index that reuses identical work. Record layout,
hashing policy and caching: ``docs/provenance.md``.
"""
from __future__ import annotations

import functools
import hashlib
import json
import shutil
import subprocess
from pathlib import Path

import numpy as np

import ase
import scipy

from .. import __version__
from ..errors import MultiscaleError, check_path
from ..io import write_atomic
from ..lammps import engine_info

SCHEMA = "multiscale.record/1"
#: Bump to invalidate every cached result (e.g. after a physics fix that changes outputs for the same inputs).
CACHE_VERSION = 1


#: Keys of a record file outside its hashed content: its id, and wall-clock timings (so identical runs share ids).
UNHASHED = ("id", "timings")


#: The engine versions a cache key covers (besides the code): the engines and the numerical libraries.
ENGINE_KEYS = ("lammps_version", "lammps_wheel", "ase_version", "numpy_version", "scipy_version")


def _key(kind: str, inputs: dict, code: dict, engines: dict) -> str:
    """Cache key from a request and the code and engines that answer it (see :meth:`Store.cache_key`)."""
    return content_id({"kind": kind, "inputs": inputs,
                       "code": {k: code.get(k) for k in ("source_sha256", "cache_version")},
                       "engines": {k: engines.get(k) for k in ENGINE_KEYS[:3]}
                       | {k: engines[k] for k in ENGINE_KEYS[3:] if k in engines}})  # records before them keep keys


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


#: The files whose bytes make the package's source hash.
SOURCE_SUFFIXES = (".py", ".toml", ".cpp", ".h")


@functools.cache
def source_hash() -> str:
    """sha256 of the package's own sources: every ``*.py``, ``*.toml`` and plugin source (``*.cpp``, ``*.h``) under
    ``multiscale/``, path and bytes, in sorted order (computed once per process). Any edit, committed or not,
    changes it."""
    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256()
    for path in sorted(p for p in root.rglob("*")
                       if p.suffix in SOURCE_SUFFIXES and "__pycache__" not in p.parts):
        h.update(path.relative_to(root).as_posix().encode() + b"\0")
        h.update(path.read_bytes() + b"\0")
    return h.hexdigest()


@functools.cache
def code_info() -> dict:
    """Package version, and the git commit and dirty flag of the checkout the package runs from (None outside git).

    Computed once per process (cached). ``git_dirty`` ignores untracked files; each git call times out after 10 s.

    Returns
    -------
    dict
        ``package``, ``version``, ``source_sha256`` (:func:`source_hash`), ``cache_version``, ``git_commit`` (str
        or None) and ``git_dirty`` (bool or None).
    """
    root = Path(__file__).resolve().parents[2]
    info = {"package": "multiscale", "version": __version__, "source_sha256": source_hash(),
            "cache_version": CACHE_VERSION, "git_commit": None, "git_dirty": None}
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
    """LAMMPS version, wheel and packages, and the ASE, NumPy and SciPy versions (fits, statistics and the fragment
    analysis run on them), as recorded in every record and in its cache key."""
    info = engine_info()
    return {"lammps_version": info["lammps_version"], "lammps_wheel": info.get("lammps_wheel"),
            "lammps_packages": info["packages"], "ase_version": ase.__version__, "numpy_version": np.__version__,
            "scipy_version": scipy.__version__}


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
    create : bool
        False: only open an existing store (:class:`RecordError` if there is none), never create one.
    """

    def __init__(self, path: str | Path, create: bool = True):
        self.path = Path(check_path("path", path))
        if create:
            (self.path / "cache").mkdir(parents=True, exist_ok=True)
        elif not (self.path / "cache").is_dir():
            raise RecordError(f"{self.path} is not a record store (no cache/ folder): it was moved or deleted")

    def _file(self, record_id: str) -> Path:
        if not (len(record_id) == 64 and all(c in "0123456789abcdef" for c in record_id)):
            raise RecordError(f"{record_id!r} is not a record id (64 hex digits)")
        return self.path / record_id / "record.json"

    def cache_key(self, kind: str, inputs: dict) -> str:
        """The cache key of (``kind``, ``inputs``) made by this code on these engines.

        The key covers the package sources (:func:`source_hash`, so any edit, committed or not, misses the cache),
        :data:`CACHE_VERSION`, and the LAMMPS, ASE, NumPy and SciPy versions (:data:`ENGINE_KEYS`; starts LAMMPS
        once per process to ask it).

        Parameters
        ----------
        kind : str
            What makes the record, e.g. ``"atomistic.collision"``.
        inputs : dict
            JSON-compatible inputs, in their own units (hashed as they are).

        Returns
        -------
        str
            64 hex digits.
        """
        return _key(kind, inputs, code_info(), engine_versions())

    def lookup(self, kind: str, inputs: dict) -> dict | None:
        """The record made earlier from exactly these inputs by this code on these engines, if any.

        Parameters
        ----------
        kind : str
            What makes the record, e.g. ``"atomistic.collision"``.
        inputs : dict
            JSON-compatible inputs, exactly as they were given to :meth:`write`.

        Returns
        -------
        dict or None
            The record; None when the cache has no entry or the record it names is missing or corrupted (a rerun
            then rewrites it).

        Raises
        ------
        RecordError
            The entry names an intact record of another kind, other inputs, or other code: the store was changed
            by hand; ``multiscale provenance --check STORE --repair`` removes such entries.
        """
        index = self.path / "cache" / self.cache_key(kind, inputs)
        if not index.is_file():
            return None
        rid = _read_entry(index)
        try:
            record = self.load(rid)
        except RecordError:
            return None
        if _key(record["kind"], record["inputs"], record.get("code") or {}, record.get("engines") or {}) != \
                index.name:
            raise RecordError(f"cache entry {index} names record {rid} ({record['kind']}), which was not made from "
                              f"this request (kind, inputs, code or engines differ): the store was changed; run "
                              f"'multiscale provenance --check {self.path} --repair'")
        return record

    def broken_ancestors(self, record: dict) -> list[str]:
        """The ids of the ancestors of ``record`` (parents, their parents, ...) that do not load intact from this
        store (missing, damaged, repaired away), in the order met; empty when its lineage is whole."""
        broken, seen, todo = [], set(), list(record.get("parents") or ())
        while todo:
            rid = todo.pop(0)
            if rid in seen:
                continue
            seen.add(rid)
            try:
                todo += list(self.load(rid).get("parents") or ())
            except RecordError:
                broken.append(rid)
        return broken

    def parents_intact(self, record: dict) -> bool:
        """Whether the whole lineage of ``record`` loads intact (:meth:`broken_ancestors`): a cached result whose
        lineage was damaged or repaired away is not reused, and running it again rebuilds the parents."""
        return not self.broken_ancestors(record)

    def write(self, kind: str, inputs: dict, outputs: dict, parents: list[str] = (), extra: dict | None = None,
              engines: bool = True, timings: dict | None = None) -> dict:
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
        timings : dict, optional
            Wall-clock times (s) of this run, kept in the file but outside the hashed content, so that two identical
            runs give the same id (the first one's timings stay).

        Returns
        -------
        dict
            The record, with its ``id`` (and ``timings`` if given).
        """
        body = {"schema": SCHEMA, "kind": kind, "inputs": inputs, "outputs": outputs, "parents": sorted(parents),
                "code": code_info(), "engines": engine_versions() if engines else None}
        if extra:
            body["extra"] = extra
        rid = content_id(body)
        record = dict(body, id=rid, **({"timings": timings} if timings else {}))
        path = self._file(rid)
        if not self._intact(rid):  # new, or a damaged copy of this very record: (re)write it
            write_atomic(path, canonical_json(record) + "\n")
        write_atomic(self.path / "cache" / _key(kind, inputs, body["code"], body["engines"] or {}), rid + "\n")
        return record

    def _intact(self, record_id: str) -> bool:
        try:
            self.load(record_id)
        except RecordError:
            return False
        return True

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
            record = json.loads(path.read_bytes().decode("utf-8"))
        except (ValueError, OSError) as err:  # not JSON, not UTF-8 (a bad byte), unreadable
            raise RecordError(f"record {record_id} is not valid JSON ({path}): {err}") from err
        body = {k: v for k, v in record.items() if k not in UNHASHED} if isinstance(record, dict) else None
        if body is None or record.get("id") != record_id or content_id(body) != record_id:
            kind = record.get("kind", "?") if isinstance(record, dict) else "?"
            raise RecordError(f"record {record_id} ({kind}) does not match its hash: it was changed after it was "
                              f"written ({path})")
        return record

    def check(self, repair: bool = False) -> dict:
        """Every record and cache entry of the store, checked (signac-style ``check`` / ``repair``).

        Parameters
        ----------
        repair : bool
            Remove the bad records and cache entries, so that a rerun rebuilds them.

        Returns
        -------
        dict
            ``records`` (count), ``bad_records`` and ``bad_cache`` (each ``{"path", "error"}``), ``repaired``.
        """
        bad_records, bad_cache, good = [], [], {}
        for path in sorted(self.path.glob("*/record.json")):
            try:
                good[path.parent.name] = self.load(path.parent.name)
            except RecordError as err:
                bad_records.append({"path": str(path), "error": str(err)})
        cache = self.path / "cache"
        for entry in sorted(cache.iterdir()) if cache.is_dir() else ():
            rid = _read_entry(entry) if entry.is_file() else ""
            rec = good.get(rid)
            if rec is None:
                bad_cache.append({"path": str(entry), "error": f"names {rid!r}, not an intact record of the store"})
            elif _key(rec["kind"], rec["inputs"], rec.get("code") or {}, rec.get("engines") or {}) != entry.name:
                bad_cache.append({"path": str(entry), "error": f"names record {rid}, not made from this key"})
        if repair:
            for bad in bad_records:
                shutil.rmtree(Path(bad["path"]).parent)
            for bad in bad_cache:  # a file, or anything else found there (a folder)
                entry = Path(bad["path"])
                if entry.is_dir() and not entry.is_symlink():
                    shutil.rmtree(entry)
                else:
                    entry.unlink()
        return {"store": str(self.path), "records": len(good) + len(bad_records), "bad_records": bad_records,
                "bad_cache": bad_cache, "repaired": repair}


def _read_entry(path: Path) -> str:
    """The record id a cache entry names ("" for content that is not one: bad bytes, not ASCII hex)."""
    try:
        text = path.read_bytes().decode("ascii").strip()
    except (OSError, UnicodeDecodeError):
        return ""
    return text if len(text) == 64 and all(c in "0123456789abcdef" for c in text) else ""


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


__all__ = ["SCHEMA", "CACHE_VERSION", "UNHASHED", "ENGINE_KEYS", "SOURCE_SUFFIXES", "source_hash", "RecordError",
           "Store", "atoms_hash",
           "canonical_json", "code_info", "content_id", "engine_versions", "quantity"]
