"""e(v) of R = 6.5 sigma LJ nanoparticles with the report's protocol (10,000 NVT steps, 3 seeds) through the sweep.

Against the seed report's Figure 4 (R = 11.4): elastic (e ~ 1) at low speed, a fall from plastic deformation, and
e well below 0.7 by v_coll = 1. The report puts the onset near v_coll ~ 0.4; with each particle's momentum and
angular momentum held during NVT (the facets stay in registry) the onset moves to between 0.7 and 1 at R = 6.5
(e = 0.956 at 0.7, 0.536 at 1); before the hold, drifting and turning particles began to fall at 0.3-0.5. These
tests run that held protocol (``registry="held"``); the thermal default of issue 25 falls from 0.3 (e 0.987, 0.963,
0.912 at 0.1, 0.2, 0.3 in a CI run).
"""
import csv
import json
from pathlib import Path

import numpy as np
import pytest

from multiscale.atomistic.sweep import run_sweep
from multiscale.provenance.records import Store

#: The report's protocol at R = 6.5 (21 collisions of 10,000 NVT steps, ~45 s): CI's second step.
pytestmark = pytest.mark.slow

VELOCITIES = [0.1, 0.2, 0.3, 0.4, 0.5, 0.7, 1.0]


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep")
    return run_sweep(6.5, VELOCITIES, 3, out, workers=2, progress=False, registry="held")  # the held protocol


def _mean(sweep, v):
    return next(r["restitution_mean"] for r in sweep.table if r["velocity"] == v)


def test_elastic_at_low_speed(sweep):
    assert _mean(sweep, 0.1) >= 0.93


def test_plastic_by_unit_speed(sweep):
    assert _mean(sweep, 1.0) < 0.7


def test_fall_begins_between_0p7_and_1_in_registry(sweep):
    e = np.array([_mean(sweep, v) for v in VELOCITIES])
    onset = VELOCITIES[int(np.argmax(e < 0.95 * e[0]))]
    assert onset == 1.0, list(zip(VELOCITIES, e.round(3), strict=True))
    assert np.all(np.diff(e[VELOCITIES.index(0.4):]) < 0.02)  # past the onset e keeps falling (noise aside)


def test_drift_below_report_bound_for_v_up_to_1(sweep):
    assert all(r["energy_drift"] <= 1e-5 for r in sweep.runs)
    assert all(r["reliable"] for r in sweep.runs)


def test_sweep_files_and_reuse(sweep):
    rows = list(csv.DictReader(Path(sweep.files["table"]).read_text().splitlines()))
    assert [float(r["velocity"]) for r in rows] == VELOCITIES
    assert all(int(r["n_runs"]) == 3 for r in rows)
    assert len(list(csv.DictReader(Path(sweep.files["runs"]).read_text().splitlines()))) == 21
    run = json.loads((sweep.out / "runs" / "v0.4_seed2" / "result.json").read_text())
    record = Store(sweep.store).load(run["record"])
    assert record["kind"] == "atomistic.collision"
    assert record["inputs"]["seed"] == 2 and record["inputs"]["velocity"] == 0.4
    assert record["outputs"]["restitution"]["value"] == run["restitution"]
    assert len(record["parents"]) == 1 and Store(sweep.store).load(record["parents"][0])["kind"] == \
        "atomistic.thermalization"
    assert (sweep.out / "runs" / "v0.4_seed2" / "budget.csv").stat().st_size > 0
    assert Path(sweep.files["plot"]).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sweep.ran == 21 and sweep.reused == 0
    again = run_sweep(6.5, VELOCITIES, 3, sweep.out, workers=2, progress=False, registry="held")
    assert again.ran == 0 and again.reused == 21 and again.table == sweep.table  # no LAMMPS run the second time
    assert again.record["id"] == sweep.record["id"]
