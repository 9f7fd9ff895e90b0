"""The main job: atomistic sweep -> dissipation fit -> calibration -> hand-off -> impact campaign -> report.

Everything a scene (:mod:`multiscale.scene`) lists, and nothing else, is simulated and written; every number in the
report is linked to its record id. Units: atomistic LJ, mesoscale DEM reduced.
"""
from __future__ import annotations

import time
from pathlib import Path

from .atomistic.sweep import run_sweep
from .bridge.chain import fit_dissipation
from .io import write_atomic, write_json
from .mesoscale.campaign import run_campaign
from .scene import Scene, load_scene


def run_pipeline(scene: Scene | str | Path | None = None, out: str | Path = "results/pipeline",
                 workers: int | None = None, progress: bool = True) -> dict:
    """Run the whole chain for ``scene`` (default ``data/scenes/default.toml``) into ``out``; return a summary."""
    scene = scene if isinstance(scene, Scene) else load_scene(scene)
    out = Path(out)
    a, b, m, p, o = scene.atomistic, scene.bridge, scene.mesoscale, scene.physics, scene.outputs
    plots = bool(o.get("plots", True))
    t0 = time.perf_counter()
    sweep = run_sweep(a.get("radius", 6.5), a["velocities"], a.get("seeds", 3), out / "atomistic", workers=workers,
                      thermostat_steps=a.get("thermostat_steps", 10_000), progress=progress, plots=plots)
    t_sweep = time.perf_counter() - t0
    handoff_path = out / "handoff.json"
    doc = fit_dissipation(out / "atomistic", handoff_path, yield_speed_meso=b.get("yield_speed_meso", 1.0),
                          max_impact_speed=max(m["velocities"]), friction=p.get("friction"),
                          rolling=p.get("rolling"), twisting=p.get("twisting"), plots=plots)
    t_bridge = time.perf_counter() - t0 - t_sweep
    camp = run_campaign(m.get("spheres", 200), m.get("clusters", 4), m["velocities"], out / "campaign",
                        params=str(handoff_path), workers=workers,
                        fractal_dimension=m.get("fractal_dimension", 2.05), prefactor=m.get("prefactor", 1.3),
                        method=m.get("method", "pca"), wall_adhesion=p.get("wall_adhesion", True),
                        progress=progress, plots=plots, trajectories=bool(o.get("trajectories", False)))
    t_total = time.perf_counter() - t0
    summary = {"scene": scene.source, "out": str(out), "sweep_record": sweep.record["id"] if sweep.record else None,
               "handoff": doc["id"], "campaign_record": camp.record["id"] if camp.record else None,
               "seconds": {"sweep": t_sweep, "bridge": t_bridge, "campaign": t_total - t_sweep - t_bridge,
                           "total": t_total},
               "outcomes": {r["velocity"]: r["outcome_probability"] for r in camp.stats},
               "shattering": {r["velocity"]: r["shattering_mean"] for r in camp.stats},
               "alpha_fit": camp.alpha_fit, "failed": len(sweep.failed) + len(camp.failed)}
    write_json(out / "pipeline.json", summary)
    _report(out, scene, sweep, doc, camp, summary, plots)
    return summary


def _report(out: Path, scene: Scene, sweep, doc, camp, summary: dict, plots: bool) -> None:
    fit, cal = doc["notes"]["fit"], doc["notes"]["calibration"]
    damping = doc["parameters"]["damping"]
    lines = ["# multiscale pipeline report", "", f"Scene `{scene.source}`; {summary['seconds']['total']:.0f} s "
             f"(sweep {summary['seconds']['sweep']:.0f} s, bridge {summary['seconds']['bridge']:.0f} s, campaign "
             f"{summary['seconds']['campaign']:.0f} s).", "",
             "## Atomistic e(v)", "", f"Sweep record `{summary['sweep_record']}`.", "",
             "| v_coll (sigma/tau) | e | std | e_cm | reliable |", "|---|---|---|---|---|"]
    for r in sweep.table:
        std = "-" if r["restitution_std"] is None else f"{r['restitution_std']:.3f}"
        lines.append(f"| {r['velocity']:g} | {r['restitution_mean']:.3f} | {std} | {r['restitution_cm_mean']:.3f} "
                     f"| {r['n_reliable']}/{r['n_runs']} |")
    if plots:
        lines += ["", "![e(v)](atomistic/restitution.png)"]
    lines += ["", "## Bridge", "", f"Fit `{fit['form']}` (record `{fit['record']}`): "
              + ", ".join(f"{k} = {v:.4g}" for k, v in fit["parameters"].items()) + ".",
              f"Calibrated viscoelastic damping {damping['value']:.5g} +- {damping['uncertainty'] or 0:.3g} "
              f"{damping['unit']} (record `{cal['record']}`); residuals "
              + ", ".join(f"{r:+.3f}" for r in cal["residuals"]) + f". Bridge: {cal['bridge']}.",
              f"Hand-off file `handoff.json`, id `{doc['id']}`."]
    if plots and fit.get("plot"):
        lines += ["", "![fit](handoff.fit.png)"]
    lines += ["", "## Impacts", "", f"Campaign record `{summary['campaign_record']}`; full table in "
              "`campaign/report.md`.", "", "| v (d/tau) | P(stick) | P(bounce) | P(break-up) | shattering | alpha |",
              "|---|---|---|---|---|---|"]
    for r in camp.stats:
        pr, al = r["outcome_probability"], r.get("alpha")
        lines.append(f"| {r['velocity']:g} | {pr['stick']:.2f} | {pr['bounce']:.2f} | {pr['break-up']:.2f} | "
                     f"{r['shattering_mean']:.3f} | {'-' if not al else format(al['value'], '.3f')} |")
    if camp.alpha_fit:
        lines += ["", f"alpha ~ v^{camp.alpha_fit['exponent']:.3f} (+- {camp.alpha_fit['stderr']:.3f}); the report: "
                  "v^0.3."]
    if plots:
        lines += ["", "![fragments](campaign/size_distribution.png)"]
    write_atomic(out / "report.md", "\n".join(lines) + "\n")
