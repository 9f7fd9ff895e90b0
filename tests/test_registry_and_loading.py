"""The thermostat holds the pair in registry; the loading curve gives back a Hertz modulus; the damping table."""
import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from multiscale.atomistic.build import colliding_pair
from multiscale.atomistic.thermalization import thermal_pair, thermalize
from multiscale.atomistic.loading import loading_fit
from multiscale.atomistic.registry import registry
from multiscale.errors import ParameterError
from multiscale.laws import DampingTable


def test_the_held_thermostat_holds_each_particle_still_and_unturned():
    pair = colliding_pair(3.0)
    hot = thermalize(pair, 0.02, 2000, seed=4, registry="held")
    reg = hot.info["registry"]
    assert reg["offset"] < 1e-6 and max(reg["com_shift"]) < 1e-6 and abs(reg["gap_change"]) < 1e-6
    assert max(reg["tilt"]) < 0.5  # degrees: thermal vibration only, no rigid rotation
    for k in (0, 1):  # and each particle's momentum is zero at the start of NVE
        assert np.abs(hot.get_velocities()[hot.arrays["particle"] == k].sum(axis=0)).max() < 1e-8


def test_the_thermal_thermostat_lets_each_particle_drift_and_turn_but_not_the_pair():
    """Nose-Hoover conserves the pair's zero total momentum; each particle keeps a thermal drift and spin, and the
    widened gap of thermal_pair keeps them apart through the thermostat (LJ units)."""
    pair = thermal_pair(3.0, 0.02, 2000, 0.005, "thermal")
    assert pair.info["gap_sigma"] > colliding_pair(3.0).info["gap_sigma"] + 4 * math.sqrt(0.04 / 135) * 10 - 1e-9
    hot = thermalize(pair, 0.02, 2000, seed=4)
    reg, v, part = hot.info["registry"], hot.get_velocities(), hot.arrays["particle"]
    assert hot.info["thermalization"]["registry"] == "thermal"
    assert np.abs(v.sum(axis=0)).max() < 1e-8  # the pair's centre of mass does not drift
    assert min(np.linalg.norm(v[part == k].mean(axis=0)) for k in (0, 1)) > 1e-3  # ~sqrt(kT/M) = 0.012
    assert max(reg["com_shift"]) > 0.01 and max(reg["tilt"]) > 0.5  # degrees: a rigid turn, not vibration
    lower, upper = hot.positions[part == 0], hot.positions[part == 1]
    assert upper[:, 2].min() - lower[:, 2].max() > 2 ** (1 / 6)  # never touched


def test_a_registry_that_is_neither_is_refused_naming_it():
    with pytest.raises(ParameterError, match="registry"):
        thermalize(colliding_pair(3.0), 0.02, 10, registry="aligned")
    with pytest.raises(ParameterError, match="registry"):
        thermal_pair(3.0, registry="free")


def test_registry_sees_a_known_shift_and_turn():
    pair = colliding_pair(3.0)
    moved = pair.copy()
    upper = moved.arrays["particle"] == 1
    c = moved.positions[upper].mean(axis=0)
    turn = np.radians(7.0)
    rot = np.array([[math.cos(turn), -math.sin(turn), 0], [math.sin(turn), math.cos(turn), 0], [0, 0, 1]])
    moved.positions[upper] = (moved.positions[upper] - c) @ rot.T + c + [0.3, 0.4, -0.2]
    reg = registry(pair, moved)
    assert reg["offset"] == pytest.approx(0.5) and reg["gap_change"] == pytest.approx(-0.2)
    assert reg["tilt"] == pytest.approx([0.0, 7.0], abs=1e-9)


def _hertz_budget(modulus, radius, n, v0, dt=0.1):
    """Two equal Hertz spheres (R* = R/2, m* = n/2) meeting at relative speed v0: the budget fields loading_fit
    reads, sampled every dt."""
    r_eff, m_eff = radius / 2, n / 2

    def rhs(_, y):
        d, v = y
        return [v, -(4 / 3) * modulus * math.sqrt(r_eff) * max(d, 0.0) ** 1.5 / m_eff]
    t = np.arange(0.0, 40.0, dt)
    sol = solve_ivp(rhs, (t[0], t[-1]), [-1.0 * v0, v0], t_eval=t, rtol=1e-10, atol=1e-12)
    d, v = sol.y
    return SimpleNamespace(time=t, vz1=v / 2, vz2=-v / 2, inter=np.where(d > 0, 1.0, 0.0), n1=n)


@pytest.mark.parametrize("v0", [0.1, 0.5])
def test_loading_fit_returns_the_hertz_modulus(v0):
    fit = loading_fit(_hertz_budget(60.0, 6.5, 1253, v0), 6.5)
    assert fit["modulus"] == pytest.approx(60.0, rel=0.05) and fit["exponent"] == pytest.approx(2.5, abs=0.1)
    assert fit["samples"] >= 5


def test_loading_fit_needs_a_contact():
    b = _hertz_budget(60.0, 6.5, 1253, 0.1)
    b.inter = np.zeros_like(b.inter)
    assert loading_fit(b, 6.5) is None


def test_damping_table_interpolates_in_log_speed_and_holds_its_ends():
    table = DampingTable((1.0, 100.0), (10.0, 30.0))
    assert table.at(10.0) == pytest.approx(20.0) and table.at(1.0) == 10.0 and table.at(100.0) == 30.0
    assert table.at(0.01) == 10.0 and table.at(1e4) == 30.0  # held outside, and covers() says so
    assert table.covers(50.0) and not table.covers(0.5) and not table.covers(200.0)
    with pytest.raises(ParameterError, match="increasing"):
        DampingTable((2.0, 1.0), (1.0, 1.0))
    with pytest.raises(ParameterError, match="one coefficient per speed"):
        DampingTable((1.0, 2.0), (1.0,))
    with pytest.raises(ParameterError, match="damping_coefficients"):
        DampingTable((1.0,), (-1.0,))
    with pytest.raises(ParameterError, match="velocity"):
        table.at(0.0)
