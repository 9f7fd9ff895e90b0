"""Stability at the extremes (issue 7): no adhesion, very strong adhesion, the largest accepted time step, stiff
silica contacts with the time step chosen for them."""
import dataclasses

import numpy as np
import pytest
from ase import Atoms

from multiscale.contact import jkr_equilibrium, sticking_velocity
from multiscale.mesoscale.aggregate import generate
from multiscale.laws import ContactModel
from multiscale.mesoscale.impact import throw
from multiscale.mesoscale.material import REPORT_REGIME as M
from multiscale.mesoscale.material import SILICA_SI, from_si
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


def test_stiff_silica_sphere_on_the_wall_with_the_chosen_step():
    """1 um silica (E* ~ 6e12 m g/d^2, t_c ~ 1e-5 sqrt(d/g)): sticks at 0.5 V_s; bounces at 2 V_s with elastic
    e^2 = 1 - (V_s/v)^2 = 0.75, within 0.03 at the chosen dt (t_c/50; averaged over 3 contact-onset phases,
    whose spread is first order in dt) and within 0.01 at dt/4."""
    silica = from_si(**SILICA_SI)
    elastic = ContactModel.from_material(silica)
    v_s = sticking_velocity(silica.wall_contact())
    one = Atoms("X", positions=[[0.0, 0.0, 0.0]])
    one.set_array("radius", np.array([0.5]))
    ts = choose_timestep(silica.wall_contact(), 2 * v_s)
    stuck = throw(one, silica, elastic, 0.5 * v_s, gap=10 * v_s * ts.dt, max_time=300 * ts.contact_time)
    assert stuck.outcome == "stick" and stuck.atoms_lost == 0
    for dt, tol in ((None, 0.03), (ts.dt / 4, 0.01)):
        step = ts.dt if dt is None else dt
        e2 = [throw(one, silica, elastic, 2 * v_s, gap=(20 + k / 3) * 2 * v_s * step, dt=dt,
                    max_time=300 * ts.contact_time) for k in range(3)]
        assert all(r.outcome == "bounce" and np.isfinite(r.kinetic_after) for r in e2)
        assert np.mean([r.kinetic_after / r.kinetic_before for r in e2]) == pytest.approx(0.75, abs=tol)
