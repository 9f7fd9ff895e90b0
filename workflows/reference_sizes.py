"""The report's Figures 3 and 4 at its own radius (R = 11.4 sigma) and a size series R = 6.5 to 29.4 (issue 14).

    python workflows/reference_sizes.py [--work results/reference] [--out data/reference] [--stages fig4,sizes]
                                        [--analyse-only]

Runs (through ``run_sweep``, reusing what each sweep's store holds):
- ``fig4``: R = 11.4 at the report's speeds 0.03-3.3 sigma/tau, 5 thermal seeds (one thermalised state per seed);
- ``sizes``: R = 6.5 (3 seeds), 17 (2 seeds) and 29.4 (1 seed) at v = 0.1, 0.5, 1.0, 2.0 (R = 11.4 from ``fig4``).
Then writes into ``--out``: ``r11.4_restitution.csv`` and ``r11.4_runs.csv`` (the sweep's tables), ``figure4.png``
(e and e_cm against v with the seed std, log speed axis, the report's form), ``figure3_budget.csv`` and
``figure3.png`` (the energy components of the R = 11.4 collision at v = 2.0, seed 1, against time), ``sizes.csv``
(per radius and speed: atoms, e_cm mean/std, non-fcc rise, T_max, neck radius, seeds, wall seconds per run) and
``reference.md`` / ``reference.json`` (tables, onsets per radius from e and from the structure, costs, machine).
``--analyse-only`` rebuilds the files from the sweeps already in ``--work`` without running anything. LJ units:
sigma, sigma/tau, tau, epsilon, epsilon/kB; wall times in s.
"""
from __future__ import annotations

import argparse
import csv
import json
import platform
import shutil
import time
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from multiscale.atomistic import colliding_pair
from multiscale.atomistic.cost import estimate_collision
from multiscale.atomistic.sweep import RUNS_FILE, SUMMARY_FILE, run_sweep, summarize, yield_onsets
from multiscale.io import read_json, write_json

#: The report's speeds (sigma/tau) and seeds of Figure 4; the size series' radii (sigma) with their seeds and speeds.
FIG4_RADIUS, FIG4_VELOCITIES, FIG4_SEEDS = 11.4, (0.03, 0.1, 0.2, 0.3, 0.4, 0.5, 0.7, 1.0, 1.5, 2.0, 3.3), 5
SIZE_SEEDS, SIZE_VELOCITIES = {6.5: 3, 11.4: FIG4_SEEDS, 17.0: 2, 29.4: 1}, (0.1, 0.5, 1.0, 2.0)
FIG3_VELOCITY, FIG3_SEED = 2.0, 1
COSTS_FILE = "costs.json"


def _folder(work: Path, radius: float) -> Path:
    return work / f"r{radius:g}"


def _timed_sweep(work: Path, radius: float, velocities, seeds: int) -> None:
    """One sweep; its wall time (s, thermalisations included), runs and parallel split go to work/costs.json."""
    t0 = time.perf_counter()
    res = run_sweep(radius, velocities, seeds, _folder(work, radius), progress=True)
    costs = read_json(work / COSTS_FILE) if (work / COSTS_FILE).is_file() else {}
    costs["units"] = "wall_seconds: s (wall clock)"
    costs[f"{radius:g}"] = {"wall_seconds": time.perf_counter() - t0, "ran": res.ran, "reused": res.reused,
                            "parallel": read_json(res.out / "sweep.json").get("parallel")}
    write_json(work / COSTS_FILE, costs)


def run_stages(work: Path, stages: set[str]) -> None:
    """Run the sweeps of the chosen stages (each reuses its own store)."""
    if "fig4" in stages:
        _timed_sweep(work, FIG4_RADIUS, FIG4_VELOCITIES, FIG4_SEEDS)
    if "sizes" in stages:
        for radius, seeds in SIZE_SEEDS.items():
            if radius != FIG4_RADIUS:
                _timed_sweep(work, radius, SIZE_VELOCITIES, seeds)


def _runs(folder: Path) -> list[dict]:
    """The per-run summaries of a sweep folder (its runs/*/result.json), LJ units."""
    return [read_json(p) for p in sorted((folder / "runs").glob("*/result.json"))]


def figure4(table: list[dict], path: Path) -> None:
    """e (energy budget) and e_cm (normal) against v_coll, seed std as bars, log v axis (report Figure 4)."""
    fig, ax = plt.subplots(figsize=(5.5, 4.0))
    v = np.array([r["velocity"] for r in table])
    for key, label, marker in (("restitution", "budget e", "o"), ("restitution_cm", "normal e (COM)", "s")):
        ax.errorbar(v, [r[f"{key}_mean"] for r in table], yerr=[r[f"{key}_std"] or 0.0 for r in table],
                    marker=marker, capsize=3, label=label)
    ax.set_xscale("log")
    ax.set_xlabel(r"$v_{coll}$ ($\sigma/\tau$)")
    ax.set_ylabel("coefficient of restitution")
    ax.set_title(f"LJ fcc spheres, R = {FIG4_RADIUS:g} $\\sigma$, T = 0.02, {FIG4_SEEDS} seeds")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)


def figure3(budget_csv: Path, path: Path) -> None:
    """Centre-of-mass, thermal (incl. rigid rotation) and potential energy change against time (report Figure 3)."""
    with budget_csv.open() as fh:
        rows = list(csv.reader(fh))
    names = [h.split(" [")[0] for h in rows[0]]
    col = dict(zip(names, np.array(rows[1:], dtype=float).T, strict=True))
    t = col["time"]
    parts = {"centre-of-mass kinetic": col["kinetic_cm1"] + col["kinetic_cm2"],
             "thermal kinetic (incl. rotation)": col["thermal1"] + col["thermal2"] + col["rotational1"]
             + col["rotational2"],
             "potential (intra + inter)": col["intra1"] + col["intra2"] + col["inter"]}
    fig, ax = plt.subplots(figsize=(5.5, 4.0))
    for label, series in parts.items():
        ax.plot(t, series - series[0], label=label)
    ax.plot(t, col["total"] - col["total"][0], "k--", lw=0.8, label="total")
    ax.set_xlabel(r"time ($\tau$)")
    ax.set_ylabel(r"change since the start of NVE ($\epsilon$)")
    ax.set_title(f"R = {FIG4_RADIUS:g} $\\sigma$, v = {FIG3_VELOCITY:g} $\\sigma/\\tau$, seed {FIG3_SEED}")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)


def size_rows(work: Path) -> list[dict]:
    """One row per (radius, speed) of the size series, from the sweeps' runs (LJ units, wall s)."""
    rows = []
    for radius in SIZE_SEEDS:
        runs = [r for r in _runs(_folder(work, radius)) if r["velocity"] in SIZE_VELOCITIES]
        n_atoms = len(colliding_pair(radius))
        for row in summarize(runs):
            mine = [r for r in runs if r["velocity"] == row["velocity"]]
            rows.append({"radius": radius, "n_atoms": n_atoms, "velocity": row["velocity"], "n_runs": len(mine),
                         "restitution_cm_mean": row["restitution_cm_mean"],
                         "restitution_cm_std": row["restitution_cm_std"],
                         "restitution_mean": row["restitution_mean"],
                         "non_fcc_rise_mean": row.get("non_fcc_rise_mean"),
                         "max_temperature_mean": row.get("max_temperature_mean"),
                         "neck_radius_mean": row.get("neck_radius_mean"),
                         "wall_seconds_per_run": float(np.mean([r["wall_seconds"] for r in mine])),
                         "estimated_seconds": estimate_collision(radius, row["velocity"],
                                                                 thermostat_steps=0)["estimated_seconds"]})
    return rows


def _fmt(x, spec: str = ".3f") -> str:
    return "-" if x is None else format(x, spec)


def write_report(out: Path, table: list[dict], sizes: list[dict], onsets: dict) -> None:
    """reference.md and reference.json in ``out``."""
    lines = ["# Reference collisions: Figure 4 (R = 11.4) and a size series", "",
             f"Machine: {platform.machine()}, {platform.python_version()}; LJ units. Made by "
             "`python workflows/reference_sizes.py`.", "",
             f"## e(v) at R = {FIG4_RADIUS:g} sigma ({FIG4_SEEDS} seeds)", "",
             "| v (sigma/tau) | budget e | std | normal e_cm | std | non-fcc rise | T_max | neck (sigma) | runs |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in table:
        lines.append(f"| {r['velocity']:g} | {r['restitution_mean']:.3f} | {_fmt(r['restitution_std'])} | "
                     f"{r['restitution_cm_mean']:.3f} | {_fmt(r['restitution_cm_std'])} | "
                     f"{_fmt(r.get('non_fcc_rise_mean'), '.4f')} | {_fmt(r.get('max_temperature_mean'), '.3f')} | "
                     f"{_fmt(r.get('neck_radius_mean'), '.2f')} | {r['n_runs']} |")
    lines += ["", "## Size series", "",
              "| R (sigma) | atoms | v (sigma/tau) | e_cm | std | non-fcc rise | T_max | neck (sigma) | runs "
              "| s per run (NVE) | estimated s |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in sizes:
        lines.append(f"| {r['radius']:g} | {r['n_atoms']} | {r['velocity']:g} | {r['restitution_cm_mean']:.3f} | "
                     f"{_fmt(r['restitution_cm_std'])} | {_fmt(r['non_fcc_rise_mean'], '.4f')} | "
                     f"{_fmt(r['max_temperature_mean'])} | {_fmt(r['neck_radius_mean'], '.2f')} | {r['n_runs']} | "
                     f"{r['wall_seconds_per_run']:.0f} | {r['estimated_seconds']:.0f} |")
    lines += ["", "## Where the budget e and the normal e part", "",
              "budget e^2 = 1 - (dE_thermal + dE_pot) / K_cm keeps every centre-of-mass and rigid-rotation energy; "
              "normal e_cm^2 is the normal channel alone, so budget e^2 - e_cm^2 must equal the tangential + spin "
              "channels (their means over seeds; the rest is the drift).", "",
              "| v (sigma/tau) | (mean e)^2 - (mean e_cm)^2 | tangential + spin | vibration + configurational |",
              "|---|---|---|---|"]
    for r in table:
        side = (r.get("channel_tangential_mean") or 0.0) + (r.get("channel_spin_mean") or 0.0)
        lost = (r.get("channel_vibration_mean") or 0.0) + (r.get("channel_configurational_mean") or 0.0)
        lines.append(f"| {r['velocity']:g} | {r['restitution_mean'] ** 2 - r['restitution_cm_mean'] ** 2:.4f} | "
                     f"{side:.4f} | {lost:.4f} |")
    lines += ["", "## Onsets of plasticity (sigma/tau)", "", "| R (sigma) | from the structure | from e_cm |",
              "|---|---|---|"]
    lines += [f"| {radius} | {o['structure']} | {o['restitution']} |" for radius, o in onsets.items()]
    costs = read_json(out / COSTS_FILE) if (out / COSTS_FILE).is_file() else {}
    lines += ["", "## Cost of each sweep (wall s on this machine, thermalisations included)", "",
              "| R (sigma) | runs | wall s | workers x ranks (collisions) | ranks (thermalisation) |",
              "|---|---|---|---|---|"]
    for radius, c in ((k, v) for k, v in costs.items() if k != "units"):
        par = c.get("parallel") or {}
        lines.append(f"| {radius} | {c['ran'] + c['reused']} | {c['wall_seconds']:.0f} | {par.get('workers')} x "
                     f"{par.get('ranks')} | {par.get('thermalization_ranks')} |")
    (out / "reference.md").write_text("\n".join(lines) + "\n")
    (out / "reference.json").write_text(json.dumps({"units": "lj", "figure4": table, "sizes": sizes, "onsets": onsets,
                                                    "machine": platform.machine()}, indent=2))


def analyse(work: Path, out: Path) -> None:
    """Every output file from the sweeps in ``work``."""
    out.mkdir(parents=True, exist_ok=True)
    fig4 = _folder(work, FIG4_RADIUS)
    table = summarize(_runs(fig4))
    for name, target in ((SUMMARY_FILE, "r11.4_restitution.csv"), (RUNS_FILE, "r11.4_runs.csv")):
        shutil.copyfile(fig4 / name, out / target)
    figure4(table, out / "figure4.png")
    budget = fig4 / "runs" / f"v{FIG3_VELOCITY:.6g}_seed{FIG3_SEED}" / "budget.csv"
    shutil.copyfile(budget, out / "figure3_budget.csv")
    figure3(budget, out / "figure3.png")
    if (work / COSTS_FILE).is_file():
        shutil.copyfile(work / COSTS_FILE, out / COSTS_FILE)
    sizes = size_rows(work)
    with (out / "sizes.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=[*sizes[0], "units"])  # LJ units; wall and estimated seconds: s
        w.writeheader()
        w.writerows(r | {"units": "lj"} for r in sizes)
    onsets = {f"{radius:g}": yield_onsets(summarize(_runs(_folder(work, radius)))) for radius in SIZE_SEEDS}
    onsets[f"{FIG4_RADIUS:g}"] = yield_onsets(table)
    write_report(out, table, sizes, onsets)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--work", default="results/reference", help="folder of the sweeps")
    ap.add_argument("--out", default="data/reference", help="folder of the committed tables and figures")
    ap.add_argument("--stages", default="fig4,sizes", help="comma-separated: fig4, sizes")
    ap.add_argument("--analyse-only", action="store_true", help="only rebuild the files from --work")
    args = ap.parse_args()
    work = Path(args.work)
    if not args.analyse_only:
        run_stages(work, {s.strip() for s in args.stages.split(",")})
    analyse(work, Path(args.out))


if __name__ == "__main__":
    main()
