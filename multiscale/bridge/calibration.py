"""Calibration of the mesoscale JKR contact's viscoelastic damping (LAMMPS ``damping viscoelastic``,
F = -eta m* a v_n, eta in 1/(d sqrt(d/g))) against the atomistic e(v), speed by speed: at each swept atomistic speed
v_i, mapped onto the DEM by the measured scale (:mod:`multiscale.bridge.scale`), scipy ``brentq`` finds the eta_i
whose real two-sphere LAMMPS impact gives the atomistic mean e_i. One constant eta cannot follow the atomistic e(v)
(viscoelastic Hertz damping makes 1 - e grow only as v^(1/5), Brilliantov et al., Phys. Rev. E 53 (1996) 5382,
while the LJ particles go from e ~ 0.96 to 0.5 between 0.7 and 1 sigma/tau), so the contact carries the table
eta(v) (:class:`multiscale.laws.DampingTable`). LAMMPS refuses ``damping coeff_restitution`` with
``jkr``.

Background: ``docs/bridge.md``.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

from scipy.optimize import brentq

from ..contact import hertz_contact_time, hertz_max_overlap
from ..errors import MultiscaleError, ParameterError, check_real
from ..laws import ContactModel
from ..mesoscale.material import Material, check_material_and_law
from ..mesoscale.two_body import impact, pairs_impact


#: Two-sphere impacts of the calibration: time step t_c / STEPS_PER_CONTACT, run length RUN_CONTACT_TIMES t_c.
STEPS_PER_CONTACT, RUN_CONTACT_TIMES = 1000, 60
#: The bracket on eta grows by BRACKET_GROWTH from the natural scale 1/(t_c R*) up to MAX_DAMPING_SCALE times it.
BRACKET_GROWTH, MAX_DAMPING_SCALE = 4.0, 1e6
#: brentq tolerances: absolute (times the bracket end) and relative; iteration limit.
BRENTQ_XTOL, BRENTQ_RTOL, BRENTQ_MAXITER = 1e-6, 1e-10, 60
#: Relative step of the central difference de/deta that gives eta's uncertainty.
_DAMPING_STEP = 0.01


#: Largest Hertz estimate of the maximum overlap (fraction of the sphere radius) a head-on impact may reach: past one
#: radius the spheres pass through each other (e < 0 at ~4 R), and no restitution is defined.
PASS_THROUGH_FRACTION = 1.0


def check_impact_speeds(material: Material, velocities, wall: bool = False, name: str = "velocity") -> None:
    """Refuse, before any run, a head-on impact speed (d/sqrt(d/g)) whose Hertz maximum overlap (Johnson 1985,
    eq. 11.24) exceeds :data:`PASS_THROUGH_FRACTION` of the sphere radius.

    Raises
    ------
    multiscale.errors.ParameterError
        Naming ``name`` and the largest speed the contact takes.
    """
    contact = material.wall_contact() if wall else material.pair_contact()
    limit = PASS_THROUGH_FRACTION * contact.sphere_radius
    for v in velocities:
        overlap = hertz_max_overlap(contact, v)
        if overlap > limit:  # the Hertz overlap grows as v^(4/5)
            top = v * (limit / overlap) ** 1.25
            raise ParameterError(name, v, f"a speed whose Hertz overlap stays within {PASS_THROUGH_FRACTION:g} "
                                          f"sphere radius, <= {top:.4g} d/sqrt(d/g) for this contact (past it the "
                                          f"spheres pass through each other: no restitution)")


class CalibrationError(MultiscaleError, ValueError):
    """No damping coefficient can reproduce the target restitution at some speed.

    Raised by :func:`calibrate` when a target e is not positive, when the undamped JKR contact already sticks at its
    speed, or when it lies below what damping up to :data:`MAX_DAMPING_SCALE` times the natural scale gives.
    """


@dataclass
class Calibration:
    """The calibrated damping table, the targets and what LAMMPS gives with it.

    Attributes
    ----------
    speeds_atomistic : list of float
        The atomistic speeds v_i, ascending, sigma/tau.
    speeds : list of float
        The same speeds on the DEM, scale.speed x v_i, d/sqrt(d/g).
    targets, target_sems : list of float, list of float or None
        The atomistic mean e_i and its standard error (None for one seed), dimensionless.
    damping : list of float
        eta_i, 1/(d sqrt(d/g)).
    damping_uncertainty : list of float or None
        sigma_e / |de/deta| at each speed (finite difference in LAMMPS), 1/(d sqrt(d/g)); None without a sigma_e.
    simulated : list of float
        LAMMPS e at v_i with eta_i (dimensionless).
    residuals : list of float
        simulated - target (dimensionless).
    undamped : list of bool
        True where the target lies at or above the undamped contact's e (eta = 0 there and the residual says by how
        much the contact falls short: thermal kicks can give a small MD particle a normal e above 1).
    lammps_runs : int
        Two-sphere impacts run.
    """
    speeds_atomistic: list
    speeds: list
    targets: list
    target_sems: list
    damping: list
    damping_uncertainty: list
    simulated: list
    residuals: list
    undamped: list
    lammps_runs: int

    def to_dict(self) -> dict:
        """The calibration as a plain dict.

        Returns
        -------
        dict
            Every field (:func:`dataclasses.asdict`), units as in the attributes.
        """
        return asdict(self)


def simulated_restitution(material: Material, eta: float, velocity: float, friction: float | None = None,
                          normal: str = "jkr") -> float:
    """Coefficient of restitution of a head-on two-sphere impact in LAMMPS with viscoelastic damping.

    Parameters
    ----------
    material : Material
        The spheres' material, in DEM reduced units (Young's modulus in m g/d^2, surface energy in m g/d).
    eta : float
        Viscoelastic damping coefficient, in 1/(d sqrt(d/g)); 0: undamped.
    velocity : float
        Relative impact velocity > 0, in d/sqrt(d/g).
    friction : float, optional
        Mindlin friction coefficient mu (dimensionless); None: no tangential model.
    normal : str, optional
        Normal model, a name of ``multiscale.laws.REGISTRY['normal']`` (``hertz`` whenever gamma = 0).

    Returns
    -------
    float
        e (dimensionless); 0 when the spheres stuck.

    Raises
    ------
    ParameterError
        ``velocity`` is out of range.
    multiscale.errors.SimulationError
        The spheres never touched.
    multiscale.errors.LammpsError
        LAMMPS failed.

    Notes
    -----
    Time step t_c / :data:`STEPS_PER_CONTACT`, run length :data:`RUN_CONTACT_TIMES` t_c, with t_c the Hertz contact
    time at ``velocity``.
    """
    return _restitution(material, ContactModel.from_material(material, normal, friction=friction), eta, velocity)


def _restitution(material: Material, undamped: ContactModel, eta: float, velocity: float) -> float:
    """e of the two-sphere impact at ``velocity`` (d/sqrt(d/g)) with ``undamped`` given damping ``eta``; 0 stuck."""
    t_c = hertz_contact_time(material.pair_contact(), velocity)
    res = impact(material, undamped.with_damping(eta), velocity, t_c / STEPS_PER_CONTACT, RUN_CONTACT_TIMES * t_c)
    return 0.0 if res.stuck else res.restitution


def law_restitution(material: Material, law: ContactModel, velocity: float, wall: bool = False,
                    past_radius: bool = False) -> tuple[float, str]:
    """Normal restitution and outcome of one real LAMMPS head-on impact with ``law``: two spheres at relative speed
    ``velocity`` (d/sqrt(d/g)), or one sphere onto the flat wall (``wall``). Time step t_c /
    :data:`STEPS_PER_CONTACT`, :data:`RUN_CONTACT_TIMES` t_c. Returns (e, ``"stick"`` or ``"bounce"``); e is 0 for a
    stick. Speeds past :func:`check_impact_speeds`, and arguments of other types, are refused before the run, unless
    ``past_radius`` (the bridge's own check of a calibrated speed, which :func:`calibrate` ran there and whose row
    states its Hertz overlap: the e is then the calibration's, not a prediction)."""
    check_material_and_law(material, law)
    if not past_radius:
        check_impact_speeds(material, [velocity], wall)
    contact = material.wall_contact() if wall else material.pair_contact()
    t_c = hertz_contact_time(contact, velocity)
    res = impact(material, law, velocity, t_c / STEPS_PER_CONTACT, RUN_CONTACT_TIMES * t_c, wall=wall)
    return (0.0, "stick") if res.stuck else (res.restitution, "bounce")


def law_restitutions(material: Material, law: ContactModel, velocities, wall: bool = False) -> list[tuple[float, str]]:
    """:func:`law_restitution` at every speed of ``velocities`` (d/sqrt(d/g)), all pairs in ONE LAMMPS run
    (:func:`~multiscale.mesoscale.two_body.pairs_impact`): time step the fastest pair's t_c /
    :data:`STEPS_PER_CONTACT`, run length :data:`RUN_CONTACT_TIMES` times the slowest pair's t_c. Returns one (e,
    outcome) per speed, in order; speeds past :func:`check_impact_speeds` (and arguments of other types) are
    refused before the run."""
    check_material_and_law(material, law)
    check_impact_speeds(material, velocities, wall, "velocities")
    contact = material.wall_contact() if wall else material.pair_contact()
    t_c = [hertz_contact_time(contact, v) for v in velocities]
    res = pairs_impact(material, law, velocities, min(t_c) / STEPS_PER_CONTACT, RUN_CONTACT_TIMES * max(t_c),
                       wall=wall)
    return [(0.0, "stick") if r.stuck else (r.restitution, "bounce") for r in res]


def _damping_bracket(material: Material, target: float, v_ref: float, law: ContactModel) -> tuple[float, int]:
    """The smallest eta = 1/(t_c R*) x BRACKET_GROWTH^k whose e at ``v_ref`` is below ``target`` (the upper end
    of the brentq bracket), and the LAMMPS runs it took; CalibrationError beyond MAX_DAMPING_SCALE x 1/(t_c R*)."""
    scale = 1.0 / (hertz_contact_time(material.pair_contact(), v_ref) * material.pair_contact().radius)
    hi, runs = scale, 0
    while True:
        e_hi = _restitution(material, law, hi, v_ref)
        runs += 1
        if e_hi < target:
            return hi, runs
        if hi > MAX_DAMPING_SCALE * scale:
            raise CalibrationError(f"target e = {target:.4g} at v = {v_ref:g} d/tau is below what viscoelastic "
                                   f"damping up to {hi:.4g} gives ({e_hi:.4g})")
        hi *= BRACKET_GROWTH


def _calibrate_one(material: Material, v: float, target: float, law: ContactModel,
                   allow_stuck: bool = False) -> tuple[float, bool, int]:
    """eta whose two-sphere impact at ``v`` (d/sqrt(d/g)) with ``law`` gives ``target``, whether the target lies
    above the undamped e (eta = 0 then; with ``allow_stuck`` also where the undamped contact sticks), and the
    LAMMPS runs it took."""
    if not target > 0.0:
        raise CalibrationError(f"target e = {target:.4g} at v = {v:g} d/tau is not positive: a contact that sticks "
                               f"cannot be calibrated by damping")
    e_undamped = _restitution(material, law, 0.0, v)
    if e_undamped == 0.0 and allow_stuck:  # the best the contact does: it sticks (simulated e 0, the residual says)
        return 0.0, True, 1
    if e_undamped == 0.0:
        v_s = law.normal.sticking_velocity(material.pair_contact())
        raise CalibrationError(f"target e = {target:.4g} at v = {v:g} d/tau: the undamped {law.normal.model} contact "
                               f"already sticks "
                               f"there (adhesion alone, V_s = {v_s:.4g} d/tau): no damping can reach it")
    if target >= e_undamped:  # thermal kicks can give a small MD particle e > 1: the best a DEM contact does is eta=0
        return 0.0, True, 1
    hi, runs = _damping_bracket(material, target, v, law)
    calls = [0]

    def f(eta):
        calls[0] += 1
        return _restitution(material, law, eta, v) - target

    eta = brentq(f, 0.0, hi, xtol=BRENTQ_XTOL * hi, rtol=BRENTQ_RTOL, maxiter=BRENTQ_MAXITER)
    return float(eta), False, 1 + runs + calls[0]


def _eta_uncertainty(material: Material, eta: float, v: float, sigma_e: float, law: ContactModel) -> float | None:
    """sigma_e / |de/deta| at ``v`` (d/sqrt(d/g)), the slope from eta +- :data:`_DAMPING_STEP` eta in LAMMPS;
    None where e does not move with eta."""
    h = _DAMPING_STEP * eta if eta > 0 else 1.0
    slope = (_restitution(material, law, eta + h, v) - _restitution(material, law, max(eta - h, 0.0), v)) / (2 * h)
    return abs(sigma_e / slope) if slope else None


def calibrate(speeds_atomistic, targets, target_sems, speed_factor: float, material: Material,
              friction: float | None = None, normal: str = "jkr", allow_stuck: bool = False) -> Calibration:
    """The damping table: at each atomistic speed, the eta whose LAMMPS e equals the atomistic mean.

    Parameters
    ----------
    speeds_atomistic : sequence of float
        Atomistic speeds v_i > 0, strictly increasing, sigma/tau.
    targets : sequence of float
        The atomistic mean normal restitution at each, in (0, 1] (dimensionless).
    target_sems : sequence of float or None
        Their standard errors (None or NaN: one seed), dimensionless.
    speed_factor : float
        (d/sqrt(d/g)) per (sigma/tau), > 0: the measured scale (:class:`multiscale.bridge.scale.ScaleMap`).
    material : Material
        The spheres' material, in DEM reduced units (Young's modulus in m g/d^2, surface energy in m g/d).
    friction : float, optional
        Mindlin friction coefficient mu (dimensionless); None: no tangential model.
    normal : str, optional
        Normal model, a name of ``multiscale.laws.REGISTRY['normal']`` (``hertz`` whenever gamma = 0).
    allow_stuck : bool, optional
        Where the undamped contact already sticks (its adhesion alone), take eta = 0, flagged in ``undamped``
        (simulated e 0, the residual -target), instead of refusing: for a measured surface energy, whose atoms
        bounce in some seeds where the DEM contact cannot.

    Returns
    -------
    Calibration

    Raises
    ------
    ParameterError
        Speeds not positive and increasing, lengths that differ, a speed factor that is not positive.
    CalibrationError
        A target that is not positive, a speed where the undamped JKR contact already sticks, or a target below what
        damping up to :data:`MAX_DAMPING_SCALE` (1e6) times 1/(t_c R*) gives. A target at or above the undamped e
        is no error: eta = 0 there, flagged in ``undamped``.
    multiscale.errors.LammpsError
        LAMMPS failed.

    Notes
    -----
    Per speed: the bracket on eta grows by :data:`BRACKET_GROWTH` from 1/(t_c R*) until the simulated e falls below
    the target, then brentq; the uncertainty sigma_e / |de/deta| from a central difference of +-1 % in eta.
    """
    factor = check_real("speed_factor", speed_factor, 0.0, None, lo_open=True)
    v_atom = [check_real("speeds", v, 0.0, None, lo_open=True) for v in speeds_atomistic]
    if len(targets) != len(v_atom) or len(target_sems) != len(v_atom) or not v_atom:
        raise ParameterError("targets", len(targets), f"one target and one standard error per speed ({len(v_atom)})")
    if any(b <= a for a, b in zip(v_atom[:-1], v_atom[1:], strict=True)):
        raise ParameterError("speeds", v_atom, "strictly increasing speeds")
    sems = [None if s is None or s != s else float(s) for s in target_sems]
    law = ContactModel.from_material(material, normal, friction=friction)
    speeds, damping, sigma, simulated, undamped, runs = [], [], [], [], [], 0
    for v, target, sem in zip(v_atom, targets, sems, strict=True):
        v_dem = factor * v
        eta, above, n = _calibrate_one(material, v_dem, float(target), law, allow_stuck)
        undamped.append(above)
        speeds.append(v_dem)
        damping.append(eta)
        sigma.append(None if above or sem is None else _eta_uncertainty(material, eta, v_dem, sem, law))
        simulated.append(_restitution(material, law, eta, v_dem))
        runs += n + (1 if above or sem is None else 3)
    return Calibration(v_atom, speeds, [float(t) for t in targets], sems, damping, sigma, simulated,
                       [s - float(t) for s, t in zip(simulated, targets, strict=True)], undamped, runs)


__all__ = ["PASS_THROUGH_FRACTION", "check_impact_speeds",
           "STEPS_PER_CONTACT", "RUN_CONTACT_TIMES", "BRACKET_GROWTH", "MAX_DAMPING_SCALE", "BRENTQ_XTOL",
           "BRENTQ_RTOL", "BRENTQ_MAXITER", "CalibrationError", "Calibration", "calibrate",
           "law_restitution", "law_restitutions", "simulated_restitution"]
