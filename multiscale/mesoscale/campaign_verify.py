"""A campaign folder's statistics re-derived from its raw impact records, not believed (issue 27): every run file
must name an intact ``mesoscale.impact`` record of the folder's store holding the same outputs, and the per-speed
statistics and the alpha(v) fit recomputed from those records (:func:`~.ensemble.statistics`, its bootstraps
seeded) must equal ``statistics.json``, value by value, to a float tolerance; a ``mesoscale.campaign`` record
must hold them. Speeds in DEM reduced units; everything else dimensionless.
"""
from __future__ import annotations

import math
from pathlib import Path

from ..errors import ParameterError
from ..io import read_json
from ..provenance import RecordError, Store, canonical_json
from .ensemble import fit_alpha, statistics

#: Relative tolerance of a re-derived number (the statistics are recomputed by the same arithmetic).
RTOL = 1e-9


def _differences(saved, fresh, path: str, out: list) -> None:
    """Append the paths where ``saved`` and ``fresh`` differ (numbers to :data:`RTOL`) to ``out``."""
    if isinstance(saved, dict) and isinstance(fresh, dict):
        for k in sorted(set(saved) | set(fresh)):
            _differences(saved.get(k), fresh.get(k), f"{path}.{k}", out)
    elif isinstance(saved, list) and isinstance(fresh, list) and len(saved) == len(fresh):
        for i, (a, b) in enumerate(zip(saved, fresh, strict=True)):
            _differences(a, b, f"{path}[{i}]", out)
    elif isinstance(saved, (int, float)) and isinstance(fresh, (int, float)) and not isinstance(saved, bool):
        if not math.isclose(saved, fresh, rel_tol=RTOL, abs_tol=0.0):
            out.append(f"{path}: {saved!r} in statistics.json, {fresh!r} from the records")
    elif saved != fresh:
        out.append(f"{path}: {saved!r} in statistics.json, {fresh!r} from the records")


def _run_records(folder: Path, store: Store, errors: list) -> list[dict]:
    """The outputs of the impact record of every run file (errors named for a missing, damaged or differing one)."""
    outputs = []
    for f in sorted((folder / "runs").glob("s*_v*.json")):
        if f.name.endswith(".error.json"):
            continue
        try:
            run = read_json(f)
            record = store.load(str(run.get("record")))
        except (OSError, ValueError, RecordError) as err:
            errors.append(f"runs/{f.name}: {err}")
            continue
        content = {k: v for k, v in run.items() if k not in ("spec", "record", "wall_seconds")}
        if record["kind"] != "mesoscale.impact" or canonical_json(content) != canonical_json(record["outputs"]):
            errors.append(f"runs/{f.name}: not what its record {record['id'][:16]} holds")
            continue
        outputs.append(record["outputs"])
    return outputs


def _intact_records(store: Store):
    """Every record of ``store`` that loads intact (the damaged ones are ``provenance --check``'s)."""
    for path in sorted(store.path.glob("*/record.json")):
        try:
            yield store.load(path.parent.name)
        except RecordError:
            continue


def verify_campaign(folder: str | Path) -> dict:
    """Re-derive a campaign folder's ``statistics.json`` from its impact records (module docstring).

    Parameters
    ----------
    folder : path
        A folder written by :func:`~.campaign.run_campaign` (``runs/``, ``store/``, ``statistics.json``).

    Returns
    -------
    dict
        ``ok``, ``campaign`` (the folder), ``runs`` (impact records read), ``errors`` (each naming the run file or
        the statistics field that does not re-derive), ``rederived`` (what was recomputed).

    Raises
    ------
    multiscale.errors.ParameterError
        Not a campaign folder.
    """
    folder = Path(folder)
    if not (folder / "statistics.json").is_file() or not (folder / "runs").is_dir():
        raise ParameterError("CAMPAIGN", str(folder), "a campaign folder (runs/, store/, statistics.json)")
    errors: list[str] = []
    try:
        store = Store(folder / "store", create=False)
        saved = read_json(folder / "statistics.json")
    except (RecordError, OSError, ValueError) as err:
        return {"ok": False, "campaign": str(folder), "runs": 0, "errors": [str(err)], "rederived": None}
    # the campaign's order (its resamples of runs are drawn by position): by speed, then seed (not s10 before s2)
    outputs = sorted(_run_records(folder, store, errors), key=lambda r: (r["velocity"], r["seed"]))
    fresh = statistics(outputs) if outputs else []
    _differences(saved.get("stats"), fresh, "stats", errors)
    _differences(saved.get("alpha_fit"), fit_alpha(fresh) if fresh else None, "alpha_fit", errors)
    if not errors and not any(r["kind"] == "mesoscale.campaign" and canonical_json(r["outputs"]["stats"])
                              == canonical_json(saved["stats"]) for r in _intact_records(store)):
        errors.append("no mesoscale.campaign record in the store holds these statistics")
    return {"ok": not errors, "campaign": str(folder), "runs": len(outputs), "errors": errors,
            "rederived": f"statistics and alpha(v) from {len(outputs)} impact records"}


__all__ = ["RTOL", "verify_campaign"]
