"""The contact-law registry: one class per sub-model, read by the hand-off schema, LAMMPS, energies and scenes;
each normal model's companions checked against physics (force = dU/d delta, zero force at the bond overlap, the
cycle's lost work) and against LAMMPS; a new sub-model is one class and one registry entry."""
import dataclasses
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import pytest

from multiscale import laws
from multiscale.contact import dmt_equilibrium_overlap, hertz_contact_time, lammps_detach
from multiscale.errors import ParameterError
from multiscale.lammps import Engine, new_instance
from multiscale.laws import REGISTRY, ContactModel, FlatWall, Parameter, SubModel
from multiscale.mesoscale.contact_law import bond_overlap
from multiscale.mesoscale.material import REPORT_REGIME
from multiscale.mesoscale.two_body import force_at_overlap, impact
from multiscale.provenance import handoff
from multiscale.scene import Scene

M = REPORT_REGIME
PAIR = M.pair_contact()
#: Schema multiscale.handoff/5, field by field (/5 added each parameter's origin to /4's fields): changing it needs a
#: schema bump (and old files refused).
SCHEMA_5 = {"youngs_modulus": "m g/d^2", "poisson": "1", "surface_energy": "m g/d", "diameter": "d", "mass": "m",
            "damping": "1/(d sqrt(d/g))", "friction": "1", "rolling_stiffness": "m g/d",
            "rolling_damping": "m sqrt(g/d)", "rolling_friction": "1", "twisting_stiffness": "m g d",
            "twisting_damping": "m d sqrt(g d)", "twisting_friction": "1", "normal_model": "-",
            "damping_speeds": "d/sqrt(d/g)", "damping_coefficients": "1/(d sqrt(d/g))", "damping_rule": "-"}


def test_every_field_has_the_origin_of_its_kind():
    """Measured: the damping table and the scale; everything else is chosen by the scene today (issue 25)."""
    for field in SCHEMA_5:
        want = "measured" if field.startswith("damping") and field != "damping_rule" else "scene"
        assert handoff.expected_origin(field) == want, field
    assert handoff.expected_origin("scale.modulus_crystal") == "measured"
    assert handoff.SCALE_UNITS["modulus_crystal"] == "epsilon/sigma^3"


def test_every_registered_class_sits_under_its_own_slot_and_name():
    for slot, entries in REGISTRY.items():
        for name, cls in entries.items():
            assert (cls.slot, cls.model) == (slot, name)
            names = {f.name for f in dataclasses.fields(cls)}
            assert {p.name for p in cls.parameters} <= names, cls
            assert cls.summary, cls


def test_the_handoff_schema_is_the_registrys_and_schema_5():
    schema = laws.handoff_schema()
    assert schema["units"] == SCHEMA_5 and handoff.FIELD_UNITS == SCHEMA_5 and handoff.SCHEMA.endswith("/5")
    assert handoff.NORMAL_MODELS == laws.models("normal") == ("hertz", "jkr", "dmt")
    assert handoff.FIELD_RANGES["poisson"] == (-1.0, 0.5, True) and handoff.LIST_FIELDS == ("damping_speeds",
                                                                                          "damping_coefficients")


@pytest.mark.parametrize("model", ["hertz", "jkr", "dmt"])
def test_force_is_the_derivative_of_the_energy(model):
    """F = dU/d delta by central differences, in compression and (JKR) in tension down to the detachment."""
    normal = laws.lookup("normal", model)
    lo = normal.detach_overlap(PAIR) * 0.98 if model == "jkr" else 0.0
    hi = 20 * max(normal.bond_overlap(PAIR), -lammps_detach(PAIR).overlap)
    for d in np.linspace(lo, hi, 9)[1:]:
        h = 1e-6 * (hi - lo)
        du = (float(normal.energy(PAIR, d + h)) - float(normal.energy(PAIR, d - h))) / (2 * h)
        assert du == pytest.approx(float(normal.force(PAIR, d)), rel=1e-5, abs=1e-8 * normal.pulloff_force(PAIR))


@pytest.mark.parametrize("model", ["hertz", "jkr", "dmt"])
def test_companions_agree_with_each_other(model):
    normal = laws.lookup("normal", model)
    f_c = normal.pulloff_force(PAIR)
    assert float(normal.force(PAIR, normal.bond_overlap(PAIR))) == pytest.approx(0.0, abs=1e-9 * max(f_c, 1.0))
    assert normal.link_distance(PAIR) == -normal.detach_overlap(PAIR) >= 0.0
    w = normal.work_to_separate(PAIR)
    if model == "jkr":  # the cycle loses U at the detachment overlap (jkr_energy's docstring)
        assert float(normal.energy(PAIR, normal.detach_overlap(PAIR))) == pytest.approx(w, rel=1e-9)
        assert normal.sticking_velocity(PAIR) == pytest.approx(np.sqrt(2 * w / PAIR.mass), rel=1e-12)
    else:
        assert w == 0.0 and normal.sticking_velocity(PAIR) == 0.0


def test_an_undamped_dmt_impact_in_lammps_loses_nothing():
    """DMT's force is a function of the overlap alone: W = 0, as its registry class says (and not JKR's W)."""
    law = ContactModel.from_material(M, "dmt")
    normal = law.normal
    well = -float(normal.energy(PAIR, normal.bond_overlap(PAIR)))
    v = 3 * np.sqrt(2 * well / PAIR.mass)
    t_c = hertz_contact_time(PAIR, v)
    res = impact(M, law, v, t_c / 2000, 40 * t_c)
    assert not res.stuck and res.restitution == pytest.approx(1.0, abs=2e-3)


def test_dmt_aggregates_are_built_where_lammps_gives_zero_force():
    law = ContactModel.from_material(M, "dmt")
    d0 = bond_overlap(M, law)
    assert d0 == pytest.approx(dmt_equilibrium_overlap(PAIR), rel=1e-12) and d0 > 0
    assert force_at_overlap(M, law, d0) == pytest.approx(0.0, abs=1e-6 * law.normal.pulloff_force(PAIR))


def test_a_scene_table_is_checked_by_its_sub_model_class():
    with pytest.raises(ParameterError) as err:
        Scene.from_dict({"physics": {"friction": 0.5, "rolling": {"stiffness": -1.0, "damping": 1.0,
                                                                   "friction": 0.1}}})
    assert err.value.name == "physics.rolling.stiffness"
    scene = Scene.from_dict({"physics": {"friction": 0.5, "twisting": {"stiffness": 2.0, "damping": 1.0,
                                                                        "friction": 0.1}}})
    assert scene.physics.sub_models() == {"rolling": None, "twisting": laws.TwistingSDS(2.0, 1.0, 0.1)}


@dataclass(frozen=True)
class LinearHistory(SubModel):
    """LAMMPS ``tangential linear_history k_t x_gamma_t mu``: the example of a sub-model added by one class."""
    stiffness: float
    friction: float
    damping_ratio: float = 0.0
    slot: ClassVar[str] = "tangential"
    model: ClassVar[str] = "linear_history"
    parameters: ClassVar[tuple] = (Parameter("stiffness", "m g/d", 0.0, None, field="tangential_stiffness"),
                                   Parameter("damping_ratio", "1", 0.0, None),
                                   Parameter("friction", "1", 0.0, None, field="friction"))
    summary: ClassVar[str] = "linear spring with history, Coulomb limit"


def test_a_new_sub_model_is_one_class_and_one_registry_entry(monkeypatch):
    monkeypatch.setitem(REGISTRY["tangential"], "linear_history", LinearHistory)
    assert laws.handoff_schema()["units"]["tangential_stiffness"] == "m g/d"
    fields = {"tangential_stiffness": 2e4, "friction": 0.3}
    sub = laws.from_handoff("tangential", fields)
    assert sub == LinearHistory(2e4, 0.3)
    law = ContactModel.from_material(M, damping=10.0)
    law = dataclasses.replace(law, tangential=sub)
    assert "tangential linear_history 20000.0 0.0 0.3" in " ".join(law.words())
    doc = handoff.build({"tangential_stiffness": handoff.parameter(2e4, "m g/d", "test", ["r"], source="r:x"),
                         **{n: handoff.parameter(v, handoff.FIELD_UNITS[n], "test", ["r"], source="r:x")
                            for n, v in (("youngs_modulus", 1e6), ("poisson", 0.3), ("surface_energy", 1.0),
                                         ("diameter", 1.0), ("mass", 1.0), ("damping", 10.0), ("friction", 0.3),
                                         ("normal_model", "jkr"), ("damping_rule", "constant"))}},
                        "/tmp/unused-store")
    assert handoff.verify(doc) is doc
    with Engine(new_instance(), "registered sub-model") as eng:  # LAMMPS takes the words the class renders
        eng.command("units lj", "atom_style sphere", "boundary m m m", "region b block -2 2 -2 2 -1 4",
                    "create_box 1 b", "create_atoms 1 single 0 0 0.499", "create_atoms 1 single 0 0 1.49",
                    "set type 1 diameter 1.0", "set type 1 density 1.9098593171027443", *law.pair_commands(),
                    *FlatWall(law).commands(), "fix i all nve/sphere", "timestep 1e-4", "run 10")


def test_half_a_sub_model_in_a_handoff_is_refused():
    with pytest.raises(ParameterError, match="rolling"):
        laws.from_handoff("rolling", {"rolling_stiffness": 1.0, "rolling_damping": 1.0})
