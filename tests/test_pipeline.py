"""The pipeline on a tiny scene: only what the scene lists is simulated and written."""
import contextlib
import io
import json

import pytest

from multiscale.cli import main
from multiscale.errors import ParameterError
from multiscale.pipeline import run_pipeline
from multiscale.bridge import load_handoff
from multiscale.bridge.chain import fit_dissipation
from multiscale.mesoscale.contact_law import from_handoff
from multiscale.scene import DEFAULT_SCENE, Scene, load_scene

TINY = """
[atomistic]
radius = 3.0
velocities = [0.1, 0.4, 0.8, 1.2, 1.8, 2.5]
seeds = 2
thermostat_steps = 300

[mesoscale]
spheres = 40
clusters = 2
velocities = [0.1, 3.0, 30.0]

[physics]
adhesion = true
wall_adhesion = true
friction = 0.5
{extra_physics}

[outputs]
plots = false
trajectories = false
"""


def _laws(out):
    runs = sorted((out / "campaign" / "runs").glob("s*_v*.json"))
    assert runs
    return [json.loads(r.read_text())["spec"] for r in runs], runs


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    root = tmp_path_factory.mktemp("pipe")
    scene = root / "tiny.toml"
    scene.write_text(TINY.format(extra_physics=""))
    lines = io.StringIO()
    with contextlib.redirect_stderr(lines):  # as a piped run: no bars, one line per stage
        summary = run_pipeline(scene, root / "out", workers=2, progress=False, stage_lines=True)
    return root / "out", summary | {"_stderr": lines.getvalue()}


def test_tiny_pipeline_writes_report_with_record_ids(tiny):
    out, summary = tiny
    stages = [line for line in summary["_stderr"].splitlines() if line.startswith("pipeline: ")]
    assert len(stages) == 4 and "atomistic sweep: R = 3 sigma, 6 speeds x 2 seeds" in stages[0]
    assert "bridge done" in stages[2] and stages[3].startswith("pipeline: impact campaign done")
    report = (out / "report.md").read_text()
    for key in ("sweep_record", "handoff", "campaign_record"):
        assert summary[key] and summary[key] in report
    assert summary["failed"] == 0 and set(summary["outcomes"]) == {0.1, 3.0, 30.0}


def test_a_pipeline_folder_of_another_scene_is_refused_before_any_stage(tiny, tmp_path):
    """The folder records its scene (scene.json) before the first stage: a rerun of another scene is refused at
    once, naming the keys (it used to go through the sweep and the bridge and fail at the campaign); the same
    scene resumes."""
    out, _ = tiny
    other = tmp_path / "other.toml"
    other.write_text(TINY.format(extra_physics="").replace("clusters = 2", "clusters = 3"))
    before = sorted(p.name for p in out.iterdir())
    with pytest.raises(ParameterError, match="mesoscale.clusters"):
        run_pipeline(other, out, workers=2, progress=False)
    assert sorted(p.name for p in out.iterdir()) == before
    assert json.loads((out / "scene.json").read_text())["settings"]["mesoscale.clusters"] == 2
    assert main(["pipeline", "--scene", str(other), "--out", str(out), "--check"]) == 2  # the check says so too


def test_only_listed_terms_and_outputs(tiny):
    out, _ = tiny
    assert not list(out.rglob("*.png")) and not list(out.rglob("*.lammpstrj"))  # plots and trajectories off
    handoff = json.loads((out / "handoff.json").read_text())
    assert not any(k.startswith(("rolling", "twisting")) for k in handoff["parameters"])
    from multiscale.provenance.records import Store
    store = Store(out / "campaign" / "store")
    for path in (out / "campaign" / "runs").glob("s*_v*.json"):
        words = store.load(json.loads(path.read_text())["record"])["inputs"]["contact_law"]
        assert "rolling" not in words and "twisting" not in words and "mindlin" in words


def test_rolling_listed_reaches_lammps(tiny, tmp_path):
    """A scene's rolling and twisting tables are the sub-models the bridge hands over and the DEM law renders (on the
    tiny pipeline's own sweep and store: its calibration is reused, no second pipeline)."""
    out, _ = tiny
    physics = Scene.from_dict({"physics": {"friction": 0.5, "rolling": {"stiffness": 1000.0, "damping": 10.0,
                                                                         "friction": 0.1},
                                           "twisting": {"stiffness": 500.0, "damping": 5.0, "friction": 0.05}}})
    doc = fit_dissipation(out / "atomistic", tmp_path / "roll.json", max_impact_speed=30.0, friction=0.5,
                          **physics.physics.sub_models(), plots=False, report_speeds=[3.0])
    assert doc["parameters"]["rolling_stiffness"]["value"] == 1000.0
    assert doc["parameters"]["twisting_damping"]["unit"] == "m d sqrt(g d)"
    words = from_handoff(doc)[1].words()
    assert words[-10:] == ["rolling", "sds", "1000.0", "10.0", "0.1", "twisting", "sds", "500.0", "5.0", "0.05"]


def test_rolling_without_friction_is_refused_before_anything_runs():
    with pytest.raises(ParameterError) as err:
        Scene.from_dict({"physics": {"rolling": {"stiffness": 1.0, "damping": 1.0, "friction": 0.1}}})
    assert err.value.name == "physics.friction"


@pytest.mark.parametrize("text,name", [("[physics]\ngravity = true\n", "physics.gravity"),
                                       ("[physics]\nfriction = \"guessed\"\n", "physics.friction"),
                                       ("[physics]\nfriction = 0.5\nrolling = \"measured\"\n", "physics.rolling"),
                                       ("[atomistic]\nepsilon_cross = 0.2\n[physics]\ntwisting = \"measured\"\n",
                                        "physics.friction"),
                                       ("[physics]\nfriction = 0.5\nrolling = \"table\"\n", "physics.rolling"),
                                       ("[bridge]\nfriction_angles = [0.0, 30.0]\n", "bridge.friction_angles"),
                                       ("[bridge]\nfriction_angles = [30.0, 85.0]\n", "bridge.friction_angles"),
                                       ("[bridge]\nfriction_angles = []\n", "bridge.friction_angles"),
                                       ("[bridge]\nfriction_speed = -0.5\n", "bridge.friction_speed"),
                                       ("[physics]\nadhesion = false\n", "physics.adhesion"),
                                       ("[physics]\nmagnetism = 1\n", "physics.magnetism"),
                                       ("[weather]\nrain = 1\n", "[weather]"),
                                       ("[atomistic]\nradius = 1.0\n", "atomistic.radius"),
                                       ("[bridge]\nyield_speed_meso = 1.0\n", "bridge.yield_speed_meso")])
def test_scene_refusals(tmp_path, text, name):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ParameterError) as err:
        load_scene(path)
    assert err.value.name == name


MEASURED_PHYSICS = {"atomistic": {"radius": 3.0, "velocities": [0.4, 0.8, 1.2, 1.8, 2.5], "seeds": 2,
                                   "thermostat_steps": 300, "epsilon_cross": 0.05},
                    "bridge": {"friction_angles": [40.0, 20.0], "friction_speed": 1.0},
                    "mesoscale": {"spheres": 40, "clusters": 2, "velocities": [0.1, 3.0, 30.0]},
                    "physics": {"friction": "measured", "rolling": "measured"},
                    "outputs": {"plots": False, "trajectories": False}}


def test_a_scene_asks_the_atoms_only_for_the_terms_it_lists():
    """Model only what a scene requires: an angle series for a measured friction, moments for each measured
    resistance (rolling here, not twisting), none for a scene that chooses its numbers."""
    from multiscale.pipeline import plan_pipeline
    scene = Scene.from_dict(MEASURED_PHYSICS)
    assert scene.bridge.friction_angles == (20.0, 40.0) and scene.physics.measured_modes() == ["rolling"]
    assert scene.physics.sub_models() == {"rolling": None, "twisting": None}
    stages = {s["stage"]: s for s in plan_pipeline(scene)["stages"]}
    assert stages["friction (oblique sweeps)"]["runs"] == 2 * 2
    assert stages["rolling/twisting moments"]["runs"] == 2 and "twisting" not in stages["rolling/twisting moments"][
        "detail"]
    plain = {s["stage"] for s in plan_pipeline(load_scene())["stages"]}
    assert plain == {"atomistic sweep", "bridge (fit, calibration, hand-off)", "impact campaign"}


@pytest.mark.slow
def test_a_pipeline_measures_friction_and_rolling_when_the_scene_says_so(tmp_path):
    """End to end (~60 s): the scene's measured friction and rolling come from an angle series and the moments of
    the adhesive pair, the hand-off says so, the campaign's law carries them and the report lists them."""
    summary = run_pipeline(Scene.from_dict(MEASURED_PHYSICS), tmp_path / "out", workers=2, progress=False)
    assert summary["failed"] == 0
    doc = load_handoff(tmp_path / "out" / "handoff.json")  # the store is named relative to the file's folder
    p = doc["parameters"]
    assert p["friction"]["origin"] == p["rolling_friction"]["origin"] == p["rolling_stiffness"]["origin"] == \
        p["surface_energy"]["origin"] == "measured"
    assert p["rolling_damping"]["origin"] == "scene" and not any(k.startswith("twisting") for k in p)
    assert [r["angle"] for r in doc["notes"]["friction"]["table"]] == [20.0, 40.0]  # (at 50 degrees and more the
    # adhesive pair does not part within the run: no reliable bounce, no impulse ratio)
    law = from_handoff(doc)[1]
    assert law.rolling.friction == p["rolling_friction"]["value"] and law.tangential.friction == p["friction"]["value"]
    report = (tmp_path / "out" / "report.md").read_text()
    assert "Contact terms measured on the atoms: surface_energy" in report and "rolling_friction" in report
    assert (tmp_path / "out" / "oblique_20").is_dir() and (tmp_path / "out" / "oblique_40").is_dir()


def test_default_scenes_load():
    assert load_scene().mesoscale.velocities == (0.1, 1.0, 3.0, 10.0, 100.0)
    full = load_scene(DEFAULT_SCENE.with_name("report_full.toml"))
    assert full.mesoscale.spheres == 4096 and full.mesoscale.clusters == 100


def test_pipeline_check_prints_the_plan_and_runs_nothing(tmp_path, monkeypatch, capsys):
    from multiscale.cli import main
    monkeypatch.chdir(tmp_path)
    assert main(["pipeline", "--check"]) == 0
    text = capsys.readouterr().out
    assert "valid" in text and "atomistic sweep" in text and "impact campaign" in text and "30 " in text
    assert "0.1 d/tau -> " in text and "below the thermal speed" in text  # the campaign's slowest, extrapolated
    assert not list(tmp_path.iterdir())  # nothing ran, nothing written
    assert main(["pipeline", "--check", "--scene", "report_full", "--json"]) == 0
    plan = json.loads(capsys.readouterr().out)
    runs = {s["stage"]: s["runs"] for s in plan["stages"]}
    assert runs["atomistic sweep"] == 5 + 12 * 5 and runs["impact campaign"] == 300
    # the measured cost of the full study (docs/pipeline.md): ~57 core-hours for the impacts
    assert 40 * 3600 < plan["stages"][2]["core_seconds"] < 80 * 3600
    cover = {c["velocity_dem"]: c for c in plan["coverage"]}
    factor = cover[min(cover)]["speed_factor_estimate"]  # the crystal-E* estimate of 1 sigma/tau in d/sqrt(d/g)
    assert 50 < factor < 100 and all(c["velocity_atomistic"] == pytest.approx(v / factor) for v, c in cover.items())
    assert all(c["inside"] == (c["outside_by"] is None) for c in cover.values())


@pytest.mark.parametrize("text,name", [("[outputs]\nplots = \"yes\"\n", "outputs.plots"),
                                       ("[mesoscale]\nmethod = \"dla\"\n", "mesoscale.method"),
                                       ("[atomistic]\nvelocities = [0.5, -1.0]\n", "atomistic.velocities"),
                                       ("[physics]\nrolling = {stiffness = 1.0}\n", "physics.rolling"),
                                       ("[mesoscale]\nvelocities = [0.0001, 3.0]\n", "mesoscale.velocities=0.0001")])
def test_pipeline_check_names_the_bad_key(tmp_path, capsys, text, name):
    """The key and its value as the scene writes them (a too-slow speed was reported as 'velocities=100000000',
    the step cap, with advice to raise a --max-steps the pipeline does not have)."""
    from multiscale.cli import main
    path = tmp_path / "bad.toml"
    path.write_text(text)
    assert main(["pipeline", "--check", "--scene", str(path)]) == 2
    err = capsys.readouterr().err
    assert (f"{name}=" in err or name in err) and "--max-steps" not in err, err


def test_scenes_are_typed_and_frozen():
    import dataclasses
    scene = load_scene("default")
    assert scene.atomistic.radius == 6.5 and scene.physics.friction == 0.5 and scene.outputs.plots is True
    with pytest.raises(dataclasses.FrozenInstanceError):
        scene.atomistic.radius = 3.0
    assert load_scene(DEFAULT_SCENE).atomistic == scene.atomistic


def test_pipeline_check_refuses_an_out_the_run_would_refuse(tmp_path, capsys):
    """A file where the folder would be, or above it: the run refuses it at its start, so the check does too."""
    from multiscale.cli import main
    (tmp_path / "afile").write_text("x")
    for out in (tmp_path / "afile", tmp_path / "afile" / "sub"):
        assert main(["pipeline", "--check", "--out", str(out)]) == 2
        assert "--out" in capsys.readouterr().err
        assert main(["pipeline", "--out", str(out)]) == 2  # the run, refused at once
        assert "--out" in capsys.readouterr().err
    assert main(["pipeline", "--check", "--out", str(tmp_path / "new" / "deeper")]) == 0
    assert not (tmp_path / "new").exists()  # read only
