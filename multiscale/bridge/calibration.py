"""Calibration of the mesoscale JKR contact's viscoelastic damping eta (LAMMPS ``damping viscoelastic``,
F = -eta m* a v_n, eta in 1/(d sqrt(d/g))) against the atomistic e(v) fit, by root-finding (scipy ``brentq``) on real
two-sphere LAMMPS impacts: LAMMPS refuses ``damping coeff_restitution`` with ``jkr``. Mesoscale speeds (d/sqrt(d/g))
are matched to atomistic ones (sigma/tau) through the ratio of the two yield speeds, an assumption.

Background: ``docs/bridge.md``.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

from scipy.optimize import brentq

from ..contact import hertz_contact_time, sticking_velocity
from ..errors import MultiscaleError, check_real
from ..mesoscale.contact_model import ContactModel
from ..mesoscale.material import Material
from ..mesoscale.two_body import impact
from .dissipation import DissipationFit


#: Two-sphere impacts of the calibration: time step t_c / STEPS_PER_CONTACT, run length RUN_CONTACT_TIMES t_c.
STEPS_PER_CONTACT, RUN_CONTACT_TIMES = 1000, 60
#: The bracket on eta grows by BRACKET_GROWTH from the natural scale 1/(t_c R*) up to MAX_DAMPING_SCALE times it.
BRACKET_GROWTH, MAX_DAMPING_SCALE = 4.0, 1e6
#: brentq tolerances: absolute (times the bracket end) and relative; iteration limit.
BRENTQ_XTOL, BRENTQ_RTOL, BRENTQ_MAXITER = 1e-6, 1e-10, 60


class CalibrationError(MultiscaleError, ValueError):
    """No damping coefficient can reproduce the target restitution.

    Raised by :func:`calibrate` when the target e is outside (0, 1], above the undamped JKR value, or below what
    damping up to :data:`MAX_DAMPING_SCALE` times the natural scale gives.
    """


@dataclass
class Calibration:
    """The calibrated coefficient, the bridge used, and target vs simulated e at each calibration speed.

    Attributes
    ----------
    damping : float
        Calibrated viscoelastic coefficient eta, in 1/(d sqrt(d/g)).
    reference_speed : float
        Mesoscale speed at which e is matched exactly, in d/sqrt(d/g).
    yield_speed_meso : float
        Mesoscale yield speed v_y,meso of the bridge, in d/sqrt(d/g).
    yield_speed_atom : float
        Atomistic yield speed v_y,atom from the fit, in sigma/tau.
    speeds : list of float
        Mesoscale calibration speeds, ascending, in d/sqrt(d/g).
    targets : list of float
        e_fit(v x v_y,atom / v_y,meso) at each speed (dimensionless).
    simulated : list of float
        LAMMPS e at each speed with the calibrated eta, 0 where the spheres stuck (dimensionless).
    residuals : list of float
        simulated - target at each speed (dimensionless).
    lammps_runs : int
        Number of LAMMPS impacts run.
    """
    damping: float
    reference_speed: float
    yield_speed_meso: float
    yield_speed_atom: float
    speeds: list
    targets: list
    simulated: list
    residuals: list
    lammps_runs: int

    def to_dict(self) -> dict:
        """The calibration as a plain dict.

        Returns
        -------
        dict
            Every field (:func:`dataclasses.asdict`), units as in the attributes.
        """
        return asdict(self)


def simulated_restitution(material: Material, eta: float, velocity: float, friction: float | None = None) -> float:
    """Coefficient of restitution of a head-on two-sphere JKR impact in LAMMPS with viscoelastic damping.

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
    law = ContactModel.from_material(material, damping=eta, friction=friction)
    t_c = hertz_contact_time(material.pair_contact(), velocity)
    res = impact(material, law, velocity, t_c / STEPS_PER_CONTACT, RUN_CONTACT_TIMES * t_c)
    return 0.0 if res.stuck else res.restitution


def dem_velocity(v_atom, v_y_atom: float, v_y_meso: float):
    """The scale bridge (the recorded assumption): the DEM speed (d/sqrt(d/g)) of an atomistic one (sigma/tau),
    at the same ratio to the yield speed, v_atom / (v_y,atom / v_y,meso)."""
    return v_atom / (v_y_atom / v_y_meso)


def law_restitution(material: Material, law: ContactModel, velocity: float, wall: bool = False) -> tuple[float, str]:
    """Normal restitution and outcome of one real LAMMPS head-on impact with ``law``: two spheres at relative speed
    ``velocity`` (d/sqrt(d/g)), or one sphere onto the flat wall (``wall``). Time step t_c /
    :data:`STEPS_PER_CONTACT`, :data:`RUN_CONTACT_TIMES` t_c. Returns (e, ``"stick"`` or ``"bounce"``); e is 0 for a
    stick."""
    contact = material.wall_contact() if wall else material.pair_contact()
    t_c = hertz_contact_time(contact, velocity)
    res = impact(material, law, velocity, t_c / STEPS_PER_CONTACT, RUN_CONTACT_TIMES * t_c, wall=wall)
    return (0.0, "stick") if res.stuck else (res.restitution, "bounce")


def _damping_bracket(material: Material, target: float, v_ref: float, friction: float | None) -> tuple[float, int]:
    """The smallest eta = 1/(t_c R*) x BRACKET_GROWTH^k whose e at ``v_ref`` is below ``target`` (the upper end
    of the brentq bracket), and the LAMMPS runs it took; CalibrationError beyond MAX_DAMPING_SCALE x 1/(t_c R*)."""
    scale = 1.0 / (hertz_contact_time(material.pair_contact(), v_ref) * material.pair_contact().radius)
    hi, runs = scale, 0
    while True:
        e_hi = simulated_restitution(material, hi, v_ref, friction)
        runs += 1
        if e_hi < target:
            return hi, runs
        if hi > MAX_DAMPING_SCALE * scale:
            raise CalibrationError(f"target e = {target:.4g} at v = {v_ref:g} d/tau is below what viscoelastic "
                                   f"damping up to {hi:.4g} gives ({e_hi:.4g})")
        hi *= BRACKET_GROWTH


def calibrate(fit: DissipationFit, material: Material, yield_speed_meso: float = 1.0, speeds=None,
              friction: float | None = None) -> Calibration:
    """Find eta so that the LAMMPS e at the reference speed equals e_fit(v x v_y,atom / v_y,meso).

    Parameters
    ----------
    fit : DissipationFit
        The atomistic e(v) fit (speeds in sigma/tau); its ``v_y`` is v_y,atom.
    material : Material
        The spheres' material, in DEM reduced units (Young's modulus in m g/d^2, surface energy in m g/d).
    yield_speed_meso : float, default 1.0
        Mesoscale yield speed v_y,meso > 0, in d/sqrt(d/g) (default: the report's speed of first break-up).
    speeds : iterable of float, optional
        Mesoscale calibration speeds > 0, in d/sqrt(d/g). Default: the fit's atomistic speeds at or above v_y,atom
        mapped onto the mesoscale (the fastest one if none is). The reference speed is the median (the upper one of
        an even count).
    friction : float, optional
        Mindlin friction coefficient mu (dimensionless); None: no tangential model.

    Returns
    -------
    Calibration
        eta (1/(d sqrt(d/g))), the bridge, and target vs simulated e at every speed.

    Raises
    ------
    ParameterError
        ``yield_speed_meso`` or a speed is not positive.
    CalibrationError
        The target at the reference speed is outside (0, 1] or above the undamped e, or lies below what damping up
        to :data:`MAX_DAMPING_SCALE` (1e6) times the natural scale 1/(t_c R*) gives.
    multiscale.errors.LammpsError
        LAMMPS failed.

    Notes
    -----
    Scale bridge (an assumption, recorded): a mesoscale impact at speed v corresponds to an atomistic collision at
    v x v_y,atom / v_y,meso. The bracket on eta grows by :data:`BRACKET_GROWTH` from 1/(t_c R*) until the simulated
    e falls below the target; then brentq. One coefficient cannot follow an arbitrary e(v): the residuals at the
    other speeds are reported. Background: ``docs/bridge.md``.
    """
    v_y_meso = check_real("yield_speed_meso", yield_speed_meso, 0.0, None, lo_open=True)
    v_y_atom = fit.values[fit.names.index("v_y")]
    ratio = v_y_atom / v_y_meso
    if speeds is None:
        speeds = [dem_velocity(v, v_y_atom, v_y_meso) for v in fit.speeds if v >= v_y_atom] or \
            [dem_velocity(fit.speeds[-1], v_y_atom, v_y_meso)]
    speeds = sorted(check_real("speeds", s, 0.0, None, lo_open=True) for s in speeds)
    targets = [float(fit(s * ratio)) for s in speeds]
    ref_index = len(speeds) // 2
    v_ref, target = speeds[ref_index], targets[ref_index]
    runs = 0
    if not 0.0 < target <= 1.0:
        raise CalibrationError(f"target e = {target:.4g} at v = {v_ref:g} d/tau is outside (0, 1]")
    e_undamped = simulated_restitution(material, 0.0, v_ref, friction)
    runs += 1
    v_s = sticking_velocity(material.pair_contact())
    if target > e_undamped:
        raise CalibrationError(f"target e = {target:.4g} at v = {v_ref:g} d/tau is above the undamped JKR value "
                               f"{e_undamped:.4g} (adhesion alone, V_s = {v_s:.4g}): no damping can reach it; "
                               f"raise yield_speed_meso or soften the adhesion")
    hi, tries = _damping_bracket(material, target, v_ref, friction)
    runs += tries

    def f(eta):
        nonlocal runs
        runs += 1
        return simulated_restitution(material, eta, v_ref, friction) - target

    eta = brentq(f, 0.0, hi, xtol=BRENTQ_XTOL * hi, rtol=BRENTQ_RTOL, maxiter=BRENTQ_MAXITER)
    simulated = [simulated_restitution(material, eta, s, friction) for s in speeds]
    runs += len(speeds)
    return Calibration(float(eta), v_ref, v_y_meso, v_y_atom, speeds, targets, simulated,
                       [s - t for s, t in zip(simulated, targets, strict=True)], runs)


__all__ = ["STEPS_PER_CONTACT", "RUN_CONTACT_TIMES", "BRACKET_GROWTH", "MAX_DAMPING_SCALE", "BRENTQ_XTOL",
           "BRENTQ_RTOL", "BRENTQ_MAXITER", "CalibrationError", "Calibration", "calibrate", "dem_velocity",
           "law_restitution", "simulated_restitution"]
