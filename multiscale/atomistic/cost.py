"""What one collision will cost, before it runs (LJ units in: radius sigma, speed sigma/tau, dt tau; seconds and
MiB out): atoms from the builder, steps from the protocol, wall time from a measured rate of atom-steps per
core-second scaled by this machine's speed now (:func:`multiscale.machine.machine_speed`, a LAMMPS probe), memory
from a measured per-atom footprint. Estimates, checked against measured runs in docs/atomistic.md.
"""
from __future__ import annotations

import functools

import numpy as np

from ..errors import check_int, check_real
from ..machine import machine_speed
from .build import DEFAULT_GAP, MAX_RADIUS, MIN_RADIUS, WCA_CUTOFF, colliding_pair
from .protocol import (DEFAULT_DT, DEFAULT_TEMPERATURE, DEFAULT_THERMOSTAT_STEPS, MAX_DT, MAX_THERMOSTAT_STEPS,
                       MAX_VELOCITY, STICK_WINDOW_MIN, STICK_WINDOW_RADII, drift_gap)
from .ranks import checked_ranks

#: LJ atom-steps per core-second of the collision protocol on this 2-core x86_64 VM on its reference day (LAMMPS
#: 22Jul2025, one rank), counted with the steps the runs took, by radius (sigma; held outside): 3.27 M at R = 6.5
#: (2,000 NVT) and 3.44 M (10,000 NVT), 2.91 M at R = 8, 2.79 M at R = 10 and 2.76 M at R = 11.4 (`multiscale
#: collide --json`, v = 0.2-0.5, seed 3, 2026-12-25): a larger particle has fewer surface atoms, more neighbours.
RATE_RADII, RATE_VALUES = (6.5, 8.0, 10.0, 11.4), (3.35e6, 2.91e6, 2.79e6, 2.76e6)
#: The NVE stage of a bounce: approach over the gap, then BOUNCE_WINDOW_BASE + BOUNCE_WINDOW_RADII R tau of contact,
#: recoil and the stop rule's checks (measured, v = 0.5 unless said, seed 3: 6 tau at R = 3, 7 at R = 4.5, 11-12 at
#: R = 6.5, 14 at R = 8 and v = 0.2, 12 at R = 10, 16 at R = 11.4); a pair that sticks runs to the stick window
#: instead (``nve_steps_max``).
BOUNCE_WINDOW_BASE, BOUNCE_WINDOW_RADII = 2.0, 1.1
#: Resident memory of a collision process: a fixed part (Python, ASE, the LAMMPS library), MiB, and a part per atom,
#: KiB (the maximum RSS of `multiscale collide` at v = 1: 137.5 MiB for 2,506 atoms, 154.8 MiB for 13,398).
BASE_MEMORY_MIB, MEMORY_PER_ATOM_KIB = 133.5, 1.62
#: Parallel efficiency of one collision on 2 MPI ranks (LAMMPS speed-up / ranks) and the launch cost of
#: ``mpiexec`` with the Python start-up of every rank, s: speed-ups 1.26, 1.42, 1.73, 1.67 at R = 6.5, 8, 10, 11.4
#: with the start-up (the same runs as the rate), ``mpiexec -n 2 python -c 'import
#: multiscale.atomistic.collision'`` 0.84-0.98 s.
PARALLEL_EFFICIENCY, MPI_LAUNCH_SECONDS = 0.85, 0.9


def atom_steps_per_second(radius: float) -> float:
    """LJ atom-steps per core-second of the collision protocol at ``radius`` (sigma) on this machine now: the
    reference day's rate (:data:`RATE_VALUES`, interpolated, held outside) x
    :func:`~multiscale.machine.machine_speed`."""
    return float(np.interp(radius, RATE_RADII, RATE_VALUES)) * machine_speed()


@functools.lru_cache(maxsize=64)
def pair_atoms(radius: float) -> int:
    """Atoms of the colliding pair of particles of ``radius`` (sigma), built once per radius and process: a plan
    of many speeds at R = 60 built 11 pairs of 1.8 million atoms (80 s) to count them."""
    return len(colliding_pair(radius))


def estimate_collision(radius: float, velocity: float, thermostat_steps: int = DEFAULT_THERMOSTAT_STEPS,
                       dt: float = DEFAULT_DT, ranks: int = 1) -> dict:
    """The size and estimated cost of :func:`~multiscale.atomistic.collision.run_collision` with these inputs.

    Parameters
    ----------
    radius : float
        Particle radius, in [MIN_RADIUS, MAX_RADIUS], sigma.
    velocity : float
        Relative collision speed, in (0, MAX_VELOCITY], sigma/tau.
    thermostat_steps : int, optional
        Nose-Hoover steps, in [0, MAX_THERMOSTAT_STEPS].
    dt : float, optional
        Time step, in (0, MAX_DT], tau.
    ranks : int, optional
        MPI ranks of the run, in [1, cores of this machine].

    Returns
    -------
    dict
        ``n_atoms``, ``n_per_particle`` (counts), ``ranks``, ``thermostat_steps``, ``nve_steps`` (the NVE length
        of a bounce: approach over the thermal registry's gap plus the bounce window, at most ``nve_steps_max``,
        steps), ``nve_steps_max``
        (to the end of the stick window, steps), ``estimated_seconds`` (wall, s, a bounce, at this machine's
        speed now: :func:`~multiscale.machine.machine_speed`),
        ``memory_mib`` (resident, all ranks together, MiB) and ``rule`` (how, in words).
    """
    radius = check_real("radius", radius, MIN_RADIUS, MAX_RADIUS)
    velocity = check_real("velocity", velocity, 0.0, MAX_VELOCITY, lo_open=True)
    steps = check_int("thermostat_steps", thermostat_steps, 0, MAX_THERMOSTAT_STEPS)
    dt = check_real("dt", dt, 0.0, MAX_DT, lo_open=True)
    ranks = checked_ranks(ranks)
    n = pair_atoms(radius)
    approach = (DEFAULT_GAP - WCA_CUTOFF + drift_gap(n // 2, DEFAULT_TEMPERATURE, steps, dt)) / velocity
    nve_max = int(round((approach + max(STICK_WINDOW_MIN, STICK_WINDOW_RADII * radius)) / dt))
    nve_steps = min(nve_max, int(round((approach + BOUNCE_WINDOW_BASE + BOUNCE_WINDOW_RADII * radius) / dt)))
    rate = atom_steps_per_second(radius)
    serial = n * (steps + nve_steps) / rate
    seconds = serial if ranks == 1 else serial / (ranks * PARALLEL_EFFICIENCY) + MPI_LAUNCH_SECONDS
    rule = f"{rate:.3g} atom-steps per core-second (this machine's speed now {machine_speed():.2f}); NVE ~ " \
           f"approach + bounce window (a stick: {nve_max} steps); memory {BASE_MEMORY_MIB:g} MiB per rank + " \
           f"{MEMORY_PER_ATOM_KIB:g} KiB per atom"
    if ranks > 1:
        rule += f"; {ranks} ranks at efficiency {PARALLEL_EFFICIENCY:g} + {MPI_LAUNCH_SECONDS:g} s launch"
    return {"n_atoms": n, "n_per_particle": n // 2, "ranks": ranks, "thermostat_steps": steps,
            "nve_steps": nve_steps, "nve_steps_max": nve_max, "estimated_seconds": seconds,
            "memory_mib": BASE_MEMORY_MIB * ranks + MEMORY_PER_ATOM_KIB * n / 1024.0, "rule": rule}


__all__ = ["pair_atoms", "RATE_RADII", "RATE_VALUES", "atom_steps_per_second",
           "BOUNCE_WINDOW_BASE", "BOUNCE_WINDOW_RADII", "BASE_MEMORY_MIB", "MEMORY_PER_ATOM_KIB",
           "PARALLEL_EFFICIENCY", "MPI_LAUNCH_SECONDS", "estimate_collision"]
