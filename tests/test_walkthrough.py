"""The user-facing walkthrough (workflows/walkthrough.py) runs end to end: ASE cluster -> e(v) -> hand-off ->
a thrown aggregate with its figure; what it prints is what the files and objects hold."""
import importlib.util
from pathlib import Path

import ase.io
import pytest

from multiscale.bridge import load_handoff

SCRIPT = Path(__file__).resolve().parents[1] / "workflows" / "walkthrough.py"


def _walkthrough():
    spec = importlib.util.spec_from_file_location("walkthrough", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.slow  # the walkthrough end to end, ~22 s: CI's second step
def test_walkthrough_runs_every_section(tmp_path, capsys):
    out = tmp_path / "wt"
    result = _walkthrough().main(["--out", str(out)])
    printed = capsys.readouterr().out
    assert [line[:2] for line in printed.splitlines() if line[:1].isdigit()] == ["1.", "2.", "3.", "4.", "5."]
    assert result["cluster"]["nve_drift"] < 1e-4  # ASE's VelocityVerlet on the LJ calculator, dt 0.005 tau
    c = result["collision"]
    assert c["frames"] == c["universe_frames"] >= 2
    assert c["kinetic_last_frame"] == pytest.approx(c["kinetic_final"], rel=1e-5)  # the twin's masses and units
    assert result["impact"]["sizes"] == result["impact"]["fragment_sizes"]
    assert load_handoff(out / "handoff.json")["id"]
    assert len(ase.io.read(out / "impact" / "trajectory.extxyz", ":")) == result["impact"]["frames"]
    for name in ("octahedron.extxyz", "restitution.png", "impact.png", "handoff.fit.png"):
        assert (out / name).stat().st_size > 1000, name
