"""What the atoms measured beyond the damping, gathered for one hand-off: the surface energy (an adhesive sweep's,
:mod:`.adhesion`), the sliding friction (an angle series, :mod:`.friction`) and the rolling and twisting resistance
(a pair turned in contact, :mod:`.moments`), each a record of the sweep's store or None where not measured, and
the hand-off parameters and notes they give (DEM reduced units).
"""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from ..errors import ParameterError
from ..io import read_json
from ..laws import SubModel, lookup
from ..provenance import handoff
from .adhesion import capture_note
from .friction import FRICTION_METHOD
from .moments import FIELDS, MOMENTS_RULE

#: The name of the quantity each measured record's kind hands over.
QUANTITY = {"bridge.adhesion": "surface_energy", "bridge.friction": "friction"}


def measured_value(record: dict | None):
    """The value of a measured surface energy or friction record's quantity, None for None."""
    return None if record is None else record["outputs"][QUANTITY[record["kind"]]]["value"]


def moments_id(moments, store_path: Path) -> str:
    """The ``atomistic.moments`` record id that ``moments`` names: a folder written by ``multiscale moments --out``
    (its ``moments.json``, whose store must be ``store_path``) or the id itself."""
    path = Path(moments) / "moments.json"
    if not path.is_file():
        return str(moments)
    meta = read_json(path)
    if not isinstance(meta, dict) or "id" not in meta or "store" not in meta:
        raise ParameterError("moments", str(moments), "a folder written by 'multiscale moments --store ... --out'")
    if Path(meta["store"]).resolve() != Path(store_path).resolve():
        raise ParameterError("moments", str(moments), f"moments recorded in the hand-off's store {store_path} "
                                                      f"(multiscale moments --store), not {meta['store']}")
    return meta["id"]


def with_moments(sub_models: dict[str, SubModel | None], record: dict | None) -> dict[str, SubModel | None]:
    """``sub_models`` (slot -> the scene's rolling / twisting or None) with each mode a ``bridge.moments`` record
    measured made ``sds`` with its measured stiffness and friction; the damping stays the scene's (0 where the
    scene has none: a quasi-static turn measures no damping)."""
    if record is None:
        return sub_models
    out = dict(sub_models)
    for mode in record["outputs"]["peaked"]:
        values = {f.split("_", 1)[1]: record["outputs"][f]["value"] for f in FIELDS[mode]}
        scene = sub_models.get(mode)
        if scene is not None and scene.model == "sds":
            out[mode] = replace(scene, **values)
        else:
            out[mode] = lookup(mode, "sds")(**values, damping=0.0)
    return out


def measured_parameters(measured: dict) -> dict:
    """The hand-off parameters (origin "measured", source their record's field) of ``measured``'s records."""
    params = {}
    gamma, friction, moments = (measured.get(k) for k in ("surface_energy", "friction", "moments"))
    if gamma is not None:
        q = gamma["outputs"]["surface_energy"]
        params["surface_energy"] = handoff.parameter(
            q["value"], q["unit"], "measured: gamma = w/2 of the sweep's cross interaction (two (100) half-crystals "
            "separated quasi-statically), mapped by elastic similarity, gamma / (E* R) equal on both scales",
            [gamma["id"]], q["uncertainty"], source=f"{gamma['id']}:outputs.surface_energy", origin="measured")
    if friction is not None:
        q = friction["outputs"]["friction"]
        params["friction"] = handoff.parameter(q["value"], "1", f"measured: {FRICTION_METHOD}", [friction["id"]],
                                               q["uncertainty"], source=f"{friction['id']}:outputs.friction",
                                               origin="measured")
    for mode, peaked in ({} if moments is None else moments["outputs"]["peaked"]).items():
        bound = "" if peaked else " (a lower bound: the moment had not peaked within the turn)"
        for field in FIELDS[mode]:
            q = moments["outputs"][field]
            params[field] = handoff.parameter(
                q["value"], q["unit"], f"measured: an adhesive pair turned quasi-statically in contact, {MOMENTS_RULE}"
                f"{bound}", [moments["id"]], q["uncertainty"], source=f"{moments['id']}:outputs.{field}",
                origin="measured")
    return params


def measured_notes(measured: dict, sweep: dict, speed: float, material, normal: str, table, friction) -> dict:
    """``capture`` for a measured surface energy (:func:`~.adhesion.capture_note`), ``friction`` (the angle
    series' table) for a measured friction, ``moments`` (the atoms' moments and whether they peaked)."""
    notes = {}
    if measured.get("surface_energy") is not None:
        notes["capture"] = capture_note(sweep, speed, material, normal, table, friction)
    if measured.get("friction") is not None:
        out = measured["friction"]["outputs"]
        notes["friction"] = {"record": measured["friction"]["id"], "table": out["table"],
                             "angle": out["angle"]["value"], "at_largest_angle": out["at_largest_angle"]}
    if measured.get("moments") is not None:
        out = measured["moments"]["outputs"]
        notes["moments"] = {"record": measured["moments"]["id"], "peaked": out["peaked"],
                            "atomistic": out["atomistic"]}
    return notes


__all__ = ["QUANTITY", "measured_value", "moments_id", "with_moments", "measured_parameters", "measured_notes"]
