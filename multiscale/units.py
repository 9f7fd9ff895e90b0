"""Unit systems and the one place where values cross between them.

Atomistic stage: Lennard-Jones reduced units (epsilon, sigma, m, tau = sigma sqrt(m/epsilon), epsilon/kB) are mapped
onto LAMMPS ``units metal`` (eV, Angstrom, g/mol, ps, K) with

    epsilon = 1 eV,   sigma = 1 Angstrom,   m = 1 g/mol (amu).

Then energies and lengths are numerically identical in both systems, ASE's own units (eV, Angstrom, amu and
Angstrom*sqrt(amu/eV) for time) coincide with LJ units, and only time, velocity and temperature need factors, which are
derived from LAMMPS's own ``metal`` constants (``src/update.cpp``) so that what LAMMPS integrates is exactly LJ:

    tau = sqrt(mvv2e) ps = 0.01018051 ps,     epsilon/kB = 1/boltz K = 11604.5 K.

ASE's CODATA-2014 time unit differs from this tau by 1e-7 relative (irrelevant, stated for completeness).
"""
from __future__ import annotations

import math

#: LAMMPS ``units metal`` constants (src/update.cpp, LAMMPS 22Jul2025): mvv2e converts amu*A^2/ps^2 to eV,
#: boltz is kB in eV/K. A test checks them against the running engine.
METAL_MVV2E = 1.0364269e-4
METAL_BOLTZ = 8.617343e-5

#: Duration of one LJ time unit tau in LAMMPS metal time (ps), given epsilon = 1 eV, sigma = 1 A, m = 1 amu.
TAU_PS = math.sqrt(METAL_MVV2E)

#: Factor that multiplies a value in LJ units to give it in LAMMPS metal units.
LJ_TO_METAL = {
    "length": 1.0,          # sigma -> Angstrom
    "energy": 1.0,          # epsilon -> eV
    "mass": 1.0,            # m -> g/mol
    "force": 1.0,           # epsilon/sigma -> eV/Angstrom
    "time": TAU_PS,         # tau -> ps
    "velocity": 1.0 / TAU_PS,   # sigma/tau -> Angstrom/ps
    "temperature": 1.0 / METAL_BOLTZ,  # epsilon/kB -> K
}


def lj_to_metal(value, quantity: str):
    """Convert ``value`` from LJ reduced units to LAMMPS ``metal`` units (see the module docstring for the mapping)."""
    try:
        return value * LJ_TO_METAL[quantity]
    except KeyError:
        raise ValueError(f"quantity={quantity!r} is not allowed: use one of {sorted(LJ_TO_METAL)}") from None


def metal_to_lj(value, quantity: str):
    """Convert ``value`` from LAMMPS ``metal`` units to LJ reduced units."""
    try:
        return value / LJ_TO_METAL[quantity]
    except KeyError:
        raise ValueError(f"quantity={quantity!r} is not allowed: use one of {sorted(LJ_TO_METAL)}") from None


def describe_lj_mapping() -> dict:
    """The LJ -> metal mapping as a plain dict, for records and hand-off files."""
    return {"unit_system": "lj", "engine_units": "metal",
            "mapping": {"epsilon": "1 eV", "sigma": "1 Angstrom", "m": "1 g/mol"},
            "lj_to_metal": dict(LJ_TO_METAL),
            "source": "LAMMPS src/update.cpp metal constants mvv2e=1.0364269e-4, boltz=8.617343e-5"}


# --- DEM stage ------------------------------------------------------------------------------------------------------
#: Standard gravity (m/s^2), the report's time scale sqrt(d/g).
STANDARD_GRAVITY = 9.80665


class DEMUnits:
    """The seed report's reduced units for the mesoscale stage (its section 3.1), run in LAMMPS ``units lj``.

    Length d (particle diameter), mass m = rho pi d^3 / 6, time sqrt(d/g); hence velocity sqrt(g d), force m g,
    energy m g d, stress (and Young's modulus) m g / d^2, surface energy m g / d, damping coefficient of LAMMPS's
    ``viscoelastic`` model (force / (mass length velocity)) 1 / (d sqrt(d/g)). Built from SI ``diameter`` (m),
    ``density`` (kg/m^3) and ``gravity`` (m/s^2).
    """

    #: Exponents of (length, mass, time) of each quantity.
    DIMENSIONS = {"length": (1, 0, 0), "mass": (0, 1, 0), "time": (0, 0, 1), "velocity": (1, 0, -1),
                  "acceleration": (1, 0, -2), "force": (1, 1, -2), "energy": (2, 1, -2), "stress": (-1, 1, -2),
                  "surface_energy": (0, 1, -2), "density": (-3, 1, 0), "viscoelastic_damping": (-1, 0, -1),
                  "frequency": (0, 0, -1), "torque": (2, 1, -2)}

    def __init__(self, diameter: float, density: float, gravity: float = STANDARD_GRAVITY):
        from .errors import check_real
        self.diameter = check_real("diameter", diameter, 0.0, None, lo_open=True)
        self.density = check_real("density", density, 0.0, None, lo_open=True)
        self.gravity = check_real("gravity", gravity, 0.0, None, lo_open=True)
        self.mass = density * math.pi * diameter ** 3 / 6.0
        self.time = math.sqrt(diameter / gravity)

    def unit(self, quantity: str) -> float:
        """SI value of one reduced unit of ``quantity``."""
        try:
            l, m, t = self.DIMENSIONS[quantity]
        except KeyError:
            raise ValueError(f"quantity={quantity!r} is not allowed: use one of {sorted(self.DIMENSIONS)}") from None
        return self.diameter ** l * self.mass ** m * self.time ** t

    def to_reduced(self, value, quantity: str):
        """SI -> reduced."""
        return value / self.unit(quantity)

    def to_si(self, value, quantity: str):
        """Reduced -> SI."""
        return value * self.unit(quantity)

    def describe(self) -> dict:
        """The definition and every unit's SI value, for records and hand-off files."""
        return {"unit_system": "dem_reduced", "engine_units": "lj", "diameter_m": self.diameter,
                "density_kg_m3": self.density, "gravity_m_s2": self.gravity, "mass_kg": self.mass,
                "si_value_of_unit": {q: self.unit(q) for q in self.DIMENSIONS}}
