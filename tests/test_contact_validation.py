"""The validate-contact suite passes for the report's regime and for silica micro-spheres, through the CLI too."""
import json
import math

import pytest

from multiscale.cli import main
from multiscale.mesoscale.material import REPORT_REGIME, SILICA_SI, from_si
from multiscale.mesoscale.validation import validate_contact

REQUIRED = ["jkr pull-off force, two spheres", "jkr pull-off force, sphere-wall", "hertz contact time",
            "jkr elastic restitution", "jkr elastic impact sticks", "zero force at equilibrium overlap",
            "viscoelastic damping lowers e monotonically"]


@pytest.mark.parametrize("material", [REPORT_REGIME, from_si(**SILICA_SI)], ids=["report", "silica"])
def test_jkr_validation_passes(material):
    checks = validate_contact(material, "jkr", friction=0.3)
    failed = [c for c in checks if not c.passed]
    assert not failed, failed
    names = " | ".join(c.name for c in checks)
    for required in REQUIRED:
        assert required in names
    tol = {c.name.split(",")[0]: c.tolerance for c in checks}
    assert tol["jkr pull-off force"] == 0.01 and tol["hertz contact time"] == 0.02
    assert tol["jkr elastic restitution"] == 0.02


@pytest.mark.parametrize("model", ["dmt", "hertz"])
def test_dmt_and_hertz_validation_pass(model):
    checks = validate_contact(REPORT_REGIME, model)
    assert all(c.passed for c in checks), [c for c in checks if not c.passed]
    if model == "dmt":
        assert any(c.name == "dmt pull-off force, two spheres" for c in checks)


def test_cli_json_silica(capsys):
    rc = main(["validate-contact", "--model", "dmt", "--youngs-modulus", "70e9", "--poisson", "0.17",
               "--surface-energy", "0.025", "--diameter", "1e-6", "--density", "2200", "--json"])
    rows = json.loads(capsys.readouterr().out)
    assert rc == 0 and rows
    assert all({"name", "simulated", "analytic", "relative_error", "passed", "unit", "unit_si"} <= set(r) for r in rows)
    assert all(r["passed"] for r in rows)
    pull = next(r for r in rows if r["name"] == "dmt pull-off force, two spheres")
    # DMT pull-off 4 pi gamma R*, R* = d/4, in newtons, straight from the SI inputs
    assert pull["unit"] == "m g" and pull["unit_si"] == "N"
    assert pull["analytic_si"] == pytest.approx(4 * math.pi * 0.025 * 0.25e-6, rel=1e-9)
    assert pull["simulated_si"] == pytest.approx(pull["analytic_si"], rel=0.01)
    t_c = next(r for r in rows if r["name"].startswith("hertz contact time"))
    assert t_c["unit"] == "sqrt(d/g)" and t_c["unit_si"] == "s"
    assert t_c["analytic_si"] == pytest.approx(t_c["analytic"] * math.sqrt(1e-6 / 9.80665), rel=1e-9)


@pytest.mark.parametrize("flag,value,name", [("--youngs-modulus", "0", "youngs_modulus"),
                                             ("--youngs-modulus", "-5", "youngs_modulus"),
                                             ("--poisson", "0.6", "poisson"), ("--poisson", "-1", "poisson"),
                                             ("--surface-energy", "-0.1", "surface_energy"),
                                             ("--diameter", "0", "diameter"), ("--friction", "-0.2", "friction")])
def test_cli_refuses_bad_material(capsys, flag, value, name):
    args = {"--youngs-modulus": "70e9", "--poisson": "0.17", "--surface-energy": "0.025", "--diameter": "1e-6",
            "--density": "2200"} | {flag: value}
    rc = main(["validate-contact", *[x for kv in args.items() for x in kv]])
    assert rc == 2 and f"{flag}=" in capsys.readouterr().err  # named by the user's flag, not by {name}


@pytest.mark.parametrize("model", ["hertz", "jkr", "dmt"])
@pytest.mark.parametrize("wall", [False, True])
def test_lammps_force_curve_matches_companion(model, wall):
    """LAMMPS's normal force at fixed overlaps equals the analytic force law (approach branch), pair and wall."""
    import dataclasses

    import numpy as np

    from multiscale.contact import dmt_force, hertz_force, jkr_equilibrium, jkr_force_at_overlap
    from multiscale.laws import ContactModel
    from multiscale.mesoscale.two_body import force_at_overlap
    m = REPORT_REGIME if model != "hertz" else dataclasses.replace(REPORT_REGIME, surface_energy=0.0)
    contact = m.wall_contact() if wall else m.pair_contact()
    law = ContactModel.from_material(m, normal=model if model != "hertz" else "jkr")
    theory = {"hertz": hertz_force, "jkr": jkr_force_at_overlap, "dmt": dmt_force}[model]
    d0 = jkr_equilibrium(REPORT_REGIME.pair_contact()).overlap
    for overlap in np.array([0.3, 1.0, 4.0, 20.0]) * d0:
        sim = force_at_overlap(m, law, overlap, wall=wall)
        assert sim == pytest.approx(float(theory(contact, overlap)), rel=1e-9, abs=1e-9 * abs(sim) + 1e-12)
