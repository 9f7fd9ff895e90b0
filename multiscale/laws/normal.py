"""Normal sub-models: LAMMPS ``hertz/material``, ``jkr`` and ``dmt``, each with the analytic companions every
reader of a contact needs (energy, where LAMMPS drops the contact, the overlap an aggregate is built at, pull-off
force, the work an approach-separation cycle loses). The analytic formulas are :mod:`multiscale.contact`'s; their
sources are named there. Coefficients in DEM reduced units; the companions take a :class:`multiscale.contact.Contact`
in any consistent units.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from ..contact import (Contact, dmt_energy, dmt_equilibrium_overlap, dmt_force, dmt_pulloff_force, hertz_energy,
                       hertz_force, jkr_energy, jkr_equilibrium, jkr_force_at_overlap, jkr_pulloff_force,
                       lammps_detach, work_to_separate)
from ..errors import ParameterError
from ..lammps import number
from .base import POISSON, SURFACE_ENERGY, YOUNGS_MODULUS, SubModel


@dataclass(frozen=True)
class NormalModel(SubModel):
    """Base of the normal models: Young's modulus E > 0 (m g/d^2) and Poisson ratio nu in (-1, 0.5).

    The companions below are class methods of the effective contact (``contact``: R*, E*, m*, gamma in consistent
    units): a model that holds no contact in tension, keeps no hysteresis and is built at zero overlap needs none of
    them overridden.
    """
    youngs_modulus: float
    poisson: float
    slot: ClassVar[str] = "normal"
    cohesive: ClassVar[bool] = False
    parameters: ClassVar[tuple] = (YOUNGS_MODULUS, POISSON)

    def words(self, damping_coefficient: float = 0.0) -> list[str]:
        """``<style> E eta_n0 nu [gamma]``: the normal model carries the damping coefficient (``damping_coefficient``,
        the damping sub-model's unit) in LAMMPS's eta_n0 slot."""
        w = [self.keyword or self.model, number(self.youngs_modulus), number(damping_coefficient),
             number(self.poisson)]
        return w + ([number(self.surface_energy)] if self.cohesive else [])

    #: The model in two words (``"JKR adhesion"``), for method texts.
    title: ClassVar[str] = ""
    #: The pull-off force in words (for the validation notes).
    pulloff_formula: ClassVar[str] = "0"

    @classmethod
    def force(cls, contact: Contact, overlap):
        """Normal force F(delta) on the loading branch, positive repulsive; force, consistent units."""
        raise NotImplementedError

    @classmethod
    def energy(cls, contact: Contact, overlap):
        """Contact energy U(delta), zero at first contact (delta = 0), dU/d delta = F; energy, consistent units."""
        raise NotImplementedError

    @classmethod
    def detach_overlap(cls, contact: Contact) -> float:
        """Overlap <= 0 at which LAMMPS drops a contact of this model (0: when the surfaces part); length."""
        return 0.0

    @classmethod
    def link_distance(cls, contact: Contact) -> float:
        """Largest surface gap >= 0 at which two surfaces are still in contact (-:meth:`detach_overlap`); length."""
        return -cls.detach_overlap(contact)

    @classmethod
    def bond_overlap(cls, contact: Contact) -> float:
        """Overlap >= 0 at which the contact carries no force: where an aggregate is built; length."""
        return 0.0

    @classmethod
    def pulloff_force(cls, contact: Contact) -> float:
        """Largest tensile force the contact carries (>= 0; 0 without adhesion); force, consistent units."""
        return 0.0

    @classmethod
    def work_to_separate(cls, contact: Contact) -> float:
        """Energy an undamped approach-separation cycle loses, W >= 0 (0: the cycle is conservative); energy."""
        return 0.0

    @classmethod
    def sticking_velocity(cls, contact: Contact) -> float:
        """Relative speed below which an undamped impact sticks, sqrt(2 W / m*) (Thornton & Ning, Powder Technol.
        99 (1998) 154); velocity, consistent units (0 when W = 0)."""
        return math.sqrt(2.0 * cls.work_to_separate(contact) / contact.mass)


@dataclass(frozen=True)
class Hertz(NormalModel):
    """Hertz, no adhesion (LAMMPS ``hertz/material E eta_n0 nu``)."""
    model: ClassVar[str] = "hertz"
    title: ClassVar[str] = "Hertz elasticity"
    keyword: ClassVar[str] = "hertz/material"
    summary: ClassVar[str] = "Hertz elastic contact, no adhesion"

    @property
    def surface_energy(self) -> float:
        """0: Hertz has no adhesion (m g/d)."""
        return 0.0

    @classmethod
    def force(cls, contact: Contact, overlap):
        """Hertz F = 4/3 E* R*^(1/2) delta^(3/2) (:func:`multiscale.contact.hertz_force`)."""
        return hertz_force(contact, overlap)

    @classmethod
    def energy(cls, contact: Contact, overlap):
        """Hertz U = 8/15 E* R*^(1/2) delta^(5/2) (:func:`multiscale.contact.hertz_energy`)."""
        return hertz_energy(contact, overlap)


@dataclass(frozen=True)
class _Cohesive(NormalModel):
    """A normal model with a surface energy gamma > 0 (m g/d) per surface (work of adhesion w = 2 gamma)."""
    surface_energy: float
    cohesive: ClassVar[bool] = True
    parameters: ClassVar[tuple] = (YOUNGS_MODULUS, POISSON, SURFACE_ENERGY)

    def __post_init__(self):
        super().__post_init__()
        if self.surface_energy == 0.0:
            raise ParameterError("surface_energy", 0.0, f"> 0 for the adhesive model {self.model} (use 'hertz' "
                                                        "for a contact without adhesion)")


@dataclass(frozen=True)
class JKR(_Cohesive):
    """JKR adhesion (LAMMPS ``jkr E eta_n0 nu gamma``): held in tension down to the load-controlled pull-off point."""
    model: ClassVar[str] = "jkr"
    title: ClassVar[str] = "JKR adhesion"
    summary: ClassVar[str] = "JKR adhesion, contacts held in tension to the pull-off point -F_c"

    pulloff_formula: ClassVar[str] = "3 pi gamma R*"

    @classmethod
    def force(cls, contact: Contact, overlap):
        """JKR force on the stable branch (:func:`multiscale.contact.jkr_force_at_overlap`)."""
        return jkr_force_at_overlap(contact, overlap)

    @classmethod
    def energy(cls, contact: Contact, overlap):
        """JKR elastic + surface energy counted from first contact (:func:`multiscale.contact.jkr_energy`)."""
        return jkr_energy(contact, overlap)

    @classmethod
    def detach_overlap(cls, contact: Contact) -> float:
        """delta_c = -(3 pi^2 gamma^2 R*/(16 E*^2))^(1/3) (:func:`multiscale.contact.lammps_detach`)."""
        return lammps_detach(contact).overlap

    @classmethod
    def bond_overlap(cls, contact: Contact) -> float:
        """delta0 = a0^2 / (3 R*) (:func:`multiscale.contact.jkr_equilibrium`)."""
        return jkr_equilibrium(contact).overlap

    @classmethod
    def pulloff_force(cls, contact: Contact) -> float:
        """F_c = 3 pi gamma R* (:func:`multiscale.contact.jkr_pulloff_force`)."""
        return jkr_pulloff_force(contact)

    @classmethod
    def work_to_separate(cls, contact: Contact) -> float:
        """W of the LAMMPS detachment rule (:func:`multiscale.contact.work_to_separate`)."""
        return work_to_separate(contact, "lammps")


@dataclass(frozen=True)
class DMT(_Cohesive):
    """DMT adhesion (LAMMPS ``dmt E eta_n0 nu gamma``): Hertz minus a constant F_c while the surfaces overlap; the
    force depends on the overlap alone, so an undamped cycle loses nothing (W = 0)."""
    model: ClassVar[str] = "dmt"
    title: ClassVar[str] = "DMT adhesion"
    summary: ClassVar[str] = "DMT adhesion, Hertz minus F_c in contact, no contact in tension"

    pulloff_formula: ClassVar[str] = "4 pi gamma R*"

    @classmethod
    def force(cls, contact: Contact, overlap):
        """DMT F = Hertz F - F_c in contact, 0 apart (:func:`multiscale.contact.dmt_force`)."""
        return dmt_force(contact, overlap)

    @classmethod
    def energy(cls, contact: Contact, overlap):
        """DMT U = Hertz U - F_c delta (:func:`multiscale.contact.dmt_energy`)."""
        return dmt_energy(contact, overlap)

    @classmethod
    def bond_overlap(cls, contact: Contact) -> float:
        """delta0 = (3 pi gamma R*^(1/2) / E*)^(2/3) (:func:`multiscale.contact.dmt_equilibrium_overlap`)."""
        return dmt_equilibrium_overlap(contact)

    @classmethod
    def pulloff_force(cls, contact: Contact) -> float:
        """F_c = 4 pi gamma R* (:func:`multiscale.contact.dmt_pulloff_force`)."""
        return dmt_pulloff_force(contact)


__all__ = ["NormalModel", "Hertz", "JKR", "DMT"]
