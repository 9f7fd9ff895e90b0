"""A DEM contact law composed of sub-models (LAMMPS ``GranularModel``: normal + damping, tangential, rolling,
twisting), turned into exactly the ``pair_coeff`` / ``fix wall/gran`` words it needs, and the flat wall.

Each slot holds a registered sub-model (:mod:`multiscale.laws.registry`) that checks its own coefficients;
:meth:`ContactModel.validate` is the one place that checks how they combine (the refusals LAMMPS would raise
mid-set-up, and the combinations DESIGN.md found unsafe). A slot left ``None`` emits nothing: no rolling keyword
without rolling, plain ``hertz/material`` without adhesion. Coefficients in DEM reduced units.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

from ..errors import ParameterError, check_real
from ..lammps import lammps_word
from ..lammps import number as _num
from .base import SubModel
from .damping import DampingModel, DampingTable, Viscoelastic
from .friction import NO_TANGENTIAL, Mindlin, TwistingMarshall
from .normal import Hertz, NormalModel
from .registry import lookup


def _slot(law: ContactModel, name: str) -> None:
    value = getattr(law, name)
    if value is not None and (not isinstance(value, SubModel) or value.slot != name):
        raise ParameterError(name, value, f"a registered {name} sub-model (multiscale.laws.REGISTRY['{name}'])")


@dataclass(frozen=True)
class ContactModel:
    """A particle-particle contact law: normal + damping, optional tangential, rolling and twisting.

    Coefficients in DEM reduced units (see each sub-model). A slot left None emits nothing (no tangential model:
    :data:`~multiscale.laws.friction.NO_TANGENTIAL`, which LAMMPS needs and which adds no force).

    Attributes
    ----------
    normal : NormalModel
        Normal force model (``Hertz``, ``JKR``, ``DMT``).
    damping : DampingModel or None, default None
        Normal damping; None: no ``damping`` keyword and a zero coefficient in the normal model.
    tangential : Mindlin or None, default None
        Sliding friction; None: no tangential force.
    rolling : RollingSDS or None, default None
        Rolling resistance; needs ``tangential``.
    twisting : TwistingSDS or None, default None
        Twisting resistance; needs ``tangential`` (``marshall`` is refused).

    Raises
    ------
    multiscale.errors.ParameterError
        A combination :meth:`validate` refuses (checked on construction).
    """
    normal: NormalModel
    damping: DampingModel | None = None
    tangential: Mindlin | None = None
    rolling: object | None = None
    twisting: object | None = None

    def __post_init__(self):
        self.validate()

    def validate(self) -> None:
        """Cross-model compatibility, checked once (LAMMPS ``GranularModel::init`` plus DESIGN.md's findings)."""
        if not isinstance(self.normal, NormalModel):
            raise ParameterError("normal", self.normal, "a registered normal sub-model (Hertz, JKR, DMT)")
        for name in ("damping", "tangential", "rolling", "twisting"):
            _slot(self, name)
        if isinstance(self.damping, DampingTable):
            raise ParameterError("damping", self.damping.model, "one coefficient per run: DampingTable.resolve(v)")
        if self.normal.cohesive and self.damping is not None and self.damping.refused_with_cohesive:
            allowed = [m for m in ("viscoelastic", "velocity", "mass_velocity")
                       if not lookup("damping", m).refused_with_cohesive]
            raise ParameterError("damping", self.damping.model,
                                 f"one of {', '.join(allowed)} with the cohesive normal model {self.normal.model} "
                                 f"(LAMMPS refuses tsuji and coeff_restitution there; calibrate viscoelastic "
                                 f"damping instead)")
        if isinstance(self.twisting, TwistingMarshall):
            # marshall takes its coefficients from the tangential model, and the only one here is mindlin, with
            # which LAMMPS mixes units: so marshall is refused in every combination, for the reason that applies
            raise ParameterError("twisting", "marshall", TwistingMarshall.refusal[self.tangential is None])
        if (self.rolling is not None or self.twisting is not None) and self.tangential is None:
            raise ParameterError("tangential", None, "a Tangential model when rolling or twisting is used")

    @property
    def damping_coefficient(self) -> float:
        """The damping coefficient the normal model carries (0 without damping), the damping model's unit."""
        return 0.0 if self.damping is None else self.damping.coefficient

    def words(self) -> list[str]:
        """The sub-model words after ``pair_coeff * *`` (or after ``granular`` in ``fix wall/gran``)."""
        w = self.normal.words(self.damping_coefficient)
        if self.damping is not None:
            w += self.damping.words()
        w += self.tangential.words() if self.tangential is not None else NO_TANGENTIAL
        for slot in (self.rolling, self.twisting):
            if slot is not None:
                w += slot.words()
        return w

    def pair_commands(self) -> list[str]:
        """LAMMPS commands for particle-particle contacts (``comm_modify vel yes`` is required by pair granular)."""
        return ["pair_style granular", "pair_coeff * * " + " ".join(self.words()), "comm_modify vel yes"]

    def without_adhesion(self) -> ContactModel:
        """The same law with the plain Hertz normal model (for a non-adhesive wall)."""
        n = self.normal
        return ContactModel(Hertz(n.youngs_modulus, n.poisson), self.damping, self.tangential, self.rolling,
                            self.twisting)

    def with_damping(self, coefficient: float) -> ContactModel:
        """The same law with viscoelastic damping ``coefficient`` >= 0 (1/(d sqrt(d/g))); 0: no damping sub-model."""
        damping = Viscoelastic(coefficient)  # checked here, once: a negative coefficient is refused, never dropped
        return replace(self, damping=damping if damping.coefficient > 0 else None)

    def describe(self) -> dict:
        """``{slot: {"model": name, parameter: value, ...}}`` of the filled slots (DEM reduced units)."""
        out = {}
        for name in ("normal", "damping", "tangential", "rolling", "twisting"):
            sub = getattr(self, name)
            if sub is not None:
                out[name] = {"model": sub.model, **sub.to_dict()}
        return out

    @classmethod
    def from_material(cls, material, normal: str = "jkr", damping: float = 0.0, friction: float | None = None,
                      tangential_damping_ratio: float = 0.0, rolling=None, twisting=None) -> ContactModel:
        """Contact law for a material (anything with ``youngs_modulus``, ``poisson``, ``surface_energy``).

        The ``normal`` model (``hertz`` whenever gamma = 0), viscoelastic ``damping`` coefficient (omitted when 0),
        Mindlin friction if ``friction`` is given.

        Parameters
        ----------
        material : multiscale.mesoscale.Material
            The spheres: E (m g/d^2), nu (dimensionless) and gamma (m g/d) are taken from it.
        normal : str, optional
            Normal model, a name of ``REGISTRY['normal']``, used when gamma > 0 (``hertz``, with gamma dropped,
            when gamma = 0 whatever is asked).
        damping : float, optional
            Viscoelastic damping coefficient eta >= 0, 1/(d sqrt(d/g)); 0 gives no damping sub-model.
        friction : float or None, optional
            Mindlin friction coefficient mu >= 0, dimensionless; None: no tangential model.
        tangential_damping_ratio : float, optional
            Tangential damping as a multiple of the normal damping, dimensionless (used only with ``friction``).
        rolling, twisting : sub-model or None, optional
            Rolling / twisting sub-models (need ``friction``).

        Returns
        -------
        ContactModel
            The law, DEM reduced units.

        Raises
        ------
        multiscale.errors.ParameterError
            A negative ``damping`` (refused, never dropped), an unknown ``normal`` model, a bad ``friction`` or
            ratio, or a combination :meth:`validate` refuses (rolling or twisting without friction).
        """
        model = lookup("normal", "hertz" if material.surface_energy == 0.0 else normal, "normal")
        e, nu = material.youngs_modulus, material.poisson
        law = cls(model(e, nu) if not model.cohesive else model(e, nu, material.surface_energy), None,
                  None if friction is None else Mindlin(friction, tangential_damping_ratio), rolling, twisting)
        return law.with_damping(damping)


@dataclass(frozen=True)
class FlatWall:
    """A flat wall normal to z at height ``z`` below the particles, with the particles' contact law, adhesive or not.

    Emits ``fix wall/gran ... granular <law> zplane z NULL`` (never a region wall: with jkr, ``wall/gran/region``
    loses all tension beyond contact).

    Attributes
    ----------
    contact : ContactModel
        The particles' contact law, used for the wall too.
    z : float, default 0.0
        Height of the wall plane, d (finite).
    adhesive : bool, default True
        Use the law as it is (True) or its Hertz version without adhesion (:meth:`ContactModel.without_adhesion`).

    Raises
    ------
    multiscale.errors.ParameterError
        A non-finite ``z`` (checked on construction).
    """
    contact: ContactModel
    z: float = 0.0
    adhesive: bool = True

    def __post_init__(self):
        check_real("wall_z", self.z)

    @property
    def law(self) -> ContactModel:
        """The law the wall applies: the particles' law, or its Hertz version on a non-adhesive wall."""
        return self.contact if self.adhesive else self.contact.without_adhesion()

    def commands(self, fix_id: str = "wall", group: str = "all") -> list[str]:
        """The ``fix wall/gran`` command for ``group`` (the law without adhesion on a non-adhesive wall).

        Parameters
        ----------
        fix_id : str, optional
            LAMMPS fix id (checked as one LAMMPS word).
        group : str, optional
            LAMMPS group the wall acts on (checked as one LAMMPS word).

        Returns
        -------
        list of str
            One command, ``fix <fix_id> <group> wall/gran granular <law words> zplane <z> NULL`` (z in d).
        """
        fix_id, group = lammps_word("fix_id", fix_id), lammps_word("group", group)
        return [f"fix {fix_id} {group} wall/gran granular {' '.join(self.law.words())} zplane {_num(self.z)} NULL"]


__all__ = ["ContactModel", "FlatWall"]
