"""The levers of the cluster-wall study's time-to-answer: the vectorised settle test against a fragment-by-fragment
one, departed fragments (geometry, and a real run that drops them), the step that follows the closing contacts,
the contact fraction of the time step. DEM reduced units."""
import json
import math

import numpy as np
import pytest

from multiscale.cli import main
from multiscale.contact import hertz_contact_time, rayleigh_time
from multiscale.errors import ParameterError
from multiscale.io import read_json
from multiscale.mesoscale.aggregate import generate, write_aggregate
from multiscale.mesoscale.campaign import run_campaign
from multiscale.laws import ContactModel
from multiscale.mesoscale.contact_law import bond_overlap
from multiscale.mesoscale.departure import departed
from multiscale.mesoscale.fragments import find_fragments
from multiscale.mesoscale.impact import throw
from multiscale.mesoscale.timestep import impact_timestep
from multiscale.mesoscale.material import REPORT_REGIME as M
from multiscale.mesoscale.settle import SettleRule, collision_witness, kinetic_energy
from multiscale.mesoscale.state import SphereState
from multiscale.mesoscale.step_follower import CLOSING_SAFETY, closing_speed, follow_step
from multiscale.plots import plot_size_distribution
from multiscale.mesoscale.timestep import CONTACT_LIMIT, RAYLEIGH_FRACTION, RAYLEIGH_LIMIT

LAW = ContactModel.from_material(M, damping=50.0, friction=0.5)


def _loop_classes(rule: SettleRule, x, v, w, frag):
    """The settle classes fragment by fragment, as the rule computed them before it was vectorised."""
    out = []
    for k in range(frag.n_fragments):
        m = frag.labels == k
        vz = float(v[m, 2].mean())
        touching = bool(np.any(x[m, 2] - rule.radii[m] <= rule.wall_link + 1e-6))
        drifting = not touching and -rule.rest_speed * rule.v0 <= vz < 0
        landing = returning = False
        if rule.wall_link > 0:
            arrival = -vz + float(np.linalg.norm(v[m] - v[m].mean(0), axis=1).max())
            landing = drifting and arrival < rule.v_stick / math.sqrt(int(m.sum()))
        else:
            returning = drifting and (m.sum() == 1 or kinetic_energy(rule.mass, rule.radii, v, w, m) < rule.bond_work)
        resting = (touching and abs(vz) <= rule.rest_speed * rule.v0) or landing
        out.append(((vz > 0 and not touching) or returning, resting, not touching))
    return [np.array(c) for c in zip(*out, strict=True)]


@pytest.mark.parametrize("wall_adhesion", [True, False])
def test_vectorised_settle_classes_equal_the_fragment_by_fragment_ones(wall_adhesion):
    rng = np.random.default_rng(7)
    n = 300
    x = np.column_stack([rng.uniform(0, 12, n), rng.uniform(0, 12, n), rng.uniform(0.45, 6, n)])
    radii = np.full(n, 0.5)
    rule = SettleRule(M, LAW, radii, 1.0, wall_adhesion, max_time=100.0)
    frag = find_fragments(x, radii, rule.link)
    assert 20 < frag.n_fragments < n  # monomers and clusters, some on the wall
    for scale in (0.001, 0.03, 1.0):  # slow drifts (the returning / landing branches) to fast motion
        v, w = scale * rng.normal(size=(n, 3)), scale * rng.normal(size=(n, 3))
        got = rule._classes(SphereState(x, v, w), frag)
        want = _loop_classes(rule, x, v, w, frag)
        for a, b in zip(got, want, strict=True):
            assert np.array_equal(a, b)
        assert want[0].any() and want[2].any() and not want[2].all()


def test_departed_fragments_geometry():
    radii = np.full(4, 0.5)
    # sphere 0 rests on the wall; 1 rises fast above it; 2 rises slower than sphere 0 moves; 3 rises fast but
    # on a course that meets sphere 1
    x = np.array([[0, 0, 0.5], [0, 0, 5.0], [5, 0, 5.0], [3, 0, 8.0]], dtype=float)
    v = np.array([[0.3, 0, 0], [0, 0, 2.0], [0, 0, 0.2], [-1.5, 0, 0.5]], dtype=float)
    labels = np.arange(4)
    touching = np.array([True, False, False, False])
    # 3 and 1 meet head-on at t = 2 (relative path through the origin): neither has departed
    assert departed(x, v, radii, labels, touching, 0.01).tolist() == [False, False, False, False]
    v[3] = [1.5, 0, 2.5]  # now 3 diverges from 1: both departed, 2 still slower than the resting sphere
    assert departed(x, v, radii, labels, touching, 0.01).tolist() == [False, True, False, True]
    assert departed(x, v, radii, labels, touching, 0.01, known=np.array([0, 1, 0, 0], bool)).tolist() == \
        [False, False, False, True]
    x[1, 2] = 1.4  # 1 no longer wholly above the resting sphere (top 1.0 + link): not departed
    assert departed(x, v, radii, labels, touching, 0.01).tolist() == [False, False, False, True]
    v[0], x[0, 2] = [0, 0, 3.0], 3.0  # everything recedes: nothing is removed (the run settles by itself)
    assert not departed(x, v, radii, labels, np.zeros(4, bool), 0.01).any()


def test_dropping_departed_fragments_keeps_the_outcome_of_the_full_run():
    cluster = generate(150, 2.05, 1.3, "pca", seed=3, overlap=bond_overlap(M, LAW))
    full = throw(cluster, M, LAW, 10.0, wall_adhesion=False)
    dropped = throw(cluster, M, LAW, 10.0, wall_adhesion=False, drop_departed=True)
    # removing atoms reorders LAMMPS's force sums, so a chaotic run may differ in details (the benchmark compares
    # ensembles); this one does not
    assert dropped.spheres_removed > 20 and full.spheres_removed == 0
    assert dropped.ejected_sizes == full.ejected_sizes and dropped.fragment_sizes == full.fragment_sizes
    assert dropped.steps == full.steps and dropped.atoms_lost == 0
    # the removed spheres are carried on rigidly: energies equal to the integration error of the kept ones
    assert dropped.kinetic_after == pytest.approx(full.kinetic_after, rel=1e-3)
    assert len(dropped.atoms) == 150


def test_closing_speed_of_pairs_and_wall():
    radii = np.full(2, 0.5)
    x = np.array([[0, 0, 5.0], [2.0, 0, 5.0]])
    v = np.array([[0.5, 0, 0], [-0.5, 0, 0]])  # gap 1.0 closing at 1.0
    assert closing_speed(x, v, radii, 0.99) == 0.0
    assert closing_speed(x, v, radii, 1.01) == pytest.approx(1.0)
    v[:, 2] = -3.0  # both fall towards the wall from 4.5 above it
    assert closing_speed(x, v, radii, 1.0) == pytest.approx(1.0)
    assert closing_speed(x, v, radii, 1.6) == pytest.approx(3.0)


def test_followed_step_at_rest_is_the_rayleigh_cap_and_shrinks_for_fast_contacts():
    x, radii = np.array([[0, 0, 0.5], [1.0, 0, 0.5]]), np.full(2, 0.5)
    rest = follow_step(M, x, np.zeros((2, 3)), radii, 0.1)
    cap = RAYLEIGH_FRACTION * min(rayleigh_time(M.pair_contact()), rayleigh_time(M.wall_contact()))
    assert rest.dt == pytest.approx(cap) and rest.speed == 0.0
    fast = follow_step(M, x, np.array([[0, 0, -50.0], [0, 0, 0]]), radii, 0.1)
    assert fast.speed == pytest.approx(CLOSING_SAFETY * 50.0)
    assert fast.dt == pytest.approx(min(hertz_contact_time(c, 100.0) for c in (M.pair_contact(), M.wall_contact()))
                                    / 50)


def test_contact_fraction_of_the_step_and_its_limits():
    slow, fast = impact_timestep(M, 3.0), impact_timestep(M, 3.0, contact_fraction=1 / 20)
    assert fast.dt == pytest.approx(2.5 * slow.dt)
    # at 0.001 the Rayleigh time governs; its cap scales with the fraction: 0.2 t_R at 1/50, 0.5 t_R from 1/20 on
    for fraction, cap in ((1 / 50, RAYLEIGH_FRACTION), (1 / 20, RAYLEIGH_LIMIT), (1 / 10, RAYLEIGH_LIMIT)):
        ts = impact_timestep(M, 0.001, contact_fraction=fraction)
        assert ts.governed_by == "Rayleigh time" and ts.dt == pytest.approx(cap * ts.rayleigh_time)
    with pytest.raises(ParameterError, match="contact_fraction"):
        impact_timestep(M, 3.0, contact_fraction=1.5 * CONTACT_LIMIT)
    cluster = generate(20, 2.05, 1.3, "pca", seed=1, overlap=bond_overlap(M, LAW))
    with pytest.raises(ParameterError, match="follow_contacts"):
        throw(cluster, M, LAW, 1.0, dt=fast.dt, follow_contacts=True)


def test_followed_step_run_grows_the_step_after_the_impact():
    cluster = generate(60, 2.05, 1.3, "pca", seed=2, overlap=bond_overlap(M, LAW))
    res = throw(cluster, M, LAW, 30.0, follow_contacts=True, contact_fraction=1 / 20, wall_adhesion=False)
    assert res.dt_max > 1.5 * res.dt and res.settled and "fastest closing contact" in res.timestep_rule
    assert res.steps * res.dt < res.stop_time <= res.steps * res.dt_max  # a time, not steps x dt: steps of two sizes


def test_campaign_carries_the_levers_in_its_runs_only_when_set(tmp_path, capsys):
    plain = run_campaign(30, 1, [10.0], tmp_path / "plain", workers=1, progress=False, plots=False)
    assert "contact_fraction" not in plain.runs[0]["spec"]  # folders made before the levers resume as they were
    fast = run_campaign(30, 1, [10.0], tmp_path / "fast", workers=1, progress=False, plots=False,
                        contact_fraction=0.05, drop_departed=True)
    spec = fast.runs[0]["spec"]
    assert spec["contact_fraction"] == 0.05 and spec["drop_departed"] is True and "follow_contacts" not in spec
    assert fast.runs[0]["steps"] < plain.runs[0]["steps"]
    with pytest.raises(ParameterError, match="out"):  # other levers: another folder
        run_campaign(30, 1, [10.0], tmp_path / "fast", workers=1, progress=False, plots=False)
    with pytest.raises(ParameterError, match="contact_fraction"):
        run_campaign(30, 1, [10.0], tmp_path / "bad", progress=False, contact_fraction=0.2)
    assert not (tmp_path / "bad").exists()
    assert main(["impact", "--aggregate", str(_written(tmp_path)), "--velocity", "10", "--contact-fraction", "0.05",
                 "--drop-departed", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["dt"] == pytest.approx(res["dt_max"]) and "0.05 t_c" in res["timestep_rule"]
    assert res["spheres_removed"] >= 0 and read_json(fast.files["statistics"])["stats"][0]["alpha"] is not None


def _written(tmp_path):
    path = tmp_path / "agg.extxyz"
    write_aggregate(generate(30, 2.05, 1.3, "pca", seed=1, overlap=bond_overlap(M, LAW)), path)
    return path


def test_collision_witness_names_a_pair_and_a_stale_hint_does_not_mislead():
    # three monomers and a dimer: 0 and 1 head for each other, 2 recedes alone, the dimer (3, 4) rests on the wall
    x = np.array([[0, 0, 5.0], [3, 0, 5.0], [20, 0, 9.0], [10, 0, 0.5], [11, 0, 0.5]])
    v = np.array([[1.0, 0, 0], [-1.0, 0, 0], [0, 0, 1.0], [0, 0, 0], [0, 0, 0]])
    r, labels = np.full(5, 0.5), np.array([0, 1, 2, 3, 3])
    free = np.array([True, True, True, False])
    assert sorted(collision_witness(x, v, r, labels, free, 0.0, 10.0)) == [0, 1]
    assert sorted(collision_witness(x, v, r, labels, free, 0.0, 10.0, hint=(2, 3))) == [0, 1]  # stale hint
    assert collision_witness(x, v, r, labels, free, 0.0, 10.0, hint=(1, 0)) == (1, 0)
    v[:2] *= -1  # now all diverge
    assert collision_witness(x, v, r, labels, free, 0.0, 10.0, hint=(0, 1)) is None


def test_figure8_form_with_a_closeup_panel(tmp_path):
    stats = [dict(velocity=1.0, sizes=[1, 2, 3, 40], fraction_mean=[0.7, 0.2, 0.0, 0.1],
                  fraction_std=[0.1, 0.05, 0.0, 0.02])]
    fig = plot_size_distribution(stats, tmp_path / "f.png", closeup=20)
    full, close = fig.axes
    assert (tmp_path / "f.png").stat().st_size > 1000
    assert close.lines and max(close.lines[0].get_xdata()) == 2 and max(full.lines[0].get_xdata()) == 40
