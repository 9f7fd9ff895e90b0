"""Campaigns: statistics and report, and a SIGKILLed campaign that restarts with every run present exactly once."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from multiscale.cli import main
from multiscale.errors import ParameterError
from multiscale.mesoscale.campaign import _finished_runs, _runs, campaign_settings, run_campaign
from multiscale.provenance import Store
from multiscale.study import Study

SPEEDS = [0.3, 3.0, 10.0]


def test_campaign_statistics_and_report(tmp_path):
    res = run_campaign(60, 3, SPEEDS, tmp_path, workers=2, progress=False)
    assert res.ran == 9 and res.reused == 0 and not res.failed
    by_v = {r["velocity"]: r for r in res.stats}
    for r in res.stats:
        assert abs(sum(r["outcome_probability"].values()) - 1.0) < 1e-12 and r["runs"] == 3
    assert by_v[10.0]["shattering_mean"] > by_v[3.0]["shattering_mean"] > by_v[0.3]["shattering_mean"]
    fit3 = by_v[3.0]["alpha"]  # a bootstrap interval around a fitted value; too few non-monomers at 10: no fit
    assert fit3["value"] > 1.0 and fit3["ci"][0] < fit3["value"] < fit3["ci"][1] and fit3["reason"] is None
    assert by_v[10.0]["alpha"]["value"] is None and "non-monomer" in by_v[10.0]["alpha"]["reason"]
    assert {"x_min", "x_max", "p_value", "n_fragments_fitted", "vs_lognormal", "vs_exponential"} <= set(fit3)
    for name in ("report", "statistics", "size_distribution"):
        assert os.path.isfile(res.files[name])
    assert "| 10 | 3 |" in Path(res.files["report"]).read_text() and "no fit" in Path(res.files["report"]).read_text()
    saved = json.loads(Path(res.files["statistics"]).read_text())["stats"]  # the report's estimator, per speed
    for r in saved:
        assert [w["sizes"] for w in r["report_estimator"]] == [[1, 5], [1, 10]]
        assert all({"value", "ci", "runs_used"} <= set(w) for w in r["report_estimator"])
    w = by_v[10.0]["report_estimator"][0]
    assert w["value"] is not None and w["runs_used"] == 3 and w["ci"][0] <= w["value"] <= w["ci"][1]
    assert "alpha_report N = 1-5" in Path(res.files["report"]).read_text()
    again = run_campaign(60, 3, SPEEDS, tmp_path, workers=2, progress=False)
    assert again.ran == 0 and again.reused == 9 and again.stats == res.stats


@pytest.mark.slow  # campaigns killed and rerun, ~20 s: CI's second step
def test_sigkill_and_restart_keeps_every_run_exactly_once(tmp_path):
    out = tmp_path / "camp"
    cmd = [sys.executable, "-m", "multiscale", "campaign", "--n", "60", "--clusters", "4", "--velocities",
           "0.3,3,10", "--workers", "2", "--out", str(out), "--json"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 120
    while time.time() < deadline and len(list((out / "runs").glob("*.json"))) < 2:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    done_before = len(list((out / "runs").glob("s*_v*.json")))
    assert 2 <= done_before < 12
    res = subprocess.run(cmd, capture_output=True, text=True, check=True)
    summary = json.loads(res.stdout)
    files = sorted(p.name for p in (out / "runs").glob("s*_v*.json"))
    assert len(files) == len(set(files)) == 12 and summary["runs"] == 12
    assert summary["reused"] == done_before and summary["ran"] == 12 - done_before
    for f in files:
        assert json.loads((out / "runs" / f).read_text())["units"] == "dem_reduced"  # complete, valid files only
    assert summary["units"] == json.loads((out / "statistics.json").read_text())["units"] == "dem_reduced"


def test_campaign_refuses_bad_input(tmp_path, capsys):
    assert main(["campaign", "--n", "0", "--clusters", "2", "--velocities", "1", "--out", str(tmp_path)]) == 2
    assert "n=0" in capsys.readouterr().err
    assert main(["campaign", "--n", "10", "--clusters", "2", "--velocities", "1,-2", "--out", str(tmp_path)]) == 2


@pytest.mark.slow  # two whole campaigns, ~8 s, through a Dask cluster: CI's second step
def test_dask_campaign_equals_local_processes(tmp_path):
    """The Dask path (a local two-process cluster) gives the same runs as local worker processes, and this process
    writes the run files and records."""
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as lc:
        dask = run_campaign(40, 2, [0.3, 10.0], tmp_path / "dask", dask_scheduler=lc.scheduler_address,
                            progress=False, plots=False)
    local = run_campaign(40, 2, [0.3, 10.0], tmp_path / "local", workers=2, progress=False, plots=False)
    assert dask.ran == 4 and not dask.failed and dask.record is not None
    keys = ("outcome", "fragment_sizes", "ejected_sizes", "steps", "energy_dissipated")
    assert [{k: r[k] for k in keys} for r in dask.runs] == [{k: r[k] for k in keys} for r in local.runs]
    assert len(list((tmp_path / "dask" / "runs").glob("s*_v*.json"))) == 4


def test_dask_campaign_without_workers_fails_after_the_timeout(tmp_path, capsys):
    """A scheduler with no worker (its only worker died) ends the campaign with a message, not a silent wait."""
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=0, processes=False, dashboard_address=None) as lc:
        start = time.monotonic()
        code = main(["campaign", "--n", "10", "--clusters", "1", "--velocities", "1", "--dask-scheduler",
                     lc.scheduler_address, "--dask-timeout", "2", "--out", str(tmp_path / "c")])
        elapsed = time.monotonic() - start
    assert code == 1 and "no worker for 2 s" in capsys.readouterr().err
    assert elapsed < 30


def test_oblique_campaign_and_changed_settings_refused(tmp_path, capsys):
    out = str(tmp_path / "c")
    args = ["campaign", "--n", "20", "--clusters", "1", "--velocities", "3", "--out", out, "--json"]
    assert main(args + ["--direction", "1,0,-2"]) == 0
    run = json.loads(next((tmp_path / "c" / "runs").glob("s*_v*.json")).read_text())
    assert run["spec"]["direction"] == pytest.approx([1 / 5 ** 0.5, 0.0, -2 / 5 ** 0.5], abs=1e-12)
    capsys.readouterr()
    assert main(args) == 2  # same folder, normal incidence: refused, nothing overwritten
    assert "direction" in capsys.readouterr().err
    assert main(["campaign", "--n", "20", "--clusters", "1", "--velocities", "3", "--out", str(tmp_path / "d"),
                 "--direction", "1,0,1"]) == 2


@pytest.mark.slow  # campaigns killed and rerun, ~20 s: CI's second step
def test_failed_runs_are_retried_once_and_recorded(tmp_path):
    """cca at Df = 2.3 and N = 2,048 cannot join its subclusters at the JKR overlap (a failure inside the worker,
    not foreseeable)."""
    res = run_campaign(2048, 1, [1.0], tmp_path, method="cca", fractal_dimension=2.3, workers=1, progress=False,
                       plots=False)
    assert res.ran == 0 and len(res.failed) == 1 and res.record is None
    fail = res.failed[0]
    assert fail["attempts"] == 2 and "cannot join clusters of" in fail["error"]
    assert json.loads((tmp_path / "runs" / "s1_v1.error.json").read_text()) == fail
    assert not list((tmp_path / "runs").glob("s*_v1.json"))
    assert "1 failed, 1 retried" in (tmp_path / "report.md").read_text() and res.retried == 1


@pytest.mark.parametrize("kwargs,name", [(dict(prefactor=5.0), "prefactor"), (dict(velocities=[1.0, 5000.0]),
                                                                            "max_speed")])
def test_infeasible_campaigns_refused_before_any_run(tmp_path, kwargs, name):
    args = dict(n=30, clusters=1, velocities=[1.0]) | kwargs
    with pytest.raises(ParameterError, match=name):
        run_campaign(args.pop("n"), args.pop("clusters"), args.pop("velocities"), tmp_path, progress=False, **args)
    assert not list(tmp_path.glob("runs/*"))


@pytest.mark.slow  # a campaign whose worker is killed, ~7 s: CI's second step
def test_a_worker_killed_mid_run_is_retried_and_the_campaign_finishes(tmp_path):
    """The out-of-memory killer's case: SIGKILL one worker process while it runs. The broken pool is rebuilt, the
    runs that were in a worker count one attempt and run again, and every run is present exactly once."""
    import threading
    killed = []

    def kill_first_worker():
        deadline = time.time() + 120
        while time.time() < deadline:
            for marker in (tmp_path / "runs").glob("*.running"):
                try:
                    pid = int(marker.read_text())
                    os.kill(pid, signal.SIGKILL)
                except (OSError, ValueError):
                    continue
                killed.append(marker.stem)
                return
            time.sleep(0.01)

    killer = threading.Thread(target=kill_first_worker, daemon=True)
    killer.start()
    res = run_campaign(100, 2, [3.0, 10.0], tmp_path, workers=2, progress=False, plots=False)
    killer.join()
    assert killed and res.ran == 4 and not res.failed and res.retried >= 1
    assert sorted(p.name for p in (tmp_path / "runs").glob("s*_v*.json")) == [
        "s1_v10.json", "s1_v3.json", "s2_v10.json", "s2_v3.json"]
    assert not list((tmp_path / "runs").glob("*.running"))
    assert f"{res.retried} retried" in (tmp_path / "report.md").read_text()


def test_a_resumed_campaign_reuses_only_runs_of_its_own_code(tmp_path):
    """Reuse goes by the code too: runs whose records other package sources made are made again, unless asked
    to analyse them as they are (reuse_other_code, as the committed study's workflow does)."""
    done = run_campaign(20, 2, [1.0], tmp_path, workers=2, progress=False, plots=False)
    assert done.ran == 2
    cfg = campaign_settings(None, {})
    with Study(tmp_path, "test") as study:
        store = Store(tmp_path / "store")
        specs = _runs(tmp_path, 20, 2, [1.0], None, cfg, store)
        assert len(_finished_runs(study, specs, store, False)) == 2  # the same sources: reused
        study.code = "0" * 64  # as after an edit of the package
        assert _finished_runs(study, specs, store, False) == []  # made again
        assert len(_finished_runs(study, specs, store, True)) == 2


def test_a_campaign_verifies_from_its_impact_records_and_an_edit_is_named(tmp_path, capsys):
    """Issue 27: statistics.json re-derived from the raw impact records (provenance CAMPAIGN --verify); an edited
    statistic, an edited run file and a missing record are each named, exit 1."""
    import shutil
    out = tmp_path / "c"
    run_campaign(30, 2, [3.0, 10.0], out, workers=2, progress=False, plots=False)
    assert main(["provenance", str(out), "--verify", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["ok"] and res["runs"] == 4 and "4 impact records" in res["rederived"]
    edited = tmp_path / "edited"
    shutil.copytree(out, edited)
    doc = json.loads((edited / "statistics.json").read_text())
    doc["stats"][1]["shattering_mean"] *= 1.01
    (edited / "statistics.json").write_text(json.dumps(doc))
    assert main(["provenance", str(edited), "--verify", "--json"]) == 1
    assert any("stats[1].shattering_mean" in e for e in json.loads(capsys.readouterr().out)["errors"])
    run_file = sorted((out / "runs").glob("s*_v*.json"))[0]
    shutil.rmtree(edited)
    shutil.copytree(out, edited)
    run = json.loads((edited / "runs" / run_file.name).read_text())
    run["largest_fragment"] += 1
    (edited / "runs" / run_file.name).write_text(json.dumps(run))
    assert main(["provenance", str(edited), "--verify", "--json"]) == 1
    assert any(run_file.name in e for e in json.loads(capsys.readouterr().out)["errors"])
    shutil.rmtree(edited / "store" / json.loads(run_file.read_text())["record"])
    assert main(["provenance", str(edited), "--verify", "--json"]) == 1
    assert main(["provenance", str(out), "--verify", "--quick"]) == 2  # a campaign has no LAMMPS part to skip
    assert "CAMPAIGN" in capsys.readouterr().err
    # a forged raw record: a self-consistent impact record and run file, the campaign resumed on them (statistics
    # and campaign record agree with the forgery): --verify believes it, --verify --rerun 4 throws again and names it
    forged = tmp_path / "forged"
    shutil.copytree(out, forged)
    victim = forged / "runs" / run_file.name
    run = json.loads(victim.read_text())
    store = Store(forged / "store")
    rec = store.load(run["record"])
    outputs = rec["outputs"] | {"outcome": "stick", "fragment_sizes": [30], "ejected_sizes": [], "largest_fragment": 30}
    fake = store.write("mesoscale.impact", rec["inputs"], outputs, timings={"wall_seconds": 1.0})
    victim.write_text(json.dumps(outputs | {"spec": run["spec"], "record": fake["id"], "wall_seconds": 1.0}))
    assert run_campaign(30, 2, [3.0, 10.0], forged, workers=2, progress=False, plots=False).reused == 4
    assert main(["provenance", str(forged), "--verify", "--json"]) == 0
    capsys.readouterr()
    assert main(["provenance", str(forged), "--verify", "--rerun", "4", "--json"]) == 1
    res = json.loads(capsys.readouterr().out)
    assert "4 impact(s) re-run" in res["rederived"]
    assert len(res["errors"]) >= 1 and all(fake["id"][:16] in e for e in res["errors"])
    assert any("outcome re-run is" in e for e in res["errors"])
    assert main(["provenance", str(out), "--verify", "--rerun", "4"]) == 0  # the genuine folder re-runs the same
