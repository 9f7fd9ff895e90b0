"""The committed cluster-wall study (data/cluster_wall, issue 15): its numbers agree with its runs, its scene is the
report's, the statistics keep their contract. The files are read and recomputed, and two of its runs made again."""
import json
import tomllib
from pathlib import Path

import pytest

from multiscale.mesoscale.contact_law import REPORT_DAMPING, REPORT_FRICTION
from multiscale.mesoscale.campaign import run_campaign
from multiscale.mesoscale.campaign_verify import verify_campaign
from multiscale.mesoscale.ensemble import statistics
from multiscale.provenance import Store

DATA = Path(__file__).resolve().parents[1] / "data" / "cluster_wall"
SCENE = Path(__file__).resolve().parents[1] / "data" / "scenes" / "report_cluster_wall.toml"
ALPHA_KEYS = {"value", "ci", "x_min", "x_max", "p_value", "n_fragments_fitted", "vs_lognormal", "vs_exponential"}


def _runs(folder: Path) -> list:
    return [json.loads(p.read_text()) for p in sorted((folder / "runs").glob("s*_v*.json"))
            if not p.name.endswith(".error.json")]


def test_the_scene_is_the_reports():
    s = tomllib.loads(SCENE.read_text())
    m, p = s["mesoscale"], s["physics"]
    assert (m["spheres"], m["clusters"], m["velocities"], m["fractal_dimension"]) == (4096, 100, [0.1, 1.0, 100.0],
                                                                                       2.05)
    assert (p["damping"], p["friction"], p["wall_adhesion"]) == (REPORT_DAMPING, REPORT_FRICTION, False)
    assert s["integration"]["contact_fraction"] == pytest.approx(1 / 15)


def test_time_to_answer_estimates_follow_from_their_runs():
    doc = json.loads((DATA / "time_to_answer.json").read_text())
    workers = doc["meta"]["workers"]
    hours = {name: 100 * sum(r["mean_seconds"] for r in rows) / workers / 3600 for name, rows in doc["table"].items()}
    assert hours["tc15"] <= 6.0 < hours["reference"]  # the bar, and the reference misses it
    assert hours["reference"] / hours["tc15"] > 2.5
    text = (DATA / "time_to_answer.md").read_text()
    for name, h in hours.items():
        assert f"| {name} |" in text and f"| {h:.2f} |" in text


@pytest.mark.parametrize("name,velocities", [("campaign", [0.1, 1.0, 100.0]),
                                             pytest.param("between", [3.0, 10.0, 30.0], marks=pytest.mark.slow)])
def test_campaign_statistics_are_those_of_its_runs_and_keep_the_alpha_contract(name, velocities):
    folder = DATA / name
    runs = _runs(folder)
    speeds = sorted({r["velocity"] for r in runs})
    assert speeds == velocities and all(r["n_spheres"] == 4096 for r in runs)
    assert json.loads((folder / "statistics.json").read_text())["units"] == "dem_reduced"
    seeds = {v: sorted(r["seed"] for r in runs if r["velocity"] == v) for v in speeds}
    assert all(s == seeds[velocities[0]] for s in seeds.values()) and len(seeds[velocities[0]]) >= 2
    saved = json.loads((folder / "statistics.json").read_text())["stats"]
    fresh = statistics(runs)
    for a, b in zip(saved, fresh, strict=True):
        assert a["velocity"] == b["velocity"] and a["runs"] == b["runs"]
        assert a["outcome_probability"] == b["outcome_probability"]
        assert a["fraction_mean"] == pytest.approx(b["fraction_mean"])
        assert set(a["alpha"]) >= ALPHA_KEYS and (a["alpha"]["value"] is not None or a["alpha"]["reason"])
    store = Store(folder / "store")
    for r in runs:
        assert store.load(r["record"])["outputs"]["ejected_sizes"] == r["ejected_sizes"]


def test_finite_size_runs_are_what_the_code_gives_now(tmp_path):
    """Two of the committed N = 256 runs at v = 1, made again with the study's settings, give the same outcome,
    fragments and step count (the committed study is the code's output, not only a file)."""
    scene = tomllib.loads(SCENE.read_text())
    committed = {r["seed"]: r for r in _runs(DATA / "finite_size" / "N256")}
    assert len(committed) == 20 and {r["velocity"] for r in committed.values()} == {1.0}
    m = scene["mesoscale"]
    fresh = run_campaign(256, 2, [1.0], tmp_path, workers=2, progress=False, plots=False, wall_adhesion=False,
                         fractal_dimension=m["fractal_dimension"], prefactor=m["prefactor"], method=m["method"],
                         contact_fraction=scene["integration"]["contact_fraction"])
    for run in fresh.runs:
        old = committed[run["seed"]]
        for key in ("outcome", "fragment_sizes", "ejected_sizes", "steps", "settled"):
            assert run[key] == old[key], (run["seed"], key)
        assert run["energy_dissipated"] == pytest.approx(old["energy_dissipated"], rel=1e-9)
    sens = json.loads((DATA / "sensitivity.json").read_text())
    assert sens["units"] == "dem_reduced" and len(sens["runs"]) == 4


def test_the_report_fits_both_alpha_laws_over_every_speed():
    """alpha(v) over the report's speeds and those between: a row per speed, both weighted laws, the figure."""
    text = (DATA / "report.md").read_text()
    section = text[text.index("## alpha(v): power law"):text.index("## alpha(v = 1)")]
    for v in ("0.1", "1", "3 (between)", "10 (between)", "30 (between)", "100"):
        assert f"\n| {v} |" in section
    assert section.count("power law: alpha = A v^b") == 2 and section.count("log-linear: alpha = c0") == 2
    assert (DATA / "alpha_v.png").stat().st_size > 10_000


def test_the_committed_report_estimator_is_what_the_code_gives_from_the_runs():
    """data/cluster_wall/report_estimator.json (workflows/figure8_estimator.py) against report_estimator on the
    committed run files, v = 1 and 3 (no resamples: the values, not the intervals)."""
    from multiscale.statistics import report_estimator
    doc = json.loads((DATA / "report_estimator.json").read_text())
    for v, name in ((1.0, "campaign"), (3.0, "between")):
        sets = [r["ejected_sizes"] for r in _runs(DATA / name) if r["velocity"] == v]
        saved = next(r for r in doc["speeds"] if r["velocity"] == v)["report_estimator"]
        fresh = report_estimator(sets, [tuple(w) for w in doc["windows"]], n_resamples=0)
        assert [w["value"] for w in saved] == pytest.approx([w["value"] for w in fresh], rel=1e-12)
        assert [w["runs_used"] for w in saved] == [w["runs_used"] for w in fresh]
    b = doc["b_report_speeds"][1]
    assert b["sizes"] == [1, 5] and b["ci"][0] <= b["value"] <= b["ci"][1] and abs(b["value"] - 0.3) < 0.05



@pytest.mark.parametrize("name", ["campaign", pytest.param("between", marks=pytest.mark.slow)])
def test_the_committed_campaign_folders_verify(name):
    """`provenance --verify` re-derives each committed folder's statistics from its impact records, in the
    campaign's order of runs (by speed, then seed: s10 sorts before s2 by name, and the resamples of runs are drawn
    by position)."""
    result = verify_campaign(DATA / name)
    assert result["ok"], result["errors"][:5]
    assert result["runs"] == len(_runs(DATA / name)) and max(r["seed"] for r in _runs(DATA / name)) >= 10


@pytest.mark.parametrize("name", ["campaign_100", "between_20"])
def test_the_campaigns_in_progress_are_resumable_as_they_stand(name):
    """The folders of the campaigns still running (issue 26): every run file is what its impact record holds, the
    identity the workflow gives it (4,096 spheres, the scene's Df, kf, method, step), and each speed's seeds run
    from 1 without a gap, so the workflow resumes them."""
    folder = DATA / name
    runs, store, scene = _runs(folder), Store(folder / "store", create=False), tomllib.loads(SCENE.read_text())
    assert len(runs) >= 30
    for r in runs:
        rec = store.load(r["record"])
        assert rec["kind"] == "mesoscale.impact" and rec["outputs"]["ejected_sizes"] == r["ejected_sizes"]
        spec = r["spec"]
        assert spec["n"] == 4096 and spec["fractal_dimension"] == scene["mesoscale"]["fractal_dimension"]
        assert spec["prefactor"] == scene["mesoscale"]["prefactor"] and spec["wall_adhesion"] is False
        assert spec["contact_fraction"] == scene["integration"]["contact_fraction"]
    for v in {r["velocity"] for r in runs}:
        seeds = sorted(r["seed"] for r in runs if r["velocity"] == v)
        assert seeds == list(range(1, len(seeds) + 1)), v


def _workflow():
    """workflows/report_cluster_wall.py as a module (it is a script, not part of the package)."""
    import importlib.util
    path = Path(__file__).resolve().parents[1] / "workflows" / "report_cluster_wall.py"
    spec = importlib.util.spec_from_file_location("report_cluster_wall", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_bridged_pilot_is_what_the_workflow_makes_from_its_runs(tmp_path):
    """data/cluster_wall/bridged_pilot (issue 26, what the atoms predict): its campaign verifies from its records,
    it was made with the bundled hand-off, and bridged.json's bridged and same-seed regime rows are what the
    workflow's bridged_report computes from the run files (the regime's all-seed row grows with campaign_100)."""
    pilot = DATA / "bridged_pilot"
    result = verify_campaign(pilot / "bridged")
    assert result["ok"], result["errors"][:5]
    doc, handoff = json.loads((pilot / "bridged.json").read_text()), json.loads((pilot / "handoff" / "handoff.json")
                                                                                 .read_text())
    assert doc["handoff"] == handoff["id"] and doc["units"] == "dem_reduced"
    wf = _workflow()
    runs, regime = _runs(pilot / "bridged"), _runs(DATA / "campaign_100")
    wf.bridged_report(tmp_path, wf.load_study_scene(), runs, regime, handoff["id"])
    fresh = json.loads((tmp_path / "bridged.json").read_text())
    assert set(fresh["speeds"]) == set(doc["speeds"]) == {"1.0", "100.0"}
    for v, rows in doc["speeds"].items():
        for key in ("bridged", "regime_same_seeds"):
            a, b = rows[key], fresh["speeds"][v][key]
            assert a["runs"] == b["runs"] >= 3 and a["outcome_probability"] == b["outcome_probability"]
            assert a["fraction_mean"] == pytest.approx(b["fraction_mean"], rel=1e-12)
            assert [w["value"] for w in a["report_estimator"]] == pytest.approx(
                [w["value"] for w in b["report_estimator"]], rel=1e-12)
    assert "| v = 100, bridged contact |" in (tmp_path / "bridged.md").read_text()


@pytest.mark.parametrize("argv,words", [(["--parts", "bridged"], "--params"), (["--parts", "nope"], "unknown nope"),
                                        (["--parts", "bridged", "--params", "h.json", "--bridged-clusters", "0"],
                                         "--bridged-clusters")])
def test_the_workflow_refuses_bad_parts_before_anything_runs(tmp_path, argv, words):
    import subprocess
    import sys
    path = Path(__file__).resolve().parents[1] / "workflows" / "report_cluster_wall.py"
    res = subprocess.run([sys.executable, str(path), *argv, "--out", str(tmp_path / "o")], capture_output=True,
                         text=True, timeout=120)
    assert res.returncode == 2 and words in res.stderr and not (tmp_path / "o").exists()
