"""ASE-native use: the public LJ calculator on any Atoms, with or without a cell, under ASE's own dynamics and
optimisers; energies and forces on every Atoms a run returns; observers of long runs; package-level exports."""
import fcntl
import json
import os
import pty
import struct
import subprocess
import sys
import termios

import numpy as np
import pytest
from ase import Atoms
from ase.cluster import Octahedron
from ase.md.langevin import Langevin
from ase.md.verlet import VelocityVerlet
from ase.optimize import BFGS
from scipy.spatial.distance import pdist

from multiscale.atomistic import colliding_pair, collide, lj_calculator, lj_sphere, run_collision, run_sweep, \
    thermalize
from multiscale.atomistic.lattice import fcc_lattice_constant, lj_pair_energy
from multiscale.contact import jkr_equilibrium
from multiscale.bridge import fit_dissipation, load_handoff
from multiscale.errors import ParameterError
from multiscale.mesoscale import find_fragments, generate, run_campaign, throw, write_aggregate
from multiscale.laws import ContactModel
from multiscale.mesoscale.material import REPORT_REGIME as M
from multiscale.progress import Observer, Progress, TerminalBar

A = fcc_lattice_constant(2.5)
OVERLAP = jkr_equilibrium(M.pair_contact()).overlap


def _lj_sum(positions) -> float:
    """Total energy of one particle: every pair LJ cut and shifted at 2.5 sigma (epsilon)."""
    return float(lj_pair_energy(pdist(positions), 2.5).sum())


def _energy_forces(atoms):
    atoms.calc = lj_calculator(atoms)
    e, f = atoms.get_potential_energy(), atoms.get_forces()
    atoms.calc.clean()
    return e, f


@pytest.mark.parametrize("make", [lambda: lj_sphere(3.0), lambda: Octahedron("Cu", 4, latticeconstant=A)],
                         ids=["lj_sphere", "ase.cluster.Octahedron"])
def test_calculator_on_atoms_without_a_cell_is_the_pair_sum(make):
    atoms = make()
    assert atoms.cell.rank == 0
    e, f = _energy_forces(atoms)
    assert e == pytest.approx(_lj_sum(atoms.positions), rel=1e-12)
    boxed = atoms.copy()
    boxed.cell = [40.0, 40.0, 40.0]
    boxed.center()
    e_box, f_box = _energy_forces(boxed)
    assert e == pytest.approx(e_box, rel=1e-12) and np.abs(f - f_box).max() < 1e-10
    assert np.abs(f.sum(axis=0)).max() < 1e-9  # Newton's third law


def test_particle_labels_set_the_cutoff_between_two_particles():
    """Two spheres labelled by arrays['particle'] interact by WCA across, LJ within: an exact pair sum."""
    pair = colliding_pair(3.0)
    pair.positions[pair.arrays["particle"] == 1] -= [0.0, 0.0, pair.info["gap_sigma"] - 0.7]  # facets 0.7 apart
    e, _ = _energy_forces(pair)
    lab = pair.arrays["particle"]
    same = _lj_sum(pair.positions[lab == 0]) + _lj_sum(pair.positions[lab == 1])
    r = np.linalg.norm(pair.positions[lab == 0][:, None] - pair.positions[lab == 1][None], axis=2).ravel()
    cross = float(np.where(r < 2 ** (1 / 6), 4 * (r ** -12 - r ** -6) + 1.0, 0.0).sum())
    assert cross > 0.1
    assert e == pytest.approx(same + cross, rel=1e-12)
    bad = pair.copy()
    bad.arrays["particle"][0] = 2
    with pytest.raises(ParameterError, match=r"particle"):
        lj_calculator(bad)


def test_ase_velocity_verlet_conserves_energy_and_langevin_and_bfgs_run():
    sphere = lj_sphere(3.0)  # no cell
    sphere.set_velocities(np.random.default_rng(1).normal(0.0, 0.15, (len(sphere), 3)))
    sphere.calc = lj_calculator(sphere)
    e0 = sphere.get_total_energy()
    VelocityVerlet(sphere, timestep=0.005).run(400)  # ASE time unit = tau here
    drift = abs(sphere.get_total_energy() - e0) / abs(e0)
    assert drift < 1e-5
    Langevin(sphere, timestep=0.005, temperature_K=0.02 / 8.617333262e-5, friction=0.1,
             fixcm=False, rng=np.random.default_rng(2)).run(50)
    before = sphere.get_potential_energy()
    BFGS(sphere, logfile=None).run(fmax=1e-3, steps=300)
    assert sphere.get_potential_energy() < before and np.abs(sphere.get_forces()).max() < 1e-3
    sphere.calc.clean()


def test_thermalize_and_collide_return_atoms_with_energy_and_forces():
    hot = thermalize(colliding_pair(3.0), 0.02, 300, seed=2)
    e_ref, f_ref = _energy_forces(hot.copy())
    assert hot.get_potential_energy() == pytest.approx(e_ref, rel=1e-12)
    assert np.abs(hot.get_forces() - f_ref).max() < 1e-9
    res = collide(hot, 1.0)
    assert res.atoms.get_potential_energy() == pytest.approx(res.budget.potential[-1], rel=1e-10)
    assert res.atoms.get_forces().shape == (len(hot), 3)


def test_throw_returns_atoms_with_contact_energy_forces_and_masses():
    law = ContactModel.from_material(M, damping=50.0, friction=0.5)
    res = throw(generate(40, 2.05, 1.3, "pca", seed=3, overlap=OVERLAP), M, law, 1.0, wall_adhesion=False)
    a = res.atoms
    assert a.get_potential_energy() == pytest.approx(res.potential_after, rel=1e-12)
    assert np.allclose(a.get_masses(), M.mass)
    assert a.get_kinetic_energy() == pytest.approx(0.5 * M.mass * (a.get_velocities() ** 2).sum(), rel=1e-12)
    assert a.get_forces().shape == (40, 3) and np.isfinite(a.get_forces()).all()
    frag = find_fragments(a)
    assert frag.sizes.tolist() == res.fragment_sizes
    assert np.array_equal(frag.labels, find_fragments(a.positions, a.arrays["radius"]).labels)


def test_find_fragments_needs_radii():
    with pytest.raises(ParameterError, match="radii"):
        find_fragments(Atoms("X2", positions=[[0, 0, 0], [0, 0, 1]]))
    with pytest.raises(ParameterError, match="radii"):
        find_fragments(np.zeros((2, 3)))


def test_observers_see_every_stage_and_change_nothing():
    pair = colliding_pair(3.0)
    quiet = thermalize(pair, 0.02, 500, seed=3)
    seen = []
    watched = thermalize(pair, 0.02, 500, seed=3, observer=seen.append, observe_every=120)
    assert np.array_equal(quiet.get_velocities(), watched.get_velocities())  # chunked runs: the same trajectory
    assert [p.step for p in seen] == [120, 240, 360, 480, 500] and seen[-1].done
    assert seen[0].stage == "thermalize" and seen[0].units == "lj" and seen[0].time == pytest.approx(0.6)
    seen.clear()
    res = collide(watched, 1.0, observer=seen.append, observe_every=400)
    assert seen[-1].done and seen[-1].time == pytest.approx(res.stop_time) and seen[-1].stage == "collide"
    assert all(b.step - a.step >= 400 for a, b in zip(seen[:-2], seen[1:-1], strict=True))
    seen.clear()
    law = ContactModel.from_material(M, damping=50.0, friction=0.5)
    out = throw(generate(20, 2.05, 1.3, "pca", seed=1, overlap=OVERLAP), M, law, 1.0, wall_adhesion=False,
                observer=seen.append, observe_every=2000)
    assert seen and seen[-1].done and seen[-1].step == out.steps and seen[-1].units == "dem_reduced"
    assert [p.done for p in seen].count(True) == 1  # the end, once


def test_bad_observers_are_refused_before_anything_runs():
    with pytest.raises(ParameterError, match="observer"):
        thermalize(colliding_pair(3.0), observer="print")
    with pytest.raises(ParameterError, match="observe_every"):
        Observer(print, 0)
    with pytest.raises(ParameterError, match="observer"):
        run_collision(3.0, 1.0, ranks=2, observer=print)


def test_terminal_bar_is_off_off_a_terminal(capsys):
    bar = TerminalBar("x")  # pytest captures stdout: not a terminal
    assert bar.observer is None
    Observer(None)(Progress("throw", 1, 0.1, 1.0, "dem_reduced", True))
    assert capsys.readouterr().err == ""


def test_package_exports():
    assert all(callable(f) for f in (run_sweep, fit_dissipation, load_handoff, run_campaign))


def _on_a_terminal(args: list[str], tmp_path) -> str:
    """Run the CLI with stdout and stderr on a pseudo-terminal; what the terminal showed."""
    leader, follower = pty.openpty()
    fcntl.ioctl(follower, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))  # a 100-column terminal
    proc = subprocess.Popen([sys.executable, "-m", "multiscale", *args], stdout=follower, stderr=follower,
                            cwd=tmp_path)
    os.close(follower)
    shown = b""
    while True:
        try:
            chunk = os.read(leader, 4096)
        except OSError:  # the child closed the terminal
            break
        if not chunk:
            break
        shown += chunk
    proc.wait(timeout=120)
    os.close(leader)
    assert proc.returncode == 0, shown.decode(errors="replace")
    return shown.decode(errors="replace")


def test_cli_shows_a_bar_on_a_terminal_and_nothing_extra_with_json(tmp_path):
    agg = generate(30, 2.05, 1.3, "pca", seed=4, overlap=OVERLAP)
    write_aggregate(agg, tmp_path / "agg.extxyz")
    args = ["impact", "--aggregate", "agg.extxyz", "--velocity", "2", "--no-wall-adhesion"]
    assert "impact (throw)" in _on_a_terminal(args, tmp_path)
    quiet = _on_a_terminal([*args, "--json"], tmp_path)
    assert "impact (throw)" not in quiet and json.loads(quiet)["units"] == "dem_reduced"
