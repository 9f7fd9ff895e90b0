"""Fragments that have left a wall impact for good, and the book-keeping that lets a run drop their spheres (DEM
reduced units: d = 1, m = 1, time sqrt(d/g); the wall is the plane z = 0; no gravity).

A free fragment moves ballistically: its centre of mass at constant velocity, its spheres inside a bounding sphere
about it. Receding from the wall, it has *departed* when (1) its bounding sphere never again comes within the link
distance of that of any other receding free fragment (closest approach of the two straight paths, now included),
and (2) it lies wholly above every sphere of the rest and recedes faster than any of them moves now (which assumes
no sphere of the rest will ever move faster than the fastest does now: contacts on the wall dissipate). Its spheres
are then removed from LAMMPS (``delete_atoms``, ids kept) and carried on as a rigid translation at the centre-of-mass
velocity, with the velocities and spins they left with, so every later check and the final state see all spheres.
Measured against keeping them in ``workflows/benchmarks/time_to_answer.py``.
"""
from __future__ import annotations

import numpy as np

from .settle import fragment_motion, paths_meet
from .state import SphereState

#: Candidates tested at once against every receding fragment (bounds the pair arrays).
_BLOCK = 256
#: Atom ids per LAMMPS ``group`` command when removing spheres.
_IDS_PER_COMMAND = 2000


def departed(x: np.ndarray, v: np.ndarray, radii: np.ndarray, labels: np.ndarray, touching: np.ndarray,
             link: float, known: np.ndarray | None = None) -> np.ndarray:
    """Which fragments have departed (module docstring).

    Parameters
    ----------
    x, v : ndarray, shape (N, 3)
        Sphere positions (d) and velocities (d/sqrt(d/g)); identical masses.
    radii : ndarray, shape (N,)
        Radii, d.
    labels : ndarray of int, shape (N,)
        Fragment of each sphere (0 .. K-1).
    touching : ndarray of bool, shape (K,)
        Fragments within the wall's contact range.
    link : float
        Bond distance, d.
    known : ndarray of bool, shape (K,), optional
        Fragments known to have departed already: not tested again (they stay among the receding fragments the
        others are tested against).

    Returns
    -------
    ndarray of bool, shape (K,)
        True for each departed fragment found now (``known`` ones False); none while nothing touches or
        approaches the wall (LAMMPS then always keeps some spheres, and the run is about to settle).
    """
    com, vel, reach = fragment_motion(x, v, radii, labels)
    receding = ~np.asarray(touching, dtype=bool) & (vel[:, 2] > 0)
    rest = ~receding[labels]
    if not rest.any():  # nothing on or towards the wall: the settle rule ends the run within its window
        return np.zeros(len(com), dtype=bool)
    ok = receding & (True if known is None else ~np.asarray(known, dtype=bool))
    top = float((x[rest, 2] + radii[rest]).max()) + link
    fastest = float(np.linalg.norm(v[rest], axis=1).max())
    ok &= (com[:, 2] - reach > top) & (vel[:, 2] > fastest)  # cheap filter first: few pass it
    others = np.flatnonzero(receding)
    for lo in range(0, len(cand := np.flatnonzero(ok)), _BLOCK):
        rows = cand[lo:lo + _BLOCK]
        meet = paths_meet(com, vel, reach, rows, others, link, np.inf, now=True)
        ok[rows] = ~meet.any(axis=1)
    return ok


class Departures:
    """The spheres a run has removed, carried on ballistically (module docstring).

    Parameters
    ----------
    n : int
        Spheres of the run, count (LAMMPS atom ids 1 .. n).
    """

    def __init__(self, n: int):
        self.gone = np.zeros(n, dtype=bool)
        self._x, self._v, self._w = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3))
        self._drift, self._since = np.zeros((n, 3)), np.zeros(n)

    @property
    def count(self) -> int:
        """Spheres removed so far."""
        return int(self.gone.sum())

    def state(self, eng, t: float) -> SphereState:
        """All n spheres at time ``t`` (sqrt(d/g)): those in LAMMPS from it, ordered by id, the removed ones
        translated at their fragment's centre-of-mass velocity since their removal."""
        if not self.gone.any():
            return SphereState.of(eng, t)
        x, v, w = self._x.copy(), self._v.copy(), self._w.copy()
        x[self.gone] += self._drift[self.gone] * (t - self._since[self.gone])[:, None]
        idx = eng.gather_concat("id", 1, integer=True) - 1
        for name, out in (("x", x), ("v", v), ("omega", w)):
            out[idx] = eng.gather_concat(name)
        return SphereState(x, v, w, t)

    def forces(self, eng) -> np.ndarray:
        """Force on each of the n spheres (m g): from LAMMPS by id, zero on the removed ones (nothing touches
        them: they left for good)."""
        if not self.gone.any():
            return eng.gather("f")
        f = np.zeros_like(self._x)
        idx = eng.gather_concat("id", 1, integer=True) - 1
        f[idx] = eng.gather_concat("f")
        return f

    def remove(self, eng, members: np.ndarray, labels: np.ndarray, state: SphereState) -> None:
        """Remove the spheres ``members`` (bool, shape (n,), of whole fragments ``labels``) from LAMMPS at the
        time of ``state``, keeping their state to carry on."""
        new = np.flatnonzero(members & ~self.gone)
        if not new.size:
            return
        x, v, w = state.positions, state.velocities, state.omegas
        for k in np.unique(labels[new]):
            part = new[labels[new] == k]
            self._drift[part] = v[part].mean(axis=0)
        self._x[new], self._v[new], self._w[new], self._since[new] = x[new], v[new], w[new], state.time
        self.gone[new] = True
        for lo in range(0, new.size, _IDS_PER_COMMAND):
            eng.command("group departed id " + " ".join(str(int(i) + 1) for i in new[lo:lo + _IDS_PER_COMMAND]))
        eng.command("delete_atoms group departed compress no", "group departed clear")


__all__ = ["departed", "Departures"]
