"""Time step and neighbour skin for DEM runs, from the contact time and the Rayleigh time (DEM reduced units).

LAMMPS has no time-step check for granular contacts. The step must resolve the shortest Hertz contact, which is that
of the fastest impact (t_c ~ v^(-1/5)), and the Rayleigh-wave time of a sphere (Li, Xu & Thornton 2005). Defaults:
dt = min(t_c(v_max) / 50, 0.2 t_R); steps beyond min(t_c(v_max) / 10, 0.5 t_R) are refused. Fifty steps per contact
keep the elastic Hertz rebound exact to ~1e-4 in e (tested at v = 100); ten is where velocity Verlet on the stiff
Hertz spring still gives a result but no longer a quantitative one.
"""
from __future__ import annotations

from dataclasses import dataclass

from ..contact import Contact, hertz_contact_time, hertz_max_overlap, rayleigh_time
from ..errors import ParameterError, check_real

CONTACT_FRACTION, RAYLEIGH_FRACTION = 1.0 / 50.0, 0.2
CONTACT_LIMIT, RAYLEIGH_LIMIT = 1.0 / 10.0, 0.5
#: Neighbour lists are rebuilt at most this often by the fastest particle: skin = 2 x REBUILD_STEPS x v_max dt.
REBUILD_STEPS = 10
#: Largest Hertz impact overlap accepted, as a fraction of the sphere radius: beyond it small-strain contact theory
#: is meaningless and, on a LAMMPS flat wall, a sphere whose centre crosses the plane is pushed through it.
MAX_OVERLAP_FRACTION = 0.5


@dataclass(frozen=True)
class TimeStep:
    """Chosen step ``dt``, the refusal ``limit``, the times they come from, which governs, and the skin (reduced)."""
    dt: float
    limit: float
    contact_time: float
    rayleigh_time: float
    governed_by: str
    skin: float
    max_speed: float


def choose_timestep(contact: Contact, max_speed: float, dt: float | None = None,
                    min_skin: float = 0.05) -> TimeStep:
    """Time step for impacts up to relative speed ``max_speed`` (reduced velocity) on ``contact``.

    ``dt`` given by the user is kept if it is within the limit, else refused with the limit named. The skin is
    2 x 10 x max_speed x dt (a rebuild at most every 10 steps) and at least ``min_skin`` (diameters). A speed whose
    Hertz overlap would exceed half the sphere radius is refused."""
    v = check_real("max_speed", max_speed, 0.0, 1e6, lo_open=True)
    overlap = hertz_max_overlap(contact, v)
    if overlap > MAX_OVERLAP_FRACTION * contact.sphere_radius:
        raise ParameterError("max_speed", v, f"low enough that the Hertz overlap stays below {MAX_OVERLAP_FRACTION:g} "
                                             f"radius (it would be {overlap / contact.sphere_radius:.2f} R: stiffen the "
                                             f"material, soften it less, or lower the speed)")
    t_c, t_r = hertz_contact_time(contact, v), rayleigh_time(contact)
    auto = min(CONTACT_FRACTION * t_c, RAYLEIGH_FRACTION * t_r)
    governed = "contact time" if CONTACT_FRACTION * t_c < RAYLEIGH_FRACTION * t_r else "Rayleigh time"
    limit = min(CONTACT_LIMIT * t_c, RAYLEIGH_LIMIT * t_r)
    if dt is None:
        dt = auto
    else:
        dt = check_real("dt", dt, 0.0, None, lo_open=True)
        if dt > limit:
            raise ParameterError("dt", dt, f"<= {limit:.4g} (stability limit: min(t_c/10 = {t_c / 10:.4g} at "
                                           f"v = {v:g}, 0.5 t_R = {0.5 * t_r:.4g}))")
        governed = "user"
    skin = max(min_skin, 2.0 * REBUILD_STEPS * v * dt)
    return TimeStep(dt, limit, t_c, t_r, governed, skin, v)
