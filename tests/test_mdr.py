"""The ``mdr`` alternative of issue 24 (multiscale.tradeoff.mdr): real two-sphere LAMMPS runs, DEM reduced units."""
from __future__ import annotations

import math

import pytest

from multiscale.errors import ParameterError
from multiscale.mesoscale.material import REPORT_REGIME, Material
from multiscale.tradeoff import mdr
from multiscale.tradeoff.mdr import (MdrLaw, fit_yield, jkr_impact, mdr_force_at_overlap, mdr_impact,
                                     mdr_restitutions, yield_to_atom, yield_to_dem)

M = REPORT_REGIME
#: A yield stress (m g/d^2) whose yield speed lies between the slow and the fast speed below (about 30 d/sqrt(d/g)).
Y = 5e4


def test_impact_runs_and_dissipates():
    res = mdr_impact(M, MdrLaw.from_material(M, Y), 100.0)
    assert not res.stuck and 0.0 < res.restitution < 1.0
    assert res.restitution < 0.9  # plastic above yield, not merely the numerical loss of an elastic contact
    assert res.radius_after > 0.5 * M.diameter  # mdr conserves the plastically displaced volume
    assert res.steps > 0 and res.seconds > 0


def test_e_falls_with_speed_above_yield():
    slow, mid, fast = mdr_restitutions(M, MdrLaw.from_material(M, Y), [5.0, 50.0, 200.0])
    assert slow > 0.99  # below yield: elastic
    assert slow > mid > fast > 0.0


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf"), "10", True])
def test_bad_yield_refused_before_lammps(bad, monkeypatch):
    def no_lammps(*args, **kwargs):
        raise AssertionError("LAMMPS was started")

    monkeypatch.setattr(mdr, "new_instance", no_lammps)
    with pytest.raises(ParameterError) as err:
        mdr_impact(M, MdrLaw.from_material(M, bad), 10.0)
    assert err.value.name == "yield_stress"
    assert "yield_stress" in str(err.value)


def test_other_bad_inputs_refused():
    with pytest.raises(ParameterError, match="poisson"):
        MdrLaw(1e6, -0.1, Y)
    with pytest.raises(ParameterError, match="damping_type"):
        MdrLaw(1e6, 0.3, Y, damping_type=3)
    with pytest.raises(ParameterError, match="velocity"):
        mdr_impact(M, MdrLaw.from_material(M, Y), 0.0)
    with pytest.raises(ParameterError, match="modulus_atom"):
        yield_to_dem(10.0, 0.0, 5e5)
    with pytest.raises(ParameterError, match="law"):
        mdr_impact(M, "mdr", 10.0)


def test_yield_mapping_keeps_yield_over_modulus():
    e_dem = M.pair_contact().modulus
    y_dem = yield_to_dem(10.0, 76.6, e_dem)
    assert y_dem / e_dem == pytest.approx(10.0 / 76.6, rel=1e-12)
    assert yield_to_atom(y_dem, 76.6, e_dem) == pytest.approx(10.0, rel=1e-12)


def test_elastic_limit_is_hertz():
    """Y far above the contact pressure, no adhesion: mdr is Hertz with the same E and nu (force within 0.5 %, e
    within 1e-3 of the undamped Hertz impact)."""
    elastic = MdrLaw(M.youngs_modulus, M.poisson, 1e6 * M.youngs_modulus, 0.0)
    c = M.pair_contact()
    delta = 2e-3
    hertz = 4.0 / 3.0 * c.modulus * math.sqrt(c.radius) * delta ** 1.5
    assert mdr_force_at_overlap(M, elastic, delta) == pytest.approx(hertz, rel=5e-3)
    dry = Material(M.youngs_modulus, M.poisson, 0.0)  # jkr with gamma = 0 runs as hertz/material
    e_hertz = jkr_impact(dry, 0.0, 5.0).restitution
    e_mdr = mdr_impact(M, elastic, 5.0).restitution
    assert e_hertz == pytest.approx(1.0, abs=1e-3)
    assert e_mdr == pytest.approx(e_hertz, abs=1e-3)


def test_fit_recovers_a_known_yield_stress():
    speeds = [20.0, 60.0, 150.0]
    targets = mdr_restitutions(M, MdrLaw.from_material(M, Y), speeds)
    fit = fit_yield(M, speeds, targets, (1e4, 2e5), damping=0.0, grid=(9, 2))
    assert fit.yield_stress == pytest.approx(Y, rel=0.05)
    assert max(abs(r) for r in fit.residuals) < 0.01
    assert fit.at_bound == [] and fit.fitted == ["yield_stress"]
