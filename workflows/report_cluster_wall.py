"""The report's cluster-wall study at its own scale (its section 3.3, Figure 8, eqs. 22-23), no bridge (issue 15).

    python workflows/report_cluster_wall.py [--clusters 20] [--between-clusters 10] [--out data/cluster_wall]
        [--parts finite,sensitivity,between,campaign] [--workers 2]

The scene is ``data/scenes/report_cluster_wall.toml`` (read here): 4,096 spheres, Df 2.05, the report regime
(gamma/k_n = 5e-5, eta_n = 50, mu = 0.5), a wall without adhesion, v = 0.1, 1, 100 d/sqrt(d/g), at the step the
scene chooses from the time-to-answer benchmark (t_c/15). Four parts, each resumable under ``--out`` (a rerun with
all runs on disk only analyses):

- ``campaign/``: ``--clusters`` random aggregates per speed (seeds 1 ..), a campaign of
  :func:`multiscale.mesoscale.campaign.run_campaign` (its ``statistics.json`` has the Clauset alpha object per speed);
- ``between/``: the speeds the scene adds between the report's (``between_velocities``, ``between_clusters``
  aggregates each unless ``--between-clusters``), for the alpha(v) laws (power law in v, linear in ln v);
- ``finite_size/N256``, ``N1024``: the same at v = 1 with 256 and 1,024 spheres (20 clusters), against 4,096;
- ``sensitivity.json``: what the report leaves open (kf, rolling/twisting resistance, aggregation algorithm), one
  change at a time on 1,024 spheres at v = 1 (``SENSITIVITY_CLUSTERS`` aggregates, the same seeds per setting);
- ``bridged/`` (only when named, with ``--params HANDOFF``): what the atoms predict, the campaign's aggregates
  (seeds 1 .. ``--bridged-clusters``) and wall with the hand-off's contact law in place of the report regime;
  ``bridged.md`` / ``bridged.json`` set it beside the ``campaign/`` runs of the same seeds (issue 26).

Then ``report.md``, ``alpha_v.png`` (alpha at every speed, both weighted laws) and ``figure8.png`` (ejected-size
fractions, mean +- std over the clusters that ejected any, as the report's Figure 8: (a) all sizes, (b) close-up
of the small ones).
DEM reduced units throughout (d = 1, m = 1, time sqrt(d/g)).
"""
from __future__ import annotations

import argparse
import json
import platform
import time
import tomllib
from pathlib import Path

import numpy as np
from scipy.stats import ks_2samp

from multiscale.mesoscale.aggregate import generate
from multiscale.mesoscale.campaign import run_campaign
from multiscale.mesoscale.campaign_verify import run_files
from multiscale.laws import ContactModel, Rolling, Twisting
from multiscale.mesoscale.contact_law import REPORT_DAMPING, REPORT_FRICTION, bond_overlap
from multiscale.mesoscale.ensemble import ALPHA_BOOTSTRAP_SEED, fit_alpha, speed_statistics
from multiscale.mesoscale.impact import throw
from multiscale.mesoscale.material import REPORT_REGIME
from multiscale.statistics import fit_power_law_clauset
from multiscale.plots import plot_alpha, plot_size_distribution, save
from multiscale.runner import Runner

SCENE = Path(__file__).resolve().parents[1] / "data" / "scenes" / "report_cluster_wall.toml"
#: The report's alpha at v = 1 (its eq. 22 with the normalisation it proposes) and its exponent of alpha ~ v^b.
REPORT_ALPHA, REPORT_B = 2.5, 0.3
FINITE_SIZES, FINITE_SIZE_CLUSTERS = (256, 1024), 20
SENSITIVITY_N, SENSITIVITY_CLUSTERS, SENSITIVITY_SPEED = 1024, 10, 1.0
#: Mild rolling and twisting resistance for the sensitivity runs (sds; stiffness m g/d resp. m g d, damping,
#: friction): the values the contact-model tests run stably at the report regime's step.
ROLLING, TWISTING = Rolling(1000.0, 10.0, 0.1), Twisting("sds", 1000.0, 10.0, 0.1)
#: One change at a time from the scene: (label, aggregate kwargs, law kwargs).
SENSITIVITY = (("scene (pca, kf 1.3, no rolling)", {}, {}),
               ("kf 1.8", {"prefactor": 1.8}, {}),
               ("cca aggregation", {"method": "cca"}, {}),
               ("rolling + twisting sds", {}, {"rolling": ROLLING, "twisting": TWISTING}))


def load_study_scene(path: Path = SCENE) -> dict:
    """The study's settings from its TOML scene (sections [mesoscale], [physics], [integration])."""
    with open(path, "rb") as fh:
        s = tomllib.load(fh)
    m, p, i = s["mesoscale"], s["physics"], s["integration"]
    if p.get("friction") != REPORT_FRICTION or p.get("damping") != REPORT_DAMPING or p.get("wall_adhesion"):
        raise SystemExit(f"{path}: the report regime has friction {REPORT_FRICTION}, damping {REPORT_DAMPING} and "
                         "a wall without adhesion")
    return dict(n=m["spheres"], velocities=list(m["velocities"]), between=list(m.get("between_velocities", [])),
                between_clusters=m.get("between_clusters"), fractal_dimension=m["fractal_dimension"],
                prefactor=m["prefactor"], method=m["method"], contact_fraction=i["contact_fraction"])


def _campaign(scene: dict, n: int, clusters: int, velocities: list, out: Path, workers: int, params=None):
    # the committed runs were made by earlier code: analysed as they are (new runs use the code of today)
    return run_campaign(n, clusters, velocities, out, params=params, workers=workers, wall_adhesion=False,
                        progress=False, reuse_other_code=True,
                        fractal_dimension=scene["fractal_dimension"], prefactor=scene["prefactor"],
                        method=scene["method"], contact_fraction=scene["contact_fraction"])


def _sensitivity_run(spec: dict) -> dict:
    """Worker: one aggregate of the sensitivity study thrown once (fresh process)."""
    agg = dict(prefactor=spec["prefactor"], method=spec["method"]) | spec["aggregate"]
    law = ContactModel.from_material(REPORT_REGIME, damping=REPORT_DAMPING, friction=REPORT_FRICTION,
                                     **spec["law"])
    atoms = generate(SENSITIVITY_N, spec["fractal_dimension"], agg["prefactor"], agg["method"], spec["seed"],
                     overlap=bond_overlap(REPORT_REGIME, law))
    res = throw(atoms, REPORT_REGIME, law, SENSITIVITY_SPEED, wall_adhesion=False,
                contact_fraction=spec["contact_fraction"])
    return res.to_dict() | {"seed": spec["seed"], "setting": spec["label"]}


def sensitivity(scene: dict, path: Path, workers: int) -> dict:
    """Run (or read from ``path``) the one-change-at-a-time study; returns {label: [run summaries]}."""
    if path.is_file():
        return json.loads(path.read_text())["runs"]
    runs: dict = {label: [] for label, _, _ in SENSITIVITY}
    with Runner(workers, retries=1, progress=False) as runner:
        for label, agg, law in SENSITIVITY:
            for seed in range(1, SENSITIVITY_CLUSTERS + 1):
                spec = dict(scene, label=label, aggregate=agg, law=law, seed=seed)
                runner.submit((label, seed), _sensitivity_run, spec)
        for outcome in runner:
            if not outcome.ok:
                raise SystemExit(f"sensitivity run {outcome.key} failed: {outcome.error}")
            runs[outcome.key[0]].append(outcome.value)
    for label in runs:
        runs[label].sort(key=lambda r: r["seed"])
    path.write_text(json.dumps({"units": "dem_reduced", "n": SENSITIVITY_N, "velocity": SENSITIVITY_SPEED,
                                "runs": runs}, indent=1))
    return runs


def _ks(a: list, b: list) -> str:
    if not a or not b:
        return "-"
    r = ks_2samp(a, b)
    return f"{r.statistic:.3f} (p {r.pvalue:.2f})"


def _lr(test: dict | None) -> str:
    """A likelihood-ratio test in words (positive R favours the power law)."""
    if not test:
        return "not possible"
    return f"R = {test['ratio']:.3g} (p {test['p_value']:.2g})"


def _stats_row(label: str, st: dict, ref: dict | None = None) -> str:
    p, a = st["outcome_probability"], st["alpha"]
    alpha = "no fit" if a["value"] is None else \
        f"{a['value']:.2f} [{a['ci'][0]:.2f}, {a['ci'][1]:.2f}] on sizes {a['x_min']}-{a['x_max']}"
    ks = "-" if ref is None else _ks(st["_pooled"], ref["_pooled"])
    std = st["shattering_std"] if st["shattering_std"] is not None else float("nan")
    return (f"| {label} | {st['runs']} | {p['stick']:.2f} | {p['bounce']:.2f} | {p['break-up']:.2f} | "
            f"{st['shattering_mean']:.4f} +- {std:.4f} | {st['ejected_fragments']} | {alpha} | {ks} |")


def _with_pool(runs: list) -> dict:
    st = speed_statistics(runs)
    st["_pooled"] = [s for r in runs for s in r["ejected_sizes"]]
    st["_unsettled"] = sum(not r["settled"] for r in runs)  # stopped at max_time: counted as they stood then
    return st


#: The parts ``--parts`` may name.
PARTS = ("finite", "sensitivity", "between", "campaign", "bridged")

HEADER = ["| case | runs | P(stick) | P(bounce) | P(break-up) | shattering (mean +- std) | ejected | "
          "alpha [95 % CI] (Clauset) | KS of ejected sizes vs first row |", "|---|---|---|---|---|---|---|---|---|"]


def _fractions(st: dict, upto: int = 10) -> list[str]:
    """``size: mean +- std`` of the ejected-size fractions up to ``upto``, sizes that occur only."""
    if not st["ejected_fragments"]:
        return []
    return [f"{s}: {m:.4f} +- {e:.4f}" for s, m, e in zip(st["sizes"], st["fraction_mean"], st["fraction_std"],
                                                          strict=True) if s <= upto and m > 0]


def _law(fit: dict | None) -> str:
    """One weighted alpha(v) model in words: parameters +- standard errors, chi^2/dof and its p."""
    if not fit or fit.get("parameters") is None:
        return "no fit" + (f" ({fit['note']})" if fit and fit.get("note") else "")
    pars = ", ".join(f"{k} = {v:.3g} +- {fit['stderr'][k]:.2g}" if fit["stderr"].get(k) is not None else
                     f"{k} = {v:.3g}" for k, v in fit["parameters"].items())
    chi = f"chi^2 {fit['chi2']:.3g} for {fit['dof']} dof" + (f" (p {fit['chi2_p']:.2g})" if fit["chi2_p"] is not None
                                                              else "")
    return f"{fit['formula']}: {pars}; {chi} on {fit['points']} points" + (f"; {fit['note']}" if fit["note"] else "")


def _two_sizes(alpha: dict) -> bool:
    """Whether a Clauset fit spans two sizes only (alpha is then the log of their count ratio, no test)."""
    return alpha.get("value") is not None and alpha["x_max"] - alpha["x_min"] < 2


def _without_main_bodies(pooled: list, n: int) -> str:
    """The Clauset alpha of the ejected sizes up to n/2 (bouncing main bodies left out), in words."""
    small = [s for s in pooled if s <= n / 2]
    if len(small) == len(pooled):
        return "same (no ejected size above N/2)"
    f = fit_power_law_clauset(small, rng=ALPHA_BOOTSTRAP_SEED).to_dict()
    if f["value"] is None:
        return f"no fit: {f['reason']}"
    return (f"{f['value']:.2f} [{f['ci'][0]:.2f}, {f['ci'][1]:.2f}] on sizes {f['x_min']}-{f['x_max']}, p "
            f"{f['p_value']}" + (" (two sizes only)" if _two_sizes(f) else ""))


def alpha_of_v(by_v: dict, n: int, path: Path, between: set) -> list[str]:
    """The alpha(v) section of the report: the points (``between``: speeds not the report's), with and without
    two-size fits, both laws, a figure."""
    rows = [{"velocity": v, "alpha": st["alpha"]} for v, st in by_v.items()]
    lines = ["## alpha(v): power law in v or linear in ln v", "",
             "| v | runs (at max_time) | P(break-up) | shattering | alpha [95 % CI] (Clauset, all ejected sizes) | "
             "sizes fitted | alpha without main bodies (sizes <= N/2) |", "|---|---|---|---|---|---|---|"]
    for v, st in by_v.items():
        a = st["alpha"]
        value = "no fit" if a["value"] is None else f"{a['value']:.2f} [{a['ci'][0]:.2f}, {a['ci'][1]:.2f}]"
        sizes = "-" if a["value"] is None else f"{a['x_min']}-{a['x_max']}" + (" (two only)" if _two_sizes(a) else "")
        lines.append(f"| {v:g}{' (between)' if v in between else ''} | {st['runs']} ({st['_unsettled']}) | "
                     f"{st['outcome_probability']['break-up']:.2f} | {st['shattering_mean']:.4f} | {value} | {sizes} | "
                     f"{_without_main_bodies(st['_pooled'], n)} |")
    fits = {"every speed with an alpha": fit_alpha(rows),
            "two-size fits left out": fit_alpha([r for r in rows if not _two_sizes(r["alpha"])])}
    lines += ["", "Weighted least squares over the speeds with a bootstrap interval (sigma = half the 95 % interval / "
              "1.96; multiscale.mesoscale.ensemble.fit_alpha):", ""]
    for label, fit in fits.items():
        if fit is None:
            lines.append(f"- {label}: fewer than two speeds with an alpha, no alpha(v) fit")
            continue
        lines += [f"- {label}, power law: {_law(fit['power_law'])}",
                  f"- {label}, log-linear: {_law(fit['log_linear'])}"]
    lines += ["", f"The report: alpha ~ v^{REPORT_B} (from its three speeds, alpha = {REPORT_ALPHA} at v = 1).", "",
              "![alpha(v)](alpha_v.png)", ""]
    fig = plot_alpha(rows)
    if fig is not None:
        ax, grid = fig.axes[0], np.geomspace(min(by_v), max(by_v), 100)
        fit = fits["every speed with an alpha"] or {}
        for name, model, style in (("power_law", lambda v, A, b: A * v ** b, "-"),
                                   ("log_linear", lambda v, c0, c1: c0 + c1 * np.log(v), "--")):
            if (fit.get(name) or {}).get("parameters"):
                ax.plot(grid, model(grid, *fit[name]["parameters"].values()), style, label=fit[name]["formula"])
        ax.legend(fontsize=8)
        save(fig, path)
    return lines


def _windows(st: dict) -> str:
    """alpha_report [95 % CI, runs resampled] of each window of ``speed_statistics``, in words."""
    out = []
    for w in st.get("report_estimator") or []:
        lo, hi = w["sizes"]
        out.append(f"{lo}-{hi}: " + ("-" if w["value"] is None else
                                     f"{w['value']:.2f} [{w['ci'][0]:.2f}, {w['ci'][1]:.2f}]"))
    return "; ".join(out) or "-"


def bridged_report(out: Path, scene: dict, runs: list, regime: list, handoff: str) -> str:
    """``bridged.md`` and ``bridged.json``: the bridged contact's runs per speed beside the report regime's
    ``regime`` runs of the same seeds (KS of ejected sizes against them) and of all seeds on disk."""
    seeds = {r["seed"] for r in runs}
    lines = ["# What the atoms predict: the report's study with the bridged contact (issue 26)", "",
             f"`python workflows/report_cluster_wall.py --parts bridged --params HANDOFF` on "
             f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}; hand-off `{handoff}`. The campaign's aggregates "
             f"(4,096 spheres, Df {scene['fractal_dimension']}, kf {scene['prefactor']}, {scene['method']}; bond "
             "overlap of each law) and wall (no adhesion), step t_c/"
             f"{1 / scene['contact_fraction']:.0f}; only the sphere contact law changes. DEM reduced units. "
             "Intervals resample runs (clusters).", "", *HEADER, ]
    table = {}
    for v in sorted({r["velocity"] for r in runs}):
        mine = [r for r in runs if r["velocity"] == v]
        if not mine:
            continue
        same = [r for r in regime if r["velocity"] == v and r["seed"] in seeds]
        every = [r for r in regime if r["velocity"] == v]
        st, ref = _with_pool(mine), _with_pool(same) if same else None
        if ref is not None:
            lines.append(_stats_row(f"v = {v:g}, report regime, the same seeds", ref))
        lines.append(_stats_row(f"v = {v:g}, bridged contact", st, ref))
        table[v] = {"bridged": st, "regime_same_seeds": ref, "regime_all": _with_pool(every) if every else None}
    lines += ["", "alpha_report (the report's Figure 8 estimator, sizes lo-hi) per speed:", ""]
    for v, rows in table.items():
        for label, st in rows.items():
            if st is not None:
                lines.append(f"- v = {v:g}, {label.replace('_', ' ')} ({st['runs']} runs): {_windows(st)}")
    text = "\n".join(lines) + "\n"
    (out / "bridged.md").write_text(text)
    doc = {str(v): {k: ({x: y for x, y in st.items() if not x.startswith("_")} if st else None)
                    for k, st in rows.items()} for v, rows in table.items()}
    (out / "bridged.json").write_text(json.dumps({"units": "dem_reduced", "handoff": handoff, "speeds": doc},
                                                 indent=1) + "\n")
    return text


def report(out: Path, scene: dict, camp, finite: dict, sens: dict, wall: float, between: list) -> str:
    """``report.md``: the campaign per speed, alpha(v) with the speeds ``between`` (run summaries) the report's,
    alpha(1) against 2.5, finite sizes, sensitivity."""
    lines = ["# The report's cluster-wall study at 4,096 spheres (issue 15)", "",
             f"Produced by `python workflows/report_cluster_wall.py` on "
             f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())} ({platform.machine()}, Python "
             f"{platform.python_version()}); this invocation {wall:.0f} s. Scene: "
             f"`data/scenes/report_cluster_wall.toml` (why each choice: there). DEM reduced units.", "",
             "## Per speed (Figure 8 form: fraction of ejected clusters of size N, mean +- std over the clusters "
             "that ejected any)", "",
             *HEADER]
    by_v = {v: _with_pool([r for r in camp.runs if r["velocity"] == v]) for v in scene["velocities"]}
    for v, st in by_v.items():
        lines.append(_stats_row(f"v = {v:g}", st))
    lines += [""]
    for v, st in by_v.items():
        if st["alpha"]["value"] is None:
            lines.append(f"- v = {v:g}, no alpha: {st['alpha']['reason']}")
        elif st["alpha"].get("note"):
            lines.append(f"- v = {v:g}, alpha: {st['alpha']['note']}")
        lines.append(f"- v = {v:g}: ejected fractions of the sizes up to 10 that occur: "
                     + (", ".join(_fractions(st)) or "nothing ejected"))
    every_v = {v: _with_pool([r for r in camp.runs + between if r["velocity"] == v])
               for v in sorted({r["velocity"] for r in camp.runs + between})}
    lines += ["", *alpha_of_v(every_v, scene["n"], out / "alpha_v.png", set(scene["between"]))]
    a1 = by_v.get(1.0, {}).get("alpha", {})
    lines += ["", "## alpha(v = 1) against the report's 2.5", "",
              (f"Clauset fit: alpha = {a1['value']:.3f}, 95 % bootstrap CI [{a1['ci'][0]:.3f}, {a1['ci'][1]:.3f}], "
               f"x_min {a1['x_min']}, x_max {a1['x_max']}, {a1['n_fragments_fitted']} of {a1['n_fragments']} "
               f"fragments fitted, bootstrap goodness-of-fit p {a1['p_value']}; likelihood ratio against a lognormal "
               f"{_lr(a1['vs_lognormal'])}, against an exponential {_lr(a1['vs_exponential'])}."
               if a1.get("value") is not None else f"No fit at v = 1: {a1.get('reason')}"),
              f"The report: alpha = {REPORT_ALPHA} at v = 1 and alpha ~ v^{REPORT_B}.", "",
              "## Finite size at v = 1 (same parameters)", "", *HEADER]
    ref = None
    for n in sorted(finite):
        st = _with_pool([r for r in finite[n] if r["velocity"] == 1.0])
        lines.append(_stats_row(f"N = {n}", st, ref))
        ref = ref or st
    lines += ["", f"## Sensitivity to what the report leaves open (N = {SENSITIVITY_N}, v = {SENSITIVITY_SPEED:g},"
              f" {SENSITIVITY_CLUSTERS} aggregates, seeds 1-{SENSITIVITY_CLUSTERS} per setting)", "", *HEADER]
    ref = None
    for label, runs in sens.items():
        st = _with_pool(runs)
        lines.append(_stats_row(label, st, ref))
        ref = ref or st
    lines += ["", "![Figure 8](figure8.png)", ""]
    text = "\n".join(lines) + "\n"
    (out / "report.md").write_text(text)
    plot_size_distribution([{k: v for k, v in st.items() if k != "_pooled"} for st in by_v.values()],
                           out / "figure8.png", closeup=20)
    return text


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--clusters", type=int, default=20)
    ap.add_argument("--out", default="data/cluster_wall")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--parts", default="finite,sensitivity,between,campaign",
                    help="which parts to run (the report is written with the campaign)")
    ap.add_argument("--between-clusters", type=int, default=None,
                    help="aggregates per speed between the report's (default: the scene's between_clusters)")
    ap.add_argument("--params", default=None, help="hand-off of the bridged contact (the part 'bridged' only)")
    ap.add_argument("--bridged-clusters", type=int, default=10, help="aggregates per speed of the part 'bridged'")
    ap.add_argument("--bridged-velocities", default=None,
                    help="comma-separated speeds (d/sqrt(d/g)) of the part 'bridged' (default: the scene's)")
    args = ap.parse_args()
    unknown = set(args.parts.split(",")) - set(PARTS)
    if unknown:
        ap.error(f"--parts: unknown {', '.join(sorted(unknown))}; choose from {', '.join(PARTS)}")
    if "bridged" in args.parts.split(",") and not args.params:
        ap.error("--parts bridged needs --params HANDOFF (the hand-off of the bridged contact)")
    if args.bridged_clusters < 1:
        ap.error(f"--bridged-clusters must be >= 1, got {args.bridged_clusters}")
    try:
        bridged_speeds = None if args.bridged_velocities is None else \
            [float(v) for v in args.bridged_velocities.split(",")]
    except ValueError:
        ap.error(f"--bridged-velocities: comma-separated numbers, got {args.bridged_velocities!r}")
    t0, out, scene, parts = time.perf_counter(), Path(args.out), load_study_scene(), args.parts.split(",")
    out.mkdir(parents=True, exist_ok=True)
    finite = {}
    if "finite" in parts:
        for n in FINITE_SIZES:
            finite[n] = _campaign(scene, n, FINITE_SIZE_CLUSTERS, [1.0], out / "finite_size" / f"N{n}",
                                  args.workers).runs
    sens = sensitivity(scene, out / "sensitivity.json", args.workers) if "sensitivity" in parts else {}
    between = []
    if "between" in parts and scene["between"]:
        between = _campaign(scene, scene["n"], args.between_clusters or scene["between_clusters"], scene["between"],
                            out / "between", args.workers).runs
    if "campaign" in parts:
        camp = _campaign(scene, scene["n"], args.clusters, scene["velocities"], out / "campaign", args.workers)
        finite[scene["n"]] = camp.runs
        print(report(out, scene, camp, finite, sens, time.perf_counter() - t0, between))
    if "bridged" in parts:
        speeds = scene["velocities"] if bridged_speeds is None else bridged_speeds  # run_campaign checks the range
        runs = _campaign(scene, scene["n"], args.bridged_clusters, speeds, out / "bridged", args.workers,
                         params=args.params).runs
        handoff = json.loads(Path(args.params).read_text()).get("id", "?")
        print(bridged_report(out, scene, runs, run_files(out / "campaign"), handoff))


if __name__ == "__main__":
    main()
