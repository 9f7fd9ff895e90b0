"""The campaign's written outputs: ``statistics.json``, ``report.md`` and, if asked, ``size_distribution.png``
and ``alpha.png`` (DEM reduced units)."""
from __future__ import annotations

from ..io import write_atomic, write_json
from ..plots import plot_alpha, plot_size_distribution


def _alpha_cell(a: dict | None) -> str:
    """alpha and its 95 % bootstrap interval, or "no fit"."""
    if not a or a.get("value") is None:
        return "no fit"
    ci = a.get("ci") or a.get("ci95")
    return f"{a['value']:.3f} [{ci[0]:.3f}, {ci[1]:.3f}]" if ci else f"{a['value']:.3f} (no interval)"


def _estimator_cells(r: dict) -> str:
    """The report's Figure 8 slope of each window, "value [95 % CI] (runs)", or "-" where it has none."""
    cells = []
    for w in r.get("report_estimator") or []:
        cells.append("-" if w["value"] is None else _alpha_cell(w) + f" ({w['runs_used']})")
    return " | ".join(cells)


def _table(result) -> list[str]:
    windows = [w["sizes"] for w in (result.stats[0].get("report_estimator") or [])] if result.stats else []
    heads = "".join(f" alpha_report N = {lo}-{hi} |" for lo, hi in windows)
    lines = ["| v | runs | P(stick) | P(bounce) | P(break-up) | shattering | ejected | alpha [95 % CI, runs "
             f"resampled] |{heads}", "|---|---|---|---|---|---|---|---|" + "---|" * len(windows)]
    for r in result.stats:
        p, alpha = r["outcome_probability"], _alpha_cell(r.get("alpha"))
        lines.append(f"| {r['velocity']:g} | {r['runs']} | {p['stick']:.2f} | {p['bounce']:.2f} | "
                     f"{p['break-up']:.2f} | {r['shattering_mean']:.3f} | {r['ejected_fragments']} | {alpha} |"
                     + (f" {_estimator_cells(r)} |" if windows else ""))
    if windows:
        lines += ["", "alpha: Clauset et al.'s fit of all ejected sizes pooled; alpha_report: the report's Figure 8 "
                      "estimator, minus the log-log slope of the mean over runs of each run's fraction of ejected "
                      "fragments of size N (runs that ejected nothing left out; their count in brackets) over the "
                      "window; both intervals resample runs, the independent units."]
    return lines


def write_report(result, plots: bool = True) -> dict:
    """Write the outputs of a :class:`~multiscale.mesoscale.campaign.CampaignResult` into ``result.out``.

    Parameters
    ----------
    result : CampaignResult
        Runs, statistics and record of a campaign.
    plots : bool
        Also write the figures.

    Returns
    -------
    dict
        ``{name: path}`` of the files written.
    """
    out = result.out
    files = {"statistics": str(write_json(out / "statistics.json", {"units": "dem_reduced", "stats": result.stats,
                                                                    "alpha_fit": result.alpha_fit,
                                                                    "failed": result.failed}))}
    if plots:
        files["size_distribution"] = str(out / "size_distribution.png")
        plot_size_distribution(result.stats, files["size_distribution"])
        if plot_alpha(result.stats, out / "alpha.png") is not None:
            files["alpha"] = str(out / "alpha.png")
    rec = f"campaign record `{result.record['id']}` in this folder's `store/`" if result.record else \
        "no campaign record"
    lines = ["# Campaign report", "", f"{len(result.runs)} runs ({result.ran} run now, {result.reused} reused), "
             f"{len(result.failed)} failed, {result.retried} retried; {rec} (each run's record id is in its "
             "runs/*.json).", "", *_table(result)]
    if result.alpha_fit:
        f = result.alpha_fit
        lines += ["", f"alpha ~ v^b: b = {f['exponent']:.3f} +- {f['stderr']:.3f} over {f['points']} speeds "
                  f"(the report's eq. 23: b ~ {f['report_exponent']:g})."]
    if "size_distribution" in files:
        lines += ["", "![size distribution](size_distribution.png)", ""]
    if "alpha" in files:
        lines += ["![alpha](alpha.png)", ""]
    write_atomic(out / "report.md", "\n".join(lines) + "\n")
    files["report"] = str(out / "report.md")
    return files


__all__ = ["write_report"]
