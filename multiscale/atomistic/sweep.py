"""Sweeps of collision speed x thermal seed in parallel worker processes; table, plot and one record per run.

Each seed's pair is thermalised once, in its own process, and every collision of that seed starts from the same
thermalised state (bit for bit what :func:`run_collision` would use). Every LAMMPS run gets a fresh process
(``max_tasks_per_child=1``, hence the ``spawn`` start method: a script calling :func:`run_sweep` needs the usual
``if __name__ == "__main__":`` guard), so no LAMMPS instance is ever reused or finalised inside a pooled worker.
Units: LJ (sigma, sigma/tau, tau, epsilon/kB).
"""
from __future__ import annotations

import csv
import hashlib
from dataclasses import asdict, dataclass, field
from pathlib import Path


from ..errors import ParameterError, check_int, check_path, check_real, check_reals
from ..io import atomic_target, read_json, relative_to_folder, write_json
from ..plots import plot_restitution
from ..provenance import Store, atoms_hash, quantity
from ..runner import MAX_WORKERS
from ..study import Job, More, Study
from .adhesion import PULL_STEP, SLAB_CELLS, SLAB_DEPTH, work_of_adhesion
from .build import MAX_RADIUS, MIN_RADIUS
from .collision import adhesive_pair, collide
from .protocol import (DEFAULT_DT, DEFAULT_REGISTRY, DEFAULT_TEMPERATURE, DEFAULT_THERMOSTAT_STEPS, MAX_ANGLE,
                       MAX_SEED, MAX_VELOCITY, NVESettings, checked_protocol)
from .sweep_table import (CHANNELS, RESTITUTION_ONSET_FRACTION, STRUCTURE_ONSET_RISE, capture_speed,
                          registry_columns, summarize, yield_onsets)
from .thermalization import thermal_pair, thermalize
from .ranks import on_ranks, share_cores

#: Default speeds (sigma/tau): the report's range 0.03-3.3, denser around the onset of plasticity near 0.4.
DEFAULT_VELOCITIES = (0.03, 0.1, 0.2, 0.3, 0.4, 0.5, 0.7, 1.0, 1.5, 2.0, 3.3)
#: How many times a failed thermalisation or collision is tried again (as in campaigns).
RETRIES = 1
#: Default number of thermal seeds (1..3) and the largest count accepted.
DEFAULT_SEEDS, MAX_SEEDS = 3, 10_000
SUMMARY_FILE, RUNS_FILE, PLOT_FILE, SWEEP_FILE = "restitution.csv", "runs.csv", "restitution.png", "sweep.json"


@dataclass(frozen=True)
class SweepResult:
    """What a sweep produced, in LJ units.

    Attributes
    ----------
    out : pathlib.Path
        The sweep's output folder.
    runs : list of dict
        Per-run summaries (:meth:`CollisionResult.to_dict` plus ``record``, the collision record's id), sorted by
        (velocity, seed); velocities in sigma/tau, times in tau, energies in epsilon, temperatures in epsilon/kB.
    table : list of dict
        Per-speed statistics of :func:`summarize`.
    failed : list of dict
        Runs that failed: ``velocity`` (sigma/tau), ``seed``, ``error`` (text) and ``run_dir``; empty if none.
    reused : int
        Collisions taken from the record store, count.
    ran : int
        Collisions run now, count.
    files : dict
        ``{name: path}`` of the tables and plot written under ``out`` (see :func:`write_tables`).
    record : dict or None
        The sweep's record; None when a run failed.
    store : pathlib.Path or None
        The record store folder.
    """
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
                 "initial_temperature": "epsilon/kB", "final_temperature": "epsilon/kB",
                 "max_temperature": "epsilon/kB", "non_fcc_fraction": "1", "non_fcc_fraction_initial": "1",
                 "neck_radius": "sigma"}


def _collision_outputs(summary: dict) -> dict:
    out = {k: quantity(summary[k], u) for k, u in _OUTPUT_UNITS.items()}
    if summary.get("angle"):  # an oblique collision: its tangential restitution
        out.update(angle=quantity(summary["angle"], "degree"),
                   restitution_tangential=quantity(summary["restitution_tangential"], "1"))
    out.update(outcome=summary["outcome"], reliable=summary["reliable"], integration_ok=summary["integration_ok"],
               warnings=summary["warnings"],
               n_atoms=summary["n_atoms"], stop_reason=summary["stop_reason"], channels=summary["channels"],
               registry=summary.get("registry", {}), loading=summary.get("loading"))
    return out


def summary_from_record(record: dict) -> dict:
    """Rebuild the per-run summary dict (what a fresh run returns) from a collision record.

    Parameters
    ----------
    record : dict
        An ``atomistic.collision`` record, as :meth:`multiscale.provenance.Store.load` returns it.

    Returns
    -------
    dict
        The output values without their units (LJ units: tau, epsilon, epsilon/kB; restitution and drift
        dimensionless; ``wall_seconds`` in s, of the original run), ``outcome``, ``reliable``, ``warnings``,
        ``n_atoms``, ``stop_reason``, the inputs ``radius`` (sigma), ``velocity`` (sigma/tau), ``seed``,
        ``temperature`` (epsilon/kB), ``thermostat_steps`` and ``dt`` (tau), and ``record``, the record's id.
        Fields that the record does not keep (``n_per_particle``, ``max_drift``, ``trajectory``, ``units``) are
        absent.

    Raises
    ------
    KeyError
        ``record`` is not a collision record (an expected input or output is missing).
    """
    s = {k: v["value"] for k, v in record["outputs"].items() if isinstance(v, dict) and "value" in v}
    s.update({k: record["outputs"][k] for k in ("outcome", "reliable", "warnings", "n_atoms", "stop_reason")})
    s["integration_ok"] = record["outputs"].get("integration_ok", s["reliable"])  # older records: reliable
    s["channels"] = record["outputs"].get("channels", {})
    s["registry"] = record["outputs"].get("registry", {})
    s["loading"] = record["outputs"].get("loading")
    s["wall_seconds"] = (record.get("timings") or {}).get("wall_seconds")
    s.update({k: record["inputs"][k] for k in ("radius", "velocity", "seed", "temperature", "thermostat_steps",
                                                 "dt")})
    s["record"] = record["id"]
    return s


def _run_dir(out: Path, velocity: float, seed: int) -> Path:
    return out / "runs" / f"v{velocity:.6g}_seed{seed}"


def _thermalize_task(radius, temperature, steps, seed, dt, ranks=1, registry="held", cross=None):
    return on_ranks(ranks, thermalize, thermal_pair(radius, temperature, steps, dt, registry, cross), temperature,
                    steps, seed, dt, registry=registry)


def _collide_task(hot, velocity, dt, settings, run_dir, ranks=1, angle=0.0):
    """Worker: one collision (on ``ranks`` MPI ranks, at ``angle`` degrees); writes result.json and budget.csv into
    ``run_dir`` as soon as it is done."""
    result = on_ranks(ranks, collide, hot, velocity, dt, settings=settings, angle=angle)
    result.save(run_dir)
    return result.to_dict()


def _adhesion_task(cross: dict) -> dict:
    """Worker: the work of adhesion of the sweep's cross interaction (two (100) half-crystals), without its curve."""
    res = work_of_adhesion(cross["epsilon_cross"], cross["cutoff_cross"])
    return {k: v for k, v in res.items() if k != "curve"}


def adhesion_inputs(cross: dict) -> dict:
    """The inputs of the ``atomistic.adhesion`` record of a cross interaction (epsilon, sigma): its depth, cutoff
    and the slab protocol of :func:`~multiscale.atomistic.adhesion.work_of_adhesion`."""
    return dict(cross, method="two (100) half-crystals separated quasi-statically (CG at each step)",
                step=PULL_STEP, cells=SLAB_CELLS, depth=SLAB_DEPTH, units="lj")


def _adhesion_outputs(value: dict) -> dict:
    return {"work_of_adhesion": quantity(value["work_of_adhesion"], "epsilon/sigma^2"),
            "work_integral": quantity(value["work_integral"], "epsilon/sigma^2"),
            "surface_energy": quantity(value["surface_energy"], "epsilon/sigma^2"),
            "equilibrium_separation": quantity(value["equilibrium_separation"], "sigma"),
            "separated": value["separated"]}


def thermal_seed(seed: int, velocity: float) -> int:
    """The LAMMPS ``velocity create`` seed of the state that (seed, velocity sigma/tau) starts from with independent
    states: from the sha256 of both, in [1, MAX_SEED), fixed for the pair whatever else the sweep holds."""
    digest = hashlib.sha256(f"{seed}:{float(velocity)!r}".encode()).digest()
    return 1 + int.from_bytes(digest[:8], "big") % (MAX_SEED - 1)


def _state_key(seed: int, velocity: float, independent: bool) -> tuple:
    return (seed, velocity) if independent else (seed,)


def _lammps_seed(key: tuple) -> int:
    return key[0] if len(key) == 1 else thermal_seed(*key)


def _plan(out: Path, store: Store, params: dict, velocities: list, seed_list: list, force: bool):
    """Split the sweep into collisions already in the store (their summaries and ids) and the rest, per thermal
    state (one per seed, or one per seed and speed with independent states)."""
    independent = params.get("independent_states", False)
    todo, runs, run_ids = {}, [], []
    for seed in seed_list:
        for v in velocities:
            inputs = dict(params, velocity=v, seed=seed)
            old = None if force else store.lookup("atomistic.collision", inputs)
            if old is not None and store.parents_intact(old):  # else made again: that rebuilds its thermalisation
                runs.append(summary_from_record(old))
                run_ids.append(old["id"])
                continue
            run_dir = _run_dir(out, v, seed)
            run_dir.mkdir(parents=True, exist_ok=True)
            todo.setdefault(_state_key(seed, v, independent), []).append((v, run_dir, inputs))
    return todo, runs, run_ids


def _thermal_job(state: tuple, runs: list, protocol: dict, ranks: int) -> Job:
    """The thermalisation of ``state``; its failure fails every run waiting for it (``runs``: (v, run dir, inputs))."""
    fails = tuple((Path(run_dir) / "error.json", dict(velocity=v, seed=state[0], run_dir=str(run_dir), units="lj"))
                  for v, run_dir, _ in runs)
    args = (protocol["radius"], protocol["temperature"], protocol["thermostat_steps"], _lammps_seed(state),
            protocol["dt"], ranks, protocol.get("registry", "held"), protocol.get("cross"))
    return Job(("thermalize", state), _thermalize_task, args, fails=fails, data=runs)


def _collision_job(hot, state: tuple, v: float, run_dir: Path, inputs: dict, dt: float, settings: NVESettings,
                   ranks: int) -> Job:
    """One collision of the thermalised pair ``hot``; a failure leaves ``run_dir/error.json``, a success removes it."""
    error = Path(run_dir) / "error.json"
    return Job(("collide", v, state), _collide_task, (hot, v, dt, settings, run_dir, ranks, inputs.get("angle", 0.0)),
               fails=((error, dict(velocity=v, seed=state[0], run_dir=str(run_dir), units="lj")),), clears=(error,),
               data=(state, run_dir, inputs))


def _execute(study: Study, todo: dict, store: Store, pair_id: str, protocol: dict, settings: NVESettings,
             cores: tuple, progress: bool, adhesion: list) -> tuple[list, list, list]:
    """Thermalise each state of ``todo`` once, then collide its pair at each speed, in fresh processes (``cores``:
    workers, ranks per run); record every run as it finishes; measure the work of adhesion if ``adhesion`` (then
    [None], its record id goes there). Returns (summaries, record ids, failures)."""
    workers, ranks, thermal_ranks = cores
    thermal_ids = {}

    def then(job: Job, value):
        if job.key[0] == "adhesion":
            adhesion[0] = store.write("atomistic.adhesion", adhesion_inputs(protocol["cross"]),
                                      _adhesion_outputs(value))["id"]
            return value
        if job.key[0] == "thermalize":  # the state's record, then its collisions
            state = job.key[1]
            th = value.info["thermalization"]
            thermal_ids[state] = store.write("atomistic.thermalization",
                                             dict(radius=protocol["radius"], pair_atoms_sha256=pair_id, **th,
                                                  units="lj"),
                                             {"state_atoms_sha256": atoms_hash(value),
                                              "registry": value.info["registry"]})["id"]
            return More(_collision_job(value, state, v, run_dir, inputs, protocol["dt"], settings, ranks)
                        for v, run_dir, inputs in job.data)
        state, run_dir, inputs = job.data
        rec = store.write("atomistic.collision", inputs, _collision_outputs(value), [thermal_ids[state]],
                          timings={"wall_seconds": value["wall_seconds"], "ranks": ranks})
        value["record"] = rec["id"]
        write_json(Path(run_dir) / "result.json", value)
        return value

    jobs = [_thermal_job(state, runs, protocol, thermal_ranks) for state, runs in todo.items()]
    if adhesion and adhesion[0] is None:
        jobs.append(Job(("adhesion",), _adhesion_task, (protocol["cross"],),
                        fails=((None, dict(velocity=None, seed=None, run_dir="(the work of adhesion)", units="lj")),)))
    run = study.execute(jobs, then=then, workers=workers, retries=RETRIES, progress=progress and bool(todo),
                        desc="sweep (thermalise + collide)")
    runs = [value for job, value in run.done if job.key[0] == "collide"]
    return runs, [r["record"] for r in runs], run.failed


def run_sweep(radius: float, velocities=DEFAULT_VELOCITIES, seeds=DEFAULT_SEEDS, out: str | Path = "sweep", *,
              workers: int | None = None, temperature: float = DEFAULT_TEMPERATURE,
              thermostat_steps: int = DEFAULT_THERMOSTAT_STEPS, dt: float = DEFAULT_DT, progress: bool = True,
              store: str | Path | None = None, force: bool = False, plots: bool = True,
              independent_states: bool = False, ranks: int | None = None, registry: str = DEFAULT_REGISTRY,
              epsilon_cross: float | None = None, cutoff_cross: float | None = None, angle: float = 0.0,
              **nve_kwargs) -> SweepResult:
    """Collide pairs of one radius at each speed for each thermal seed, one fresh process per LAMMPS run.

    Parameters
    ----------
    radius : float
        Particle radius, sigma.
    velocities : float or list of float
        Relative speeds, sigma/tau.
    seeds : int or list of int
        A count K (seeds 1..K) or the seeds themselves.
    out : path
        Folder for ``sweep.json``, ``runs/<v>_seed<s>/{result.json,budget.csv}``, ``runs.csv``, ``restitution.csv``
        (mean, std (ddof=1), sem over seeds; blank where one seed gives no spread) and ``restitution.png``.
    workers, ranks : int, optional
        Worker processes and MPI ranks per LAMMPS run (default :func:`~multiscale.atomistic.ranks.share_cores`);
        ``ranks`` changes results only through summation order (kept in record timings, not inputs).
    temperature, thermostat_steps, dt
        Protocol: epsilon/kB, Nose-Hoover steps, tau.
    store : path, optional
        Record store (default ``out/store``); a collision whose inputs and code match a record there is reused.
    force, progress, plots : bool
        Rerun every collision; a progress bar; the figure.
    independent_states : bool
        Every (speed, seed) from its own thermalisation (:func:`thermal_seed`); default one state per seed.
    registry : str
        "thermal" (default: each particle keeps its thermal drift and spin) or "held" (:func:`.thermalize`).
    epsilon_cross, cutoff_cross : float, optional
        Adhesive particles (epsilon, sigma; :func:`~multiscale.atomistic.collision.adhesive_pair`): the record gains
        ``capture`` (:func:`capture_speed`) and an ``atomistic.adhesion`` parent (work of adhesion, measured once).
    angle : float
        Oblique impacts at this angle from the collision axis, in [0, 80) degrees (:func:`.collide`): the table
        gains ``restitution_tangential`` statistics. An input of the records only when not 0.
    **nve_kwargs
        Fields of :class:`NVESettings`.

    Returns
    -------
    SweepResult

    Raises
    ------
    multiscale.errors.ParameterError
        Any bad value, before LAMMPS starts.
    """
    radius, velocities, seed_list = _checked_sweep(radius, velocities, seeds)
    temperature, thermostat_steps, dt, _ = checked_protocol(temperature, thermostat_steps, dt, seed_list[0])
    settings, out = NVESettings(**nve_kwargs), Path(check_path("out", out))
    workers = None if workers is None else check_int("workers", workers, 1, MAX_WORKERS)
    cross = adhesive_pair(epsilon_cross, cutoff_cross)
    pair_id = atoms_hash(pair := thermal_pair(radius, temperature, thermostat_steps, dt, registry, cross))
    share_cores(len(velocities) * len(seed_list), len(pair) // 2, ranks, workers)  # bad ranks / workers refused now
    params = _run_inputs(radius, temperature, thermostat_steps, dt, settings, pair_id, independent_states, registry,
                         cross, check_real("angle", angle, 0.0, MAX_ANGLE, hi_open=True))
    with Study(out, "multiscale sweep") as study:
        _check_settings(study, params)
        store = Store(out / "store" if store is None else store)
        todo, runs, run_ids = _plan(out, store, params, velocities, seed_list, force)
        reused = len(runs)
        cores = _share(todo, len(pair) // 2, ranks, workers)
        adhesion = _adhesion_slot(store, cross)
        new_runs, new_ids, failed = _execute(study, todo, store, pair_id, params, settings, cores[:3], progress,
                                             adhesion)
        runs = sorted(runs + new_runs, key=lambda r: (r["velocity"], r["seed"]))
        table, record = _sweep_record(store, dict(params, velocities=velocities, seeds=seed_list), runs,
                                      None if failed else run_ids + new_ids + adhesion)
        with study.rescue("sweep", {"runs": runs, "table": table, "record": record and record["id"]}):
            files = write_tables(out, runs, table, plots)
            write_json(out / SWEEP_FILE, {"record": None if record is None else record["id"], "settings": params,
                                          "store": relative_to_folder(store.path, out), "files": files,
                                          "parallel": dict(zip(("workers", "ranks", "thermalization_ranks",
                                                                "rule"), cores, strict=True)), "units": "lj"})
    return SweepResult(out=out, runs=runs, table=table, failed=failed, reused=reused, ran=len(new_runs),
                       files=files, record=record, store=store.path)


def _checked_sweep(radius, velocities, seeds) -> tuple[float, list[float], list[int]]:
    """The radius (sigma) and speeds (sigma/tau), checked; the seeds as a sorted list (a count K: seeds 1..K)."""
    seed_list = (list(range(1, check_int("seeds", seeds, 1, MAX_SEEDS) + 1)) if isinstance(seeds, int)
                 else sorted({check_int("seeds", s, 1, MAX_SEED) for s in seeds}))
    return (check_real("radius", radius, MIN_RADIUS, MAX_RADIUS),
            check_reals("velocities", velocities, 0.0, MAX_VELOCITY, lo_open=True), seed_list)


def _adhesion_slot(store: Store, cross: dict | None) -> list:
    """[] for WCA; else [the id of the store's work-of-adhesion record of ``cross``, or None: to be measured]."""
    if cross is None:
        return []
    old = store.lookup("atomistic.adhesion", adhesion_inputs(cross))
    return [None if old is None else old["id"]]


def _sweep_record(store: Store, inputs: dict, runs: list, parents: list | None) -> tuple[list, dict | None]:
    """The per-speed table of ``runs`` and the ``atomistic.sweep`` record (None when ``parents`` is None: a run
    failed); an adhesive sweep's record also has the capture bracket (:func:`capture_speed`)."""
    table = summarize(runs)
    outputs = {"table": table, "onsets": yield_onsets(table)}
    if "cross" in inputs:
        outputs["capture"] = capture_speed(runs)
    return table, None if parents is None else store.write("atomistic.sweep", inputs, outputs, parents)


def _run_inputs(radius, temperature, thermostat_steps, dt, settings, pair_id, independent_states, registry,
                cross=None, angle=0.0) -> dict:
    """The inputs every collision record of the sweep shares (LJ units); ``independent_states``, ``registry``,
    ``cross`` and ``angle`` are keys only when not the old default (True, "thermal", an adhesive cross interaction,
    an oblique angle in degrees), so that records made before they existed are reused."""
    params = dict(radius=radius, temperature=temperature, thermostat_steps=thermostat_steps, dt=dt,
                  nve=asdict(settings), pair_atoms_sha256=pair_id, units="lj")
    if independent_states:
        params["independent_states"] = True
    if registry == "thermal":
        params["registry"] = "thermal"
    if cross is not None:
        params["cross"] = cross
    if angle:
        params["angle"] = angle
    return params


def _share(todo: dict, n_per_particle: int, ranks: int | None, workers: int | None) -> tuple:
    """(workers, ranks per collision, ranks per thermalisation, rule) for the runs still to do (``share_cores``
    once for the collisions and once for the thermal states)."""
    n_todo = sum(len(v) for v in todo.values())
    thermal_ranks = share_cores(len(todo), n_per_particle, ranks, workers)[1]  # the asked-for workers, not the rule's
    workers, run_ranks, why = share_cores(n_todo, n_per_particle, ranks, workers)
    return workers, run_ranks, thermal_ranks, why


def _check_settings(study: Study, params: dict) -> None:
    """Refuse a folder whose sweep (``sweep.json``) or runs (``runs/*/result.json``) were made with other settings
    (radius, temperature, thermostat, dt, NVE settings), naming them: speeds and seeds may be added."""
    out = study.out
    old = {}
    if (out / SWEEP_FILE).is_file():
        try:
            old = read_json(out / SWEEP_FILE).get("settings") or {}
        except (OSError, ValueError, AttributeError) as err:
            raise ParameterError("--out", str(out), f"a sweep folder with a readable {SWEEP_FILE} ({err}); "
                                 f"delete it or use another --out") from err
    found = [old] if old else []
    if not old:  # a folder from before sweep.json kept its settings: the runs' own results say them
        for result in sorted((out / "runs").glob("*/result.json")):
            try:
                run = read_json(result)
            except (OSError, ValueError):
                continue  # an interrupted run: it is rerun
            found.append({k: run.get(k) for k in ("radius", "temperature", "thermostat_steps", "dt")})
    for settings in found:
        study.refuse_changed(settings, params, "runs")


def _write_csv(path: Path, rows: list[dict], columns: list[str]) -> Path:
    """``rows`` as CSV with ``columns``, and a last column ``units`` = ``lj`` naming the unit system of every
    value (sigma, tau, epsilon, epsilon/kB; docs/units.md), so the column names stay as they are."""
    with atomic_target(path) as tmp, tmp.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=[*columns, "units"], extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k) for k in columns} | {"units": "lj"})  # None (one seed, no spread): blank
    return path


RUN_COLUMNS = ["velocity", "seed", "radius", "n_atoms", "outcome", "restitution", "restitution_cm", "energy_drift",
               "reliable", "stop_time", "kinetic_cm_initial", "kinetic_cm_final", "rotational_final",
               "dissipated_thermal", "dissipated_potential", "final_temperature", "max_temperature",
               "non_fcc_fraction_initial", "non_fcc_fraction", "neck_radius", "offset", "tilt", "wall_seconds"]


def write_tables(out: Path, runs: list[dict], table: list[dict], plots: bool = True) -> dict:
    """Write the sweep's tables, and its plot if asked, into the folder ``out``.

    runs.csv (``runs``), restitution.csv (``table``, see :func:`summarize`) and, if ``plots``, restitution.png.
    LJ units.

    Parameters
    ----------
    out : pathlib.Path
        Folder to write into (created if needed).
    runs : list of dict
        Per-run summaries; the :data:`RUN_COLUMNS` of each go to runs.csv (None written blank).
    table : list of dict
        Rows of :func:`summarize`; restitution.csv and the plot are skipped when it is empty.
    plots : bool, optional
        Also draw restitution.png (:func:`multiscale.plots.plot_restitution`), titled with the first run's radius
        (sigma) and temperature (epsilon/kB).

    Returns
    -------
    dict
        ``{name: path}`` as strings: ``runs`` always, ``table`` and ``plot`` when written.

    Raises
    ------
    OSError
        A file cannot be written.
    """
    out.mkdir(parents=True, exist_ok=True)
    flat = [dict(r, **{k: (x[0] if x else None) for k, x in registry_columns([r]).items()}) for r in runs]
    files = {"runs": _write_csv(out / RUNS_FILE, flat, RUN_COLUMNS)}
    if table:
        files["table"] = _write_csv(out / SUMMARY_FILE, table, list(table[0]))
    if table and plots:
        files["plot"] = out / PLOT_FILE
        plot_restitution(table, files["plot"], title=f"R = {runs[0]['radius']:g} sigma, "
                                                    f"T = {runs[0]['temperature']:g} epsilon/kB")
    return {k: str(v) for k, v in files.items()}


__all__ = ["CHANNELS", "RETRIES", "DEFAULT_VELOCITIES", "DEFAULT_SEEDS", "MAX_SEEDS", "RUN_COLUMNS", "registry_columns",
           "yield_onsets", "capture_speed", "adhesion_inputs", "thermal_seed", "STRUCTURE_ONSET_RISE",
           "RESTITUTION_ONSET_FRACTION", "SweepResult", "run_sweep", "summarize", "summary_from_record",
           "write_tables"]
