"""Contact energy: U(delta) of each normal model against its force, the configuration sum, and the energy budget of
real LAMMPS throws (DEM reduced units: energies in m g d)."""
import json
import math

import numpy as np
import pytest
from ase import Atoms
from scipy.differentiate import derivative
from scipy.optimize import minimize_scalar

from multiscale.cli import main
from multiscale.contact import (dmt_energy, dmt_equilibrium_overlap, dmt_force, dmt_pulloff_force, hertz_energy,
                                hertz_force, jkr_energy, jkr_equilibrium, jkr_force_at_overlap, lammps_detach,
                                sphere_sphere, sticking_velocity, thornton_ning_detach, work_to_separate)
from multiscale.mesoscale.aggregate import generate, write_aggregate
from multiscale.mesoscale.contact_energy import contact_energy
from multiscale.laws import ContactModel, FlatWall
from multiscale.mesoscale.contact_law import bond_overlap, contact_from
from multiscale.mesoscale.impact import ENERGY_TOLERANCE, throw
from multiscale.mesoscale.timestep import impact_timestep
from multiscale.mesoscale.material import REPORT_REGIME as M
from multiscale.mesoscale.material import Material

PAIR, WALL = M.pair_contact(), M.wall_contact()
ELASTIC = ContactModel.from_material(M)  # JKR, no damping, no friction
HERTZ = Material(M.youngs_modulus, M.poisson)


def _one_sphere() -> Atoms:
    one = Atoms("X", positions=[[0.0, 0.0, 0.0]])
    one.set_array("radius", np.array([0.5]))
    return one


def _slope(energy, contact, overlaps):
    d = np.asarray(overlaps, dtype=float)
    res = derivative(lambda x: energy(contact, x), d, initial_step=1e-3 * np.abs(d))
    assert np.all(res.success)
    return res.df


@pytest.mark.parametrize("contact", [PAIR, WALL], ids=["pair", "wall"])
def test_energy_slope_is_the_force_of_each_model(contact):
    """dU/d delta = F (delta compression, F repulsive): JKR on the stable branch, in tension too."""
    d0, dc, df = jkr_equilibrium(contact).overlap, lammps_detach(contact).overlap, thornton_ning_detach(contact).overlap
    jkr = [0.5 * (df + dc), dc, 0.5 * dc, 0.01 * dc, 0.01 * d0, 0.5 * d0, 2 * d0, 10 * d0]
    np.testing.assert_allclose(_slope(jkr_energy, contact, jkr), jkr_force_at_overlap(contact, jkr), rtol=1e-6)
    dmt = dmt_equilibrium_overlap(contact) * np.array([0.01, 0.5, 2.0, 10.0])
    np.testing.assert_allclose(_slope(dmt_energy, contact, dmt), dmt_force(contact, dmt), rtol=1e-6)
    hertz = d0 * np.array([0.01, 1.0, 10.0])
    np.testing.assert_allclose(_slope(hertz_energy, contact, hertz), hertz_force(contact, hertz), rtol=1e-6)


def test_jkr_energy_is_zero_at_first_contact_minimal_at_equilibrium_and_w_at_lammps_detachment():
    eq, dc = jkr_equilibrium(PAIR), lammps_detach(PAIR)
    w = work_to_separate(PAIR)  # scipy quad of -F over the LAMMPS branch: an independent route to U(delta_c)
    assert abs(jkr_energy(PAIR, 0.0)) < 1e-12 * w
    assert jkr_energy(PAIR, dc.overlap) == pytest.approx(w, rel=1e-9)
    best = minimize_scalar(lambda x: float(jkr_energy(PAIR, x)), bounds=(dc.overlap, 3 * eq.overlap),
                           method="bounded", options={"xatol": 1e-12})
    assert best.x == pytest.approx(eq.overlap, rel=1e-5) and best.fun < -w
    assert np.isnan(jkr_energy(PAIR, 1.01 * thornton_ning_detach(PAIR).overlap))  # no contact exists there


def test_dmt_and_hertz_energies_vanish_out_of_contact():
    d = np.array([-1e-3, 0.0])
    assert np.all(dmt_energy(PAIR, d) == 0) and np.all(hertz_energy(PAIR, d) == 0)
    d0 = dmt_equilibrium_overlap(PAIR)
    assert dmt_energy(PAIR, d0) == pytest.approx(hertz_energy(PAIR, d0) - dmt_pulloff_force(PAIR) * d0)
    assert dmt_energy(PAIR, d0) < 0 < dmt_energy(PAIR, 3 * d0)


def test_configuration_energy_counts_overlaps_and_tensile_bonds_only_by_the_link_rule():
    """A bonded pair at delta0, a pair in tension at delta_c/2, a far sphere, a sphere on the wall in tension."""
    d0, dc = jkr_equilibrium(PAIR).overlap, lammps_detach(PAIR).overlap
    dw = 0.5 * lammps_detach(WALL).overlap
    x = np.array([[0, 0, 5.0], [1 - d0, 0, 5.0], [2 - d0 - 0.5 * dc, 0, 5.0], [9, 9, 9], [5, 5, 0.5 - dw]])
    u0, ut, uw = jkr_energy(PAIR, d0), jkr_energy(PAIR, 0.5 * dc), jkr_energy(WALL, dw)
    fresh = contact_energy(x, 0.5, ELASTIC, FlatWall(ELASTIC), tension=False)
    assert (fresh.n_pairs, fresh.n_wall, fresh.tensile) == (1, 0, 0.0) and fresh.total == pytest.approx(u0)
    held = contact_energy(x, 0.5, ELASTIC, FlatWall(ELASTIC))
    assert (held.n_pairs, held.n_wall, held.n_tensile) == (2, 1, 2)
    assert held.total == pytest.approx(u0 + ut + uw) and held.tensile == pytest.approx(ut + uw) and ut > 0
    hertz_wall = contact_energy(x, 0.5, ELASTIC, FlatWall(ELASTIC, adhesive=False))
    assert hertz_wall.n_wall == 0 and hertz_wall.wall == 0.0  # not overlapping: a Hertz wall holds no tension
    pressed = contact_energy(x + [0, 0, -0.01], 0.5, ELASTIC, FlatWall(ELASTIC, adhesive=False))
    assert pressed.wall == pytest.approx(hertz_energy(WALL, 0.01 + dw))


def test_configuration_energy_of_unequal_spheres_uses_each_pairs_radii():
    small = sphere_sphere(M.youngs_modulus, M.poisson, 0.5, 1.0, M.surface_energy, radius2=0.25)
    d = jkr_equilibrium(small).overlap
    x = np.array([[0, 0, 0], [0.75 - d, 0, 0], [5, 0, 0], [6 - d, 0, 0]])
    res = contact_energy(x, [0.5, 0.25, 0.5, 0.5], ELASTIC)
    assert res.n_pairs == 2 and res.total == pytest.approx(jkr_energy(small, d) + jkr_energy(PAIR, d))


@pytest.mark.parametrize("phase", [0.3, 0.5, 0.7, 3.0])
def test_undamped_hertz_sphere_keeps_kinetic_plus_contact_energy_through_the_contact(phase):
    """Stopped at a phase of its wall contact (3.0: after the rebound), kinetic + Hertz energy is what it came with."""
    v = 0.5
    t_c = impact_timestep(HERTZ, v).contact_time
    res = throw(_one_sphere(), HERTZ, ContactModel.from_material(HERTZ), v, adaptive=False,
                max_time=0.05 / v + phase * t_c)
    assert (res.potential_after > 0.3 * res.kinetic_before) == (phase < 1)
    assert abs(res.energy_dissipated) < 1e-3 * res.kinetic_before and not res.warnings


@pytest.mark.parametrize("stop", [0.2, 0.4, 1.1])
def test_elastic_jkr_sphere_stuck_on_the_wall_dissipates_only_its_late_jump_in(stop):
    """Below V_s it sticks and rings, through tension (stops 0.2, 0.4) and compression (1.1): no detachment, so the
    budget loses only the jump-in a step late, a small fraction of W; a wrong zero of U would show as ~W."""
    v = 0.5 * sticking_velocity(WALL)
    res = throw(_one_sphere(), M, ELASTIC, v, adaptive=False, max_time=0.05 / v + stop)
    overlap = 0.5 - res.atoms.positions[0, 2]
    assert (overlap < 0) == (stop < 1) and res.potential_after != 0
    assert 0 <= res.energy_dissipated < 0.03 * work_to_separate(WALL)


def test_elastic_jkr_sphere_bouncing_off_the_wall_dissipates_w():
    res = throw(_one_sphere(), M, ELASTIC, 2 * sticking_velocity(WALL), max_time=20.0)
    assert res.outcome == "bounce" and res.potential_after == 0.0
    assert res.energy_dissipated == pytest.approx(work_to_separate(WALL), rel=0.1)


@pytest.mark.slow  # a 300-sphere throw, ~17 s: CI's second step
def test_jkr_aggregate_on_a_non_adhesive_wall_closes_its_energy_budget():
    """The case that gained kinetic energy (1.7x at the stop): the aggregate, built at delta0, folds and makes new
    contacts; the contact energy released is counted, and the total dissipated is positive."""
    material, law = contact_from(None)
    agg = generate(300, seed=3, overlap=bond_overlap(material, law))
    res = throw(agg, material, law, 0.05, wall_adhesion=False)
    assert res.kinetic_loss < 0  # the kinetic-only figure is negative here
    assert res.potential_before == pytest.approx(res.contacts_before * jkr_energy(PAIR, bond_overlap(M, law)),
                                                 rel=0.02)
    assert res.potential_before < 0 and res.potential_after < res.potential_before
    after = contact_energy(res.atoms.positions, res.atoms.arrays["radius"], law, FlatWall(law, adhesive=False))
    assert res.potential_after == pytest.approx(after.total)
    total = res.kinetic_before + res.potential_before - res.kinetic_after - res.potential_after
    assert res.energy_dissipated == pytest.approx(total)
    scale = res.kinetic_before + abs(res.potential_before) + abs(res.potential_after)
    assert res.energy_dissipated >= -ENERGY_TOLERANCE * scale and not res.warnings
    d = res.to_dict()
    assert d["potential_before"] == res.potential_before and d["potential_after"] == res.potential_after


def test_impact_cli_json_reports_the_contact_energies(tmp_path, capsys):
    path = tmp_path / "agg.extxyz"
    write_aggregate(generate(10, seed=2, overlap=bond_overlap(*contact_from(None))), path)
    assert main(["impact", "--aggregate", str(path), "--velocity", "1.0", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["potential_before"] < 0 and math.isfinite(res["potential_after"])
    assert res["energy_dissipated"] == pytest.approx(res["kinetic_before"] + res["potential_before"]
                                                     - res["kinetic_after"] - res["potential_after"])
    assert res["kinetic_loss"] == pytest.approx(res["kinetic_before"] - res["kinetic_after"])
