"""When has a wall impact's outcome settled? A rule on DEM states (reduced units: d = 1, m = 1, time sqrt(d/g);
the wall is the plane z = 0). The narrative of why each test is there: ``docs/impact.md``."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import check_int, check_real
from ..laws import ContactModel
from .fragments import TOUCH_TOLERANCE, Fragments, contact_link_distance, find_fragments
from .material import Material
from .state import SphereState
from .timestep import check_speed

#: A fragment touching the wall rests when its normal centre-of-mass speed is below this fraction of v0.
REST_SPEED = 0.05
#: Consecutive checks with the same settled state that end a run.
WINDOW = 3
#: The collision-course horizon is this many times the elapsed time (what a run three times as long would see).
HORIZON_FACTOR = 2.0
#: Row block of the pairwise fragment-encounter test (keeps the pair arrays small at thousands of fragments).
_BLOCK = 512


def kinetic_energy(mass: float, radii: np.ndarray, v: np.ndarray, omega: np.ndarray, members=slice(None)) -> float:
    """Translational plus rotational kinetic energy (m g d) of solid spheres ``members`` of equal ``mass``.

    Parameters
    ----------
    mass : float
        Mass of one sphere, m.
    radii : ndarray, shape (N,)
        Sphere radii, d.
    v, omega : ndarray, shape (N, 3)
        Velocities (d/sqrt(d/g)) and angular velocities (1/sqrt(d/g)).
    members : index, optional
        Which spheres (default all).
    """
    inertia = 0.4 * mass * radii[members] ** 2  # solid spheres
    return float(0.5 * mass * np.sum(v[members] ** 2) + 0.5 * np.sum(inertia[:, None] * omega[members] ** 2))


def fragment_motion(x: np.ndarray, v: np.ndarray, radii: np.ndarray,
                    labels: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Centre of mass (d), centre-of-mass velocity (d/sqrt(d/g)) and bounding radius about the centre of mass (d,
    farthest sphere surface) of each fragment ``labels`` (0 .. K-1) of identical-mass spheres; arrays of K rows."""
    k = int(labels.max()) + 1
    count = np.bincount(labels, minlength=k).astype(float)
    com = np.stack([np.bincount(labels, x[:, i], k) for i in range(3)], axis=1) / count[:, None]
    vel = np.stack([np.bincount(labels, v[:, i], k) for i in range(3)], axis=1) / count[:, None]
    reach = np.zeros(k)
    np.maximum.at(reach, labels, np.linalg.norm(x - com[labels], axis=1) + radii)
    return com, vel, reach


def on_collision_course(x: np.ndarray, v: np.ndarray, radii: np.ndarray, labels: np.ndarray, free: np.ndarray,
                        link: float, horizon: float) -> bool:
    """Whether a free fragment and any other fragment come within ``link`` of each other before ``horizon``.

    Parameters
    ----------
    x, v : ndarray, shape (N, 3)
        Sphere positions (d) and velocities (d/sqrt(d/g)); identical masses.
    radii : ndarray, shape (N,)
        Radii, d.
    labels : ndarray of int, shape (N,)
        Fragment of each sphere.
    free : ndarray of bool, shape (n_fragments,)
        Fragments not touching the wall.
    link : float
        Bond distance, d.
    horizon : float
        Look-ahead time, sqrt(d/g).

    Notes
    -----
    Judged on bounding spheres about the centres of mass moving at the centre-of-mass velocities. Free fragments
    move so (no gravity; a bounding sphere about the centre of mass contains the fragment whatever its rotation),
    so False means the list of ejected fragments is final. :func:`collision_witness` gives the pair.
    """
    return collision_witness(x, v, radii, labels, free, link, horizon) is not None


def collision_witness(x: np.ndarray, v: np.ndarray, radii: np.ndarray, labels: np.ndarray, free: np.ndarray,
                      link: float, horizon: float, hint: tuple | None = None) -> tuple | None:
    """A pair of spheres (indices) of two fragments on collision course (:func:`on_collision_course`, same
    arguments and units), or None.

    ``hint``, a pair this returned for an earlier state of the same run, is tested first: fragments on course
    usually stay so until they meet, so a run's repeated checks rarely need the full pairwise test (K^2 fragment
    pairs, the cost of a check once thousands of fragments fly).
    """
    k = int(labels.max()) + 1
    com, vel, reach = fragment_motion(x, v, radii, labels)
    first = np.full(k, -1)
    first[labels[::-1]] = np.arange(len(labels))[::-1]  # one sphere of each fragment names it
    if hint is not None and labels[hint[0]] != labels[hint[1]]:
        rows, col = np.array([labels[hint[0]]]), labels[hint[1]]
        if paths_meet(com, vel, reach, rows, np.array([col]), link, horizon, free[rows, None] | free[col])[0, 0]:
            return int(hint[0]), int(hint[1])
    for lo in range(0, k, _BLOCK):
        rows = np.arange(lo, min(lo + _BLOCK, k))
        meet = paths_meet(com, vel, reach, rows, np.arange(k), link, horizon, free[rows, None] | free[None, :])
        if meet.any():
            i, j = np.argwhere(meet)[0]
            return int(first[rows[i]]), int(first[j])
    return None


def paths_meet(com: np.ndarray, vel: np.ndarray, reach: np.ndarray, rows: np.ndarray, cols: np.ndarray, link: float,
               horizon: float, pairs: np.ndarray | None = None, now: bool = False) -> np.ndarray:
    """Whether fragment ``rows[i]`` and fragment ``cols[j]`` come closer than their reaches + ``link``.

    Bounding spheres (centres ``com``, d, moving at ``vel``, d/sqrt(d/g), radii ``reach``, d; rows of
    :func:`fragment_motion`) on straight paths, at a time in (0, ``horizon``] (sqrt(d/g); ``inf`` allowed), or also
    now (t = 0) if ``now``. A fragment never meets itself; ``pairs`` (bool, (len(rows), len(cols))) limits the test
    to those pairs.

    Returns
    -------
    ndarray of bool, shape (len(rows), len(cols))
    """
    r = com[None, cols, :] - com[rows, None, :]
    w = vel[None, cols, :] - vel[rows, None, :]
    rw, ww = np.einsum("ijk,ijk->ij", r, w), np.einsum("ijk,ijk->ij", w, w)
    allowed = rows[:, None] != cols[None, :]
    if pairs is not None:
        allowed &= pairs
    limit = reach[rows, None] + reach[None, cols] + link
    closing = (rw < 0) & (ww > 0) & allowed  # only closing pairs come closer than they are now
    meet = np.linalg.norm(r, axis=2) < limit if now else np.zeros_like(closing)
    meet &= allowed
    if closing.any():
        i, j = np.nonzero(closing)
        t = np.minimum(-rw[i, j] / ww[i, j], horizon)
        closest = np.linalg.norm(r[i, j] + w[i, j] * t[:, None], axis=1)
        meet[i, j] |= (t > 0) & (closest < limit[i, j])
    return meet


@dataclass(frozen=True)
class SettleState:
    """One check of a DEM state, as :meth:`SettleRule.classify` returns it.

    Attributes
    ----------
    settled : bool
        Whether the state passes the settle test.
    ejected : tuple of int
        Sizes of the fragments leaving the wall, ascending, spheres.
    on_wall : int
        Spheres in fragments resting on the wall, count.
    fragments : Fragments
        The fragments found (link distance of the rule, d).
    """
    settled: bool
    ejected: tuple
    on_wall: int
    fragments: Fragments


class SettleRule:
    """Decides, check by check, when a cluster-wall impact has settled.

    A fragment is *leaving* (receding, not touching the wall; or drifting back onto a wall without adhesion that
    it cannot stick to: a monomer, or less kinetic energy than one pair bond takes to break) or *resting*
    (touching, normal speed below ``rest_speed`` x v0; or landing on an adhesive wall so slowly that no sphere of
    it can arrive faster than V_s(wall)/sqrt(N)). A state is settled when every fragment is one of the two and no
    two fragments are on course to meet within :data:`HORIZON_FACTOR` times the elapsed time; the run is over when
    ``window`` consecutive checks give the same settled (ejected sizes, spheres on the wall).

    Parameters
    ----------
    material : Material
        Spheres (DEM reduced units).
    law : ContactModel
        Their contact law.
    radii : ndarray
        Sphere radii, d.
    velocity : float
        Impact speed v0, d/sqrt(d/g).
    wall_adhesion : bool
        Whether the wall is adhesive (JKR) or not.
    max_time : float
        The run's time limit, sqrt(d/g) (caps the collision-course horizon).
    rest_speed : float
        Fraction of v0 below which a touching fragment rests.
    window : int
        Consecutive equal settled checks that end the run.

    Notes
    -----
    V_s(wall) is the elastic sticking speed, sqrt(2 W / m*) with m* = N m for a fragment of N spheres (Thornton &
    Ning, Powder Technol. 99 (1998) 154); damping only lowers a rebound, so slower arrivals stick.
    """

    def __init__(self, material: Material, law: ContactModel, radii: np.ndarray, velocity: float,
                 wall_adhesion: bool, max_time: float, rest_speed: float = REST_SPEED, window: int = WINDOW):
        self.radii, self.mass = np.asarray(radii, dtype=float), material.mass
        self.v0 = check_speed("velocity", velocity)
        self.max_time = check_real("max_time", max_time, 0.0, None, lo_open=True)
        self.rest_speed = check_real("rest_speed", rest_speed, 0.0, 1.0)
        self.window = check_int("window", window, 1, 10_000)
        self.link = contact_link_distance(material, law.normal.model)
        wall = law.normal if wall_adhesion else law.without_adhesion().normal
        self.wall_link = wall.link_distance(material.wall_contact())
        self.v_stick = wall.sticking_velocity(material.wall_contact()) if self.wall_link > 0 else 0.0
        self.bond_work = law.normal.work_to_separate(material.pair_contact())
        self.history: list = []
        self.last: SettleState | None = None  # the state of the last update
        self._witness: tuple | None = None  # the last pair of spheres found on collision course

    def touching(self, x: np.ndarray, members=slice(None)) -> bool:
        """Whether any sphere ``members`` is within the wall's contact range.

        Parameters
        ----------
        x : ndarray, shape (N, 3)
            Sphere positions, d (the wall is the plane z = 0).
        members : index, optional
            Which spheres (default all).

        Returns
        -------
        bool
            True if some sphere's lowest point z - r is at most the wall's link distance (the JKR detachment
            distance on an adhesive wall with a cohesive law, else 0) + ``TOUCH_TOLERANCE`` (1e-6 d) above the wall.
        """
        return bool(np.any(self.touching_spheres(x, members)))

    def touching_spheres(self, x: np.ndarray, members=slice(None)) -> np.ndarray:
        """Per sphere ``members`` (positions ``x``, d), whether it is within the wall's contact range (as
        :meth:`touching`)."""
        return x[members, 2] - self.radii[members] <= self.wall_link + TOUCH_TOLERANCE

    def _classes(self, state: SphereState, frag: Fragments) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(leaving, resting, free): boolean arrays over the fragments of ``frag`` (class docstring), per-fragment
        sums by ``np.bincount``."""
        x, v, w = state.positions, state.velocities, state.omegas
        labels, k = frag.labels, frag.n_fragments
        size = frag.sizes.astype(float)
        vel = np.stack([np.bincount(labels, v[:, i], k) for i in range(3)], axis=1) / size[:, None]
        vz = vel[:, 2]
        touching = np.bincount(labels, self.touching_spheres(x), k) > 0
        drifting = ~touching & (-self.rest_speed * self.v0 <= vz) & (vz < 0)
        landing = returning = np.zeros(k, dtype=bool)
        if self.wall_link > 0:  # bound on the normal speed any of its spheres can arrive with: COM plus rotation
            spread = np.zeros(k)
            np.maximum.at(spread, labels, np.linalg.norm(v - vel[labels], axis=1))
            landing = drifting & (-vz + spread < self.v_stick / np.sqrt(size))
        else:
            inertia = 0.4 * self.mass * self.radii ** 2  # solid spheres, as kinetic_energy
            energy = 0.5 * self.mass * np.bincount(labels, np.einsum("ij,ij->i", v, v), k) + \
                0.5 * np.bincount(labels, inertia * np.einsum("ij,ij->i", w, w), k)
            returning = drifting & ((frag.sizes == 1) | (energy < self.bond_work))
        resting = (touching & (np.abs(vz) <= self.rest_speed * self.v0)) | landing
        return ((vz > 0) & ~touching) | returning, resting, ~touching

    def classify(self, state: SphereState) -> SettleState:
        """The settle test on one state.

        Parameters
        ----------
        state : SphereState
            Positions (d), velocities (d/sqrt(d/g)), angular velocities (1/sqrt(d/g)) of every sphere and the
            elapsed time (sqrt(d/g): it sets the collision-course horizon min(max_time - t, HORIZON_FACTOR t)).

        Returns
        -------
        SettleState
            The state's verdict, ejected sizes, spheres on the wall and fragments.
        """
        x, v, t = state.positions, state.velocities, state.time
        frag = find_fragments(x, self.radii, self.link)
        leaving, resting, free = self._classes(state, frag)
        settled = bool(np.all(leaving | resting))
        if settled and frag.n_fragments > 1:
            horizon = min(self.max_time - t, HORIZON_FACTOR * t)
            self._witness = collision_witness(x, v, self.radii, frag.labels, free, self.link, horizon,
                                              self._witness)
            settled = self._witness is None
        ejected = tuple(sorted(int(n) for n in frag.sizes[leaving]))
        on_wall = int(frag.sizes[resting].sum())
        return SettleState(settled, ejected, on_wall, frag)

    def surely_unsettled(self, state: SphereState) -> bool:
        """Whether ``state`` fails the settle test for certain, decided without its fragments (O(N), no neighbour
        search): the mean normal velocity of all spheres (d/sqrt(d/g)) is below -``rest_speed`` x v0.

        Every settled fragment moves at vz >= -rest_speed v0 (leaving: vz > 0 or drifting back slower than that;
        resting: |vz| <= rest_speed v0), and equal masses make the mean over spheres the size-weighted mean over
        fragments; so a faster mean approach means some fragment is neither leaving nor resting. A margin of
        1e-9 v0 keeps round-off on the side of running the full test.
        """
        vz = float(np.mean(state.velocities[:, 2]))
        return vz < -(self.rest_speed + 1e-9) * self.v0

    def update(self, state: SphereState) -> bool:
        """Record one check in ``history``; True once the last ``window`` checks are settled and equal (the same
        ejected sizes and spheres on the wall). A state :meth:`surely_unsettled` is recorded as unsettled without
        finding its fragments (``last`` is then None); any other gets the full test (:meth:`classify`)."""
        if self.surely_unsettled(state):
            self.last = None
            self.history.append(None)
            return False
        verdict = self.last = self.classify(state)
        self.history.append((verdict.ejected, verdict.on_wall) if verdict.settled else None)
        last = self.history[-self.window:]
        return len(last) == self.window and last[-1] is not None and all(h == last[-1] for h in last)

    def reason(self, check_interval: float) -> str:
        """The stop reason of a settled run whose checks came every ``check_interval`` contact times."""
        return (f"settled: ejected fragments and spheres on the wall unchanged for {self.window} checks "
                f"({self.window * check_interval:g} contact times), every fragment leaving the wall or on it, "
                f"none on course to meet another within twice the elapsed time")


__all__ = ["REST_SPEED", "WINDOW", "HORIZON_FACTOR", "SettleRule", "SettleState", "kinetic_energy",
           "fragment_motion", "on_collision_course", "collision_witness", "paths_meet"]
