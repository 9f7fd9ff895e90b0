"""Head-on collision of two LJ nanoparticles with the seed report's protocol (section 2.4): Nose-Hoover
thermalisation, then NVE with equal and opposite centre-of-mass velocities along z until the pair has separated
(``bounce``), is judged stuck (``stick``), has splashed apart (``shatter``) or ``max_time`` passes (``undecided``).
LAMMPS integrates every step; Python looks at the state once per ``check_every`` steps. LJ reduced units in and out
(epsilon, sigma, m, tau, epsilon/kB), run as LAMMPS ``metal`` through :mod:`multiscale.units`.
"""
from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np
from ase import Atoms
from ase.calculators.singlepoint import SinglePointCalculator

from ..dump import LJ_NOTE, check_trajectory, close_dump, twin_path, write_twin
from ..errors import LammpsError, ParameterError, check_int, check_real
from ..lammps import Engine, lammps_errors, lammps_path
from ..progress import DEFAULT_OBSERVE_EVERY, Observer, Progress
from ..units import lj_to_metal, metal_to_lj
from .budget import BUDGET_COLUMNS, EnergyBudget
from .loading import loading_fit
from .build import MAX_RADIUS, MIN_RADIUS, WCA_CUTOFF, colliding_pair
from .potential import lj_calculator
from .ranks import checked_ranks, on_ranks, rank
from .registry import registry
from .structure import NeckProbe, define_cna, non_fcc_fraction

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
#: Largest temperature accepted, epsilon/kB (the LJ triple point is at ~0.69).
MAX_TEMPERATURE = 2.0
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
#: Default NVE limits, in units of the radius R (sigma): max_time = 2 x approach time + NVE_TIME_RADII R, and the
#: stick window max(STICK_WINDOW_MIN, STICK_WINDOW_RADII R) tau (several contact times).
NVE_TIME_RADII, STICK_WINDOW_RADII, STICK_WINDOW_MIN = 30.0, 3.0, 10.0


@dataclass(frozen=True)
class CollisionResult:
    """Outcome and energy budget of one collision, in LJ reduced units.

    Attributes
    ----------
    radius : float
        Particle radius R, sigma (from the builder's ``info['radius_sigma']``, else half the lower particle's height).
    velocity : float
        Relative collision speed v_coll, sigma/tau.
    seed : int or None
        Thermal seed of :func:`thermalize` (None when the pair carries no ``info['thermalization']``).
    temperature : float or None
        Thermostat temperature T, epsilon/kB (None as for ``seed``).
    thermostat_steps : int or None
        Nose-Hoover steps of the thermalisation, steps (None as for ``seed``).
    dt : float
        NVE time step, tau.
    n_atoms : int
        Atoms of both particles, count.
    n_per_particle : int
        Atoms of particle 0 (the lower one; both particles are identical), count.
    outcome : str
        ``"bounce"``, ``"stick"``, ``"shatter"`` or ``"undecided"`` (see :class:`StopRule`).
    stop_reason : str
        Why the NVE stage ended, in words.
    stop_time : float
        NVE time at the stop (a whole number of ``check_every`` chunks), tau.
    restitution : float
        Energy-budget restitution sqrt(1 - (dE_thermal + dE_pot)/K_cm) of the seed report (section 2.4),
        dimensionless; 0 when the argument is negative (with a warning). dE_thermal is the change of the particles'
        vibrational kinetic energy: rigid rotation and centre-of-mass motion are not thermal (a faceted nanoparticle
        can turn several tens of percent of K_cm into spin at low speed).
    restitution_cm : float
        Minus the ratio of the relative normal (z) centre-of-mass velocities after and before, dimensionless; it
        counts sideways motion and spin as lost.
    energy_drift : float
        max_t |E(t) - E(0)| / |E(0)| of the total energy over the NVE stage, dimensionless.
    energy_drift_abs : float
        max_t |E(t) - E(0)|, epsilon.
    max_drift : float
        Bound on ``energy_drift`` the run was judged by, dimensionless.
    reliable : bool
        False when the drift exceeds ``max_drift``, when the energy error exceeds ``max_budget_error`` x K_cm, when
        the run hit ``max_time`` undecided, when the particles never came within the cutoff, or when the budget is
        inconsistent (1 - (dE_thermal + dE_pot)/K_cm < 0).
    warnings : list of str
        The reasons ``reliable`` is False, one per line; empty when reliable.
    initial_temperature, final_temperature : float
        Internal (vibrational) temperature of the pair at the first and last NVE sample, epsilon/kB.
    kinetic_cm_initial : float
        Centre-of-mass kinetic energy K_cm at the first NVE sample, epsilon.
    kinetic_cm_final : float
        Centre-of-mass kinetic energy at the end, epsilon; with ``rotational_final`` it says where the rebound
        energy went.
    rotational_final : float
        Rigid-rotation kinetic energy of both particles at the end, epsilon.
    channels : dict
        Where K_cm went, as fractions of it (:meth:`EnergyBudget.channels`): normal, tangential, spin, vibration,
        configurational, and their total (1 within the drift).
    registry : dict
        The pair's registry at the start of NVE against the pair as built (``info['registry']`` of the thermalised
        pair, :func:`~multiscale.atomistic.registry.registry`): ``offset``, ``gap_change``, ``com_shift`` (sigma)
        and ``tilt`` (degrees); empty for a pair that was not thermalised by :func:`thermalize`.
    max_temperature : float
        Highest internal (vibrational) temperature of either particle over the NVE samples, epsilon/kB.
    non_fcc_fraction, non_fcc_fraction_initial : float
        Fraction of all atoms that are not fcc by LAMMPS ``compute cna/atom``
        (:mod:`~multiscale.atomistic.structure`) after and before the collision (dimensionless; surface atoms are
        never fcc, so the rise is what the collision did: dislocations, stacking faults, melting).
    neck_radius : float
        Contact-neck radius at the check nearest maximum compression
        (:class:`~multiscale.atomistic.structure.NeckProbe`), sigma; 0 if the particles never touched.
    loading : dict or None
        Hertz fit of the loading curve (:func:`~multiscale.atomistic.loading.loading_fit`): ``modulus`` E*
        (epsilon/sigma^3), ``exponent``, ``max_approach`` (sigma), ``samples``; None when there is no loading branch.
    dissipated_thermal : float
        dE_thermal, the change of the vibrational kinetic energy over the NVE stage, epsilon.
    dissipated_potential : float
        dE_pot, the change of the potential energy over the NVE stage, epsilon.
    wall_seconds : float
        Wall-clock time of the call that made the result, s.
    trajectory : str or None
        Path of the LAMMPS text dump (:data:`DUMP_COLUMNS`, ``metal`` units), None when none was written.
    trajectory_extxyz : str or None
        Path of its extended-XYZ twin (``.extxyz`` beside it) for ``ase.io.read(path, ":")``: symbols Ar/Kr by
        particle, masses 1, velocities in sigma/tau (= ASE units), ``arrays['particle']``, ``info['time']`` in tau
        (= ASE time units), ``info['units']``; None when no trajectory was written.
    budget : EnergyBudget or None
        The sampled time series (not in :meth:`to_dict`).
    atoms : ase.Atoms or None
        Final state, positions in sigma and velocities in sigma/tau, its potential energy (epsilon) and forces
        (epsilon/sigma) in a ``SinglePointCalculator`` (not in :meth:`to_dict`).
    """
    radius: float
    velocity: float
    seed: int | None
    temperature: float | None
    thermostat_steps: int | None
    dt: float
    n_atoms: int
    n_per_particle: int
    outcome: str
    stop_reason: str
    stop_time: float
    restitution: float
    restitution_cm: float
    energy_drift: float
    energy_drift_abs: float
    max_drift: float
    reliable: bool
    warnings: list[str]
    initial_temperature: float
    final_temperature: float
    kinetic_cm_initial: float
    kinetic_cm_final: float
    rotational_final: float
    dissipated_thermal: float
    dissipated_potential: float
    wall_seconds: float
    trajectory: str | None = None
    trajectory_extxyz: str | None = None
    channels: dict = field(default_factory=dict)
    registry: dict = field(default_factory=dict)
    loading: dict | None = None
    max_temperature: float = math.nan
    non_fcc_fraction: float = math.nan
    non_fcc_fraction_initial: float = math.nan
    neck_radius: float = math.nan
    budget: EnergyBudget | None = field(default=None, repr=False)
    atoms: Atoms | None = field(default=None, repr=False)

    def to_dict(self) -> dict:
        """JSON-ready dict of the scalar results (no time series, no atoms)."""
        d = asdict(self)
        d.pop("budget"), d.pop("atoms")
        d["units"] = "lj"
        return d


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


def _start(atoms: Atoms, log_file, context: str) -> tuple[Atoms, Engine]:
    """Copy ``atoms``, attach a fresh LJ LAMMPSlib calculator, initialise LAMMPS from it; return (atoms, engine).

    LAMMPSlib's own set-up steps (box, atoms, types, masses, pair style, positions) then ``run 0``: what
    ``get_potential_energy`` does, without its per-atom energies, which ASE refuses on more than one MPI rank.
    """
    atoms = atoms.copy()
    calc = atoms.calc = lj_calculator(atoms, log_file=None if log_file is None else str(log_file))
    with lammps_errors(context):
        calc.start_lammps()
        calc.initialise_lammps(atoms)
        calc.set_lammps_pos(atoms)
    eng = Engine(calc.lmp, context)
    eng.command("run 0")
    eng.command("group p1 type 1", "group p2 type 2")
    return atoms, eng


def _scatter_velocities(eng: Engine, velocities_lj: np.ndarray) -> None:
    eng.scatter("v", lj_to_metal(velocities_lj, "velocity"), 3)


def _finish(atoms: Atoms, eng: Engine) -> Atoms:
    """A copy of ``atoms`` at LAMMPS's positions (sigma) and velocities (sigma/tau) that carries the state's
    potential energy (epsilon) and forces (epsilon/sigma) in an ASE ``SinglePointCalculator``; the energy is
    LAMMPS's ``pe`` of the last step run (every run ends on a thermo step)."""
    out = atoms.copy()
    out.positions = eng.gather("x")
    out.set_velocities(metal_to_lj(eng.gather("v"), "velocity"))
    out.calc = SinglePointCalculator(out, energy=eng.thermo("pe"), forces=eng.gather("f"))
    return out


def _check_pair(atoms: Atoms) -> Atoms:
    if not isinstance(atoms, Atoms) or "particle" not in atoms.arrays:
        raise ParameterError("atoms", type(atoms).__name__, "an ase.Atoms pair from colliding_pair() (with "
                                                            "atoms.arrays['particle'])")
    return atoms


def thermalize(pair: Atoms, temperature: float = DEFAULT_TEMPERATURE, steps: int = DEFAULT_THERMOSTAT_STEPS,
               seed: int = 1, dt: float = DEFAULT_DT, tdamp: float | None = None,
               log_file: str | Path | None = None, observer=None, observe_every: int = DEFAULT_OBSERVE_EVERY) -> Atoms:
    """Nose-Hoover NVT of the pair at ``temperature`` for ``steps`` steps of ``dt``.

    Velocities are drawn inside LAMMPS (``velocity create``, Gaussian, ``mom yes rot yes``, ``loop geom``, seed
    ``seed``), then ``fix nvt`` (a Nose-Hoover chain of 3 thermostats) runs while each particle's total momentum
    and angular momentum are held at zero (:data:`HOLD`), so the facets stay facing. With ``temperature`` = 0 no
    velocities are drawn and nothing runs; with ``steps`` = 0 the velocities are drawn but no thermostat runs.

    Parameters
    ----------
    pair : ase.Atoms
        The pair from :func:`~multiscale.atomistic.build.colliding_pair` (with ``arrays['particle']``); positions in
        sigma.
    temperature : float, optional
        Thermostat temperature, in [0, :data:`MAX_TEMPERATURE`], epsilon/kB.
    steps : int, optional
        Nose-Hoover steps, in [0, :data:`MAX_THERMOSTAT_STEPS`], steps (None counts as 0).
    seed : int, optional
        Seed of ``velocity create``, in [1, :data:`MAX_SEED`], dimensionless.
    dt : float, optional
        Time step, in (0, :data:`MAX_DT`], tau.
    tdamp : float, optional
        Thermostat damping time, in [dt, 1e4], tau; default :data:`TDAMP_STEPS` x dt = 100 dt.
    log_file : path, optional
        LAMMPS log file (default: no log).
    observer, observe_every : callable, int, optional
        ``observer(progress)`` (:class:`multiscale.progress.Progress`, time in tau) every ``observe_every`` steps
        and at the end: the run is then cut into LAMMPS chunks of ``observe_every`` steps (same trajectory).

    Returns
    -------
    ase.Atoms
        A copy with positions (sigma) and velocities (sigma/tau) from LAMMPS, its potential energy (epsilon) and
        forces (epsilon/sigma) in a ``SinglePointCalculator`` (``get_potential_energy()``, ``get_forces()``), and
        ``info['thermalization']``: ``temperature`` (epsilon/kB), ``steps``, ``seed``, ``dt`` (tau), ``tdamp`` (tau),
        ``thermostat`` and ``hold``; and ``info['registry']``, the pair's offset, gap change and tilt against the
        pair as built (:func:`~multiscale.atomistic.registry.registry`: sigma and degrees).

    Raises
    ------
    multiscale.errors.ParameterError
        ``pair`` is not a pair from ``colliding_pair``, or a value is out of range (before LAMMPS starts).
    multiscale.errors.LammpsError
        LAMMPS failed during the thermalisation.
    """
    _check_pair(pair)
    temperature, steps, dt, seed = checked_protocol(temperature, 0 if steps is None else steps, dt, seed)
    tdamp = TDAMP_STEPS * dt if tdamp is None else check_real("tdamp", tdamp, dt, 1e4)
    observer = Observer(observer, observe_every)
    atoms, eng = _start(pair, log_file, "thermalization")
    t_metal = lj_to_metal(temperature, "temperature")
    try:
        eng.command(f"timestep {lj_to_metal(dt, 'time'):.17g}")
        if temperature > 0:
            eng.command(f"velocity all create {t_metal:.17g} {seed} dist gaussian mom yes rot yes loop geom")
            eng.command(*(f"velocity {g} zero {m}" for g in ("p1", "p2") for m in ("linear", "angular")))
        if steps > 0 and temperature > 0:
            eng.command(f"fix thermostat all nvt temp {t_metal:.17g} {t_metal:.17g} "
                        f"{lj_to_metal(tdamp, 'time'):.17g}",
                        f"fix hold1 p1 momentum {HOLD_EVERY} linear 1 1 1 angular",
                        f"fix hold2 p2 momentum {HOLD_EVERY} linear 1 1 1 angular")
            _run_observed(eng, steps, dt, observer)
            eng.command("unfix hold2", "unfix hold1", "unfix thermostat")
        out = _finish(atoms, eng)
    finally:
        atoms.calc.clean()
    out.info["thermalization"] = dict(temperature=temperature, steps=steps, seed=seed, dt=dt, tdamp=tdamp,
                                      thermostat="Nose-Hoover chain (LAMMPS fix nvt, 3 thermostats)", hold=HOLD)
    out.info["registry"] = registry(pair, out)
    return out


def _run_observed(eng: Engine, steps: int, dt: float, observer: Observer) -> None:
    """``steps`` steps of the thermostat, in one LAMMPS run, or in chunks of ``observer.every`` steps (each after
    the first skipping the set-up) with a call to ``observer`` after each (time in tau)."""
    chunk = observer.every if observer else steps
    done = 0
    while done < steps:
        n = min(chunk, steps - done)
        eng.run(n, first=done == 0)
        done += n
        observer(Progress("thermalize", done, done * dt, steps * dt, "lj", done >= steps))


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


def _settings(settings: NVESettings | None, fields: dict) -> NVESettings:
    """``settings``, or one built from ``fields``; both at once is refused (a keyword would be ignored)."""
    if settings is not None and fields:
        raise ParameterError("settings", sorted(fields), "given alone: pass NVESettings or its fields as keywords, "
                                                         "not both")
    return settings or NVESettings(**fields)


class StopRule:
    """Decides, from the budget samples, when the NVE stage of a collision is over (LJ units).

    ``bounce``: the particles have touched, and at two consecutive checks no inter-particle pair is within the cutoff
    (group/group energy exactly 0, the WCA energy being positive inside it) while they recede. ``shatter``: the same
    loss of contact, not receding, with a particle's radius of gyration grown past ``SHATTER_SPREAD`` times its
    initial value (at v_coll ~ 5 a small particle splashes into a cloud of atoms). ``stick``: every sample of the
    last ``window`` tau is in contact and the mean relative normal velocity over that window (their net approach or
    separation, immune to thermal jitter of the centres of mass) is below ``speed`` x v_coll.

    Parameters
    ----------
    velocity : float
        Relative collision speed v_coll, sigma/tau.
    window : float
        Length of the stick window, tau.
    stick_speed : float
        Stick threshold on the mean |v_rel| over the window, fraction of v_coll (dimensionless).
    dt : float
        Time step, tau.
    sample_every : int
        Steps between budget samples, steps.

    Attributes
    ----------
    SHATTER_SPREAD : float
        Rg(t)/Rg(0) above which a particle that lost contact without receding has shattered, dimensionless (2.0).
    velocity, window, stick_speed : float
        As given: sigma/tau, tau, fraction of v_coll.
    n_window : int
        Samples in the stick window, ceil(window / (dt sample_every)) and at least 2, count.
    touched : bool
        Whether any sample so far was in contact.
    apart : int
        Consecutive checks, after the first contact, whose last sample was out of contact, count.
    """
    SHATTER_SPREAD = 2.0

    def __init__(self, velocity: float, window: float, stick_speed: float, dt: float, sample_every: int):
        self.velocity, self.window, self.stick_speed = velocity, window, stick_speed
        self.n_window = max(2, int(math.ceil(window / (dt * sample_every))))
        self.touched, self.apart = False, 0

    def __call__(self, inter: np.ndarray, v_rel: np.ndarray, spread: np.ndarray) -> tuple[str, str] | None:
        """Samples so far: ``inter`` inter-particle energy, ``v_rel`` = vz2 - vz1 (sigma/tau), ``spread`` the larger
        radius-of-gyration ratio Rg(t)/Rg(0) of the two particles."""
        contact = inter > 0.0
        self.touched |= bool(contact.any())
        self.apart = self.apart + 1 if (self.touched and not contact[-1]) else 0
        if self.apart >= 2 and v_rel[-1] > 0:
            return "bounce", "separated: no inter-particle pair within the cutoff, receding"
        if self.apart >= 2 and spread[-1] > self.SHATTER_SPREAD:
            return "shatter", (f"no inter-particle pair within the cutoff and a particle spread to "
                               f"{spread[-1]:.1f} x its radius of gyration")
        w = slice(-self.n_window, None)
        slow = abs(v_rel[w].mean()) <= self.stick_speed * self.velocity
        if len(contact) >= self.n_window and contact[w].all() and slow:
            return "stick", (f"in contact for {self.window:g} tau with mean |v_rel| <= {self.stick_speed:g} v_coll")
        return None


def _spread(rows: np.ndarray) -> np.ndarray:
    """Larger of the two particles' Rg(t)/Rg(0); Rg^2 = trace(I)/(2M) from the sampled inertia tensors."""
    ratios = []
    for g in (1, 2):
        tr = sum(rows[:, BUDGET_COLUMNS.index(f"I{d}{g}")] for d in ("xx", "yy", "zz"))
        ratios.append(np.sqrt(tr / tr[0]))
    return np.maximum(*ratios)


def _checked_trajectory(trajectory) -> Path | None:
    if trajectory is not None:
        check_trajectory(trajectory)  # refused here if LAMMPS could not take it, or if it ends in .extxyz
    return None if trajectory is None else Path(trajectory)


def _set_up_nve(eng: Engine, velocity: float, dt: float, sample_every: int) -> None:
    """Per-particle COM drift and rotation removed, +-v/2 along z, budget computes sampled by ``fix vector``, NVE."""
    v_half = lj_to_metal(0.5 * velocity, "velocity")
    eng.command(f"timestep {lj_to_metal(dt, 'time'):.17g}",
                "velocity p1 zero linear", "velocity p1 zero angular",
                "velocity p2 zero linear", "velocity p2 zero angular",
                f"velocity p1 set NULL NULL {v_half:.17g} sum yes units box",
                f"velocity p2 set NULL NULL {-v_half:.17g} sum yes units box",
                "compute ke1 p1 ke", "compute ke2 p2 ke",
                "compute pe1 p1 reduce sum c_pe_peratom", "compute pe2 p2 reduce sum c_pe_peratom",
                "compute inter p1 group/group p2 pair yes kspace no",
                *[f"variable v{d}{g} equal vcm(p{g},{d})" for g in (1, 2) for d in "xyz"],
                *[f"variable L{d}{g} equal angmom(p{g},{d})" for g in (1, 2) for d in "xyz"],
                *[f"variable I{t}{g} equal inertia(p{g},{t})" for g in (1, 2) for t in ("xx", "yy", "zz", "xy",
                                                                                        "yz", "xz")],
                "variable step equal step",
                # fix vector refuses to mix extensive computes with intensive ones: wrap all in variables
                *[f"variable {c} equal c_{c}" for c in ("ke1", "ke2", "pe1", "pe2", "inter")],
                f"fix budget all vector {sample_every} " + " ".join(f"v_{c}" for c in BUDGET_COLUMNS),
                "fix integrate all nve")


def _run_until_settled(eng: Engine, stop_rule: "StopRule", samples: list, max_time: float, dt: float,
                       sample_every: int, check_every: int, probe: NeckProbe,
                       observer: Observer) -> tuple[str, str, int]:
    """Run NVE in chunks of ``check_every`` steps, appending budget rows to ``samples`` and showing ``probe`` and
    ``observer`` each check, until ``stop_rule`` or ``max_time`` (tau) ends it. Returns (outcome, stop_reason,
    steps run)."""
    max_steps = int(math.ceil(max_time / dt / check_every)) * check_every
    per_chunk = check_every // sample_every + 1  # fix vector restarts each run, its first row repeating the last one
    i_inter, i_vz1, i_vz2 = (BUDGET_COLUMNS.index(c) for c in ("inter", "vz1", "vz2"))
    steps_done = 0
    while steps_done < max_steps:
        eng.run(check_every, first=steps_done == 0)
        samples.extend(eng.fix_rows("budget", 0 if steps_done == 0 else 1, per_chunk, len(BUDGET_COLUMNS)).tolist())
        steps_done += check_every
        arr = np.asarray(samples)
        probe(eng, bool(arr[-1, i_inter] > 0))
        verdict = stop_rule(arr[:, i_inter], metal_to_lj(arr[:, i_vz2] - arr[:, i_vz1], "velocity"), _spread(arr))
        observer(Progress("collide", steps_done, steps_done * dt, max_time, "lj",
                          bool(verdict) or steps_done >= max_steps))
        if verdict:
            return (*verdict, steps_done)
    return "undecided", f"max_time {max_time:g} tau reached", steps_done


def _run_nve(eng: Engine, atoms: Atoms, stop_rule: "StopRule", samples: list, max_time: float, dt: float,
             settings: "NVESettings", trajectory: Path | None, observer: Observer) -> tuple[str, str, int, dict]:
    """The NVE stage on a started engine: CNA before, the run until settled (neck probed at each check), CNA after.
    Returns (outcome, stop_reason, steps run, structure: ``non_fcc_fraction_initial``, ``non_fcc_fraction``,
    ``neck_radius`` in sigma)."""
    probe = NeckProbe(atoms.arrays["particle"])
    define_cna(eng)
    eng.command("run 0")  # the occasional neighbour list of cna/atom needs an initialised system
    structure = {"non_fcc_fraction_initial": non_fcc_fraction(eng)}
    _set_up_nve(eng, stop_rule.velocity, dt, settings.sample_every)
    _dump(eng, trajectory, settings.trajectory_every)
    outcome, stop_reason, steps_done = _run_until_settled(eng, stop_rule, samples, max_time, dt,
                                                          settings.sample_every, settings.check_every, probe,
                                                          observer)
    structure.update(non_fcc_fraction=non_fcc_fraction(eng), neck_radius=probe.radius())
    return outcome, stop_reason, steps_done, structure


def _nve_limits(thermalized: Atoms, velocity: float, dt: float, settings: NVESettings):
    """(radius sigma, max_time tau, StopRule) of an NVE stage: the radius from the builder (else from the atoms),
    max_time = 2 x approach time + NVE_TIME_RADII R and the stick window max(STICK_WINDOW_MIN, STICK_WINDOW_RADII R)
    unless ``settings`` give them."""
    info = thermalized.info
    lower = thermalized.positions[thermalized.arrays["particle"] == 0]
    radius = float(info.get("radius_sigma", np.ptp(lower[:, 2]) / 2))
    approach_time = max(float(info.get("gap_sigma", 0.0)) - WCA_CUTOFF, 0.0) / velocity
    max_time = settings.max_time or 2.0 * approach_time + NVE_TIME_RADII * radius
    window = settings.stick_window or max(STICK_WINDOW_MIN, STICK_WINDOW_RADII * radius)
    return radius, max_time, StopRule(velocity, window, settings.stick_speed, dt, settings.sample_every)


#: Columns of the collision dump, LAMMPS ``metal`` units: x y z in Angstrom = sigma, vx vy vz in Angstrom/ps.
DUMP_COLUMNS = "id type x y z vx vy vz"


def _dump(eng: Engine, trajectory: Path | None, every: int) -> None:
    """A sorted text dump (id type x y z in sigma, vx vy vz in Angstrom/ps) every ``every`` steps, if asked."""
    if trajectory is None:
        return
    trajectory.parent.mkdir(parents=True, exist_ok=True)
    eng.command(f"dump traj all custom {every} {lammps_path('trajectory', trajectory)} {DUMP_COLUMNS}",
                "dump_modify traj sort id")


def _twin(trajectory: Path | None, thermalized: Atoms, dt: float) -> dict:
    """Write (on MPI rank 0 only) the extended-XYZ twin of the closed dump, in ASE units = LJ units: the
    pair's symbols, masses and ``particle`` labels, velocities Angstrom/ps -> sigma/tau, ``info['time']`` = step
    x ``dt`` (tau); the ``trajectory`` and ``trajectory_extxyz`` paths of :class:`CollisionResult` ({} without)."""
    if trajectory is None:
        return {}
    if rank() == 0:
        write_twin(trajectory, thermalized, lambda steps: steps * dt, metal_to_lj(1.0, "velocity"),
                   info={"units": "lj", "units_note": LJ_NOTE})
    return dict(trajectory=str(trajectory), trajectory_extxyz=str(twin_path(trajectory)))


def collide(thermalized: Atoms, velocity: float, dt: float = DEFAULT_DT, *, settings: NVESettings | None = None,
            trajectory: str | Path | None = None, log_file: str | Path | None = None, observer=None,
            observe_every: int = DEFAULT_OBSERVE_EVERY, **settings_kwargs) -> CollisionResult:
    """NVE collision of a thermalised pair at relative speed ``velocity`` with time step ``dt``.

    Each particle's COM drift and rotation are removed inside LAMMPS, then particle 0 gets +velocity/2 and particle 1
    -velocity/2 along z. The budget is sampled every ``sample_every`` steps; every ``check_every`` steps the run is
    judged: ``bounce`` once the particles have touched, no inter-particle pair is within the cutoff and they recede
    on two consecutive checks; ``stick`` and ``shatter`` as :class:`StopRule` says; ``undecided`` at ``max_time``.

    Parameters
    ----------
    thermalized : ase.Atoms
        A pair from :func:`thermalize` (or any pair from ``colliding_pair``): positions in sigma, velocities in
        sigma/tau. Its ``info['radius_sigma']`` and ``info['gap_sigma']`` (sigma) set the default limits.
    velocity : float
        Relative collision speed, in (0, :data:`MAX_VELOCITY`], sigma/tau.
    dt : float, optional
        Time step, in (0, :data:`MAX_DT`], tau.
    settings : NVESettings, optional
        Sampling, judging and stopping of the NVE stage; when given, ``settings_kwargs`` are ignored.
    trajectory : path, optional
        LAMMPS text dump (id type x y z in sigma, vx vy vz in A/ps) here if a path (one LAMMPS word; its folder is
        made), every ``trajectory_every`` steps and at the stop, and its ``.extxyz`` twin (:class:`CollisionResult`).
    log_file : path, optional
        LAMMPS log file (default: no log).
    observer, observe_every : callable, int, optional
        ``observer(progress)`` (:class:`multiscale.progress.Progress`, time in tau, ``max_time`` the stage's
        limit) at the first stop check at or after every ``observe_every`` steps, and at the end.
    **settings_kwargs
        Fields of :class:`NVESettings`, when ``settings`` is not given.

    Returns
    -------
    CollisionResult
        LJ units; ``wall_seconds`` (s) covers this call.

    Raises
    ------
    multiscale.errors.ParameterError
        ``thermalized`` is not a pair from ``colliding_pair``, a value or setting is out of range, or ``trajectory``
        is not one LAMMPS word (before LAMMPS starts).
    TypeError
        A keyword that is not a field of :class:`NVESettings`.
    multiscale.errors.LammpsError
        LAMMPS failed. If it fails mid-run, the trajectory and log so far stay, the budget so far is written as
        ``budget.partial.csv`` beside them (in the folder of ``trajectory``, else of ``log_file``; nothing without
        either, or before the first sample), and the error names that folder.
    """
    t_start = time.perf_counter()
    _check_pair(thermalized)
    velocity = check_real("velocity", velocity, 0.0, MAX_VELOCITY, lo_open=True)
    dt = check_real("dt", dt, 0.0, MAX_DT, lo_open=True)
    settings = _settings(settings, settings_kwargs)
    trajectory = _checked_trajectory(trajectory)
    observer = Observer(observer, observe_every)
    radius, max_time, stop_rule = _nve_limits(thermalized, velocity, dt, settings)
    output_dir = next((Path(p).parent for p in (trajectory, log_file) if p is not None), None)
    atoms, eng = _start(thermalized, log_file, "NVE collision")
    n1 = int(np.sum(atoms.arrays["particle"] == 0))
    samples: list[list[float]] = []
    try:
        _scatter_velocities(eng, thermalized.get_velocities())
        outcome, stop_reason, steps_done, structure = _run_nve(eng, atoms, stop_rule, samples, max_time, dt,
                                                               settings, trajectory, observer)
        if trajectory is not None:
            close_dump(eng, "traj", trajectory, settings.trajectory_every, steps_done, DUMP_COLUMNS)
        final = _finish(atoms, eng)
    except LammpsError as err:
        if output_dir is not None and samples:
            EnergyBudget.from_engine_rows(np.array(samples), n1, len(atoms) - n1, dt).to_csv(
                output_dir / "budget.partial.csv")
        raise LammpsError(err.lammps_message, err.context, None if output_dir is None else str(output_dir)) from err
    finally:
        atoms.calc.clean()
    budget = EnergyBudget.from_engine_rows(np.array(samples), n1, len(atoms) - n1, dt)
    result = _assemble(budget, final, thermalized, radius, velocity, dt, outcome, stop_reason, steps_done * dt,
                       settings, stop_rule.touched)
    return replace(result, **_twin(trajectory, thermalized, dt), **structure,
                   wall_seconds=time.perf_counter() - t_start)


def _assemble(budget: EnergyBudget, final: Atoms, thermalized: Atoms, radius: float, velocity: float, dt: float,
              outcome: str,
              stop_reason: str, stop_time: float, settings: NVESettings, touched: bool) -> CollisionResult:
    th = thermalized.info.get("thermalization", {})
    warnings = []
    k0 = budget.kinetic_cm[0]
    d_thermal = budget.thermal[-1] - budget.thermal[0]
    d_pot = budget.potential[-1] - budget.potential[0]
    arg = 1.0 - (d_thermal + d_pot) / k0
    if arg < 0:
        warnings.append(f"energy budget gives 1 - (dE_thermal + dE_pot)/K_cm = {arg:.3g} < 0: the energy error "
                        "exceeds the rebound energy; restitution reported as 0")
    e_budget = math.sqrt(arg) if arg > 0 else 0.0
    v_rel0 = budget.vz2[0] - budget.vz1[0]
    e_cm = -(budget.vz2[-1] - budget.vz1[-1]) / v_rel0
    drift_abs = budget.energy_drift_abs()
    drift = drift_abs / abs(budget.total[0])
    max_drift = settings.max_drift
    if drift > max_drift:
        warnings.append(f"relative energy drift {drift:.2e} exceeds the bound {max_drift:.1e} (reduce dt)")
    if drift_abs > settings.max_budget_error * k0:
        warnings.append(f"energy error {drift_abs:.3g} epsilon exceeds {settings.max_budget_error:g} x K_cm = "
                        f"{settings.max_budget_error * k0:.3g} epsilon: the budget restitution is dominated by "
                        "integration error (reduce dt)")
    t_final = float(budget.temperature[-1])
    if outcome == "bounce" and t_final > VAPOUR_TEMPERATURE:
        outcome, stop_reason = "shatter", (f"separated, but at T = {t_final:.3g} epsilon/kB, above the LJ critical "
                                           f"temperature ({VAPOUR_TEMPERATURE:g}): the particles are vaporising")
    if outcome == "undecided":
        warnings.append("run reached max_time without the particles separating or being judged stuck")
    if not touched:
        warnings.append("the particles never came within the inter-particle cutoff")
    return CollisionResult(
        radius=radius, velocity=velocity, seed=th.get("seed"),
        temperature=th.get("temperature"), thermostat_steps=th.get("steps"), dt=dt,
        n_atoms=len(final), n_per_particle=budget.n1, outcome=outcome, stop_reason=stop_reason, stop_time=stop_time,
        restitution=e_budget, restitution_cm=float(e_cm), energy_drift=float(drift), energy_drift_abs=float(drift_abs),
        max_drift=max_drift, reliable=not warnings, warnings=warnings,
        initial_temperature=float(budget.temperature[0]), final_temperature=float(budget.temperature[-1]),
        kinetic_cm_initial=float(k0), kinetic_cm_final=float(budget.kinetic_cm[-1]),
        rotational_final=float(budget.rotational[-1]), dissipated_thermal=float(d_thermal),
        dissipated_potential=float(d_pot), channels=budget.channels(),
        max_temperature=float(max(budget.temperature1.max(), budget.temperature2.max())),
        registry=dict(thermalized.info.get("registry", {})), loading=loading_fit(budget, radius), wall_seconds=0.0,
        budget=budget, atoms=final)


def run_collision(radius: float, velocity: float, seed: int = 1, temperature: float = DEFAULT_TEMPERATURE,
                  thermostat_steps: int = DEFAULT_THERMOSTAT_STEPS, dt: float = DEFAULT_DT, ranks: int = 1,
                  **collide_kwargs) -> CollisionResult:
    """Build the pair of radius ``radius``, thermalise it and collide it at ``velocity``.

    Every parameter is checked before LAMMPS starts. LJ units throughout; see :func:`thermalize` and :func:`collide`.
    With ``ranks`` > 1 both stages run as one LAMMPS instance spread over that many MPI ranks
    (:mod:`multiscale.atomistic.ranks`): the same initial state (``velocity create`` loops over all atoms, whatever
    the decomposition), a trajectory that differs only by floating-point summation order.

    Parameters
    ----------
    radius : float
        Particle radius, in [MIN_RADIUS, MAX_RADIUS] = [2, 60], sigma.
    velocity : float
        Relative collision speed, in (0, :data:`MAX_VELOCITY`], sigma/tau.
    seed : int, optional
        Thermal seed, in [1, :data:`MAX_SEED`], dimensionless.
    temperature : float, optional
        Thermostat temperature, in [0, :data:`MAX_TEMPERATURE`], epsilon/kB.
    thermostat_steps : int, optional
        Nose-Hoover steps, in [0, :data:`MAX_THERMOSTAT_STEPS`], steps.
    dt : float, optional
        Time step of both stages, in (0, :data:`MAX_DT`], tau.
    ranks : int, optional
        MPI ranks of the LAMMPS runs, in [1, cores of this machine].
    **collide_kwargs
        ``trajectory``, ``log_file`` (the NVE stage's only; the thermalisation keeps no log), ``settings`` and the
        fields of :class:`NVESettings`, as for :func:`collide`; ``observer`` and ``observe_every`` for both
        stages (ranks 1 only).

    Returns
    -------
    CollisionResult
        LJ units; ``wall_seconds`` (s) covers build, thermalisation and collision (and the MPI launch).

    Raises
    ------
    multiscale.errors.ParameterError
        Any bad value, before LAMMPS starts.
    TypeError
        A keyword that is not a field of :class:`NVESettings`.
    multiscale.errors.LammpsError
        LAMMPS failed (see :func:`collide`).
    """
    t0 = time.perf_counter()
    check_real("radius", radius, MIN_RADIUS, MAX_RADIUS)
    check_real("velocity", velocity, 0.0, MAX_VELOCITY, lo_open=True)
    checked_protocol(temperature, thermostat_steps, dt, seed)
    trajectory = _checked_trajectory(collide_kwargs.pop("trajectory", None))
    log_file = collide_kwargs.pop("log_file", None)
    observed = dict(observer=collide_kwargs.pop("observer", None),
                    observe_every=collide_kwargs.pop("observe_every", DEFAULT_OBSERVE_EVERY))
    Observer(observed["observer"], observed["observe_every"])  # refuse a bad one before anything runs
    settings = _settings(collide_kwargs.pop("settings", None), collide_kwargs)
    if checked_ranks(ranks) > 1:
        if observed["observer"] is not None:
            raise ParameterError("observer", "a callable", "None with ranks > 1 (the run happens in the MPI "
                                                           "processes, not in this one)")
        result = on_ranks(ranks, run_collision, radius, velocity, seed, temperature, thermostat_steps, dt,
                          settings=settings, trajectory=trajectory, log_file=log_file)
        return replace(result, wall_seconds=time.perf_counter() - t0)
    pair = colliding_pair(radius)
    hot = thermalize(pair, temperature, thermostat_steps, seed, dt, **observed)
    result = collide(hot, velocity, dt, settings=settings, trajectory=trajectory, log_file=log_file, **observed)
    return replace(result, wall_seconds=time.perf_counter() - t0)


__all__ = ["DEFAULT_TEMPERATURE", "DEFAULT_THERMOSTAT_STEPS", "DEFAULT_DT", "DEFAULT_MAX_DRIFT",
           "DEFAULT_MAX_BUDGET_ERROR", "MAX_DT", "MAX_VELOCITY", "MAX_TEMPERATURE", "MAX_THERMOSTAT_STEPS", "MAX_SEED",
           "TDAMP_STEPS", "HOLD_EVERY", "HOLD", "VAPOUR_TEMPERATURE", "NVE_TIME_RADII", "STICK_WINDOW_RADII",
           "STICK_WINDOW_MIN", "CollisionResult", "NVESettings", "StopRule", "checked_protocol", "thermalize",
           "collide", "run_collision", "DUMP_COLUMNS"]
