"""DEM contact laws composed of sub-models, turned into exactly the LAMMPS GRANULAR words they need.

Mirrors LAMMPS's ``GranularModel`` (``src/GRANULAR/granular_model.cpp``): a contact is a normal model plus damping,
tangential, rolling and twisting sub-models. Each slot here holds a small frozen dataclass that checks its own
coefficients and renders its own keyword; :meth:`ContactModel.validate` is the one place that checks how they combine
(the refusals LAMMPS would otherwise raise mid-set-up, and the combinations DESIGN.md found unsafe). A slot left
``None`` emits nothing: no rolling keyword without rolling, plain ``hertz/material`` without adhesion.
All coefficients are in DEM reduced units (:class:`multiscale.units.DEMUnits`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..contact import jkr_equilibrium
from ..errors import ParameterError, check_real
from ..lammps import lammps_word
from ..lammps import number as _num
from ..provenance import handoff
from .material import REPORT_REGIME, Material

NORMAL_MODELS = ("hertz", "jkr", "dmt")
DAMPING_MODELS = ("viscoelastic", "velocity", "mass_velocity", "tsuji", "coeff_restitution")
#: LAMMPS refuses these damping models with a cohesive (jkr, dmt) normal model (DESIGN.md).
COHESIVE_REFUSED_DAMPING = ("tsuji", "coeff_restitution")


@dataclass(frozen=True)
class Normal:
    """Normal force: ``hertz`` (LAMMPS ``hertz/material E eta nu``), ``jkr`` or ``dmt`` (``E eta nu gamma``).

    Attributes
    ----------
    model : str
        One of :data:`NORMAL_MODELS`: ``"hertz"``, ``"jkr"`` or ``"dmt"``.
    youngs_modulus : float
        Young's modulus E > 0, m g/d^2.
    poisson : float
        Poisson ratio nu in (-1, 0.5), dimensionless.
    surface_energy : float, default 0.0
        Surface energy gamma >= 0, m g/d; must be > 0 for the adhesive models ``jkr`` and ``dmt``.

    Raises
    ------
    multiscale.errors.ParameterError
        An unknown model, a value out of range, or gamma = 0 with ``jkr`` or ``dmt`` (checked on construction).
    """
    model: str
    youngs_modulus: float
    poisson: float
    surface_energy: float = 0.0

    def __post_init__(self):
        if self.model not in NORMAL_MODELS:
            raise ParameterError("normal", self.model, f"one of {', '.join(NORMAL_MODELS)}")
        check_real("youngs_modulus", self.youngs_modulus, 0.0, None, lo_open=True)
        check_real("poisson", self.poisson, -1.0, 0.5, lo_open=True, hi_open=True)
        check_real("surface_energy", self.surface_energy, 0.0, None)
        if self.model != "hertz" and self.surface_energy == 0.0:
            raise ParameterError("surface_energy", 0.0, f"> 0 for the adhesive model {self.model} (use 'hertz' "
                                                        "for a contact without adhesion)")

    @property
    def cohesive(self) -> bool:
        """Whether the model is adhesive (``jkr`` or ``dmt``)."""
        return self.model in ("jkr", "dmt")

    def words(self, damping_coefficient: float) -> list[str]:
        """The normal-model words of ``pair_coeff``, carrying ``damping_coefficient`` (LAMMPS's eta_n0 slot)."""
        if self.model == "hertz":
            return ["hertz/material", _num(self.youngs_modulus), _num(damping_coefficient), _num(self.poisson)]
        return [self.model, _num(self.youngs_modulus), _num(damping_coefficient), _num(self.poisson),
                _num(self.surface_energy)]


@dataclass(frozen=True)
class Damping:
    """Normal damping: LAMMPS ``damping <model>`` with the coefficient the normal model carries.

    Attributes
    ----------
    model : str, default "viscoelastic"
        One of :data:`DAMPING_MODELS`. ``viscoelastic``: F = -eta m* a v_n.
    coefficient : float, default 0.0
        The damping coefficient eta >= 0 (LAMMPS's eta_n0 slot of the normal model): for ``viscoelastic`` in
        1/(d sqrt(d/g)); for the other models in the unit their LAMMPS definition gives it.

    Raises
    ------
    multiscale.errors.ParameterError
        An unknown model or a negative or non-finite coefficient (checked on construction).
    """
    model: str = "viscoelastic"
    coefficient: float = 0.0

    def __post_init__(self):
        if self.model not in DAMPING_MODELS:
            raise ParameterError("damping", self.model, f"one of {', '.join(DAMPING_MODELS)}")
        check_real("damping_coefficient", self.coefficient, 0.0, None)

    def words(self) -> list[str]:
        """This sub-model's words of ``pair_coeff`` (and of ``fix wall/gran ... granular``)."""
        return ["damping", self.model]


@dataclass(frozen=True)
class Tangential:
    """Tangential force: Mindlin no-slip spring with damping and a Coulomb limit (LAMMPS ``tangential mindlin``).

    Spring k_t = 8 G* a (``NULL``: from E and nu; m g/d), damping ``damping_ratio`` times the normal damping, Coulomb
    limit mu |F_ne + 2 F_pulloff| for cohesive models.

    Attributes
    ----------
    friction : float
        Coulomb friction coefficient mu >= 0, dimensionless.
    damping_ratio : float, default 0.0
        Tangential damping as a multiple of the normal damping, >= 0, dimensionless.

    Raises
    ------
    multiscale.errors.ParameterError
        A negative or non-finite value (checked on construction).
    """
    friction: float
    damping_ratio: float = 0.0

    def __post_init__(self):
        check_real("friction", self.friction, 0.0, None)
        check_real("tangential_damping_ratio", self.damping_ratio, 0.0, None)

    def words(self) -> list[str]:
        """This sub-model's words of ``pair_coeff`` (and of ``fix wall/gran ... granular``)."""
        return ["tangential", "mindlin", "NULL", _num(self.damping_ratio), _num(self.friction)]


#: Emitted when no tangential model is asked for: LAMMPS requires one; linear_nohistory with zero coefficients adds
#: no force and keeps no history.
NO_TANGENTIAL = ["tangential", "linear_nohistory", "0", "0"]


@dataclass(frozen=True)
class Rolling:
    """Rolling resistance, spring-dashpot-slider (LAMMPS ``rolling sds k gamma mu``).

    Attributes
    ----------
    stiffness : float
        Rolling stiffness k >= 0, force/length: m g/d.
    damping : float
        Rolling damping gamma >= 0, force/velocity: m sqrt(g/d).
    friction : float
        Rolling friction coefficient mu >= 0, dimensionless.

    Raises
    ------
    multiscale.errors.ParameterError
        A negative or non-finite value (checked on construction).
    """
    stiffness: float
    damping: float
    friction: float

    def __post_init__(self):
        check_real("rolling_stiffness", self.stiffness, 0.0, None)
        check_real("rolling_damping", self.damping, 0.0, None)
        check_real("rolling_friction", self.friction, 0.0, None)

    def words(self) -> list[str]:
        """This sub-model's words of ``pair_coeff`` (and of ``fix wall/gran ... granular``)."""
        return ["rolling", "sds", _num(self.stiffness), _num(self.damping), _num(self.friction)]


@dataclass(frozen=True)
class Twisting:
    """Twisting resistance: ``sds`` or ``marshall`` (LAMMPS ``twisting``).

    ``sds`` takes explicit stiffness, damping and friction; ``marshall`` takes its coefficients from the tangential
    model.

    Attributes
    ----------
    model : str, default "sds"
        ``"sds"`` or ``"marshall"`` (the coefficients below are then not used).
    stiffness : float, default 0.0
        Twisting stiffness >= 0, force*length/rad: m g d per radian.
    damping : float, default 0.0
        Twisting damping >= 0, torque/angular velocity: m d sqrt(g d).
    friction : float, default 0.0
        Twisting friction coefficient >= 0, dimensionless.

    Raises
    ------
    multiscale.errors.ParameterError
        An unknown model or a negative or non-finite value (checked on construction).
    """
    model: str = "sds"
    stiffness: float = 0.0
    damping: float = 0.0
    friction: float = 0.0

    def __post_init__(self):
        if self.model not in ("sds", "marshall"):
            raise ParameterError("twisting", self.model, "one of sds, marshall")
        check_real("twisting_stiffness", self.stiffness, 0.0, None)
        check_real("twisting_damping", self.damping, 0.0, None)
        check_real("twisting_friction", self.friction, 0.0, None)

    def words(self) -> list[str]:
        """This sub-model's words of ``pair_coeff`` (and of ``fix wall/gran ... granular``)."""
        if self.model == "marshall":
            return ["twisting", "marshall"]
        return ["twisting", "sds", _num(self.stiffness), _num(self.damping), _num(self.friction)]


@dataclass(frozen=True)
class ContactModel:
    """A particle-particle contact law: normal + damping, optional tangential, rolling and twisting.

    Coefficients in DEM reduced units (see each sub-model). A slot left None emits nothing (no tangential model:
    :data:`NO_TANGENTIAL`, which LAMMPS needs and which adds no force).

    Attributes
    ----------
    normal : Normal
        Normal force model.
    damping : Damping or None, default None
        Normal damping; None: no ``damping`` keyword and a zero coefficient in the normal model.
    tangential : Tangential or None, default None
        Mindlin friction; None: no tangential force.
    rolling : Rolling or None, default None
        Rolling resistance; needs ``tangential``.
    twisting : Twisting or None, default None
        Twisting resistance; needs ``tangential``, and only ``sds`` is accepted.

    Raises
    ------
    multiscale.errors.ParameterError
        A combination :meth:`validate` refuses (checked on construction).
    """
    normal: Normal
    damping: Damping | None = None
    tangential: Tangential | None = None
    rolling: Rolling | None = None
    twisting: Twisting | None = None

    def __post_init__(self):
        self.validate()

    def validate(self) -> None:
        """Cross-model compatibility, checked once (LAMMPS ``GranularModel::init`` plus DESIGN.md's findings)."""
        if self.normal.cohesive and self.damping is not None and self.damping.model in COHESIVE_REFUSED_DAMPING:
            raise ParameterError("damping", self.damping.model,
                                 f"one of viscoelastic, velocity, mass_velocity with the cohesive normal model "
                                 f"{self.normal.model} (LAMMPS refuses tsuji and coeff_restitution there; "
                                 f"calibrate viscoelastic damping instead)")
        if self.twisting is not None and self.twisting.model == "marshall":
            # marshall takes its coefficients from the tangential model, and the only one here is mindlin, with
            # which LAMMPS mixes units: so marshall is refused in every combination, for the reason that applies
            raise ParameterError("twisting", "marshall",
                                 "sds when the tangential model is mindlin (marshall + mindlin has inconsistent "
                                 "units in LAMMPS and goes unstable at dt = 0.1 Rayleigh time with high friction)"
                                 if self.tangential is not None else "sds (marshall needs a tangential model)")
        if (self.rolling is not None or self.twisting is not None) and self.tangential is None:
            raise ParameterError("tangential", None, "a Tangential model when rolling or twisting is used")

    def words(self) -> list[str]:
        """The sub-model words after ``pair_coeff * *`` (or after ``granular`` in ``fix wall/gran``)."""
        coefficient = 0.0 if self.damping is None else self.damping.coefficient
        w = self.normal.words(coefficient)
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

    def without_adhesion(self) -> "ContactModel":
        """The same law with the plain Hertz normal model (for a non-adhesive wall)."""
        n = self.normal
        return ContactModel(Normal("hertz", n.youngs_modulus, n.poisson), self.damping, self.tangential,
                            self.rolling, self.twisting)

    @classmethod
    def from_material(cls, material: Material, normal: str = "jkr", damping: float = 0.0,
                      friction: float | None = None, tangential_damping_ratio: float = 0.0,
                      rolling: Rolling | None = None, twisting: Twisting | None = None) -> "ContactModel":
        """Contact law for a :class:`Material`.

        The ``normal`` model (``hertz`` whenever gamma = 0), viscoelastic ``damping`` coefficient (omitted when 0),
        Mindlin friction if ``friction`` is given.

        Parameters
        ----------
        material : Material
            The spheres: E (m g/d^2), nu (dimensionless) and gamma (m g/d) are taken from it.
        normal : str, optional
            Normal model, one of :data:`NORMAL_MODELS`, used when gamma > 0 (``hertz``, with gamma dropped, when
            gamma = 0 whatever is asked).
        damping : float, optional
            Viscoelastic damping coefficient eta >= 0, 1/(d sqrt(d/g)); 0 gives no damping sub-model.
        friction : float or None, optional
            Mindlin friction coefficient mu >= 0, dimensionless; None: no tangential model.
        tangential_damping_ratio : float, optional
            Tangential damping as a multiple of the normal damping, dimensionless (used only with ``friction``).
        rolling : Rolling or None, optional
            Rolling sub-model (needs ``friction``).
        twisting : Twisting or None, optional
            Twisting sub-model (needs ``friction``).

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
        check_real("damping", damping, 0.0, None)  # a negative coefficient is refused, never dropped
        model = "hertz" if material.surface_energy == 0.0 else normal
        return cls(Normal(model, material.youngs_modulus, material.poisson,
                          0.0 if model == "hertz" else material.surface_energy),
                   Damping("viscoelastic", damping) if damping > 0 else None,
                   None if friction is None else Tangential(friction, tangential_damping_ratio), rolling, twisting)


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

    def commands(self, fix_id: str = "wall", group: str = "all") -> list[str]:
        """The ``fix wall/gran`` command for ``group`` (the law without adhesion on a non-adhesive wall).

        Parameters
        ----------
        fix_id : str, optional
            LAMMPS fix id (used as given).
        group : str, optional
            LAMMPS group the wall acts on (used as given).

        Returns
        -------
        list of str
            One command, ``fix <fix_id> <group> wall/gran granular <law words> zplane <z> NULL`` (z in d).
        """
        law = self.contact if self.adhesive else self.contact.without_adhesion()
        fix_id, group = lammps_word("fix_id", fix_id), lammps_word("group", group)
        return [f"fix {fix_id} {group} wall/gran granular {' '.join(law.words())} zplane {_num(self.z)} NULL"]


#: The report's section 3.3 coefficients used when no hand-off file is given: eta_n = 50, mu = 0.5.
REPORT_DAMPING, REPORT_FRICTION = 50.0, 0.5


@dataclass(frozen=True)
class DampingTable:
    """A viscoelastic damping coefficient that follows the impact speed: eta_i calibrated at speeds v_i.

    Between the speeds eta is interpolated linearly in log v; below the first and above the last speed it is held at
    the end value (the extrapolation rule, stated in every hand-off; what the contact then gives is reported there).

    Attributes
    ----------
    speeds : tuple of float
        v_i, strictly increasing, > 0, in d/sqrt(d/g).
    coefficients : tuple of float
        eta_i >= 0, in 1/(d sqrt(d/g)), one per speed.
    """
    speeds: tuple
    coefficients: tuple

    def __post_init__(self):
        v = [check_real("damping_speeds", x, 0.0, None, lo_open=True) for x in self.speeds]
        c = [check_real("damping_coefficients", x, 0.0, None) for x in self.coefficients]
        if not v or len(v) != len(c):
            raise ParameterError("damping_coefficients", len(c), f"one coefficient per speed ({len(v)} speeds)")
        if any(b <= a for a, b in zip(v[:-1], v[1:], strict=True)):
            raise ParameterError("damping_speeds", list(v), "strictly increasing speeds")
        object.__setattr__(self, "speeds", tuple(v))
        object.__setattr__(self, "coefficients", tuple(c))

    def at(self, velocity: float) -> float:
        """eta at the impact speed ``velocity`` (> 0, d/sqrt(d/g)), in 1/(d sqrt(d/g)) (class docstring)."""
        v = check_real("velocity", velocity, 0.0, None, lo_open=True)
        return float(np.interp(math.log(v), np.log(self.speeds), self.coefficients))

    def covers(self, velocity: float) -> bool:
        """Whether ``velocity`` (d/sqrt(d/g)) lies within the calibrated speeds (no extrapolation)."""
        return self.speeds[0] <= velocity <= self.speeds[-1]


def damping_table(doc: dict) -> DampingTable | None:
    """The :class:`DampingTable` of a verified hand-off document, None if it hands over one coefficient only."""
    p = handoff.values(doc)
    if "damping_speeds" not in p:
        return None
    return DampingTable(tuple(p["damping_speeds"]), tuple(p["damping_coefficients"]))


def from_handoff(doc_or_path: dict | str | Path, parents: bool = True,
                 velocity: float | None = None) -> tuple[Material, ContactModel]:
    """The material and contact law that a hand-off file describes (DEM stage entry point).

    Parameters
    ----------
    doc_or_path : dict or path
        A hand-off document or the path of a hand-off file; its id is checked against its content either way.
    parents : bool
        Also re-derive every parameter from the parent record it names (the records must be in the hand-off's
        store); False only where that was done already (a campaign checks once, its workers then take the document
        as handed over).
    velocity : float, optional
        The impact speed of the run, d/sqrt(d/g): a hand-off with a damping table (:class:`DampingTable`) gives
        the law its coefficient at that speed. None: the hand-off's ``damping`` (the table's lowest-speed entry).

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
    rolling = (Rolling(p["rolling_stiffness"], p["rolling_damping"], p["rolling_friction"])
               if "rolling_stiffness" in p else None)
    twisting = (Twisting("sds", p["twisting_stiffness"], p["twisting_damping"], p["twisting_friction"])
                if "twisting_stiffness" in p else None)
    table = damping_table(doc)
    damping = p["damping"] if table is None or velocity is None else table.at(velocity)
    law = ContactModel.from_material(material, normal=p["normal_model"], damping=damping,
                                     friction=p.get("friction"), rolling=rolling, twisting=twisting)
    return material, law


def contact_from(params: dict | str | Path | None = None, parents: bool = True,
                 velocity: float | None = None) -> tuple[Material, ContactModel]:
    """(material, law) from a hand-off document or file (:func:`from_handoff`; ``parents`` and ``velocity``,
    d/sqrt(d/g), as there), or, for None, the report regime with damping :data:`REPORT_DAMPING` and friction
    :data:`REPORT_FRICTION` (DEM reduced units)."""
    if params is not None:
        return from_handoff(params, parents, velocity)
    return REPORT_REGIME, ContactModel.from_material(REPORT_REGIME, damping=REPORT_DAMPING,
                                                     friction=REPORT_FRICTION)


def bond_overlap(material: Material, law: ContactModel) -> float:
    """Overlap at which aggregates of ``material`` are built for ``law``.

    The JKR zero-load overlap delta0 = a0^2 / (3 R*) of the sphere-sphere contact for ``jkr`` (a bond built at zero
    overlap snaps in and releases energy), 0 otherwise (Johnson 1985, sec. 5.5;
    :func:`multiscale.contact.jkr_equilibrium`).

    Parameters
    ----------
    material : Material
        The spheres, DEM reduced units.
    law : ContactModel
        Their contact law; only its normal model matters.

    Returns
    -------
    float
        The overlap delta0 >= 0, d (0 for ``hertz`` and ``dmt``).
    """
    return jkr_equilibrium(material.pair_contact()).overlap if law.normal.model == "jkr" else 0.0


__all__ = ["NORMAL_MODELS", "DAMPING_MODELS", "COHESIVE_REFUSED_DAMPING", "NO_TANGENTIAL", "REPORT_DAMPING",
           "REPORT_FRICTION", "Normal", "Damping", "Tangential", "Rolling", "Twisting", "ContactModel", "FlatWall",
           "DampingTable", "damping_table", "from_handoff", "contact_from", "bond_overlap"]
