"""start_dem builds exactly what the Atoms and the law say, in one create_atoms call."""
import numpy as np
import pytest
from ase import Atoms

from multiscale.contact import jkr_equilibrium, lammps_detach
from multiscale.errors import ParameterError
from multiscale.laws import ContactModel, FlatWall
from multiscale.mesoscale.dem import start_dem
from multiscale.mesoscale.material import REPORT_REGIME
from multiscale.mesoscale.timestep import choose_timestep


def _chain(n=5, speed=0.3):
    gap = 1.0 - jkr_equilibrium(REPORT_REGIME.pair_contact()).overlap
    atoms = Atoms(f"X{n}", positions=[[i * gap, 0.0, 0.6] for i in range(n)])
    atoms.set_array("radius", np.full(n, 0.5))
    atoms.set_velocities(np.tile([0.0, 0.0, -speed], (n, 1)))
    return atoms


def test_chain_on_adhesive_wall_sticks_and_keeps_its_bonds():
    law = ContactModel.from_material(REPORT_REGIME, damping=20.0, friction=0.5)
    ts = choose_timestep(REPORT_REGIME.wall_contact(), 0.3)
    eng = start_dem(_chain(), REPORT_REGIME, law, ts, FlatWall(law))
    try:
        eng.run(int(20 * ts.contact_time / ts.dt))
        x = np.array(eng.lmp.gather_atoms("x", 1, 3)).reshape(-1, 3)
        v = np.array(eng.lmp.gather_atoms("v", 1, 3)).reshape(-1, 3)
        r = np.array(eng.lmp.gather_atoms("radius", 1, 1))
    finally:
        eng.close()
    assert np.allclose(r, 0.5)
    # 0.3 is below the wall's sticking speed 0.73: every sphere is still within the JKR contact range of the wall
    # (it rings in the adhesive well, so its instantaneous velocity is not small; its position is)
    detach = lammps_detach(REPORT_REGIME.wall_contact()).overlap
    assert np.all(x[:, 2] < 0.5 - detach) and np.all(x[:, 2] > 0.45)
    assert np.all(np.diff(x[:, 0]) < 1.0 - lammps_detach(REPORT_REGIME.pair_contact()).overlap)  # bonds kept
    assert np.allclose(v[:, 0], 0.0, atol=1e-9)  # head-on: nothing sideways


def test_missing_or_bad_radii_refused():
    atoms = _chain()
    del atoms.arrays["radius"]
    ts = choose_timestep(REPORT_REGIME.pair_contact(), 1.0)
    with pytest.raises(ParameterError, match="radius"):
        start_dem(atoms, REPORT_REGIME, ContactModel.from_material(REPORT_REGIME), ts)
    atoms.set_array("radius", np.r_[0.5, 0.5, -0.5, 0.5, 0.5])
    with pytest.raises(ParameterError, match="radius"):
        start_dem(atoms, REPORT_REGIME, ContactModel.from_material(REPORT_REGIME), ts)
