"""Plasticity seen in the structure: CNA non-fcc fraction, neck radius, maximum temperature (LJ units)."""
import contextlib
import io
import json
from types import SimpleNamespace

import numpy as np
import pytest

from multiscale.atomistic.cost import RATE_RADII, RATE_VALUES
from multiscale.atomistic.structure import NeckProbe
from multiscale.atomistic.sweep import yield_onsets
from multiscale.cli import main


@pytest.fixture(scope="module")
def collisions():
    out = {}
    for v in (0.2, 2.0):
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            assert main(["collide", "--radius", "4", "--velocity", str(v), "--thermostat-steps", "2000",
                         "--json"]) == 0
        out[v] = json.loads(buf.getvalue())
    return out


def test_collide_reports_structure_temperature_neck_and_channels(collisions):
    for res in collisions.values():
        assert {"non_fcc_fraction", "max_temperature", "neck_radius", "channels"} <= set(res)
        assert {"normal", "tangential", "spin", "vibration", "configurational"} <= set(res["channels"])
        assert 0.0 < res["non_fcc_fraction_initial"] < 1.0  # the surface atoms are never fcc
        assert res["max_temperature"] >= res["initial_temperature"]


def test_an_elastic_collision_leaves_the_lattice_and_a_fast_one_does_not(collisions):
    slow, fast = collisions[0.2], collisions[2.0]
    assert abs(slow["non_fcc_fraction"] - slow["non_fcc_fraction_initial"]) < 0.005
    assert fast["non_fcc_fraction"] - fast["non_fcc_fraction_initial"] > 0.1
    assert fast["neck_radius"] > slow["neck_radius"] > 0.0
    assert fast["max_temperature"] > 2 * slow["max_temperature"]


def test_neck_probe_measures_a_known_contact_disc():
    """Two square layers 1.0 sigma apart (inside the 2^(1/6) cutoff) over a disc of radius 3 of the lower one: the
    neck is the disc, whatever lies outside it."""
    g = np.arange(-5.0, 5.01, 1.0)
    xy = np.array([(x, y) for x in g for y in g])
    lower = np.column_stack([xy, np.zeros(len(xy))])
    disc = xy[np.hypot(*xy.T) <= 3.0]
    upper = np.column_stack([disc, np.ones(len(disc))])
    far_lower = lower - [0, 0, 5.0]  # bulk below, keeps the centre of mass on the axis
    x = np.vstack([lower, far_lower, upper, upper + [0, 0, 5.0]])
    particle = np.array([0] * (2 * len(lower)) + [1] * (2 * len(upper)))
    probe = NeckProbe(particle)
    probe(SimpleNamespace(gather=lambda name: x), True)
    assert probe.radius() == pytest.approx(3.0)
    assert NeckProbe(particle).radius() == 0.0  # never touched


def test_yield_onsets_from_structure_and_from_e():
    table = [dict(velocity=v, restitution_cm_mean=e, non_fcc_rise_mean=r)
             for v, e, r in [(0.1, 0.97, 0.0), (0.5, 0.95, 0.002), (0.7, 0.94, 0.03), (1.0, 0.5, 0.2)]]
    assert yield_onsets(table) == {"structure": 0.7, "restitution": 1.0}
    assert yield_onsets([dict(velocity=0.1, restitution_cm_mean=1.0, non_fcc_rise_mean=None)]) == \
        {"structure": None, "restitution": None}


def test_the_dry_run_counts_the_nve_steps_a_bounce_takes():
    """The dry-run's NVE length is that of a bounce (approach over the thermal gap, then 2 + 1.1 R tau), not the
    stick window it took before (2-3x the steps of a bounce at R = 6.5-10): a real R = 3 and R = 4.5 bounce stop
    within 25 % of it, and it never exceeds the stick window's nve_steps_max."""
    from multiscale.atomistic import run_collision
    from multiscale.atomistic.cost import estimate_collision
    for radius in (3.0, 4.5):
        est = estimate_collision(radius, 0.5, 2000)
        res = run_collision(radius, 0.5, seed=3, thermostat_steps=2000)
        assert res.outcome == "bounce"
        assert round(res.stop_time / res.dt) == pytest.approx(est["nve_steps"], rel=0.25)
        assert est["nve_steps"] <= est["nve_steps_max"]
    tiny = estimate_collision(2.0, 3.0, 0)  # where the bounce window would outlast the stick window
    assert tiny["nve_steps"] <= tiny["nve_steps_max"]


def test_dry_run_sizes_a_report_scale_collision_without_running_it(tmp_path, monkeypatch, capsys):
    from multiscale.atomistic.build import colliding_pair
    monkeypatch.chdir(tmp_path)
    assert main(["collide", "--radius", "29.4", "--velocity", "1", "--dry-run", "--json"]) == 0
    est = json.loads(capsys.readouterr().out)
    assert {"n_atoms", "estimated_seconds", "ranks", "memory_mib"} <= set(est) and est["ranks"] == 1
    assert est["n_atoms"] == len(colliding_pair(29.4)) and est["n_atoms"] > 200_000
    assert main(["collide", "--radius", "6.5", "--velocity", "1", "--dry-run", "--json"]) == 0
    small = json.loads(capsys.readouterr().out)
    ratio = est["estimated_seconds"] / small["estimated_seconds"]  # atoms x steps / the rate, both in the ratio
    rates = np.interp([29.4, 6.5], RATE_RADII, RATE_VALUES)  # larger particles: fewer surface atoms, slower per atom
    assert ratio == pytest.approx(est["n_atoms"] * (10000 + est["nve_steps"]) / rates[0]
                                  / (small["n_atoms"] * (10000 + small["nve_steps"]) / rates[1]))
    assert not list(tmp_path.iterdir())  # nothing made
    assert main(["collide", "--radius", "100", "--velocity", "1", "--dry-run"]) == 2  # refused as any run is


def test_a_speed_where_only_some_seeds_go_plastic_is_called_bimodal():
    from multiscale.atomistic.sweep import summarize

    def run(v, rise):
        return dict(velocity=v, reliable=True, outcome="bounce", energy_drift=0.0, restitution=0.5,
                    restitution_cm=0.5, channels={}, non_fcc_fraction_initial=0.4, non_fcc_fraction=0.4 + rise,
                    max_temperature=0.05, neck_radius=3.0)
    table = summarize([run(0.7, 0.0), run(0.7, 0.0), run(1.0, 0.0), run(1.0, 0.2), run(1.5, 0.3), run(1.5, 0.25)])
    assert [(r["plastic_runs"], r["bimodal"]) for r in table] == [(0, False), (1, True), (2, False)]


@pytest.mark.slow  # two sweeps end to end, ~11 s: CI's second step
def test_independent_states_thermalise_every_speed_and_seed_on_its_own(tmp_path, capsys):
    from multiscale.atomistic.sweep import thermal_seed
    from multiscale.provenance.records import Store
    out = tmp_path / "sw"
    assert main(["sweep", "--radius", "3", "--velocities", "0.3,0.6", "--seeds", "2", "--thermostat-steps", "100",
                 "--independent-states", "--workers", "2", "--out", str(out), "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    store = Store(res["store"])
    parents = {store.load(r["record"])["parents"][0] for r in
               (json.loads(p.read_text()) for p in out.glob("runs/*/result.json"))}
    thermal = [store.load(p)["inputs"]["seed"] for p in parents]
    assert len(parents) == 4 and sorted(thermal) == sorted(thermal_seed(s, v) for s in (1, 2) for v in (0.3, 0.6))
    assert thermal_seed(1, 0.3) == thermal_seed(1, 0.3) != thermal_seed(1, 0.6)
    shared = tmp_path / "shared"
    assert main(["sweep", "--radius", "3", "--velocities", "0.3,0.6", "--seeds", "2", "--thermostat-steps", "100",
                 "--workers", "2", "--out", str(shared), "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    store = Store(res["store"])
    parents = {store.load(json.loads(p.read_text())["record"])["parents"][0] for p in shared.glob("runs/*/result.json")}
    assert len(parents) == 2  # one state per seed
