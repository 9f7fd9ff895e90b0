"""The collision protocol's defaults and limits (the seed report's section 2.4) and the NVE stage's settings, checked
once: what every atomistic run (thermalisation, collision, sweep, estimate, scene) takes its numbers from. LJ
reduced units (epsilon, sigma, tau, epsilon/kB)."""
from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import ParameterError, check_int, check_real

#: Defaults of the report's protocol: T (epsilon/kB), Nose-Hoover steps, time step (tau).
DEFAULT_TEMPERATURE = 0.02
DEFAULT_THERMOSTAT_STEPS = 10_000
DEFAULT_DT = 0.005
#: Relative total-energy drift of the NVE stage above which a result is flagged unreliable (the report quotes ~1e-5).
DEFAULT_MAX_DRIFT = 1e-5
#: Energy error allowed in the budget, as a fraction of the initial centre-of-mass kinetic energy: above it the
#: budget restitution is dominated by integration error (this binds at low speed, where K_cm is small).
DEFAULT_MAX_BUDGET_ERROR = 0.02
#: Largest accepted time step (tau). dt = 0.05 makes a v_coll = 1 collision of R = 6.5 blow up (atoms fly off until
#: LAMMPS runs out of neighbour bins); 0.02 completes up to v_coll = 5 with its drift flagged. Steps up to this are
#: run and judged by their drift.
MAX_DT = 0.02
#: Largest relative collision speed accepted, sigma/tau (the report goes to 3.3; v_coll = 5 splashes R = 3 apart).
MAX_VELOCITY = 20.0
#: Largest temperature accepted, epsilon/kB: below the critical point of the LJ potential truncated and shifted at
#: 2.5 sigma, T_c = 1.085 (Smit, J. Chem. Phys. 96 (1992) 8639), above which no condensed particle exists to collide
#: (the triple point is at ~0.69: between the two the particles are liquid droplets).
MAX_TEMPERATURE = 1.0
#: Largest thermostat length and seed accepted (LAMMPS ``velocity create`` needs a seed below 2^31).
MAX_THERMOSTAT_STEPS, MAX_SEED = 10_000_000, 900_000_000
#: Above this internal temperature (epsilon/kB) a particle cannot stay condensed: the LJ critical temperature,
#: 1.31 for the full potential and lower for truncated ones (Smit, J. Chem. Phys. 96 (1992) 8639). A pair that
#: separates hotter than this has shattered (vaporised), whatever its centres of mass do.
VAPOUR_TEMPERATURE = 1.31
#: Nose-Hoover damping time in time steps when ``tdamp`` is not given (LAMMPS docs: ~100 steps).
TDAMP_STEPS = 100
#: During the thermostat each particle's linear and angular momentum are zeroed every HOLD_EVERY steps (LAMMPS
#: ``fix momentum``, one per particle): without the hold the particles wander ~0.3 sigma and turn over 50 tau.
HOLD_EVERY = 1
#: How the thermostat holds the pair in registry, as recorded.
HOLD = (f"fix momentum {HOLD_EVERY} linear 1 1 1 angular, one per particle: each particle's total momentum and "
        "angular momentum held at zero")
#: How the thermal states are made, as recorded: no hold.
NO_HOLD = ("none: each particle keeps its thermal translation and rotation; only the pair's total momentum is zero "
           "(velocity create mom yes, conserved by fix nvt)")
#: The thermal states a collision can start from: "thermal" (the default: each particle's thermal translation and
#: rotation left as the thermostat makes them, so the seeds sample the misorientation) or "held" (each particle's
#: momentum and angular momentum held at zero during the thermostat and removed at the start of NVE: the facets
#: stay aligned, a best-case e(v)).
REGISTRIES = ("thermal", "held")
#: Largest impact angle accepted (degrees from the collision axis z): beyond it the particles graze.
MAX_ANGLE = 80.0
DEFAULT_REGISTRY = "thermal"
#: Standard deviations of the relative thermal drift along z, sqrt(2 kT / M) x (thermostat time), added to the gap of
#: a thermal pair so that its particles do not touch during the thermostat (one-sided chance ~3e-5).
WANDER_SIGMAS = 4.0
#: Default NVE limits, in units of the radius R (sigma): max_time = 2 x approach time + NVE_TIME_RADII R, and the
#: stick window max(STICK_WINDOW_MIN, STICK_WINDOW_RADII R) tau (several contact times).
NVE_TIME_RADII, STICK_WINDOW_RADII, STICK_WINDOW_MIN = 30.0, 3.0, 10.0


def checked_protocol(temperature, thermostat_steps, dt, seed):
    """Check the thermalisation protocol against its limits and return it as (temperature, steps, dt, seed).

    Parameters
    ----------
    temperature : float
        Thermostat temperature, in [0, :data:`MAX_TEMPERATURE`], epsilon/kB.
    thermostat_steps : int
        Nose-Hoover steps, in [0, :data:`MAX_THERMOSTAT_STEPS`], steps.
    dt : float
        Time step, in (0, :data:`MAX_DT`], tau.
    seed : int
        Thermal seed, in [1, :data:`MAX_SEED`], dimensionless.

    Returns
    -------
    tuple of (float, int, float, int)
        The checked temperature (epsilon/kB), thermostat steps, dt (tau) and seed.

    Raises
    ------
    multiscale.errors.ParameterError
        Naming the first value (in the order above) that is out of range or of the wrong kind.
    """
    return (check_real("temperature", temperature, 0.0, MAX_TEMPERATURE),
            check_int("thermostat_steps", thermostat_steps, 0, MAX_THERMOSTAT_STEPS),
            check_real("dt", dt, 0.0, MAX_DT, lo_open=True),
            check_int("seed", seed, 1, MAX_SEED))


def checked_registry(registry) -> str:
    """``registry`` if it is one of :data:`REGISTRIES`, else ParameterError naming ``registry``."""
    if registry not in REGISTRIES:
        raise ParameterError("registry", registry, f"one of {', '.join(REGISTRIES)} (thermal: each particle keeps "
                                                   "its thermal translation and rotation; held: both held at zero)")
    return registry


@dataclass(frozen=True)
class NVESettings:
    """How the NVE stage is sampled, judged and stopped (validated on construction).

    Attributes
    ----------
    sample_every : int, default 20
        Steps between budget samples, in [1, 100000], steps.
    check_every : int, default 200
        Steps between stop checks, a multiple of ``sample_every`` in [sample_every, 1e7], steps.
    max_time : float or None, default None
        NVE time limit, in (0, 1e7], tau; None for 2 x approach time + :data:`NVE_TIME_RADII` R = 30 R.
    max_drift : float, default :data:`DEFAULT_MAX_DRIFT`
        Bound on the relative total-energy drift, in (0, 1], dimensionless.
    max_budget_error : float, default :data:`DEFAULT_MAX_BUDGET_ERROR`
        Bound on |energy error| / K_cm, in (0, 10], dimensionless.
    stick_window : float or None, default None
        Window of the stick test, in (0, 1e6], tau; None for max(10, 3 R) (several contact times).
    stick_speed : float, default 0.02
        Stick threshold on the mean relative normal speed, in [0, 1], fraction of v_coll (see :class:`StopRule`).
    trajectory_every : int, default 200
        Steps between trajectory frames, in [1, 1e7], steps (used only when a trajectory path is given).

    Raises
    ------
    multiscale.errors.ParameterError
        A field out of range, or ``check_every`` not a multiple of ``sample_every``.
    """
    sample_every: int = 20
    check_every: int = 200
    max_time: float | None = None
    max_drift: float = DEFAULT_MAX_DRIFT
    max_budget_error: float = DEFAULT_MAX_BUDGET_ERROR
    stick_window: float | None = None
    stick_speed: float = 0.02
    trajectory_every: int = 200

    def __post_init__(self):
        check_int("sample_every", self.sample_every, 1, 100_000)
        check_int("check_every", self.check_every, self.sample_every, 10_000_000)
        if self.check_every % self.sample_every:
            raise ParameterError("check_every", self.check_every, f"a multiple of sample_every={self.sample_every}")
        if self.max_time is not None:
            check_real("max_time", self.max_time, 0.0, 1e7, lo_open=True)
        check_real("max_drift", self.max_drift, 0.0, 1.0, lo_open=True)
        check_real("max_budget_error", self.max_budget_error, 0.0, 10.0, lo_open=True)
        if self.stick_window is not None:
            check_real("stick_window", self.stick_window, 0.0, 1e6, lo_open=True)
        check_real("stick_speed", self.stick_speed, 0.0, 1.0)
        check_int("trajectory_every", self.trajectory_every, 1, 10_000_000)


def nve_settings(settings: NVESettings | None, fields: dict) -> NVESettings:
    """``settings``, or one built from ``fields``; both at once is refused (a keyword would be ignored)."""
    if settings is not None and fields:
        raise ParameterError("settings", sorted(fields), "given alone: pass NVESettings or its fields as keywords, "
                                                         "not both")
    return settings or NVESettings(**fields)


def drift_gap(n_per_particle: int, temperature: float, steps: int, dt: float) -> float:
    """How far the thermal registry widens the start gap, sigma: :data:`WANDER_SIGMAS` x sqrt(2 kT / M) x steps x
    dt, the particles' ballistic thermal drift over the thermostat (M = atoms per particle x m; T in epsilon/kB,
    dt in tau)."""
    return WANDER_SIGMAS * math.sqrt(2.0 * temperature / n_per_particle) * steps * dt


__all__ = ["DEFAULT_TEMPERATURE", "DEFAULT_THERMOSTAT_STEPS", "DEFAULT_DT", "DEFAULT_MAX_DRIFT",
           "DEFAULT_MAX_BUDGET_ERROR", "MAX_DT", "MAX_VELOCITY", "MAX_TEMPERATURE", "MAX_THERMOSTAT_STEPS", "MAX_SEED",
           "TDAMP_STEPS", "HOLD_EVERY", "HOLD", "NO_HOLD", "REGISTRIES", "MAX_ANGLE", "DEFAULT_REGISTRY",
           "WANDER_SIGMAS", "VAPOUR_TEMPERATURE", "NVE_TIME_RADII", "STICK_WINDOW_RADII",
           "STICK_WINDOW_MIN", "drift_gap", "checked_protocol", "checked_registry", "NVESettings", "nve_settings"]
