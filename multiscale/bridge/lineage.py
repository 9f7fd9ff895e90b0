"""The lineage of a hand-off file: its records walked down to the raw runs, every hash and parameter checked and,
asked, every derived table re-derived (:mod:`.rederive`); that lineage as W3C PROV-JSON; and a bundle of the
hand-off with its lineage, to travel.
"""
from __future__ import annotations

import json
import shutil
from pathlib import Path

from ..errors import ParameterError, check_path
from ..io import write_atomic
from ..provenance import RecordError, Store, handoff
from .rederive import rederive_errors, rerun_errors


def provenance(path: str | Path, verify: bool = False, quick: bool = False, rerun: int = 0) -> dict:
    """Lineage of a hand-off file down to the raw runs, walked depth first from the parents of its parameters.

    The hand-off file's id and every record's hash are checked whether or not ``verify`` is set (the file by
    :func:`multiscale.provenance.handoff.load`, each record by :meth:`multiscale.provenance.Store.load`), and every
    parameter is re-derived from the record field it names (:func:`multiscale.provenance.handoff.parent_errors`); a
    record that is missing or changed is listed with ``ok`` False and its error, and the walk goes on. ``verify``
    decides what a hand-off file that does not verify gives: an error (False) or a result with ``ok`` False (True);
    with ``verify`` the derived tables are re-derived too (:func:`~.rederive.rederive_errors`: the notes and
    ``restitution_check`` from their records and, unless ``quick``, from real LAMMPS impacts with the hand-off's law).

    Parameters
    ----------
    path : path
        The hand-off file; its ``store`` names the record store (opened, never created).
    verify : bool, optional
        Report a hand-off file that fails to load in the result instead of raising, and re-derive the tables.
    quick : bool, optional
        With ``verify``: skip the LAMMPS re-runs (records and arithmetic only; the result says so).
    rerun : int, optional
        With ``verify``: also re-run this many of the raw collision records (:func:`~.rederive.rerun_errors`).

    Returns
    -------
    dict
        ``ok`` (no error at all), ``handoff`` (the file's id, None if it did not load), ``records`` and ``errors``
        (texts). Each record entry has ``id``, ``kind``, ``depth`` (0 for the hand-off's direct parents) and ``ok``;
        a loaded one also ``key_inputs`` (those of radius sigma, velocity sigma/tau, seed, temperature epsilon/kB,
        dt tau, steps that it has) and ``parents``; an unloadable one has kind ``?``.
        Each record appears once, at the depth where it was first reached. ``rederived``: what ``verify``
        re-derived (None without it).

    Raises
    ------
    multiscale.provenance.HandoffError
        Without ``verify``: the hand-off file is unreadable, of an unknown schema, or changed after it was written.
    """
    errors = []
    try:
        doc = handoff.load(path)
    except handoff.HandoffError as err:
        if not verify:
            raise
        return {"ok": False, "handoff": None, "records": [], "errors": [str(err)]}
    errors += handoff.parent_errors(doc)
    try:
        store = Store(doc["store"], create=False)
    except RecordError as err:
        return {"ok": False, "handoff": doc["id"], "records": [], "errors": errors or [str(err)]}
    if verify and not errors:  # the tables are re-derived from parameters that re-derived themselves
        errors += rederive_errors(doc, store, quick)
        if rerun:
            errors += rerun_errors(doc, store, rerun)
    roots = sorted({p for prm in doc["parameters"].values() for p in prm["parents"]})
    records, seen = [], set()

    def walk(rid, depth):
        if rid in seen:
            return
        seen.add(rid)
        try:
            rec = store.load(rid)
        except RecordError as err:
            errors.append(str(err))
            records.append({"id": rid, "kind": "?", "depth": depth, "ok": False})
            return
        key = {k: rec["inputs"][k] for k in ("radius", "velocity", "seed", "temperature", "dt", "steps")
               if k in rec["inputs"]}
        records.append({"id": rid, "kind": rec["kind"], "depth": depth, "ok": True, "key_inputs": key,
                        "parents": rec["parents"]})
        for p in rec["parents"]:
            walk(p, depth + 1)
    for r in roots:
        walk(r, 0)
    return {"ok": not errors, "handoff": doc["id"], "records": records, "errors": errors,
            "rederived": ("records only (--quick: no LAMMPS re-runs)" if quick else "records and LAMMPS re-runs")
            + (f"; {rerun} raw collision(s) re-run" if rerun else "") if verify else None}


def bundle(path: str | Path, dest: str | Path) -> dict:
    """A hand-off that travels with its lineage: ``dest/handoff.json`` (the same document and id, its store named
    ``store``, relative) and ``dest/store/`` holding every record the hand-off derives from, so that
    ``provenance dest/handoff.json --verify`` works wherever the folder is copied.

    Parameters
    ----------
    path : path
        A hand-off file whose lineage is whole (:func:`provenance` finds no error).
    dest : path
        A new or empty folder.

    Returns
    -------
    dict
        ``handoff`` (the new file), ``records`` (how many were copied), ``store``.

    Raises
    ------
    multiscale.errors.ParameterError
        ``dest`` exists and is not empty.
    multiscale.provenance.HandoffError
        The hand-off does not load, or its lineage has a missing or changed record (named).
    """
    dest = Path(check_path("bundle", dest))
    check_path("path", path)
    if dest.exists() and (not dest.is_dir() or any(dest.iterdir())):
        raise ParameterError("bundle", str(dest), "a new or empty folder")
    lineage = provenance(path)
    if not lineage["ok"]:
        raise handoff.HandoffError(f"{path}: its lineage does not hold, nothing bundled: {lineage['errors'][0]}")
    doc = handoff.load(path)
    source = Path(doc["store"])
    (dest / "store" / "cache").mkdir(parents=True)
    for rec in lineage["records"]:
        shutil.copytree(source / rec["id"], dest / "store" / rec["id"])
    out = dest / "handoff.json"
    write_atomic(out, json.dumps(doc | {"store": "store"}, indent=2, sort_keys=True, allow_nan=False) + "\n")
    return {"handoff": str(out), "records": len(lineage["records"]), "store": str(dest / "store")}


def prov_json(doc_id: str, lineage: dict) -> dict:
    """The lineage as W3C PROV-JSON.

    Each record is an entity (and the activity that generated it), wasDerivedFrom its parents.

    Parameters
    ----------
    doc_id : str
        Id of the hand-off document (an entity of type ``handoff``, derived from the depth-0 records).
    lineage : dict
        The result of :func:`provenance`.

    Returns
    -------
    dict
        ``prefix`` (``ms``), ``entity``, ``activity``, ``wasGeneratedBy`` and ``wasDerivedFrom``; entities are
        ``ms:<record id>``, activities ``ms:run-<first 16 hex digits of the id>``; the ``prov:type`` of both is the
        record's kind.
    """
    out = {"prefix": {"ms": "https://multiscale.invalid/record/"}, "entity": {}, "activity": {},
           "wasGeneratedBy": {}, "wasDerivedFrom": {}}
    out["entity"][f"ms:{doc_id}"] = {"prov:type": "handoff"}
    for r in lineage["records"]:
        out["entity"][f"ms:{r['id']}"] = {"prov:type": r["kind"]}
        out["activity"][f"ms:run-{r['id'][:16]}"] = {"prov:type": r["kind"]}
        out["wasGeneratedBy"][f"_:g{r['id'][:16]}"] = {"prov:entity": f"ms:{r['id']}",
                                                      "prov:activity": f"ms:run-{r['id'][:16]}"}
        for p in r.get("parents", []):
            out["wasDerivedFrom"][f"_:d{r['id']}{p}"] = {"prov:generatedEntity": f"ms:{r['id']}",
                                                                "prov:usedEntity": f"ms:{p}"}
    for r in lineage["records"]:
        if r["depth"] == 0:
            out["wasDerivedFrom"][f"_:h{r['id'][:16]}"] = {"prov:generatedEntity": f"ms:{doc_id}",
                                                          "prov:usedEntity": f"ms:{r['id']}"}
    return out


__all__ = ["provenance", "prov_json", "bundle"]
