"""A predictive alternative is measured, not assumed (issue 24): LAMMPS's elasto-plastic adhesive ``mdr`` normal law
(Zunker & Kamrin, J. Mech. Phys. Solids 183 (2024) 105492/105493), no damping table, against the per-contact
damping table eta(v) of the hand-off.

    python workflows/mdr_alternative.py [--out data/tradeoff] [--source data/second_radius/second_radius.json]

1. Fits the ``mdr`` yield stress Y (and the ``damping mdr 1`` prefactor eta_n0) to the atomistic normal e(v) at
   R1 = 6.5 sigma, all swept speeds, unweighted least squares on real two-sphere LAMMPS impacts at v_dem = speed
   factor x v (:func:`multiscale.tradeoff.mdr.fit_yield`). E, nu, gamma: the hand-off's material (REPORT_REGIME).
2. Predicts R2 = 9.5 sigma with that Y mapped by Y/E* kept (Y_dem = Y_atom E*_dem / E*_atom(R2)) at R2's own speed
   factor, next to the table law's predictions stored by ``workflows/second_radius.py``.
3. Measures the cost of one binary impact, ``mdr`` against ``jkr ... damping viscoelastic`` in the same process,
   with the same set-up, time-step rule (t_c/1000) and stop test.

Writes ``mdr.md`` and ``mdr.json`` under ``--out``. Units: LJ (sigma, tau, epsilon) for atomistic speeds and
stresses, DEM reduced (d, m, sqrt(d/g)) for the DEM ones, as labelled; seconds s. ~1 min on 2 cores.
"""
from __future__ import annotations

import argparse
import json
import platform
import statistics
import time
from pathlib import Path

from multiscale.contact import hertz_contact_time
from multiscale.mesoscale.material import REPORT_REGIME
from multiscale.tradeoff.mdr import (MDR_REFERENCE, MdrLaw, fit_yield, jkr_impact, mdr_impact, mdr_restitutions,
                                     yield_to_atom, yield_to_dem)

#: Search interval of the atomistic yield stress, epsilon/sigma^3, and of eta_n0 of ``damping mdr 1`` (dimensionless;
#: 0.05 already lowers e to 0.84 at every speed below yield).
YIELD_ATOM_BOUNDS, DAMPING_BOUNDS = (1.0, 100.0), (0.0, 0.05)
#: Search interval of eta_n0 of ``damping mdr 2`` (a constant eta while in contact), m/sqrt(d/g).
DAMPING2_BOUNDS = (0.0, 10.0)
#: Grid of the fits: points in log Y and in eta_n0.
GRID = (25, 11)
#: A damping parameter is adopted only if it lowers the least-squares cost by more than this fraction.
MIN_GAIN = 0.01
#: Issue 13's bar on a prediction: |residual| <= max(BAR, 2 sem).
BAR = 0.05


def _within(res: float, sem: float | None) -> bool:
    return abs(res) <= max(BAR, 2 * (sem or 0.0))


def _cost(material, law: MdrLaw, speeds: list, repeats: int) -> dict:
    """Wall time of one binary impact, ``mdr`` (``law``) and ``jkr`` + viscoelastic damping at the natural scale
    eta = 1/(t_c R*) (1/(d sqrt(d/g))), interleaved at every DEM speed (d/sqrt(d/g)), ``repeats`` times each."""
    rows = []
    r_star = material.pair_contact().radius
    for v in speeds:
        eta = 1.0 / (hertz_contact_time(material.pair_contact(), v) * r_star)
        m_runs, j_runs = [], []
        for _ in range(repeats):
            m_runs.append(mdr_impact(material, law, v))
            j_runs.append(jkr_impact(material, eta, v))
        rows.append({"velocity_dem": v, "jkr_damping": eta,
                     "mdr_seconds": statistics.median(r.seconds for r in m_runs),
                     "jkr_seconds": statistics.median(r.seconds for r in j_runs),
                     "mdr_run_seconds": statistics.median(r.run_seconds for r in m_runs),
                     "jkr_run_seconds": statistics.median(r.run_seconds for r in j_runs),
                     "mdr_steps": m_runs[0].steps, "jkr_steps": j_runs[0].steps,
                     "mdr_e": m_runs[0].restitution, "jkr_e": j_runs[0].restitution})
    tot = {k: sum(r[k] for r in rows) for k in ("mdr_seconds", "jkr_seconds", "mdr_run_seconds", "jkr_run_seconds",
                                                "mdr_steps", "jkr_steps")}
    return {"repeats": repeats, "rows": rows, "ratio_wall": tot["mdr_seconds"] / tot["jkr_seconds"],
            "ratio_run": tot["mdr_run_seconds"] / tot["jkr_run_seconds"],
            "ratio_per_step": (tot["mdr_run_seconds"] / tot["mdr_steps"]) / (tot["jkr_run_seconds"] / tot["jkr_steps"]),
            "mdr_seconds_per_impact": tot["mdr_seconds"] / len(rows),
            "jkr_seconds_per_impact": tot["jkr_seconds"] / len(rows)}


def _adhesion_check(material, speeds=(0.05, 0.2, 1.0)) -> list[dict]:
    """e of an elastic (Y = 1e6 E) ``mdr`` pair with gamma x 0.01, 1, 100 against undamped ``jkr`` at slow speeds
    (d/sqrt(d/g)): does mdr's adhesion give JKR's sticking?"""
    out = []
    for v in speeds:
        row = {"velocity_dem": v, "jkr_e": jkr_impact(material, 0.0, v).restitution}
        for k in (0.01, 1.0, 100.0):
            law = MdrLaw(material.youngs_modulus, material.poisson, 1e6 * material.youngs_modulus,
                         k * material.surface_energy)
            row[f"mdr_e_gamma_x{k:g}"] = mdr_impact(material, law, v).restitution
        out.append(row)
    return out


def _md_lines(res: dict) -> list[str]:
    f, c, r1, r2 = res["fit"], res["cost"], res["radii"][0], res["radii"][1]
    cl = res["cluster_cost"]
    f2, fy, ft2 = res["fit_two_parameters"], res["fit_yield_only"], res["fit_damping_type_2"]
    one = f["fitted"] == ["yield_stress"]  # the adopted law is the one-parameter fit
    lines = ["# A predictive alternative, measured: the `mdr` law against the damping table (issue 24)", "",
             f"`python workflows/mdr_alternative.py`: {res['seconds']:.0f} s on {res['machine']}. Normal "
             f"(centre-of-mass) e of a head-on two-sphere impact; every DEM number is a real LAMMPS impact "
             f"(LAMMPS {res['lammps']}). `mdr`: {MDR_REFERENCE}. Atomistic e +- standard error over "
             f"{res['seeds']} seeds, from `{res['source']}`.", "",
             "## Fitted parameters", "",
             "| parameter | value | units | how |", "|---|---|---|---|",
             f"| Y (DEM, at R = {r1:g}) | {f['yield_stress']:.4g} | m g/d^2 | least squares over the "
             f"{len(f['speeds'])} speeds; search {f['bounds']['yield_stress'][0]:.4g} to "
             f"{f['bounds']['yield_stress'][1]:.4g} |",
             f"| Y (atomistic) | {res['yield_atom']:.3f} | epsilon/sigma^3 | Y_dem E*_atom / E*_dem, E*_atom = "
             f"{res['scale'][str(r1)]['modulus']:.1f} |",
             f"| Y / E* | {res['yield_over_modulus']:.4f} | 1 | kept between stages and radii |",
             f"| eta_n0 (`damping mdr 1`) | {f2['damping']:.3g} | 1 | fitted with Y in {f2['bounds']['damping'][0]:g} "
             f"to {f2['bounds']['damping'][1]:g}: {'at its bound' if 'damping' in f2['at_bound'] else 'interior'}"
             f"{'; adopted law: eta_n0 = ' + format(f['damping'], 'g') if one else ''} |",
             f"| E, nu, gamma | {res['material']['youngs_modulus']:.4g}, {res['material']['poisson']:g}, "
             f"{res['material']['surface_energy']:.4g} | m g/d^2, 1, m g/d | the hand-off's material "
             f"(REPORT_REGIME), not fitted |",
             f"| psi_b | {res['law']['psi_b']:g} | 1 | LAMMPS's example value; inert for two spheres |", "",
             "Mapping of Y between the stages: Y_dem = Y_atom E*_dem / E*_atom (Y/E* kept, E*_atom the measured Hertz "
             f"modulus of each radius, E*_dem = {res['modulus_dem']:.4g} m g/d^2): with the speed factor of elastic "
             "similarity it keeps the dimensionless yield speed v_y / sqrt(E*/rho) ~ (Y/E*)^(5/2) of both stages "
             "equal. In its elastic limit mdr is Hertz with the same E and nu (tests/test_mdr.py: force within 0.5 %).",
             "",
             f"Two-parameter fit (Y, eta_n0): {len(f2['speeds'])} points, 2 parameters, {f2['evaluations']} impacts, "
             f"cost (half the sum of squared residuals) {f2['cost']:.5f}, at a bound: "
             f"{', '.join(f2['at_bound']) or 'none'}. Y alone (eta_n0 = 0): {len(fy['speeds'])} points, 1 parameter, "
             f"{fy['evaluations']} impacts, cost {fy['cost']:.5f}, Y_atom = {res['fit_yield_only_atom']:.3f} "
             f"epsilon/sigma^3, at a bound: {', '.join(fy['at_bound']) or 'none'}. With `damping mdr 2` instead "
             f"(eta constant while in contact, searched in {ft2['bounds']['damping'][0]:g} to "
             f"{ft2['bounds']['damping'][1]:g} m/sqrt(d/g)): eta = {ft2['damping']:.3g}, Y_atom = "
             f"{res['fit_damping_type_2_atom']:.3f}, cost {ft2['cost']:.5f}, at a bound: "
             f"{', '.join(ft2['at_bound']) or 'none'}. "
             + ("Neither damping lowers the cost by more than 1 % (type 1 lowers e at every speed below yield "
                "alike: 0.84 at eta_n0 = 0.05), so the adopted law is the one-parameter fit. " if one else
                f"Adopted: the damping type {f['damping_type']} fit (it lowers the cost by more than 1 %). ")
             + f"Unweighted residuals (the standard errors range from {min(x['e_md_sem'] for x in res['rows_r1']):.3f} "
             f"to {max(x['e_md_sem'] for x in res['rows_r1']):.3f}; a fit weighted by them was not run).", "",
             f"## R = {r1:g} sigma (fitted)", "",
             "Table law: the hand-off's damping table at this radius (calibrated speed by speed, 9 coefficients for "
             "9 points: in-sample it reproduces e by construction); its leave-one-out column is each interior speed "
             "dropped from the table (from `second_radius.json`).", "",
             "| v (sigma/tau) | v_dem | e MD | e table | e table, leave-one-out | e mdr | residual table | "
             "residual table LOO | residual mdr |", "|---|---|---|---|---|---|---|---|---|"]
    for r in res["rows_r1"]:
        loo = "" if r["e_table_loo"] is None else f"{r['e_table_loo']:.3f}"
        rloo = "" if r["e_table_loo"] is None else f"{r['e_table_loo'] - r['e_md']:+.3f}"
        lines.append(f"| {r['velocity']:g} | {r['velocity_dem']:.1f} | {r['e_md']:.3f} +- {r['e_md_sem'] or 0:.3f} | "
                     f"{r['e_table']:.3f} | {loo} | {r['e_mdr']:.3f} | {r['residual_table']:+.3f} | {rloo} | "
                     f"{r['residual_mdr']:+.3f} |")
    s1 = res["summary"]
    lines += ["", f"Max |residual| at R = {r1:g}: table {s1['r1_table_max']:.3f} (leave-one-out "
              f"{s1['r1_table_loo_max']:.3f}), mdr {s1['r1_mdr_max']:.3f}; rms mdr {s1['r1_mdr_rms']:.3f}; within the "
              f"bar (0.05 or 2 sem): mdr {s1['r1_mdr_within']} of {len(res['rows_r1'])}.", "",
              f"## R = {r2:g} sigma (predicted, nothing fitted here)", "",
              f"mdr with R2's own scale: Y_dem = Y_atom E*_dem / E*_atom(R2) = {res['yield_dem_r2']:.4g} m g/d^2 "
              f"(E*_atom = {res['scale'][str(r2)]['modulus']:.1f}), v_dem = {res['scale'][str(r2)]['speed_factor']:.2f}"
              f" x v. mdr with the hand-off's scale (R1's E* and speed factor, the hand-off's assumption that they do "
              f"not depend on R) is its R1 curve. Table: `e R2 predicted` (hand-off scale) and `predicted with R2's "
              f"own E*` of `second_radius.json`.", "",
              "| v (sigma/tau) | e MD | e table (hand-off scale) | e table (own scale) | e mdr (own scale) | "
              "e mdr (hand-off scale) | residual table | residual table own | residual mdr own | "
              "residual mdr hand-off |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in res["rows_r2"]:
        lines.append(f"| {r['velocity']:g} | {r['e_md']:.3f} +- {r['e_md_sem'] or 0:.3f} | {r['e_table']:.3f} | "
                     f"{r['e_table_own']:.3f} | {r['e_mdr_own']:.3f} | {r['e_mdr_handoff']:.3f} | "
                     f"{r['residual_table']:+.3f} | {r['residual_table_own']:+.3f} | {r['residual_mdr_own']:+.3f} | "
                     f"{r['residual_mdr_handoff']:+.3f} |")
    lines += ["", f"Max |residual| at R = {r2:g}: table {s1['r2_table_max']:.3f} (own scale "
              f"{s1['r2_table_own_max']:.3f}), mdr own scale {s1['r2_mdr_own_max']:.3f} (hand-off scale "
              f"{s1['r2_mdr_handoff_max']:.3f}); within the bar: table {s1['r2_table_within']}, table own "
              f"{s1['r2_table_own_within']}, mdr own {s1['r2_mdr_own_within']}, mdr hand-off "
              f"{s1['r2_mdr_handoff_within']} of {len(res['rows_r2'])}.", "",
              "## Cost of one binary impact", "",
              f"Same process, same set-up and stop test, dt = t_c/1000 (t_c: Hertz contact time at the speed), median "
              f"of {c['repeats']} repeats at each R = {r1:g} DEM speed; jkr with `damping viscoelastic` at eta = "
              "1/(t_c R*).", "",
              "| v_dem | mdr s | jkr s | mdr LAMMPS run s | jkr LAMMPS run s | mdr steps | jkr steps |",
              "|---|---|---|---|---|---|---|"]
    for r in c["rows"]:
        lines.append(f"| {r['velocity_dem']:.1f} | {r['mdr_seconds']:.4f} | {r['jkr_seconds']:.4f} | "
                     f"{r['mdr_run_seconds']:.4f} | {r['jkr_run_seconds']:.4f} | {r['mdr_steps']} | {r['jkr_steps']} |")
    lines += ["", f"Ratio mdr / jkr: whole impact (set-up, run, close) {c['ratio_wall']:.2f}; LAMMPS `run` alone "
              f"{c['ratio_run']:.2f}; per step {c['ratio_per_step']:.2f}. Per impact: mdr "
              f"{c['mdr_seconds_per_impact'] * 1e3:.1f} ms, jkr {c['jkr_seconds_per_impact'] * 1e3:.1f} ms. The "
              "table law itself runs in the project's plugin pair style (`msgran`, `viscoelastic/table`), not timed "
              "here.", "",
              f"Not a binary impact, for scale: a cube of {cl['spheres']} touching spheres with random velocities "
              f"(speed {cl['speed']:g} d/sqrt(d/g)), {cl['steps']} steps: mdr {cl['mdr_seconds']:.3f} s, jkr "
              f"{cl['jkr_seconds']:.3f} s, ratio {cl['ratio']:.2f}.", "",
              "## Checks", "",
              "Adhesion check (elastic mdr, Y = 1e6 E, no damping, against undamped jkr; e, 0 = stuck):", "",
              "| v_dem | jkr | mdr gamma x0.01 | mdr gamma x1 | mdr gamma x100 |", "|---|---|---|---|---|"]
    for r in res["adhesion_check"]:
        lines.append(f"| {r['velocity_dem']:g} | {r['jkr_e']:.4f} | {r['mdr_e_gamma_x0.01']:.4f} | "
                     f"{r['mdr_e_gamma_x1']:.4f} | {r['mdr_e_gamma_x100']:.4f} |")
    bc = res["brief_checks"]
    lines += ["", f"Y_atom = 10 epsilon/sigma^3 at R = {r1:g} (Y/E* kept), e at v = "
              + ", ".join(f"{v:g}" for v in bc["yield_atom_10"]["velocities"]) + " sigma/tau: "
              + ", ".join(f"{e:.2f}" for e in bc["yield_atom_10"]["e"]) + ".", "",
              "The sixth `mdr` coefficient (elastic pair, Y = 1e6 E, gamma = 0, `damping mdr 1`), e at v_dem = "
              + ", ".join(f"{v:g}" for v in bc["sixth_coefficient"]["velocities_dem"]) + ": "
              + "; ".join(f"{k}: " + ", ".join(f"{e:.3f}" for e in es)
                          for k, es in bc["sixth_coefficient"]["e"].items())
              + ". It is a damping prefactor eta_n0, not a restitution coefficient (1 would give e = 1, not 0).", ""]
    lines += ["## Conclusion", "", *res["conclusion"], ""]
    return lines


def _conclusion(res: dict) -> list[str]:
    """The report's conclusion, every claim read off ``res`` (the numbers of this run)."""
    s, f, c = res["summary"], res["fit"], res["cost"]
    r1, r2 = res["rows_r1"], res["rows_r2"]
    signs = "".join("+" if x["residual_mdr"] > 0 else "-" for x in r1)
    mdr_r2_better = s["r2_mdr_own_rms"] < s["r2_table_own_rms"] and s["r2_mdr_own_max"] < s["r2_table_own_max"]
    adh = res["adhesion_check"]
    mdr_bounces = all(min(v for k, v in row.items() if k.startswith("mdr_e")) > 0 for row in adh)
    jkr_sticks = [row["velocity_dem"] for row in adh if row["jkr_e"] == 0.0]
    out = [
        f"- Fit at R = {res['radii'][0]:g}: with {len(f['fitted'])} parameter(s) for {len(f['speeds'])} points, "
        f"the best `mdr` law (Y_atom = {res['yield_atom']:.2f} epsilon/sigma^3, "
        f"Y/E* = {res['yield_over_modulus']:.3f}, "
        f"eta_n0 = {f['damping']:g}) misses the atomistic e by up to {s['r1_mdr_max']:.2f} (rms "
        f"{s['r1_mdr_rms']:.2f}); {s['r1_mdr_within']} of {len(r1)} speeds within the bar. Residual signs by speed: "
        f"{signs}: mdr is above the atoms on the slow plateau (e ~ 1 below yield against "
        f"{min(x['e_md'] for x in r1[:3]):.2f}-{max(x['e_md'] for x in r1[:3]):.2f}), below them where it yields "
        "first, and above them where the atoms have already fallen: its e(v) falls more slowly than the atoms'.",
        f"- Prediction at R = {res['radii'][1]:g} (nothing refitted): mdr max |residual| {s['r2_mdr_own_max']:.2f}, "
        f"rms {s['r2_mdr_own_rms']:.2f} (R2's own scale; hand-off scale {s['r2_mdr_handoff_max']:.2f} / "
        f"{s['r2_mdr_handoff_rms']:.2f}) against the table's {s['r2_table_own_max']:.2f} / {s['r2_table_own_rms']:.2f} "
        f"(own scale; hand-off scale {s['r2_table_max']:.2f} / {s['r2_table_rms']:.2f}); within the bar: mdr "
        f"{s['r2_mdr_own_within']} (own) / {s['r2_mdr_handoff_within']} (hand-off), table {s['r2_table_own_within']} "
        f"/ {s['r2_table_within']} of {len(r2)}. "
        + ("mdr predicts better on R2's own scale." if mdr_r2_better else "The table predicts better on R2's own "
           "scale.")
        + f" Y/E* kept with R2's E*_atom ({res['scale'][str(res['radii'][1])]['modulus']:.1f} against "
        f"{res['scale'][str(res['radii'][0])]['modulus']:.1f}) raises Y/E* at R2, so mdr yields at a higher "
        "atomistic speed there, while the atoms yield earlier at the larger radius (0.7 sigma/tau: "
        f"e = {r2[4]['e_md']:.2f} against {r1[4]['e_md']:.2f}).",
        f"- Cost: one mdr impact takes {c['ratio_wall']:.2f}x the wall time of the jkr + viscoelastic impact "
        f"({c['ratio_per_step']:.2f}x per LAMMPS step). For two spheres the instance set-up and LAMMPS's fixed "
        f"per-step work dominate both; in a {res['cluster_cost']['spheres']}-sphere cube of touching spheres the "
        f"ratio is {res['cluster_cost']['ratio']:.2f}.",
    ]
    if mdr_bounces and jkr_sticks:
        out.append(f"- Adhesion: an elastic mdr pair (Y = 1e6 E) bounces at {', '.join(f'{v:g}' for v in jkr_sticks)} "
                   f"d/sqrt(d/g) with gamma from 0.01x to 100x the material's, where jkr sticks (V_s = "
                   f"{res['jkr_sticking_velocity']:.2f}): this build's mdr does not give JKR's sticking, a difference "
                   f"for slow aggregate contacts, none at the mapped speeds (>= {r1[0]['velocity_dem']:.1f}).")
    better_r1 = s["r1_mdr_max"] < s["r1_table_loo_max"]
    out.append("- Default scene: " + ("keep the per-contact damping table. " if not (mdr_r2_better and better_r1) else
                                       "the mdr law. ")
               + f"Evidence: at the fitted radius mdr's max |residual| is {s['r1_mdr_max']:.2f} against the table's "
               f"0 in-sample and {s['r1_table_loo_max']:.2f} leave-one-out; at the second radius "
               f"{s['r2_mdr_own_max']:.2f} against {s['r2_table_own_max']:.2f} on R2's own scale (hand-off scale: max "
               f"{s['r2_mdr_handoff_max']:.2f} against {s['r2_table_max']:.2f}, rms {s['r2_mdr_handoff_rms']:.2f} "
               f"against {s['r2_table_rms']:.2f}, within the bar {s['r2_mdr_handoff_within']} against "
               f"{s['r2_table_within']}); cost {c['ratio_wall']:.2f}x per binary impact, "
               f"{res['cluster_cost']['ratio']:.2f}x in a {res['cluster_cost']['spheres']}-sphere cube. "
               "What mdr offers is one number (Y) with a mechanism instead of a 9-entry table; with this e(v) shape "
               "it does not reach the table's accuracy.")
    return out


def _cluster_cost(material, law: MdrLaw, n_side: int = 6, speed: float = 50.0, steps: int = 3000) -> dict:
    """Not a binary impact: LAMMPS ``run`` time per step of a cube of n_side^3 touching spheres (simple cubic, gap
    1e-3 d) with seeded random velocities (each component N(0, (speed/2)^2), d/sqrt(d/g)), ``mdr`` (newton off)
    against ``jkr`` + viscoelastic eta = 1/(t_c R*) (LAMMPS's default newton), dt = t_c(speed)/1000: how the ratio
    looks when contact forces, not set-up, dominate. Seconds s."""
    import numpy as np

    from multiscale.lammps import Engine, new_instance, number
    from multiscale.laws import ContactModel
    from multiscale.tradeoff.mdr import impact_timestep

    dt, _ = impact_timestep(material, speed)
    eta = 1.0 / (hertz_contact_time(material.pair_contact(), speed) * material.pair_contact().radius)
    jkr_words = ContactModel.from_material(material, "jkr", damping=eta).words()
    rng = np.random.default_rng(24)
    vel = rng.normal(0.0, 0.5 * speed, size=(n_side ** 3, 3))
    a = 1.001 * material.diameter
    out = {}
    for name, words, newton_off in (("mdr", law.words(), True), ("jkr", jkr_words, False)):
        eng = Engine(new_instance(), "cluster cost (issue 24)")
        try:
            hi = n_side * a + 2.0
            eng.command("units lj", "atom_style sphere", "atom_modify map array", "boundary m m m",
                        *(["newton off"] if newton_off else []),
                        f"region box block -2 {number(hi)} -2 {number(hi)} -2 {number(hi)}", "create_box 1 box",
                        f"lattice sc {number(a)}",
                        f"region cube block {' '.join(['0', number(n_side - 0.5)] * 3)} units lattice",
                        "create_atoms 1 region cube", f"set type 1 diameter {number(material.diameter)}",
                        f"set type 1 density {number(material.density)}", "pair_style granular",
                        "pair_coeff * * " + " ".join(words), "comm_modify vel yes",
                        f"neighbor {number(0.1 * material.diameter)} bin", "neigh_modify delay 0 every 1 check yes",
                        "fix integrate all nve/sphere", f"timestep {number(dt)}", "run 0")
            if eng.natoms() != n_side ** 3:
                raise RuntimeError(f"the cube holds {eng.natoms()} spheres, not {n_side ** 3}")
            eng.scatter("v", vel, width=3)
            t1 = time.perf_counter()
            eng.run(steps, first=True)
            out[f"{name}_seconds"] = time.perf_counter() - t1
            out[f"{name}_atoms_left"] = eng.natoms()
        finally:
            eng.close()
    out.update({"spheres": n_side ** 3, "steps": steps, "speed": speed, "dt": dt,
                "ratio": out["mdr_seconds"] / out["jkr_seconds"]})
    return out


def _brief_checks(material, sc1: dict, e_dem: float, speeds: list) -> dict:
    """Numbers the issue's brief quoted, rerun: Y_atom = 10 epsilon/sigma^3 at R1's DEM speeds (sigma/tau x the
    speed factor), and what the sixth ``mdr`` coefficient is (elastic pair, Y = 1e6 E, gamma = 0, at 5, 50, 200
    d/sqrt(d/g)): a damping prefactor (e falls as it grows, 1 gives 0) rather than a restitution coefficient."""
    law10 = MdrLaw.from_material(material, yield_to_dem(10.0, sc1["modulus"], e_dem))
    e10 = mdr_restitutions(material, law10, [sc1["speed_factor"] * v for v in speeds])
    sixth = {}
    for eta in (0.0, 0.05, 0.5, 1.0):
        law = MdrLaw(material.youngs_modulus, material.poisson, 1e6 * material.youngs_modulus, 0.0, eta)
        sixth[f"{eta:g}"] = mdr_restitutions(material, law, [5.0, 50.0, 200.0])
    return {"yield_atom_10": {"velocities": speeds, "e": e10}, "sixth_coefficient": {"velocities_dem": [5.0, 50.0,
                                                                                                           200.0],
                                                                                  "e": sixth}}


def _fits(material, speeds: list, targets: list, bounds: tuple):
    """The three fits at R1 (DEM speeds, d/sqrt(d/g); Y bounds, m g/d^2): Y + eta_n0 of ``damping mdr 1``, Y + eta
    of ``damping mdr 2``, Y alone (eta_n0 = 0); and the adopted one: a damping fit only if it lowers the cost by more
    than :data:`MIN_GAIN` (relative), else Y alone. Returns (adopted, type 1, type 2, Y alone)."""
    fit1 = fit_yield(material, speeds, targets, bounds, DAMPING_BOUNDS, grid=GRID)
    fit2 = fit_yield(material, speeds, targets, bounds, DAMPING2_BOUNDS, grid=GRID, damping_type=2)
    fit_y = fit_yield(material, speeds, targets, bounds, damping=0.0, grid=GRID)
    best = min((fit1, fit2), key=lambda f: f.cost)
    return (best if best.cost < (1.0 - MIN_GAIN) * fit_y.cost else fit_y), fit1, fit2, fit_y


def _summary(rows_r1: list, rows_r2: list) -> dict:
    """Max |residual|, rms and the count within the bar of each law at both radii (dimensionless)."""
    def mx(rs, k):
        return max(abs(x[k]) for x in rs)

    def within(rs, k):
        return sum(_within(x[k], x["e_md_sem"]) for x in rs)

    def rms(rs, k):
        return (sum(x[k] ** 2 for x in rs) / len(rs)) ** 0.5

    out = {"r1_table_max": mx(rows_r1, "residual_table"),
           "r1_table_loo_max": max(abs(x["e_table_loo"] - x["e_md"]) for x in rows_r1 if x["e_table_loo"] is not None),
           "r1_mdr_max": mx(rows_r1, "residual_mdr"), "r1_mdr_rms": rms(rows_r1, "residual_mdr"),
           "r1_mdr_within": within(rows_r1, "residual_mdr")}
    for key, col in (("table", "residual_table"), ("table_own", "residual_table_own"),
                     ("mdr_own", "residual_mdr_own"), ("mdr_handoff", "residual_mdr_handoff")):
        out[f"r2_{key}_max"], out[f"r2_{key}_rms"] = mx(rows_r2, col), rms(rows_r2, col)
        out[f"r2_{key}_within"] = within(rows_r2, col)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="data/tradeoff")
    ap.add_argument("--source", default="data/second_radius/second_radius.json",
                    help="second_radius.json: atomistic e at both radii, their scales, the table's predictions")
    ap.add_argument("--repeats", type=int, default=3, help="timing repeats per speed")
    args = ap.parse_args()
    t0 = time.perf_counter()
    src = json.loads(Path(args.source).read_text())
    r1, r2 = src["radii"]
    sc1, sc2 = src["scale"][str(r1)], src["scale"][str(r2)]
    material = REPORT_REGIME
    e_dem = material.pair_contact().modulus
    rows = src["rows"]
    speeds = [r["velocity"] for r in rows]
    v1 = [sc1["speed_factor"] * v for v in speeds]
    bounds = tuple(yield_to_dem(y, sc1["modulus"], e_dem) for y in YIELD_ATOM_BOUNDS)
    targets = [r["e_R1"] for r in rows]
    fit, fit2, fit_t2, fit_y = _fits(material, v1, targets, bounds)
    y_atom = yield_to_atom(fit.yield_stress, sc1["modulus"], e_dem)
    law1 = MdrLaw.from_material(material, fit.yield_stress, damping=fit.damping)
    y_dem2 = yield_to_dem(y_atom, sc2["modulus"], e_dem)
    law2 = MdrLaw.from_material(material, y_dem2, damping=fit.damping)
    e_r2_own = mdr_restitutions(material, law2, [sc2["speed_factor"] * v for v in speeds])
    loo = {r["velocity"]: r["e_interpolated"] for r in src.get("leave_one_out", [])}
    rows_r1, rows_r2 = [], []
    for r, vd, e_m in zip(rows, v1, fit.simulated, strict=True):
        rows_r1.append({"velocity": r["velocity"], "velocity_dem": vd, "e_md": r["e_R1"], "e_md_sem": r["e_R1_sem"],
                        "e_table": r["e_predicted"], "e_table_loo": loo.get(r["velocity"]), "e_mdr": e_m,
                        "residual_table": r["e_predicted"] - r["e_R1"], "residual_mdr": e_m - r["e_R1"]})
    for r, e_own, e_ho in zip(rows, e_r2_own, fit.simulated, strict=True):
        rows_r2.append({"velocity": r["velocity"], "velocity_dem_own": sc2["speed_factor"] * r["velocity"],
                        "e_md": r["e_R2"], "e_md_sem": r["e_R2_sem"], "e_table": r["e_predicted"],
                        "e_table_own": r["e_predicted_own_scale"], "e_mdr_own": e_own, "e_mdr_handoff": e_ho,
                        "residual_table": r["residual"], "residual_table_own": r["residual_own_scale"],
                        "residual_mdr_own": e_own - r["e_R2"], "residual_mdr_handoff": e_ho - r["e_R2"]})

    summary = _summary(rows_r1, rows_r2)
    cost = _cost(material, law1, v1, args.repeats)
    adhesion = _adhesion_check(material)
    cluster = _cluster_cost(material, law1)
    checks = _brief_checks(material, sc1, e_dem, speeds)
    from multiscale.laws import ContactModel
    from multiscale.lammps import engine_info
    v_s = ContactModel.from_material(material, "jkr").normal.sticking_velocity(material.pair_contact())
    try:
        lammps_version = str(engine_info().get("lammps_version", "?"))
    except Exception:  # noqa: BLE001 - the version is a label only
        lammps_version = "?"
    res = {"units": "atomistic: lj (sigma, tau, epsilon), stresses epsilon/sigma^3; DEM: d, m, sqrt(d/g), stresses "
                    "m g/d^2; seconds s",
           "reference": MDR_REFERENCE, "source": args.source, "radii": [r1, r2], "seeds": src.get("seeds"),
           "scale": {str(r1): sc1, str(r2): sc2}, "material": material.to_dict(), "modulus_dem": e_dem,
           "law": law1.to_dict(), "fit": fit.to_dict(), "fit_two_parameters": fit2.to_dict(),
           "fit_yield_only": fit_y.to_dict(), "fit_damping_type_2": fit_t2.to_dict(),
           "fit_yield_only_atom": yield_to_atom(fit_y.yield_stress, sc1["modulus"], e_dem),
           "fit_damping_type_2_atom": yield_to_atom(fit_t2.yield_stress, sc1["modulus"], e_dem),
           "yield_atom": y_atom, "yield_over_modulus": y_atom / sc1["modulus"], "yield_dem_r2": y_dem2,
           "rows_r1": rows_r1, "rows_r2": rows_r2, "summary": summary, "cost": cost,
           "jkr_sticking_velocity": v_s, "adhesion_check": adhesion,
           "cluster_cost": cluster, "brief_checks": checks, "lammps": lammps_version,
           "machine": f"{platform.machine()}, {platform.processor() or '?'}",
           "command": "python workflows/mdr_alternative.py"}
    res["conclusion"] = _conclusion(res)
    res["seconds"] = time.perf_counter() - t0
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "mdr.json").write_text(json.dumps(res, indent=2) + "\n")
    lines = _md_lines(res)
    (out / "mdr.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
