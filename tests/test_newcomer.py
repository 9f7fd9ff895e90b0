"""A newcomer's first hour (issue 28): answers that are physically meaningless are refused before anything runs,
by the Python API as by the command line, and bad files give one clear line, never a traceback."""
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from ase import Atoms

from multiscale import progress
from multiscale.atomistic import cost
from multiscale.atomistic.build import colliding_pair
from multiscale.atomistic import run_collision, to_universe
from multiscale.atomistic.sweep import run_sweep
from multiscale.bridge import load_handoff
from multiscale.bridge.chain import fit_dissipation, restitution_check, sweep_store_and_record
from multiscale.bridge.calibration import check_impact_speeds, law_restitution, law_restitutions
from multiscale.cli import main
from multiscale.errors import ParameterError
from multiscale.mesoscale import throw
from multiscale.bridge import fit_restitution
from multiscale.bridge.lineage import bundle
from multiscale.contact.hertz import hertz_max_overlap
from multiscale.mesoscale import fit_alpha, from_handoff, read_spheres, size_distribution, statistics, write_aggregate
from multiscale.mesoscale.campaign import run_campaign
from multiscale.mesoscale.campaign_verify import verify_campaign
from multiscale.mesoscale.contact_law import bond_overlap, contact_from
from multiscale.mesoscale.fragments import find_fragments
from multiscale.mesoscale.morphology import radius_of_gyration
from multiscale.pipeline import plan_pipeline, run_pipeline
from multiscale.plots import plot_impact
from multiscale.provenance import Store
from multiscale.provenance.handoff import HandoffError
from multiscale.statistics import fit_power_law, fit_power_law_clauset, report_estimator
from multiscale.units import lj_to_metal


def test_restitution_refuses_speeds_where_the_spheres_pass_through(r3_chain, capsys):
    """e = -0.52 'bounce' at 5,000 d/sqrt(d/g) was a pair passing through itself: past one radius of Hertz overlap
    the speed is refused before any run, naming the largest one the contact takes; below it e is in [0, 1]."""
    handoff = str(r3_chain.handoff)
    assert main(["restitution", "--params", handoff, "--velocities", "100,5000"]) == 2
    err = capsys.readouterr().err
    assert "--velocities=5000" in err and "pass through" in err and "Traceback" not in err
    top = float(err.split("<= ")[1].split(" d/sqrt")[0])
    assert main(["restitution", "--params", handoff, "--velocities", f"{0.9 * top:.6g}", "--json"]) == 0
    row = json.loads(capsys.readouterr().out)[0]
    assert 0.0 <= row["restitution"] <= 1.0 and row["hertz_overlap"] <= 1.0
    assert main(["restitution", "--params", handoff, "--units", "atomistic", "--velocities", "200"]) == 2
    err = capsys.readouterr().err  # named in the unit it came in, refused by the physical limit, not the 1e4 cap
    assert "--velocities='200.0 sigma/tau = " in err and "pass through" in err
    material, _ = contact_from(None)
    with pytest.raises(ParameterError, match="pass through"):  # the API: the same check
        check_impact_speeds(material, [1e4])


def test_the_bridge_checks_a_calibrated_speed_past_one_radius(r3_chain):
    """The default pipeline's top speed (3.3 sigma/tau x 109 = 360 d/sqrt(d/g)) lies past the pass-through limit
    (322): the user-facing refusal stopped the main job after its sweep. The bridge's own check of a calibrated
    speed runs it and states the overlap (> 1 radius) in its row; a user's speed there is still refused."""
    material, law = from_handoff(str(r3_chain.handoff))
    contact = material.pair_contact()
    top = 1e4 * (contact.sphere_radius / hertz_max_overlap(contact, 1e4)) ** 1.25  # the check's own inversion
    with pytest.raises(ParameterError, match="pass through"):
        check_impact_speeds(material, [1.1 * top])
    fit = SimpleNamespace(speeds=[1.1], means=[0.5], stderrs=[float("nan")])
    row, = restitution_check(fit, material, law.damping, None, top)  # 1.1 sigma/tau -> 1.1 x the limit
    assert row["hertz_overlap"] == pytest.approx(1.1 ** 0.8, rel=1e-6) and row["hertz_overlap"] > 1.0
    assert 0.0 <= row["e_dem"] < 1.0
    with pytest.raises(ParameterError, match="pass through"):
        law_restitution(material, law, 1.1 * top)


def test_no_collision_above_the_critical_point(capsys):
    assert main(["collide", "--radius", "3", "--velocity", "0.5", "--temperature", "2"]) == 2
    assert "--temperature" in capsys.readouterr().err


def test_a_rebound_above_the_impact_is_not_reliable(capsys):
    """R = 3 at v = 0.1 sigma/tau, seed 5: both restitutions exceed 1 (the particles' thermal energy in the rebound):
    flagged and not reliable; the run itself holds (integration_ok), so its loading curve still measures E*."""
    assert main(["collide", "--radius", "3", "--velocity", "0.1", "--seed", "5", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["restitution"] > 1.0 and res["restitution_cm"] > 1.0
    assert not res["reliable"] and res["integration_ok"] and sum("> 1" in w for w in res["warnings"]) == 2


def test_a_power_law_needs_fragments_enough_to_test_it():
    with pytest.raises(ParameterError, match="at least 10 fragments"):
        fit_power_law([1, 2])
    assert fit_power_law([1] * 8 + [2] * 3 + [3]).n == 12


def test_throw_refuses_spheres_overlapping_past_half_a_radius(tmp_path, capsys):
    material, law = contact_from(None)
    pair = Atoms("H2", positions=[[0, 0, 1.0], [0, 0, 1.1]])
    pair.arrays["radius"] = np.full(2, 0.5)
    with pytest.raises(ParameterError, match="spheres 0 and 1 overlapping by 1.8"):
        throw(pair, material, law, 1.0)
    path = tmp_path / "overlapped.extxyz"
    pair.write(path, format="extxyz")
    assert main(["impact", "--aggregate", str(path), "--velocity", "1", "--any-overlap"]) == 2
    assert "--aggregate" in capsys.readouterr().err


@pytest.mark.parametrize("extra,named", [
    (["--temperature", "2"], "--temperature"), (["--angle", "95"], "--angle"),
    (["--cutoff-cross", "2"], "--cutoff-cross"), (["--trajectory"], "--trajectory"),
    (["--thermostat-steps", "20000000"], "--thermostat-steps")])
def test_the_dry_run_refuses_what_the_run_would(tmp_path, monkeypatch, capsys, extra, named):
    """collide --dry-run --temperature 2 printed an estimate for a run that is refused: it checks every input now,
    as the run does, and makes nothing."""
    monkeypatch.chdir(tmp_path)
    assert main(["collide", "--radius", "3", "--velocity", "0.5", *extra, "--dry-run"]) == 2
    assert f"{named}=" in capsys.readouterr().err
    assert not list(tmp_path.iterdir())


def test_a_path_argument_of_another_type_is_named(tmp_path):
    """run_collision(trajectory=5), run_sweep(..., out=5) and to_universe(None) ended in os.fspath's TypeError."""
    with pytest.raises(ParameterError, match="trajectory='int'.*path"):
        run_collision(3.0, 0.5, thermostat_steps=10, trajectory=5)
    with pytest.raises(ParameterError, match="out='int'.*path"):
        run_sweep(3.0, [0.5], 1, 5)
    with pytest.raises(ParameterError, match="run_dir=None.*path"):
        to_universe(None)


MATERIAL = contact_from(None)[0]
#: (call on a fresh folder, what the refusal names): each ended in a TypeError/AttributeError/ValueError from deep
#: inside, or a numpy error, before the arguments were checked at the edge.
WRONG_TYPES = [
    (lambda tmp: run_campaign(20, 1, None, tmp / "c"), "velocities=None"),
    (lambda tmp: run_campaign(20, 1, [1.0], None), "out=None.*path"),
    (lambda tmp: Store(5), "path='int'"),
    (lambda tmp: find_fragments(None, np.ones(3), 0.1), "positions="),
    (lambda tmp: find_fragments(np.zeros((3, 3)), np.ones(2), 0.1), "radii=.*one radius per sphere"),
    (lambda tmp: fit_power_law_clauset("abc"), "sizes='str'"),
    (lambda tmp: lj_to_metal(1.0, "furlong"), "quantity='furlong'"),
    (lambda tmp: bond_overlap(MATERIAL, None), "law='NoneType'"),
    (lambda tmp: plot_impact(None), "frames='NoneType'"),
    (lambda tmp: plot_impact([Atoms("H", positions=[[0, 0, 1]])], path=5), "path='int'"),
    (lambda tmp: write_aggregate(None, tmp / "a.extxyz"), "atoms='NoneType'"),
    (lambda tmp: read_spheres(None), "FILE=None.*path"),
    (lambda tmp: run_pipeline(3, tmp / "p"), "scene='int'"),
    (lambda tmp: plan_pipeline(None), "scene='NoneType'.*Scene"),
    (lambda tmp: report_estimator(None), "size_sets="),
    (lambda tmp: report_estimator([[1, 2], "x"]), "size_sets\\[1\\]="),
    (lambda tmp: report_estimator([[1, 2]], [(1,)]), "windows=\\[1\\]"),
    (lambda tmp: report_estimator([[1, 2]], rng="seed"), "rng='seed'"),
    (lambda tmp: statistics(None), "runs='NoneType'"),
    (lambda tmp: fit_alpha(["x"]), "stats=.*str"),
    (lambda tmp: size_distribution("abc"), "fragment_sets="),
    (lambda tmp: fit_restitution(None), "runs='NoneType'"),
    (lambda tmp: verify_campaign(None), "folder=None"),
    (lambda tmp: bundle(tmp / "h.json", 3), "bundle='int'"),
    (lambda tmp: radius_of_gyration(None), "positions="),
]


@pytest.mark.parametrize("call,named", WRONG_TYPES, ids=[str(k) for k in range(len(WRONG_TYPES))])
def test_more_arguments_of_another_type_are_named(tmp_path, call, named):
    """Paths, Materials and laws, sizes, size sets, windows, run lists, positions of the wrong type: each refused
    with a ParameterError naming the argument, and nothing made."""
    with pytest.raises(ParameterError, match=named):
        call(tmp_path)
    assert not list(tmp_path.iterdir())


def test_throw_refuses_a_material_or_law_of_another_type():
    """throw(agg, material, None, v) ended in an AttributeError deep inside; it names the argument now."""
    material, law = contact_from(None)
    pair = Atoms("H2", positions=[[0, 0, 1.0], [0, 0, 2.0]])
    pair.arrays["radius"] = np.full(2, 0.5)
    with pytest.raises(ParameterError, match="law='NoneType'.*ContactModel"):
        throw(pair, material, None, 1.0)
    with pytest.raises(ParameterError, match="material='str'.*Material"):
        throw(pair, "jkr", law, 1.0)


def test_the_bridge_and_statistics_refuse_arguments_of_another_type(tmp_path):
    """law_restitution(M, None, v) and fit_dissipation(3, ...) ended in AttributeError/TypeError, fit_power_law("abc")
    in numpy's UFuncTypeError: each names its argument now, before anything runs."""
    material, law = contact_from(None)
    with pytest.raises(ParameterError, match="law='NoneType'"):
        law_restitution(material, None, 1.0)
    with pytest.raises(ParameterError, match="material='str'"):
        law_restitutions("jkr", law, [1.0])
    with pytest.raises(ParameterError, match="sweep_dir='int'.*path"):
        fit_dissipation(3, tmp_path / "h.json")
    with pytest.raises(ParameterError, match="material='str'"):
        fit_dissipation(tmp_path, tmp_path / "h.json", material="jkr")
    for bad in ("abc", [1, 2, "x"], [[1, 2], [3, 4]]):
        with pytest.raises(ParameterError, match="sizes="):
            fit_power_law(bad)
    assert not (tmp_path / "h.json").exists()


@pytest.mark.parametrize("content,said", [
    ("0\nProperties=species:S:1:pos:R:3:radius:R:1\n", "at least one sphere"),
    ("2\nProperties=species:S:1:pos:R:3:radius:R:1\nH 0 0 nan 0.5\nH 0 0 3 0.5\n", "finite sphere positions"),
    ("1\nProperties=species:S:1:pos:R:3:radius:R:1\nH 0 0 1 -0.5\n", "positive radii")])
def test_fragments_refuses_files_without_real_spheres(tmp_path, capsys, content, said):
    path = tmp_path / "spheres.extxyz"
    path.write_text(content)
    assert main(["fragments", str(path)]) == 2
    err = capsys.readouterr().err
    assert said in err and "Traceback" not in err


def test_validate_contact_refuses_si_values_beside_a_handoff(r3_chain, capsys):
    assert main(["validate-contact", "--params", str(r3_chain.handoff), "--youngs-modulus", "-5"]) == 2
    assert "--youngs-modulus" in capsys.readouterr().err


def test_a_handoff_of_random_bytes_or_of_no_file_is_refused_in_one_line(tmp_path, capsys):
    junk = tmp_path / "junk.json"
    junk.write_bytes(bytes(range(256)) * 2)
    assert main(["restitution", "--params", str(junk), "--velocities", "1"]) == 2
    err = capsys.readouterr().err
    assert "not a readable JSON hand-off file" in err and "Traceback" not in err
    with pytest.raises(HandoffError, match="schema"):
        load_handoff({"a": 1})  # a dict is a document: verified
    with pytest.raises(HandoffError, match="file path or its document"):
        load_handoff(3)


def test_long_lammps_runs_are_cut_into_exact_chunks_so_ctrl_c_is_seen(monkeypatch):
    """Python acts on Ctrl-C only between LAMMPS calls: a 100,000-step thermostat (R = 6.5, --json) took 49 s to
    exit. Engine.run now cuts a run into calls of INTERRUPT_ATOM_STEPS; continued with 'pre no post no', the
    trajectory is the very same as one long call (bit for bit)."""
    from multiscale import lammps
    from multiscale.atomistic import thermalize
    pair = colliding_pair(3.0)
    whole = thermalize(pair, temperature=0.02, steps=1000, seed=3)
    calls = []
    real_command = lammps.Engine.command
    monkeypatch.setattr(lammps, "INTERRUPT_ATOM_STEPS", len(pair) * 150)  # 150 steps a call
    monkeypatch.setattr(lammps.Engine, "command", lambda self, *c: calls.extend(c) or real_command(self, *c))
    cut = thermalize(pair, temperature=0.02, steps=1000, seed=3)
    runs = [c for c in calls if c.startswith("run ") and c != "run 0"]  # (run 0: the engine's set-up)
    assert runs[0] == "run 150" and runs[-1] == "run 100 pre no post no" and len(runs) == 7, runs
    assert np.array_equal(cut.get_positions(), whole.get_positions())
    assert np.array_equal(cut.get_velocities(), whole.get_velocities())


@pytest.mark.slow  # ~10 s: CI's second step
def test_ctrl_c_ends_a_long_thermostat_within_seconds(tmp_path):
    """collide --json (no bar, so no observer cutting the run) with a 100,000-step thermostat: Ctrl-C waited for
    the whole LAMMPS run (49 s); it now ends the command within a few seconds, exit 130, one line."""
    cmd = [sys.executable, "-m", "multiscale", "collide", "--radius", "6.5", "--velocity", "0.5",
           "--thermostat-steps", "100000", "--json"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
                            cwd=tmp_path)
    time.sleep(6.0)  # imports, the pair built, the thermostat running
    assert proc.poll() is None, "the collision ended before it could be interrupted"
    t0 = time.monotonic()
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130 and time.monotonic() - t0 < 5.0, (proc.returncode, time.monotonic() - t0)
    assert "interrupted" in err and "Traceback" not in err


@pytest.mark.slow  # a real sweep interrupted and resumed, ~25 s: CI's second step
def test_ctrl_c_ends_a_sweep_in_seconds_with_one_line_and_the_rerun_resumes(tmp_path):
    """Ctrl-C (SIGINT to the whole process group, as a terminal sends it) while the workers run LAMMPS: exit 130
    within a few seconds (the workers are killed, not waited for), one line, no traceback; the same command then
    finishes, reusing what had finished."""
    # a thermostat long enough (~10 s a state) that the signal lands while both workers run LAMMPS, on any machine
    cmd = [sys.executable, "-m", "multiscale", "sweep", "--radius", "4", "--velocities", "0.5,1.0,1.5", "--seeds",
           "2", "--thermostat-steps", "80000", "--workers", "2", "--out", str(tmp_path / "sw")]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    deadline = time.monotonic() + 60.0
    while not (tmp_path / "sw" / "runs").is_dir() and time.monotonic() < deadline:  # the plan is made: workers next
        time.sleep(0.2)
    time.sleep(3.0)
    assert proc.poll() is None, "the sweep ended before it could be interrupted"
    t0 = time.monotonic()
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and time.monotonic() - t0 < 5.0
    assert "interrupted; rerun the same command to resume" in err and "Traceback" not in err
    again = subprocess.run(cmd + ["--json"], capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stderr[-2000:]
    res = json.loads(again.stdout)
    assert res["ran"] + res["reused"] == 6 and not res["failed"]


def test_a_moved_sweep_folder_keeps_its_store(tmp_path):
    """sweep.json names its store from the folder: a sweep moved elsewhere reruns from its own store (nothing run
    again, nothing made at the old place) and its fit reads the moved store."""
    first = run_sweep(2.0, [0.5], 1, tmp_path / "a" / "sw", thermostat_steps=100, progress=False, plots=False)
    assert json.loads((tmp_path / "a" / "sw" / "sweep.json").read_text())["store"] == "store"
    (tmp_path / "b").mkdir()
    (tmp_path / "a" / "sw").rename(tmp_path / "b" / "sw")
    again = run_sweep(2.0, [0.5], 1, tmp_path / "b" / "sw", thermostat_steps=100, progress=False, plots=False)
    assert again.ran == 0 and again.reused == 1 and again.record["id"] == first.record["id"]
    assert not (tmp_path / "a" / "sw").exists()
    store, sweep = sweep_store_and_record(tmp_path / "b" / "sw")
    assert store.path == (tmp_path / "b" / "sw" / "store").resolve() and sweep["id"] == first.record["id"]


def test_an_impact_into_a_used_folder_is_refused_before_it_runs(tmp_path, capsys):
    """impact --out does not resume: a folder holding an earlier run's files is refused at once (its figure,
    trajectory and frames would stay beside the new result); an empty one is taken."""
    used, empty = tmp_path / "used", tmp_path / "empty"
    used.mkdir()
    (used / "impact.png").write_text("an earlier run's figure")
    empty.mkdir()
    spheres = tmp_path / "one.extxyz"
    one = Atoms("H", positions=[[0, 0, 0.6]])
    one.arrays["radius"] = np.full(1, 0.5)
    one.write(spheres, format="extxyz")
    assert main(["impact", "--aggregate", str(spheres), "--velocity", "1", "--out", str(used)]) == 2
    assert "--out" in capsys.readouterr().err and sorted(p.name for p in used.iterdir()) == ["impact.png"]
    assert main(["collide", "--radius", "3", "--velocity", "0.5", "--out", str(used)]) == 2
    assert main(["impact", "--aggregate", str(spheres), "--velocity", "1", "--out", str(empty), "--json"]) == 0


def test_a_scene_with_too_few_atomistic_speeds_is_refused_by_check(tmp_path, capsys):
    """Two atomistic speeds passed --check, ran the sweep, then failed at the fit: refused when the scene loads."""
    scene = tmp_path / "scene.toml"
    scene.write_text("[atomistic]\nradius = 3.0\nvelocities = [0.5, 1.0]\n")
    assert main(["pipeline", "--scene", str(scene), "--check"]) == 2
    err = capsys.readouterr().err
    assert "atomistic.velocities" in err and "at least 3 different speeds" in err


def test_fit_dissipation_refuses_a_folder_as_its_handoff_before_writing_anything(r3_chain, tmp_path, capsys):
    folder = tmp_path / "h"
    folder.mkdir()
    assert main(["fit-dissipation", str(r3_chain.sweep), "--out", str(folder)]) == 2
    assert "--out" in capsys.readouterr().err and list(tmp_path.iterdir()) == [folder]  # no h.fit.png beside it


def test_messages_name_the_flag_the_user_typed(capsys):
    """A negative first item of a list parses and is refused by range (argparse said 'expected one argument'); an
    internal name (equilibrium_separation) reaches the user as its flag; list defaults read as the user types them."""
    assert main(["collide", "--radius", "3", "--velocity", "-1"]) == 2
    assert "--velocity=-1.0" in capsys.readouterr().err
    assert main(["campaign", "--n", "10", "--clusters", "1", "--velocities", "-1,0.5", "--out", "never"]) == 2
    err = capsys.readouterr().err
    assert "--velocities" in err and "expected one argument" not in err
    assert main(["validate-contact", "--youngs-modulus", "1e9", "--poisson", "0.3", "--diameter", "1e-6",
                 "--density", "2000", "--surface-energy", "0.1", "--z0", "0"]) == 2
    assert "--z0=0.0" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["sweep", "--help"])
    text = capsys.readouterr().out
    assert "0.03,0.1,0.2" in text and "[0.03" not in text and "seeds 1 to K" in text


def test_refusals_name_the_real_cause(capsys):
    """aggregate --overlap 0.99 blamed kf and Df; validate-contact at d = 1 nm failed on a velocity never given."""
    assert main(["aggregate", "--n", "50", "--overlap", "0.99"]) == 2
    assert "--overlap" in capsys.readouterr().err
    assert main(["validate-contact", "--youngs-modulus", "1e9", "--poisson", "0.3", "--diameter", "1e-9",
                 "--density", "2000", "--surface-energy", "0.1"]) == 2
    err = capsys.readouterr().err
    assert "sticking speed" in err and "larger diameter" in err and "velocity=" not in err


def test_a_script_without_the_main_guard_is_refused_and_says_why(tmp_path):
    """Spawned workers import the main module again: a script calling run_sweep at top level made every worker
    start the sweep anew (and wait on the lock), later every worker died with a traceback and the runs "failed".
    The parent now refuses it before any worker starts, naming the script's line and the fix."""
    script = tmp_path / "noguard.py"
    script.write_text("from multiscale.atomistic import run_sweep\n"
                      f"res = run_sweep(2.0, [0.5], 1, {str(tmp_path / 'sw')!r}, thermostat_steps=100, "
                      "progress=False, plots=False, workers=1)\nprint('failed', len(res.failed))\n")
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 1 and "failed" not in done.stdout
    assert "noguard.py, line 2:" in done.stderr
    assert "put the call under 'if __name__ == \"__main__\":'" in done.stderr
    assert "spawn_main" not in done.stderr  # no worker was started


def test_a_plan_builds_each_particle_size_once(monkeypatch):
    """pipeline --check at R = 60 took 80 s silently: it built the 1.8-million-atom pair once per speed to count
    its atoms. The count is kept per radius (10 s now, the one build)."""
    built = []
    monkeypatch.setattr(cost, "colliding_pair", lambda r: built.append(r) or colliding_pair(r))
    cost.pair_atoms.cache_clear()
    rows = [cost.estimate_collision(3.0, v) for v in (0.1, 0.5, 1.0, 2.0)]
    assert built == [3.0] and len({r["n_atoms"] for r in rows}) == 1
    cost.pair_atoms.cache_clear()


def test_the_bridge_stage_shows_its_steps_on_a_terminal(r3_chain, tmp_path, monkeypatch, capsys):
    """The bridge had no bar (fit-dissipation and the pipeline's bridge stage were silent on a terminal): its
    steps are named on one (StepBar), and nothing is added when the output is not a terminal."""
    monkeypatch.setattr(progress, "on_terminal", lambda enabled=True: bool(enabled))
    assert main(["fit-dissipation", str(r3_chain.sweep), "--out", str(tmp_path / "h.json")]) == 0
    err = capsys.readouterr().err
    assert "bridge" in err and "damping table (LAMMPS)" in err and "hand-off" in err, err
    monkeypatch.undo()
    assert main(["fit-dissipation", str(r3_chain.sweep), "--out", str(tmp_path / "h2.json")]) == 0
    assert "damping table" not in capsys.readouterr().err


def test_a_fit_folder_moves_with_its_store(r3_chain, tmp_path, capsys, monkeypatch):
    """fit-dissipation's hand-off names its store relative to its own folder (and its bridge.handoff record names
    the file relative to the store): the folder holding both, copied elsewhere, verifies from the copy."""
    doc = json.loads(r3_chain.handoff.read_text())
    assert doc["store"] == "sweep/store"
    assert doc["notes"]["fit"]["plot"] == "handoff.fit.png" and (r3_chain.root / "handoff.fit.png").is_file()
    shutil.copytree(r3_chain.root, tmp_path / "copy")
    moved = tmp_path / "copy" / "handoff.json"
    assert Path(load_handoff(moved)["store"]) == (tmp_path / "copy" / "sweep" / "store").resolve()
    assert main(["provenance", str(moved), "--verify", "--quick", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["handoff"] == doc["id"]
    (tmp_path / "alone").mkdir()
    shutil.copy2(moved, tmp_path / "alone" / "handoff.json")  # the file without its records: told how to carry them
    assert main(["provenance", str(tmp_path / "alone" / "handoff.json"), "--verify", "--json"]) == 1
    assert "--bundle" in capsys.readouterr().out
    records = [json.loads(p.read_text()) for p in (tmp_path / "copy" / "sweep" / "store").glob("*/record.json")]
    paths = [r["outputs"]["path"] for r in records if r["kind"] == "bridge.handoff"]  # (other tests' too)
    assert "../../handoff.json" in paths and not any(p.startswith("/") for p in paths), paths
    monkeypatch.chdir(tmp_path)  # the document read as a dict elsewhere: its relative store is not found, and said
    with pytest.raises(HandoffError, match="load_handoff\\(path\\)"):
        from_handoff(doc)
    assert from_handoff(moved)[0] == from_handoff(load_handoff(moved))[0]


def test_a_campaign_folder_names_nothing_outside_itself(tmp_path):
    """Its run files (``spec.file``), records, statistics and report name what they hold inside the folder, so a
    copied or moved campaign says nothing about where it was made (the run files named it absolutely)."""
    out = tmp_path / "camp"
    run_campaign(20, 1, [1.0], out, workers=1, progress=False)
    texts = {p: p.read_text() for p in out.rglob("*") if p.is_file() and p.suffix in (".json", ".md")}
    assert len(texts) >= 4 and not [p for p, t in texts.items() if str(tmp_path) in t]
    assert json.loads((out / "runs" / "s1_v1.json").read_text())["spec"]["file"] == "runs/s1_v1.json"


def test_a_bundled_handoff_travels_with_its_lineage(r3_chain, tmp_path, capsys):
    """provenance H --bundle DIR copies the hand-off and every record it derives from; the folder, moved, verifies
    on its own (its store named relatively) and keeps the hand-off's id."""
    assert main(["provenance", str(r3_chain.handoff), "--bundle", str(tmp_path / "b"), "--json"]) == 0
    copied = json.loads(capsys.readouterr().out)["records"]
    (tmp_path / "b").rename(tmp_path / "elsewhere")
    moved = tmp_path / "elsewhere" / "handoff.json"
    assert json.loads(moved.read_text())["store"] == "store"
    assert main(["provenance", str(moved), "--verify", "--quick", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["ok"] and res["handoff"] == json.loads(r3_chain.handoff.read_text())["id"]
    assert len(res["records"]) == copied > 10
    assert main(["provenance", str(r3_chain.handoff), "--bundle", str(tmp_path / "elsewhere")]) == 2  # not empty


def test_a_piped_campaign_says_how_far_it_is(tmp_path):
    """Piped, there are no bars: the runner prints a line now and then (every 30 s at most) and at the end."""
    done = subprocess.run([sys.executable, "-m", "multiscale", "campaign", "--n", "20", "--clusters", "2",
                           "--velocities", "1", "--workers", "2", "--out", str(tmp_path / "c")],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "campaign: 2/2 done" in done.stderr.splitlines()
