"""Rolling and twisting resistance handed over from the atoms (issue 25): moments -> hand-off -> LAMMPS law."""
import copy
import json
import math

import numpy as np
import pytest

from multiscale.atomistic.moments import measure_moments
from multiscale.bridge.chain import fit_dissipation
from multiscale.bridge.lineage import provenance
from multiscale.bridge.moments import FIELDS, moment_parameters
from multiscale.cli import main
from multiscale.errors import ParameterError
from multiscale.lammps import Engine, new_instance
from multiscale.laws import RollingSDS, TwistingSDS
from multiscale.mesoscale.contact_law import from_handoff
from multiscale.provenance import Store, handoff


@pytest.fixture(scope="module")
def moments_chain(adhesive_sweep, tmp_path_factory):
    """The adhesive R = 3 sweep's particles turned in contact (one seed, 500 NVT steps, ~4 s) into its store, and
    a hand-off with friction 0.5 (scene) whose rolling and twisting come from them."""
    _, folder = adhesive_sweep
    store = Store(folder / "store")
    rec = measure_moments(3.0, 0.05, seeds=[1], contact_steps=500, store=store)
    path = tmp_path_factory.mktemp("moments") / "handoff.json"
    doc = fit_dissipation(folder, path, friction=0.5, moments=rec["id"], plots=False)
    return rec, doc, path


def test_moments_are_handed_over_as_measured_and_reach_the_law(moments_chain):
    rec, doc, path = moments_chain
    p = doc["parameters"]
    for field in (*FIELDS["rolling"], *FIELDS["twisting"]):
        assert p[field]["origin"] == "measured" and p[field]["source"].split(":")[1] == f"outputs.{field}"
        assert p[field]["value"] > 0 and p[field]["uncertainty"] is None  # one seed: no spread to state
    assert p["rolling_damping"]["origin"] == p["twisting_damping"]["origin"] == "scene"
    assert p["rolling_damping"]["value"] == 0.0 and p["friction"]["origin"] == "scene"
    _, law = from_handoff(doc)
    assert law.rolling == RollingSDS(p["rolling_stiffness"]["value"], 0.0, p["rolling_friction"]["value"])
    assert law.twisting == TwistingSDS(p["twisting_stiffness"]["value"], 0.0, p["twisting_friction"]["value"])
    assert doc["notes"]["moments"]["record"] == p["rolling_friction"]["parents"][0]
    assert doc["notes"]["moments"]["peaked"] == {m: rec["outputs"][m]["peaked"] for m in ("rolling", "twisting")}
    assert provenance(path, verify=True, quick=True)["ok"]


def _turn_in_lammps(material, law, mode: str, theta_end: float, steps: int = 400) -> tuple[np.ndarray, np.ndarray]:
    """Two handed-over spheres at the JKR zero-force overlap, turned against each other at a constant rate
    (rolling about x without slip, or twisting about the line of centres z) to a relative turn ``theta_end`` (rad),
    positions held; (relative turn rad, moment on sphere 1 about the axis, m g d) every 10 steps."""
    d = material.diameter
    overlap = law.normal.bond_overlap(material.pair_contact())
    dt = 1e-4
    w = 0.5 * theta_end / (steps * dt)  # each sphere turns at w, opposite: relative rate 2 w
    axis = {"rolling": 0, "twisting": 2}[mode]
    omega = [0.0, 0.0, 0.0]
    omega[axis] = w
    with Engine(new_instance(), "moment check") as eng:
        eng.command("units lj", "atom_style sphere", "atom_modify map array", "boundary f f f",
                    "region b block -2 2 -2 2 -2 3", "create_box 1 b", "create_atoms 1 single 0 0 0",
                    f"create_atoms 1 single 0 0 {d - overlap:.17g}", f"set type 1 diameter {d:.17g}",
                    f"set type 1 density {material.density:.17g}", *law.pair_commands(),
                    "set atom 1 omega {} {} {}".format(*omega),
                    "set atom 2 omega {} {} {}".format(*(-x for x in omega)),
                    "comm_modify vel yes", f"timestep {dt:.17g}", "run 0")
        turn, moment = [], []
        for k in range(steps // 10):
            eng.run(10, first=False)
            turn.append(2 * w * dt * 10 * (k + 1))
            moment.append(abs(eng.gather("torque")[0, axis]))
    return np.array(turn), np.array(moment)


@pytest.mark.parametrize("mode", ["rolling", "twisting"])
def test_the_handed_law_gives_way_at_the_atoms_moment_ratio_and_turn(moments_chain, mode):
    """The mapping's claim, checked in LAMMPS: the DEM contact at zero load (F_ncrit = 2 F_c) resists up to
    M_c / (R* 2 F_c) equal to the atoms' (rolling; twisting that ratio x R*_dem) and gives way at the atoms' turn
    theta_c = M_c / (dM/dtheta)."""
    rec, doc, _ = moments_chain
    material, law = from_handoff(doc)
    row = rec["outputs"]["per_seed"][0]
    theta_c = row[mode]["critical_moment"] / row[mode]["stiffness"]
    r_eff, f_c = material.pair_contact().radius, law.normal.pulloff_force(material.pair_contact())
    turn, moment = _turn_in_lammps(material, law, mode, 2.0 * theta_c)
    ratio_atoms = row[mode]["critical_moment"] / (1.5 * 2 * row["pull_off_force"])  # R*_a = R/2 = 1.5 sigma
    ratio_dem = moment.max() / (r_eff * 2 * f_c)
    assert ratio_dem == pytest.approx(ratio_atoms, rel=2e-3)
    yielded = turn[np.argmax(moment > 0.999 * moment.max())]
    assert yielded == pytest.approx(theta_c, abs=0.03 * theta_c)  # within the 10-step resolution of the turn
    assert moment[len(moment) // 8] == pytest.approx(moment.max() * turn[len(moment) // 8] / theta_c, rel=0.02)


def test_moment_parameters_keep_the_ratio_and_the_turn():
    row = {"seed": 1, "pull_off_force": 4.0, "rolling": {"critical_moment": 6.0, "stiffness": 30.0},
           "twisting": {"critical_moment": 3.0, "stiffness": 60.0}}
    out = moment_parameters(row, 3.0, 0.25, 10.0)
    assert out["rolling_friction"] == pytest.approx(6.0 / (1.5 * 8.0), rel=1e-15)
    assert out["rolling_friction"] * 0.25 * 20.0 / (out["rolling_stiffness"] * 0.25 ** 2) == pytest.approx(0.2)
    assert out["twisting_friction"] == pytest.approx(3.0 / (1.5 * 8.0) * 0.25, rel=1e-15)
    assert out["twisting_friction"] * 20.0 / out["twisting_stiffness"] == pytest.approx(0.05)
    with pytest.raises(Exception, match="pull-off"):
        moment_parameters(dict(row, pull_off_force=0.0), 3.0, 0.25, 10.0)


def test_a_forged_moment_is_refused(moments_chain, tmp_path):
    rec, doc, _ = moments_chain
    forged = copy.deepcopy(doc)
    forged["parameters"]["rolling_friction"]["value"] *= 2
    forged["id"] = handoff.handoff_id(forged)
    (tmp_path / "edited.json").write_text(json.dumps(forged))
    assert not provenance(tmp_path / "edited.json", verify=True, quick=True)["ok"]
    store = Store(doc["store"])  # a self-consistent bridge.moments record beside the real one
    real = store.load(doc["parameters"]["rolling_friction"]["source"].split(":")[0])
    outputs = copy.deepcopy(real["outputs"])
    outputs["rolling_friction"]["value"] *= 2
    fake = store.write("bridge.moments", dict(real["inputs"], note="forged"), outputs, real["parents"])
    forged = copy.deepcopy(doc)
    for field in (*FIELDS["rolling"], *FIELDS["twisting"]):
        p = forged["parameters"][field]
        p.update(value=fake["outputs"][field]["value"], parents=[fake["id"]], source=f"{fake['id']}:outputs.{field}")
    forged["id"] = handoff.handoff_id(forged)
    (tmp_path / "forged.json").write_text(json.dumps(forged))
    res = provenance(tmp_path / "forged.json", verify=True, quick=True)
    assert not res["ok"] and any("rolling_friction" in e for e in res["errors"])


def test_moments_that_cannot_hand_over_are_refused(moments_chain, adhesive_sweep, r3_chain, tmp_path):
    rec, _, _ = moments_chain
    _, folder = adhesive_sweep
    with pytest.raises(ParameterError, match="friction"):  # rolling rides on the tangential model
        fit_dissipation(folder, tmp_path / "a.json", moments=rec["id"], plots=False)
    with pytest.raises(ParameterError, match="cohesive"):
        fit_dissipation(folder, tmp_path / "b.json", friction=0.5, moments=rec["id"], normal="hertz", plots=False)
    copied = Store(r3_chain.sweep / "store").write("atomistic.moments", rec["inputs"], rec["outputs"])
    with pytest.raises(ParameterError, match="sweep's particles"):  # WCA particles: no cross interaction
        fit_dissipation(r3_chain.sweep, tmp_path / "c.json", friction=0.5, moments=copied["id"], plots=False)
    with pytest.raises(ParameterError, match="moments"):
        fit_dissipation(folder, tmp_path / "d.json", friction=0.5, moments="0" * 64, plots=False)
    for bad, name in ((["--seeds", "1.5"], "seeds"), (["--modes", "sliding"], "modes"),
                      (["--epsilon-cross", "0"], "epsilon_cross"), (["--out", str(tmp_path / "m")], "--store")):
        args = dict(zip(["--radius", "--epsilon-cross"], ["3", "0.05"], strict=True))
        args.update(dict(zip(bad[::2], bad[1::2], strict=True)))
        assert main(["moments", *[x for kv in args.items() for x in kv], "--json"]) == 2, name


def test_the_moments_verb_writes_its_record_and_fit_dissipation_takes_its_folder(moments_chain, adhesive_sweep,
                                                                                  tmp_path, capsys):
    rec, doc, _ = moments_chain
    _, folder = adhesive_sweep
    assert main(["moments", "--radius", "3", "--epsilon-cross", "0.05", "--contact-steps", "500", "--store",
                 str(folder / "store"), "--out", str(tmp_path / "m"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["id"] == rec["id"]  # the same inputs on the same code: the record is reused, nothing run
    assert json.loads((tmp_path / "m" / "moments.json").read_text())["id"] == rec["id"]
    again = fit_dissipation(folder, tmp_path / "h.json", friction=0.5, moments=tmp_path / "m", plots=False)
    assert {k: again["parameters"][k]["value"] for k in FIELDS["rolling"]} == \
        {k: doc["parameters"][k]["value"] for k in FIELDS["rolling"]}
    assert math.isfinite(again["parameters"]["twisting_stiffness"]["value"])
