"""Damping sub-models: LAMMPS ``damping <model>``, whose coefficient the normal model carries in its eta_n0 slot,
and :class:`DampingTable`, the bridge's per-contact law: each contact takes its viscoelastic coefficient from a
table by its own closing speed at first touch (the project's pair style ``msgran``, :mod:`multiscale.plugin`).
Units: DEM reduced (per model below, LAMMPS ``pair_style granular`` documentation)."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..errors import ParameterError, check_real
from ..lammps import number
from .base import Parameter, SubModel


@dataclass(frozen=True)
class DampingModel(SubModel):
    """Base of the damping models: one coefficient eta_n0 >= 0 in the model's unit.

    ``refused_with_cohesive``: LAMMPS refuses the model with a cohesive normal model (jkr, dmt).
    """
    coefficient: float = 0.0
    slot: ClassVar[str] = "damping"
    refused_with_cohesive: ClassVar[bool] = False
    #: The damping rule a hand-off names for it (``damping_rule``); "" for models never handed over.
    rule: ClassVar[str] = ""

    def words(self) -> list[str]:
        """``damping <model>`` (the coefficient goes into the normal model's words)."""
        return ["damping", self.keyword or self.model]


@dataclass(frozen=True)
class Viscoelastic(DampingModel):
    """F = -eta m* a v_n (a the contact radius), eta in 1/(d sqrt(d/g)); the one damping a hand-off names."""
    model: ClassVar[str] = "viscoelastic"
    parameters: ClassVar[tuple] = (Parameter("coefficient", "1/(d sqrt(d/g))", 0.0, None, field="damping"),)
    summary: ClassVar[str] = "viscoelastic, F = -eta m* a v_n"
    rule: ClassVar[str] = "constant"


@dataclass(frozen=True)
class Velocity(DampingModel):
    """F = -eta v_n, eta in m/sqrt(d/g)."""
    model: ClassVar[str] = "velocity"
    parameters: ClassVar[tuple] = (Parameter("coefficient", "m/sqrt(d/g)", 0.0, None, label="damping_coefficient"),)
    summary: ClassVar[str] = "linear in the normal speed, F = -eta v_n"


@dataclass(frozen=True)
class MassVelocity(DampingModel):
    """F = -eta m* v_n, eta in 1/sqrt(d/g)."""
    model: ClassVar[str] = "mass_velocity"
    parameters: ClassVar[tuple] = (Parameter("coefficient", "1/sqrt(d/g)", 0.0, None, label="damping_coefficient"),)
    summary: ClassVar[str] = "F = -eta m* v_n"


@dataclass(frozen=True)
class _FromRestitution(DampingModel):
    """A damping whose coefficient is a restitution coefficient in [0, 1]; LAMMPS refuses it with jkr and dmt."""
    parameters: ClassVar[tuple] = (Parameter("coefficient", "1", 0.0, 1.0, label="damping_coefficient"),)
    refused_with_cohesive: ClassVar[bool] = True


@dataclass(frozen=True)
class Tsuji(_FromRestitution):
    """Tsuji et al., Powder Technol. 71 (1992) 239: the damping of a Hertz contact from a restitution coefficient."""
    model: ClassVar[str] = "tsuji"
    summary: ClassVar[str] = "Tsuji 1992, from a restitution coefficient"


@dataclass(frozen=True)
class CoeffRestitution(_FromRestitution):
    """A constant restitution coefficient (LAMMPS ``coeff_restitution``)."""
    model: ClassVar[str] = "coeff_restitution"
    summary: ClassVar[str] = "a constant restitution coefficient"


#: The damping table's hand-off fields: speeds v_i (d/sqrt(d/g)) and viscoelastic coefficients eta_i.
TABLE_SPEEDS = Parameter("speeds", "d/sqrt(d/g)", 0.0, None, lo_open=True, field="damping_speeds")
TABLE_COEFFICIENTS = Parameter("coefficients", "1/(d sqrt(d/g))", 0.0, None, field="damping_coefficients")


@dataclass(frozen=True)
class DampingTable(SubModel):
    """Per-contact viscoelastic damping: each contact takes eta from a table (eta_i calibrated at closing speeds v_i)
    by its own normal closing speed |v_n| at its first step of contact, and keeps it while the contact lasts.

    Between the speeds eta is interpolated linearly in log v; below the first and above the last speed it is held at
    the end value (the extrapolation rule, stated in every hand-off; what the contact then gives is reported there).
    LAMMPS applies one eta to every contact of a run, so the table runs in the project's own pair style
    (``pair_style msgran`` + ``damping viscoelastic/table``, :mod:`multiscale.plugin`); a head-on two-body impact at
    v_i closes at v_i and gets eta_i exactly. :meth:`at` and :meth:`resolve` give the one coefficient a run at an
    impact speed would take (the rule before the per-contact law, kept for comparisons).

    Attributes
    ----------
    speeds : tuple of float
        v_i, strictly increasing, > 0, in d/sqrt(d/g).
    coefficients : tuple of float
        eta_i >= 0, in 1/(d sqrt(d/g)), one per speed.
    """
    speeds: tuple
    coefficients: tuple
    slot: ClassVar[str] = "damping"
    model: ClassVar[str] = "viscoelastic_table"
    keyword: ClassVar[str] = "viscoelastic/table"
    list_parameters: ClassVar[tuple] = (TABLE_SPEEDS, TABLE_COEFFICIENTS)
    summary: ClassVar[str] = "viscoelastic, eta per contact from its closing speed at first touch (table, log-linear)"
    refused_with_cohesive: ClassVar[bool] = False
    plugin: ClassVar[bool] = True
    rule: ClassVar[str] = "per_contact_table"

    def __post_init__(self):
        v = [TABLE_SPEEDS.check(x) for x in self.speeds]
        c = [TABLE_COEFFICIENTS.check(x) for x in self.coefficients]
        if not v or len(v) != len(c):
            raise ParameterError("damping_coefficients", len(c), f"one coefficient per speed ({len(v)} speeds)")
        if any(b <= a for a, b in zip(v[:-1], v[1:], strict=True)):
            raise ParameterError("damping_speeds", list(v), "strictly increasing speeds")
        object.__setattr__(self, "speeds", tuple(v))
        object.__setattr__(self, "coefficients", tuple(c))

    def words(self) -> list[str]:
        """``damping viscoelastic/table N v_1 eta_1 ... v_N eta_N`` (``msgran``'s words; the normal model's eta_n0
        is 0)."""
        table = [number(x) for pair in zip(self.speeds, self.coefficients, strict=True) for x in pair]
        return ["damping", self.keyword, str(len(self.speeds)), *table]

    def to_dict(self) -> dict:
        """``{"speeds": [...], "coefficients": [...]}`` (d/sqrt(d/g), 1/(d sqrt(d/g)))."""
        return {"speeds": list(self.speeds), "coefficients": list(self.coefficients)}

    def handoff_values(self) -> dict:
        """``{"damping_speeds": [...], "damping_coefficients": [...]}``."""
        return {"damping_speeds": list(self.speeds), "damping_coefficients": list(self.coefficients)}

    @classmethod
    def handoff_fields(cls) -> tuple:
        """``("damping_speeds", "damping_coefficients")``."""
        return tuple(p.field for p in cls.list_parameters)

    @classmethod
    def from_handoff(cls, values: dict) -> DampingTable:
        """The table from a hand-off's ``damping_speeds`` and ``damping_coefficients``."""
        return cls(tuple(values["damping_speeds"]), tuple(values["damping_coefficients"]))

    def at(self, velocity: float) -> float:
        """eta at the closing speed ``velocity`` (> 0, d/sqrt(d/g)), in 1/(d sqrt(d/g)) (class docstring)."""
        v = check_real("velocity", velocity, 0.0, None, lo_open=True)
        return float(np.interp(math.log(v), np.log(self.speeds), self.coefficients))

    def resolve(self, velocity: float) -> Viscoelastic:
        """The :class:`Viscoelastic` sub-model with the table's eta at ``velocity`` (d/sqrt(d/g)) for every contact:
        the run-wide rule the per-contact law replaces, for comparisons."""
        return Viscoelastic(self.at(velocity))

    def covers(self, velocity: float) -> bool:
        """Whether ``velocity`` (d/sqrt(d/g)) lies within the calibrated speeds (no extrapolation)."""
        return self.speeds[0] <= velocity <= self.speeds[-1]


__all__ = ["DampingModel", "Viscoelastic", "Velocity", "MassVelocity", "Tsuji", "CoeffRestitution", "DampingTable",
           "TABLE_SPEEDS", "TABLE_COEFFICIENTS"]
