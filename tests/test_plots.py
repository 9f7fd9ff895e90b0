"""Figures you can compose: every plot draws on the caller's axes and returns their figure; the impact snapshots."""
import numpy as np
import pytest
from matplotlib.collections import EllipseCollection
from matplotlib.colors import to_rgba
from matplotlib.figure import Figure

from multiscale.bridge.dissipation import fit_restitution, plateau_power, plot_fit
from multiscale.contact import jkr_equilibrium
from multiscale.errors import ParameterError
from multiscale.mesoscale.aggregate import generate
from multiscale.laws import ContactModel
from multiscale.mesoscale.impact import throw
from multiscale.mesoscale.material import REPORT_REGIME as M
from multiscale.plots import (FRAGMENT_COLOURS, MONOMER_COLOUR, canvas, plot_alpha, plot_impact, plot_restitution,
                              plot_size_distribution)
from multiscale.tradeoff.report import plot_tradeoff

TABLE = [dict(velocity=v, n_runs=2, n_reliable=2 - (v > 1), restitution_mean=e, restitution_std=0.02,
              restitution_cm_mean=e - 0.05, restitution_cm_std=None) for v, e in ((0.2, 0.9), (0.8, 0.7), (2.0, 0.4))]
STATS = [dict(velocity=v, sizes=[1, 2, 3, 40], fraction_mean=[0.7, 0.2, 0.0, 0.1], fraction_std=[0.1, 0.05, 0.0, 0.02],
              alpha=dict(value=a, ci=[a - 0.2, a + 0.3])) for v, a in ((1.0, 2.1), (3.0, 2.5))]
TRADEOFF = dict(
    atomistic_dt=[dict(velocity=1.0, dt=dt, particle_steps=1e6 / dt, d_restitution_mean=d, max_drift=dt ** 2)
                  for dt, d in ((0.005, 0.0), (0.01, 0.01), (0.02, 0.03))],
    atomistic_radius=[dict(radius=r, particle_steps=1e5 * r ** 3, d_restitution=d, d_sigma=0.01)
                      for r, d in ((3, 0.1), (5, 0.03), (8, 0.0))],
    mesoscale=[dict(velocity=1.0, knob=k, setting=s, particle_steps=p, d_shattering=d)
               for k, s, p, d in (("dt_fraction", 0.05, 1e6, 0.02), ("dt_fraction", 0.1, 5e5, 0.05),
                                  ("noise level", "-", 0, 0.01))],
    ensemble_size=[dict(velocity=1.0, clusters=k, ks=1 / k, ks_critical=1.3 / k, wall_seconds=10.0 * k)
                   for k in (2, 5, 10)])


def _fit():
    v = np.array([0.1, 0.3, 0.6, 1.0, 1.5, 2.5])
    return fit_restitution([dict(velocity=x, restitution=e, energy_drift_abs=0.0, kinetic_cm_initial=1.0)
                            for x, e in zip(v, plateau_power(v, 0.95, 0.6, 1.5), strict=True)])


def _artists(ax):
    return len(ax.lines) + len(ax.collections) + len(ax.patches) + len(ax.containers)


PLOTS = {"restitution": (1, lambda ax, path: plot_restitution(TABLE, path, title="R = 3 sigma", ax=ax)),
         "size_distribution": (1, lambda ax, path: plot_size_distribution(STATS, path, ax=ax)),
         "size_distribution_closeup": (2, lambda ax, path: plot_size_distribution(STATS, path, closeup=5, ax=ax)),
         "alpha": (1, lambda ax, path: plot_alpha(STATS, path, ax=ax)),
         "fit": (1, lambda ax, path: plot_fit(*_fit(), path, ax=ax)),
         "tradeoff": (4, lambda ax, path: plot_tradeoff(TRADEOFF, path, ax=ax))}


@pytest.mark.parametrize("name", PLOTS)
def test_each_plot_draws_on_the_given_axes_and_returns_their_figure(name, tmp_path):
    n, draw = PLOTS[name]
    fig = Figure(layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, n + 1))  # one more than the plot needs: it must leave that one alone
    spare = axes[-1]
    mine = axes[0] if n == 1 else list(axes[:n])
    assert draw(mine, tmp_path / "mine.png") is fig
    assert all(_artists(a) > 0 for a in axes[:n]) and _artists(spare) == 0
    assert (tmp_path / "mine.png").stat().st_size > 1000  # the whole figure is saved
    alone = draw(None, None)  # no ax: a figure of its own, nothing saved
    assert isinstance(alone, Figure) and alone is not fig and len(alone.axes) == n
    assert [p.name for p in tmp_path.glob("*.png")] == ["mine.png"]


@pytest.mark.parametrize("name", ["restitution", "size_distribution_closeup", "tradeoff"])
def test_the_wrong_number_of_axes_is_refused(name):
    n, draw = PLOTS[name]
    axes = Figure().subplots(1, n + 1)
    with pytest.raises(ParameterError, match="ax"):
        draw(list(axes), None)
    with pytest.raises(ParameterError, match="ax"):
        canvas("not an axes")


def test_a_plot_on_a_subfigure_returns_the_subfigure_and_saves_the_whole(tmp_path):
    fig = Figure()
    left, right = fig.subfigures(1, 2)
    ax = right.subplots()
    assert plot_restitution(TABLE, tmp_path / "f.png", ax=ax) is right
    assert (tmp_path / "f.png").stat().st_size > 1000


@pytest.fixture(scope="module")
def impact():
    """A 60-sphere aggregate thrown at v = 5 for 3 sqrt(d/g) (shatters to a few dimers and monomers, < 1 s), as
    frames: the start, a made-up midpoint and the end, labelled by the final fragments."""
    law = ContactModel.from_material(M, damping=50.0, friction=0.5)
    agg = generate(60, 2.05, 1.3, "pca", seed=2, overlap=jkr_equilibrium(M.pair_contact()).overlap)
    res = throw(agg, M, law, 5.0, max_time=3.0)
    start = agg.copy()
    start.positions[:, 2] -= (agg.positions[:, 2] - agg.arrays["radius"]).min() - 0.05
    start.info["time"] = 0.0
    mid = start.copy()
    mid.positions = 0.5 * (start.positions + res.atoms.positions)
    mid.info["time"] = 0.5 * res.stop_time
    end = res.atoms.copy()
    end.info["time"] = res.stop_time
    return [start, mid, end], res


def _ellipses(ax):
    (coll,) = [c for c in ax.collections if isinstance(c, EllipseCollection)]
    return coll


def test_impact_snapshots_draw_true_radii_coloured_by_fragment_above_the_wall(impact, tmp_path):
    frames, res = impact
    labels = res.atoms.arrays["fragment"]
    fig = plot_impact(frames, path=tmp_path / "impact.png")  # labels from the last frame's arrays['fragment']
    assert (tmp_path / "impact.png").stat().st_size > 1000 and len(fig.axes) == 3
    sizes = np.bincount(labels)
    largest = np.flatnonzero(labels == np.argmax(sizes))
    monomers = np.flatnonzero(sizes[labels] == 1)
    assert largest.size > 1 and monomers.size > 0
    for ax, frame in zip(fig.axes, frames, strict=True):
        coll = _ellipses(ax)
        assert len(coll.get_offsets()) == 60 and np.allclose(coll.get_widths(), 1.0)  # diameter d = 2 x 0.5
        order = np.argsort(-frame.positions[:, 1], kind="stable")  # far side first
        assert np.allclose(coll.get_offsets(), frame.positions[order][:, [0, 2]])
        colour = {int(i): tuple(c) for i, c in zip(order, coll.get_facecolor(), strict=True)}
        assert {colour[i] for i in largest} == {to_rgba(FRAGMENT_COLOURS[0])}
        assert {colour[i] for i in monomers} == {to_rgba(MONOMER_COLOUR)}
        assert any(np.allclose(line.get_ydata(), 0.0) for line in ax.lines)  # the wall
        assert ax.get_aspect() == 1.0 and ax.get_ylim()[0] < 0 < ax.get_ylim()[1]
        assert "[d]" in ax.get_xlabel() and "sqrt(d/g)" in ax.get_title()
    assert fig.axes[0].get_ylabel() == "z [d]" and fig.axes[0].get_xlim() == fig.axes[2].get_xlim()


def test_impact_times_pick_the_nearest_frames_and_ids_map_removed_spheres(impact):
    frames, res = impact
    labels = res.atoms.arrays["fragment"]
    end = frames[-1]
    keep = np.arange(60) % 3 != 0
    part = end[keep][::-1]  # a third of the spheres gone, the rest in reverse order
    part.set_array("id", np.flatnonzero(keep)[::-1] + 1)
    del part.arrays["fragment"]
    part.info["time"] = end.info["time"] + 1.0
    ax = Figure().subplots(1, 2)
    fig = plot_impact(frames + [part], labels=labels, times=[0.1, 10.0], ax=ax)
    assert fig is ax[0].figure
    assert ax[0].get_title() == "t = 0 sqrt(d/g)" and len(_ellipses(ax[0]).get_offsets()) == 60
    assert len(_ellipses(ax[1]).get_offsets()) == 40  # the last frame is the nearest to t = 10
    full = plot_impact(end, labels=labels)  # one frame, one panel
    colour_of = dict(zip(np.argsort(-end.positions[:, 1], kind="stable"),
                         map(tuple, _ellipses(full.axes[0]).get_facecolor()), strict=True))
    ids = np.flatnonzero(keep)[::-1]
    got = [tuple(c) for c in _ellipses(ax[1]).get_facecolor()]
    order = np.argsort(-part.positions[:, 1], kind="stable")
    assert got == [colour_of[ids[i]] for i in order]  # each sphere keeps its own fragment's colour


def test_impact_refusals(impact):
    frames, res = impact
    with pytest.raises(ParameterError, match="labels"):
        plot_impact(frames, labels=res.atoms.arrays["fragment"][:10])
    with pytest.raises(ParameterError, match="ax"):
        plot_impact(frames, ax=Figure().subplots())  # three snapshots, one Axes
    untimed = [f.copy() for f in frames]
    del untimed[1].info["time"]
    with pytest.raises(ParameterError, match="times"):
        plot_impact(untimed, times=[1.0])
    with pytest.raises(ParameterError, match="frames"):
        plot_impact([])
