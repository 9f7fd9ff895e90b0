"""The sliding friction handed over from oblique atomistic collisions (an angle series of sweeps).

Per collision at angle a from the normal, with the centre-of-mass normal and tangential restitutions e_n and e_t,
the tangential and normal impulses are J_t = m* (1 - e_t) v sin a and J_n = m* (1 + e_n) v cos a, so their ratio is

    J_t / J_n = (1 - e_t) tan a / (1 + e_n)

(Walton, Mech. Mater. 16 (1993) 239; Foerster et al., Phys. Fluids 6 (1994) 1108, who measure mu this way).
Coulomb's law bounds it, |J_t| <= mu J_n, with equality where the contact slides throughout: every angle gives a
lower bound of mu, and the largest mean ratio over the series is the estimate handed over (with its standard error
over seeds). Where that largest ratio is not at the series' largest angle the contact is not Coulomb-like there
(the notes say so). Dimensionless; angles in degrees, LJ units for the runs.
"""
from __future__ import annotations

import math

import numpy as np

from ..atomistic.sweep import summary_from_record
from ..errors import ParameterError
from ..provenance import Store, quantity
from ..statistics.spread import mean_sem
from .adhesion import sweep_parents

#: How mu is measured, as recorded.
FRICTION_METHOD = ("largest mean over angles of the impulse ratio (1 - e_t) tan a / (1 + e_n) of oblique collisions "
                   "(centre-of-mass restitutions), a lower bound of Coulomb's mu that equals it where the contact "
                   "slides throughout (Walton 1993; Foerster et al. 1994)")


def impulse_ratio(e_n: float, e_t: float, angle: float) -> float:
    """J_t / J_n = (1 - e_t) tan(angle) / (1 + e_n) of one oblique collision (module docstring).

    Parameters
    ----------
    e_n, e_t : float
        Centre-of-mass normal and tangential restitution, dimensionless (e_n > -1).
    angle : float
        Impact angle from the normal, in (0, 90) degrees.

    Returns
    -------
    float
        The impulse ratio, dimensionless.
    """
    return (1.0 - e_t) * math.tan(math.radians(angle)) / (1.0 + e_n)


def friction_table(runs: list[dict]) -> list[dict]:
    """Per angle (degrees, ascending): ``angle``, ``n_runs``, ``velocity`` (the speeds, sigma/tau), and the mean,
    standard error (ddof=1; None for one run) of the impulse ratio and of e_n and e_t over the reliable bounces."""
    rows = []
    for a in sorted({r["angle"] for r in runs}):
        group = [r for r in runs if r["angle"] == a and r["reliable"] and r["outcome"] == "bounce"]
        if not group:
            continue
        ratio = np.array([impulse_ratio(r["restitution_cm"], r["restitution_tangential"], a) for r in group])
        row = {"angle": a, "n_runs": len(group), "velocity": sorted({r["velocity"] for r in group})}
        for key, x in (("impulse_ratio", ratio), ("restitution_normal", [r["restitution_cm"] for r in group]),
                       ("restitution_tangential", [r["restitution_tangential"] for r in group])):
            row[f"{key}_mean"], row[f"{key}_sem"] = mean_sem(x)
        rows.append(row)
    return rows


def _oblique_runs(store: Store, sweep_dirs, read_sweep) -> tuple[list[dict], list[str]]:
    """The oblique collision summaries (with ``angle``, degrees) and sweep record ids of ``sweep_dirs``, each a
    sweep into ``store``; ``read_sweep(path)`` gives (store, sweep record)."""
    runs, ids = [], []
    for d in sweep_dirs:
        their_store, sweep = read_sweep(d)
        if their_store.path.resolve() != store.path.resolve():
            raise ParameterError("friction_sweeps", str(d), f"a sweep into the hand-off's store {store.path} "
                                                            f"(multiscale sweep --store)")
        angle = sweep["inputs"].get("angle", 0.0)
        if not angle:
            raise ParameterError("friction_sweeps", str(d), "an oblique sweep (multiscale sweep --angle DEG)")
        runs += [dict(summary_from_record(r), angle=angle) for r in sweep_parents(store, sweep)[1]]
        ids.append(sweep["id"])
    return runs, ids


def friction_record(store: Store, sweep_dirs, read_sweep, main_sweep: dict) -> dict:
    """The ``bridge.friction`` record of an angle series (its parents the oblique sweep records): the table, mu
    and its standard error (dimensionless), the angle that gave it and whether that is the series' largest.

    Raises
    ------
    multiscale.errors.ParameterError
        A sweep that is not oblique, not in ``store``, of other particles than ``main_sweep``'s (radius, cross
        interaction, registry), or a series without a reliable bounce.
    """
    runs, ids = _oblique_runs(store, sweep_dirs, read_sweep)
    same = ("radius", "cross", "registry")
    for sid in ids:
        rec = store.load(sid)
        if any(rec["inputs"].get(k) != main_sweep["inputs"].get(k) for k in same):
            raise ParameterError("friction_sweeps", sid[:16], f"sweeps of the main sweep's particles (same "
                                                              f"{', '.join(same)})")
    table = friction_table(runs)
    if not table:
        raise ParameterError("friction_sweeps", [str(d) for d in sweep_dirs], "an angle series with reliable bounces")
    best = max(table, key=lambda r: r["impulse_ratio_mean"])
    inputs = {"sweeps": sorted(ids), "method": FRICTION_METHOD, "units": "1 (angles in degrees)"}
    old = store.lookup("bridge.friction", inputs)
    if old is not None:
        return old
    outputs = {"friction": quantity(best["impulse_ratio_mean"], "1", best["impulse_ratio_sem"]),
               "angle": quantity(best["angle"], "degree"), "table": table,
               "at_largest_angle": best["angle"] == table[-1]["angle"]}
    return store.write("bridge.friction", inputs, outputs, sorted(ids))


def friction_errors(doc: dict, store: Store) -> list[str]:
    """A measured friction re-derived from the oblique collision records under its ``bridge.friction`` record (the
    table and the largest mean ratio, to 1e-9 relative); [] where the hand-off's friction is not measured."""
    p = doc["parameters"].get("friction", {})
    if p.get("origin") != "measured":
        return []
    rec = store.load(p["source"].split(":", 1)[0])
    runs = []
    for sid in rec["parents"]:
        sweep = store.load(sid)
        runs += [dict(summary_from_record(r), angle=sweep["inputs"].get("angle", 0.0))
                 for r in sweep_parents(store, sweep)[1]]
    table = friction_table(runs)
    best = max(table, key=lambda r: r["impulse_ratio_mean"]) if table else None
    value = rec["outputs"]["friction"]["value"]
    if best is None or abs(best["impulse_ratio_mean"] - value) > 1e-9 * abs(value):
        return [f"friction record {rec['id'][:16]}: its oblique collisions give "
                f"{None if best is None else best['impulse_ratio_mean']!r}, not {value!r}"]
    return []


__all__ = ["FRICTION_METHOD", "impulse_ratio", "friction_table", "friction_record", "friction_errors"]
