"""A wall impact's trajectory read back three ways (the LAMMPS dump by ase.io and MDAnalysis, its extended-XYZ twin
by ase.io), each frame's time and kinetic energy checked against the run's own numbers."""
import json

import ase.io
import numpy as np
import pytest

from multiscale.cli import main
from multiscale.contact import jkr_equilibrium
from multiscale.dump import dump_index
from multiscale.errors import ParameterError
from multiscale.io import write_json
from multiscale.mesoscale.aggregate import generate, write_aggregate
from multiscale.laws import ContactModel
from multiscale.mesoscale.impact import throw
from multiscale.mesoscale.material import REPORT_REGIME as M
from multiscale.mesoscale.trajectory import to_universe

LAW = ContactModel.from_material(M, damping=50.0, friction=0.5)
OVERLAP = jkr_equilibrium(M.pair_contact()).overlap


def _kinetic(masses, radii, v, omega):
    """Translational + rotational kinetic energy of solid spheres, m g d."""
    return 0.5 * np.sum(masses[:, None] * v ** 2) + 0.5 * np.sum(0.4 * masses * radii ** 2 * (omega ** 2).sum(1))


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """``multiscale impact --trajectory`` of 30 spheres at v = 3 with the step following the contacts (it grows
    ~3x after the impact, so frame times are not step x dt)."""
    tmp = tmp_path_factory.mktemp("impact")
    write_aggregate(generate(30, 2.05, 1.3, "pca", seed=2, overlap=OVERLAP), tmp / "agg.extxyz")
    out = tmp / "run"
    assert main(["impact", "--aggregate", str(tmp / "agg.extxyz"), "--velocity", "3", "--follow-contacts", "--out",
                 str(out), "--trajectory", "--json"]) == 0
    return out


def test_impact_writes_a_dump_with_types_and_an_extxyz_twin_in_ase_units(run_dir):
    assert {p.name for p in run_dir.iterdir()} == {"result.json", "final.extxyz", "trajectory.lammpstrj",
                                                  "trajectory.extxyz"}
    res = json.loads((run_dir / "result.json").read_text())
    assert res["dt_max"] > 1.5 * res["dt"]  # the step changed: times must come from the step history
    steps, counts = dump_index(run_dir / "trajectory.lammpstrj")
    frames = ase.io.read(run_dir / "trajectory.extxyz", ":")
    assert len(frames) == len(steps) == len(res["frame_times"]) > 100 and set(counts) == {30}
    times = np.array([f.info["time"] for f in frames])
    assert times == pytest.approx(res["frame_times"], rel=1e-12) and np.all(np.diff(times) > 0)
    # the last frame is the stop: its time, from the steps and the step history, is the run's own stop time
    assert frames[-1].info["step"] == res["steps"] and times[-1] == pytest.approx(res["stop_time"], rel=1e-12)
    assert abs(steps[-1] * res["dt"] - res["stop_time"]) > 0.1 * res["stop_time"]  # step x dt would be wrong
    first, last = frames[0], frames[-1]
    assert set(first.get_chemical_symbols()) == {"X"} and first.info["units"] == "dem_reduced"
    assert first.get_masses() == pytest.approx(np.full(30, M.mass)) and set(first.arrays["type"]) == {1}
    assert first.arrays["radius"] == pytest.approx(np.full(30, 0.5)) and list(first.arrays["id"]) == list(
        range(1, 31))
    # every sphere at v0 at the start; at the stop translation + spin as the run counted them (9-digit dump)
    assert first.get_kinetic_energy() == pytest.approx(res["kinetic_before"], rel=1e-8)
    assert np.allclose(first.get_velocities(), [0.0, 0.0, -3.0])
    kin = _kinetic(last.get_masses(), last.arrays["radius"], last.get_velocities(), last.arrays["omega"])
    assert kin == pytest.approx(res["kinetic_after"], rel=1e-6)
    assert kin != pytest.approx(last.get_kinetic_energy(), rel=1e-3)  # the spin counts
    # ase.io reads the dump itself too (type column): same frames, same positions
    raw = ase.io.read(run_dir / "trajectory.lammpstrj", ":", format="lammps-dump-text")
    assert len(raw) == len(frames) and raw[-1].positions == pytest.approx(last.positions, abs=1e-6)


def test_to_universe_has_radii_masses_types_and_each_frames_time(run_dir):
    res = json.loads((run_dir / "result.json").read_text())
    u = to_universe(run_dir)
    assert u.trajectory.n_frames == len(res["frame_times"]) and len(u.atoms) == 30
    assert u.atoms.radii == pytest.approx(np.full(30, 0.5)) and u.atoms.masses == pytest.approx(np.full(30, M.mass))
    assert set(u.atoms.types) == {"1"} and u.trajectory.dt == pytest.approx(res["dt"], rel=1e-12)
    assert [ts.time for ts in u.trajectory] == pytest.approx(res["frame_times"], rel=1e-12)
    ts = u.trajectory[-1]
    omega = np.column_stack([ts.data[k] for k in ("omegax", "omegay", "omegaz")])
    kin = _kinetic(u.atoms.masses, u.atoms.radii, u.atoms.velocities.astype(float), omega)
    assert ts.time == pytest.approx(res["stop_time"], rel=1e-12)
    assert kin == pytest.approx(res["kinetic_after"], rel=1e-5)  # MDAnalysis keeps float32 velocities
    ts = u.trajectory[0]
    assert _kinetic(u.atoms.masses, u.atoms.radii, u.atoms.velocities.astype(float), 0 * omega) == pytest.approx(
        res["kinetic_before"], rel=1e-6)


def test_departed_spheres_leave_the_frames_and_mdanalysis_is_refused_such_a_run(tmp_path):
    """drop_departed removes fragments that left for good: they leave the dump and the twin (frames shrink)."""
    small = generate(30, 2.05, 1.3, "pca", seed=2, overlap=OVERLAP)
    res = throw(small, M, LAW, 10.0, wall_adhesion=False, drop_departed=True, trajectory=tmp_path / "t.lammpstrj")
    assert res.spheres_removed > 0 and res.trajectory_extxyz == str(tmp_path / "t.extxyz")
    frames = ase.io.read(res.trajectory_extxyz, ":")
    sizes = [len(f) for f in frames]
    assert sizes[0] == 30 and sizes[-1] == 30 - res.spheres_removed and sizes == sorted(sizes, reverse=True)
    assert frames[0].get_kinetic_energy() == pytest.approx(res.kinetic_before, rel=1e-8)
    assert [f.info["time"] for f in frames] == pytest.approx(res.frame_times, rel=1e-12)
    write_json(tmp_path / "result.json", res.to_dict())
    with pytest.raises(ParameterError, match="one atom count"):
        to_universe(tmp_path)


def test_no_trajectory_no_trajectory_fields_and_other_folders_are_refused(tmp_path):
    one = generate(2, 2.05, 1.3, "pca", seed=1, overlap=OVERLAP)
    res = throw(one, M, LAW, 0.5, max_time=0.5)
    assert res.trajectory is None and not {"trajectory", "trajectory_extxyz", "frame_times"} & set(res.to_dict())
    with pytest.raises(ParameterError, match="result.json"):
        to_universe(tmp_path)
    write_json(tmp_path / "result.json", res.to_dict())
    with pytest.raises(ParameterError, match="--trajectory"):
        to_universe(tmp_path)
    write_json(tmp_path / "result.json", {"units": "lj", "dt": 0.005})
    with pytest.raises(ParameterError, match="dem_reduced"):
        to_universe(tmp_path)
    with pytest.raises(ParameterError, match="extxyz"):  # the dump would be overwritten by its own twin
        throw(one, M, LAW, 0.5, max_time=0.5, trajectory=tmp_path / "t.extxyz")
    assert not (tmp_path / "t.extxyz").exists()
