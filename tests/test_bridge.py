"""sweep -> fit -> calibration -> hand-off from the command line, provenance and its verification, refusals."""
import csv
import json
import math

import pytest
from conftest import R3_SWEEP

from multiscale.provenance import handoff
from multiscale.bridge.calibration import CalibrationError, calibrate, simulated_restitution
from multiscale.errors import ParameterError
from multiscale.bridge.lineage import provenance
from multiscale.bridge.dissipation import FitError, fit_restitution, plateau_power, thornton
from multiscale.provenance.records import Store, canonical_json, content_id
from multiscale.cli import main
from multiscale.mesoscale.contact_law import from_handoff
from multiscale.mesoscale.material import REPORT_REGIME
from multiscale.mesoscale.timestep import choose_timestep
from multiscale.mesoscale.two_body import impact


@pytest.fixture
def chain(r3_chain):
    """The session's R = 3 chain (conftest): sweep (6 speeds x 2 seeds, 300 NVT steps), fit, calibration, hand-off."""
    return r3_chain.root, r3_chain.sweep, r3_chain.handoff


def test_chain_verifies_and_writes_prov_json(chain, capsys):
    root, sweep, out = chain
    capsys.readouterr()
    assert main(["provenance", str(out), "--verify", "--prov-json", str(root / "prov.json"), "--json"]) == 0
    lineage = json.loads(capsys.readouterr().out)
    kinds = [r["kind"] for r in lineage["records"]]
    assert kinds.count("atomistic.collision") == 12 and kinds.count("atomistic.thermalization") == 2
    assert {"bridge.calibration", "bridge.dissipation_fit", "bridge.scale", "atomistic.sweep"} <= set(kinds)
    prov = json.loads((root / "prov.json").read_text())
    assert len(prov["entity"]) == len(lineage["records"]) + 1 and prov["wasDerivedFrom"]
    doc = handoff.load(out)
    for name, p in doc["parameters"].items():
        assert p["unit"] == handoff.FIELD_UNITS[name] and p["method"] and p["parents"]
    table = doc["parameters"]["damping_coefficients"]
    assert min(table["value"]) >= 0 and max(table["value"]) > 0 and table["method"] and table["parents"]
    assert doc["parameters"]["damping"]["value"] == table["value"][0]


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
    assert main([*R3_SWEEP, "--out", str(sweep), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["reused"] == 12 and summary["ran"] == 0


def test_handoff_feeds_the_dem_stage(chain):
    _, _, out = chain
    material, law = from_handoff(out)
    p = handoff.load(out)["parameters"]
    # one law for every run: the table itself, applied per contact by each contact's closing speed (msgran)
    assert law.normal.model == "jkr" and law.plugin and p["damping_rule"]["value"] == "per_contact_table"
    assert law.damping.speeds == tuple(p["damping_speeds"]["value"])
    for v, coefficient in zip(p["damping_speeds"]["value"], p["damping_coefficients"]["value"], strict=True):
        assert law.damping.at(v) == pytest.approx(coefficient, rel=1e-12)
    assert "pair_style msgran" in law.pair_commands()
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


def test_a_fit_at_a_bound_of_its_parameters_is_not_an_answer():
    """A tiny scene's Thornton fit put e0 at its bound 1.5 and missed every point: a form whose fit stops at a
    bound is never chosen, and with every form there the fit is refused naming each (one speed of plateau, then
    a cliff: neither form can place e0)."""
    with pytest.raises(FitError, match=r"thornton \(e0 = 1\.5 at its upper bound\); plateau_power"):
        fit_restitution(_runs([0.1, 0.2, 0.4, 0.8], [0.9, 0.1, 0.1, 0.1]))
    v = [0.1, 0.2, 0.4, 0.8, 1.6, 3.2]  # the same plateau with enough speeds for both forms: an answer
    chosen, _ = fit_restitution(_runs(v, [thornton(x, 0.9, 0.5) for x in v]))
    assert 0.0 < chosen.values[0] < 1.5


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
    with pytest.raises(CalibrationError, match="already sticks"):
        calibrate([0.01], [0.95], [None], 40.0, REPORT_REGIME)  # 0.4 d/tau: below V_s = 0.65, JKR alone sticks
    with pytest.raises(CalibrationError, match="not positive"):
        calibrate([0.1, 0.2], [0.9, 0.0], [None, None], 40.0, REPORT_REGIME)
    with pytest.raises(ParameterError, match="increasing"):
        calibrate([0.2, 0.1], [0.9, 0.8], [None, None], 40.0, REPORT_REGIME)


def test_each_calibrated_coefficient_reproduces_its_target_in_lammps():
    """Targets of a falling e(v): every speed's eta gives its e back (brentq on real impacts) and eta grows with the
    dissipation it must supply."""
    cal = calibrate([0.2, 1.0, 2.0], [0.95, 0.5, 0.2], [0.01, None, 0.02], 60.0, REPORT_REGIME)
    assert cal.speeds == pytest.approx([12.0, 60.0, 120.0])
    assert max(abs(r) for r in cal.residuals) < 1e-4
    assert cal.damping[0] < cal.damping[1] < cal.damping[2]
    assert cal.damping_uncertainty[0] > 0 and cal.damping_uncertainty[1] is None
    assert simulated_restitution(REPORT_REGIME, cal.damping[1], 60.0) == pytest.approx(0.5, abs=1e-4)
    assert cal.undamped == [False, False, False]


def test_a_target_above_the_undamped_contact_gets_no_damping_and_says_so():
    """A small MD particle can leave with a normal e above 1 (thermal kicks): no DEM damping can add energy, so
    eta = 0 there, flagged, and the residual shows the shortfall."""
    cal = calibrate([0.1, 1.0], [1.03, 0.5], [0.01, 0.02], 60.0, REPORT_REGIME)
    assert cal.undamped == [True, False] and cal.damping[0] == 0.0 and cal.damping_uncertainty[0] is None
    assert -0.05 < cal.residuals[0] < 0.0 and abs(cal.residuals[1]) < 1e-4


def test_handoff_load_refusals(tmp_path):
    values = {"normal_model": "jkr", "damping_rule": "constant", "poisson": 0.3}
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
        body["id"] = handoff.handoff_id(body)  # a consistent hash: the check itself must refuse it
        p = tmp_path / "v.json"
        p.write_text(json.dumps(body))
        with pytest.raises(handoff.HandoffError, match=match):
            handoff.load(p)
    variant(lambda b: b["parameters"]["damping"].update(unit="1/s"), "damping.*needs")
    variant(lambda b: b["parameters"]["poisson"].update(parents=[]), "poisson.*no provenance")
    variant(lambda b: b["parameters"]["poisson"].update(method=""), "poisson.*no provenance")
    variant(lambda b: b.update(schema="multiscale.handoff/0"), "schema")
    variant(lambda b: b["parameters"]["surface_energy"].update(origin="measured"),
            "surface_energy.*origin 'measured'.*bridge.adhesion:outputs.surface_energy")  # the source says scene
    variant(lambda b: b["parameters"]["surface_energy"].update(origin="chosen"), "surface_energy.*origin.*scene")
    variant(lambda b: b["parameters"]["damping"].update(origin="scene"), "damping.*origin.*measured")
    variant(lambda b: b["parameters"]["poisson"].pop("origin"), "poisson.*origin None")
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


@pytest.mark.slow  # a sweep and a fit made twice, ~7 s: CI's second step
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
    for r, row in zip(check, runs, strict=True):  # the bar: within 0.05, or 2 standard errors
        assert r["e_atomistic"] == pytest.approx(float(row["restitution_cm_mean"]), rel=1e-12)
        assert abs(r["e_dem"] - r["e_atomistic"]) <= max(0.05, 2 * (r["e_atomistic_sem"] or 0.0))
    speed = doc["scale"]["speed"]["value"]
    assert all(r["velocity_dem"] == pytest.approx(r["velocity_atomistic"] * speed, rel=1e-12) for r in check)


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


def test_every_handed_over_value_says_whether_the_atoms_gave_it(chain):
    """origin: the damping table and the scale are measured, the material and sub-models the scene's; the scale
    states the loading-curve modulus it uses beside the crystal's own (issue 25)."""
    _, _, out = chain
    doc = json.loads(out.read_text())
    origins = {k: p["origin"] for k, p in doc["parameters"].items()}
    assert origins["damping_coefficients"] == origins["damping_speeds"] == origins["damping"] == "measured"
    assert origins["surface_energy"] == origins["youngs_modulus"] == origins["normal_model"] == "scene"
    assert {p["origin"] for p in doc["scale"].values()} == {"measured"}
    assert doc["scale"]["modulus_crystal"]["value"] == pytest.approx(51.67, abs=0.01)
    assert doc["scale"]["modulus_atomistic"]["value"] != doc["scale"]["modulus_crystal"]["value"]
    assert "modulus_atomistic" in doc["parameters"]["youngs_modulus"]["method"]


def test_restitution_pairs_run_every_speed_in_one_lammps_run_each_contact_its_own_eta(chain, capsys):
    """--pairs: one pair per speed, far apart, ONE LAMMPS run: each contact takes the table's eta at its own closing
    speed, so every pair's e is what a run of its own gives (up to the shared time step: the fastest pair's), where
    a run-wide eta could only be right for one of them."""
    _, _, out = chain
    check = json.loads(out.read_text())["restitution_check"]
    speeds = ",".join(str(r["velocity_atomistic"]) for r in check)
    assert main(["restitution", "--params", str(out), "--pairs", speeds, "--units", "atomistic", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["velocity"] for r in rows] == [r["velocity_atomistic"] for r in check]
    assert {"velocity", "velocity_dem", "restitution", "outcome"} <= set(rows[0])
    for row, ref in zip(rows, check, strict=True):
        assert row["restitution"] == pytest.approx(ref["e_dem"], abs=2e-3), (row, ref)
    assert rows[-1]["restitution"] == pytest.approx(check[-1]["e_dem"], rel=1e-12)  # the fastest: its own step
    etas = [r["damping"] for r in rows]
    assert len(set(etas)) == len(etas)  # every pair its own eta, from one run
    material, law = from_handoff(out)
    v_s = law.normal.sticking_velocity(material.wall_contact())  # the elastic sticking speed on the wall, d/sqrt(d/g)
    below, above = 0.5 * v_s, 10.0 * v_s
    assert main(["restitution", "--params", str(out), "--pairs", f"{below!r},{above!r}", "--wall", "--json"]) == 0
    wall = json.loads(capsys.readouterr().out)
    assert wall[0]["outcome"] == "stick" and 0 < wall[1]["restitution"] < 1  # below and above V_s(wall)
    with pytest.raises(SystemExit) as exit_:  # argparse: one of the two
        main(["restitution", "--params", str(out), "--pairs", "1", "--velocities", "2"])
    assert exit_.value.code == 2


def test_the_budget_target_stays_available(chain, tmp_path, capsys):
    _, sweep, _ = chain
    out = tmp_path / "budget.json"
    assert main(["fit-dissipation", str(sweep), "--out", str(out), "--target", "budget", "--json"]) == 0
    doc = json.loads(out.read_text())
    assert doc["notes"]["fit"]["target"] == "restitution"
    runs = list(csv.DictReader((sweep / "restitution.csv").read_text().splitlines()))
    assert [r["e_atomistic"] for r in doc["restitution_check"]] == pytest.approx(
        [float(r["restitution_mean"]) for r in runs], rel=1e-12)


def test_the_scale_section_is_measured_consistent_and_rederived(chain, tmp_path):
    """Each factor says where it came from; the factors agree with each other (elastic similarity) and with the
    particle; a forged factor with a consistent id is refused by its parent record."""
    _, sweep, out = chain
    doc = handoff.load(out)
    sc = {k: v["value"] for k, v in doc["scale"].items()}
    runs = list(csv.DictReader((sweep / "runs.csv").read_text().splitlines()))
    n = int(runs[0]["n_atoms"]) // 2
    assert sc["length"] == pytest.approx(1 / (2 * 3.0)) and sc["mass"] == pytest.approx(1 / n)
    assert sc["time"] == pytest.approx(sc["length"] / sc["speed"], rel=1e-12)
    c_dem, c_atom = sc["modulus_dem"] / sc["density_dem"], sc["modulus_atomistic"] / sc["density_atomistic"]
    similarity = math.sqrt(c_dem / c_atom)
    assert sc["speed"] == pytest.approx(similarity, rel=1e-12)
    assert 10.0 < sc["modulus_atomistic"] < 500.0  # an LJ solid: E* of order 10-100 epsilon/sigma^3
    m = doc["scale"]["modulus_atomistic"]
    assert m["uncertainty"] > 0 and len(m["parents"]) > 2 and "loading curve" in m["method"]
    forged = json.loads(json.dumps(doc))  # (the loaded document names its store absolutely)
    forged["scale"]["speed"]["value"] *= 2
    forged.pop("id")
    forged["id"] = handoff.handoff_id(forged)
    with pytest.raises(handoff.HandoffError, match="scale.speed"):
        handoff.check_parents(handoff.verify(forged))


def test_the_handoff_reports_the_law_outside_the_fitted_speeds(chain):
    _, _, out = chain
    doc = handoff.load(out)
    rows = doc["notes"]["beyond_fitted_range"]
    lo, hi = doc["parameters"]["damping_speeds"]["value"][0], doc["parameters"]["damping_speeds"]["value"][-1]
    assert [r["velocity_dem"] for r in rows] == [0.1, 1.0, 3.0, 10.0, 100.0]
    for r in rows:
        assert r["in_fitted_range"] == (lo <= r["velocity_dem"] <= hi)
        assert (r["outcome_pair"] == "stick") == (r["e_pair"] == 0.0) and 0 <= r["e_wall"] < 1
    assert rows[0]["outcome_pair"] == "stick"  # 0.1 d/tau: below the JKR sticking speed 0.65


def test_a_handoff_without_a_scale_maps_no_atomistic_speed(tmp_path):
    from multiscale.bridge.chain import handoff_dem_velocity
    values = {"normal_model": "jkr", "damping_rule": "constant", "poisson": 0.3}
    params = {n: handoff.parameter(values.get(n, 1.0), u, "test", ["0" * 64], source="0" * 64 + f":inputs.{n}")
              for n, u in handoff.FIELD_UNITS.items() if n in handoff.REQUIRED}
    doc = handoff.build(params, tmp_path)
    with pytest.raises(handoff.HandoffError, match="no scale section"):
        handoff_dem_velocity(doc, 1.0)


def test_fit_errors_grow_with_a_misfit_beyond_the_seed_errors():
    """chi^2 far above n - k: the covariance is scaled by chi^2 / (n - k) (Birge), and not at all for exact data."""
    import numpy as np
    v = np.geomspace(0.05, 5, 12)
    exact, _ = fit_restitution(_runs(v, plateau_power(v, 0.98, 0.6, 1.5)), form="plateau_power")
    assert exact.uncertainty_scale == 1.0
    wobble = plateau_power(v, 0.98, 0.6, 1.5) + 0.08 * np.sin(7 * np.log(v))
    fit, _ = fit_restitution(_runs(v, wobble), form="plateau_power")
    dof = len(v) - 3
    assert fit.chi2 / dof > 4 and fit.uncertainty_scale == pytest.approx(math.sqrt(fit.chi2 / dof))


def test_a_lower_top_speed_reports_the_law_up_to_it(chain, tmp_path):
    _, sweep, _ = chain
    out = tmp_path / "h50.json"
    assert main(["fit-dissipation", str(sweep), "--out", str(out), "--max-impact-speed", "50", "--json"]) == 0
    rows = handoff.load(out)["notes"]["beyond_fitted_range"]
    assert [r["velocity_dem"] for r in rows] == [0.1, 1.0, 3.0, 10.0, 50.0]
