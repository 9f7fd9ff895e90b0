"""Campaigns: random aggregates x impact speeds thrown at the wall, one fresh process per run, resumable, with the
statistics of :mod:`.ensemble` and the report of :mod:`.campaign_report` (DEM reduced units).

Runs go through :class:`multiscale.runner.Runner`: local worker processes (each run commits its own record and run
file, so a finished run survives a killed parent) or Dask workers, which only simulate while this process commits.
Each finished run is a record in ``<out>/store`` and is written atomically to ``runs/s<seed>_v<speed>.json``; a
restart skips every run whose file exists and refuses a folder whose runs were made with other settings. A failed
run is retried once, then its error goes to ``runs/s<seed>_v<speed>.error.json`` (a restart tries it again); a run
in progress holds ``runs/s<seed>_v<speed>.running`` (its pid).
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields, replace
from pathlib import Path


from ..errors import ParameterError, check_int, check_real, check_reals
from ..io import read_json, write_json
from ..provenance import RecordError, Store, atoms_hash, canonical_json, handoff
from ..runner import DASK_TIMEOUT, MAX_WORKERS, dask_client
from ..study import Job, Study
from .aggregate import (DEFAULT_FRACTAL_DIMENSION, DEFAULT_METHOD, DEFAULT_PREFACTOR, MAX_SPHERES,
                        AggregationError, generate)
from .campaign_report import write_report
from .contact_law import bond_overlap, contact_from
from .ensemble import fit_alpha, statistics
from .impact import default_max_time, throw
from .impact_settings import ImpactSettings
from .timestep import CONTACT_FRACTION, ImpactSpeed, check_steps, choose_timestep, impact_timestep

#: Largest ensemble and impact speed (d/sqrt(d/g)) accepted (the largest aggregate: aggregate.MAX_SPHERES).
MAX_CLUSTERS, MAX_IMPACT_SPEED = 1_000_000, 1e4
#: How many times a failed run is tried again.
RETRIES = 1
#: Spheres of the aggregate built up front to check that (Df, kf) is reachable.
FEASIBILITY_PROBE_SPHERES = 64
#: Impact settings every run's spec carries (the others only when set otherwise than their defaults, so that folders
#: made before they could be set are resumed; ``max_steps`` is a budget, not part of a run's identity).
SPEC_IMPACT_FIELDS = ("direction", "wall_adhesion", "max_steps")


def _run_file(out: Path, seed: int, v: float) -> Path:
    return out / "runs" / f"s{seed}_v{v:.6g}.json"


@dataclass(frozen=True)
class ImpactRun:
    """One run of a campaign (DEM reduced units): the aggregate (``n`` spheres, seed, Df, kf, method), the impact
    (speed, direction, wall, the impact settings set otherwise than their defaults in ``changed``), the hand-off it
    uses and where it is written. A run file and its record carry its :meth:`identity`."""
    seed: int
    velocity: float
    file: str
    n: int
    direction: tuple
    handoff_id: str | None
    fractal_dimension: float
    prefactor: float
    method: str
    wall_adhesion: bool
    store: str
    trajectory: bool
    max_steps: int | None = None
    changed: tuple = ()
    params_doc: dict | None = field(default=None, repr=False, compare=False)

    def identity(self) -> dict:
        """What makes the run the run it is: everything but the file locations, the hand-off document (its id is
        in) and the step budget."""
        return dict(n=self.n, direction=list(self.direction), handoff_id=self.handoff_id,
                    fractal_dimension=self.fractal_dimension, prefactor=self.prefactor, method=self.method,
                    wall_adhesion=self.wall_adhesion, trajectory=self.trajectory, seed=self.seed,
                    velocity=self.velocity) | dict(self.changed)

    def settings(self) -> ImpactSettings:
        """How the run throws its aggregate."""
        return ImpactSettings(direction=self.direction, wall_adhesion=self.wall_adhesion, max_steps=self.max_steps,
                              **dict(self.changed))

    @property
    def error_file(self) -> Path:
        """``runs/s<seed>_v<speed>.error.json``: the last failure of the run."""
        return Path(self.file).with_suffix(".error.json")


def _simulate(run: ImpactRun) -> dict:
    """Worker: build the run's aggregate and throw it; return its summary and the inputs of its record (nothing
    written)."""
    # checked once, by the campaign; one law for every speed (a damping table acts per contact)
    material, law = contact_from(run.params_doc, parents=False)
    atoms = generate(run.n, run.fractal_dimension, run.prefactor, run.method, run.seed,
                     overlap=bond_overlap(material, law))
    trajectory = Path(run.file).with_suffix(".lammpstrj") if run.trajectory else None
    res = throw(atoms, material, law, run.velocity, run.settings(), trajectory=trajectory)
    # the run file named inside its campaign folder (relative: the folder can be moved or copied)
    summary = res.to_dict() | {"seed": run.seed, "spec": run.identity() | {"file": f"runs/{Path(run.file).name}"}}
    inputs = run.identity() | {"aggregate_atoms_sha256": atoms_hash(atoms), "contact_law": law.words(),
                               "units": "dem_reduced"}
    return {"summary": summary, "inputs": inputs}


#: What an impact record's inputs name besides the impact settings set otherwise than their defaults.
_IDENTITY_FIELDS = ("n", "direction", "handoff_id", "fractal_dimension", "prefactor", "method", "wall_adhesion",
                    "trajectory", "seed", "velocity")


def run_again(inputs: dict, params: dict | None = None) -> dict:
    """The throw of a ``mesoscale.impact`` record made again from the record's ``inputs`` (DEM reduced units): the
    aggregate rebuilt from its seed and the run thrown in LAMMPS in this process, without a trajectory, nothing
    written. ``params``: the hand-off document the inputs name (None: the report regime). Returns the worker's
    ``{"summary", "inputs"}`` (:func:`_simulate`)."""
    changed = tuple((k, v) for k, v in inputs.items() if k not in _IDENTITY_FIELDS + _RUN_EXTRAS)
    run = ImpactRun(inputs["seed"], inputs["velocity"], "", inputs["n"], tuple(inputs["direction"]),
                    inputs["handoff_id"], inputs["fractal_dimension"], inputs["prefactor"], inputs["method"],
                    inputs["wall_adhesion"], "", False, changed=changed, params_doc=params)
    return _simulate(run)


def _commit(run: ImpactRun, done: dict) -> dict:
    """Write the run's record into the store and its summary to its file (atomically); return the summary."""
    summary = done["summary"]
    record = Store(run.store).write("mesoscale.impact", done["inputs"],
                                    {k: v for k, v in summary.items() if k not in ("spec", "wall_seconds")},
                                    timings={"wall_seconds": summary["wall_seconds"]})
    summary["record"] = record["id"]
    write_json(run.file, summary)
    return summary


def _task(run: ImpactRun) -> dict:
    """Local worker process: simulate and commit (a finished run is on disk even if the parent is killed)."""
    return _commit(run, _simulate(run))


#: Record inputs that a run adds to its identity.
_RUN_EXTRAS = ("aggregate_atoms_sha256", "contact_law", "units")


def _identity(spec: dict) -> dict:
    """The identity of a run as a run file or record holds it (a dict): without locations, document and budget."""
    return {k: v for k, v in spec.items() if k not in ("file", "store", "params_doc", "max_steps")}


@dataclass(frozen=True)
class CampaignResult:
    """What a campaign produced (DEM reduced units).

    Attributes
    ----------
    out : Path
        The campaign folder.
    runs : list of dict
        Run summaries, by speed then seed.
    stats : list of dict
        Per-speed statistics (:func:`multiscale.mesoscale.ensemble.statistics`).
    ran, reused : int
        Runs done now; runs whose files were already there.
    failed : list of dict
        Runs that failed every attempt (seed, velocity, attempts, error).
    retried : int
        Attempts after a failure or a dead worker.
    alpha_fit : dict or None
        alpha ~ v^b (:func:`multiscale.mesoscale.ensemble.fit_alpha`).
    record : dict or None
        The campaign record (None when runs failed).
    files : dict
        ``{name: path}`` of the written outputs.
    """
    out: Path
    runs: list
    stats: list
    ran: int
    reused: int
    failed: list
    retried: int = 0
    alpha_fit: dict | None = None
    record: dict | None = None
    files: dict = field(default_factory=dict)


def load_params(params: dict | str | Path | None) -> dict | None:
    """The verified hand-off document of ``params`` (a document or a file; None stays None), read once, every
    parameter re-derived from its parent records (:func:`multiscale.provenance.handoff.check_parents`)."""
    if params is None:
        return None
    doc = handoff.load(params) if isinstance(params, (str, Path)) else handoff.verify(params)
    return handoff.check_parents(doc)


@dataclass(frozen=True)
class CampaignSettings:
    """How a campaign runs, besides what it throws (validated on construction; DEM reduced units).

    Attributes
    ----------
    impact : ImpactSettings, default ImpactSettings()
        How each aggregate is thrown (:class:`~multiscale.mesoscale.impact_settings.ImpactSettings`: direction,
        wall adhesion, step budget, integration levers...).
    fractal_dimension, prefactor, method
        The aggregates (:func:`multiscale.mesoscale.aggregate.generate`; defaults Df 2.05, kf 1.3, pca).
    seed_offset : int, default 0
        Aggregates are seeds ``seed_offset + 1`` ... (>= 0).
    workers, dask_scheduler, dask_timeout
        Local worker processes (1 to MAX_WORKERS; None: one per core), or a Dask scheduler address and the seconds
        to wait for it (see :class:`multiscale.runner.Runner`).
    progress, plots, trajectories : bool
        Progress bar; figures; a LAMMPS dump per run (not with Dask).
    reuse_other_code : bool, default False
        Reuse finished runs whose records were made by other package sources (to analyse a committed study made
        by earlier code, saying so); off: such runs are made again, as a sweep's are.

    Raises
    ------
    multiscale.errors.ParameterError
        A bad value, or trajectories with a Dask scheduler.
    """
    impact: ImpactSettings = field(default_factory=ImpactSettings)
    fractal_dimension: float = DEFAULT_FRACTAL_DIMENSION
    prefactor: float = DEFAULT_PREFACTOR
    method: str = DEFAULT_METHOD
    seed_offset: int = 0
    workers: int | None = None
    dask_scheduler: str | None = None
    dask_timeout: float = DASK_TIMEOUT
    progress: bool = True
    plots: bool = True
    trajectories: bool = False
    reuse_other_code: bool = False

    def __post_init__(self):
        if not isinstance(self.impact, ImpactSettings):
            raise ParameterError("impact", self.impact, "an ImpactSettings")
        check_int("seed_offset", self.seed_offset, 0, None)
        if self.workers is not None:
            check_int("workers", self.workers, 1, MAX_WORKERS)
        check_real("dask_timeout", self.dask_timeout, 0.0, None, lo_open=True)
        for name in ("progress", "plots", "trajectories", "reuse_other_code"):
            if not isinstance(getattr(self, name), bool):
                raise ParameterError(name, getattr(self, name), "true or false")
        if self.trajectories and self.dask_scheduler:
            raise ParameterError("trajectories", True, "off with a Dask scheduler (its workers may not share this "
                                                      "machine's file system)")


def campaign_settings(settings: CampaignSettings | None, given: dict) -> CampaignSettings:
    """``settings``, or one built from keywords: fields of :class:`CampaignSettings` and of
    :class:`~multiscale.mesoscale.impact_settings.ImpactSettings` (routed to ``impact``); both at once is refused."""
    if settings is not None and given:
        raise ParameterError("settings", sorted(given), "given alone: pass CampaignSettings or its fields as "
                                                        "keywords, not both")
    if settings is not None:
        return settings
    impact_names = {f.name for f in fields(ImpactSettings)}
    own = {f.name for f in fields(CampaignSettings)} - {"impact"}
    unknown = sorted(set(given) - impact_names - own - {"impact"})
    if unknown:
        raise ParameterError(unknown[0], given[unknown[0]], "a field of CampaignSettings or ImpactSettings")
    impact = given.get("impact") or ImpactSettings(**{k: v for k, v in given.items() if k in impact_names})
    return CampaignSettings(impact=impact, **{k: v for k, v in given.items() if k in own})


def run_campaign(n: int, clusters: int, velocities, out: str | Path, *, params: dict | str | Path | None = None,
                 settings: CampaignSettings | None = None, **settings_kwargs) -> CampaignResult:
    """Throw ``clusters`` random aggregates of ``n`` spheres at each speed.

    Parameters
    ----------
    n, clusters : int
        Spheres per aggregate; aggregates (seeds ``seed_offset + 1`` ...) per speed.
    velocities : float or list of float
        Impact speeds, d/sqrt(d/g) (DEM reduced).
    out : path
        Campaign folder (runs, store, statistics, report).
    params : dict or path, optional
        Hand-off document or file (default: the report regime, damping 50, friction 0.5); verified once.
    settings : CampaignSettings, optional
        How the campaign and each throw run (aggregates, impact settings, workers, outputs).
    **settings_kwargs
        Fields of :class:`CampaignSettings` or of :class:`~multiscale.mesoscale.impact_settings.ImpactSettings`,
        when ``settings`` is not given (``run_campaign(60, 3, [1.0], out, workers=2, wall_adhesion=False)``).

    Returns
    -------
    CampaignResult

    Raises
    ------
    multiscale.errors.ParameterError
        Before any run: bad values, a top speed the contact cannot take, an unreachable (Df, kf), a folder whose
        runs were made with other settings, trajectories with Dask, an unreachable Dask scheduler.
    """
    n = check_int("n", n, 1, MAX_SPHERES)
    clusters = check_int("clusters", clusters, 1, MAX_CLUSTERS)
    # the campaign's range (0, 1e4] lies inside check_speed's: each speed is checked here and never again
    velocities = [ImpactSpeed(v) for v in check_reals("velocities", velocities, 0.0, MAX_IMPACT_SPEED, lo_open=True)]
    cfg = campaign_settings(settings, settings_kwargs)
    doc = load_params(params)
    if cfg.dask_scheduler:  # refuse an unreachable scheduler before anything is made
        dask_client(cfg.dask_scheduler, cfg.dask_timeout).close()
    check_feasible(n, velocities, doc, cfg.fractal_dimension, cfg.prefactor, cfg.method, cfg.seed_offset + 1,
                   cfg.impact.max_steps, cfg.impact.contact_fraction)
    with Study(out, "multiscale campaign") as study:
        return _run_in(study, n, clusters, velocities, doc, cfg)


def _runs(out: Path, n: int, clusters: int, velocities: list, doc: dict | None, cfg: CampaignSettings,
          store: Store) -> list[ImpactRun]:
    """Every run of the campaign, by seed then speed."""
    impact, default = cfg.impact.to_dict(), ImpactSettings().to_dict()
    changed = tuple((k, v) for k, v in impact.items() if k not in SPEC_IMPACT_FIELDS and v != default[k])
    return [ImpactRun(seed, v, str(_run_file(out, seed, v)), n, cfg.impact.direction,
                      None if doc is None else doc["id"], cfg.fractal_dimension, cfg.prefactor, cfg.method,
                      cfg.impact.wall_adhesion, str(store.path), bool(cfg.trajectories), cfg.impact.max_steps,
                      changed, doc)
            for seed in range(cfg.seed_offset + 1, cfg.seed_offset + clusters + 1) for v in velocities]


def _run_in(study: Study, n, clusters, velocities, doc, cfg: CampaignSettings) -> CampaignResult:
    """The campaign inside its held folder (arguments as :func:`run_campaign`, checked)."""
    out = study.out
    (out / "runs").mkdir(parents=True, exist_ok=True)
    store = Store(out / "store")
    specs = _runs(out, n, clusters, velocities, doc, cfg, store)
    runs = _finished_runs(study, specs, store, cfg.reuse_other_code)
    study.remove_dead_markers("runs/*.running")  # left by the workers of a killed campaign
    finished = {(r["seed"], r["velocity"]) for r in runs}
    todo = [s for s in specs if (s.seed, s.velocity) not in finished]
    dask = bool(cfg.dask_scheduler)  # remote workers only simulate; this process commits
    run = study.execute(_jobs(todo, dask), then=(lambda job, done: _commit(job.args[0], done)) if dask else None,
                        workers=cfg.workers, retries=RETRIES, progress=cfg.progress, desc="campaign",
                        dask_scheduler=cfg.dask_scheduler, dask_timeout=cfg.dask_timeout)
    done, failed, retried = [value for _, value in run.done], run.failed, run.retried
    all_runs = sorted(runs + done, key=lambda r: (r["velocity"], r["seed"]))
    stats = statistics(all_runs)
    alpha = fit_alpha(stats)
    record = None
    if not failed:
        inputs = {k: v for k, v in specs[0].identity().items() if k not in ("trajectory", "seed", "velocity")}
        record = store.write("mesoscale.campaign", inputs | dict(clusters=clusters, velocities=velocities,
                                                                  units="dem_reduced"),
                             {"stats": stats, "alpha_fit": alpha}, [r["record"] for r in all_runs if "record" in r])
    result = CampaignResult(out, all_runs, stats, len(done), len(runs), failed, retried, alpha, record=record)
    with study.rescue("campaign", {"runs": all_runs, "stats": stats, "alpha_fit": alpha}):
        return replace(result, files=write_report(result, cfg.plots))


def _jobs(runs: list[ImpactRun], dask: bool) -> list[Job]:
    """One job per run: simulate and commit in the worker (local), or only simulate (Dask: this process commits);
    a failure leaves ``runs/s<seed>_v<speed>.error.json``, a success removes an earlier one."""
    return [Job((r.seed, r.velocity), _simulate if dask else _task, (r,), marker=Path(r.file).with_suffix(".running"),
                fails=((r.error_file, dict(seed=r.seed, velocity=r.velocity, units="dem_reduced")),),
                clears=(r.error_file,)) for r in runs]


def _finished_runs(study: Study, specs: list[ImpactRun], store: Store, reuse_other_code: bool) -> list[dict]:
    """The run files already in the study's folder for ``specs``, each verified against its record in ``store``;
    a run whose record was made by other package sources than the study's is left out (made again) unless
    ``reuse_other_code``.

    Raises
    ------
    ParameterError
        A run file made with other settings (naming the settings).
    RecordError
        A run file that is not valid JSON, whose record is missing or damaged, or whose content differs from its
        record (it was edited): named, with the way out.
    """
    runs = []
    for spec in specs:
        f = Path(spec.file)
        if not f.is_file():
            continue
        try:
            run = read_json(f)
        except (OSError, ValueError) as err:
            raise RecordError(f"run file {f} is not valid JSON ({err}); delete it to rerun that run") from err
        old = _identity(run.get("spec", {}) if isinstance(run, dict) else {})
        study.refuse_changed(old, spec.identity(), f"finished runs ({f.name})", keys=set(old) | set(spec.identity()))
        try:
            record = store.load(str(run.get("record")))
        except RecordError as err:
            raise RecordError(f"run file {f} names a record that the store cannot give ({err}); delete the run "
                              f"file to rerun it") from err
        content = {k: v for k, v in run.items() if k not in ("spec", "record", "wall_seconds")}
        if canonical_json(content) != canonical_json(record["outputs"]) or \
                _identity(record["inputs"]) != spec.identity() | {k: record["inputs"][k] for k in _RUN_EXTRAS}:
            raise RecordError(f"run file {f} differs from its record {record['id']} (it was edited after the run); "
                              f"delete the run file to rerun it")
        if reuse_other_code or (record.get("code") or {}).get("source_sha256") == study.code:
            runs.append(run)
    return runs


def check_feasible(n: int, velocities: list, doc: dict | None, fractal_dimension: float, prefactor: float,
                   method: str, seed: int, max_steps: int | None, contact_fraction: float = CONTACT_FRACTION) -> None:
    """Refuse, before any run, a top speed the contact cannot take (the time-step rule), a speed whose run may
    need more than ``max_steps`` steps, and a (Df, kf) that tuned aggregation cannot reach on a small probe (up to
    :data:`FEASIBILITY_PROBE_SPHERES` spheres; larger failures are run failures)."""
    material, law = contact_from(doc, parents=False)  # load_params checked it
    for c in (material.pair_contact(), material.wall_contact()):
        choose_timestep(c, max(velocities))
    for v in velocities:
        ts = impact_timestep(material, v, contact_fraction=contact_fraction)
        check_steps(default_max_time(material, law, v, ts.contact_time), ts, max_steps)
    try:
        generate(min(n, FEASIBILITY_PROBE_SPHERES), fractal_dimension, prefactor, method, seed,
                 overlap=bond_overlap(material, law))
    except AggregationError as err:
        raise ParameterError("prefactor", prefactor, f"with fractal_dimension={fractal_dimension} a pair that "
                                                     f"{method} aggregation reaches ({err})") from err


__all__ = ["MAX_CLUSTERS", "MAX_IMPACT_SPEED", "RETRIES", "FEASIBILITY_PROBE_SPHERES", "SPEC_IMPACT_FIELDS",
           "ImpactRun", "CampaignSettings", "campaign_settings", "CampaignResult",
           "check_feasible", "load_params", "run_campaign", "run_again"]
