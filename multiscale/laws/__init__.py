"""DEM contact laws: one class per LAMMPS GRANULAR sub-model (normal, damping, tangential, rolling, twisting),
each declaring its parameters (unit, range, hand-off field), its LAMMPS words, whether it is cohesive, its energy
and link distance; the registry that names them all (:mod:`.registry`), and the composed law with its flat wall
(:mod:`.model`). Every reader (hand-off schema, validation, contact energy, fragments, scenes, the bridge) takes
the models from here. Coefficients in DEM reduced units (:class:`multiscale.units.DEMUnits`).
"""
from ..errors import ParameterError
from .base import MATERIAL_PARAMETERS, Parameter, SubModel
from .damping import CoeffRestitution, DampingModel, DampingTable, MassVelocity, Tsuji, Velocity, Viscoelastic
from .friction import NO_TANGENTIAL, Mindlin, RollingSDS, TwistingMarshall, TwistingSDS
from .model import DETACH_RULES, PLUGIN_MODELS, ContactModel, FlatWall
from .normal import DMT, JKR, Hertz, NormalModel
from .registry import REGISTRY, SLOTS, build, damping_rules, from_handoff, handoff_schema, lookup, models


#: Sliding friction and rolling resistance by their slot names (one model each).
Tangential, Rolling = Mindlin, RollingSDS


def Normal(model: str, youngs_modulus: float, poisson: float, surface_energy: float = 0.0) -> NormalModel:  # noqa: N802
    """The normal sub-model named ``model`` (``REGISTRY['normal']``): E (m g/d^2), nu, and gamma (m g/d; > 0 for a
    cohesive model, 0 for ``hertz``, which has none); ParameterError for an unknown name or a bad value."""
    cls = lookup("normal", model)
    if cls.cohesive:
        return cls(youngs_modulus, poisson, surface_energy)
    if surface_energy != 0.0:
        raise ParameterError("surface_energy", surface_energy, f"0 for the non-adhesive model {model}")
    return cls(youngs_modulus, poisson)


def Damping(model: str = "viscoelastic", coefficient: float = 0.0) -> DampingModel:  # noqa: N802
    """The damping sub-model named ``model`` (``REGISTRY['damping']``) with its coefficient (the model's unit)."""
    return lookup("damping", model)(coefficient)


def Twisting(model: str = "sds", stiffness: float = 0.0, damping: float = 0.0, friction: float = 0.0):  # noqa: N802
    """The twisting sub-model named ``model``: ``sds`` with stiffness (m g d), damping (m d sqrt(g d)) and friction
    (dimensionless); ``marshall`` takes no coefficients (and :class:`ContactModel` refuses it here)."""
    cls = lookup("twisting", model)
    return cls(stiffness, damping, friction) if cls.parameters else cls()


__all__ = ["Parameter", "SubModel", "MATERIAL_PARAMETERS", "NormalModel", "Hertz", "JKR", "DMT", "DampingModel",
           "Viscoelastic", "Velocity", "MassVelocity", "Tsuji", "CoeffRestitution", "DampingTable", "Mindlin",
           "NO_TANGENTIAL", "RollingSDS", "TwistingSDS", "TwistingMarshall", "PLUGIN_MODELS", "DETACH_RULES",
           "ContactModel", "FlatWall", "REGISTRY", "SLOTS", "build", "from_handoff", "handoff_schema", "lookup",
           "models", "damping_rules", "Normal", "Damping", "Tangential", "Rolling", "Twisting"]
