"""How fast this machine runs LAMMPS now, against the day the cost rates were measured (dimensionless).

The estimates of ``collide --dry-run`` and ``pipeline --check`` come from rates measured on one day of the project's
2-core VM; the same VM ran raw LAMMPS 2.4x slower on another (docs/pipeline.md), and a loaded machine is slower
still. :func:`machine_speed` times a fixed LAMMPS probe (a periodic LJ fcc block, ~1 M atom-steps, under a second)
and divides by the probe's rate on the reference day: every estimate is scaled by it. The environment variable
``MULTISCALE_MACHINE_SPEED`` (a number in [0.01, 100]) replaces the probe (the tests pin it to 1).
"""
from __future__ import annotations

import functools
import os
import time

from .errors import ParameterError
from .lammps import lammps_errors, new_instance

#: The probe: an fcc LJ block at reduced density 0.8442 (4 x PROBE_CELLS^3 atoms, periodic), lj/cut 2.5, NVE at
#: T = 1.44, PROBE_STEPS steps per repeat, the fastest of PROBE_REPEATS (timing noise only ever adds time).
PROBE_CELLS, PROBE_STEPS, PROBE_REPEATS = 8, 200, 4
#: Atom-steps per second of the probe on one core when the collision protocol runs at its reference-day rate at
#: R = 6.5 (3.35 M, multiscale.atomistic.cost.RATE_VALUES): 0.58 x that (probe / protocol 0.69, 0.49, 0.59, 0.58,
#: 0.56 over five probes each followed by an R = 6.5, 4,000-NVT-step collision, 2026-12-25, idle; the VM's speed
#: moves by ~15 % within seconds, so an estimate scaled by the probe is good to ~20 %).
PROBE_REFERENCE_RATE = 0.58 * 3.35e6
#: The environment variable that replaces the probe, and its range.
SPEED_VARIABLE, SPEED_RANGE = "MULTISCALE_MACHINE_SPEED", (0.01, 100.0)

_PROBE = ("units lj", "atom_style atomic", "lattice fcc 0.8442", f"region box block 0 {PROBE_CELLS} 0 {PROBE_CELLS} "
          f"0 {PROBE_CELLS}", "create_box 1 box", "create_atoms 1 box", "mass 1 1.0",
          "velocity all create 1.44 87287 loop geom", "pair_style lj/cut 2.5", "pair_coeff 1 1 1.0 1.0 2.5",
          "neighbor 0.3 bin", "neigh_modify delay 0 every 1 check yes", "fix integrate all nve", "run 0")


def probe_rate() -> float:
    """Atom-steps per second of the probe on this process's core now (the fastest of :data:`PROBE_REPEATS`)."""
    with lammps_errors("the machine-speed probe"):
        lmp = new_instance()
        try:
            lmp.commands_list(list(_PROBE))
            atoms = lmp.get_natoms()
            best = float("inf")
            for _ in range(PROBE_REPEATS):
                t0 = time.perf_counter()
                lmp.command(f"run {PROBE_STEPS} pre no post no")
                best = min(best, time.perf_counter() - t0)
        finally:
            lmp.close()
    return atoms * PROBE_STEPS / best


@functools.lru_cache(maxsize=1)
def machine_speed() -> float:
    """This machine's LAMMPS speed now over the reference day's (1 = as fast; 0.5 = runs take twice as long), from
    ``MULTISCALE_MACHINE_SPEED`` if set and not empty, else from :func:`probe_rate` (measured once per process).

    Raises
    ------
    ParameterError
        If ``MULTISCALE_MACHINE_SPEED`` is set but not a number in [0.01, 100].
    """
    text = os.environ.get(SPEED_VARIABLE, "").strip()
    if not text:  # unset or empty: measure
        return probe_rate() / PROBE_REFERENCE_RATE
    lo, hi = SPEED_RANGE
    allowed = f"a number in [{lo:g}, {hi:g}] (this machine's speed over the reference day's; unset it to measure)"
    try:
        value = float(text)
    except ValueError:
        raise ParameterError(SPEED_VARIABLE, text, allowed) from None
    if not lo <= value <= hi:  # NaN fails too
        raise ParameterError(SPEED_VARIABLE, text, allowed)
    return value


__all__ = ["PROBE_CELLS", "PROBE_STEPS", "PROBE_REPEATS", "PROBE_REFERENCE_RATE", "SPEED_VARIABLE", "SPEED_RANGE",
           "probe_rate", "machine_speed"]
