"""Validation of the LAMMPS GRANULAR contact laws against the analytic companion :mod:`multiscale.contact`, with real
two-body runs (:mod:`multiscale.mesoscale.two_body`). Each check returns a :class:`Check` (name, simulated, analytic,
relative error, tolerance, passed). Units: DEM reduced (:class:`multiscale.units.DEMUnits`); :func:`validate_contact`
takes a :class:`Material` already in those units.

Background: ``docs/dem.md``.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace

from ..contact import hertz_contact_time
from ..errors import ParameterError
import numpy as np

from ..laws import PLUGIN_MODELS, ContactModel, DampingTable, Tangential, lookup
from .material import Material
from ..units import DEMUnits
from .timestep import MAX_SPEED, choose_timestep
from .two_body import force_at_overlap, impact, pull_off, three_body_forces


#: The reduced and SI unit of each kind of quantity a check compares (DEM reduced units, :class:`DEMUnits`).
QUANTITY_UNITS = {"force": ("m g", "N"), "length": ("d", "m"), "time": ("sqrt(d/g)", "s"),
                  "dimensionless": ("1", "1")}


@dataclass(frozen=True)
class Check:
    """One comparison of a LAMMPS measurement with theory.

    Attributes
    ----------
    name : str
        What is compared, e.g. ``"jkr pull-off force, two spheres"``.
    simulated : float
        The LAMMPS value, in DEM reduced units of the quantity (force m g, length d, time sqrt(d/g); restitution
        dimensionless).
    analytic : float
        The theoretical value, same unit.
    relative_error : float
        |simulated - analytic| / |analytic| (dimensionless); for zero-valued analytic quantities the error is
        relative to a scale named in ``note``.
    tolerance : float
        Largest accepted ``relative_error`` (dimensionless).
    passed : bool
        ``relative_error`` <= ``tolerance`` (or the qualitative condition the check states).
    note : str, default ""
        How the value was obtained, the formula compared with, or the scale of the error.
    quantity : str, default "dimensionless"
        The kind of ``simulated`` and ``analytic``: a key of :data:`QUANTITY_UNITS`.
    """
    name: str
    simulated: float
    analytic: float
    relative_error: float
    tolerance: float
    passed: bool
    note: str = ""
    quantity: str = "dimensionless"

    def to_dict(self, units: DEMUnits | None = None) -> dict:
        """The check as a plain dict, with its units.

        Parameters
        ----------
        units : DEMUnits, optional
            The reduced units' SI definition (a material made by :func:`~.material.from_si`); then also the
            values in SI.

        Returns
        -------
        dict
            Every field, ``unit`` (the reduced unit of ``simulated`` / ``analytic``: ``m g``, ``d``, ``sqrt(d/g)``
            or ``1``); with ``units``, ``simulated_si``, ``analytic_si`` and ``unit_si`` (N, m, s or 1).
        """
        d = asdict(self)
        reduced, si = QUANTITY_UNITS[self.quantity]
        d["unit"] = reduced
        if units is not None:
            factor = 1.0 if self.quantity == "dimensionless" else units.unit(self.quantity)
            d.update(simulated_si=self.simulated * factor, analytic_si=self.analytic * factor, unit_si=si)
        return d


def _check(name, simulated, analytic, tolerance, scale=None, note="", quantity="dimensionless") -> Check:
    ref = abs(analytic) if scale is None else abs(scale)
    err = abs(simulated - analytic) / ref
    return Check(name, float(simulated), float(analytic), float(err), tolerance, bool(err <= tolerance), note,
                 quantity)


def _pull_off_checks(material: Material, model: str, friction: float | None) -> list[Check]:
    """Pull-off force, detachment overlap (a model that holds contacts in tension) and zero force at the bond
    overlap, for two spheres and a sphere on the wall: the normal model's own companions against LAMMPS."""
    normal = lookup("normal", model)
    law = ContactModel.from_material(material, normal=model, friction=friction)
    checks = []
    for wall, contact, label in ((False, material.pair_contact(), "two spheres"),
                                 (True, material.wall_contact(), "sphere-wall")):
        eq, detach, f_c = normal.bond_overlap(contact), normal.detach_overlap(contact), normal.pulloff_force(contact)
        res = pull_off(material, law, eq, 1.5 * detach if detach < 0 else -0.5 * eq, wall=wall)
        checks.append(_check(f"{model} pull-off force, {label}", res.max_tension, f_c, 0.01,
                             note=f"quasi-static, displacement-controlled; analytic {normal.pulloff_formula}",
                             quantity="force"))
        if detach < 0:
            checks.append(_check(f"{model} detachment overlap, {label}", res.detach_overlap, detach, 0.01,
                                 note="LAMMPS drops the contact at the model's detachment overlap "
                                      "(jkr: -(3 pi^2 gamma^2 R*/(16 E*^2))^(1/3))", quantity="length"))
        checks.append(_check(f"{model} zero force at equilibrium overlap, {label}",
                             force_at_overlap(material, law, eq, wall=wall), 0.0, 1e-6, scale=f_c,
                             note="error relative to the pull-off force", quantity="force"))
    return checks


def _hertz_contact_time_check(material: Material, speed: float, friction: float | None) -> Check:
    elastic = replace(material, surface_energy=0.0)
    contact = elastic.pair_contact()
    t_c = hertz_contact_time(contact, speed)
    res = impact(elastic, ContactModel.from_material(elastic, friction=friction), speed, t_c / 1000, 5 * t_c)
    return _check(f"hertz contact time, v = {speed:g}", res.contact_duration, t_c, 0.02,
                  note="t_c = 2.868 (m*^2/(R* E*^2 v))^(1/5), dt = t_c/1000", quantity="time")


def _sticking_checks(material: Material, model: str, friction: float | None, wall: bool = False) -> list[Check]:
    """Elastic sticking below V_s and e = sqrt(1 - (V_s/v)^2) above it, for a model whose cycle loses W > 0."""
    normal = lookup("normal", model)
    contact = material.wall_contact() if wall else material.pair_contact()
    law = ContactModel.from_material(material, normal=model, friction=friction)
    v_s = normal.sticking_velocity(contact)
    label = "sphere-wall" if wall else "two spheres"
    checks = []
    for k in (0.5, 0.9, 1.5, 2.0, 4.0):
        v = k * v_s
        t_c = hertz_contact_time(contact, v)
        res = impact(material, law, v, t_c / 2000, 40 * t_c, wall=wall)
        if k < 1:
            checks.append(Check(f"{model} elastic impact sticks, {label}, v = {k:g} V_s", float(res.stuck), 1.0,
                                0.0 if res.stuck else 1.0, 0.0, res.stuck,
                                "1 = still in contact after 40 contact times"))
        else:
            checks.append(_check(f"{model} elastic restitution, {label}, v = {k:g} V_s", res.restitution,
                                 (1 - (1 / k) ** 2) ** 0.5, 0.02,
                                 note=f"e = sqrt(1 - (V_s/v)^2), LAMMPS V_s = {v_s:.6g}"))
    return checks


def _damping_check(material: Material, model: str, friction: float | None) -> Check:
    contact = material.pair_contact()
    normal = lookup("normal", model)
    # well above what adhesion alone holds: 3 V_s for a hysteretic model, else 3 x the speed whose kinetic energy
    # fills the adhesive well U(delta0) < 0 (DMT), else 1
    well = -float(normal.energy(contact, normal.bond_overlap(contact)))
    v_s = normal.sticking_velocity(contact) or (2.0 * max(well, 0.0) / contact.mass) ** 0.5
    v = 3.0 * v_s if v_s > 0 else 1.0
    t_c = hertz_contact_time(contact, v)
    scale = 1.0 / (t_c * contact.radius)  # eta ~ 1/(length time): F_d / F_el ~ eta m* v / (E* delta)
    etas = [0.0, 0.03 * scale, 0.1 * scale, 0.3 * scale, 1.0 * scale]
    es = []
    for eta in etas:
        law = ContactModel.from_material(material, normal=model, damping=eta, friction=friction)
        es.append(impact(material, law, v, t_c / 2000, 40 * t_c).restitution)
    drops = [a - b for a, b in zip(es, es[1:], strict=False)]
    monotonic = all(x > 0 for x in drops)
    return Check("viscoelastic damping lowers e monotonically", es[-1], es[0], min(drops) / max(es[0], 1e-300),
                 0.0, monotonic,
                 "restitution at eta = " + ", ".join(f"{x:.4g}: {e:.4f}" for x, e in zip(etas, es, strict=True)))


def _hertz_fast_check(material: Material, friction: float | None, speed: float = 100.0) -> Check:
    elastic = replace(material, surface_energy=0.0)
    contact = elastic.pair_contact()
    ts = choose_timestep(contact, speed)
    t_c = ts.contact_time
    res = impact(elastic, ContactModel.from_material(elastic, friction=friction), speed, ts.dt, 5 * t_c)
    return _check(f"hertz elastic restitution at v = {speed:g}, automatic dt", res.restitution, 1.0, 1e-3,
                  note=f"dt = {ts.dt:.4g} ({ts.governed_by})")


#: Name of the check that the project's pair style and wall (:mod:`multiscale.plugin`) give LAMMPS's forces.
PLUGIN_CHECK = "plugin_matches_granular"
#: Largest relative difference accepted between the plugin's and ``pair granular``'s forces and torques.
PLUGIN_TOLERANCE = 1e-10


def _plugin_check(material: Material, model: str, friction: float | None) -> Check:
    """The plugin (``msgran`` + ``msgran/wall``) with a flat per-contact table against ``pair granular`` + ``fix
    wall/gran`` with the same viscoelastic eta: forces and torques of the oblique three-sphere collision
    (:func:`~.two_body.three_body_forces`), free and on the wall, every 25 steps; max |difference| / max |force|.
    Its speed v makes the third sphere's approach (~1 d at ~v) last 40 contact times t_c(v) whatever the material
    (t_c ~ v^(-1/5): v = (40 t_c(1))^(-5/4)); dt = t_c(v)/50 for 2.2 d / v."""
    contact = material.pair_contact()
    speed = (40.0 * hertz_contact_time(contact, 1.0)) ** -1.25
    t_c = hertz_contact_time(contact, speed)
    eta = 0.1 / (t_c * contact.radius)
    granular = ContactModel.from_material(material, normal=model, damping=eta, friction=friction)
    table = granular.with_damping(DampingTable((0.1 * speed, 10.0 * speed), (eta, eta)))
    steps = int(math.ceil(2.2 / speed / (t_c / 50)))
    worst, scale = 0.0, 0.0
    for wall in (False, True):
        ref, mine = (three_body_forces(material, law, speed, t_c / 50, steps, every=25, wall=wall)
                     for law in (granular, table))
        worst, scale = max(worst, float(np.abs(mine - ref).max())), max(scale, float(np.abs(ref).max()))
    err = worst / scale if scale > 0 else float("inf")
    return Check(PLUGIN_CHECK, worst, 0.0, err, PLUGIN_TOLERANCE, bool(err <= PLUGIN_TOLERANCE),
                 f"max |F, T (msgran) - F, T (pair granular)| / max |F, T| = {err:.3g} over an oblique spinning "
                 f"three-sphere collision at v = {speed:.4g}, free and on the wall ({model}, eta = {eta:.4g}, "
                 f"friction {friction}; {steps} steps); simulated = the largest difference, m g or m g d "
                 f"(inf: no contact formed)", "force")


def validate_contact(material: Material, model: str = "jkr", impact_speed: float = 1.0,
                     friction: float | None = None) -> list[Check]:
    """Run all checks of a LAMMPS contact law against theory, with real two-body runs.

    Parameters
    ----------
    material : Material
        The spheres' material, in DEM reduced units (Young's modulus in m g/d^2, surface energy in m g/d).
    model : str, default "jkr"
        Normal contact model, a name of ``multiscale.laws.REGISTRY['normal']``; a cohesive one (``jkr``, ``dmt``)
        needs a surface energy > 0.
    impact_speed : float, default 1.0
        Relative speed of the Hertz contact-time check, in d/sqrt(d/g).
    friction : float, optional
        Mindlin friction coefficient mu (dimensionless) carried by every law; head-on results must not change.
        None: no tangential model.

    Returns
    -------
    list of Check
        Always: the Hertz contact time at ``impact_speed`` and the elastic Hertz restitution at v = 100 with the
        automatic step, and the monotonic drop of e with viscoelastic damping under ``model``. A cohesive model:
        its pull-off force and zero force at its bond overlap, and, where it holds contacts in tension (``jkr``),
        its detachment overlap, for two spheres and on the wall. A model whose elastic cycle loses energy
        (``jkr``): elastic sticking at 0.5 and 0.9 V_s and restitution e = sqrt(1 - (V_s/v)^2) at 1.5, 2 and 4 V_s,
        for two spheres and on the wall. Each model's analytic values are its registry class's companions. A
        model the project's pair style runs (``hertz``, ``jkr``): :data:`PLUGIN_CHECK`, its forces and torques
        against ``pair granular``'s.

    Raises
    ------
    ParameterError
        ``model`` is unknown, a cohesive model is asked for with no surface energy, or ``friction`` is invalid.
    multiscale.errors.LammpsError
        LAMMPS failed during a run.
    """
    normal = lookup("normal", model, "model")
    if normal.cohesive and material.surface_energy <= 0:
        raise ParameterError("surface_energy", material.surface_energy, f"> 0 for model {model}")
    if friction is not None:
        Tangential(friction)  # checked before any run
    if normal.cohesive and normal.work_to_separate(material.pair_contact()) > 0:  # the sticking checks' speeds
        top = 4.0 * max(normal.sticking_velocity(c) for c in (material.pair_contact(), material.wall_contact()))
        if top > MAX_SPEED:
            raise ParameterError("material", f"JKR sticking speed V_s = {top / 4:.4g} d/sqrt(d/g)",
                                 f"a material whose sticking checks (up to 4 V_s) stay within {MAX_SPEED:g} "
                                 f"d/sqrt(d/g): adhesion that strong against the sphere's weight (a tiny diameter "
                                 f"or a large surface energy) needs a larger diameter or a smaller surface energy")
    f = friction
    checks = [_hertz_contact_time_check(material, impact_speed, f), _hertz_fast_check(material, f)]
    if normal.cohesive:
        checks += _pull_off_checks(material, model, f)
        if normal.work_to_separate(material.pair_contact()) > 0:
            checks += _sticking_checks(material, model, f) + _sticking_checks(material, model, f, wall=True)
    checks.append(_damping_check(material if normal.cohesive else replace(material, surface_energy=0.0), model, f))
    if model in PLUGIN_MODELS["normal"]:  # the per-contact law runs in the plugin: it must be LAMMPS's law
        checks.append(_plugin_check(material, model, f))
    return checks


__all__ = ["QUANTITY_UNITS", "PLUGIN_CHECK", "PLUGIN_TOLERANCE", "Check", "validate_contact"]
