"""A campaign folder's statistics re-derived from its raw impact records, not believed (issue 27): every run file
must name an intact ``mesoscale.impact`` record of the folder's store holding the same outputs, and the per-speed
statistics and the alpha(v) fit recomputed from those records (:func:`~.ensemble.statistics`, its bootstraps
seeded) must equal ``statistics.json``, value by value, to a float tolerance; a ``mesoscale.campaign`` record
must hold them. ``rerun=K`` also throws K of the impacts again in LAMMPS (the only check of the believed raw
records themselves). Speeds in DEM reduced units; everything else dimensionless.
"""
from __future__ import annotations

import math
from pathlib import Path

from ..errors import ParameterError, check_int, check_path
from ..io import read_json
from ..provenance import RecordError, Store, canonical_json
from .campaign import run_again
from .ensemble import fit_alpha, statistics

#: Relative tolerance of a re-derived number. The statistics are recomputed by the same arithmetic, but not bit for
#: bit on another CPU: the Clauset alpha's stderr (scipy's bounded minimiser, then a central difference of the
#: likelihood at h = 1e-4) came out 2.3e-9 apart on two x86_64 VMs, failing 1e-9; a forged number is far outside.
RTOL = 1e-6
#: The outputs of an impact made again that must equal its record's (LAMMPS on one rank is deterministic).
RERUN_KEYS = ("outcome", "fragment_sizes", "ejected_sizes", "largest_fragment", "steps", "stop_time",
              "kinetic_after", "contacts_broken")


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


def run_files(folder: str | Path) -> list[dict]:
    """The finished run summaries of a campaign folder (``runs/s*_v*.json`` by name, failures left out; DEM reduced
    units, as written), read only: no record is checked (:func:`verify_campaign` does that)."""
    return [read_json(f) for f in sorted((Path(folder) / "runs").glob("s*_v*.json"))
            if not f.name.endswith(".error.json")]


def _run_records(folder: Path, store: Store, errors: list) -> list[dict]:
    """The impact record of every run file that holds the same outputs (errors named for a missing, damaged or
    differing one)."""
    records = []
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
        records.append(record)
    return records


def rerun_errors(records: list[dict], k: int) -> list[str]:
    """``k`` of the impact ``records`` (evenly spread over the campaign's order) thrown again in LAMMPS from their
    own inputs (:func:`~.campaign.run_again`): the rebuilt aggregate's hash, the contact law and the outputs
    :data:`RERUN_KEYS` must come out the same. One message per record that does not; a record made with a hand-off
    is named as not re-runnable here (the folder does not hold the hand-off document)."""
    k = check_int("rerun", k, 0, None)
    picked = sorted({round(i * (len(records) - 1) / max(k - 1, 1)) for i in range(min(k, len(records)))})
    errors = []
    for rec in (records[i] for i in picked):
        inp, out, name = rec["inputs"], rec["outputs"], f"impact record {rec['id'][:16]}"
        name += f" (seed {inp['seed']}, v = {inp['velocity']:g})"
        if inp.get("handoff_id") is not None:
            errors.append(f"{name}: made with hand-off {inp['handoff_id'][:16]}, which the folder does not hold: "
                          "not re-run")
            continue
        again = run_again(inp)
        for key in ("aggregate_atoms_sha256", "contact_law"):
            if again["inputs"][key] != inp[key]:
                errors.append(f"{name}: its {key} does not come out the same")
        for key in RERUN_KEYS:
            if canonical_json(again["summary"][key]) != canonical_json(out[key]):
                errors.append(f"{name}: {key} re-run is {again['summary'][key]!r}, the record says {out[key]!r}")
    return errors


def _intact_records(store: Store):
    """Every record of ``store`` that loads intact (the damaged ones are ``provenance --check``'s)."""
    for path in sorted(store.path.glob("*/record.json")):
        try:
            yield store.load(path.parent.name)
        except RecordError:
            continue


def verify_campaign(folder: str | Path, rerun: int = 0) -> dict:
    """Re-derive a campaign folder's ``statistics.json`` from its impact records (module docstring).

    Parameters
    ----------
    folder : path
        A folder written by :func:`~.campaign.run_campaign` (``runs/``, ``store/``, ``statistics.json``).
    rerun : int, optional
        Also throw this many of its impacts again in LAMMPS (:func:`rerun_errors`; minutes each at 4,096 spheres).

    Returns
    -------
    dict
        ``ok``, ``campaign`` (the folder), ``runs`` (impact records read), ``errors`` (each naming the run file or
        the statistics field that does not re-derive), ``rederived`` (what was recomputed).

    Raises
    ------
    multiscale.errors.ParameterError
        Not a campaign folder, or ``rerun`` not an integer >= 0.
    """
    folder, rerun = Path(check_path("folder", folder)), check_int("rerun", rerun, 0, None)
    if not (folder / "statistics.json").is_file() or not (folder / "runs").is_dir():
        raise ParameterError("CAMPAIGN", str(folder), "a campaign folder (runs/, store/, statistics.json)")
    errors: list[str] = []
    try:
        store = Store(folder / "store", create=False)
        saved = read_json(folder / "statistics.json")
    except (RecordError, OSError, ValueError) as err:
        return {"ok": False, "campaign": str(folder), "runs": 0, "errors": [str(err)], "rederived": None}
    # the campaign's order (its resamples of runs are drawn by position): by speed, then seed (not s10 before s2)
    records = sorted(_run_records(folder, store, errors),
                     key=lambda r: (r["outputs"]["velocity"], r["outputs"]["seed"]))
    outputs = [r["outputs"] for r in records]
    fresh = statistics(outputs) if outputs else []
    _differences(saved.get("stats"), fresh, "stats", errors)
    _differences(saved.get("alpha_fit"), fit_alpha(fresh) if fresh else None, "alpha_fit", errors)
    if not errors and not any(r["kind"] == "mesoscale.campaign" and canonical_json(r["outputs"]["stats"])
                              == canonical_json(saved["stats"]) for r in _intact_records(store)):
        errors.append("no mesoscale.campaign record in the store holds these statistics")
    if rerun:
        errors += rerun_errors(records, rerun)
    return {"ok": not errors, "campaign": str(folder), "runs": len(outputs), "errors": errors,
            "rederived": f"statistics and alpha(v) from {len(outputs)} impact records"
                         + (f"; {min(rerun, len(records))} impact(s) re-run" if rerun else "")}


__all__ = ["RTOL", "RERUN_KEYS", "rerun_errors", "run_files", "verify_campaign"]
