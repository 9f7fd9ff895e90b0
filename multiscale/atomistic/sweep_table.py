"""Per-speed statistics of a sweep's runs: means and spreads over seeds, where the energy went, the registry, the
structure the collisions left, the onsets of plasticity and, for adhesive particles, the capture bracket. LJ units
(sigma/tau, sigma, degrees, epsilon/kB; restitutions and fractions dimensionless)."""
from __future__ import annotations

import math

import numpy as np

#: Energy channels of a collision, fractions of the initial centre-of-mass kinetic energy (EnergyBudget.channels).
CHANNELS = ("normal", "tangential", "spin", "vibration", "configurational", "total")


def summarize(runs: list[dict]) -> list[dict]:
    """Per-speed statistics of the runs.

    Per speed: number of runs, reliable runs, outcomes, and mean/std/sem of both restitution coefficients.

    Parameters
    ----------
    runs : list of dict
        Per-run summaries with ``velocity`` (sigma/tau), ``reliable``, ``outcome``, ``energy_drift``,
        ``restitution`` and ``restitution_cm`` (dimensionless).

    Returns
    -------
    list of dict
        One row per speed, in increasing speed: ``velocity`` (sigma/tau), ``n_runs``, ``n_reliable``,
        ``outcomes`` (the distinct outcomes, sorted, joined by ``;``), ``energy_drift_max`` (dimensionless) and,
        for ``restitution`` and ``restitution_cm`` (and ``restitution_tangential`` of oblique runs),
        ``<key>_mean``, ``<key>_std`` (ddof=1) and ``<key>_sem``
        (std / sqrt(n)), dimensionless; std and sem are None where one run gives no spread; and
        ``channel_<name>_mean`` for each of :data:`CHANNELS`, the mean fraction of K_cm (dimensionless); and
        ``offset_max`` (sigma) and ``tilt_max`` (degrees), the worst registry at the start of NVE
        (:func:`registry_columns`; None where no run reports it); ``non_fcc_rise_mean``, ``max_temperature_mean``
        (epsilon/kB) and ``neck_radius_mean`` (sigma), the structure the collisions left (None where not reported);
        ``plastic_runs``, the runs whose non-fcc rise exceeds :data:`STRUCTURE_ONSET_RISE`, and ``bimodal``, True
        where some runs of the speed went plastic and others did not (a mean and std hide that).
    """
    table = []
    for v in sorted({r["velocity"] for r in runs}):
        group = [r for r in runs if r["velocity"] == v]
        row = dict(velocity=v, n_runs=len(group), n_reliable=sum(r["reliable"] for r in group),
                   outcomes=";".join(sorted({r["outcome"] for r in group})),
                   energy_drift_max=max(r["energy_drift"] for r in group))
        oblique = ("restitution_tangential",) if any(r.get("restitution_tangential") is not None for r in group) else ()
        for key in ("restitution", "restitution_cm", *oblique):
            x = np.array([r[key] for r in group], dtype=float)
            std = float(np.std(x, ddof=1)) if len(x) > 1 else None  # no spread from a single seed
            row.update({f"{key}_mean": float(x.mean()), f"{key}_std": std,
                        f"{key}_sem": None if std is None else std / math.sqrt(len(x))})
        for name in CHANNELS:  # where K_cm went, mean over the runs that report it (records made before lack it)
            x = [r["channels"][name] for r in group if r.get("channels")]
            row[f"channel_{name}_mean"] = float(np.mean(sorted(x))) if x else None
        for name, x in registry_columns(group).items():
            row[f"{name}_max"] = max(x) if x else None
        row.update(_structure_means(group))
        table.append(row)
    return table


#: Structural onset of plasticity: the slowest speed whose mean rise of the non-fcc fraction exceeds this
#: (dimensionless; thermal noise at T = 0.02 moves it by < 0.001).
STRUCTURE_ONSET_RISE = 0.01
#: Restitution onset: the slowest speed whose mean e falls below this fraction of the slowest speed's e.
RESTITUTION_ONSET_FRACTION = 0.95


def _structure_means(group: list[dict]) -> dict:
    """Mean non-fcc rise (after - before), maximum temperature (epsilon/kB) and neck radius (sigma) of a speed's
    runs, None where the runs do not report them (records made before they were measured)."""
    out = {}
    for name, f in (("non_fcc_rise", lambda r: r["non_fcc_fraction"] - r["non_fcc_fraction_initial"]),
                    ("max_temperature", lambda r: r["max_temperature"]), ("neck_radius", lambda r: r["neck_radius"])):
        try:
            x = [float(f(r)) for r in group]
        except (KeyError, TypeError):
            x = []
        out[f"{name}_mean"] = float(np.mean(x)) if x and all(v == v for v in x) else None
    rises = [r["non_fcc_fraction"] - r["non_fcc_fraction_initial"] for r in group
             if r.get("non_fcc_fraction") is not None and r.get("non_fcc_fraction_initial") is not None]
    plastic = sum(x > STRUCTURE_ONSET_RISE for x in rises)
    out["plastic_runs"] = plastic if rises else None
    out["bimodal"] = bool(rises) and 0 < plastic < len(rises)
    return out


def yield_onsets(table: list[dict], key: str = "restitution_cm") -> dict:
    """Where plasticity sets in, seen two ways, from the rows of :func:`summarize` (speeds in sigma/tau).

    Returns
    -------
    dict
        ``structure``: the slowest speed whose mean non-fcc rise exceeds :data:`STRUCTURE_ONSET_RISE` (None if
        none does or the runs lack it); ``restitution``: the slowest speed whose mean ``key`` falls below
        :data:`RESTITUTION_ONSET_FRACTION` of the slowest speed's (None if none does); both sigma/tau.
    """
    rows = sorted(table, key=lambda r: r["velocity"])
    rise = [r["velocity"] for r in rows if (r.get("non_fcc_rise_mean") or 0.0) > STRUCTURE_ONSET_RISE]
    e0 = rows[0][f"{key}_mean"] if rows else None
    fall = [r["velocity"] for r in rows if e0 is not None and r[f"{key}_mean"] < RESTITUTION_ONSET_FRACTION * e0]
    return {"structure": rise[0] if rise else None, "restitution": fall[0] if fall else None}


def capture_speed(runs: list[dict]) -> dict:
    """Where an adhesive pair stops sticking, from per-run summaries (``velocity`` sigma/tau, ``outcome``).

    Returns
    -------
    dict
        ``stick_fraction``: per speed (sigma/tau, ascending), the fraction of its runs judged ``stick``;
        ``all_stick_below``: the fastest speed up to which every run of every speed stuck (None if the slowest
        speed already has a run that did not); ``first_escape``: the slowest speed with a run that did not stick
        (None if all stuck); both sigma/tau: the capture speed lies between them (a bracket, not a fit). ``units``.
    """
    speeds = sorted({float(r["velocity"]) for r in runs})
    frac = [sum(r["outcome"] == "stick" for r in runs if r["velocity"] == v)
            / sum(1 for r in runs if r["velocity"] == v) for v in speeds]
    escaped = [v for v, f in zip(speeds, frac, strict=True) if f < 1.0]
    below = [v for v in speeds if not escaped or v < escaped[0]]
    return {"stick_fraction": [[v, f] for v, f in zip(speeds, frac, strict=True)],
            "all_stick_below": below[-1] if below else None, "first_escape": escaped[0] if escaped else None,
            "units": "lj"}


def registry_columns(runs: list[dict]) -> dict:
    """The registry of each run at the start of NVE, flat: ``offset`` (sigma) and ``tilt`` (degrees, the larger of
    the two particles'), over the runs that report it (records made before the hold lack it)."""
    reg = [r["registry"] for r in runs if r.get("registry")]
    return {"offset": [g["offset"] for g in reg], "tilt": [max(g["tilt"]) for g in reg]}


__all__ = ["CHANNELS", "STRUCTURE_ONSET_RISE", "RESTITUTION_ONSET_FRACTION", "summarize", "yield_onsets",
           "capture_speed", "registry_columns"]
