"""A real collision trajectory read back: per-frame analysis through MDAnalysis, the extended-XYZ twin through
ase.io, each checked against the run's own numbers."""
import json

import ase.io
import numpy as np
import pytest

from multiscale.atomistic.collision import collide
from multiscale.atomistic.trajectory import FRAME_UNITS, CollisionFrames, collision_universe, to_universe
from multiscale.errors import ParameterError
from multiscale.io import write_json
from multiscale.units import TAU_PS, lj_to_metal, metal_to_lj


@pytest.fixture(scope="module")
def dumped(small_hot_pair, tmp_path_factory):
    path = tmp_path_factory.mktemp("traj") / "trajectory.lammpstrj"
    result = collide(small_hot_pair, 1.0, trajectory=path)
    return result, path


def test_frames_reproduce_the_runs_own_budget_and_neck(dumped):
    result, path = dumped
    u = collision_universe(path)
    ps_per_step = lj_to_metal(0.005, "time")  # MDAnalysis's own time unit is ps: the metal mapping's
    assert u.trajectory[1].time - u.trajectory[0].time == pytest.approx(200 * ps_per_step, rel=1e-9)
    assert u.atoms.masses == pytest.approx(np.ones(len(u.atoms)))
    res = CollisionFrames(u).run().results
    assert set(FRAME_UNITS) <= set(res)
    # frame times: LAMMPS steps x dt, back in tau (a dump every 200 steps of 0.005 tau)
    assert np.diff(res.time) == pytest.approx(np.full(len(res.time) - 1, 1.0), rel=1e-9)
    # frame 0 is the start of NVE: the centre-of-mass kinetic energy the budget starts from (dump: 6 digits)
    assert res.kinetic_cm[0] == pytest.approx(result.kinetic_cm_initial, rel=1e-4)
    assert res.approach_speed[0] == pytest.approx(1.0, abs=0.02)
    # the neck at the closest check: the dump holds that frame (checks and frames both every 200 steps)
    assert res.neck_radius[np.argmin(res.separation)] == pytest.approx(result.neck_radius, abs=1e-3)
    assert res.neck_radius[0] == 0.0 and res.separation.min() < res.separation[0]
    # the particles recede at the end, slower than they came (e_cm < 1), and warmer
    assert res.approach_speed[-1] < 0 and -res.approach_speed[-1] < 1.0
    assert res.temperature.max() <= result.max_temperature * 1.05 and res.thermal[-1] > res.thermal[0]


def test_a_missing_trajectory_is_refused(tmp_path):
    with pytest.raises(ParameterError, match="trajectory"):
        collision_universe(tmp_path / "none.lammpstrj")
    with pytest.raises(ParameterError, match="dt"):
        collision_universe(__file__, dt=1.0)


def _kinetic_cm(v, particle):
    """Both particles' centre-of-mass kinetic energy of unit-mass atoms, epsilon (v in sigma/tau)."""
    return sum(0.5 * (particle == k).sum() * float(np.sum(v[particle == k].mean(axis=0) ** 2)) for k in (0, 1))


def test_the_extxyz_twin_reads_in_ase_with_argon_krypton_unit_masses_and_lj_velocities(dumped):
    result, path = dumped
    assert result.trajectory_extxyz == str(path.with_suffix(".extxyz"))
    frames = ase.io.read(result.trajectory_extxyz, ":")  # the format from the suffix
    assert len(frames) == path.read_text().count("ITEM: TIMESTEP") > 3
    first, last = frames[0], frames[-1]
    symbols = np.array(first.get_chemical_symbols())
    assert set(symbols[first.arrays["particle"] == 0]) == {"Ar"} and set(symbols[first.arrays["particle"] == 1]) \
        == {"Kr"}
    assert first.get_masses() == pytest.approx(np.ones(result.n_atoms)) and first.info["units"] == "lj"
    assert "tau" in first.info["units_note"]
    # times: LAMMPS step x dt in tau (= ASE time units), a frame every 200 steps of 0.005 tau, the last at the stop
    assert [f.info["time"] for f in frames] == pytest.approx(np.arange(len(frames)) * 1.0, abs=1e-12)
    assert last.info["time"] == pytest.approx(result.stop_time, rel=1e-12)
    # velocities in sigma/tau: the run's own kinetic energies, at the start (K_cm) and at the stop (all of it)
    assert _kinetic_cm(first.get_velocities(), first.arrays["particle"]) == pytest.approx(
        result.kinetic_cm_initial, rel=1e-5)
    own = 0.5 * float(np.sum(result.atoms.get_velocities() ** 2))
    assert last.get_kinetic_energy() == pytest.approx(own, rel=1e-6)
    assert last.positions == pytest.approx(result.atoms.positions, abs=1e-4)
    # what ase.io makes of the dump itself: H/He with their own masses, 2.45x the kinetic energy
    raw = ase.io.read(path, -1, format="lammps-dump-text")
    assert raw.get_kinetic_energy() / own == pytest.approx(np.mean([1.008, 4.0026]), rel=0.02)


def test_a_stop_off_the_dump_schedule_is_appended_as_the_last_frame(small_hot_pair, tmp_path):
    result = collide(small_hot_pair, 1.0, trajectory=tmp_path / "t.lammpstrj", trajectory_every=700)
    steps = round(result.stop_time / result.dt)
    assert steps % 700  # the stop is not a dump step
    frames = ase.io.read(tmp_path / "t.extxyz", ":")
    assert [f.info["step"] for f in frames] == [*range(0, steps, 700), steps]
    assert frames[-1].info["time"] == pytest.approx(result.stop_time, rel=1e-12)
    own = 0.5 * float(np.sum(result.atoms.get_velocities() ** 2))
    assert frames[-1].get_kinetic_energy() == pytest.approx(own, rel=1e-6)
    assert len(collision_universe(tmp_path / "t.lammpstrj").trajectory) == len(frames)


def test_collide_with_a_trajectory_writes_its_frames_with_units(tmp_path, capsys):
    from multiscale.cli import main
    assert main(["collide", "--radius", "3", "--velocity", "1", "--thermostat-steps", "500", "--out",
                 str(tmp_path), "--trajectory", "--json"]) == 0
    lines = (tmp_path / "frames.csv").read_text().splitlines()
    assert lines[0].split(",") == [f"{k} [{u}]" for k, u in FRAME_UNITS.items()]
    n_frames = (tmp_path / "trajectory.lammpstrj").read_text().count("ITEM: TIMESTEP")
    assert len(lines) == n_frames + 1 > 3
    # the folder as an MDAnalysis Universe: dt from result.json, in ps; masses 1; the run's K_cm at the stop
    res = json.loads((tmp_path / "result.json").read_text())
    u = to_universe(tmp_path)
    assert u.trajectory.n_frames == n_frames and u.atoms.masses == pytest.approx(np.ones(res["n_atoms"]))
    assert u.trajectory.dt == pytest.approx(res["dt"] * TAU_PS, rel=1e-12)
    assert u.trajectory[-1].time / TAU_PS == pytest.approx(res["stop_time"], rel=1e-9)
    particle = (np.asarray(u.atoms.types) == "2").astype(int)
    v = metal_to_lj(u.atoms.velocities.astype(float), "velocity")
    assert _kinetic_cm(v, particle) == pytest.approx(res["kinetic_cm_final"], rel=1e-4)
    # the twin beside it says the same in ASE units
    last = ase.io.read(tmp_path / "trajectory.extxyz", -1)
    assert last.get_kinetic_energy() == pytest.approx(0.5 * float(np.sum(v ** 2)), rel=1e-5)


def test_to_universe_refuses_folders_that_are_not_a_collision_with_a_trajectory(tmp_path, small_hot_pair):
    with pytest.raises(ParameterError, match="extxyz"):  # the dump would be overwritten by its own twin
        collide(small_hot_pair, 1.0, trajectory=tmp_path / "t.extxyz")
    assert not any(tmp_path.iterdir())
    with pytest.raises(ParameterError, match="result.json"):
        to_universe(tmp_path)
    write_json(tmp_path / "result.json", {"units": "dem_reduced", "dt": 1e-4})
    with pytest.raises(ParameterError, match="'lj'"):
        to_universe(tmp_path)
    write_json(tmp_path / "result.json", {"units": "lj", "dt": 0.005, "trajectory": None})
    with pytest.raises(ParameterError, match="--trajectory"):
        to_universe(tmp_path)
