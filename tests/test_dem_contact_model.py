"""Scene -> LAMMPS words: exactly the sub-models asked for, refused combinations, and LAMMPS accepting them."""
import dataclasses

import pytest

from multiscale.errors import ParameterError
from multiscale.lammps import Engine, new_instance
from multiscale.laws import ContactModel, Damping, FlatWall, Normal, Rolling, Tangential, Twisting
from multiscale.mesoscale.material import REPORT_REGIME, Material

M = REPORT_REGIME


def test_minimal_jkr_law_emits_no_optional_keywords():
    words = " ".join(ContactModel.from_material(M).words())
    assert words == f"jkr 1000000.0 0.0 0.3 {M.surface_energy!r} tangential linear_nohistory 0 0"
    for absent in ("rolling", "twisting", "damping", "mindlin"):
        assert absent not in words


def test_full_law_words_in_lammps_order():
    law = ContactModel.from_material(M, damping=50.0, friction=0.5, rolling=Rolling(1000.0, 10.0, 0.1),
                                     twisting=Twisting("sds", 500.0, 5.0, 0.05))
    assert law.words() == ["jkr", "1000000.0", "50.0", "0.3", repr(M.surface_energy), "damping", "viscoelastic",
                           "tangential", "mindlin", "NULL", "0.0", "0.5", "rolling", "sds", "1000.0", "10.0", "0.1",
                           "twisting", "sds", "500.0", "5.0", "0.05"]


def test_no_adhesion_means_plain_hertz():
    dry = dataclasses.replace(M, surface_energy=0.0)
    assert ContactModel.from_material(dry).words()[0] == "hertz/material"
    law = ContactModel.from_material(M, friction=0.3)
    wet_wall, dry_wall = FlatWall(law).commands()[0], FlatWall(law, adhesive=False).commands()[0]
    assert " granular jkr " in wet_wall and wet_wall.endswith("zplane 0.0 NULL")
    assert " granular hertz/material " in dry_wall and "mindlin" in dry_wall
    assert "region" not in wet_wall


@pytest.mark.parametrize("build,name", [
    (lambda: ContactModel(Normal("jkr", 1e5, 0.3, 1.0), Damping("tsuji", 0.5)), "damping"),
    (lambda: ContactModel(Normal("dmt", 1e5, 0.3, 1.0), Damping("coeff_restitution", 0.5)), "damping"),
    (lambda: ContactModel(Normal("jkr", 1e5, 0.3, 1.0), None, Tangential(0.5), None, Twisting("marshall")),
     "twisting"),
    (lambda: ContactModel(Normal("jkr", 1e5, 0.3, 1.0), rolling=Rolling(1, 1, 0.1)), "tangential"),
    (lambda: Normal("jkr", 1e5, 0.3, 0.0), "surface_energy"),
    (lambda: Normal("morse", 1e5, 0.3, 1.0), "normal"),
    (lambda: Normal("hertz", 0.0, 0.3), "youngs_modulus"),
    (lambda: Normal("hertz", -1e5, 0.3), "youngs_modulus"),
    (lambda: Normal("hertz", 1e5, 0.5), "poisson"),
    (lambda: Normal("hertz", 1e5, -1.0), "poisson"),
    (lambda: Normal("jkr", 1e5, 0.3, -1.0), "surface_energy"),
    (lambda: Tangential(-0.1), "friction"),
    (lambda: Material(1e5, 0.3, 1.0, diameter=0.0), "diameter"),
])
def test_refused_before_any_run(build, name):
    with pytest.raises(ParameterError) as err:
        build()
    assert err.value.name == name


def test_lammps_accepts_every_emitted_combination():
    laws = [ContactModel.from_material(dataclasses.replace(M, surface_energy=0.0)),
            ContactModel.from_material(M, normal="dmt", damping=10.0, friction=0.5),
            ContactModel.from_material(M, damping=10.0, friction=0.5, rolling=Rolling(1e3, 10.0, 0.1),
                                       twisting=Twisting("sds", 1e3, 10.0, 0.1))]
    for law in laws:
        eng = Engine(new_instance(), "syntax check")
        try:
            eng.command("units lj", "atom_style sphere", "boundary m m m", "region b block -2 2 -2 2 -1 4",
                        "create_box 1 b", "create_atoms 1 single 0 0 0.499", "create_atoms 1 single 0 0 1.49",
                        "set type 1 diameter 1.0", "set type 1 density 1.9098593171027443",
                        *law.pair_commands(), *FlatWall(law).commands(), "fix i all nve/sphere",
                        "timestep 1e-4", "run 10")
        finally:
            eng.close()
