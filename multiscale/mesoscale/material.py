"""Particle material in DEM reduced units, from SI, and the report's stiffness softening (its section 3.1, eq. 21)."""
from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace

from ..contact import Contact, sphere_sphere, sphere_wall
from ..errors import ParameterError, check_real
from ..units import DEMUnits


@dataclass(frozen=True)
class Material:
    """Elastic and adhesive properties of identical spheres, in DEM reduced units (d = 1, m = 1, t = sqrt(d/g)).

    youngs_modulus and surface_energy (per surface, w = 2 gamma) in reduced stress and surface-energy units;
    ``softening`` records every factor applied since the physical values (see :func:`soften`); ``si`` the SI
    origin if it came from :func:`from_si`.
    """
    youngs_modulus: float
    poisson: float
    surface_energy: float = 0.0
    diameter: float = 1.0
    mass: float = 1.0
    softening: dict = field(default_factory=dict)
    si: dict = field(default_factory=dict)

    def __post_init__(self):
        check_real("youngs_modulus", self.youngs_modulus, 0.0, None, lo_open=True)
        check_real("poisson", self.poisson, -1.0, 0.5, lo_open=True, hi_open=True)
        check_real("surface_energy", self.surface_energy, 0.0, None)
        check_real("diameter", self.diameter, 0.0, None, lo_open=True)
        check_real("mass", self.mass, 0.0, None, lo_open=True)

    @property
    def radius(self) -> float:
        return 0.5 * self.diameter

    def pair_contact(self) -> Contact:
        """Effective contact of two of these spheres (:func:`multiscale.contact.sphere_sphere`)."""
        return sphere_sphere(self.youngs_modulus, self.poisson, self.radius, self.mass, self.surface_energy)

    def wall_contact(self, adhesive: bool = True) -> Contact:
        """Effective contact of one sphere with a LAMMPS ``wall/gran`` wall (:func:`multiscale.contact.sphere_wall`)."""
        return sphere_wall(self.youngs_modulus, self.poisson, self.radius, self.mass,
                           self.surface_energy if adhesive else 0.0)

    def to_dict(self) -> dict:
        return asdict(self)


def from_si(youngs_modulus: float, poisson: float, surface_energy: float, diameter: float, density: float,
            gravity: float | None = None) -> Material:
    """Material from SI values (Pa, -, J/m^2 per surface, m, kg/m^3), in the reduced units of
    :class:`DEMUnits` (``gravity`` m/s^2, default standard gravity). Every input is checked first."""
    E = check_real("youngs_modulus", youngs_modulus, 0.0, None, lo_open=True)
    nu = check_real("poisson", poisson, -1.0, 0.5, lo_open=True, hi_open=True)
    gamma = check_real("surface_energy", surface_energy, 0.0, None)
    units = DEMUnits(diameter, density) if gravity is None else DEMUnits(diameter, density, gravity)
    return Material(youngs_modulus=units.to_reduced(E, "stress"), poisson=nu,
                    surface_energy=units.to_reduced(gamma, "surface_energy"),
                    si=dict(youngs_modulus_Pa=E, poisson=nu, surface_energy_J_m2=gamma, units=units.describe()))


def soften(material: Material, factor: float) -> Material:
    """Divide E by ``factor`` s and gamma by s too, keeping gamma / k_n (k_n proportional to E) at its physical value
    (the report's section 3.1). The contact's length scales (a0/R, delta0, the pull-off overlap, all functions of
    gamma/E) are then unchanged, forces scale as 1/s, the adhesion energy W as 1/s, so impact speeds must scale as
    s^(-1/2) to keep W / (m v^2) (the report's eq. 21) and times (contact time, sticking dynamics) as s^(1/2). The
    returned material records these factors, multiplied onto any earlier softening; the viscoelastic damping
    coefficient eta_n0 must be multiplied by s^(-1/2) (``softening['damping']``) for the similarity to hold."""
    s = check_real("factor", factor, 1.0, 1e12)
    previous = material.softening.get("factor", 1.0)
    total = previous * s
    record = {"factor": total, "youngs_modulus": 1.0 / total, "surface_energy": 1.0 / total, "force": 1.0 / total,
              "energy": 1.0 / total, "velocity": total ** -0.5, "time": total ** 0.5, "damping": total ** -0.5,
              "rule": "E/s, gamma/s (gamma/k_n kept), v s^-1/2 (adhesion/kinetic kept, report eq. 21), t s^1/2"}
    return replace(material, youngs_modulus=material.youngs_modulus / s, surface_energy=material.surface_energy / s,
                   softening=record)


def soften_at_fixed_speed(material: Material, factor: float) -> Material:
    """Divide E by ``factor`` s and gamma by s^(2/5), keeping the impact speeds. At a fixed speed v the Hertz
    overlap scale delta* ~ (m v^2 / E*)^(2/5) R^(-1/5) and the JKR lengths (gamma^2 R / E*^2)^(1/3) (Johnson,
    Kendall & Roberts 1971) then both grow as s^(2/5), forces (E* delta*^(3/2) R^(1/2) and F_c = 3 pi gamma R) fall
    as s^(-2/5), the work of separation W and the sticking speed V_s = sqrt(2 W / m*) (Thornton & Ning 1998, sec. 2)
    are kept, and the contact time, hence the stable time step, grows as s^(2/5). With the viscoelastic damping
    coefficient eta_n0 (LAMMPS: eta_n = eta_n0 a m*) multiplied by s^(-3/5), recorded as ``softening['damping']``,
    a two-sphere impact is the stiff one stretched in time (e equal to 1e-12, tested); what is not kept is the
    overlap relative to the radius (x s^(2/5)) and the timing of contacts in many-body collisions, the error the
    speed-accuracy study measures. The caller applies the damping factor when it builds the law."""
    s = check_real("factor", factor, 1.0, 1e12)
    if material.softening:
        raise ParameterError("material", "already softened", "an unsoftened material (one softening rule at a time)")
    record = {"factor": s, "youngs_modulus": 1.0 / s, "surface_energy": s ** -0.4, "velocity": 1.0,
              "damping": s ** -0.6, "time": s ** 0.4, "force": s ** -0.4,
              "rule": "E/s, gamma s^-2/5, eta_n0 s^-3/5 (binary JKR impacts kept at the same speed), speeds unchanged"}
    return replace(material, youngs_modulus=material.youngs_modulus / s,
                   surface_energy=material.surface_energy * s ** -0.4, softening=record)


def softened_speed(material: Material, physical_speed: float) -> float:
    """The speed (reduced) to simulate in the softened material for a physical impact speed (reduced)."""
    return physical_speed * material.softening.get("velocity", 1.0)


#: The report's regime (its section 3.3: gamma/k_n = 5e-5 with k_n = 4/3 E*), with E = 1e6 m g/d^2: the LAMMPS
#: elastic sticking speed is 0.65 sqrt(g d) for two spheres and 0.73 on the wall, between the report's 0.1 (no
#: break-up) and 1 (break-up), and a Hertz impact at 100 still overlaps less than half a radius (0.22 d on the wall).
REPORT_REGIME = Material(youngs_modulus=1e6, poisson=0.3,
                         surface_energy=5e-5 * 4.0 / 3.0 * 1e6 / (2.0 * (1 - 0.3 ** 2)))

#: Amorphous silica micro-spheres, SI: E = 70 GPa, nu = 0.17, gamma = 0.025 J/m^2 per surface, d = 1 um,
#: rho = 2200 kg/m^3 (Thornton & Ning 1998 use similar values; Tabor parameter 0.2 with z0 = 0.4 nm).
SILICA_SI = dict(youngs_modulus=70e9, poisson=0.17, surface_energy=0.025, diameter=1e-6, density=2200.0)

__all__ = ["Material", "from_si", "soften", "softened_speed", "REPORT_REGIME", "SILICA_SI"]
