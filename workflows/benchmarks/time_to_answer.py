"""Time to answer of the report's cluster-wall study, side by side: the reference integration (t_c/50 at the impact
speed, every sphere kept) against the levers, on the same aggregates, in one run of this script.

Each setting is a campaign (``multiscale.mesoscale.campaign.run_campaign``, report regime, no wall adhesion, the
report's Df 2.05) into ``OUT/<setting>``, one after the other on the same worker count, so the machine is the same
for all. Per setting it prints the mean wall seconds of a run at each speed (measured inside the worker), the full
study's estimate (100 clusters x the speeds on ``--workers`` cores: sum over speeds of 100 x mean run seconds /
workers) and, per speed, the ejected-size distribution against the reference: two-sample KS distance with its
p-value and 95 % critical value, the largest change of an outcome probability, the change of the mean shattering
degree. The ensemble noise is the KS distance between the reference's odd and even seeds. Writes
``OUT/time_to_answer.json`` and ``OUT/time_to_answer.md``. A folder reused keeps its finished runs (campaigns
resume), so the estimate is from the run seconds, not from this script's wall time.

    python workflows/benchmarks/time_to_answer.py [--n 4096] [--clusters 2] [--velocities 0.1,1,100]
        [--settings reference,tc20] [--workers 2] [--out DIR]
"""
from __future__ import annotations

import argparse
import json
import math
import os
import platform
import time
from pathlib import Path

import numpy as np
from scipy.stats import ks_2samp

from multiscale.mesoscale.campaign import run_campaign
from multiscale.mesoscale.ensemble import OUTCOMES

#: The settings, as keyword arguments of run_campaign (its integration levers).
SETTINGS = {"reference": {},
            "tc20": {"contact_fraction": 1 / 20},
            "tc15": {"contact_fraction": 1 / 15},
            "tc10": {"contact_fraction": 1 / 10},
            "tc20_follow": {"contact_fraction": 1 / 20, "follow_contacts": True},
            "tc20_drop": {"contact_fraction": 1 / 20, "drop_departed": True}}
#: The full study the estimate is for: the report's 100 clusters per speed.
FULL_CLUSTERS = 100
KS_CRITICAL_95 = 1.358  #: c(0.05) of the asymptotic two-sample KS distribution (Smirnov 1948)


def _ks(a: list, b: list) -> dict:
    if not a or not b:
        return dict(ks=None, p=None, critical=None, n=[len(a), len(b)])
    res = ks_2samp(a, b)
    return dict(ks=float(res.statistic), p=float(res.pvalue), n=[len(a), len(b)],
                critical=KS_CRITICAL_95 * math.sqrt((len(a) + len(b)) / (len(a) * len(b))))


def _pooled(runs: list) -> list:
    return [s for r in runs for s in r["ejected_sizes"]]


def _summary(runs: list) -> dict:
    k = len(runs)
    return dict(runs=k, mean_seconds=float(np.mean([r["wall_seconds"] for r in runs])),
                mean_steps=float(np.mean([r["steps"] for r in runs])),
                ejected=len(_pooled(runs)), probability={o: sum(r["outcome"] == o for r in runs) / k for o in OUTCOMES},
                shattering=float(np.mean([(r["n_spheres"] - r["largest_fragment"]) / r["n_spheres"] for r in runs])))


def compare(results: dict, velocities: list) -> dict:
    """Per setting and speed: cost and the statistics against the reference (module docstring)."""
    ref = results["reference"]
    table = {}
    for name, runs in results.items():
        rows = []
        for v in velocities:
            mine, base = [r for r in runs if r["velocity"] == v], [r for r in ref if r["velocity"] == v]
            row = dict(velocity=v) | _summary(mine)
            b = _summary(base)
            row["vs_reference"] = _ks(_pooled(mine), _pooled(base)) | dict(
                d_probability=max(abs(row["probability"][o] - b["probability"][o]) for o in OUTCOMES),
                d_shattering=abs(row["shattering"] - b["shattering"]))
            if name == "reference":
                row["noise"] = _ks(_pooled([r for r in base if r["seed"] % 2]),
                                   _pooled([r for r in base if not r["seed"] % 2]))
            rows.append(row)
        table[name] = rows
    return table


def estimate_hours(rows: list, workers: int) -> float:
    """The full study's wall hours: FULL_CLUSTERS x sum over speeds of the mean run seconds, on ``workers`` cores."""
    return FULL_CLUSTERS * sum(r["mean_seconds"] for r in rows) / workers / 3600.0


def _markdown(table: dict, meta: dict) -> str:
    lines = [f"# Time to answer of the cluster-wall study (N = {meta['n']}, {meta['clusters']} clusters per speed)",
             "", f"{meta['machine']}; {meta['workers']} workers; script wall time {meta['wall_seconds']:.0f} s. "
             f"Estimate: {FULL_CLUSTERS} clusters x the speeds on {meta['workers']} cores from the mean run seconds. "
             "KS: ejected sizes pooled over the clusters against the reference (p, 95 % critical value); noise: "
             "the reference's odd against even seeds. dP: largest change of an outcome probability; dS: change of "
             "the mean shattering degree.", "",
             "| setting | levers | v | mean s / run | mean steps | ejected | KS (p) | crit | dP | dS "
             "| noise KS (crit) | full study h |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, rows in table.items():
        hours = estimate_hours(rows, meta["workers"])
        for row in rows:
            c, noise = row["vs_reference"], row.get("noise")
            ks = "-" if c["ks"] is None else f"{c['ks']:.3f} ({c['p']:.2f})"
            crit = "-" if c["critical"] is None else f"{c['critical']:.3f}"
            nz = "-" if not noise or noise["ks"] is None else f"{noise['ks']:.3f} ({noise['critical']:.3f})"
            levers = ", ".join(f"{k} {v:.4g}" if isinstance(v, float) else k for k, v in SETTINGS[name].items()
                               if v is not False) or "none"
            lines.append(f"| {name} | {levers} | {row['velocity']:g} | {row['mean_seconds']:.1f} | "
                         f"{row['mean_steps']:.3g} | {row['ejected']} | {ks} | {crit} | {c['d_probability']:.2f} | "
                         f"{c['d_shattering']:.3f} | {nz} | {hours:.2f} |")
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=4096)
    ap.add_argument("--clusters", type=int, default=2)
    ap.add_argument("--velocities", default="0.1,1,100")
    ap.add_argument("--settings", default="reference,tc20")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="time_to_answer")
    args = ap.parse_args()
    speeds = [float(v) for v in args.velocities.split(",")]
    names = args.settings.split(",")
    if "reference" not in names or any(n not in SETTINGS for n in names):
        raise SystemExit(f"--settings: 'reference' and any of {', '.join(SETTINGS)}")
    out = Path(args.out)
    t0, results = time.perf_counter(), {}
    for name in names:
        res = run_campaign(args.n, args.clusters, speeds, out / name, workers=args.workers, wall_adhesion=False,
                           progress=False, plots=False, **SETTINGS[name])
        assert not res.failed, res.failed
        results[name] = res.runs
        print(f"{name}: {len(res.runs)} runs ({res.ran} now)", flush=True)
    meta = dict(n=args.n, clusters=args.clusters, workers=args.workers, wall_seconds=time.perf_counter() - t0,
                machine=f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}")
    table = compare(results, speeds)
    (out / "time_to_answer.json").write_text(json.dumps(dict(units="dem_reduced; wall seconds s", meta=meta,
                                                             settings={n: SETTINGS[n] for n in names},
                                                             table=table), indent=1))
    text = _markdown(table, meta)
    (out / "time_to_answer.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
