"""One LAMMPS run on several MPI ranks: the same physics as one rank, errors that come back whole, the stated rule
for splitting cores between runs and ranks (real two-rank LAMMPS runs at R = 3 sigma)."""
import json
import os

import pytest

from multiscale.atomistic import ranks as ranks_module
from multiscale.atomistic.collision import run_collision
from multiscale.atomistic.ranks import RANKS_MIN_ATOMS, on_ranks, share_cores
from multiscale.cli import main
from multiscale.errors import LammpsError, ParameterError

needs_two_cores = pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="two MPI ranks need two cores")


@needs_two_cores
def test_one_collision_on_two_ranks_is_the_one_rank_collision():
    """Same initial state (velocity create loops over all atoms), so only summation order differs: e_cm, the
    structure and the neck agree to far below the seed-to-seed spread (0.04-0.05 at R = 6.5-11.4)."""
    one = run_collision(3.0, 1.0, seed=2, thermostat_steps=1000, ranks=1)
    two = run_collision(3.0, 1.0, seed=2, thermostat_steps=1000, ranks=2)
    assert two.outcome == one.outcome
    assert two.restitution_cm == pytest.approx(one.restitution_cm, abs=1e-6)
    assert two.restitution == pytest.approx(one.restitution, abs=1e-6)
    assert two.non_fcc_fraction == pytest.approx(one.non_fcc_fraction, abs=2.0 / one.n_atoms)
    assert two.neck_radius == pytest.approx(one.neck_radius, abs=1e-6)
    assert two.n_atoms == one.n_atoms and two.wall_seconds > 0


@needs_two_cores
def test_an_error_on_the_ranks_comes_back_as_itself():
    with pytest.raises(ParameterError, match="dt"):  # raised inside every rank, pickled back by rank 0
        on_ranks(2, run_collision, 3.0, 1.0, 1, 0.02, 100, 5.0)


@needs_two_cores
def test_ranks_that_die_without_a_result_give_a_lammps_error_naming_the_kept_output():
    with pytest.raises(LammpsError, match="no result") as err:
        on_ranks(2, os._exit, 3)
    assert err.value.output_dir and os.path.isfile(os.path.join(err.value.output_dir, "output.txt"))


def test_ranks_out_of_range_are_refused_before_anything_runs(capsys):
    cores = os.cpu_count() or 1
    for bad in (0, cores + 1):
        with pytest.raises(ParameterError, match="ranks"):
            run_collision(3.0, 1.0, ranks=bad)
    assert main(["collide", "--radius", "3", "--velocity", "1", "--ranks", str(cores + 1)]) == 2
    assert "--ranks" in capsys.readouterr().err


def test_share_cores_runs_in_parallel_unless_fewer_large_runs_than_cores(monkeypatch):
    monkeypatch.setattr(ranks_module, "max_ranks", lambda: 4)
    big, small = RANKS_MIN_ATOMS, RANKS_MIN_ATOMS - 1
    assert share_cores(10, big)[:2] == (4, 1)  # enough runs: one rank each, all cores busy
    assert share_cores(4, big)[:2] == (4, 1)
    assert share_cores(2, big)[:2] == (2, 2)  # fewer runs than cores: the cores split between them
    assert share_cores(1, big)[:2] == (1, 4)
    assert share_cores(1, small)[:2] == (1, 1)  # too small for ranks to pay
    assert share_cores(3, big, ranks=2)[:2] == (2, 2)
    assert share_cores(1, big, workers=1)[:2] == (1, 1)  # workers asked for, ranks not: one rank
    with pytest.raises(ParameterError, match="ranks"):
        share_cores(3, big, ranks=2, workers=3)  # 6 ranks on 4 cores
    with pytest.raises(ParameterError, match="ranks"):
        share_cores(3, big, ranks=5)


def test_dry_run_estimates_less_wall_time_on_more_ranks(capsys):
    assert main(["collide", "--radius", "11.4", "--velocity", "1", "--dry-run", "--json", "--ranks", "1"]) == 0
    one = json.loads(capsys.readouterr().out)
    if (os.cpu_count() or 1) < 2:
        return
    assert main(["collide", "--radius", "11.4", "--velocity", "1", "--dry-run", "--json", "--ranks", "2"]) == 0
    two = json.loads(capsys.readouterr().out)
    assert two["ranks"] == 2 and two["n_atoms"] == one["n_atoms"]
    assert one["estimated_seconds"] / 2 < two["estimated_seconds"] < one["estimated_seconds"]
    assert two["memory_mib"] > one["memory_mib"]  # every rank holds its own Python and LAMMPS


@pytest.mark.slow  # two sweeps end to end, ~7 s (one collision on two ranks stays in the default run)
@needs_two_cores
def test_sweep_on_two_ranks_gives_the_one_rank_table_and_says_how_it_ran(tmp_path, capsys):
    args = ["sweep", "--radius", "3", "--velocities", "1.0", "--seeds", "1", "--thermostat-steps", "500", "--json"]
    assert main(args + ["--out", str(tmp_path / "one")]) == 0
    one = json.loads(capsys.readouterr().out)
    assert main(args + ["--out", str(tmp_path / "two"), "--ranks", "2"]) == 0
    two = json.loads(capsys.readouterr().out)
    assert two["table"][0]["restitution_cm_mean"] == pytest.approx(one["table"][0]["restitution_cm_mean"], abs=1e-6)
    parallel = json.loads((tmp_path / "two" / "sweep.json").read_text())["parallel"]
    assert parallel["ranks"] == 2 and parallel["thermalization_ranks"] == 2 and parallel["workers"] == 1
    assert json.loads((tmp_path / "one" / "sweep.json").read_text())["parallel"]["ranks"] == 1  # R = 3 is small


def test_one_large_state_is_thermalised_on_every_core_and_its_speeds_then_run_side_by_side(monkeypatch):
    from multiscale.atomistic.sweep import _share
    monkeypatch.setattr(ranks_module, "max_ranks", lambda: 2)
    one_seed_four_speeds = {(1,): ["v0.1", "v0.5", "v1", "v2"]}
    assert _share(one_seed_four_speeds, RANKS_MIN_ATOMS, None, None)[:3] == (2, 1, 2)
    assert _share(one_seed_four_speeds, RANKS_MIN_ATOMS - 1, None, None)[:3] == (2, 1, 1)  # small: no ranks
    assert _share({(1,): ["a"], (2,): ["b"]}, RANKS_MIN_ATOMS, None, None)[:3] == (2, 1, 1)
    assert _share(one_seed_four_speeds, RANKS_MIN_ATOMS, None, 1)[:3] == (1, 1, 1)  # workers asked: one rank


def test_the_rank_is_read_from_any_launchers_variable(monkeypatch):
    from multiscale.atomistic.ranks import RANK_VARIABLES, rank
    for name in RANK_VARIABLES:
        monkeypatch.delenv(name, raising=False)
    assert rank() == 0
    monkeypatch.setenv("OMPI_COMM_WORLD_RANK", "3")  # Open MPI's mpiexec on PATH
    assert rank() == 3
    monkeypatch.setenv("PMI_RANK", "1")  # MPICH's Hydra first
    assert rank() == 1
