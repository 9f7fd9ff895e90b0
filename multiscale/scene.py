"""Scenes: what a pipeline run simulates and writes, as frozen dataclasses validated completely when built.

A scene is read from TOML (the shipped ones live in ``multiscale/scenes/``); unknown sections or keys are refused,
so a scene lists exactly the physics and outputs its question needs, and a term that is not listed is not
simulated. Every default is the stage's own constant. Units: atomistic LJ (sigma, sigma/tau), mesoscale DEM
reduced (d, d/sqrt(d/g)).
"""
from __future__ import annotations

import json
import tomllib
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path

from .atomistic.build import DEFAULT_RADIUS, MAX_RADIUS, MIN_RADIUS
from .atomistic.collision import adhesive_pair
from .atomistic.protocol import (DEFAULT_REGISTRY, DEFAULT_THERMOSTAT_STEPS, MAX_ANGLE, MAX_THERMOSTAT_STEPS,
                                 MAX_VELOCITY, REGISTRIES)
from .atomistic.sweep import DEFAULT_SEEDS, DEFAULT_VELOCITIES, MAX_SEEDS
from .bridge.chain import DEFAULT_TARGET, TARGETS
from .bridge.dissipation import MIN_SPEEDS
from .errors import ParameterError, check_int, check_path, check_real, check_reals
from .mesoscale.aggregate import DEFAULT_FRACTAL_DIMENSION, DEFAULT_METHOD, DEFAULT_PREFACTOR, MAX_SPHERES, METHODS
from .mesoscale.campaign import MAX_CLUSTERS, MAX_IMPACT_SPEED
from .laws import lookup

#: The sub-model a scene's ``physics.rolling`` / ``physics.twisting`` table fills (its keys: that class's parameters).
SCENE_MODELS = {"rolling": "sds", "twisting": "sds"}
#: The word that asks the atoms for a physics term's numbers instead of the scene's.
MEASURED = "measured"
#: Default angle series (degrees from the normal) and speed (sigma/tau) of a measured friction.
DEFAULT_FRICTION_ANGLES, DEFAULT_FRICTION_SPEED = (20.0, 45.0, 65.0), 0.5
#: The shipped scenes, by name.
SCENE_DIR = Path(__file__).resolve().parent / "scenes"
DEFAULT_SCENE = SCENE_DIR / "default.toml"
#: Scene defaults that belong to no stage: a mesoscale study that runs in about a minute on 2 cores.
DEFAULT_SPHERES, DEFAULT_CLUSTERS = 200, 4
DEFAULT_IMPACT_SPEEDS = (0.1, 1.0, 3.0, 10.0, 100.0)


def _bool(name: str, value) -> bool:
    if not isinstance(value, bool):
        raise ParameterError(name, value, "true or false")
    return value


@dataclass(frozen=True)
class AtomisticScene:
    """The e(v) sweep, in LJ reduced units.

    Attributes
    ----------
    radius : float, default DEFAULT_RADIUS (6.5)
        Particle radius, in [MIN_RADIUS, MAX_RADIUS] = [2, 60], sigma.
    velocities : tuple of float, default DEFAULT_VELOCITIES
        Relative collision speeds, in (0, MAX_VELOCITY], sigma/tau; stored sorted, without repeats.
    seeds : int, default DEFAULT_SEEDS (3)
        Number of thermal seeds (1..seeds), in [1, MAX_SEEDS], count.
    thermostat_steps : int, default DEFAULT_THERMOSTAT_STEPS (10000)
        Nose-Hoover steps of each thermalisation, in [0, MAX_THERMOSTAT_STEPS], steps.
    registry : str, default "thermal"
        The thermal states: "thermal" (each particle keeps its thermal translation and rotation) or "held" (both
        held at zero, the facets aligned: the report's best case).
    epsilon_cross, cutoff_cross : float or None, default None
        Adhesive particles: an LJ cross interaction of depth in (0, 100] epsilon and cutoff in (2^(1/6), 10] sigma
        (default 2.5) instead of the report's WCA; the hand-off's surface energy is then measured
        (:func:`~multiscale.atomistic.collision.adhesive_pair`). None: WCA, and the scene's surface energy.

    Raises
    ------
    multiscale.errors.ParameterError
        A value out of range, named ``atomistic.<field>`` (checked on construction).
    """
    radius: float = DEFAULT_RADIUS
    velocities: tuple = DEFAULT_VELOCITIES
    seeds: int = DEFAULT_SEEDS
    thermostat_steps: int = DEFAULT_THERMOSTAT_STEPS
    registry: str = DEFAULT_REGISTRY
    epsilon_cross: float | None = None
    cutoff_cross: float | None = None

    def __post_init__(self):
        check_real("atomistic.radius", self.radius, MIN_RADIUS, MAX_RADIUS)
        v = check_reals("atomistic.velocities", self.velocities, 0.0, MAX_VELOCITY, lo_open=True)
        object.__setattr__(self, "velocities", tuple(v))
        if len(set(v)) < MIN_SPEEDS:  # the bridge's fit would refuse them after the whole sweep
            raise ParameterError("atomistic.velocities", list(v), f"at least {MIN_SPEEDS} different speeds (the "
                                 f"fit of e(v) needs more speeds than its smallest form's {MIN_SPEEDS - 1} "
                                 f"parameters)")
        check_int("atomistic.seeds", self.seeds, 1, MAX_SEEDS)
        check_int("atomistic.thermostat_steps", self.thermostat_steps, 0, MAX_THERMOSTAT_STEPS)
        if self.registry not in REGISTRIES:
            raise ParameterError("atomistic.registry", self.registry, f"one of {', '.join(REGISTRIES)}")
        try:
            adhesive_pair(self.epsilon_cross, self.cutoff_cross)
        except ParameterError as err:
            raise ParameterError(f"atomistic.{err.name}", err.value, err.allowed) from None


#: Keys that scenes once had, with why they are gone (refused with that reason).
REMOVED_KEYS = {"bridge.yield_speed_meso": "the scale mapping is measured from the atoms now (the hand-off's scale "
                                           "section), not set by a yield speed"}


@dataclass(frozen=True)
class BridgeScene:
    """How the bridge calibrates the DEM contact (the scale mapping is measured from the atoms, not chosen here:
    :mod:`multiscale.bridge.scale`).

    Attributes
    ----------
    target : {"normal", "budget"}, default DEFAULT_TARGET ("normal")
        The atomistic e the DEM contact is calibrated to: the normal centre-of-mass e, or the energy-budget e.
    friction_angles : tuple of float, default DEFAULT_FRICTION_ANGLES (20, 45, 65)
        The oblique sweeps of a measured friction (``physics.friction = "measured"``): impact angles from the
        normal, in (0, MAX_ANGLE = 80) degrees, stored sorted without repeats.
    friction_speed : float, default DEFAULT_FRICTION_SPEED (0.5)
        Their collision speed, in (0, MAX_VELOCITY] sigma/tau (seeds: the atomistic ones).

    Raises
    ------
    multiscale.errors.ParameterError
        An unknown target or a value out of range, named ``bridge.<field>`` (checked on construction).
    """
    target: str = DEFAULT_TARGET
    friction_angles: tuple = DEFAULT_FRICTION_ANGLES
    friction_speed: float = DEFAULT_FRICTION_SPEED

    def __post_init__(self):
        if self.target not in TARGETS:
            raise ParameterError("bridge.target", self.target, f"one of {', '.join(TARGETS)}")
        angles = check_reals("bridge.friction_angles", self.friction_angles, 0.0, MAX_ANGLE, lo_open=True,
                             hi_open=True)
        if not angles:
            raise ParameterError("bridge.friction_angles", self.friction_angles, f"at least one angle in (0, "
                                                                                  f"{MAX_ANGLE:g}) degrees")
        object.__setattr__(self, "friction_angles", tuple(angles))
        check_real("bridge.friction_speed", self.friction_speed, 0.0, MAX_VELOCITY, lo_open=True)


@dataclass(frozen=True)
class MesoscaleScene:
    """The impact campaign, in DEM reduced units.

    Attributes
    ----------
    spheres : int, default DEFAULT_SPHERES (200)
        Spheres per aggregate, in [1, MAX_SPHERES], count.
    clusters : int, default DEFAULT_CLUSTERS (4)
        Aggregates per impact speed, in [1, MAX_CLUSTERS], count.
    velocities : tuple of float, default DEFAULT_IMPACT_SPEEDS
        Impact speeds, in (0, MAX_IMPACT_SPEED], d/sqrt(d/g); stored sorted, without repeats.
    fractal_dimension : float, default DEFAULT_FRACTAL_DIMENSION (2.05)
        Fractal dimension Df of the aggregates, in (1, 3), dimensionless.
    prefactor : float, default DEFAULT_PREFACTOR (1.3)
        Fractal prefactor kf, > 0, dimensionless.
    method : str, default DEFAULT_METHOD ("pca")
        Aggregation method, one of ``METHODS`` (pca, cca, bcca).

    Raises
    ------
    multiscale.errors.ParameterError
        A value out of range, named ``mesoscale.<field>`` (checked on construction).
    """
    spheres: int = DEFAULT_SPHERES
    clusters: int = DEFAULT_CLUSTERS
    velocities: tuple = DEFAULT_IMPACT_SPEEDS
    fractal_dimension: float = DEFAULT_FRACTAL_DIMENSION
    prefactor: float = DEFAULT_PREFACTOR
    method: str = DEFAULT_METHOD

    def __post_init__(self):
        check_int("mesoscale.spheres", self.spheres, 1, MAX_SPHERES)
        check_int("mesoscale.clusters", self.clusters, 1, MAX_CLUSTERS)
        v = check_reals("mesoscale.velocities", self.velocities, 0.0, MAX_IMPACT_SPEED, lo_open=True)
        object.__setattr__(self, "velocities", tuple(v))
        check_real("mesoscale.fractal_dimension", self.fractal_dimension, 1.0, 3.0, lo_open=True, hi_open=True)
        check_real("mesoscale.prefactor", self.prefactor, 0.0, None, lo_open=True)
        if self.method not in METHODS:
            raise ParameterError("mesoscale.method", self.method, f"one of {', '.join(METHODS)}")


@dataclass(frozen=True)
class PhysicsScene:
    """The terms simulated, in DEM reduced units.

    Attributes
    ----------
    adhesion : bool, default True
        JKR adhesion between spheres; must be true (the bridge calibrates a JKR contact).
    wall_adhesion : bool, default True
        Whether the wall is adhesive (JKR) too.
    friction : float, "measured" or None, default None
        Mindlin friction coefficient mu >= 0, dimensionless; "measured": from an angle series of oblique sweeps
        (``bridge.friction_angles``, :mod:`multiscale.bridge.friction`); None: no tangential force.
    rolling : dict, "measured" or None, default None
        Sds rolling resistance, exactly the keys ``stiffness`` (m g/d), ``damping`` (m sqrt(g/d)) and ``friction``
        (dimensionless); "measured": stiffness and friction from the adhesive pair turned in contact
        (:mod:`multiscale.bridge.moments`; needs ``atomistic.epsilon_cross``), damping 0; None: absent.
    twisting : dict, "measured" or None, default None
        Sds twisting resistance, exactly the keys ``stiffness`` (m g d), ``damping`` (m d sqrt(g d)) and
        ``friction`` (dimensionless); "measured" as for rolling; None: absent.
    gravity : bool, default False
        Must be false: gravity is refused, not implemented (the report ignores it too).

    Raises
    ------
    multiscale.errors.ParameterError
        A flag that is not a bool, ``adhesion`` false, ``gravity`` true, a negative friction, or a rolling or
        twisting table with other keys or bad values (checked on construction, named ``physics.<field>``).
    """
    adhesion: bool = True
    wall_adhesion: bool = True
    friction: float | None = None
    rolling: dict | None = None
    twisting: dict | None = None
    gravity: bool = False

    def __post_init__(self):
        _bool("physics.gravity", self.gravity)
        if self.gravity:
            raise ParameterError("physics.gravity", True, "absent or false: gravity is not implemented yet (the "
                                                          "report ignores it too)")
        if not _bool("physics.adhesion", self.adhesion):
            raise ParameterError("physics.adhesion", False, "true: the bridge calibrates a JKR contact (a scene "
                                 "without adhesion has no dissipation fit to hand over yet)")
        _bool("physics.wall_adhesion", self.wall_adhesion)
        if isinstance(self.friction, str) and self.friction != MEASURED:
            raise ParameterError("physics.friction", self.friction, f"a number >= 0 or {MEASURED!r}")
        if self.friction is not None and self.friction != MEASURED:
            check_real("physics.friction", self.friction, 0.0, None)
        for slot in ("rolling", "twisting"):  # checked now, built by the bridge
            if isinstance(getattr(self, slot), str) and getattr(self, slot) != MEASURED:
                raise ParameterError(f"physics.{slot}", getattr(self, slot), f"a table or {MEASURED!r}")
            if getattr(self, slot) not in (None, MEASURED):
                lookup(slot, SCENE_MODELS[slot]).from_mapping(getattr(self, slot), f"physics.{slot}")
            if getattr(self, slot) is not None and self.friction is None:  # they ride on the tangential model
                raise ParameterError("physics.friction", None, f"a friction coefficient when physics.{slot} is "
                                                               f"listed (rolling and twisting need sliding)")

    def sub_models(self) -> dict:
        """``{slot: sub-model or None}`` of the rolling and twisting tables (:data:`SCENE_MODELS`; a measured one
        is None here: the bridge builds it from the atoms)."""
        return {slot: None if getattr(self, slot) in (None, MEASURED) else
                lookup(slot, SCENE_MODELS[slot])(**getattr(self, slot)) for slot in SCENE_MODELS}

    def measured_modes(self) -> list[str]:
        """The resistances (``rolling``, ``twisting``) the atoms are to measure."""
        return [slot for slot in SCENE_MODELS if getattr(self, slot) == MEASURED]


@dataclass(frozen=True)
class OutputsScene:
    """What is written besides the records and tables.

    Attributes
    ----------
    plots : bool, default True
        Write the PNG figures.
    trajectories : bool, default False
        Write LAMMPS trajectory dumps.

    Raises
    ------
    multiscale.errors.ParameterError
        A value that is not a bool, named ``outputs.<field>`` (checked on construction).
    """
    plots: bool = True
    trajectories: bool = False

    def __post_init__(self):
        _bool("outputs.plots", self.plots)
        _bool("outputs.trajectories", self.trajectories)


_SECTIONS = {"atomistic": AtomisticScene, "bridge": BridgeScene, "mesoscale": MesoscaleScene,
             "physics": PhysicsScene, "outputs": OutputsScene}


@dataclass(frozen=True)
class Scene:
    """A validated scene; ``source`` is the file it came from."""
    atomistic: AtomisticScene = field(default_factory=AtomisticScene)
    bridge: BridgeScene = field(default_factory=BridgeScene)
    mesoscale: MesoscaleScene = field(default_factory=MesoscaleScene)
    physics: PhysicsScene = field(default_factory=PhysicsScene)
    outputs: OutputsScene = field(default_factory=OutputsScene)
    source: str = ""

    def __post_init__(self):
        modes = self.physics.measured_modes()
        if modes and self.atomistic.epsilon_cross is None:
            raise ParameterError(f"physics.{modes[0]}", MEASURED, "a table, or 'measured' with atomistic."
                                 "epsilon_cross (WCA particles do not adhere: there is no contact to turn)")

    def settings(self) -> dict:
        """Every key of the scene as ``{"section.key": value}`` (JSON values: lists for tuples), its file left out:
        what a pipeline folder was made with."""
        return {f"{name}.{k}": v for name in _SECTIONS
                for k, v in json.loads(json.dumps(asdict(getattr(self, name)), default=str)).items()}

    @classmethod
    def from_dict(cls, data: dict, source: str = "") -> Scene:
        """Build from ``{section: {key: value}}``; unknown sections or keys are refused, naming them.

        Parameters
        ----------
        data : dict
            ``{section: {key: value}}`` as read from TOML, in each section's units (atomistic LJ, mesoscale DEM
            reduced); a missing section or key takes its default.
        source : str, optional
            The file it came from, kept as :attr:`source`.

        Returns
        -------
        Scene
            The validated scene.

        Raises
        ------
        multiscale.errors.ParameterError
            An unknown section (named ``[section]``), a section that is not a table, an unknown key (named
            ``section.key``), or a bad value (as the section's class names it).
        """
        sections = {}
        for section, keys in data.items():
            if section not in _SECTIONS:
                raise ParameterError(f"[{section}]", section, f"one of the sections {', '.join(_SECTIONS)}")
            allowed = [f.name for f in fields(_SECTIONS[section])]
            if not isinstance(keys, dict):
                raise ParameterError(f"[{section}]", keys, f"a table of {', '.join(allowed)}")
            for key in keys:
                name = f"{section}.{key}"
                if name in REMOVED_KEYS:
                    raise ParameterError(name, keys[key], f"left out: {REMOVED_KEYS[name]}")
                if key not in allowed:
                    raise ParameterError(f"{section}.{key}", keys[key], f"one of {', '.join(sorted(allowed))}")
            sections[section] = _SECTIONS[section](**keys)
        return cls(**sections, source=source)


def scene_path(path: str | Path | None = None) -> Path:
    """The scene file that ``path`` names.

    The default scene for None, a shipped scene for its bare name (``report_full``), else the path itself.

    Parameters
    ----------
    path : str, path or None, optional
        A scene file, the bare name of a shipped scene (a str without ``/`` or ``.toml`` whose file exists in
        :data:`SCENE_DIR`), or None.

    Returns
    -------
    pathlib.Path
        :data:`DEFAULT_SCENE`, the shipped scene's file, or ``Path(path)``; whether that file exists is not
        checked here.
    """
    if path is None:
        return DEFAULT_SCENE
    check_path("scene", path)
    shipped = SCENE_DIR / f"{path}.toml"
    if isinstance(path, str) and "/" not in path and not path.endswith(".toml") and shipped.is_file():
        return shipped
    return Path(path)


def shipped_scenes() -> list[str]:
    """Names of the scenes that ship with the package."""
    return sorted(p.stem for p in SCENE_DIR.glob("*.toml"))


def load_scene(path: str | Path | None = None) -> Scene:
    """Read and validate a TOML scene (default: the shipped ``default.toml``; a bare name picks a shipped scene).

    Raises
    ------
    multiscale.errors.ParameterError
        A missing or invalid file (named ``--scene``), an unknown section or key, or a bad value (named
        ``section.key``).
    """
    path = scene_path(path)
    if not path.is_file():
        raise ParameterError("--scene", str(path), f"an existing TOML scene file or one of {shipped_scenes()}")
    try:
        data = tomllib.loads(path.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as err:
        raise ParameterError("--scene", str(path), f"valid TOML ({err})") from None
    try:
        return Scene.from_dict(data, str(path))
    except TypeError as err:  # a table where a number belongs, or the like
        raise ParameterError("--scene", str(path), f"well-typed values ({err})") from None


__all__ = ["SCENE_MODELS",
           "SCENE_DIR", "DEFAULT_SCENE", "DEFAULT_SPHERES", "DEFAULT_CLUSTERS", "DEFAULT_IMPACT_SPEEDS", "REMOVED_KEYS",
           "AtomisticScene", "BridgeScene", "MesoscaleScene", "PhysicsScene", "OutputsScene", "Scene", "load_scene",
           "scene_path", "shipped_scenes"]
