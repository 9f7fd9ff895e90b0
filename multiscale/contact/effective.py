"""Effective radius, modulus and mass of a contact, with LAMMPS GRANULAR's mixing rules.

Everything is in one consistent unit system chosen by the caller (SI, or the DEM reduced units of
:mod:`multiscale.units`). ``gamma`` is the surface energy per surface, as in LAMMPS's ``jkr``/``dmt`` coefficient.
Background: ``docs/contact.md``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import check_real


def _material(prefix: str, E, nu, R, m):
    return (check_real(f"{prefix}youngs_modulus", E, 0.0, None, lo_open=True),
            check_real(f"{prefix}poisson", nu, -1.0, 0.5, lo_open=True, hi_open=True),
            check_real(f"{prefix}radius", R, 0.0, None, lo_open=True),
            check_real(f"{prefix}mass", m, 0.0, None, lo_open=True))


@dataclass(frozen=True)
class Contact:
    """Effective properties of one contact (consistent units).

    ``sphere_radius``, ``youngs_modulus``, ``poisson`` and ``density`` are those of the (first) sphere, for its
    Rayleigh time (:func:`multiscale.contact.rayleigh_time`).

    Attributes
    ----------
    radius : float
        Effective radius R* = R1 R2 / (R1 + R2), or R for a sphere on a flat wall; length, consistent units.
    modulus : float
        Effective Young's modulus E* (Johnson, *Contact Mechanics*, 1985, sec. 4.2); stress, consistent units.
    shear_modulus : float
        Effective shear modulus G* of Mindlin's tangential stiffness k_t = 8 G* a, with LAMMPS's mixing
        1 / sum 2 (2 - nu)(1 + nu) / E; stress, consistent units.
    mass : float
        Effective mass m* = m1 m2 / (m1 + m2), or m on a wall; mass, consistent units.
    sphere_radius : float
        Radius R of the (first) sphere; length, consistent units.
    youngs_modulus : float
        Young's modulus of the (first) sphere; stress, consistent units.
    poisson : float
        Poisson's ratio of the (first) sphere; dimensionless.
    density : float
        Mass density of the (first) sphere, m / (4/3 pi R^3); mass per volume, consistent units.
    gamma : float
        Surface energy per surface (the work of adhesion is w = 2 gamma); energy per area, consistent units.
    kind : str
        ``"sphere-sphere"`` or ``"sphere-wall"``.
    """
    radius: float
    modulus: float
    shear_modulus: float
    mass: float
    sphere_radius: float
    youngs_modulus: float
    poisson: float
    density: float
    gamma: float = 0.0
    kind: str = "sphere-sphere"

    @property
    def work_of_adhesion(self) -> float:
        """Work of adhesion w = 2 gamma (Dupre), energy per area, consistent units."""
        return 2.0 * self.gamma


def sphere_sphere(youngs_modulus: float, poisson: float, radius: float, mass: float, gamma: float = 0.0,
                  youngs_modulus2: float | None = None, poisson2: float | None = None, radius2: float | None = None,
                  mass2: float | None = None) -> Contact:
    """Contact of two spheres; the second sphere defaults to the first.

    Parameters
    ----------
    youngs_modulus : float
        Young's modulus E1 of the first sphere, > 0; stress, consistent units.
    poisson : float
        Poisson's ratio nu1 of the first sphere, in (-1, 0.5); dimensionless.
    radius : float
        Radius R1 of the first sphere, > 0; length, consistent units.
    mass : float
        Mass m1 of the first sphere, > 0; mass, consistent units.
    gamma : float, optional
        Surface energy per surface, >= 0 (w = 2 gamma); energy per area, consistent units.
    youngs_modulus2 : float or None, optional
        Young's modulus E2 of the second sphere (default: E1); stress, consistent units.
    poisson2 : float or None, optional
        Poisson's ratio nu2 of the second sphere (default: nu1); dimensionless.
    radius2 : float or None, optional
        Radius R2 of the second sphere (default: R1); length, consistent units.
    mass2 : float or None, optional
        Mass m2 of the second sphere (default: m1); mass, consistent units.

    Returns
    -------
    Contact
        The effective properties, ``kind="sphere-sphere"``.

    Raises
    ------
    multiscale.errors.ParameterError
        If a parameter is not a finite number in its range.

    Notes
    -----
    E* = 1 / ((1 - nu1^2) / E1 + (1 - nu2^2) / E2) and G* = 1 / (2 (2 - nu1)(1 + nu1) / E1 + 2 (2 - nu2)(1 + nu2) / E2)
    (LAMMPS GRANULAR mixing), R* = R1 R2 / (R1 + R2), m* = m1 m2 / (m1 + m2).
    """
    E1, nu1, R1, m1 = _material("", youngs_modulus, poisson, radius, mass)
    E2, nu2, R2, m2 = _material("second_", E1 if youngs_modulus2 is None else youngs_modulus2,
                                nu1 if poisson2 is None else poisson2, R1 if radius2 is None else radius2,
                                m1 if mass2 is None else mass2)
    gamma = check_real("surface_energy", gamma, 0.0, None)
    e_star = 1.0 / ((1 - nu1 ** 2) / E1 + (1 - nu2 ** 2) / E2)
    g_star = 1.0 / (2 * (2 - nu1) * (1 + nu1) / E1 + 2 * (2 - nu2) * (1 + nu2) / E2)
    density = m1 / (4.0 / 3.0 * math.pi * R1 ** 3)
    return Contact(R1 * R2 / (R1 + R2), e_star, g_star, m1 * m2 / (m1 + m2), R1, E1, nu1, density, gamma)


def sphere_wall(youngs_modulus: float, poisson: float, radius: float, mass: float, gamma: float = 0.0) -> Contact:
    """A sphere on a flat rigid-positioned wall as LAMMPS ``fix wall/gran`` models it.

    Parameters
    ----------
    youngs_modulus : float
        Young's modulus E of the sphere (and, for LAMMPS, of the wall), > 0; stress, consistent units.
    poisson : float
        Poisson's ratio nu of the sphere, in (-1, 0.5); dimensionless.
    radius : float
        Sphere radius R, > 0; length, consistent units.
    mass : float
        Sphere mass m, > 0; mass, consistent units.
    gamma : float, optional
        Surface energy per surface, >= 0 (w = 2 gamma); energy per area, consistent units.

    Returns
    -------
    Contact
        The effective properties, ``kind="sphere-wall"``.

    Raises
    ------
    multiscale.errors.ParameterError
        If a parameter is not a finite number in its range.

    Notes
    -----
    LAMMPS uses E* = E / (2 (1 - nu^2)) and G* = E / (4 (2 - nu)(1 + nu)) for the wall (``mix_stiffnessE_wall``):
    the wall has the sphere's own elastic properties, it is not infinitely stiff. R* = R, m* = m.
    """
    E, nu, R, m = _material("", youngs_modulus, poisson, radius, mass)
    gamma = check_real("surface_energy", gamma, 0.0, None)
    density = m / (4.0 / 3.0 * math.pi * R ** 3)
    return Contact(R, E / (2 * (1 - nu ** 2)), E / (4 * (2 - nu) * (1 + nu)), m, R, E, nu, density, gamma,
                   "sphere-wall")


__all__ = ["Contact", "sphere_sphere", "sphere_wall"]
