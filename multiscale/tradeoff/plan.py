"""What the speed-accuracy study runs: the plan (atomistic values in LJ units, mesoscale ones in DEM reduced
units), its validation, and the list of run specifications it expands to."""
from __future__ import annotations

from dataclasses import dataclass

from ..atomistic.protocol import MAX_DT
from ..errors import ParameterError, check_int
from ..mesoscale.timestep import CONTACT_FRACTION, CONTACT_LIMIT

@dataclass(frozen=True)
class StudyPlan:
    """What the study runs. Atomistic values in LJ units, mesoscale ones in DEM reduced units.

    Attributes
    ----------
    dt_radius : float, default 6.5
        Particle radius of the atomistic time-step knob, sigma.
    dt_values : tuple of float, default (0.002, 0.005, 0.01, 0.02)
        Atomistic time steps, each in (0, MAX_DT], tau; the smallest is the reference.
    dt_speeds : tuple of float, default (0.5, 2.0)
        Collision speeds of the time-step knob, sigma/tau.
    radii : tuple of float, default (3.0, 4.5, 6.5, 9.0, 11.4)
        Particle radii of the radius knob, sigma; the largest is the reference.
    radius_speed : float, default 1.0
        Collision speed of the radius knob, sigma/tau.
    seeds : int, default 3
        Thermal seeds (1..seeds) per atomistic setting, in [1, 1000], count.
    thermostat_steps : int, default 10000
        Nose-Hoover steps of each thermalisation, steps.
    n : int, default 200
        Spheres per aggregate, count.
    speeds : tuple of float, default (0.4, 3.0)
        Mesoscale impact speeds (also those of the one-contact time-step runs), d/sqrt(d/g).
    clusters : int, default 8
        Aggregates (seeds 1..clusters) per mesoscale setting, in [2, 10000], count.
    ensemble_sizes : tuple of int, default (1, 2, 4, 8, 16)
        Ensemble sizes k compared, positive integers, count.
    dt_fractions : tuple of float, default (0.01, 0.02, 0.05, 0.1)
        Mesoscale time steps as fractions of the Hertz contact time, each in (0, CONTACT_LIMIT], including
        :data:`DEFAULT_DT_FRACTION`, dimensionless; the smallest is the reference.
    softening : tuple of float, default (1.0, 10.0, 100.0, 1000.0)
        Stiffness softening factors at fixed impact speed, each >= 1 and including 1 (the reference),
        dimensionless.
    fixed_factor : float, default 3.0
        Length of the fixed runs as a multiple of the adaptive stop time, dimensionless.

    Notes
    -----
    :func:`validate_plan` checks the lists, ``dt_values``, ``dt_fractions``, ``softening``, ``clusters``, ``seeds``
    and ``ensemble_sizes``; the other values are checked by the runs themselves.
    """
    dt_radius: float = 6.5
    dt_values: tuple = (0.002, 0.005, 0.01, 0.02)
    dt_speeds: tuple = (0.5, 2.0)
    radii: tuple = (3.0, 4.5, 6.5, 9.0, 11.4)
    radius_speed: float = 1.0
    seeds: int = 3
    thermostat_steps: int = 10_000
    n: int = 200
    speeds: tuple = (0.4, 3.0)
    clusters: int = 8
    ensemble_sizes: tuple = (1, 2, 4, 8, 16)
    dt_fractions: tuple = (0.01, 0.02, 0.05, 0.1)
    softening: tuple = (1.0, 10.0, 100.0, 1000.0)
    fixed_factor: float = 3.0


#: A small plan for tests and a first look (about a minute on 2 cores).
QUICK = StudyPlan(dt_radius=3.0, dt_values=(0.002, 0.005, 0.02), dt_speeds=(1.0,), radii=(3.0, 4.0),
                  radius_speed=1.0, seeds=2, thermostat_steps=1000, n=40, speeds=(3.0,), clusters=2,
                  ensemble_sizes=(1, 2), dt_fractions=(0.01, 0.02, 0.1), softening=(1.0, 100.0))

#: The mesoscale step that :func:`~multiscale.mesoscale.timestep.choose_timestep` picks when the contact time
#: governs (t_c / 50).
DEFAULT_DT_FRACTION = CONTACT_FRACTION


def validate_plan(plan: StudyPlan) -> StudyPlan:
    """Return ``plan`` if every list is non-empty and every value in range; raise ParameterError naming the field."""
    for name in ("dt_values", "dt_speeds", "radii", "speeds", "ensemble_sizes", "dt_fractions", "softening"):
        if not getattr(plan, name):
            raise ParameterError(name, getattr(plan, name), "a non-empty list")
    if not all(0 < d <= MAX_DT for d in plan.dt_values):
        raise ParameterError("dt_values", plan.dt_values, f"time steps in (0, {MAX_DT}] tau")
    if not all(0 < f <= CONTACT_LIMIT for f in plan.dt_fractions) or DEFAULT_DT_FRACTION not in plan.dt_fractions:
        raise ParameterError("dt_fractions", plan.dt_fractions, f"fractions of t_c in (0, {CONTACT_LIMIT:g}] (the "
                             f"stability limit), including the default {DEFAULT_DT_FRACTION}")
    if 1.0 not in plan.softening or min(plan.softening) < 1.0:
        raise ParameterError("softening", plan.softening, "factors >= 1 including 1 (the reference)")
    check_int("clusters", plan.clusters, 2, 10_000)
    check_int("seeds", plan.seeds, 1, 1000)
    if not all(isinstance(k, int) and k >= 1 for k in plan.ensemble_sizes):
        raise ParameterError("ensemble_sizes", plan.ensemble_sizes, "positive integers")
    return plan



@dataclass(frozen=True)
class AtomDtRun:
    """One seed thermalised once (dt 0.005) and collided at every speed and time step: radius sigma, speeds
    sigma/tau, time steps tau."""
    radius: float
    seed: int
    speeds: tuple
    dts: tuple
    thermostat_steps: int


@dataclass(frozen=True)
class AtomRadiusRun:
    """One collision with the standard protocol: radius sigma, speed sigma/tau."""
    radius: float
    seed: int
    velocity: float
    thermostat_steps: int


@dataclass(frozen=True)
class BinaryRun:
    """Sphere-wall and sphere-sphere impacts at ``velocity`` (d/sqrt(d/g)) for each time-step fraction of t_c."""
    velocity: float
    fractions: tuple


@dataclass(frozen=True)
class MesoRun:
    """One aggregate (``n`` spheres, ``seed``) thrown at ``velocity`` (d/sqrt(d/g)) with one knob set.

    Attributes
    ----------
    knob, setting : str, str or float
        The knob varied (``baseline``, ``dt_fraction``, ``softening``, ``fixed_stop``) and its setting as reported.
    softening : float
        Stiffness softening factor at fixed impact speed (1.0: none), dimensionless.
    dt_fraction : float or None
        Time step as a fraction of the Hertz contact time (None: the automatic step), dimensionless.
    adaptive, max_time : bool, float or None
        Stop when the outcome settles, or run the whole ``max_time`` (sqrt(d/g); None: the default limit).
    """
    knob: str
    setting: object
    n: int
    seed: int
    velocity: float
    softening: float = 1.0
    dt_fraction: float | None = None
    adaptive: bool = True
    max_time: float | None = None


def meso_spec(plan, knob, setting, seed, v, softening=1.0, dt_fraction=None, adaptive=True, max_time=None) -> MesoRun:
    """The :class:`MesoRun` of ``plan`` (its ``n`` spheres): aggregate ``seed`` at speed ``v`` (d/sqrt(d/g)), knob
    ``knob`` at ``setting``; the other arguments as :class:`MesoRun`'s fields. Nothing is checked here."""
    return MesoRun(knob, setting, plan.n, seed, v, softening, dt_fraction, adaptive, max_time)


def specs(plan: StudyPlan) -> list:
    """Every run of ``plan`` (:class:`AtomDtRun`, :class:`AtomRadiusRun`, :class:`BinaryRun`, :class:`MesoRun`);
    the fixed-length runs come later: they need the adaptive stop times."""
    runs = [AtomDtRun(plan.dt_radius, s, tuple(plan.dt_speeds), tuple(sorted(plan.dt_values)), plan.thermostat_steps)
            for s in range(1, plan.seeds + 1)]
    runs += [AtomRadiusRun(r, s, plan.radius_speed, plan.thermostat_steps)
             for r in sorted(plan.radii, reverse=True) for s in range(1, plan.seeds + 1)]
    runs += [BinaryRun(v, tuple(sorted(plan.dt_fractions))) for v in plan.speeds]
    m = max(plan.ensemble_sizes)
    baseline_seeds = range(1, max(2 * m, 2 * plan.clusters) + 1)
    for v in plan.speeds:
        runs += [meso_spec(plan, "baseline", "default", s, v) for s in baseline_seeds]
        for f in plan.dt_fractions:
            if f != DEFAULT_DT_FRACTION:
                runs += [meso_spec(plan, "dt_fraction", f, s, v, dt_fraction=f) for s in range(1, plan.clusters + 1)]
        for s_factor in plan.softening:
            if s_factor != 1.0:
                runs += [meso_spec(plan, "softening", s_factor, s, v, softening=s_factor)
                         for s in range(1, plan.clusters + 1)]
    return runs


__all__ = ["StudyPlan", "QUICK", "DEFAULT_DT_FRACTION", "validate_plan", "AtomDtRun", "AtomRadiusRun", "BinaryRun",
           "MesoRun", "meso_spec", "specs"]
