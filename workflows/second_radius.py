"""Does the scale mapping measured at one radius predict the e(v) measured at another? (issue 13)

    python workflows/second_radius.py [--radii 6.5,9.5] [--velocities 0.1,0.3,...] [--seeds 3]
                                      [--out data/second_radius]

Sweeps both radii (reusing what their stores hold), fits and calibrates the DEM contact on the first radius only
(``fit_dissipation``: its measured scale and its damping table), then predicts the second radius's normal e at each
swept speed with that hand-off: a real two-sphere LAMMPS impact at v_dem = speed factor x v. Under the hand-off's
assumption (elastic similarity; the dissipation has no length scale of its own) the prediction is that e(v) in
sigma/tau does not depend on the radius, and that E*_atom does not either. Writes ``second_radius.md`` and ``.json``:
the measured e at both radii, the prediction, the residual against the bar of issue 13 (0.05, or 2 standard errors),
E*_atom measured at each radius, and a leave-one-out test of the damping table between swept speeds at R1. LJ
units (sigma, sigma/tau) and DEM units (d/sqrt(d/g)) as labelled.
"""
from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

from multiscale.atomistic.sweep import run_sweep
from multiscale.bridge.calibration import law_restitution
from multiscale.bridge.chain import fit_dissipation
from multiscale.bridge.dissipation import fit_restitution
from multiscale.bridge.scale import measure_scale
from multiscale.laws import ContactModel, DampingTable
from multiscale.mesoscale.contact_law import from_handoff
from multiscale.mesoscale.material import REPORT_REGIME

DEFAULT_VELOCITIES = "0.1,0.2,0.3,0.5,0.7,1.0,1.5,2.0,3.3"


def _floats(text: str) -> list[float]:
    return [float(x) for x in text.split(",") if x.strip()]


def _predict(doc: dict, velocities: list[float], speed: float | None = None) -> list[float]:
    """The hand-off's normal e at atomistic speeds (sigma/tau), each impact with the per-contact law at its DEM
    speed; ``speed``: the speed factor ((d/sqrt(d/g)) per (sigma/tau)) to map them with, default the hand-off's
    own."""
    speed = doc["scale"]["speed"]["value"] if speed is None else speed
    material, law = from_handoff(doc, parents=False)
    out = []
    for v in velocities:
        out.append(law_restitution(material, law, speed * v)[0])
    return out


def _leave_one_out(doc: dict, fit_means: dict, sems: dict) -> list[dict]:
    """Each interior swept speed left out of the damping table: the eta interpolated from its neighbours, a real
    LAMMPS impact there, against the atomistic mean it was not calibrated on."""
    speeds = doc["parameters"]["damping_speeds"]["value"]
    etas = doc["parameters"]["damping_coefficients"]["value"]
    factor = doc["scale"]["speed"]["value"]
    rows = []
    for i in range(1, len(speeds) - 1):
        table = DampingTable(tuple(speeds[:i] + speeds[i + 1:]), tuple(etas[:i] + etas[i + 1:]))
        material, law = from_handoff(doc, parents=False)
        law = ContactModel.from_material(material, damping=table.at(speeds[i]),
                                         friction=law.tangential.friction if law.tangential else None)
        v = min(fit_means, key=lambda u: abs(u - speeds[i] / factor))  # the swept speed (exact, not round-tripped)
        e = law_restitution(material, law, speeds[i])[0]
        rows.append({"velocity": v, "e_atomistic": fit_means[v], "e_atomistic_sem": sems[v], "e_interpolated": e,
                     "residual": e - fit_means[v]})
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--radii", type=_floats, default=[6.5, 9.5], help="R1,R2 in sigma: calibrate on R1, predict R2")
    ap.add_argument("--velocities", type=_floats, default=_floats(DEFAULT_VELOCITIES), help="sigma/tau")
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--out", default="data/second_radius")
    args = ap.parse_args()
    r1, r2 = args.radii
    out = Path(args.out)
    t0 = time.perf_counter()
    sweeps = {r: run_sweep(r, args.velocities, args.seeds, out / f"sweep_R{r:g}", workers=args.workers,
                           plots=False) for r in (r1, r2)}
    handoff_path = out / f"handoff_R{r1:g}.json"
    handoff_path.unlink(missing_ok=True)  # this script's own output from an earlier run (other records, other id)
    doc = fit_dissipation(out / f"sweep_R{r1:g}", handoff_path, friction=0.5, plots=False)
    moduli = {}
    for r, sw in sweeps.items():
        chosen, _ = fit_restitution(sw.runs, key="restitution_cm")
        s = measure_scale(sw.runs, chosen.values[chosen.names.index("v_y")], REPORT_REGIME)
        moduli[r] = {"modulus": s.modulus_atomistic, "sem": s.modulus_atomistic_sem, "exponent": s.loading_exponent,
                     "speed_factor": s.speed, "v_y": chosen.values[chosen.names.index("v_y")]}
    predicted = _predict(doc, args.velocities)
    own_scale = _predict(doc, args.velocities, moduli[r2]["speed_factor"])  # R2's own measured E*, R1's table
    rows = []
    for v, e_pred, e_own in zip(args.velocities, predicted, own_scale, strict=True):
        row1 = next(r for r in sweeps[r1].table if r["velocity"] == v)
        row2 = next(r for r in sweeps[r2].table if r["velocity"] == v)
        sem = row2["restitution_cm_sem"] or 0.0
        rows.append({"velocity": v, "e_R1": row1["restitution_cm_mean"], "e_R1_sem": row1["restitution_cm_sem"],
                     "e_R2": row2["restitution_cm_mean"], "e_R2_sem": row2["restitution_cm_sem"],
                     "e_predicted": e_pred, "residual": e_pred - row2["restitution_cm_mean"],
                     "within_bar": abs(e_pred - row2["restitution_cm_mean"]) <= max(0.05, 2 * sem),
                     "e_predicted_own_scale": e_own, "residual_own_scale": e_own - row2["restitution_cm_mean"]})
    means = {r["velocity"]: r["restitution_cm_mean"] for r in sweeps[r1].table}
    sems = {r["velocity"]: r["restitution_cm_sem"] for r in sweeps[r1].table}
    loo = _leave_one_out(doc, means, sems)
    reused = {r: f"{sw.reused} of {sw.reused + sw.ran}" for r, sw in sweeps.items()}
    result = {"units": "lj (sigma, tau, epsilon); DEM speeds d/sqrt(d/g); seconds s",
              "radii": [r1, r2], "seeds": args.seeds, "rows": rows, "collisions_reused": reused, "scale": moduli,
              "leave_one_out": loo,
              "handoff": doc["id"],
              "seconds": time.perf_counter() - t0, "machine": f"{platform.machine()}, {platform.processor() or '?'}",
              "command": "python workflows/second_radius.py"}
    (out / "second_radius.json").write_text(json.dumps(result, indent=2) + "\n")
    lines = [f"# Second radius: calibrated at R = {r1:g}, predicted at R = {r2:g} sigma", "",
             f"{args.seeds} seeds per speed; {result['seconds']:.0f} s on {result['machine']} (collisions reused from "
             f"the stores: {', '.join(f'R = {r:g}: {n}' for r, n in reused.items())}). Normal (centre-of-mass) e; "
             "prediction: the R1 hand-off's DEM contact at v_dem = speed factor x v (real LAMMPS impacts).", "",
             "| v (sigma/tau) | e R1 | e R2 (measured) | e R2 predicted | residual | within 0.05 or 2 sem | "
             "predicted with R2's own E* | residual |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['velocity']:g} | {r['e_R1']:.3f} | {r['e_R2']:.3f} +- {r['e_R2_sem'] or 0:.3f} | "
                     f"{r['e_predicted']:.3f} | {r['residual']:+.3f} | {'yes' if r['within_bar'] else 'no'} | "
                     f"{r['e_predicted_own_scale']:.3f} | {r['residual_own_scale']:+.3f} |")
    lines += ["", "| R (sigma) | E*_atom (epsilon/sigma^3) | loading exponent | speed factor | v_y (sigma/tau) |",
              "|---|---|---|---|---|"]
    for r, m in moduli.items():
        lines.append(f"| {r:g} | {m['modulus']:.1f} +- {m['sem'] or 0:.1f} | {m['exponent']:.2f} | "
                     f"{m['speed_factor']:.2f} | {m['v_y']:.3f} |")
    lines += ["", f"Leave one out at R = {r1:g}: each interior speed dropped from the damping table, eta interpolated "
              "from its neighbours (log-linear), a real impact there:", "",
              "| v (sigma/tau) | e atomistic | e interpolated | residual |", "|---|---|---|---|"]
    for r in loo:
        lines.append(f"| {r['velocity']:g} | {r['e_atomistic']:.3f} +- {r['e_atomistic_sem'] or 0:.3f} | "
                     f"{r['e_interpolated']:.3f} | {r['residual']:+.3f} |")
    (out / "second_radius.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
