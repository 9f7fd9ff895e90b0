"""Particle material in DEM reduced units (lengths in d, masses in m, time in sqrt(d/g)), its conversion from SI, and
two stiffness-softening rules: the report's (its section 3.1, eq. 21: E and gamma divided alike, speeds scaled) and
one at fixed impact speed (E/s, gamma s^(-2/5)).

Background: ``docs/dem.md``.
"""
from __future__ import annotations

import math

from dataclasses import asdict, dataclass, field, replace

from ..contact import Contact, sphere_sphere, sphere_wall
from ..errors import ParameterError, check_real
from ..laws import MATERIAL_PARAMETERS, ContactModel
from ..units import DEMUnits


@dataclass(frozen=True)
class Material:
    """Elastic and adhesive properties of identical spheres, in DEM reduced units (d = 1, m = 1, t = sqrt(d/g)).

    Attributes
    ----------
    youngs_modulus : float
        Young's modulus E > 0, in m g/d^2 (reduced stress).
    poisson : float
        Poisson ratio nu in (-1, 0.5) (dimensionless).
    surface_energy : float, default 0.0
        Surface energy gamma >= 0 per surface (work of adhesion w = 2 gamma), in m g/d.
    diameter : float, default 1.0
        Sphere diameter, in d.
    mass : float, default 1.0
        Sphere mass, in m.
    softening : dict
        Every factor applied since the physical values (see :func:`soften` and :func:`soften_at_fixed_speed`):
        dimensionless multipliers ``factor``, ``youngs_modulus``, ``surface_energy``, ``force``, ``velocity``,
        ``time``, ``damping`` (and ``energy`` for :func:`soften`) and the ``rule`` in words; empty if unsoftened.
    si : dict
        The SI origin if the material came from :func:`from_si` (``youngs_modulus_Pa``, ``poisson``,
        ``surface_energy_J_m2``, ``units``: :meth:`multiscale.units.DEMUnits.describe`); empty otherwise.
    radius : float
        Sphere radius d/2, in d (property).

    Raises
    ------
    ParameterError
        A field is out of its range (checked on construction).
    """
    youngs_modulus: float
    poisson: float
    surface_energy: float = 0.0
    diameter: float = 1.0
    mass: float = 1.0
    softening: dict = field(default_factory=dict)
    si: dict = field(default_factory=dict)

    def __post_init__(self):
        for p in MATERIAL_PARAMETERS:  # declared once (multiscale.laws), with the hand-off's units and ranges
            p.check(getattr(self, p.name))

    @property
    def radius(self) -> float:
        """Sphere radius, half the diameter, in d."""
        return 0.5 * self.diameter

    @property
    def density(self) -> float:
        """Sphere density rho = 6 m / (pi d^3), in m/d^3 (1.91 for d = m = 1)."""
        return 6.0 * self.mass / (math.pi * self.diameter ** 3)

    def pair_contact(self) -> Contact:
        """Effective contact of two of these spheres (:func:`multiscale.contact.sphere_sphere`).

        Returns
        -------
        multiscale.contact.Contact
            In DEM reduced units: R* = R/2 (d), E* = E / (2 (1 - nu^2)) (m g/d^2), m* = m/2 (m), gamma (m g/d).
        """
        return sphere_sphere(self.youngs_modulus, self.poisson, self.radius, self.mass, self.surface_energy)

    def wall_contact(self, adhesive: bool = True) -> Contact:
        """Effective contact of one sphere with a LAMMPS ``wall/gran`` wall (:func:`multiscale.contact.sphere_wall`).

        Parameters
        ----------
        adhesive : bool, default True
            Give the wall contact the material's surface energy; False: gamma = 0.

        Returns
        -------
        multiscale.contact.Contact
            In DEM reduced units: R* = R (d), E* = E / (2 (1 - nu^2)) as LAMMPS mixes it for a wall (m g/d^2),
            m* = m (m), gamma (m g/d) or 0.
        """
        return sphere_wall(self.youngs_modulus, self.poisson, self.radius, self.mass,
                           self.surface_energy if adhesive else 0.0)

    def to_dict(self) -> dict:
        """The material as a plain dict.

        Returns
        -------
        dict
            Every field (:func:`dataclasses.asdict`), in DEM reduced units.
        """
        return asdict(self)


def from_si(youngs_modulus: float, poisson: float, surface_energy: float, diameter: float, density: float,
            gravity: float | None = None) -> Material:
    """Material from SI values, in the reduced units of :class:`multiscale.units.DEMUnits`.

    Parameters
    ----------
    youngs_modulus : float
        Young's modulus E > 0, in Pa.
    poisson : float
        Poisson ratio nu in (-1, 0.5) (dimensionless).
    surface_energy : float
        Surface energy gamma >= 0 per surface, in J/m^2.
    diameter : float
        Sphere diameter d > 0, in m: the reduced length unit.
    density : float
        Particle density rho > 0, in kg/m^3: fixes the reduced mass unit m = rho pi d^3 / 6.
    gravity : float, optional
        g > 0, in m/s^2, fixing the reduced time unit sqrt(d/g); default standard gravity.

    Returns
    -------
    Material
        d = 1, m = 1, E in m g/d^2, gamma in m g/d; ``si`` records the SI values and the units.

    Raises
    ------
    ParameterError
        An input is out of its range (every input is checked first).
    """
    E = check_real("youngs_modulus", youngs_modulus, 0.0, None, lo_open=True)
    nu = check_real("poisson", poisson, -1.0, 0.5, lo_open=True, hi_open=True)
    gamma = check_real("surface_energy", surface_energy, 0.0, None)
    units = DEMUnits(diameter, density) if gravity is None else DEMUnits(diameter, density, gravity)
    return Material(youngs_modulus=units.to_reduced(E, "stress"), poisson=nu,
                    surface_energy=units.to_reduced(gamma, "surface_energy"),
                    si=dict(youngs_modulus_Pa=E, poisson=nu, surface_energy_J_m2=gamma, units=units.describe()))


def soften(material: Material, factor: float) -> Material:
    """The report's softening: E and gamma both divided by ``factor`` s, impact speeds to be scaled by s^(-1/2).

    Parameters
    ----------
    material : Material
        Material in DEM reduced units, physical or already softened by this rule.
    factor : float
        Softening factor s in [1, 1e12] (dimensionless).

    Returns
    -------
    Material
        E/s (m g/d^2) and gamma/s (m g/d); ``softening`` records the factors multiplied onto any earlier softening:
        ``factor``, E, gamma, force and energy x 1/s, ``velocity`` and ``damping`` x s^(-1/2), ``time`` x s^(1/2).

    Raises
    ------
    ParameterError
        ``factor`` is outside [1, 1e12].

    Notes
    -----
    Keeps gamma / k_n (k_n proportional to E) at its physical value (the report's section 3.1): the contact's length
    scales (a0/R, delta0, the pull-off overlap, all functions of gamma/E) are unchanged, forces and the adhesion
    energy W scale as 1/s, so impact speeds must scale as s^(-1/2) to keep W / (m v^2) (the report's eq. 21) and
    times (contact time, sticking dynamics) as s^(1/2). The viscoelastic damping coefficient eta_n0 must be
    multiplied by s^(-1/2) (``softening['damping']``) for the similarity to hold. Derivation: ``docs/dem.md``.
    """
    s = check_real("factor", factor, 1.0, 1e12)
    previous = material.softening.get("factor", 1.0)
    total = previous * s
    record = {"factor": total, "youngs_modulus": 1.0 / total, "surface_energy": 1.0 / total, "force": 1.0 / total,
              "energy": 1.0 / total, "velocity": total ** -0.5, "time": total ** 0.5, "damping": total ** -0.5,
              "rule": "E/s, gamma/s (gamma/k_n kept), v s^-1/2 (adhesion/kinetic kept, report eq. 21), t s^1/2"}
    return replace(material, youngs_modulus=material.youngs_modulus / s, surface_energy=material.surface_energy / s,
                   softening=record)


def soften_at_fixed_speed(material: Material, factor: float) -> Material:
    """Softening at fixed impact speed: E divided by ``factor`` s, gamma by s^(2/5), speeds unchanged.

    Parameters
    ----------
    material : Material
        Unsoftened material, in DEM reduced units.
    factor : float
        Softening factor s in [1, 1e12] (dimensionless).

    Returns
    -------
    Material
        E/s (m g/d^2) and gamma s^(-2/5) (m g/d); ``softening`` records ``factor`` s, E x 1/s, gamma x s^(-2/5),
        ``velocity`` x 1, ``damping`` x s^(-3/5), ``time`` x s^(2/5), ``force`` x s^(-2/5).

    Raises
    ------
    ParameterError
        ``factor`` is outside [1, 1e12], or ``material`` is already softened (one softening rule at a time).

    Notes
    -----
    At a fixed speed v the Hertz overlap scale delta* ~ (m v^2 / E*)^(2/5) R^(-1/5) and the JKR lengths
    (gamma^2 R / E*^2)^(1/3) (Johnson, Kendall & Roberts 1971) both grow as s^(2/5), forces (E* delta*^(3/2) R^(1/2)
    and F_c = 3 pi gamma R) fall as s^(-2/5), the work of separation W and the sticking speed V_s = sqrt(2 W / m*)
    (Thornton & Ning 1998, sec. 2) are kept, and the contact time, hence the stable time step, grows as s^(2/5).
    With the viscoelastic damping coefficient eta_n0 (LAMMPS: eta_n = eta_n0 a m*) multiplied by s^(-3/5), recorded
    as ``softening['damping']``, a two-sphere impact is the stiff one stretched in time (e equal to 1e-12, tested);
    not kept are the overlap relative to the radius (x s^(2/5)) and the timing of contacts in many-body
    collisions, the error the speed-accuracy study measures. The caller applies the damping factor when it builds
    the law. Derivation: ``docs/dem.md``.
    """
    s = check_real("factor", factor, 1.0, 1e12)
    if material.softening:
        raise ParameterError("material", "already softened", "an unsoftened material (one softening rule at a time)")
    record = {"factor": s, "youngs_modulus": 1.0 / s, "surface_energy": s ** -0.4, "velocity": 1.0,
              "damping": s ** -0.6, "time": s ** 0.4, "force": s ** -0.4,
              "rule": "E/s, gamma s^-2/5, eta_n0 s^-3/5 (binary JKR impacts kept at the same speed), speeds unchanged"}
    return replace(material, youngs_modulus=material.youngs_modulus / s,
                   surface_energy=material.surface_energy * s ** -0.4, softening=record)


def softened_speed(material: Material, physical_speed: float) -> float:
    """The speed to simulate in the softened material for a physical impact speed.

    Parameters
    ----------
    material : Material
        The (possibly softened) material.
    physical_speed : float
        Physical impact speed, in d/sqrt(d/g).

    Returns
    -------
    float
        ``physical_speed`` x ``softening['velocity']`` (s^(-1/2) after :func:`soften`, 1 after
        :func:`soften_at_fixed_speed` or without softening), in d/sqrt(d/g).
    """
    return physical_speed * material.softening.get("velocity", 1.0)


#: The report's regime (its section 3.3: gamma/k_n = 5e-5 with k_n = 4/3 E*), with E = 1e6 m g/d^2: the LAMMPS
#: elastic sticking speed is 0.65 sqrt(g d) for two spheres and 0.73 on the wall, between the report's 0.1 (no
#: break-up) and 1 (break-up), and a Hertz impact at 100 still overlaps less than half a radius (0.22 d on the wall).
REPORT_REGIME = Material(youngs_modulus=1e6, poisson=0.3,
                         surface_energy=5e-5 * 4.0 / 3.0 * 1e6 / (2.0 * (1 - 0.3 ** 2)))

#: Amorphous silica micro-spheres, SI: E = 70 GPa, nu = 0.17, gamma = 0.025 J/m^2 per surface, d = 1 um,
#: rho = 2200 kg/m^3 (Thornton & Ning 1998 use similar values; Tabor parameter 0.2 with z0 = 0.4 nm).
SILICA_SI = dict(youngs_modulus=70e9, poisson=0.17, surface_energy=0.025, diameter=1e-6, density=2200.0)

__all__ = ["Material", "from_si", "soften", "soften_at_fixed_speed", "softened_speed", "REPORT_REGIME", "SILICA_SI"]


def check_material_and_law(material, law) -> None:
    """Refuse a ``material`` that is not a :class:`Material` or a ``law`` that is not a
    :class:`~multiscale.laws.ContactModel` (a script's slip, e.g. None or a model name), naming the argument."""
    for name, value, kind in (("material", material, Material), ("law", law, ContactModel)):
        if not isinstance(value, kind):
            raise ParameterError(name, type(value).__name__,
                                 f"a {kind.__name__} (e.g. from multiscale.mesoscale.from_handoff(doc))")
