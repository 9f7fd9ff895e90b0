"""The spheres of a DEM run at one time: the one object a wall impact's loop reads from LAMMPS at each check and
hands to the settle rule, the departures book and the step follower (DEM reduced units: positions d, velocities
d/sqrt(d/g), angular velocities 1/sqrt(d/g), time sqrt(d/g))."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SphereState:
    """Positions, velocities and angular velocities of every sphere (arrays of shape (N, 3), in sphere-id order) at
    ``time``.

    Attributes
    ----------
    positions : numpy.ndarray
        Sphere centres, d.
    velocities : numpy.ndarray
        d/sqrt(d/g).
    omegas : numpy.ndarray
        Angular velocities, 1/sqrt(d/g).
    time : float
        Elapsed time of the run, sqrt(d/g).
    """
    positions: np.ndarray
    velocities: np.ndarray
    omegas: np.ndarray
    time: float = 0.0

    def __len__(self) -> int:
        return len(self.positions)

    def select(self, members) -> SphereState:
        """The state of the spheres ``members`` (an index or boolean mask) only."""
        return SphereState(self.positions[members], self.velocities[members], self.omegas[members], self.time)

    @classmethod
    def of(cls, eng, time: float) -> SphereState:
        """Every sphere of a DEM engine (:class:`multiscale.lammps.Engine`, atoms by id) at ``time``."""
        return cls(eng.gather("x"), eng.gather("v"), eng.gather("omega"), time)


__all__ = ["SphereState"]
