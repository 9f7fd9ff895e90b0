"""The pair interactions are exactly shifted LJ within a particle and WCA between particles (dimer tests)."""
import numpy as np
import pytest
from ase import Atoms
from ase.build import bulk, fcc100
from ase.calculators.lj import LennardJones

from multiscale.atomistic.lattice import lj_pair_energy
from multiscale.atomistic.potential import lj_calculator
from multiscale.lammps import lammps_errors

R = np.array([0.93, 1.0, 1.05, 1.1, 1.12, 1.1225, 1.13, 1.5, 2.0, 2.45, 2.55])


def _dimer(symbols, r):
    atoms = Atoms(symbols, positions=[[0, 0, 0], [0, 0, r]], cell=[8, 8, 8], pbc=False)
    atoms.set_masses([1.0, 1.0])
    atoms.center()
    atoms.calc = lj_calculator(atoms)
    with lammps_errors():
        e, f = atoms.get_potential_energy(), atoms.get_forces()[1, 2]
    atoms.calc.clean()
    return e, f


def wca(r):
    return np.where(r < 2 ** (1 / 6), 4 * (r ** -12 - r ** -6) + 1.0, 0.0)


@pytest.mark.parametrize("r", R)
def test_cross_particle_pair_is_exactly_wca(r):
    e, f = _dimer("ArKr", r)
    assert e == pytest.approx(float(wca(r)), abs=1e-12)
    expected_f = 24 * (2 * r ** -13 - r ** -7) if r < 2 ** (1 / 6) else 0.0
    assert f == pytest.approx(expected_f, abs=1e-10)


@pytest.mark.parametrize("r", R)
@pytest.mark.parametrize("symbols", ["ArAr", "KrKr"])
def test_intra_particle_pair_is_lj_shifted_at_2p5(symbols, r):
    e, _ = _dimer(symbols, r)
    assert e == pytest.approx(float(lj_pair_energy(r, 2.5)), abs=1e-12)
    if r > 2.5:
        assert e == 0.0


def test_lammps_types_follow_the_particles():
    """Atoms are created type block by type block (no per-atom commands); LAMMPS types must match the labels."""
    from multiscale.atomistic import colliding_pair
    pair = colliding_pair(3.0)
    pair.calc = lj_calculator(pair)
    with lammps_errors():
        pair.get_potential_energy()
        types = np.array(pair.calc.lmp.gather_atoms("type", 0, 1))
        x = np.array(pair.calc.lmp.gather_atoms("x", 1, 3)).reshape(-1, 3)
    pair.calc.clean()
    assert np.array_equal(types, pair.arrays["particle"] + 1)
    assert np.allclose(x, pair.positions, atol=1e-12)


def test_interleaved_labels_are_typed_atom_by_atom():
    """Particle labels in any order reach LAMMPS as types (one scatter, no per-atom commands)."""
    atoms = Atoms("ArKrArKr", positions=[[0, 0, 0], [0, 0, 1.0], [0, 0, 2.0], [0, 0, 3.0]])
    atoms.calc = lj_calculator(atoms)
    with lammps_errors():
        e = atoms.get_potential_energy()
        types = np.array(atoms.calc.lmp.gather_atoms("type", 0, 1))
    atoms.calc.clean()
    assert types.tolist() == [1, 2, 1, 2]
    # neighbours are all cross-particle (WCA, 0 beyond 2^(1/6)); the 1-3 and 2-4 pairs at 2 sigma are LJ
    assert e == pytest.approx(3 * float(wca(1.0)) + 2 * float(lj_pair_energy(2.0, 2.5)), abs=1e-12)


@pytest.mark.parametrize("shape", ["slab", "wire", "bulk", "free"])
def test_lj_calculator_equals_ases_lennard_jones_for_every_periodicity(shape):
    """Energy and forces against ASE's own LennardJones (sigma = epsilon = 1, shifted at rc = 2.5) on a slab
    (pbc T, T, F: ase.build.fcc100), a wire (F, F, T), bulk (T, T, T) and a free cluster, rattled off the lattice."""
    a = 2 ** (1 / 6) * np.sqrt(2) * 1.02
    cell = bulk("Ar", "fcc", a=a, cubic=True)
    if shape == "slab":
        atoms = fcc100("Ar", size=(3, 3, 4), a=a, vacuum=4.0, orthogonal=True)
    elif shape == "wire":
        atoms = cell.repeat((1, 1, 4))
        atoms.pbc = (False, False, True)
        atoms.center(vacuum=4.0, axis=(0, 1))
    else:
        atoms = cell.repeat((3, 3, 3))
        atoms.pbc = shape == "bulk"
    atoms.rattle(0.02, seed=2)
    ref = atoms.copy()
    ref.calc = LennardJones(sigma=1.0, epsilon=1.0, rc=2.5, smooth=False)
    atoms.calc = lj_calculator(atoms)
    assert atoms.get_potential_energy() == pytest.approx(ref.get_potential_energy(), rel=1e-12, abs=1e-10)
    assert np.abs(atoms.get_forces() - ref.get_forces()).max() < 1e-10
