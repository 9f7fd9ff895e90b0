"""The speed-accuracy study: what each shortcut costs in error, measured against the most accurate setting of the
same study (``multiscale tradeoff``; ``workflows/tradeoff.py`` writes the committed table in ``data/tradeoff/``).
What is varied and how errors are measured: ``docs/tradeoff.md``."""
from __future__ import annotations

import time
from dataclasses import asdict
from pathlib import Path

from ..errors import MultiscaleError, check_int
from ..io import write_json
from ..runner import MAX_WORKERS
from ..study import Job, Study
from .analysis import KS_CRITICAL_95, analyze
from .plan import DEFAULT_DT_FRACTION, QUICK, StudyPlan, meso_spec, specs, validate_plan
from .report import machine_info, write_tables
from .workers import task


def _run_all(study: Study, run_specs: list, workers: int | None, progress: bool, desc: str, done: list) -> None:
    """Run ``run_specs`` in fresh worker processes and append their rows to ``done`` in the order of the specs;
    rows of finished runs are kept when another fails, which then raises :class:`MultiscaleError`."""
    run = study.execute([Job(i, task, (spec,)) for i, spec in enumerate(run_specs)], workers=workers,
                        progress=progress, desc=desc)
    done.extend(row for _, rows in sorted(run.done, key=lambda jv: jv[0].key) for row in rows)
    if run.failed:
        raise MultiscaleError(f"{len(run.failed)} of {len(run_specs)} runs failed; the first: "
                              f"{run.failed[0]['error']}")


def run_tradeoff(out: str | Path, plan: StudyPlan | None = None, *, workers: int | None = None,
                 progress: bool = True, plots: bool = True, command: str = "multiscale tradeoff") -> dict:
    """Run the speed-accuracy study of ``plan`` and write its files into ``out``.

    The default plan is the full one, ~10-15 min on 2 cores; the files are ``tradeoff.json``, ``tradeoff.md`` and
    ``tradeoff.png``. Two phases, each run in fresh worker processes: every spec of
    :func:`~multiscale.tradeoff.plan.specs`, then fixed-length runs (``plan.fixed_factor`` times each baseline run's
    adaptive stop time, same aggregates).

    Parameters
    ----------
    out : path
        Output folder (created if needed).
    plan : StudyPlan, optional
        What to run (atomistic values in LJ units, mesoscale ones in DEM reduced units); default ``StudyPlan()``.
    workers : int, optional
        Worker processes (default: :func:`~multiscale.runner.default_workers` of each phase's runs).
    progress : bool, optional
        Show progress bars.
    plots : bool, optional
        Also write ``tradeoff.png``.
    command : str, optional
        The command line recorded in the result and named in ``tradeoff.md``.

    Returns
    -------
    dict
        ``command``, ``plan`` (as a dict), ``machine`` (:func:`machine_info`), ``wall_seconds`` (s), ``units``,
        ``tables`` (:func:`analyze`), ``rows`` (the raw runs) and ``files`` (``{name: path}``: json, table, plot).

    Raises
    ------
    multiscale.errors.ParameterError
        A plan that :func:`~multiscale.tradeoff.plan.validate_plan` refuses, before any run.
    multiscale.errors.MultiscaleError
        A run failed (its error text, LAMMPS's included, is in the message) or the study hit an OSError or
        RuntimeError; the rows of the finished runs are written to ``tradeoff_partial.json`` in ``out`` first. A
        mesoscale run refused up front (ParameterError) is not a failure but a row with ``refused``.
    """
    plan = validate_plan(plan or StudyPlan())
    if workers is not None:
        check_int("workers", workers, 1, MAX_WORKERS)
    with Study(out, command) as study:
        return _study(study, plan, workers, progress, plots, command)


def _study(study: Study, plan: StudyPlan, workers, progress, plots, command) -> dict:
    """The study inside its held folder (arguments as :func:`run_tradeoff`)."""
    out, t0 = study.out, time.perf_counter()
    rows = []
    try:
        _run_all(study, specs(plan), workers, progress, "trade-off", rows)
        # phase 2: fixed runs three times as long as each default run's adaptive stop, same aggregates
        base = [r for r in rows if r["knob"] == "baseline" and r["seed"] <= plan.clusters and "refused" not in r]
        fixed = [meso_spec(plan, "fixed_stop", f"fixed {plan.fixed_factor:g}x", r["seed"], r["velocity"],
                            adaptive=False, max_time=plan.fixed_factor * r["stop_time"]) for r in base]
        _run_all(study, fixed, workers, progress, "fixed runs", rows)
    except (MultiscaleError, RuntimeError, OSError) as err:
        partial = write_json(out / "tradeoff_partial.json", {"plan": asdict(plan), "rows": rows,
                                                              "units": {"atomistic": "lj", "mesoscale": "dem_reduced"}})
        raise MultiscaleError(f"trade-off study failed after {len(rows)} runs: {err}; the finished runs are in "
                              f"{partial}") from err
    result = dict(command=command, plan=asdict(plan), machine=machine_info(), wall_seconds=time.perf_counter() - t0,
                  units={"atomistic": "LJ reduced (sigma, tau, epsilon)", "mesoscale": "DEM reduced (d, sqrt(d/g))"},
                  tables=analyze(rows, plan), rows=rows)
    result["files"] = {"json": str(out / "tradeoff.json")} | write_tables(result, out, plots)
    write_json(out / "tradeoff.json", {k: v for k, v in result.items() if k != "files"})
    return result


__all__ = ["StudyPlan", "QUICK", "DEFAULT_DT_FRACTION", "KS_CRITICAL_95", "run_tradeoff", "analyze",
           "write_tables", "machine_info"]
