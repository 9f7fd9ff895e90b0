"""Capture of adhesive particles against the JKR sticking velocity (issue 25), LJ units.

    python workflows/capture_study.py [--radius 6.5] [--epsilon-cross 0.2] [--cutoff-cross 2.5] [--seeds 3]
                                      [--velocities 0.1,0.2,0.3,0.4,0.5,0.7,1.0,1.5] [--work results/capture]
                                      [--out data/adhesion]

An e(v) sweep (``run_sweep``, resumable) of particles that meet through an LJ cross interaction, its capture bracket
(``capture_speed``: every run stuck up to ..., the first escape at ...), and the elastic JKR sticking velocity of
the same contact (``multiscale.contact.sticking_velocity``, both conventions) made of the work of adhesion of two
(100) half-crystals (``work_of_adhesion``, gamma = w/2), the crystal's Hill E* (``elastic_constants``), R* = R/2
and m* = N/2. Writes ``capture_<R>_<eps>.md`` and ``.csv`` (one row per speed) into ``--out``.
"""
from __future__ import annotations

import argparse
import csv
import platform
import time
from datetime import datetime, timezone
from pathlib import Path

from multiscale.atomistic.adhesion import work_of_adhesion
from multiscale.atomistic.elastic import elastic_constants
from multiscale.atomistic.potential import DEFAULT_CUTOFF_CROSS
from multiscale.atomistic.sweep import capture_speed, run_sweep
from multiscale.cli.options import floats
from multiscale.contact import sphere_sphere, sticking_velocity


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--radius", type=float, default=6.5)
    p.add_argument("--epsilon-cross", type=float, default=0.2)
    p.add_argument("--cutoff-cross", type=float, default=DEFAULT_CUTOFF_CROSS)
    p.add_argument("--seeds", type=int, default=6)
    p.add_argument("--velocities", type=floats, default=[0.03, 0.05, 0.07, 0.1, 0.15, 0.2, 0.3, 0.5, 1.0, 1.5])
    p.add_argument("--work", default="results/capture")
    p.add_argument("--out", default="data/adhesion")
    p.add_argument("--workers", type=int, default=None)
    a = p.parse_args(argv)
    t0 = time.perf_counter()
    res = run_sweep(a.radius, a.velocities, a.seeds, Path(a.work) / f"r{a.radius:g}_eps{a.epsilon_cross:g}",
                    workers=a.workers, epsilon_cross=a.epsilon_cross, cutoff_cross=a.cutoff_cross, plots=False)
    cap = capture_speed(res.runs)
    w = work_of_adhesion(a.epsilon_cross, a.cutoff_cross)["work_of_adhesion"]
    el = elastic_constants()
    n = res.runs[0]["n_atoms"] // 2
    contact = sphere_sphere(el["youngs_modulus"], el["poisson"], a.radius, float(n), gamma=0.5 * w)
    v_s = {c: sticking_velocity(contact, c) for c in ("lammps", "thornton_ning")}
    stem = f"capture_r{a.radius:g}_eps{a.epsilon_cross:g}"  # not Path.with_suffix: "eps0.2" has a dot
    Path(a.out).mkdir(parents=True, exist_ok=True)
    with (Path(a.out) / f"{stem}.csv").open("w", newline="") as f:
        wr = csv.writer(f)
        wr.writerow(["velocity", "n_runs", "stick_fraction", "outcomes", "restitution_cm_mean", "units"])
        for (v, frac), row in zip(cap["stick_fraction"], res.table, strict=True):
            wr.writerow([v, row["n_runs"], frac, row["outcomes"], row["restitution_cm_mean"], "lj"])
    lo, hi = cap["all_stick_below"], cap["first_escape"]
    half = next((v for v, f in cap["stick_fraction"] if f < 0.5), None)  # the first speed where most escape
    ratio = ("-" if lo is None or hi is None else
             f"{lo / v_s['thornton_ning']:.2f}-{hi / v_s['thornton_ning']:.2f} x the Thornton-Ning value, "
             f"{lo / v_s['lammps']:.2f}-{hi / v_s['lammps']:.2f} x the LAMMPS-JKR one")
    ratio += "" if half is None else f"; most escape from {half / v_s['thornton_ning']:.2f} x the Thornton-Ning value"
    lines = [f"# Capture of adhesive particles: R = {a.radius:g} sigma, epsilon_cross = {a.epsilon_cross:g}, "
             f"cutoff {a.cutoff_cross:g} sigma (issue 25)\n",
             f"Produced by `python workflows/capture_study.py --radius {a.radius:g} --epsilon-cross "
             f"{a.epsilon_cross:g} --seeds {a.seeds}` on {datetime.now(timezone.utc):%Y-%m-%d %H:%M} UTC "
             f"({platform.machine()}, Python {platform.python_version()}), {time.perf_counter() - t0:.0f} s. "
             f"LJ units; thermal registry, T = 0.02, {n} atoms per particle.\n",
             "| v (sigma/tau) | runs | stuck fraction | outcomes | e_cm mean (instantaneous for stuck runs) |",
             "|---|---|---|---|---|"]
    for (v, frac), row in zip(cap["stick_fraction"], res.table, strict=True):
        lines.append(f"| {v:g} | {row['n_runs']} | {frac:.2f} | {row['outcomes']} | "
                     f"{row['restitution_cm_mean']:.3f} |")
    lines += ["", f"- Capture: every run stuck up to v = {lo}, the first escape at v = {hi}, fewer than half stuck "
                  f"first at v = {half} sigma/tau (seeds sample the misorientation: capture is a probability).",
              f"- Work of adhesion of two (100) half-crystals: w = {w:.4f} epsilon/sigma^2 (gamma = w/2); crystal "
              f"Hill E* = {el['effective_modulus']:.2f} epsilon/sigma^3; R* = {a.radius / 2:g} sigma, m* = {n / 2:g}.",
              f"- Elastic JKR sticking velocity of that contact: {v_s['thornton_ning']:.3f} (Thornton & Ning 1998) "
              f"and {v_s['lammps']:.3f} (LAMMPS jkr's detachment) sigma/tau.",
              f"- The capture bracket is {ratio}" + (
                  " (the atoms hold on above the elastic JKR value: the atomistic contact also dissipates, and its "
                  "pull-off is not JKR's, see `multiscale adhesion`)." if lo is not None and lo > v_s["thornton_ning"]
                  else "."),
              "- Stuck again at speeds above the first escape, if the table shows it: plastic capture (the "
              "impact dissipates what the well would have returned).", ""]
    (Path(a.out) / f"{stem}.md").write_text("\n".join(lines))
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
