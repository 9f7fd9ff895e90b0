"""The report's Figure 8 estimator on the committed cluster-wall runs, beside the Clauset fit (issue 26).

    python workflows/figure8_estimator.py [--data data/cluster_wall] [--resamples 2000]

Reads the run files of ``campaign/`` (v = 0.1, 1, 100) and ``between/`` (3, 10, 30) under ``--data`` (nothing is
simulated: seconds) and writes ``report_estimator.md`` and ``report_estimator.json`` there. Per speed: alpha_report
(:func:`multiscale.statistics.report_estimator`: minus the log-log slope of the mean over runs of each run's
fraction of ejected fragments of size N, runs that ejected nothing left out) over the windows of sizes 1-3, 1-5,
1-10 and 2-10, and the Clauset fit of all ejected sizes pooled; every interval resamples runs (the clusters), the
Clauset one also as it was (fragments resampled) for comparison. Then b of alpha ~ v^b through the report's two
speeds (1 and 100: b = ln(alpha_100 / alpha_1) / ln 100, its interval from the same resamples of runs at both
speeds) and over every speed with alpha (weighted least squares, :func:`multiscale.mesoscale.ensemble.fit_alpha`).
Speeds in DEM reduced units (d/sqrt(d/g)); alpha and b dimensionless.
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from multiscale.io import write_atomic, write_json
from multiscale.mesoscale.campaign_verify import run_files
from multiscale.mesoscale.ensemble import ALPHA_BOOTSTRAP_SEED, fit_alpha
from multiscale.statistics import fit_power_law_clauset, report_estimator
from multiscale.statistics.figure8 import mean_fractions, slope_alpha

WINDOWS = ((1, 3), (1, 5), (1, 10), (2, 10))
#: The report's values: alpha at v = 1 and the exponent b of alpha ~ v^b (its eqs. 22-23).
REPORT_ALPHA, REPORT_B = 2.5, 0.3


def _speeds(data: Path) -> dict[float, list[list[int]]]:
    """Speed -> each run's ejected sizes, from the committed campaign folders."""
    out: dict[float, list] = {}
    for name in ("campaign", "between"):
        for r in run_files(data / name):
            out.setdefault(r["velocity"], []).append(r["ejected_sizes"])
    return dict(sorted(out.items()))


def _resampled_alphas(sets: list, window: tuple, picks: list) -> np.ndarray:
    """alpha_report of each resample of the runs (``picks``: index arrays), NaN where it has none."""
    top = window[1]
    vals = [slope_alpha(mean_fractions([np.asarray(sets[i], dtype=np.int64) for i in p], top)[0], *window)
            for p in picks]
    return np.array([np.nan if a is None else a for a in vals])


def _two_point_b(by_speed: dict, window: tuple, n: int, rng) -> dict:
    """b through v = 1 and 100 for ``window``, with the 95 % interval of its resamples (runs at both speeds)."""
    lo, hi = by_speed[1.0], by_speed[100.0]
    a_lo, a_hi = (slope_alpha(mean_fractions([np.asarray(s, dtype=np.int64) for s in sets], window[1])[0], *window)
                  for sets in (lo, hi))
    if a_lo is None or a_hi is None or a_lo <= 0 or a_hi <= 0:
        return {"sizes": list(window), "value": None, "ci": None}
    boot_lo = _resampled_alphas(lo, window, [rng.integers(0, len(lo), len(lo)) for _ in range(n)])
    boot_hi = _resampled_alphas(hi, window, [rng.integers(0, len(hi), len(hi)) for _ in range(n)])
    ok = (boot_lo > 0) & (boot_hi > 0)
    b = np.log(boot_hi[ok] / boot_lo[ok]) / math.log(100.0)
    return {"sizes": list(window), "value": math.log(a_hi / a_lo) / math.log(100.0),
            "ci": [float(np.percentile(b, 2.5)), float(np.percentile(b, 97.5))] if b.size >= 2 else None}


def analyse(data: Path, n: int) -> dict:
    """Every number of the report (module docstring)."""
    by_speed = _speeds(data)
    rows = []
    for v, sets in by_speed.items():
        pooled = [s for run in sets for s in run]
        by_runs = fit_power_law_clauset(pooled, rng=ALPHA_BOOTSTRAP_SEED, groups=sets).to_dict()
        by_fragments = fit_power_law_clauset(pooled, rng=ALPHA_BOOTSTRAP_SEED).to_dict()
        rows.append({"velocity": v, "runs": len(sets), "ejected_fragments": len(pooled),
                     "report_estimator": report_estimator(sets, WINDOWS, n, rng=ALPHA_BOOTSTRAP_SEED),
                     "alpha": by_runs, "alpha_ci_fragments_resampled": by_fragments["ci"]})
    rng = np.random.default_rng(ALPHA_BOOTSTRAP_SEED)
    b_report = [_two_point_b(by_speed, w, n, rng) for w in WINDOWS]
    b_all = {}
    for k, w in enumerate(WINDOWS):
        pts = [{"velocity": r["velocity"], "alpha": r["report_estimator"][k]} for r in rows]
        b_all[f"{w[0]}-{w[1]}"] = fit_alpha(pts)
    b_all["clauset"] = fit_alpha(rows)
    return {"units": "dem_reduced (speeds d/sqrt(d/g)); alpha, b dimensionless", "resamples": n,
            "windows": [list(w) for w in WINDOWS], "speeds": rows, "b_report_speeds": b_report, "b_all_speeds": b_all,
            "report": {"alpha_v1": REPORT_ALPHA, "b": REPORT_B}}


def _cell(q: dict | None) -> str:
    if not q or q.get("value") is None:
        return "-"
    ci = q.get("ci")
    return f"{q['value']:.2f} [{ci[0]:.2f}, {ci[1]:.2f}]" if ci else f"{q['value']:.2f}"


def _fit_cell(f: dict | None) -> str:
    if not f or not f.get("power_law") or not f["power_law"].get("parameters"):
        return "-" if not f else f"{f['exponent']:.2f} (unweighted, {f['points']} speeds)"
    p = f["power_law"]
    return (f"{p['parameters']['b']:.3f} +- {p['stderr']['b'] or 0:.3f}, chi^2 {p['chi2']:.1f} / "
            f"{p['dof']} dof ({p['points']} speeds)")


def write(doc: dict, data: Path) -> None:
    """``report_estimator.json`` and ``report_estimator.md`` under ``data``."""
    write_json(data / "report_estimator.json", doc)
    heads = " | ".join(f"N = {lo}-{hi}" for lo, hi in WINDOWS)
    lines = ["# The report's Figure 8 estimator on the committed runs", "",
             "Made by `python workflows/figure8_estimator.py` from the run files of `campaign/` and `between/` (4,096 "
             f"spheres, the report regime); {doc['resamples']} resamples of the runs; 95 % intervals, runs (clusters) "
             "resampled unless said. alpha_report: minus the log-log slope of the mean over runs of each run's "
             "fraction of ejected fragments of size N (runs that ejected nothing left out) over the sizes of the "
             "window that occur; Clauset: all ejected sizes pooled, range chosen by KS.", "",
             f"| v (d/tau) | runs | runs with ejecta (1-5) | {heads} | Clauset alpha | Clauset CI, fragments "
             "resampled |", "|---|---|---|" + "---|" * len(WINDOWS) + "---|---|"]
    for r in doc["speeds"]:
        est = r["report_estimator"]
        frag = r["alpha_ci_fragments_resampled"]
        lines.append(f"| {r['velocity']:g} | {r['runs']} | {est[1]['runs_used']} | "
                     + " | ".join(_cell(w) for w in est) + f" | {_cell(r['alpha'])} | "
                     + (f"[{frag[0]:.2f}, {frag[1]:.2f}]" if frag else "-") + " |")
    lines += ["", f"b of alpha ~ v^b (the report: {REPORT_B}; its alpha at v = 1: {REPORT_ALPHA}):", "",
              "| estimator | through v = 1 and 100 | over every speed with alpha (weighted power law) |",
              "|---|---|---|"]
    for k, (lo, hi) in enumerate(WINDOWS):
        lines.append(f"| alpha_report N = {lo}-{hi} | {_cell(doc['b_report_speeds'][k])} | "
                     f"{_fit_cell(doc['b_all_speeds'][f'{lo}-{hi}'])} |")
    lines.append(f"| Clauset | - | {_fit_cell(doc['b_all_speeds']['clauset'])} |")
    write_atomic(data / "report_estimator.md", "\n".join(lines) + "\n")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=Path, default=Path("data/cluster_wall"))
    ap.add_argument("--resamples", type=int, default=2000)
    args = ap.parse_args(argv)
    doc = analyse(args.data, args.resamples)
    write(doc, args.data)
    print((args.data / "report_estimator.md").read_text())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
