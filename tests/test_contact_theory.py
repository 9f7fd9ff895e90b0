"""The analytic companion against closed-form identities, independent numerics and published numbers."""
import math

import numpy as np
import pytest

from multiscale.contact import (dmt_equilibrium_overlap, dmt_force, dmt_pulloff_force, hertz_contact_time,
                                hertz_force, jkr_contact_radius, jkr_equilibrium, jkr_force, jkr_force_at_overlap,
                                jkr_overlap, jkr_pulloff_force, lammps_detach, rayleigh_time, recommended_model,
                                sphere_sphere, sphere_wall, sticking_velocity, tabor_parameter, thornton_ning_detach,
                                work_to_separate)
from multiscale.errors import ParameterError


@pytest.fixture
def c():
    return sphere_sphere(1e5, 0.3, 0.5, 1.0, gamma=3.0)


def test_effective_properties_lammps_mixing():
    pair = sphere_sphere(2e5, 0.25, 0.5, 2.0, youngs_modulus2=1e5, poisson2=0.3, radius2=1.5, mass2=1.0)
    assert pair.modulus == pytest.approx(1 / ((1 - 0.25 ** 2) / 2e5 + (1 - 0.09) / 1e5), rel=1e-14)
    assert pair.radius == pytest.approx(0.375) and pair.mass == pytest.approx(2 / 3)
    wall = sphere_wall(1e5, 0.3, 0.5, 1.0)
    assert wall.modulus == pytest.approx(1e5 / (2 * (1 - 0.09))) and wall.radius == 0.5 and wall.mass == 1.0
    # the LAMMPS wall is the sphere's own material: E* of the wall equals E* of two equal spheres
    assert wall.modulus == pytest.approx(sphere_sphere(1e5, 0.3, 0.5, 1.0).modulus)


@pytest.mark.parametrize("kwargs,name", [(dict(youngs_modulus=0.0), "youngs_modulus"),
                                         (dict(youngs_modulus=-1.0), "youngs_modulus"),
                                         (dict(poisson=0.5), "poisson"), (dict(poisson=-1.0), "poisson"),
                                         (dict(radius=0.0), "radius"), (dict(gamma=-0.1), "surface_energy")])
def test_bad_material_refused(kwargs, name):
    args = dict(youngs_modulus=1e5, poisson=0.3, radius=0.5, mass=1.0) | kwargs
    with pytest.raises(ParameterError, match=name):
        sphere_sphere(**args)


def test_jkr_characteristic_points(c):
    fc = jkr_pulloff_force(c)
    assert fc == pytest.approx(3 * math.pi * 3.0 * 0.25)
    eq = jkr_equilibrium(c)
    assert float(jkr_force(c, eq.contact_radius)) == pytest.approx(0.0, abs=1e-12 * fc)
    assert eq.overlap == pytest.approx(eq.contact_radius ** 2 / (3 * c.radius))
    assert lammps_detach(c).force == pytest.approx(-fc, rel=1e-12)
    assert lammps_detach(c).overlap == pytest.approx(-(3 * math.pi ** 2 * 9.0 * c.radius / (16 * c.modulus ** 2))
                                                     ** (1 / 3), rel=1e-12)
    assert thornton_ning_detach(c).force == pytest.approx(-5 / 9 * fc, rel=1e-12)
    assert float(jkr_force_at_overlap(c, 0.0)) == pytest.approx(-8 / 9 * fc, rel=1e-10)
    # the fixed-grip point is where delta(a) has its minimum
    a = np.linspace(0.2, 3, 2001) * thornton_ning_detach(c).contact_radius
    assert a[np.argmin(jkr_overlap(c, a))] == pytest.approx(thornton_ning_detach(c).contact_radius, rel=2e-3)


def test_jkr_contact_radius_inverts_overlap_and_matches_numpy_roots(c):
    d_f = thornton_ning_detach(c).overlap
    deltas = np.linspace(d_f, 20 * jkr_equilibrium(c).overlap, 200)
    a = jkr_contact_radius(c, deltas)
    assert np.all(np.isfinite(a))
    np.testing.assert_allclose(jkr_overlap(c, a), deltas, rtol=1e-9, atol=1e-12 * abs(d_f))
    # quartic in s = sqrt(a): s^4 - p s - q = 0; the stable branch is the largest real root
    p = c.radius * math.sqrt(2 * math.pi * 2 * c.gamma / c.modulus)
    for d, ai in zip(deltas[1::20], a[1::20], strict=True):  # (at d_f itself the double root defeats np.roots)
        r = np.roots([1, 0, 0, -p, -c.radius * d])
        s = max(x.real for x in r if abs(x.imag) < 1e-9 * abs(x))
        assert ai == pytest.approx(s * s, rel=1e-8)
    assert np.isnan(jkr_contact_radius(c, 1.01 * d_f))


def test_work_to_separate_two_ways_and_convention_ratio(c):
    w = work_to_separate(c)
    delta = np.linspace(lammps_detach(c).overlap, 0.0, 20001)
    assert w == pytest.approx(-np.trapezoid(jkr_force_at_overlap(c, delta), delta), rel=1e-6)
    # LAMMPS's sticking speed is 0.703 of the Thornton & Ning (full JKR) one, for any material (DESIGN.md)
    ratio = sticking_velocity(c, "lammps") / sticking_velocity(c, "thornton_ning")
    other = sphere_sphere(7e10, 0.17, 5e-7, 1e-15, gamma=0.025)
    assert ratio == pytest.approx(0.7028, abs=2e-4)
    assert sticking_velocity(other) / sticking_velocity(other, "thornton_ning") == pytest.approx(ratio, rel=1e-9)
    with pytest.raises(ValueError, match="convention"):
        work_to_separate(c, "chokshi")


def test_sticking_velocity_scaling_law(c):
    """V_s ~ (w^5 R^4 / (m^3 E^2))^(1/6) for either convention (the scaling of Thornton & Ning 1998)."""
    double_gamma = sphere_sphere(1e5, 0.3, 0.5, 1.0, gamma=6.0)
    assert sticking_velocity(double_gamma) / sticking_velocity(c) == pytest.approx(2 ** (5 / 6), rel=1e-6)
    stiffer = sphere_sphere(4e5, 0.3, 0.5, 1.0, gamma=3.0)
    assert sticking_velocity(stiffer) / sticking_velocity(c) == pytest.approx(4 ** (-1 / 3), rel=1e-6)


def test_hertz_contact_time_constant_and_scaling(c):
    m, R, E, v = c.mass, c.radius, c.modulus, 0.7
    assert hertz_contact_time(c, v) == pytest.approx(2.868 * (m * m / (R * E * E * v)) ** 0.2, rel=2e-4)
    assert hertz_contact_time(c, 32 * v) / hertz_contact_time(c, v) == pytest.approx(0.5, rel=1e-12)
    assert float(hertz_force(c, 1e-3)) == pytest.approx(4 / 3 * E * math.sqrt(R) * 1e-3 ** 1.5)


def test_rayleigh_time_silica():
    """1 um silica: t_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766) = 0.471 ns."""
    m = 2200 * math.pi * 1e-18 / 6
    assert rayleigh_time(sphere_sphere(70e9, 0.17, 0.5e-6, m)) == pytest.approx(0.4710e-9, rel=1e-3)


def test_dmt(c):
    fc = dmt_pulloff_force(c)
    assert fc == pytest.approx(4 * math.pi * 3.0 * 0.25)
    d0 = dmt_equilibrium_overlap(c)
    assert float(dmt_force(c, d0)) == pytest.approx(0.0, abs=1e-12 * fc)
    assert float(dmt_force(c, 1e-12)) == pytest.approx(-fc, rel=1e-6) and float(dmt_force(c, -1e-3)) == 0.0


def test_tabor_parameter_and_recommendation():
    si = 2200 * math.pi * 1e-18 / 6
    silica = sphere_sphere(70e9, 0.17, 0.5e-6, si, gamma=0.025)
    mu = tabor_parameter(silica, 0.4e-9)
    assert mu == pytest.approx((silica.radius * 0.05 ** 2 / (silica.modulus ** 2 * 0.4e-9 ** 3)) ** (1 / 3))
    assert recommended_model(mu) == "transition"
    rubber = sphere_sphere(1e6, 0.45, 1e-3, 1e-6, gamma=0.03)
    assert recommended_model(tabor_parameter(rubber, 0.4e-9)) == "jkr"
    tiny_hard = sphere_sphere(400e9, 0.2, 5e-9, 1e-21, gamma=0.01)
    assert recommended_model(tabor_parameter(tiny_hard, 0.4e-9)) == "dmt"
