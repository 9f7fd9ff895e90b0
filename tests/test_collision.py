"""Real LAMMPS collisions: energy conservation, budget consistency, flags, extremes, trajectories."""
import math

import MDAnalysis as mda
import numpy as np
import pytest

from multiscale.atomistic import collide, colliding_pair, thermalize


@pytest.fixture(scope="module")
def hot_6p5():
    """R = 6.5 sigma pair, 2,000 Nose-Hoover steps at T = 0.02 (seed 1)."""
    return thermalize(colliding_pair(6.5), temperature=0.02, steps=2000, seed=1)


def _particle_kinetics(atoms):
    """Independent check from the gathered Atoms: COM and rigid-rotation kinetic energy per particle (LJ units)."""
    out = []
    for p in (0, 1):
        m = atoms.arrays["particle"] == p
        x, v = atoms.positions[m], atoms.get_velocities()[m]
        r, u = x - x.mean(0), v - v.mean(0)
        L = np.cross(r, u).sum(0)
        inertia = np.eye(3) * np.sum(r * r) - r.T @ r
        out.append((0.5 * m.sum() * v.mean(0) @ v.mean(0), 0.5 * np.linalg.solve(inertia, L) @ L))
    return out


def test_thermostat_reaches_target_temperature(hot_6p5):
    v = hot_6p5.get_velocities()
    internal = 0.0
    for p in (0, 1):
        m = hot_6p5.arrays["particle"] == p
        internal += 0.5 * np.sum((v[m] - v[m].mean(0)) ** 2)
    temperature = 2 * internal / (3 * len(v) - 6)
    assert temperature == pytest.approx(0.02, rel=0.15)


@pytest.mark.parametrize("velocity", [0.3, 1.0])
def test_nve_energy_drift_below_1e_minus_5_at_dt_0p005(hot_6p5, velocity):
    res = collide(hot_6p5, velocity, dt=0.005)
    assert res.outcome == "bounce"
    assert res.energy_drift <= 1e-5
    assert res.reliable, res.warnings
    # the budget's total energy is conserved sample by sample, not only at the ends
    b = res.budget
    assert np.max(np.abs(b.total - b.total[0])) / abs(b.total[0]) <= 1e-5


def test_budget_matches_an_independent_analysis_of_the_atoms(hot_6p5):
    v = 1.0
    res = collide(hot_6p5, v)
    b = res.budget
    n1 = b.n1
    assert b.kinetic_cm[0] == pytest.approx(2 * 0.5 * n1 * (v / 2) ** 2, rel=1e-9)  # equal and opposite v/2
    (_, krot_hot1), (_, krot_hot2) = _particle_kinetics(hot_6p5)
    assert b.rotational[0] == pytest.approx(krot_hot1 + krot_hot2, rel=1e-6)  # a thermal pair keeps its spin
    assert b.vz1[0] == pytest.approx(v / 2, rel=1e-9) and b.vz2[0] == pytest.approx(-v / 2, rel=1e-9)
    (kcm1, krot1), (kcm2, krot2) = _particle_kinetics(res.atoms)
    assert b.kinetic_cm1[-1] == pytest.approx(kcm1, rel=1e-6)
    assert b.kinetic_cm2[-1] == pytest.approx(kcm2, rel=1e-6)
    assert b.rotational[-1] == pytest.approx(krot1 + krot2, rel=1e-6)
    # plastic collision: both coefficients well below 1, both within 10 % of each other (head-on)
    assert 0.3 < res.restitution < 0.8 and res.restitution_cm == pytest.approx(res.restitution, rel=0.1)
    assert res.final_temperature > res.initial_temperature
    assert res.dissipated_thermal > 0


def test_largest_time_step_is_flagged_by_its_drift(hot_6p5):
    res = collide(hot_6p5, 1.0, dt=0.02)
    assert res.energy_drift > 1e-5
    assert not res.reliable
    assert any("drift" in w for w in res.warnings)


@pytest.mark.parametrize("velocity", [0.01, 5.0])
def test_extreme_speeds_complete_without_nan(small_hot_pair, velocity):
    res = collide(small_hot_pair, velocity)
    assert res.outcome in ("bounce", "stick", "shatter")
    for k, x in res.to_dict().items():
        if isinstance(x, float):
            assert math.isfinite(x), k
    # at 0.01 the 2 x 135-atom budget is below the integration error and must say so
    if velocity == 0.01:
        assert not res.reliable


def test_trajectory_only_when_asked_and_readable_by_mdanalysis(small_hot_pair, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    res = collide(small_hot_pair, 0.5)
    assert res.trajectory is None and not any(tmp_path.iterdir())
    path = tmp_path / "traj.lammpstrj"
    res = collide(small_hot_pair, 0.5, trajectory=path, trajectory_every=100)
    u = mda.Universe(str(path), format="LAMMPSDUMP")
    assert len(u.atoms) == res.n_atoms == 270
    assert len(u.trajectory) == round(res.stop_time / res.dt) // 100 + 1


def test_failed_run_says_where_its_output_is(small_hot_pair, tmp_path):
    from multiscale.errors import LammpsError
    blocked = tmp_path / "is_a_directory"
    blocked.mkdir()
    with pytest.raises(LammpsError) as err:
        collide(small_hot_pair, 0.5, trajectory=blocked)
    assert err.value.output_dir == str(tmp_path) and str(tmp_path) in str(err.value)
    assert "dump" in err.value.lammps_message.lower() or "open" in err.value.lammps_message.lower()


def test_a_held_pair_starts_nve_without_spin():
    hot = thermalize(colliding_pair(3.0), temperature=0.02, steps=500, seed=3, registry="held")
    b = collide(hot, 0.5).budget
    assert b.rotational[0] < 1e-9 * b.kinetic_cm[0]  # rotation removed before NVE


def test_energy_channels_add_up_and_the_normal_one_is_e_cm_squared(small_hot_pair):
    """Every fraction of K_cm is accounted for: normal + tangential + spin + vibration + configurational = 1 within
    the energy error, and with zero total momentum the normal channel is exactly e_cm^2."""
    res = collide(small_hot_pair, 0.8)
    c = res.channels
    assert set(c) == {"normal", "tangential", "spin", "vibration", "configurational", "total"}
    assert c["total"] == pytest.approx(sum(v for k, v in c.items() if k != "total"), abs=1e-12)
    assert abs(c["total"] - 1.0) <= 2 * res.energy_drift_abs / res.kinetic_cm_initial + 1e-9
    assert c["normal"] == pytest.approx(res.restitution_cm ** 2, rel=1e-6)
    assert c["vibration"] > 0 and c["tangential"] >= 0  # spin is a change: a thermal pair may spin down
    assert c["spin"] == pytest.approx((res.rotational_final - res.budget.rotational[0]) / res.kinetic_cm_initial)


def test_an_oblique_impact_sets_its_angle_and_conserves_momentum(small_hot_pair):
    """At 45 degrees each particle gets v/2 (sin, 0, cos); the pair's x momentum stays zero; from a spinless (held)
    state the tangential e is at most 1 (a thermal pair's spin can feed the slide: e_t 1.008 for this one)."""
    v, angle = 0.5, 45.0
    held = thermalize(colliding_pair(3.0), temperature=0.02, steps=1000, seed=7, registry="held")
    res = collide(held, v, angle=angle)
    b, n = res.budget, res.budget.n1
    s, c = math.sin(math.radians(angle)), math.cos(math.radians(angle))
    assert b.vx1[0] == pytest.approx(v / 2 * s, rel=1e-9) and b.vz1[0] == pytest.approx(v / 2 * c, rel=1e-9)
    assert b.vx2[0] == pytest.approx(-v / 2 * s, rel=1e-9) and b.vz2[0] == pytest.approx(-v / 2 * c, rel=1e-9)
    assert b.kinetic_cm[0] == pytest.approx(2 * 0.5 * n * (v / 2) ** 2, rel=1e-9)
    assert abs(n * b.vx1[-1] + b.n2 * b.vx2[-1]) < 1e-9 * n * v  # no external force: x momentum stays zero
    assert res.outcome == "bounce" and res.reliable, res.warnings
    assert -1.0 < res.restitution_tangential <= 1.0 + 1e-9 and res.angle == angle
    assert res.restitution_tangential == pytest.approx((b.vx2[-1] - b.vx1[-1]) / (b.vx2[0] - b.vx1[0]))
    assert collide(small_hot_pair, v).restitution_tangential is None  # head-on: no tangential motion to restitute


@pytest.mark.parametrize("angle", [-1.0, 80.0, 95.0, float("nan")])
def test_an_impossible_angle_is_refused_before_lammps(small_hot_pair, angle):
    from multiscale.errors import ParameterError
    with pytest.raises(ParameterError, match="angle"):
        collide(small_hot_pair, 0.5, angle=angle)
