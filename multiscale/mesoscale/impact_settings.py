"""How a wall impact is run: the knobs of :func:`~multiscale.mesoscale.impact.throw` in one frozen object, each
checked once, when it is made (the start, the stop rule, the time step and its levers, the step budget). DEM
reduced units: lengths d, speeds d/sqrt(d/g), times sqrt(d/g)."""
from __future__ import annotations

from dataclasses import asdict, dataclass, fields

import numpy as np

from ..errors import ParameterError, check_int, check_real
from .settle import REST_SPEED, WINDOW
from .timestep import CONTACT_FRACTION, CONTACT_LIMIT

#: Gap between the aggregate's lowest sphere and the wall at the start, d.
START_GAP = 0.05
#: Contact times between two settle checks.
CHECK_INTERVAL = 5.0
#: Default impact direction: straight down onto the wall.
DOWN = (0.0, 0.0, -1.0)
def check_direction(direction) -> list[float]:
    """A unit 3-vector towards the wall (z < 0) as a list, rounded to 12 digits so that it keys runs stably.

    Raises
    ------
    multiscale.errors.ParameterError
        Not a finite 3-vector with z < 0.
    """
    u = np.asarray(direction, dtype=float)
    if u.shape != (3,) or not np.all(np.isfinite(u)) or u[2] >= 0:
        raise ParameterError("direction", direction, "a finite 3-vector pointing towards the wall (z < 0)")
    scaled = u / np.max(np.abs(u))  # no overflow of the length for huge components
    unit = scaled / np.linalg.norm(scaled)
    if not np.all(np.isfinite(unit)) or unit[2] >= 0:
        raise ParameterError("direction", direction, "a finite 3-vector pointing towards the wall (z < 0)")
    return [round(float(c), 12) + 0.0 for c in unit]


def _flag(name: str, value) -> bool:
    if not isinstance(value, bool):
        raise ParameterError(name, value, "true or false")
    return value


@dataclass(frozen=True)
class ImpactSettings:
    """The knobs of a throw (validated on construction; defaults as :func:`~multiscale.mesoscale.impact.throw`).

    Attributes
    ----------
    direction : tuple of 3 floats, default DOWN
        Towards the wall (z < 0); stored normalised (:func:`check_direction`).
    wall_adhesion : bool, default True
        The law's own (JKR) wall, or its Hertz version without adhesion.
    gap : float, default START_GAP
        Start height of the lowest sphere above the wall, > 0, d.
    max_time : float or None, default None
        Time limit, > 0, sqrt(d/g); None: :func:`~multiscale.mesoscale.impact.default_max_time`.
    window, check_interval, rest_speed : int, float, float
        The stop rule (:class:`~multiscale.mesoscale.settle.SettleRule`): equal settled checks that end a run (1 to
        10,000), contact times between checks (> 0), resting speed as a fraction of v0 ([0, 1]).
    adaptive : bool, default True
        False runs the whole ``max_time`` (``settled`` then says whether the final state passes the test once).
    dt : float or None, default None
        A time step (> 0, sqrt(d/g); refused above the stability limit when the throw starts) instead of the
        automatic one.
    max_steps : int or None, default None
        The most steps allowed (>= 1; default :data:`~multiscale.mesoscale.timestep.DEFAULT_MAX_STEPS`).
    contact_fraction : float, default CONTACT_FRACTION
        The automatic step as a fraction of the Hertz contact time, in (0, CONTACT_LIMIT].
    follow_contacts, drop_departed : bool, default False
        Re-choose the step at each check for the fastest closing contact (not with ``dt``); remove the fragments
        that have left for good from LAMMPS and carry them on ballistically.

    Raises
    ------
    multiscale.errors.ParameterError
        A value out of range or of the wrong kind, or ``follow_contacts`` with ``dt``, naming the field.
    """
    direction: tuple = DOWN
    wall_adhesion: bool = True
    gap: float = START_GAP
    max_time: float | None = None
    window: int = WINDOW
    check_interval: float = CHECK_INTERVAL
    rest_speed: float = REST_SPEED
    adaptive: bool = True
    dt: float | None = None
    max_steps: int | None = None
    contact_fraction: float = CONTACT_FRACTION
    follow_contacts: bool = False
    drop_departed: bool = False

    def __post_init__(self):
        object.__setattr__(self, "direction", tuple(check_direction(self.direction)))
        for name in ("wall_adhesion", "adaptive", "follow_contacts", "drop_departed"):
            _flag(name, getattr(self, name))
        check_real("gap", self.gap, 0.0, None, lo_open=True)
        if self.max_time is not None:
            check_real("max_time", self.max_time, 0.0, None, lo_open=True)
        check_int("window", self.window, 1, 10_000)
        check_real("check_interval", self.check_interval, 0.0, None, lo_open=True)
        check_real("rest_speed", self.rest_speed, 0.0, 1.0)
        if self.dt is not None:
            check_real("dt", self.dt, 0.0, None, lo_open=True)
        if self.max_steps is not None:
            check_int("max_steps", self.max_steps, 1, None)
        check_real("contact_fraction", self.contact_fraction, 0.0, CONTACT_LIMIT, lo_open=True)
        if self.follow_contacts and self.dt is not None:
            raise ParameterError("follow_contacts", True, "off when a time step dt is given (the followed step is "
                                                          "chosen automatically)")

    def levers(self) -> dict:
        """The integration levers (``contact_fraction``, ``follow_contacts``, ``drop_departed``) set otherwise than
        their defaults: what a campaign run's identity carries."""
        default = ImpactSettings()
        return {k: getattr(self, k) for k in INTEGRATION_LEVERS if getattr(self, k) != getattr(default, k)}

    def to_dict(self) -> dict:
        """Every field (direction as a list), DEM reduced units."""
        return asdict(self) | {"direction": list(self.direction)}


#: The integration levers of a throw: cost against accuracy (``workflows/benchmarks/time_to_answer.py``).
INTEGRATION_LEVERS = ("contact_fraction", "follow_contacts", "drop_departed")


def impact_settings(settings: ImpactSettings | None, given: dict) -> ImpactSettings:
    """``settings``, or one built from the keywords ``given`` (fields of :class:`ImpactSettings`); both at once is
    refused (a keyword would be ignored), an unknown keyword is named."""
    if settings is not None and given:
        raise ParameterError("settings", sorted(given), "given alone: pass ImpactSettings or its fields as "
                                                        "keywords, not both")
    unknown = sorted(set(given) - {f.name for f in fields(ImpactSettings)})
    if unknown:
        raise ParameterError(unknown[0], given[unknown[0]], f"a field of ImpactSettings "
                                                            f"({', '.join(f.name for f in fields(ImpactSettings))})")
    return settings if settings is not None else ImpactSettings(**given)


__all__ = ["START_GAP", "CHECK_INTERVAL", "DOWN", "INTEGRATION_LEVERS", "check_direction", "ImpactSettings",
           "impact_settings"]
