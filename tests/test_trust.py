"""Numbers you can trust: each way the store, the run files and the hand-off files could be fooled is refused, with
real processes and real files (issue 12, items 1-5)."""
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from multiscale.atomistic.sweep import run_sweep
from multiscale.cli import main
from multiscale.errors import ParameterError
from multiscale.io import resolve_in_folder
from multiscale.lock import LOCK_NAME, FolderLock
from multiscale.provenance import RecordError, Store, handoff, records

TINY_SWEEP = ["sweep", "--radius", "2", "--velocities", "0.5,1.0", "--seeds", "1", "--thermostat-steps", "50",
              "--workers", "2"]
TINY_CAMPAIGN = ["campaign", "--n", "20", "--clusters", "1", "--velocities", "0.3,3", "--workers", "2"]


def _run(args, capsys):
    rc = main(args + ["--json"])
    captured = capsys.readouterr()
    return rc, (json.loads(captured.out) if rc == 0 else None), captured.err


# ---------------------------------------------------------------- 1. the cache key holds the code and the engines


def test_the_source_hash_covers_every_package_source():
    root = Path(records.__file__).resolve().parents[1]
    files = sorted(p for p in root.rglob("*") if p.suffix in records.SOURCE_SUFFIXES and "__pycache__" not in p.parts)
    assert root / "atomistic" / "potential.py" in files and root / "scenes" / "default.toml" in files
    assert {".cpp", ".h"} <= set(records.SOURCE_SUFFIXES)  # the plugin's sources make results too
    assert records.code_info()["source_sha256"] == records.source_hash() and len(records.source_hash()) == 64


def test_other_code_or_engines_miss_the_cache(tmp_path, monkeypatch):
    store = Store(tmp_path)
    rec = store.write("test.kind", {"x": 1}, {"y": 2})
    assert store.lookup("test.kind", {"x": 1})["id"] == rec["id"]
    edited = dict(records.code_info(), source_sha256="0" * 64)  # as after an edit of potential.py, committed or not
    monkeypatch.setattr(records, "code_info", lambda: edited)
    assert store.lookup("test.kind", {"x": 1}) is None
    monkeypatch.undo()
    other_lammps = dict(records.engine_versions(), lammps_version=20990101)
    monkeypatch.setattr(records, "engine_versions", lambda: other_lammps)
    assert store.lookup("test.kind", {"x": 1}) is None
    monkeypatch.undo()
    assert {"numpy_version", "scipy_version"} <= set(rec["engines"])  # fits and statistics run on them
    other_scipy = dict(records.engine_versions(), scipy_version="0.1")
    monkeypatch.setattr(records, "engine_versions", lambda: other_scipy)
    assert store.lookup("test.kind", {"x": 1}) is None


# ---------------------------------------------------------------- 2. a cache hit is checked against the request


def test_a_cache_entry_pointing_at_another_record_is_refused_and_repaired(tmp_path, capsys):
    out = tmp_path / "sw"
    rc, first, _ = _run(TINY_SWEEP + ["--out", str(out)], capsys)
    assert rc == 0 and first["ran"] == 2
    store = Store(out / "store")
    collisions = {e.name: e.read_text() for e in (store.path / "cache").iterdir()
                  if store.load(e.read_text().strip())["kind"] == "atomistic.collision"}
    (a, ra), (b, _) = sorted(collisions.items())
    (store.path / "cache" / b).write_text(ra)  # both entries now name the same intact record
    rc, _, err = _run(TINY_SWEEP + ["--out", str(out)], capsys)
    assert rc == 1 and "was not made from this request" in err and "--repair" in err
    rc, report, _ = _run(["provenance", "--check", str(store.path)], capsys)
    assert rc == 1
    assert main(["provenance", "--check", str(store.path), "--json"]) == 1
    report = json.loads(capsys.readouterr().out)
    assert [Path(x["path"]).name for x in report["bad_cache"]] == [b] and not report["bad_records"]
    assert main(["provenance", "--check", str(store.path), "--repair", "--json"]) == 0
    capsys.readouterr()
    rc, again, _ = _run(TINY_SWEEP + ["--out", str(out)], capsys)
    assert rc == 0 and (again["ran"], again["reused"]) == (1, 1)
    assert again["table"] == first["table"]


def test_a_damaged_record_is_rewritten_when_the_same_run_is_made_again(tmp_path):
    store = Store(tmp_path)
    rec = store.write("test.kind", {"x": 1}, {"y": 2})
    path = tmp_path / rec["id"] / "record.json"
    path.write_text(path.read_text().replace('"y":2', '"y":3'))
    with pytest.raises(RecordError, match="does not match its hash"):
        store.load(rec["id"])
    assert store.lookup("test.kind", {"x": 1}) is None  # a miss: the run is made again ...
    assert store.write("test.kind", {"x": 1}, {"y": 2})["id"] == rec["id"]
    assert store.load(rec["id"])["outputs"] == {"y": 2}  # ... and its record rewritten


def test_bad_bytes_and_strange_entries_in_a_store_are_named_and_repaired_without_a_traceback(tmp_path, capsys):
    store = Store(tmp_path)
    good = store.write("test.kind", {"x": 1}, {"y": 2}, engines=False)
    bad = store.write("test.kind", {"x": 2}, {"y": 3}, engines=False)
    (tmp_path / bad["id"] / "record.json").write_bytes(b'{"id": "\xff\xfe"}')  # not UTF-8
    entry = next(e for e in (tmp_path / "cache").iterdir() if e.read_text().strip() == good["id"])
    entry.write_bytes(b"\xff" * 64)  # a cache entry of bad bytes
    (tmp_path / "cache" / "a-folder").mkdir()
    with pytest.raises(RecordError, match="not valid JSON"):
        store.load(bad["id"])
    assert store.lookup("test.kind", {"x": 1}) is None  # a damaged entry is a miss: a rerun rewrites it
    assert main(["provenance", "--check", str(tmp_path), "--json"]) == 1
    report = json.loads(capsys.readouterr().out)
    assert [Path(x["path"]).parent.name for x in report["bad_records"]] == [bad["id"]]
    named = {Path(x["path"]).name for x in report["bad_cache"]}  # also the entry of the damaged record
    assert {"a-folder", entry.name} < named and len(named) == 3
    assert main(["provenance", "--check", str(tmp_path), "--repair", "--json"]) == 0
    capsys.readouterr()
    assert main(["provenance", "--check", str(tmp_path), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["records"] == 1


def test_timings_stay_outside_the_hash(tmp_path):
    store = Store(tmp_path)
    a = store.write("test.kind", {"x": 1}, {"y": 2}, timings={"wall_seconds": 1.5})
    b = store.write("test.kind", {"x": 1}, {"y": 2}, timings={"wall_seconds": 9.0})
    assert a["id"] == b["id"] and store.load(a["id"])["timings"] == {"wall_seconds": 1.5}


# ---------------------------------------------------------------- 3. a resumed campaign checks its run files


@pytest.fixture
def campaign(tmp_path, capsys):
    out = tmp_path / "camp"
    rc, summary, _ = _run(TINY_CAMPAIGN + ["--out", str(out)], capsys)
    assert rc == 0 and summary["ran"] == 2
    return out, summary


def test_an_edited_run_file_is_refused_on_resume(campaign, capsys):
    out, _ = campaign
    run_file = sorted((out / "runs").glob("s*_v*.json"))[-1]
    run = json.loads(run_file.read_text())
    run["outcome"], run["ejected_sizes"] = "bounce", [1, 1, 1]
    run_file.write_text(json.dumps(run))
    rc, _, err = _run(TINY_CAMPAIGN + ["--out", str(out)], capsys)
    assert rc == 1 and run_file.name in err and "differs from its record" in err


def test_a_campaign_whose_store_was_deleted_is_refused(campaign, capsys):
    out, _ = campaign
    shutil.rmtree(out / "store")
    rc, _, err = _run(TINY_CAMPAIGN + ["--out", str(out)], capsys)
    assert rc == 1 and "names a record that the store cannot give" in err


def test_an_intact_campaign_resumes_with_the_same_statistics(campaign, capsys):
    out, summary = campaign
    rc, again, _ = _run(TINY_CAMPAIGN + ["--out", str(out)], capsys)
    assert rc == 0 and again["reused"] == 2 and again["stats"] == summary["stats"]


# ---------------------------------------------------------------- 4. a hand-off is checked against its parents


@pytest.fixture
def handoff_file(r3_chain):
    """The session's R = 3 chain's hand-off file (conftest)."""
    return r3_chain.handoff


def _raw(path: Path) -> dict:
    """A hand-off file's JSON as a forger copying it elsewhere would keep it: its store named absolutely."""
    doc = json.loads(path.read_text())
    doc["store"] = str(resolve_in_folder(doc["store"], path.parent))
    return doc


def _forged(good: Path, tmp_path: Path, change) -> Path:
    doc = _raw(good)
    change(doc["parameters"])
    doc.pop("id")
    doc["id"] = handoff.handoff_id(doc)  # a consistent id: only the parents can tell
    path = tmp_path / "forged.json"
    path.write_text(json.dumps(doc))
    return path


def _forged_doc(good: Path, tmp_path: Path, change) -> Path:
    """``good`` with ``change(doc)`` applied to the whole document and a consistent id."""
    doc = _raw(good)
    change(doc)
    doc.pop("id")
    doc["id"] = handoff.handoff_id(doc)
    path = tmp_path / "forged_doc.json"
    path.write_text(json.dumps(doc))
    return path


def test_the_honest_handoff_re_derives_its_tables(handoff_file, capsys):
    assert main(["provenance", str(handoff_file), "--verify", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["ok"] and out["rederived"] == "records and LAMMPS re-runs"


#: Edits of a hand-off's tables (recomputed id): what each changes, the field it must be named by, and whether only
#: the LAMMPS re-runs can see it (the DEM columns) or the records already do.
TABLE_EDITS = [
    (lambda d: d["restitution_check"][1].update(e_dem=d["restitution_check"][1]["e_dem"] + 1e-6),
     "restitution_check[1].e_dem", True),
    (lambda d: d["restitution_check"][0].update(e_atomistic=0.5), "restitution_check[0].e_atomistic", False),
    (lambda d: d["restitution_check"][2].update(velocity_dem=2 * d["restitution_check"][2]["velocity_dem"]),
     "restitution_check[2].velocity_dem", True),
    (lambda d: d["notes"]["beyond_fitted_range"][0].update(e_pair=0.5, outcome_pair="bounce"),
     "notes.beyond_fitted_range[0].e_pair", True),
    (lambda d: d["notes"]["fit"]["parameters"].update(v_y=7.0), "notes.fit.parameters.v_y", False),
    (lambda d: d["notes"]["calibration"]["residuals"].__setitem__(0, 0.3), "notes.calibration.residuals", False),
]


@pytest.mark.parametrize("change,named", [(c, n) for c, n, lammps in TABLE_EDITS if not lammps])
def test_an_edited_table_with_a_recomputed_id_is_refused(handoff_file, tmp_path, capsys, change, named):
    """Issue 27 #1: a table nobody re-derived was believed. --verify recomputes it from the records (--quick: no
    LAMMPS re-runs, and it says so; the full verify runs the same record checks and more); the verbs that take
    --params check the records' part before anything runs."""
    forged = _forged_doc(handoff_file, tmp_path, change)
    assert main(["provenance", str(forged), "--verify", "--quick", "--json"]) == 1
    out = json.loads(capsys.readouterr().out)
    assert "--quick" in out["rederived"] and any(named in e for e in out["errors"]), out["errors"]
    assert main(["restitution", "--params", str(forged), "--velocities", "1"]) == 2
    assert named in capsys.readouterr().err
    assert main(["campaign", "--params", str(forged), "--n", "10", "--clusters", "1", "--velocities", "1",
                 "--out", str(tmp_path / "c")]) == 2
    assert named in capsys.readouterr().err and not (tmp_path / "c").exists()


def test_edits_only_lammps_can_see_are_named_by_the_full_verify(handoff_file, tmp_path, capsys):
    """The DEM columns re-derive from real LAMMPS impacts with the hand-off's law: each edit is named by the full
    verify (all three in one file: one re-run names every value that differs), none by --quick."""
    edits = [(c, n) for c, n, lammps in TABLE_EDITS if lammps]
    forged = _forged_doc(handoff_file, tmp_path, lambda d: [c(d) for c, _ in edits])
    assert main(["provenance", str(forged), "--verify", "--json"]) == 1
    errors = json.loads(capsys.readouterr().out)["errors"]
    for _, named in edits:
        assert any(named in e for e in errors), (named, errors)
    assert main(["provenance", str(forged), "--verify", "--quick", "--json"]) == 0
    assert "--quick" in json.loads(capsys.readouterr().out)["rederived"]


def _self_consistent_forgery(handoff_file: Path, tmp_path: Path, kind: str) -> Path:
    """A copy of the chain's store with a new, self-hashing record of ``kind`` (calibration: damping x10; fit: v_y
    x1.5) written into it, and a hand-off (recomputed id) that points at it wherever the original pointed."""
    doc = _raw(handoff_file)
    shutil.copytree(doc["store"], tmp_path / "store")
    store = Store(tmp_path / "store")
    cal_id = doc["parameters"]["damping_coefficients"]["source"].split(":", 1)[0]
    cal = store.load(cal_id)
    if kind == "calibration":
        outputs = json.loads(json.dumps(cal["outputs"]))
        for key in ("damping", "damping_coefficients"):
            v = outputs[key]["value"]
            outputs[key]["value"] = [10 * x for x in v] if isinstance(v, list) else 10 * v
        new = store.write(cal["kind"], cal["inputs"], outputs, cal["parents"])
    else:
        fit = store.load(cal["inputs"]["fit"])
        outputs = json.loads(json.dumps(fit["outputs"]))
        outputs["fits"][outputs["chosen"]]["parameters"]["v_y"]["value"] *= 1.5
        new_fit = store.write(fit["kind"], fit["inputs"], outputs, fit["parents"])
        new = store.write(cal["kind"], dict(cal["inputs"], fit=new_fit["id"]), cal["outputs"],
                          [new_fit["id"], cal["inputs"]["scale"]])
        doc["notes"]["fit"]["record"] = new_fit["id"]
        doc["notes"]["fit"]["parameters"]["v_y"] = outputs["fits"][outputs["chosen"]]["parameters"]["v_y"]["value"]
    text = json.dumps(dict(doc, store=str(tmp_path / "store"))).replace(cal_id, new["id"])
    forged = json.loads(text)
    for p in forged["parameters"].values():  # the values follow the new record (so that they 'match' it)
        rid, path = p["source"].split(":", 1)
        if rid == new["id"] and path.startswith("outputs."):
            p["value"] = new["outputs"][path.split(".")[1]]["value"]
    forged.pop("id")
    forged["id"] = handoff.handoff_id(forged)
    out = tmp_path / f"forged_{kind}.json"
    out.write_text(json.dumps(forged))
    return out


@pytest.mark.parametrize("kind,named", [("calibration", "its damping table is not what a calibration"),
                                        ("fit", "refitted from its collisions")])
def test_a_self_consistent_forged_record_is_not_believed(handoff_file, tmp_path, capsys, kind, named):
    """Issue 27 #3: content addressing proves integrity, not derivation. A new self-hashing calibration (damping
    x10) or fit (v_y x1.5) record, with the hand-off pointing at it, passes every hash and every parent check;
    --verify recomputes the chain from the raw collisions (and the calibration in LAMMPS) and names it."""
    forged = _self_consistent_forgery(handoff_file, tmp_path, kind)
    assert handoff.parent_errors(handoff.load(forged)) == []  # every value matches the record it names
    assert main(["provenance", str(forged), "--verify", "--json"]) == 1
    errors = json.loads(capsys.readouterr().out)["errors"]
    assert any(named in e for e in errors), errors


def test_rerun_reproduces_the_raw_collisions_and_names_a_forged_one(handoff_file, tmp_path, capsys):
    """--verify --rerun K re-runs K raw collision records from their own inputs (thermalisation included): the
    honest ones come out the same; a self-hashing forged collision (restitution_cm + 0.1, with a sweep, fit and
    calibration chain written over it) is named."""
    from multiscale.bridge.rederive import rerun_errors
    assert main(["provenance", str(handoff_file), "--verify", "--rerun", "1", "--json"]) == 0
    assert "1 raw collision(s) re-run" in json.loads(capsys.readouterr().out)["rederived"]
    assert main(["provenance", str(handoff_file), "--rerun", "1"]) == 2  # only with --verify
    capsys.readouterr()
    doc = _raw(handoff_file)
    shutil.copytree(doc["store"], tmp_path / "store")
    store = Store(tmp_path / "store")
    cal_id = doc["parameters"]["damping_coefficients"]["source"].split(":", 1)[0]
    cal = store.load(cal_id)
    fit = store.load(cal["inputs"]["fit"])
    sweep = store.load(fit["inputs"]["sweep"])
    first = min((store.load(p) for p in sweep["parents"]), key=lambda r: (r["inputs"]["velocity"],
                                                                          r["inputs"]["seed"]))
    outputs = json.loads(json.dumps(first["outputs"]))
    outputs["restitution_cm"]["value"] += 0.1
    forged = store.write(first["kind"], first["inputs"], outputs, first["parents"])
    new_sweep = store.write(sweep["kind"], sweep["inputs"], sweep["outputs"],
                            [forged["id"] if p == first["id"] else p for p in sweep["parents"]])
    new_fit = store.write(fit["kind"], dict(fit["inputs"], sweep=new_sweep["id"]), fit["outputs"], [new_sweep["id"]])
    new_cal = store.write(cal["kind"], dict(cal["inputs"], fit=new_fit["id"]), cal["outputs"],
                          [new_fit["id"], cal["inputs"]["scale"]])
    doc = json.loads(json.dumps(doc).replace(cal_id, new_cal["id"]))
    errors = rerun_errors(doc, store, 1)
    assert len(errors) == 1 and forged["id"][:16] in errors[0] and "restitution_cm" in errors[0], errors


@pytest.mark.parametrize("field,to", [
    ("damping_coefficients", "outputs.damping_speeds"),  # another table of the same record
    ("youngs_modulus", "inputs.material.surface_energy"),
    ("damping", "outputs.lammps_runs"),
])
def test_a_source_is_bound_to_its_field(handoff_file, field, to):
    """A parameter re-pointed at another field of its record (and given that field's value, so that the value
    'matches') is refused: each field has its one source (handoff.SOURCES)."""
    doc = _raw(handoff_file)
    p = doc["parameters"][field]
    rid = p["source"].split(":", 1)[0]
    record = Store(doc["store"]).load(rid)
    node = record
    for key in to.split("."):
        node = node[key]
    p["source"], p["value"] = f"{rid}:{to}", node["value"] if isinstance(node, dict) else node
    if isinstance(node, dict):
        p["unit"], p["uncertainty"] = node.get("unit", p["unit"]), node.get("uncertainty")
    errors = handoff.parent_errors(doc)
    assert any(field in e and "must come from" in e for e in errors), errors


def test_a_scale_factor_needs_its_own_unit(handoff_file):
    doc = _raw(handoff_file)
    doc["scale"]["speed"]["unit"] = doc["scale"]["length"]["unit"]
    doc.pop("id")
    with pytest.raises(handoff.HandoffError, match="scale factor 'speed' has unit"):
        handoff.build(doc["parameters"], doc["store"], scale=doc["scale"])


@pytest.mark.parametrize("change,field", [
    (lambda p: p["damping"].update(value=p["damping"]["value"] + 1.0), "damping"),
    (lambda p: p["surface_energy"].update(value=p["surface_energy"]["value"] * 10), "surface_energy"),
    (lambda p: p["normal_model"].update(value="dmt"), "normal_model"),
    (lambda p: p["damping_coefficients"]["value"].__setitem__(-1, 0.5), "damping_coefficients"),
])
def test_a_forged_handoff_is_refused_by_every_reader(handoff_file, tmp_path, capsys, change, field):
    forged = _forged(handoff_file, tmp_path, change)
    agg = tmp_path / "agg.extxyz"
    assert main(["aggregate", "--n", "10", "--seed", "1", "--out", str(agg), "--json"]) == 0
    capsys.readouterr()
    for args in (["impact", "--aggregate", str(agg), "--velocity", "1", "--params", str(forged)],
                 ["campaign", "--n", "10", "--clusters", "1", "--velocities", "1", "--params", str(forged),
                  "--out", str(tmp_path / "c")],
                 ["provenance", str(forged), "--verify"]):
        rc = main(args + ["--json"])
        captured = capsys.readouterr()
        said = captured.err + captured.out  # provenance --json reports its errors in the JSON
        assert rc == (1 if args[0] == "provenance" else 2) and f"'{field}'" in said, (args[0], said)
    assert not (tmp_path / "c").exists()  # refused before anything was made


def test_the_genuine_handoff_verifies_and_names_its_sources(handoff_file, capsys):
    """The records' part (the LAMMPS re-runs of the same file: test_the_honest_handoff_re_derives_its_tables)."""
    assert main(["provenance", str(handoff_file), "--verify", "--quick", "--json"]) == 0
    doc = _raw(handoff_file)
    assert "timestep" not in doc["parameters"] and doc["notes"]["timestep"]["dt"] > 0
    assert all(p["source"].split(":")[0] in p["parents"] for p in doc["parameters"].values())


def test_a_handoff_whose_store_is_gone_is_refused(handoff_file, tmp_path, capsys):
    doc = _raw(handoff_file)
    doc["store"] = str(tmp_path / "nowhere")
    doc.pop("id")
    doc["id"] = handoff.handoff_id(doc)
    moved = tmp_path / "moved.json"
    moved.write_text(json.dumps(doc))
    assert main(["provenance", str(moved), "--verify", "--json"]) == 1
    assert "nowhere" in capsys.readouterr().out and not (tmp_path / "nowhere").exists()
    assert doc["id"] == _raw(handoff_file)["id"]  # where the store lies is not in the id


def test_a_handoff_with_its_store_copied_elsewhere_keeps_its_id_and_verifies(handoff_file, tmp_path, capsys):
    doc = _raw(handoff_file)
    shutil.copytree(doc["store"], tmp_path / "copy")
    moved = dict(doc, store=str(tmp_path / "copy"))
    assert handoff.handoff_id(moved) == doc["id"]
    (tmp_path / "moved.json").write_text(json.dumps(moved))
    assert main(["provenance", str(tmp_path / "moved.json"), "--verify", "--quick", "--json"]) == 0  # the records
    assert json.loads(capsys.readouterr().out)["handoff"] == doc["id"]  # found in the copy (LAMMPS needs no store)


# ---------------------------------------------------------------- 5. one process owns an output folder


@pytest.mark.slow  # two campaigns racing, ~20 s: CI's second step
def test_a_second_campaign_into_the_same_folder_is_refused_at_once(tmp_path):
    out = tmp_path / "c"
    cmd = [sys.executable, "-m", "multiscale", "campaign", "--n", "60", "--clusters", "2", "--velocities",
           "0.3,3,10", "--workers", "1", "--out", str(out), "--json"]
    first = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.time() + 60
        while time.time() < deadline and not (out / LOCK_NAME).is_file():
            time.sleep(0.05)
        t0 = time.time()
        second = subprocess.run(cmd[:-1] + ["--method", "cca", "--json"], capture_output=True, text=True)
        assert second.returncode == 2 and time.time() - t0 < 20
        assert f"pid {first.pid}" in second.stderr and "multiscale campaign" in second.stderr
    finally:
        os.killpg(first.pid, signal.SIGKILL)
        first.wait()
    # the killed holder's lock is stale now: the next campaign takes it over and says so
    res = subprocess.run(cmd, capture_output=True, text=True)
    assert res.returncode == 0 and "taking over the stale lock" in res.stderr
    assert not (out / LOCK_NAME).exists()


def test_a_stale_lock_of_a_dead_process_is_taken_over(tmp_path):
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    with FolderLock(tmp_path, "first"):
        pass
    (tmp_path / LOCK_NAME).write_text(json.dumps({"pid": int(dead.stdout), "start": "1", "host": os.uname().nodename,
                                                  "command": "multiscale sweep", "since": "earlier"}))
    lock = FolderLock(tmp_path, "second").acquire()
    assert lock.took_over["command"] == "multiscale sweep"
    with pytest.raises(ParameterError, match=f"held by pid {os.getpid()}"):
        FolderLock(tmp_path, "third").acquire()
    lock.release()
    assert not (tmp_path / LOCK_NAME).exists()


def test_a_sweep_refuses_a_folder_made_with_other_settings(tmp_path, capsys):
    out = tmp_path / "sw"
    assert main(TINY_SWEEP + ["--out", str(out), "--json"]) == 0
    capsys.readouterr()
    rc, _, err = _run(["sweep", "--radius", "2", "--velocities", "0.5", "--seeds", "1", "--thermostat-steps", "60",
                       "--out", str(out)], capsys)
    assert rc == 2 and "thermostat_steps" in err


# ---------------------------------------------------------------- durable and honest about faults


@pytest.mark.parametrize("speeds,said", [("1,1", "appears twice"), ("1,1.0000001", "print alike")])
def test_speeds_that_would_share_a_run_are_refused(tmp_path, capsys, speeds, said):
    for verb in (["sweep", "--radius", "2", "--seeds", "1"], ["campaign", "--n", "10", "--clusters", "1"]):
        out = tmp_path / verb[0]
        assert main(verb + ["--velocities", speeds, "--out", str(out)]) == 2
        assert said in capsys.readouterr().err and not out.exists()


def test_leftovers_of_killed_writes_are_removed_when_the_folder_is_next_taken(campaign, capsys):
    out, _ = campaign
    leftover = out / "runs" / ".s1_v3.json.multiscale-abcd1234.tmp"
    leftover.write_text("half a file")
    foreign = out / ".notes.tmp"  # not ours: stays
    foreign.write_text("mine")
    rc, _, _ = _run(TINY_CAMPAIGN + ["--out", str(out)], capsys)
    assert rc == 0 and not leftover.exists() and foreign.exists()


def test_every_result_file_is_written_atomically(tmp_path, monkeypatch):
    """A write that fails half-way leaves the old file as it was and no temporary file behind."""
    from multiscale.io import write_atomic
    target = tmp_path / "runs.csv"
    write_atomic(target, "old\n")

    def broken_fsync(fd):
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(os, "fsync", broken_fsync)
    with pytest.raises(OSError, match="No space") as err:
        write_atomic(target, "new\n")
    assert err.value.filename == str(target)  # a failed fsync names no file: the write names the one it wrote
    assert target.read_text() == "old\n" and [p.name for p in tmp_path.iterdir()] == ["runs.csv"]


# ---------------------------------------------------------------- no traceback for a user error


@pytest.fixture(scope="module")
def bad_files(tmp_path_factory):
    d = tmp_path_factory.mktemp("bad")
    (d / "afile").write_text("")
    (d / "empty.extxyz").write_text("")
    (d / "garbage.extxyz").write_text("garbage\nxx\n")
    (d / "array.json").write_text("[1, 2]")
    (d / "coincident.extxyz").write_text("2\nProperties=species:S:1:pos:R:3:radius:R:1\nX 0 0 0 0.5\nX 0 0 0 0.5\n")
    assert main(["aggregate", "--n", "20", "--seed", "1", "--out", str(d / "agg.extxyz"), "--json"]) == 0
    (d / "trunc.extxyz").write_text((d / "agg.extxyz").read_text()[:200])
    return d


@pytest.mark.parametrize("args,said", [
    ("sweep --radius 2 --velocities 0.5 --seeds 1 --out {d}/afile", "--out="),
    ("sweep --radius 2 --velocities 0.5 --seeds 1 --out {d}/afile/sub", "--out="),
    ("fragments {d}/empty.extxyz", "FILE="),
    ("fragments {d}/garbage.extxyz", "FILE="),
    ("fragments {d}/trunc.extxyz", "FILE="),
    ("fragments {d}/coincident.extxyz", "distinct centres"),
    ("impact --aggregate {d}/garbage.extxyz --velocity 1", "--aggregate="),
    ("impact --aggregate {d}/agg.extxyz --velocity 1 --params {d}/array.json", "--params"),
    ("impact --aggregate {d}/agg.extxyz --velocity 1 --trajectory", "--trajectory"),
    ("aggregate --n 10 --seed -1", "--seed=-1"),
    ("campaign --n 10 --clusters 1 --velocities 1 --workers 0 --out {d}/c", "--workers=0"),
    ("campaign --n 10 --clusters 1 --velocities 1 --workers -1 --out {d}/c", "--workers=-1"),
    ("campaign --n 10 --clusters 1 --velocities 1 --dask-scheduler tcp://127.0.0.1:9 --dask-timeout 1 --out {d}/c",
     "--dask-scheduler="),
    ("fit-dissipation {d} --out {d}/h.json --max-impact-speed nan", "--max-impact-speed=nan"),
    ("validate-contact --youngs-modulus -70e9 --poisson 0.2 --diameter 1e-6 --density 2000", "--youngs-modulus="),
    ("pipeline --check --scene {d}/array.json", "--scene="),
])
def test_a_user_error_is_one_line_exit_2_and_makes_nothing(bad_files, capsys, args, said):
    before = sorted(p.name for p in bad_files.iterdir())
    assert main(args.format(d=bad_files).split()) == 2
    err = capsys.readouterr().err
    assert said in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert sorted(p.name for p in bad_files.iterdir()) == before


def test_a_vaporised_pair_is_not_called_a_bounce(capsys):
    assert main(["collide", "--radius", "3", "--velocity", "20", "--thermostat-steps", "10", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["outcome"] == "shatter" and res["final_temperature"] > 1.31 and "vaporising" in res["stop_reason"]


def test_a_run_of_enormous_step_count_is_refused_with_its_estimate(tmp_path):
    from multiscale.mesoscale import REPORT_REGIME, ContactModel, generate, throw
    from multiscale.mesoscale.material import Material
    stiff = Material(1e12, 0.3, REPORT_REGIME.surface_energy * 1e6)
    law = ContactModel.from_material(stiff, damping=50.0)
    with pytest.raises(ParameterError, match="max_steps.*steps this run may need"):
        throw(generate(50, seed=1), stiff, law, 0.05)


def test_paths_with_spaces_work_and_lammps_syntax_in_a_path_is_refused_before_anything(tmp_path, capsys):
    out = tmp_path / "my dir" / "run"
    assert main(["collide", "--radius", "3", "--velocity", "0.8", "--thermostat-steps", "50", "--out", str(out),
                 "--trajectory", "--json"]) == 0
    assert (out / "trajectory.lammpstrj").stat().st_size > 0 and (out / "log.lammps").is_file()
    capsys.readouterr()
    assert main(["collide", "--radius", "3", "--velocity", "0.8", "--out", str(tmp_path / "a$b")]) == 2
    assert "--out=" in capsys.readouterr().err and not (tmp_path / "a$b").exists()


def test_the_pipeline_refuses_an_infeasible_campaign_before_the_sweep(tmp_path, capsys):
    scene = tmp_path / "bad.toml"
    scene.write_text("[mesoscale]\nspheres = 40\nprefactor = 5.0\n")
    assert main(["pipeline", "--scene", str(scene), "--out", str(tmp_path / "p")]) == 2
    assert "mesoscale.prefactor=5.0" in capsys.readouterr().err
    assert not (tmp_path / "p").exists()


WRITER = """
import sys
from multiscale.io import write_atomic
path, size = sys.argv[1], int(sys.argv[2])
print("ready", flush=True)
i = 0
while True:
    write_atomic(path, ("ab"[i % 2]) * size)
    i += 1
"""


def test_a_kill_in_the_middle_of_a_write_leaves_a_whole_file(tmp_path):
    """SIGKILL a process that rewrites a 20 MB file in a loop, at several moments: the file is always one whole
    version, and the only other thing left is a temporary file that the next writer of the folder removes."""
    from multiscale.io import remove_temporaries
    target = tmp_path / "runs.csv"
    size = 20_000_000
    for delay in (0.05, 0.2, 0.45):
        proc = subprocess.Popen([sys.executable, "-c", WRITER, str(target), str(size)], stdout=subprocess.PIPE,
                                text=True)
        assert proc.stdout.readline().strip() == "ready"
        time.sleep(delay)
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        proc.stdout.close()
        if target.exists():
            text = target.read_text()
            assert len(text) == size and text in ("a" * size, "b" * size)
        remove_temporaries(tmp_path)
        assert [p.name for p in tmp_path.iterdir()] in ([], ["runs.csv"])


def test_results_of_a_sweep_whose_tables_cannot_be_written_are_kept_and_named(tmp_path, monkeypatch, capsys):
    import multiscale.atomistic.sweep as sweep_module

    def full_disk(out, runs, table, plots):
        raise OSError(28, "No space left on device", str(out / "runs.csv"))
    monkeypatch.setattr(sweep_module, "write_tables", full_disk)
    rc, _, err = _run(TINY_SWEEP[:-2] + ["--workers", "1", "--out", str(tmp_path / "sw")], capsys)
    assert rc == 1 and "could not write" in err and "runs.csv" in err and "No space left" in err
    rescue = Path(err.split("the results are kept in ")[1].split()[0])
    kept = json.loads(rescue.read_text())
    assert len(kept["runs"]) == 2 and kept["table"] and kept["record"]
    rescue.unlink()


def test_a_collision_whose_thermalisation_record_was_repaired_away_is_made_again(tmp_path, capsys):
    """A damaged thermalisation record removed by --repair left its collisions cached: the sweep reused them and
    --verify failed from then on while the fit accepted. The fit now refuses a sweep whose lineage is broken; a cached
    collision is reused only with intact parents, so the rerun rebuilds the thermalisation record (the same id: the
    same state) and the lineage is whole again."""
    res = run_sweep(2.0, [0.5], 1, tmp_path / "sw", thermostat_steps=100, progress=False, plots=False)
    store = Store(res.store)
    collision = store.load(res.runs[0]["record"])
    thermal = collision["parents"][0]
    (Path(res.store) / thermal / "record.json").write_text("{}")  # damaged ...
    assert main(["provenance", "--check", str(res.store), "--repair", "--json"]) == 0  # ... and repaired away
    assert not store.parents_intact(collision) and store.broken_ancestors(store.load(res.record["id"])) == [thermal]
    assert main(["fit-dissipation", str(tmp_path / "sw"), "--out", str(tmp_path / "h.json")]) == 1
    assert "ancestor records are missing or damaged" in capsys.readouterr().err  # the fit refuses, naming the way
    again = run_sweep(2.0, [0.5], 1, tmp_path / "sw", thermostat_steps=100, progress=False, plots=False)
    assert again.ran == 1 and store.load(thermal)["kind"] == "atomistic.thermalization"
    assert store.parents_intact(store.load(again.runs[0]["record"]))
