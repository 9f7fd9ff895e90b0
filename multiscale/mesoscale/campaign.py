"""Campaigns: random aggregates x impact speeds thrown at the wall, one fresh process per run, resumable; statistics
per speed (outcome probabilities, ejected-fragment size distribution, shattering degree, power-law exponent) and the
exponent against speed (the report's eqs. 22-23). DEM reduced units.

Runs go to local worker processes (a fresh process per run) or, given a scheduler address, to Dask workers, which
only simulate (the hand-off document travels with each task; start them with ``--nthreads 1``, one LAMMPS per
process) while this process writes records and run files. Each finished run is a record in ``<out>/store`` and is
written atomically to ``runs/s<seed>_v<speed>.json``; a restarted campaign skips every run whose file exists (and
refuses a folder whose runs were made with other settings), so killing it (even with SIGKILL) loses at most the runs
in flight and redoes none. A run that fails is retried once; if it fails again its error is written to
``runs/s<seed>_v<speed>.error.json`` (a restart tries it again). A local worker process writes
``runs/s<seed>_v<speed>.running`` (its pid) while it runs; a worker that dies (killed, out of memory, a crash)
breaks the process pool, which kills the other workers: the pool is rebuilt, every run whose marker was left
behind counts one attempt, and the runs that had not started are resubmitted as they were.
"""
from __future__ import annotations

import math
import os
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.stats import linregress
from tqdm import tqdm

from ..bridge.records import Store, atoms_hash
from ..errors import ParameterError, check_int, check_reals
from ..io import read_json, write_atomic, write_json


def _run_file(out: Path, seed: int, v: float) -> Path:
    return out / "runs" / f"s{seed}_v{v:.6g}.json"


def _simulate(spec: dict) -> dict:
    """Worker: build aggregate ``spec['seed']`` and throw it at ``spec['velocity']``; return the run's summary and
    the inputs of its record (nothing written)."""
    from ..contact import jkr_equilibrium
    from .aggregate import generate
    from .contact_model import contact_from
    from .impact import throw
    material, law = contact_from(spec.get("params_doc") or spec["params"])
    overlap = jkr_equilibrium(material.pair_contact()).overlap if law.normal.model == "jkr" else 0.0
    atoms = generate(spec["n"], spec["fractal_dimension"], spec["prefactor"], spec["method"], spec["seed"],
                     overlap=overlap)
    trajectory = Path(spec["file"]).with_suffix(".lammpstrj") if spec.get("trajectory") else None
    res = throw(atoms, material, law, spec["velocity"], direction=spec["direction"],
                wall_adhesion=spec["wall_adhesion"], trajectory=trajectory)
    summary = res.summary() | {"seed": spec["seed"], "spec": {k: v for k, v in spec.items() if k != "params_doc"}}
    inputs = _identity(spec) | {"aggregate_atoms_sha256": atoms_hash(atoms), "contact_law": law.words(),
                                "units": "dem_reduced"}
    return {"summary": summary, "inputs": inputs}


def _commit(spec: dict, done: dict) -> dict:
    """Write the run's record into the store and its summary to ``spec['file']`` (atomically); return the summary."""
    summary = done["summary"]
    record = Store(spec["store"]).write("mesoscale.impact", done["inputs"],
                                        {k: v for k, v in summary.items() if k != "spec"})
    summary["record"] = record["id"]
    write_json(spec["file"], summary)
    return summary


def _running_marker(spec: dict) -> Path:
    return Path(spec["file"]).with_suffix(".running")


def _task(spec: dict) -> dict:
    """Local worker process: simulate and commit (a finished run is on disk even if the parent is killed); the
    run's ``.running`` marker holds this process's pid until it ends, and stays behind if the process dies."""
    marker = _running_marker(spec)
    write_atomic(marker, str(os.getpid()))
    try:
        return _commit(spec, _simulate(spec))
    finally:
        marker.unlink(missing_ok=True)


def _identity(spec: dict) -> dict:
    """What makes a run the run it is: its spec without the file locations."""
    return {k: v for k, v in spec.items() if k not in ("file", "store", "params_doc")}


@dataclass
class CampaignResult:
    """Runs (summaries), statistics per speed, counts of runs done now / reused / failed / retried (attempts
    after a failure or a dead worker), written files."""
    out: Path
    runs: list
    stats: list
    ran: int
    reused: int
    failed: list
    retried: int = 0
    alpha_fit: dict | None = None
    files: dict = field(default_factory=dict)
    record: dict | None = None


def run_campaign(n: int, clusters: int, velocities, out: str | Path, *, params: str | None = None,
                 workers: int | None = None, dask_scheduler: str | None = None, fractal_dimension: float = 2.05,
                 prefactor: float = 1.3, method: str = "pca", wall_adhesion: bool = True, progress: bool = True,
                 seed_offset: int = 0, plots: bool = True, trajectories: bool = False,
                 direction=(0.0, 0.0, -1.0)) -> CampaignResult:
    """Throw ``clusters`` random aggregates of ``n`` spheres at each speed (reduced) along ``direction`` (towards the
    wall, z < 0; normalised); see the module docstring. A folder holding runs made with other settings is refused."""
    n = check_int("n", n, 1, 10_000_000)
    clusters = check_int("clusters", clusters, 1, 1_000_000)
    velocities = check_reals("velocities", velocities, 0.0, 1e4, lo_open=True)
    from ..bridge.handoff import load
    handoff_id = None
    if params is not None:
        handoff_id = load(params)["id"]  # verified before any run
        params = str(Path(params).resolve())
    out = Path(out)
    (out / "runs").mkdir(parents=True, exist_ok=True)
    store = Store(out / "store")
    direction = _direction(direction)
    _check_feasible(n, max(velocities), params, fractal_dimension, prefactor, method, seed_offset + 1)
    if trajectories and dask_scheduler:
        raise ParameterError("trajectories", True, "off with a Dask scheduler (its workers may not share this "
                                                  "machine's file system)")
    specs, runs, reused = [], [], 0
    for seed in range(seed_offset + 1, seed_offset + clusters + 1):
        for v in velocities:
            f = _run_file(out, seed, v)
            spec = dict(n=n, seed=seed, velocity=v, direction=direction, params=params, handoff_id=handoff_id,
                        fractal_dimension=fractal_dimension, prefactor=prefactor, method=method,
                        wall_adhesion=wall_adhesion, file=str(f), store=str(store.path),
                        trajectory=bool(trajectories))
            if f.is_file():
                old = read_json(f)
                if _identity(old.get("spec", {})) != _identity(spec):
                    changed = sorted(k for k in _identity(spec) if old.get("spec", {}).get(k) != spec[k])
                    raise ParameterError("out", str(out), f"a folder whose finished runs were made with the same "
                                         f"settings ({f.name} differs in {', '.join(changed)}); use another --out")
                runs.append(old)
                reused += 1
                continue
            specs.append(spec)
    for stale in (out / "runs").glob("*.running"):  # left by workers of a campaign that was killed
        stale.unlink(missing_ok=True)
    failed, ran = [], 0
    bar = tqdm(total=len(specs), desc="campaign", unit="run", disable=not progress or not specs)
    if dask_scheduler:
        try:
            from dask.distributed import Client, as_completed as dask_completed
        except ImportError as err:
            raise ParameterError("--dask-scheduler", dask_scheduler, "usable only with dask.distributed installed "
                                 "(pip install 'dask[distributed]')") from err
        # Dask workers may sit on other machines: they only simulate; this process writes records and run files.
        # pure=False: a retried spec must run again, not come back as the cached failed future.
        # The hand-off document travels with the task: a remote worker cannot read this machine's file.
        client = Client(dask_scheduler)
        doc = None if params is None else load(params)

        def submit(spec):
            return client.submit(_simulate, spec | {"params_doc": doc}, pure=False)
        completed, close, finish = dask_completed, client.close, _commit
    else:
        n_workers = workers or min(os.cpu_count() or 1, max(1, len(specs)))
        pools = [ProcessPoolExecutor(max_workers=n_workers, max_tasks_per_child=1)]

        def submit(spec):
            return pools[-1].submit(_task, spec)

        def close():
            pools[-1].shutdown()
        completed, finish = as_completed, (lambda spec, summary: summary)
    retried = 0

    def attempt_failed(spec: dict, tries: int, error: str) -> None:
        nonlocal retried
        if tries == 0:
            pending[submit(spec)] = (spec, 1)
            retried += 1
        else:
            failed.append(dict(seed=spec["seed"], velocity=spec["velocity"], attempts=2, error=error))
            write_json(Path(spec["file"]).with_suffix(".error.json"), failed[-1])
            bar.update()
    try:
        pending = {submit(s): (s, 0) for s in specs}
        while pending:
            fut = next(iter(completed(list(pending))))
            spec, tries = pending.pop(fut)
            try:
                runs.append(finish(spec, fut.result()))
                ran += 1
                bar.update()
            except BrokenProcessPool as err:  # a worker died; the pool killed the others and failed every future
                lost = [(spec, tries)]
                for other, (s, t) in pending.items():
                    if other.done() and not other.cancelled() and other.exception() is None:
                        runs.append(finish(s, other.result()))  # finished before the pool broke: keep it
                        ran += 1
                        bar.update()
                    else:
                        lost.append((s, t))
                pending.clear()
                pools[-1].shutdown(wait=False, cancel_futures=True)
                pools.append(ProcessPoolExecutor(max_workers=n_workers, max_tasks_per_child=1))
                for s, t in lost:
                    marker = _running_marker(s)
                    if marker.is_file():  # it was in a worker process when the pool broke: one attempt
                        marker.unlink()
                        attempt_failed(s, t, f"its worker process died ({err})")
                    else:
                        pending[submit(s)] = (s, t)
            except Exception as err:  # noqa: BLE001 - any failure of one run is recorded, not fatal to the others
                attempt_failed(spec, tries, f"{type(err).__name__}: {err}")
    finally:
        close()
        bar.close()
    runs.sort(key=lambda r: (r["velocity"], r["seed"]))
    result = CampaignResult(out, runs, statistics(runs), ran, reused, failed, retried)
    result.alpha_fit = fit_alpha(result.stats)
    if not failed:
        result.record = store.write("mesoscale.campaign",
                                    dict(n=n, clusters=clusters, velocities=velocities, handoff_id=handoff_id,
                                         direction=direction,
                                         fractal_dimension=fractal_dimension, prefactor=prefactor, method=method,
                                         wall_adhesion=wall_adhesion, units="dem_reduced"),
                                    {"stats": result.stats, "alpha_fit": result.alpha_fit},
                                    [r["record"] for r in runs if "record" in r])
    result.files = write_report(result, plots)
    return result


def _check_feasible(n: int, v_max: float, params, fractal_dimension: float, prefactor: float, method: str,
                    seed: int) -> None:
    """Refuse, before any run, a top speed the contact cannot take (the time-step rule) and a (Df, kf) that
    tuned aggregation cannot reach on a small probe (up to 64 spheres; larger failures are run failures)."""
    from ..contact import jkr_equilibrium
    from .aggregate import AggregationError, generate
    from .contact_model import contact_from
    from .timestep import choose_timestep
    material, law = contact_from(params)
    for c in (material.pair_contact(), material.wall_contact()):
        choose_timestep(c, v_max)
    overlap = jkr_equilibrium(material.pair_contact()).overlap if law.normal.model == "jkr" else 0.0
    try:
        generate(min(n, 64), fractal_dimension, prefactor, method, seed, overlap=overlap)
    except AggregationError as err:
        raise ParameterError("prefactor", prefactor, f"with fractal_dimension={fractal_dimension} a pair that "
                                                     f"{method} aggregation reaches ({err})") from err


def _direction(direction) -> list:
    """A unit 3-vector towards the wall (z < 0) as a list, rounded to 12 digits so that it keys runs stably."""
    u = np.asarray(direction, dtype=float)
    if u.shape != (3,) or not np.all(np.isfinite(u)) or u[2] >= 0:
        raise ParameterError("direction", direction, "a finite 3-vector pointing towards the wall (z < 0)")
    return [round(float(c), 12) + 0.0 for c in u / np.linalg.norm(u)]


def statistics(runs: list) -> list:
    """Per speed: outcome probabilities, mean shattering degree, mean/std fraction of ejected fragments of each size
    (the report's Figure 8), and the power-law exponent of the pooled ejected sizes with its 95 % interval."""
    from .powerlaw import fit_power_law
    rows = []
    for v in sorted({r["velocity"] for r in runs}):
        group = [r for r in runs if r["velocity"] == v]
        k = len(group)
        outcomes = {o: sum(r["outcome"] == o for r in group) / k for o in ("stick", "bounce", "break-up")}
        shattering = [(r["n_spheres"] - r["largest_fragment"]) / r["n_spheres"] for r in group]
        top = max([max(r["ejected_sizes"], default=0) for r in group] + [1])
        table = np.zeros((k, top))
        for i, r in enumerate(group):
            if r["ejected_sizes"]:
                c = np.bincount(r["ejected_sizes"], minlength=top + 1)[1:]
                table[i] = c / c.sum()
        pooled = [s for r in group for s in r["ejected_sizes"]]
        row = dict(velocity=v, runs=k, outcome_probability=outcomes, shattering_mean=float(np.mean(shattering)),
                   shattering_std=float(np.std(shattering, ddof=1)) if k > 1 else None,
                   ejected_fragments=len(pooled), sizes=list(range(1, top + 1)),
                   fraction_mean=table.mean(axis=0).tolist(),
                   fraction_std=(table.std(axis=0, ddof=1) if k > 1 else np.zeros(top)).tolist(), alpha=None)
        try:
            fit = fit_power_law(pooled)
            row["alpha"] = dict(value=fit.alpha, stderr=fit.stderr, ci95=list(fit.ci95), x_min=fit.x_min,
                                x_max=fit.x_max, n=fit.n, ks=fit.ks)
        except ParameterError as err:
            row["alpha_note"] = str(err)
        rows.append(row)
    return rows


def fit_alpha(stats: list) -> dict | None:
    """alpha ~ v^b by a least-squares line through ln alpha against ln v (the report's eq. 23 found b ~ 0.3)."""
    pts = [(r["velocity"], r["alpha"]["value"]) for r in stats if r.get("alpha") and r["alpha"]["value"] > 0]
    if len(pts) < 3:
        return None
    v, a = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
    fit = linregress(v, a)
    return dict(exponent=float(fit.slope), stderr=float(fit.stderr), prefactor=float(math.exp(fit.intercept)),
                points=len(pts), report_exponent=0.3)


def _plots(result: CampaignResult) -> dict:
    """size_distribution.png (log-log, report Figure 8) and alpha.png in the campaign folder."""
    from ..plots import plt
    out, files = result.out, {}
    fig, ax = plt.subplots(figsize=(5.5, 4.0), constrained_layout=True)
    for r in result.stats:
        s, m, e = np.array(r["sizes"]), np.array(r["fraction_mean"]), np.array(r["fraction_std"])
        keep = m > 0
        if keep.any():
            ax.errorbar(s[keep], m[keep], yerr=e[keep], fmt="o-", ms=3, capsize=2, label=f"v = {r['velocity']:g}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("ejected cluster size N")
    ax.set_ylabel("fraction of ejected clusters")
    ax.legend(fontsize=8)
    fig.savefig(out / "size_distribution.png", dpi=120)
    plt.close(fig)
    files["size_distribution"] = str(out / "size_distribution.png")
    with_alpha = [r for r in result.stats if r.get("alpha")]
    if with_alpha:
        fig, ax = plt.subplots(figsize=(5.0, 3.6), constrained_layout=True)
        ax.errorbar([r["velocity"] for r in with_alpha], [r["alpha"]["value"] for r in with_alpha],
                    yerr=[1.96 * r["alpha"]["stderr"] for r in with_alpha], fmt="o", capsize=3)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("impact speed [d/sqrt(d/g)]")
        ax.set_ylabel(r"power-law exponent $\alpha$")
        fig.savefig(out / "alpha.png", dpi=120)
        plt.close(fig)
        files["alpha"] = str(out / "alpha.png")
    return files


def write_report(result: CampaignResult, plots: bool = True) -> dict:
    """statistics.json, report.md and, if ``plots``, size_distribution.png (log-log) and alpha.png."""
    out = result.out
    files = {"statistics": str(write_json(out / "statistics.json", {"stats": result.stats,
                                                                    "alpha_fit": result.alpha_fit,
                                                                    "failed": result.failed}))}
    if plots:
        files.update(_plots(result))
    rec = f"campaign record `{result.record['id']}` in `{out / 'store'}`" if result.record else "no campaign record"
    lines = ["# Campaign report", "", f"{len(result.runs)} runs ({result.ran} run now, {result.reused} reused), "
             f"{len(result.failed)} failed, {result.retried} retried; {rec} (each run's record id is in its "
             "runs/*.json).", "",
             "| v | runs | P(stick) | P(bounce) | P(break-up) | shattering | "
             "ejected | alpha (95 % CI) |", "|---|---|---|---|---|---|---|---|"]
    for r in result.stats:
        p = r["outcome_probability"]
        a = r.get("alpha")
        alpha = f"{a['value']:.3f} ({a['ci95'][0]:.3f}-{a['ci95'][1]:.3f})" if a else "-"
        lines.append(f"| {r['velocity']:g} | {r['runs']} | {p['stick']:.2f} | {p['bounce']:.2f} | "
                     f"{p['break-up']:.2f} | {r['shattering_mean']:.3f} | {r['ejected_fragments']} | {alpha} |")
    if result.alpha_fit:
        f = result.alpha_fit
        lines += ["", f"alpha ~ v^b: b = {f['exponent']:.3f} +- {f['stderr']:.3f} over {f['points']} speeds "
                  f"(the report's eq. 23: b ~ 0.3)."]
    if "size_distribution" in files:
        lines += ["", "![size distribution](size_distribution.png)", ""]
    if "alpha" in files:
        lines += ["![alpha](alpha.png)", ""]
    write_atomic(out / "report.md", "\n".join(lines) + "\n")
    files["report"] = str(out / "report.md")
    return files


__all__ = ["run_campaign", "statistics", "fit_alpha", "write_report", "CampaignResult"]
