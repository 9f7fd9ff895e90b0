"""Time step and neighbour skin for DEM runs, from the Hertz contact time of the fastest impact and the Rayleigh
time of a sphere (DEM reduced units: time in sqrt(d/g), lengths in d). LAMMPS has no time-step check for granular
contacts: :func:`choose_timestep` picks dt = min(t_c(v_max) / 50, 0.2 t_R) (or another fraction of t_c) and refuses
steps beyond min(t_c(v_max) / 10, 0.5 t_R); :func:`impact_timestep` takes the smaller of a wall impact's two
contacts and :func:`check_steps` refuses a run that would need too many steps. :func:`check_speed` is the one
check of an impact speed: the :class:`ImpactSpeed` it returns is passed on and never checked again.

Background: ``docs/dem.md``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ..contact import Contact, hertz_contact_time, hertz_max_overlap, rayleigh_time
from ..errors import ParameterError, check_int, check_real
from .material import Material

#: Default step dt = min(CONTACT_FRACTION t_c(v_max), RAYLEIGH_FRACTION t_R): fifty steps per Hertz contact keep the
#: elastic rebound exact to ~1e-4 in e (tested at v = 100).
CONTACT_FRACTION, RAYLEIGH_FRACTION = 1.0 / 50.0, 0.2
#: Largest step accepted, min(CONTACT_LIMIT t_c(v_max), RAYLEIGH_LIMIT t_R): at ten steps per contact velocity Verlet
#: on the stiff Hertz spring still gives a result but no longer a quantitative one.
CONTACT_LIMIT, RAYLEIGH_LIMIT = 1.0 / 10.0, 0.5
#: Neighbour lists are rebuilt at most this often by the fastest particle: skin = 2 x REBUILD_STEPS x v_max dt.
REBUILD_STEPS = 10
#: Largest Hertz impact overlap accepted, as a fraction of the sphere radius: beyond it small-strain contact theory
#: is meaningless and, on a LAMMPS flat wall, a sphere whose centre crosses the plane is pushed through it.
MAX_OVERLAP_FRACTION = 0.5
#: Sanity cap on DEM impact speeds, d/sqrt(d/g) (the overlap rule refuses far lower ones for real materials).
MAX_SPEED = 1e6
#: Smallest neighbour skin, d.
MIN_SKIN = 0.05


class ImpactSpeed(float):
    """An impact speed in (0, :data:`MAX_SPEED`] d/sqrt(d/g) that :func:`check_speed` has checked: the throw, its
    time step and its settle rule take it as it is (validated once, at the edge)."""

    __slots__ = ()


def check_speed(name: str, value) -> ImpactSpeed:
    """``value`` as an :class:`ImpactSpeed` (d/sqrt(d/g)): a real number in (0, :data:`MAX_SPEED`], refused with a
    ParameterError naming ``name`` otherwise; one already checked is returned as it is."""
    if isinstance(value, ImpactSpeed):
        return value
    return ImpactSpeed(check_real(name, value, 0.0, MAX_SPEED, lo_open=True))


def rayleigh_cap(contact_fraction: float) -> float:
    """The Rayleigh-time fraction that caps the automatic step for a given contact fraction: it scales with it,
    RAYLEIGH_FRACTION x contact_fraction / CONTACT_FRACTION (0.2 t_R at the default 1/50, so one knob coarsens
    both resolutions alike), at most RAYLEIGH_LIMIT (0.5 t_R, reached at 1/20); dimensionless."""
    return min(RAYLEIGH_LIMIT, RAYLEIGH_FRACTION * contact_fraction / CONTACT_FRACTION)


@dataclass(frozen=True)
class TimeStep:
    """A chosen time step, the refusal limit, the times they come from, which governs, and the skin.

    Attributes
    ----------
    dt : float
        Time step, in sqrt(d/g).
    limit : float
        Largest accepted step min(t_c / 10, 0.5 t_R), in sqrt(d/g).
    contact_time : float
        Hertz contact time t_c at ``max_speed``, in sqrt(d/g).
    rayleigh_time : float
        Rayleigh time t_R of one sphere, in sqrt(d/g).
    governed_by : str
        ``"contact time"``, ``"Rayleigh time"`` (whichever set the default step) or ``"user"`` (a given ``dt``).
    skin : float
        Neighbour-list skin, in d.
    max_speed : float
        Largest relative impact speed the step is for, in d/sqrt(d/g).
    """
    dt: float
    limit: float
    contact_time: float
    rayleigh_time: float
    governed_by: str
    skin: float
    max_speed: float


def choose_timestep(contact: Contact, max_speed: float, dt: float | None = None,
                    min_skin: float = MIN_SKIN, contact_fraction: float = CONTACT_FRACTION) -> TimeStep:
    """Time step and neighbour skin for impacts up to relative speed ``max_speed`` on ``contact``.

    Parameters
    ----------
    contact : multiscale.contact.Contact
        Effective contact, in DEM reduced units (lengths in d, masses in m, Young's modulus in m g/d^2).
    max_speed : float
        Largest relative impact speed, in (0, 1e6], in d/sqrt(d/g).
    dt : float, optional
        A time step > 0 chosen by the user, in sqrt(d/g): kept if within the limit, else refused with the limit named.
        Default: the automatic step.
    min_skin : float, default 0.05
        Smallest neighbour skin, in d.
    contact_fraction : float, default 1/50
        The automatic step as a fraction of t_c(max_speed), in (0, :data:`CONTACT_LIMIT`]; the Rayleigh cap scales
        with it (:func:`rayleigh_cap`). 1/20 is the faster setting that the trade-off study (200 spheres) and
        ``workflows/benchmarks/time_to_answer.py`` (4,096) measured within the ensemble noise; ``docs/dem.md``.

    Returns
    -------
    TimeStep
        The step, the limit, t_c, t_R, what governs and the skin.

    Raises
    ------
    ParameterError
        ``max_speed`` is out of range or its Hertz overlap would exceed :data:`MAX_OVERLAP_FRACTION` of the sphere
        radius, or ``dt`` is not positive or exceeds the limit.

    Notes
    -----
    The step must resolve the shortest Hertz contact, which is that of the fastest impact (t_c ~ v^(-1/5)), and the
    Rayleigh-wave time of a sphere (Li, Xu & Thornton 2005): dt = min(t_c(v_max) / 50, 0.2 t_R) by default (other
    contact fractions f: min(f t_c, rayleigh_cap(f) t_R)), steps
    beyond min(t_c(v_max) / 10, 0.5 t_R) refused. The skin is 2 x 10 x max_speed x dt (a rebuild at most every
    :data:`REBUILD_STEPS` = 10 steps) and at least ``min_skin``. The rule and its tests: ``docs/dem.md``.
    """
    v = check_speed("max_speed", max_speed)
    fraction = check_real("contact_fraction", contact_fraction, 0.0, CONTACT_LIMIT, lo_open=True)
    overlap = hertz_max_overlap(contact, v)
    if overlap > MAX_OVERLAP_FRACTION * contact.sphere_radius:
        raise ParameterError("max_speed", v, f"low enough that the Hertz overlap stays below "
                                             f"{MAX_OVERLAP_FRACTION:g} radius (it would be "
                                             f"{overlap / contact.sphere_radius:.2f} R: stiffen the "
                                             f"material, soften it less, or lower the speed)")
    t_c, t_r = hertz_contact_time(contact, v), rayleigh_time(contact)
    cap = rayleigh_cap(fraction)
    auto = min(fraction * t_c, cap * t_r)
    governed = "contact time" if fraction * t_c < cap * t_r else "Rayleigh time"
    limit = min(CONTACT_LIMIT * t_c, RAYLEIGH_LIMIT * t_r)
    if dt is None:
        dt = auto
    else:
        dt = check_real("dt", dt, 0.0, None, lo_open=True)
        if dt > limit:
            raise ParameterError("dt", dt, f"<= {limit:.4g} (stability limit: min(t_c/10 = {t_c / 10:.4g} at "
                                           f"v = {v:g}, 0.5 t_R = {0.5 * t_r:.4g}))")
        governed = "user"
    skin = max(min_skin, 2.0 * REBUILD_STEPS * v * dt)
    return TimeStep(dt, limit, t_c, t_r, governed, skin, v)


def impact_timestep(material: Material, velocity: float, dt: float | None = None,
                    contact_fraction: float = CONTACT_FRACTION) -> TimeStep:
    """The smaller of the sphere-sphere and sphere-wall time steps of :func:`choose_timestep` at ``velocity``.

    Parameters
    ----------
    material : Material
        The spheres, DEM reduced units.
    velocity : float
        Impact speed v0, in (0, 1e6], d/sqrt(d/g).
    dt : float, optional
        A time step chosen by the user, sqrt(d/g), checked against the limits of both contacts; default the
        automatic step.
    contact_fraction : float, optional
        The automatic step as a fraction of the contact time (default 1/50; :func:`choose_timestep`).

    Returns
    -------
    TimeStep
        The one with the smaller ``dt`` (sqrt(d/g)), with its limit, contact and Rayleigh times (sqrt(d/g)) and skin
        (d).

    Raises
    ------
    multiscale.errors.ParameterError
        ``velocity`` out of range or too fast for the overlap rule, or ``dt`` not positive or above the stability
        limit of either contact (see :func:`choose_timestep`).
    """
    v = check_speed("velocity", velocity)
    return min((choose_timestep(c, v, dt=dt, contact_fraction=contact_fraction)
                for c in (material.pair_contact(), material.wall_contact())), key=lambda t: t.dt)


#: Runs estimated to need more steps than this are refused unless ``max_steps`` allows them (E = 1e12 would ask
#: for 3.6e10 steps for 50 spheres; the report's 4,096-sphere impacts need 0.2-1 million).
DEFAULT_MAX_STEPS = 100_000_000


def check_steps(max_time: float, ts: TimeStep, max_steps: int | None = None) -> int:
    """The step count ``max_time / dt`` of a run, refused (ParameterError naming ``--max-steps``) above
    ``max_steps`` (default :data:`DEFAULT_MAX_STEPS`); times in sqrt(d/g)."""
    limit = DEFAULT_MAX_STEPS if max_steps is None else check_int("max_steps", max_steps, 1, None)
    steps = int(math.ceil(max_time / ts.dt))
    if steps > limit:
        raise ParameterError("max_steps", limit, f"at least the {steps:.3g} steps this run may need (max_time "
                             f"{max_time:.4g} / dt {ts.dt:.3g}, {ts.governed_by}): raise --max-steps to allow it, or "
                             f"soften the material")
    return steps


__all__ = ["DEFAULT_MAX_STEPS", "ImpactSpeed", "check_speed", "check_steps", "impact_timestep", "MIN_SKIN",
           "MAX_SPEED", "CONTACT_FRACTION",
           "RAYLEIGH_FRACTION", "CONTACT_LIMIT", "RAYLEIGH_LIMIT", "REBUILD_STEPS", "MAX_OVERLAP_FRACTION", "TimeStep",
           "choose_timestep", "rayleigh_cap"]
