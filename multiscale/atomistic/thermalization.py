"""Thermalisation of the pair: Nose-Hoover NVT inside LAMMPS with each particle's momentum and angular momentum held
at zero, so that the facets still face each other when the collision starts (the seed report's protocol, section
2.4). LJ reduced units in and out (epsilon/kB, tau)."""
from __future__ import annotations

from pathlib import Path

from ase import Atoms

from ..errors import check_real
from ..lammps import Engine
from ..progress import DEFAULT_OBSERVE_EVERY, Observer, Progress
from ..units import lj_to_metal
from .pair_engine import check_pair, finish, start_pair
from .protocol import (DEFAULT_DT, DEFAULT_TEMPERATURE, DEFAULT_THERMOSTAT_STEPS, HOLD, HOLD_EVERY, TDAMP_STEPS,
                       checked_protocol)
from .registry import registry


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
    check_pair(pair)
    temperature, steps, dt, seed = checked_protocol(temperature, 0 if steps is None else steps, dt, seed)
    tdamp = TDAMP_STEPS * dt if tdamp is None else check_real("tdamp", tdamp, dt, 1e4)
    observer = Observer(observer, observe_every)
    atoms, eng = start_pair(pair, log_file, "thermalization")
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
        out = finish(atoms, eng)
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


__all__ = ["thermalize"]
