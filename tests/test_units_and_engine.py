"""The LJ <-> metal mapping against the running engine, and the engine wrapper's error handling."""
import math

import pytest

from multiscale import units
from multiscale.errors import LammpsError, ParameterError
from multiscale.lammps import Engine, engine_info, lammps_word, new_instance


def test_metal_constants_are_the_engines():
    lmp = new_instance()
    try:
        lmp.command("units metal")
        assert lmp.extract_global("mvv2e") == pytest.approx(units.METAL_MVV2E, rel=1e-12)
        assert lmp.extract_global("boltz") == pytest.approx(units.METAL_BOLTZ, rel=1e-12)
    finally:
        lmp.close()


def test_lj_mapping_values():
    # T = 0.02 epsilon/kB with epsilon = 1 eV is 232.09 K; tau = sqrt(amu A^2 / eV) = 10.18 fs
    assert units.lj_to_metal(0.02, "temperature") == pytest.approx(232.09, abs=0.01)
    assert units.lj_to_metal(1.0, "time") == pytest.approx(0.0101805, rel=1e-5)
    assert units.metal_to_lj(units.lj_to_metal(0.37, "velocity"), "velocity") == pytest.approx(0.37, rel=1e-15)
    with pytest.raises(ValueError, match="quantity"):
        units.lj_to_metal(1.0, "charge")


def test_kinetic_energy_in_engine_is_lj():
    """One atom of m = 1 at v = 2 sigma/tau carries 1/2 m v^2 = 2 epsilon according to LAMMPS itself."""
    lmp = new_instance()
    try:
        eng = Engine(lmp, "test")
        v = units.lj_to_metal(2.0, "velocity")
        eng.command("units metal", "region b block 0 10 0 10 0 10", "create_box 1 b", "create_atoms 1 single 5 5 5",
                    "mass 1 1.0", f"velocity all set {v:.17g} 0 0", "compute k all ke",
                    "pair_style zero 1.0", "pair_coeff * *", "variable k equal c_k", "run 0")
        assert eng.equal("k") == pytest.approx(2.0, rel=1e-12)
    finally:
        lmp.close()


def test_engine_info_reports_version_and_packages():
    info = engine_info()
    assert info["lammps_version"] >= 20240829
    assert {"GRANULAR", "OPENMP"} <= set(info["packages"])


def test_lammps_failure_carries_lammps_message():
    lmp = new_instance()
    try:
        with pytest.raises(LammpsError, match="Unknown command: frobnicate") as err:
            Engine(lmp, "testing").command("frobnicate 3")
        assert "during testing" in str(err.value)
        assert isinstance(err.value.__cause__, Exception)
    finally:
        lmp.close()


@pytest.mark.parametrize("bad", ["a b", "x;y", "$x", "a#b", "", "q'uote"])
def test_strings_for_lammps_are_validated(bad):
    with pytest.raises(ParameterError, match="trajectory"):
        lammps_word("trajectory", bad)
    assert lammps_word("trajectory", "out/traj-1.lammpstrj") == "out/traj-1.lammpstrj"


def test_parameter_error_is_value_error_naming_range():
    from multiscale.errors import check_real
    with pytest.raises(ValueError, match=r"radius must be a finite number in \[2.0, 60.0\]"):
        check_real("radius", math.inf, 2.0, 60.0)
