"""The result of one collision: outcome, energy-budget and centre-of-mass restitution, drift and reliability, where
the energy went, structure and loading fit, assembled from the sampled budget. LJ reduced units."""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

from ase import Atoms

from ..io import write_json

from .budget import EnergyBudget
from .loading import loading_fit
from .protocol import VAPOUR_TEMPERATURE, NVESettings


@dataclass(frozen=True)
class CollisionResult:
    """Outcome and energy budget of one collision, in LJ reduced units.

    Attributes
    ----------
    radius : float
        Particle radius R, sigma (from the builder's ``info['radius_sigma']``, else half the lower particle's height).
    velocity : float
        Relative collision speed v_coll, sigma/tau.
    seed : int or None
        Thermal seed of :func:`thermalize` (None when the pair carries no ``info['thermalization']``).
    temperature : float or None
        Thermostat temperature T, epsilon/kB (None as for ``seed``).
    thermostat_steps : int or None
        Nose-Hoover steps of the thermalisation, steps (None as for ``seed``).
    dt : float
        NVE time step, tau.
    n_atoms : int
        Atoms of both particles, count.
    n_per_particle : int
        Atoms of particle 0 (the lower one; both particles are identical), count.
    outcome : str
        ``"bounce"``, ``"stick"``, ``"shatter"`` or ``"undecided"`` (see :class:`StopRule`).
    stop_reason : str
        Why the NVE stage ended, in words.
    stop_time : float
        NVE time at the stop (a whole number of ``check_every`` chunks), tau.
    restitution : float
        Energy-budget restitution sqrt(1 - (dE_thermal + dE_pot)/K_cm) of the seed report (section 2.4),
        dimensionless; 0 when the argument is negative (with a warning). dE_thermal is the change of the particles'
        vibrational kinetic energy: rigid rotation and centre-of-mass motion are not thermal (a faceted nanoparticle
        can turn several tens of percent of K_cm into spin at low speed).
    restitution_cm : float
        Minus the ratio of the relative normal (z) centre-of-mass velocities after and before, dimensionless; it
        counts sideways motion and spin as lost.
    energy_drift : float
        max_t |E(t) - E(0)| / |E(0)| of the total energy over the NVE stage, dimensionless.
    energy_drift_abs : float
        max_t |E(t) - E(0)|, epsilon.
    max_drift : float
        Bound on ``energy_drift`` the run was judged by, dimensionless.
    reliable : bool
        False when the drift exceeds ``max_drift``, when the energy error exceeds ``max_budget_error`` x K_cm, when
        the run hit ``max_time`` undecided, when the particles never came within the cutoff, or when the budget is
        inconsistent (1 - (dE_thermal + dE_pot)/K_cm < 0), and when either restitution exceeds 1 (the particles'
        thermal and potential energy dominate the rebound).
    integration_ok : bool
        The run itself holds (energy conserved within the bounds, the particles met, the run decided): only the
        restitution > 1 warnings, if any; the loading curve of such a run measures the contact stiffness.
    warnings : list of str
        The reasons ``reliable`` is False, one per line; empty when reliable.
    initial_temperature, final_temperature : float
        Internal (vibrational) temperature of the pair at the first and last NVE sample, epsilon/kB.
    kinetic_cm_initial : float
        Centre-of-mass kinetic energy K_cm at the first NVE sample, epsilon.
    kinetic_cm_final : float
        Centre-of-mass kinetic energy at the end, epsilon; with ``rotational_final`` it says where the rebound
        energy went.
    rotational_final : float
        Rigid-rotation kinetic energy of both particles at the end, epsilon.
    angle : float
        Impact angle from the collision axis, degrees (0: head-on).
    restitution_tangential : float or None
        Tangential restitution of an oblique impact, (v2x - v1x)' / (v2x - v1x) of the centres of mass: 1 for a
        frictionless slide, below 1 where the contact grips, negative where it reverses; None head-on.
    channels : dict
        Where K_cm went, as fractions of it (:meth:`EnergyBudget.channels`): normal, tangential, spin, vibration,
        configurational, and their total (1 within the drift).
    registry : dict
        The pair's registry at the start of NVE against the pair as built (``info['registry']`` of the thermalised
        pair, :func:`~multiscale.atomistic.registry.registry`): ``offset``, ``gap_change``, ``com_shift`` (sigma)
        and ``tilt`` (degrees); empty for a pair that was not thermalised by :func:`thermalize`.
    cross_interaction : dict or None
        ``epsilon_cross`` (epsilon) and ``cutoff_cross`` (sigma) of an attractive LJ between the particles; None
        for the report's WCA.
    max_temperature : float
        Highest internal (vibrational) temperature of either particle over the NVE samples, epsilon/kB.
    non_fcc_fraction, non_fcc_fraction_initial : float
        Fraction of all atoms that are not fcc by LAMMPS ``compute cna/atom``
        (:mod:`~multiscale.atomistic.structure`) after and before the collision (dimensionless; surface atoms are
        never fcc, so the rise is what the collision did: dislocations, stacking faults, melting).
    neck_radius : float
        Contact-neck radius at the check nearest maximum compression
        (:class:`~multiscale.atomistic.structure.NeckProbe`), sigma; 0 if the particles never touched.
    loading : dict or None
        Hertz fit of the loading curve (:func:`~multiscale.atomistic.loading.loading_fit`): ``modulus`` E*
        (epsilon/sigma^3), ``exponent``, ``max_approach`` (sigma), ``samples``; None when there is no loading branch.
    dissipated_thermal : float
        dE_thermal, the change of the vibrational kinetic energy over the NVE stage, epsilon.
    dissipated_potential : float
        dE_pot, the change of the potential energy over the NVE stage, epsilon.
    wall_seconds : float
        Wall-clock time of the call that made the result, s.
    trajectory : str or None
        Path of the LAMMPS text dump (:data:`DUMP_COLUMNS`, ``metal`` units), None when none was written.
    trajectory_extxyz : str or None
        Path of its extended-XYZ twin (``.extxyz`` beside it) for ``ase.io.read(path, ":")``: symbols Ar/Kr by
        particle, masses 1, velocities in sigma/tau (= ASE units), ``arrays['particle']``, ``info['time']`` in tau
        (= ASE time units), ``info['units']``; None when no trajectory was written.
    budget : EnergyBudget or None
        The sampled time series (not in :meth:`to_dict`).
    atoms : ase.Atoms or None
        Final state, positions in sigma and velocities in sigma/tau, its potential energy (epsilon) and forces
        (epsilon/sigma) in a ``SinglePointCalculator`` (not in :meth:`to_dict`).
    """
    radius: float
    velocity: float
    seed: int | None
    temperature: float | None
    thermostat_steps: int | None
    dt: float
    n_atoms: int
    n_per_particle: int
    outcome: str
    stop_reason: str
    stop_time: float
    restitution: float
    restitution_cm: float
    energy_drift: float
    energy_drift_abs: float
    max_drift: float
    reliable: bool
    integration_ok: bool
    warnings: list[str]
    initial_temperature: float
    final_temperature: float
    kinetic_cm_initial: float
    kinetic_cm_final: float
    rotational_final: float
    dissipated_thermal: float
    dissipated_potential: float
    wall_seconds: float
    trajectory: str | None = None
    trajectory_extxyz: str | None = None
    channels: dict = field(default_factory=dict)
    angle: float = 0.0
    restitution_tangential: float | None = None
    registry: dict = field(default_factory=dict)
    cross_interaction: dict | None = None
    loading: dict | None = None
    max_temperature: float = math.nan
    non_fcc_fraction: float = math.nan
    non_fcc_fraction_initial: float = math.nan
    neck_radius: float = math.nan
    budget: EnergyBudget | None = field(default=None, repr=False)
    atoms: Atoms | None = field(default=None, repr=False)

    def to_dict(self) -> dict:
        """JSON-ready dict of the scalar results (no time series, no atoms)."""
        d = asdict(self)
        d.pop("budget"), d.pop("atoms")
        d["units"] = "lj"
        return d

    def save(self, folder: str | Path, summary: dict | None = None) -> dict[str, Path]:
        """Write ``budget.csv`` (with a budget), then ``result.json`` (``summary``, default :meth:`to_dict`) into
        ``folder`` (made if needed), atomically; returns ``{name: path}``. LJ units, as the fields."""
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        files = {} if self.budget is None else {"budget": self.budget.to_csv(folder / "budget.csv")}
        files["result"] = write_json(folder / "result.json", self.to_dict() if summary is None else summary)
        return files  # the result last: a folder with result.json holds the whole run


#: The ``Atoms.info`` keys of an attractive cross interaction (:func:`~.potential.cross_interaction`).
CROSS_KEYS = ("epsilon_cross", "cutoff_cross")


def assemble_result(budget: EnergyBudget, final: Atoms, thermalized: Atoms, radius: float, velocity: float, dt: float,
                    outcome: str, stop_reason: str, stop_time: float, settings: NVESettings, touched: bool,
                    angle: float = 0.0) -> CollisionResult:
    """The :class:`CollisionResult` of a finished NVE stage: restitution by the budget and by the centres of mass
    (normal, and tangential for an oblique ``angle`` in degrees), drift and reliability against ``settings``, a
    vaporised pair called a shatter (sigma, sigma/tau, tau)."""
    th = thermalized.info.get("thermalization", {})
    warnings = []
    k0 = budget.kinetic_cm[0]
    d_thermal = budget.thermal[-1] - budget.thermal[0]
    d_pot = budget.potential[-1] - budget.potential[0]
    arg = 1.0 - (d_thermal + d_pot) / k0
    if arg < 0:
        warnings.append(f"energy budget gives 1 - (dE_thermal + dE_pot)/K_cm = {arg:.3g} < 0: the energy error "
                        "exceeds the rebound energy; restitution reported as 0")
    e_budget = math.sqrt(arg) if arg > 0 else 0.0
    v_rel0 = budget.vz2[0] - budget.vz1[0]
    e_cm = -(budget.vz2[-1] - budget.vz1[-1]) / v_rel0
    e_t = None if angle == 0.0 else float((budget.vx2[-1] - budget.vx1[-1]) / (budget.vx2[0] - budget.vx1[0]))
    drift_abs = budget.energy_drift_abs()
    drift = drift_abs / abs(budget.total[0])
    max_drift = settings.max_drift
    if drift > max_drift:
        warnings.append(f"relative energy drift {drift:.2e} exceeds the bound {max_drift:.1e} (reduce dt)")
    if drift_abs > settings.max_budget_error * k0:
        warnings.append(f"energy error {drift_abs:.3g} epsilon exceeds {settings.max_budget_error:g} x K_cm = "
                        f"{settings.max_budget_error * k0:.3g} epsilon: the budget restitution is dominated by "
                        "integration error (reduce dt)")
    integration_ok = not warnings and outcome != "undecided" and touched
    for name, e in (("budget", e_budget), ("centre-of-mass", e_cm)):
        if e > 1.0:  # more rebound than impact: thermal or elastic energy of the particles went into the rebound
            warnings.append(f"{name} restitution {e:.4g} > 1: the particles' thermal and potential energy, not the "
                            "impact, dominate the rebound (a faster impact or larger particles measure e)")
    t_final = float(budget.temperature[-1])
    if outcome == "bounce" and t_final > VAPOUR_TEMPERATURE:
        outcome, stop_reason = "shatter", (f"separated, but at T = {t_final:.3g} epsilon/kB, above the LJ critical "
                                           f"temperature ({VAPOUR_TEMPERATURE:g}): the particles are vaporising")
    if outcome == "undecided":
        warnings.append("run reached max_time without the particles separating or being judged stuck")
    if not touched:
        warnings.append("the particles never came within the inter-particle cutoff")
    return CollisionResult(
        radius=radius, velocity=velocity, seed=th.get("seed"),
        temperature=th.get("temperature"), thermostat_steps=th.get("steps"), dt=dt,
        n_atoms=len(final), n_per_particle=budget.n1, outcome=outcome, stop_reason=stop_reason, stop_time=stop_time,
        restitution=e_budget, restitution_cm=float(e_cm), angle=angle, restitution_tangential=e_t,
        energy_drift=float(drift), energy_drift_abs=float(drift_abs),
        max_drift=max_drift, reliable=not warnings, integration_ok=integration_ok, warnings=warnings,
        initial_temperature=float(budget.temperature[0]), final_temperature=float(budget.temperature[-1]),
        kinetic_cm_initial=float(k0), kinetic_cm_final=float(budget.kinetic_cm[-1]),
        rotational_final=float(budget.rotational[-1]), dissipated_thermal=float(d_thermal),
        dissipated_potential=float(d_pot), channels=budget.channels(),
        max_temperature=float(max(budget.temperature1.max(), budget.temperature2.max())),
        registry=dict(thermalized.info.get("registry", {})),
        cross_interaction={k: float(thermalized.info[k]) for k in CROSS_KEYS} if CROSS_KEYS[0] in thermalized.info
        else None, loading=loading_fit(budget, radius), wall_seconds=0.0,
        budget=budget, atoms=final)


__all__ = ["CollisionResult", "assemble_result"]
