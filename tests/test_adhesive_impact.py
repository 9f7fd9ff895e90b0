"""Adhesive particles collide (issue 25): an LJ cross interaction instead of WCA, real LAMMPS runs, LJ units."""
import json

import pytest

from multiscale.atomistic.collision import adhesive_pair, run_collision
from multiscale.atomistic.sweep import capture_speed
from multiscale.atomistic.thermalization import thermal_pair
from multiscale.cli import main
from multiscale.errors import ParameterError
from multiscale.provenance import Store


def test_an_adhesive_pair_is_captured_where_the_wca_pair_bounces():
    """R = 3, v = 0.3, the same seed: through WCA the pair bounces (e_cm ~0.65); with an LJ of depth 0.2 and cutoff
    2.5 its well (~10 epsilon bound against K_cm = 3 epsilon) holds it."""
    wca = run_collision(3.0, 0.3, seed=1, thermostat_steps=1000)
    lj = run_collision(3.0, 0.3, seed=1, thermostat_steps=1000, epsilon_cross=0.2)
    assert wca.outcome == "bounce" and wca.restitution_cm > 0.4 and wca.cross_interaction is None
    assert lj.outcome == "stick", lj.stop_reason
    assert lj.cross_interaction == {"epsilon_cross": 0.2, "cutoff_cross": 2.5}
    assert lj.energy_drift < 1e-5  # the attraction's cutoff crossings keep the report's drift bound at dt = 0.005


def test_the_adhesive_pair_starts_outside_its_cutoff():
    held = thermal_pair(3.0, registry="held", cross={"epsilon_cross": 0.5, "cutoff_cross": 3.0})
    assert held.info["gap_sigma"] == pytest.approx(3.25) and held.info["epsilon_cross"] == 0.5
    assert thermal_pair(3.0, registry="held").info["gap_sigma"] == pytest.approx(2 ** (1 / 6) + 0.25)
    thermal = thermal_pair(3.0, cross={"epsilon_cross": 0.5, "cutoff_cross": 3.0})
    assert thermal.info["gap_sigma"] > 3.25  # widened by the thermal drift on top


@pytest.mark.parametrize("eps, cut, name", [(0.0, 2.5, "epsilon_cross"), (-1.0, None, "epsilon_cross"),
                                            (0.5, 1.12, "cutoff_cross"), (0.5, 11.0, "cutoff_cross"),
                                            (None, 2.5, "cutoff_cross")])
def test_an_adhesion_that_cannot_adhere_is_refused_before_lammps(eps, cut, name):
    with pytest.raises(ParameterError, match=name):
        adhesive_pair(eps, cut)
    with pytest.raises(ParameterError, match=name):
        run_collision(3.0, 0.3, epsilon_cross=eps, cutoff_cross=cut)


def test_capture_speed_brackets_where_sticking_stops():
    runs = [dict(velocity=v, outcome=o) for v, o in [(0.1, "stick"), (0.1, "stick"), (0.3, "stick"),
                                                      (0.3, "bounce"), (0.6, "bounce"), (0.6, "stick")]]
    cap = capture_speed(runs)
    assert cap["all_stick_below"] == 0.1 and cap["first_escape"] == 0.3
    assert cap["stick_fraction"] == [[0.1, 1.0], [0.3, 0.5], [0.6, 0.5]]
    assert capture_speed([dict(velocity=1.0, outcome="bounce")])["all_stick_below"] is None
    assert capture_speed([dict(velocity=1.0, outcome="stick")])["first_escape"] is None


def test_collide_and_sweep_take_the_cross_interaction(capsys, tmp_path):
    assert main(["collide", "--radius", "3", "--velocity", "0.3", "--thermostat-steps", "300", "--epsilon-cross",
                 "0.2", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["outcome"] == "stick" and res["cross_interaction"]["epsilon_cross"] == 0.2
    assert main(["collide", "--radius", "3", "--velocity", "0.3", "--cutoff-cross", "2.5"]) == 2
    assert "cutoff" in capsys.readouterr().err
    assert main(["sweep", "--radius", "3", "--velocities", "0.3", "--seeds", "1", "--thermostat-steps", "200",
                 "--epsilon-cross", "0.2", "--out", str(tmp_path / "sw"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["capture"]["stick_fraction"] == [[0.3, 1.0]] and out["capture"]["first_escape"] is None
    store = Store(out["store"])
    parents = [store.load(i) for i in store.load(out["record"])["parents"]]
    adhesion = [r for r in parents if r["kind"] == "atomistic.adhesion"]
    assert len(adhesion) == 1 and adhesion[0]["inputs"]["epsilon_cross"] == 0.2
    w = adhesion[0]["outputs"]["work_of_adhesion"]
    assert w["unit"] == "epsilon/sigma^2" and w["value"] == pytest.approx(0.9237, rel=1e-3)  # the slab measurement
    assert main(["sweep", "--radius", "3", "--velocities", "0.3", "--seeds", "1", "--thermostat-steps", "200",
                 "--epsilon-cross", "0.2", "--out", str(tmp_path / "sw"), "--json"]) == 0
    again = json.loads(capsys.readouterr().out)
    assert again["ran"] == 0 and adhesion[0]["id"] in store.load(again["record"])["parents"]  # reused, not rerun


def test_a_wca_sweep_measures_no_adhesion(tmp_path):
    """Model only what the scene needs: WCA particles cannot adhere, so no work of adhesion is run or recorded."""
    from multiscale.atomistic.sweep import run_sweep
    res = run_sweep(3.0, [0.5], 1, tmp_path / "sw", thermostat_steps=200, progress=False, plots=False)
    store = Store(res.store)
    assert "cross" not in res.record["inputs"] and "capture" not in res.record["outputs"]
    assert all(store.load(i)["kind"] == "atomistic.collision" for i in res.record["parents"])


def test_a_scene_gives_the_particles_adhesion(tmp_path):
    from multiscale.scene import load_scene
    path = tmp_path / "adhesive.toml"
    path.write_text("[atomistic]\nradius = 3.0\nepsilon_cross = 0.2\n")
    a = load_scene(path).atomistic
    assert (a.epsilon_cross, a.cutoff_cross) == (0.2, None)
    assert load_scene().atomistic.epsilon_cross is None  # the report's default: WCA
    path.write_text("[atomistic]\ncutoff_cross = 1.0\nepsilon_cross = 0.2\n")
    with pytest.raises(ParameterError, match="atomistic.cutoff_cross"):
        load_scene(path)
