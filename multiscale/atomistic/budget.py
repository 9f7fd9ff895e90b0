"""Energy budget of a two-particle collision over time, from LAMMPS ``fix vector`` samples.

The samples come in LAMMPS ``metal`` units and are converted to LJ units (epsilon, sigma/tau, epsilon/kB, tau) with
:func:`multiscale.units.metal_to_lj`.
"""
from __future__ import annotations

import csv
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from ..io import atomic_target
from ..units import metal_to_lj

# Components of the symmetric inertia tensor, in LAMMPS ``inertia()`` order.
_TENSOR = ("xx", "yy", "zz", "xy", "yz", "xz")
#: Columns of the LAMMPS ``fix vector`` sampled during NVE (engine units), in order: step, kinetic energies ke1, ke2,
#: potential energies pe1, pe2, inter-particle energy, centre-of-mass velocities v{x,y,z}{1,2}, angular momenta
#: L{x,y,z}{1,2} and inertia tensors I{xx,...}{1,2} of each particle.
BUDGET_COLUMNS = ("step", "ke1", "ke2", "pe1", "pe2", "inter",
                  *[f"v{d}{g}" for g in (1, 2) for d in "xyz"],
                  *[f"L{d}{g}" for g in (1, 2) for d in "xyz"],
                  *[f"I{t}{g}" for g in (1, 2) for t in _TENSOR])


def _rotational_energy(c: dict, g: int) -> np.ndarray:
    """Rigid-rotation kinetic energy 1/2 L . I^-1 . L (epsilon) of particle ``g`` from metal-unit samples."""
    L = metal_to_lj(np.stack([c[f"L{d}{g}"] for d in "xyz"], axis=-1), "velocity")  # m sigma^2 / tau
    xx, yy, zz, xy, yz, xz = (c[f"I{t}{g}"] for t in _TENSOR)  # m sigma^2 (length and mass map 1:1)
    inertia = np.stack([np.stack([xx, xy, xz], -1), np.stack([xy, yy, yz], -1), np.stack([xz, yz, zz], -1)], -2)
    omega = np.linalg.solve(inertia, L[..., None])[..., 0]
    return 0.5 * np.sum(omega * L, axis=-1)


def _column_unit(name: str) -> str:
    """LJ unit of a budget column: time in tau, temperatures in epsilon/kB, velocities in sigma/tau, else epsilon."""
    if name == "time":
        return "tau"
    if name.startswith("temp"):
        return "epsilon/kB"
    return "sigma/tau" if name.startswith("v") else "epsilon"


@dataclass
class EnergyBudget:
    """Per-particle energy budget sampled during NVE; arrays over samples, LJ units.

    Attributes
    ----------
    time : numpy.ndarray
        Time since the first sample; tau.
    kinetic_cm1, kinetic_cm2 : numpy.ndarray
        Centre-of-mass kinetic energy 1/2 M |v_cm|^2 of particle 1 and 2; epsilon.
    rotational1, rotational2 : numpy.ndarray
        Rigid-rotation kinetic energy 1/2 L.I^-1.L about the centre of mass (L, I from LAMMPS ``angmom()``,
        ``inertia()``); epsilon.
    thermal1, thermal2 : numpy.ndarray
        The rest of the kinetic energy (vibrations); epsilon.
    intra1, intra2 : numpy.ndarray
        Potential energy within each particle; epsilon.
    inter : numpy.ndarray
        Potential energy between the particles (LAMMPS ``compute group/group``); epsilon.
    temperature1, temperature2 : numpy.ndarray
        Internal temperature 2 thermal / ((3N - 6) kB); epsilon/kB.
    vz1, vz2 : numpy.ndarray
        Centre-of-mass velocities along the collision axis z; sigma/tau.
    vx1, vx2 : numpy.ndarray
        Centre-of-mass velocities along x, the tangential direction of an oblique impact; sigma/tau.
    n1, n2 : int
        Number of atoms in particle 1 and 2.
    """
    time: np.ndarray
    kinetic_cm1: np.ndarray
    kinetic_cm2: np.ndarray
    rotational1: np.ndarray
    rotational2: np.ndarray
    thermal1: np.ndarray
    thermal2: np.ndarray
    intra1: np.ndarray
    intra2: np.ndarray
    inter: np.ndarray
    temperature1: np.ndarray
    temperature2: np.ndarray
    vz1: np.ndarray
    vz2: np.ndarray
    vx1: np.ndarray
    vx2: np.ndarray
    n1: int
    n2: int

    @classmethod
    def from_engine_rows(cls, rows: np.ndarray, n1: int, n2: int, dt: float) -> "EnergyBudget":
        """Build the budget from ``fix vector`` rows in metal units.

        Parameters
        ----------
        rows : numpy.ndarray
            Samples, shape (n_samples, len(:data:`BUDGET_COLUMNS`)), columns :data:`BUDGET_COLUMNS`; LAMMPS metal
            units (eV, Angstrom/ps, amu Angstrom^2/ps, amu Angstrom^2).
        n1 : int
            Number of atoms in particle 1 (each of mass m = 1).
        n2 : int
            Number of atoms in particle 2 (each of mass m = 1).
        dt : float
            Time step; tau.

        Returns
        -------
        EnergyBudget
            The budget in LJ units.
        """
        c = {name: rows[:, i] for i, name in enumerate(BUDGET_COLUMNS)}
        v = {k: metal_to_lj(c[k], "velocity") for k in ("vx1", "vy1", "vz1", "vx2", "vy2", "vz2")}
        kcm1 = 0.5 * n1 * (v["vx1"] ** 2 + v["vy1"] ** 2 + v["vz1"] ** 2)  # m = 1
        kcm2 = 0.5 * n2 * (v["vx2"] ** 2 + v["vy2"] ** 2 + v["vz2"] ** 2)
        krot1, krot2 = _rotational_energy(c, 1), _rotational_energy(c, 2)
        th1, th2 = c["ke1"] - kcm1 - krot1, c["ke2"] - kcm2 - krot2
        return cls(time=(c["step"] - c["step"][0]) * dt, kinetic_cm1=kcm1, kinetic_cm2=kcm2,
                   rotational1=krot1, rotational2=krot2, thermal1=th1, thermal2=th2,
                   intra1=c["pe1"] - 0.5 * c["inter"], intra2=c["pe2"] - 0.5 * c["inter"], inter=c["inter"],
                   temperature1=2.0 * th1 / (3 * n1 - 6), temperature2=2.0 * th2 / (3 * n2 - 6),
                   vz1=v["vz1"], vz2=v["vz2"], vx1=v["vx1"], vx2=v["vx2"], n1=n1, n2=n2)

    @property
    def kinetic_cm(self) -> np.ndarray:
        """Centre-of-mass kinetic energy of both particles; epsilon."""
        return self.kinetic_cm1 + self.kinetic_cm2

    @property
    def rotational(self) -> np.ndarray:
        """Rigid-rotation kinetic energy of both particles; epsilon."""
        return self.rotational1 + self.rotational2

    @property
    def thermal(self) -> np.ndarray:
        """Thermal (vibrational) kinetic energy of both particles; epsilon."""
        return self.thermal1 + self.thermal2

    @property
    def potential(self) -> np.ndarray:
        """Total potential energy, intra1 + intra2 + inter; epsilon."""
        return self.intra1 + self.intra2 + self.inter

    @property
    def total(self) -> np.ndarray:
        """Total energy, kinetic (centre-of-mass, rotational, thermal) plus potential; epsilon."""
        return self.kinetic_cm + self.rotational + self.thermal + self.potential

    @property
    def temperature(self) -> np.ndarray:
        """Internal temperature of both particles together (epsilon/kB), degree-of-freedom weighted."""
        w1, w2 = 3 * self.n1 - 6, 3 * self.n2 - 6
        return (w1 * self.temperature1 + w2 * self.temperature2) / (w1 + w2)

    def channels(self) -> dict:
        """Where the initial centre-of-mass kinetic energy K_cm went, as fractions of it (dimensionless).

        Returns
        -------
        dict
            ``normal`` (1/2 M v_z^2 of both centres of mass at the end), ``tangential`` (1/2 M (v_x^2 + v_y^2)),
            ``spin`` (the change of the rigid-rotation energy: a thermal pair starts spinning), ``vibration`` (the
            change of the thermal kinetic energy), ``configurational`` (the change of the potential energy) and
            ``total``, their sum: 1 within the energy drift.
        """
        k0 = float(self.kinetic_cm[0])
        normal = 0.5 * (self.n1 * self.vz1[-1] ** 2 + self.n2 * self.vz2[-1] ** 2)  # m = 1
        out = {"normal": normal, "tangential": float(self.kinetic_cm[-1]) - normal,
               "spin": float(self.rotational[-1] - self.rotational[0]),
               "vibration": float(self.thermal[-1] - self.thermal[0]),
               "configurational": float(self.potential[-1] - self.potential[0])}
        out = {k: float(v) / k0 for k, v in out.items()}
        return out | {"total": sum(out.values())}

    def energy_drift_abs(self) -> float:
        """Largest drift of the total energy, max_t |E(t) - E(0)|.

        Returns
        -------
        float
            The drift; epsilon.
        """
        return float(np.max(np.abs(self.total - self.total[0])))

    def to_csv(self, path: str | Path) -> Path:
        """Write the time series as CSV, with a header naming each column and its unit.

        Parameters
        ----------
        path : str or pathlib.Path
            Destination file (overwritten).

        Returns
        -------
        pathlib.Path
            ``path``. Columns: every array field, then ``total``, with units tau, epsilon, sigma/tau or epsilon/kB.
        """
        names = [f.name for f in fields(self) if f.name not in ("n1", "n2")]
        cols = [getattr(self, k) for k in names] + [self.total]
        header = [f"{k} [{_column_unit(k)}]" for k in names] + ["total [epsilon]"]
        path = Path(path)
        with atomic_target(path) as tmp, tmp.open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(header)
            w.writerows(np.column_stack(cols).tolist())
        return path


__all__ = ["BUDGET_COLUMNS", "EnergyBudget"]
