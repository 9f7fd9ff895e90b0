"""A DEM time step that follows the fastest approaching contact of the current state instead of the impact speed
(DEM reduced units: d = 1, m = 1, time sqrt(d/g); the wall is the plane z = 0).

The Hertz contact time grows as t_c ~ v^(-1/5) (Johnson 1985, eq. 11.24), so once an impact is over and the contacts
close more slowly than v0 the step can grow, up to the Rayleigh cap of :func:`.timestep.choose_timestep`
(:func:`.timestep.rayleigh_cap`). What the step must resolve is any contact that is closing now or can start before
the next check: sphere pairs and sphere-wall contacts whose gap the current normal closing speed bridges within the
check interval, moving ballistically. The speed is multiplied by :data:`CLOSING_SAFETY` (contacts also speed up
between checks, e.g. as stored elastic energy is released). Measured against the fixed step in
``workflows/benchmarks/time_to_answer.py``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from ..contact import hertz_contact_time, rayleigh_time
from ..errors import check_real
from .material import Material
from .timestep import CONTACT_FRACTION, MIN_SKIN, REBUILD_STEPS, rayleigh_cap

#: The closing speed the step is chosen for is this multiple of the fastest one measured.
CLOSING_SAFETY = 2.0
#: The step is re-set only when the new one differs from the current one by more than this fraction (each change
#: costs LAMMPS a run set-up).
CHANGE_THRESHOLD = 0.1


def closing_speed(x: np.ndarray, v: np.ndarray, radii: np.ndarray, horizon: float) -> float:
    """Fastest normal closing speed of a contact that is closing now or can form within ``horizon``.

    Parameters
    ----------
    x, v : ndarray, shape (N, 3)
        Sphere positions (d) and velocities (d/sqrt(d/g)).
    radii : ndarray, shape (N,)
        Radii, d.
    horizon : float
        Look-ahead time, sqrt(d/g) (>= 0).

    Returns
    -------
    float
        max over sphere pairs and sphere-wall pairs of the closing speed c = -(v_j - v_i).n (towards the wall: -v_z)
        among those with c > 0 and gap <= c x ``horizon`` (touching or overlapping pairs have gap <= 0), in
        d/sqrt(d/g); 0 when nothing is closing.
    """
    horizon = check_real("horizon", horizon, 0.0, None)
    towards_wall = -v[:, 2]
    wall = towards_wall[(towards_wall > 0) & (x[:, 2] - radii <= towards_wall * horizon)]
    best = float(wall.max()) if wall.size else 0.0
    if len(x) < 2:
        return best
    reach = 2.0 * float(radii.max()) + 2.0 * float(np.linalg.norm(v, axis=1).max()) * horizon
    pairs = cKDTree(x).query_pairs(reach, output_type="ndarray")
    if not pairs.size:
        return best
    i, j = pairs[:, 0], pairs[:, 1]
    r = x[j] - x[i]
    dist = np.linalg.norm(r, axis=1)
    closing = -np.einsum("ij,ij->i", v[j] - v[i], r) / np.where(dist > 0, dist, 1.0)
    near = (closing > 0) & (dist - radii[i] - radii[j] <= closing * horizon)
    return max(best, float(closing[near].max())) if near.any() else best


@dataclass(frozen=True)
class FollowedStep:
    """A step chosen for the current state.

    Attributes
    ----------
    dt : float
        Time step, sqrt(d/g).
    skin : float
        Neighbour skin for it, d.
    speed : float
        The closing speed it is chosen for (:data:`CLOSING_SAFETY` x the fastest measured), d/sqrt(d/g).
    """
    dt: float
    skin: float
    speed: float


def follow_step(material: Material, x: np.ndarray, v: np.ndarray, radii: np.ndarray, horizon: float,
                contact_fraction: float = CONTACT_FRACTION) -> FollowedStep:
    """The step for the contacts the state can make before the next check.

    dt = min(``contact_fraction`` x t_c(c), rayleigh_cap(``contact_fraction``) x t_R), c = :data:`CLOSING_SAFETY` x
    :func:`closing_speed` (the sphere-sphere and the sphere-wall contact, whichever is shorter; t_c at c = 0 is
    infinite, so a state at rest gets the Rayleigh cap); the skin is max(MIN_SKIN, 2 REBUILD_STEPS v_max dt) with
    v_max the fastest sphere (the rule of :func:`.timestep.choose_timestep`).

    Parameters
    ----------
    material : Material
        The spheres (DEM reduced units).
    x, v, radii, horizon
        As :func:`closing_speed` (d, d/sqrt(d/g), d, sqrt(d/g)).
    contact_fraction : float
        Steps per contact time, as a fraction (default 1/50).

    Returns
    -------
    FollowedStep
    """
    c = CLOSING_SAFETY * closing_speed(x, v, radii, horizon)
    contacts = (material.pair_contact(), material.wall_contact())
    dt = min(rayleigh_cap(contact_fraction) * rayleigh_time(k) for k in contacts)
    if c > 0:
        dt = min(dt, min(contact_fraction * hertz_contact_time(k, c) for k in contacts))
    v_max = float(np.linalg.norm(v, axis=1).max()) if len(v) else 0.0
    return FollowedStep(dt, max(MIN_SKIN, 2.0 * REBUILD_STEPS * v_max * dt), c)


__all__ = ["CLOSING_SAFETY", "CHANGE_THRESHOLD", "closing_speed", "FollowedStep", "follow_step"]
