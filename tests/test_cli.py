"""The command-line contract other scripts rely on."""
import csv
import json
import subprocess
import sys

import pytest

from multiscale.cli import build_parser, main

COLLIDE_KEYS = {"radius", "velocity", "n_atoms", "restitution", "restitution_cm", "energy_drift", "outcome",
                "reliable", "wall_seconds"}


def test_collide_json_contract(capsys, tmp_path):
    out = tmp_path / "run"
    rc = main(["collide", "--radius", "3", "--velocity", "0.8", "--seed", "3", "--thermostat-steps", "300",
               "--out", str(out), "--trajectory", "--json"])
    assert rc == 0
    result = json.loads(capsys.readouterr().out)
    assert set(result) >= COLLIDE_KEYS
    assert result["n_atoms"] == 270 and result["radius"] == 3.0 and result["velocity"] == 0.8
    # R = 3 at v_coll = 0.8 rebounds (measured e = 0.78 budget, 0.74 COM; sticking needs v << 0.1)
    assert result["outcome"] == "bounce" and result["reliable"]
    assert 0.2 < result["restitution"] < 0.9
    assert {p.name for p in out.iterdir()} == {"result.json", "budget.csv", "log.lammps", "trajectory.lammpstrj",
                                              "trajectory.extxyz", "frames.csv"}
    assert json.loads((out / "result.json").read_text())["restitution"] == result["restitution"]
    assert result["registry"]["mode"] == "thermal"  # the default: the particles keep their thermal motion


def test_collide_registry_held_aligns_and_a_bad_registry_is_refused(capsys):
    assert main(["collide", "--radius", "3", "--velocity", "0.8", "--thermostat-steps", "300", "--registry", "held",
                 "--json"]) == 0
    reg = json.loads(capsys.readouterr().out)["registry"]
    assert reg["mode"] == "held" and reg["offset"] < 1e-6 and max(reg["tilt"]) < 0.5
    with pytest.raises(SystemExit) as exit_:  # argparse: one of the choices, before anything runs
        main(["collide", "--radius", "3", "--velocity", "0.8", "--registry", "free"])
    assert exit_.value.code == 2 and "--registry" in capsys.readouterr().err


def test_collide_angle_gives_the_tangential_restitution(capsys):
    assert main(["collide", "--radius", "3", "--velocity", "0.5", "--thermostat-steps", "300", "--angle", "60",
                 "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["angle"] == 60.0 and 0 < res["restitution_tangential"] < 1.5 and res["reliable"]
    assert main(["collide", "--radius", "3", "--velocity", "0.5", "--angle", "-5"]) == 2
    assert "--angle" in capsys.readouterr().err


def test_collide_without_out_writes_nothing(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["collide", "--radius", "3", "--velocity", "0.8", "--thermostat-steps", "100", "--json"]) == 0
    assert not any(tmp_path.iterdir())


def test_sweep_cli_writes_table_plot_and_runs(capsys, tmp_path):
    out = tmp_path / "sw"
    rc = main(["sweep", "--radius", "3", "--velocities", "0.5,1.0", "--seeds", "2", "--workers", "2",
               "--thermostat-steps", "200", "--out", str(out), "--json"])
    assert rc == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["n_runs"] == 4 and not summary["failed"]
    assert [r["velocity"] for r in summary["table"]] == [0.5, 1.0]
    for row in summary["table"]:  # where K_cm went, averaged over seeds; the normal channel is about e_cm^2
        assert abs(row["channel_total_mean"] - 1.0) < 1e-3 and 0 < row["channel_normal_mean"] < 1
    assert "channel_vibration_mean" in (out / "restitution.csv").read_text().splitlines()[0]
    assert all((out / f).is_file() for f in ("runs.csv", "restitution.csv", "restitution.png"))
    assert len(list((out / "runs").glob("*/result.json"))) == 4
    # every output names its unit system: JSON a units key, CSV its header units or a units column
    assert summary["units"] == "lj" and json.loads((out / "sweep.json").read_text())["units"] == "lj"
    assert all(json.loads(p.read_text())["units"] == "lj" for p in (out / "runs").glob("*/result.json"))
    for name in ("runs.csv", "restitution.csv"):
        rows = list(csv.DictReader((out / name).read_text().splitlines()))
        assert rows and all(r["units"] == "lj" for r in rows)
    assert all(" [" in h for h in next(csv.reader((next((out / "runs").glob("*/budget.csv"))).open())))


def test_console_entry_point_reports_engine():
    res = subprocess.run([sys.executable, "-m", "multiscale", "info", "--json"], capture_output=True, text=True,
                         check=True)
    info = json.loads(res.stdout)
    assert "GRANULAR" in info["packages"] and info["lj_units"]["engine_units"] == "metal"


def test_every_verbs_help_shows_its_defaults(capsys):
    """``aggregate --help`` names its defaults (Df 2.05, kf 1.3, pca), and so does every other verb; a required
    option claims none."""
    assert _exit_code(["aggregate", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    for default in ("Df (default: 2.05)", "(default: 1.3)", "(default: pca)", "(default: 0.0)"):
        assert default in text
    assert "number of spheres (default" not in text  # --n is required
    parser = build_parser()
    verbs = next(a for a in parser._actions if a.dest == "verb").choices
    for verb in verbs:
        assert _exit_code([verb, "--help"]) == 0
        assert "(default: " in capsys.readouterr().out, verb


def _exit_code(argv) -> int:
    """The exit code of ``multiscale ARGV`` when argparse ends it (``--help``)."""
    try:
        return main(argv)
    except SystemExit as stop:
        return stop.code


def test_version_is_printed_and_exits_zero(capsys):
    """``multiscale --version``, as a newcomer types it first: the package version, exit 0 (argparse's action)."""
    from multiscale import __version__
    with pytest.raises(SystemExit) as stop:
        main(["--version"])
    assert stop.value.code == 0 and f"multiscale {__version__}" in capsys.readouterr().out
