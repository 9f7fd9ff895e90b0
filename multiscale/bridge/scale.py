"""The scale mapping from the atomistic stage (LJ units: sigma, m_atom, tau) to the DEM stage (d, m, sqrt(d/g)),
measured from the atoms rather than assumed.

The DEM sphere is the MD particle: one diameter d is its diameter 2R, one mass m its N atoms. Time then follows
from elastic similarity: a collision is set by the dimensionless speed v / sqrt(E*/rho) (rho v^2 / E*, the ratio
of kinetic to elastic energy density; Johnson, Contact Mechanics (1985), sec. 11.4: the Hertz overlap and contact
time scale with it), so the speed factor is the ratio of the two elastic speeds sqrt(E*/rho). E*_atom is the Hertz
modulus of the loading curves of collisions on the elastic plateau (:func:`multiscale.atomistic.loading.loading_fit`),
rho_atom = N m_atom / (4/3 pi R^3); E*_dem and rho_dem are the DEM material's. The assumption, stated: the
dissipation depends on the impact speed only through v / sqrt(E*/rho) (no length scale of its own, such as a
dislocation spacing or surface layer), which a second radius tests (docs/bridge.md).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..atomistic.elastic import elastic_constants
from ..errors import ParameterError
from ..mesoscale.material import Material
from ..provenance import handoff

#: Collisions at or below this fraction of the fitted yield speed v_y give the modulus (the elastic plateau).
ELASTIC_FRACTION = 0.5
#: How the modulus is measured, as recorded.
MODULUS_METHOD = ("Hertz fit U = (8/15) E* sqrt(R*) delta^(5/2) of the loading curve (centre-of-mass normal kinetic "
                  "energy lost against approach) of each collision whose integration holds (integration_ok) at "
                  "v <= 0.5 v_y; mean and standard error over the collisions")


@dataclass(frozen=True)
class ScaleMap:
    """Measured atomistic-to-DEM factors (a DEM quantity = factor x the atomistic one).

    Attributes
    ----------
    length : float
        d per sigma, 1 / (2R).
    mass : float
        m per m_atom, 1 / N.
    speed : float
        (d/sqrt(d/g)) per (sigma/tau), sqrt(E*_dem / rho_dem) / sqrt(E*_atom / rho_atom).
    speed_uncertainty : float or None
        One standard deviation of ``speed`` from that of E*_atom (half its relative error); None from one run.
    time : float
        sqrt(d/g) per tau, length / speed.
    modulus_atomistic, modulus_atomistic_sem : float, float or None
        E*_atom and its standard error, epsilon/sigma^3: the loading-curve modulus, which the speed factor uses.
    modulus_crystal : float
        E* = E / (2 (1 - nu^2)) of two spheres of the crystal itself (Hill average of its C11, C12, C44 on the same
        potential, :func:`multiscale.atomistic.elastic.elastic_constants`), epsilon/sigma^3: stated beside the
        loading-curve one, not used by the speed factor; their ratio is what the facets change.
    loading_exponent : float
        Mean free exponent n of U ~ delta^n of those collisions (5/2 for Hertz), dimensionless.
    density_atomistic : float
        rho_atom = N / (4/3 pi R^3), m_atom/sigma^3.
    modulus_dem, density_dem : float, float
        E*_dem (m g/d^2) and rho_dem (m/d^3) of the DEM material's sphere-sphere contact.
    radius : float
        R, sigma. n_per_particle : int, N.
    speeds : list of float
        The atomistic speeds whose collisions gave E*_atom, sigma/tau.
    records : list of str
        Their collision record ids.
    """
    length: float
    mass: float
    speed: float
    speed_uncertainty: float | None
    time: float
    modulus_atomistic: float
    modulus_atomistic_sem: float | None
    modulus_crystal: float
    loading_exponent: float
    density_atomistic: float
    modulus_dem: float
    density_dem: float
    radius: float
    n_per_particle: int
    speeds: list
    records: list

    def to_dict(self) -> dict:
        """Every field as a plain dict (units as in the attributes)."""
        return asdict(self)


def measure_scale(runs: list[dict], yield_speed: float, material: Material) -> ScaleMap:
    """The scale mapping of a sweep (module docstring).

    Parameters
    ----------
    runs : list of dict
        Collision summaries (:func:`multiscale.atomistic.sweep.summary_from_record`): ``velocity`` (sigma/tau),
        ``radius`` (sigma), ``n_atoms``, ``reliable``, ``loading`` and ``record``.
    yield_speed : float
        The fitted atomistic yield speed v_y, sigma/tau: collisions at v <= :data:`ELASTIC_FRACTION` v_y give the
        modulus (the slowest speed if none is that slow).
    material : Material
        The DEM spheres, DEM reduced units.

    Returns
    -------
    ScaleMap

    Raises
    ------
    multiscale.errors.ParameterError
        ``runs``: no reliable collision with a loading curve (a sweep made before loading curves were recorded),
        or radii or atom counts that differ between runs.
    """
    # a run flagged only for e > 1 (thermal energy in the rebound) still measures the stiffness on its approach
    usable = [r for r in runs if r.get("integration_ok", r.get("reliable")) and r.get("loading")]
    if not usable:
        raise ParameterError("SWEEP_DIR", "runs", "a sweep whose collisions record their loading curve (made with "
                                                  "this version: rerun the sweep)")
    if len({(r["radius"], r["n_atoms"]) for r in usable}) != 1:
        raise ParameterError("SWEEP_DIR", "runs", "collisions of one particle size")
    slow = [r for r in usable if r["velocity"] <= ELASTIC_FRACTION * yield_speed]
    chosen = slow or [r for r in usable if r["velocity"] == min(u["velocity"] for u in usable)]
    moduli = np.array([r["loading"]["modulus"] for r in chosen])
    radius, n = float(chosen[0]["radius"]), int(chosen[0]["n_atoms"]) // 2
    e_atom = float(moduli.mean())
    sem = float(moduli.std(ddof=1) / math.sqrt(moduli.size)) if moduli.size > 1 else None
    rho_atom = n / (4.0 / 3.0 * math.pi * radius ** 3)
    contact = material.pair_contact()
    speed = math.sqrt((contact.modulus / contact.density) / (e_atom / rho_atom))
    length = 1.0 / (2.0 * radius)
    return ScaleMap(length=length, mass=1.0 / n, speed=speed,
                    speed_uncertainty=None if sem is None else 0.5 * speed * sem / e_atom, time=length / speed,
                    modulus_atomistic=e_atom, modulus_atomistic_sem=sem,
                    modulus_crystal=elastic_constants()["effective_modulus"],
                    loading_exponent=float(np.mean([r["loading"]["exponent"] for r in chosen])),
                    density_atomistic=rho_atom, modulus_dem=contact.modulus, density_dem=contact.density,
                    radius=radius, n_per_particle=n, speeds=sorted({r["velocity"] for r in chosen}),
                    records=sorted(r["record"] for r in chosen))


#: Units of the ScaleMap factors as the hand-off states them.
SCALE_UNITS = handoff.SCALE_UNITS  # declared with the hand-off schema, which checks them
SCALE_METHODS = {"length": "DEM diameter d = the MD particle's diameter 2R (builder radius)",
                 "mass": "DEM sphere mass m = the MD particle's N atoms",
                 "time": "length / speed",
                 "speed": "elastic similarity: v / sqrt(E*/rho) equal on both scales",
                 "modulus_atomistic": MODULUS_METHOD + " (the modulus the speed factor uses)",
                 "modulus_crystal": "E* = E / (2 (1 - nu^2)), Hill average of the crystal's C11, C12, C44 on the same "
                                    "potential (LAMMPS stress, central differences); stated, not used",
                 "density_atomistic": "N m_atom / (4/3 pi R^3)",
                 "modulus_dem": "E* of the DEM sphere-sphere contact, E / (2 (1 - nu^2))",
                 "density_dem": "6 m / (pi d^3)"}


__all__ = ["ELASTIC_FRACTION", "MODULUS_METHOD", "SCALE_UNITS", "SCALE_METHODS", "ScaleMap", "measure_scale"]
