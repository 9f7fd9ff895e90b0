"""The study's written outputs: ``tradeoff.md`` and ``tradeoff.png`` from a study result, and the machine line."""
from __future__ import annotations

import datetime
import os
import platform
from pathlib import Path

from .. import __version__
from ..io import write_atomic
from ..lammps import engine_info
from ..plots import canvas, no_minor_labels, save

#: Resolution of the four-panel figure, dots per inch.
PLOT_DPI = 110

def _f(x, fmt=".3g"):
    return "-" if x is None else format(x, fmt)


def _atomistic_lines(t: dict, plan: dict) -> list[str]:
    """The atomistic time-step and radius tables (LJ units)."""
    lines = []
    dt_ref = min(plan["dt_values"])
    for r in t["atomistic_dt"]:
        lines.append(f"| {r['velocity']:g} | {r['dt']:g}{' (ref)' if r['dt'] == dt_ref else ''} | "
                     f"{r['particle_steps']:.3g} | {r['wall_seconds']:.2f} | {r['max_drift']:.2g} | "
                     f"{r['reliable']}/{r['seeds']} | {r['restitution']:.3f} | {r['d_restitution_mean']:.3f} / "
                     f"{r['d_restitution_max']:.3f} | {_f(r['seed_std'], '.3f')} |")
    lines += ["", f"## Atomistic particle radius (v_coll = {plan['radius_speed']:g}, dt = 0.005, "
                  f"{plan['thermostat_steps']} NVT steps, {plan['seeds']} seeds)", "",
              "| R (sigma) | atoms (both particles) | particle-steps | wall s | max drift | e (mean +- sem) | "
              "abs(e - e_ref) | its sigma |", "|---|---|---|---|---|---|---|---|"]
    r_ref = max(plan["radii"])
    for r in t["atomistic_radius"]:
        lines.append(f"| {r['radius']:g}{' (ref)' if r['radius'] == r_ref else ''} | {r['n_atoms']} | "
                     f"{r['particle_steps']:.3g} | {r['wall_seconds']:.1f} | {r['max_drift']:.2g} | "
                     f"{r['restitution']:.3f} +- {_f(r['sem'], '.3f')} | {r['d_restitution']:.3f} | "
                     f"{_f(r['d_sigma'], '.3f')} |")
    return lines


def _mesoscale_lines(t: dict, plan: dict) -> list[str]:
    """The mesoscale tables: one contact's time step, the knobs, the ensemble size (DEM reduced units)."""
    lines = []
    lines += ["", "## Mesoscale time step on one contact (report regime, damping 50; a sphere on the wall and two "
                  "spheres head-on, the contact starting at 5 phases of the step grid)", "",
              "| v | contact | dt / t_c | steps per t_c | e (mean of 5) | spread of e | abs(e - e_ref) |",
              "|---|---|---|---|---|---|---|"]
    for r in t.get("binary_dt", []):
        ref = " (ref)" if r["dt_fraction"] == min(plan["dt_fractions"]) else ""
        lines.append(f"| {r['velocity']:g} | {'wall' if r['wall'] else 'pair'} | {r['dt_fraction']:g}{ref} | "
                     f"{r['steps_per_contact']:.0f} | {r['restitution']:.4f} | {r['spread']:.4f} | "
                     f"{r['d_restitution']:.4f} |")
    lines += ["", f"## Mesoscale knobs ({plan['n']} spheres, Df 2.05, report regime, damping 50, friction 0.5; "
                  f"the same {plan['clusters']} aggregates per setting)", "",
              "KS: two-sample Kolmogorov-Smirnov distance of the pooled ejected sizes against the reference (p its "
              "p-value; crit the 95 % critical value for those sample sizes). dP: largest change of P(stick), "
              "P(bounce), P(break-up); dS: change of the mean shattering degree. Cost summed over the runs.", "",
              "| v | knob | setting | particle-steps | wall s | mean steps | settled | ejected | KS (p) | crit | dP | "
              "dS | same ejected |", "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    ref_of = {"dt_fraction": min(plan["dt_fractions"]), "softening": 1.0}
    for r in t["mesoscale"]:
        setting = f"{r['setting']:g}" if isinstance(r["setting"], float) else str(r["setting"])
        if r["knob"] in ref_of and r["setting"] == ref_of[r["knob"]] or str(r["setting"]).startswith("fixed"):
            setting += " (ref)"
        if "refused" in r:
            lines.append(f"| {r['velocity']:g} | {r['knob']} | {setting} | refused: {r['refused']} |"
                         + " |" * 9)
            continue
        ks = "-" if r["ks"] is None else f"{r['ks']:.3f} ({r['ks_p']:.2f})"
        lines.append(f"| {r['velocity']:g} | {r['knob']} | {setting} | {r['particle_steps']:.3g} | "
                     f"{r['wall_seconds']:.1f} | {_f(r['mean_steps'], '.3g')} | {r['settled']}/{r['runs']} | "
                     f"{r['ejected'][0]} | {ks} | {_f(r['ks_critical'], '.3f')} | {r['d_probability']:.2f} | "
                     f"{r['d_shattering']:.3f} | {r.get('identical_runs', '-')} |")
    m_ens = max(plan["ensemble_sizes"])
    lines += ["", f"## Ensemble size (disjoint groups of k clusters, seeds 1-{m_ens}, against the {m_ens} clusters "
                  f"of seeds {m_ens + 1}-{2 * m_ens}; means over the groups)", "",
              "| v | k | groups | wall s | KS | crit | dP | dS | d alpha |", "|---|---|---|---|---|---|---|---|---|"]
    for r in t["ensemble_size"]:
        lines.append(f"| {r['velocity']:g} | {r['clusters']} | {r['groups']} | {r['wall_seconds']:.1f} | "
                     f"{_f(r['ks'], '.3f')} | {_f(r['ks_critical'], '.3f')} | {_f(r['d_probability'], '.2f')} | "
                     f"{_f(r['d_shattering'], '.3f')} | {_f(r['d_alpha'], '.2f')} |")
    return lines


def write_tables(result: dict, out: Path, plots: bool = True) -> dict:
    """Write tradeoff.md (and tradeoff.png) from a study result.

    Parameters
    ----------
    result : dict
        A result of :func:`multiscale.tradeoff.run_tradeoff` (``command``, ``plan``, ``machine``,
        ``wall_seconds`` in s, ``tables``); atomistic values in LJ units, mesoscale ones in DEM reduced units.
    out : pathlib.Path
        Folder to write into.
    plots : bool, optional
        Also draw the four-panel cost-against-error figure tradeoff.png and link it from tradeoff.md.

    Returns
    -------
    dict
        ``{name: path}`` as strings: ``table`` (tradeoff.md) and, with ``plots``, ``plot`` (tradeoff.png).

    Raises
    ------
    KeyError
        ``result`` lacks a key or table the report needs.
    OSError
        A file cannot be written.
    """
    t, plan, m = result["tables"], result["plan"], result["machine"]
    lines = ["# Speed-accuracy trade-off", "",
             f"Produced by `{result['command']}` on {m['date']} ({m['machine']}, {m['cores']} cores, {m['system']}; "
             f"Python {m['python']}, LAMMPS {m['lammps']}, multiscale {m['multiscale']}); study wall time "
             f"{result['wall_seconds']:.0f} s. Errors are against the most accurate setting of the same study "
             f"(marked ref). Raw runs: tradeoff.json.", "",
             f"## Atomistic time step (R = {plan['dt_radius']:g} sigma, {plan['seeds']} seeds; each seed thermalised "
             f"once at dt = 0.005, then the same pair collided at every dt)", "",
             "| v_coll | dt (tau) | particle-steps | wall s | max drift | reliable | e | abs(e - e_ref) mean / max | "
             "seed std of e |", "|---|---|---|---|---|---|---|---|---|"]
    lines += _atomistic_lines(t, plan) + _mesoscale_lines(t, plan)
    files = {}
    if plots:
        plot_tradeoff(t, out / "tradeoff.png")
        files["plot"] = str(out / "tradeoff.png")
        lines += ["", "![cost against error](tradeoff.png)"]
    write_atomic(out / "tradeoff.md", "\n".join(lines) + "\n")
    files["table"] = str(out / "tradeoff.md")
    return files


def plot_tradeoff(tables: dict, path: str | Path | None = None, ax=None):
    """The study's four panels of cost against error (tradeoff.png).

    Panels, left to right: atomistic time step (|e - e_ref| and energy drift against particle-steps, dt labels in
    tau), atomistic radius (|<e> - <e>_ref| against particle-steps, R labels in sigma), mesoscale knobs (change of
    the mean shattering degree against particle-steps, dotted: the noise level), ensemble size (KS distance against
    wall seconds, dotted: the 95 % critical value). Errors are dimensionless; log axes.

    Parameters
    ----------
    tables : dict
        The ``tables`` of a :func:`multiscale.tradeoff.run_tradeoff` result: ``atomistic_dt``, ``atomistic_radius``
        (LJ units), ``mesoscale`` and ``ensemble_size`` (DEM reduced units; wall time in s).
    path : path, optional
        Save the figure here as well (:data:`PLOT_DPI`).
    ax : sequence of 4 matplotlib.axes.Axes, optional
        Draw here (:func:`multiscale.plots.canvas`); default a new figure.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (``ax[0].figure`` when given ``ax``).

    Raises
    ------
    KeyError
        A table or a column the panels need is missing.
    """
    fig, axes = canvas(ax, 4, 16, 3.8)
    _atomistic_dt_panel(axes[0], tables["atomistic_dt"])
    _atomistic_radius_panel(axes[1], tables["atomistic_radius"])
    _knob_panel(axes[2], tables["mesoscale"])
    _ensemble_panel(axes[3], tables["ensemble_size"])
    no_minor_labels(axes)
    save(fig, path, dpi=PLOT_DPI)
    return fig


def _atomistic_dt_panel(ax, rows: list[dict]) -> None:
    """The atomistic time step: |e - e_ref| and drift per speed against particle-steps, dt (tau) labelled."""
    for v in sorted({r["velocity"] for r in rows}):
        g = [r for r in rows if r["velocity"] == v]
        e = [r for r in g if r["d_restitution_mean"] > 0]  # the reference (error 0) has no place on a log axis
        ax.plot([r["particle_steps"] for r in e], [r["d_restitution_mean"] for r in e], "o-", label=f"|de|, v = {v:g}")
        ax.plot([r["particle_steps"] for r in g], [r["max_drift"] for r in g], "s--", label=f"drift, v = {v:g}")
        for r in g:
            ax.annotate(f"{r['dt']:g}", (r["particle_steps"], r["max_drift"]), fontsize=7)
    ax.set(xscale="log", yscale="log", xlabel="particle-steps per collision", ylabel="|e - e_ref| and drift",
           title="atomistic dt (labels: tau)")
    ax.legend(fontsize=7)


def _atomistic_radius_panel(ax, g: list[dict]) -> None:
    """The atomistic radius: |<e> - <e>_ref| +- 1 sigma against particle-steps, R (sigma) labelled."""
    ax.errorbar([r["particle_steps"] for r in g], [r["d_restitution"] for r in g],
                yerr=[r["d_sigma"] or 0 for r in g], fmt="o-")
    for r in g:
        ax.annotate(f"R={r['radius']:g}", (r["particle_steps"], r["d_restitution"]), fontsize=7)
    ax.set(xscale="log", xlabel="particle-steps per collision", ylabel="|<e> - <e>_ref| (bars: 1 sigma)",
           title="atomistic radius")


def _knob_panel(ax, rows: list[dict]) -> None:
    """The mesoscale knobs: change of mean shattering against particle-steps, noise level dotted."""
    for (v, knob), marker in zip([(v, k) for v in sorted({r["velocity"] for r in rows})
                                  for k in ("dt_fraction", "softening", "stop")], "osD^v<>ph*", strict=False):
        g = [r for r in rows if r["velocity"] == v and r["knob"] == knob and r.get("d_shattering")]
        if g:
            line, = ax.plot([r["particle_steps"] for r in g], [r["d_shattering"] for r in g], marker + "-",
                            label=f"{knob}, v = {v:g}")
            for r in g:
                ax.annotate(str(r["setting"]), (r["particle_steps"], r["d_shattering"]), fontsize=6)
            noise = [r for r in rows if r["velocity"] == v and r["knob"] == "noise level"]
            if noise and noise[0]["d_shattering"]:
                ax.axhline(noise[0]["d_shattering"], color=line.get_color(), lw=0.8, ls=":")
    ax.set(xscale="log", yscale="log", xlabel="particle-steps (ensemble)", ylabel="change of mean shattering",
           title="mesoscale knobs (dotted: noise level)")
    ax.legend(fontsize=6)


def _ensemble_panel(ax, rows: list[dict]) -> None:
    """The ensemble size: KS distance against wall seconds, the 95 % critical value dotted."""
    for v in sorted({r["velocity"] for r in rows}):
        g = [r for r in rows if r["velocity"] == v and r["ks"] is not None]
        if g:
            ax.plot([r["wall_seconds"] for r in g], [r["ks"] for r in g], "o-", label=f"KS, v = {v:g}")
            ax.plot([r["wall_seconds"] for r in g], [r["ks_critical"] for r in g], ":", color="grey")
    ax.set(xscale="log", yscale="log", xlabel="wall s (ensemble)", ylabel="KS against reference",
           title="ensemble size (dotted: 95 % critical)")
    ax.legend(fontsize=7)


def machine_info() -> dict:
    """Date, processor, cores, system, Python, LAMMPS and package versions: the line that says where a study ran."""
    return dict(date=datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
                machine=platform.processor() or platform.machine(), cores=os.cpu_count(),
                system=f"{platform.system()} {platform.release()}", python=platform.python_version(),
                lammps=engine_info().get("lammps_wheel", engine_info()["lammps_version"]), multiscale=__version__)


__all__ = ["PLOT_DPI", "write_tables", "plot_tradeoff", "machine_info"]
