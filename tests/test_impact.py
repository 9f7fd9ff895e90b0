"""Aggregates thrown at the wall: the report's three regimes on a small case, single spheres against V_s, CLI."""
import json
import math

import ase.io
import numpy as np
import pytest
from ase import Atoms

from multiscale.cli import main
from multiscale.contact import jkr_equilibrium, sticking_velocity
from multiscale.errors import ParameterError
from multiscale.mesoscale.aggregate import generate, write_aggregate
from multiscale.laws import ContactModel
from multiscale.mesoscale.impact import throw
from multiscale.mesoscale.impact_settings import ImpactSettings
from multiscale.mesoscale.settle import on_collision_course
from multiscale.mesoscale.material import REPORT_REGIME as M

LAW = ContactModel.from_material(M, damping=50.0, friction=0.5)
OVERLAP = jkr_equilibrium(M.pair_contact()).overlap


@pytest.fixture(scope="module")
def cluster():
    return generate(200, 2.05, 1.3, "pca", seed=1, overlap=OVERLAP)


def test_low_speed_no_break_up(cluster):
    res = throw(cluster, M, LAW, 0.1, max_time=5.0)
    assert res.fragment_sizes == [200] and res.outcome == "stick" and res.atoms_lost == 0


def test_moderate_speed_breaks_into_clusters_of_varying_size(cluster):
    res = throw(cluster, M, LAW, 1.0)
    assert res.outcome == "break-up" and res.settled
    sizes = res.fragment_sizes
    assert len(sizes) >= 2 and sizes[0] < 200 and len(set(sizes)) >= 2
    assert res.contacts_broken > 0 and 0 < res.kinetic_loss < res.kinetic_before
    assert res.energy_dissipated > 0  # the total also spends the contact energy released as the aggregate compacts


def test_speed_100_disintegrates_without_lost_atoms():
    small = generate(50, 2.05, 1.3, "pca", seed=3, overlap=OVERLAP)
    res = throw(small, M, LAW, 100.0)
    assert res.atoms_lost == 0 and res.n_spheres == 50
    assert res.monomers >= 0.9 * 50
    assert res.dt <= 0.2 * 0.0145 / 1.0  # the step follows the contact time at v = 100


@pytest.mark.parametrize("factor,outcome", [(0.5, "stick"), (2.0, "bounce")])
def test_single_sphere_on_adhesive_wall_against_sticking_speed(factor, outcome):
    one = Atoms("X", positions=[[0.0, 0.0, 0.0]])
    one.set_array("radius", np.array([0.5]))
    elastic = ContactModel.from_material(M)
    v_s = sticking_velocity(M.wall_contact())
    res = throw(one, M, elastic, factor * v_s, max_time=20.0)
    assert res.outcome == outcome
    if outcome == "bounce":  # elastic JKR: e^2 = 1 - (V_s/v)^2
        assert res.kinetic_after / res.kinetic_before == pytest.approx(1 - 1 / factor ** 2, rel=0.03)


def test_bad_direction_refused(cluster):
    with pytest.raises(ParameterError, match="direction"):
        throw(cluster, M, LAW, 1.0, direction=(0, 0, 1))


def test_impact_cli(cluster, tmp_path, capsys):
    path = tmp_path / "agg.extxyz"
    write_aggregate(cluster, path)
    assert main(["impact", "--aggregate", str(path), "--velocity", "1.0", "--no-wall-adhesion", "--direction",
                 "0.2,0,-1", "--out", str(tmp_path / "run"), "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    for key in ("outcome", "fragment_sizes", "largest_fragment", "stop_time", "stop_reason", "energy_dissipated"):
        assert key in res
    assert sum(res["fragment_sizes"]) == 200
    assert {p.name for p in (tmp_path / "run").iterdir()} == {"result.json", "final.extxyz"}


def test_impact_cli_draws_the_impact_at_chosen_times(tmp_path, capsys):
    """``--figure-times`` writes the trajectory and impact.png: one side view per time, spheres coloured by their
    final fragment; the final state read back by ASE carries the contact energy and forces."""
    path = tmp_path / "agg.extxyz"
    write_aggregate(generate(40, 2.05, 1.3, "pca", seed=2, overlap=OVERLAP), path)
    out = tmp_path / "run"
    assert main(["impact", "--aggregate", str(path), "--velocity", "5", "--no-wall-adhesion", "--out", str(out),
                 "--figure-times", "0,2", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["figure"] == str(out / "impact.png") and (out / "impact.png").stat().st_size > 10_000
    assert {"trajectory.lammpstrj", "trajectory.extxyz", "impact.png"} <= {p.name for p in out.iterdir()}
    final = ase.io.read(out / "final.extxyz")
    assert final.get_potential_energy() == pytest.approx(res["potential_after"], rel=1e-9)
    assert main(["impact", "--aggregate", str(path), "--velocity", "5", "--figure-times", "-1", "--out",
                 str(tmp_path / "bad")]) == 2
    assert "--figure-times" in capsys.readouterr().err and not (tmp_path / "bad" / "result.json").exists()


def test_adaptive_stop_takes_the_fragments_of_a_run_three_times_longer(cluster):
    """At v = 10 slow debris drifts back onto the wall long after the impact; the stop waits for it."""
    adaptive = throw(cluster, M, LAW, 10.0)
    fixed = throw(cluster, M, LAW, 10.0, adaptive=False, max_time=3.0 * adaptive.stop_time)
    assert adaptive.settled and adaptive.stop_reason.startswith("settled")
    assert fixed.stop_reason.startswith("fixed duration") and fixed.steps >= 2.99 * adaptive.steps
    assert sorted(adaptive.ejected_sizes) == sorted(fixed.ejected_sizes) and len(adaptive.ejected_sizes) > 20


def test_oblique_frictionless_elastic_sphere_keeps_tangential_speed():
    """45 degrees, no friction, no damping: v_x is kept, v_z^2 = v_n^2 - V_s^2 (elastic JKR, the wall's V_s)."""
    one = Atoms("X", positions=[[0.0, 0.0, 0.0]])
    one.set_array("radius", np.array([0.5]))
    elastic = ContactModel.from_material(M)
    v_s = sticking_velocity(M.wall_contact())
    speed = 3.0 * v_s * math.sqrt(2.0)  # normal component 3 V_s
    res = throw(one, M, elastic, speed, direction=(1.0, 0.0, -1.0), max_time=20.0)
    assert res.outcome == "bounce"
    vx, _, vz = res.atoms.get_velocities()[0]
    assert vx == pytest.approx(3.0 * v_s, rel=1e-9)
    assert vz == pytest.approx(math.sqrt(9.0 - 1.0) * v_s, rel=0.03)


def test_collision_course_of_free_fragments():
    x = np.array([[0.0, 0.0, 5.0], [3.0, 0.0, 5.0]])
    r = np.full(2, 0.5)
    labels = np.array([0, 1])
    free = np.array([True, True])
    towards = np.array([[1.0, 0.0, 1.0], [-1.0, 0.0, 1.0]])
    assert on_collision_course(x, towards, r, labels, free, 0.0, horizon=10.0)
    assert not on_collision_course(x, towards, r, labels, free, 0.0, horizon=0.5)  # they meet at t = 1
    assert not on_collision_course(x, -towards, r, labels, free, 0.0, horizon=10.0)  # receding
    passing = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]]) + [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
    offset = x + [[0.0, 0.0, 0.0], [0.0, 1.2, 0.0]]  # miss by 1.2 > 2 r
    assert not on_collision_course(offset, passing, r, labels, free, 0.0, horizon=10.0)
    assert on_collision_course(offset, passing, r, labels, free, 0.25, horizon=10.0)  # within the link distance


def test_impact_refuses_an_aggregate_off_its_laws_equilibrium_and_aggregate_builds_for_the_law(tmp_path, capsys):
    zero, equilibrium = tmp_path / "zero.extxyz", tmp_path / "equilibrium.extxyz"
    assert main(["aggregate", "--n", "12", "--seed", "4", "--out", str(zero), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["overlap"] == 0.0
    assert main(["aggregate", "--n", "12", "--seed", "4", "--equilibrium", "--out", str(equilibrium), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["overlap"] == pytest.approx(OVERLAP, rel=1e-12)
    assert main(["impact", "--aggregate", str(zero), "--velocity", "1.0", "--json"]) == 2  # refused, nothing run
    err = capsys.readouterr().err
    assert "--aggregate" in err and f"{OVERLAP:.4g}" in err and "--equilibrium" in err
    assert main(["impact", "--aggregate", str(equilibrium), "--velocity", "1.0", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["n_spheres"] == 12
    assert main(["impact", "--aggregate", str(zero), "--velocity", "1.0", "--any-overlap", "--json"]) == 0
    capsys.readouterr()
    assert main(["aggregate", "--n", "12", "--equilibrium", "--overlap", "0.01"]) == 2  # both: refused
    assert main(["aggregate", "--n", "12", "--params", str(zero)]) == 2  # --params only with --equilibrium


def test_a_settings_object_is_the_same_throw_as_its_keywords():
    small = generate(30, 2.05, 1.3, "pca", seed=4, overlap=OVERLAP)
    cfg = ImpactSettings(wall_adhesion=False, max_time=2.0, direction=(0.2, 0.0, -1.0))
    a, b = throw(small, M, LAW, 3.0, cfg), throw(small, M, LAW, 3.0, wall_adhesion=False, max_time=2.0,
                                                  direction=(0.2, 0.0, -1.0))
    assert a.fragment_sizes == b.fragment_sizes and a.steps == b.steps
    assert np.array_equal(a.atoms.positions, b.atoms.positions)  # the same LAMMPS run, bit for bit


@pytest.mark.parametrize("build,name", [
    (lambda: ImpactSettings(follow_contacts=True, dt=1e-4), "follow_contacts"),
    (lambda: ImpactSettings(gap=0.0), "gap"),
    (lambda: ImpactSettings(window=0), "window"),
    (lambda: ImpactSettings(contact_fraction=0.5), "contact_fraction"),
    (lambda: ImpactSettings(drop_departed="yes"), "drop_departed"),
    (lambda: throw(generate(5, seed=1), M, LAW, 1.0, ImpactSettings(), max_time=1.0), "settings"),
    (lambda: throw(generate(5, seed=1), M, LAW, 1.0, max_tme=1.0), "max_tme"),
])
def test_impact_settings_are_checked_once_when_made(build, name):
    with pytest.raises(ParameterError) as err:
        build()
    assert err.value.name == name
