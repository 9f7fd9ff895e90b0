"""Calibration of the mesoscale JKR contact's viscoelastic damping against the atomistic e(v) fit.

LAMMPS refuses ``damping coeff_restitution`` with ``jkr``, so the coefficient eta of ``damping viscoelastic``
(F = -eta m* a v_n; DEM reduced units, 1/(d sqrt(d/g))) is found by root-finding (scipy ``brentq``) on real
two-sphere LAMMPS impacts until the simulated e equals the target at the reference speed; the residuals at the other
calibration speeds are reported (one coefficient cannot follow an arbitrary e(v)).

Scale bridge (an assumption, recorded): a mesoscale impact at speed v (d/tau) corresponds to an atomistic collision
at v x v_y,atom / v_y,meso, i.e. both scales are compared at the same ratio to their yield speed. v_y,atom comes from
the fit; v_y,meso is the mesoscale speed at which plastic dissipation sets in, a property of the material that the
caller states (default 1 d/tau: the report's speed of first break-up).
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


class CalibrationError(MultiscaleError, ValueError):
    """No damping coefficient can reproduce the target restitution."""


@dataclass
class Calibration:
    """The calibrated coefficient, the bridge used, and target vs simulated e at each calibration speed."""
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
        return asdict(self)


def simulated_restitution(material: Material, eta: float, speed: float, friction: float | None = None) -> float:
    """e of a head-on two-sphere JKR impact in LAMMPS at ``speed`` with viscoelastic damping ``eta`` (reduced)."""
    law = ContactModel.from_material(material, damping=eta, friction=friction)
    t_c = hertz_contact_time(material.pair_contact(), speed)
    res = impact(material, law, speed, t_c / 1000, 60 * t_c)
    return 0.0 if res.stuck else res.restitution


def calibrate(fit: DissipationFit, material: Material, yield_speed_meso: float = 1.0, speeds=None,
              friction: float | None = None) -> Calibration:
    """Find eta so that the LAMMPS e at the reference speed equals e_fit(v x v_y,atom / v_y,meso).

    ``speeds`` (reduced, mesoscale): default the fit's atomistic speeds above v_y mapped onto the mesoscale; the
    reference is their median. Fails with :class:`CalibrationError` when a target exceeds 1 or the undamped e, or
    lies below what damping up to 1e6 times the natural scale 1/(t_c R*) gives."""
    v_y_meso = check_real("yield_speed_meso", yield_speed_meso, 0.0, None, lo_open=True)
    v_y_atom = fit.values[fit.names.index("v_y")]
    ratio = v_y_atom / v_y_meso
    if speeds is None:
        speeds = [v / ratio for v in fit.speeds if v >= v_y_atom] or [fit.speeds[-1] / ratio]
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
    scale = 1.0 / (hertz_contact_time(material.pair_contact(), v_ref) * material.pair_contact().radius)
    hi = scale
    while True:
        e_hi = simulated_restitution(material, hi, v_ref, friction)
        runs += 1
        if e_hi < target:
            break
        if hi > 1e6 * scale:
            raise CalibrationError(f"target e = {target:.4g} at v = {v_ref:g} d/tau is below what viscoelastic "
                                   f"damping up to {hi:.4g} gives ({e_hi:.4g})")
        hi *= 4.0

    def f(eta):
        nonlocal runs
        runs += 1
        return simulated_restitution(material, eta, v_ref, friction) - target

    eta = brentq(f, 0.0, hi, xtol=1e-6 * hi, rtol=1e-10, maxiter=60)
    simulated = [simulated_restitution(material, eta, s, friction) for s in speeds]
    runs += len(speeds)
    return Calibration(float(eta), v_ref, v_y_meso, v_y_atom, speeds, targets, simulated,
                       [s - t for s, t in zip(simulated, targets)], runs)
