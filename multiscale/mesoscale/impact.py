"""One aggregate thrown at a flat rigid wall in LAMMPS GRANULAR, run until the outcome has settled (DEM reduced
units: d = 1, m = 1, time sqrt(d/g); the wall is the plane z = 0). The stop rule is :class:`.settle.SettleRule`;
why it looks as it does, and the sparse-box neighbour binning, are told in ``docs/impact.md``. The energy budget
counts the contact energy LAMMPS does not tally (:mod:`.contact_energy`).
"""
from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import ase.io
import numpy as np
from ase import Atoms
from ase.calculators.singlepoint import SinglePointCalculator

from ..dump import DEM_NOTE, check_trajectory, close_dump, frame_times, write_twin
from ..errors import ParameterError
from ..io import write_json
from ..progress import DEFAULT_OBSERVE_EVERY, Observer, Progress
from .contact_energy import ContactEnergy, contact_energy
from ..laws import ContactModel, FlatWall
from .dem import sphere_radii, start_dem
from .departure import Departures, departed
from .equilibrium import check_overlaps
from .fragments import link_pairs
from .material import Material, check_material_and_law
from .impact_settings import ImpactSettings, impact_settings
from .settle import SettleRule, kinetic_energy
from .state import SphereState
from .step_follower import CHANGE_THRESHOLD, CLOSING_SAFETY, follow_step
from .timestep import TimeStep, check_speed, check_steps, impact_timestep

#: Default ``max_time`` = MAX_TIME_DIAMETERS d / min(v0, V_s) + MAX_TIME_CONTACT_TIMES t_c: returning debris moves
#: at speeds of order the pair sticking speed V_s whatever the impact speed.
MAX_TIME_DIAMETERS, MAX_TIME_CONTACT_TIMES = 200.0, 500.0
#: A throw warns when energy_dissipated < -(ENERGY_TOLERANCE x (kinetic_before + |potential_before| +
#: |potential_after|) + the energy of the stop's contacts in tension, which the link rule may hold bonded wrongly).
#: Between contact events kinetic + contact energy can only fall (damping, friction, the JKR hysteresis W lost at
#: each detachment, a jump-in caught a step late), so a rise is integration error or a fault. Measured without
#: damping (REPORT_REGIME): a Hertz sphere stopped anywhere in its wall contact keeps the sum to 4e-4 of
#: kinetic_before at the default step and to 1.0e-2 at the largest step accepted (t_c / 10), where the scale above
#: is twice kinetic_before; an elastic JKR sphere oscillating on the wall through tension, to 1e-3 of the scale; a
#: 300-sphere JKR aggregate over 5 time units, to 3e-6 of it.
ENERGY_TOLERANCE = 0.01


def default_max_time(material: Material, law: ContactModel, velocity: float, contact_time: float) -> float:
    """Default time limit of a wall impact.

    :data:`MAX_TIME_DIAMETERS` d / min(v0, V_s) + :data:`MAX_TIME_CONTACT_TIMES` t_c, in sqrt(d/g). V_s is the
    elastic pair sticking speed of a law whose cycle loses energy (its normal model's
    :meth:`~multiscale.laws.NormalModel.sticking_velocity` of the sphere-sphere contact, energy balance of Thornton &
    Ning 1998: JKR), v0 alone otherwise.

    Parameters
    ----------
    material : Material
        The spheres: diameter d and the pair contact, DEM reduced units.
    law : ContactModel
        Their contact law (cohesive or not).
    velocity : float
        Impact speed v0 > 0, d/sqrt(d/g) (not checked here).
    contact_time : float
        Hertz contact time t_c, sqrt(d/g).

    Returns
    -------
    float
        The time limit, sqrt(d/g).
    """
    v_s = law.normal.sticking_velocity(material.pair_contact())
    slow = min(velocity, v_s) if v_s > 0 else velocity
    return MAX_TIME_DIAMETERS * material.diameter / slow + MAX_TIME_CONTACT_TIMES * contact_time


@dataclass(frozen=True)
class ImpactResult:
    """Outcome of one wall impact, in DEM reduced units; energies in m g d.

    Attributes
    ----------
    outcome : str
        ``"break-up"`` (more than one fragment), ``"stick"`` (one fragment, touching the wall) or ``"bounce"`` (one
        fragment, off the wall).
    fragment_sizes : list of int
        Spheres in each final fragment, largest first, count.
    ejected_sizes : list of int
        Spheres in each fragment leaving the wall at the stop, largest first, count.
    largest_fragment : int
        Spheres in the largest fragment, count.
    monomers : int
        Single-sphere fragments, count.
    stop_time : float
        Simulated time at the stop, sqrt(d/g).
    stop_reason : str
        Why the run ended, in words.
    settled : bool
        Whether the stop rule (:class:`SettleRule`) ended the run; with ``adaptive`` off, whether the final state
        passes the settle test once.
    velocity : float
        Impact speed v0, d/sqrt(d/g).
    n_spheres : int
        Spheres of the aggregate, count.
    dt : float
        Time step at the start, sqrt(d/g).
    dt_max : float
        Largest time step used (``dt`` unless the step followed the contacts), sqrt(d/g).
    timestep_rule : str
        How the step was chosen, in words.
    steps : int
        Time steps run, count.
    kinetic_before : float
        Kinetic energy at the start, 1/2 N m v0^2, m g d.
    kinetic_after : float
        Translational plus rotational kinetic energy at the stop, m g d.
    energy_dissipated : float
        Total energy lost, (``kinetic_before`` + ``potential_before``) - (``kinetic_after`` + ``potential_after``),
        m g d: the work of the damping forces plus the JKR hysteresis W that LAMMPS loses at each detachment
        (:func:`multiscale.contact.work_to_separate`), >= 0 up to the allowance of :data:`ENERGY_TOLERANCE`.
    potential_before : float
        Elastic + adhesive energy of the normal contacts at the start (overlapping pairs only: LAMMPS starts without
        contact history), :func:`multiscale.mesoscale.contact_energy.contact_energy`, m g d; negative for an
        aggregate built at the JKR equilibrium overlap.
    potential_after : float
        The same at the stop, JKR contacts in tension counted down to the detachment overlap (the link rule, which
        approximates the contact history), m g d.
    kinetic_loss : float
        ``kinetic_before`` - ``kinetic_after``, the kinetic-only figure (``energy_dissipated`` before the contact
        energy was counted); negative when contacts release stored energy, m g d.
    contacts_before : int
        Bonded sphere pairs (within the link distance) at the start, count.
    contacts_broken : int
        Of those, the pairs no longer bonded at the stop, count.
    atoms_lost : int
        Spheres LAMMPS lost from the box, count.
    spheres_removed : int
        Spheres of departed fragments removed from LAMMPS and carried on ballistically (``drop_departed``), count.
    wall_seconds : float
        Wall-clock time of the throw, s.
    atoms : ase.Atoms or None
        Final state: positions (d), velocities (d/sqrt(d/g)), masses (m), ``arrays['fragment']``, and the contact
        energy ``potential_after`` (m g d) and each sphere's force (m g) in a ``SinglePointCalculator``
        (``get_potential_energy()``, ``get_forces()``; ``get_kinetic_energy()`` is translational only, m g d).
        Not in :meth:`to_dict`.
    warnings : list of str
        What a reader of the numbers must know (e.g. an ``energy_dissipated`` negative beyond its allowance).
    trajectory, trajectory_extxyz : str or None
        The LAMMPS dump (:data:`DUMP_COLUMNS`) and its extended-XYZ twin (``.extxyz`` beside it, for ``ase.io``),
        when ``throw`` wrote a trajectory; None otherwise (and not in :meth:`to_dict`).
    frame_times : list of float or None
        Simulated time of each dump frame, in file order, sqrt(d/g) (from the LAMMPS steps and the history of the
        time step, which ``follow_contacts`` changes); None without a trajectory.
    """
    outcome: str
    fragment_sizes: list
    ejected_sizes: list
    largest_fragment: int
    monomers: int
    stop_time: float
    stop_reason: str
    settled: bool
    velocity: float
    n_spheres: int
    dt: float
    dt_max: float
    timestep_rule: str
    steps: int
    kinetic_before: float
    kinetic_after: float
    energy_dissipated: float
    potential_before: float
    potential_after: float
    kinetic_loss: float
    contacts_before: int
    contacts_broken: int
    atoms_lost: int
    spheres_removed: int
    wall_seconds: float
    atoms: Atoms | None = field(default=None, repr=False)
    warnings: list = field(default_factory=list)
    trajectory: str | None = None
    trajectory_extxyz: str | None = None
    frame_times: list | None = None

    def to_dict(self) -> dict:
        """JSON-ready dict of the results (no atoms), with ``units`` = ``"dem_reduced"``; the trajectory fields only
        when a trajectory was written."""
        d = asdict(self)
        d.pop("atoms")
        for key in ("trajectory", "trajectory_extxyz", "frame_times"):
            if d[key] is None:
                d.pop(key)
        d["units"] = "dem_reduced"
        return d

    def save(self, folder: str | Path, summary: dict | None = None) -> dict[str, Path]:
        """Write the final state ``final.extxyz`` (ASE extended XYZ: positions d, radii, fragments, velocities),
        then ``result.json`` (``summary``, default :meth:`to_dict`) into ``folder`` (made if needed); returns
        ``{name: path}``."""
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        files = {}
        if self.atoms is not None:
            files["final"] = folder / "final.extxyz"
            ase.io.write(files["final"], self.atoms, format="extxyz")
        files["result"] = write_json(folder / "result.json", self.to_dict() if summary is None else summary)
        return files


def throw(atoms: Atoms, material: Material, law: ContactModel, velocity: float,
          settings: ImpactSettings | None = None, *, trajectory: str | None = None, observer=None,
          observe_every: int = DEFAULT_OBSERVE_EVERY, settle_rule: type = SettleRule,
          **settings_kwargs) -> ImpactResult:
    """Throw an aggregate at the wall and run LAMMPS until its outcome settles.

    Parameters
    ----------
    atoms : ase.Atoms
        Sphere centres (d) with ``arrays['radius']``.
    material, law, velocity
        Spheres and contact law (DEM reduced units; the wall uses the law, without adhesion if asked); the impact
        speed v0, d/sqrt(d/g).
    settings : ImpactSettings, optional
        How the impact is run: direction, wall adhesion, start gap, time limit, stop rule, time step and its
        levers, step budget (:class:`~multiscale.mesoscale.impact_settings.ImpactSettings`, checked when made).
    trajectory : path, optional
        LAMMPS dump (folder created) and its ``.extxyz`` twin, once per contact time and at the stop (:func:`_twin`).
    observer, observe_every : callable, int, optional
        ``observer(progress)`` (:class:`multiscale.progress.Progress`, time sqrt(d/g)) at the first check after
        every ``observe_every`` steps, and at the end.
    settle_rule : type, optional
        The stop rule's class: :class:`~multiscale.mesoscale.settle.SettleRule` or a subclass of it (made here
        with the throw's material, law, radii, speed and settings).
    **settings_kwargs
        Fields of :class:`~multiscale.mesoscale.impact_settings.ImpactSettings`, when ``settings`` is not given
        (``throw(atoms, m, law, 1.0, wall_adhesion=False)``).

    Returns
    -------
    ImpactResult

    Raises
    ------
    multiscale.errors.ParameterError
        Before LAMMPS starts, for any bad value (a setting, the speed, spheres overlapping by more than half a
        radius, a time step above the stability limit, a run that would need more than ``max_steps`` steps).
    """
    t0, radii = time.perf_counter(), sphere_radii(atoms)
    check_overlaps(atoms)
    cfg = impact_settings(settings, settings_kwargs)
    v0, u = check_speed("velocity", velocity), np.asarray(cfg.direction)
    ts, max_time = _checked_steps(material, law, v0, cfg)
    if not (isinstance(settle_rule, type) and issubclass(settle_rule, SettleRule)):
        raise ParameterError("settle_rule", settle_rule, "SettleRule or a subclass of it")
    rule = settle_rule(material, law, radii, v0, cfg.wall_adhesion, max_time, cfg.rest_speed, cfg.window)
    start = _at_start(atoms, radii, cfg.gap, v0 * u)
    bonds_before = {tuple(p) for p in link_pairs(start.positions, radii, rule.link).tolist()}
    wall = FlatWall(law, z=0.0, adhesive=cfg.wall_adhesion)
    before = contact_energy(start.positions, radii, law, wall, tension=False)  # no history yet: overlaps only
    plan = _Plan(ts, cfg.check_interval * ts.contact_time, max_time, cfg.adaptive,
                 cfg.contact_fraction if cfg.follow_contacts else None,
                 Departures(len(atoms)) if cfg.drop_departed else None, Observer(observer, observe_every))
    eng = start_dem(start, material, law, ts, wall)
    try:
        every, run = _dump(eng, trajectory, ts), _run(eng, rule, material, radii, plan)  # the dump before the run
        traj = _twin(eng, trajectory, every, start, run.steps, plan)
        end, forces = _final_state(eng, plan.departures, run.time)
        state = rule.classify(end)
        lost = len(atoms) - eng.natoms() - (removed := plan.departures.count if cfg.drop_departed else 0)
    finally:
        eng.close()
    settled = run.settled if cfg.adaptive else state.settled  # no rule ran: whether the last state would pass it
    frag, (x, v, w) = state.fragments, (end.positions, end.velocities, end.omegas)
    bonds_after = {tuple(p) for p in link_pairs(x, radii, rule.link).tolist()}
    budget = _energy_budget(material.mass, radii, v0, v, w, before, after := contact_energy(x, radii, law, wall))
    outcome = "break-up" if frag.n_fragments > 1 else "stick" if rule.touching(x) else "bounce"
    return ImpactResult(outcome=outcome, fragment_sizes=frag.sizes.tolist(),
                        ejected_sizes=sorted(state.ejected, reverse=True), largest_fragment=frag.largest,
                        monomers=frag.monomers, stop_time=run.time,
                        stop_reason=_stop_reason(rule, cfg.adaptive, settled, max_time, cfg.check_interval),
                        settled=settled, velocity=v0, n_spheres=len(atoms), dt=ts.dt, dt_max=run.dt_max,
                        timestep_rule=_step_rule(ts, cfg.dt, cfg.follow_contacts), steps=run.steps, **budget,
                        contacts_before=len(bonds_before), contacts_broken=len(bonds_before - bonds_after),
                        atoms_lost=lost, spheres_removed=removed, wall_seconds=time.perf_counter() - t0, **traj,
                        atoms=_at_end(start, material.mass, (x, v, forces), frag.labels, after.total))


def _checked_steps(material: Material, law: ContactModel, v0: float, cfg: ImpactSettings) -> tuple[TimeStep, float]:
    """The time step and time limit (sqrt(d/g)) of a throw at ``v0`` under ``cfg``: the step checked against both
    contacts, the step count against ``cfg.max_steps``; a ``material`` or ``law`` of another type is refused."""
    check_material_and_law(material, law)
    ts = impact_timestep(material, v0, cfg.dt, cfg.contact_fraction)
    max_time = default_max_time(material, law, v0, ts.contact_time) if cfg.max_time is None else cfg.max_time
    check_steps(max_time, ts, cfg.max_steps)
    return ts, max_time


def _state(eng, book: Departures | None, t: float) -> SphereState:
    """Every sphere at time ``t``: from LAMMPS, plus the removed ones of ``book`` if any."""
    return book.state(eng, t) if book is not None else SphereState.of(eng, t)


def _final_state(eng, book: Departures | None, t: float) -> tuple[SphereState, np.ndarray]:
    """Every sphere at the stop, time ``t`` (:func:`_state`), and the force on each (m g; zero on removed
    spheres)."""
    return _state(eng, book, t), book.forces(eng) if book is not None else eng.gather("f")


def _at_start(atoms: Atoms, radii: np.ndarray, gap: float, velocity: np.ndarray) -> Atoms:
    """A copy of ``atoms`` with its lowest sphere ``gap`` (d) above the wall, every sphere at ``velocity``."""
    out = atoms.copy()
    out.positions = atoms.positions - [0.0, 0.0, (atoms.positions[:, 2] - radii).min() - gap]
    out.set_velocities(np.tile(velocity, (len(atoms), 1)))
    return out


def _at_end(start: Atoms, mass: float, state: tuple, labels: np.ndarray, energy: float) -> Atoms:
    """A copy of ``start`` at the final state: ``state`` = (positions d, velocities d/sqrt(d/g), forces m g),
    masses ``mass`` (m), each sphere's fragment in ``arrays['fragment']``, and the contact energy ``energy``
    (m g d) with the forces in an ASE ``SinglePointCalculator``."""
    x, v, f = state
    out = start.copy()
    out.positions = x
    out.set_masses(np.full(len(out), mass))
    out.set_velocities(v)
    out.arrays["fragment"] = labels
    out.calc = SinglePointCalculator(out, energy=energy, forces=f)
    return out


def _energy_budget(mass: float, radii: np.ndarray, v0: float, v: np.ndarray, w: np.ndarray,
                   before: ContactEnergy, after: ContactEnergy) -> dict:
    """The energy fields of :class:`ImpactResult` (m g d) and the warning about them.

    ``before`` and ``after`` are the contact energies of the start (overlaps only) and of the stop (link rule); the
    kinetic energy before is 1/2 N m v0^2 (every sphere at v0, no spin), after it is translational plus rotational.
    """
    kinetic_before = 0.5 * len(radii) * mass * v0 * v0
    kinetic_after = kinetic_energy(mass, radii, v, w)
    dissipated = (kinetic_before + before.total) - (kinetic_after + after.total)
    return dict(kinetic_before=kinetic_before, kinetic_after=kinetic_after, potential_before=before.total,
                potential_after=after.total, energy_dissipated=dissipated,
                kinetic_loss=kinetic_before - kinetic_after,
                warnings=_energy_warnings((kinetic_before, kinetic_after), before, after, dissipated))


def _energy_warnings(kinetic: tuple[float, float], before: ContactEnergy, after: ContactEnergy,
                     dissipated: float) -> list[str]:
    """What to say when the total energy (m g d) rose by more than the budget's allowance.

    The allowance is :data:`ENERGY_TOLERANCE` x (kinetic_before + |potential_before| + |potential_after|), for the
    integration error, plus ``after.tensile``, the energy of the contacts the link rule holds in tension at the
    stop (it may count pairs that were not bonded). ``kinetic`` is (kinetic_before, kinetic_after).
    """
    allowed = ENERGY_TOLERANCE * (kinetic[0] + abs(before.total) + abs(after.total)) + after.tensile
    if dissipated >= -allowed:
        return []
    return [f"total energy rose by {-dissipated:.3g} m g d (kinetic + contact {kinetic[0]:.4g} + {before.total:.4g} "
            f"before, {kinetic[1]:.4g} + {after.total:.4g} after), more than the {allowed:.3g} m g d allowed for "
            f"integration error and {after.n_tensile} contact(s) in tension at the stop that may not be bonded: "
            f"energy_dissipated is not reliable here (the kinetic energy alone fell by {kinetic[0] - kinetic[1]:.4g})"]


#: Columns of the trajectory dump, DEM reduced units (d, m, d/sqrt(d/g), 1/sqrt(d/g)): ``type`` (1 for every
#: sphere) and ``radius`` are what OVITO and ``ase.io`` need, ``mass`` sets MDAnalysis's masses, ``omega*`` the spin.
DUMP_COLUMNS = "id type radius mass x y z vx vy vz omegax omegay omegaz"
#: ``dump_modify`` options of the trajectory dump: rows in id order, 9 significant digits (LAMMPS's default 6 would
#: blur contact overlaps of 1e-3 d in a 100 d box).
DUMP_MODIFY = "sort id format float %.9g"


def _dump(eng, trajectory, ts: TimeStep) -> int | None:
    """A text dump (:data:`DUMP_COLUMNS`) every round(t_c / dt) steps, if ``trajectory`` is a path (its folder is
    created); its period (steps), None without."""
    if trajectory is None:
        return None
    word = check_trajectory(trajectory)  # refused before anything is made
    Path(trajectory).parent.mkdir(parents=True, exist_ok=True)
    every = max(1, int(round(ts.contact_time / ts.dt)))
    eng.command(f"dump traj all custom {every} {word} {DUMP_COLUMNS}",
                f"dump_modify traj {DUMP_MODIFY}")
    return every


def _twin(eng, trajectory, every: int | None, start: Atoms, steps: int, plan: "_Plan") -> dict:
    """End the trajectory dump of a throw and write its extended-XYZ twin; the trajectory fields of
    :class:`ImpactResult` ({} without a trajectory).

    The dump (:data:`DUMP_COLUMNS`, DEM reduced units) holds a frame every ``every`` = round(t_c / dt) LAMMPS steps
    of the starting step dt (once per contact time t_c while the step stays: ``follow_contacts`` changes it) and
    one at the stop (``steps``), appended here if the stop is off that schedule. The twin (``.extxyz`` beside it,
    :func:`multiscale.dump.write_twin`) holds ``start``'s spheres by id with the dumped masses (m), velocities
    (d/sqrt(d/g)), ``radius`` (d), ``omega`` (1/sqrt(d/g)), ``type`` and ``id``, and ``info['time']``
    (sqrt(d/g)) from the steps and the history of the step in ``plan``. Spheres removed by ``drop_departed`` leave
    both files from their removal on: frames of varying size.
    """
    if trajectory is None:
        return {}
    close_dump(eng, "traj", trajectory, every, steps, DUMP_COLUMNS, DUMP_MODIFY)
    history = [(0, 0.0, plan.ts.dt), *plan.history]
    path, times = write_twin(trajectory, start, lambda s: frame_times(s, history),
                             info={"units": "dem_reduced", "units_note": DEM_NOTE})
    return dict(trajectory=str(trajectory), trajectory_extxyz=str(path), frame_times=times.tolist())


def _stop_reason(rule: SettleRule, adaptive: bool, settled: bool, max_time: float, interval: float) -> str:
    """Why a throw ended: the settle rule, ``max_time`` (sqrt(d/g)) before it, or a fixed-duration run."""
    if not adaptive:
        return f"fixed duration max_time {max_time:g} (adaptive stop off)"
    return rule.reason(interval) if settled else f"max_time {max_time:g} reached before the outcome settled"


@dataclass(frozen=True)
class _Ran:
    """What :func:`_run` did: steps, simulated time (sqrt(d/g)), whether the rule ended it, largest step used."""
    steps: int
    time: float
    settled: bool
    dt_max: float


@dataclass(frozen=True)
class _Plan:
    """How :func:`_run` integrates: the starting step, the check period and time limit (sqrt(d/g)), whether the
    settle rule may end the run, the contact fraction of a followed step (None: fixed), the departures book, the
    observer, and the changes of step (step, time sqrt(d/g), new dt), which :func:`_run` appends to ``history``."""
    ts: TimeStep
    period: float
    max_time: float
    adaptive: bool
    follow: float | None
    departures: Departures | None
    observer: Observer
    history: list = field(default_factory=list)


def _run(eng, rule: SettleRule, material: Material, radii: np.ndarray, plan: _Plan) -> _Ran:
    """Integrate in chunks of ``plan.period`` up to ``plan.max_time``, asking ``rule`` after each chunk (if
    ``adaptive``); then, as the plan says, drop departed fragments and re-choose the step for the contacts the
    state can make before the next check (:func:`follow_step`)."""
    steps, dt, skin, dt_max, binsize = 0, plan.ts.dt, plan.ts.skin, plan.ts.dt, None
    base_steps, base_time = 0, 0.0  # the time at the last change of step: t = base_time + (steps - base) dt
    book = plan.departures
    eng.command("atom_modify sort 0 0.0")
    new_step, removed, t = False, False, 0.0
    while (remaining := int(math.ceil((plan.max_time - base_time) / dt)) - (steps - base_steps)) > 0:
        present = len(radii) - (book.count if book else 0)
        binsize, rebinned = _follow_box(eng, max(1, present), 0.5 * (2.0 * radii.max() + skin), binsize)
        n = min(max(1, int(round(plan.period / dt))), remaining)
        eng.run(n, first=steps == 0 or rebinned or new_step or removed)  # a set-up after any change
        steps += n
        t = base_time + (steps - base_steps) * dt
        plan.observer(Progress("throw", steps, t, plan.max_time, "dem_reduced"))
        if not (plan.adaptive or plan.follow or book):
            continue
        state = _state(eng, book, t)
        if plan.adaptive and rule.update(state):
            plan.observer(Progress("throw", steps, t, plan.max_time, "dem_reduced", True))
            return _Ran(steps, t, True, dt_max)
        removed = book is not None and _drop(eng, rule, book, state)
        if plan.follow is not None:
            keep = ~book.gone if book else slice(None)
            part = state.select(keep)
            step = follow_step(material, part.positions, part.velocities, radii[keep], plan.period, plan.follow)
            new_step = abs(step.dt - dt) > CHANGE_THRESHOLD * dt
            if new_step:
                base_steps, base_time = steps, t
                dt, skin, dt_max = step.dt, step.skin, max(dt_max, step.dt)
                plan.history.append((steps, t, dt))
                eng.command(f"timestep {dt!r}", f"neighbor {skin!r} bin")
    plan.observer(Progress("throw", steps, t, plan.max_time, "dem_reduced", True))
    return _Ran(steps, t, False, dt_max)


def _drop(eng, rule: SettleRule, book: Departures, state: SphereState) -> bool:
    """Remove from LAMMPS the spheres of the fragments of the rule's last state (or of this one) that departed;
    whether any were (the next run then needs LAMMPS's set-up: neighbour lists of the remaining atoms)."""
    frag = rule.last.fragments if rule.last is not None else rule.classify(state).fragments
    x = state.positions
    touching = np.bincount(frag.labels, weights=rule.touching_spheres(x), minlength=frag.n_fragments) > 0
    known = np.bincount(frag.labels, weights=~book.gone, minlength=frag.n_fragments) == 0  # every sphere gone
    gone = departed(x, state.velocities, rule.radii, frag.labels, touching, rule.link, known)
    if gone.any():
        book.remove(eng, gone[frag.labels], frag.labels, state)
    return bool(gone.any())


def _step_rule(ts: TimeStep, dt: float | None, follow: bool) -> str:
    """The time-step rule of a throw, in words."""
    if dt is not None:
        return f"user dt {dt:g}"
    fraction = f"{ts.dt / ts.contact_time:.3g} t_c" if ts.governed_by == "contact time" else \
        f"{ts.dt / ts.rayleigh_time:.3g} t_R"
    if follow:
        return (f"{fraction} at the impact speed, then re-chosen at each check for the fastest closing contact "
                f"(x {CLOSING_SAFETY:g}), capped on the Rayleigh time")
    return f"{fraction} at the impact speed {ts.max_speed:g} ({ts.governed_by})"


def _follow_box(eng, n: int, default_bin: float, current: float | None) -> tuple[float, bool]:
    """Set LAMMPS's neighbour bin size so that the box holds about ``n`` bins (never below ``default_bin``, the
    LAMMPS default of half the cutoff + skin); returns (bin size, whether it changed by more than 1.5x)."""
    lo, hi = eng.box()
    target = max(default_bin, float(np.prod(np.subtract(hi, lo)) / n) ** (1.0 / 3.0))
    if current is not None and current / 1.5 < target < current * 1.5:
        return current, False
    eng.command(f"neigh_modify binsize {target!r}")
    return target, current is not None


__all__ = ["MAX_TIME_DIAMETERS", "MAX_TIME_CONTACT_TIMES", "ENERGY_TOLERANCE", "ImpactResult",
           "default_max_time", "throw", "DUMP_COLUMNS", "DUMP_MODIFY"]
