"""Effective radius, modulus and mass of a contact, with LAMMPS GRANULAR's mixing rules (consistent units)."""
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

    radius: R* = R1 R2 / (R1 + R2), or R for a sphere on a flat wall; modulus: E* (Johnson, *Contact Mechanics*,
    1985, sec. 4.2); shear_modulus: G* of Mindlin's tangential stiffness k_t = 8 G* a (LAMMPS mixing
    1 / sum 2 (2 - nu)(1 + nu) / E); mass: m* = m1 m2 / (m1 + m2), or m on a wall; sphere_radius,
    youngs_modulus, poisson, density: those of the (first) sphere, for its Rayleigh time; gamma: surface energy per
    surface (w = 2 gamma).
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
        """w = 2 gamma (Dupre)."""
        return 2.0 * self.gamma


def sphere_sphere(youngs_modulus: float, poisson: float, radius: float, mass: float, gamma: float = 0.0,
                  youngs_modulus2: float | None = None, poisson2: float | None = None, radius2: float | None = None,
                  mass2: float | None = None) -> Contact:
    """Contact of two spheres; the second defaults to the first. E* = 1 / ((1-nu1^2)/E1 + (1-nu2^2)/E2)."""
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

    LAMMPS uses E* = E / (2 (1 - nu^2)) and G* = E / (4 (2 - nu)(1 + nu)) for the wall (``mix_stiffnessE_wall``):
    the wall has the sphere's own elastic properties, it is not infinitely stiff. R* = R, m* = m.
    """
    E, nu, R, m = _material("", youngs_modulus, poisson, radius, mass)
    gamma = check_real("surface_energy", gamma, 0.0, None)
    density = m / (4.0 / 3.0 * math.pi * R ** 3)
    return Contact(R, E / (2 * (1 - nu ** 2)), E / (4 * (2 - nu) * (1 + nu)), m, R, E, nu, density, gamma,
                   "sphere-wall")
