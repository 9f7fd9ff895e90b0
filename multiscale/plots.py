"""Figures as matplotlib ``Figure`` objects built without pyplot, so the caller's backend is never switched and no
screen is needed; each ``plot_*`` draws on the caller's axes when given ``ax=`` (an ``Axes``, or a sequence of them
for a figure of several panels) or on a new figure otherwise, saves a PNG when given a path and returns the figure.
Units are those of the data passed in (named on the axes)."""
from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import numpy as np

from .errors import ParameterError, check_path
from .io import atomic_target

#: Resolution of saved figures (dots per inch).
DPI = 120
#: Colours of an impact's fragments, largest fragment first (cycled when there are more); see :func:`plot_impact`.
FRAGMENT_COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf",
                    "#bcbd22", "#7f7f7f")
#: Colour of the single-sphere fragments (monomers) of an impact.
MONOMER_COLOUR = "#c8c8c8"
#: Snapshots :func:`plot_impact` draws when no times are asked for.
IMPACT_PANELS = 4
#: Sphere radius assumed for a frame without ``arrays['radius']``, d.
DEFAULT_RADIUS = 0.5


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


def canvas(ax=None, n: int = 1, width: float = 5.5, height: float = 4.0):
    """The figure and the ``n`` axes a plot draws on: the caller's ``ax``, or a new :func:`figure`.

    Parameters
    ----------
    ax : matplotlib.axes.Axes or sequence of Axes, optional
        Where to draw: one Axes (``n`` = 1) or ``n`` of them (any nesting, e.g. the array of ``subplots``);
        None: a new figure of ``n`` axes side by side.
    n : int, optional
        Number of axes (panels) the plot draws.
    width, height : float, optional
        Size of a new figure, inches (unused with ``ax``).

    Returns
    -------
    (matplotlib.figure.Figure, list of Axes)
        The figure of the (first) axes (``ax.figure``, a ``SubFigure`` for axes of one) and the ``n`` axes.

    Raises
    ------
    multiscale.errors.ParameterError
        ``ax`` is not an Axes, or not ``n`` of them.
    """
    if ax is None:
        fig, axes = figure(width, height, ncols=n)
        return fig, list(np.atleast_1d(axes))
    axes = [ax] if hasattr(ax, "figure") else list(np.asarray(ax, dtype=object).ravel())
    if len(axes) != n or not all(hasattr(a, "figure") and hasattr(a, "add_collection") for a in axes):
        raise ParameterError("ax", ax, "a matplotlib Axes" if n == 1 else f"a sequence of {n} matplotlib Axes")
    return axes[0].figure, axes


def save(fig, path: str | Path | None, dpi: int = DPI) -> Path | None:
    """Save ``fig`` as ``path`` (nothing for None).

    Parameters
    ----------
    fig : matplotlib.figure.Figure or SubFigure
        The figure; of a ``SubFigure``, the whole figure that holds it is saved.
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
    path = Path(check_path("path", path))
    with atomic_target(path) as tmp:
        fig.figure.savefig(tmp, dpi=dpi, format=path.suffix.lstrip(".") or "png")
    return path


def plot_restitution(table: list[dict], path: str | Path | None = None, title: str = "", ax=None):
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
    ax : matplotlib.axes.Axes, optional
        Draw here (:func:`canvas`); default a new figure.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (``ax.figure`` when given ``ax``).
    """
    v = np.array([r["velocity"] for r in table])
    ok = np.array([r["n_reliable"] == r["n_runs"] for r in table])
    fig, (ax,) = canvas(ax)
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


def plot_size_distribution(stats: list[dict], path: str | Path | None = None, closeup: int | None = None, ax=None):
    """Fraction of ejected clusters of each size N per impact speed (the report's Figure 8).

    Mean +- std over the clusters that ejected any fragment (the report's average), log-log.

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
    ax : matplotlib.axes.Axes or sequence of 2 Axes, optional
        Draw here (:func:`canvas`): one Axes, or two with ``closeup``; default a new figure.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (``ax.figure`` when given ``ax``).
    """
    fig, axes = canvas(ax, 2 if closeup else 1, 11.0 if closeup else 5.5, 4.0)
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


def plot_alpha(stats: list[dict], path: str | Path | None = None, ax=None):
    """Power-law exponent alpha (95 % bars) against impact speed, log-log.

    Parameters
    ----------
    stats : list of dict
        Rows of :func:`multiscale.mesoscale.ensemble.statistics`: ``velocity`` (d/sqrt(d/g)) and ``alpha`` (its
        dimensionless ``value`` and bootstrap interval ``ci``, drawn as the bars); speeds whose ``value`` is None
        (no fit) are left out.
    path : path, optional
        Save the figure here as well.
    ax : matplotlib.axes.Axes, optional
        Draw here (:func:`canvas`); default a new figure.

    Returns
    -------
    matplotlib.figure.Figure or None
        The figure (``ax.figure`` when given ``ax``); None (nothing drawn, nothing saved) when no speed has alpha.
    """
    with_alpha = [r for r in stats if r.get("alpha") and r["alpha"].get("value") is not None]
    if not with_alpha:
        return None
    fig, (ax,) = canvas(ax, 1, 5.0, 3.6)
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


def plot_impact(frames, labels=None, times=None, ax=None, path: str | Path | None = None,
                panels: int = IMPACT_PANELS, xlim=None, zlim=None):
    """Side views (x-z projection) of an aggregate hitting the wall at chosen times, coloured by fragment (the
    report's Figures 6-7).

    One panel per snapshot, left to right; each sphere a circle of its true radius (data units, equal aspect),
    drawn far side (large y) first; the wall, z = 0, a black line above a grey band. Every panel has the same
    limits. Fragments are coloured by size rank, largest first (:data:`FRAGMENT_COLOURS`, cycled), single spheres
    in :data:`MONOMER_COLOUR`.

    Parameters
    ----------
    frames : ase.Atoms or list of ase.Atoms
        Snapshots in time order: positions (d), ``arrays['radius']`` (d; :data:`DEFAULT_RADIUS` if absent),
        ``info['time']`` (sqrt(d/g); needed with ``times``) and, where spheres are missing or reordered,
        ``arrays['id']``, each sphere's 1-based index in the aggregate.
    labels : array of int, optional
        Fragment label of each sphere of the aggregate, in aggregate order (e.g. the final fragments,
        ``ImpactResult.atoms.arrays['fragment']``). Default: the ``arrays['fragment']`` of the last frame that
        has one, else one fragment.
    times : sequence of float, optional
        Draw the frame nearest each time, sqrt(d/g). Default: ``panels`` frames evenly spread, first and last
        included.
    ax : matplotlib.axes.Axes or sequence of Axes, optional
        One Axes per snapshot (:func:`canvas`); default a new figure.
    path : path, optional
        Save the figure here as well.
    panels : int, optional
        Snapshots drawn without ``times`` (fewer if there are fewer frames).
    xlim, zlim : (float, float), optional
        Axis limits, d; default the extent of the spheres drawn (z from just below the wall), padded by 0.5 d.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (``ax[0].figure`` when given ``ax``).

    Raises
    ------
    multiscale.errors.ParameterError
        No frames, ``times`` without ``info['time']``, a sphere without a label, or not one Axes per snapshot.
    """
    if path is not None:
        check_path("path", path)  # before anything is drawn
    if hasattr(frames, "positions"):
        frames = [frames]
    elif isinstance(frames, Iterable) and not isinstance(frames, (str, bytes)):
        frames = list(frames)
    else:
        raise ParameterError("frames", type(frames).__name__, "an ase.Atoms or a list of them")
    chosen = [frames[i] for i in _impact_snapshots(frames, times, panels)]
    spheres = [_impact_ids(f) for f in chosen]
    colours = np.asarray(_fragment_colours(_impact_labels(frames, labels, spheres)), dtype=object)
    radii = [np.asarray(f.arrays.get("radius", np.full(len(f), DEFAULT_RADIUS)), dtype=float) for f in chosen]
    xlim, zlim = _impact_limits(chosen, radii, xlim, zlim)
    aspect = (zlim[1] - zlim[0]) / max(xlim[1] - xlim[0], 1e-9)
    fig, axes = canvas(ax, len(chosen), 0.6 + 2.6 * len(chosen), float(np.clip(2.6 * aspect + 0.9, 1.8, 8.0)))
    for a, f, ids, r in zip(axes, chosen, spheres, radii, strict=True):
        _draw_snapshot(a, f, r, colours[ids].tolist(), xlim, zlim)
    axes[0].set_ylabel("z [d]")
    save(fig, path)
    return fig


def _impact_snapshots(frames: list, times, panels: int) -> list[int]:
    """Indices of the frames to draw: nearest each of ``times`` (sqrt(d/g)), or ``panels`` evenly spread."""
    if not frames:
        raise ParameterError("frames", frames, "at least one ase.Atoms")
    if times is None:
        k = min(max(int(panels), 1), len(frames))
        return sorted({int(i) for i in np.round(np.linspace(0, len(frames) - 1, k))})
    if any("time" not in f.info for f in frames):
        raise ParameterError("times", times, "given only for frames that all carry info['time'] (sqrt(d/g))")
    at = np.array([float(f.info["time"]) for f in frames])
    return [int(np.argmin(np.abs(at - float(t)))) for t in np.atleast_1d(times)]


def _impact_ids(frame) -> np.ndarray:
    """0-based aggregate index of each sphere of ``frame`` (``arrays['id']`` - 1, or its order)."""
    if "id" in frame.arrays:
        return np.asarray(frame.arrays["id"], dtype=int) - 1
    return np.arange(len(frame))


def _impact_labels(frames: list, labels, spheres: list[np.ndarray]) -> np.ndarray:
    """Fragment label of every sphere of the aggregate (-1: unknown, drawn as a monomer), checked against the
    spheres drawn."""
    drawn = np.concatenate(spheres)
    if drawn.size and drawn.min() < 0:
        raise ParameterError("frames", f"arrays['id'] from {drawn.min() + 1}", "1-based sphere indices (>= 1)")
    if labels is None:
        with_labels = [f for f in frames if "fragment" in f.arrays]
        ids = _impact_ids(with_labels[-1]) if with_labels else np.zeros(0, dtype=int)
        labels = np.full(max(drawn.max(initial=-1), ids.max(initial=-1)) + 1, -1 if with_labels else 0)
        if with_labels:
            labels[ids] = with_labels[-1].arrays["fragment"]
    labels = np.asarray(labels, dtype=int).ravel()
    if drawn.size and drawn.max() >= len(labels):
        raise ParameterError("labels", f"{len(labels)} labels", f"a fragment label for each of the "
                             f"{drawn.max() + 1} spheres the frames' arrays['id'] (or lengths) name")
    return labels


def _fragment_colours(labels: np.ndarray) -> list[str]:
    """A colour per sphere: its fragment's size rank in :data:`FRAGMENT_COLOURS`, monomers grey."""
    known = labels >= 0
    values, inverse, counts = np.unique(labels[known], return_inverse=True, return_counts=True)
    rank = np.empty(len(values), dtype=int)
    rank[np.argsort(-counts, kind="stable")] = np.arange(len(values))
    out = np.full(len(labels), MONOMER_COLOUR, dtype=object)
    out[known] = [MONOMER_COLOUR if counts[i] == 1 else FRAGMENT_COLOURS[rank[i] % len(FRAGMENT_COLOURS)]
                  for i in inverse]
    return out.tolist()


def _impact_limits(frames: list, radii: list[np.ndarray], xlim, zlim) -> tuple:
    """Common x and z limits (d) of the snapshots: the spheres' extent padded by 0.5 d, z from below the wall."""
    x = np.concatenate([f.positions[:, 0] for f in frames])
    z = np.concatenate([f.positions[:, 2] for f in frames])
    r = np.concatenate(radii)
    if xlim is None:
        xlim = (float((x - r).min(initial=-0.5)) - 0.5, float((x + r).max(initial=0.5)) + 0.5)
    if zlim is None:
        top = float((z + r).max(initial=1.0)) + 0.5
        zlim = (-max(0.5, 0.05 * top), top)
    return tuple(xlim), tuple(zlim)


def _draw_snapshot(ax, frame, radii: np.ndarray, colours: list[str], xlim, zlim) -> None:
    """One side view: the spheres of ``frame`` as circles in data units (far side first) and the wall."""
    from matplotlib.collections import EllipseCollection  # imported with the figure: see figure()
    order = np.argsort(-frame.positions[:, 1], kind="stable")  # looking along +y: large y is the far side
    xz = frame.positions[order][:, [0, 2]]
    ax.axhspan(min(zlim[0], 0.0), 0.0, color="0.9", lw=0)
    ax.axhline(0.0, color="k", lw=1.2)
    ax.add_collection(EllipseCollection(2 * radii[order], 2 * radii[order], np.zeros(len(order)), units="xy",
                                        offsets=xz, offset_transform=ax.transData,
                                        facecolors=[colours[i] for i in order], edgecolors="0.25",
                                        linewidths=0.3))
    ax.set_aspect("equal")
    ax.set_xlim(*xlim)
    ax.set_ylim(*zlim)
    ax.set_xlabel("x [d]")
    t = frame.info.get("time")
    ax.set_title("" if t is None else f"t = {float(t):.3g} sqrt(d/g)", fontsize=9)


def no_minor_labels(axes) -> None:
    """Hide minor tick labels on the x axes (log axes spanning less than a decade crowd them)."""
    from matplotlib.ticker import NullFormatter  # imported with the figure: see figure()
    for ax in np.atleast_1d(axes):
        ax.xaxis.set_minor_formatter(NullFormatter())


__all__ = ["DPI", "FRAGMENT_COLOURS", "MONOMER_COLOUR", "IMPACT_PANELS", "DEFAULT_RADIUS", "figure", "canvas", "save",
           "plot_restitution", "plot_size_distribution", "plot_alpha", "plot_impact", "no_minor_labels"]
