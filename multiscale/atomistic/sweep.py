"""Sweeps of collision speed x thermal seed in parallel worker processes; table, plot and one record per run.

Each seed's pair is thermalised once, in its own process, and every collision of that seed starts from the same
thermalised state (bit for bit what :func:`run_collision` would use). Every LAMMPS run gets a fresh process
(``max_tasks_per_child=1``, hence the ``spawn`` start method: a script calling :func:`run_sweep` needs the usual
``if __name__ == "__main__":`` guard), so no LAMMPS instance is ever reused or finalised inside a pooled worker.
Units: LJ (sigma, sigma/tau, tau, epsilon/kB).
"""
from __future__ import annotations

import csv
import math
import os
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
from tqdm import tqdm

from ..bridge.records import Store, atoms_hash, quantity
from ..errors import MultiscaleError, check_int, check_real, check_reals
from ..io import write_json
from .build import colliding_pair
from .collision import (DEFAULT_DT, DEFAULT_TEMPERATURE, DEFAULT_THERMOSTAT_STEPS, NVESettings, _checked_protocol,
                        collide, thermalize)

#: Default speeds (sigma/tau): the report's range 0.03-3.3, denser around the onset of plasticity near 0.4.
DEFAULT_VELOCITIES = (0.03, 0.1, 0.2, 0.3, 0.4, 0.5, 0.7, 1.0, 1.5, 2.0, 3.3)
SUMMARY_FILE, RUNS_FILE, PLOT_FILE = "restitution.csv", "runs.csv", "restitution.png"


@dataclass
class SweepResult:
    """Per-run summaries (``runs``), per-speed statistics (``table``), the files written under ``out``, how many
    collisions were run now (``ran``) or taken from the record store (``reused``), and the sweep's record."""
    out: Path
    runs: list[dict]
    table: list[dict]
    failed: list[dict] = field(default_factory=list)
    reused: int = 0
    ran: int = 0
    files: dict = field(default_factory=dict)
    record: dict | None = None
    store: Path | None = None


#: Units of the collision outputs kept in the records.
_OUTPUT_UNITS = {"restitution": "1", "restitution_cm": "1", "energy_drift": "1", "energy_drift_abs": "epsilon",
                 "stop_time": "tau", "kinetic_cm_initial": "epsilon", "kinetic_cm_final": "epsilon",
                 "rotational_final": "epsilon", "dissipated_thermal": "epsilon", "dissipated_potential": "epsilon",
                 "initial_temperature": "epsilon/kB", "final_temperature": "epsilon/kB", "wall_seconds": "s"}


def _collision_outputs(summary: dict) -> dict:
    out = {k: quantity(summary[k], u) for k, u in _OUTPUT_UNITS.items()}
    out.update(outcome=summary["outcome"], reliable=summary["reliable"], warnings=summary["warnings"],
               n_atoms=summary["n_atoms"], stop_reason=summary["stop_reason"])
    return out


def _summary_from_record(record: dict) -> dict:
    """The per-run summary dict rebuilt from a collision record (what a fresh run returns)."""
    s = {k: v["value"] for k, v in record["outputs"].items() if isinstance(v, dict) and "value" in v}
    s.update({k: record["outputs"][k] for k in ("outcome", "reliable", "warnings", "n_atoms", "stop_reason")})
    s.update({k: record["inputs"][k] for k in ("radius", "velocity", "seed", "temperature", "thermostat_steps",
                                                 "dt")})
    s["record"] = record["id"]
    return s


def _run_dir(out: Path, velocity: float, seed: int) -> Path:
    return out / "runs" / f"v{velocity:.6g}_seed{seed}"


def _thermalize_task(radius, temperature, steps, seed, dt):
    return thermalize(colliding_pair(radius), temperature, steps, seed, dt)


def _collide_task(hot, velocity, dt, settings, run_dir):
    """Worker: one collision; writes result.json and budget.csv into ``run_dir`` as soon as it is done."""
    result = collide(hot, velocity, dt, settings=settings)
    summary = result.summary()
    result.budget.to_csv(Path(run_dir) / "budget.csv")
    write_json(Path(run_dir) / "result.json", summary)
    return summary


def run_sweep(radius: float, velocities=DEFAULT_VELOCITIES, seeds=3, out: str | Path = "sweep", *,
              workers: int | None = None, temperature: float = DEFAULT_TEMPERATURE,
              thermostat_steps: int = DEFAULT_THERMOSTAT_STEPS, dt: float = DEFAULT_DT, progress: bool = True,
              store: str | Path | None = None, force: bool = False, plots: bool = True,
              **nve_kwargs) -> SweepResult:
    """Collide pairs of radius ``radius`` (sigma) at each speed (sigma/tau) for each thermal seed.

    ``seeds`` is a count K (seeds 1..K) or a list of seeds. Every thermalisation, collision and the sweep itself
    become records in ``store`` (default ``out/store``, see :mod:`multiscale.bridge.records`); a collision whose
    inputs and code version match a record there is reused, not rerun (``force=True`` reruns all). Writes ``sweep.json`` (the sweep record's
    id and the store),  ``runs/<v>_seed<s>/{result.json,budget.csv}``, ``runs.csv`` (one row
    per run), ``restitution.csv`` (mean, standard deviation (ddof=1) and standard error over seeds per speed; blank
    where one seed gives no spread) and ``restitution.png``. All checks happen before any LAMMPS run.
    """
    radius = check_real("radius", radius, 2.0, 60.0)
    velocities = check_reals("velocities", velocities, 0.0, 20.0, lo_open=True)
    seed_list = (list(range(1, check_int("seeds", seeds, 1, 10_000) + 1)) if isinstance(seeds, int)
                 else sorted({check_int("seeds", s, 1, 900_000_000) for s in seeds}))
    temperature, thermostat_steps, dt, _ = _checked_protocol(temperature, thermostat_steps, dt, seed_list[0])
    settings = NVESettings(**nve_kwargs)
    n_jobs = len(velocities) * len(seed_list)
    workers = min(os.cpu_count() or 1, n_jobs) if workers is None else check_int("workers", workers, 1, 1024)
    out = Path(out)

    store = Store(out / "store" if store is None else store)
    pair_id = atoms_hash(colliding_pair(radius))
    params = dict(radius=radius, temperature=temperature, thermostat_steps=thermostat_steps, dt=dt,
                  nve=asdict(settings), pair_atoms_sha256=pair_id, units="lj")
    todo, runs, run_ids, reused = {}, [], [], 0
    for seed in seed_list:
        for v in velocities:
            inputs = dict(params, velocity=v, seed=seed)
            old = None if force else store.lookup("atomistic.collision", inputs)
            if old is not None:
                runs.append(_summary_from_record(old))
                run_ids.append(old["id"])
                reused += 1
                continue
            run_dir = _run_dir(out, v, seed)
            run_dir.mkdir(parents=True, exist_ok=True)
            todo.setdefault(seed, []).append((v, run_dir, inputs))

    failed, ran, thermal_ids = [], 0, {}
    bar = tqdm(total=len(todo) + sum(map(len, todo.values())), desc="sweep (thermalise + collide)",
               disable=not progress or not todo, unit="run")
    with ProcessPoolExecutor(max_workers=workers, max_tasks_per_child=1) as pool:
        pending = {pool.submit(_thermalize_task, radius, temperature, thermostat_steps, s, dt): ("thermalize", s)
                   for s in todo}
        while pending:
            fut = next(as_completed(pending))
            kind, key = pending.pop(fut)
            bar.update()
            try:
                value = fut.result()
            except (MultiscaleError, BrokenProcessPool) as err:  # a LAMMPS error, or a worker that died
                if kind == "thermalize":
                    for v, run_dir, _ in todo[key]:
                        failed.append(dict(velocity=v, seed=key, error=str(err), run_dir=str(run_dir)))
                        write_json(run_dir / "error.json", failed[-1])
                        bar.update()
                else:
                    failed.append(dict(velocity=key[0], seed=key[1], error=str(err), run_dir=str(key[2])))
                    write_json(Path(key[2]) / "error.json", failed[-1])
                continue
            if kind == "thermalize":
                th = value.info["thermalization"]
                rec = store.write("atomistic.thermalization",
                                  dict(radius=radius, pair_atoms_sha256=pair_id, **th, units="lj"),
                                  {"state_atoms_sha256": atoms_hash(value)})
                thermal_ids[key] = rec["id"]
                for v, run_dir, inputs in todo[key]:
                    pending[pool.submit(_collide_task, value, v, dt, settings, run_dir)] = \
                        ("collide", (v, key, run_dir, inputs))
            else:
                ran += 1
                v, seed, run_dir, inputs = key
                rec = store.write("atomistic.collision", inputs, _collision_outputs(value), [thermal_ids[seed]])
                value["record"] = rec["id"]
                write_json(Path(run_dir) / "result.json", value)
                runs.append(value)
                run_ids.append(rec["id"])
    bar.close()
    runs.sort(key=lambda r: (r["velocity"], r["seed"]))
    result = SweepResult(out=out, runs=runs, table=summarize(runs), failed=failed, reused=reused, ran=ran,
                         store=store.path)
    if not failed:
        result.record = store.write("atomistic.sweep", dict(params, velocities=velocities, seeds=seed_list),
                                    {"table": result.table}, run_ids)
    result.files = write_tables(result, plots)
    write_json(out / "sweep.json", {"record": None if result.record is None else result.record["id"],
                                    "store": str(store.path.resolve()), "files": result.files})
    return result


def summarize(runs: list[dict]) -> list[dict]:
    """Per speed: number of runs, reliable runs, outcomes, and mean/std/sem of both restitution coefficients."""
    table = []
    for v in sorted({r["velocity"] for r in runs}):
        group = [r for r in runs if r["velocity"] == v]
        row = dict(velocity=v, n_runs=len(group), n_reliable=sum(r["reliable"] for r in group),
                   outcomes=";".join(sorted({r["outcome"] for r in group})),
                   energy_drift_max=max(r["energy_drift"] for r in group))
        for key in ("restitution", "restitution_cm"):
            x = np.array([r[key] for r in group], dtype=float)
            std = float(np.std(x, ddof=1)) if len(x) > 1 else None  # no spread from a single seed
            row.update({f"{key}_mean": float(x.mean()), f"{key}_std": std,
                        f"{key}_sem": None if std is None else std / math.sqrt(len(x))})
        table.append(row)
    return table


def _write_csv(path: Path, rows: list[dict], columns: list[str]) -> Path:
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=columns, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k) for k in columns})  # None (no spread from one seed) is written blank
    return path


RUN_COLUMNS = ["velocity", "seed", "radius", "n_atoms", "outcome", "restitution", "restitution_cm", "energy_drift",
               "reliable", "stop_time", "kinetic_cm_initial", "kinetic_cm_final", "rotational_final",
               "dissipated_thermal", "dissipated_potential", "final_temperature", "wall_seconds"]


def write_tables(result: SweepResult, plots: bool = True) -> dict:
    """Write runs.csv, restitution.csv and (if ``plots``) restitution.png into ``result.out``; return their paths."""
    from ..plots import plot_restitution

    out = result.out
    out.mkdir(parents=True, exist_ok=True)
    files = {"runs": _write_csv(out / RUNS_FILE, result.runs, RUN_COLUMNS)}
    if result.table:
        files["table"] = _write_csv(out / SUMMARY_FILE, result.table, list(result.table[0]))
    if result.table and plots:
        files["plot"] = plot_restitution(result.table, out / PLOT_FILE,
                                         title=f"R = {result.runs[0]['radius']:g} sigma, "
                                               f"T = {result.runs[0]['temperature']:g} epsilon/kB")
    return {k: str(v) for k, v in files.items()}
