"""Unit systems and the one place where values cross between them.

Atomistic stage: LJ reduced units are mapped onto LAMMPS ``units metal`` with epsilon = 1 eV, sigma = 1 Angstrom,
m = 1 g/mol, so lengths, energies, masses and forces are numerically identical and only time (tau = 0.01018051 ps),
velocity and temperature (epsilon/kB = 11604.5 K) need factors. DEM stage: :class:`DEMUnits`, the reduced units
(d, m, sqrt(d/g)) run in LAMMPS ``units lj``. Background: ``docs/units.md``.
"""
from __future__ import annotations

import math

from .errors import ParameterError, check_real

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
    """Convert a value from LJ reduced units to LAMMPS ``metal`` units.

    Parameters
    ----------
    value : float or numpy.ndarray
        The value in LJ reduced units (epsilon, sigma, m, tau, epsilon/kB and their combinations).
    quantity : str
        Its kind, a key of :data:`LJ_TO_METAL`: ``"length"``, ``"energy"``, ``"mass"``, ``"force"``, ``"time"``,
        ``"velocity"`` or ``"temperature"``.

    Returns
    -------
    float or numpy.ndarray
        The value in LAMMPS metal units (Angstrom, eV, g/mol, eV/Angstrom, ps, Angstrom/ps, K).

    Raises
    ------
    ParameterError
        If ``quantity`` is not a key of :data:`LJ_TO_METAL` (a ValueError).
    """
    try:
        return value * LJ_TO_METAL[quantity]
    except KeyError:
        raise ParameterError("quantity", quantity, f"one of {sorted(LJ_TO_METAL)}") from None


def metal_to_lj(value, quantity: str):
    """Convert a value from LAMMPS ``metal`` units to LJ reduced units.

    Parameters
    ----------
    value : float or numpy.ndarray
        The value in LAMMPS metal units (Angstrom, eV, g/mol, eV/Angstrom, ps, Angstrom/ps, K).
    quantity : str
        Its kind, a key of :data:`LJ_TO_METAL` (see :func:`lj_to_metal`).

    Returns
    -------
    float or numpy.ndarray
        The value in LJ reduced units.

    Raises
    ------
    ParameterError
        If ``quantity`` is not a key of :data:`LJ_TO_METAL` (a ValueError).
    """
    try:
        return value / LJ_TO_METAL[quantity]
    except KeyError:
        raise ParameterError("quantity", quantity, f"one of {sorted(LJ_TO_METAL)}") from None


def describe_lj_mapping() -> dict:
    """The LJ -> metal mapping as a plain dict, for records and hand-off files.

    Returns
    -------
    dict
        ``unit_system``, ``engine_units``, the ``mapping`` of epsilon, sigma and m, the :data:`LJ_TO_METAL`
        factors and the ``source`` of the metal constants.
    """
    return {"unit_system": "lj", "engine_units": "metal",
            "mapping": {"epsilon": "1 eV", "sigma": "1 Angstrom", "m": "1 g/mol"},
            "lj_to_metal": dict(LJ_TO_METAL),
            "source": "LAMMPS src/update.cpp metal constants mvv2e=1.0364269e-4, boltz=8.617343e-5"}


# --- DEM stage ------------------------------------------------------------------------------------------------------
#: Standard gravity (m/s^2), the report's time scale sqrt(d/g).
STANDARD_GRAVITY = 9.80665


class DEMUnits:
    """The seed report's reduced units for the mesoscale stage (its section 3.1), run in LAMMPS ``units lj``.

    Parameters
    ----------
    diameter : float
        Particle diameter d, the unit of length, > 0; m (SI).
    density : float
        Particle material density rho, > 0; kg/m^3 (SI).
    gravity : float, optional
        Gravitational acceleration g, > 0; m/s^2 (SI). Default :data:`STANDARD_GRAVITY`.

    Attributes
    ----------
    diameter : float
        d, the unit of length; m.
    density : float
        rho; kg/m^3.
    gravity : float
        g; m/s^2.
    mass : float
        m = rho pi d^3 / 6, the unit of mass; kg.
    time : float
        sqrt(d/g), the unit of time; s.

    Raises
    ------
    multiscale.errors.ParameterError
        If a parameter is not a finite positive number.

    Notes
    -----
    Length d (particle diameter), mass m = rho pi d^3 / 6, time sqrt(d/g); hence velocity sqrt(g d), force m g,
    energy m g d, stress (and Young's modulus) m g / d^2, surface energy m g / d, damping coefficient of LAMMPS's
    ``viscoelastic`` model (force / (mass length velocity)) 1 / (d sqrt(d/g)).
    """

    #: Exponents of (length, mass, time) of each quantity.
    DIMENSIONS = {"length": (1, 0, 0), "mass": (0, 1, 0), "time": (0, 0, 1), "velocity": (1, 0, -1),
                  "acceleration": (1, 0, -2), "force": (1, 1, -2), "energy": (2, 1, -2), "stress": (-1, 1, -2),
                  "surface_energy": (0, 1, -2), "density": (-3, 1, 0), "viscoelastic_damping": (-1, 0, -1),
                  "frequency": (0, 0, -1), "torque": (2, 1, -2)}

    def __init__(self, diameter: float, density: float, gravity: float = STANDARD_GRAVITY):
        self.diameter = check_real("diameter", diameter, 0.0, None, lo_open=True)
        self.density = check_real("density", density, 0.0, None, lo_open=True)
        self.gravity = check_real("gravity", gravity, 0.0, None, lo_open=True)
        self.mass = density * math.pi * diameter ** 3 / 6.0
        self.time = math.sqrt(diameter / gravity)

    def unit(self, quantity: str) -> float:
        """SI value of one reduced unit of a quantity.

        Parameters
        ----------
        quantity : str
            A key of :attr:`DIMENSIONS` (``"length"``, ``"force"``, ``"surface_energy"``...).

        Returns
        -------
        float
            d^l m^m (sqrt(d/g))^t for the quantity's exponents (l, m, t); in the quantity's SI unit.

        Raises
        ------
        ValueError
            If ``quantity`` is not a key of :attr:`DIMENSIONS`.
        """
        try:
            l, m, t = self.DIMENSIONS[quantity]
        except KeyError:
            raise ParameterError("quantity", quantity, f"one of {sorted(self.DIMENSIONS)}") from None
        return self.diameter ** l * self.mass ** m * self.time ** t

    def to_reduced(self, value, quantity: str):
        """Convert a value from SI to the reduced units.

        Parameters
        ----------
        value : float or numpy.ndarray
            The value in SI units.
        quantity : str
            Its kind, a key of :attr:`DIMENSIONS`.

        Returns
        -------
        float or numpy.ndarray
            The value in DEM reduced units.

        Raises
        ------
        ValueError
            If ``quantity`` is not a key of :attr:`DIMENSIONS`.
        """
        return value / self.unit(quantity)

    def to_si(self, value, quantity: str):
        """Convert a value from the reduced units to SI.

        Parameters
        ----------
        value : float or numpy.ndarray
            The value in DEM reduced units.
        quantity : str
            Its kind, a key of :attr:`DIMENSIONS`.

        Returns
        -------
        float or numpy.ndarray
            The value in SI units.

        Raises
        ------
        ValueError
            If ``quantity`` is not a key of :attr:`DIMENSIONS`.
        """
        return value * self.unit(quantity)

    def describe(self) -> dict:
        """The definition and every unit's SI value, for records and hand-off files.

        Returns
        -------
        dict
            ``unit_system``, ``engine_units``, the defining ``diameter_m``, ``density_kg_m3``, ``gravity_m_s2``,
            ``mass_kg``, and ``si_value_of_unit`` mapping each quantity of :attr:`DIMENSIONS` to its SI value.
        """
        return {"unit_system": "dem_reduced", "engine_units": "lj", "diameter_m": self.diameter,
                "density_kg_m3": self.density, "gravity_m_s2": self.gravity, "mass_kg": self.mass,
                "si_value_of_unit": {q: self.unit(q) for q in self.DIMENSIONS}}


__all__ = ["METAL_MVV2E", "METAL_BOLTZ", "TAU_PS", "LJ_TO_METAL", "lj_to_metal", "metal_to_lj", "describe_lj_mapping",
           "STANDARD_GRAVITY", "DEMUnits"]
