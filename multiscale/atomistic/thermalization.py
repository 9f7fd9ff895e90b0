"""Thermalisation of the pair: Nose-Hoover NVT inside LAMMPS. By default ("thermal") each particle keeps the thermal
translation and rotation the thermostat gives it (only the pair's total momentum is zero), so the seeds sample the
misorientation; "held" holds each particle's momentum and angular momentum at zero, so the facets still face each other
when the collision starts (the seed report's protocol, section 2.4). LJ reduced units in and out (epsilon/kB, tau)."""
from __future__ import annotations

from pathlib import Path

from ase import Atoms


from ..errors import ParameterError, check_real
from ..lammps import Engine
from ..progress import DEFAULT_OBSERVE_EVERY, Observer, Progress
from ..units import lj_to_metal
from .build import DEFAULT_GAP, WCA_CUTOFF, colliding_pair
from .pair_engine import check_pair, finish, start_pair
from .potential import adhesive_cross
from .protocol import (DEFAULT_DT, DEFAULT_REGISTRY, DEFAULT_TEMPERATURE, DEFAULT_THERMOSTAT_STEPS, HOLD, HOLD_EVERY,
                       NO_HOLD, TDAMP_STEPS, checked_protocol, checked_registry, drift_gap)
from .registry import registry as pair_registry


def thermal_pair(radius: float, temperature: float = DEFAULT_TEMPERATURE, steps: int = DEFAULT_THERMOSTAT_STEPS,
                 dt: float = DEFAULT_DT, registry: str = DEFAULT_REGISTRY, cross: dict | None = None) -> Atoms:
    """The pair :func:`thermalize` starts from: ``colliding_pair(radius)``, its gap widened for a thermal registry
    and, with an attractive cross interaction, to lie outside its cutoff.

    Parameters
    ----------
    radius : float
        Particle radius, in [2, 60]; sigma.
    temperature, steps, dt : float, int, float
        The thermostat (epsilon/kB, steps, tau), checked as by :func:`thermalize`.
    registry : str
        "thermal" or "held" (:data:`~multiscale.atomistic.protocol.REGISTRIES`).
    cross : dict, optional
        ``{"epsilon_cross", "cutoff_cross"}`` (epsilon, sigma; checked by
        :func:`~multiscale.atomistic.potential.adhesive_cross`): the particles then meet through that LJ
        instead of WCA, the pair's ``info`` carries it (the calculator reads it there) and the facets start
        :data:`~multiscale.atomistic.build.DEFAULT_GAP` - 2^(1/6) = 0.25 sigma outside its cutoff.

    Returns
    -------
    ase.Atoms
        As :func:`~multiscale.atomistic.build.colliding_pair`; with "thermal", a thermostat and T > 0 the gap is
        that start gap plus :data:`WANDER_SIGMAS` x sqrt(2 kT / M) x steps x dt (sigma; M = atoms per particle x m), so
        that the particles' ballistic thermal drift does not close it before the collision.

    Raises
    ------
    multiscale.errors.ParameterError
        A value out of range, or a thermostat so long and hot that the widened gap would exceed 50 sigma.
    """
    registry = checked_registry(registry)
    temperature, steps, dt, _ = checked_protocol(temperature, 0 if steps is None else steps, dt, 1)
    cross = None if cross is None else adhesive_cross(cross.get("epsilon_cross"), cross.get("cutoff_cross"))
    gap = DEFAULT_GAP if cross is None else max(DEFAULT_GAP, cross["cutoff_cross"] + DEFAULT_GAP - WCA_CUTOFF)
    pair = colliding_pair(radius, gap=gap)
    if registry == "thermal" and temperature > 0 and steps > 0:
        gap += drift_gap(pair.info["n_per_particle"], temperature, steps, dt)
        if gap > 50.0:
            raise ParameterError("thermostat_steps", steps, f"short enough that the particles' thermal drift fits a "
                                                            f"gap of 50 sigma (it needs {gap:.1f}); or registry='held'")
        pair = colliding_pair(radius, gap=gap)
    if cross is not None:
        pair.info.update(cross)
    return pair


def thermalize(pair: Atoms, temperature: float = DEFAULT_TEMPERATURE, steps: int = DEFAULT_THERMOSTAT_STEPS,
               seed: int = 1, dt: float = DEFAULT_DT, tdamp: float | None = None,
               log_file: str | Path | None = None, observer=None, observe_every: int = DEFAULT_OBSERVE_EVERY,
               registry: str = DEFAULT_REGISTRY) -> Atoms:
    """Nose-Hoover NVT of the pair at ``temperature`` for ``steps`` steps of ``dt``.

    Velocities are drawn inside LAMMPS (``velocity create``, Gaussian, ``loop geom``, seed ``seed``), then ``fix
    nvt`` (a Nose-Hoover chain of 3 thermostats) runs. "thermal" (default): ``mom yes rot no``, the pair's total
    momentum zero and nothing held (:data:`NO_HOLD`; build the pair with :func:`thermal_pair` so its drift does not
    close the gap). "held": ``mom yes rot yes``, each particle's drift and spin removed and then held at zero
    (:data:`HOLD`), so the facets stay facing. With ``temperature`` = 0 no velocities are drawn and nothing runs;
    with ``steps`` = 0 the velocities are drawn but no thermostat runs.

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
    registry : str, optional
        "thermal" or "held" (:data:`~multiscale.atomistic.protocol.REGISTRIES`).

    Returns
    -------
    ase.Atoms
        A copy with positions (sigma) and velocities (sigma/tau) from LAMMPS, its potential energy (epsilon) and
        forces (epsilon/sigma) in a ``SinglePointCalculator`` (``get_potential_energy()``, ``get_forces()``), and
        ``info['thermalization']``: ``temperature`` (epsilon/kB), ``steps``, ``seed``, ``dt`` (tau), ``tdamp`` (tau),
        ``thermostat``, ``hold`` and ``registry`` ("thermal" or "held"); and ``info['registry']``: ``mode`` (the
        same word) and the pair's offset, gap change and tilt against the pair as built
        (:func:`~multiscale.atomistic.registry.registry`: sigma, degrees).

    Raises
    ------
    multiscale.errors.ParameterError
        ``pair`` is not a pair from ``colliding_pair``, or a value is out of range (before LAMMPS starts).
    multiscale.errors.LammpsError
        LAMMPS failed during the thermalisation.
    """
    check_pair(pair)
    temperature, steps, dt, seed = checked_protocol(temperature, 0 if steps is None else steps, dt, seed)
    held = checked_registry(registry) == "held"
    tdamp = TDAMP_STEPS * dt if tdamp is None else check_real("tdamp", tdamp, dt, 1e4)
    observer = Observer(observer, observe_every)
    atoms, eng = start_pair(pair, log_file, "thermalization")
    try:
        _thermostat(eng, temperature, steps, seed, dt, tdamp, held, observer)
        out = finish(atoms, eng)
    finally:
        atoms.calc.clean()
    out.info["thermalization"] = dict(temperature=temperature, steps=steps, seed=seed, dt=dt, tdamp=tdamp,
                                      thermostat="Nose-Hoover chain (LAMMPS fix nvt, 3 thermostats)",
                                      hold=HOLD if held else NO_HOLD, registry="held" if held else "thermal")
    out.info["registry"] = {"mode": "held" if held else "thermal", **pair_registry(pair, out)}
    return out


def _thermostat(eng: Engine, temperature: float, steps: int, seed: int, dt: float, tdamp: float, held: bool,
                observer: Observer) -> None:
    """Velocities drawn (``mom yes``; ``rot yes`` and each particle's drift and spin removed when ``held``), then
    ``fix nvt`` for ``steps`` steps (with per-particle ``fix momentum`` holds when ``held``). LJ units in."""
    t_metal = lj_to_metal(temperature, "temperature")
    eng.command(f"timestep {lj_to_metal(dt, 'time'):.17g}")
    if temperature > 0:
        eng.command(f"velocity all create {t_metal:.17g} {seed} dist gaussian mom yes "
                    f"rot {'yes' if held else 'no'} loop geom")
        if held:
            eng.command(*(f"velocity {g} zero {m}" for g in ("p1", "p2") for m in ("linear", "angular")))
    if steps > 0 and temperature > 0:
        eng.command(f"fix thermostat all nvt temp {t_metal:.17g} {t_metal:.17g} {lj_to_metal(tdamp, 'time'):.17g}")
        if held:
            eng.command(f"fix hold1 p1 momentum {HOLD_EVERY} linear 1 1 1 angular",
                        f"fix hold2 p2 momentum {HOLD_EVERY} linear 1 1 1 angular")
        _run_observed(eng, steps, dt, observer)
        eng.command(*(("unfix hold2", "unfix hold1") if held else ()), "unfix thermostat")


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


__all__ = ["thermal_pair", "thermalize"]
