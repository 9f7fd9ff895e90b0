"""One aggregate thrown at a flat rigid wall in LAMMPS GRANULAR, run until the outcome has settled (DEM reduced
units: d = 1, m = 1, time sqrt(d/g); the wall is the plane z = 0).

The aggregate starts ``gap`` above the wall moving rigidly at ``velocity`` along ``direction`` (default straight
down). LAMMPS integrates in chunks; after each chunk the fragments are found (spheres bonded within the JKR pull-off
separation) and the run stops when, for ``window`` consecutive checks, every fragment is either moving away from the
wall (centre of mass receding, not touching) or resting on it (touching, normal speed below ``rest_speed`` x v0),
and neither the sizes of the ejected fragments nor the number of spheres left on the wall has changed (debris on an
adhesive wall may keep merging as it slides; it is not ejected); ``max_time`` guards the rest. Outcome:
``stick`` (one body resting on the wall), ``bounce`` (one body leaving), ``break-up`` (several fragments).
"""
from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field

import numpy as np
from ase import Atoms

from ..contact import lammps_detach
from ..errors import ParameterError, check_int, check_real
from .contact_model import ContactModel, FlatWall
from .dem import sphere_radii, start_dem
from .fragments import TOUCH_TOLERANCE, find_fragments, link_pairs
from .material import Material
from .timestep import choose_timestep


@dataclass
class ImpactResult:
    """Outcome of one wall impact (reduced units); energies in m g d. ``energy_dissipated`` is the kinetic energy
    lost (translation and rotation), which includes the work spent breaking adhesive bonds."""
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
    steps: int
    kinetic_before: float
    kinetic_after: float
    energy_dissipated: float
    contacts_before: int
    contacts_broken: int
    atoms_lost: int
    wall_seconds: float
    atoms: Atoms | None = field(default=None, repr=False)

    def summary(self) -> dict:
        d = asdict(self)
        d.pop("atoms")
        d["units"] = "dem_reduced"
        return d


def throw(atoms: Atoms, material: Material, law: ContactModel, velocity: float, direction=(0.0, 0.0, -1.0),
          wall_adhesion: bool = True, gap: float = 0.05, max_time: float | None = None, window: int = 3,
          check_interval: float = 5.0, rest_speed: float = 0.05, trajectory: str | None = None) -> ImpactResult:
    """Throw ``atoms`` (sphere centres, ``arrays['radius']``) at the wall at ``velocity`` (reduced) and run it until
    the outcome settles (module docstring): checks every ``check_interval`` contact times; a fragment rests when it
    touches the wall and its centre-of-mass normal speed is below ``rest_speed`` x velocity. ``max_time`` defaults
    to 20 d / velocity + 200 contact times."""
    t0 = time.perf_counter()
    radii = sphere_radii(atoms)
    v0 = check_real("velocity", velocity, 0.0, 1e6, lo_open=True)
    u = np.asarray(direction, dtype=float)
    if u.shape != (3,) or not np.all(np.isfinite(u)) or u[2] >= 0:
        raise ParameterError("direction", direction, "a finite 3-vector pointing towards the wall (z < 0)")
    u = u / np.linalg.norm(u)
    gap = check_real("gap", gap, 0.0, None, lo_open=True)
    window = check_int("window", window, 1, 10_000)
    ts = min((choose_timestep(c, v0) for c in (material.pair_contact(), material.wall_contact())),
             key=lambda t: t.dt)
    if max_time is None:
        max_time = 20.0 * material.diameter / v0 + 200.0 * ts.contact_time
    max_time = check_real("max_time", max_time, 0.0, None, lo_open=True)
    link = -lammps_detach(material.pair_contact()).overlap if law.normal.model == "jkr" else TOUCH_TOLERANCE
    start = atoms.copy()
    start.positions = atoms.positions - [0.0, 0.0, (atoms.positions[:, 2] - radii).min() - gap]
    start.set_velocities(np.tile(v0 * u, (len(atoms), 1)))
    bonds_before = {tuple(p) for p in link_pairs(start.positions, radii, link).tolist()}
    n = len(atoms)
    mass = material.mass  # identical spheres
    kinetic_before = 0.5 * n * mass * v0 * v0
    wall = FlatWall(law, z=0.0, adhesive=wall_adhesion)
    eng = start_dem(start, material, law, ts, wall)
    if trajectory is not None:
        from ..lammps import lammps_word
        eng.command(f"dump traj all custom {max(1, int(round(ts.contact_time / ts.dt)))} "
                    f"{lammps_word('trajectory', str(trajectory))} id radius x y z vx vy vz")
    chunk = max(1, int(round(check_real("check_interval", check_interval, 0.0, None, lo_open=True)
                             * ts.contact_time / ts.dt)))
    rest_speed = check_real("rest_speed", rest_speed, 0.0, 1.0)
    wall_link = -lammps_detach(material.wall_contact()).overlap if wall_adhesion and law.normal.cohesive else 0.0
    steps, history, reason = 0, [], None
    try:
        while steps * ts.dt < max_time:
            eng.run(chunk, first=steps == 0)
            steps += chunk
            x, v = eng.gather("x"), eng.gather("v")
            frag = find_fragments(x, radii, link)
            leaving, resting = [], []
            for k in range(frag.n_fragments):
                members = frag.labels == k
                vz = float(v[members, 2].mean())
                touching = bool(np.any(x[members, 2] - radii[members] <= wall_link + TOUCH_TOLERANCE))
                resting.append(touching and abs(vz) <= rest_speed * v0)
                leaving.append(vz > 0 and not touching)
            settled = all(a or b for a, b in zip(leaving, resting))
            # the ejected fragments and how many spheres stay on the wall (debris there may still merge)
            ejected = tuple(sorted(int(frag.sizes[k]) for k in range(frag.n_fragments) if leaving[k]))
            on_wall = int(sum(frag.sizes[k] for k in range(frag.n_fragments) if resting[k]))
            history.append((ejected, on_wall) if settled else None)
            if len(history) >= window and history[-1] is not None and all(h == history[-1] for h in history[-window:]):
                reason = (f"settled: ejected fragments and spheres on the wall unchanged for {window} checks "
                          f"({window * check_interval:g} contact times), every fragment leaving the wall or on it")
                break
        x, v, w = eng.gather("x"), eng.gather("v"), eng.gather("omega")
        lost = n - int(eng.lmp.get_natoms())
    finally:
        eng.lmp.close()
    frag = find_fragments(x, radii, link)
    bonds_after = {tuple(p) for p in link_pairs(x, radii, link).tolist()}
    ejected = []
    for k in range(frag.n_fragments):
        members = frag.labels == k
        if not np.any(x[members, 2] - radii[members] <= wall_link + TOUCH_TOLERANCE) and v[members, 2].mean() > 0:
            ejected.append(int(frag.sizes[k]))
    inertia = 0.4 * mass * radii ** 2
    kinetic_after = float(0.5 * mass * np.sum(v * v) + 0.5 * np.sum(inertia[:, None] * w * w))
    if frag.n_fragments > 1:
        outcome = "break-up"
    else:
        touching = bool(np.any(x[:, 2] - radii <= wall_link + TOUCH_TOLERANCE))
        outcome = "stick" if touching else "bounce"
    final = start.copy()
    final.positions = x
    final.set_velocities(v)
    final.arrays["fragment"] = frag.labels
    return ImpactResult(outcome=outcome, fragment_sizes=frag.sizes.tolist(), ejected_sizes=sorted(ejected, reverse=True),
                        largest_fragment=frag.largest,
                        monomers=frag.monomers, stop_time=steps * ts.dt,
                        stop_reason=reason or f"max_time {max_time:g} reached before the outcome settled",
                        settled=reason is not None,
                        velocity=v0, n_spheres=n, dt=ts.dt, steps=steps, kinetic_before=kinetic_before,
                        kinetic_after=kinetic_after, energy_dissipated=kinetic_before - kinetic_after,
                        contacts_before=len(bonds_before), contacts_broken=len(bonds_before - bonds_after),
                        atoms_lost=lost, wall_seconds=time.perf_counter() - t0, atoms=final)
