"""The registry of DEM contact sub-models: the one table that names every model of every slot (as LAMMPS's
``gran_sub_mod_register.cpp`` does: adding a model is one class and one entry here), and what the readers derive
from it: the hand-off schema (fields, units, ranges), lookups by name, and the sub-model a hand-off's fields
describe. Units: DEM reduced (:class:`multiscale.units.DEMUnits`)."""
from __future__ import annotations

from ..errors import ParameterError
from .base import MATERIAL_PARAMETERS, SubModel
from .damping import CoeffRestitution, DampingTable, MassVelocity, Tsuji, Velocity, Viscoelastic
from .friction import Mindlin, RollingSDS, TwistingMarshall, TwistingSDS
from .normal import DMT, JKR, Hertz

#: The slots of a contact, in the order LAMMPS's ``pair_coeff`` takes them.
SLOTS = ("normal", "damping", "tangential", "rolling", "twisting")

#: Every sub-model, by slot and name.
REGISTRY: dict[str, dict[str, type]] = {slot: {} for slot in SLOTS}
for _cls in (Hertz, JKR, DMT, Viscoelastic, Velocity, MassVelocity, Tsuji, CoeffRestitution, DampingTable, Mindlin,
             RollingSDS, TwistingSDS, TwistingMarshall):
    REGISTRY[_cls.slot][_cls.model] = _cls


def models(slot: str) -> tuple[str, ...]:
    """The names registered for ``slot`` (one of :data:`SLOTS`)."""
    return tuple(REGISTRY[slot])


def damping_rules() -> dict[str, type]:
    """``{rule: class}`` of the damping models a hand-off can name in ``damping_rule`` (``constant``: one eta for
    every contact; ``per_contact_table``: each contact's eta from the table by its own closing speed)."""
    return {cls.rule: cls for cls in REGISTRY["damping"].values() if getattr(cls, "rule", "")}


def lookup(slot: str, model: str, name: str | None = None) -> type:
    """The class registered as ``model`` in ``slot``; ParameterError naming ``name`` (default the slot) and the
    names there otherwise."""
    if slot not in REGISTRY:
        raise ParameterError("slot", slot, f"one of {', '.join(SLOTS)}")
    if model not in REGISTRY[slot]:
        raise ParameterError(name or slot, model, f"one of {', '.join(models(slot))}")
    return REGISTRY[slot][model]


def build(slot: str, model: str, *args, **kwargs) -> SubModel:
    """An instance of the ``model`` of ``slot``, its parameters checked (DEM reduced units)."""
    return lookup(slot, model)(*args, **kwargs)


def _declared() -> list:
    """(field, Parameter, list-valued) of the material and of every handed-over sub-model parameter."""
    out = [(p.field, p, False) for p in MATERIAL_PARAMETERS]
    for slot in SLOTS:
        for cls in REGISTRY[slot].values():
            out += [(p.field, p, False) for p in cls.parameters if p.field]
            out += [(p.field, p, True) for p in getattr(cls, "list_parameters", ())]
    return out


def handoff_schema() -> dict:
    """The hand-off fields the registry declares: ``units`` ``{field: unit}``, ``ranges`` ``{field: (low, high,
    low open)}``, ``lists`` (list-valued fields) and ``model_fields`` ``{field: names}`` (``normal_model`` and
    ``damping_rule``).

    Raises
    ------
    ValueError
        Two declarations of one field disagree on its unit or range (a registry defect, found at import).
    """
    units, ranges, lists = {}, {}, []
    for field, p, is_list in _declared():
        if field in units and (units[field], ranges[field]) != (p.unit, p.handoff_range):
            raise ValueError(f"hand-off field {field!r} is declared twice with different units or ranges")
        units[field], ranges[field] = p.unit, p.handoff_range
        if is_list and field not in lists:
            lists.append(field)
    units["normal_model"] = units["damping_rule"] = "-"
    return {"units": units, "ranges": ranges, "lists": tuple(lists),
            "model_fields": {"normal_model": models("normal"), "damping_rule": tuple(damping_rules())}}


def from_handoff(slot: str, values: dict) -> SubModel | None:
    """The sub-model of ``slot`` that a hand-off's ``{field: value}`` describes, None if it names none.

    The normal model is the one ``normal_model`` names, with the material's E, nu and gamma; the damping, the one
    ``damping_rule`` names (:func:`damping_rules`) where the hand-off names one; for the other slots, the registered
    class whose hand-off fields are all present, the one with most fields if several are.

    Raises
    ------
    ParameterError
        Only some of a sub-model's fields present (a half-written slot), an unknown ``damping_rule``, or a
        ``constant`` rule beside a damping table.
    """
    if slot == "normal":
        return lookup("normal", values["normal_model"], "normal_model").from_handoff(values)
    if slot == "damping" and "damping_rule" in values:
        rules = damping_rules()
        rule = values["damping_rule"]
        if rule not in rules:
            raise ParameterError("damping_rule", rule, f"one of {', '.join(rules)}")
        table = [f for f in DampingTable.handoff_fields() if f in values]
        if rules[rule] is not DampingTable and table:
            raise ParameterError("damping_rule", rule, f"per_contact_table when the hand-off has a damping table "
                                                       f"({', '.join(table)})")
        return rules[rule].from_handoff(values)
    best = None
    for cls in REGISTRY[slot].values():
        names = cls.handoff_fields()
        present = [f for f in names if f in values]
        if present and len(present) < len(names):
            raise ParameterError(slot, sorted(present), f"all of {', '.join(names)} together")
        if names and len(present) == len(names) and (best is None or len(names) > len(best.handoff_fields())):
            best = cls
    return None if best is None else best.from_handoff(values)


__all__ = ["SLOTS", "REGISTRY", "models", "damping_rules", "lookup", "build", "handoff_schema", "from_handoff"]
