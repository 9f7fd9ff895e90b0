"""Adhesion measured on the atoms: two (100) half-crystals and two particles pulled apart quasi-statically inside
LAMMPS, with an attractive LJ cross interaction (its own epsilon_cross and cutoff; WCA, the report's default, has
none). LJ units: lengths sigma, energies epsilon, forces epsilon/sigma, work of adhesion epsilon/sigma^2.

Quasi-static: the two outermost (100) layers of each body are grips, held rigid (``fix setforce 0``); the upper body
is moved up by a step and everything else is relaxed by LAMMPS's conjugate-gradient ``minimize`` (T = 0). The force
across is ``compute group/group`` between the bodies, the energy LAMMPS's ``pe``. The work of adhesion is the energy
to separate the half-crystals per area (Dupre: w = 2 gamma for identical surfaces); the pull-off force the largest
tensile force across the particles' contact. Compared with JKR / DMT through the Tabor parameter (:mod:`.contact`).
"""
from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
from scipy.integrate import trapezoid
from ase import Atoms
from ase.build import bulk

from ..contact import dmt_pulloff_force, jkr_pulloff_force, recommended_model, sphere_sphere, tabor_parameter
from ..errors import check_int, check_real
from ..io import write_json
from ..lammps import Engine
from .build import MAX_RADIUS, MIN_RADIUS, PARTICLE_SYMBOLS, colliding_pair
from .elastic import elastic_constants
from .lattice import INTRA_CUTOFF, fcc_lattice_constant
from .pair_engine import start_pair
from .potential import DEFAULT_CUTOFF_CROSS, adhesive_cross, cross_interaction
from .protocol import DEFAULT_TEMPERATURE, MAX_SEED, MAX_TEMPERATURE
from .thermalization import thermalize

#: Default cross interaction: the particles' own LJ (same epsilon, same 2.5 sigma cut), the cold-welding limit.
DEFAULT_EPSILON_CROSS = 1.0
#: Grip displacement per quasi-static step, sigma.
PULL_STEP = 0.02
#: Relative energy change and force norm (epsilon/sigma) that end each minimisation.
MIN_ETOL, MIN_FTOL = 0.0, 1e-6
#: Force across (epsilon/sigma) below which the bodies count as apart once the peak has passed.
FORCE_ZERO = 1e-6
#: Conventional cells of each half-crystal: 3 x 3 laterally (periodic), 3 along z (6 (100) layers).
SLAB_CELLS, SLAB_DEPTH = 3, 3
#: (100) layers of each body held as its grip.
GRIP_LAYERS = 2
#: Nose-Hoover steps of the thermal contact state before it is quenched and pulled (dt = 0.005 tau: 10 tau).
DEFAULT_CONTACT_STEPS = 2000


def setup_grips(eng: Engine, grip_lower: float, grip_upper: float) -> None:
    """Grips (atoms of body 1 below ``grip_lower``, of body 2 above ``grip_upper``, sigma), the force and energy
    across, the minimiser; then the contact relaxed with body 2 free (its equilibrium), and its grip held."""
    eng.command(f"region rlow block INF INF INF INF INF {grip_lower:.17g} units box",
                f"region rup block INF INF INF INF {grip_upper:.17g} INF units box",
                "group low region rlow", "group g1 intersect low p1", "group up region rup",
                "group g2 intersect up p2", "fix grip1 g1 setforce 0.0 0.0 0.0",
                "compute across p2 group/group p1", "thermo_style custom step pe c_across c_across[3]",
                "thermo_modify norm no", "thermo 0", "min_style cg", "variable across_fz equal c_across[3]",
                "variable across_e equal c_across")
    relax(eng)
    eng.command("fix grip2 g2 setforce 0.0 0.0 0.0")


def relax(eng: Engine) -> tuple[float, float]:
    """Relax what the grips do not hold; return (potential energy epsilon, force on body 2 along z epsilon/sigma)."""
    eng.command(f"minimize {MIN_ETOL:g} {MIN_FTOL:g} 100000 1000000")
    return eng.thermo("pe"), eng.equal("across_fz")


def _pull(eng: Engine, step: float, max_displacement: float, cutoff: float) -> dict:
    """Move body 2 up by ``step`` (sigma) at a time and relax, until nothing interacts across (energy across 0) or
    the force across has stayed below :data:`FORCE_ZERO` over a cutoff's worth of steps (sigma) after its peak (a
    contact broken inside one body), or ``max_displacement`` (sigma) is reached; the curve (sigma, epsilon,
    epsilon/sigma)."""
    disp, energy, force = [0.0], [eng.thermo("pe")], [eng.equal("across_fz")]
    quiet_steps, quiet, separated = int(math.ceil(cutoff / step)), 0, False
    while disp[-1] < max_displacement - 1e-12:
        eng.command(f"displace_atoms p2 move 0 0 {step:.17g} units box")
        e, f = relax(eng)
        disp.append(disp[-1] + step)
        energy.append(e)
        force.append(f)
        quiet = quiet + 1 if abs(f) < FORCE_ZERO and min(force) < -FORCE_ZERO else 0
        if eng.equal("across_e") == 0.0 or quiet >= quiet_steps:
            separated = True
            break
    return {"displacement": np.array(disp), "energy": np.array(energy), "force": np.array(force),
            "separated": separated}


def _checked_cross(epsilon_cross, cutoff_cross) -> tuple[float, float]:
    """The cross interaction, refused where it cannot adhere (:func:`~.potential.adhesive_cross`)."""
    cross = adhesive_cross(epsilon_cross, cutoff_cross)
    return cross["epsilon_cross"], cross["cutoff_cross"]


def half_crystals(epsilon_cross: float = DEFAULT_EPSILON_CROSS, cutoff_cross: float = DEFAULT_CUTOFF_CROSS,
                  cells: int = SLAB_CELLS, depth: int = SLAB_DEPTH) -> Atoms:
    """Two (100) half-crystals of the particles' fcc lattice in contact, as the perfect crystal, periodic in x, y.

    Parameters
    ----------
    epsilon_cross, cutoff_cross : float
        The cross interaction between them (epsilon; sigma), stored in ``info`` for the calculator.
    cells, depth : int
        Conventional cells laterally (in [2, 20]) and per half along z (in [2, 20]; 2 (100) layers each).

    Returns
    -------
    ase.Atoms
        Positions in sigma, masses 1 (m), ``arrays['particle']`` 0 (lower) and 1 (upper), ``pbc = (T, T, F)``.
    """
    eps, cut = _checked_cross(epsilon_cross, cutoff_cross)
    cells, depth = check_int("cells", cells, 2, 20), check_int("depth", depth, 2, 20)
    a = fcc_lattice_constant(INTRA_CUTOFF)
    slab = bulk(PARTICLE_SYMBOLS[0], "fcc", a=a, cubic=True).repeat((cells, cells, 2 * depth))
    upper = slab.positions[:, 2] > depth * a - 0.25 * a
    slab.set_array("particle", upper.astype(int))
    slab.symbols[upper] = PARTICLE_SYMBOLS[1]
    slab.set_masses(np.ones(len(slab)))
    slab.cell[2, 2] += 4.0 * cut
    slab.pbc = (True, True, False)
    slab.info.update(cross_interaction(eps, cut), lattice_constant_sigma=a)
    return slab


def work_of_adhesion(epsilon_cross: float = DEFAULT_EPSILON_CROSS, cutoff_cross: float = DEFAULT_CUTOFF_CROSS,
                     step: float = PULL_STEP) -> dict:
    """Work of adhesion of two (100) half-crystals, separated quasi-statically in LAMMPS.

    Parameters
    ----------
    epsilon_cross : float, optional
        Depth of the LJ cross interaction, in (0, 100]; epsilon.
    cutoff_cross : float, optional
        Its cutoff (shifted there), in (2^(1/6), 10]; sigma.
    step : float, optional
        Grip displacement per relaxation, in [0.001, 0.2]; sigma.

    Returns
    -------
    dict
        ``work_of_adhesion`` w = (E_separated - E_contact) / A (epsilon/sigma^2), ``work_integral`` (the same from
        the integral of the force across over the displacement, trapezoid: a check of the quasi-static path),
        ``surface_energy`` w / 2, ``strength`` (largest tensile stress across, epsilon/sigma^3),
        ``equilibrium_separation`` z0 (distance of the facing (100) planes in the relaxed contact, sigma), ``area``
        (sigma^2), ``curve`` (displacement sigma, energy epsilon, force epsilon/sigma), ``units`` ("lj").

    Raises
    ------
    multiscale.errors.ParameterError
        Before LAMMPS starts: a cross interaction that cannot adhere or a value out of range.
    """
    slab = half_crystals(epsilon_cross, cutoff_cross)
    step = check_real("step", step, 1e-3, 0.2)
    a, cut = slab.info["lattice_constant_sigma"], slab.info["cutoff_cross"]
    area = float(np.linalg.norm(np.cross(slab.cell[0], slab.cell[1])))
    z = slab.positions[:, 2]
    _, eng = start_pair(slab, None, "work of adhesion")
    try:
        setup_grips(eng, z.min() + (GRIP_LAYERS - 0.5) * 0.5 * a, z.max() - (GRIP_LAYERS - 0.5) * 0.5 * a)
        z0 = _interface_gap(eng)
        curve = _pull(eng, step, 2.0 * cut + 2.0, cut)
    finally:
        eng.close()
    e, f, d = curve["energy"], curve["force"], curve["displacement"]
    return {"work_of_adhesion": float((e[-1] - e[0]) / area),
            "work_integral": float(trapezoid(-f, d) / area),
            "surface_energy": float(0.5 * (e[-1] - e[0]) / area), "strength": float(max(0.0, -f.min()) / area),
            "equilibrium_separation": z0, "area": area, "separated": curve["separated"],
            "epsilon_cross": slab.info["epsilon_cross"], "cutoff_cross": cut, "step": step, "units": "lj",
            "curve": {"displacement": d.tolist(), "energy": e.tolist(), "force": f.tolist()}}


def _interface_gap(eng: Engine) -> float:
    """Distance between the facing (100) planes (sigma): mean z of body 2's lowest layer minus body 1's highest."""
    x = eng.gather("x")
    types = eng.gather_concat("type", 1, integer=True).ravel()
    z1, z2 = x[types == 1, 2], x[types == 2, 2]
    top, bottom = z1[z1 > z1.max() - 0.2], z2[z2 < z2.min() + 0.2]
    return float(bottom.mean() - top.mean())


def contact_pair(radius: float, epsilon_cross: float, cutoff_cross: float, seed: int, temperature: float,
                 contact_steps: int):
    """Two particles of ``radius`` (sigma) in contact, facets one (100) spacing apart (the crystal's own contact),
    with the cross interaction (epsilon, sigma; refused where it cannot adhere) in ``info``, thermalised for
    ``contact_steps`` Nose-Hoover steps at ``temperature`` (epsilon/kB) with ``seed`` when both are positive."""
    eps, cut = _checked_cross(epsilon_cross, cutoff_cross)
    pair = colliding_pair(radius)
    a, part = pair.info["lattice_constant_sigma"], pair.arrays["particle"]
    pair.positions[part == 1, 2] -= pair.info["gap_sigma"] - 0.5 * a
    pair.info.update(cross_interaction(eps, cut))
    if temperature > 0 and contact_steps > 0:
        pair = thermalize(pair, temperature, contact_steps, seed)
    return pair


def pull_off(radius: float, epsilon_cross: float = DEFAULT_EPSILON_CROSS,
             cutoff_cross: float = DEFAULT_CUTOFF_CROSS, seed: int = 1, temperature: float = DEFAULT_TEMPERATURE,
             contact_steps: int = DEFAULT_CONTACT_STEPS, step: float = PULL_STEP) -> dict:
    """Pull-off force of two particles (facets facing) brought into contact and pulled apart quasi-statically.

    Parameters
    ----------
    radius : float
        Particle radius, in [2, 60]; sigma.
    epsilon_cross, cutoff_cross : float, optional
        The cross interaction (epsilon, in (0, 100]; sigma, in (2^(1/6), 10]).
    seed : int, optional
        Thermal seed of the contact state, in [1, 9e8]: the pair in contact is thermalised (Nose-Hoover,
        ``temperature`` epsilon/kB, ``contact_steps`` steps of 0.005 tau), then quenched and pulled.
    temperature : float, optional
        In [0, 2]; epsilon/kB. 0 (or ``contact_steps`` = 0): the contact as built, relaxed.
    contact_steps : int, optional
        In [0, 1e6].
    step : float, optional
        Grip displacement per relaxation, in [0.001, 0.2]; sigma.

    Returns
    -------
    dict
        ``pull_off_force`` (largest tensile force across, epsilon/sigma), ``at_displacement`` (sigma),
        ``separated`` (whether the contact broke within the pull), ``curve``, ``n_atoms``, ``units`` ("lj").
    """
    eps, cut = _checked_cross(epsilon_cross, cutoff_cross)
    step = check_real("step", step, 1e-3, 0.2)
    contact_steps = check_int("contact_steps", contact_steps, 0, 1_000_000)
    pair = contact_pair(radius, eps, cut, seed, temperature, contact_steps)
    a = pair.info["lattice_constant_sigma"]
    z = pair.positions[:, 2]
    r = pair.info["radius_sigma"]
    _, eng = start_pair(pair, None, "pull-off")
    try:
        setup_grips(eng, z.min() + (GRIP_LAYERS - 0.5) * 0.5 * a, z.max() - (GRIP_LAYERS - 0.5) * 0.5 * a)
        curve = _pull(eng, step, 2.0 * cut + r, cut)
    finally:
        eng.close()
    f = curve["force"]
    k = int(np.argmin(f))
    return {"pull_off_force": float(max(0.0, -f[k])), "at_displacement": float(curve["displacement"][k]),
            "separated": curve["separated"], "n_atoms": len(pair), "seed": seed, "temperature": temperature,
            "contact_steps": contact_steps, "units": "lj",
            "curve": {k_: v.tolist() for k_, v in curve.items() if k_ != "separated"}}


def measure_adhesion(radius: float, epsilon_cross: float = DEFAULT_EPSILON_CROSS,
                     cutoff_cross: float = DEFAULT_CUTOFF_CROSS, seed: int = 1,
                     temperature: float = DEFAULT_TEMPERATURE, contact_steps: int = DEFAULT_CONTACT_STEPS,
                     step: float = PULL_STEP) -> dict:
    """Work of adhesion (half-crystals), pull-off force (two particles of ``radius``), the crystal's modulus, and the
    JKR / DMT pull-off of the continuum contact they make, judged by the Tabor parameter.

    Parameters
    ----------
    radius : float
        Particle radius, in [2, 60]; sigma.
    epsilon_cross, cutoff_cross, seed, temperature, contact_steps, step
        As :func:`pull_off` (epsilon, sigma, -, epsilon/kB, steps, sigma); all checked before LAMMPS starts.

    Returns
    -------
    dict
        ``work_of_adhesion``, ``surface_energy`` (epsilon/sigma^2), ``pull_off_force`` (epsilon/sigma),
        ``effective_modulus`` E* (Hill, epsilon/sigma^3), ``equilibrium_separation`` z0 (sigma), ``tabor`` mu,
        ``regime`` (:func:`~multiscale.contact.recommended_model`), ``jkr_pull_off_force`` = 3/2 pi w R*,
        ``dmt_pull_off_force`` = 2 pi w R* (R* = R/2, epsilon/sigma), ``pull_off_over_jkr``, ``pull_off_over_dmt``,
        ``slabs`` and ``particles`` (each run's numbers and quasi-static curve), ``elastic``, ``wall_seconds``,
        ``units`` ("lj").

    Raises
    ------
    multiscale.errors.ParameterError
        Before LAMMPS starts: epsilon_cross <= 0, a cutoff at or below 2^(1/6) sigma, or another value out of range.
    """
    t0 = time.perf_counter()
    eps, cut = _checked_cross(epsilon_cross, cutoff_cross)
    check_real("radius", radius, MIN_RADIUS, MAX_RADIUS)
    check_int("seed", seed, 1, MAX_SEED)
    temperature = check_real("temperature", temperature, 0.0, MAX_TEMPERATURE)
    check_int("contact_steps", contact_steps, 0, 1_000_000)
    check_real("step", step, 1e-3, 0.2)
    slabs = work_of_adhesion(eps, cut, step)
    particles = pull_off(radius, eps, cut, seed, temperature, contact_steps, step)
    elastic = elastic_constants()
    w, z0 = slabs["work_of_adhesion"], slabs["equilibrium_separation"]
    contact = sphere_sphere(elastic["youngs_modulus"], elastic["poisson"], radius, 1.0, gamma=0.5 * w)
    mu = tabor_parameter(contact, z0)
    f_jkr, f_dmt, f = jkr_pulloff_force(contact), dmt_pulloff_force(contact), particles["pull_off_force"]
    return {"radius": float(radius), "epsilon_cross": eps, "cutoff_cross": cut, "seed": seed,
            "work_of_adhesion": w, "surface_energy": 0.5 * w, "pull_off_force": f,
            "effective_modulus": elastic["effective_modulus"], "equilibrium_separation": z0, "tabor": mu,
            "regime": recommended_model(mu), "jkr_pull_off_force": f_jkr, "dmt_pull_off_force": f_dmt,
            "pull_off_over_jkr": f / f_jkr, "pull_off_over_dmt": f / f_dmt, "slabs": slabs, "particles": particles,
            "elastic": elastic, "wall_seconds": time.perf_counter() - t0, "units": "lj"}




def save_adhesion(result: dict, out) -> list[str]:
    """Write ``adhesion.json`` (everything but the curves), ``slabs.csv`` and ``pull_off.csv`` (displacement sigma,
    energy epsilon, force across epsilon/sigma) into folder ``out``; return their paths."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for name in ("slabs", "particles"):
        c = result[name]["curve"]
        path = out / ("slabs.csv" if name == "slabs" else "pull_off.csv")
        np.savetxt(path, np.column_stack([c["displacement"], c["energy"], c["force"]]), delimiter=",",
                   header="displacement_sigma,energy_epsilon,force_across_epsilon_per_sigma", comments="")
        paths.append(str(path))
    summary = {k: v for k, v in result.items() if k not in ("slabs", "particles")}
    summary.update({k: {i: v for i, v in result[k].items() if i != "curve"} for k in ("slabs", "particles")})
    write_json(out / "adhesion.json", summary)
    return sorted([*paths, str(out / "adhesion.json")])


__all__ = ["contact_pair", "DEFAULT_EPSILON_CROSS", "DEFAULT_CUTOFF_CROSS", "PULL_STEP", "FORCE_ZERO", "SLAB_CELLS",
           "SLAB_DEPTH", "GRIP_LAYERS", "setup_grips", "relax", "DEFAULT_CONTACT_STEPS", "half_crystals",
           "work_of_adhesion", "pull_off", "measure_adhesion", "save_adhesion"]
