"""The committed cluster-wall study (data/cluster_wall, issue 15): its numbers agree with its runs, its scene is the
report's, the statistics keep their contract. No simulation: the files are read and recomputed."""
import json
import tomllib
from pathlib import Path

import pytest

from multiscale.mesoscale.contact_law import REPORT_DAMPING, REPORT_FRICTION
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


@pytest.mark.parametrize("name,velocities", [("campaign", [0.1, 1.0, 100.0]), ("between", [3.0, 10.0, 30.0])])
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


def test_finite_size_series_and_sensitivity_are_there():
    for n in (256, 1024):
        runs = _runs(DATA / "finite_size" / f"N{n}")
        assert len(runs) == 20 and {r["n_spheres"] for r in runs} == {n} and {r["velocity"] for r in runs} == {1.0}
    sens = json.loads((DATA / "sensitivity.json").read_text())
    assert sens["units"] == "dem_reduced" and len(sens["runs"]) == 4
    assert all(len(v) == 10 for v in sens["runs"].values())
    report = (DATA / "report.md").read_text()
    assert "2.5" in report and "Finite size" in report and "Sensitivity" in report


def test_the_report_fits_both_alpha_laws_over_every_speed():
    """alpha(v) over the report's speeds and those between: a row per speed, both weighted laws, the figure."""
    text = (DATA / "report.md").read_text()
    section = text[text.index("## alpha(v): power law"):text.index("## alpha(v = 1)")]
    for v in ("0.1", "1", "3 (between)", "10 (between)", "30 (between)", "100"):
        assert f"\n| {v} |" in section
    assert section.count("power law: alpha = A v^b") == 2 and section.count("log-linear: alpha = c0") == 2
    assert (DATA / "alpha_v.png").stat().st_size > 10_000
