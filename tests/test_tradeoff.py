"""The speed-accuracy study on its small plan: files, the physics its tables must show, refusals."""
import json
import math
from pathlib import Path

import pytest

from multiscale.cli import main
from multiscale.contact import hertz_contact_time, sticking_velocity
from multiscale.errors import ParameterError
from multiscale.mesoscale.material import REPORT_REGIME, soften, soften_at_fixed_speed
from multiscale.tradeoff import StudyPlan, run_tradeoff
from multiscale.tradeoff.plan import AtomDtRun, meso_spec
from multiscale.tradeoff.workers import atom_dt, meso


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("tradeoff")
    assert main(["tradeoff", "--quick", "--out", str(out), "--workers", "2", "--json"]) == 0
    return out, json.loads((out / "tradeoff.json").read_text())


@pytest.mark.slow  # the whole --quick study, ~25 s: CI's second step
def test_files_and_machine(study):
    out, res = study
    assert {p.name for p in out.iterdir()} == {"tradeoff.json", "tradeoff.md", "tradeoff.png"}
    assert res["machine"]["cores"] >= 1 and res["machine"]["lammps"]
    assert "| 3 | stop | fixed 3x (ref) |" in (out / "tradeoff.md").read_text()


@pytest.mark.slow  # the whole --quick study, ~25 s: CI's second step
def test_atomistic_drift_grows_like_dt_squared(study):
    rows = {r["dt"]: r for r in study[1]["tables"]["atomistic_dt"]}
    assert rows[0.002]["d_restitution_mean"] == 0.0  # the reference
    assert rows[0.002]["max_drift"] < rows[0.005]["max_drift"] < rows[0.02]["max_drift"]
    # velocity Verlet: drift ~ dt^2. Measured here: x 11.5 from 0.005 to 0.02 (16 ideal), slope 1.67 over 0.002-0.02
    assert 8.0 < rows[0.02]["max_drift"] / rows[0.005]["max_drift"] < 32.0
    slope = math.log(rows[0.02]["max_drift"] / rows[0.002]["max_drift"]) / math.log(10.0)
    assert 1.4 < slope < 2.3
    assert rows[0.002]["particle_steps"] == pytest.approx(10 * rows[0.02]["particle_steps"], rel=0.05)


@pytest.mark.slow  # the whole --quick study, ~25 s: CI's second step
def test_mesoscale_references_and_adaptive_stop(study):
    plan = study[1]["plan"]
    rows = study[1]["tables"]["mesoscale"]
    ref = [r for r in rows if r["knob"] == "dt_fraction" and r["setting"] == min(plan["dt_fractions"])][0]
    assert ref["ks"] == 0.0 and ref["d_probability"] == 0.0
    adaptive = [r for r in rows if r["knob"] == "stop" and r["setting"] == "adaptive"][0]
    fixed = [r for r in rows if r["knob"] == "stop" and r["setting"] != "adaptive"][0]
    assert adaptive["identical_runs"] == plan["clusters"] and adaptive["ks"] == 0.0
    assert fixed["mean_steps"] == pytest.approx(3.0 * adaptive["mean_steps"], rel=0.01)
    costs = {r["setting"]: r["particle_steps"] for r in rows if r["knob"] == "dt_fraction"}
    assert costs[0.1] < costs[0.02] < costs[0.01]  # settle times vary between settings; dt dominates
    ens = study[1]["tables"]["ensemble_size"]
    assert [r["clusters"] for r in ens] == list(plan["ensemble_sizes"]) and all(0 <= r["ks"] <= 1 for r in ens)


def test_softening_at_fixed_speed_keeps_sticking_speed_and_stretches_contact_time():
    for s in (10.0, 1000.0):
        soft = soften_at_fixed_speed(REPORT_REGIME, s)
        for c, c0 in ((soft.pair_contact(), REPORT_REGIME.pair_contact()),
                      (soft.wall_contact(), REPORT_REGIME.wall_contact())):
            assert sticking_velocity(c) == pytest.approx(sticking_velocity(c0), rel=1e-12)
            assert hertz_contact_time(c, 1.0) / hertz_contact_time(c0, 1.0) == pytest.approx(s ** 0.4, rel=1e-12)
    with pytest.raises(ParameterError, match="already softened"):
        soften_at_fixed_speed(soften(REPORT_REGIME, 10.0), 10.0)


@pytest.mark.parametrize("change,name", [(dict(dt_values=(0.005, 0.05)), "dt_values"),
                                         (dict(dt_fractions=(0.01, 0.05)), "dt_fractions"),
                                         (dict(softening=(10.0,)), "softening"), (dict(clusters=1), "clusters")])
def test_bad_plans_refused_before_any_run(tmp_path, change, name):
    with pytest.raises(ParameterError, match=name):
        run_tradeoff(tmp_path, StudyPlan(**change), progress=False)
    assert not list(tmp_path.iterdir())


def test_softening_with_scaled_damping_keeps_a_binary_impact():
    """E/s, gamma s^-2/5, eta s^-3/5 at the same speed: the same e (a stretched copy of the stiff impact)."""
    from multiscale.laws import ContactModel
    from multiscale.mesoscale.timestep import choose_timestep
    from multiscale.mesoscale.two_body import impact
    e = []
    for m in (REPORT_REGIME, soften_at_fixed_speed(REPORT_REGIME, 10.0)):
        law = ContactModel.from_material(m, damping=50.0 * m.softening.get("damping", 1.0), friction=0.5)
        ts = choose_timestep(m.pair_contact(), 1.0)
        # the same start in contact-time units: e depends on where the JKR jump-in falls in the step grid
        e.append(impact(m, law, 1.0, ts.dt, 100 * ts.contact_time, gap=20 * ts.dt).restitution)
    assert 0.5 < e[0] < 0.9 and e[1] == pytest.approx(e[0], abs=1e-9)


DATA = Path(__file__).resolve().parents[1] / "data" / "tradeoff"


def _committed():
    doc = json.loads((DATA / "tradeoff.json").read_text())
    return StudyPlan(**doc["plan"]), doc["rows"]


def test_a_committed_mesoscale_run_of_the_study_is_what_the_code_gives_now():
    """data/tradeoff is the code's output, not only a file: its baseline run at v = 0.4 (seed 1) made again."""
    plan, rows = _committed()
    old = next(r for r in rows if r["knob"] == "baseline" and r["seed"] == 1 and r["velocity"] == 0.4)
    new = meso(meso_spec(plan, "baseline", "default", 1, 0.4))[0]
    for key in ("outcome", "ejected_sizes", "fragment_sizes", "steps", "settled", "atoms_lost"):
        assert new[key] == old[key], key
    assert new["energy_dissipated"] == pytest.approx(old["energy_dissipated"], rel=1e-9)


@pytest.mark.slow  # a thermalised R = 6.5 pair collided at 2 speeds x 4 time steps, ~40 s: CI's second step
def test_committed_atomistic_rows_of_the_study_are_what_the_code_gives_now():
    plan, rows = _committed()
    old = {(r["velocity"], r["dt"]): r for r in rows if r["knob"] == "atomistic_dt" and r["seed"] == 1}
    new = atom_dt(AtomDtRun(plan.dt_radius, 1, tuple(plan.dt_speeds), tuple(sorted(plan.dt_values)),
                            plan.thermostat_steps))
    assert len(new) == len(old)
    for row in new:
        ref = old[(row["velocity"], row["dt"])]
        assert (row["outcome"], row["steps"]) == (ref["outcome"], ref["steps"])
        assert row["restitution"] == pytest.approx(ref["restitution"], rel=1e-9)
