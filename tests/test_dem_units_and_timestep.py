"""DEM reduced units, SI conversion, stiffness softening (dynamical similarity in LAMMPS) and the time step."""
import dataclasses
import math

import pytest

from multiscale.contact import hertz_contact_time, sticking_velocity
from multiscale.errors import ParameterError
from multiscale.laws import ContactModel
from multiscale.mesoscale.material import REPORT_REGIME, SILICA_SI, from_si, soften, softened_speed
from multiscale.mesoscale.contact_law import contact_from
from multiscale.mesoscale.settle import SettleRule
from multiscale.mesoscale.timestep import MAX_SPEED, ImpactSpeed, check_speed, choose_timestep
from multiscale.mesoscale.two_body import impact
from multiscale.units import DEMUnits


def test_dem_units_silica():
    u = DEMUnits(1e-6, 2200.0)
    assert u.mass == pytest.approx(2200 * math.pi * 1e-18 / 6)
    assert u.time == pytest.approx(math.sqrt(1e-6 / 9.80665))
    assert u.unit("velocity") == pytest.approx(math.sqrt(9.80665e-6))
    assert u.unit("force") == pytest.approx(u.mass * 9.80665)
    assert u.unit("stress") == pytest.approx(u.mass * 9.80665 / 1e-12)
    assert u.to_si(u.to_reduced(3.7, "surface_energy"), "surface_energy") == pytest.approx(3.7)
    with pytest.raises(ParameterError, match="diameter"):
        DEMUnits(0.0, 2200.0)


def test_material_from_si_refuses_bad_values():
    for key, bad in (("youngs_modulus", 0.0), ("poisson", 0.5), ("surface_energy", -1.0), ("diameter", 0.0),
                     ("density", -1.0)):
        with pytest.raises(ParameterError, match=key):
            from_si(**(SILICA_SI | {key: bad}))


def test_softening_records_and_composes():
    m = from_si(**SILICA_SI)
    s = soften(soften(m, 10.0), 100.0)
    assert s.youngs_modulus == pytest.approx(m.youngs_modulus / 1000)
    assert s.surface_energy / s.youngs_modulus == pytest.approx(m.surface_energy / m.youngs_modulus)
    assert s.softening["factor"] == pytest.approx(1000) and s.softening["velocity"] == pytest.approx(1000 ** -0.5)
    assert softened_speed(s, 2.0) == pytest.approx(2.0 / math.sqrt(1000))
    # sticking speed scales as s^(-1/2): the adhesion-to-kinetic ratio at the scaled speed is the physical one
    assert sticking_velocity(s.pair_contact()) == pytest.approx(sticking_velocity(m.pair_contact()) / math.sqrt(1000))


def test_softened_impact_is_dynamically_similar_in_lammps():
    m, s = REPORT_REGIME, soften(REPORT_REGIME, 100.0)
    law_m = ContactModel.from_material(m, damping=20.0)
    law_s = ContactModel.from_material(s, damping=20.0 / math.sqrt(100.0))  # eta ~ 1/time
    v = 2.0 * sticking_velocity(m.pair_contact())
    tc = hertz_contact_time(m.pair_contact(), v)
    a = impact(m, law_m, v, tc / 2000, 20 * tc)
    b = impact(s, law_s, softened_speed(s, v), 10 * tc / 2000, 200 * tc)
    assert b.restitution == pytest.approx(a.restitution, rel=2e-3)
    assert b.contact_duration == pytest.approx(10 * a.contact_duration, rel=2e-3)


def test_timestep_choice_and_refusal():
    c = REPORT_REGIME.pair_contact()
    ts = choose_timestep(c, 100.0)
    assert ts.dt == pytest.approx(min(ts.contact_time / 50, 0.2 * ts.rayleigh_time))
    assert ts.skin >= 2 * 10 * 100.0 * ts.dt
    with pytest.raises(ParameterError, match=r"dt must be <= .*stability limit"):
        choose_timestep(c, 100.0, dt=2 * ts.limit)
    assert choose_timestep(c, 100.0, dt=ts.limit).dt == ts.limit
    with pytest.raises(ParameterError, match="max_speed.*radius"):
        choose_timestep(REPORT_REGIME.wall_contact(), 300.0)


def test_impact_speed_is_checked_once_with_one_range(monkeypatch):
    """One definition of an impact speed, (0, MAX_SPEED] d/sqrt(d/g); a checked one is passed on, not rechecked."""
    for bad in (0.0, -1.0, float("nan"), float("inf"), 2 * MAX_SPEED, "1"):
        with pytest.raises(ParameterError, match="velocity"):
            check_speed("velocity", bad)
    v = check_speed("velocity", 2)
    assert isinstance(v, ImpactSpeed) and v == 2.0 and check_speed("other", v) is v
    calls = []
    import multiscale.mesoscale.timestep as timestep
    real = timestep.check_real
    monkeypatch.setattr(timestep, "check_real", lambda *a, **k: calls.append(a[0]) or real(*a, **k))
    timestep.impact_timestep(REPORT_REGIME, 1.0)
    assert calls.count("velocity") == 1 and "max_speed" not in calls  # impact_timestep checks, choose_timestep reuses
    material, law = contact_from(None)
    with pytest.raises(ParameterError, match=r"velocity.*1000000"):  # the settle rule has the throw's range
        SettleRule(material, law, [0.5, 0.5], 2 * MAX_SPEED, False, max_time=1.0)


@pytest.mark.parametrize("speed", [0.01, 1.0, 100.0])
@pytest.mark.parametrize("wall", [False, True])
def test_impacts_from_0p01_to_100_with_automatic_dt(speed, wall):
    law = ContactModel.from_material(REPORT_REGIME, damping=20.0, friction=0.5)
    contact = REPORT_REGIME.wall_contact() if wall else REPORT_REGIME.pair_contact()
    ts = choose_timestep(contact, speed)
    res = impact(REPORT_REGIME, law, speed, ts.dt, 30 * ts.contact_time, wall=wall)
    expected_atoms = 1 if wall else 2
    assert res.atoms_left == expected_atoms
    assert res.stuck == (speed < sticking_velocity(contact))
    assert 0.0 <= res.restitution < 1.0


def test_elastic_hertz_at_speed_100_keeps_e_1():
    dry = dataclasses.replace(REPORT_REGIME, surface_energy=0.0)
    ts = choose_timestep(dry.pair_contact(), 100.0)
    res = impact(dry, ContactModel.from_material(dry), 100.0, ts.dt, 5 * ts.contact_time)
    assert res.restitution == pytest.approx(1.0, abs=1e-3)
