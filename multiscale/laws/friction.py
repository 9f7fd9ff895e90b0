"""The sub-models of the tangential contact: sliding (LAMMPS ``tangential mindlin``), rolling (``rolling sds``)
and twisting (``twisting sds``, ``twisting marshall``) resistance. Coefficients in DEM reduced units."""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from ..lammps import number
from .base import Parameter, SubModel


@dataclass(frozen=True)
class Mindlin(SubModel):
    """Mindlin no-slip spring k_t = 8 G* a (``NULL``: from E and nu), damping ``damping_ratio`` times the normal
    damping, Coulomb limit mu |F_ne + 2 F_pulloff| for cohesive models (LAMMPS ``tangential mindlin``).

    Attributes
    ----------
    friction : float
        Coulomb friction coefficient mu >= 0, dimensionless.
    damping_ratio : float, default 0.0
        Tangential damping as a multiple of the normal damping, >= 0, dimensionless.
    """
    friction: float
    damping_ratio: float = 0.0
    slot: ClassVar[str] = "tangential"
    model: ClassVar[str] = "mindlin"
    parameters: ClassVar[tuple] = (Parameter("friction", "1", 0.0, None, field="friction"),
                                   Parameter("damping_ratio", "1", 0.0, None, label="tangential_damping_ratio"))
    summary: ClassVar[str] = "Mindlin spring, Coulomb limit mu (F_n + 2 F_c)"

    def words(self) -> list[str]:
        """``tangential mindlin NULL <damping_ratio> <friction>``."""
        return ["tangential", "mindlin", "NULL", number(self.damping_ratio), number(self.friction)]


#: Emitted when no tangential model is asked for: LAMMPS requires one; linear_nohistory with zero coefficients adds
#: no force and keeps no history.
NO_TANGENTIAL = ["tangential", "linear_nohistory", "0", "0"]


@dataclass(frozen=True)
class RollingSDS(SubModel):
    """Rolling resistance, spring-dashpot-slider (LAMMPS ``rolling sds k gamma mu``); needs a tangential model.

    Attributes
    ----------
    stiffness : float
        Rolling stiffness k >= 0, force/length: m g/d.
    damping : float
        Rolling damping gamma >= 0, force/velocity: m sqrt(g/d).
    friction : float
        Rolling friction coefficient mu >= 0, dimensionless.
    """
    stiffness: float
    damping: float
    friction: float
    slot: ClassVar[str] = "rolling"
    model: ClassVar[str] = "sds"
    parameters: ClassVar[tuple] = (Parameter("stiffness", "m g/d", 0.0, None, field="rolling_stiffness"),
                                   Parameter("damping", "m sqrt(g/d)", 0.0, None, field="rolling_damping"),
                                   Parameter("friction", "1", 0.0, None, field="rolling_friction"))
    summary: ClassVar[str] = "rolling spring-dashpot-slider"


@dataclass(frozen=True)
class TwistingSDS(SubModel):
    """Twisting resistance, spring-dashpot-slider (LAMMPS ``twisting sds k gamma mu``); needs a tangential model.

    Attributes
    ----------
    stiffness : float, default 0.0
        Twisting stiffness >= 0, force*length/rad: m g d per radian.
    damping : float, default 0.0
        Twisting damping >= 0, torque/angular velocity: m d sqrt(g d).
    friction : float, default 0.0
        Twisting friction coefficient >= 0, dimensionless.
    """
    stiffness: float = 0.0
    damping: float = 0.0
    friction: float = 0.0
    slot: ClassVar[str] = "twisting"
    model: ClassVar[str] = "sds"
    parameters: ClassVar[tuple] = (Parameter("stiffness", "m g d", 0.0, None, field="twisting_stiffness"),
                                   Parameter("damping", "m d sqrt(g d)", 0.0, None, field="twisting_damping"),
                                   Parameter("friction", "1", 0.0, None, field="twisting_friction"))
    summary: ClassVar[str] = "twisting spring-dashpot-slider"


@dataclass(frozen=True)
class TwistingMarshall(SubModel):
    """Marshall's twisting (LAMMPS ``twisting marshall``), coefficients from the tangential model; refused with
    every tangential model here (:attr:`refusal`)."""
    slot: ClassVar[str] = "twisting"
    model: ClassVar[str] = "marshall"
    summary: ClassVar[str] = "Marshall 2009, from the tangential model (refused with mindlin)"
    #: Why :class:`multiscale.laws.ContactModel` refuses it: with a tangential model / without one.
    refusal: ClassVar[tuple] = ("sds when the tangential model is mindlin (marshall + mindlin has inconsistent units "
                                "in LAMMPS and goes unstable at dt = 0.1 Rayleigh time with high friction)",
                                "sds (marshall needs a tangential model)")


__all__ = ["Mindlin", "NO_TANGENTIAL", "RollingSDS", "TwistingSDS", "TwistingMarshall"]
