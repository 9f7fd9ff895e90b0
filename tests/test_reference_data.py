"""The committed reference collisions (data/reference, made by workflows/reference_sizes.py) hold what docs/atomistic.md
says of them: R = 11.4 over the report's speeds with >= 5 seeds, the size series, and the trends stated."""
import csv
import json
from pathlib import Path

import pytest

REFERENCE = Path(__file__).resolve().parents[1] / "data" / "reference"
REPORT_SPEEDS = [0.03, 0.1, 0.2, 0.3, 0.4, 0.5, 0.7, 1.0, 1.5, 2.0, 3.3]


def _rows(name):
    with (REFERENCE / name).open() as fh:
        return list(csv.DictReader(fh))


def test_figure4_table_covers_the_reports_range_with_five_seeds_and_its_shape():
    rows = {float(r["velocity"]): r for r in _rows("r11.4_restitution.csv")}
    assert sorted(rows) == REPORT_SPEEDS
    assert all(int(r["n_runs"]) >= 5 for r in rows.values())
    e = {v: float(r["restitution_cm_mean"]) for v, r in rows.items()}
    assert min(e[v] for v in REPORT_SPEEDS if v <= 0.4) > 0.95  # elastic plateau
    assert e[0.5] < 0.95 * e[0.03] and e[2.0] < 0.25 and e[3.3] < e[2.0]  # transition near 0.4-0.5, plastic by 2
    assert rows[0.5]["bimodal"] == "True"  # one seed of five nucleated defects there
    runs = _rows("r11.4_runs.csv")
    assert len(runs) == sum(int(r["n_runs"]) for r in rows.values())


def test_figure3_budget_balances_and_the_loss_goes_to_potential_and_heat():
    with (REFERENCE / "figure3_budget.csv").open() as fh:
        rows = list(csv.reader(fh))
    names = [h.split(" [")[0] for h in rows[0]]
    first, last = (dict(zip(names, map(float, r), strict=True)) for r in (rows[1], rows[-1]))
    k_loss = first["kinetic_cm1"] + first["kinetic_cm2"] - last["kinetic_cm1"] - last["kinetic_cm2"]
    gain = sum(last[k] - first[k] for k in ("thermal1", "thermal2", "rotational1", "rotational2", "intra1",
                                            "intra2", "inter"))
    assert first["kinetic_cm1"] + first["kinetic_cm2"] == pytest.approx(0.5 * 13398 * 1.0 ** 2, rel=1e-9)
    assert gain == pytest.approx(k_loss, rel=1e-3)  # what the centre of mass lost is all accounted for
    assert last["total"] == pytest.approx(first["total"], rel=1e-3)


def test_size_series_has_every_radius_and_speed_and_larger_particles_yield_earlier():
    rows = _rows("sizes.csv")
    table = {(float(r["radius"]), float(r["velocity"])): float(r["restitution_cm_mean"]) for r in rows}
    radii = [6.5, 11.4, 17.0, 29.4]
    assert set(table) == {(R, v) for R in radii for v in (0.1, 0.5, 1.0, 2.0)}
    assert all(table[(R, 0.1)] > 0.95 for R in radii)  # all elastic at 0.1
    at_half = [table[(R, 0.5)] for R in radii]
    assert at_half == sorted(at_half, reverse=True) and at_half[0] - at_half[-1] > 0.4
    assert table[(29.4, 1.0)] < table[(6.5, 1.0)]
    onsets = json.loads((REFERENCE / "reference.json").read_text())["onsets"]
    assert onsets["6.5"]["restitution"] == 1.0 and onsets["29.4"]["restitution"] == 0.5


@pytest.mark.slow  # one R = 11.4 collision with the report's protocol, ~1 min: CI's second step
def test_a_committed_collision_is_what_the_code_gives_now():
    """The table is not only read back: one of its runs (R = 11.4, v = 0.2, seed 1) made again gives its row (the
    table is of held states, the protocol it was made with; the default is thermal since issue 25)."""
    from multiscale.atomistic import run_collision
    row = next(r for r in _rows("r11.4_runs.csv") if float(r["velocity"]) == 0.2 and r["seed"] == "1")
    res = run_collision(11.4, 0.2, seed=1, registry="held")
    assert (res.outcome, res.n_atoms) == (row["outcome"], int(row["n_atoms"]))
    assert res.restitution_cm == pytest.approx(float(row["restitution_cm"]), rel=1e-9)
    assert res.restitution == pytest.approx(float(row["restitution"]), rel=1e-9)
