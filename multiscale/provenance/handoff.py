"""Parameter hand-off files (schema ``multiscale.handoff/5``): the mesoscale contact parameters (fields, units and
ranges declared by the material and the sub-models of :mod:`multiscale.laws`; ``normal_model`` and
``damping_rule`` name the law), each with value, unit, uncertainty, method, parent record ids and ``origin``
("measured" from the atoms or "scene", chosen), the measured scale mapping from the atomistic units (the ``scale``
section, each factor with the same provenance), plus the content id of the whole file. Parameter units are DEM
reduced units (:class:`multiscale.units.DEMUnits`: d, m, sqrt(d/g)). Background: ``docs/provenance.md``.
"""
from __future__ import annotations

import json
import os
import math
from pathlib import Path

from .. import laws
from ..errors import MultiscaleError, ParameterError
from ..io import relative_to_folder, resolve_in_folder, write_atomic
from .records import RecordError, Store, canonical_json, content_id

SCHEMA = "multiscale.handoff/5"

_SCHEMA = laws.handoff_schema()
#: The unit each field must carry (declared by the material and the sub-models, :mod:`multiscale.laws`).
FIELD_UNITS = _SCHEMA["units"]
#: Fields whose value is a list of numbers, each inside the field's range (a damping table: speeds, coefficients).
LIST_FIELDS = _SCHEMA["lists"]
#: The material, its normal model and its damping (the rule and the coefficient): what every hand-off names.
REQUIRED = tuple(p.field for p in laws.MATERIAL_PARAMETERS if p.field) + ("damping", "damping_rule", "normal_model")
#: Physical range of each numeric field: (low, high, low open); a value outside is refused, never clipped.
FIELD_RANGES = _SCHEMA["ranges"]
#: Fields that name a sub-model, with the names the registry allows (``normal_model``).
MODEL_FIELDS = _SCHEMA["model_fields"]
NORMAL_MODELS = MODEL_FIELDS["normal_model"]
DAMPING_RULES = MODEL_FIELDS["damping_rule"]


#: The unit of each factor of the ``scale`` section (atomistic LJ units to DEM reduced units).
SCALE_UNITS = {"length": "d/sigma", "mass": "m/m_atom", "time": "sqrt(d/g)/tau", "speed": "(d/sqrt(d/g))/(sigma/tau)",
               "modulus_atomistic": "epsilon/sigma^3", "modulus_crystal": "epsilon/sigma^3",
               "density_atomistic": "m_atom/sigma^3",
               "modulus_dem": "m g/d^2", "density_dem": "m/d^3"}
#: Where each kind of hand-off value must come from: (record kind, path in it); ``{name}`` is the field's name
#: (for rolling and twisting fields: the sub-model's parameter name). Any other source is refused.
SOURCES = {"material": ("bridge.calibration", "inputs.material.{name}"),
           "damping": ("bridge.calibration", "outputs.{name}"),
           "normal_model": ("bridge.handoff_inputs", "inputs.normal_model"),
           "damping_rule": ("bridge.handoff_inputs", "inputs.damping_rule"),
           "friction": ("bridge.handoff_inputs", "inputs.friction"),
           "rolling": ("bridge.handoff_inputs", "inputs.rolling.{name}"),
           "twisting": ("bridge.handoff_inputs", "inputs.twisting.{name}"),
           "scale": ("bridge.scale", "outputs.{name}"),
           "adhesion": ("bridge.adhesion", "outputs.{name}"),
           "sliding": ("bridge.friction", "outputs.{name}"),
           "moments": ("bridge.moments", "outputs.{name}")}


#: Whether each kind of hand-off value is derived from atomistic records ("measured") or chosen ("scene"): the DEM
#: material (modulus, Poisson's ratio) and the sub-models are the scene's today; the damping table and the scale
#: come from the atoms; the surface energy, the friction and the rolling and twisting stiffness and friction are the
#: scene's, or measured ("adhesion": an adhesive sweep gave it; "sliding": an angle series of oblique sweeps did;
#: "moments": a pair turned in contact did). A parameter's ``origin`` must say its kind.
ORIGINS = {"material": "scene", "damping": "measured", "normal_model": "scene", "damping_rule": "scene",
           "friction": "scene", "rolling": "scene", "twisting": "scene", "scale": "measured", "adhesion": "measured",
           "sliding": "measured", "moments": "measured"}
#: Fields that are measured where the atoms gave them and the scene's otherwise: field -> its measured kind.
MEASURABLE = {"surface_energy": "adhesion", "friction": "sliding", "rolling_stiffness": "moments",
              "rolling_friction": "moments", "twisting_stiffness": "moments", "twisting_friction": "moments"}


def _kind_of(field: str, origin: str | None = None) -> tuple[str, str]:
    """(:data:`SOURCES` key, the name its path takes) of hand-off field ``field`` (``scale.<factor>``); a
    :data:`MEASURABLE` field that says ``origin`` "measured" is of its measured kind."""
    if origin == "measured" and field in MEASURABLE:
        return MEASURABLE[field], field
    if field.startswith("scale."):
        return "scale", field[len("scale."):]
    if field in ("youngs_modulus", "poisson", "surface_energy", "diameter", "mass"):
        return "material", field
    if field.startswith("damping") and field != "damping_rule":
        return "damping", field
    slot, _, name = field.partition("_")
    if slot in laws.SLOTS and name and field not in SOURCES:  # a sub-model's parameter: rolling_stiffness, ...
        return slot, name
    return field, field


def expected_source(field: str, origin: str | None = None) -> tuple[str, str]:
    """(record kind, path) that hand-off field ``field`` (``scale.<factor>`` for the scale section) must name as
    its source (:data:`SOURCES`), given the ``origin`` it says (which matters for :data:`MEASURABLE` fields)."""
    key, name = _kind_of(field, origin)
    kind, path = SOURCES.get(key, (SOURCES["rolling"][0], f"inputs.{key}.{{name}}"))  # a sub-model registered later
    return kind, path.format(name=name)


def expected_origin(field: str, origin: str | None = None) -> str:
    """``"measured"`` or ``"scene"``: what hand-off field ``field`` (``scale.<factor>``) is (:data:`ORIGINS`); a
    :data:`MEASURABLE` field may be either, as its ``origin`` says (its source is then checked against it)."""
    return ORIGINS.get(_kind_of(field, origin)[0], "scene")  # a sub-model registered later is the scene's


class HandoffError(MultiscaleError, ValueError):
    """A hand-off file was changed, is of an unknown version, or has a parameter without unit or provenance."""


def parameter(value, unit: str, method: str, parents: list[str], uncertainty=None, source: str | None = None,
              origin: str | None = None) -> dict:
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
    source : str
        Where a parent record holds this very value: ``"<record id>:<dotted path>"``, e.g.
        ``"<id>:outputs.damping"`` (a quantity: value, unit and uncertainty must all agree) or
        ``"<id>:inputs.material.poisson"``; :func:`check_parents` re-derives the value from it.
    origin : str, optional
        ``"measured"`` (derived from atomistic records) or ``"scene"`` (chosen); :func:`build` fills in the field's
        own (:func:`expected_origin`) where None.
    """
    return {"value": value, "unit": unit, "uncertainty": uncertainty, "method": method, "parents": sorted(parents),
            "source": source, "origin": origin}


def build(parameters: dict, store: str | Path, notes: dict | None = None,
          restitution_check: list | None = None, scale: dict | None = None) -> dict:
    """The hand-off document with its ``id`` (:func:`handoff_id`: everything but the store's path).

    Parameters
    ----------
    parameters : dict
        ``{field: parameter(...)}``, DEM reduced units.
    store : path
        The record store its parents live in.
    notes : dict, optional
        Summaries for readers (fit, calibration); hashed with the rest.
    restitution_check : list of dict, optional
        The DEM contact's e against the atomistic e at each fitted speed (hashed with the rest).
    scale : dict, optional
        ``{factor: parameter(...)}``, the atomistic-to-DEM factors (length, mass, time, speed and the properties they
        come from), each a positive number with unit, method, parents and source.

    Raises
    ------
    HandoffError
        A required field missing, an unknown field, a wrong unit, a parameter without provenance.
    """
    parameters = {k: _with_origin(k, p) for k, p in parameters.items()}
    if scale is not None:
        scale = {k: _with_origin(f"scale.{k}", p) for k, p in scale.items()}
    body = {"schema": SCHEMA, "unit_system": "dem_reduced (d = 1, m = 1, time sqrt(d/g))",
            "store": str(Path(store).resolve()), "parameters": parameters, "notes": notes or {}}
    if restitution_check is not None:
        body["restitution_check"] = restitution_check
    if scale is not None:
        body["scale"] = scale
    _check(body)
    return dict(body, id=handoff_id(body))


def _with_origin(field: str, p):
    """Parameter ``p`` with its ``origin`` filled in from the field's kind where it has none."""
    return dict(p, origin=expected_origin(field)) if isinstance(p, dict) and p.get("origin") is None else p


def handoff_id(body: dict) -> str:
    """The content id of a hand-off document: sha256 of the canonical JSON of everything but ``id`` and ``store``
    (where the parent records lie is not what the hand-off says: the same work in two folders has one id, and a
    moved store keeps it; the records themselves are content-addressed, so another store cannot change them)."""
    return content_id({k: v for k, v in body.items() if k not in ("id", "store")})


def write(doc: dict, path: str | Path) -> Path:
    """Write ``doc`` to ``path`` atomically, as indented JSON with sorted keys.

    An existing file with the same ``id`` is rewritten; any other existing file there (different id, or not JSON)
    is refused. ``doc`` itself is not verified here (:func:`build` made it valid). The file names its store
    relative to its own folder (the ``store`` is not in the id), so a folder holding both moves as one;
    :func:`load` resolves it back.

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
    if isinstance(doc.get("store"), str):
        doc = dict(doc, store=relative_to_folder(resolve_in_folder(doc["store"], path.parent), path.parent))
    return write_atomic(path, json.dumps(doc, indent=2, sort_keys=True, allow_nan=False) + "\n")


def _check_number(name: str, v, lo: float, hi: float | None, lo_open: bool) -> None:
    if isinstance(v, bool) or not (isinstance(v, (int, float)) and math.isfinite(v)):
        raise HandoffError(f"parameter {name!r} has a non-numeric or non-finite value {v!r}")
    if v < lo or (lo_open and v == lo) or (hi is not None and v >= hi):
        raise HandoffError(f"parameter {name!r} = {v!r} is outside its physical range "
                           f"{'(' if lo_open else '['}{lo}, {'inf' if hi is None else hi})")


def _check_provenance(name: str, p) -> None:
    if not p.get("method") or not p.get("parents"):
        raise HandoffError(f"parameter {name!r} has no provenance (method and parent record ids are required)")
    if p.get("origin") != expected_origin(name, p.get("origin")):
        raise HandoffError(f"parameter {name!r} says origin {p.get('origin')!r}; a {_kind_of(name)[0]} value is "
                           f"{expected_origin(name)!r} ('measured': derived from atomistic records, 'scene': chosen)")
    if not isinstance(p.get("source"), str) or p["source"].split(":", 1)[0] not in p["parents"]:
        raise HandoffError(f"parameter {name!r} names no source among its parents (\"<record id>:<path>\")")
    if name in MEASURABLE and p["origin"] == "measured" and \
            p["source"].split(":", 1)[-1] != expected_source(name, "measured")[1]:  # its record kind: parent_errors
        kind, path = expected_source(name, p["origin"])
        raise HandoffError(f"parameter {name!r} says origin {p['origin']!r}: its source must be {kind}:{path}, not "
                           f"{p['source'].split(':', 1)[-1]}")


def _check_scale(scale) -> None:
    if not isinstance(scale, dict):
        raise HandoffError("field 'scale' is not an object of factors")
    for name, p in scale.items():
        if name not in SCALE_UNITS:
            raise HandoffError(f"scale factor {name!r} is not a known factor ({', '.join(SCALE_UNITS)})")
        if not isinstance(p, dict) or p.get("unit") != SCALE_UNITS[name]:
            raise HandoffError(f"scale factor {name!r} has unit {p.get('unit') if isinstance(p, dict) else None!r}; "
                               f"the factor needs {SCALE_UNITS[name]!r}")
        _check_provenance(f"scale.{name}", p)
        _check_number(f"scale.{name}", p.get("value"), 0.0, None, True)


def _check(body: dict) -> None:  # noqa: C901 (one check per rule, in the order the message names them)
    if body.get("schema") != SCHEMA:
        raise HandoffError(f"schema {body.get('schema')!r} is not {SCHEMA!r} (a file from an older version: "
                           f"rerun fit-dissipation)")
    if "scale" in body:
        _check_scale(body["scale"])
    params = body.get("parameters")
    if not isinstance(params, dict):
        raise HandoffError("field 'parameters' is missing")
    schema = laws.handoff_schema()  # read at every check: a sub-model registered since import counts too
    units, ranges, lists, model_fields = schema["units"], schema["ranges"], schema["lists"], schema["model_fields"]
    for name in REQUIRED:
        if name not in params:
            raise HandoffError(f"parameter {name!r} is missing")
    for name, p in params.items():
        if name not in units:
            raise HandoffError(f"parameter {name!r} is not a known field ({', '.join(units)})")
        if not isinstance(p, dict) or p.get("unit") != units[name]:
            raise HandoffError(f"parameter {name!r} has unit {p.get('unit') if isinstance(p, dict) else None!r}; "
                               f"the field needs {units[name]!r}")
        _check_provenance(name, p)
        v = p.get("value")
        if name in model_fields:
            if v not in model_fields[name]:
                raise HandoffError(f"parameter {name!r} is {v!r}; it must be one of {', '.join(model_fields[name])}")
            continue
        if name in lists:
            if not isinstance(v, list) or not v:
                raise HandoffError(f"parameter {name!r} must be a non-empty list of numbers, not {v!r}")
            for x in v:
                _check_number(name, x, *ranges[name])
            continue
        _check_number(name, v, *ranges[name])
    values = {k: p["value"] for k, p in params.items()}
    for slot in laws.SLOTS:  # each sub-model's fields together, and as its class accepts them
        try:
            laws.from_handoff(slot, values)
        except ParameterError as err:
            raise HandoffError(f"the {slot} sub-model's parameters: {err} (its fields come together, as "
                               f"multiscale.laws declares them)") from None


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
    if handoff_id(body) != doc.get("id"):
        raise HandoffError(f"{source}: the content does not match its id {doc.get('id')} (the file was changed "
                           f"after it was written)")
    return doc


def load(path: str | Path | dict) -> dict:
    """Read and verify a hand-off file (schema, id, units, provenance); see :func:`verify`. The file's relative
    ``store`` (:func:`write`, a bundle's: :func:`multiscale.bridge.lineage.bundle`) is resolved from the file's
    folder; the document returned names it absolutely. A dict is taken as the document itself and verified
    (a relative store then reads from the current folder); anything else but a path is refused (HandoffError)."""
    if isinstance(path, dict):
        return verify(path, "the hand-off document given")
    if not isinstance(path, (str, os.PathLike)):
        raise HandoffError(f"a hand-off is a file path or its document (a dict), not {type(path).__name__}")
    path = Path(path)
    try:
        doc = json.loads(path.read_text())
    except (OSError, ValueError) as err:  # ValueError: invalid JSON, or bytes that are not UTF-8 text
        raise HandoffError(f"{path} is not a readable JSON hand-off file: {err}") from err
    doc = verify(doc, str(path))
    if isinstance(doc.get("store"), str):  # relative to the file's folder (absolute: older files)
        doc["store"] = str(resolve_in_folder(doc["store"], path.parent))
    return doc


def _at(record: dict, path: str):
    node = record
    for key in path.split("."):
        if not isinstance(node, dict) or key not in node:
            raise KeyError(path)
        node = node[key]
    return node


def parent_errors(doc: dict) -> list[str]:
    """Every parameter re-derived from its parent records: what differs, one message each (none: all agree).

    Parameters
    ----------
    doc : dict
        A hand-off document that passed :func:`verify` (DEM reduced units).

    Returns
    -------
    list of str
        Missing or damaged parent records, a source path the record does not have, a value (or, for a quantity,
        its unit or uncertainty) that differs from the record's: each naming the parameter.
    """
    try:
        store = Store(doc["store"], create=False)
    except RecordError as err:
        relative = not Path(doc["store"]).is_absolute()
        return [f"the store of the hand-off: {err} (a hand-off file travels with its records as a bundle: "
                f"`multiscale provenance HANDOFF --bundle DIR` where both lie"
                + ("; a document read as a dict resolves its relative store from the current folder: pass the "
                   "file's path, or load_handoff(path)" if relative else "") + ")"]
    errors = []
    entries = sorted(doc["parameters"].items()) + sorted((f"scale.{k}", v) for k, v in doc.get("scale", {}).items())
    for name, p in entries:
        records = {}
        for pid in p["parents"]:
            try:
                records[pid] = store.load(pid)
            except RecordError as err:
                errors.append(f"parameter {name!r}: parent {err}")
        rid, path = p["source"].split(":", 1)
        if rid not in records:
            continue
        kind, where = expected_source(name, p.get("origin"))
        if (records[rid].get("kind"), path) != (kind, where):
            errors.append(f"parameter {name!r} names the source {records[rid].get('kind')}:{path}; it must come from "
                          f"{kind}:{where}")
            continue
        try:
            expected = _at(records[rid], path)
        except KeyError:
            errors.append(f"parameter {name!r}: its source record {rid} has no {path}")
            continue
        given = {k: p.get(k) for k in ("value", "unit", "uncertainty")} if isinstance(expected, dict) else p["value"]
        if isinstance(expected, dict):
            expected = {k: expected.get(k) for k in ("value", "unit", "uncertainty")}
        if canonical_json(given) != canonical_json(expected):
            errors.append(f"parameter {name!r} is {given!r} but its source {rid}:{path} says {expected!r}")
    return errors


def check_parents(doc: dict) -> dict:
    """Refuse a document whose parameters do not re-derive from their parents (:func:`parent_errors`); return it.

    Raises
    ------
    HandoffError
        Naming every parameter that differs or lacks its parent.
    """
    errors = parent_errors(doc)
    if errors:
        raise HandoffError(f"hand-off {doc.get('id')}: " + "; ".join(errors))
    return doc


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


__all__ = ["SCALE_UNITS", "SOURCES", "ORIGINS", "MEASURABLE", "expected_source", "expected_origin", "SCHEMA",
           "FIELD_UNITS",
           "LIST_FIELDS", "REQUIRED", "HandoffError", "FIELD_RANGES", "MODEL_FIELDS", "NORMAL_MODELS", "DAMPING_RULES",
           "parameter", "build", "write", "load", "verify", "handoff_id", "values", "parent_errors", "check_parents"]
