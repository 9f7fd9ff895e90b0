"""Bad input is refused with a message naming the parameter and its range, before any LAMMPS instance exists."""
import math

import pytest

import multiscale.lammps
from multiscale.atomistic import collide, colliding_pair, run_collision
from multiscale.atomistic.sweep import run_sweep
from multiscale.cli import main
from multiscale.errors import ParameterError


@pytest.fixture
def no_engine(monkeypatch):
    """Fail the test if anything tries to start LAMMPS."""
    def forbidden(*a, **k):
        raise AssertionError("a LAMMPS instance was created")
    monkeypatch.setattr(multiscale.lammps, "new_instance", forbidden)
    monkeypatch.setattr("multiscale.atomistic.potential.new_instance", forbidden)


@pytest.mark.parametrize("kwargs,name,allowed", [
    (dict(radius=1.9, velocity=0.1), "radius", "[2.0, 60.0]"),
    (dict(radius=6.5, velocity=0.0), "velocity", "(0.0, 20.0]"),
    (dict(radius=6.5, velocity=-1.0), "velocity", "(0.0, 20.0]"),
    (dict(radius=6.5, velocity=math.nan), "velocity", "(0.0, 20.0]"),
    (dict(radius=6.5, velocity=math.inf), "velocity", "(0.0, 20.0]"),
    (dict(radius=6.5, velocity=0.1, temperature=-0.01), "temperature", "[0.0, 1.0]"),
    (dict(radius=6.5, velocity=0.1, dt=0.0), "dt", "(0.0, 0.02]"),
    (dict(radius=6.5, velocity=0.1, dt=-0.005), "dt", "(0.0, 0.02]"),
    (dict(radius=6.5, velocity=0.1, dt=0.05), "dt", "(0.0, 0.02]"),
    (dict(radius=6.5, velocity=0.1, thermostat_steps=-5), "thermostat_steps", "[0,"),
    (dict(radius=6.5, velocity=0.1, seed=0), "seed", "[1,"),
    (dict(radius=6.5, velocity=0.1, check_every=30, sample_every=20), "check_every", "multiple"),
    (dict(radius=6.5, velocity=0.1, trajectory="traj$x.dump"), "trajectory", "without quotes, $"),
])
def test_run_collision_refuses_bad_input_before_lammps(no_engine, kwargs, name, allowed):
    with pytest.raises(ParameterError) as err:
        run_collision(**kwargs)
    assert err.value.name == name
    assert name in str(err.value) and allowed in str(err.value)


def test_collide_refuses_non_pair(no_engine):
    with pytest.raises(ParameterError, match="atoms"):
        collide("not atoms", 0.1)
    with pytest.raises(ParameterError, match="velocity"):
        collide(colliding_pair(3.0), -0.1)


def test_sweep_refuses_bad_input_before_lammps(no_engine, tmp_path):
    with pytest.raises(ParameterError, match="velocities"):
        run_sweep(6.5, [0.1, -0.2], 2, tmp_path)
    with pytest.raises(ParameterError, match="seeds"):
        run_sweep(6.5, [0.1], 0, tmp_path)
    assert not any(tmp_path.iterdir())


@pytest.mark.parametrize("argv,name", [
    (["collide", "--radius", "1.5", "--velocity", "0.1"], "radius"),
    (["collide", "--radius", "6.5", "--velocity", "nan"], "velocity"),
    (["collide", "--radius", "6.5", "--velocity", "0.1", "--temperature", "-1"], "temperature"),
    (["collide", "--radius", "6.5", "--velocity", "0.1", "--dt", "0"], "dt"),
])
def test_cli_exit_code_2_with_message(no_engine, capsys, argv, name):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert f"{name}=" in err and "must be" in err


def test_settings_and_their_fields_together_are_refused(no_engine):
    from multiscale.atomistic import NVESettings
    with pytest.raises(ParameterError, match="settings"):
        run_collision(3.0, 0.5, settings=NVESettings(), sample_every=10)


def test_negative_damping_is_refused_not_dropped():
    from multiscale.mesoscale import REPORT_REGIME, ContactModel
    with pytest.raises(ParameterError, match="damping=-5"):
        ContactModel.from_material(REPORT_REGIME, damping=-5.0)
    assert ContactModel.from_material(REPORT_REGIME, damping=0.0).damping is None  # zero: no damping sub-model


def test_wall_command_words_are_checked():
    from multiscale.mesoscale import REPORT_REGIME, ContactModel, FlatWall
    wall = FlatWall(ContactModel.from_material(REPORT_REGIME))
    with pytest.raises(ParameterError, match="group"):
        wall.commands(group="all; delete_atoms")
