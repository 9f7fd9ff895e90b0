"""A contact law without a damping table: LAMMPS's elasto-plastic adhesive normal model ``mdr`` (the mechanically-
derived response of Zunker & Kamrin, J. Mech. Phys. Solids 183 (2024) 105492 and 105493), its yield stress fitted to
the atomistic e(v) and measured against the per-contact damping table (issue 24; ``workflows/mdr_alternative.py``).

DEM reduced units throughout (d = 1, m = 1, time sqrt(d/g); stresses m g/d^2, surface energy m g/d, speeds
d/sqrt(d/g)) unless a name says ``atom`` (LJ units: epsilon/sigma^3). ``mdr`` needs ``newton off`` before
``create_box``, so the impacts here have their own set-up (modelled on
:func:`multiscale.mesoscale.two_body.impact`). It splits a pair contact into two sphere-on-rigid-flat contacts and grows
the radii by plastic volume conservation; in its elastic limit it is Hertz with the same E and nu as ``jkr``.

Y between the stages: Y / E* is kept (Y_dem = Y_atom E*_dem / E*_atom, E*_atom the measured Hertz modulus of the
radius' scale, :mod:`multiscale.bridge.scale`); with the speed factor of elastic similarity this keeps the
dimensionless yield speed v_y / sqrt(E*/rho) ~ (Y/E*)^(5/2) of both stages equal.
"""
from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass

import numpy as np
from scipy.optimize import least_squares

from ..contact import hertz_contact_time
from ..errors import ParameterError, SimulationError, check_int, check_real
from ..lammps import Engine, new_instance, number
from ..laws import ContactModel
from ..mesoscale.material import Material
from ..mesoscale.timestep import check_speed

#: Time step of an impact: t_c / STEPS_PER_CONTACT; run length RUN_CONTACT_TIMES t_c (t_c: the Hertz contact time at
#: the impact speed), the rule of :func:`multiscale.bridge.calibration.law_restitution`.
STEPS_PER_CONTACT, RUN_CONTACT_TIMES = 1000, 60
#: Steps between two checks of "touched, apart, receding" (a fraction of a contact time: the run stops at most this
#: many free-flight steps after the spheres separate, which leaves e unchanged).
CHECK_EVERY = 100
#: psi_b of the ``mdr`` model (bulk response when the free surface fraction falls below it; two spheres never get
#: there): LAMMPS's documented example value.
DEFAULT_PSI_B = 0.5
#: Zunker & Kamrin 2024, the reference of every ``mdr`` number here.
MDR_REFERENCE = ("W. Zunker, K. Kamrin, A mechanically-derived contact model for adhesive elastic-perfectly plastic "
                 "particles, Parts I and II, J. Mech. Phys. Solids 183 (2024) 105492, 105493")


@dataclass(frozen=True)
class MdrLaw:
    """The ``mdr`` normal law of two identical spheres, no tangential force (head-on impacts).

    LAMMPS's words: ``mdr E nu Y gamma psi_b eta_n0 damping mdr k``. ``damping mdr 1`` scales eta_n0 by
    sqrt(2 m* E/(1 - nu^2) a) (a Tsuji-like form: dimensionless eta_n0, a speed-independent e in the elastic range);
    ``damping mdr 2`` takes eta_n0 as eta itself (mass/time) while the contact radius is non-zero.

    Attributes
    ----------
    youngs_modulus : float
        Young's modulus E > 0, in m g/d^2.
    poisson : float
        Poisson ratio nu in [0, 0.5) (LAMMPS's ``mdr`` refuses negative values), dimensionless.
    yield_stress : float
        Yield stress Y > 0, in m g/d^2 (the mean contact pressure at first yield is Y (1 + 1.75 exp(-4.4 delta/R)),
        Zunker & Kamrin 2024 Part I).
    surface_energy : float, default 0.0
        Effective surface energy gamma >= 0, in m g/d: the same number as the ``jkr`` gamma (the surface energy per
        surface, half the work of adhesion), because each side of the split contact is a sphere on a rigid flat and
        takes half the energy release rate of the pair.
    damping : float, default 0.0
        eta_n0 >= 0 of ``damping mdr``; dimensionless for ``damping_type`` 1, mass/time (m/sqrt(d/g)) for 2.
    damping_type : int, default 1
        1 or 2 (see the module docstring).
    psi_b : float, default :data:`DEFAULT_PSI_B`
        Bulk-response trigger in [0, 1], dimensionless.

    Raises
    ------
    ParameterError
        A field out of range (checked on construction, before any LAMMPS run).
    """
    youngs_modulus: float
    poisson: float
    yield_stress: float
    surface_energy: float = 0.0
    damping: float = 0.0
    damping_type: int = 1
    psi_b: float = DEFAULT_PSI_B

    def __post_init__(self):
        check_real("youngs_modulus", self.youngs_modulus, 0.0, None, lo_open=True)
        check_real("poisson", self.poisson, 0.0, 0.5, hi_open=True)
        check_real("yield_stress", self.yield_stress, 0.0, None, lo_open=True)
        check_real("surface_energy", self.surface_energy, 0.0, None)
        check_real("damping", self.damping, 0.0, None)
        check_int("damping_type", self.damping_type, 1, 2)
        check_real("psi_b", self.psi_b, 0.0, 1.0)

    @classmethod
    def from_material(cls, material: Material, yield_stress: float, damping: float = 0.0,
                      damping_type: int = 1, adhesive: bool = True) -> MdrLaw:
        """The ``mdr`` law of a :class:`~multiscale.mesoscale.material.Material` with yield stress ``yield_stress``.

        Parameters
        ----------
        material : Material
            E (m g/d^2), nu and gamma (m g/d) are taken from it.
        yield_stress : float
            Y > 0, in m g/d^2.
        damping : float, default 0.0
            eta_n0 >= 0 (dimensionless for ``damping_type`` 1).
        damping_type : int, default 1
            1 or 2.
        adhesive : bool, default True
            False: gamma = 0.

        Returns
        -------
        MdrLaw
            DEM reduced units.

        Raises
        ------
        ParameterError
            ``material`` is not a Material, or a value out of range.
        """
        if not isinstance(material, Material):
            raise ParameterError("material", type(material).__name__, "a multiscale.mesoscale.Material")
        return cls(material.youngs_modulus, material.poisson, yield_stress,
                   material.surface_energy if adhesive else 0.0, damping, damping_type)

    def words(self) -> list[str]:
        """The words after ``pair_coeff * *``: ``mdr E nu Y gamma psi_b eta_n0 damping mdr k tangential
        linear_nohistory 0 0`` (no tangential force), DEM reduced units."""
        return ["mdr", *(number(x) for x in (self.youngs_modulus, self.poisson, self.yield_stress,
                                             self.surface_energy, self.psi_b, self.damping)),
                "damping", "mdr", str(self.damping_type), "tangential", "linear_nohistory", "0", "0"]

    def to_dict(self) -> dict:
        """Every field as a plain dict (DEM reduced units as in the attributes)."""
        return asdict(self)


def yield_to_dem(yield_atom: float, modulus_atom: float, modulus_dem: float) -> float:
    """Yield stress on the DEM from its atomistic value, Y / E* kept.

    Parameters
    ----------
    yield_atom : float
        Y_atom > 0, in epsilon/sigma^3.
    modulus_atom : float
        E*_atom > 0 of the radius' scale (the measured Hertz modulus), in epsilon/sigma^3.
    modulus_dem : float
        E*_dem > 0 of the DEM sphere pair, E / (2 (1 - nu^2)), in m g/d^2.

    Returns
    -------
    float
        Y_dem = Y_atom E*_dem / E*_atom, in m g/d^2.

    Raises
    ------
    ParameterError
        A value that is not finite and positive.
    """
    y = check_real("yield_atom", yield_atom, 0.0, None, lo_open=True)
    ea = check_real("modulus_atom", modulus_atom, 0.0, None, lo_open=True)
    ed = check_real("modulus_dem", modulus_dem, 0.0, None, lo_open=True)
    return y * ed / ea


def yield_to_atom(yield_dem: float, modulus_atom: float, modulus_dem: float) -> float:
    """The inverse of :func:`yield_to_dem`: Y_atom = Y_dem E*_atom / E*_dem, in epsilon/sigma^3 (``yield_dem`` in
    m g/d^2, ``modulus_atom`` in epsilon/sigma^3, ``modulus_dem`` in m g/d^2; ParameterError for a value that is
    not finite and positive)."""
    y = check_real("yield_dem", yield_dem, 0.0, None, lo_open=True)
    ea = check_real("modulus_atom", modulus_atom, 0.0, None, lo_open=True)
    ed = check_real("modulus_dem", modulus_dem, 0.0, None, lo_open=True)
    return y * ea / ed


@dataclass(frozen=True)
class Impact:
    """Outcome of one head-on two-sphere impact (:func:`mdr_impact`, :func:`jkr_impact`).

    Attributes
    ----------
    velocity : float
        Relative impact speed, in d/sqrt(d/g).
    restitution : float
        Relative normal speed after / before, dimensionless; 0 when the spheres stuck.
    stuck : bool
        Still in contact (or not receding) at the end of the run.
    dt : float
        Time step, in sqrt(d/g).
    steps : int
        Steps run.
    seconds : float
        Wall time of the whole impact: set-up, run and close of its LAMMPS instance, in s.
    run_seconds : float
        Wall time of the LAMMPS ``run`` commands alone, in s.
    radius_after : float
        Radius of sphere 1 at the end, in d (``mdr`` grows it by plastic volume conservation; 0.5 otherwise).
    """
    velocity: float
    restitution: float
    stuck: bool
    dt: float
    steps: int
    seconds: float
    run_seconds: float
    radius_after: float


def impact_timestep(material: Material, velocity: float) -> tuple[float, float]:
    """(dt, run length) of an impact at ``velocity`` (d/sqrt(d/g)): t_c / :data:`STEPS_PER_CONTACT` and
    :data:`RUN_CONTACT_TIMES` t_c, in sqrt(d/g), t_c the Hertz contact time of the material's sphere pair."""
    t_c = hertz_contact_time(material.pair_contact(), velocity)
    return t_c / STEPS_PER_CONTACT, RUN_CONTACT_TIMES * t_c


def _impact(material: Material, words: list[str], velocity: float, newton_off: bool) -> Impact:
    """Two spheres head-on along z at +-v/2 (v in d/sqrt(d/g)) with ``pair_coeff * * words``, integrated by ``fix
    nve/sphere`` at the :func:`impact_timestep` rule until they have touched, are apart and recede; e = -v_rel after
    / v_rel before, 0 when stuck."""
    t0 = time.perf_counter()
    v = check_speed("velocity", velocity)
    d = material.diameter
    dt, max_time = impact_timestep(material, v)
    gap = min(0.01 * d, 20 * v * dt)
    n_max = int(math.ceil((max_time + gap / v) / dt))
    eng = Engine(new_instance(), "two-sphere impact (issue 24)")
    run_s, done = 0.0, 0
    try:
        eng.command("units lj", "atom_style sphere", "atom_modify map array", "boundary m m m",
                    *(["newton off"] if newton_off else []),
                    "region box block " + " ".join(number(x) for x in (-2 * d, 2 * d, -2 * d, 2 * d, -2 * d, 5 * d)),
                    "create_box 1 box", "create_atoms 1 single 0 0 0 units box",
                    f"create_atoms 1 single 0 0 {number(d + gap)} units box",
                    f"set type 1 diameter {number(d)}", f"set type 1 density {number(material.density)}",
                    "pair_style granular", "pair_coeff * * " + " ".join(words), "comm_modify vel yes",
                    f"neighbor {number(0.1 * d)} bin", "neigh_modify delay 0 every 1 check yes",
                    "variable vrel equal vz[1]-vz[2]", "variable f equal fz[1]",
                    f"velocity all set 0 0 {number(0.5 * v)} units box", "group b id 2",
                    f"velocity b set 0 0 {number(-0.5 * v)} units box",
                    "fix integrate all nve/sphere", f"timestep {number(dt)}", "compute rad all property/atom radius")
        touched = False
        while done < n_max:
            m = min(CHECK_EVERY, n_max - done)
            t1 = time.perf_counter()
            eng.run(m, first=done == 0)
            run_s += time.perf_counter() - t1
            done += m
            vrel, force = eng.equal("vrel"), eng.equal("f")
            touched |= vrel != v or force != 0.0  # free flight keeps the initial speed exactly
            if touched and force == 0.0 and vrel < 0:
                break
        radius = float(eng.gather_compute("rad").ravel()[0])
    finally:
        eng.close()
    if not touched:
        raise SimulationError(f"impact at v = {v:g} never made contact in {n_max} steps")
    stuck = not (force == 0.0 and vrel < 0)
    return Impact(v, 0.0 if stuck else float(-vrel / v), stuck, dt, done, time.perf_counter() - t0, run_s, radius)


def mdr_impact(material: Material, law: MdrLaw, velocity: float) -> Impact:
    """A free head-on impact of two of the material's spheres with the ``mdr`` law (Zunker & Kamrin 2024).

    Parameters
    ----------
    material : Material
        The spheres (diameter d, mass m: density), DEM reduced units; the contact's E, nu, Y, gamma come from ``law``.
    law : MdrLaw
        The ``mdr`` coefficients, DEM reduced units.
    velocity : float
        Relative impact speed in (0, 1e6], d/sqrt(d/g).

    Returns
    -------
    Impact
        e (dimensionless, 0 stuck), steps, wall time (s), the radius after (d).

    Raises
    ------
    ParameterError
        ``law`` is not an MdrLaw or ``velocity`` out of range (before LAMMPS starts).
    multiscale.errors.SimulationError
        The spheres never touched.
    multiscale.errors.LammpsError
        LAMMPS failed.

    Notes
    -----
    ``newton off`` before ``create_box`` (``mdr`` needs it); dt = t_c / 1000, at most 60 t_c (t_c: the Hertz contact
    time at ``velocity``), the rule of the damping-table calibration.
    """
    if not isinstance(law, MdrLaw):
        raise ParameterError("law", type(law).__name__, "an MdrLaw")
    return _impact(material, law.words(), velocity, newton_off=True)


def jkr_impact(material: Material, damping: float, velocity: float) -> Impact:
    """The same impact as :func:`mdr_impact` (same set-up, time step rule and stop test) with the project's JKR law
    and one viscoelastic damping coefficient (``pair granular jkr ... damping viscoelastic``).

    Parameters
    ----------
    material : Material
        The spheres and their E (m g/d^2), nu, gamma (m g/d), DEM reduced units.
    damping : float
        Viscoelastic eta >= 0, in 1/(d sqrt(d/g)) (0: undamped).
    velocity : float
        Relative impact speed in (0, 1e6], d/sqrt(d/g).

    Returns
    -------
    Impact
        As :func:`mdr_impact`.

    Raises
    ------
    ParameterError
        ``damping`` or ``velocity`` out of range.
    multiscale.errors.SimulationError
        The spheres never touched.
    multiscale.errors.LammpsError
        LAMMPS failed.
    """
    law = ContactModel.from_material(material, "jkr", damping=check_real("damping", damping, 0.0, None))
    return _impact(material, law.words(), velocity, newton_off=False)


def mdr_force_at_overlap(material: Material, law: MdrLaw, overlap: float, steps: int = 200) -> float:
    """Normal force of the ``mdr`` law at a fixed overlap of two spheres, loaded quasi-statically from first touch.

    Parameters
    ----------
    material : Material
        The spheres (d, m), DEM reduced units.
    law : MdrLaw
        The ``mdr`` coefficients, DEM reduced units.
    overlap : float
        Overlap in (0, 0.5 d), in d.
    steps : int, default 200
        Steps of ``fix move`` from zero overlap to ``overlap`` (dt = 0.001 sqrt(d/g)), 10 to 10^6.

    Returns
    -------
    float
        Force on the moved sphere, in m g; positive = repulsive. In the elastic limit (Y far above the Hertz
        pressure, gamma = 0) the Hertz value (4/3) E* sqrt(R*) delta^(3/2), E* = E / (2 (1 - nu^2)), R* = R/2.

    Raises
    ------
    ParameterError
        ``law``, ``overlap`` or ``steps`` out of range (before LAMMPS starts).
    multiscale.errors.LammpsError
        LAMMPS failed.
    """
    if not isinstance(law, MdrLaw):
        raise ParameterError("law", type(law).__name__, "an MdrLaw")
    d = material.diameter
    delta = check_real("overlap", overlap, 0.0, 0.5 * d, lo_open=True, hi_open=True)
    n = check_int("steps", steps, 10, 1_000_000)
    eng = Engine(new_instance(), "mdr force at an overlap (issue 24)")
    try:
        eng.command("units lj", "atom_style sphere", "atom_modify map array", "boundary m m m", "newton off",
                    "region box block " + " ".join(number(x) for x in (-2 * d, 2 * d, -2 * d, 2 * d, -2 * d, 5 * d)),
                    "create_box 1 box", "create_atoms 1 single 0 0 0 units box",
                    f"create_atoms 1 single 0 0 {number(d)} units box",
                    f"set type 1 diameter {number(d)}", f"set type 1 density {number(material.density)}",
                    "pair_style granular", "pair_coeff * * " + " ".join(law.words()), "comm_modify vel yes",
                    f"neighbor {number(0.1 * d)} bin", "neigh_modify delay 0 every 1 check yes",
                    "variable f2 equal fz[2]", "group mover id 2", "timestep 0.001",
                    f"fix push mover move linear 0 0 {number(-delta / (n * 1e-3))}")
        eng.run(n)
        return eng.equal("f2")
    finally:
        eng.close()


def mdr_restitutions(material: Material, law: MdrLaw, velocities) -> list[float]:
    """e (dimensionless, 0 stuck) of :func:`mdr_impact` at each speed of ``velocities`` (d/sqrt(d/g)), in order."""
    return [mdr_impact(material, law, v).restitution for v in velocities]


@dataclass
class YieldFit:
    """Least-squares fit of the ``mdr`` yield stress (and damping) to a measured e(v) (:func:`fit_yield`).

    Attributes
    ----------
    yield_stress : float
        Fitted Y_dem, in m g/d^2.
    damping : float
        Fitted (or fixed) eta_n0 of ``damping mdr`` ``damping_type``: dimensionless (1) or m/sqrt(d/g) (2).
    fitted : list of str
        The parameters that were fitted (``yield_stress``, and ``damping`` unless fixed).
    speeds : list of float
        The DEM speeds fitted, d/sqrt(d/g).
    targets, simulated, residuals : list of float
        Measured e, the law's e at the optimum and simulated - target, dimensionless.
    cost : float
        Half the sum of squared residuals, dimensionless.
    at_bound : list of str
        The fitted parameters whose optimum lies on (within 1 % in log of) a bound of the search.
    bounds : dict
        The search bounds: ``yield_stress`` (m g/d^2) and ``damping`` (dimensionless).
    evaluations : int
        LAMMPS impacts run by the fit.
    damping_type : int
        1 or 2.
    """
    yield_stress: float
    damping: float
    fitted: list
    speeds: list
    targets: list
    simulated: list
    residuals: list
    cost: float
    at_bound: list
    bounds: dict
    evaluations: int
    damping_type: int = 1

    def to_dict(self) -> dict:
        """Every field as a plain dict (units as in the attributes)."""
        return asdict(self)


def _near_bound(x: float, lo: float, hi: float) -> bool:
    """Whether x lies within 1 % (in log for positive bounds) of lo or hi."""
    if lo > 0:
        return abs(math.log(x / lo)) < 0.01 or abs(math.log(hi / x)) < 0.01
    return x - lo < 0.01 * (hi - lo) or hi - x < 0.01 * (hi - lo)


def _fit_inputs(speeds, targets, yield_bounds, damping_bounds) -> tuple:
    """Checked speeds (d/sqrt(d/g)), targets (e), Y bounds (m g/d^2) and eta_n0 bounds of :func:`fit_yield`."""
    v = [check_speed(f"speeds[{k}]", x) for k, x in enumerate(speeds)]
    e = [check_real(f"targets[{k}]", x, 0.0, 1.5) for k, x in enumerate(targets)]
    if not v or len(v) != len(e):
        raise ParameterError("targets", len(e), f"one per speed ({len(v)}), at least one")
    y_lo = check_real("yield_bounds[0]", yield_bounds[0], 0.0, None, lo_open=True)
    y_hi = check_real("yield_bounds[1]", yield_bounds[1], y_lo, None, lo_open=True)
    d_lo = check_real("damping_bounds[0]", damping_bounds[0], 0.0, None)
    d_hi = check_real("damping_bounds[1]", damping_bounds[1], d_lo, None, lo_open=True)
    return v, e, (y_lo, y_hi), (d_lo, d_hi)


def fit_yield(material: Material, speeds, targets, yield_bounds: tuple[float, float],
              damping_bounds: tuple[float, float] = (0.0, 1.0), damping: float | None = None,
              grid: tuple[int, int] = (25, 6), damping_type: int = 1) -> YieldFit:
    """Fit Y (log-scale) and eta_n0 of the ``mdr`` law to ``targets`` at ``speeds`` by unweighted least squares on
    real LAMMPS impacts: a grid, then ``scipy.optimize.least_squares`` (trust region, finite differences) from its
    best point; the result is the best parameter set of every impact set run (e(Y) of a rate-independent law has
    steps where a speed crosses yield, so the polish alone can stop in a shallow side minimum).

    Parameters
    ----------
    material : Material
        The spheres and their E (m g/d^2), nu, gamma (m g/d), DEM reduced units.
    speeds : sequence of float
        DEM impact speeds, each in (0, 1e6], d/sqrt(d/g).
    targets : sequence of float
        Measured e at each speed, in [0, 1.5], dimensionless.
    yield_bounds : (float, float)
        Search interval of Y, 0 < lo < hi, in m g/d^2.
    damping_bounds : (float, float), default (0, 1)
        Search interval of eta_n0 (``damping mdr 1``, dimensionless), 0 <= lo < hi.
    damping : float, optional
        Fix eta_n0 (dimensionless) and fit Y alone.
    grid : (int, int), default (25, 6)
        Points of the coarse grid in Y (log-spaced) and eta_n0, each 2 to 100.
    damping_type : int, default 1
        ``damping mdr`` 1 (eta_n0 dimensionless) or 2 (eta_n0 in m/sqrt(d/g)).

    Returns
    -------
    YieldFit
        The optimum, its residuals, whether it lies on a bound, the impacts run.

    Raises
    ------
    ParameterError
        A speed, target, bound or grid size out of range, or speeds and targets of different lengths (all before
        LAMMPS runs).
    """
    v, e, (y_lo, y_hi), (d_lo, d_hi) = _fit_inputs(speeds, targets, yield_bounds, damping_bounds)
    if damping is not None:
        damping = check_real("damping", damping, 0.0, None)
    n_y, n_d = check_int("grid[0]", grid[0], 2, 100), check_int("grid[1]", grid[1], 2, 100)
    kind = check_int("damping_type", damping_type, 1, 2)
    runs, seen = [0], []

    def resid(p: np.ndarray) -> np.ndarray:
        eta = float(p[1]) if damping is None else damping
        law = MdrLaw.from_material(material, float(math.exp(p[0])), damping=eta, damping_type=kind)
        runs[0] += len(v)
        r = np.asarray(mdr_restitutions(material, law, v)) - np.asarray(e)
        seen.append((float(0.5 * np.sum(r ** 2)), np.array(p, dtype=float), r))
        return r

    etas = [damping] if damping is not None else list(np.linspace(d_lo, d_hi, n_d))
    for ly in np.linspace(math.log(y_lo), math.log(y_hi), n_y):
        for eta in etas:
            resid(np.array([ly] if damping is not None else [ly, eta]))
    start = min(seen, key=lambda s: s[0])[1]
    lo = [math.log(y_lo)] + ([] if damping is not None else [d_lo])
    hi = [math.log(y_hi)] + ([] if damping is not None else [d_hi])
    scale = [0.02] + ([] if damping is not None else [0.02 * (d_hi - d_lo)])
    least_squares(resid, np.clip(start, lo, hi), bounds=(lo, hi), x_scale=scale, diff_step=1e-2, method="trf",
                  xtol=1e-4, ftol=1e-6, max_nfev=40)
    cost, p, r = min(seen, key=lambda s: s[0])  # the best impact set seen: grid or polish
    y_fit = float(math.exp(p[0]))
    eta_fit = damping if damping is not None else float(p[1])
    at_bound = (["yield_stress"] if _near_bound(y_fit, y_lo, y_hi) else [])
    if damping is None and _near_bound(eta_fit, d_lo, d_hi):
        at_bound.append("damping")
    return YieldFit(y_fit, eta_fit, ["yield_stress"] + ([] if damping is not None else ["damping"]), v, e,
                    [float(x + t) for x, t in zip(r, e, strict=True)], [float(x) for x in r],
                    cost, at_bound,
                    {"yield_stress": [y_lo, y_hi], "damping": [d_lo, d_hi] if damping is None else [damping] * 2},
                    runs[0], kind)


__all__ = ["STEPS_PER_CONTACT", "RUN_CONTACT_TIMES", "CHECK_EVERY", "DEFAULT_PSI_B", "MDR_REFERENCE", "MdrLaw",
           "yield_to_dem", "yield_to_atom", "Impact", "impact_timestep", "mdr_impact", "jkr_impact",
           "mdr_force_at_overlap", "mdr_restitutions", "YieldFit", "fit_yield"]
