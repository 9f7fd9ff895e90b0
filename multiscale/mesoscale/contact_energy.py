"""Contact potential energy of a DEM configuration: the elastic and adhesive energy of every normal contact, which
LAMMPS GRANULAR does not tally (DEM reduced units: lengths d, energies m g d; the wall is the plane z = ``wall.z``).
With it the energy budget of a run closes: kinetic + contact energy only falls, by damping and by the hysteresis W
that LAMMPS's JKR loses at each detachment. Each normal model's energy is its registry class's
(:meth:`multiscale.laws.NormalModel.energy`).

Which pairs count: a contact exists from delta > 0 down to the model's detachment overlap (JKR: delta_c < 0;
Hertz, DMT: 0), but whether a pair at delta_c < delta <= 0 is bonded depends on its history, which a configuration
does not hold. ``tension=False`` counts overlapping pairs only (exact at the start of a run: nothing in tension is
bonded); ``tension=True`` is the package's link rule (:func:`multiscale.mesoscale.fragments.link_pairs` at the
detachment distance, as fragments and the settle rule count bonds), which can only over-count: the uncertain part
is :attr:`ContactEnergy.tensile`. Tangential, rolling and twisting springs also store energy (>= 0) with a history
no configuration gives: not counted, so a dissipated energy can only look larger, never negative.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..contact import Contact, sphere_sphere, sphere_wall
from ..errors import ParameterError
from ..laws import ContactModel, FlatWall, NormalModel
from .fragments import link_pairs, pair_overlaps

@dataclass(frozen=True)
class ContactEnergy:
    """Contact potential energy of one configuration, DEM reduced units (energies in m g d).

    Attributes
    ----------
    pairs : float
        Sum of U over the bonded sphere-sphere contacts, m g d.
    wall : float
        Sum of U over the bonded sphere-wall contacts, m g d (0 without a wall).
    n_pairs : int
        Bonded sphere-sphere contacts counted, count.
    n_wall : int
        Bonded sphere-wall contacts counted, count.
    tensile : float
        Part of ``pairs`` + ``wall`` in contacts held in tension (delta <= 0, JKR with ``tension=True`` only): what
        the link rule may have counted for pairs that were not bonded, >= 0, m g d.
    n_tensile : int
        Contacts counted in tension, count.
    total : float
        ``pairs`` + ``wall``, m g d (property).
    """
    pairs: float
    wall: float
    n_pairs: int
    n_wall: int
    tensile: float
    n_tensile: int

    @property
    def total(self) -> float:
        """Total contact energy ``pairs`` + ``wall``, m g d."""
        return self.pairs + self.wall


def _bonded_energy(normal: NormalModel, contact: Contact, overlap: np.ndarray, tension: bool) -> tuple:
    """(energy, count, energy in tension, count in tension) of the contacts bonded among ``overlap`` (d), m g d."""
    floor = normal.detach_overlap(contact) if tension else 0.0
    d = overlap[overlap > floor]
    if not len(d):
        return 0.0, 0, 0.0, 0
    u = np.asarray(normal.energy(contact, d), dtype=float)
    pulled = d <= 0
    return float(u.sum()), len(d), float(u[pulled].sum()), int(pulled.sum())


def _pair_contact(normal: NormalModel, r1: float, r2: float) -> Contact:
    """Sphere-sphere contact of radii r1, r2 (d) under ``normal``; the mass (1 m) does not enter the energy."""
    return sphere_sphere(normal.youngs_modulus, normal.poisson, r1, 1.0, normal.surface_energy, radius2=r2)


def _pair_energies(x: np.ndarray, r: np.ndarray, normal: NormalModel, tension: bool) -> tuple:
    """Sphere-sphere part of :func:`contact_energy`: pairs found by :func:`link_pairs`, grouped by radii."""
    reach = 0.0
    if tension:  # the detachment distance grows with R*: search at the largest one
        reach = normal.link_distance(_pair_contact(normal, r.max(), r.max()))
    pairs = link_pairs(x, r, reach)
    if not len(pairs):
        return 0.0, 0, 0.0, 0
    overlap = pair_overlaps(x, r, pairs)
    radii, group = np.unique(np.sort(r[pairs], axis=1), axis=0, return_inverse=True)
    parts = [_bonded_energy(normal, _pair_contact(normal, r1, r2), overlap[group.ravel() == k], tension)
             for k, (r1, r2) in enumerate(radii)]
    return tuple(sum(p[i] for p in parts) for i in range(4))


def _wall_energies(x: np.ndarray, r: np.ndarray, wall: FlatWall, tension: bool) -> tuple:
    """Sphere-wall part of :func:`contact_energy`, grouped by radius (the wall's law as :class:`FlatWall` emits it)."""
    normal = wall.law.normal
    overlap = wall.z + r - x[:, 2]
    radii, group = np.unique(r, return_inverse=True)
    parts = [_bonded_energy(normal, sphere_wall(normal.youngs_modulus, normal.poisson, radius, 1.0,
                                                normal.surface_energy), overlap[group.ravel() == k], tension)
             for k, radius in enumerate(radii)]
    return tuple(sum(p[i] for p in parts) for i in range(4))


def contact_energy(positions, radii, law: ContactModel, wall: FlatWall | None = None,
                   tension: bool = True) -> ContactEnergy:
    """Elastic + adhesive energy of every bonded normal contact of a configuration, as LAMMPS would hold them.

    Parameters
    ----------
    positions : array_like, shape (N, 3)
        Sphere centres, d.
    radii : float or array_like of shape (N,)
        Sphere radii > 0, d.
    law : ContactModel
        The run's contact law; its normal model (E in m g/d^2, nu, gamma in m g/d) sets U.
    wall : FlatWall, optional
        The run's flat wall (plane z = ``wall.z``, d), adhesive or not as LAMMPS is told; None: no wall.
    tension : bool, default True
        True: the link rule, JKR contacts in tension count down to the LAMMPS detachment overlap (a state reached
        by a run, whose history the rule approximates); False: overlapping contacts only (the start of a run).
        See the module docstring for which pairs count and why.

    Returns
    -------
    ContactEnergy
        The sphere-sphere and sphere-wall energies (m g d), contact counts and the part held in tension.

    Raises
    ------
    multiscale.errors.ParameterError
        Positions not an (N, 3) array of finite numbers, or a radius <= 0 (:func:`link_pairs`).

    Notes
    -----
    Each contact contributes U(delta) of its normal model with the effective E*, R* of LAMMPS's mixing rules
    (:func:`multiscale.contact.sphere_sphere`, :func:`multiscale.contact.sphere_wall`): Hertz
    U = 8/15 E* R*^(1/2) delta^(5/2) (Johnson 1985, eq. 4.23 integrated), DMT that minus F_c delta (Derjaguin,
    Muller & Toporov 1975), JKR the elastic + surface energy counted from first contact (Johnson, Kendall & Roberts
    1971; :func:`multiscale.contact.jkr_energy`). Every U is zero at delta = 0, where LAMMPS makes a contact, so a
    pair that just touches or just parted adds nothing.
    """
    x = np.asarray(positions, dtype=float)
    if x.ndim != 2 or x.shape[1] != 3:
        raise ParameterError("positions", x.shape, "an (N, 3) array")
    r = np.broadcast_to(np.asarray(radii, dtype=float), (len(x),))
    if not len(x):
        return ContactEnergy(0.0, 0.0, 0, 0, 0.0, 0)
    pair = _pair_energies(x, r, law.normal, tension)
    on_wall = (0.0, 0, 0.0, 0) if wall is None else _wall_energies(x, r, wall, tension)
    return ContactEnergy(pair[0], on_wall[0], pair[1], on_wall[1], pair[2] + on_wall[2], pair[3] + on_wall[3])


__all__ = ["ContactEnergy", "contact_energy"]
