"""LJ fcc nanoparticles: atom counts, facets, gap, labels, lattice constant (against LAMMPS)."""
import numpy as np
import pytest
from ase.build import bulk

from multiscale.atomistic import colliding_pair, fcc_lattice_constant, lj_sphere
from multiscale.atomistic.build import WCA_CUTOFF
from multiscale.atomistic.potential import lj_calculator
from multiscale.lammps import lammps_errors


def test_radius_6p5_has_1200_to_1300_atoms_per_particle():
    assert 1200 <= len(lj_sphere(6.5)) <= 1300


def test_sphere_atoms_within_radius_and_masses_one():
    s = lj_sphere(4.0)
    assert np.linalg.norm(s.positions - s.positions.mean(0), axis=1).max() <= 4.0 + 1e-9
    assert np.all(s.get_masses() == 1.0)


def test_pair_has_facing_100_facets_at_the_gap():
    pair = colliding_pair(5.0, gap=1.4)
    a = pair.info["lattice_constant_sigma"]
    z = pair.positions[:, 2]
    lower, upper = pair.arrays["particle"] == 0, pair.arrays["particle"] == 1
    top, bottom = z[lower].max(), z[upper].min()
    assert bottom - top == pytest.approx(1.4, abs=1e-9)
    facet_lo = pair.positions[lower & (np.abs(z - top) < 1e-6)]
    facet_up = pair.positions[upper & (np.abs(z - bottom) < 1e-6)]
    assert len(facet_lo) == len(facet_up) >= 5
    # a (100) layer: in-plane nearest neighbours a/sqrt(2) apart, on a square lattice
    d = np.linalg.norm(facet_lo[:, None, :2] - facet_lo[None, :, :2], axis=-1)
    assert d[d > 1e-9].min() == pytest.approx(a / np.sqrt(2), rel=1e-9)
    # the upper facet sits over the hollows of the lower one (in-plane offset a/2 along x)
    off = facet_up[:, None, :2] - facet_lo[None, :, :2]
    assert np.linalg.norm(off, axis=-1).min() == pytest.approx(a / 2, rel=1e-9)
    assert list(pair.get_chemical_symbols()[:1] + pair.get_chemical_symbols()[-1:]) == ["Ar", "Kr"]
    assert lower.sum() == upper.sum()


def test_gap_must_exceed_the_interparticle_cutoff():
    with pytest.raises(ValueError, match="gap"):
        colliding_pair(5.0, gap=WCA_CUTOFF)


def test_lattice_constant_literature_values():
    assert fcc_lattice_constant(2.5) == pytest.approx(1.5496, abs=1e-4)
    # long cutoffs approach the untruncated lattice sum: nearest neighbour 1.0902 sigma, a = 1.5417 sigma
    assert fcc_lattice_constant(12.0) == pytest.approx(1.54182, abs=2e-5)
    assert fcc_lattice_constant(18.0) == pytest.approx(1.0902 * 2 ** 0.5, abs=1e-4)


@pytest.mark.parametrize("strain,sign", [(0.0, 0), (0.01, -1), (-0.01, 1)])
def test_lattice_constant_gives_zero_pressure_in_lammps(strain, sign):
    """A periodic fcc crystal at the computed a has zero pressure in LAMMPS; 1 % strain gives a clear sign."""
    a = fcc_lattice_constant(2.5) * (1 + strain)
    crystal = bulk("Ar", "fcc", a=a, cubic=True).repeat(4)
    crystal.set_masses(np.ones(len(crystal)))
    crystal.calc = lj_calculator(crystal)
    with lammps_errors():
        stress = crystal.get_stress()  # eV/A^3 = epsilon/sigma^3, ASE sign: positive = tensile
    pressure = -stress[:3].mean()
    if sign == 0:
        assert abs(pressure) < 1e-6
    else:
        assert np.sign(pressure) == sign and abs(pressure) > 0.1
