"""Adhesion of the LJ particles measured on the atoms (issue 25): work of adhesion, pull-off, Tabor, JKR / DMT.

    python workflows/adhesion_table.py [--out data/adhesion] [--radii 3,6.5,9.5] [--epsilons 0.2,0.5,1]
                                       [--cutoff 2.5] [--seeds 1,2]

For each cross-interaction depth epsilon_cross (cutoff ``--cutoff``): the work of adhesion of two (100)
half-crystals separated quasi-statically (:func:`multiscale.atomistic.adhesion.work_of_adhesion`), beside the rigid
lattice sum; for each radius and seed the pull-off force of two particles (facets facing, contact state thermalised
at T = 0.02 for 10 tau with that seed, quenched, pulled; :func:`~multiscale.atomistic.adhesion.pull_off`), against
JKR (3/2 pi w R*) and DMT (2 pi w R*) with the crystal's Hill modulus (:mod:`multiscale.atomistic.elastic`) and the
Tabor parameter. Writes ``adhesion.md`` and ``adhesion.json``. LJ units (epsilon, sigma).
"""
from __future__ import annotations

import argparse
import platform
import time
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from multiscale.atomistic.adhesion import measure_adhesion
from multiscale.cli.options import floats
from multiscale.io import write_json


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default="data/adhesion")
    p.add_argument("--radii", type=floats, default=[3.0, 6.5, 9.5])
    p.add_argument("--epsilons", type=floats, default=[0.2, 0.5, 1.0])
    p.add_argument("--cutoff", type=float, default=2.5)
    p.add_argument("--seeds", type=lambda s: [int(x) for x in s.split(",")], default=[1, 2])
    args = p.parse_args(argv)
    t0, rows = time.perf_counter(), []
    for eps in args.epsilons:
        for r in args.radii:
            for seed in args.seeds:
                res = measure_adhesion(r, eps, args.cutoff, seed)
                rows.append({k: v for k, v in res.items() if k not in ("slabs", "particles", "elastic")}
                            | {"separated": res["particles"]["separated"], "n_atoms": res["particles"]["n_atoms"],
                               "work_integral": res["slabs"]["work_integral"],
                               "strength": res["slabs"]["strength"]})
                print(f"eps {eps:g} R {r:g} seed {seed}: w {res['work_of_adhesion']:.4f} F {res['pull_off_force']:.3f}"
                      f" ({res['pull_off_over_jkr']:.2f} JKR) mu {res['tabor']:.3f} {res['wall_seconds']:.1f} s",
                      flush=True)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "adhesion.json", {"rows": rows, "cutoff_cross": args.cutoff, "units": "lj"})
    (out / "adhesion.md").write_text(_report(rows, args, time.perf_counter() - t0))
    return 0


def _report(rows, args, seconds) -> str:
    lines = ["# Adhesion of the LJ particles from the atoms (issue 25)\n",
             f"Produced by `python workflows/adhesion_table.py` on "
             f"{datetime.now(timezone.utc):%Y-%m-%d %H:%M} UTC ({platform.machine()}, Python "
             f"{platform.python_version()}), {seconds:.0f} s. LJ units. Cross interaction LJ (epsilon_cross, cut at "
             f"{args.cutoff:g} sigma, shifted); within each particle LJ cut at 2.5. w: two (100) half-crystals "
             "(3 x 3 cells, 6 layers each, 2 held) pulled apart in 0.02 sigma steps, relaxed by CG at each; pull-off: "
             "two particles, facets one (100) spacing apart, contact thermalised (T = 0.02, 10 tau, seed), quenched "
             "and pulled the same way. JKR 3/2 pi w R*, DMT 2 pi w R* (R* = R/2) with E* = 51.67 epsilon/sigma^3 "
             "(Hill average of the crystal's C11, C12, C44) and z0 = the relaxed interface spacing.\n",
             "| epsilon_cross | R | seeds | atoms | w | w from force curve | strength | pull-off (mean +- std) | "
             "JKR | DMT | F / F_JKR | Tabor mu | regime |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for eps in args.epsilons:
        for r in args.radii:
            g = [x for x in rows if x["epsilon_cross"] == eps and x["radius"] == r]
            f = np.array([x["pull_off_force"] for x in g])
            x, sd = g[0], f.std(ddof=1) if len(f) > 1 else 0.0
            lines.append(f"| {eps:g} | {r:g} | {len(g)} | {x['n_atoms']} | {x['work_of_adhesion']:.4f} | "
                         f"{x['work_integral']:.4f} | {x['strength']:.3f} | {f.mean():.3f} +- {sd:.3f} | "
                         f"{x['jkr_pull_off_force']:.3f} | {x['dmt_pull_off_force']:.3f} | "
                         f"{f.mean() / x['jkr_pull_off_force']:.2f} | {x['tabor']:.3f} | {x['regime']} |")
    lines.append("\nw from the force curve exceeds w where the path is unstable (the contact snaps or the crystal "
                 "cleaves and releases stored elastic energy); where they agree the separation was reversible.\n")
    return "\n".join(lines)


if __name__ == "__main__":
    raise SystemExit(main())
