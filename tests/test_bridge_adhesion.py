"""The surface energy handed over from the atoms (issue 25): an adhesive sweep -> a measured, mapped gamma."""
import copy
import json

import pytest

from multiscale.bridge.adhesion import surface_energy_dem
from multiscale.bridge.chain import fit_dissipation
from multiscale.bridge.lineage import provenance
from multiscale.contact import sphere_sphere, sticking_velocity
from multiscale.mesoscale.material import REPORT_REGIME
from multiscale.provenance import HandoffError, Store, handoff


@pytest.fixture(scope="module")
def adhesive(adhesive_sweep):
    """The adhesive R = 3 sweep (conftest) and its hand-off, fitted as it is."""
    sweep, folder = adhesive_sweep
    doc = fit_dissipation(folder, folder.parent / "handoff.json", plots=False)
    return sweep, doc, folder.parent / "handoff.json"


def test_an_adhesive_sweep_hands_its_surface_energy_over_as_measured(adhesive):
    sweep, doc, _ = adhesive
    p = doc["parameters"]["surface_energy"]
    assert p["origin"] == "measured" and p["unit"] == "m g/d"
    store = Store(doc["store"])
    rec = store.load(p["source"].split(":")[0])
    assert rec["kind"] == "bridge.adhesion"
    adhesion = store.load(rec["inputs"]["adhesion"])
    assert adhesion["kind"] == "atomistic.adhesion" and adhesion["id"] in sweep.record["parents"]
    w = adhesion["outputs"]["work_of_adhesion"]["value"]
    assert w == pytest.approx(0.2309, rel=2e-3)  # w scales with epsilon_cross: 0.9237 x 0.05 / 0.2
    assert doc["notes"]["fit"]["speed_range_sigma_tau"][0] == 0.5  # the stuck run at 0.2 is not fitted


def test_the_mapped_contact_sticks_below_the_speed_mapped_jkr_sticking_velocity(adhesive):
    """Elastic similarity: gamma / (E* R) equal on both scales makes the DEM JKR sticking velocity the atomistic
    one (E*_atom, R, N atoms of unit mass, gamma = w/2) times the measured speed factor, to rounding."""
    _, doc, _ = adhesive
    s = {k: v["value"] for k, v in doc["scale"].items()}
    gamma_atom = Store(doc["store"]).load(doc["parameters"]["surface_energy"]["source"].split(":")[0])[
        "outputs"]["surface_energy_atomistic"]["value"]
    e_atom = 2.0 * s["modulus_atomistic"] * (1 - 0.25 ** 2)  # E of the same E* = E / (2 (1 - nu^2)), any nu
    atom = sphere_sphere(e_atom, 0.25, 0.5 / s["length"], 1.0 / s["mass"], gamma=gamma_atom)  # R, N in sigma, m
    dem_gamma = doc["parameters"]["surface_energy"]["value"]
    m = REPORT_REGIME
    dem = sphere_sphere(m.youngs_modulus, m.poisson, m.radius, m.mass, gamma=dem_gamma)
    assert dem.modulus == pytest.approx(s["modulus_dem"], rel=1e-12)
    assert sticking_velocity(dem) == pytest.approx(s["speed"] * sticking_velocity(atom), rel=1e-6)
    cap = doc["notes"]["capture"]
    assert cap["atomistic_sigma_tau"] == {"all_stick_below": 0.2, "first_escape": 0.5}
    assert cap["dem"]["first_escape"] == pytest.approx(0.5 * s["speed"])
    assert set(cap["dem_outcomes"].values()) <= {"stick", "bounce"}


def test_the_measured_surface_energy_rederives_and_cannot_be_relabelled(adhesive, tmp_path):
    _, doc, path = adhesive
    assert provenance(path, verify=True, quick=True)["ok"]
    forged = copy.deepcopy(doc)
    forged["parameters"]["surface_energy"]["origin"] = "scene"  # the source is still the adhesion record
    forged["id"] = handoff.handoff_id(forged)
    (tmp_path / "forged.json").write_text(json.dumps(forged))
    result = provenance(tmp_path / "forged.json", verify=True, quick=True)
    assert not result["ok"] and any("surface_energy" in e for e in result["errors"])


def test_surface_energy_dem_is_the_elastic_similarity_rule():
    class Scale:
        modulus_dem, modulus_atomistic, radius = 2.0e5, 80.0, 6.5
    assert surface_energy_dem(1.0, Scale, 0.5) == pytest.approx(1.0 * 2.0e5 * 0.5 / (80.0 * 6.5), rel=1e-15)


def test_a_hand_off_cannot_claim_a_measured_surface_energy_of_the_wrong_kind():
    """Load-time check: 'measured' is allowed for surface_energy only; a modulus cannot say it."""
    p = handoff.parameter(1.0, "m g/d^2", "x", ["a" * 64], source="a" * 64 + ":inputs.material.youngs_modulus",
                          origin="measured")
    with pytest.raises(HandoffError, match="origin"):
        handoff._check_provenance("youngs_modulus", p)


def test_an_adhesive_sweep_without_its_own_adhesion_record_is_refused(adhesive):
    """A sweep record that says it is adhesive but names no work of adhesion of its interaction (a forged or
    damaged store) cannot be fitted as if it were WCA."""
    from multiscale.bridge.adhesion import sweep_parents
    from multiscale.provenance import RecordError
    sweep, doc, _ = adhesive
    store = Store(doc["store"])
    forged = copy.deepcopy(sweep.record)
    forged["inputs"]["cross"] = dict(forged["inputs"]["cross"], epsilon_cross=0.5)  # not the recorded 0.05
    with pytest.raises(RecordError, match="work-of-adhesion"):
        sweep_parents(store, forged)
    assert sweep_parents(store, sweep.record)[0]["inputs"]["epsilon_cross"] == 0.05


def test_an_adhesive_sweep_that_mostly_sticks_is_refused_in_its_own_words(adhesive, monkeypatch):
    """An adhesive scene whose particles stuck at most speeds failed in the bridge with the fit's '1 usable
    speed(s)': it now names the stuck speeds and what to change. The sweep's real records, with the runs at
    0.5-1.2 sigma/tau read as stuck (the fixture's bounce there)."""
    from multiscale.bridge import adhesion as adh
    from multiscale.bridge.dissipation import FitError
    sweep, doc, _ = adhesive
    real = adh.summary_from_record
    monkeypatch.setattr(adh, "summary_from_record",
                        lambda r: dict(real(r), outcome="stick") if 0.4 < real(r)["velocity"] < 1.5 else real(r))
    with pytest.raises(FitError, match=r"stuck in every seed at 4 of the sweep's 5 speeds \(0.2, 0.5, 0.8, 1.2 "
                                       r"sigma/tau\).*>= 3 speeds, here 1"):
        adh.fitted_runs(Store(doc["store"]), sweep.record)
    monkeypatch.undo()
    assert len({r["velocity"] for r in adh.fitted_runs(Store(doc["store"]), sweep.record)[1]}) == 4
