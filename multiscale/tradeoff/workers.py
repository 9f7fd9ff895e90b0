"""The study's workers, one fresh process per task (see :class:`multiscale.runner.Runner`): atomistic time step,
atomistic radius, one mesoscale impact, binary mesoscale impacts. Each returns a list of plain rows (LJ units for
the atomistic ones, DEM reduced for the mesoscale ones; wall_seconds in s)."""
from __future__ import annotations

import time

from ..atomistic.build import colliding_pair
from ..atomistic.collision import collide, run_collision
from ..atomistic.protocol import DEFAULT_TEMPERATURE
from ..atomistic.thermalization import thermalize
from ..errors import ParameterError
from ..mesoscale.aggregate import generate
from ..laws import ContactModel
from ..mesoscale.contact_law import REPORT_DAMPING, REPORT_FRICTION, bond_overlap
from ..mesoscale.impact import throw
from ..mesoscale.material import REPORT_REGIME, soften_at_fixed_speed
from ..mesoscale.timestep import choose_timestep
from ..mesoscale.two_body import impact
from .plan import AtomDtRun, AtomRadiusRun, BinaryRun, MesoRun

#: Thermalisation step of the atomistic time-step knob (every dt starts from the same hot pair), tau.
THERMALISE_DT = 0.005
#: Budget samples per tau of the time-step knob (one sample per 0.1 tau at every dt).
SAMPLE_TIME = 0.1
#: The trade-off study measured its atomistic knobs on held (aligned) states (data/tradeoff): it keeps them until it
#: is measured again on thermal ones.
TRADEOFF_REGISTRY = "held"
#: Onset phases of the binary impacts: contact starts at gap = (GAP_STEPS + k/PHASES) v dt, k < PHASES.
GAP_STEPS, PHASES = 20, 5
#: Binary impacts run for this many contact times.
BINARY_CONTACT_TIMES = 100

def atom_dt(spec: AtomDtRun) -> list:
    """Thermalise one seed once, then collide the same hot pair at every speed and dt of ``spec`` (LJ units)."""
    hot = thermalize(colliding_pair(spec.radius), DEFAULT_TEMPERATURE, spec.thermostat_steps, spec.seed,
                     THERMALISE_DT, registry=TRADEOFF_REGISTRY)
    rows = []
    for v in spec.speeds:
        for dt in spec.dts:
            every = max(1, int(round(SAMPLE_TIME / dt)))
            res = collide(hot, v, dt, sample_every=every, check_every=10 * every)
            rows.append(dict(knob="atomistic_dt", radius=spec.radius, seed=spec.seed, velocity=v, dt=dt,
                             restitution=res.restitution, energy_drift=res.energy_drift, reliable=res.reliable,
                             outcome=res.outcome, steps=int(round(res.stop_time / dt)), n_atoms=res.n_atoms,
                             wall_seconds=res.wall_seconds))
    return rows


def atom_radius(spec: AtomRadiusRun) -> list:
    """One collision with the standard protocol at the run's radius (sigma) and speed (sigma/tau)."""
    res = run_collision(spec.radius, spec.velocity, seed=spec.seed, thermostat_steps=spec.thermostat_steps,
                        registry=TRADEOFF_REGISTRY)
    steps = spec.thermostat_steps + int(round(res.stop_time / res.dt))
    return [dict(knob="atomistic_radius", radius=spec.radius, seed=spec.seed, velocity=spec.velocity,
                 dt=res.dt, restitution=res.restitution, energy_drift=res.energy_drift, reliable=res.reliable,
                 outcome=res.outcome, steps=steps, n_atoms=res.n_atoms, wall_seconds=res.wall_seconds)]


def meso(spec: MesoRun) -> list:
    """One aggregate thrown at the wall with the knob of ``spec`` (DEM reduced units); a refusal is a row too."""
    t0 = time.perf_counter()
    row = {k: getattr(spec, k) for k in ("knob", "setting", "seed", "velocity", "softening", "dt_fraction", "adaptive")}
    material = REPORT_REGIME if spec.softening == 1.0 else soften_at_fixed_speed(REPORT_REGIME, spec.softening)
    law = ContactModel.from_material(material, damping=REPORT_DAMPING * material.softening.get("damping", 1.0),
                                     friction=REPORT_FRICTION)
    try:
        t_c = min(choose_timestep(c, spec.velocity).contact_time
                  for c in (material.pair_contact(), material.wall_contact()))
        dt = None if spec.dt_fraction is None else spec.dt_fraction * t_c
        atoms = generate(spec.n, seed=spec.seed, overlap=bond_overlap(material, law))
        res = throw(atoms, material, law, spec.velocity, adaptive=spec.adaptive, dt=dt, max_time=spec.max_time)
    except ParameterError as err:  # refused up front: part of the study's answer
        return [row | {"refused": str(err), "wall_seconds": time.perf_counter() - t0}]
    return [row | dict(outcome=res.outcome, ejected_sizes=res.ejected_sizes, fragment_sizes=res.fragment_sizes,
                       n_spheres=res.n_spheres, largest_fragment=res.largest_fragment, steps=res.steps, dt=res.dt,
                       contact_time=t_c, stop_time=res.stop_time, settled=res.settled, atoms_lost=res.atoms_lost,
                       energy_dissipated=res.energy_dissipated, kinetic_before=res.kinetic_before,
                       wall_seconds=res.wall_seconds)]


def binary_dt(spec: BinaryRun) -> list:
    """Sphere-wall and sphere-sphere impacts at each dt fraction, the contact starting at 5 phases of the step grid
    (gap = (20 + k/5) v dt): e depends on where the JKR jump-in to -8/9 F_c falls."""
    m, v = REPORT_REGIME, spec.velocity
    law = ContactModel.from_material(m, damping=REPORT_DAMPING, friction=REPORT_FRICTION)
    rows = []
    for wall, contact in ((True, m.wall_contact()), (False, m.pair_contact())):
        t_c = choose_timestep(contact, v).contact_time
        for f in spec.fractions:
            t0 = time.perf_counter()
            e = [impact(m, law, v, f * t_c, BINARY_CONTACT_TIMES * t_c, wall=wall,
                        gap=(GAP_STEPS + k / PHASES) * v * f * t_c).restitution for k in range(PHASES)]
            rows.append(dict(knob="binary_dt", velocity=v, wall=wall, dt_fraction=f, restitution=e,
                             steps=int(round(BINARY_CONTACT_TIMES / f)),
                             wall_seconds=(time.perf_counter() - t0) / PHASES))
    return rows


#: The worker of each kind of run.
WORKERS = {AtomDtRun: atom_dt, AtomRadiusRun: atom_radius, MesoRun: meso, BinaryRun: binary_dt}


def task(spec) -> list:
    """Run the worker of the run ``spec``'s kind (:data:`WORKERS`)."""
    return WORKERS[type(spec)](spec)


__all__ = ["WORKERS", "atom_dt", "atom_radius", "meso", "binary_dt", "task"]
