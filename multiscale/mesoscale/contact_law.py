"""The DEM stage's contact law: read from a hand-off file (:func:`from_handoff`), or the report's when none is
given (:func:`contact_from`), and the overlap aggregates are built at (:func:`bond_overlap`). The laws themselves
(sub-models, LAMMPS words, compatibility) are :mod:`multiscale.laws`'; which sub-model a hand-off describes is
the registry's reading of its fields. DEM reduced units (:class:`multiscale.units.DEMUnits`).
"""
from __future__ import annotations

from pathlib import Path

from .. import laws
from ..laws import ContactModel, DampingTable
from ..provenance import handoff
from .material import REPORT_REGIME, Material, check_material_and_law

#: The report's section 3.3 coefficients used when no hand-off file is given: eta_n = 50, mu = 0.5.
REPORT_DAMPING, REPORT_FRICTION = 50.0, 0.5


def damping_table(doc: dict) -> DampingTable | None:
    """The :class:`~multiscale.laws.DampingTable` of a verified hand-off document, None if it hands over one
    coefficient only."""
    damping = laws.from_handoff("damping", handoff.values(doc))
    return damping if isinstance(damping, DampingTable) else None


def from_handoff(doc_or_path: dict | str | Path, parents: bool = True) -> tuple[Material, ContactModel]:
    """The material and contact law that a hand-off file describes (DEM stage entry point): one law for every run,
    whatever its impact speed (a damping table is applied per contact, by each contact's own closing speed).

    Parameters
    ----------
    doc_or_path : dict or path
        A hand-off document or the path of a hand-off file; its id is checked against its content either way.
    parents : bool
        Also re-derive every parameter from the parent record it names (the records must be in the hand-off's
        store); False only where that was done already (a campaign checks once, its workers then take the document
        as handed over).

    Returns
    -------
    (Material, ContactModel)
        DEM reduced units. The time step is the DEM stage's own, per impact speed (:func:`choose_timestep`).

    Raises
    ------
    multiscale.provenance.HandoffError
        The document was changed, is of an unknown schema, lacks a unit or provenance, has a value outside its
        physical range, or differs from what its parent records say.
    """
    doc = handoff.load(doc_or_path) if isinstance(doc_or_path, (str, Path)) else handoff.verify(doc_or_path)
    if parents:
        handoff.check_parents(doc)
    p = handoff.values(doc)
    material = Material(p["youngs_modulus"], p["poisson"], p["surface_energy"], p["diameter"], p["mass"])
    tangential = laws.from_handoff("tangential", p)
    law = ContactModel.from_material(material, normal=p["normal_model"], damping=laws.from_handoff("damping", p),
                                     friction=None if tangential is None else tangential.friction,
                                     rolling=laws.from_handoff("rolling", p),
                                     twisting=laws.from_handoff("twisting", p))
    return material, law


def contact_from(params: dict | str | Path | None = None, parents: bool = True) -> tuple[Material, ContactModel]:
    """(material, law) from a hand-off document or file (:func:`from_handoff`; ``parents`` as there), or, for
    None, the report regime with damping :data:`REPORT_DAMPING` and friction :data:`REPORT_FRICTION` (DEM reduced
    units)."""
    if params is not None:
        return from_handoff(params, parents)
    return REPORT_REGIME, ContactModel.from_material(REPORT_REGIME, damping=REPORT_DAMPING,
                                                     friction=REPORT_FRICTION)


def bond_overlap(material: Material, law: ContactModel) -> float:
    """Overlap at which aggregates of ``material`` are built for ``law``: its normal model's zero-force overlap for
    the sphere-sphere contact (:meth:`multiscale.laws.NormalModel.bond_overlap`: the JKR delta0 = a0^2 / (3 R*),
    Johnson 1985 sec. 5.5; the DMT delta0; 0 for Hertz), since a bond built at zero overlap snaps in and releases
    energy.

    Parameters
    ----------
    material : Material
        The spheres, DEM reduced units.
    law : ContactModel
        Their contact law; only its normal model matters.

    Returns
    -------
    float
        The overlap delta0 >= 0, d.
    """
    check_material_and_law(material, law)
    return law.normal.bond_overlap(material.pair_contact())


__all__ = ["REPORT_DAMPING", "REPORT_FRICTION", "damping_table", "from_handoff", "contact_from", "bond_overlap"]
