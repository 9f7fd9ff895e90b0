"""A DEM contact law composed of sub-models (LAMMPS ``GranularModel``: normal + damping, tangential, rolling,
twisting), turned into exactly the ``pair_coeff`` / ``fix wall/gran`` words it needs, and the flat wall. A law
with a sub-model LAMMPS lacks (the per-contact damping table) runs in the project's own pair style ``msgran`` and
wall fix ``msgran/wall`` (:mod:`multiscale.plugin`), which take the same words.

Each slot holds a registered sub-model (:mod:`multiscale.laws.registry`) that checks its own coefficients;
:meth:`ContactModel.validate` is the one place that checks how they combine (the refusals LAMMPS would raise
mid-set-up, and the combinations DESIGN.md found unsafe). A slot left ``None`` emits nothing: no rolling keyword
without rolling, plain ``hertz/material`` without adhesion. Coefficients in DEM reduced units.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

from ..errors import ParameterError, check_real
from ..lammps import Engine, lammps_word
from ..lammps import number as _num
from ..plugin import STYLE as PLUGIN_PAIR_STYLE
from ..plugin import load_plugin
from .base import SubModel
from .damping import DampingModel, DampingTable, Viscoelastic
from .friction import NO_TANGENTIAL, Mindlin, TwistingMarshall
from .normal import Hertz, NormalModel
from .registry import lookup


#: When a JKR contact breaks (:class:`ContactModel` ``detach``): LAMMPS's rule, or fixed grip (``msgran`` only).
DETACH_RULES = ("lammps", "fixed_grip")
#: The project's flat-wall fix style (the plugin's counterpart of ``wall/gran``).
PLUGIN_WALL_STYLE = "msgran/wall"
#: The sub-models the project's pair style ``msgran`` and wall ``msgran/wall`` run, by slot (an empty slot is
#: always fine): a law that needs the plugin may hold only these.
PLUGIN_MODELS = {"normal": ("hertz", "jkr"), "damping": ("viscoelastic", "viscoelastic_table"),
                 "tangential": ("mindlin",), "rolling": ("sds",), "twisting": ("sds",)}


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
    detach : str, default "lammps"
        When a JKR contact breaks: ``"lammps"``, at the overlap -delta_c where the force reaches -F_c (LAMMPS's
        rule), or ``"fixed_grip"``, at the end of JKR's displacement-controlled stable branch, overlap
        -3^(2/3) delta_c, force -(5/9) F_c (Johnson 1985, sec. 5.5; the report's detachment), in the project's
        pair style ``msgran`` (jkr only).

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
    detach: str = "lammps"

    def __post_init__(self):
        self.validate()

    def validate(self) -> None:
        """Cross-model compatibility, checked once (LAMMPS ``GranularModel::init`` plus DESIGN.md's findings)."""
        if not isinstance(self.normal, NormalModel):
            raise ParameterError("normal", self.normal, "a registered normal sub-model (Hertz, JKR, DMT)")
        for name in ("damping", "tangential", "rolling", "twisting"):
            _slot(self, name)
        if self.detach not in DETACH_RULES:
            raise ParameterError("detach", self.detach, " or ".join(repr(r) for r in DETACH_RULES))
        if self.detach != "lammps" and self.normal.model != "jkr":
            raise ParameterError("detach", self.detach, f"'lammps' with the {self.normal.model} normal model "
                                 f"(fixed_grip is JKR's displacement-controlled detachment)")
        if self.plugin:
            for name, allowed in PLUGIN_MODELS.items():
                sub = getattr(self, name)
                if sub is not None and sub.model not in allowed:
                    raise ParameterError(name, sub.model, f"one of {', '.join(allowed)} with the per-contact "
                                         f"{self.damping.model} damping (the project's pair style "
                                         f"{PLUGIN_PAIR_STYLE} runs these)")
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
    def plugin(self) -> bool:
        """Whether the law runs in the project's own pair style ``msgran`` (a sub-model LAMMPS lacks)."""
        return self.detach != "lammps" or any(getattr(self, name) is not None and getattr(self, name).plugin
                                              for name in ("normal", "damping", "tangential", "rolling", "twisting"))

    @property
    def damping_coefficient(self) -> float:
        """The damping coefficient the normal model carries in LAMMPS's eta_n0 slot, the damping model's unit: 0
        without damping and with the per-contact table (which sets each contact's eta itself)."""
        return self.damping.coefficient if isinstance(self.damping, DampingModel) else 0.0

    def words(self) -> list[str]:
        """The sub-model words after ``pair_coeff * *`` (or after ``granular`` in ``fix wall/gran``)."""
        w = self.normal.words(self.damping_coefficient)
        if self.damping is not None:
            w += self.damping.words()
        w += self.tangential.words() if self.tangential is not None else NO_TANGENTIAL
        for slot in (self.rolling, self.twisting):
            if slot is not None:
                w += slot.words()
        return w + (["detach", self.detach] if self.detach != "lammps" else [])

    def pair_commands(self) -> list[str]:
        """LAMMPS commands for particle-particle contacts: ``pair_style granular`` (``msgran`` for a law that needs
        the plugin, after :meth:`install` loaded it), ``pair_coeff * *`` and ``comm_modify vel yes`` (both styles
        need the ghost atoms' velocities)."""
        style = PLUGIN_PAIR_STYLE if self.plugin else "granular"
        return [f"pair_style {style}", "pair_coeff * * " + " ".join(self.words()), "comm_modify vel yes"]

    def install(self, eng: Engine) -> None:
        """Give the LAMMPS instance ``eng`` this law between its spheres: load the plugin if the law needs it
        (:func:`multiscale.plugin.load_plugin`, which builds it on first use), then :meth:`pair_commands`."""
        if self.plugin:
            load_plugin(eng)
        eng.command(*self.pair_commands())

    def with_run_damping(self, velocity: float) -> ContactModel:
        """The law with one viscoelastic coefficient for every contact, the per-contact table's eta at the impact
        speed ``velocity`` (d/sqrt(d/g)): the run-wide rule the per-contact law replaced, kept for comparisons. A
        law without a table is returned as it is."""
        if not isinstance(self.damping, DampingTable):
            return self
        return self.with_damping(self.damping.at(velocity))

    def without_adhesion(self) -> ContactModel:
        """The same law with the plain Hertz normal model (for a non-adhesive wall)."""
        n = self.normal
        return ContactModel(Hertz(n.youngs_modulus, n.poisson), self.damping, self.tangential, self.rolling,
                            self.twisting)

    def with_damping(self, coefficient) -> ContactModel:
        """The same law with viscoelastic damping ``coefficient`` >= 0 (1/(d sqrt(d/g)); 0: no damping sub-model),
        or with ``coefficient`` itself if it is a damping sub-model (e.g. a :class:`DampingTable`)."""
        if isinstance(coefficient, Viscoelastic):
            coefficient = coefficient.coefficient
        if isinstance(coefficient, (DampingModel, DampingTable)):
            return replace(self, damping=coefficient)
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
    def from_material(cls, material, normal: str = "jkr", damping=0.0, friction: float | None = None,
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
        damping : float or damping sub-model, optional
            Viscoelastic damping coefficient eta >= 0, 1/(d sqrt(d/g)) (0 gives no damping sub-model), or a damping
            sub-model such as the per-contact :class:`DampingTable`.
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
    loses all tension beyond contact); a law that needs the plugin emits the project's ``fix ... msgran/wall``
    with the same words, so each wall contact keeps its own eta too.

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
            One command, ``fix <fix_id> <group> wall/gran granular <law words> zplane <z> NULL`` (z in d;
            ``msgran/wall`` in place of ``wall/gran`` for a law that needs the plugin).
        """
        fix_id, group = lammps_word("fix_id", fix_id), lammps_word("group", group)
        style = PLUGIN_WALL_STYLE if self.law.plugin else "wall/gran"
        return [f"fix {fix_id} {group} {style} granular {' '.join(self.law.words())} zplane {_num(self.z)} NULL"]

    def install(self, eng: Engine, fix_id: str = "wall", group: str = "all") -> None:
        """Add the wall to the LAMMPS instance ``eng`` (loading the plugin first if its law needs it; arguments as
        :meth:`commands`)."""
        if self.law.plugin:
            load_plugin(eng)
        eng.command(*self.commands(fix_id, group))


__all__ = ["PLUGIN_MODELS", "DETACH_RULES", "ContactModel", "FlatWall"]
