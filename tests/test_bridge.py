"""sweep -> fit -> calibration -> hand-off from the command line, provenance and its verification, refusals."""
import csv
import json
import math

import pytest

from multiscale.provenance import handoff
from multiscale.bridge.calibration import CalibrationError, calibrate
from multiscale.bridge.chain import provenance
from multiscale.bridge.dissipation import FitError, fit_restitution, plateau_power, thornton
from multiscale.provenance.records import Store, canonical_json, content_id
from multiscale.cli import main
from multiscale.mesoscale.contact_model import from_handoff
from multiscale.mesoscale.material import REPORT_REGIME
from multiscale.mesoscale.timestep import choose_timestep
from multiscale.mesoscale.two_body import impact


@pytest.fixture(scope="module")
def chain(tmp_path_factory):
    """A small real chain: R = 3 sweep (6 speeds x 2 seeds, 300 NVT steps), fit, calibration, hand-off."""
    root = tmp_path_factory.mktemp("chain")
    sweep = root / "sweep"
    assert main(["sweep", "--radius", "3", "--velocities", "0.1,0.4,0.8,1.2,1.8,2.5", "--seeds", "2",
                 "--thermostat-steps", "300", "--workers", "2", "--out", str(sweep), "--json"]) == 0
    out = root / "handoff.json"
    assert main(["fit-dissipation", str(sweep), "--out", str(out), "--json"]) == 0
    return root, sweep, out


def test_chain_verifies_and_writes_prov_json(chain, capsys):
    root, sweep, out = chain
    capsys.readouterr()
    assert main(["provenance", str(out), "--verify", "--prov-json", str(root / "prov.json"), "--json"]) == 0
    lineage = json.loads(capsys.readouterr().out)
    kinds = [r["kind"] for r in lineage["records"]]
    assert kinds.count("atomistic.collision") == 12 and kinds.count("atomistic.thermalization") == 2
    assert {"bridge.calibration", "bridge.dissipation_fit", "atomistic.sweep"} <= set(kinds)
    prov = json.loads((root / "prov.json").read_text())
    assert len(prov["entity"]) == len(lineage["records"]) + 1 and prov["wasDerivedFrom"]
    doc = handoff.load(out)
    for name, p in doc["parameters"].items():
        assert p["unit"] == handoff.FIELD_UNITS[name] and p["method"] and p["parents"]
    assert doc["parameters"]["damping"]["value"] > 0 and doc["parameters"]["damping"]["uncertainty"] > 0


def test_changing_one_digit_in_the_file_is_caught(chain, tmp_path, capsys):
    _, _, out = chain
    doc = json.loads(out.read_text())
    value = doc["parameters"]["youngs_modulus"]["value"]
    doc["parameters"]["youngs_modulus"]["value"] = value + 1.0
    bad = tmp_path / "tampered.json"
    bad.write_text(json.dumps(doc))
    assert main(["provenance", str(bad), "--verify"]) == 1
    assert "does not match its id" in capsys.readouterr().err
    with pytest.raises(handoff.HandoffError, match="does not match its id"):
        handoff.load(bad)


def test_changing_one_digit_in_a_record_is_caught_and_named(chain, capsys):
    _, sweep, out = chain
    store = Store(sweep / "store")
    lineage = provenance(out)
    victim = next(r["id"] for r in lineage["records"] if r["kind"] == "atomistic.collision")
    path = store.path / victim / "record.json"
    original = path.read_text()
    rec = json.loads(original)
    rec["outputs"]["restitution"]["value"] += 1e-3
    path.write_text(json.dumps(rec))
    try:
        capsys.readouterr()
        assert main(["provenance", str(out), "--verify"]) == 1
        assert victim in capsys.readouterr().err
    finally:
        path.write_text(original)
    assert main(["provenance", str(out), "--verify"]) == 0


def test_rerunning_the_sweep_reuses_every_record(chain, capsys):
    _, sweep, _ = chain
    capsys.readouterr()
    assert main(["sweep", "--radius", "3", "--velocities", "0.1,0.4,0.8,1.2,1.8,2.5", "--seeds", "2",
                 "--thermostat-steps", "300", "--out", str(sweep), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["reused"] == 12 and summary["ran"] == 0


def test_handoff_feeds_the_dem_stage(chain):
    _, _, out = chain
    material, law = from_handoff(out)
    assert law.normal.model == "jkr" and law.damping.coefficient == handoff.load(out)["parameters"]["damping"]["value"]
    ts = choose_timestep(material.pair_contact(), 3.0)
    res = impact(material, law, 3.0, ts.dt, 0.5)
    assert 0.0 <= res.restitution < 1.0 and res.atoms_left == 2


def test_validate_contact_takes_the_handoff_file(chain, capsys):
    _, _, out = chain
    capsys.readouterr()
    rc = main(["validate-contact", "--params", str(out), "--json"])
    rows = json.loads(capsys.readouterr().out)
    assert rc == 0 and rows and all(r["passed"] for r in rows)


def _runs(speeds, es):
    return [dict(velocity=v, restitution=e, energy_drift_abs=0.0, kinetic_cm_initial=1.0, record=f"r{i}")
            for i, (v, e) in enumerate(zip(speeds, es, strict=True))]


def test_fit_refusals():
    with pytest.raises(FitError, match="NaN"):
        fit_restitution(_runs([0.1, 0.5, 1.0, 2.0], [1.0, math.nan, 0.5, 0.3]))
    with pytest.raises(FitError, match="speed"):
        fit_restitution(_runs([0.5, 0.5], [0.9, 0.8]))
    with pytest.raises(FitError, match="need more speeds"):
        fit_restitution(_runs([0.1, 0.5, 1.0], [1.0, 0.8, 0.4]), form="plateau_power")


def test_fit_recovers_known_parameters_and_picks_the_better_form():
    import numpy as np
    v = np.geomspace(0.05, 5, 12)
    chosen, fits = fit_restitution(_runs(v, plateau_power(v, 0.98, 0.6, 1.5)))
    assert chosen.form == "plateau_power"
    np.testing.assert_allclose(chosen.values, [0.98, 0.6, 1.5], rtol=1e-4)
    chosen, _ = fit_restitution(_runs(v, thornton(v, 0.95, 0.3)))
    assert chosen.form == "thornton" and chosen.values == pytest.approx([0.95, 0.3], rel=1e-4)


def test_fit_does_not_depend_on_the_order_of_the_runs():
    """The same collisions in another order (stores key records by id) give the same fit to the last bit."""
    v = [0.1, 0.3, 0.6, 1.0, 1.5, 2.5]
    base = [1.0, 0.97, 0.8, 0.5, 0.3, 0.15]
    runs = _runs([s for s in v for _ in range(3)], [e + d for e in base for d in (0.1, 0.2, 0.3)])
    forward, _ = fit_restitution(runs)
    backward, _ = fit_restitution(runs[::-1])
    assert forward.means == backward.means and forward.values == backward.values


def test_unreachable_calibration_targets_fail_clearly():
    import numpy as np
    v = np.geomspace(0.05, 5, 12)
    fit, _ = fit_restitution(_runs(v, plateau_power(v, 0.98, 0.6, 1.5)))
    with pytest.raises(CalibrationError, match="above the undamped JKR value"):
        calibrate(fit, REPORT_REGIME, yield_speed_meso=0.05)  # maps onto speeds where JKR alone sticks
    fit.values = [1.3, fit.values[1], fit.values[2]]
    with pytest.raises(CalibrationError, match=r"outside \(0, 1\]"):
        calibrate(fit, REPORT_REGIME, speeds=[0.2])


def test_handoff_load_refusals(tmp_path):
    values = {"normal_model": "jkr", "poisson": 0.3}
    params = {n: handoff.parameter(values.get(n, 1.0), u, "test", ["0" * 64], source="0" * 64 + f":inputs.{n}")
              for n, u in handoff.FIELD_UNITS.items() if n in handoff.REQUIRED}
    doc = handoff.build(params, tmp_path)
    good = tmp_path / "h.json"
    handoff.write(doc, good)
    assert handoff.load(good)["id"] == doc["id"]

    def variant(change, match):
        body = json.loads(good.read_text())
        change(body)
        body.pop("id")
        body["id"] = content_id(body)  # a consistent hash: the check itself must refuse it
        p = tmp_path / "v.json"
        p.write_text(json.dumps(body))
        with pytest.raises(handoff.HandoffError, match=match):
            handoff.load(p)
    variant(lambda b: b["parameters"]["damping"].update(unit="1/s"), "damping.*needs")
    variant(lambda b: b["parameters"]["poisson"].update(parents=[]), "poisson.*no provenance")
    variant(lambda b: b["parameters"]["poisson"].update(method=""), "poisson.*no provenance")
    variant(lambda b: b.update(schema="multiscale.handoff/0"), "schema")
    variant(lambda b: b["parameters"].pop("damping"), "damping.*missing")
    variant(lambda b: b["parameters"]["damping"].update(value=-5.0), "damping.*-5.0.*physical range")
    variant(lambda b: b["parameters"]["poisson"].update(value=0.5), "poisson.*physical range")
    variant(lambda b: b["parameters"]["normal_model"].update(value="magic"), "normal_model.*one of")
    variant(lambda b: b["parameters"]["mass"].update(source="1" * 64 + ":x"), "mass.*no source")
    variant(lambda b: b["parameters"].update(timestep=b["parameters"]["mass"]), "timestep.*not a known field")
    with pytest.raises(handoff.HandoffError, match="exists with other content"):
        handoff.write(dict(doc, id="1" * 64), good)


def test_canonical_json_float_policy():
    assert canonical_json({"b": 0.1, "a": [1, 2.5e-300]}) == '{"a":[1,2.5e-300],"b":0.1}'
    with pytest.raises(ValueError):
        canonical_json({"x": math.nan})


def test_content_id_is_fixed_independent_of_key_order_and_sees_every_bit():
    """A fixed expected hash (sha256 of the canonical text), the same for any key order, and changed by the last
    bit of a float or by a type (1 vs 1.0)."""
    doc = {"b": [1, 0.1], "a": {"y": "s", "x": None}}
    reordered = {"a": {"x": None, "y": "s"}, "b": [1, 0.1]}
    assert content_id(doc) == "713eb97013931bf85476b9e81ae8057b502e2d4c2fadd9226b9cefeb35a585a6"
    assert content_id(doc) == content_id(reordered)
    assert content_id({"v": 0.1}) != content_id({"v": math.nextafter(0.1, 1.0)})
    assert content_id({"v": 1}) != content_id({"v": 1.0})


def test_force_reruns_what_the_store_has(tmp_path):
    from multiscale.atomistic.sweep import run_sweep
    first = run_sweep(2.0, [0.5], 1, tmp_path, workers=1, thermostat_steps=50, progress=False)
    again = run_sweep(2.0, [0.5], 1, tmp_path, workers=1, thermostat_steps=50, progress=False)
    forced = run_sweep(2.0, [0.5], 1, tmp_path, workers=1, thermostat_steps=50, progress=False, force=True)
    assert (first.ran, again.ran, again.reused, forced.ran) == (1, 0, 1, 1)
    assert forced.runs[0]["restitution"] == first.runs[0]["restitution"]  # deterministic engine
    # identical runs give identical records: wall times live outside the hashed content
    assert forced.runs[0]["record"] == first.runs[0]["record"] and forced.record["id"] == first.record["id"]
    assert forced.record["parents"] == [forced.runs[0]["record"]]


def test_the_handoff_checks_its_contact_at_every_fitted_speed_against_the_normal_e(chain):
    _, sweep, out = chain
    doc = json.loads(out.read_text())
    assert doc["notes"]["fit"]["target"] == "restitution_cm"  # the default target: the normal COM e
    check = doc["restitution_check"]
    runs = list(csv.DictReader((sweep / "restitution.csv").read_text().splitlines()))
    assert [r["velocity_atomistic"] for r in check] == [float(r["velocity"]) for r in runs]
    for r, row in zip(check, runs, strict=True):
        assert r["e_atomistic"] == pytest.approx(float(row["restitution_cm_mean"]), rel=1e-12)
        assert 0.0 <= r["e_dem"] < 1.0
    ratio = doc["notes"]["calibration"]["yield_speed_meso"] / doc["notes"]["fit"]["parameters"]["v_y"]
    assert all(r["velocity_dem"] == pytest.approx(r["velocity_atomistic"] * ratio, rel=1e-12) for r in check)


def test_restitution_verb_reproduces_the_check_and_takes_both_unit_systems(chain, capsys):
    _, _, out = chain
    check = json.loads(out.read_text())["restitution_check"]
    speeds = [r["velocity_atomistic"] for r in check[-2:]]
    assert main(["restitution", "--params", str(out), "--velocities", ",".join(map(str, speeds)),
                 "--units", "atomistic", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert {"velocity", "velocity_dem", "restitution", "outcome"} <= set(rows[0])
    for row, ref in zip(rows, check[-2:], strict=True):  # the same real LAMMPS impact, to the last bit
        assert row["velocity"] == ref["velocity_atomistic"] and row["restitution"] == ref["e_dem"]
    assert main(["restitution", "--params", str(out), "--velocities", "0.2,3", "--wall", "--json"]) == 0
    wall = json.loads(capsys.readouterr().out)
    assert [r["velocity_dem"] for r in wall] == [0.2, 3.0] and wall[0]["outcome"] == "stick"  # below V_s(wall)
    assert all((r["outcome"] == "stick") == (r["restitution"] == 0.0) and 0 <= r["restitution"] < 1 for r in wall)


def test_the_budget_target_stays_available(chain, tmp_path, capsys):
    _, sweep, _ = chain
    out = tmp_path / "budget.json"
    assert main(["fit-dissipation", str(sweep), "--out", str(out), "--target", "budget", "--json"]) == 0
    doc = json.loads(out.read_text())
    assert doc["notes"]["fit"]["target"] == "restitution"
    runs = list(csv.DictReader((sweep / "restitution.csv").read_text().splitlines()))
    assert [r["e_atomistic"] for r in doc["restitution_check"]] == pytest.approx(
        [float(r["restitution_mean"]) for r in runs], rel=1e-12)
