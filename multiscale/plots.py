"""Figures (matplotlib, Agg backend: no screen needed)."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def plot_restitution(table: list[dict], path: str | Path, title: str = "") -> Path:
    """Coefficient of restitution against relative speed (sigma/tau), mean +- standard deviation over seeds.

    Filled markers: all runs of that speed reliable; open markers: at least one run was flagged unreliable.
    """
    v = np.array([r["velocity"] for r in table])
    ok = np.array([r["n_reliable"] == r["n_runs"] for r in table])
    fig, ax = plt.subplots(figsize=(5.5, 4.0), constrained_layout=True)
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
    path = Path(path)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
