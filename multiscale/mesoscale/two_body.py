"""Two-body LAMMPS GRANULAR runs, two spheres or one sphere and the flat wall z = 0, to check the contact laws against
:mod:`multiscale.contact` (DEM reduced units): a force at a fixed overlap, a displacement-controlled pull-off (no
inertia: the second body is moved by ``fix move``, the first is held) and a free head-on impact integrated by
``fix nve/sphere``. The spheres move along z; each run has its own LAMMPS instance, closed at the end.

Background: ``docs/dem.md``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError, SimulationError, check_int, check_real
from ..lammps import Engine, new_instance, number
from ..laws import ContactModel, FlatWall
from .material import Material
from .timestep import check_speed

#: Steps of prescribed motion of a quasi-static pull-off (the force is then within 1 % of the analytic pull-off).
PULL_OFF_STEPS = 4000


def _spheres(material: Material, law: ContactModel, wall: bool, centres, box, context: str) -> Engine:
    """An engine with one sphere of ``material`` at each of ``centres`` ((x, y, z) in d, ids in order) in the
    shrink-wrapped box ``box`` (xlo, xhi, ylo, yhi, zlo, zhi in d), ``law`` between them (:meth:`ContactModel.install`),
    the neighbour list checked every step and, if ``wall``, the law's flat wall z = 0 (adhesive if the law is)."""
    d = material.diameter
    eng = Engine(new_instance(), context)
    try:
        eng.command("units lj", "atom_style sphere", "atom_modify map array", "boundary m m m",
                    "region box block " + " ".join(number(x) for x in box), "create_box 1 box",
                    *[f"create_atoms 1 single {' '.join(number(c) for c in x)} units box" for x in centres],
                    f"set type 1 diameter {number(d)}", f"set type 1 density {number(material.density)}")
        law.install(eng)
        eng.command(f"neighbor {number(0.1 * d)} bin", "neigh_modify delay 0 every 1 check yes")
        if wall:
            FlatWall(law, z=0.0, adhesive=law.normal.cohesive).install(eng)
    except BaseException:
        eng.close()
        raise
    return eng


def _setup(material: Material, law: ContactModel, wall: bool, z_positions: list[float]) -> Engine:
    """A box with spheres on the z axis at ``z_positions``; particle-particle law, plus a wall at z = 0 if asked."""
    d = material.diameter
    eng = _spheres(material, law, wall, [(0.0, 0.0, z) for z in z_positions],
                   (-2 * d, 2 * d, -2 * d, 2 * d, -2 * d, max(z_positions) + 4 * d), "two-body granular run")
    eng.command("variable fz1 equal fz[1]", "variable vz1 equal vz[1]", "variable z1 equal z[1]")
    if len(z_positions) > 1:
        eng.command("variable fz2 equal fz[2]", "variable vz2 equal vz[2]", "variable z2 equal z[2]")
    return eng


def force_at_overlap(material: Material, law: ContactModel, overlap: float, wall: bool = False) -> float:
    """Normal force that LAMMPS gives at a fixed overlap, the contact formed first.

    Parameters
    ----------
    material : Material
        The spheres' material, in DEM reduced units.
    law : ContactModel
        Contact law (coefficients in DEM reduced units); the wall uses it too, adhesive if the law is cohesive.
    overlap : float
        Overlap at which the force is read, in d.
    wall : bool, default False
        One sphere on the flat wall z = 0 instead of two spheres.

    Returns
    -------
    float
        Normal force on the moved body, in m g; positive = repulsive.

    Raises
    ------
    multiscale.errors.LammpsError
        LAMMPS failed.

    Notes
    -----
    The pair starts at zero overlap and is pushed to ``overlap`` in 100 displacement-controlled steps (dt = 0.001
    sqrt(d/g)), so the JKR contact exists before the force is read (a contact is only created at overlap >= 0).
    """
    d = material.diameter
    start = [0.5 * d] if wall else [0.0, d]
    eng = _setup(material, law, wall, start)
    try:
        n = 100
        speed = overlap / (n * 1e-3)
        mover = "1" if wall else "2"
        eng.command(f"group mover id {mover}", "timestep 0.001",
                    f"fix push mover move linear 0 0 {number((-speed))}", f"run {n}")
        return eng.equal("fz1" if wall else "fz2")  # on the moved body, +z = away from the other: repulsion > 0
    finally:
        eng.close()


@dataclass(frozen=True)
class PullOff:
    """Result of a displacement-controlled pull-off (:func:`pull_off`).

    Attributes
    ----------
    max_tension : float
        Largest tensile force seen while pulling the contact apart, in m g (positive).
    detach_overlap : float
        Overlap at the last step with a contact force, where the force vanished, in d (negative in tension).
    samples : int
        Number of pull steps recorded.
    """
    max_tension: float
    detach_overlap: float
    samples: int


def pull_off(material: Material, law: ContactModel, start_overlap: float, end_overlap: float,
             wall: bool = False, steps: int = PULL_OFF_STEPS) -> PullOff:
    """Displacement-controlled pull-off: pull a contact from ``start_overlap`` to ``end_overlap``.

    Parameters
    ----------
    material : Material
        The spheres' material, in DEM reduced units.
    law : ContactModel
        Contact law (coefficients in DEM reduced units).
    start_overlap : float
        Overlap the contact is first pushed to, in d.
    end_overlap : float
        Overlap where the pull ends, in d, < ``start_overlap`` (negative: into tension).
    wall : bool, default False
        One sphere on the flat wall z = 0 instead of two spheres.
    steps : int, default 4000
        Steps of prescribed motion for the pull, 100 to 10^7 (dt = 0.001 sqrt(d/g)).

    Returns
    -------
    PullOff
        Largest tension (m g), detachment overlap (d) and the number of samples.

    Raises
    ------
    ParameterError
        ``steps`` is out of range or ``end_overlap`` >= ``start_overlap``.
    multiscale.errors.LammpsError
        LAMMPS failed.

    Notes
    -----
    The contact is formed at zero overlap and pushed to ``start_overlap`` first (the approach branch, max(10,
    steps // 20) steps), then pulled at constant speed while the normal force on the moved body is recorded every
    step (positive = repulsion, tension negative).
    """
    steps = check_int("steps", steps, 100, 10_000_000)
    check_real("end_overlap", end_overlap, None, start_overlap, hi_open=True)
    d = material.diameter
    eng = _setup(material, law, wall, [0.5 * d] if wall else [0.0, d])
    try:
        dt = 1e-3
        mover, force = ("1", "fz1") if wall else ("2", "fz2")
        n_in = max(10, steps // 20)
        eng.command(f"group mover id {mover}", f"timestep {number(dt)}",
                    f"fix push mover move linear 0 0 {number((-start_overlap / (n_in * dt)))}", f"run {n_in}",
                    "unfix push",
                    f"fix pull mover move linear 0 0 {number(((start_overlap - end_overlap) / (steps * dt)))}",
                    f"variable gap equal {'v_z1-' + number(0.5 * d) if wall else 'v_z2-v_z1-' + number(d)}",
                    f"variable f equal v_{force}", "fix rec all vector 1 v_f v_gap", f"run {steps}")
        rows = eng.fix_rows("rec", 0, steps, 2)
    finally:
        eng.close()
    f, gap = rows[:, 0], rows[:, 1]
    # force on the moved body: positive = pushed away (repulsion); tension is negative
    in_contact = f != 0.0
    last = np.nonzero(in_contact)[0].max() if in_contact.any() else 0
    return PullOff(max_tension=float(-f.min()), detach_overlap=float(-gap[last]), samples=steps)


@dataclass(frozen=True)
class BinaryImpact:
    """Outcome of a free head-on impact (:func:`impact`).

    Attributes
    ----------
    velocity : float
        Relative impact speed v, in d/sqrt(d/g).
    restitution : float
        Relative normal speed after / before (dimensionless); 0 when the bodies stuck.
    stuck : bool
        Still in contact at the end of the run.
    contact_duration : float
        First to last step with a contact force, in sqrt(d/g).
    dt : float
        Time step used, in sqrt(d/g).
    steps : int
        Number of steps recorded.
    atoms_left : int
        Number of atoms LAMMPS still had at the end.
    """
    velocity: float
    restitution: float
    stuck: bool
    contact_duration: float
    dt: float
    steps: int
    atoms_left: int


def _record_until_apart(eng: Engine, n: int, chunk: int) -> np.ndarray:
    """Run up to ``n`` steps in chunks, reading the ``rec`` rows (relative normal speed, contact force) of each,
    until the bodies have touched, separated and recede; returns every row."""
    done, rows, started = 0, [], False
    while done < n:
        m = min(chunk, n - done)
        eng.run(m, first=done == 0)
        block = eng.fix_rows("rec", 0 if done == 0 else 1, m + (0 if done == 0 else 1), 2)
        rows.append(block)
        done += m
        contact = block[:, 1] != 0.0
        started |= bool(contact.any())
        if started and not contact[-1] and block[-1, 0] < 0:  # separated and receding
            break
    return np.concatenate(rows)


def impact(material: Material, law: ContactModel, velocity: float, dt: float, max_time: float,
           wall: bool = False, gap: float | None = None) -> BinaryImpact:
    """Free head-on impact: two spheres at +-v/2, or one sphere at -v onto the wall z = 0.

    Parameters
    ----------
    material : Material
        The spheres' material, in DEM reduced units.
    law : ContactModel
        Contact law (coefficients in DEM reduced units; viscoelastic damping in 1/(d sqrt(d/g))).
    velocity : float
        Relative impact speed v, in (0, 1e6], in d/sqrt(d/g).
    dt : float
        Time step > 0, in sqrt(d/g).
    max_time : float
        Longest run > 0, in sqrt(d/g), counted from first contact (the time ``gap`` / v to close the gap is added).
    wall : bool, default False
        One sphere onto the flat wall instead of two spheres.
    gap : float, optional
        Initial surface gap > 0, in d; default min(0.01 d, 20 v dt): contact within 20 steps.

    Returns
    -------
    BinaryImpact
        Restitution, whether it stuck, contact duration, steps and dt used.

    Raises
    ------
    ParameterError
        ``velocity``, ``dt``, ``max_time`` or ``gap`` is out of range.
    multiscale.errors.SimulationError
        The bodies never made contact within ``max_time``.
    multiscale.errors.LammpsError
        LAMMPS failed.

    Notes
    -----
    Integrated with ``fix nve/sphere`` at ``dt`` for ``max_time`` or until the bodies separate and recede.
    """
    v = check_speed("velocity", velocity)
    dt = check_real("dt", dt, 0.0, None, lo_open=True)
    d = material.diameter
    g = min(0.01 * d, 20 * v * dt) if gap is None else check_real("gap", gap, 0.0, None, lo_open=True)
    max_time = check_real("max_time", max_time, 0.0, None, lo_open=True) + g / v
    eng = _setup(material, law, wall, [0.5 * d + g] if wall else [0.0, d + g])
    try:
        if wall:
            eng.command(f"velocity all set 0 0 {number(-v)} units box")
            rel = "-v_vz1"
        else:
            eng.command(f"velocity all set 0 0 {number(0.5 * v)} units box", "group b id 2",
                        f"velocity b set 0 0 {number(-0.5 * v)} units box")
            rel = "v_vz1-v_vz2"
        eng.command("fix integrate all nve/sphere", f"timestep {number(dt)}", f"variable vrel equal {rel}",
                    "variable f equal v_fz1", "fix rec all vector 1 v_vrel v_f")
        rows = _record_until_apart(eng, int(math.ceil(max_time / dt)), max(1000, int(math.ceil(g / v / dt)) * 2))
        atoms_left = eng.natoms()
    finally:
        eng.close()
    vrel, f = rows[:, 0], rows[:, 1]
    touching = np.nonzero(f != 0.0)[0]
    if not touching.size:
        raise SimulationError(f"impact at v = {v:g} never made contact in {max_time:g} time units (gap {g:g})")
    duration = (touching[-1] - touching[0] + 1) * dt
    stuck = bool(touching[-1] == len(f) - 1)
    return BinaryImpact(v, float(-vrel[-1] / vrel[0]) if not stuck else 0.0, stuck, float(duration), dt, len(f),
                        atoms_left)


@dataclass(frozen=True)
class PairImpact:
    """Outcome of one of the head-on impacts of :func:`pairs_impact`.

    Attributes
    ----------
    velocity : float
        Relative impact speed v, in d/sqrt(d/g).
    restitution : float
        Relative normal speed after / before (dimensionless); 0 when the bodies stuck.
    stuck : bool
        Touched and still in contact (or not yet receding) at the end of the run.
    """
    velocity: float
    restitution: float
    stuck: bool


def _pair_states(eng: Engine, n: int, wall: bool) -> tuple[np.ndarray, np.ndarray]:
    """(relative normal speed, in contact) of the ``n`` impacts now: z-velocities and z-forces of the atoms (ids
    1..n on the wall; 2k-1 above 2k for two spheres), the relative speed > 0 while the bodies recede."""
    vz, fz = eng.gather("v")[:, 2], eng.gather("f")[:, 2]
    if wall:
        return vz, fz != 0.0
    return vz[1::2] - vz[0::2], (fz[0::2] != 0.0) | (fz[1::2] != 0.0)


def _pairs_setup(material: Material, law: ContactModel, speeds: list[float], gaps: list[float],
                 wall: bool) -> Engine:
    """The engine of :func:`pairs_impact`: pair k at x = 4 d k (gap ``gaps[k]``, d), its spheres at +-v_k/2 along z
    (or one sphere at -v_k above the wall z = 0), the law between them (and on the wall)."""
    d, n, spacing = material.diameter, len(speeds), 4.0 * material.diameter
    centres = []
    for k, g in enumerate(gaps):
        centres += [(k * spacing, 0.0, 0.5 * d + g)] if wall else [(k * spacing, 0.0, 0.0), (k * spacing, 0.0, d + g)]
    eng = _spheres(material, law, wall, centres, (-2 * d, (n + 1) * spacing, -2 * d, 2 * d, -2 * d, 4 * d + max(gaps)),
                   "pairs of head-on granular impacts")
    try:
        for k, v in enumerate(speeds):
            if wall:
                eng.command(f"group p{k} id {k + 1}", f"velocity p{k} set 0 0 {number(-v)} units box")
            else:
                eng.command(f"group p{k} id {2 * k + 1}", f"velocity p{k} set 0 0 {number(0.5 * v)} units box",
                            f"group q{k} id {2 * k + 2}", f"velocity q{k} set 0 0 {number(-0.5 * v)} units box")
    except BaseException:
        eng.close()
        raise
    return eng


def pairs_impact(material: Material, law: ContactModel, velocities, dt: float, max_time: float,
                 wall: bool = False) -> list[PairImpact]:
    """Several free head-on impacts in ONE LAMMPS run: pair k (two spheres at +-v_k/2 along z, or one sphere at
    -v_k onto the wall z = 0) sits at x = k * spacing, far beyond the reach of every other pair's contacts.

    With a per-contact law each contact takes its own damping at its own closing speed, so each pair's e equals
    the single-pair :func:`impact` at the same ``dt`` (a run-wide damping could not give that).

    Parameters
    ----------
    material : Material
        The spheres' material, in DEM reduced units.
    law : ContactModel
        Contact law (coefficients in DEM reduced units); the wall uses it too, adhesive if the law is cohesive.
    velocities : sequence of float
        Relative impact speeds v_k, each in (0, 1e6], in d/sqrt(d/g); one pair per speed.
    dt : float
        Time step > 0, in sqrt(d/g) (the same for every pair: pick it for the fastest).
    max_time : float
        Longest run > 0, in sqrt(d/g), counted from the slowest pair's first contact.
    wall : bool, default False
        Spheres onto the flat wall instead of pairs of spheres.

    Returns
    -------
    list of PairImpact
        One per speed, in the order given.

    Raises
    ------
    ParameterError
        A speed, ``dt`` or ``max_time`` out of range, or no speeds.
    multiscale.errors.SimulationError
        A pair never made contact within ``max_time``.
    multiscale.errors.LammpsError
        LAMMPS failed.
    """
    speeds = [check_speed(f"velocities[{k}]", v) for k, v in enumerate(velocities)]
    if not speeds:
        raise ParameterError("velocities", velocities, "at least one speed in (0, 1e6] d/sqrt(d/g)")
    dt = check_real("dt", dt, 0.0, None, lo_open=True)
    d = material.diameter
    gaps = [min(0.01 * d, 20 * v * dt) for v in speeds]
    max_time = check_real("max_time", max_time, 0.0, None, lo_open=True) + max(g / v for g, v in zip(gaps, speeds,
                                                                                                     strict=True))
    n = len(speeds)
    eng = _pairs_setup(material, law, speeds, gaps, wall)
    try:
        eng.command("fix integrate all nve/sphere", f"timestep {number(dt)}")
        rel0 = -np.asarray(speeds)  # closing: negative relative speed
        steps, chunk = int(math.ceil(max_time / dt)), max(200, int(math.ceil(max(gaps) / min(speeds) / dt)) // 4)
        done = 0
        while done < steps:
            m = min(chunk, steps - done)
            eng.run(m, first=done == 0)
            done += m
            rel, touching = _pair_states(eng, n, wall)
            touched = rel != rel0  # before contact the bodies fly free: their speed is exactly the initial one
            if touched.all() and not touching.any() and (rel > 0).all():
                break
        if eng.natoms() != (n if wall else 2 * n):
            raise SimulationError(f"{(n if wall else 2 * n) - eng.natoms()} spheres left the box during the "
                                  f"impacts")
    finally:
        eng.close()
    if not touched.all():
        k = int(np.nonzero(~touched)[0][0])
        raise SimulationError(f"impact at v = {speeds[k]:g} never made contact in {max_time:g} time units")
    out = []
    for k, v in enumerate(speeds):
        stuck = bool(touching[k] or rel[k] <= 0)
        out.append(PairImpact(v, 0.0 if stuck else float(rel[k] / v), stuck))
    return out


#: The three spheres of :func:`three_body_forces`: centres (d, times the diameter), velocities (d/sqrt(d/g), times
#: the speed) and spins (1/sqrt(d/g), times speed / diameter): an oblique, spinning collision whose contacts load,
#: slide, roll, twist and pull into tension, and a third sphere that joins later.
THREE_BODY = (((0.0, 0.0, 0.0), (0.1, 0.0, -0.3), (-0.9, 0.2, 0.5)),
              ((0.3, 0.1, 1.01), (-0.2, 0.1, -0.9), (0.8, 0.0, -0.1)),
              ((2.0, -0.5, 0.5), (-1.0, 0.25, 0.0), (0.0, 1.5, -0.4)))


def three_body_forces(material: Material, law: ContactModel, speed: float, dt: float, steps: int,
                      every: int = 10, wall: bool = False) -> np.ndarray:
    """Forces and torques of an oblique, spinning three-sphere collision (:data:`THREE_BODY`) every ``every``
    steps: the run that compares two implementations of one law (e.g. the plugin and ``pair granular``).

    Parameters
    ----------
    material : Material
        The spheres' material, in DEM reduced units.
    law : ContactModel
        Contact law (coefficients in DEM reduced units).
    speed : float
        Scale of the velocities, in (0, 1e6] d/sqrt(d/g).
    dt : float
        Time step > 0, in sqrt(d/g).
    steps : int
        Steps to run, 1 to 10^7.
    every : int, default 10
        Steps between two samples, 1 to ``steps``.
    wall : bool, default False
        The spheres start 0.6 d higher and a flat wall z = 0 joins in (the law's, adhesive if it is cohesive).

    Returns
    -------
    numpy.ndarray
        Shape (samples, 3 spheres, 6): force (m g) and torque (m g d) on each sphere, by atom id.

    Raises
    ------
    ParameterError
        A value out of range.
    multiscale.errors.LammpsError
        LAMMPS failed.
    """
    v = check_speed("speed", speed)
    dt = check_real("dt", dt, 0.0, None, lo_open=True)
    steps = check_int("steps", steps, 1, 10_000_000)
    every = check_int("every", every, 1, steps)
    d = material.diameter
    lift = 0.6 * d if wall else 0.0
    eng = _spheres(material, law, wall, [(x[0] * d, x[1] * d, x[2] * d + lift) for x, _, _ in THREE_BODY],
                   (-4 * d, 8 * d, -6 * d, 6 * d, -2 * d, 8 * d), "three-body granular run")
    try:
        for k, (_, u, w) in enumerate(THREE_BODY):
            eng.command(f"group s{k} id {k + 1}", f"velocity s{k} set {' '.join(number(c * v) for c in u)} units box",
                        f"set group s{k} omega {' '.join(number(c * v / d) for c in w)}")
        eng.command("fix integrate all nve/sphere", f"timestep {number(dt)}")
        out, done = [], 0
        while done < steps:
            m = min(every, steps - done)
            eng.run(m, first=done == 0)
            done += m
            out.append(np.hstack([eng.gather("f"), eng.gather("torque")]))
    finally:
        eng.close()
    return np.array(out)


__all__ = ["PULL_OFF_STEPS", "force_at_overlap", "PullOff", "pull_off", "BinaryImpact", "impact", "PairImpact",
           "pairs_impact", "THREE_BODY", "three_body_forces"]
