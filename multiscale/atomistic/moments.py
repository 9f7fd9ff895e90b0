"""Rolling and twisting resistance measured on the atoms: an adhesive pair held in contact (facets facing, the
contact of :func:`~multiscale.atomistic.adhesion.pull_off`) turned quasi-statically in small steps of the relative
angle theta, each relaxed by CG with both grips held. Rolling: the particles turn about x through their own centres
by +theta/2 and -theta/2 (their surfaces at the contact move together: rolling without slip, Dominik & Tielens,
Phil. Mag. A 72 (1995) 783); twisting: the upper particle turns by theta about the line of centres z. The moment is
the slope of the relaxed energy, M = dE/dtheta (virtual work on the held grips), and the critical moment its peak
before the contact gives way. :func:`measure_moments` adds the pull-off force of the same contact, over seeds, as
an ``atomistic.moments`` record. LJ units: epsilon (a moment: epsilon sigma / sigma), degrees for the angles.
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import ParameterError, check_int, check_real
from ..lammps import Engine
from ..provenance import Store, quantity
from ..statistics.spread import mean_sem
from .adhesion import DEFAULT_CONTACT_STEPS, GRIP_LAYERS, contact_pair, pull_off, relax, setup_grips
from .build import MAX_RADIUS, MIN_RADIUS
from .pair_engine import start_pair
from .potential import DEFAULT_CUTOFF_CROSS, adhesive_cross
from .protocol import DEFAULT_TEMPERATURE

#: Turn per relaxation (degrees) and the largest turn (degrees).
TURN_STEP, MAX_TURN = 0.5, 40.0
#: Per mode, how each body turns by a relative step theta: (group, axis, share of theta) (the collision axis is z).
TURNS = {"rolling": (("p1", (1, 0, 0), 0.5), ("p2", (1, 0, 0), -0.5)), "twisting": (("p2", (0, 0, 1), 1.0),)}


def _turn(eng: Engine, centres: dict, turns: tuple, step: float, max_turn: float) -> dict:
    """Turn the bodies as ``turns`` says about their centres (``centres``: group -> sigma) by a relative ``step``
    degrees at a time, relaxing after each, until ``max_turn`` or the moment has fallen below half its peak; the
    curve (degrees, epsilon, epsilon)."""
    angle, energy = [0.0], [eng.thermo("pe")]
    while angle[-1] < max_turn - 1e-12:
        for group, a, share in turns:
            c = centres[group]
            eng.command(f"displace_atoms {group} rotate {c[0]:.17g} {c[1]:.17g} {c[2]:.17g} {a[0]:g} {a[1]:g} "
                        f"{a[2]:g} {share * step:.17g} units box")
        energy.append(relax(eng)[0])
        angle.append(angle[-1] + step)
        moment = np.diff(energy) / math.radians(step)
        if len(moment) > 2 and moment[-1] < 0.5 * moment.max():
            break
    moment = np.diff(energy) / math.radians(step)
    return {"angle": np.array(angle), "energy": np.array(energy),
            "moment": np.concatenate([[0.0], moment])}  # the moment over each step, at its end


def contact_moments(radius: float, epsilon_cross: float, cutoff_cross: float = DEFAULT_CUTOFF_CROSS, seed: int = 1,
                    temperature: float = DEFAULT_TEMPERATURE, contact_steps: int = 2000, step: float = TURN_STEP,
                    max_turn: float = MAX_TURN, modes=("rolling", "twisting")) -> dict:
    """Critical rolling and twisting moments of two adhesive particles held in contact (module docstring).

    Parameters
    ----------
    radius : float
        Particle radius, in [2, 60]; sigma.
    epsilon_cross, cutoff_cross : float
        The cross interaction: epsilon, in (0, 100]; sigma, in (2^(1/6), 10].
    seed, temperature, contact_steps : int, float, int
        The contact state, as for :func:`~multiscale.atomistic.adhesion.pull_off` (epsilon/kB, steps of 0.005 tau).
    step : float
        Turn per relaxation, in [0.05, 5] degrees.
    max_turn : float
        Largest turn, in [step, 90] degrees.
    modes : sequence of str
        Which of "rolling" and "twisting" (module docstring) to measure: only what the scene needs.

    Returns
    -------
    dict
        Per mode: ``critical_moment`` (the peak of dE/dtheta, epsilon), ``at_angle`` (degrees), ``peaked``
        (whether the moment fell after its peak within ``max_turn``: else the peak is a lower bound),
        ``stiffness`` (dM/dtheta over the first steps, epsilon per radian), ``curve`` (angle degrees, energy and
        moment epsilon); and ``radius``, ``epsilon_cross``, ``cutoff_cross``, ``seed``, ``units`` ("lj").
    """
    step = check_real("step", step, 0.05, 5.0)
    max_turn = check_real("max_turn", max_turn, step, 90.0)
    check_int("contact_steps", contact_steps, 0, 1_000_000)
    modes = list(modes)
    for m in modes:
        if m not in TURNS:
            raise ParameterError("modes", m, f"some of {', '.join(TURNS)}")
    pair = contact_pair(radius, epsilon_cross, cutoff_cross, seed, temperature, contact_steps)
    a, z, part = pair.info["lattice_constant_sigma"], pair.positions[:, 2], pair.arrays["particle"]
    centres = {f"p{k + 1}": pair.positions[part == k].mean(axis=0) for k in (0, 1)}
    out = {"radius": float(radius), "epsilon_cross": float(epsilon_cross), "cutoff_cross": float(cutoff_cross),
           "seed": seed, "temperature": temperature, "contact_steps": contact_steps, "step": step, "units": "lj"}
    for mode in modes:
        _, eng = start_pair(pair, None, f"{mode} moment")
        try:
            setup_grips(eng, z.min() + (GRIP_LAYERS - 0.5) * 0.5 * a, z.max() - (GRIP_LAYERS - 0.5) * 0.5 * a)
            curve = _turn(eng, centres, TURNS[mode], step, max_turn)
        finally:
            eng.close()
        k = int(np.argmax(curve["moment"]))
        out[mode] = {"critical_moment": float(curve["moment"][k]), "at_angle": float(curve["angle"][k]),
                     "stiffness": float((curve["moment"][2] - curve["moment"][1]) / math.radians(step)),
                     "peaked": bool(k < len(curve["moment"]) - 1),
                     "curve": {n: v.tolist() for n, v in curve.items()}}
    return out


def moments_outputs(per_seed: list[dict], modes) -> dict:
    """The outputs of an ``atomistic.moments`` record from its ``per_seed`` rows (each: ``seed``,
    ``pull_off_force`` epsilon/sigma and per mode ``critical_moment`` epsilon, ``stiffness`` epsilon/rad,
    ``at_angle`` degrees, ``peaked``): means with standard errors over seeds, and the rows."""
    f, f_sem = mean_sem([r["pull_off_force"] for r in per_seed])
    out = {"pull_off_force": quantity(f, "epsilon/sigma", f_sem), "per_seed": per_seed}
    for mode in modes:
        rows = [r[mode] for r in per_seed]
        m, s = mean_sem([r["critical_moment"] for r in rows])
        k, ks = mean_sem([r["stiffness"] for r in rows])
        out[mode] = {"critical_moment": quantity(m, "epsilon", s), "stiffness": quantity(k, "epsilon/rad", ks),
                     "peaked": all(r["peaked"] for r in rows)}
    return out


def measure_moments(radius: float, epsilon_cross: float, cutoff_cross: float = DEFAULT_CUTOFF_CROSS, seeds=(1,),
                    modes=("rolling", "twisting"), temperature: float = DEFAULT_TEMPERATURE,
                    contact_steps: int = DEFAULT_CONTACT_STEPS, step: float = TURN_STEP, max_turn: float = MAX_TURN,
                    store: Store | None = None) -> dict:
    """The critical moments (:func:`contact_moments`) and the pull-off force
    (:func:`~multiscale.atomistic.adhesion.pull_off`) of the same contact, per seed and over seeds.

    Parameters are those of :func:`contact_moments` (sigma, epsilon, epsilon/kB, degrees), with ``seeds`` a list of
    thermal seeds (1 to 100 of them). With ``store`` the result is its ``atomistic.moments`` record (one made from
    the same inputs by the same code is reused, nothing run).

    Returns
    -------
    dict
        ``inputs`` and ``outputs`` (:func:`moments_outputs`; LJ units), and ``id`` where written to ``store``.
    """
    radius = check_real("radius", radius, MIN_RADIUS, MAX_RADIUS)
    cross = adhesive_cross(epsilon_cross, cutoff_cross)
    temperature = check_real("temperature", temperature, 0.0, 2.0)
    contact_steps = check_int("contact_steps", contact_steps, 0, 1_000_000)
    step = check_real("step", step, 0.05, 5.0)
    max_turn = check_real("max_turn", max_turn, step, 90.0)
    seeds = [check_int(f"seeds[{k}]", s, 1, 900_000_000) for k, s in enumerate(seeds)]
    if not 1 <= len(seeds) <= 100 or len(set(seeds)) != len(seeds):
        raise ParameterError("seeds", seeds, "1 to 100 different seeds")
    modes = [m for m in TURNS if m in set(modes)] if set(modes) <= set(TURNS) and modes else None
    if modes is None:
        raise ParameterError("modes", modes, f"some of {', '.join(TURNS)}")
    inputs = {"radius": radius, **cross, "seeds": seeds, "modes": modes, "temperature": temperature,
              "contact_steps": contact_steps, "step": step, "max_turn": max_turn, "units": "lj"}
    old = None if store is None else store.lookup("atomistic.moments", inputs)
    if old is not None:
        return old
    per_seed, eps, cut = [], cross["epsilon_cross"], cross["cutoff_cross"]
    for seed in seeds:
        res = contact_moments(radius, eps, cut, seed, temperature, contact_steps, step, max_turn, modes)
        f_c = pull_off(radius, eps, cut, seed, temperature, contact_steps)["pull_off_force"]
        per_seed.append({"seed": seed, "pull_off_force": f_c} | {
            m: {k: res[m][k] for k in ("critical_moment", "at_angle", "stiffness", "peaked")} for m in modes})
    outputs = moments_outputs(per_seed, modes)
    return {"inputs": inputs, "outputs": outputs} if store is None else store.write("atomistic.moments", inputs,
                                                                                      outputs)


__all__ = ["TURN_STEP", "MAX_TURN", "TURNS", "contact_moments", "measure_moments", "moments_outputs"]
