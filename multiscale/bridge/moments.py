"""Rolling and twisting resistance handed over from the atoms: the critical moments and initial stiffnesses of an
adhesive pair turned quasi-statically (``atomistic.moments``, :func:`multiscale.atomistic.moments.measure_moments`)
mapped onto LAMMPS's ``rolling sds`` and ``twisting sds`` at zero load.

LAMMPS limits the rolling force by mu_r F_ncrit and applies it at R* (torque R* mu_r F_ncrit; rolling displacement
R* theta), and the twisting torque by mu_t F_ncrit, with F_ncrit = |F_ne + 2 F_c| = 2 F_c at zero load for JKR
(``gran_sub_mod_rolling``/``twisting``; Marshall, J. Comput. Phys. 228 (2009) 1541, eqs. 30, 44). The atoms' pair
at zero load has F_ncrit = 2 F_c(atoms) (the measured pull-off force), R* = R/2. Mapped by similarity, the ratios
M / (R* F_ncrit) and the turn at the peak theta_c = M_c / (dM/dtheta) are equal on both scales:
    mu_r = M_r / (R*_a 2 F_c,a);   k_r = mu_r 2 F_c,d / (theta_r R*_d)      (force/length, m g/d)
    mu_t = M_t R*_d / (R*_a 2 F_c,a);   k_t = mu_t 2 F_c,d / theta_t          (mu_t a length, d; k_t m g d / rad)
Per seed, then mean and standard error over seeds. The damping of either is not measured (a quasi-static turn has
no rate). LJ units in (epsilon, epsilon/sigma, sigma), DEM reduced units out.
"""
from __future__ import annotations

from ..errors import ParameterError
from ..laws import lookup
from ..mesoscale.material import Material
from ..provenance import RecordError, Store, quantity
from ..statistics.spread import mean_sem

#: The rule of the mapping, as recorded.
MOMENTS_RULE = ("mu_r = M_r / (R*_a 2 F_c,a), k_r = mu_r 2 F_c,d / (theta_r R*_d); mu_t = M_t R*_d / (R*_a 2 F_c,a), "
                "k_t = mu_t 2 F_c,d / theta_t; theta = M_c / (dM/dtheta); F_ncrit = 2 F_c at zero load")
#: Per mode, the hand-off fields it gives and their units (DEM reduced units), as the schema spells them: LAMMPS's
#: twisting mu multiplies F_ncrit into a torque, so it is a length in d, which schema 5 calls "1" (kept; noted).
FIELDS = {"rolling": {"rolling_friction": "1", "rolling_stiffness": "m g/d"},
          "twisting": {"twisting_friction": "1", "twisting_stiffness": "m g d"}}


def moment_parameters(row: dict, radius_atom: float, r_eff_dem: float, f_c_dem: float) -> dict[str, float]:
    """The DEM rolling / twisting parameters of one seed's measurement (module docstring).

    Parameters
    ----------
    row : dict
        One ``per_seed`` row of an ``atomistic.moments`` record: ``pull_off_force`` (epsilon/sigma) and per mode
        ``critical_moment`` (epsilon) and ``stiffness`` (epsilon/rad).
    radius_atom : float
        The particles' radius, sigma (R*_a = R/2).
    r_eff_dem, f_c_dem : float
        The DEM pair contact's effective radius (d) and pull-off force (m g).

    Returns
    -------
    dict
        Field -> value, for the modes the row holds (units :data:`FIELDS`).
    """
    fn_atom, r_atom = 2.0 * row["pull_off_force"], 0.5 * radius_atom
    if not fn_atom > 0:
        raise RecordError(f"moments of seed {row.get('seed')}: pull-off force {row['pull_off_force']!r}, not > 0")
    out = {}
    for mode in FIELDS:
        if mode not in row:
            continue
        m, s = row[mode]["critical_moment"], row[mode]["stiffness"]
        if not (m > 0 and s > 0):
            raise RecordError(f"moments of seed {row.get('seed')}: {mode} moment {m!r} and stiffness {s!r}, not > 0")
        ratio, theta = m / (r_atom * fn_atom), m / s
        mu = ratio if mode == "rolling" else ratio * r_eff_dem
        k = mu * 2.0 * f_c_dem / (theta * r_eff_dem) if mode == "rolling" else mu * 2.0 * f_c_dem / theta
        out |= dict(zip(FIELDS[mode], (mu, k), strict=True))
    return out


def _dem_pair(material: Material, normal: str) -> tuple[float, float]:
    """(R* d, F_c m g) of the DEM pair contact under normal model ``normal``; refused where it has no adhesion."""
    contact = material.pair_contact()
    f_c = lookup("normal", normal).pulloff_force(contact)
    if not f_c > 0:
        raise ParameterError("moments", normal, "a cohesive normal model with a surface energy > 0 (rolling and "
                                                "twisting resistance at zero load scale with 2 F_c)")
    return contact.radius, f_c


def moment_table(record: dict, material: Material, normal: str) -> dict[str, dict]:
    """Field -> ``quantity`` (mean, unit, standard error over seeds; None for one seed) of an ``atomistic.moments``
    record mapped onto ``material``'s pair contact under ``normal`` (DEM reduced units)."""
    r_eff, f_c = _dem_pair(material, normal)
    rows = [moment_parameters(r, record["inputs"]["radius"], r_eff, f_c) for r in record["outputs"]["per_seed"]]
    out = {}
    for mode in record["inputs"]["modes"]:
        for field, unit in FIELDS[mode].items():
            mean, err = mean_sem([r[field] for r in rows])
            out[field] = quantity(mean, unit, err)
    return out


def moments_record(store: Store, moments_id: str, sweep: dict, material: Material, normal: str) -> dict:
    """The ``bridge.moments`` record of an ``atomistic.moments`` record of the sweep's particles (same radius and
    cross interaction): the DEM fields of :func:`moment_table`, whether every seed's moment peaked within the turn
    (else the critical moments are lower bounds), the atoms' means; reused from the store when the same.

    Raises
    ------
    multiscale.errors.ParameterError
        Not an ``atomistic.moments`` record in ``store``, of other particles than ``sweep``'s, or a normal model
        without adhesion.
    """
    try:
        atoms = store.load(moments_id)
    except RecordError as err:
        raise ParameterError("moments", moments_id, f"an atomistic.moments record in {store.path} ({err})") from None
    if atoms["kind"] != "atomistic.moments":
        raise ParameterError("moments", moments_id, f"an atomistic.moments record, not {atoms['kind']}")
    cross = sweep["inputs"].get("cross") or {}
    if atoms["inputs"]["radius"] != sweep["inputs"]["radius"] or any(
            atoms["inputs"][k] != cross.get(k) for k in ("epsilon_cross", "cutoff_cross")):
        raise ParameterError("moments", moments_id, "moments of the sweep's particles (same radius, epsilon_cross "
                                                    "and cutoff_cross)")
    contact = material.pair_contact()
    inputs = {"moments": atoms["id"], "normal_model": normal, "radius_dem": contact.radius,
              "pulloff_force_dem": _dem_pair(material, normal)[1], "rule": MOMENTS_RULE,
              "units": "epsilon, epsilon/sigma, sigma -> DEM reduced units"}
    old = store.lookup("bridge.moments", inputs)
    if old is not None:
        return old
    outputs = moment_table(atoms, material, normal) | {
        "peaked": {m: atoms["outputs"][m]["peaked"] for m in atoms["inputs"]["modes"]},
        "atomistic": {m: {k: atoms["outputs"][m][k] for k in ("critical_moment", "stiffness")}
                      for m in atoms["inputs"]["modes"]} | {"pull_off_force": atoms["outputs"]["pull_off_force"]}}
    return store.write("bridge.moments", inputs, outputs, [atoms["id"]])


def moments_errors(doc: dict, store: Store, material: Material) -> list[str]:
    """Each measured rolling / twisting field re-derived from the ``atomistic.moments`` record under its
    ``bridge.moments`` record and the hand-off's own ``material`` (1e-9 relative); [] where none is measured."""
    errors, note = [], doc.get("notes", {}).get("moments")
    if note is not None:
        rec = store.load(note["record"])
        atoms = rec["outputs"]
        if note != {"record": rec["id"], "peaked": atoms["peaked"], "atomistic": atoms["atomistic"]}:
            errors.append(f"notes.moments: not the moments of its record {rec['id'][:16]}")
    for mode, fields in FIELDS.items():
        for field in fields:
            p = doc["parameters"].get(field, {})
            if p.get("origin") != "measured":
                continue
            rec = store.load(p["source"].split(":", 1)[0])
            value = moment_table(store.load(rec["inputs"]["moments"]), material,
                                 rec["inputs"]["normal_model"])[field]["value"]
            if abs(value - p["value"]) > 1e-9 * abs(value):
                errors.append(f"{field}: its {mode} moments give {value!r} on the hand-off's material, not "
                              f"{p['value']!r}")
    return errors


__all__ = ["MOMENTS_RULE", "FIELDS", "moment_parameters", "moment_table", "moments_record", "moments_errors"]
