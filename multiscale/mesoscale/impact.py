"""One aggregate thrown at a flat rigid wall in LAMMPS GRANULAR, run until the outcome has settled (DEM reduced
units: d = 1, m = 1, time sqrt(d/g); the wall is the plane z = 0).

The aggregate starts ``gap`` above the wall moving rigidly at ``velocity`` along ``direction`` (default straight
down). LAMMPS integrates in chunks; after each chunk the fragments are found (spheres bonded within the JKR pull-off
separation) and the run stops when, for ``window`` consecutive checks, every fragment is either moving away from the
wall (centre of mass receding, not touching) or resting on it (touching, normal speed below ``rest_speed`` x v0;
or drifting onto an adhesive wall slower than that, no sphere of it able to arrive faster than V_s(wall)/sqrt(N);
a fragment drifting that slowly onto a wall without adhesion that cannot break - a monomer, or less kinetic energy
than one pair bond takes to break - will bounce off whole and counts as leaving), no two fragments are on course to
meet within twice the elapsed time, what a run three times as long would see (bounding spheres about their
centres of mass moving ballistically, which free fragments do: there is no gravity), and neither the sizes of the
ejected fragments nor the number of spheres left on the wall has changed (debris on an adhesive wall may keep
merging as it slides; it is not ejected); ``max_time`` guards the rest. Outcome: ``stick`` (one body resting on
the wall), ``bounce`` (one body leaving), ``break-up`` (several fragments).

Fragments flying apart make the shrink-wrapped box huge and sparse, and LAMMPS's neighbour and sort bins grow with
its volume (a 200-sphere run at v = 30 spent 99 % of 129 s binning): atom sorting is off and the neighbour bin size
follows the box so that there are about as many bins as spheres (measured: 129 s -> 0.46 s, same fragments).
"""
from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field

import numpy as np
from ase import Atoms

from ..contact import lammps_detach, sticking_velocity, work_to_separate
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
          check_interval: float = 5.0, rest_speed: float = 0.05, trajectory: str | None = None,
          adaptive: bool = True, dt: float | None = None) -> ImpactResult:
    """Throw ``atoms`` (sphere centres, ``arrays['radius']``) at the wall at ``velocity`` (reduced) and run it until
    the outcome settles (module docstring): checks every ``check_interval`` contact times; a fragment rests when it
    touches the wall and its centre-of-mass normal speed is below ``rest_speed`` x velocity. ``max_time`` (reduced
    time) defaults to 200 d / min(velocity, V_s) + 500 contact times (V_s: the elastic sphere-sphere sticking speed
    of a cohesive law; debris that drifts back onto the wall moves at speeds of that order at any impact speed).
    ``adaptive=False`` turns the stop rule off and runs the whole ``max_time`` (the fixed-duration reference of the
    speed-accuracy study); ``settled`` then says whether the final state passes the settle test once. ``dt``
    (reduced time) replaces the automatic step (t_c/50 or 0.2 t_R) and is refused above the stability limit
    (:func:`choose_timestep`).
    """
    t0 = time.perf_counter()
    radii = sphere_radii(atoms)
    v0 = check_real("velocity", velocity, 0.0, 1e6, lo_open=True)
    u = np.asarray(direction, dtype=float)
    if u.shape != (3,) or not np.all(np.isfinite(u)) or u[2] >= 0:
        raise ParameterError("direction", direction, "a finite 3-vector pointing towards the wall (z < 0)")
    u = u / np.linalg.norm(u)
    gap = check_real("gap", gap, 0.0, None, lo_open=True)
    window = check_int("window", window, 1, 10_000)
    ts = min((choose_timestep(c, v0, dt=dt) for c in (material.pair_contact(), material.wall_contact())),
             key=lambda t: t.dt)
    if max_time is None:  # slow debris moves at speeds of order V_s whatever the impact speed
        slow = min(v0, sticking_velocity(material.pair_contact())) if law.normal.cohesive else v0
        max_time = 200.0 * material.diameter / slow + 500.0 * ts.contact_time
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
    # a fragment of N spheres drifting slowly onto an adhesive wall sticks on arrival if no sphere of it can hit the
    # wall faster than V_s(wall) / sqrt(N) (elastic sticking speed, m* = N m: V_s ~ m*^-1/2, Thornton & Ning 1998;
    # damping only lowers a rebound), so it counts as on the wall
    v_stick = sticking_velocity(material.wall_contact()) if wall_link > 0 else 0.0
    # on a wall without adhesion a slow fragment drifting onto it bounces off whole if it cannot break: a monomer,
    # or a fragment whose kinetic energy (translation and spin of its spheres) is below the work to break one
    # elastic pair bond; it counts as leaving
    bond_work = work_to_separate(material.pair_contact()) if law.normal.cohesive else 0.0
    inertia = 0.4 * mass * radii ** 2  # solid spheres

    def kinetic(v, w, members=slice(None)) -> float:
        """Translational plus rotational kinetic energy (m g d) of the spheres ``members`` (all by default)."""
        return float(0.5 * mass * np.sum(v[members] ** 2) + 0.5 * np.sum(inertia[members, None] * w[members] ** 2))

    def state(t_now: float):
        """(settled, ejected sizes, spheres on the wall) of the current LAMMPS state."""
        x, v, w = eng.gather("x"), eng.gather("v"), eng.gather("omega")
        frag = find_fragments(x, radii, link)
        leaving, resting, ballistic = [], [], []
        for k in range(frag.n_fragments):
            members = frag.labels == k
            vz = float(v[members, 2].mean())
            touching = bool(np.any(x[members, 2] - radii[members] <= wall_link + TOUCH_TOLERANCE))
            drifting = not touching and -rest_speed * v0 <= vz < 0
            if wall_link > 0:  # bound on the normal speed any of its spheres can arrive with: COM plus rotation
                arrival = -vz + float(np.linalg.norm(v[members] - v[members].mean(0), axis=1).max())
                landing, returning = drifting and arrival < v_stick / math.sqrt(frag.sizes[k]), False
            else:
                energy = kinetic(v, w, members)
                landing, returning = False, drifting and (frag.sizes[k] == 1 or energy < bond_work)
            resting.append((touching and abs(vz) <= rest_speed * v0) or landing)
            leaving.append((vz > 0 and not touching) or returning)
            ballistic.append(not touching)
        settled = all(a or b for a, b in zip(leaving, resting))
        if settled and frag.n_fragments > 1:  # encounters a run three times as long would see
            settled = not on_collision_course(x, v, radii, frag.labels, np.array(ballistic), link,
                                              min(max_time - t_now, 2.0 * t_now))
        # the ejected fragments and how many spheres stay on the wall (debris there may still merge)
        ejected = tuple(sorted(int(frag.sizes[k]) for k in range(frag.n_fragments) if leaving[k]))
        on_wall = int(sum(frag.sizes[k] for k in range(frag.n_fragments) if resting[k]))
        return settled, ejected, on_wall

    total = max(1, int(math.ceil(max_time / ts.dt)))
    steps, history, reason, binsize = 0, [], None, None
    eng.command("atom_modify sort 0 0.0")
    try:
        while steps < total:
            binsize, rebinned = _follow_box(eng, n, 0.5 * (2.0 * radii.max() + ts.skin), binsize)
            eng.run(min(chunk, total - steps), first=steps == 0 or rebinned)
            steps += min(chunk, total - steps)
            if not adaptive:
                continue
            settled, ejected, on_wall = state(steps * ts.dt)
            history.append((ejected, on_wall) if settled else None)
            if len(history) >= window and history[-1] is not None and all(h == history[-1] for h in history[-window:]):
                reason = (f"settled: ejected fragments and spheres on the wall unchanged for {window} checks "
                          f"({window * check_interval:g} contact times), every fragment leaving the wall or on it, "
                          f"none on course to meet another within twice the elapsed time")
                break
        final_settled, ejected, _ = state(steps * ts.dt)
        final_settled = reason is not None if adaptive else final_settled
        x, v, w = eng.gather("x"), eng.gather("v"), eng.gather("omega")
        lost = n - int(eng.lmp.get_natoms())
    finally:
        eng.lmp.close()
    frag = find_fragments(x, radii, link)
    bonds_after = {tuple(p) for p in link_pairs(x, radii, link).tolist()}
    kinetic_after = kinetic(v, w)
    if frag.n_fragments > 1:
        outcome = "break-up"
    else:
        touching = bool(np.any(x[:, 2] - radii <= wall_link + TOUCH_TOLERANCE))
        outcome = "stick" if touching else "bounce"
    final = start.copy()
    final.positions = x
    final.set_velocities(v)
    final.arrays["fragment"] = frag.labels
    return ImpactResult(outcome=outcome, fragment_sizes=frag.sizes.tolist(),
                        ejected_sizes=sorted(ejected, reverse=True), largest_fragment=frag.largest,
                        monomers=frag.monomers, stop_time=steps * ts.dt,
                        stop_reason=reason or (f"fixed duration max_time {max_time:g} (adaptive stop off)"
                                               if not adaptive else
                                               f"max_time {max_time:g} reached before the outcome settled"),
                        settled=final_settled,
                        velocity=v0, n_spheres=n, dt=ts.dt, steps=steps, kinetic_before=kinetic_before,
                        kinetic_after=kinetic_after, energy_dissipated=kinetic_before - kinetic_after,
                        contacts_before=len(bonds_before), contacts_broken=len(bonds_before - bonds_after),
                        atoms_lost=lost, wall_seconds=time.perf_counter() - t0, atoms=final)


def on_collision_course(x: np.ndarray, v: np.ndarray, radii: np.ndarray, labels: np.ndarray, leaving: np.ndarray,
                        link: float, horizon: float) -> bool:
    """True if a free (``leaving``: not touching the wall) fragment and any other fragment will come within
    ``link`` of each other before ``horizon`` (reduced time), judged on bounding spheres about the centres of mass
    moving at the centre-of-mass velocities. Free fragments move so (no gravity; a bounding sphere about the centre
    of mass contains the fragment whatever its rotation), so a False here means the ejected fragment list is final.
    Identical masses; positions, velocities, radii in reduced units."""
    k = int(labels.max()) + 1
    count = np.bincount(labels, minlength=k).astype(float)
    com = np.stack([np.bincount(labels, x[:, i], k) for i in range(3)], axis=1) / count[:, None]
    vel = np.stack([np.bincount(labels, v[:, i], k) for i in range(3)], axis=1) / count[:, None]
    reach = np.zeros(k)
    np.maximum.at(reach, labels, np.linalg.norm(x - com[labels], axis=1) + radii)
    for lo in range(0, k, 512):  # row blocks keep the pair arrays small at thousands of fragments
        rows = np.arange(lo, min(lo + 512, k))
        r = com[None, :, :] - com[rows, None, :]
        w = vel[None, :, :] - vel[rows, None, :]
        rw, ww = np.einsum("ijk,ijk->ij", r, w), np.einsum("ijk,ijk->ij", w, w)
        t = np.where((rw < 0) & (ww > 0), -rw / np.where(ww > 0, ww, 1.0), 0.0)
        t = np.minimum(t, horizon)
        closest = np.linalg.norm(r + w * t[..., None], axis=2)
        meet = (t > 0) & (closest < reach[rows, None] + reach[None, :] + link)
        meet &= leaving[rows, None] | leaving[None, :]
        meet[np.arange(len(rows)), rows] = False
        if meet.any():
            return True
    return False


def _follow_box(eng, n: int, default_bin: float, current: float | None) -> tuple[float, bool]:
    """Set LAMMPS's neighbour bin size so that the box holds about ``n`` bins (never below ``default_bin``, the
    LAMMPS default of half the cutoff + skin); returns (bin size, whether it changed by more than 1.5x)."""
    lo, hi = eng.lmp.extract_box()[:2]
    target = max(default_bin, float(np.prod(np.subtract(hi, lo)) / n) ** (1.0 / 3.0))
    if current is not None and current / 1.5 < target < current * 1.5:
        return current, False
    eng.command(f"neigh_modify binsize {target!r}")
    return target, current is not None
