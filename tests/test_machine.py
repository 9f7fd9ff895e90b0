"""The machine-speed probe that scales every cost estimate: measured, applied, and refused when set badly."""
import pytest

from multiscale.atomistic.cost import estimate_collision
from multiscale.cli import main
from multiscale.errors import ParameterError
from multiscale.machine import SPEED_VARIABLE, machine_speed, probe_rate
from multiscale.pipeline import plan_pipeline
from multiscale.scene import load_scene


@pytest.fixture(autouse=True)
def fresh_speed():
    """Each test measures or reads the speed anew and leaves no cached value behind."""
    machine_speed.cache_clear()
    yield
    machine_speed.cache_clear()


def test_the_probe_measures_a_plausible_speed(monkeypatch):
    """A real LAMMPS run: a 2-core VM runs LJ at 0.3-3 M atom-steps per second (issue 29's days: 1-3 M for the
    protocol), so the speed against the reference day lies well inside [0.05, 20]; it is measured once per process."""
    monkeypatch.delenv(SPEED_VARIABLE, raising=False)
    rate = probe_rate()
    assert 1e5 < rate < 5e7
    speed = machine_speed()
    assert 0.05 < speed < 20.0 and machine_speed() == speed  # cached: the second call runs nothing


def test_every_estimate_is_scaled_by_the_speed(monkeypatch):
    """Half the speed, twice the seconds: one collision (1 rank; 2 ranks keep their launch cost) and every stage of
    the default pipeline's plan."""
    def at(speed):
        monkeypatch.setenv(SPEED_VARIABLE, str(speed))
        machine_speed.cache_clear()
        return estimate_collision(3.0, 0.5), estimate_collision(6.5, 0.5, ranks=2), plan_pipeline(load_scene())
    (one, two, plan), (one_slow, two_slow, plan_slow) = at(1.0), at(0.5)
    assert one_slow["estimated_seconds"] == pytest.approx(2 * one["estimated_seconds"], rel=1e-12)
    assert "speed now 0.50" in one_slow["rule"] and "speed now 1.00" in one["rule"]
    launch = 0.9
    assert two_slow["estimated_seconds"] - launch == pytest.approx(2 * (two["estimated_seconds"] - launch), rel=1e-9)
    for fast, slow in zip(plan["stages"], plan_slow["stages"], strict=True):
        assert slow["core_seconds"] == pytest.approx(2 * fast["core_seconds"], rel=1e-12), fast["stage"]
    assert "speed now 0.50" in plan_slow["rule"]


@pytest.mark.parametrize("text", ["fast", "0", "-1", "nan", "inf", "1e9", "1,5"])
def test_a_bad_speed_variable_is_refused_by_name(monkeypatch, text, capsys):
    monkeypatch.setenv(SPEED_VARIABLE, text)
    with pytest.raises(ParameterError, match=SPEED_VARIABLE):
        machine_speed()
    machine_speed.cache_clear()
    assert main(["collide", "--radius", "3", "--velocity", "0.5", "--dry-run"]) == 2
    assert SPEED_VARIABLE in capsys.readouterr().err
