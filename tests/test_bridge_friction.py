"""The sliding friction measured from an angle series of oblique atomistic sweeps (issue 25), real LAMMPS runs."""
import copy
import json
import math

import pytest

from multiscale.io import resolve_in_folder
from multiscale.bridge.chain import fit_dissipation
from multiscale.bridge.lineage import provenance
from multiscale.bridge.friction import friction_table, impulse_ratio
from multiscale.cli import main
from multiscale.errors import ParameterError
from multiscale.provenance import Store, handoff


def test_impulse_ratio_is_coulomb_sliding():
    """A sphere sliding throughout with mu: e_t = 1 - mu (1 + e_n) cot a (Walton 1993), so the ratio returns mu."""
    mu, e_n, a = 0.3, 0.8, 70.0
    e_t = 1 - mu * (1 + e_n) / math.tan(math.radians(a))
    assert impulse_ratio(e_n, e_t, a) == pytest.approx(mu, rel=1e-12)
    assert impulse_ratio(0.5, 1.0, 30.0) == 0.0  # no tangential impulse


def test_friction_table_uses_reliable_bounces_only():
    runs = [dict(angle=30.0, velocity=0.5, reliable=True, outcome="bounce", restitution_cm=0.8,
                 restitution_tangential=0.6),
            dict(angle=30.0, velocity=0.5, reliable=False, outcome="bounce", restitution_cm=0.1,
                 restitution_tangential=-5.0),
            dict(angle=30.0, velocity=0.5, reliable=True, outcome="stick", restitution_cm=0.0,
                 restitution_tangential=0.0)]
    (row,) = friction_table(runs)
    assert row["n_runs"] == 1 and row["impulse_ratio_sem"] is None
    assert row["impulse_ratio_mean"] == pytest.approx(impulse_ratio(0.8, 0.6, 30.0))


@pytest.fixture(scope="module")
def friction_chain(r3_chain, tmp_path_factory):
    """Two oblique sweeps (30 and 60 degrees, v = 0.5, one seed) of the chain's particles into its store, and the
    hand-off that measures mu from them."""
    tmp = tmp_path_factory.mktemp("friction")
    # sweep.json names its store from the folder (relocatable)
    store = str(resolve_in_folder(json.loads((r3_chain.sweep / "sweep.json").read_text())["store"], r3_chain.sweep))
    dirs = []
    for a in ("30", "60"):
        d = tmp / f"obl{a}"
        assert main(["sweep", "--radius", "3", "--velocities", "0.5", "--seeds", "1", "--thermostat-steps", "300",
                     "--angle", a, "--store", store, "--out", str(d), "--json"]) == 0
        dirs.append(d)
    doc = fit_dissipation(r3_chain.sweep, tmp / "handoff.json", plots=False, friction_sweeps=dirs)
    return doc, tmp / "handoff.json", dirs


def test_the_friction_of_an_angle_series_is_handed_over_as_measured(friction_chain):
    doc, _, dirs = friction_chain
    p = doc["parameters"]["friction"]
    assert p["origin"] == "measured" and p["unit"] == "1"
    store = Store(doc["store"])
    ratios = []
    for d in dirs:  # recomputed from the raw collision records, independently of the bridge
        sweep = store.load(json.loads((d / "sweep.json").read_text())["record"])
        for rid in sweep["parents"]:
            out = store.load(rid)["outputs"]
            ratios.append(impulse_ratio(out["restitution_cm"]["value"], out["restitution_tangential"]["value"],
                                        sweep["inputs"]["angle"]))
    assert p["value"] == pytest.approx(max(ratios), rel=1e-12) and 0.0 < p["value"] < 2.0
    assert doc["notes"]["friction"]["angle"] in (30.0, 60.0)
    assert doc["parameters"]["surface_energy"]["origin"] == "scene"  # WCA particles: no adhesion measured


def test_a_measured_friction_rederives_and_a_forged_one_is_refused(friction_chain, tmp_path):
    doc, path, _ = friction_chain
    assert provenance(path, verify=True, quick=True)["ok"]
    forged = copy.deepcopy(doc)
    forged["parameters"]["friction"]["value"] *= 2
    forged["id"] = handoff.handoff_id(forged)
    (tmp_path / "forged.json").write_text(json.dumps(forged))
    res = provenance(tmp_path / "forged.json", verify=True, quick=True)
    assert not res["ok"] and any("friction" in e for e in res["errors"])


def test_friction_sweeps_are_refused_when_they_cannot_measure(r3_chain, tmp_path):
    with pytest.raises(ParameterError, match="friction"):
        fit_dissipation(r3_chain.sweep, tmp_path / "h.json", friction=0.5, friction_sweeps=[r3_chain.sweep])
    with pytest.raises(ParameterError, match="oblique"):  # a head-on sweep has no tangential restitution
        fit_dissipation(r3_chain.sweep, tmp_path / "h.json", plots=False, friction_sweeps=[r3_chain.sweep])
