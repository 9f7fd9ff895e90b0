"""Thermal against held states at the report's radius (issue 25): e(v) at R = 11.4 sigma, error bars over seeds.

    python workflows/registry_study.py [--work results/registry] [--out data/reference] [--seeds 5]
                                       [--velocities 0.03,0.1,0.2,0.3,0.4,0.5,0.7,1.0,1.5] [--registries thermal]

Each registry's sweep (``run_sweep``, resumable: a rerun reuses its store) at R = 11.4, the report's thermostat
(T = 0.02, 10,000 steps of 0.005 tau); "held" may instead be read from the committed ``r11.4_restitution.csv``
(made by ``workflows/reference_sizes.py`` on the held protocol, whose commands are unchanged) when it is not in
``--registries``. Writes ``registry.md`` and ``registry.csv`` into ``--out``: normal e_cm mean +- std over seeds,
the offset and tilt at the start of NVE, the non-fcc rise, and each registry's onsets (``yield_onsets``) against
the report's Figure 4 (onset ~0.4 sigma/tau). LJ units.
"""
from __future__ import annotations

import argparse
import csv
import platform
import time
from datetime import datetime, timezone
from pathlib import Path

from multiscale.atomistic.sweep import run_sweep, yield_onsets
from multiscale.cli.options import floats

RADIUS = 11.4
HELD_TABLE = "r11.4_restitution.csv"


def _float_rows(path: Path) -> list[dict]:
    rows = []
    for r in csv.DictReader(path.read_text().splitlines()):
        rows.append({k: (float(v) if k not in ("outcomes", "bimodal", "units") and v not in ("", "None") else v)
                     for k, v in r.items()})
    return rows


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--work", default="results/registry")
    p.add_argument("--out", default="data/reference")
    p.add_argument("--seeds", type=int, default=5)
    p.add_argument("--velocities", type=floats, default=[0.03, 0.1, 0.2, 0.3, 0.4, 0.5, 0.7, 1.0, 1.5])
    p.add_argument("--registries", default="thermal")
    p.add_argument("--workers", type=int, default=None)
    p.add_argument("--held-table", default=f"data/reference/{HELD_TABLE}",
                   help="the committed held R = 11.4 table, read when held is not run")
    args = p.parse_args(argv)
    t0, out = time.perf_counter(), Path(args.out)
    tables, sources, seconds = {}, {}, {}
    for reg in args.registries.split(","):
        t = time.perf_counter()
        res = run_sweep(RADIUS, args.velocities, args.seeds, Path(args.work) / reg, workers=args.workers,
                        registry=reg)
        tables[reg], sources[reg] = res.table, f"run_sweep into {args.work}/{reg}"
        seconds[reg] = time.perf_counter() - t
    if "held" not in tables:
        wanted = set(args.velocities)
        tables["held"] = [r for r in _float_rows(Path(args.held_table)) if r["velocity"] in wanted]
        sources["held"], seconds["held"] = f"committed {HELD_TABLE}", 0.0
    out.mkdir(parents=True, exist_ok=True)
    keys = ("velocity", "n_runs", "restitution_cm_mean", "restitution_cm_std", "restitution_mean", "offset_max",
            "tilt_max", "non_fcc_rise_mean")
    with (out / "registry.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["registry", *keys, "units"])
        for reg, table in tables.items():
            for r in table:
                w.writerow([reg, *(r.get(k) for k in keys), "lj"])
    (out / "registry.md").write_text(_report(tables, sources, seconds, args, time.perf_counter() - t0))
    return 0


def _cell(r, key, fmt=".3f"):
    v = r.get(key)
    return "-" if v in (None, "", "None") else format(float(v), fmt)


def _report(tables, sources, seconds, args, total) -> str:
    lines = ["# Thermal against held states at R = 11.4 sigma (issue 25)\n",
             f"Produced by `python workflows/registry_study.py` on {datetime.now(timezone.utc):%Y-%m-%d %H:%M} UTC "
             f"({platform.machine()}, Python {platform.python_version()}), {total:.0f} s. LJ units. T = 0.02, 10,000 "
             "Nose-Hoover steps of 0.005 tau, 13,398 atoms. thermal: each particle keeps the thermal translation and "
             "rotation of the thermostat (the pair's total momentum zero), its spin kept into NVE, the gap widened "
             "by 4 x its thermal drift; held: each particle's drift and spin held at zero (facets aligned).\n"]
    for reg, src in sources.items():
        lines.append(f"- {reg}: {src}" + (f", {seconds[reg]:.0f} s" if seconds[reg] else ""))
    lines += ["", "| v (sigma/tau) | " + " | ".join(f"{reg} e_cm (mean +- std, runs)" for reg in tables)
              + " | " + " | ".join(f"{reg} offset / tilt max" for reg in tables) + " | "
              + " | ".join(f"{reg} non-fcc rise" for reg in tables) + " |",
              "|---|" + "---|" * (3 * len(tables))]
    by_v = {reg: {float(r["velocity"]): r for r in t} for reg, t in tables.items()}
    for v in sorted(set().union(*by_v.values())):
        cells = []
        for reg in tables:
            r = by_v[reg].get(v)
            cells.append("-" if r is None else f"{_cell(r, 'restitution_cm_mean')} +- {_cell(r, 'restitution_cm_std')}"
                                               f" ({int(float(r['n_runs']))})")
        for reg in tables:
            r = by_v[reg].get(v)
            cells.append("-" if r is None else f"{_cell(r, 'offset_max', '.2f')} / {_cell(r, 'tilt_max', '.1f')}")
        for reg in tables:
            r = by_v[reg].get(v)
            cells.append("-" if r is None else _cell(r, "non_fcc_rise_mean"))
        lines.append(f"| {v:g} | " + " | ".join(cells) + " |")
    lines.append("")
    for reg, t in tables.items():
        on = yield_onsets([dict(r, velocity=float(r["velocity"]),
                                restitution_cm_mean=float(r["restitution_cm_mean"]),
                                non_fcc_rise_mean=None if r.get("non_fcc_rise_mean") in (None, "", "None")
                                else float(r["non_fcc_rise_mean"])) for r in t])
        lines.append(f"- {reg}: onset from e_cm {on['restitution']}, from the structure {on['structure']} sigma/tau "
                     "(the report's Figure 4: ~0.4)")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    raise SystemExit(main())
