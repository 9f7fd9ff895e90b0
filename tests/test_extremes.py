"""Stability at the extremes (issue 7): no adhesion, very strong adhesion, the largest accepted time step."""
import dataclasses

import pytest

from multiscale.contact import jkr_equilibrium
from multiscale.mesoscale.aggregate import generate
from multiscale.mesoscale.contact_model import ContactModel
from multiscale.mesoscale.impact import throw
from multiscale.mesoscale.material import REPORT_REGIME as M
from multiscale.mesoscale.timestep import choose_timestep
from multiscale.mesoscale.two_body import impact


def test_without_adhesion_the_aggregate_falls_apart_into_monomers():
    dry = dataclasses.replace(M, surface_energy=0.0)
    law = ContactModel.from_material(dry, damping=50.0, friction=0.5)
    assert law.normal.model == "hertz"
    res = throw(generate(50, 2.05, 1.3, "pca", seed=2), dry, law, 1.0, wall_adhesion=False)
    assert res.monomers == 50 and res.atoms_lost == 0


def test_very_strong_adhesion_sticks_whole():
    sticky = dataclasses.replace(M, surface_energy=100 * M.surface_energy)
    agg = generate(50, 2.05, 1.3, "pca", seed=2, overlap=jkr_equilibrium(sticky.pair_contact()).overlap)
    res = throw(agg, sticky, ContactModel.from_material(sticky, damping=50.0, friction=0.5), 3.0, max_time=20.0)
    assert res.outcome == "stick" and res.fragment_sizes == [50]


def test_largest_accepted_time_step_still_conserves_an_elastic_impact():
    dry = dataclasses.replace(M, surface_energy=0.0)
    ts = choose_timestep(dry.pair_contact(), 1.0)
    res = impact(dry, ContactModel.from_material(dry), 1.0, ts.limit, 5 * ts.contact_time)
    assert res.restitution == pytest.approx(1.0, abs=0.01)  # t_c/10: 0.25 % energy error measured
