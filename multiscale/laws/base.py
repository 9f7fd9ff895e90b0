"""What every DEM contact sub-model is made of: :class:`Parameter` (name, DEM reduced unit, range, hand-off field)
and :class:`SubModel`, a frozen dataclass that checks its declared parameters on construction and renders its
LAMMPS words. Mirrors LAMMPS's ``GranularModel`` sub-model classes (``src/GRANULAR/gran_sub_mod*.cpp``): one class
per style, each declaring its coefficients (``coeffs_to_local`` range-checks them there). The material's own
parameters (E, nu, gamma, diameter, mass) are declared here once, for the normal models and the hand-off schema.
Units: DEM reduced (:class:`multiscale.units.DEMUnits`: lengths d, masses m, time sqrt(d/g)).
"""
from __future__ import annotations

from dataclasses import dataclass, fields
from typing import ClassVar

from ..errors import ParameterError, check_real
from ..lammps import number


@dataclass(frozen=True)
class Parameter:
    """One coefficient of a sub-model (or of the material), declared once.

    Attributes
    ----------
    name : str
        The attribute of the sub-model that holds it.
    unit : str
        Its DEM reduced unit (as hand-off files write it, e.g. ``"m g/d^2"``; ``"1"`` dimensionless).
    lo, hi : float or None
        Allowed range in ``unit``; None: unbounded on that side.
    lo_open, hi_open : bool
        Whether ``lo`` / ``hi`` themselves are excluded.
    field : str or None
        Its field in a hand-off file; None: never handed over.
    label : str or None
        The name errors give it (default: ``field``, else ``name``).
    """
    name: str
    unit: str
    lo: float | None = 0.0
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    field: str | None = None
    label: str | None = None

    @property
    def error_name(self) -> str:
        """The name a refusal of this parameter gives."""
        return self.label or self.field or self.name

    def check(self, value, name: str | None = None) -> float:
        """``value`` (in :attr:`unit`) as a float if inside the range, else ParameterError naming ``name`` (default
        :attr:`error_name`) and the range."""
        return check_real(name or self.error_name, value, self.lo, self.hi, lo_open=self.lo_open,
                          hi_open=self.hi_open)

    @property
    def handoff_range(self) -> tuple:
        """(low, high, low open) as the hand-off check takes it (the high end is always open there)."""
        return (self.lo, self.hi, self.lo_open)


#: The sphere material's parameters (DEM reduced units); E, nu and gamma are also the normal models' coefficients.
YOUNGS_MODULUS = Parameter("youngs_modulus", "m g/d^2", 0.0, None, lo_open=True, field="youngs_modulus")
POISSON = Parameter("poisson", "1", -1.0, 0.5, lo_open=True, hi_open=True, field="poisson")
SURFACE_ENERGY = Parameter("surface_energy", "m g/d", 0.0, None, field="surface_energy")
DIAMETER = Parameter("diameter", "d", 0.0, None, lo_open=True, field="diameter")
MASS = Parameter("mass", "m", 0.0, None, lo_open=True, field="mass")
MATERIAL_PARAMETERS = (YOUNGS_MODULUS, POISSON, SURFACE_ENERGY, DIAMETER, MASS)


class SubModel:
    """Base of every sub-model class (each a frozen dataclass whose fields are its :attr:`parameters`).

    Class attributes a sub-model declares: ``slot`` (``normal``, ``damping``, ``tangential``, ``rolling``,
    ``twisting``), ``model`` (its registry name, e.g. ``"jkr"``), ``keyword`` (the LAMMPS style word; default the
    model name), ``parameters`` (its :class:`Parameter` declarations, in LAMMPS's coefficient order) and
    ``summary`` (one line, for tables and help texts) and ``plugin`` (whether it runs only in the project's own
    pair style ``msgran``, :mod:`multiscale.plugin`, not in LAMMPS's ``pair granular``).
    """
    plugin: ClassVar[bool] = False
    slot: ClassVar[str] = ""
    model: ClassVar[str] = ""
    keyword: ClassVar[str] = ""
    parameters: ClassVar[tuple] = ()
    summary: ClassVar[str] = ""

    def __post_init__(self):
        for p in self.parameters:
            p.check(getattr(self, p.name))

    def coefficients(self) -> list[str]:
        """The declared parameters as LAMMPS number words, in order."""
        return [number(getattr(self, p.name)) for p in self.parameters]

    def words(self) -> list[str]:
        """This sub-model's words of ``pair_coeff`` (and of ``fix wall/gran ... granular``): slot, style,
        coefficients."""
        return [self.slot, self.keyword or self.model, *self.coefficients()]

    def to_dict(self) -> dict:
        """``{parameter name: value}`` in the declared units (DEM reduced)."""
        return {p.name: getattr(self, p.name) for p in self.parameters}

    def handoff_values(self) -> dict:
        """``{hand-off field: value}`` of the parameters that are handed over (DEM reduced units)."""
        return {p.field: getattr(self, p.name) for p in self.parameters if p.field}

    @classmethod
    def handoff_fields(cls) -> tuple:
        """The hand-off fields of this sub-model's parameters."""
        return tuple(p.field for p in cls.parameters if p.field)

    @classmethod
    def from_handoff(cls, values: dict) -> SubModel:
        """The sub-model from a hand-off's ``{field: value}`` (every one of :meth:`handoff_fields` present; a parameter
        that is never handed over takes its default)."""
        return cls(**{p.name: values[p.field] for p in cls.parameters if p.field})

    @classmethod
    def from_mapping(cls, mapping, name: str) -> SubModel:
        """The sub-model from a table ``{parameter name: value}`` holding exactly its parameters (a scene's),
        refusals naming ``name`` (e.g. ``physics.rolling``) and, for a value, ``name.<parameter>``."""
        keys = [f.name for f in fields(cls)]
        if not isinstance(mapping, dict) or set(mapping) != set(keys):
            raise ParameterError(name, mapping, "a table {" + ", ".join(keys) + "}")
        for p in cls.parameters:
            p.check(mapping[p.name], f"{name}.{p.name}")
        return cls(**mapping)


__all__ = ["Parameter", "SubModel", "YOUNGS_MODULUS", "POISSON", "SURFACE_ENERGY", "DIAMETER", "MASS",
           "MATERIAL_PARAMETERS"]
