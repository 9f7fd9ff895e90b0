"""What the speed-accuracy study runs: the plan (atomistic values in LJ units, mesoscale ones in DEM reduced
units), its validation, and the list of run specifications it expands to."""
from __future__ import annotations

from dataclasses import dataclass

from ..atomistic.collision import MAX_DT
from ..errors import ParameterError, check_int
from ..mesoscale.timestep import CONTACT_FRACTION, CONTACT_LIMIT

@dataclass(frozen=True)
class StudyPlan:
    """What the study runs. Atomistic values in LJ units, mesoscale ones in DEM reduced units."""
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
        raise ParameterError("dt_fractions", plan.dt_fractions, f"fractions of t_c in (0, {CONTACT_LIMIT:g}] (the stability limit), "
                                                                f"including the default {DEFAULT_DT_FRACTION}")
    if 1.0 not in plan.softening or min(plan.softening) < 1.0:
        raise ParameterError("softening", plan.softening, "factors >= 1 including 1 (the reference)")
    check_int("clusters", plan.clusters, 2, 10_000)
    check_int("seeds", plan.seeds, 1, 1000)
    if not all(isinstance(k, int) and k >= 1 for k in plan.ensemble_sizes):
        raise ParameterError("ensemble_sizes", plan.ensemble_sizes, "positive integers")
    return plan



def meso_spec(plan, knob, setting, seed, v, softening=1.0, dt_fraction=None, adaptive=True, max_time=None):
    """The spec of one mesoscale run of ``plan``: aggregate ``seed`` at speed ``v`` (d/sqrt(d/g)) with the knob
    ``knob`` at ``setting`` (softening factor, dt as a fraction of t_c, adaptive stop or ``max_time`` in sqrt(d/g))."""
    return dict(kind="meso", knob=knob, setting=setting, n=plan.n, seed=seed, velocity=v, softening=softening,
                dt_fraction=dt_fraction, adaptive=adaptive, max_time=max_time)


def specs(plan: StudyPlan) -> list:
    """Every run of ``plan`` as a spec for :func:`multiscale.tradeoff.workers.task` (the fixed-length runs come
    later: they need the adaptive stop times)."""
    specs = [dict(kind="atom_dt", radius=plan.dt_radius, seed=s, speeds=list(plan.dt_speeds),
                  dts=sorted(plan.dt_values), thermostat_steps=plan.thermostat_steps)
             for s in range(1, plan.seeds + 1)]
    specs += [dict(kind="atom_radius", radius=r, seed=s, velocity=plan.radius_speed,
                   thermostat_steps=plan.thermostat_steps)
              for r in sorted(plan.radii, reverse=True) for s in range(1, plan.seeds + 1)]
    specs += [dict(kind="binary_dt", velocity=v, fractions=sorted(plan.dt_fractions)) for v in plan.speeds]
    m = max(plan.ensemble_sizes)
    baseline_seeds = range(1, max(2 * m, 2 * plan.clusters) + 1)
    for v in plan.speeds:
        specs += [meso_spec(plan, "baseline", "default", s, v) for s in baseline_seeds]
        for f in plan.dt_fractions:
            if f != DEFAULT_DT_FRACTION:
                specs += [meso_spec(plan, "dt_fraction", f, s, v, dt_fraction=f)
                          for s in range(1, plan.clusters + 1)]
        for s_factor in plan.softening:
            if s_factor != 1.0:
                specs += [meso_spec(plan, "softening", s_factor, s, v, softening=s_factor)
                          for s in range(1, plan.clusters + 1)]
    return specs




__all__ = ["StudyPlan", "QUICK", "DEFAULT_DT_FRACTION", "validate_plan", "meso_spec", "specs"]
