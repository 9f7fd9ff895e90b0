"""Head-on collision of two LJ nanoparticles with the seed report's protocol (section 2.4): Nose-Hoover
thermalisation, then NVE with equal and opposite centre-of-mass velocities along z until the pair has separated
(``bounce``), is judged stuck (``stick``), has splashed apart (``shatter``) or ``max_time`` passes (``undecided``).
LAMMPS integrates every step; Python looks at the state once per ``check_every`` steps. LJ reduced units in and out
(epsilon, sigma, m, tau, epsilon/kB), run as LAMMPS ``metal`` through :mod:`multiscale.units`.
"""
from __future__ import annotations

import math
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
from ase import Atoms

from ..dump import LJ_NOTE, check_trajectory, close_dump, twin_path, write_twin
from ..errors import LammpsError, ParameterError, check_real
from ..lammps import Engine, lammps_path
from ..progress import DEFAULT_OBSERVE_EVERY, Observer, Progress
from ..units import lj_to_metal, metal_to_lj
from .budget import BUDGET_COLUMNS, EnergyBudget
from .build import MAX_RADIUS, MIN_RADIUS, WCA_CUTOFF
from .pair_engine import check_pair, finish, scatter_velocities, start_pair
from .potential import DEFAULT_CUTOFF_CROSS, adhesive_cross
from .protocol import (DEFAULT_DT, DEFAULT_REGISTRY, DEFAULT_TEMPERATURE, DEFAULT_THERMOSTAT_STEPS, MAX_ANGLE, MAX_DT,
                       MAX_VELOCITY, NVE_TIME_RADII, STICK_WINDOW_MIN, STICK_WINDOW_RADII, NVESettings,
                       checked_protocol, nve_settings)
from .ranks import checked_ranks, on_ranks, rank
from .result import CollisionResult, assemble_result
from .structure import NeckProbe, define_cna, non_fcc_fraction
from .thermalization import thermal_pair, thermalize


class StopRule:
    """Decides, from the budget samples, when the NVE stage of a collision is over (LJ units).

    ``bounce``: the particles have touched, and at two consecutive checks no inter-particle pair is within the cutoff
    (group/group energy exactly 0: the shifted cross potential, WCA or an attractive LJ, is zero only at and beyond
    its cutoff) while they recede. ``shatter``: the same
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
        contact = inter != 0.0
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


def _set_up_nve(eng: Engine, velocity: float, dt: float, sample_every: int, keep_spin: bool,
                angle: float = 0.0) -> None:
    """Per-particle COM drift removed (and rotation, unless ``keep_spin``), +-v/2 at ``angle`` degrees from z in the
    x-z plane (along z head-on), budget computes sampled by ``fix vector``, NVE."""
    v_half = lj_to_metal(0.5 * velocity, "velocity")
    vx, vz = v_half * math.sin(math.radians(angle)), v_half * math.cos(math.radians(angle))  # cos(0) = 1 exactly
    x1, x2 = ("NULL", "NULL") if angle == 0.0 else (f"{vx:.17g}", f"{-vx:.17g}")
    spin = () if keep_spin else ("velocity p1 zero angular", "velocity p2 zero angular")
    eng.command(f"timestep {lj_to_metal(dt, 'time'):.17g}",
                "velocity p1 zero linear", "velocity p2 zero linear", *spin,
                f"velocity p1 set {x1} NULL {vz:.17g} sum yes units box",
                f"velocity p2 set {x2} NULL {-vz:.17g} sum yes units box",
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
             settings: "NVESettings", trajectory: Path | None, observer: Observer,
             angle: float = 0.0) -> tuple[str, str, int, dict]:
    """The NVE stage on a started engine: CNA before, the run until settled (neck probed at each check), CNA after.
    Returns (outcome, stop_reason, steps run, structure: ``non_fcc_fraction_initial``, ``non_fcc_fraction``,
    ``neck_radius`` in sigma)."""
    probe = NeckProbe(atoms.arrays["particle"])
    define_cna(eng)
    eng.command("run 0")  # the occasional neighbour list of cna/atom needs an initialised system
    structure = {"non_fcc_fraction_initial": non_fcc_fraction(eng)}
    keep_spin = atoms.info.get("thermalization", {}).get("registry") == "thermal"
    _set_up_nve(eng, stop_rule.velocity, dt, settings.sample_every, keep_spin, angle)
    _dump(eng, trajectory, settings.trajectory_every)
    outcome, stop_reason, steps_done = _run_until_settled(eng, stop_rule, samples, max_time, dt,
                                                          settings.sample_every, settings.check_every, probe,
                                                          observer)
    structure.update(non_fcc_fraction=non_fcc_fraction(eng), neck_radius=probe.radius())
    return outcome, stop_reason, steps_done, structure


def _nve_limits(thermalized: Atoms, velocity: float, dt: float, settings: NVESettings, rule: StopRule | None,
                angle: float = 0.0):
    """(radius sigma, max_time tau, StopRule) of an NVE stage: the radius from the builder (else from the atoms),
    max_time = 2 x approach time + NVE_TIME_RADII R and the stick window max(STICK_WINDOW_MIN, STICK_WINDOW_RADII R)
    unless ``settings`` give them; ``rule`` if given (checked: a StopRule made for ``velocity``)."""
    if rule is not None and (not isinstance(rule, StopRule) or rule.velocity != velocity):
        raise ParameterError("stop_rule", rule, f"a StopRule (or subclass) made for velocity={velocity!r}")
    info = thermalized.info
    lower = thermalized.positions[thermalized.arrays["particle"] == 0]
    radius = float(info.get("radius_sigma", np.ptp(lower[:, 2]) / 2))
    gap = float(info.get("gap_sigma", 0.0)) + float(info.get("registry", {}).get("gap_change", 0.0))  # as it is now
    cutoff = float(info.get("cutoff_cross", WCA_CUTOFF))  # the cross interaction's, if the pair has one
    approach_time = max(gap - cutoff, 0.0) / (velocity * math.cos(math.radians(angle)))
    max_time = settings.max_time or 2.0 * approach_time + NVE_TIME_RADII * radius
    window = settings.stick_window or max(STICK_WINDOW_MIN, STICK_WINDOW_RADII * radius)
    return radius, max_time, rule or StopRule(velocity, window, settings.stick_speed, dt, settings.sample_every)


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


def _kept(err: LammpsError, samples: list, n1: int, n2: int, dt: float, output_dir: Path | None) -> LammpsError:
    """A failed NVE stage: its budget so far as ``budget.partial.csv`` in ``output_dir`` (if any, and any samples),
    and the error naming that folder."""
    if output_dir is not None and samples:
        EnergyBudget.from_engine_rows(np.array(samples), n1, n2, dt).to_csv(output_dir / "budget.partial.csv")
    return LammpsError(err.lammps_message, err.context, None if output_dir is None else str(output_dir))


def collide(thermalized: Atoms, velocity: float, dt: float = DEFAULT_DT, *, settings: NVESettings | None = None,
            trajectory: str | Path | None = None, log_file: str | Path | None = None, observer=None,
            observe_every: int = DEFAULT_OBSERVE_EVERY, stop_rule: StopRule | None = None, angle: float = 0.0,
            **settings_kwargs) -> CollisionResult:
    """NVE collision of a thermalised pair at relative speed ``velocity`` with time step ``dt``.

    Each particle's COM drift is removed inside LAMMPS (its rotation too, unless a "thermal" :func:`thermalize` made
    the pair), then particle 0 gets +velocity/2 and particle 1 -velocity/2 along z. The budget is sampled every
    ``sample_every`` steps; every ``check_every`` steps the run is judged: ``bounce`` once the particles have
    touched, no inter-particle pair is within the cutoff and they recede on two consecutive checks; ``stick`` and
    ``shatter`` as :class:`StopRule` says; ``undecided`` at ``max_time``.

    Parameters
    ----------
    thermalized : ase.Atoms
        A pair from :func:`thermalize` (or any pair from ``colliding_pair``): positions in sigma, velocities in
        sigma/tau. Its radius, gap and the thermostat's gap change (``info``, sigma) set the default limits.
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
    stop_rule : StopRule, optional
        What ends the NVE stage, called at every check (a subclass may judge otherwise; made for ``velocity``);
        default the :class:`StopRule` of ``settings``.
    angle : float, optional
        Impact angle from the axis z, in [0, :data:`MAX_ANGLE`) degrees: relative velocity v (sin, 0, cos).
    **settings_kwargs
        Fields of :class:`NVESettings`, when ``settings`` is not given.

    Returns
    -------
    CollisionResult
        LJ units; ``wall_seconds`` (s) covers this call.

    Raises
    ------
    multiscale.errors.ParameterError
        Not a pair from ``colliding_pair``, a value or setting out of range, or a ``trajectory`` that is not one
        LAMMPS word (before LAMMPS starts).
    TypeError
        A keyword that is not a field of :class:`NVESettings`.
    multiscale.errors.LammpsError
        LAMMPS failed; mid-run the trajectory and log so far stay, the budget so far goes to ``budget.partial.csv``
        beside them (folder of ``trajectory``, else of ``log_file``; none before the first sample), named.
    """
    t_start, _ = time.perf_counter(), check_pair(thermalized)
    velocity, angle = (check_real("velocity", velocity, 0.0, MAX_VELOCITY, lo_open=True),
                       check_real("angle", angle, 0.0, MAX_ANGLE, hi_open=True))
    dt, settings = check_real("dt", dt, 0.0, MAX_DT, lo_open=True), nve_settings(settings, settings_kwargs)
    trajectory, observer = _checked_trajectory(trajectory), Observer(observer, observe_every)
    radius, max_time, stop_rule = _nve_limits(thermalized, velocity, dt, settings, stop_rule, angle)
    output_dir = next((Path(p).parent for p in (trajectory, log_file) if p is not None), None)
    atoms, eng = start_pair(thermalized, log_file, "NVE collision")
    n1, samples = int(np.sum(atoms.arrays["particle"] == 0)), []
    try:
        scatter_velocities(eng, thermalized.get_velocities())
        outcome, stop_reason, steps_done, structure = _run_nve(eng, atoms, stop_rule, samples, max_time, dt,
                                                               settings, trajectory, observer, angle)
        if trajectory is not None:
            close_dump(eng, "traj", trajectory, settings.trajectory_every, steps_done, DUMP_COLUMNS)
        final = finish(atoms, eng)
    except LammpsError as err:
        raise _kept(err, samples, n1, len(atoms) - n1, dt, output_dir) from err
    finally:
        atoms.calc.clean()
    budget = EnergyBudget.from_engine_rows(np.array(samples), n1, len(atoms) - n1, dt)
    result = assemble_result(budget, final, thermalized, radius, velocity, dt, outcome, stop_reason, steps_done * dt,
                             settings, stop_rule.touched, angle)
    return replace(result, **_twin(trajectory, thermalized, dt), **structure,
                   wall_seconds=time.perf_counter() - t_start)


def adhesive_pair(epsilon_cross: float | None, cutoff_cross: float | None) -> dict | None:
    """The cross interaction of an adhesive pair (:func:`~.potential.adhesive_cross`: epsilon, sigma), None for the
    report's WCA (``epsilon_cross`` None); a ``cutoff_cross`` without ``epsilon_cross`` is refused."""
    if epsilon_cross is None:
        if cutoff_cross is not None:
            raise ParameterError("cutoff_cross", cutoff_cross, "given together with epsilon_cross (without it the "
                                                               "particles meet through WCA, whose cutoff is fixed)")
        return None
    return adhesive_cross(epsilon_cross, DEFAULT_CUTOFF_CROSS if cutoff_cross is None else cutoff_cross)


def collision_pair(radius: float, velocity: float, seed: int = 1, temperature: float = DEFAULT_TEMPERATURE,
                   thermostat_steps: int = DEFAULT_THERMOSTAT_STEPS, dt: float = DEFAULT_DT,
                   registry: str = DEFAULT_REGISTRY, angle: float = 0.0, epsilon_cross: float | None = None,
                   cutoff_cross: float | None = None) -> Atoms:
    """Every input of :func:`run_collision` but the NVE settings checked, as it checks them (ParameterError naming
    the first bad one, ranges as there; LJ units), and the pair it starts from (:func:`thermal_pair`, which checks
    the registry, the widened gap and the cross interaction). ``collide --dry-run`` refuses what the run would."""
    check_real("radius", radius, MIN_RADIUS, MAX_RADIUS)
    check_real("velocity", velocity, 0.0, MAX_VELOCITY, lo_open=True)
    check_real("angle", angle, 0.0, MAX_ANGLE, hi_open=True)
    checked_protocol(temperature, thermostat_steps, dt, seed)
    cross = adhesive_pair(epsilon_cross, cutoff_cross)
    return thermal_pair(radius, temperature, thermostat_steps, dt, registry, cross)


def run_collision(radius: float, velocity: float, seed: int = 1, temperature: float = DEFAULT_TEMPERATURE,
                  thermostat_steps: int = DEFAULT_THERMOSTAT_STEPS, dt: float = DEFAULT_DT, ranks: int = 1,
                  registry: str = DEFAULT_REGISTRY, angle: float = 0.0, epsilon_cross: float | None = None,
                  cutoff_cross: float | None = None, **collide_kwargs) -> CollisionResult:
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
    registry : str, optional
        "thermal" (default: each particle keeps its thermal translation and rotation through the thermostat and its
        spin into NVE; the pair from :func:`thermal_pair`) or "held" (both held at zero, facets aligned).
    angle : float, optional
        Impact angle from the collision axis, in [0, :data:`MAX_ANGLE`) degrees (:func:`collide`).
    epsilon_cross, cutoff_cross : float, optional
        An attractive LJ cross interaction between the particles instead of the report's WCA: its depth, in
        (0, 100] epsilon, and cutoff, in (2^(1/6), 10] sigma (default :data:`DEFAULT_CUTOFF_CROSS` = 2.5 when
        ``epsilon_cross`` is given; a ``cutoff_cross`` alone is refused).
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
    pair = collision_pair(radius, velocity, seed, temperature, thermostat_steps, dt, registry, angle, epsilon_cross,
                          cutoff_cross)
    trajectory = _checked_trajectory(collide_kwargs.pop("trajectory", None))
    log_file = collide_kwargs.pop("log_file", None)
    observed = dict(observer=collide_kwargs.pop("observer", None),
                    observe_every=collide_kwargs.pop("observe_every", DEFAULT_OBSERVE_EVERY))
    Observer(observed["observer"], observed["observe_every"])  # refuse a bad one before anything runs
    settings = nve_settings(collide_kwargs.pop("settings", None), collide_kwargs)
    protocol, stage = (temperature, thermostat_steps, seed, dt), dict(settings=settings, trajectory=trajectory,
                                                                       log_file=log_file, angle=angle)
    if checked_ranks(ranks) > 1:
        if observed["observer"] is not None:
            raise ParameterError("observer", "a callable", "None with ranks > 1 (the run happens in the MPI "
                                                           "processes, not in this one)")
        # the pair built here travels to the ranks: they neither build it again nor import ase.build
        result = on_ranks(ranks, _thermalize_and_collide, pair, velocity, protocol, dict(registry=registry), stage)
    else:
        result = _thermalize_and_collide(pair, velocity, protocol, dict(registry=registry, **observed),
                                         dict(stage, **observed))
    return replace(result, wall_seconds=time.perf_counter() - t0)


def _thermalize_and_collide(pair: Atoms, velocity: float, protocol: tuple, thermalize_kwargs: dict,
                            collide_kwargs: dict) -> CollisionResult:
    """Both stages of :func:`run_collision` on a built ``pair`` (protocol = temperature, steps, seed, dt; LJ
    units), in this process or on each MPI rank."""
    temperature, steps, seed, dt = protocol
    hot = thermalize(pair, temperature, steps, seed, dt, **thermalize_kwargs)
    return collide(hot, velocity, dt, **collide_kwargs)


__all__ = ["StopRule", "DUMP_COLUMNS", "adhesive_pair", "collide", "collision_pair", "run_collision"]
