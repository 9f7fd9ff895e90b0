"""Figures as matplotlib ``Figure`` objects built without pyplot, so the caller's backend is never switched and no
screen is needed; each ``plot_*`` saves a PNG when given a path and returns the figure. Units are those of the
data passed in (named on the axes)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .io import atomic_target

#: Resolution of saved figures (dots per inch).
DPI = 120


def figure(width: float = 5.5, height: float = 4.0, ncols: int = 1):
    """A constrained-layout ``Figure`` and its axes, in one row.

    Parameters
    ----------
    width, height : float, optional
        Figure size, inches.
    ncols : int, optional
        Number of axes side by side.

    Returns
    -------
    (matplotlib.figure.Figure, Axes or ndarray of Axes)
        The figure and its axes (one, or an array of ``ncols``).
    """
    # matplotlib takes ~0.5 s to import: only a process that draws pays it (worker processes never do)
    from matplotlib.figure import Figure
    fig = Figure(figsize=(width, height), layout="constrained")
    return fig, fig.subplots(1, ncols)


def save(fig, path: str | Path | None, dpi: int = DPI) -> Path | None:
    """Save ``fig`` as ``path`` (nothing for None).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    path : path or None
        Destination file (its suffix picks the format); None saves nothing.
    dpi : int, optional
        Resolution, dots per inch.

    Returns
    -------
    pathlib.Path or None
        ``path``, None when nothing was saved.
    """
    if path is None:
        return None
    path = Path(path)
    with atomic_target(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format=path.suffix.lstrip(".") or "png")
    return path


def plot_restitution(table: list[dict], path: str | Path | None = None, title: str = ""):
    """Coefficient of restitution against relative speed, mean +- standard deviation over seeds.

    Both coefficients are drawn (energy budget and normal COM velocity) on a log speed axis. Filled markers: all
    runs of that speed reliable; open markers: at least one run was flagged unreliable. A speed with a single seed
    (std None) has no error bar.

    Parameters
    ----------
    table : list of dict
        Rows of :func:`multiscale.atomistic.sweep.summarize`: ``velocity`` (sigma/tau), ``n_runs``, ``n_reliable``
        and the dimensionless ``restitution_mean``/``_std``, ``restitution_cm_mean``/``_std``.
    path : path, optional
        Save the figure here as well.
    title : str, optional
        Axes title.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    v = np.array([r["velocity"] for r in table])
    ok = np.array([r["n_reliable"] == r["n_runs"] for r in table])
    fig, ax = figure()
    for key, label, color in (("restitution", "energy budget", "C0"), ("restitution_cm", "normal COM velocity", "C1")):
        m = np.array([r[f"{key}_mean"] for r in table])
        s = np.array([r[f"{key}_std"] or 0.0 for r in table])  # None: a single seed, no error bar
        ax.errorbar(v, m, yerr=s, fmt="-", color=color, capsize=3, label=label)
        ax.plot(v[ok], m[ok], "o", color=color)
        ax.plot(v[~ok], m[~ok], "o", mfc="none", color=color)
    ax.set_xscale("log")
    ax.set_xlabel(r"relative speed $v_{coll}$ [$\sigma/\tau$]")
    ax.set_ylabel("coefficient of restitution e")
    ax.set_ylim(0, 1.05)
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=8)
    save(fig, path)
    return fig


def plot_size_distribution(stats: list[dict], path: str | Path | None = None, closeup: int | None = None):
    """Fraction of ejected clusters of each size N per impact speed (the report's Figure 8).

    Mean +- std over clusters, log-log.

    Parameters
    ----------
    stats : list of dict
        Rows of :func:`multiscale.mesoscale.ensemble.statistics`: ``velocity`` (d/sqrt(d/g), the legend),
        ``sizes`` (spheres) and the dimensionless ``fraction_mean``, ``fraction_std``; sizes with a zero mean
        fraction are left out (log axis), and so is a speed without any.
    path : path, optional
        Save the figure here as well.
    closeup : int, optional
        Also a second panel of the sizes up to this one, log-linear (the report's Figure 8b).

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    fig, axes = figure(11.0 if closeup else 5.5, 4.0, ncols=2 if closeup else 1)
    axes = np.atleast_1d(axes)
    for ax, upto in zip(axes, (None, closeup), strict=False):
        for r in stats:
            s, m, e = np.array(r["sizes"]), np.array(r["fraction_mean"]), np.array(r["fraction_std"])
            keep = (m > 0) & (s <= (upto or s.max(initial=0)))
            if keep.any():
                ax.errorbar(s[keep], m[keep], yerr=e[keep], fmt="o-", ms=3, capsize=2,
                            label=f"v = {r['velocity']:g}")
        ax.set_xscale("log" if upto is None else "linear")
        if upto is not None:
            ax.set_xlim(0.5, upto + 0.5)
        ax.set_yscale("log")
        ax.set_xlabel("ejected cluster size N" + ("" if upto is None else f" (close-up, N <= {upto})"))
        ax.set_ylabel("fraction of ejected clusters")
        ax.legend(fontsize=8)
    save(fig, path)
    return fig


def plot_alpha(stats: list[dict], path: str | Path | None = None):
    """Power-law exponent alpha (95 % bars) against impact speed, log-log.

    Parameters
    ----------
    stats : list of dict
        Rows of :func:`multiscale.mesoscale.ensemble.statistics`: ``velocity`` (d/sqrt(d/g)) and ``alpha`` (its
        dimensionless ``value`` and bootstrap interval ``ci``, drawn as the bars); speeds whose ``value`` is None
        (no fit) are left out.
    path : path, optional
        Save the figure here as well.

    Returns
    -------
    matplotlib.figure.Figure or None
        The figure; None (and nothing saved) when no speed has alpha.
    """
    with_alpha = [r for r in stats if r.get("alpha") and r["alpha"].get("value") is not None]
    if not with_alpha:
        return None
    fig, ax = figure(5.0, 3.6)
    values = [r["alpha"]["value"] for r in with_alpha]
    ci = [r["alpha"].get("ci") or [v, v] for r, v in zip(with_alpha, values, strict=True)]
    ax.errorbar([r["velocity"] for r in with_alpha], values, fmt="o", capsize=3,
                yerr=[[max(v - lo, 0.0) for v, (lo, _) in zip(values, ci, strict=True)],
                      [max(hi - v, 0.0) for v, (_, hi) in zip(values, ci, strict=True)]])
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("impact speed [d/sqrt(d/g)]")
    ax.set_ylabel(r"power-law exponent $\alpha$")
    save(fig, path)
    return fig


def no_minor_labels(axes) -> None:
    """Hide minor tick labels on the x axes (log axes spanning less than a decade crowd them)."""
    from matplotlib.ticker import NullFormatter  # imported with the figure: see figure()
    for ax in np.atleast_1d(axes):
        ax.xaxis.set_minor_formatter(NullFormatter())


__all__ = ["DPI", "figure", "save", "plot_restitution", "plot_size_distribution", "plot_alpha", "no_minor_labels"]
