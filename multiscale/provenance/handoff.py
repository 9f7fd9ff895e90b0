"""Parameter hand-off files (schema ``multiscale.handoff/1``): the mesoscale contact parameters, each with value,
unit, uncertainty, method and parent record ids, plus the content id of the whole file. Units are DEM reduced units
(:class:`multiscale.units.DEMUnits`: d, m, sqrt(d/g)). Background: ``docs/provenance.md``.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

from ..errors import MultiscaleError
from ..io import write_atomic
from .records import content_id

SCHEMA = "multiscale.handoff/1"

#: The unit each field must carry.
FIELD_UNITS = {"youngs_modulus": "m g/d^2", "poisson": "1", "surface_energy": "m g/d", "diameter": "d",
               "mass": "m", "damping": "1/(d sqrt(d/g))", "friction": "1", "rolling_stiffness": "m g/d",
               "rolling_damping": "m sqrt(g/d)", "rolling_friction": "1", "twisting_stiffness": "m g d",
               "twisting_damping": "m d sqrt(g d)", "twisting_friction": "1", "timestep": "sqrt(d/g)",
               "normal_model": "-"}
REQUIRED = ("youngs_modulus", "poisson", "surface_energy", "diameter", "mass", "damping", "timestep", "normal_model")


class HandoffError(MultiscaleError, ValueError):
    """A hand-off file was changed, is of an unknown version, or has a parameter without unit or provenance."""


def parameter(value, unit: str, method: str, parents: list[str], uncertainty=None) -> dict:
    """One hand-off parameter.

    Parameters
    ----------
    value : float or str
        The value, in ``unit`` (a string only for ``normal_model``).
    unit : str
        Its unit; must be the field's :data:`FIELD_UNITS` entry.
    method : str
        How it was obtained.
    parents : list of str
        Ids of the records it derives from (at least one).
    uncertainty : float, optional
        One standard deviation, in ``unit``.
    """
    return {"value": value, "unit": unit, "uncertainty": uncertainty, "method": method, "parents": sorted(parents)}


def build(parameters: dict, store: str | Path, notes: dict | None = None) -> dict:
    """The hand-off document with its ``id`` (sha256 of the canonical JSON of everything else).

    Parameters
    ----------
    parameters : dict
        ``{field: parameter(...)}``, DEM reduced units.
    store : path
        The record store its parents live in.
    notes : dict, optional
        Summaries for readers (fit, calibration); hashed with the rest.

    Raises
    ------
    HandoffError
        A required field missing, an unknown field, a wrong unit, a parameter without provenance.
    """
    body = {"schema": SCHEMA, "unit_system": "dem_reduced (d = 1, m = 1, time sqrt(d/g))",
            "store": str(Path(store).resolve()), "parameters": parameters, "notes": notes or {}}
    _check(body)
    return dict(body, id=content_id(body))


def write(doc: dict, path: str | Path) -> Path:
    """Write ``doc`` to ``path`` atomically, as indented JSON with sorted keys.

    An existing file with the same ``id`` is rewritten; any other existing file there (different id, or not JSON)
    is refused. ``doc`` itself is not verified here (:func:`build` made it valid).

    Parameters
    ----------
    doc : dict
        A hand-off document with its ``id`` (from :func:`build`), DEM reduced units.
    path : path
        Destination file (missing folders are created).

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    HandoffError
        A file with other content already exists at ``path``.
    ValueError
        A NaN or infinity in ``doc``.
    """
    path = Path(path)
    if path.exists():
        try:
            old = json.loads(path.read_text())
        except (OSError, json.JSONDecodeError):
            old = {}
        old = old if isinstance(old, dict) else {}
        if old.get("id") != doc["id"]:
            raise HandoffError(f"{path} exists with other content (id {old.get('id')}); choose another name")
    return write_atomic(path, json.dumps(doc, indent=2, sort_keys=True, allow_nan=False) + "\n")


def _check(body: dict) -> None:
    if body.get("schema") != SCHEMA:
        raise HandoffError(f"schema {body.get('schema')!r} is not {SCHEMA!r}")
    params = body.get("parameters")
    if not isinstance(params, dict):
        raise HandoffError("field 'parameters' is missing")
    for name in REQUIRED:
        if name not in params:
            raise HandoffError(f"parameter {name!r} is missing")
    for name, p in params.items():
        if name not in FIELD_UNITS:
            raise HandoffError(f"parameter {name!r} is not a known field ({', '.join(FIELD_UNITS)})")
        if not isinstance(p, dict) or p.get("unit") != FIELD_UNITS[name]:
            raise HandoffError(f"parameter {name!r} has unit {p.get('unit') if isinstance(p, dict) else None!r}; "
                               f"the field needs {FIELD_UNITS[name]!r}")
        if not p.get("method") or not p.get("parents"):
            raise HandoffError(f"parameter {name!r} has no provenance (method and parent record ids are required)")
        v = p.get("value")
        if name != "normal_model" and not (isinstance(v, (int, float)) and math.isfinite(v)):
            raise HandoffError(f"parameter {name!r} has a non-numeric or non-finite value {v!r}")


def verify(doc: dict, source: str = "hand-off document") -> dict:
    """Check a hand-off document already in memory.

    Checked: schema, units, provenance, and that its ``id`` matches its content.

    Parameters
    ----------
    doc : dict
        The document, DEM reduced units.
    source : str, optional
        What to call it in error messages (a file path, for :func:`load`).

    Returns
    -------
    dict
        ``doc`` itself.

    Raises
    ------
    HandoffError
        Naming the field or ``source``: not a JSON object, an unknown schema, no ``parameters``, a required field
        missing, an unknown field, a wrong unit, a parameter without method or parents, a non-numeric or non-finite
        value, or content that no longer matches the ``id``.
    """
    if not isinstance(doc, dict):
        raise HandoffError(f"{source} is not a JSON object")
    body = {k: v for k, v in doc.items() if k != "id"}
    _check(body)
    if content_id(body) != doc.get("id"):
        raise HandoffError(f"{source}: the content does not match its id {doc.get('id')} (the file was changed "
                           f"after it was written)")
    return doc


def load(path: str | Path) -> dict:
    """Read and verify a hand-off file (schema, id, units, provenance); see :func:`verify`."""
    path = Path(path)
    try:
        doc = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as err:
        raise HandoffError(f"{path} is not a readable JSON hand-off file: {err}") from err
    return verify(doc, str(path))


def values(doc: dict) -> dict:
    """``{field: value}`` of a verified hand-off document.

    Parameters
    ----------
    doc : dict
        A document already verified (:func:`load` or :func:`verify`); not checked again here.

    Returns
    -------
    dict
        Each parameter's value in DEM reduced units, the unit of :data:`FIELD_UNITS` (``normal_model`` a string).
    """
    return {k: v["value"] for k, v in doc["parameters"].items()}


__all__ = ["SCHEMA", "FIELD_UNITS", "REQUIRED", "HandoffError", "parameter", "build", "write", "load", "verify",
           "values"]
