"""The per-contact damping law against the run-wide rule it replaced (issue 24), measured on real throws.

    python workflows/per_contact_law.py --params HANDOFF.json [--out data/per_contact] [--sizes 200,4096]
                                        [--velocities 1,10,100] [--max-steps 60000]

1. Closing speeds: an aggregate (``generate``, seed 1, the hand-off's bond overlap) thrown at v0 onto the adhesive
   wall, run in LAMMPS with the project's pair style, whose contact history holds each contact's normal closing
   speed at first touch; read every t_c/5 (contacts that form and break within that are missed), only contacts
   that form during the run counted (the aggregate's own bonds left out), pairs and wall apart. Run-wide rule
   ("before": every contact the table's eta at v0, a flat table) and per-contact rule ("after": each contact the
   table's eta at its own closing speed), for ``--sizes`` and ``--velocities``, over the impact (3 aggregate heights
   / v0 + 100 t_c, at most the throw's time limit and ``--max-steps`` steps).
2. Monomers: three 200-sphere aggregates (seeds 1-3) thrown at v0 = 100 by ``throw``, before and after.
3. Detachment: the default campaign's throws (200 spheres, seeds 1-4, v0 = 0.1, 1, 3, 10, 100) with LAMMPS's JKR
   detachment (``detach lammps``) and the report's fixed-grip one (``detach fixed_grip``), both per contact.
   ``--parts`` picks measurements, ``--merge`` keeps the other parts of an earlier ``per_contact.json``.

Writes ``per_contact.md`` and ``per_contact.json``. DEM reduced units (d, d/sqrt(d/g), 1/(d sqrt(d/g))).
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import platform
import time
from pathlib import Path

import numpy as np

from multiscale.laws import DampingTable, FlatWall
from multiscale.mesoscale import generate, throw
from multiscale.mesoscale.contact_law import bond_overlap, from_handoff
from multiscale.mesoscale.dem import start_dem
from multiscale.mesoscale.impact import default_max_time
from multiscale.mesoscale.impact_settings import START_GAP
from multiscale.mesoscale.timestep import impact_timestep
from multiscale.plugin import contacts


def _floats(text: str) -> list[float]:
    return [float(x) for x in text.split(",") if x.strip()]


def _run_wide(law, v0: float):
    """The law with the table's eta at v0 for every contact (the rule before issue 24), as a flat table."""
    return law.with_damping(DampingTable((1.0,), (law.damping.at(v0),)))


def closing_speeds(material, law, n: int, v0: float, max_steps: int, seed: int = 1) -> dict:
    """Normal closing speeds at first touch (d/sqrt(d/g)) of the contacts formed while an ``n``-sphere aggregate
    hits the adhesive wall at ``v0``, pairs and wall; with the eta each took (1/(d sqrt(d/g)))."""
    agg = generate(n, 2.05, 1.3, "pca", seed=seed, overlap=bond_overlap(material, law))
    radii = agg.arrays["radius"]
    start = agg.copy()
    start.positions = agg.positions - [0.0, 0.0, (agg.positions[:, 2] - radii).min() - START_GAP]
    start.set_velocities(np.tile([0.0, 0.0, -v0], (n, 1)))
    ts = impact_timestep(material, v0)
    extent = float(np.ptp(start.positions[:, 2])) + 2.0 * float(radii.max())
    # the impact: the aggregate's height crossed three times at v0, plus 100 contact times (past it the fragments
    # fly apart, few contacts form, and LAMMPS's shrink-wrapped box grows with them)
    max_time = min(default_max_time(material, law, v0, ts.contact_time), 3.0 * extent / v0 + 100 * ts.contact_time)
    every = max(1, int(ts.contact_time / ts.dt / 5))
    steps_left = min(max_steps, int(max_time / ts.dt))
    t0 = time.perf_counter()
    eng = start_dem(start, material, law, ts, FlatWall(law, z=0.0))
    seen_pairs, seen_wall, new = None, None, {"pair": [], "pair_eta": [], "wall": [], "wall_eta": []}
    done = 0
    try:
        while done < steps_left:
            eng.run(min(every, steps_left - done), first=done == 0)
            done += min(every, steps_left - done)
            c = contacts(eng, "wall")
            pairs = {tuple(p): (u, e) for p, u, e in zip(c["pairs"].tolist(), c["pair_speed"], c["pair_eta"],
                                                         strict=True)}
            wall = {i: (u, e) for i, u, e in zip(c["wall"].tolist(), c["wall_speed"], c["wall_eta"], strict=True)}
            if seen_pairs is not None:  # the first read holds the aggregate's bonds: not counted
                for key in pairs.keys() - seen_pairs:
                    new["pair"].append(pairs[key][0])
                    new["pair_eta"].append(pairs[key][1])
                for key in wall.keys() - seen_wall:
                    new["wall"].append(wall[key][0])
                    new["wall_eta"].append(wall[key][1])
            seen_pairs, seen_wall = set(pairs), set(wall)
    finally:
        eng.close()
    return {"n": n, "v0": v0, "seed": seed, "dt": ts.dt, "steps": done, "time": done * ts.dt,
            "max_time": max_time, "sample_steps": every, "seconds": time.perf_counter() - t0,
            **{k: [float(x) for x in v] for k, v in new.items()}}


def _summary(speeds: list[float], v0: float) -> dict:
    u = np.asarray(speeds) / v0
    if not u.size:
        return {"count": 0}
    return {"count": int(u.size), "median_over_v0": float(np.median(u)), "below_0.3_v0": float(np.mean(u < 0.3)),
            "q10_over_v0": float(np.quantile(u, 0.1)), "q90_over_v0": float(np.quantile(u, 0.9))}


#: Bins of the closing-speed histograms: log10(u / v0) from -3 to 1.
LOG_EDGES = np.linspace(-3.0, 1.0, 41)


def _compact(r: dict) -> dict:
    """A run's raw closing speeds and etas replaced by a histogram of log10(u/v0) and summaries (what is kept)."""
    for k in ("pair", "wall"):
        u = np.asarray(r[k]) / r["v0"]
        positive = u[u > 0]
        r[f"{k}_histogram"] = {"log10_u_over_v0_edges": LOG_EDGES.round(3).tolist(),
                               "counts": np.histogram(np.log10(positive), bins=LOG_EDGES)[0].tolist(),
                               "below_range": int((np.log10(positive) < LOG_EDGES[0]).sum()),
                               "zero_speed": int((u == 0).sum())}
        eta = np.asarray(r[f"{k}_eta"])
        r[f"{k}_eta_summary"] = ({"median": float(np.median(eta)), "min": float(eta.min()),
                                  "max": float(eta.max())} if eta.size else {})
        del r[k], r[f"{k}_eta"]
    return r


def _throws(material, law, velocities, seeds, n: int = 200) -> list[dict]:
    rows = []
    for v0 in velocities:
        for seed in seeds:
            agg = generate(n, 2.05, 1.3, "pca", seed=seed, overlap=bond_overlap(material, law))
            r = throw(agg, material, law, v0)
            rows.append({"v0": v0, "seed": seed, "outcome": r.outcome, "monomers": r.monomers,
                         "largest": r.largest_fragment, "fragments": len(r.fragment_sizes), "steps": r.steps,
                         "seconds": r.wall_seconds})
    return rows


def _markdown(out: dict) -> str:
    lines = ["# The per-contact damping law against the run-wide rule (issue 24)", "",
             f"`{out['command']}` on {out['machine']}, {out['seconds']:.0f} s; hand-off `{out['handoff'][:16]}`. "
             "DEM reduced units. Before: every contact damped with the table's eta at the impact speed v0 (one eta "
             "per run, the rule LAMMPS's pair granular allows); after: each contact with the table's eta at its "
             "own normal closing speed at first touch (pair style msgran). Closing speeds read from the contact "
             "history every t_c/5 (contacts shorter than that are missed); only contacts formed during the run. "
             "At v0 = 1 both rules are the same law: every contact closes below the table's first speed, where eta "
             "is held at its end value. 'steps (time)': the run covered that many steps (sqrt(d/g)), capped at "
             "--max-steps.",
             "", "## Closing speeds at first touch", "",
             "| N | v0 | rule | steps (time) | pair contacts | median u/v0 | u < 0.3 v0 | wall contacts "
             "| wall median u/v0 | wall u < 0.3 v0 |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in out["closing"]:
        p, w = r["pair_summary"], r["wall_summary"]

        def f(s, k):
            return f"{s[k]:.2f}" if s.get("count") else "-"
        lines.append(f"| {r['n']} | {r['v0']:g} | {r['rule']} | {r['steps']} ({r['time']:.3g}) | {p['count']} | "
                     f"{f(p, 'median_over_v0')} | {f(p, 'below_0.3_v0')} | {w['count']} | {f(w, 'median_over_v0')} | "
                     f"{f(w, 'below_0.3_v0')} |")
    lines += ["", "## Three 200-sphere aggregates at v0 = 100", "", "| seed | rule | outcome | monomers | largest |",
              "|---|---|---|---|---|"]
    for r in out["monomers"]:
        lines.append(f"| {r['seed']} | {r['rule']} | {r['outcome']} | {r['monomers']} | {r['largest']} |")
    seeds = sorted({r["seed"] for r in out["detach"]})
    lines += ["", f"## Detachment rule (per-contact law), 200 spheres, the default campaign's aggregates (seeds "
              f"{seeds[0]}-{seeds[-1]})", "",
              "LAMMPS's rule (a contact breaks at -delta_c, where the force reaches -F_c) against fixed grip (kept to "
              "the end of JKR's displacement-controlled branch, -3^(2/3) delta_c, F = -5/9 F_c: the report's). The "
              "lammps rows are the default pipeline's campaign runs (the same throws).", "",
              "| v0 | detach | P(stick) | P(break-up) | monomers (mean) | largest (mean) | outcomes | monomers | "
              "largest |", "|---|---|---|---|---|---|---|---|---|"]
    for (v0, detach), rows in sorted(_group(out["detach"]).items()):
        k = len(rows)
        p_stick = sum(r["outcome"] == "stick" for r in rows) / k
        p_break = sum(r["outcome"] == "break-up" for r in rows) / k
        lines.append(f"| {v0:g} | {detach} | {p_stick:.2f} | {p_break:.2f} | "
                     f"{sum(r['monomers'] for r in rows) / k:.1f} | {sum(r['largest'] for r in rows) / k:.1f} | "
                     f"{', '.join(r['outcome'] for r in rows)} | {', '.join(str(r['monomers']) for r in rows)} | "
                     f"{', '.join(str(r['largest']) for r in rows)} |")
    return "\n".join(lines) + "\n"


def _group(rows):
    out = {}
    for r in rows:
        out.setdefault((r["v0"], r["detach"]), []).append(r)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--params", required=True, help="HANDOFF.json (its damping table)")
    ap.add_argument("--out", default="data/per_contact")
    ap.add_argument("--sizes", type=lambda t: [int(x) for x in _floats(t)], default=[200, 4096])
    ap.add_argument("--velocities", type=_floats, default=[1.0, 10.0, 100.0])
    ap.add_argument("--max-steps", type=int, default=60000, help="steps per closing-speed run at most")
    ap.add_argument("--parts", default="closing,monomers,detach",
                    help="which measurements: closing, monomers, detach (comma-separated)")
    ap.add_argument("--detach-velocities", type=_floats, default=[0.1, 1.0, 3.0, 10.0, 100.0],
                    help="speeds of the detachment comparison (default: the default scene's campaign)")
    ap.add_argument("--detach-seeds", type=lambda t: [int(x) for x in _floats(t)], default=[1, 2, 3, 4],
                    help="aggregates of the detachment comparison (default: the default campaign's seeds 1-4)")
    ap.add_argument("--merge", default=None, help="an earlier per_contact.json whose other parts are kept")
    args = ap.parse_args(argv)
    parts = {x.strip() for x in args.parts.split(",") if x.strip()}
    t0 = time.perf_counter()
    material, law = from_handoff(args.params)
    if not isinstance(law.damping, DampingTable):
        raise SystemExit(f"{args.params} hands over no damping table")
    out = json.loads(Path(args.merge).read_text()) if args.merge else {"closing": [], "monomers": [], "detach": []}
    out.update(command="python workflows/per_contact_law.py " + " ".join(argv or []),
               machine=f"{platform.machine()}, {platform.processor() or '?'}",
               handoff=json.loads(Path(args.params).read_text())["id"], units="dem_reduced")
    if "closing" in parts:
        out["closing"] = []
    for n in args.sizes if "closing" in parts else []:
        for v0 in args.velocities:
            for rule, run_law in (("before", _run_wide(law, v0)), ("after", law)):
                r = closing_speeds(material, run_law, n, v0, args.max_steps)
                r.update(rule=rule, pair_summary=_summary(r["pair"], v0), wall_summary=_summary(r["wall"], v0))
                out["closing"].append(_compact(r))
                print(n, v0, rule, r["pair_summary"], r["wall_summary"], f"{r['seconds']:.0f} s", flush=True)
    if "monomers" in parts:
        out["monomers"] = []
        for rule, run_law in (("before", law.with_run_damping(100.0)), ("after", law)):
            out["monomers"] += [dict(r, rule=rule) for r in _throws(material, run_law, [100.0], [1, 2, 3])]
    if "detach" in parts:
        out["detach"] = []
        for detach in ("lammps", "fixed_grip"):
            run_law = dataclasses.replace(law, detach=detach)
            out["detach"] += [dict(r, detach=detach)
                              for r in _throws(material, run_law, args.detach_velocities, args.detach_seeds)]
    out["seconds"] = out.get("seconds", 0.0) * bool(args.merge) + time.perf_counter() - t0
    folder = Path(args.out)
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "per_contact.json").write_text(json.dumps(out, indent=1) + "\n")
    (folder / "per_contact.md").write_text(_markdown(out))
    print(_markdown(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
